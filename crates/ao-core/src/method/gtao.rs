//! Ground-truth AO (Jimenez, Wu, Pesce, Jarabo 2016): `gtao_slices` slices through the view vector, two
//! horizons per slice found by `samples / (2·slices)` steps on each side out to r, and the exact
//! cosine-weighted visible arc about the normal projected into the slice; A = visibility^k.

use std::f64::consts::FRAC_PI_2;

use super::horizon::{march_sample, March, Step};
use super::spec::{MethodSpec, Reads, SweepSpec};
use crate::cpu::frame::{Frame, Pixel};
use crate::cpu::vector::{cross, dot, normalize, scale, sub};
use crate::params::Field;

/// GTAO's descriptor, which [`crate::method::Method::spec`] returns.
pub const SPEC: MethodSpec = MethodSpec {
    title: "GTAO",
    wgsl: include_str!("../../shaders/estimate_gtao.wgsl"),
    cpu: obscurance,
    own_fields: &[Field::gtao_slices],
    reads: Reads::Marches { field: Field::gtao_slices, per_unit: 2 },
    sweep: SweepSpec {
        resolutions: &[(1.0, false), (1.0, true)],
        samples: &[4, 8, 12, 16, 24, 32],
        directions: &[2, 4, 8],
        filter_widths: &[1, 7, 13],
        lod: &[false],
    },
    colour: [150, 60, 170],
    colour_name: "purple",
};

/// The cosine-weighted visible arc from the view vector to horizon angle `h` about a normal at angle `g`.
fn visible_arc(h: f64, g: f64) -> f64 {
    0.25 * (-(2.0 * h - g).cos() + g.cos() + 2.0 * h * g.sin())
}

/// GTAO at one pixel: two horizons per slice and the analytic visible arc, over the open arc.
pub fn obscurance(frame: &Frame, p: &Pixel) -> f64 {
    let params = frame.params;
    let Some(march) = March::of(frame, p) else { return 1.0 };
    let view_dir = if frame.projection.orthographic { [0.0, 0.0, 1.0] } else { normalize(scale(p.c, -1.0)) };
    // The sine of the highest elevation above the tangent plane, within the slice's share of the normal
    // (0: none above it).
    let horizon_sin = |dir: [f32; 2], np_len: f64| -> f64 {
        let mut best = 0.0f64;
        for j in 0..march.steps {
            let f = march.fraction(j);
            match march_sample(frame, p, dir, f * f) {
                Step::Hit(v, vv) => best = best.max(dot(v, p.n) / (np_len * vv.sqrt())),
                Step::Left => break,
                Step::Skip => {}
            }
        }
        best.min(1.0)
    };
    let (mut seen, mut open) = (0.0, 0.0);
    for i in 0..(march.directions / 2) as usize {
        let dir = march.dir(frame, i);
        let dir3 = [f64::from(dir[0]), -f64::from(dir[1]), 0.0];
        let ortho = normalize(sub(dir3, scale(view_dir, dot(dir3, view_dir))));
        let axis = cross(ortho, view_dir);
        let np = sub(p.n, scale(axis, dot(p.n, axis)));
        let np_len = dot(np, np).sqrt();
        if np_len <= 1e-6 {
            continue;
        }
        let gamma = dot(np, ortho).atan2(dot(np, view_dir));
        let h2 = (gamma + FRAC_PI_2 - horizon_sin(dir, np_len).asin()).max(0.0);
        let h1 = (gamma - FRAC_PI_2 + horizon_sin([-dir[0], -dir[1]], np_len).asin()).min(0.0);
        seen += np_len * (visible_arc(h1, gamma) + visible_arc(h2, gamma));
        open += np_len * (gamma.cos() + gamma * gamma.sin());
    }
    if open <= 0.0 {
        return 1.0;
    }
    (seen / open).clamp(0.0, 1.0).powf(f64::from(params.contrast))
}
