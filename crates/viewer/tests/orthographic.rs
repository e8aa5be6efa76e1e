//! Orthographic cameras end to end: a glTF orthographic camera renders from where the file puts it, and the
//! ray-traced reference read through an orthographic G-buffer (parallel camera rays, positions rebuilt from
//! depth) gives the closed-form classic AO in a corner, as the perspective view does.

// Helpers outside #[test] functions unwrap too: a panic is the report.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use ao_core::gpu::{read_texture_f32, GpuContext};
use ao_viewer::files::scratch::Scratch;
use ao_viewer::gpu::render::{FrameTargets, GpuScene, Present, Renderer, View, ViewSpec};
use ao_viewer::measure::session::{self, SceneSpec};
use ao_viewer::measure::truth as t;
use ao_viewer::model::camera::{Camera, ProjectionKind};

mod support;

fn tempdir(name: &str) -> Scratch {
    Scratch::new(&format!("ortho-{name}"))
}

/// A 2 x 2 floor at y = 0 and a 0.2 x 0.2 tile at y = 0.5 over x = 0.5, z = 0, with an orthographic camera 3
/// above the origin looking straight down (its up is -z), 2 units tall (ymag 1).
const GLTF: &str = r#"{"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0,1,2]}],
    "nodes":[{"mesh":0},{"mesh":1},{"camera":0,"translation":[0,3,0],"rotation":[-0.70710678,0,0,0.70710678]}],
    "cameras":[{"type":"orthographic","name":"top","orthographic":{"xmag":1,"ymag":1,"znear":0.1,"zfar":10}}],
    "meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":2}]},{"primitives":[{"attributes":{"POSITION":1},"indices":2}]}],
    "buffers":[{"uri":"top.bin","byteLength":108}],
    "bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":48},{"buffer":0,"byteOffset":48,"byteLength":48},{"buffer":0,"byteOffset":96,"byteLength":12}],
    "accessors":[{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3","min":[-1,0,-1],"max":[1,0,1]},
                 {"bufferView":1,"componentType":5126,"count":4,"type":"VEC3","min":[0.4,0.5,-0.1],"max":[0.6,0.5,0.1]},
                 {"bufferView":2,"componentType":5123,"count":6,"type":"SCALAR"}]}"#;

#[test]
fn a_gltf_orthographic_camera_renders_from_where_the_file_puts_it() {
    let dir = tempdir("gltf");
    let mut bin: Vec<u8> = Vec::new();
    for (x0, x1, y, z0, z1) in [(-1.0f32, 1.0f32, 0.0f32, -1.0f32, 1.0f32), (0.4, 0.6, 0.5, -0.1, 0.1)] {
        for (x, z) in [(x0, z0), (x1, z0), (x1, z1), (x0, z1)] {
            for v in [x, y, z] {
                bin.extend_from_slice(&v.to_le_bytes());
            }
        }
    }
    for i in [0u16, 2, 1, 0, 3, 2] {
        bin.extend_from_slice(&i.to_le_bytes());
    }
    std::fs::write(dir.join("top.bin"), &bin).unwrap();
    let path = dir.join("top.gltf");
    std::fs::write(&path, GLTF).unwrap();

    let spec = SceneSpec { scene: path.display().to_string(), ..SceneSpec::default() };
    let job = session::prepare(&spec, 1.0).unwrap();
    assert!(!job.scene.skipped.iter().any(|s| s.contains("orthographic")), "{:?}", job.scene.skipped);
    assert_eq!(job.scene.cameras.len(), 1);
    let camera = job.camera;
    assert_eq!((camera.projection, camera.ortho_height), (ProjectionKind::Orthographic, Some(2.0)), "{camera:?}");

    let Some(ctx) = GpuContext::for_tests() else { return };
    let mut renderer = Renderer::new(ctx).unwrap();
    let gpu = GpuScene::new(&renderer, &job.scene);
    let (w, h) = (64u32, 64u32);
    let targets = FrameTargets::new(&renderer.ctx.device, w, h, job.params.guard_band_px);
    renderer.render(&gpu, &camera, &job.params, &ViewSpec::single(View::Depth), &targets, Present::Display).unwrap();
    let depth = read_texture_f32(&renderer.ctx.device, &renderer.ctx.queue, &targets.linear_depth).unwrap();
    let g = job.params.guard_band_px;
    let at = |x: u32, y: u32| depth[((y + g) * (w + 2 * g) + x + g) as usize];
    // 32 pixels per unit; +x is right, -z is up: the tile covers columns 44.8..51.2 and rows 28.8..35.2.
    for (x, y) in [(48, 32), (46, 30), (50, 34)] {
        assert!((at(x, y) - 2.5).abs() < 1e-3, "pixel ({x}, {y}) sees depth {}, not the tile's 2.5", at(x, y));
    }
    for (x, y) in [(16, 32), (48, 10), (48, 54), (40, 32), (56, 32)] {
        assert!((at(x, y) - 3.0).abs() < 1e-3, "pixel ({x}, {y}) sees depth {}, not the floor's 3", at(x, y));
    }
    // Parallel rays: the floor is at the same depth across the whole view, corners included.
    for (x, y) in [(0, 0), (63, 0), (0, 63), (63, 63)] {
        assert!((at(x, y) - 3.0).abs() < 1e-3, "corner pixel ({x}, {y}) at depth {}", at(x, y));
    }
}

#[test]
fn classic_ao_in_a_corner_seen_orthographically_matches_its_closed_form() {
    // Classic AO at the foot of one wall is 1/2, in the corner of two walls and the floor 1/4 (the
    // reference's own tests check it at points given directly, within 1%); here the points come from the
    // G-buffer of an orthographic and of a perspective view, through the same reconstruction the passes use.
    let Some(ctx) = GpuContext::for_tests() else { return };
    let mut renderer = Renderer::new(ctx).unwrap();
    let perspective = Camera { near: Some(0.05), far: Some(500.0), ..Camera::look_at([3.0, 3.0, 3.0], [0.5, 0.0, 0.5], 40.0) };
    let orthographic = perspective.orthographic(2.5);
    let (w, h) = (128u32, 128u32);
    for (walls, expected) in [(1usize, 0.5f64), (2, 0.25)] {
        let scene = support::corner(walls, 100.0);
        let gpu = GpuScene::new(&renderer, &scene);
        let mut params = scene.default_params();
        params.radius = 50.0;
        for camera in [orthographic, perspective] {
            let targets = FrameTargets::new(&renderer.ctx.device, w, h, params.guard_band_px);
            renderer.render(&gpu, &camera, &params, &ViewSpec::single(View::Depth), &targets, Present::None).unwrap();
            let mut view = t::gbuffer_view(&renderer, &targets, &camera).unwrap();
            // The floor pixel nearest the wall (at z = 0.75, away from where a second wall would be) or
            // nearest the corner.
            let distance = |s: &ao_truth::Sample| if walls == 1 { s.position[0] + (s.position[2] - 0.75).abs() } else { s.position[0].max(s.position[2]) };
            let pixel = (0..view.samples.len())
                .filter(|i| view.samples[*i].is_some_and(|s| s.normal[1] > 0.99))
                .min_by(|a, b| distance(&view.samples[*a].unwrap()).total_cmp(&distance(&view.samples[*b].unwrap())))
                .unwrap();
            let at = view.samples[pixel].unwrap().position;
            for (i, s) in view.samples.iter_mut().enumerate() {
                if i != pixel {
                    *s = None;
                }
            }
            let truth = t::truth_params(&params, ao_truth::Kind::Ao, 200_000, 5, None);
            let a = ao_truth::integrate(&t::tracer(&scene), &view.samples, &truth, |_, _| {}).values[pixel];
            eprintln!("{walls} wall(s), {}: the pixel at {at:?} has AO {a:.4}", camera.projection.name());
            assert!((a - expected).abs() < 0.01 * expected, "{walls} wall(s), {}: AO {a} at {at:?}, expected {expected}", camera.projection.name());
        }
    }
}
