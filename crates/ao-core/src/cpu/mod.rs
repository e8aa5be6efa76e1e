//! CPU reference of the estimators (Alchemy here, VO, HBAO and GTAO in `methods`) and the cross-bilateral
//! filter (both edge weights), in f64.
//!
//! The maths is `shaders/estimate*.wgsl` and `shaders/ao_filter.wgsl` restated: the same estimators
//! (Alchemy: McGuire et al. 2011, "Equation" slide), the same sample pattern ([`crate::pattern`]) and the same choice of
//! sample pixel. Only the pixel choice and the quantities it depends on (r_px, the LOD band) are computed in
//! f32, in the shader's order of operations, so that GPU and CPU read the same pixels and can be compared
//! pixel for pixel; everything summed is f64.

mod filter;
mod half_res;
pub mod input;
pub mod synthetic;
pub mod temporal;

pub use filter::{estimate_and_filter, filter, filter_accumulated, filter_isolated, filter_pass, filter_pass_with, filter_tap_weight, Axis};
pub use half_res::{half_gbuffer, half_params, half_projection, upsample};

use crate::pattern::pattern_table;
use crate::{is_geometry, AoError, AoParams, Projection};

/// A G-buffer on the CPU: linear depth (positive distance along -z; <= 0 or non-finite: no geometry) and
/// view-space normals, row-major, at the full (guard-banded) size.
#[derive(Clone, Debug)]
pub struct GBuffer {
    /// Width in pixels, guard band included.
    pub width: u32,
    /// Height in pixels, guard band included.
    pub height: u32,
    /// Linear depth per pixel, scene units, `width` x `height` values.
    pub depth: Vec<f32>,
    /// Stored as the GPU's `Rgba16Float` normal target holds them (each component rounded to binary16), so
    /// that both sides see the same normal.
    pub normal: Vec<[f32; 3]>,
}

impl GBuffer {
    /// Builds a G-buffer; normals are rounded to binary16 as the GPU's normal texture would store them.
    pub fn new(width: u32, height: u32, depth: Vec<f32>, normal: Vec<[f32; 3]>) -> Result<Self, AoError> {
        let count = width as usize * height as usize;
        if depth.len() != count || normal.len() != count {
            return Err(AoError::Size(format!("G-buffer of {width}x{height} needs {count} depths and normals, got {} and {}", depth.len(), normal.len())));
        }
        let normal = normal.into_iter().map(|n| n.map(|c| half::f16::from_f32(c).to_f32())).collect();
        Ok(Self { width, height, depth, normal })
    }

    fn index(&self, x: u32, y: u32) -> usize {
        y as usize * self.width as usize + x as usize
    }

    /// The AO image size for a guard band of `guard_band_px`.
    pub fn out_size(&self, guard_band_px: u32) -> Result<[u32; 2], AoError> {
        let w = self.width.checked_sub(2 * guard_band_px).filter(|w| *w > 0);
        let h = self.height.checked_sub(2 * guard_band_px).filter(|h| *h > 0);
        match (w, h) {
            (Some(w), Some(h)) => Ok([w, h]),
            _ => Err(AoError::Size(format!("a {}x{} G-buffer leaves no pixels inside a guard band of {guard_band_px} px", self.width, self.height))),
        }
    }
}

/// A single-channel AO image (1 = open, 0 = fully obscured), row-major.
#[derive(Clone, Debug, PartialEq)]
pub struct AoImage {
    /// Width in pixels (for an estimate: the G-buffer's less the guard band on each side).
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// A per pixel, `width` x `height` values.
    pub values: Vec<f64>,
}

impl AoImage {
    /// A at pixel (`x`, `y`), which must lie inside the image.
    pub fn get(&self, x: u32, y: u32) -> f64 {
        self.values[y as usize * self.width as usize + x as usize]
    }
}

pub(crate) fn view_position(projection: &Projection, x: i32, y: i32, depth: f64) -> [f64; 3] {
    projection.unproject([f64::from(x) + 0.5, f64::from(y) + 0.5], depth)
}

pub(crate) fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub(crate) fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

pub(crate) fn scale(a: [f64; 3], k: f64) -> [f64; 3] {
    a.map(|c| c * k)
}

pub(crate) fn normalize(a: [f64; 3]) -> [f64; 3] {
    scale(a, 1.0 / dot(a, a).sqrt())
}

pub(crate) fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

/// The depth pyramid `depth_mips` reads: levels 1 to `pattern::mip_levels` of the G-buffer's depth, each
/// texel one texel of the level below on SAO's rotated grid (clamped to the level below where a side is 1),
/// as `shaders/depth_mips.wgsl` builds them.
/// Returns (width, height, depths) per level, level 1 first.
pub fn depth_pyramid(gbuffer: &GBuffer) -> Vec<(u32, u32, Vec<f32>)> {
    let mut levels: Vec<(u32, u32, Vec<f32>)> = Vec::new();
    for _ in 0..crate::pattern::mip_levels(gbuffer.width, gbuffer.height) {
        let (sw, src): (u32, &[f32]) = match levels.last() {
            Some((w, _, d)) => (*w, d),
            None => (gbuffer.width, &gbuffer.depth),
        };
        let sh = src.len() as u32 / sw.max(1);
        let (w, h) = ((sw / 2).max(1), (sh / 2).max(1));
        let mut out = Vec::with_capacity((w * h) as usize);
        for y in 0..h {
            for x in 0..w {
                // Clamped where a side of 1 stays 1.
                let (px, py) = ((2 * x + ((y & 1) ^ 1)).min(sw - 1), (2 * y + ((x & 1) ^ 1)).min(sh - 1));
                out.push(src[(py * sw + px) as usize]);
            }
        }
        levels.push((w, h, out));
    }
    levels
}

/// What every estimator reads: the G-buffer, the projection, the parameters, the pattern table and (with
/// `depth_mips`) the depth pyramid. The shader's frame (`shaders/estimate.wgsl`) restated.
pub struct Frame<'a> {
    pub(crate) gbuffer: &'a GBuffer,
    pub(crate) projection: &'a Projection,
    pub(crate) params: &'a AoParams,
    pub(crate) table: Vec<[f32; 2]>,
    pyramid: Vec<(u32, u32, Vec<f32>)>,
    /// This frame's turn of the rotations and shift of the first steps (`pattern::frame_offsets`).
    pub(crate) offsets: (u32, u32),
}

/// One pixel an estimator works on: its place in the AO image and the G-buffer, its depth (as read), unit
/// normal, radius in pixels (clamped) and view-space position.
pub struct Pixel {
    /// Its place in the AO image, pixels.
    pub out: [u32; 2],
    /// Its place in the G-buffer: `out` plus the guard band, pixels.
    pub g: [u32; 2],
    /// Its linear depth at the depth precision, scene units.
    pub depth: f32,
    /// Its view-space normal, normalised.
    pub n: [f64; 3],
    /// The radius `r` projected at its depth, pixels, clamped to `max_radius_px` (computed in f32 as the
    /// shader does).
    pub radius_px: f32,
    /// Its view-space position (the point C at the pixel's centre), scene units.
    pub c: [f64; 3],
}

impl Frame<'_> {
    /// Whether G-buffer pixel `q` exists.
    pub fn inside(&self, q: [i32; 2]) -> bool {
        q[0] >= 0 && q[1] >= 0 && q[0] < self.gbuffer.width as i32 && q[1] < self.gbuffer.height as i32
    }

    /// The depth a sample at `q` (inside), `offset` pixels from the centre, reads (the shader's
    /// `sample_depth`: a pyramid level with `depth_mips` and a radius of 16 px or more).
    pub fn sample_depth(&self, q: [i32; 2], offset: [f32; 2], radius_px: f32) -> f32 {
        let precision = self.params.depth_precision;
        let levels = if radius_px >= 16.0 { self.pyramid.len() as u32 } else { 0 };
        let level = crate::pattern::mip_level(offset[0].abs().max(offset[1].abs()), levels);
        if level == 0 {
            return precision.quantize(self.gbuffer.depth[self.gbuffer.index(q[0] as u32, q[1] as u32)]);
        }
        let (w, h, depth) = &self.pyramid[level as usize - 1];
        let (tx, ty) = (((q[0] >> level) as u32).min(w - 1), ((q[1] >> level) as u32).min(h - 1));
        precision.quantize(depth[(ty * w + tx) as usize])
    }

    /// The view-space position of G-buffer pixel `q` at `depth`.
    pub fn view(&self, q: [i32; 2], depth: f32) -> [f64; 3] {
        view_position(self.projection, q[0], q[1], f64::from(depth))
    }

    /// The rotation table index of the pixel at `out` in the AO image, turned for this frame.
    pub fn rotation_index(&self, out: [u32; 2]) -> u32 {
        crate::pattern::rotation_index(out[0], out[1]).wrapping_add(self.offsets.0) & (crate::pattern::ROTATION_STEPS - 1)
    }

    /// The rotation (cos, sin) of the pixel at `out` in the AO image.
    pub fn rotation(&self, out: [u32; 2]) -> [f32; 2] {
        self.table[self.rotation_index(out) as usize]
    }

    /// The horizon methods' first-step offset of the pixel at `out`, shifted for this frame.
    pub fn step_jitter(&self, out: [u32; 2]) -> f32 {
        crate::pattern::step_jitter_shifted(out[0], out[1], self.offsets.1)
    }
}

/// The raw obscurance estimate for every pixel inside the guard band, by `params.method`.
pub fn estimate(gbuffer: &GBuffer, projection: &Projection, params: &AoParams) -> Result<AoImage, AoError> {
    estimate_frame(gbuffer, projection, params, 0)
}

/// `estimate` for frame `frame` of an accumulation: with `temporal = accumulate` the pattern is turned by
/// `pattern::frame_offsets(frame)`; otherwise, and at frame 0, it is the still frame's.
pub fn estimate_frame(gbuffer: &GBuffer, projection: &Projection, params: &AoParams, frame: u32) -> Result<AoImage, AoError> {
    params.validate()?;
    let [out_w, out_h] = gbuffer.out_size(params.guard_band_px)?;
    let pyramid = if params.depth_mips { depth_pyramid(gbuffer) } else { Vec::new() };
    let offsets = if params.temporal == crate::Temporal::Accumulate { crate::pattern::frame_offsets(frame, params.pattern_symmetry()) } else { (0, 0) };
    let frame = Frame { gbuffer, projection, params, table: pattern_table(), pyramid, offsets };
    let estimator = params.method.spec().cpu;
    let precision = params.depth_precision;
    let guard = params.guard_band_px;
    let radius_focal = params.radius * projection.focal_px[1];
    let mut values = Vec::with_capacity(out_w as usize * out_h as usize);
    for oy in 0..out_h {
        for ox in 0..out_w {
            let (gx, gy) = (ox + guard, oy + guard);
            let i = gbuffer.index(gx, gy);
            let depth = precision.quantize(gbuffer.depth[i]);
            let n = gbuffer.normal[i].map(f64::from);
            let n_len_sq = dot(n, n);
            if !(is_geometry(depth) && n_len_sq > 1e-12 && n_len_sq < 1e30) {
                values.push(1.0);
                continue;
            }
            let radius_px = if projection.orthographic { radius_focal } else { radius_focal * (1.0 / depth) }.min(params.max_radius_px);
            let pixel = Pixel {
                out: [ox, oy],
                g: [gx, gy],
                depth,
                n: n.map(|c| c / n_len_sq.sqrt()),
                radius_px,
                c: view_position(projection, gx as i32, gy as i32, f64::from(depth)),
            };
            values.push(estimator(&frame, &pixel));
        }
    }
    Ok(AoImage { width: out_w, height: out_h, values })
}
