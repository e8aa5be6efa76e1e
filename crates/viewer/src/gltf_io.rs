//! glTF 2.0 in and out, the minimal path: positions, normals (generated when absent), indices, node
//! transforms of the default scene, and each primitive's base-colour factor. Everything else in a file is
//! counted in `Scene::skipped`.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::{anyhow, bail, Context, Result};
use glam::Mat4;

use crate::scene::{generate_normals, Instance, Mesh, Scene};

/// Nodes nested deeper than this are refused (a cycle, or a file built to exhaust the stack).
const MAX_NODE_DEPTH: usize = 256;

/// Loads a `.gltf` or `.glb` file.
pub fn load(path: &Path) -> Result<Scene> {
    let gltf = gltf::Gltf::open(path).with_context(|| format!("{}: not a readable glTF file", path.display()))?;
    let base = path.parent().unwrap_or_else(|| Path::new("."));
    let buffers = gltf::import_buffers(&gltf.document, Some(base), gltf.blob.clone())
        .with_context(|| format!("{}: cannot load its buffers", path.display()))?;
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    from_document(&gltf.document, &buffers, name).with_context(|| path.display().to_string())
}

fn from_document(doc: &gltf::Document, buffers: &[gltf::buffer::Data], name: String) -> Result<Scene> {
    let mut skipped: BTreeMap<String, usize> = BTreeMap::new();
    let mut meshes = Vec::new();
    // glTF mesh index -> our meshes (one per triangle primitive).
    let mut mesh_map: Vec<Vec<usize>> = Vec::new();
    for mesh in doc.meshes() {
        let mut ours = Vec::new();
        for (pi, prim) in mesh.primitives().enumerate() {
            let label = format!("mesh {} ('{}') primitive {pi}", mesh.index(), mesh.name().unwrap_or(""));
            match prim.mode() {
                gltf::mesh::Mode::Triangles | gltf::mesh::Mode::TriangleStrip | gltf::mesh::Mode::TriangleFan => {}
                other => {
                    *skipped.entry(format!("{other:?} primitives")).or_default() += 1;
                    continue;
                }
            }
            let reader = prim.reader(|b| buffers.get(b.index()).map(|d| d.0.as_slice()));
            let positions: Vec<[f32; 3]> =
                reader.read_positions().ok_or_else(|| anyhow!("{label}: no POSITION attribute"))?.collect();
            let raw_indices: Vec<u32> = match reader.read_indices() {
                Some(i) => i.into_u32().collect(),
                None => (0..positions.len() as u32).collect(),
            };
            if let Some(bad) = raw_indices.iter().find(|i| **i as usize >= positions.len()) {
                bail!("{label}: index {bad} is out of range for {} vertices", positions.len());
            }
            let indices = triangulate(prim.mode(), &raw_indices);
            let normals = match reader.read_normals() {
                Some(n) => {
                    let n: Vec<[f32; 3]> = n.collect();
                    if n.len() != positions.len() {
                        bail!("{label}: {} normals for {} positions", n.len(), positions.len());
                    }
                    n
                }
                None => {
                    *skipped.entry("primitives without normals (generated)".into()).or_default() += 1;
                    generate_normals(&positions, &indices)
                }
            };
            let material = prim.material();
            let base_color = material.pbr_metallic_roughness().base_color_factor();
            if material.pbr_metallic_roughness().base_color_texture().is_some() {
                *skipped.entry("base-colour textures".into()).or_default() += 1;
            }
            ours.push(meshes.len());
            meshes.push(Mesh { name: label, positions, normals, indices, base_color });
        }
        mesh_map.push(ours);
    }
    let scene = doc.default_scene().or_else(|| doc.scenes().next()).ok_or_else(|| anyhow!("the file has no scene"))?;
    let mut instances = Vec::new();
    for node in scene.nodes() {
        visit(&node, Mat4::IDENTITY, 0, &mesh_map, &mut instances)?;
    }
    for (what, count) in [
        ("cameras", doc.cameras().count()),
        ("animations", doc.animations().count()),
        ("skins", doc.skins().count()),
        ("textures", doc.textures().count()),
    ] {
        if count > 0 {
            *skipped.entry(what.into()).or_default() += count;
        }
    }
    let skipped = skipped.into_iter().map(|(what, n)| format!("{n} {what}")).collect();
    Ok(Scene { name, meshes, instances, skipped })
}

fn visit(node: &gltf::Node, parent: Mat4, depth: usize, mesh_map: &[Vec<usize>], out: &mut Vec<Instance>) -> Result<()> {
    if depth > MAX_NODE_DEPTH {
        bail!("node {} is nested more than {MAX_NODE_DEPTH} deep (a cycle in the node hierarchy?)", node.index());
    }
    let world = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
    if let Some(mesh) = node.mesh() {
        for &m in &mesh_map[mesh.index()] {
            out.push(Instance { mesh: m, world_from_local: world });
        }
    }
    for child in node.children() {
        visit(&child, world, depth + 1, mesh_map, out)?;
    }
    Ok(())
}

fn triangulate(mode: gltf::mesh::Mode, idx: &[u32]) -> Vec<u32> {
    match mode {
        gltf::mesh::Mode::TriangleStrip => (2..idx.len())
            .flat_map(|i| if i % 2 == 0 { [idx[i - 2], idx[i - 1], idx[i]] } else { [idx[i - 1], idx[i - 2], idx[i]] })
            .collect(),
        gltf::mesh::Mode::TriangleFan => (2..idx.len()).flat_map(|i| [idx[0], idx[i - 1], idx[i]]).collect(),
        _ => idx[..idx.len() / 3 * 3].to_vec(),
    }
}

/// Writes `scene` as a binary glTF (.glb): one glTF mesh and material per mesh, one node per instance.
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
    let mut materials = Vec::new();
    for (i, mesh) in scene.meshes.iter().enumerate() {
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
        materials.push(json!({"name": mesh.name, "pbrMetallicRoughness": {"baseColorFactor": mesh.base_color, "metallicFactor": 0.0, "roughnessFactor": 1.0}}));
        gl_meshes.push(json!({"name": mesh.name, "primitives": [{"attributes": {"POSITION": a, "NORMAL": a + 1}, "indices": a + 2, "material": i}]}));
    }
    while bin.len() % 4 != 0 {
        bin.push(0);
    }
    let nodes: Vec<_> = scene
        .instances
        .iter()
        .map(|inst| json!({"mesh": inst.mesh, "matrix": inst.world_from_local.to_cols_array()}))
        .collect();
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
    let mut json_bytes = serde_json::to_vec(&doc)?;
    while json_bytes.len() % 4 != 0 {
        json_bytes.push(b' ');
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
    crate::output::write_atomic(path, &out)
}
