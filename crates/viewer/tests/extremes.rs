//! The whole render path at the extremes of camera and scene: a near plane of 1e-4 with a far plane of 1e6,
//! the built-in scene scaled by 1e-3 and 1e4, the camera a hair from a wall and inside an object, and
//! parameters at their limits. Every view stays finite; AO stays in [0, 1]; at 1e-3 and 1e4 the
//! scene-scaled defaults give the same AO as at scale 1.

// Helpers outside #[test] functions unwrap too (clippy.toml allows it inside them): a panic is the report.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use ao_core::gpu::GpuContext;
use ao_core::AoParams;
use ao_viewer::gpu::readback::read_linear;
use ao_viewer::gpu::render::{FrameTargets, GpuScene, Present, Renderer, View, ViewSpec};
use ao_viewer::model::builtin;
use ao_viewer::model::camera::Camera;
use ao_viewer::model::scene::Scene;
use glam::{Mat4, Vec3};

const W: u32 = 160;
const H: u32 = 90;

fn scaled(scene: &Scene, s: f32) -> Scene {
    let mut out = scene.clone();
    for inst in &mut out.instances {
        inst.world_from_local = Mat4::from_scale(Vec3::splat(s)) * inst.world_from_local;
    }
    out
}

fn scaled_camera(c: &Camera, s: f32) -> Camera {
    Camera { eye: c.eye.map(|v| v * s), target: c.target.map(|v| v * s), ..*c }
}

fn views(renderer: &mut Renderer, scene: &Scene, camera: &Camera, params: &AoParams) -> Vec<(View, Vec<f32>)> {
    let gpu_scene = GpuScene::new(renderer, scene);
    let targets = FrameTargets::new(&renderer.ctx.device, W, H, params.guard_band_px);
    [View::Lit, View::Env, View::Ao, View::AoRaw, View::Normals, View::Depth, View::Lod, View::Health]
        .into_iter()
        .map(|v| {
            renderer.render(&gpu_scene, camera, params, &ViewSpec::single(v), &targets, Present::Linear).unwrap();
            (v, read_linear(renderer, &targets, v).unwrap().data)
        })
        .collect()
}

fn check(label: &str, all: &[(View, Vec<f32>)]) {
    for (view, data) in all {
        assert!(data.iter().all(|v| v.is_finite()), "{label}: {} has non-finite values", view.name());
        if matches!(view, View::Ao | View::AoRaw) {
            assert!(data.iter().all(|a| (0.0..=1.0).contains(a)), "{label}: {} outside [0, 1]", view.name());
        }
    }
}

#[test]
fn cameras_and_scales_at_their_extremes() {
    let Some(ctx) = GpuContext::for_tests() else { return };
    let mut renderer = Renderer::new(ctx).unwrap();
    let scene = builtin::scene();
    let framed = Camera::frame(&scene.bounds(), W as f32 / H as f32);

    let near_far = Camera { near: Some(1e-4), far: Some(1e6), ..framed };
    check("near 1e-4, far 1e6", &views(&mut renderer, &scene, &near_far, &scene.default_params()));

    let reference = views(&mut renderer, &scene, &framed, &scene.default_params());
    check("scale 1", &reference);
    for s in [1e-3f32, 1e4] {
        let small = scaled(&scene, s);
        let result = views(&mut renderer, &small, &scaled_camera(&framed, s), &small.default_params());
        check(&format!("scale {s}"), &result);
        // σ's range reaches as far as r's, so the scene-scaled defaults give the same AO at both scales.
        {
            let ao = |all: &[(View, Vec<f32>)]| all.iter().find(|(v, _)| *v == View::Ao).map(|(_, d)| d.clone()).unwrap();
            let (a, b) = (ao(&reference), ao(&result));
            let mean = a.iter().zip(&b).map(|(x, y)| (x - y).abs()).sum::<f32>() / a.len() as f32;
            assert!(mean < 0.01, "scale {s}: AO differs from scale 1 by {mean} on average");
        }
    }

    // A hair from the back wall, looking at it: the open wall stays open.
    let hair = Camera { eye: [0.0, 2.0, -3.999], target: [0.0, 2.0, -5.0], near: Some(1e-4), ..framed };
    let all = views(&mut renderer, &scene, &hair, &scene.default_params());
    check("a hair from a wall", &all);
    let ao = &all.iter().find(|(v, _)| *v == View::Ao).unwrap().1;
    let mean = ao.iter().sum::<f32>() / ao.len() as f32;
    assert!(mean > 0.98, "a wall a hair away went dark: mean A {mean}");

    // Inside the big sphere, and with parameters at their limits.
    let inside = Camera { eye: [0.3, 0.7, -0.6], target: [0.3, 0.7, -2.0], ..framed };
    check("inside the sphere", &views(&mut renderer, &scene, &inside, &scene.default_params()));
    for params in [
        AoParams { radius: 1e5, sigma: 1e5, contrast: 20.0, samples: 128, epsilon: 1e-12, ..scene.default_params() },
        AoParams {
            radius: 1e-5,
            contrast: 0.05,
            bias: 1.0,
            filter_width: 31,
            filter_depth_sharpness: 1000.0,
            max_radius_px: 1.0,
            guard_band_px: 0,
            ..scene.default_params()
        },
        AoParams { depth_precision: ao_core::DepthPrecision::F16, bias: 0.0, lod: true, guard_band_px: 512, ..scene.default_params() },
    ] {
        check(&format!("{params:?}"), &views(&mut renderer, &scene, &framed, &params));
    }
}
