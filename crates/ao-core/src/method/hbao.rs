//! Horizon-based AO (Bavoil and Sainz 2008): `hbao_directions` screen directions, `samples / directions`
//! steps along each out to r; per direction the sum of `W·(sin h_i - sin h_(i-1))` over the steps where the
//! horizon rises above the tangent (plus `hbao_angle_bias`), angles measured from the plane perpendicular
//! to the view vector, `W = 1 - d²/r²`; A = max(0, 1 - mean)^k.

use super::horizon::{march_sample, March, Step};
use super::spec::{MethodSpec, Reads, SweepSpec};
use crate::cpu::frame::{Frame, Pixel};
use crate::cpu::vector::{cross, dot, normalize, scale, sub};
use crate::params::Field;

/// HBAO's descriptor, which [`crate::method::Method::spec`] returns.
pub const SPEC: MethodSpec = MethodSpec {
    title: "HBAO",
    wgsl: include_str!("../../shaders/estimate_hbao.wgsl"),
    cpu: obscurance,
    own_fields: &[Field::hbao_directions, Field::hbao_angle_bias],
    reads: Reads::Marches { field: Field::hbao_directions, per_unit: 1 },
    sweep: SweepSpec {
        resolutions: &[(1.0, false), (1.0, true)],
        samples: &[4, 8, 12, 16, 24, 32],
        directions: &[2, 3, 4, 8],
        filter_widths: &[1, 7, 13],
        lod: &[false],
    },
    colour: [200, 60, 40],
    colour_name: "red",
};

/// sin(t + e) from the sines and cosines of t and e; 1 where t + e passes the vertical.
fn elevated(sin_t: f64, cos_t: f64, sin_e: f64, cos_e: f64) -> f64 {
    if cos_t * cos_e - sin_t * sin_e < 0.0 {
        1.0
    } else {
        sin_t * cos_e + cos_t * sin_e
    }
}

/// HBAO at one pixel: horizons marched along screen directions, elevations from the plane perpendicular to
/// the view vector.
pub fn obscurance(frame: &Frame, p: &Pixel) -> f64 {
    let params = frame.params;
    let Some(march) = March::of(frame, p) else { return 1.0 };
    let radius_sq = f64::from(params.radius) * f64::from(params.radius);
    // The uniform carries it as f32.
    let sin_b = f64::from(params.hbao_angle_bias.to_radians().sin());
    let cos_b = (1.0 - sin_b * sin_b).max(0.0).sqrt();
    let ray = if frame.projection.orthographic { [0.0, 0.0, -1.0] } else { p.c };
    // Elevations from the plane perpendicular to the view vector, as the shader.
    let view_dir = normalize(scale(ray, -1.0));
    let mut total = 0.0;
    for d in 0..march.directions as usize {
        let dir = march.dir(frame, d);
        let dir3 = [f64::from(dir[0]), -f64::from(dir[1]), 0.0];
        let tangent = sub(scale(ray, dot(p.n, dir3)), scale(dir3, dot(p.n, ray)));
        let len_t = dot(tangent, tangent).sqrt();
        let sin_t = if len_t > 1e-12 { (dot(tangent, view_dir) / len_t).clamp(-1.0, 1.0) } else { 0.0 };
        let cos_t = (1.0 - sin_t * sin_t).max(0.0).sqrt();
        let axis = normalize(cross(dir3, ray));
        let ns = sub(p.n, scale(axis, dot(p.n, axis)));
        let ns_len = dot(ns, ns).sqrt();
        if ns_len <= 1e-6 {
            continue;
        }
        let mut sin_e = sin_b;
        let mut sin_h = elevated(sin_t, cos_t, sin_b, cos_b);
        let mut sum = 0.0;
        for j in 0..march.steps {
            let (v, vv) = match march_sample(frame, p, dir, march.fraction(j)) {
                Step::Hit(v, vv) => (v, vv),
                Step::Left => break,
                Step::Skip => continue,
            };
            let s = (dot(v, p.n) / (ns_len * vv.sqrt())).min(1.0);
            if s > sin_e {
                sin_e = s;
                let h = elevated(sin_t, cos_t, s, (1.0 - s * s).max(0.0).sqrt());
                sum += (1.0 - vv / radius_sq) * (h - sin_h);
                sin_h = h;
            }
        }
        total += sum;
    }
    (1.0 - total / f64::from(march.directions)).max(0.0).powf(f64::from(params.contrast))
}
