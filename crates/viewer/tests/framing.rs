//! Frame all, and the headless default view (the same framing): the whole model is in the image with a
//! margin on every side, at landscape, square and portrait aspects, for the built-in scene and the shared
//! scenes without cameras of their own (which must be present: without them the test fails and says where
//! it looked).

// Helpers outside #[test] functions unwrap too (clippy.toml allows it inside them): a panic is the report.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::PathBuf;

use ao_core::gpu::{read_texture_f32, GpuContext};
use ao_viewer::gpu::render::{FrameTargets, GpuScene, Present, Renderer, View, ViewSpec};
use ao_viewer::measure::session::{self, SceneSpec};
use ao_viewer::model::camera::Camera;

/// The rectangle (x0, y0, x1, y1), inclusive, of the pixels that show geometry, or None.
fn silhouette(renderer: &mut Renderer, scene: &GpuScene, camera: &Camera, params: &ao_core::AoParams, (w, h): (u32, u32)) -> Option<(u32, u32, u32, u32)> {
    let targets = FrameTargets::new(&renderer.ctx.device, w, h, params.guard_band_px);
    renderer.render(scene, camera, params, &ViewSpec::single(View::Depth), &targets, Present::Display).unwrap();
    let depth = read_texture_f32(&renderer.ctx.device, &renderer.ctx.queue, &targets.linear_depth).unwrap();
    let (g, full_w) = (params.guard_band_px, w + 2 * params.guard_band_px);
    let mut rect: Option<(u32, u32, u32, u32)> = None;
    for y in 0..h {
        for x in 0..w {
            if ao_core::is_geometry(depth[((y + g) * full_w + x + g) as usize]) {
                let r = rect.get_or_insert((x, y, x, y));
                *r = (r.0.min(x), r.1.min(y), r.2.max(x), r.3.max(y));
            }
        }
    }
    rect
}

#[test]
fn frame_all_shows_the_whole_model_with_a_margin_at_any_aspect() {
    let Some(ctx) = GpuContext::for_tests() else { return };
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/scenes");
    assert!(root.is_dir(), "the shared scenes are missing: expected them at {}", root.display());
    let mut renderer = Renderer::new(ctx).unwrap();
    let sources =
        ["builtin".to_string(), root.join("suzanne/Suzanne.glb").display().to_string(), root.join("flight_helmet/FlightHelmet.gltf").display().to_string()];
    for source in sources {
        let spec = SceneSpec { scene: source.clone(), ..SceneSpec::default() };
        for size in [(320u32, 180u32), (200, 200), (150, 300)] {
            let aspect = size.0 as f32 / size.1 as f32;
            // The headless default view is the framing (these scenes have no cameras of their own).
            let job = session::prepare(&spec, aspect).unwrap();
            assert!(job.scene.cameras.is_empty(), "{source} has cameras; the test wants scenes without");
            let framed = Camera::frame(&job.scene.bounds(), aspect);
            assert_eq!(job.camera, framed, "{source}: the headless default view is not the framing");
            let gpu_scene = GpuScene::new(&renderer, &job.scene);
            // Frame all keeps the projection: an orthographic view is framed by its height.
            let orthographic = framed.orthographic(1.0).framed_like(&job.scene.bounds(), aspect);
            assert!(orthographic.is_orthographic());
            // Frame all keeps the direction the user orbited to (from behind on the left, low).
            let user = Camera::look_at([-4.0, 0.7, -3.0], [0.3, 0.1, 0.2], 50.0);
            let turned = user.framed_like(&job.scene.bounds(), aspect);
            let direction = |c: &Camera| (glam::Vec3::from(c.eye) - glam::Vec3::from(c.target)).normalize();
            assert!(direction(&turned).dot(direction(&user)) > 0.99999, "{source}: frame all turned the camera to {:?}", turned.eye);
            for camera in [framed, orthographic, turned] {
                let kind = camera.projection.name();
                let (x0, y0, x1, y1) =
                    silhouette(&mut renderer, &gpu_scene, &camera, &job.params, size).unwrap_or_else(|| panic!("{source} {size:?} {kind}: nothing in view"));
                let (w, h) = size;
                // Nothing within 2% of an edge (the framing keeps 6% of the half-size spare around the bounding box) ...
                let (mx, my) = ((w as f32 * 0.02).ceil() as u32, (h as f32 * 0.02).ceil() as u32);
                assert!(x0 >= mx && y0 >= my && x1 + mx < w && y1 + my < h, "{source} {w}x{h} {kind}: the model reaches the edge: x {x0}..{x1}, y {y0}..{y1}");
                // ... and the model is not lost in the middle: it spans most of the image one way or the other.
                let fill = ((x1 - x0 + 1) as f32 / w as f32).max((y1 - y0 + 1) as f32 / h as f32);
                // Seen along a box diagonal (the turned camera) the box's outline is wider than the model's.
                let least = if camera == turned { 0.35 } else { 0.5 };
                assert!(fill > least, "{source} {w}x{h} {kind}: the model spans only {fill:.2} of the image");
                eprintln!("{source} {w}x{h} {kind}: x {x0}..{x1}, y {y0}..{y1}, fill {fill:.2}");
            }
        }
    }
}

/// The depth view spreads its grey scale over the scene: with a far plane 1000 m behind a scene a few
/// metres deep, the farthest geometry still shows near white (it used to show at under 0.02 of it).
#[test]
fn the_depth_view_reaches_white_at_the_scenes_far_side_whatever_the_far_plane() {
    use ao_viewer::gpu::readback::read_display;
    let Some(ctx) = GpuContext::for_tests() else { return };
    let mut renderer = Renderer::new(ctx).unwrap();
    let scene = ao_viewer::model::builtin::scene();
    let gpu = GpuScene::new(&renderer, &scene);
    let params = scene.default_params();
    let bounds = scene.bounds();
    let framed = Camera::frame(&bounds, 16.0 / 9.0);
    for far in [None, Some(1000.0)] {
        let camera = Camera { far, ..framed };
        let white = camera.depth_white(&bounds);
        assert!(white <= camera.near_far(&bounds).1 && white < 30.0, "far {far:?}: white at {white} m");
        let targets = FrameTargets::new(&renderer.ctx.device, 160, 90, params.guard_band_px);
        renderer.render(&gpu, &camera, &params, &ViewSpec::single(View::Depth), &targets, Present::Display).unwrap();
        let shown = read_display(&renderer, &targets).unwrap();
        let brightest = f32::from(shown.rgba.chunks_exact(4).map(|p| p[0]).max().unwrap()) / 255.0;
        let depth = read_texture_f32(&renderer.ctx.device, &renderer.ctx.queue, &targets.linear_depth).unwrap();
        let deepest = depth.iter().copied().filter(|d| ao_core::is_geometry(*d)).fold(0.0f32, f32::max);
        // The display holds depth / white in 8 bits.
        assert!((brightest - deepest / white).abs() < 1.5 / 255.0, "far {far:?}: the deepest pixel ({deepest} m) shows {brightest}, not {}", deepest / white);
        assert!(brightest > 0.8, "far {far:?}: the deepest pixel ({deepest} m) shows at {brightest} of white ({white} m)");
    }
}
