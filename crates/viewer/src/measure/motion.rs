//! AO in motion, measured: the flicker between two frames (the change of the AO at the same surface
//! points: each pixel of the later frame carried into the earlier one by its depth and both cameras, with
//! ao-core's reprojection, pixels newly seen or showing another surface skipped, RMSE over the rest), and
//! what a frame needs for it.

use anyhow::Result;
use ao_core::cpu::temporal::{reproject, sample, Accumulated, Motion, SurfacePixel};
use ao_core::gpu::{read_texture_f32, read_texture_rgba};
use ao_core::{AoParams, Projection};

use crate::gpu::render::{FrameTargets, Renderer};
use crate::measure::truth as t;
use crate::model::camera::Camera;

/// One frame as the flicker measure reads it: the AO shown (filtered), each pixel's depth and unit
/// normal, and the camera.
#[derive(Clone, Debug)]
pub struct MotionFrame {
    pub ao: Vec<f32>,
    surface: Accumulated,
    projection: Projection,
    guard: u32,
    view_from_world: glam::Mat4,
}

impl MotionFrame {
    /// Reads the frame last rendered into `targets` with `camera` and `params`.
    pub fn read(renderer: &mut Renderer, targets: &FrameTargets, camera: &Camera, params: &AoParams) -> Result<Self> {
        let ao = t::read_filtered(renderer, targets, params)?;
        let (device, queue) = (&renderer.ctx.device, &renderer.ctx.queue);
        let depth = read_texture_f32(device, queue, &targets.linear_depth)?;
        let normals = read_texture_rgba(device, queue, &targets.normal)?;
        let (w, h, g) = (targets.width, targets.height, targets.guard_band_px);
        let full_w = w + 2 * g;
        let mut surface = Accumulated::with_capacity(w, h);
        for y in 0..h {
            for x in 0..w {
                let i = ((y + g) * full_w + x + g) as usize;
                let d = params.depth_precision.quantize(depth[i]);
                let v = glam::Vec3::from_slice(&normals[i][..3]).as_dvec3();
                let len = v.length();
                let normal = if len > 1e-6 && len.is_finite() { (v / len).to_array() } else { [0.0, 0.0, 1.0] };
                let geometry = ao_core::is_geometry(d) && len > 1e-6;
                surface.values.push(f64::from(ao[(y * w + x) as usize]));
                surface.depth.push(if geometry { d } else { 0.0 });
                surface.normal.push(normal);
                surface.count.push(if geometry { 1.0 } else { 0.0 });
            }
        }
        Ok(Self { ao, surface, projection: camera.projection(w, h, g), guard: g, view_from_world: camera.view_from_world() })
    }

    /// For every pixel of this frame, the pixels of `earlier` around the same surface point with their
    /// weights (`None` where none shows it: no geometry, newly seen, off the earlier image).
    pub fn matches(&self, earlier: &MotionFrame, params: &AoParams) -> Vec<Option<Vec<(usize, f64)>>> {
        let motion = Motion {
            previous_projection: earlier.projection,
            previous_from_current: (earlier.view_from_world * self.view_from_world.inverse()).to_cols_array_2d(),
        };
        let s = &self.surface;
        (0..s.height)
            .flat_map(|y| (0..s.width).map(move |x| (x, y)))
            .map(|(x, y)| {
                let i = (y * s.width + x) as usize;
                if s.count[i] <= 0.0 {
                    return None;
                }
                reproject(&self.projection, self.guard, SurfacePixel { x, y, depth: s.depth[i], normal: s.normal[i] }, &motion, &earlier.surface, params)
            })
            .collect()
    }
}

/// The flicker from `earlier` to `later`: RMSE of the change of the shown AO at the same surface points,
/// and how many pixels it is taken over. `params` gives the tolerances that decide "the same surface"
/// (`temporal_tolerance`, `temporal_normal_deg`), whatever `temporal` is.
pub fn flicker(earlier: &MotionFrame, later: &MotionFrame, params: &AoParams) -> (f64, usize) {
    let (mut sum, mut n) = (0.0, 0usize);
    for (i, taps) in later.matches(earlier, params).into_iter().enumerate() {
        if let Some(taps) = taps {
            let d = f64::from(later.ao[i]) - sample(&taps, |k| f64::from(earlier.ao[k]));
            sum += d * d;
            n += 1;
        }
    }
    (if n > 0 { (sum / n as f64).sqrt() } else { f64::NAN }, n)
}

/// RMSE of `a` against `b` over the pixels `frame` shows geometry at.
pub fn rmse_over_geometry(frame: &MotionFrame, a: &[f32], b: &[f32]) -> f64 {
    rmse_where(frame, a, b, |_| true)
}

/// `rmse_over_geometry` over the pixels `keep` takes (by index).
pub fn rmse_where(frame: &MotionFrame, a: &[f32], b: &[f32], keep: impl Fn(usize) -> bool) -> f64 {
    let (mut sum, mut n) = (0.0, 0usize);
    for (i, c) in frame.surface.count.iter().enumerate() {
        if *c > 0.0 && keep(i) {
            let d = f64::from(a[i]) - f64::from(b[i]);
            sum += d * d;
            n += 1;
        }
    }
    if n > 0 {
        (sum / n as f64).sqrt()
    } else {
        f64::NAN
    }
}

/// Frames of `standard_pan`.
pub const PAN_FRAMES: usize = 8;

/// The short standard path a setting is measured in motion over: `PAN_FRAMES` frames of an orthographic
/// pan along `camera`'s right axis by one pixel of an image `height` pixels tall a frame, as tall as
/// `camera`'s view at its target, so every surface point moves by exactly one pixel and the flicker
/// compares the same points.
pub fn standard_pan(camera: &Camera, height: u32) -> crate::model::path::CameraPath {
    let view_height = camera.view_height_at_target();
    let (eye, target) = (glam::Vec3::from(camera.eye), glam::Vec3::from(camera.target));
    let right = (target - eye).normalize_or_zero().cross(glam::Vec3::from(camera.up)).normalize_or_zero();
    let step = right * (view_height / height.max(1) as f32);
    let keys = [0.0f32, (PAN_FRAMES - 1) as f32].map(|k| Camera {
        eye: (eye + step * k).to_array(),
        target: (target + step * k).to_array(),
        ..camera.orthographic(view_height)
    });
    crate::model::path::CameraPath::through(&keys, (PAN_FRAMES - 1) as f64)
}

/// The flicker RMS over the frames of `path` (`flicker` between each pair of consecutive frames) with
/// `params`, rendered at `size` into targets of their own (an accumulation starts there from nothing).
pub fn path_flicker(
    renderer: &mut Renderer,
    scene: &crate::gpu::render::GpuScene,
    path: &crate::model::path::CameraPath,
    params: &AoParams,
    size: (u32, u32),
) -> Result<f64> {
    use crate::gpu::render::{Present, View, ViewSpec};
    let targets = FrameTargets::new(&renderer.ctx.device, size.0, size.1, params.guard_band_px);
    let mut last: Option<MotionFrame> = None;
    let mut squares = Vec::new();
    for k in 0..path.frame_count() {
        let camera = path.frame_camera(k);
        renderer.render(scene, &camera, params, &ViewSpec::single(View::Ao), &targets, Present::None)?;
        let frame = MotionFrame::read(renderer, &targets, &camera, params)?;
        if let Some(before) = &last {
            squares.push(flicker(before, &frame, params).0.powi(2));
        }
        last = Some(frame);
    }
    Ok((squares.iter().sum::<f64>() / squares.len().max(1) as f64).sqrt())
}
