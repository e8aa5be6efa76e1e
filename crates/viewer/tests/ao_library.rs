//! ao-core's `Ao` on the viewer's own frames, as another renderer would use it: the G-buffer pass's
//! reversed-Z `Depth32Float` buffer and its projection matrix in, AO out. With the G-buffer's normals it
//! gives the viewer's AO; with normals rebuilt from depth it stays within a measured distance of it, on the
//! built-in scene and Sponza's atrium.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::PathBuf;

use ao_core::gpu::{read_texture_f32, GpuContext};
use ao_core::{Ao, AoFrame, OutputFormat};
use ao_viewer::gpu::render::{FrameTargets, GpuScene, Present, Renderer, View, ViewSpec};
use ao_viewer::measure::session::{prepare, SceneSpec};
use ao_viewer::model::camera::Camera;

/// (max and 99.9th percentile of |Ao with G-buffer normals − the viewer's AO|, RMSE of Ao with rebuilt
/// normals − with G-buffer normals, its mean signed) over the view's geometry pixels.
fn measure(ctx: &GpuContext, scene: &str, camera: Option<Camera>) -> (f64, f64, f64, f64) {
    let (w, h) = (640u32, 360u32);
    let spec = SceneSpec { scene: scene.into(), ..SceneSpec::builtin() };
    let job = prepare(&spec, w as f32 / h as f32).unwrap();
    let camera = camera.unwrap_or(job.camera);
    // Without a guard band the viewer's G-buffer is the AO image itself, as a renderer's own buffer is,
    // so both run the same pattern on the same pixels.
    let params = ao_core::AoParams { guard_band_px: 0, ..job.params };
    let mut renderer = Renderer::new(ctx.clone()).unwrap();
    let gpu = GpuScene::new(&renderer, &job.scene);
    let g = params.guard_band_px;
    let targets = FrameTargets::new(&ctx.device, w, h, g);
    renderer.render(&gpu, &camera, &params, &ViewSpec::single(View::Ao), &targets, Present::None).unwrap();
    let viewer_ao = ao_viewer::measure::truth::read_ao(&renderer, &targets, &params, true).unwrap();
    let linear = read_texture_f32(&ctx.device, &ctx.queue, &targets.linear_depth).unwrap();

    let (gw, gh) = (w + 2 * g, h + 2 * g);
    let (near, far) = camera.near_far(&gpu.bounds);
    let projection = camera.clip_from_view(w, h, g, near, far);
    let mut ao = Ao::new(&ctx.device, gw, gh, OutputFormat::R32Float).unwrap();
    let mut run = |normals: Option<&wgpu::Texture>| {
        let frame = AoFrame { depth: &targets.depth, projection, clear_depth: AoFrame::REVERSED_Z_CLEAR, normals };
        let mut encoder = ctx.device.create_command_encoder(&Default::default());
        ao.record(&ctx.device, &ctx.queue, &mut encoder, &frame, &params).unwrap();
        ctx.queue.submit([encoder.finish()]);
        read_texture_f32(&ctx.device, &ctx.queue, ao.output()).unwrap()
    };
    let with_normals = run(Some(&targets.normal));
    let from_depth = run(None);
    let (mut max, mut sum2, mut sum, mut n) = (0.0f64, 0.0f64, 0.0f64, 0usize);
    let mut apart = Vec::new();
    for y in 0..h {
        for x in 0..w {
            let inner = ((y + g) * gw + x + g) as usize;
            if !ao_core::is_geometry(linear[inner]) {
                continue;
            }
            let d = f64::from((with_normals[inner] - viewer_ao[(y * w + x) as usize]).abs());
            max = max.max(d);
            apart.push(d);
            let d = f64::from(from_depth[inner] - with_normals[inner]);
            sum2 += d * d;
            sum += d;
            n += 1;
        }
    }
    assert!(n > (w * h / 10) as usize, "{scene}: only {n} geometry pixels");
    apart.sort_by(f64::total_cmp);
    (max, apart[apart.len() * 999 / 1000], (sum2 / n as f64).sqrt(), sum / n as f64)
}

#[test]
fn ao_from_the_viewers_depth_buffer_is_the_viewers_ao_and_rebuilt_normals_stay_close() {
    let Some(ctx) = GpuContext::for_tests() else { return };
    let sponza = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/scenes/sponza/Sponza.gltf");
    assert!(sponza.is_file(), "the shared scenes are missing: expected Sponza at {}", sponza.display());
    // The atrium from the side aisle, as the performance figures measure it.
    let peer = Camera { near: Some(0.05), ..Camera::look_at([-10.0, 1.5, -0.5], [5.0, 3.0, 0.0], 45.0) };
    // Measured on lavapipe: built-in max 1.7e-5 (99.9th percentile 7e-6), rebuilt normals RMSE 0.019;
    // Sponza max 6.3e-3 at single distant pixels (99.9th percentile 8e-6), rebuilt normals RMSE 0.047.
    for (name, scene, camera, bound) in [("built-in", "builtin".to_string(), None, 0.03), ("Sponza", sponza.display().to_string(), Some(peer), 0.06)] {
        let (max, p999, rmse, mean) = measure(&ctx, &scene, camera);
        eprintln!("{name}: Ao with the G-buffer's normals against the viewer's AO max {max:.2e} (99.9th percentile {p999:.1e}); rebuilt normals RMSE {rmse:.4}, mean {mean:+.4}");
        assert!(max < 1e-2 && p999 < 1e-4, "{name}: Ao on the viewer's own depth differs from the viewer's AO by {max} (99.9th percentile {p999})");
        assert!(rmse < bound, "{name}: rebuilt normals move the AO by RMSE {rmse} (bound {bound})");
        assert!(rmse > 1e-4, "{name}: rebuilt normals changed nothing: was the G-buffer's normal used twice?");
    }
}
