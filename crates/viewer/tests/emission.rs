//! Emissive materials on the GPU: the lit views add the emitted radiance to the lit surface, unoccluded,
//! and the AO, the other surfaces and scenes without emission are drawn as before.

// The helper outside the #[test] function unwraps too (clippy.toml allows it inside them): a panic is the report.
#![allow(clippy::unwrap_used)]

use ao_viewer::gpu::render::{Renderer, View};
use ao_viewer::model::scene::{Instance, Material, Mesh, Scene};

mod support;

const SIZE: u32 = 64;

/// Two unit quads facing the camera, left (material 0) and right (material 1), and a floor under both
/// (material 1), so that the AO has something to show.
fn scene(emissive: [f32; 3], unlit: bool) -> Scene {
    let quad = |x: f32| Mesh {
        name: format!("quad {x}"),
        positions: vec![[x - 0.5, -0.5, 0.0], [x + 0.5, -0.5, 0.0], [x + 0.5, 0.5, 0.0], [x - 0.5, 0.5, 0.0]],
        normals: vec![[0.0, 0.0, 1.0]; 4],
        indices: vec![0, 1, 2, 0, 2, 3],
        material: usize::from(x > 0.0),
        ..Default::default()
    };
    let floor = Mesh {
        name: "floor".into(),
        positions: vec![[-3.0, -0.5, 2.0], [3.0, -0.5, 2.0], [3.0, -0.5, -2.0], [-3.0, -0.5, -2.0]],
        normals: vec![[0.0, 1.0, 0.0]; 4],
        indices: vec![0, 1, 2, 0, 2, 3],
        material: 1,
        ..Default::default()
    };
    let grey = [0.5, 0.5, 0.5, 1.0];
    let glowing = Material { emissive, unlit, ..Material::plain("glowing", grey) };
    let instances = (0..3).map(|mesh| Instance { mesh, world_from_local: glam::Mat4::IDENTITY }).collect();
    Scene {
        name: "quads".into(),
        meshes: vec![quad(-0.6), quad(0.6), floor],
        instances,
        materials: vec![glowing, Material::plain("grey", grey)],
        ..Default::default()
    }
}

/// The linear image of `view`, as RGB per pixel.
fn render(renderer: &mut Renderer, scene: &Scene, view: View) -> Vec<[f32; 3]> {
    let camera = ao_viewer::model::camera::Camera {
        near: Some(0.5),
        far: Some(20.0),
        ..ao_viewer::model::camera::Camera::look_at([0.0, 0.3, 3.0], [0.0, 0.0, 0.0], 50.0)
    };
    let image = support::render_linear(renderer, scene, &camera, view, SIZE);
    // One channel (the AO views) is read as grey.
    image.data.chunks_exact(image.channels).map(|c| [c[0], c[1 % c.len()], c[2 % c.len()]]).collect()
}

#[test]
fn emission_adds_to_the_lit_views_and_leaves_the_ao_and_other_surfaces_alone() {
    let Some(ctx) = ao_core::gpu::GpuContext::for_tests() else { return };
    let mut renderer = Renderer::new(ctx).unwrap();
    let emitted = [2.0, 0.5, 0.0];
    assert!(scene(emitted, false).has_emission() && !scene([0.0; 3], false).has_emission());
    // Pixels at the centres of the left (glowing) and right quads.
    let (left, right) = ((SIZE / 2) * SIZE + SIZE / 2 - 14, (SIZE / 2) * SIZE + SIZE / 2 + 14);
    for view in [View::Lit, View::Env] {
        let dark = render(&mut renderer, &scene([0.0; 3], false), view);
        let glowing = render(&mut renderer, &scene(emitted, false), view);
        for c in 0..3 {
            let added = glowing[left as usize][c] - dark[left as usize][c];
            assert!((added - emitted[c]).abs() < 2e-3, "{view:?}: the glowing quad adds {added} in channel {c}, not {}", emitted[c]);
        }
        assert_eq!(glowing[right as usize], dark[right as usize], "{view:?}: the quad without emission changed");
        let changed = glowing.iter().zip(&dark).enumerate().filter(|(_, (a, b))| a != b).map(|(i, _)| i as u32).collect::<Vec<_>>();
        assert!(changed.iter().all(|i| (i % SIZE) < SIZE / 2), "{view:?}: pixels right of the middle changed");
    }
    // The AO reads the geometry alone.
    assert_eq!(render(&mut renderer, &scene(emitted, false), View::Ao), render(&mut renderer, &scene([0.0; 3], false), View::Ao));
    // An unlit material shows its base colour alone: its emission is not drawn.
    let unlit = scene(emitted, true);
    assert!(!unlit.has_emission());
    let shown = render(&mut renderer, &unlit, View::Lit)[left as usize];
    assert!(shown.iter().all(|c| (c - 0.5).abs() < 0.006), "an unlit emissive quad shows {shown:?}");
}
