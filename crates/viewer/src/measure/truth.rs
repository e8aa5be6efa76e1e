//! The ray-traced reference for the current view (`ao-truth`), fed with exactly the G-buffer the
//! screen-space passes read, and the error of the estimate against it.

use anyhow::{Context, Result};
use ao_core::gpu::read_texture_f32;
use ao_core::AoParams;
use ao_truth::{Kind, Reference, Sample, Tracer, TruthParams};
use glam::{Vec3, Vec4};

use crate::files::compare::{self, FloatImage, Metrics};
use crate::gpu::render::{FrameTargets, GpuScene, Present, Renderer, View, ViewSpec};
use crate::model::camera::Camera;
use crate::model::scene::Scene;

/// The scene's triangles in world space, for the tracer.
pub fn world_triangles(scene: &Scene) -> Vec<[[f32; 3]; 3]> {
    let g = scene.world_geometry();
    g.indices.chunks_exact(3).map(|t| [0, 1, 2].map(|k| g.vertices[t[k] as usize].position)).collect()
}

/// World-space position, normal and depth of every pixel of the last G-buffer (`None`: no geometry).
pub fn gbuffer_samples(renderer: &Renderer, targets: &FrameTargets, camera: &Camera) -> Result<Vec<Option<Sample>>> {
    let (device, queue) = (&renderer.ctx.device, &renderer.ctx.queue);
    let depth = read_texture_f32(device, queue, &targets.linear_depth)?;
    let normals = ao_core::gpu::read_texture_rgba(device, queue, &targets.normal)?;
    let (w, h, g) = (targets.width, targets.height, targets.guard_band_px);
    let full_w = w + 2 * g;
    let projection = camera.projection(w, h, g);
    let world_from_view = camera.view_from_world().inverse();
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
    Ok(out)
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

/// Whether a reference of `kind` traced with the parameters `traced` still holds for `live`: classic AO
/// depends on r alone, the obscurance integral on r, σ, β, ε and k. The sample count, the filter, LOD, the
/// guard band and the depth precision change only the estimate, never the reference.
pub fn reference_holds(kind: Kind, traced: &AoParams, live: &AoParams) -> bool {
    let integral = |p: &AoParams| (p.radius, p.sigma, p.bias, p.epsilon, p.contrast);
    match kind {
        Kind::Ao => traced.radius == live.radius,
        Kind::Obscurance => integral(traced) == integral(live),
    }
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

/// The error of `estimate` against `reference` over the pixels with geometry.
pub fn error(estimate: &[f32], reference: &[f64], samples: &[Option<Sample>], width: u32, height: u32) -> Result<Metrics> {
    let a = FloatImage { width, height, channels: 1, data: reference.iter().map(|v| *v as f32).collect() };
    let b = FloatImage { width, height, channels: 1, data: estimate.to_vec() };
    let mask: Vec<bool> = samples.iter().map(Option::is_some).collect();
    compare::compare(&a, &b, Some(&mask)).context("comparing with the reference")
}

/// What the reconstruction filter buys: the raw and the filtered estimate's RMSE against the converged
/// estimate (the same view's unfiltered estimate at `ao_core::MAX_SAMPLES` samples) over pixels with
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

/// The converged estimate of the view `targets` hold: `params` at `ao_core::MAX_SAMPLES` samples,
/// unfiltered, rendered into `targets`.
pub fn converged(renderer: &mut Renderer, scene: &GpuScene, camera: &Camera, params: &AoParams, targets: &FrameTargets) -> Result<Vec<f32>> {
    let converged_params = AoParams { samples: ao_core::MAX_SAMPLES, ..*params };
    renderer.render(scene, camera, &converged_params, &ViewSpec::single(View::AoRaw), targets, Present::None)?;
    read_ao(renderer, targets, &converged_params, false)
}

/// The AO values (filtered, or raw) of the last frame.
pub fn read_ao(renderer: &Renderer, targets: &FrameTargets, params: &AoParams, filtered: bool) -> Result<Vec<f32>> {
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
