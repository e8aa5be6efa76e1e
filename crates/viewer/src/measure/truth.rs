//! The ray-traced reference for the current view (`ao-truth`), fed with exactly the G-buffer the
//! screen-space passes read, and the error of the estimate against it.

use anyhow::{Context, Result};
use ao_core::gpu::{read_texture_f32, AoStage};
use ao_core::{AoParams, Field};
use ao_truth::{AlphaMask, CutOut, DepthView, Kind, Reference, Sample, Tracer, TruthParams};
use glam::{Mat4, Vec3, Vec4};

use crate::files::compare::{self, FloatImage, Metrics};
use crate::gpu::render::{FrameTargets, GpuScene, Present, Renderer, View, ViewSpec};
use crate::model::camera::Camera;
use crate::model::scene::Scene;

/// What the tracer needs of a scene: its triangles in world space and, for those of alpha-masked
/// materials, their texture coordinates and masks (the base-colour texture's alpha times the factor, cut
/// at the material's cut-off, as the G-buffer's masked pass cuts them). BLEND materials are left out at
/// load, so neither the G-buffer nor the tracer has them.
#[derive(Clone, Debug, Default)]
pub struct TraceGeometry {
    pub triangles: Vec<[[f32; 3]; 3]>,
    pub cut: Vec<Option<CutOut>>,
    pub masks: Vec<AlphaMask>,
}

impl TraceGeometry {
    pub fn of(scene: &Scene) -> Self {
        let g = scene.world_geometry();
        let mut mask_of = vec![None; scene.materials.len()];
        let mut masks = Vec::new();
        for (m, material) in scene.materials.iter().enumerate() {
            let Some(cutoff) = material.alpha_cutoff else { continue };
            let mask = match material.base_color_texture.and_then(|t| scene.textures.get(t)) {
                Some(t) => AlphaMask {
                    width: t.width,
                    height: t.height,
                    alpha: t.rgba8.chunks_exact(4).map(|p| p[3]).collect(),
                    factor: material.base_color[3],
                    cutoff,
                    wrap: material.sampler.wrap,
                },
                None => AlphaMask::constant(material.base_color[3], cutoff),
            };
            mask_of[m] = Some(masks.len() as u32);
            masks.push(mask);
        }
        let mut triangles = Vec::with_capacity(g.indices.len() / 3);
        let mut cut = Vec::with_capacity(g.indices.len() / 3);
        for draw in &g.draws {
            let mask = mask_of.get(draw.material).copied().flatten();
            let range = draw.first_index as usize..(draw.first_index + draw.index_count) as usize;
            for t in g.indices[range].chunks_exact(3) {
                let v = [0, 1, 2].map(|k| &g.vertices[t[k] as usize]);
                triangles.push(v.map(|v| v.position));
                cut.push(mask.map(|mask| CutOut { uvs: v.map(|v| v.uv), mask }));
            }
        }
        Self { triangles, cut, masks }
    }

    /// The tracer; `AO_TRUTH_MASKS=off` traces the cut-outs as solid instead (to measure what honouring
    /// them changes; docs/accuracy.md).
    pub fn tracer(&self) -> Tracer {
        if std::env::var("AO_TRUTH_MASKS").as_deref() == Ok("off") {
            return Tracer::with_bvh(&self.triangles, ao_truth::Bvh::from_env());
        }
        Tracer::with_cut_outs(&self.triangles, &self.cut, self.masks.clone(), ao_truth::Bvh::from_env())
    }

    /// Triangles of alpha-masked materials, traced with their masks.
    pub fn cut_out_count(&self) -> usize {
        self.cut.iter().flatten().count()
    }
}

/// The scene's tracer, masks honoured.
pub fn tracer(scene: &Scene) -> Tracer {
    TraceGeometry::of(scene).tracer()
}

/// The last G-buffer as the references read it: each pixel's sample, and the whole linear depth buffer
/// (guard band included) with the camera that made it, for the depth-buffer-only integral.
pub struct GBufferView {
    /// Per pixel of the view (without the guard band): world position, normal, depth; `None`: no geometry.
    pub samples: Vec<Option<Sample>>,
    /// Linear depth of the full, guard-banded buffer, 0 where there is no geometry.
    pub depth: Vec<f32>,
    pub full_width: u32,
    pub full_height: u32,
    projection: ao_core::Projection,
    view_from_world: Mat4,
}

impl GBufferView {
    /// A world point's (pixel x, pixel y, linear depth) in the full buffer; `None` behind the camera.
    pub fn project(&self, p: [f32; 3]) -> Option<[f32; 3]> {
        let v = self.view_from_world.transform_point3(Vec3::from(p));
        if v.z >= 0.0 {
            return None;
        }
        let [x, y] = self.projection.project([f64::from(v.x), f64::from(v.y), f64::from(v.z)]);
        Some([x as f32, y as f32, -v.z])
    }

    pub fn mask(&self) -> Vec<bool> {
        self.samples.iter().map(Option::is_some).collect()
    }
}

/// World-space position, normal and depth of every pixel of the last G-buffer (`None`: no geometry).
pub fn gbuffer_samples(renderer: &Renderer, targets: &FrameTargets, camera: &Camera) -> Result<Vec<Option<Sample>>> {
    Ok(gbuffer_view(renderer, targets, camera)?.samples)
}

/// The last G-buffer's samples and depth buffer.
pub fn gbuffer_view(renderer: &Renderer, targets: &FrameTargets, camera: &Camera) -> Result<GBufferView> {
    let (device, queue) = (&renderer.ctx.device, &renderer.ctx.queue);
    let depth = read_texture_f32(device, queue, &targets.linear_depth)?;
    let normals = ao_core::gpu::read_texture_rgba(device, queue, &targets.normal)?;
    let (w, h, g) = (targets.width, targets.height, targets.guard_band_px);
    let full_w = w + 2 * g;
    let projection = camera.projection(w, h, g);
    let view_from_world = camera.view_from_world();
    let world_from_view = view_from_world.inverse();
    let mut out = Vec::with_capacity((w * h) as usize);
    for y in 0..h {
        for x in 0..w {
            let i = ((y + g) * full_w + x + g) as usize;
            let d = depth[i];
            let n = Vec3::new(normals[i][0], normals[i][1], normals[i][2]);
            if !(ao_core::is_geometry(d) && n.is_finite()) || n.length_squared() < 1e-12 {
                out.push(None);
                continue;
            }
            let [vx, vy, vz] = projection.unproject([f64::from(x + g) + 0.5, f64::from(y + g) + 0.5], f64::from(d));
            let view = Vec3::new(vx as f32, vy as f32, vz as f32);
            let world = world_from_view * Vec4::new(view.x, view.y, view.z, 1.0);
            let normal = (world_from_view * n.normalize().extend(0.0)).truncate().normalize_or_zero();
            out.push(Some(Sample { position: world.truncate().to_array(), normal: normal.to_array(), depth: d }));
        }
    }
    let depth = depth.into_iter().map(|d| if ao_core::is_geometry(d) { d } else { 0.0 }).collect();
    Ok(GBufferView { samples: out, depth, full_width: full_w, full_height: h + 2 * g, projection, view_from_world })
}

/// The reference against what the depth buffer holds (`ao_truth::integrate_seen`): the same rays as the
/// full reference for the same seed, with hits the camera cannot see passed through.
pub fn trace_seen(tracer: &Tracer, view: &GBufferView, params: &TruthParams, progress: impl FnMut(u32, u32)) -> Reference {
    let project = |p: [f32; 3]| view.project(p);
    let depth = DepthView { width: view.full_width, height: view.full_height, depth: &view.depth, project: &project, tolerance: DepthView::TOLERANCE };
    ao_truth::integrate_seen(tracer, &view.samples, params, Some(&depth), progress)
}

/// The reference's parameters from the AO parameters.
pub fn truth_params(params: &AoParams, kind: Kind, spp: u32, seed: u64, budget: Option<std::time::Duration>) -> TruthParams {
    TruthParams {
        kind,
        radius: params.radius,
        sigma: params.sigma,
        contrast: params.contrast,
        bias: params.bias,
        epsilon: params.epsilon,
        spp,
        spp_per_pass: spp.clamp(1, 16),
        time_budget: budget,
        seed,
    }
}

/// The parameters a reference of `kind` is traced with and depends on: classic AO on r alone, the
/// obscurance integral on r, σ, β, ε and k. The sample count, the filter, LOD, the guard band and the depth
/// precision change only the estimate, never the reference, so only they may be tuned against it.
pub fn reference_fields(kind: Kind) -> &'static [Field] {
    match kind {
        Kind::Ao => &[Field::radius],
        Kind::Obscurance => &[Field::radius, Field::sigma, Field::bias, Field::epsilon, Field::contrast],
    }
}

/// Whether a reference of `kind` traced with the parameters `traced` still holds for `live`: every field
/// of `reference_fields` equal.
pub fn reference_holds(kind: Kind, traced: &AoParams, live: &AoParams) -> bool {
    reference_fields(kind).iter().all(|&f| traced.get(f) == live.get(f))
}

/// Traces the reference for the pixels of the last frame, printing progress on stderr when `verbose`.
pub fn trace(tracer: &Tracer, samples: &[Option<Sample>], params: &TruthParams, verbose: bool) -> Reference {
    let start = std::time::Instant::now();
    let reference = ao_truth::integrate(tracer, samples, params, |done, total| {
        if verbose {
            eprint!("\rtruth: {:3.0}%  {done}/{total} rays per pixel  {:.1} s", 100.0 * f64::from(done) / f64::from(total), start.elapsed().as_secs_f64());
        }
    });
    if verbose {
        eprintln!();
    }
    reference
}

/// The reference as a one-channel image of the view's size.
pub fn reference_image(reference: &Reference, width: u32, height: u32) -> FloatImage {
    FloatImage { width, height, channels: 1, data: reference.values.iter().map(|v| *v as f32).collect() }
}

/// The filtered AO of the last frame rendered into `targets`, at full size.
pub fn read_filtered(renderer: &mut Renderer, targets: &FrameTargets, params: &AoParams) -> Result<Vec<f32>> {
    renderer.ensure(AoStage::Filtered, targets, params)?;
    read_ao(renderer, targets, params, true)
}

/// The raw estimate of the last frame rendered into `targets`, at full size.
pub fn read_raw(renderer: &mut Renderer, targets: &FrameTargets, params: &AoParams) -> Result<Vec<f32>> {
    renderer.ensure(AoStage::Raw, targets, params)?;
    read_ao(renderer, targets, params, false)
}

/// The error of `estimate` against `reference` over the pixels with geometry.
pub fn error(estimate: &[f32], reference: &[f64], samples: &[Option<Sample>], width: u32, height: u32) -> Result<Metrics> {
    let a = FloatImage { width, height, channels: 1, data: reference.iter().map(|v| *v as f32).collect() };
    let b = FloatImage { width, height, channels: 1, data: estimate.to_vec() };
    let mask: Vec<bool> = samples.iter().map(Option::is_some).collect();
    compare::compare(&a, &b, Some(&mask)).context("comparing with the reference")
}

/// One term of the error split: the RMSE and the mean of (the later quantity − the earlier) over the
/// pixels with geometry.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Term {
    pub rmse: f64,
    pub mean_signed: f64,
}

impl Term {
    fn between(earlier: impl Fn(usize) -> f64, later: impl Fn(usize) -> f64, mask: &[bool]) -> Self {
        let (mut sq, mut signed, mut n) = (0.0, 0.0, 0usize);
        for i in (0..mask.len()).filter(|i| mask[*i]) {
            let d = later(i) - earlier(i);
            sq += d * d;
            signed += d;
            n += 1;
        }
        let n = n.max(1) as f64;
        Self { rmse: (sq / n).sqrt(), mean_signed: signed / n }
    }
}

/// Where the estimate's error against the full reference comes from, each part measured against an
/// independent quantity:
/// - `variance`: the estimate at s samples against the same estimator converged (`converged`: 128 samples, or 16
///   directions of 32 steps for HBAO and GTAO);
/// - `sampling`: the estimator's own sampling (a disk in screen space, not the hemisphere by solid angle):
///   the converged estimate against the hemisphere integral over the surfaces in the depth buffer;
/// - `hidden`: geometry the camera cannot see: that integral against the full scene's;
/// - `bias`: the converged estimate against the full reference (what `sampling` and `hidden` add up to).
///
/// The signed terms add up (the estimate − reference = variance + sampling + hidden, pixel by pixel); their
/// RMSEs do not, but show which dominates. `noise` is the full reference's own noise (`noise_rmse`),
/// `seen_noise` that of the depth-buffer integral.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct ErrorSplit {
    pub variance: Term,
    pub sampling: Term,
    pub hidden: Term,
    pub bias: Term,
    pub noise: f64,
    pub seen_noise: f64,
}

impl ErrorSplit {
    /// `estimate`: the view's AO as measured (raw or filtered); the split is over `mask`'s pixels.
    pub fn measure(estimate: &[f32], converged: &[f32], seen: &Reference, full: &Reference, mask: &[bool]) -> Self {
        let est = |i: usize| f64::from(estimate[i]);
        let conv = |i: usize| f64::from(converged[i]);
        Self {
            variance: Term::between(conv, est, mask),
            sampling: Term::between(|i| seen.values[i], conv, mask),
            hidden: Term::between(|i| full.values[i], |i| seen.values[i], mask),
            bias: Term::between(|i| full.values[i], conv, mask),
            noise: full.noise_rmse(Some(mask)),
            seen_noise: seen.noise_rmse(Some(mask)),
        }
    }

    /// Whether an RMSE against the reference is above what its noise alone would give (twice the noise).
    pub fn significant(&self, rmse: f64) -> bool {
        rmse > 2.0 * self.noise
    }
}

/// Whether two error figures measured against the same reference differ by more than its noise: a
/// smaller difference is not called real.
pub fn distinct(a: f64, b: f64, noise: f64) -> bool {
    (a - b).abs() > noise
}

/// What the reconstruction filter buys: the raw and the filtered estimate's RMSE against the converged
/// estimate (the same view's unfiltered estimate, `AoParams::converged`) over pixels with
/// geometry, their ratio (below 1: the filter brings the image closer), and the filter's mean shift
/// (filtered minus raw).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct FilterGain {
    pub gain: f64,
    pub raw_rmse: f64,
    pub filtered_rmse: f64,
    pub mean_shift: f64,
}

/// The filter gain from images of one size; `mask` selects the pixels with geometry. Where the raw estimate
/// equals the converged one the gain is undefined (NaN, written as null in JSON).
pub fn filter_gain(raw: &[f32], filtered: &[f32], converged: &[f32], mask: &[bool]) -> FilterGain {
    let (mut raw_sq, mut filtered_sq, mut shift, mut n) = (0.0f64, 0.0f64, 0.0f64, 0usize);
    for i in (0..raw.len()).filter(|i| mask[*i]) {
        let (r, f, c) = (f64::from(raw[i]), f64::from(filtered[i]), f64::from(converged[i]));
        raw_sq += (r - c) * (r - c);
        filtered_sq += (f - c) * (f - c);
        shift += f - r;
        n += 1;
    }
    let n = n.max(1) as f64;
    let (raw_rmse, filtered_rmse) = ((raw_sq / n).sqrt(), (filtered_sq / n).sqrt());
    FilterGain { gain: if raw_rmse > 0.0 { filtered_rmse / raw_rmse } else { f64::NAN }, raw_rmse, filtered_rmse, mean_shift: shift / n }
}

/// The converged estimate of the view `targets` hold (`AoParams::converged`: unfiltered, 128 samples, or 16
/// directions of 32 steps for HBAO and GTAO), rendered into `targets`.
pub fn converged(renderer: &mut Renderer, scene: &GpuScene, camera: &Camera, params: &AoParams, targets: &FrameTargets) -> Result<Vec<f32>> {
    let converged_params = params.converged();
    renderer.render(scene, camera, &converged_params, &ViewSpec::single(View::AoRaw), targets, Present::None)?;
    read_raw(renderer, targets, &converged_params)
}

/// The AO values (filtered, or raw) of the last frame rendered into `targets`. A half-resolution raw
/// estimate that no view showed, or a filtered image the shading upsampled as it read it, is at half size
/// until `read_raw` or `read_filtered` brings it up; reading it before is an error.
pub fn read_ao(renderer: &Renderer, targets: &FrameTargets, params: &AoParams, filtered: bool) -> Result<Vec<f32>> {
    anyhow::ensure!(filtered || !renderer.is_stale(AoStage::Raw, targets), "the raw estimate of this frame is at half size: read it with read_raw");
    anyhow::ensure!(
        !(filtered && renderer.is_stale(AoStage::Filtered, targets)),
        "the filtered AO of this frame is at half size (its shading upsampled it): read it with read_filtered"
    );
    let texture = if filtered { targets.ao.filtered(params) } else { targets.ao.raw() };
    Ok(read_texture_f32(&renderer.ctx.device, &renderer.ctx.queue, texture)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_reference_holds_until_what_it_depends_on_changes() {
        let traced = AoParams::default();
        let estimate_only = AoParams { samples: 3, filter_width: 1, lod: true, guard_band_px: 40, depth_precision: ao_core::DepthPrecision::F16, ..traced };
        for kind in Kind::ALL {
            assert!(reference_holds(kind, &traced, &estimate_only), "{kind:?}");
            assert!(!reference_holds(kind, &traced, &AoParams { radius: 0.7, ..traced }), "{kind:?}");
        }
        for integral_only in
            [AoParams { sigma: 2.0, ..traced }, AoParams { bias: 0.01, ..traced }, AoParams { epsilon: 0.1, ..traced }, AoParams { contrast: 3.0, ..traced }]
        {
            assert!(!reference_holds(Kind::Obscurance, &traced, &integral_only));
            assert!(reference_holds(Kind::Ao, &traced, &integral_only));
        }
    }
}
