//! Scenes built in code for the integration tests.
#![allow(dead_code)]

use ao_viewer::model::scene::{Instance, Material, Mesh, Scene};
use glam::Mat4;

/// A quad from four corners (counter-clockwise seen from the side `normal` points to).
pub fn quad(name: &str, corners: [[f32; 3]; 4], normal: [f32; 3]) -> Mesh {
    Mesh { name: name.into(), positions: corners.to_vec(), normals: vec![normal; 4], uvs: vec![[0.0, 0.0]; 4], indices: vec![0, 1, 2, 0, 2, 3], material: 0 }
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
