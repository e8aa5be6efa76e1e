//! The built-in scene exported as GLB and loaded back, and the real scenes in ../shared/scenes.

// Helpers outside #[test] functions unwrap too (clippy.toml allows it inside them): a panic is the report.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::PathBuf;

use ao_viewer::files::scratch::Scratch;
use ao_viewer::{model::builtin, model::gltf_io};

#[test]
fn exported_builtin_loads_back_identically() {
    let scene = builtin::scene();
    let dir = tempdir();
    let path = dir.join("builtin.glb");
    ao_viewer::model::gltf_write::write_glb(&scene, &path).unwrap();
    let loaded = gltf_io::load(&path).unwrap();
    assert_eq!(loaded.triangle_count(), scene.triangle_count());
    assert_eq!(loaded.instances.len(), scene.instances.len());
    let (a, b) = (scene.bounds(), loaded.bounds());
    assert!((a.min - b.min).length() < 1e-5 && (a.max - b.max).length() < 1e-5, "{a:?} vs {b:?}");
    let (ga, gb) = (scene.world_geometry(), loaded.world_geometry());
    assert_eq!(ga.indices, gb.indices);
    for (x, y) in ga.vertices.iter().zip(&gb.vertices) {
        for k in 0..3 {
            assert!((x.position[k] - y.position[k]).abs() < 1e-5);
            assert!((x.normal[k] - y.normal[k]).abs() < 1e-5);
        }
    }
    let colors = |s: &ao_viewer::model::scene::Scene| ga.draws.iter().map(|d| s.materials[d.material].base_color).collect::<Vec<_>>();
    assert_eq!(colors(&scene), colors(&loaded));
    assert!(loaded.skipped.is_empty(), "{:?}", loaded.skipped);
}

#[test]
fn a_missing_file_and_a_bad_index_are_named() {
    let dir = tempdir();
    let err = format!("{:#}", gltf_io::load(&dir.join("nope.glb")).unwrap_err());
    assert!(err.contains("nope.glb"), "{err}");
    // A .gltf whose index points past its three vertices.
    let bin: Vec<u8> =
        [0f32, 0., 0., 1., 0., 0., 0., 1., 0.].iter().flat_map(|f| f.to_le_bytes()).chain([0u16, 1, 7, 0].iter().flat_map(|i| i.to_le_bytes())).collect();
    let uri = format!("data:application/octet-stream;base64,{}", base64(&bin));
    let json = format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0}}],
      "meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}},"indices":1}}]}}],
      "accessors":[{{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}},{{"bufferView":1,"componentType":5123,"count":3,"type":"SCALAR"}}],
      "bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":36}},{{"buffer":0,"byteOffset":36,"byteLength":6}}],
      "buffers":[{{"byteLength":44,"uri":"{uri}"}}]}}"#
    );
    let path = dir.join("bad_index.gltf");
    std::fs::write(&path, json).unwrap();
    let err = format!("{:#}", gltf_io::load(&path).unwrap_err());
    assert!(err.contains("bad_index.gltf") && err.contains("index 7"), "{err}");
}

fn base64(data: &[u8]) -> String {
    const T: &[u8] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::new();
    for chunk in data.chunks(3) {
        let b = [chunk[0], *chunk.get(1).unwrap_or(&0), *chunk.get(2).unwrap_or(&0)];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for i in 0..4 {
            if i <= chunk.len() {
                out.push(T[(n >> (18 - 6 * i) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

fn tempdir() -> Scratch {
    Scratch::new(&format!("gltf-{:?}", std::thread::current().id()))
}

/// The shared scenes must be present (they are in CI); when they are not, the test fails and says where it
/// looked, rather than passing.
#[test]
fn shared_scenes_load_with_their_triangle_counts() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/scenes");
    assert!(root.is_dir(), "the shared scenes are missing: expected them at {}", root.display());
    // (file, triangles in the file, of which zero-area); triangles of BLEND materials are counted apart
    for (file, triangles, zero_area) in [
        ("cornell_box_mcguire/CornellBox-Original.gltf", 36, 0),
        ("suzanne/Suzanne.glb", 3_936, 0),
        ("flight_helmet/FlightHelmet.gltf", 94_722, 0),
        ("sponza/Sponza.gltf", 262_267, 1),
    ] {
        let path = root.join(file);
        let scene = gltf_io::load(&path).unwrap_or_else(|e| panic!("{file}: {e:#}"));
        let blended = blended_triangles(&path);
        assert_eq!(scene.triangle_count(), triangles - zero_area - blended, "{file}");
        assert_eq!(scene.blended_triangle_count(), blended, "{file}: see-through triangles");
        let dropped = scene.skipped.iter().find_map(|s| s.strip_suffix(" zero-area triangles (dropped)")).map(|n| n.parse::<usize>().unwrap()).unwrap_or(0);
        assert_eq!(dropped, zero_area, "{file}: zero-area triangles noted: {:?}", scene.skipped);
        assert!(scene.bounds().is_valid(), "{file}: bounds");
        // Materials and base-colour textures, counted straight from the file's JSON.
        let (json_materials, json_base_textures, json_normal_maps, json_masked) = count_materials(&path);
        assert_eq!(scene.materials.len(), json_materials + 1, "{file}: materials (plus the default)");
        assert_eq!(scene.textures.iter().filter(|t| !t.linear).count(), json_base_textures, "{file}: colour textures");
        assert_eq!(scene.textures.iter().filter(|t| t.linear).count(), json_normal_maps, "{file}: normal, metallic-roughness and occlusion maps");
        let masked = scene.materials.iter().filter(|m| m.alpha_cutoff.is_some()).count();
        assert_eq!(masked, json_masked, "{file}: alpha-masked materials");
        let textured = scene.materials.iter().filter(|m| m.base_color_texture.is_some()).count();
        assert!(json_base_textures == 0 || textured > 0, "{file}: no material got its texture");
    }
}

/// The glTF JSON of a .gltf or .glb file.
fn gltf_json(path: &std::path::Path) -> serde_json::Value {
    let bytes = std::fs::read(path).unwrap();
    if bytes.starts_with(b"glTF") {
        let len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
        serde_json::from_slice(&bytes[20..20 + len]).unwrap()
    } else {
        serde_json::from_slice(&bytes).unwrap()
    }
}

/// Triangles of primitives (triangle lists) whose material is BLEND, counted from the glTF JSON.
fn blended_triangles(path: &std::path::Path) -> usize {
    let json = gltf_json(path);
    let blend = |m: &serde_json::Value| m.as_u64().and_then(|i| json["materials"][i as usize]["alphaMode"].as_str().map(|a| a == "BLEND")).unwrap_or(false);
    let mut triangles = 0;
    for mesh in json["meshes"].as_array().cloned().unwrap_or_default() {
        for prim in mesh["primitives"].as_array().cloned().unwrap_or_default() {
            if blend(&prim["material"]) {
                let accessor = prim["indices"].as_u64().unwrap_or_else(|| prim["attributes"]["POSITION"].as_u64().unwrap());
                triangles += json["accessors"][accessor as usize]["count"].as_u64().unwrap() as usize / 3;
            }
        }
    }
    triangles
}

/// (materials, distinct base-colour textures, materials with an alpha mask) from the glTF JSON.
/// The file's materials, distinct colour textures (base colour and emissive), distinct normal maps and
/// alpha-masked materials, counted from its JSON.
fn count_materials(path: &std::path::Path) -> (usize, usize, usize, usize) {
    let json = gltf_json(path);
    let materials = json["materials"].as_array().cloned().unwrap_or_default();
    let distinct = |index: &dyn Fn(&serde_json::Value) -> Vec<Option<u64>>| {
        let mut t: Vec<u64> = materials.iter().flat_map(index).flatten().collect();
        t.sort();
        t.dedup();
        t.len()
    };
    let colour = distinct(&|m| vec![m["pbrMetallicRoughness"]["baseColorTexture"]["index"].as_u64(), m["emissiveTexture"]["index"].as_u64()]);
    // Data read as it is: normal, metallic-roughness and occlusion maps.
    let normal = distinct(&|m| {
        vec![
            m["normalTexture"]["index"].as_u64(),
            m["pbrMetallicRoughness"]["metallicRoughnessTexture"]["index"].as_u64(),
            m["occlusionTexture"]["index"].as_u64(),
        ]
    });
    let masked = materials.iter().filter(|m| m["alphaMode"].as_str() == Some("MASK")).count();
    (materials.len(), colour, normal, masked)
}

#[test]
fn strips_fans_cameras_and_skipped_primitives() {
    // One strip of 4 vertices (2 triangles), one fan of 4 (2 triangles), one line primitive, a camera.
    let positions: Vec<f32> = vec![0., 0., 0., 1., 0., 0., 0., 1., 0., 1., 1., 0.];
    let bin: Vec<u8> = positions.iter().flat_map(|f| f.to_le_bytes()).collect();
    let uri = format!("data:application/octet-stream;base64,{}", base64(&bin));
    let json = format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0,1]}}],
      "nodes":[{{"mesh":0}},{{"camera":0,"translation":[0,0,5]}}],
      "cameras":[{{"type":"perspective","perspective":{{"yfov":0.8,"znear":0.1}}}}],
      "meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}},"mode":5}},{{"attributes":{{"POSITION":0}},"mode":6}},{{"attributes":{{"POSITION":0}},"mode":1}}]}}],
      "accessors":[{{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}}],
      "bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":48}}],
      "buffers":[{{"byteLength":48,"uri":"{uri}"}}]}}"#
    );
    let dir = tempdir();
    let path = dir.join("modes.gltf");
    std::fs::write(&path, json).unwrap();
    let scene = gltf_io::load(&path).unwrap();
    assert_eq!(scene.triangle_count(), 4);
    assert!(scene.skipped.iter().any(|s| s.contains("Lines")), "{:?}", scene.skipped);
    assert!(scene.skipped.iter().any(|s| s.contains("without normals")), "{:?}", scene.skipped);
    assert_eq!(scene.cameras.len(), 1);
    assert_eq!(scene.cameras[0].camera.eye, [0.0, 0.0, 5.0]);
    assert!((scene.cameras[0].camera.fov_y_deg - 0.8f32.to_degrees()).abs() < 1e-3);
}

/// Found by fuzzing the loader: a primitive naming an accessor the file does not have made the gltf crate's
/// validation panic. Now it is an error naming the accessor.
#[test]
fn a_primitive_naming_a_missing_accessor_is_an_error_not_a_panic() {
    let json = br#"{"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],
        "meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}]}"#;
    let err = format!("{:#}", gltf_io::load_slice(json, std::path::Path::new("."), "missing_accessor.gltf".into()).unwrap_err());
    assert!(err.contains("accessor 0") && err.contains("0 accessors"), "{err}");
}

/// Found by fuzzing: a GLB header declaring fewer bytes than the header itself.
#[test]
fn a_glb_header_shorter_than_itself_is_an_error() {
    let mut bytes = b"glTF".to_vec();
    bytes.extend_from_slice(&2u32.to_le_bytes());
    bytes.extend_from_slice(&4u32.to_le_bytes());
    bytes.extend_from_slice(&[0u8; 40]);
    let err = format!("{:#}", gltf_io::load_slice(&bytes, std::path::Path::new("."), "short.glb".into()).unwrap_err());
    assert!(err.contains("declares 4 bytes"), "{err}");
}

/// The buffer of two quads in the xz plane, a 2 x 2 floor at y = 0 and a 1 x 1 quad at y = 0.5 (4 VEC3
/// positions each, 48 bytes apiece), and their six u16 indices: 108 bytes.
fn floor_and_quad_bin() -> Vec<u8> {
    let mut bin: Vec<u8> = Vec::new();
    for (y, h) in [(0.0f32, 1.0f32), (0.5, 0.5)] {
        for (x, z) in [(-h, -h), (h, -h), (h, h), (-h, h)] {
            for v in [x, y, z] {
                bin.extend_from_slice(&v.to_le_bytes());
            }
        }
    }
    for i in [0u16, 2, 1, 0, 3, 2] {
        bin.extend_from_slice(&i.to_le_bytes());
    }
    bin
}

/// A floor, and a quad above it whose material is BLEND (alpha 0.9, which a mask at 0.5 would draw as
/// solid): the quad is a see-through instance, kept out of the G-buffer, and the depth seen through it
/// from above is the floor's, so it neither occludes nor shows as a flat patch in the AO and depth views. From below, the
/// single-sided floor is culled unless back faces are drawn.
#[test]
fn see_through_materials_are_left_out_of_the_g_buffer() {
    let dir = tempdir();
    // Two quads in the xz plane: the floor (2 x 2 at y = 0) and the glass (1 x 1 at y = 0.5).
    std::fs::write(dir.join("glass.bin"), floor_and_quad_bin()).unwrap();
    let json = r#"{"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0,1]}],"extensionsUsed":["KHR_materials_transmission"],
        "nodes":[{"mesh":0},{"mesh":1}],
        "meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":2,"material":0}]},
                  {"primitives":[{"attributes":{"POSITION":1},"indices":2,"material":1}]}],
        "materials":[{"name":"floor"},{"name":"glass","alphaMode":"BLEND","pbrMetallicRoughness":{"baseColorFactor":[1,1,1,0.9]}}],
        "buffers":[{"uri":"glass.bin","byteLength":108}],
        "bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":48},{"buffer":0,"byteOffset":48,"byteLength":48},{"buffer":0,"byteOffset":96,"byteLength":12}],
        "accessors":[{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3","min":[-1,0,-1],"max":[1,0,1]},
                     {"bufferView":1,"componentType":5126,"count":4,"type":"VEC3","min":[-0.5,0.5,-0.5],"max":[0.5,0.5,0.5]},
                     {"bufferView":2,"componentType":5123,"count":6,"type":"SCALAR"}]}"#;
    let path = dir.join("glass.gltf");
    std::fs::write(&path, json).unwrap();
    let scene = gltf_io::load(&path).unwrap();
    assert_eq!(scene.triangle_count(), 2, "only the floor is in the G-buffer");
    assert_eq!((scene.blended.len(), scene.blended_triangle_count()), (1, 2), "the glass is see-through");
    assert!(scene.materials[1].blend && !scene.materials[0].blend);
    assert!(scene.summary().contains("2 see-through triangles (over the lit views, not in the AO)"), "{}", scene.summary());
    assert!(!scene.skipped.iter().any(|s| s.contains("BLEND")), "{:?}", scene.skipped);
    // A shading extension the file only uses is said too: a transmissive glass draws opaque.
    assert!(scene.skipped.iter().any(|s| s == "KHR_materials_transmission: drawn opaque, with the core material"), "{:?}", scene.skipped);
    assert_eq!(blended_triangles(&path), 2);

    // From 2 m above the middle, looking down: the depth at the centre is the floor's (2 m), not the glass's (1.5 m).
    let Some(ctx) = ao_core::gpu::GpuContext::for_tests() else { return };
    use ao_viewer::gpu::render::{FrameTargets, GpuScene, Present, Renderer, View, ViewSpec};
    let mut renderer = Renderer::new(ctx).unwrap();
    let gpu_scene = GpuScene::new(&renderer, &scene);
    let camera = ao_viewer::model::camera::Camera {
        up: [0.0, 0.0, -1.0],
        near: Some(0.1),
        far: Some(10.0),
        ..ao_viewer::model::camera::Camera::look_at([0.0, 2.0, 0.0], [0.0, 0.0, 0.0], 40.0)
    };
    let params = scene.default_params();
    let targets = FrameTargets::new(&renderer.ctx.device, 64, 64, params.guard_band_px);
    renderer.render(&gpu_scene, &camera, &params, &ViewSpec::single(View::Depth), &targets, Present::Display).unwrap();
    let depth = ao_core::gpu::read_texture_f32(&renderer.ctx.device, &renderer.ctx.queue, &targets.linear_depth).unwrap();
    let g = params.guard_band_px;
    let centre = depth[((32 + g) * (64 + 2 * g) + 32 + g) as usize];
    assert!((centre.abs() - 2.0).abs() < 1e-3, "the depth through the glass is {centre}, not the floor's 2 m");

    // From below, the single-sided floor is culled, as glTF asks; with back faces drawn it is there.
    let below = ao_viewer::model::camera::Camera { eye: [0.0, -2.0, 0.0], ..camera };
    let mut centre_from_below = |back_faces: bool| {
        renderer.back_faces = back_faces;
        renderer.render(&gpu_scene, &below, &params, &ViewSpec::single(View::Depth), &targets, Present::Display).unwrap();
        let depth = ao_core::gpu::read_texture_f32(&renderer.ctx.device, &renderer.ctx.queue, &targets.linear_depth).unwrap();
        depth[((32 + g) * (64 + 2 * g) + 32 + g) as usize]
    };
    assert!(!ao_core::is_geometry(centre_from_below(false)), "the floor's back face was drawn");
    let seen = centre_from_below(true);
    assert!((seen.abs() - 2.0).abs() < 1e-3, "with back faces drawn the floor is at {seen}, not 2 m");
}

/// A floor and, 0.5 above it, a quad of an alpha-masked material (cut-off 0.5) without texture: at alpha
/// 0.3 the G-buffer cuts all of it away, and so must the reference; at alpha 0.9 it is solid for both.
#[test]
fn the_reference_cuts_masked_materials_as_the_g_buffer_does() {
    let dir = tempdir();
    std::fs::write(dir.join("leaf.bin"), floor_and_quad_bin()).unwrap();
    let ao_under = |alpha: f32| {
        let json = format!(
            r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0,1]}}],
            "nodes":[{{"mesh":0}},{{"mesh":1}}],
            "meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}},"indices":2,"material":0}}]}},
                      {{"primitives":[{{"attributes":{{"POSITION":1}},"indices":2,"material":1}}]}}],
            "materials":[{{"name":"floor"}},{{"name":"leaf","alphaMode":"MASK","alphaCutoff":0.5,"doubleSided":true,
                "pbrMetallicRoughness":{{"baseColorFactor":[1,1,1,{alpha}]}}}}],
            "buffers":[{{"uri":"leaf.bin","byteLength":108}}],
            "bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":48}},{{"buffer":0,"byteOffset":48,"byteLength":48}},{{"buffer":0,"byteOffset":96,"byteLength":12}}],
            "accessors":[{{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3","min":[-1,0,-1],"max":[1,0,1]}},
                         {{"bufferView":1,"componentType":5126,"count":4,"type":"VEC3","min":[-0.5,0.5,-0.5],"max":[0.5,0.5,0.5]}},
                         {{"bufferView":2,"componentType":5123,"count":6,"type":"SCALAR"}}]}}"#
        );
        let path = dir.join("leaf.gltf");
        std::fs::write(&path, json).unwrap();
        let scene = gltf_io::load(&path).unwrap();
        let geometry = ao_viewer::measure::truth::TraceGeometry::of(&scene);
        assert_eq!((geometry.triangles.len(), geometry.cut_out_count()), (4, 2), "the leaf's two triangles are cut-outs");
        let tracer = geometry.tracer();
        let below = ao_truth::Sample { position: [0.0, 0.0, 0.0], normal: [0.0, 1.0, 0.0], depth: 2.0 };
        let params = ao_truth::TruthParams {
            kind: ao_truth::Kind::Ao,
            radius: 2.0,
            sigma: 1.0,
            contrast: 1.0,
            bias: 0.0,
            epsilon: 1e-4,
            spp: 4096,
            spp_per_pass: 64,
            time_budget: None,
            seed: 1,
        };
        ao_truth::integrate(&tracer, &[Some(below)], &params, |_, _| {}).values[0]
    };
    assert_eq!(ao_under(0.3), 1.0, "a leaf cut away everywhere still occludes");
    // Solid: the quad's form factor from the point below its centre, four times that of a rectangle
    // with a corner above the point, F = [X/√(1+X²) atan(Y/√(1+X²)) + Y/√(1+Y²) atan(X/√(1+Y²))] / 2π
    // with X = Y = half side / height = 1, all of it within the radius.
    let c = 1.0 / 2f64.sqrt();
    let expected = 1.0 - 4.0 * (2.0 * c * c.atan()) / std::f64::consts::TAU;
    let solid = ao_under(0.9);
    assert!((solid - expected).abs() < 0.03, "under the solid leaf AO is {solid}, expected {expected}");
}

/// `KHR_materials_unlit`: the lit view shows the base colour as it is. Two quads of one colour, one turned
/// towards the sky and one towards the ground: lit, they differ (the sky is brighter than the ground);
/// unlit, both show exactly the base colour, in the linear image an EXR file holds.
#[test]
fn unlit_materials_show_their_base_colour_whatever_they_face() {
    use ao_viewer::gpu::readback::read_linear;
    use ao_viewer::gpu::render::{FrameTargets, GpuScene, Present, Renderer, View, ViewSpec};
    use ao_viewer::model::scene::{Instance, Material, Mesh, Scene};
    let colour = [0.5, 0.25, 0.125, 1.0];
    let tilted = |x: f32, up: f32| {
        // A unit quad centred at (x, 0, 0), its normal (0, up, 1) normalized: facing the camera and the sky
        // (up > 0) or the ground (up < 0).
        let n = glam::Vec3::new(0.0, up, 1.0).normalize();
        let side = glam::Vec3::X * 0.5;
        let rise = n.cross(glam::Vec3::X).normalize() * -0.5;
        let c = glam::Vec3::new(x, 0.0, 0.0);
        let corners = [c - side - rise, c + side - rise, c + side + rise, c - side + rise].map(|p| p.to_array());
        Mesh { name: format!("quad {x}"), positions: corners.to_vec(), normals: vec![n.to_array(); 4], indices: vec![0, 1, 2, 0, 2, 3], ..Default::default() }
    };
    let Some(ctx) = ao_core::gpu::GpuContext::for_tests() else { return };
    let mut renderer = Renderer::new(ctx).unwrap();
    let camera = ao_viewer::model::camera::Camera {
        near: Some(0.5),
        far: Some(20.0),
        ..ao_viewer::model::camera::Camera::look_at([0.0, 0.0, 5.0], [0.0, 0.0, 0.0], 40.0)
    };
    let mut centres = |unlit: bool| -> (Vec<f32>, Vec<f32>) {
        let material = Material { unlit, double_sided: true, ..Material::plain("paint", colour) };
        let meshes = vec![tilted(-1.0, 1.5), tilted(1.0, -1.5)];
        let instances = (0..2).map(|mesh| Instance { mesh, world_from_local: glam::Mat4::IDENTITY }).collect();
        let scene = Scene { name: "quads".into(), meshes, instances, materials: vec![material], ..Default::default() };
        let gpu_scene = GpuScene::new(&renderer, &scene);
        let params = scene.default_params();
        let targets = FrameTargets::new(&renderer.ctx.device, 64, 64, params.guard_band_px);
        renderer.render(&gpu_scene, &camera, &params, &ViewSpec::single(View::Lit), &targets, Present::Linear).unwrap();
        let image = read_linear(&renderer, &targets, View::Lit).unwrap();
        let at = |x: u32| image.data[((32 * 64 + x) * image.channels as u32) as usize..][..3].to_vec();
        (at(14), at(49))
    };
    let (up, down) = centres(false);
    assert!((up[0] - down[0]).abs() > 0.02, "lit quads facing sky and ground look the same: {up:?} {down:?}");
    let (up, down) = centres(true);
    assert_eq!(up, down, "unlit quads facing sky and ground differ");
    // Within one step of the G-buffer's 8-bit sRGB albedo (about 0.0045 at 0.5).
    for got in [up, down] {
        for (c, want) in got.iter().zip(colour) {
            assert!((c - want).abs() < 0.006, "an unlit quad shows {got:?}, not its base colour {colour:?}");
        }
    }
}
