//! The metal/roughness material as the loader reads it from files made here: factors, the
//! metallic-roughness and occlusion textures (linear, with the occlusion's strength), the reflectance of
//! `KHR_materials_ior` and `KHR_materials_specular`, and the notes a file gets for what is left out: a
//! texture reading other coordinates, images that cannot be read (one note, counted), a KTX2 image, an
//! image-based light.

// Helpers outside #[test] functions unwrap too (clippy.toml allows it inside them): a panic is the report.
#![allow(clippy::unwrap_used)]

use ao_viewer::model::gltf_io;
use ao_viewer::model::scene::Scene;
use base64::Engine;
use serde_json::json;

fn data_uri(mime: &str, bytes: &[u8]) -> String {
    format!("data:{mime};base64,{}", base64::engine::general_purpose::STANDARD.encode(bytes))
}

fn png(rgba: [u8; 4]) -> Vec<u8> {
    let mut out = Vec::new();
    image::RgbaImage::from_pixel(1, 1, image::Rgba(rgba)).write_to(&mut std::io::Cursor::new(&mut out), image::ImageFormat::Png).unwrap();
    out
}

/// One triangle with texture coordinates for each material of `materials`, and `images` as the files'
/// images (texture i reads image i).
fn load(materials: serde_json::Value, images: serde_json::Value, extensions: &[&str]) -> Scene {
    let floats: Vec<f32> = vec![0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0];
    let bytes: Vec<u8> = floats.iter().flat_map(|f| f.to_le_bytes()).collect();
    let count = materials.as_array().unwrap().len();
    let image_count = images.as_array().unwrap().len();
    let json = json!({
        "asset": {"version": "2.0"},
        "extensionsUsed": extensions,
        "scene": 0, "scenes": [{"nodes": (0..count).collect::<Vec<_>>()}],
        "nodes": (0..count).map(|m| json!({"mesh": m})).collect::<Vec<_>>(),
        "meshes": (0..count).map(|m| json!({"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1, "TEXCOORD_1": 1}, "material": m}]})).collect::<Vec<_>>(),
        "materials": materials,
        "textures": (0..image_count).map(|i| json!({"source": i})).collect::<Vec<_>>(),
        "images": images,
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
                      {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC2"}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 24}],
        "buffers": [{"byteLength": bytes.len(), "uri": data_uri("application/octet-stream", &bytes)}]
    });
    gltf_io::load_slice(json.to_string().as_bytes(), std::path::Path::new("/nonexistent"), "made.gltf".into()).unwrap()
}

#[test]
fn metal_roughness_occlusion_and_reflectance_are_read() {
    let orm = data_uri("image/png", &png([90, 128, 200, 255]));
    let scene = load(
        json!([{
            "pbrMetallicRoughness": {"metallicFactor": 0.7, "roughnessFactor": 0.2, "metallicRoughnessTexture": {"index": 0}},
            "occlusionTexture": {"index": 0, "strength": 0.6},
            "extensions": {"KHR_materials_ior": {"ior": 2.0}, "KHR_materials_specular": {"specularFactor": 0.5, "specularColorFactor": [0.2, 0.8, 0.4]}}
        }, {
            "occlusionTexture": {"index": 0, "texCoord": 1}
        }, {}]),
        json!([{"uri": orm}]),
        &["KHR_materials_ior", "KHR_materials_specular"],
    );
    let m = &scene.materials[0];
    assert_eq!((m.metallic, m.roughness, m.occlusion_strength), (0.7, 0.2, 0.6));
    assert_eq!(m.metallic_roughness_texture, m.occlusion_texture);
    let texture = &scene.textures[m.occlusion_texture.unwrap()];
    assert!(texture.linear, "metallic-roughness and occlusion maps are data, not sRGB colour");
    // ((2 - 1) / (2 + 1))² × 0.5 × 0.8.
    assert!((m.specular_f0 - 0.4 / 9.0).abs() < 1e-6, "{}", m.specular_f0);
    // The second material's map reads TEXCOORD_1 while its vertices carry TEXCOORD_0: left out, said.
    assert_eq!(scene.materials[1].occlusion_texture, None);
    assert!(scene.skipped.iter().any(|s| s.contains("occlusion textures reading other texture coordinates")), "{:?}", scene.skipped);
    // glTF's defaults: a metal of roughness 1, reflectance 0.04 (the extensions are applied, not noted).
    let d = &scene.materials[2];
    assert_eq!((d.metallic, d.roughness, d.specular_f0, d.occlusion_texture), (1.0, 1.0, 0.04, None));
    assert!(!scene.skipped.iter().any(|s| s.contains("KHR_materials_ior")), "{:?}", scene.skipped);
}

#[test]
fn unreadable_images_make_one_counted_note_and_a_ktx2_image_is_named_as_such() {
    let ktx2 = data_uri("image/ktx2", &[0xAB, b'K', b'T', b'X', b' ', b'2', b'0', 0xBB, 0, 0, 0, 0]);
    let missing = |n: usize| json!({"uri": format!("missing-{n}.png")});
    let scene = load(
        json!([{
            "pbrMetallicRoughness": {"baseColorTexture": {"index": 0}, "metallicRoughnessTexture": {"index": 1}},
            "occlusionTexture": {"index": 2}, "emissiveTexture": {"index": 3}, "emissiveFactor": [1, 1, 1],
            "normalTexture": {"index": 4}
        }]),
        json!([missing(0), missing(1), missing(2), missing(3), {"uri": ktx2}]),
        &["EXT_lights_image_based"],
    );
    let notes: Vec<&String> = scene.skipped.iter().filter(|s| s.contains("unreadable")).collect();
    assert_eq!(notes.len(), 1, "{:?}", scene.skipped);
    assert!(notes[0].starts_with("5 unreadable textures"), "{}", notes[0]);
    assert!(notes[0].contains("'missing-0.png'") && notes[0].contains("and 2 more"), "{}", notes[0]);
    let scene_ktx = load(json!([{"normalTexture": {"index": 0}}]), json!([{"uri": ktx2}]), &[]);
    assert!(scene_ktx.skipped.iter().any(|s| s.contains("KTX2 / Basis Universal")), "{:?}", scene_ktx.skipped);
    // The normal map was not read: no tangents are made for it.
    assert!(!scene.skipped.iter().any(|s| s.contains("MikkTSpace")), "{:?}", scene.skipped);
    assert!(scene.meshes.iter().all(|m| m.tangents.is_empty()));
    assert!(scene.skipped.iter().any(|s| s.contains("EXT_lights_image_based")), "{:?}", scene.skipped);
}
