//! The CPU twin of `half_resolution` (`shaders/half_res.wgsl`): the half-size G-buffer, its projection and
//! parameters, and the upsample back to full size.

use crate::cpu::gbuffer::{filter_normal, AoImage, GBuffer};
use crate::cpu::vector::dot;
use crate::error::AoError;
use crate::params::AoParams;
use crate::projection::{is_geometry, Projection};

/// The half-size G-buffer `half_resolution` estimates on, for a full one with a guard band of `guard`:
/// its AO image is ceil(w / 2) x ceil(h / 2) with a guard band of guard / 2, and each of its pixels is the
/// full pixel at twice its place in the AO image (`shaders/half_res.wgsl`, `downsample`).
pub fn half_gbuffer(gbuffer: &GBuffer, guard: u32) -> Result<GBuffer, AoError> {
    let [w, h] = gbuffer.out_size(guard)?;
    let half_guard = guard / 2;
    let (hw, hh) = (w.div_ceil(2) + 2 * half_guard, h.div_ceil(2) + 2 * half_guard);
    let mut depth = Vec::with_capacity((hw * hh) as usize);
    let mut normal = Vec::with_capacity((hw * hh) as usize);
    for y in 0..hh {
        for x in 0..hw {
            let at = |c: u32, size: u32| (2 * (i64::from(c) - i64::from(half_guard)) + i64::from(guard)).clamp(0, i64::from(size) - 1) as u32;
            let i = gbuffer.index(at(x, gbuffer.width), at(y, gbuffer.height));
            depth.push(gbuffer.depth[i]);
            normal.push(gbuffer.normal[i]);
        }
    }
    GBuffer::new(hw, hh, depth, normal)
}

/// The projection of `half_gbuffer`'s image: half the focal length, and the principal point moved with the
/// pixels (half pixel h stands for full pixel 2 (h - guard / 2) + guard).
pub fn half_projection(projection: &Projection, guard: u32) -> Projection {
    let shift = 0.5 + 2.0 * (guard / 2) as f32 - guard as f32;
    Projection {
        focal_px: projection.focal_px.map(|f| 0.5 * f),
        center_px: projection.center_px.map(|c| 0.5 * (c + shift)),
        orthographic: projection.orthographic,
    }
}

/// The AO parameters of the half-size passes: the guard band and the radius clamp in half pixels.
pub fn half_params(params: &AoParams) -> AoParams {
    AoParams { guard_band_px: params.guard_band_px / 2, max_radius_px: (0.5 * params.max_radius_px).max(1.0), half_resolution: false, ..*params }
}

/// A half-size AO image brought to the full G-buffer's AO size: each pixel averages the four nearest half
/// texels, weighted by distance (a tent 1.5 texels wide), depth (0 at a relative step of 1/10) and normal
/// (cos⁴), and takes the texel nearest in depth where none weighs anything (`shaders/half_res.wgsl`,
/// `upsample`).
pub fn upsample(half: &AoImage, half_gbuffer: &GBuffer, gbuffer: &GBuffer, params: &AoParams) -> Result<AoImage, AoError> {
    let guard = params.guard_band_px;
    let [w, h] = gbuffer.out_size(guard)?;
    let half_guard = guard / 2;
    let mut values = Vec::with_capacity((w * h) as usize);
    for y in 0..h {
        for x in 0..w {
            let i = gbuffer.index(x + guard, y + guard);
            let d = gbuffer.depth[i];
            if !is_geometry(d) {
                values.push(1.0);
                continue;
            }
            let n0 = filter_normal(gbuffer, x + guard, y + guard);
            let (bx, by) = (x / 2, y / 2);
            let (cx, cy) = (f64::from(x) * 0.5, f64::from(y) * 0.5);
            let (mut sum, mut weight_sum, mut nearest) = (0.0, 0.0, (f64::INFINITY, 1.0));
            for k in 0..4u32 {
                let (tx, ty) = ((bx + (k & 1)).min(half.width - 1), (by + (k >> 1)).min(half.height - 1));
                // The depth the half texel carries: what the estimate read (rounded with 16-bit depth).
                let td = params.depth_precision.quantize(half_gbuffer.depth[half_gbuffer.index(tx + half_guard, ty + half_guard)]);
                if !is_geometry(td) {
                    continue;
                }
                let spatial = (1.5 - (f64::from(tx) - cx).abs()) * (1.5 - (f64::from(ty) - cy).abs());
                let step = (f64::from(td) - f64::from(d)).abs() / f64::from(d);
                let nt = filter_normal(half_gbuffer, tx + half_guard, ty + half_guard);
                let facing = dot(nt, n0).max(0.0);
                let weight = spatial * (1.0 - 10.0 * step).max(0.0) * facing.powi(4);
                let a = half.get(tx, ty);
                sum += weight * a;
                weight_sum += weight;
                if step < nearest.0 {
                    nearest = (step, a);
                }
            }
            values.push(if weight_sum > 1e-4 { sum / weight_sum } else { nearest.1 });
        }
    }
    Ok(AoImage { width: w, height: h, values })
}
