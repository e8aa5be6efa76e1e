//! Small files made here, each using one thing downloaded glTF files use, loaded and checked against the
//! geometry it must produce: quantized attributes, meshopt-compressed views, Draco primitives, GPU
//! instancing, morph targets, skins, texture transforms and emission.

// Helpers outside #[test] functions unwrap too (clippy.toml allows it inside them): a panic is the report.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use ao_viewer::model::gltf_io;
use ao_viewer::model::scene::Scene;
use glam::{Quat, Vec3};
use serde_json::{json, Value};

/// A binary chunk under construction: each push lands on a four-byte boundary and returns where it went.
#[derive(Default)]
struct Bin(Vec<u8>);

impl Bin {
    fn push(&mut self, bytes: &[u8]) -> (usize, usize) {
        while self.0.len() % 4 != 0 {
            self.0.push(0);
        }
        let at = self.0.len();
        self.0.extend_from_slice(bytes);
        (at, bytes.len())
    }
    fn floats(&mut self, v: &[f32]) -> (usize, usize) {
        self.push(&v.iter().flat_map(|f| f.to_le_bytes()).collect::<Vec<u8>>())
    }
}

fn view((offset, length): (usize, usize)) -> Value {
    json!({"buffer": 0, "byteOffset": offset, "byteLength": length})
}

/// Loads `json` with `bin` as its GLB binary chunk (buffer 0).
fn load(mut json: Value, bin: &Bin) -> anyhow::Result<Scene> {
    json["asset"] = json!({"version": "2.0"});
    if json.get("buffers").is_none() {
        json["buffers"] = json!([{"byteLength": bin.0.len()}]);
    }
    let bytes = ao_viewer::model::gltf_write::glb_bytes(&json, &bin.0)?;
    gltf_io::load_slice(&bytes, std::path::Path::new("."), "made.glb".into())
}

/// Every instance's vertices in world space, instance by instance.
fn world_vertices(scene: &Scene) -> Vec<Vec<Vec3>> {
    scene.instances.iter().map(|i| scene.meshes[i.mesh].positions.iter().map(|p| i.world_from_local.transform_point3(Vec3::from(*p))).collect()).collect()
}

fn close(a: Vec3, b: Vec3, tolerance: f32) -> bool {
    (a - b).abs().max_element() <= tolerance
}

#[test]
fn quantized_attributes_read_as_the_floats_they_stand_for() {
    let mut bin = Bin::default();
    // Unnormalized u16 positions scaled by the node (as gltfpack writes them): a unit quad in xz.
    let grid: [[u16; 3]; 4] = [[0, 0, 0], [1000, 0, 0], [1000, 0, 1000], [0, 0, 1000]];
    let positions = bin.push(&grid.iter().flatten().flat_map(|c| c.to_le_bytes()).collect::<Vec<u8>>());
    // Normalized i8 normals, padded to four bytes: (0, 127, 0) is straight up.
    let normals = bin.push(&[0u8, 127, 0, 0].repeat(4));
    // Normalized u16 texture coordinates: 65535 is 1.
    let uv: [[u16; 2]; 4] = [[0, 0], [65535, 0], [65535, 65535], [0, 32768]];
    let uvs = bin.push(&uv.iter().flatten().flat_map(|c| c.to_le_bytes()).collect::<Vec<u8>>());
    let indices = bin.push(&[0u8, 2, 1, 0, 3, 2]);
    // Normalized i16 positions at an 8-byte stride; -32768 clamps to -1 as the spec says.
    let snorm: [[i16; 4]; 3] = [[-32768, 0, 0, 0], [32767, 0, 0, 0], [0, 16384, 0, 0]];
    let snorm_positions = bin.push(&snorm.iter().flatten().flat_map(|c| c.to_le_bytes()).collect::<Vec<u8>>());
    let mut snorm_view = view(snorm_positions);
    snorm_view["byteStride"] = json!(8);
    let json = json!({
        "extensionsUsed": ["KHR_mesh_quantization"], "extensionsRequired": ["KHR_mesh_quantization"],
        "scene": 0, "scenes": [{"nodes": [0, 1]}],
        "nodes": [{"mesh": 0, "scale": [0.001, 0.001, 0.001]}, {"mesh": 1, "translation": [0, 5, 0]}],
        "meshes": [
            {"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}, "indices": 3}]},
            {"primitives": [{"attributes": {"POSITION": 4}}]}
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5123, "count": 4, "type": "VEC3", "min": [0, 0, 0], "max": [1000, 0, 1000]},
            {"bufferView": 1, "componentType": 5120, "normalized": true, "count": 4, "type": "VEC3", "byteOffset": 0},
            {"bufferView": 2, "componentType": 5123, "normalized": true, "count": 4, "type": "VEC2"},
            {"bufferView": 3, "componentType": 5121, "count": 6, "type": "SCALAR"},
            {"bufferView": 4, "componentType": 5122, "normalized": true, "count": 3, "type": "VEC3", "min": [-1, 0, 0], "max": [1, 0.5, 0]}
        ],
        "bufferViews": [view(positions), {"buffer": 0, "byteOffset": normals.0, "byteLength": normals.1, "byteStride": 4}, view(uvs), view(indices), snorm_view]
    });
    let scene = load(json, &bin).unwrap();
    assert_eq!(scene.triangle_count(), 3);
    let world = world_vertices(&scene);
    let quad = [Vec3::ZERO, Vec3::X, Vec3::new(1.0, 0.0, 1.0), Vec3::Z];
    for (got, want) in world[0].iter().zip(quad) {
        assert!(close(*got, want, 1e-6), "{got} != {want}");
    }
    let mesh = &scene.meshes[scene.instances[0].mesh];
    assert!(mesh.normals.iter().all(|n| *n == [0.0, 1.0, 0.0]), "{:?}", mesh.normals);
    assert_eq!(mesh.uvs, vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 32768.0 / 65535.0]]);
    assert_eq!(mesh.indices, vec![0, 2, 1, 0, 3, 2]);
    let tri = [Vec3::new(-1.0, 5.0, 0.0), Vec3::new(1.0, 5.0, 0.0), Vec3::new(0.0, 5.0 + 16384.0 / 32767.0, 0.0)];
    for (got, want) in world[1].iter().zip(tri) {
        assert!(close(*got, want, 1e-6), "{got} != {want}");
    }
}

/// A 5 x 5 grid of vertices on a bumpy surface, and its 32 triangles.
fn grid() -> (Vec<[f32; 3]>, Vec<u32>) {
    let positions = (0..25).map(|i| [(i % 5) as f32, ((i * 7) % 3) as f32 * 0.1, (i / 5) as f32]).collect();
    let mut indices = Vec::new();
    for y in 0..4u32 {
        for x in 0..4u32 {
            let a = y * 5 + x;
            indices.extend([a, a + 5, a + 1, a + 1, a + 5, a + 6]);
        }
    }
    (positions, indices)
}

/// Triangles as sets of corners, each rotated to start at its smallest index (codecs may rotate them).
fn triangles(indices: &[u32]) -> Vec<[u32; 3]> {
    indices
        .chunks_exact(3)
        .map(|t| {
            let k = (0..3).min_by_key(|k| t[*k]).unwrap();
            [t[k], t[(k + 1) % 3], t[(k + 2) % 3]]
        })
        .collect()
}

#[test]
fn meshopt_compressed_views_decode_to_the_original_geometry() {
    let (positions, indices) = grid();
    let normals: Vec<[f32; 4]> = positions.iter().map(|_| [0.0, 0.6, 0.8, 0.0]).collect();
    let oct: Vec<[i8; 4]> = meshopt::encode_filter_oct(&normals, 8);
    let mut bin = Bin::default();
    let vertex_bytes = bin.push(&meshopt::encode_vertex_buffer(&positions).unwrap());
    let normal_bytes = bin.push(&meshopt::encode_vertex_buffer(&oct).unwrap());
    let index_bytes = bin.push(&meshopt::encode_index_buffer(&indices, positions.len()).unwrap());
    let compressed = |(offset, length): (usize, usize), stride: usize, count: usize, mode: &str, filter: &str| json!({"buffer": 0, "byteOffset": offset, "byteLength": length, "byteStride": stride, "count": count, "mode": mode, "filter": filter});
    let (nv, ni) = (positions.len(), indices.len());
    let json = json!({
        "extensionsUsed": ["EXT_meshopt_compression", "KHR_mesh_quantization"],
        "extensionsRequired": ["EXT_meshopt_compression", "KHR_mesh_quantization"],
        "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1}, "indices": 2}]}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": nv, "type": "VEC3", "min": [0, 0, 0], "max": [4, 0.2, 4]},
            {"bufferView": 1, "componentType": 5120, "normalized": true, "count": nv, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5125, "count": ni, "type": "SCALAR"}
        ],
        "bufferViews": [
            {"buffer": 1, "byteOffset": 0, "byteLength": nv * 12, "byteStride": 12,
             "extensions": {"EXT_meshopt_compression": compressed(vertex_bytes, 12, nv, "ATTRIBUTES", "NONE")}},
            {"buffer": 1, "byteOffset": nv * 12, "byteLength": nv * 4, "byteStride": 4,
             "extensions": {"EXT_meshopt_compression": compressed(normal_bytes, 4, nv, "ATTRIBUTES", "OCTAHEDRAL")}},
            {"buffer": 1, "byteOffset": nv * 16, "byteLength": ni * 4,
             "extensions": {"EXT_meshopt_compression": compressed(index_bytes, 4, ni, "TRIANGLES", "NONE")}}
        ],
        "buffers": [{"byteLength": bin.0.len()}, {"byteLength": nv * 16 + ni * 4, "extensions": {"EXT_meshopt_compression": {"fallback": true}}}]
    });
    let scene = load(json, &bin).unwrap();
    let mesh = &scene.meshes[0];
    assert_eq!(mesh.positions, positions, "the vertex codec is lossless");
    assert_eq!(triangles(&mesh.indices), triangles(&indices));
    for n in &mesh.normals {
        assert!(close(Vec3::from(*n), Vec3::new(0.0, 0.6, 0.8), 0.02), "{n:?}");
    }
}

#[test]
fn a_draco_primitive_decodes_to_the_triangles_it_was_made_from() {
    let (positions, indices) = grid();
    let drc = draco_encode(&positions, &indices, 14);
    let mut bin = Bin::default();
    let at = bin.push(&drc);
    let json = json!({
        "extensionsUsed": ["KHR_draco_mesh_compression"], "extensionsRequired": ["KHR_draco_mesh_compression"],
        "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1,
            "extensions": {"KHR_draco_mesh_compression": {"bufferView": 0, "attributes": {"POSITION": 0}}}}]}],
        "accessors": [
            {"componentType": 5126, "count": positions.len(), "type": "VEC3", "min": [0, 0, 0], "max": [4, 0.2, 4]},
            {"componentType": 5125, "count": indices.len(), "type": "SCALAR"}
        ],
        "bufferViews": [view(at)]
    });
    let scene = load(json, &bin).unwrap();
    let mesh = &scene.meshes[0];
    assert_eq!(mesh.triangle_count(), indices.len() / 3);
    // Draco may reorder vertices: compare the triangles by their corners' positions, within the
    // quantization step (14 bits over a 4-unit extent).
    let step = 4.0 / ((1 << 14) - 1) as f32;
    let corners = |p: &[[f32; 3]], t: &[u32]| -> Vec<[Vec3; 3]> {
        let mut tris: Vec<[Vec3; 3]> = t.chunks_exact(3).map(|c| [0, 1, 2].map(|k| Vec3::from(p[c[k] as usize]))).collect();
        for tri in &mut tris {
            let k = (0..3).min_by(|a, b| tri[*a].to_array().partial_cmp(&tri[*b].to_array()).unwrap()).unwrap();
            tri.rotate_left(k);
        }
        tris.sort_by(|a, b| a[0].to_array().partial_cmp(&b[0].to_array()).unwrap().then(a[1].to_array().partial_cmp(&b[1].to_array()).unwrap()));
        tris
    };
    let round = |tris: Vec<[Vec3; 3]>| tris.into_iter().map(|t| t.map(|v| (v / step).round() * step)).collect::<Vec<_>>();
    let (got, want) = (round(corners(&mesh.positions, &mesh.indices)), round(corners(&positions, &indices)));
    for (g, w) in got.iter().zip(&want) {
        for k in 0..3 {
            assert!(close(g[k], w[k], 1.01 * step), "{g:?} != {w:?}");
        }
    }
}

/// A Draco bitstream of one mesh: float positions quantized to `bits` bits, then its triangles.
fn draco_encode(positions: &[[f32; 3]], indices: &[u32], bits: i32) -> Vec<u8> {
    use draco_core::{DataType, EncoderBuffer, EncoderOptions, GeometryAttributeType, Mesh, MeshEncoder, PointAttribute};
    let mut position = PointAttribute::new();
    position.init(GeometryAttributeType::Position, 3, DataType::Float32, false, positions.len());
    for (i, v) in positions.iter().flatten().enumerate() {
        position.buffer_mut().write(i * 4, &v.to_le_bytes());
    }
    let mut mesh = Mesh::new();
    let id = mesh.add_attribute(position);
    assert_eq!(id, 0, "the test's JSON names attribute 0");
    mesh.set_num_faces(indices.len() / 3);
    mesh.set_faces_from_flat_indices(indices);
    let mut options = EncoderOptions::new();
    options.set_attribute_quantization(id, bits);
    let mut encoder = MeshEncoder::new();
    encoder.set_mesh(mesh);
    let mut buffer = EncoderBuffer::new();
    encoder.encode(&options, &mut buffer).unwrap();
    buffer.data().to_vec()
}

/// One triangle, for the tests that place it.
fn triangle(bin: &mut Bin) -> Value {
    let at = bin.floats(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]);
    json!({"view": view(at), "accessor": {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]}})
}

const TRIANGLE: [Vec3; 3] = [Vec3::ZERO, Vec3::X, Vec3::Y];

#[test]
fn gpu_instancing_places_every_copy() {
    let mut bin = Bin::default();
    let tri = triangle(&mut bin);
    let translations = bin.floats(&[0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 0.0, 3.0]);
    let rotations = bin.floats(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, std::f32::consts::FRAC_1_SQRT_2, std::f32::consts::FRAC_1_SQRT_2, 0.0, 0.0, 0.0, 1.0]);
    let scales = bin.floats(&[1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 2.0, 2.0, 2.0]);
    let json = json!({
        "extensionsUsed": ["EXT_mesh_gpu_instancing"], "extensionsRequired": ["EXT_mesh_gpu_instancing"],
        "scene": 0, "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0, "translation": [0, 10, 0],
                   "extensions": {"EXT_mesh_gpu_instancing": {"attributes": {"TRANSLATION": 1, "ROTATION": 2, "SCALE": 3}}}}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
        "accessors": [tri["accessor"],
            {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5126, "count": 3, "type": "VEC4"},
            {"bufferView": 3, "componentType": 5126, "count": 3, "type": "VEC3"}],
        "bufferViews": [tri["view"], view(translations), view(rotations), view(scales)]
    });
    let scene = load(json, &bin).unwrap();
    assert_eq!(scene.instances.len(), 3);
    assert_eq!(scene.meshes.len(), 1, "the copies share one mesh");
    let up = Vec3::new(0.0, 10.0, 0.0);
    let spin = Quat::from_rotation_z(std::f32::consts::FRAC_PI_2);
    let want: Vec<Vec<Vec3>> = vec![
        TRIANGLE.iter().map(|v| *v + up).collect(),
        TRIANGLE.iter().map(|v| spin * *v + up + Vec3::X * 2.0).collect(),
        TRIANGLE.iter().map(|v| *v * 2.0 + up + Vec3::Z * 3.0).collect(),
    ];
    for (got, want) in world_vertices(&scene).iter().zip(&want) {
        for (g, w) in got.iter().zip(want) {
            assert!(close(*g, *w, 1e-5), "{g} != {w}");
        }
    }
}

#[test]
fn morph_targets_blend_at_the_mesh_and_the_node_weights() {
    let mut bin = Bin::default();
    let tri = triangle(&mut bin);
    let lift_top = bin.floats(&[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 2.0]);
    let lift_right = bin.floats(&[0.0, 0.0, 0.0, 0.0, 0.0, 4.0, 0.0, 0.0, 0.0]);
    let target = |v: usize| json!({"bufferView": v, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [0, 0, 4]});
    let json = json!({
        "scene": 0, "scenes": [{"nodes": [0, 1]}],
        "nodes": [{"mesh": 0}, {"mesh": 0, "weights": [0.0, 0.25], "translation": [5, 0, 0]}],
        "meshes": [{"weights": [0.5, 0.0], "primitives": [{"attributes": {"POSITION": 0}, "targets": [{"POSITION": 1}, {"POSITION": 2}]}]}],
        "accessors": [tri["accessor"], target(1), target(2)],
        "bufferViews": [tri["view"], view(lift_top), view(lift_right)]
    });
    let scene = load(json, &bin).unwrap();
    let world = world_vertices(&scene);
    assert_eq!(world.len(), 2);
    let mesh_weights = [Vec3::ZERO, Vec3::X, Vec3::new(0.0, 1.0, 1.0)];
    let node_weights = [Vec3::new(5.0, 0.0, 0.0), Vec3::new(6.0, 0.0, 1.0), Vec3::new(5.0, 1.0, 0.0)];
    for (got, want) in world.iter().zip([mesh_weights, node_weights]) {
        for (g, w) in got.iter().zip(want) {
            assert!(close(*g, w, 1e-6), "{g} != {w}");
        }
    }
}

#[test]
fn a_skin_bends_a_strip_at_its_joint() {
    let mut bin = Bin::default();
    // Three rows of two vertices at y = 0, 1, 2: the bottom row follows joint 0, the others joint 1.
    let positions = bin.floats(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 0.0, 2.0, 0.0, 1.0, 2.0, 0.0]);
    let indices = bin.push(&[0u16, 1, 3, 0, 3, 2, 2, 3, 5, 2, 5, 4].iter().flat_map(|i| i.to_le_bytes()).collect::<Vec<u8>>());
    let joints = bin.push(&[[0u8, 0, 0, 0], [0, 0, 0, 0], [1, 0, 0, 0], [1, 0, 0, 0], [1, 0, 0, 0], [1, 0, 0, 0]].concat());
    let weights = bin.floats(&[1.0, 0.0, 0.0, 0.0].repeat(6));
    // Joint 1 sits at y = 1 in its bind pose; its inverse bind matrix takes it back to the origin.
    let mut inverse_binds = glam::Mat4::IDENTITY.to_cols_array().to_vec();
    inverse_binds.extend(glam::Mat4::from_translation(Vec3::new(0.0, -1.0, 0.0)).to_cols_array());
    let inverse_binds = bin.floats(&inverse_binds);
    let half = std::f32::consts::FRAC_1_SQRT_2;
    let json = json!({
        "scene": 0, "scenes": [{"nodes": [0, 1]}],
        // The skinned node's own translation must not apply.
        "nodes": [{"mesh": 0, "skin": 0, "translation": [100, 0, 0]}, {"children": [2]}, {"translation": [0, 1, 0], "rotation": [0, 0, half, half]}],
        "skins": [{"joints": [1, 2], "inverseBindMatrices": 4}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "JOINTS_0": 2, "WEIGHTS_0": 3}, "indices": 1}]}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 6, "type": "VEC3", "min": [0, 0, 0], "max": [1, 2, 0]},
            {"bufferView": 1, "componentType": 5123, "count": 12, "type": "SCALAR"},
            {"bufferView": 2, "componentType": 5121, "count": 6, "type": "VEC4"},
            {"bufferView": 3, "componentType": 5126, "count": 6, "type": "VEC4"},
            {"bufferView": 4, "componentType": 5126, "count": 2, "type": "MAT4"}
        ],
        "bufferViews": [view(positions), view(indices), view(joints), view(weights), view(inverse_binds)]
    });
    let scene = load(json, &bin).unwrap();
    assert!(!scene.skipped.iter().any(|s| s.contains("skin")), "{:?}", scene.skipped);
    // Joint 1 turns the upper rows a quarter turn about z around (0, 1): (x, 1) goes to (0, 1 + x), and
    // (x, 2) to (-1, 1 + x).
    let want = [Vec3::ZERO, Vec3::X, Vec3::new(0.0, 1.0, 0.0), Vec3::new(0.0, 2.0, 0.0), Vec3::new(-1.0, 1.0, 0.0), Vec3::new(-1.0, 2.0, 0.0)];
    let world = world_vertices(&scene);
    for (g, w) in world[0].iter().zip(want) {
        assert!(close(*g, w, 1e-5), "{g} != {w}: {:?}", world[0]);
    }
}

#[test]
fn a_required_texture_transform_moves_the_texture_coordinates() {
    let mut bin = Bin::default();
    let tri = triangle(&mut bin);
    let uvs = bin.floats(&[0.0, 0.0, 1.0, 0.0, 0.0, 1.0]);
    let mut png = Vec::new();
    image::RgbaImage::from_pixel(2, 2, image::Rgba([200, 100, 50, 255])).write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png).unwrap();
    let png = bin.push(&png);
    let transform = |rotation: f32| json!({"KHR_texture_transform": {"offset": [0.5, 0.0], "rotation": rotation, "scale": [2.0, 3.0]}});
    let json = json!({
        "extensionsUsed": ["KHR_texture_transform"], "extensionsRequired": ["KHR_texture_transform"],
        "scene": 0, "scenes": [{"nodes": [0, 1]}], "nodes": [{"mesh": 0}, {"mesh": 1}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "material": 0}]},
                   {"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "material": 1}]}],
        "materials": [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0, "extensions": transform(0.0)}}},
                      {"pbrMetallicRoughness": {"baseColorTexture": {"index": 0, "extensions": transform(std::f32::consts::FRAC_PI_2)}}}],
        "textures": [{"source": 0}], "images": [{"bufferView": 2, "mimeType": "image/png"}],
        "accessors": [tri["accessor"], {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC2"}],
        "bufferViews": [tri["view"], view(uvs), view(png)]
    });
    let scene = load(json, &bin).unwrap();
    let uv = |i: usize| scene.meshes[scene.instances[i].mesh].uvs.clone();
    // Scaled by (2, 3), then offset by (0.5, 0).
    assert_eq!(uv(0), vec![[0.5, 0.0], [2.5, 0.0], [0.5, 3.0]]);
    // A quarter turn: u' = v s_v + 0.5, v' = -u s_u (the extension's rotation, counter-clockwise in UV).
    for (got, want) in uv(1).iter().zip([[0.5, 0.0], [0.5, -2.0], [3.5, 0.0]]) {
        assert!((got[0] - want[0]).abs() < 1e-6 && (got[1] - want[1]).abs() < 1e-6, "{got:?} != {want:?}");
    }
    assert_eq!(scene.textures.len(), 1);
}

#[test]
fn an_unknown_required_extension_is_refused_by_name() {
    let json = json!({"extensionsUsed": ["EXT_made_up"], "extensionsRequired": ["EXT_made_up"], "scenes": [{"nodes": []}]});
    let err = format!("{:#}", load(json, &Bin::default()).unwrap_err());
    assert!(err.contains("EXT_made_up") && err.contains("not supported"), "{err}");
}

#[test]
fn required_shading_extensions_draw_with_the_core_material_and_say_so() {
    let mut bin = Bin::default();
    let tri = triangle(&mut bin);
    let json = json!({
        "extensionsUsed": ["KHR_materials_clearcoat", "KHR_materials_pbrSpecularGlossiness"],
        "extensionsRequired": ["KHR_materials_clearcoat", "KHR_materials_pbrSpecularGlossiness"],
        "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
        "accessors": [tri["accessor"]], "bufferViews": [tri["view"]]
    });
    let scene = load(json, &bin).unwrap();
    assert_eq!(scene.triangle_count(), 1);
    for ext in ["KHR_materials_clearcoat", "KHR_materials_pbrSpecularGlossiness"] {
        assert!(scene.skipped.iter().any(|s| s.contains(ext) && s.contains("core material")), "{:?}", scene.skipped);
    }
}

#[test]
fn vertex_colours_and_sampler_modes_are_read() {
    let mut bin = Bin::default();
    let tri = triangle(&mut bin);
    // Normalized u8 RGB colours (VEC3: alpha is 1) on one primitive, float RGBA on the other.
    let rgb = bin.push(&[255u8, 0, 0, 0, 255, 0, 0, 0, 255]);
    let rgba = bin.floats(&[0.5, 0.5, 0.5, 0.25, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 1.0]);
    let json = json!({
        "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "COLOR_0": 1}, "material": 0}, {"attributes": {"POSITION": 0, "COLOR_0": 2}, "material": 1}]}],
        "materials": [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}, {"pbrMetallicRoughness": {"baseColorTexture": {"index": 1}}}],
        "samplers": [{"wrapS": 33071, "wrapT": 33648, "magFilter": 9728, "minFilter": 9984}, {}],
        "textures": [{"source": 0, "sampler": 0}, {"source": 0, "sampler": 1}],
        "images": [{"uri": "missing.png"}],
        "accessors": [tri["accessor"],
            {"bufferView": 1, "componentType": 5121, "normalized": true, "count": 3, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5126, "count": 3, "type": "VEC4"}],
        "bufferViews": [tri["view"], view(rgb), view(rgba)]
    });
    let scene = load(json, &bin).unwrap();
    assert_eq!(scene.meshes[0].colors, vec![[1.0, 0.0, 0.0, 1.0], [0.0, 1.0, 0.0, 1.0], [0.0, 0.0, 1.0, 1.0]]);
    assert_eq!(scene.meshes[1].colors[0], [0.5, 0.5, 0.5, 0.25]);
    let geometry = scene.world_geometry();
    assert!(geometry.vertices.iter().any(|v| v.color == [0.0, 1.0, 0.0, 1.0]));
    use ao_truth::Wrap;
    use ao_viewer::model::scene::Sampler;
    assert_eq!(scene.materials[0].sampler, Sampler { wrap: [Wrap::Clamp, Wrap::Mirror], nearest_mag: true, nearest_min: true });
    assert_eq!(scene.materials[1].sampler, Sampler::default());
    assert_eq!(scene.materials[1].sampler.wrap, [Wrap::Repeat; 2]);
}

#[test]
fn a_scene_without_nodes_and_a_texture_named_only_by_an_extension_are_read() {
    let mut bin = Bin::default();
    let tri = triangle(&mut bin);
    let json = json!({
        "extensionsUsed": ["KHR_texture_basisu"], "extensionsRequired": ["KHR_texture_basisu"],
        "scene": 1, "scenes": [{"name": "empty"}, {"nodes": [0]}], "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "material": 0}]}],
        "materials": [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}],
        "textures": [{"extensions": {"KHR_texture_basisu": {"source": 0}}}],
        "images": [{"uri": "data:image/ktx2;base64,q0tUWCAyMLsNChoK", "mimeType": "image/ktx2"}],
        "accessors": [tri["accessor"]], "bufferViews": [tri["view"]]
    });
    let scene = load(json, &bin).unwrap();
    assert_eq!(scene.triangle_count(), 1);
    assert!(scene.skipped.iter().any(|s| s.contains("unreadable texture")), "{:?}", scene.skipped);
    assert!(scene.skipped.iter().any(|s| s.contains("KHR_texture_basisu")), "{:?}", scene.skipped);
}

#[test]
fn emission_reads_its_strength_and_its_own_texture_coordinates() {
    let mut bin = Bin::default();
    let tri = triangle(&mut bin);
    let uv0 = bin.floats(&[0.0, 0.0, 1.0, 0.0, 0.0, 1.0]);
    let uv1 = bin.floats(&[0.25, 0.25, 0.75, 0.25, 0.25, 0.75]);
    let mut png = Vec::new();
    image::RgbaImage::from_pixel(2, 2, image::Rgba([255, 128, 0, 255])).write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png).unwrap();
    let png = bin.push(&png);
    let shifted = json!({"KHR_texture_transform": {"offset": [1.0, 0.0], "scale": [2.0, 2.0]}});
    let json = json!({
        "extensionsUsed": ["KHR_materials_emissive_strength", "KHR_texture_transform"],
        "extensionsRequired": ["KHR_materials_emissive_strength"],
        "scene": 0, "scenes": [{"nodes": [0, 1]}], "nodes": [{"mesh": 0}, {"mesh": 1}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1, "TEXCOORD_1": 2}, "material": 0}]},
                   {"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1, "TEXCOORD_1": 2}, "material": 1}]}],
        "materials": [
            // The base colour reads set 0; the emission set 1, transformed, at four times its factor.
            {"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}},
             "emissiveFactor": [1.0, 0.5, 0.25], "emissiveTexture": {"index": 0, "texCoord": 1, "extensions": shifted},
             "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 4.0}}},
            // No base colour texture: the vertices carry the emission's coordinates.
            {"emissiveFactor": [0.0, 1.0, 0.0], "emissiveTexture": {"index": 0, "texCoord": 1}}],
        "textures": [{"source": 0}], "images": [{"bufferView": 3, "mimeType": "image/png"}],
        "accessors": [tri["accessor"], {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC2"},
                      {"bufferView": 2, "componentType": 5126, "count": 3, "type": "VEC2"}],
        "bufferViews": [tri["view"], view(uv0), view(uv1), view(png)]
    });
    let scene = load(json, &bin).unwrap();
    assert!(!scene.skipped.iter().any(|s| s.contains("emissive")), "{:?}", scene.skipped);
    assert_eq!(scene.materials[0].emissive, [4.0, 2.0, 1.0]);
    assert_eq!(scene.materials[0].emissive_texture, Some(0));
    assert_eq!(scene.materials[1].emissive, [0.0, 1.0, 0.0]);
    assert!(scene.has_emission());
    let mesh = |i: usize| &scene.meshes[scene.instances[i].mesh];
    assert_eq!(mesh(0).uvs, vec![[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]);
    assert_eq!(mesh(0).emissive_uvs, vec![[1.5, 0.5], [2.5, 0.5], [1.5, 1.5]]);
    assert_eq!(mesh(1).uvs, vec![[0.25, 0.25], [0.75, 0.25], [0.25, 0.75]]);
    assert!(mesh(1).emissive_uvs.is_empty());
    // The vertices the G-buffer draws carry each set where it belongs.
    let geometry = scene.world_geometry();
    assert!(geometry.vertices.iter().any(|v| v.uv == [1.0, 0.0] && v.emissive_uv == [2.5, 0.5]));
    assert!(geometry.vertices.iter().any(|v| v.uv == [0.75, 0.25] && v.emissive_uv == [0.75, 0.25]));
}

#[test]
fn a_normal_map_loads_linear_with_its_scale_and_tangents_from_the_file_or_mikktspace() {
    let mut bin = Bin::default();
    let tri = triangle(&mut bin);
    // The triangle lies in xy facing +z; u runs along +y here, so generated tangents point along +y.
    let uvs = bin.floats(&[0.0, 0.0, 0.0, 1.0, 1.0, 0.0]);
    let normals = bin.floats(&[0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0]);
    let tangents = bin.floats(&[1.0, 0.0, 0.0, -1.0, 1.0, 0.0, 0.0, -1.0, 1.0, 0.0, 0.0, -1.0]);
    let mut png = Vec::new();
    image::RgbaImage::from_pixel(1, 1, image::Rgba([128, 128, 255, 255])).write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png).unwrap();
    let png = bin.push(&png);
    let attributes = |tangent: bool| {
        let mut a = json!({"POSITION": 0, "NORMAL": 2, "TEXCOORD_0": 1});
        if tangent {
            a["TANGENT"] = json!(3);
        }
        a
    };
    let json = json!({
        "scene": 0, "scenes": [{"nodes": [0, 1]}], "nodes": [{"mesh": 0}, {"mesh": 1}],
        "meshes": [{"primitives": [{"attributes": attributes(false), "material": 0}]},
                   {"primitives": [{"attributes": attributes(true), "material": 0}]}],
        "materials": [{"normalTexture": {"index": 0, "scale": 0.5}}],
        "textures": [{"source": 0}], "images": [{"bufferView": 4, "mimeType": "image/png"}],
        "accessors": [tri["accessor"], {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC2"},
                      {"bufferView": 2, "componentType": 5126, "count": 3, "type": "VEC3"},
                      {"bufferView": 3, "componentType": 5126, "count": 3, "type": "VEC4"}],
        "bufferViews": [tri["view"], view(uvs), view(normals), view(tangents), view(png)]
    });
    let scene = load(json, &bin).unwrap();
    let m = &scene.materials[0];
    assert_eq!((m.normal_texture, m.normal_scale), (Some(0), 0.5));
    assert!(scene.textures[0].linear, "a normal map is data, not sRGB colour");
    assert!(scene.has_normal_maps());
    let mesh = |i: usize| &scene.meshes[scene.instances[i].mesh];
    // n × t = -x runs towards decreasing v, up the image: glTF's bitangent, so w = 1.
    for t in &mesh(0).tangents {
        assert!(t[0].abs() < 1e-5 && (t[1] - 1.0).abs() < 1e-5 && t[2].abs() < 1e-5 && t[3] == 1.0, "generated {t:?}");
    }
    assert_eq!(mesh(0).tangents.len(), 3);
    assert_eq!(mesh(1).tangents, vec![[1.0, 0.0, 0.0, -1.0]; 3], "the file's tangents are kept");
    assert!(scene.skipped.iter().any(|s| s.contains("MikkTSpace")), "{:?}", scene.skipped);
}
