//! Alchemy AO (McGuire, Osman, Bukowski, Hennessy 2011), the project's estimator: `samples` points in a disk
//! of radius r, each adding `max(0, v·n - β|z|) / (v·v + ε)`, scaled by 2σ/s; A = max(0, 1 - sum)^k.

use super::spec::{MethodSpec, Reads, SweepSpec};
use crate::cpu::frame::{Frame, Pixel};
use crate::cpu::vector::{dot, sub};
use crate::projection::is_geometry;
use crate::params::Field;

/// Alchemy's descriptor, which [`crate::method::Method::spec`] returns.
pub const SPEC: MethodSpec = MethodSpec {
    title: "Alchemy",
    wgsl: include_str!("../../shaders/estimate_alchemy.wgsl"),
    cpu: obscurance,
    own_fields: &[Field::bias, Field::sigma, Field::epsilon, Field::lod, Field::lod_samples_per_band, Field::lod_max_bands, Field::lod_band_distance],
    reads: Reads::Points,
    sweep: SweepSpec {
        resolutions: &[(1.0, false), (1.0, true), (0.5, false)],
        samples: &[0, 4, 8, 12, 16, 24, 32],
        directions: &[0],
        filter_widths: &[1, 5, 7, 9, 13],
        lod: &[false, true],
    },
    colour: [40, 90, 200],
    colour_name: "blue",
};

/// Alchemy AO at one pixel (`shaders/estimate_alchemy.wgsl`).
fn obscurance(frame: &Frame, p: &Pixel) -> f64 {
    let params = frame.params;
    let samples = params.samples_at_depth(p.depth);
    if samples == 0 {
        return 1.0;
    }
    let radius_sq = f64::from(params.radius) * f64::from(params.radius);
    let bias_depth = f64::from(params.bias) * f64::from(p.depth);
    let mut sum = 0.0;
    let mut outside = 0;
    for s in 0..samples {
        let (q, offset) = crate::pattern::sample_turned(&frame.table, frame.rotation_index(p.out), p.g, p.radius_px, samples, s);
        if !frame.inside(q) {
            outside += 1;
            continue;
        }
        let q_depth = frame.sample_depth(q, offset, p.radius_px);
        if !is_geometry(q_depth) {
            continue;
        }
        let q = frame.view(q, q_depth);
        let v = sub(q, p.c);
        let vv = dot(v, v);
        if vv > radius_sq {
            continue;
        }
        sum += (dot(v, p.n) - bias_depth).max(0.0) / (vv + f64::from(params.epsilon));
    }
    let counted = if params.border_renormalize { samples - outside } else { samples };
    if counted == 0 {
        return 1.0;
    }
    let open = (1.0 - 2.0 * f64::from(params.sigma) / f64::from(counted) * sum).max(0.0);
    open.powf(f64::from(params.contrast))
}
