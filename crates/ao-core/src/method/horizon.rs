//! What the horizon methods (HBAO, GTAO) share on the CPU: the march along a screen direction, as the
//! estimate frame's `march_sample` and `step_px` do it.

use crate::cpu::frame::{Frame, Pixel};
use crate::cpu::vector::{dot, sub};
use crate::pattern::{circle_base, march_pixel, rotate};
use crate::projection::is_geometry;

/// What one march step found (the shader's `march_sample`).
pub(super) enum Step {
    /// The march left the G-buffer: it stops.
    Left,
    /// Nothing that counts: the pixel itself, no geometry, or farther than r.
    Skip,
    /// The view-space vector from the pixel to the sample and its squared length.
    Hit([f64; 3], f64),
}

/// The step at fraction `t` of the march along `dir` from the pixel (`pattern::step_px`).
pub(super) fn march_sample(frame: &Frame, p: &Pixel, dir: [f32; 2], t: f32) -> Step {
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
pub(super) struct March {
    pub directions: u32,
    pub steps: u32,
    rot: [f32; 2],
    jitter: f32,
    base: usize,
}

impl March {
    /// `None` where there are no samples (A = 1).
    pub fn of(frame: &Frame, p: &Pixel) -> Option<Self> {
        if frame.params.samples == 0 {
            return None;
        }
        let (directions, steps) = frame.params.directions_and_steps();
        Some(Self { directions, steps, rot: frame.rotation(p.out), jitter: frame.step_jitter(p.out), base: circle_base(directions) as usize })
    }

    /// The `i`-th direction, turned by the pixel's rotation.
    pub fn dir(&self, frame: &Frame, i: usize) -> [f32; 2] {
        rotate(frame.table[self.base + i], self.rot)
    }

    /// Step `j`'s fraction of the radius before any spacing: (j + jitter) / steps, in the shader's f32.
    pub fn fraction(&self, j: u32) -> f32 {
        (j as f32 + self.jitter) * (1.0 / self.steps as f32)
    }
}
