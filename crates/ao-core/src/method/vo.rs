//! Volumetric Obscurance (Loos and Sloan 2010): `samples` lines through the sphere of radius r around the
//! point, in mirrored pairs; each line is occupied from the depth buffer's surface back (a height field),
//! and A = min(1, 2·free volume / sphere volume)^k, so that an open plane gives 1. β pushes the surfaces back
//! by β|z|.

use super::spec::{MethodSpec, Reads, SweepSpec};
use crate::cpu::frame::{Frame, Pixel};
use crate::projection::is_geometry;
use crate::params::Field;
use crate::pattern::sample_turned;

/// Volumetric Obscurance's descriptor, which [`crate::method::Method::spec`] returns.
pub const SPEC: MethodSpec = MethodSpec {
    title: "Volumetric Obscurance",
    wgsl: include_str!("../../shaders/estimate_vo.wgsl"),
    cpu: obscurance,
    own_fields: &[Field::bias],
    reads: Reads::Pairs,
    sweep: SweepSpec {
        resolutions: &[(1.0, false), (1.0, true)],
        samples: &[4, 8, 12, 16, 24, 32],
        directions: &[0],
        filter_widths: &[1, 7, 13],
        lod: &[false],
    },
    colour: [40, 150, 70],
    colour_name: "green",
};

/// Volumetric Obscurance at one pixel: mirrored pairs of lines through the sphere of radius r.
pub fn obscurance(frame: &Frame, p: &Pixel) -> f64 {
    let params = frame.params;
    if params.samples == 0 {
        return 1.0;
    }
    let pairs = params.samples.div_ceil(2);
    let radius_sq = f64::from(params.radius) * f64::from(params.radius);
    let bias_depth = f64::from(params.bias) * f64::from(p.depth);
    let depth = f64::from(p.depth);
    let line_free = |q: [i32; 2], offset: [f32; 2], h: f64| -> f64 {
        if !frame.inside(q) {
            return 2.0 * h;
        }
        let z = frame.sample_depth(q, offset, p.radius_px);
        if !is_geometry(z) {
            return 2.0 * h;
        }
        (f64::from(z) + bias_depth - (depth - h)).clamp(0.0, 2.0 * h)
    };
    let (mut free, mut total) = (0.0, 0.0);
    for i in 0..pairs {
        let (q, offset) = sample_turned(&frame.table, frame.rotation_index(p.out), p.g, p.radius_px, pairs, i);
        let mirror = [2 * p.g[0] as i32 - q[0], 2 * p.g[1] as i32 - q[1]];
        let lateral = frame.view(q, p.depth);
        let (dx, dy) = (lateral[0] - p.c[0], lateral[1] - p.c[1]);
        let dd = dx * dx + dy * dy;
        if dd >= radius_sq {
            continue;
        }
        if params.border_renormalize && !(frame.inside(q) && frame.inside(mirror)) {
            continue;
        }
        let h = (radius_sq - dd).sqrt();
        free += line_free(q, offset, h) + line_free(mirror, [-offset[0], -offset[1]], h);
        total += 4.0 * h;
    }
    if total <= 0.0 {
        return 1.0;
    }
    (2.0 * free / total).min(1.0).powf(f64::from(params.contrast))
}
