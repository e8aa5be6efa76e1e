//! Accumulation over frames (`AoParams::temporal`), the f64 reference of `shaders/temporal.wgsl`: each pixel
//! of the current frame is carried into the previous frame by its depth and the two cameras, the previous
//! accumulated value is read where it lands, bilinearly from the four pixels around it that show the same
//! surface (their points within `temporal_tolerance` of the depth from the pixel's tangent plane, their
//! normals within `temporal_normal_deg`), and the current estimate is blended in with weight 1 / n, n the
//! history length (read the same way) plus one, capped at `temporal_frames`, at how many frames
//! `temporal_view_deg` spans at the view's turn, and at how many keep the bilinear fetches' blur within
//! `temporal_blur` (`history_cap`); the history is first clipped to the current estimate's 3 x 3 mean ±
//! `temporal_clip` standard deviations (`neighbourhood`), and kept only where the surroundings within
//! `temporal_reach` AO radii are where they were (`surroundings_kept`). Elsewhere (newly seen, off the previous image, no history, a history
//! that is not a number) the pixel starts again with the current value.

use std::f64::consts::FRAC_PI_4;

use crate::params::{AoParams, MAX_TEMPORAL_BLUR, MAX_TEMPORAL_CLIP};
use crate::projection::{is_geometry, Projection};

use crate::cpu::gbuffer::{filter_normal, AoImage, GBuffer};
use crate::cpu::vector::{dot, normalize, sub};

/// The accumulated AO of one frame at the AO size, with what the next frame's reprojection reads: each
/// pixel's depth (as the estimate read it) and unit normal, and its history length (0 where there is no
/// geometry).
#[derive(Clone, Debug, PartialEq)]
pub struct Accumulated {
    /// Width in pixels (the AO image's).
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Accumulated A per pixel, row-major, in [0, 1].
    pub values: Vec<f64>,
    /// Linear depth per pixel at the depth precision, scene units.
    pub depth: Vec<f32>,
    /// Unit view-space normal per pixel, as the filter takes it.
    pub normal: Vec<[f64; 3]>,
    /// History length per pixel, in frames: 1 where the pixel started again, at most `temporal_frames`, 0
    /// without geometry.
    pub count: Vec<f32>,
}

impl Accumulated {
    /// An empty accumulation of `width` x `height`, with room for every pixel.
    pub fn with_capacity(width: u32, height: u32) -> Self {
        let n = (width * height) as usize;
        Self { width, height, values: Vec::with_capacity(n), depth: Vec::with_capacity(n), normal: Vec::with_capacity(n), count: Vec::with_capacity(n) }
    }

    /// The accumulated values as an AO image (what the filter reads).
    pub fn image(&self) -> AoImage {
        AoImage { width: self.width, height: self.height, values: self.values.clone() }
    }
}

/// How the camera moved since the previous frame: the previous frame's projection (guard band included)
/// and the matrix from the current view space to the previous one (column-major, as `glam::Mat4`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motion {
    /// The previous frame's projection, for its full guard-banded G-buffer.
    pub previous_projection: Projection,
    /// Current view space to previous view space, as four columns.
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

/// An AO pixel of the current frame and the surface it shows there: its place in AO pixels, its linear
/// depth and its unit view-space normal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfacePixel {
    /// Column, AO pixels (the guard band not counted).
    pub x: u32,
    /// Row, AO pixels.
    pub y: u32,
    /// Linear depth.
    pub depth: f32,
    /// Unit view-space normal.
    pub normal: [f64; 3],
}

/// Where the surface at AO pixel `at` of the current frame was in the previous frame: the previous AO
/// pixels around the point's place there that show the same surface, with bilinear weights renormalised
/// over them (summing to 1), or `None` where none does (off the image, hidden, another surface). Bilinear, not the nearest pixel: a camera that moves by a fraction of a pixel a
/// frame would otherwise fetch the history from the same side every frame, and the history would drift
/// across the surface. Shared by the accumulation and the flicker measure.
pub fn reproject(
    projection: &Projection,
    guard: u32,
    at: SurfacePixel,
    motion: &Motion,
    previous: &Accumulated,
    params: &AoParams,
) -> Option<Vec<(usize, f64)>> {
    let place = previous_place(projection, guard, at, motion)?;
    taps_at(guard, at, place, motion, previous, params)
}

/// `reproject` from the place `previous_place` found for `at`.
fn taps_at(
    guard: u32,
    at: SurfacePixel,
    (seen, [fx, fy]): ([f64; 3], [f64; 2]),
    motion: &Motion,
    previous: &Accumulated,
    params: &AoParams,
) -> Option<Vec<(usize, f64)>> {
    let g = guard as i32;
    let n = motion.to_previous(at.normal, 0.0);
    let prev = &motion.previous_projection;
    let (x0, y0) = (fx.floor(), fy.floor());
    let (tx, ty) = (fx - x0, fy - y0);
    let tolerance = f64::from(params.temporal_tolerance) * -seen[2];
    let min_facing = f64::from(params.temporal_normal_deg.to_radians().cos());
    let mut taps = Vec::with_capacity(4);
    let mut total = 0.0;
    for (dx, dy, w) in [(0.0, 0.0, (1.0 - tx) * (1.0 - ty)), (1.0, 0.0, tx * (1.0 - ty)), (0.0, 1.0, (1.0 - tx) * ty), (1.0, 1.0, tx * ty)] {
        let (qx, qy) = (x0 + dx, y0 + dy);
        if !(w > 0.0 && qx >= 0.0 && qy >= 0.0 && qx < f64::from(previous.width) && qy < f64::from(previous.height)) {
            continue;
        }
        let k = qy as usize * previous.width as usize + qx as usize;
        let d = previous.depth[k];
        // A history that is not a number is none, as on the GPU (where it unpacks to a length that is not
        // above 0).
        if !is_geometry(d) || previous.count[k] <= 0.0 || !previous.values[k].is_finite() {
            continue;
        }
        let there = crate::cpu::gbuffer::view_position(prev, qx as i32 + g, qy as i32 + g, f64::from(d));
        if dot(n, sub(there, seen)).abs() <= tolerance && dot(n, previous.normal[k]) >= min_facing {
            taps.push((k, w));
            total += w;
        }
    }
    if total < MIN_WEIGHT {
        return None;
    }
    Some(taps.into_iter().map(|(k, w)| (k, w / total)).collect())
}

/// Where the surface point of AO pixel `at` lies in the previous frame: the point in the previous view, and
/// its place among the previous AO image's texels, in texels with their centres at whole numbers (so that
/// its fractional part is where between four texels a bilinear fetch reads it); `None` behind the previous
/// camera.
pub fn previous_place(projection: &Projection, guard: u32, at: SurfacePixel, motion: &Motion) -> Option<([f64; 3], [f64; 2])> {
    previous_place_by(projection, guard, at, motion, [0.0; 3])
}

/// `previous_place` for a surface that moved by `moved` (this frame's point minus the last one's, in this
/// frame's view space) since the previous frame.
fn previous_place_by(projection: &Projection, guard: u32, at: SurfacePixel, motion: &Motion, moved: [f64; 3]) -> Option<([f64; 3], [f64; 2])> {
    let g = guard as i32;
    let point = crate::cpu::gbuffer::view_position(projection, at.x as i32 + g, at.y as i32 + g, f64::from(at.depth));
    let seen = motion.to_previous(sub(point, moved), 1.0);
    let prev = &motion.previous_projection;
    if !prev.orthographic && seen[2] >= 0.0 {
        return None;
    }
    let [px, py] = prev.project(seen);
    Some((seen, [px - f64::from(g) - 0.5, py - f64::from(g) - 0.5]))
}

/// The variance, in texels², that one bilinear fetch at `place` (`previous_place`) adds to what it reads:
/// t (1 - t) per axis for the fractional part t. 0 on a texel, 0.5 halfway between four.
pub fn fetch_blur(place: [f64; 2]) -> f64 {
    place.iter().map(|c| c - c.floor()).map(|t| t * (1.0 - t)).sum()
}

/// How far the view of the surface at AO pixel (x, y) turned since the previous frame, degrees: the chord
/// between the unit view rays of the two frames (the angle to within 0.1% below 10 degrees, and cheaper
/// for the shader than an arc cosine).
pub fn view_turn_deg(projection: &Projection, guard: u32, x: u32, y: u32, depth: f32, motion: &Motion) -> f64 {
    view_turn_by(projection, guard, (x, y, depth), motion, [0.0; 3])
}

/// `view_turn_deg` for a surface that moved by `moved` since the previous frame (the ray before is to
/// where it was).
fn view_turn_by(projection: &Projection, guard: u32, (x, y, depth): (u32, u32, f32), motion: &Motion, moved: [f64; 3]) -> f64 {
    let g = guard as i32;
    let point = crate::cpu::gbuffer::view_position(projection, x as i32 + g, y as i32 + g, f64::from(depth));
    let ray = if projection.orthographic { motion.to_previous([0.0, 0.0, -1.0], 0.0) } else { motion.to_previous(point, 0.0) };
    let before = if motion.previous_projection.orthographic { [0.0, 0.0, -1.0] } else { motion.to_previous(sub(point, moved), 1.0) };
    let (ray, before) = (normalize(ray), normalize(before));
    dot(sub(ray, before), sub(ray, before)).sqrt().to_degrees()
}

/// The longest history a pixel whose view turned `turned_deg` since the last frame keeps: as many frames
/// as `temporal_view_deg` spans at that turn, at least 1 and at most `temporal_frames`; with
/// `temporal_view_deg` at 180 or more the turn caps nothing.
///
/// And where each frame's fetch falls between texels (`blur`, `fetch_blur`), the history is at most
/// `temporal_blur / blur` frames long: a history of n frames, each fetched again, is blurred by about n
/// times one fetch's variance, so this keeps it within `temporal_blur` texels² (a fetch on the texel
/// caps nothing; `temporal_blur` at its largest caps nothing either).
pub fn history_cap(params: &AoParams, turned_deg: f64, blur: f64) -> f32 {
    let frames = f64::from(params.temporal_frames.max(1));
    let by_turn = if params.temporal_view_deg >= 180.0 { frames } else { f64::from(params.temporal_view_deg) / turned_deg.max(1e-6) };
    let by_blur = if params.temporal_blur >= MAX_TEMPORAL_BLUR { frames } else { f64::from(params.temporal_blur) / blur.max(1e-9) };
    by_turn.min(by_blur).clamp(1.0, frames).floor() as f32
}

/// Below this share of the bilinear weight on the same surface, the history is not kept (a sliver of
/// surface at the edge of what the previous frame saw).
pub const MIN_WEIGHT: f64 = 0.05;

/// `values` read at `taps` (weights summing to 1).
pub fn sample(taps: &[(usize, f64)], values: impl Fn(usize) -> f64) -> f64 {
    taps.iter().map(|(k, w)| w * values(*k)).sum()
}

/// What the surroundings test reads of the current frame at an AO pixel: its depth (as the estimate read
/// it), its unit view-space normal, and how far its surface moved since the last frame (this frame's
/// point minus the last one's, in this frame's view space; 0 where only the camera moved).
pub struct Around<'a> {
    /// Linear depth at an AO pixel (x, y).
    pub depth: &'a dyn Fn(u32, u32) -> f32,
    /// Unit view-space normal there.
    pub normal: &'a dyn Fn(u32, u32) -> [f64; 3],
    /// How far its surface moved since the last frame.
    pub moved: &'a dyn Fn(u32, u32) -> [f64; 3],
}

/// Whether what surrounds AO pixel (x, y) at linear depth `depth` is where it was: at eight points
/// `temporal_reach` AO radii (clamped as the estimate clamps them) around it and eight at half that between
/// them, the surface seen now (`around`) carried into the previous view, each by its own motion, lies on
/// the surface the previous frame shows at its nearest texel there, within `temporal_tolerance` of its
/// depth along the normal, and moved as the pixel did (within `temporal_tolerance` of the AO radius). Points off
/// either image, behind the previous camera, or on the sky now are not counted; one that was sky, or
/// another surface, fails.
pub fn surroundings_kept(
    projection: &Projection,
    params: &AoParams,
    (x, y, depth): (u32, u32, f32),
    around: &Around<'_>,
    motion: &Motion,
    previous: &Accumulated,
) -> bool {
    let g = params.guard_band_px as i32;
    let radius_focal = f64::from(params.radius * projection.focal_px[1]);
    let radius_px = if projection.orthographic { radius_focal } else { radius_focal / f64::from(depth) }.min(f64::from(params.max_radius_px));
    let reach = f64::from(params.temporal_reach) * radius_px;
    let prev = &motion.previous_projection;
    let own = (around.moved)(x, y);
    for k in 0..16 {
        // Eight points at the reach and eight between them at half of it.
        let (angle, at) = if k < 8 { (f64::from(k) * FRAC_PI_4, reach) } else { (f64::from(k) * FRAC_PI_4 + FRAC_PI_4 / 2.0, 0.5 * reach) };
        let (qx, qy) = (i64::from(x) + (angle.cos() * at).round() as i64, i64::from(y) + (angle.sin() * at).round() as i64);
        if qx < 0 || qy < 0 || qx >= i64::from(previous.width) || qy >= i64::from(previous.height) {
            continue;
        }
        let (qx, qy) = (qx as u32, qy as u32);
        let d = (around.depth)(qx, qy);
        if !is_geometry(d) {
            continue;
        }
        let moved = (around.moved)(qx, qy);
        let apart = sub(moved, own);
        if dot(apart, apart).sqrt() > f64::from(params.temporal_tolerance) * f64::from(params.radius) {
            return false;
        }
        let point = crate::cpu::gbuffer::view_position(projection, qx as i32 + g, qy as i32 + g, f64::from(d));
        let seen = motion.to_previous(sub(point, moved), 1.0);
        if !prev.orthographic && seen[2] >= 0.0 {
            continue;
        }
        let [px, py] = prev.project(seen);
        let (rx, ry) = (px.floor() - f64::from(g), py.floor() - f64::from(g));
        if rx < 0.0 || ry < 0.0 || rx >= f64::from(previous.width) || ry >= f64::from(previous.height) {
            continue;
        }
        let i = ry as usize * previous.width as usize + rx as usize;
        let h = previous.depth[i];
        if !is_geometry(h) {
            return false;
        }
        let n = motion.to_previous((around.normal)(qx, qy), 0.0);
        let there = crate::cpu::gbuffer::view_position(prev, rx as i32 + g, ry as i32 + g, f64::from(h));
        // (A distance that is not a number fails, as the shader's negated test does.)
        let off = dot(n, sub(there, seen)).abs();
        if off.is_nan() || off > f64::from(params.temporal_tolerance) * -seen[2] {
            return false;
        }
    }
    true
}

/// The mean and standard deviation of `current` over the 3 x 3 pixels around (x, y) that hold geometry
/// (`depth_at` gives each pixel's depth).
pub fn neighbourhood(current: &AoImage, x: u32, y: u32, depth_at: impl Fn(u32, u32) -> f32) -> (f64, f64) {
    let (mut sum, mut squares, mut n) = (0.0, 0.0, 0.0);
    for qy in y.saturating_sub(1)..=(y + 1).min(current.height - 1) {
        for qx in x.saturating_sub(1)..=(x + 1).min(current.width - 1) {
            if is_geometry(depth_at(qx, qy)) {
                let a = current.get(qx, qy);
                (sum, squares, n) = (sum + a, squares + a * a, n + 1.0);
            }
        }
    }
    let mean = sum / n;
    (mean, (squares / n - mean * mean).max(0.0).sqrt())
}

/// This frame's accumulated AO from its raw estimate `current` (of `gbuffer`, seen through `projection`)
/// and, when there is one, the previous frame's accumulation and the camera's motion since.
pub fn accumulate(current: &AoImage, gbuffer: &GBuffer, projection: &Projection, params: &AoParams, previous: Option<(&Accumulated, &Motion)>) -> Accumulated {
    accumulate_moving(current, gbuffer, projection, params, previous, None)
}

/// `accumulate` where the scene's surfaces moved too: `moved` holds, per G-buffer pixel (guard band
/// included, `gbuffer`'s layout), this frame's point minus the last one's in this frame's view space, as
/// `gpu::Moves::surfaces` does. Each pixel's surface is carried back by its own motion before the camera's.
pub fn accumulate_moving(
    current: &AoImage,
    gbuffer: &GBuffer,
    projection: &Projection,
    params: &AoParams,
    previous: Option<(&Accumulated, &Motion)>,
    moved: Option<&[[f32; 3]]>,
) -> Accumulated {
    let (w, h, guard) = (current.width, current.height, params.guard_band_px);
    // The G-buffer pixel under an AO pixel's centre, at the ratio of their sizes (as the shader reads it).
    let moved_at = |x: u32, y: u32| -> [f64; 3] {
        let Some(m) = moved else { return [0.0; 3] };
        let at = |c: u32, n: u32, full: u32| ((f64::from(c) + f64::from(guard) + 0.5) * f64::from(full) / f64::from(n + 2 * guard)).floor() as usize;
        let (gx, gy) = (at(x, w, gbuffer.width), at(y, h, gbuffer.height));
        m.get(gy * gbuffer.width as usize + gx).map_or([0.0; 3], |v| v.map(f64::from))
    };
    let mut out = Accumulated::with_capacity(w, h);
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
            let at = SurfacePixel { x, y, depth, normal };
            let depth_at = |qx: u32, qy: u32| params.depth_precision.quantize(gbuffer.depth[gbuffer.index(qx + guard, qy + guard)]);
            let own = moved_at(x, y);
            let kept = previous.and_then(|(prev, motion)| {
                let place = previous_place_by(projection, guard, at, motion, own)?;
                let taps = taps_at(guard, at, place, motion, prev, params)?;
                let normal_at = |qx: u32, qy: u32| filter_normal(gbuffer, qx + guard, qy + guard);
                let around = Around { depth: &depth_at, normal: &normal_at, moved: &moved_at };
                let unchanged = params.temporal_reach <= 0.0 || surroundings_kept(projection, params, (x, y, depth), &around, motion, prev);
                unchanged.then(|| (prev, motion, taps, fetch_blur(place.1)))
            });
            match kept {
                Some((prev, motion, taps, blur)) => {
                    let longest = history_cap(params, view_turn_by(projection, guard, (x, y, depth), motion, own), blur);
                    // Whole frames, as the shader packs them beside A.
                    let count = ((sample(&taps, |k| f64::from(prev.count[k])) as f32 + 0.5).floor() + 1.0).min(longest);
                    let mut history = sample(&taps, |k| prev.values[k]);
                    if params.temporal_clip < MAX_TEMPORAL_CLIP {
                        let (mean, sd) = neighbourhood(current, x, y, depth_at);
                        let band = f64::from(params.temporal_clip) * sd;
                        // As WGSL's clamp: max, then min (a NaN bound leaves the history, not a panic).
                        history = history.max(mean - band).min(mean + band);
                    }
                    // Clamped as the shader clamps: a weight of 1/n rounded up could carry 1 just past 1.
                    out.values.push((history + (a - history) * f64::from(1.0 / count)).clamp(0.0, 1.0));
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
