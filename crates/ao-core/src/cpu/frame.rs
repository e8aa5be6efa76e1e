//! What every estimator's CPU twin reads ([`Frame`], the shader's estimate frame) and the pixel it
//! estimates ([`Pixel`]).

use crate::cpu::gbuffer::{view_position, GBuffer};
use crate::params::AoParams;
use crate::projection::Projection;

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
    pub(crate) pyramid: Vec<(u32, u32, Vec<f32>)>,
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
