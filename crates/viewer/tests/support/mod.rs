//! Scenes built in code for the integration tests, and a viewer without a window.
#![allow(dead_code)]

use ao_viewer::model::scene::{Instance, Material, Mesh, Scene};
use glam::Mat4;

/// A quad from four corners (counter-clockwise seen from the side `normal` points to).
pub fn quad(name: &str, corners: [[f32; 3]; 4], normal: [f32; 3]) -> Mesh {
    Mesh {
        name: name.into(),
        positions: corners.to_vec(),
        normals: vec![normal; 4],
        uvs: vec![[0.0, 0.0]; 4],
        indices: vec![0, 1, 2, 0, 2, 3],
        material: 0,
        ..Default::default()
    }
}

/// A floor (y = 0) and one wall at x = 0 facing +x, or two walls (x = 0 and z = 0) meeting in a corner at
/// the origin, each `2 s` across, in one grey material.
pub fn corner(walls: usize, s: f32) -> Scene {
    let mut meshes = vec![
        quad("floor", [[-s, 0.0, s], [s, 0.0, s], [s, 0.0, -s], [-s, 0.0, -s]], [0.0, 1.0, 0.0]),
        quad("wall x", [[0.0, 0.0, s], [0.0, 0.0, -s], [0.0, s, -s], [0.0, s, s]], [1.0, 0.0, 0.0]),
    ];
    if walls == 2 {
        meshes.push(quad("wall z", [[-s, 0.0, 0.0], [s, 0.0, 0.0], [s, s, 0.0], [-s, s, 0.0]], [0.0, 0.0, 1.0]));
    }
    Scene {
        name: "corner".into(),
        instances: (0..meshes.len()).map(|mesh| Instance { mesh, world_from_local: Mat4::IDENTITY }).collect(),
        meshes,
        materials: vec![Material::plain("grey", [0.5, 0.5, 0.5, 1.0])],
        ..Default::default()
    }
}

/// A viewer of the built-in scene at 320x180 with one frame rendered; `None` without a GPU adapter
/// (`GpuContext::for_tests` says so, and fails under CI). The callers allow `unwrap`.
pub fn viewer() -> Option<ao_viewer::window::viewer::Viewer> {
    use ao_viewer::window::viewer::{Viewer, WindowOptions};
    let ctx = ao_core::gpu::GpuContext::for_tests()?;
    let args = WindowOptions {
        scene: ao_viewer::measure::session::SceneSpec::builtin(),
        size: (320, 180),
        view: ao_viewer::model::view::ViewSpec::single(ao_viewer::gpu::render::View::Lit),
        right_method: None,
        screenshot: None,
        frames: 1,
        screenshot_dir: None,
    };
    // Past the adapter, a failure is the test's failure, not a skip.
    let mut v = Viewer::new(ao_viewer::gpu::render::Renderer::new(ctx).unwrap(), &args).unwrap();
    v.ensure_targets(320, 180);
    v.render().unwrap();
    Some(v)
}

/// A scratch folder for one viewer test.
pub fn tempdir(name: &str) -> ao_viewer::files::scratch::Scratch {
    ao_viewer::files::scratch::Scratch::new(&format!("state-{name}"))
}

/// `scene` rendered from `camera` at `size` x `size` into the linear image of `view` (what an EXR holds);
/// the callers allow `unwrap`.
pub fn render_linear(
    renderer: &mut ao_viewer::gpu::render::Renderer,
    scene: &Scene,
    camera: &ao_viewer::model::camera::Camera,
    view: ao_viewer::gpu::render::View,
    size: u32,
) -> ao_viewer::files::output::ViewImage {
    use ao_viewer::gpu::render::{FrameTargets, GpuScene, Present, ViewSpec};
    let gpu = GpuScene::new(renderer, scene);
    let params = scene.default_params();
    let targets = FrameTargets::new(&renderer.ctx.device, size, size, params.guard_band_px);
    renderer.render(&gpu, camera, &params, &ViewSpec::single(view), &targets, Present::Linear).unwrap();
    ao_viewer::gpu::readback::read_linear(renderer, &targets, view).unwrap()
}

/// Traces a classic AO reference of `v`'s view at 8 rays per pixel and waits for it.
pub fn traced(v: &mut ao_viewer::window::viewer::Viewer) {
    v.start_reference(ao_truth::Kind::Ao, 8).unwrap();
    while v.finished_reference().is_none() {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
}

/// A glTF file of one buffer built from its accessors' data: each (bytes, accessor JSON without its
/// bufferView) becomes one view and one accessor, in order.
pub fn gltf_file(dir: &std::path::Path, name: &str, body: &str, data: &[(Vec<u8>, &str)]) -> std::path::PathBuf {
    let mut bin = Vec::new();
    let (mut views, mut accessors) = (Vec::new(), Vec::new());
    for (i, (bytes, accessor)) in data.iter().enumerate() {
        while bin.len() % 4 != 0 {
            bin.push(0);
        }
        views.push(format!(r#"{{"buffer": 0, "byteOffset": {}, "byteLength": {}}}"#, bin.len(), bytes.len()));
        accessors.push(format!(r#"{{"bufferView": {i}, {accessor}}}"#));
        bin.extend_from_slice(bytes);
    }
    std::fs::write(dir.join(format!("{name}.bin")), &bin).unwrap();
    let json = format!(
        r#"{{"asset": {{"version": "2.0"}}, "scene": 0, {body}, "buffers": [{{"uri": "{name}.bin", "byteLength": {}}}], "bufferViews": [{}], "accessors": [{}]}}"#,
        bin.len(),
        views.join(", "),
        accessors.join(", ")
    );
    let path = dir.join(format!("{name}.gltf"));
    std::fs::write(&path, json).unwrap();
    path
}

pub fn f32_bytes(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}
