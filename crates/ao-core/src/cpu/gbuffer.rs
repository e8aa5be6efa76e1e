//! The CPU's G-buffer and AO image, and the two reads every pass makes of a G-buffer pixel: its view-space
//! point and its unit normal.

use crate::cpu::vector::dot;
use crate::error::AoError;
use crate::projection::Projection;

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

    /// The row-major index of pixel (`x`, `y`).
    pub(crate) fn index(&self, x: u32, y: u32) -> usize {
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

/// The view-space point at linear depth `depth` through the centre of G-buffer pixel (`x`, `y`).
pub(crate) fn view_position(projection: &Projection, x: i32, y: i32, depth: f64) -> [f64; 3] {
    projection.unproject([f64::from(x) + 0.5, f64::from(y) + 0.5], depth)
}

/// The unit normal the filter uses at a G-buffer pixel: the normalised normal, sign of z included (the GPU
/// stores it octahedrally, `encode_normal` in `shaders/common.wgsl`), or the normal facing the camera where it is
/// zero or not finite.
pub(crate) fn filter_normal(gbuffer: &GBuffer, x: u32, y: u32) -> [f64; 3] {
    let n = gbuffer.normal[gbuffer.index(x, y)].map(f64::from);
    let len_sq = dot(n, n);
    if len_sq > 1e-12 && len_sq < 1e30 {
        n.map(|c| c / len_sq.sqrt())
    } else {
        [0.0, 0.0, 1.0]
    }
}
