//! The built-in scene, generated in code to show ambient obscurance where it matters: an inner room corner,
//! steps against the wall, a column, spheres and boxes resting on the floor, and a narrow gap between two
//! blocks; rough, glossy and metal materials. Units are metres, +y is up. Meshes are reused by several instances so that exporting it
//! exercises node transforms and instancing.

use glam::{Mat4, Quat, Vec3};

use crate::model::scene::{Instance, Material, Mesh, Scene};

fn unit_box(name: &str, material: usize) -> Mesh {
    // Flat-shaded: four vertices per face so every face keeps its own normal.
    let mut m = Mesh { name: name.into(), material, ..Default::default() };
    // (outward normal, the face's up direction)
    let faces: [(Vec3, Vec3); 6] =
        [(Vec3::X, Vec3::Y), (Vec3::NEG_X, Vec3::Y), (Vec3::Y, Vec3::Z), (Vec3::NEG_Y, Vec3::NEG_Z), (Vec3::Z, Vec3::Y), (Vec3::NEG_Z, Vec3::Y)];
    for (n, up) in faces {
        let right = up.cross(n);
        let base = m.positions.len() as u32;
        for (su, sv) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
            let p = 0.5 * (n + right * su + up * sv);
            m.positions.push(p.to_array());
            m.normals.push(n.to_array());
        }
        m.indices.extend([base, base + 1, base + 2, base, base + 2, base + 3]);
    }
    m
}

fn unit_sphere(name: &str, material: usize, rings: u32, segments: u32) -> Mesh {
    let mut m = Mesh { name: name.into(), material, ..Default::default() };
    for r in 0..=rings {
        let theta = std::f32::consts::PI * r as f32 / rings as f32;
        for s in 0..=segments {
            let phi = std::f32::consts::TAU * s as f32 / segments as f32;
            let n = Vec3::new(theta.sin() * phi.cos(), theta.cos(), -theta.sin() * phi.sin());
            m.positions.push(n.to_array());
            m.normals.push(n.to_array());
        }
    }
    let row = segments + 1;
    for r in 0..rings {
        for s in 0..segments {
            let a = r * row + s;
            let b = a + row;
            if r != 0 {
                m.indices.extend([a, b, a + 1]);
            }
            if r != rings - 1 {
                m.indices.extend([a + 1, b, b + 1]);
            }
        }
    }
    m
}

/// A closed cylinder of radius 1 from y = 0 to y = 1.
fn unit_cylinder(name: &str, material: usize, segments: u32) -> Mesh {
    let mut m = Mesh { name: name.into(), material, ..Default::default() };
    for s in 0..=segments {
        let phi = std::f32::consts::TAU * s as f32 / segments as f32;
        let n = Vec3::new(phi.cos(), 0.0, -phi.sin());
        for y in [0.0, 1.0] {
            m.positions.push((n + Vec3::Y * y).to_array());
            m.normals.push(n.to_array());
        }
    }
    for s in 0..segments {
        let a = 2 * s;
        m.indices.extend([a, a + 2, a + 1, a + 1, a + 2, a + 3]);
    }
    for (y, n) in [(0.0, Vec3::NEG_Y), (1.0, Vec3::Y)] {
        let centre = m.positions.len() as u32;
        m.positions.push([0.0, y, 0.0]);
        m.normals.push(n.to_array());
        for s in 0..=segments {
            let phi = std::f32::consts::TAU * s as f32 / segments as f32;
            m.positions.push([phi.cos(), y, -phi.sin()]);
            m.normals.push(n.to_array());
        }
        for s in 0..segments {
            let (a, b) = (centre + 1 + s, centre + 2 + s);
            if y > 0.5 {
                m.indices.extend([centre, a, b]);
            } else {
                m.indices.extend([centre, b, a]);
            }
        }
    }
    m
}

const WALL: [f32; 4] = [0.85, 0.82, 0.76, 1.0];
const FLOOR: [f32; 4] = [0.62, 0.62, 0.64, 1.0];
const RED: [f32; 4] = [0.70, 0.22, 0.18, 1.0];
const BLUE: [f32; 4] = [0.22, 0.36, 0.70, 1.0];
const SAND: [f32; 4] = [0.78, 0.66, 0.45, 1.0];

fn place(center: Vec3, size: Vec3, yaw_deg: f32) -> Mat4 {
    Mat4::from_scale_rotation_translation(size, Quat::from_rotation_y(yaw_deg.to_radians()), center)
}

/// The built-in scene: about 10 m across.
pub fn scene() -> Scene {
    // Rough walls and floor, painted boxes, glossy spheres and a metal column: the lit frame then shows
    // how AO meets diffuse light, specular light and a metal (which has no diffuse light at all).
    let materials = vec![
        Material::pbr("floor", FLOOR, 0.0, 0.8),
        Material::plain("wall", WALL),
        Material::pbr("red", RED, 0.0, 0.6),
        Material::pbr("blue", BLUE, 0.0, 0.3),
        Material::pbr("sand", SAND, 1.0, 0.35),
    ];
    let meshes =
        vec![unit_box("floor_box", 0), unit_box("wall_box", 1), unit_box("red_box", 2), unit_sphere("blue_sphere", 3, 24, 48), unit_cylinder("column", 4, 40)];
    let (floor, wall, red, sphere, column) = (0, 1, 2, 3, 4);
    let mut instances = Vec::new();
    let mut add = |mesh, world_from_local| instances.push(Instance { mesh, world_from_local });
    // Floor slab, top face at y = 0.
    add(floor, place(Vec3::new(0.0, -0.1, 0.0), Vec3::new(12.0, 0.2, 12.0), 0.0));
    // Back wall and left wall: their meeting line and the floor make the inner room corner at (-5, 0, -4).
    add(wall, place(Vec3::new(0.5, 2.0, -4.1), Vec3::new(11.0, 4.0, 0.2), 0.0));
    add(wall, place(Vec3::new(-5.1, 2.0, 0.9), Vec3::new(0.2, 4.0, 10.0), 0.0));
    // Four steps against the back wall.
    for i in 0..4 {
        let h = 0.25 * (i + 1) as f32;
        let depth = 0.4 * (4 - i) as f32;
        add(wall, place(Vec3::new(2.5, h * 0.5, -4.0 + depth * 0.5), Vec3::new(2.0, h, depth), 0.0));
    }
    // A column standing on the floor.
    add(column, Mat4::from_scale_rotation_translation(Vec3::new(0.35, 3.6, 0.35), Quat::IDENTITY, Vec3::new(-2.6, 0.0, -2.2)));
    // Spheres resting on the floor (centre at their radius).
    for (c, r) in [(Vec3::new(0.3, 0.0, -0.6), 0.7), (Vec3::new(-1.4, 0.0, 1.6), 0.35), (Vec3::new(1.6, 0.0, 1.9), 0.2)] {
        add(sphere, place(c + Vec3::Y * r, Vec3::splat(r), 0.0));
    }
    // Boxes on the floor, one turned.
    add(red, place(Vec3::new(2.6, 0.5, 0.4), Vec3::splat(1.0), 30.0));
    add(red, place(Vec3::new(-4.6, 0.35, 2.6), Vec3::new(0.7, 0.7, 0.7), 0.0));
    // A narrow gap: two blocks 5 cm apart.
    add(red, place(Vec3::new(-2.2, 0.6, 0.6), Vec3::new(0.9, 1.2, 0.9), 0.0));
    add(red, place(Vec3::new(-3.15, 0.6, 0.6), Vec3::new(0.9, 1.2, 0.9), 0.0));
    Scene { name: crate::model::scene::SceneSource::BUILTIN.into(), meshes, instances, materials, ..Default::default() }
}

/// Where an object of the contact scene stands: its kind, its footprint's centre on the floor, the footprint's
/// half extent (0 for the sphere, whose footprint is a point) and its gap above the floor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactObject {
    pub name: &'static str,
    pub centre: [f32; 2],
    pub half_extent: f32,
    pub gap: f32,
}

/// The gap under the hovering objects of the contact scene, metres.
pub const HOVER_GAP: f32 = 0.05;

/// The objects of [`contact_scene`], in a row along x (so that none stands between the camera and another's
/// floor): a unit box, a sphere of radius 0.5 and a slab 1.2 m square and 6 cm thick resting on the floor,
/// then the same three hovering `HOVER_GAP` above it.
pub fn contact_objects() -> Vec<ContactObject> {
    let kinds = [
        ("box resting", 0.5, 0.0),
        ("sphere resting", 0.0, 0.0),
        ("slab resting", 0.6, 0.0),
        ("box hovering", 0.5, HOVER_GAP),
        ("sphere hovering", 0.0, HOVER_GAP),
        ("slab hovering", 0.6, HOVER_GAP),
    ];
    kinds
        .iter()
        .enumerate()
        .map(|(i, (name, half_extent, gap))| ContactObject { name, centre: [-4.0 + 1.6 * i as f32, 0.0], half_extent: *half_extent, gap: *gap })
        .collect()
}

/// The contact-shadow case of the talk's comparison: a floor (top at y = 0, 12 m by 8 m) with a box, a sphere
/// and a thin slab resting on it, and the same three hovering just above it (`contact_objects`).
pub fn contact_scene() -> Scene {
    let materials = vec![Material::plain("floor", FLOOR), Material::plain("red", RED), Material::plain("blue", BLUE), Material::plain("sand", SAND)];
    let meshes = vec![unit_box("floor_box", 0), unit_box("box", 1), unit_sphere("sphere", 2, 32, 64), unit_box("slab", 3)];
    let mut instances = Vec::new();
    instances.push(Instance { mesh: 0, world_from_local: place(Vec3::new(0.0, -0.1, 0.0), Vec3::new(12.0, 0.2, 8.0), 0.0) });
    for o in contact_objects() {
        let [x, z] = o.centre;
        let (mesh, size) = match o.name.split(' ').next() {
            Some("box") => (1, Vec3::splat(1.0)),
            Some("sphere") => (2, Vec3::splat(0.5)),
            _ => (3, Vec3::new(1.2, 0.06, 1.2)),
        };
        // The sphere's mesh has radius 1 (so its scale is the radius); the boxes are unit cubes.
        let half_height = if mesh == 2 { size.y } else { 0.5 * size.y };
        instances.push(Instance { mesh, world_from_local: place(Vec3::new(x, o.gap + half_height, z), size, 0.0) });
    }
    Scene { name: "contact".into(), meshes, instances, materials, ..Default::default() }
}

/// The moving-object case: a floor (top at y = 0, 12 m by 8 m), a wall behind it and a box of 1 m that
/// slides along the floor from x = -3 to x = 3 and back over 4 s (animation "slide"), its contact shadow
/// moving with it; a still column beside its track. Written as a glTF file by `export-builtin --scene
/// sliding-box`, since an animation is a file's (the scene itself is drawn as the animation starts).
pub fn sliding_box() -> (Scene, Vec<crate::model::gltf_write::NodeAnimation>) {
    let materials = vec![Material::pbr("floor", FLOOR, 0.0, 0.8), Material::plain("wall", WALL), Material::pbr("red", RED, 0.0, 0.6)];
    let meshes = vec![unit_box("floor_box", 0), unit_box("wall_box", 1), unit_box("box", 2), unit_cylinder("column", 2, 32)];
    let instances = vec![
        Instance { mesh: 0, world_from_local: place(Vec3::new(0.0, -0.1, 0.0), Vec3::new(12.0, 0.2, 8.0), 0.0) },
        Instance { mesh: 1, world_from_local: place(Vec3::new(0.0, 1.5, -2.1), Vec3::new(12.0, 3.0, 0.2), 0.0) },
        Instance { mesh: 2, world_from_local: place(Vec3::new(-3.0, 0.5, 0.0), Vec3::splat(1.0), 0.0) },
        Instance { mesh: 3, world_from_local: Mat4::from_scale_rotation_translation(Vec3::new(0.3, 2.0, 0.3), Quat::IDENTITY, Vec3::new(0.0, 0.0, -1.2)) },
    ];
    let slide = crate::model::gltf_write::NodeAnimation {
        name: "slide".into(),
        instance: 2,
        times: vec![0.0, 2.0, 4.0],
        channel: crate::model::gltf_write::Channel::Translation(vec![[-3.0, 0.5, 0.0], [3.0, 0.5, 0.0], [-3.0, 0.5, 0.0]]),
    };
    (Scene { name: "sliding box".into(), meshes, instances, materials, ..Default::default() }, vec![slide])
}

/// A grass card's texture: blades that taper to their tips (alpha 1 inside, 0 outside; the card is cut at
/// 0.5), greener towards the tips. 64 x 64, sRGB.
fn blades_texture() -> crate::model::scene::TextureImage {
    let (w, h) = (64u32, 64u32);
    let mut rgba8 = vec![0u8; (w * h * 4) as usize];
    // (centre at the root, lean to the tip, half width at the root), in texture widths.
    let blades = [(0.14, 0.06, 0.07), (0.3, -0.05, 0.06), (0.47, 0.08, 0.08), (0.63, -0.07, 0.06), (0.8, 0.04, 0.07), (0.92, -0.08, 0.05)];
    for y in 0..h {
        // v = 0 at the top of the image (the blades' tips), 1 at the root.
        let up = 1.0 - (y as f32 + 0.5) / h as f32;
        for x in 0..w {
            let u = (x as f32 + 0.5) / w as f32;
            let inside = blades.iter().any(|(c, lean, half)| (u - (c + lean * up * up)).abs() < half * (1.0 - up));
            let i = ((y * w + x) * 4) as usize;
            let g = 0.35 + 0.45 * up;
            rgba8[i..i + 4].copy_from_slice(&[(255.0 * 0.25 * g) as u8, (255.0 * g) as u8, (255.0 * 0.15) as u8, if inside { 255 } else { 0 }]);
        }
    }
    crate::model::scene::TextureImage { name: "blades".into(), width: w, height: h, rgba8, linear: false }
}

/// The talk's foliage case: 48 alpha-tested grass cards (each a double-sided quad whose texture cuts out
/// six blades) standing on a ground slab in front of a wall, swayed by the wind (animation "wind": each
/// card turns about its root, 12 degrees each way, every 2 s, each at its own phase). The cards' cut-out
/// edges and their contact with the ground are what the AO must hold still in motion. Written as a glTF
/// file by `export-builtin --scene foliage`.
pub fn foliage() -> (Scene, Vec<crate::model::gltf_write::NodeAnimation>) {
    use crate::model::gltf_write::{Channel, NodeAnimation};
    let blades = Material { base_color_texture: Some(0), alpha_cutoff: Some(0.5), double_sided: true, ..Material::pbr("grass", [1.0; 4], 0.0, 0.7) };
    let materials = vec![Material::pbr("ground", SAND, 0.0, 0.9), Material::plain("wall", WALL), blades];
    let mut card = Mesh { name: "card".into(), material: 2, ..Default::default() };
    for (x, y) in [(-0.5f32, 0.0f32), (0.5, 0.0), (0.5, 1.0), (-0.5, 1.0)] {
        card.positions.push([x, y, 0.0]);
        card.normals.push([0.0, 0.0, 1.0]);
        card.uvs.push([x + 0.5, 1.0 - y]);
    }
    card.indices = vec![0, 1, 2, 0, 2, 3];
    let meshes = vec![unit_box("ground", 0), unit_box("wall", 1), card];
    let mut instances = vec![
        Instance { mesh: 0, world_from_local: place(Vec3::new(0.0, -0.1, 0.0), Vec3::new(10.0, 0.2, 7.0), 0.0) },
        Instance { mesh: 1, world_from_local: place(Vec3::new(0.0, 1.5, -3.6), Vec3::new(10.0, 3.0, 0.2), 0.0) },
    ];
    let mut animations = Vec::new();
    let times: Vec<f32> = (0..=8).map(|k| 0.25 * k as f32).collect();
    for row in 0..6 {
        for col in 0..8 {
            let i = row * 8 + col;
            // A fixed scatter (no random numbers): rows 0.9 m apart, cards 1 m apart, offset and turned.
            let jitter = ((i * 37) % 11) as f32 / 11.0 - 0.5;
            let at = Vec3::new(-3.5 + col as f32 + 0.4 * jitter, 0.0, -2.6 + 0.9 * row as f32 + 0.3 * jitter);
            let yaw = Quat::from_rotation_y((25.0 * jitter + if (row + col) % 2 == 0 { 15.0 } else { -20.0 }).to_radians());
            let size = Vec3::new(0.9 + 0.3 * jitter, 0.8 + 0.3 * jitter.abs(), 1.0);
            instances.push(Instance { mesh: 2, world_from_local: Mat4::from_scale_rotation_translation(size, yaw, at) });
            let phase = i as f32 * 0.7;
            let rotations =
                times.iter().map(|t| (yaw * Quat::from_rotation_x(12f32.to_radians() * (std::f32::consts::PI * t + phase).sin())).to_array()).collect();
            animations.push(NodeAnimation { name: "wind".into(), instance: instances.len() - 1, times: times.clone(), channel: Channel::Rotation(rotations) });
        }
    }
    let scene = Scene { name: "foliage".into(), meshes, instances, materials, textures: vec![blades_texture()], ..Default::default() };
    (scene, animations)
}

/// The world points of [`angle_scene`] whose AO is compared across camera poses: (name, position); each lies
/// on the floor (normal +y).
pub fn angle_points() -> Vec<(&'static str, [f32; 3])> {
    vec![("crease", [-0.6, 0.0, -1.9]), ("corner", [-1.9, 0.0, -1.9]), ("contact", [1.0, 0.0, 0.0]), ("open floor", [0.3, 0.0, 1.4])]
}

/// The viewing-angle case: a floor, a back wall (z = -2) and a left wall (x = -2) meeting it in an inner
/// corner, and a 0.8 m box resting on the floor at (1, -0.5); `angle_points` lie 10 cm from the back wall
/// (crease), 10 cm from both walls (corner), 10 cm in front of the box (contact) and on open floor.
pub fn angle_scene() -> Scene {
    let materials = vec![Material::plain("floor", FLOOR), Material::plain("wall", WALL), Material::plain("red", RED)];
    let meshes = vec![unit_box("floor_box", 0), unit_box("wall_box", 1), unit_box("box", 2)];
    let instances = vec![
        Instance { mesh: 0, world_from_local: place(Vec3::new(1.0, -0.1, 1.0), Vec3::new(6.0, 0.2, 6.0), 0.0) },
        Instance { mesh: 1, world_from_local: place(Vec3::new(1.0, 1.5, -2.1), Vec3::new(6.0, 3.0, 0.2), 0.0) },
        Instance { mesh: 1, world_from_local: place(Vec3::new(-2.1, 1.5, 1.0), Vec3::new(0.2, 3.0, 6.0), 0.0) },
        Instance { mesh: 2, world_from_local: place(Vec3::new(1.0, 0.4, -0.5), Vec3::splat(0.8), 0.0) },
    ];
    Scene { name: "viewing angle".into(), meshes, instances, materials, ..Default::default() }
}
