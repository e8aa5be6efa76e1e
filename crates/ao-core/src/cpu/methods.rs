//! The comparison methods' CPU references, in f64 (the sample pixels in f32, in the shaders' order of
//! operations, as for Alchemy): Volumetric Obscurance (`shaders/estimate_vo.wgsl`), HBAO
//! (`shaders/estimate_hbao.wgsl`) and GTAO (`shaders/estimate_gtao.wgsl`). Each shader states its
//! definition; these follow them line by line.

use std::f64::consts::FRAC_PI_2;

use super::{cross, dot, normalize, scale, sub, Frame, Pixel};
use crate::is_geometry;
use crate::pattern::{circle_base, march_pixel, rotate, sample_turned};

/// Volumetric Obscurance at one pixel: mirrored pairs of lines through the sphere of radius r.
pub(super) fn vo(frame: &Frame, p: &Pixel) -> f64 {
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

/// What one march step found (the shader's `march_sample`).
enum Step {
    /// The march left the G-buffer: it stops.
    Left,
    /// Nothing that counts: the pixel itself, no geometry, or farther than r.
    Skip,
    /// The view-space vector from the pixel to the sample and its squared length.
    Hit([f64; 3], f64),
}

/// The step at fraction `t` of the march along `dir` from the pixel (`pattern::step_px`).
fn march_sample(frame: &Frame, p: &Pixel, dir: [f32; 2], t: f32) -> Step {
    let q = march_pixel(p.g, dir, p.radius_px, t);
    if !frame.inside(q) {
        return Step::Left;
    }
    if q[0] == p.g[0] as i32 && q[1] == p.g[1] as i32 {
        return Step::Skip;
    }
    let d = crate::pattern::step_px(p.radius_px, t);
    let z = frame.sample_depth(q, [dir[0] * d, dir[1] * d], p.radius_px);
    if !is_geometry(z) {
        return Step::Skip;
    }
    let v = sub(frame.view(q, z), p.c);
    let vv = dot(v, v);
    let radius = f64::from(frame.params.radius);
    if vv > radius * radius || vv <= 0.0 {
        return Step::Skip;
    }
    Step::Hit(v, vv)
}

/// What the horizon methods march with at one pixel: their directions and steps, the pixel's rotation and
/// first-step offset, and where the directions start in the pattern table.
struct March {
    directions: u32,
    steps: u32,
    rot: [f32; 2],
    jitter: f32,
    base: usize,
}

impl March {
    /// `None` where there are no samples (A = 1).
    fn of(frame: &Frame, p: &Pixel) -> Option<Self> {
        if frame.params.samples == 0 {
            return None;
        }
        let (directions, steps) = frame.params.directions_and_steps();
        Some(Self { directions, steps, rot: frame.rotation(p.out), jitter: frame.step_jitter(p.out), base: circle_base(directions) as usize })
    }

    /// The `i`-th direction, turned by the pixel's rotation.
    fn dir(&self, frame: &Frame, i: usize) -> [f32; 2] {
        rotate(frame.table[self.base + i], self.rot)
    }

    /// Step `j`'s fraction of the radius before any spacing: (j + jitter) / steps, in the shader's f32.
    fn fraction(&self, j: u32) -> f32 {
        (j as f32 + self.jitter) * (1.0 / self.steps as f32)
    }
}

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
pub(super) fn hbao(frame: &Frame, p: &Pixel) -> f64 {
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

/// The cosine-weighted visible arc from the view vector to horizon angle `h` about a normal at angle `g`.
fn visible_arc(h: f64, g: f64) -> f64 {
    0.25 * (-(2.0 * h - g).cos() + g.cos() + 2.0 * h * g.sin())
}

/// GTAO at one pixel: two horizons per slice and the analytic visible arc, over the open arc.
pub(super) fn gtao(frame: &Frame, p: &Pixel) -> f64 {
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
