//! The CPU twin of the cross-bilateral reconstruction (`shaders/ao_filter.wgsl`, with `filter_edge` in
//! `shaders/common.wgsl`), both edge weights, and of the whole estimate-and-filter sequence.

use crate::cpu::estimate::estimate;
use crate::cpu::gbuffer::{filter_normal, view_position, AoImage, GBuffer};
use crate::cpu::half_res::{half_gbuffer, half_params, half_projection, upsample};
use crate::cpu::temporal;
use crate::cpu::vector::{dot, sub};
use crate::error::AoError;
use crate::params::{AoParams, FilterEdges};
use crate::projection::{is_geometry, Projection};

/// Which way a 1-D filter pass runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Axis {
    /// Along a row: taps at (x + j, y), the first of the two passes.
    Horizontal,
    /// Along a column: taps at (x, y + j), the second pass.
    Vertical,
}

/// The spatial (Gaussian) weight of the tap `j` pixels from the centre.
pub fn filter_tap_weight(j: i32, params: &AoParams) -> f64 {
    let sigma = f64::from(params.filter_sigma_px());
    (-f64::from(j * j) / (2.0 * sigma * sigma)).exp()
}

/// What the filter's edge weight reads of a G-buffer (`filter_edge` in `shaders/common.wgsl`): each AO
/// pixel's depth at the depth precision, its normal and its view-space point, and the weight between a
/// centre and a tap under `params.filter_edges`. Shared by the filter and `filter_isolated`.
struct EdgeFrame<'a> {
    gbuffer: &'a GBuffer,
    projection: &'a Projection,
    params: &'a AoParams,
    inv_reach: f64,
}

/// A filter centre: its depth, normal and point, and one pixel's size across the view over its depth along
/// the pass's axis.
struct EdgeCentre {
    depth: f64,
    normal: [f64; 3],
    point: [f64; 3],
    pixel_over_depth: f64,
}

impl<'a> EdgeFrame<'a> {
    fn new(gbuffer: &'a GBuffer, projection: &'a Projection, params: &'a AoParams) -> Self {
        Self { gbuffer, projection, params, inv_reach: f64::from(params.inv_filter_reach()) }
    }

    fn depth(&self, x: i32, y: i32) -> f32 {
        let guard = self.params.guard_band_px;
        self.params.depth_precision.quantize(self.gbuffer.depth[self.gbuffer.index(x as u32 + guard, y as u32 + guard)])
    }

    fn normal(&self, x: i32, y: i32) -> [f64; 3] {
        let guard = self.params.guard_band_px;
        filter_normal(self.gbuffer, x as u32 + guard, y as u32 + guard)
    }

    fn point(&self, x: i32, y: i32, depth: f64) -> [f64; 3] {
        let guard = self.params.guard_band_px as i32;
        view_position(self.projection, x + guard, y + guard, depth)
    }

    /// The centre at AO pixel (x, y) for a pass along `axis`; `None` where it shows no geometry.
    fn centre(&self, x: i32, y: i32, axis: Axis) -> Option<EdgeCentre> {
        let depth = self.depth(x, y);
        if !is_geometry(depth) {
            return None;
        }
        let depth = f64::from(depth);
        let focal = f64::from(match axis {
            Axis::Horizontal => self.projection.focal_px[0],
            Axis::Vertical => self.projection.focal_px[1],
        });
        // In perspective 1 / focal at any depth; in an orthographic view 1 / (focal · depth).
        let pixel_over_depth = if self.projection.orthographic { 1.0 / (focal * depth) } else { 1.0 / focal };
        Some(EdgeCentre { depth, normal: self.normal(x, y), point: self.point(x, y, depth), pixel_over_depth })
    }

    /// The edge weight of the tap at AO pixel (tx, ty), `j` pixels from centre `c`; `None` where the tap
    /// shows no geometry.
    fn weight(&self, c: &EdgeCentre, tx: i32, ty: i32, j: i32) -> Option<f64> {
        let tap = self.depth(tx, ty);
        if !is_geometry(tap) {
            return None;
        }
        let tap = f64::from(tap);
        let params = self.params;
        Some(match params.filter_edges {
            FilterEdges::Surface => {
                // The tap's offset from the centre over the centre's depth.
                let t = self.point(tx, ty, tap);
                let offset = sub(t, c.point).map(|d| d / c.depth);
                // As the shader: a ratio that overflowed (or is 0 · inf) gives weight 0.
                let plane_ratio = f64::from(params.filter_plane_sharpness) * dot(c.normal, offset).abs() / (f64::from(j.abs().max(1)) * c.pixel_over_depth);
                let plane = if plane_ratio <= 1e30 { (1.0 - plane_ratio).max(0.0) } else { 0.0 };
                let normal = (1.0 - f64::from(params.filter_normal_sharpness) * (1.0 - dot(c.normal, self.normal(tx, ty)))).max(0.0);
                let reach = dot(offset, offset).sqrt() * (c.depth * self.inv_reach);
                let near = if reach <= 1e30 { (1.0 - reach).max(0.0) } else { 0.0 };
                plane * normal * near
            }
            FilterEdges::Depth => (1.0 - f64::from(params.filter_depth_sharpness) * (tap - c.depth).abs() / c.depth).max(0.0),
        })
    }
}

/// One 1-D pass of the cross-bilateral filter over `ao` (the AO image inside the guard band), with the edge
/// weight `params.filter_edges` names.
pub fn filter_pass(ao: &AoImage, gbuffer: &GBuffer, projection: &Projection, params: &AoParams, axis: Axis) -> AoImage {
    filter_pass_with(ao, gbuffer, projection, params, axis, None)
}

/// `filter_pass` after an accumulation with history lengths `count` (row-major over the AO image): the
/// centre weighs 1 + `temporal_sharpen` · (n − 1) (the shader's `TEMPORAL`).
pub fn filter_pass_with(ao: &AoImage, gbuffer: &GBuffer, projection: &Projection, params: &AoParams, axis: Axis, count: Option<&[f32]>) -> AoImage {
    let radius = params.filter_radius() as i32;
    let edges = EdgeFrame::new(gbuffer, projection, params);
    let (dx, dy) = match axis {
        Axis::Horizontal => (1, 0),
        Axis::Vertical => (0, 1),
    };
    let mut values = Vec::with_capacity(ao.values.len());
    for y in 0..ao.height as i32 {
        for x in 0..ao.width as i32 {
            let Some(centre) = edges.centre(x, y, axis) else {
                values.push(1.0);
                continue;
            };
            let (mut sum, mut weight_sum) = (0.0, 0.0);
            // The shader's f32 centre weight.
            let centre_weight = count.map_or(1.0, |c| 1.0 + params.temporal_sharpen * (c[(y * ao.width as i32 + x) as usize] - 1.0).max(0.0));
            for j in -radius..=radius {
                let (tx, ty) = (x + dx * j, y + dy * j);
                if tx < 0 || ty < 0 || tx >= ao.width as i32 || ty >= ao.height as i32 {
                    continue;
                }
                let Some(edge) = edges.weight(&centre, tx, ty, j) else { continue };
                let w = if j == 0 { f64::from(centre_weight) } else { filter_tap_weight(j, params) * edge };
                sum += w * ao.get(tx as u32, ty as u32);
                weight_sum += w;
            }
            values.push(sum / weight_sum);
        }
    }
    AoImage { width: ao.width, height: ao.height, values }
}

/// Where the filter keeps none of a pixel's four nearest neighbours (each one's edge weight is 0, or it
/// shows no geometry), so it cannot lower that pixel's noise: the health view's orange mark. Row-major over
/// the AO image of `width` x `height`; false where the pixel itself shows no geometry. With
/// `half_resolution`, pass the half-size G-buffer, projection and parameters, where the filter runs.
pub fn filter_isolated(gbuffer: &GBuffer, projection: &Projection, params: &AoParams, width: u32, height: u32) -> Vec<bool> {
    let edges = EdgeFrame::new(gbuffer, projection, params);
    let (w, h) = (width as i32, height as i32);
    let mut out = Vec::with_capacity((width * height) as usize);
    for y in 0..h {
        for x in 0..w {
            let kept =
                [(Axis::Horizontal, 1, 0), (Axis::Horizontal, -1, 0), (Axis::Vertical, 0, 1), (Axis::Vertical, 0, -1)].into_iter().any(|(axis, dx, dy)| {
                    let (tx, ty) = (x + dx, y + dy);
                    let inside = tx >= 0 && ty >= 0 && tx < w && ty < h;
                    inside && edges.centre(x, y, axis).is_some_and(|c| edges.weight(&c, tx, ty, dx + dy).is_some_and(|e| e > 0.0))
                });
            out.push(!kept && is_geometry(edges.depth(x, y)));
        }
    }
    out
}

/// Both passes as the GPU records them: (raw, filtered) at the AO size. With `half_resolution` they run on
/// `half_gbuffer` and each result is brought to full size by `upsample`.
pub fn estimate_and_filter(gbuffer: &GBuffer, projection: &Projection, params: &AoParams) -> Result<(AoImage, AoImage), AoError> {
    if params.half_resolution && params.samples > 0 {
        let half = half_gbuffer(gbuffer, params.guard_band_px)?;
        let (hp, hparams) = (half_projection(projection, params.guard_band_px), half_params(params));
        let raw = estimate(&half, &hp, &hparams)?;
        let filtered = filter(&raw, &half, &hp, &hparams);
        return Ok((upsample(&raw, &half, gbuffer, params)?, upsample(&filtered, &half, gbuffer, params)?));
    }
    let raw = estimate(gbuffer, projection, params)?;
    let filtered = filter(&raw, gbuffer, projection, params);
    Ok((raw, filtered))
}

/// The full reconstruction: horizontal then vertical pass; a width of 1 returns the input unchanged.
pub fn filter(ao: &AoImage, gbuffer: &GBuffer, projection: &Projection, params: &AoParams) -> AoImage {
    if params.filter_radius() == 0 {
        return ao.clone();
    }
    let h = filter_pass(ao, gbuffer, projection, params, Axis::Horizontal);
    filter_pass(&h, gbuffer, projection, params, Axis::Vertical)
}

/// The reconstruction of an accumulation (`temporal::accumulate`'s result), as the GPU filter runs after
/// it: the centre weighs by the history length (`temporal_sharpen`; 0 filters as `filter`).
pub fn filter_accumulated(acc: &temporal::Accumulated, gbuffer: &GBuffer, projection: &Projection, params: &AoParams) -> AoImage {
    let ao = acc.image();
    if params.filter_radius() == 0 {
        return ao;
    }
    let count = (params.temporal == crate::params::Temporal::Accumulate && params.temporal_sharpen > 0.0).then_some(acc.count.as_slice());
    let h = filter_pass_with(&ao, gbuffer, projection, params, Axis::Horizontal, count);
    filter_pass_with(&h, gbuffer, projection, params, Axis::Vertical, count)
}
