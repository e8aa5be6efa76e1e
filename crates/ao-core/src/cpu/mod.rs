//! CPU reference of the estimators (Alchemy here, VO, HBAO and GTAO in `methods`) and the cross-bilateral
//! filter (both edge weights), in f64.
//!
//! The maths is `shaders/estimate*.wgsl` and `shaders/ao_filter.wgsl` restated: the same estimators
//! (Alchemy: McGuire et al. 2011, "Equation" slide), the same sample pattern ([`crate::pattern`]) and the same choice of
//! sample pixel. Only the pixel choice and the quantities it depends on (r_px, the LOD band) are computed in
//! f32, in the shader's order of operations, so that GPU and CPU read the same pixels and can be compared
//! pixel for pixel; everything summed is f64.

mod methods;
pub mod temporal;

use crate::pattern::pattern_table;
use crate::{is_geometry, AoError, AoParams, FilterEdges, Method, Projection};

/// A G-buffer on the CPU: linear depth (positive distance along -z; <= 0 or non-finite: no geometry) and
/// view-space normals, row-major, at the full (guard-banded) size.
#[derive(Clone, Debug)]
pub struct GBuffer {
    pub width: u32,
    pub height: u32,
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
    pub width: u32,
    pub height: u32,
    pub values: Vec<f64>,
}

impl AoImage {
    pub fn get(&self, x: u32, y: u32) -> f64 {
        self.values[y as usize * self.width as usize + x as usize]
    }
}

fn view_position(projection: &Projection, x: i32, y: i32, depth: f64) -> [f64; 3] {
    projection.unproject([f64::from(x) + 0.5, f64::from(y) + 0.5], depth)
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn scale(a: [f64; 3], k: f64) -> [f64; 3] {
    a.map(|c| c * k)
}

fn normalize(a: [f64; 3]) -> [f64; 3] {
    scale(a, 1.0 / dot(a, a).sqrt())
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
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

/// What every estimator reads: the G-buffer, the projection, the parameters, the pattern table and (with
/// `depth_mips`) the depth pyramid. The shader's frame (`shaders/estimate.wgsl`) restated.
pub(crate) struct Frame<'a> {
    pub gbuffer: &'a GBuffer,
    pub projection: &'a Projection,
    pub params: &'a AoParams,
    pub table: Vec<[f32; 2]>,
    pyramid: Vec<(u32, u32, Vec<f32>)>,
    /// This frame's turn of the rotations and shift of the first steps (`pattern::frame_offsets`).
    pub offsets: (u32, u32),
}

/// One pixel an estimator works on: its place in the AO image and the G-buffer, its depth (as read), unit
/// normal, radius in pixels (clamped) and view-space position.
pub(crate) struct Pixel {
    pub out: [u32; 2],
    pub g: [u32; 2],
    pub depth: f32,
    pub n: [f64; 3],
    pub radius_px: f32,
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
    let estimator: fn(&Frame, &Pixel) -> f64 = match params.method {
        Method::Alchemy => alchemy,
        Method::Vo => methods::vo,
        Method::Hbao => methods::hbao,
        Method::Gtao => methods::gtao,
    };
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

/// Alchemy AO at one pixel (`shaders/estimate_alchemy.wgsl`).
fn alchemy(frame: &Frame, p: &Pixel) -> f64 {
    let params = frame.params;
    let samples = params.samples_at_depth(p.depth);
    if samples == 0 {
        return 1.0;
    }
    let radius_sq = f64::from(params.radius) * f64::from(params.radius);
    let bias_depth = f64::from(params.bias) * f64::from(p.depth);
    let mut sum = 0.0;
    let mut outside = 0;
    for s in 0..samples {
        let (q, offset) = crate::pattern::sample_turned(&frame.table, frame.rotation_index(p.out), p.g, p.radius_px, samples, s);
        if !frame.inside(q) {
            outside += 1;
            continue;
        }
        let q_depth = frame.sample_depth(q, offset, p.radius_px);
        if !is_geometry(q_depth) {
            continue;
        }
        let q = frame.view(q, q_depth);
        let v = sub(q, p.c);
        let vv = dot(v, v);
        if vv > radius_sq {
            continue;
        }
        sum += (dot(v, p.n) - bias_depth).max(0.0) / (vv + f64::from(params.epsilon));
    }
    let counted = if params.border_renormalize { samples - outside } else { samples };
    if counted == 0 {
        return 1.0;
    }
    let open = (1.0 - 2.0 * f64::from(params.sigma) / f64::from(counted) * sum).max(0.0);
    open.powf(f64::from(params.contrast))
}

/// Which way a 1-D filter pass runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Axis {
    Horizontal,
    Vertical,
}

/// The spatial (Gaussian) weight of the tap `j` pixels from the centre.
pub fn filter_tap_weight(j: i32, params: &AoParams) -> f64 {
    let sigma = f64::from(params.filter_sigma_px());
    (-f64::from(j * j) / (2.0 * sigma * sigma)).exp()
}

/// The unit normal the filter uses at a G-buffer pixel: the normalised normal, sign of z included (the GPU
/// stores it octahedrally, `encode_normal` in `shaders/common.wgsl`), or the normal facing the camera where it is
/// zero or not finite.
fn filter_normal(gbuffer: &GBuffer, x: u32, y: u32) -> [f64; 3] {
    let n = gbuffer.normal[gbuffer.index(x, y)].map(f64::from);
    let len_sq = dot(n, n);
    if len_sq > 1e-12 && len_sq < 1e30 {
        n.map(|c| c / len_sq.sqrt())
    } else {
        [0.0, 0.0, 1.0]
    }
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
    let count = (params.temporal == crate::Temporal::Accumulate && params.temporal_sharpen > 0.0).then_some(acc.count.as_slice());
    let h = filter_pass_with(&ao, gbuffer, projection, params, Axis::Horizontal, count);
    filter_pass_with(&h, gbuffer, projection, params, Axis::Vertical, count)
}

/// Synthetic G-buffers with known geometry, for tests and demonstrations: each is ray-cast exactly through
/// every pixel centre of a camera described by `projection`.
pub mod synthetic {
    use super::GBuffer;
    use crate::{AoError, Projection};

    /// A surface hit: linear depth and view-space normal.
    pub type Hit = Option<(f64, [f64; 3])>;

    /// Casts a ray through every pixel centre; `hit(origin-free direction)` returns the distance along the
    /// ray's -z component (the linear depth) and the normal. For perspective projections (rays from the eye).
    pub fn raycast(width: u32, height: u32, projection: &Projection, hit: impl Fn([f64; 3]) -> Hit) -> Result<GBuffer, AoError> {
        raycast_from(width, height, projection, |_, dir| hit(dir))
    }

    /// Casts the camera ray of every pixel centre, for either projection: `hit(origin, direction)` with the
    /// direction's z = -1 (from the eye in perspective; from the pixel's point on the plane z = 0, along -z,
    /// in an orthographic view), returning the linear depth of the hit and the normal.
    pub fn raycast_from(width: u32, height: u32, projection: &Projection, hit: impl Fn([f64; 3], [f64; 3]) -> Hit) -> Result<GBuffer, AoError> {
        let mut depth = Vec::with_capacity((width * height) as usize);
        let mut normal = Vec::with_capacity((width * height) as usize);
        for y in 0..height {
            for x in 0..width {
                let pixel = [f64::from(x) + 0.5, f64::from(y) + 0.5];
                let (origin, dir) =
                    if projection.orthographic { (projection.unproject(pixel, 0.0), [0.0, 0.0, -1.0]) } else { ([0.0; 3], projection.unproject(pixel, 1.0)) };
                match hit(origin, dir) {
                    Some((d, n)) => {
                        depth.push(d as f32);
                        normal.push(n.map(|c| c as f32));
                    }
                    None => {
                        depth.push(0.0);
                        normal.push([0.0; 3]);
                    }
                }
            }
        }
        GBuffer::new(width, height, depth, normal)
    }

    /// Nearest positive hit of a ray from the origin with direction `dir` (z = -1) on the plane
    /// `dot(n, p) = offset`, as a linear depth.
    pub fn plane_hit(dir: [f64; 3], n: [f64; 3], offset: f64) -> Option<f64> {
        plane_hit_from([0.0; 3], dir, n, offset)
    }

    /// The same from `origin` (on the plane z = 0): the ray parameter is the linear depth.
    pub fn plane_hit_from(origin: [f64; 3], dir: [f64; 3], n: [f64; 3], offset: f64) -> Option<f64> {
        let denom = n[0] * dir[0] + n[1] * dir[1] + n[2] * dir[2];
        if denom.abs() < 1e-12 {
            return None;
        }
        let t = (offset - (n[0] * origin[0] + n[1] * origin[1] + n[2] * origin[2])) / denom;
        (t > 0.0).then_some(t)
    }

    /// Nearest positive hit with a sphere, as a linear depth, and the outward normal there.
    pub fn sphere_hit(dir: [f64; 3], centre: [f64; 3], radius: f64) -> Option<(f64, [f64; 3])> {
        let a = dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2];
        let b = -2.0 * (dir[0] * centre[0] + dir[1] * centre[1] + dir[2] * centre[2]);
        let c = centre[0] * centre[0] + centre[1] * centre[1] + centre[2] * centre[2] - radius * radius;
        let disc = b * b - 4.0 * a * c;
        if disc < 0.0 {
            return None;
        }
        let t = (-b - disc.sqrt()) / (2.0 * a);
        if t <= 0.0 {
            return None;
        }
        let p = dir.map(|d| d * t);
        let n = [(p[0] - centre[0]) / radius, (p[1] - centre[1]) / radius, (p[2] - centre[2]) / radius];
        Some((t, n))
    }

    /// A view looking down at a ground plane y = -height_below_eye, tilted by `pitch_rad`, in view space.
    fn ground(pitch_rad: f64, height_below_eye: f64) -> ([f64; 3], f64) {
        // The world's up vector seen from a camera pitched down by `pitch_rad`.
        let up = [0.0, pitch_rad.cos(), pitch_rad.sin()];
        (up, -height_below_eye)
    }

    /// An open floor seen from above at an angle.
    pub fn plane(width: u32, height: u32, projection: &Projection) -> Result<GBuffer, AoError> {
        let (n, offset) = ground(0.6, 2.0);
        raycast_from(width, height, projection, |o, dir| plane_hit_from(o, dir, n, offset).map(|t| (t, n)))
    }

    /// The inside of a corner where the floor meets a wall facing the camera: the wall's normal points at the
    /// camera, the floor's up. `wall_depth` is the wall's distance along the view axis.
    pub fn inner_corner(width: u32, height: u32, projection: &Projection, wall_depth: f64) -> Result<GBuffer, AoError> {
        let (floor_n, floor_offset) = ground(0.5, 1.0);
        // A wall perpendicular to the floor, facing the camera: normal = horizontal component towards the eye.
        let wall_n = [0.0, -floor_n[2], floor_n[1]];
        let wall_offset = -wall_depth * floor_n[1];
        raycast_from(width, height, projection, |o, dir| {
            let floor = plane_hit_from(o, dir, floor_n, floor_offset).map(|t| (t, floor_n));
            let wall = plane_hit_from(o, dir, wall_n, wall_offset).map(|t| (t, wall_n));
            nearest(floor, wall)
        })
    }

    /// A sphere resting on the floor.
    pub fn sphere_on_plane(width: u32, height: u32, projection: &Projection) -> Result<GBuffer, AoError> {
        let (n, offset) = ground(0.5, 1.0);
        let radius = 0.5;
        // Centre: 4 units ahead along the floor direction, `radius` above the floor.
        let forward = [0.0, n[2], -n[1]];
        let c: [f64; 3] = std::array::from_fn(|k| forward[k] * 4.0 + n[k] * (offset + radius));
        raycast_from(width, height, projection, |o, dir| {
            let floor = plane_hit_from(o, dir, n, offset).map(|t| (t, n));
            nearest(floor, sphere_hit(dir, std::array::from_fn(|k| c[k] - o[k]), radius))
        })
    }

    /// A floor pitched down by `pitch_rad`, 2 units below the eye, cut by grooves of rectangular section that
    /// run across the view (along world x): each groove is `(z_start, width)` in world z (the floor recedes
    /// along -z) and `depth` deep. Narrow grooves far away are one or two pixels wide.
    pub fn grooved_floor(width: u32, height: u32, projection: &Projection, pitch_rad: f64, grooves: &[(f64, f64)], depth: f64) -> Result<GBuffer, AoError> {
        let (s, c) = pitch_rad.sin_cos();
        let to_world = move |v: [f64; 3]| [v[0], v[1] * c + v[2] * s, -v[1] * s + v[2] * c];
        let to_view = move |w: [f64; 3]| [w[0], w[1] * c - w[2] * s, w[1] * s + w[2] * c];
        let eye_height = 2.0;
        raycast(width, height, projection, |dir| {
            let w = to_world(dir);
            if w[1] >= 0.0 {
                return None;
            }
            // Linear depth along the view axis is the ray parameter, since `dir` has z = -1 in view space.
            let t_top = eye_height / -w[1];
            let z_top = w[2] * t_top;
            let Some(&(z0, gw)) = grooves.iter().find(|(z0, gw)| z_top >= *z0 && z_top <= z0 + gw) else {
                return Some((t_top, to_view([0.0, 1.0, 0.0])));
            };
            let t_bottom = (eye_height + depth) / -w[1];
            // The ray moves towards -z (away from the eye), so it can meet the groove's far wall (z = z0, facing +z).
            if w[2] < 0.0 {
                let t_wall = z0 / w[2];
                if t_wall > t_top && t_wall < t_bottom {
                    return Some((t_wall, to_view([0.0, 0.0, 1.0])));
                }
            } else if w[2] > 0.0 {
                let t_wall = (z0 + gw) / w[2];
                if t_wall > t_top && t_wall < t_bottom {
                    return Some((t_wall, to_view([0.0, 0.0, -1.0])));
                }
            }
            Some((t_bottom, to_view([0.0, 1.0, 0.0])))
        })
    }

    /// A rough terrain: a height field y = h(x, z) of sums of sines, found by marching each ray.
    pub fn height_field(width: u32, height: u32, projection: &Projection) -> Result<GBuffer, AoError> {
        let pitch: f64 = 0.55;
        let (s, c) = pitch.sin_cos();
        // view -> world rotation for a camera pitched down, at height 2.
        let to_world = move |v: [f64; 3]| [v[0], v[1] * c + v[2] * s, -v[1] * s + v[2] * c];
        let to_view = move |w: [f64; 3]| [w[0], w[1] * c - w[2] * s, w[1] * s + w[2] * c];
        let eye_height = 2.0;
        let h = |x: f64, z: f64| 0.25 * (1.7 * x).sin() * (1.3 * z).cos() + 0.1 * (4.1 * x + 2.3 * z).sin();
        let grad = |x: f64, z: f64| {
            let dx = 0.25 * 1.7 * (1.7 * x).cos() * (1.3 * z).cos() + 0.1 * 4.1 * (4.1 * x + 2.3 * z).cos();
            let dz = -0.25 * 1.3 * (1.7 * x).sin() * (1.3 * z).sin() + 0.1 * 2.3 * (4.1 * x + 2.3 * z).cos();
            (dx, dz)
        };
        raycast(width, height, projection, |dir| {
            let w = to_world(dir);
            let f = |t: f64| eye_height + w[1] * t - h(w[0] * t, w[2] * t);
            let (mut t0, step) = (0.0, 0.02);
            let mut t1 = step;
            while t1 < 40.0 {
                if f(t1) < 0.0 {
                    for _ in 0..60 {
                        let mid = 0.5 * (t0 + t1);
                        if f(mid) < 0.0 {
                            t1 = mid
                        } else {
                            t0 = mid
                        }
                    }
                    let (x, z) = (w[0] * t1, w[2] * t1);
                    let (dx, dz) = grad(x, z);
                    let len = (dx * dx + 1.0 + dz * dz).sqrt();
                    let n = to_view([-dx / len, 1.0 / len, -dz / len]);
                    return Some((t1, n));
                }
                t0 = t1;
                t1 += step;
            }
            None
        })
    }

    fn nearest(a: Hit, b: Hit) -> Hit {
        match (a, b) {
            (Some(a), Some(b)) => Some(if a.0 <= b.0 { a } else { b }),
            (a, None) => a,
            (None, b) => b,
        }
    }
}
