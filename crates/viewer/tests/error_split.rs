//! The error split on a floor-wall crease that the camera sees whole: the integral over what the depth
//! buffer holds equals the full scene's there, so the hidden-geometry term is nil, while the estimator's
//! own sampling term is not, and it follows the viewing angle.
//!
//! Why it follows the angle: the estimator spreads its samples over a disk in screen space, so the share of
//! them that lands on the wall is the share of the disk the wall covers on screen. From low over the floor
//! the wall faces the camera and covers much of the disk around a floor pixel near it; from overhead the
//! wall is foreshortened to a sliver and few samples meet it. The hemisphere integral does not depend on
//! the camera. So the estimate is darker than the integral from low and lighter from high: the sampling
//! term (estimate − integral) rises with the camera's elevation and changes sign.

// Helpers outside #[test] functions unwrap too: a panic is the report.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use ao_core::gpu::GpuContext;
use ao_viewer::gpu::render::{FrameTargets, GpuScene, Present, Renderer, View, ViewSpec};
use ao_viewer::measure::truth as t;
use ao_viewer::model::camera::Camera;
use ao_viewer::model::scene::Scene;

mod support;

/// Per elevation: (mean of the sampling term, its RMSE, the seen integral's noise, RMSE of seen − full)
/// over the floor pixels within r of the crease near the view's middle.
fn split_at(renderer: &mut Renderer, gpu: &GpuScene, scene: &Scene, elevation_deg: f32) -> (f64, f64, f64, f64) {
    let (w, h) = (160u32, 120u32);
    let mut params = scene.default_params();
    params.radius = 0.5;
    params.sigma = 0.5;
    params.epsilon = 1e-5;
    let target = [0.25f32, 0.0, 0.0];
    let e = elevation_deg.to_radians();
    let d = 3.0;
    let camera = Camera { near: Some(0.05), far: Some(100.0), ..Camera::look_at([target[0] + d * e.cos(), d * e.sin(), 0.0], target, 60.0) };
    let targets = FrameTargets::new(&renderer.ctx.device, w, h, params.guard_band_px);
    renderer.render(gpu, &camera, &params, &ViewSpec::single(View::AoRaw), &targets, Present::None).unwrap();
    let mut view = t::gbuffer_view(renderer, &targets, &camera).unwrap();
    let converged = t::converged(renderer, gpu, &camera, &params, &targets).unwrap();
    let mask: Vec<bool> = view
        .samples
        .iter()
        .map(|s| s.is_some_and(|s| s.normal[1] > 0.9 && s.position[0] > 0.02 && s.position[0] < 0.45 && s.position[2].abs() < 0.4))
        .collect();
    assert!(mask.iter().filter(|m| **m).count() > 100, "too few crease pixels at {elevation_deg} degrees");
    // Only the pixels measured are traced (the depth buffer stays whole), so they can have many rays.
    for (s, m) in view.samples.iter_mut().zip(&mask) {
        if !m {
            *s = None;
        }
    }
    let tracer = t::tracer(scene);
    let truth = t::truth_params(&params, ao_truth::Kind::Obscurance, 4096, 3, None);
    let full = ao_truth::integrate(&tracer, &view.samples, &truth, |_, _| {});
    let seen = t::trace_seen(&tracer, &view, &truth, |_, _| {});
    let split = t::ErrorSplit::measure(&converged, &converged, &seen, &full, &mask);
    (split.sampling.mean_signed, split.sampling.rmse, split.seen_noise, split.hidden.rmse)
}

#[test]
fn on_a_crease_in_full_view_only_the_estimators_sampling_is_left_and_it_follows_the_view() {
    let Some(ctx) = GpuContext::for_tests() else { return };
    let mut renderer = Renderer::new(ctx).unwrap();
    let scene = support::corner(1, 20.0);
    let gpu = GpuScene::new(&renderer, &scene);
    let mut means = Vec::new();
    for elevation in [15.0f32, 40.0, 75.0] {
        let (mean, rmse, noise, hidden) = split_at(&mut renderer, &gpu, &scene, elevation);
        eprintln!("elevation {elevation}: sampling term mean {mean:+.4}, RMSE {rmse:.4}; noise {noise:.4}; hidden RMSE {hidden:.5}");
        assert!(hidden <= 0.25 * noise, "at {elevation} degrees the camera sees the whole crease, yet the hidden term is {hidden} (noise {noise})");
        assert!(rmse > 3.0 * noise, "at {elevation} degrees the sampling term {rmse} is inside the noise {noise}");
        means.push(mean);
    }
    assert!(means.windows(2).all(|m| m[1] > m[0]), "the sampling term does not rise with the elevation: {means:?}");
    assert!(means[0] < 0.0 && means[2] > 0.0, "from low the estimate should be darker than the integral, from high lighter: {means:?}");
}
