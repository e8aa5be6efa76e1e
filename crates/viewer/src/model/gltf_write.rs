//! Writing glTF: a scene as a binary glTF file (`export-builtin`, the tests' files) and the GLB container.

use std::path::Path;

use anyhow::Result;

use crate::model::scene::Scene;

/// A node's translation or rotation over time, as a LINEAR glTF animation channel writes it.
#[derive(Clone, Debug)]
pub struct NodeAnimation {
    /// The animation's name (channels of one name form one animation).
    pub name: String,
    /// The instance (its node) that moves.
    pub instance: usize,
    pub times: Vec<f32>,
    pub channel: Channel,
}

/// What a `NodeAnimation` moves: one value per key time.
#[derive(Clone, Debug)]
pub enum Channel {
    Translation(Vec<[f32; 3]>),
    /// Quaternions (x, y, z, w).
    Rotation(Vec<[f32; 4]>),
}

/// Writes `scene` as a binary glTF (.glb): one glTF mesh per mesh (texture coordinates where it has
/// them), its materials' factors, base colour textures (as PNG), alpha masks and sidedness, one node per
/// instance.
pub fn write_glb(scene: &Scene, path: &Path) -> Result<()> {
    write_animated_glb(scene, &[], path)
}

/// `write_glb` with animations: each instance an animation moves is written as its translation, rotation
/// and scale (so the channel replaces the translation alone).
pub fn write_animated_glb(scene: &Scene, animations: &[NodeAnimation], path: &Path) -> Result<()> {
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
        let mut attributes = json!({"POSITION": a, "NORMAL": a + 1});
        if !mesh.uvs.is_empty() {
            let uv = push_view(&mut bin, bytemuck::cast_slice(&mesh.uvs), 34962);
            accessors.push(json!({"bufferView": uv, "componentType": 5126, "count": mesh.uvs.len(), "type": "VEC2"}));
            attributes["TEXCOORD_0"] = json!(accessors.len() - 1);
        }
        gl_meshes.push(json!({"name": mesh.name, "primitives": [{"attributes": attributes, "indices": a + 2, "material": mesh.material}]}));
    }
    while bin.len() % 4 != 0 {
        bin.push(0);
    }
    let mut images = Vec::new();
    for t in &scene.textures {
        let image =
            image::RgbaImage::from_raw(t.width, t.height, t.rgba8.clone()).ok_or_else(|| anyhow::anyhow!("texture {}: its size and bytes disagree", t.name))?;
        let mut png = std::io::Cursor::new(Vec::new());
        image.write_to(&mut png, image::ImageFormat::Png)?;
        let view = push_view(&mut bin, png.get_ref(), 0);
        images.push(json!({"name": t.name, "bufferView": view, "mimeType": "image/png"}));
    }
    let materials: Vec<_> = scene
        .materials
        .iter()
        .map(|m| {
            let mut pbr = json!({"baseColorFactor": m.base_color, "metallicFactor": m.metallic, "roughnessFactor": m.roughness});
            if let Some(t) = m.base_color_texture.filter(|t| *t < scene.textures.len()) {
                pbr["baseColorTexture"] = json!({"index": t});
            }
            let mut material = json!({"name": m.name, "pbrMetallicRoughness": pbr});
            if let Some(cutoff) = m.alpha_cutoff {
                (material["alphaMode"], material["alphaCutoff"]) = (json!("MASK"), json!(cutoff));
            }
            if m.double_sided {
                material["doubleSided"] = json!(true);
            }
            material
        })
        .collect();
    let nodes: Vec<_> = scene
        .instances
        .iter()
        .enumerate()
        .map(|(i, inst)| {
            if animations.iter().any(|a| a.instance == i) {
                let (s, r, t) = inst.world_from_local.to_scale_rotation_translation();
                json!({"mesh": inst.mesh, "translation": t.to_array(), "rotation": r.to_array(), "scale": s.to_array()})
            } else {
                json!({"mesh": inst.mesh, "matrix": inst.world_from_local.to_cols_array()})
            }
        })
        .collect();
    let mut gl_animations: Vec<serde_json::Value> = Vec::new();
    for a in animations {
        let times = push_view(&mut bin, bytemuck::cast_slice(&a.times), 0);
        let (lo, hi) = a.times.iter().fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), t| (lo.min(*t), hi.max(*t)));
        accessors.push(json!({"bufferView": times, "componentType": 5126, "count": a.times.len(), "type": "SCALAR", "min": [lo], "max": [hi]}));
        let (bytes, kind, count, path) = match &a.channel {
            Channel::Translation(v) => (bytemuck::cast_slice::<[f32; 3], u8>(v), "VEC3", v.len(), "translation"),
            Channel::Rotation(v) => (bytemuck::cast_slice::<[f32; 4], u8>(v), "VEC4", v.len(), "rotation"),
        };
        let values = push_view(&mut bin, bytes, 0);
        accessors.push(json!({"bufferView": values, "componentType": 5126, "count": count, "type": kind}));
        let (input, output) = (accessors.len() - 2, accessors.len() - 1);
        let index = match gl_animations.iter().position(|g| g["name"] == a.name.as_str()) {
            Some(i) => i,
            None => {
                gl_animations.push(json!({"name": a.name, "channels": [], "samplers": []}));
                gl_animations.len() - 1
            }
        };
        let g = &mut gl_animations[index];
        let sampler = g["samplers"].as_array().map_or(0, Vec::len);
        g["samplers"].as_array_mut().into_iter().for_each(|v| v.push(json!({"input": input, "output": output, "interpolation": "LINEAR"})));
        g["channels"].as_array_mut().into_iter().for_each(|v| v.push(json!({"sampler": sampler, "target": {"node": a.instance, "path": path}})));
    }
    while bin.len() % 4 != 0 {
        bin.push(0);
    }
    // A view that is no vertex or index data has no target.
    for v in &mut views {
        if v["target"] == 0 {
            v.as_object_mut().map(|o| o.remove("target"));
        }
    }
    let mut doc = json!({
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
    if !gl_animations.is_empty() {
        doc["animations"] = json!(gl_animations);
    }
    if !images.is_empty() {
        doc["textures"] = json!((0..images.len()).map(|i| json!({"source": i})).collect::<Vec<_>>());
        doc["images"] = json!(images);
    }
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
