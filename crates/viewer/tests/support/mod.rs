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
