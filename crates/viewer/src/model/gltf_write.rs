//! Writing glTF: a scene as a binary glTF file (`export-builtin`, the tests' files) and the GLB container.

use std::path::Path;

use anyhow::Result;

use crate::model::scene::Scene;

/// Writes `scene` as a binary glTF (.glb): one glTF mesh per mesh, its materials' factors, one node per
/// instance. Textures are not written (the built-in scene has none).
pub fn write_glb(scene: &Scene, path: &Path) -> Result<()> {
    use serde_json::json;
    let mut bin: Vec<u8> = Vec::new();
    let mut views = Vec::new();
    let mut accessors = Vec::new();
    let mut push_view = |bin: &mut Vec<u8>, bytes: &[u8], target: u32| {
        while bin.len() % 4 != 0 {
            bin.push(0);
        }
        views.push(json!({"buffer": 0, "byteOffset": bin.len(), "byteLength": bytes.len(), "target": target}));
        bin.extend_from_slice(bytes);
        views.len() - 1
    };
    let mut gl_meshes = Vec::new();
    for mesh in &scene.meshes {
        let mut min = [f32::INFINITY; 3];
        let mut max = [f32::NEG_INFINITY; 3];
        for p in &mesh.positions {
            for k in 0..3 {
                min[k] = min[k].min(p[k]);
                max[k] = max[k].max(p[k]);
            }
        }
        let pv = push_view(&mut bin, bytemuck::cast_slice(&mesh.positions), 34962);
        accessors.push(json!({"bufferView": pv, "componentType": 5126, "count": mesh.positions.len(), "type": "VEC3", "min": min, "max": max}));
        let nv = push_view(&mut bin, bytemuck::cast_slice(&mesh.normals), 34962);
        accessors.push(json!({"bufferView": nv, "componentType": 5126, "count": mesh.normals.len(), "type": "VEC3"}));
        let iv = push_view(&mut bin, bytemuck::cast_slice(&mesh.indices), 34963);
        accessors.push(json!({"bufferView": iv, "componentType": 5125, "count": mesh.indices.len(), "type": "SCALAR"}));
        let a = accessors.len() - 3;
        gl_meshes
            .push(json!({"name": mesh.name, "primitives": [{"attributes": {"POSITION": a, "NORMAL": a + 1}, "indices": a + 2, "material": mesh.material}]}));
    }
    while bin.len() % 4 != 0 {
        bin.push(0);
    }
    let materials: Vec<_> = scene
        .materials
        .iter()
        .map(|m| json!({"name": m.name, "pbrMetallicRoughness": {"baseColorFactor": m.base_color, "metallicFactor": m.metallic, "roughnessFactor": m.roughness}}))
        .collect();
    let nodes: Vec<_> = scene.instances.iter().map(|inst| json!({"mesh": inst.mesh, "matrix": inst.world_from_local.to_cols_array()})).collect();
    let doc = json!({
        "asset": {"version": "2.0", "generator": "ao-viewer export-builtin"},
        "scene": 0,
        "scenes": [{"name": scene.name, "nodes": (0..nodes.len()).collect::<Vec<_>>()}],
        "nodes": nodes,
        "meshes": gl_meshes,
        "materials": materials,
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"byteLength": bin.len()}],
    });
    crate::model::io::write_atomic(path, &glb_bytes(&doc, &bin)?)
}

/// A binary glTF container: the header, the JSON chunk (padded with spaces) and the BIN chunk (padded with
/// zeros), each to four bytes.
pub fn glb_bytes(json: &serde_json::Value, bin: &[u8]) -> Result<Vec<u8>> {
    let mut json_bytes = serde_json::to_vec(json)?;
    while json_bytes.len() % 4 != 0 {
        json_bytes.push(b' ');
    }
    let mut bin = bin.to_vec();
    while bin.len() % 4 != 0 {
        bin.push(0);
    }
    let total = 12 + 8 + json_bytes.len() + 8 + bin.len();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json_bytes.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json_bytes);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&bin);
    Ok(out)
}
