//! Accumulation over frames (`AoParams::temporal`), the f64 reference of `shaders/temporal.wgsl`: each pixel
//! of the current frame is carried into the previous frame by its depth and the two cameras, the previous
//! accumulated value at the pixel it lands on is kept where that pixel shows the same surface (its point
//! within `temporal_tolerance` of the depth from the pixel's tangent plane, its normal within
//! `temporal_normal_deg`), and the current estimate is blended in with weight 1 / n, n the history length
//! capped at `temporal_frames`. Elsewhere (newly seen, off the previous image, no history) the pixel starts
//! again with the current value.

use crate::{is_geometry, AoParams, Projection};

use super::{dot, filter_normal, sub, AoImage, GBuffer};

/// The accumulated AO of one frame at the AO size, with what the next frame's reprojection reads: each
/// pixel's depth (as the estimate read it) and unit normal, and its history length (0 where there is no
/// geometry).
#[derive(Clone, Debug, PartialEq)]
pub struct Accumulated {
    pub width: u32,
    pub height: u32,
    pub values: Vec<f64>,
    pub depth: Vec<f32>,
    pub normal: Vec<[f64; 3]>,
    pub count: Vec<f32>,
}

impl Accumulated {
    /// The accumulated values as an AO image (what the filter reads).
    pub fn image(&self) -> AoImage {
        AoImage { width: self.width, height: self.height, values: self.values.clone() }
    }
}

/// How the camera moved since the previous frame: the previous frame's projection (guard band included)
/// and the matrix from the current view space to the previous one (column-major, as `glam::Mat4`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motion {
    pub previous_projection: Projection,
    pub previous_from_current: [[f32; 4]; 4],
}

impl Motion {
    /// A camera that did not move, with the same projection.
    pub fn still(projection: Projection) -> Self {
        let mut m = [[0.0; 4]; 4];
        for (i, col) in m.iter_mut().enumerate() {
            col[i] = 1.0;
        }
        Self { previous_projection: projection, previous_from_current: m }
    }

    /// `p` (a point when `w` is 1, a direction when 0) in the previous view space.
    pub fn to_previous(&self, p: [f64; 3], w: f64) -> [f64; 3] {
        let m = self.previous_from_current.map(|c| c.map(f64::from));
        std::array::from_fn(|r| m[0][r] * p[0] + m[1][r] * p[1] + m[2][r] * p[2] + m[3][r] * w)
    }
}

/// Where the surface at AO pixel (x, y) of the current frame (depth `depth`, unit normal `normal`) was in
/// the previous frame: the index of the previous AO pixel that shows the same surface, or `None` where it
/// was off the image, hidden, or another surface. Shared by the accumulation and the flicker measure.
#[allow(clippy::too_many_arguments)]
pub fn reproject(
    projection: &Projection,
    guard: u32,
    x: u32,
    y: u32,
    depth: f32,
    normal: [f64; 3],
    motion: &Motion,
    previous: &Accumulated,
    params: &AoParams,
) -> Option<usize> {
    let g = guard as i32;
    let point = super::view_position(projection, x as i32 + g, y as i32 + g, f64::from(depth));
    let seen = motion.to_previous(point, 1.0);
    let n = motion.to_previous(normal, 0.0);
    let prev = &motion.previous_projection;
    if !prev.orthographic && seen[2] >= 0.0 {
        return None;
    }
    let [px, py] = prev.project(seen);
    let (qx, qy) = ((px - f64::from(g)).floor(), (py - f64::from(g)).floor());
    if !(qx >= 0.0 && qy >= 0.0 && qx < f64::from(previous.width) && qy < f64::from(previous.height)) {
        return None;
    }
    let k = qy as usize * previous.width as usize + qx as usize;
    let d = previous.depth[k];
    if !is_geometry(d) || previous.count[k] <= 0.0 {
        return None;
    }
    let there = super::view_position(prev, qx as i32 + g, qy as i32 + g, f64::from(d));
    let off_plane = dot(n, sub(there, seen)).abs();
    let tolerance = f64::from(params.temporal_tolerance) * -seen[2];
    let facing = dot(n, previous.normal[k]);
    (off_plane <= tolerance && facing >= f64::from(params.temporal_normal_deg.to_radians().cos())).then_some(k)
}

/// This frame's accumulated AO from its raw estimate `current` (of `gbuffer`, seen through `projection`)
/// and, when there is one, the previous frame's accumulation and the camera's motion since.
pub fn accumulate(current: &AoImage, gbuffer: &GBuffer, projection: &Projection, params: &AoParams, previous: Option<(&Accumulated, &Motion)>) -> Accumulated {
    let (w, h, guard) = (current.width, current.height, params.guard_band_px);
    let n = (w * h) as usize;
    let mut out = Accumulated {
        width: w,
        height: h,
        values: Vec::with_capacity(n),
        depth: Vec::with_capacity(n),
        normal: Vec::with_capacity(n),
        count: Vec::with_capacity(n),
    };
    let frames = params.temporal_frames.max(1) as f32;
    for y in 0..h {
        for x in 0..w {
            let a = current.get(x, y);
            let depth = params.depth_precision.quantize(gbuffer.depth[gbuffer.index(x + guard, y + guard)]);
            let normal = filter_normal(gbuffer, x + guard, y + guard);
            out.depth.push(depth);
            out.normal.push(normal);
            if !is_geometry(depth) {
                out.values.push(a);
                out.count.push(0.0);
                continue;
            }
            let kept = previous.and_then(|(prev, motion)| reproject(projection, guard, x, y, depth, normal, motion, prev, params).map(|k| (prev, k)));
            match kept {
                Some((prev, k)) => {
                    let count = (prev.count[k] + 1.0).min(frames);
                    let history = prev.values[k];
                    out.values.push(history + (a - history) * f64::from(1.0 / count));
                    out.count.push(count);
                }
                None => {
                    out.values.push(a);
                    out.count.push(1.0);
                }
            }
        }
    }
    out
}
