//! glTF 2.0 in and out. Reading keeps what shading uses: positions, normals (generated when absent),
//! texture coordinates, indices (strips and fans converted to lists), the default scene's node hierarchy
//! (matrix or TRS), base-colour factor and texture (sRGB), alpha mask as a cut-out, and perspective
//! cameras as viewpoints. Primitives of blended (`BLEND`, see-through) materials are left out: ambient
//! obscurance belongs to opaque surfaces, and glass neither occludes nor receives it, so they are not in
//! the G-buffer, the AO or the references (drawn as a mask they showed as flat, hard-edged patches). Everything else is counted in `Scene::skipped`. A texture
//! that is missing or cannot be decoded is skipped with a note; the material keeps its factor.

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail, Context, Result};
use glam::{Mat4, Vec3};

use crate::model::camera::Camera;
use crate::model::scene::{generate_normals, Instance, Material, Mesh, NamedCamera, Scene, TextureImage};

/// Nodes nested deeper than this are refused (a cycle, or a file built to exhaust the stack).
const MAX_NODE_DEPTH: usize = 256;
/// Extensions a file may require that loading handles (by ignoring what they add, which shading does not use).
const SUPPORTED_REQUIRED: &[&str] = &["KHR_materials_emissive_strength", "KHR_texture_transform", "KHR_materials_ior", "KHR_materials_specular"];

/// Loads a `.gltf` or `.glb` file.
pub fn load(path: &Path) -> Result<Scene> {
    let bytes = std::fs::read(path).with_context(|| format!("{}: cannot read", path.display()))?;
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let base = path.parent().map(Path::to_path_buf).unwrap_or_else(|| PathBuf::from("."));
    load_slice(&bytes, &base, name).with_context(|| path.display().to_string())
}

/// Loads glTF from memory; external files are looked up under `base`.
pub fn load_slice(bytes: &[u8], base: &Path, name: String) -> Result<Scene> {
    // A GLB header shorter than itself makes gltf 1.4 subtract past zero (found by fuzzing).
    if bytes.starts_with(b"glTF") {
        let declared = bytes.get(8..12).map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize).unwrap_or(0);
        if bytes.len() < 20 || declared < 20 || declared > bytes.len() {
            bail!("not a readable glTF file: the GLB header declares {declared} bytes, the file has {}", bytes.len());
        }
    }
    let gltf = std::panic::catch_unwind(|| gltf::Gltf::from_slice_without_validation(bytes))
        .map_err(|_| anyhow!("not a readable glTF file: the parser failed on it"))?
        .map_err(|e| anyhow!("not a readable glTF file: {e}"))?;
    for ext in gltf.document.extensions_required() {
        if !SUPPORTED_REQUIRED.contains(&ext) {
            bail!("requires the extension {ext}, which is not supported (supported: {})", SUPPORTED_REQUIRED.join(", "));
        }
    }
    check_primitive_accessors(gltf.document.as_json())?;
    // Validation after the extension check, so an unsupported compression extension gets its own message.
    // The gltf crate's validation can still panic on files it did not expect; that is an error here too.
    let gltf = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| gltf::Gltf::from_slice(bytes)))
        .map_err(|_| anyhow!("invalid glTF: the parser failed on this file"))?
        .map_err(|e| anyhow!("invalid glTF: {e}"))?;
    let buffers = gltf::import_buffers(&gltf.document, Some(base), gltf.blob.clone()).map_err(|e| anyhow!("cannot load its buffers: {e}"))?;
    from_document(&gltf.document, &buffers, base, name)
}

/// Every accessor a primitive names must exist. (gltf 1.4's validation indexes the POSITION accessor
/// before checking it, and panics when it is missing; found by fuzzing.)
fn check_primitive_accessors(root: &gltf::json::Root) -> Result<()> {
    let count = root.accessors.len();
    for (mi, mesh) in root.meshes.iter().enumerate() {
        for (pi, prim) in mesh.primitives.iter().enumerate() {
            let named = prim.attributes.values().map(|i| i.value()).chain(prim.indices.as_ref().map(|i| i.value()));
            for index in named {
                if index >= count {
                    bail!("mesh {mi} primitive {pi} names accessor {index}, but the file has {count} accessors");
                }
            }
        }
    }
    Ok(())
}

fn from_document(doc: &gltf::Document, buffers: &[gltf::buffer::Data], base: &Path, name: String) -> Result<Scene> {
    let mut skipped: BTreeMap<String, usize> = BTreeMap::new();
    let mut note = |what: String| *skipped.entry(what).or_default() += 1;

    let (textures, texture_map, texture_notes) = load_textures(doc, buffers, base);
    for n in texture_notes {
        note(n);
    }
    let mut materials = read_materials(doc, &texture_map);
    let default_material = materials.len();
    materials.push(Material::plain("default", [1.0; 4]));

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
            let Some(Triangles { positions, normals, uvs, indices }) = read_primitive(&prim, &label, buffers, &mut skipped)? else { continue };
            if prim.material().alpha_mode() == gltf::material::AlphaMode::Blend {
                let vertices = prim.indices().map(|a| a.count()).or_else(|| prim.get(&gltf::Semantic::Positions).map(|a| a.count())).unwrap_or(0);
                let triangles = match prim.mode() {
                    gltf::mesh::Mode::Triangles => vertices / 3,
                    _ => vertices.saturating_sub(2),
                };
                *skipped.entry("triangles of see-through (BLEND) materials (not drawn)".into()).or_default() += triangles;
                continue;
            }
            let material = prim.material().index().unwrap_or(default_material);
            ours.push(meshes.len());
            meshes.push(Mesh { name: label, positions, normals, uvs, indices, material });
        }
        mesh_map.push(ours);
    }
    let scene = doc.default_scene().or_else(|| doc.scenes().next()).ok_or_else(|| anyhow!("the file has no scene"))?;
    let mut instances = Vec::new();
    let mut cameras = Vec::new();
    for node in scene.nodes() {
        visit(&node, Mat4::IDENTITY, 0, &mesh_map, &mut instances, &mut cameras, &mut skipped)?;
    }
    for (what, count) in [("animations", doc.animations().count()), ("skins", doc.skins().count())] {
        if count > 0 {
            *skipped.entry(what.into()).or_default() += count;
        }
    }
    let skipped = skipped.into_iter().map(|(what, n)| format!("{n} {what}")).collect();
    let camera_paths = crate::model::gltf_anim::camera_paths(doc, buffers);
    Ok(Scene { name, meshes, instances, materials, textures, cameras, camera_paths, skipped })
}

/// The triangles of one primitive: positions, normals (generated where the file has none), texture
/// coordinates and indices, with non-finite and zero-area triangles dropped and noted in `skipped`.
/// `None` when nothing is left to draw; an error names `label` and what is malformed.
fn read_primitive(prim: &gltf::Primitive, label: &str, buffers: &[gltf::buffer::Data], skipped: &mut BTreeMap<String, usize>) -> Result<Option<Triangles>> {
    for (semantic, name) in [(gltf::Semantic::Positions, "POSITION"), (gltf::Semantic::Normals, "NORMAL")] {
        if let Some(a) = prim.get(&semantic) {
            if a.dimensions() != gltf::accessor::Dimensions::Vec3 || a.data_type() != gltf::accessor::DataType::F32 {
                bail!("{label}: {name} must be VEC3 of float, the accessor is {:?} of {:?}", a.dimensions(), a.data_type());
            }
        }
    }
    if let Some(a) = prim.indices() {
        if a.dimensions() != gltf::accessor::Dimensions::Scalar
            || a.data_type() == gltf::accessor::DataType::F32
            || a.data_type() == gltf::accessor::DataType::I8
            || a.data_type() == gltf::accessor::DataType::I16
        {
            bail!("{label}: indices must be SCALAR of unsigned integers, the accessor is {:?} of {:?}", a.dimensions(), a.data_type());
        }
    }
    let reader = prim.reader(|b| buffers.get(b.index()).map(|d| d.0.as_slice()));
    let positions: Vec<[f32; 3]> = reader.read_positions().ok_or_else(|| anyhow!("{label}: no POSITION attribute"))?.collect();
    let expected = prim.get(&gltf::Semantic::Positions).map(|a| a.count()).unwrap_or(0);
    if positions.len() != expected {
        bail!("{label}: POSITION claims {expected} vertices but its buffer view holds {}", positions.len());
    }
    let raw_indices: Vec<u32> = match reader.read_indices() {
        Some(i) => i.into_u32().collect(),
        None => (0..positions.len() as u32).collect(),
    };
    if let Some(accessor) = prim.indices() {
        if raw_indices.len() != accessor.count() {
            bail!("{label}: the index accessor claims {} indices but its buffer view holds {}", accessor.count(), raw_indices.len());
        }
    }
    if let Some(bad) = raw_indices.iter().find(|i| **i as usize >= positions.len()) {
        bail!("{label}: index {bad} is out of range for {} vertices", positions.len());
    }
    let mut indices = triangulate(prim.mode(), &raw_indices);
    // Triangles with a NaN or infinite corner cannot be drawn or traced: drop them, and say so.
    if positions.iter().any(|p| !p.iter().all(|c| c.is_finite())) {
        let before = indices.len() / 3;
        let finite = |i: u32| positions[i as usize].iter().all(|c| c.is_finite());
        indices = indices.chunks_exact(3).filter(|t| t.iter().all(|i| finite(*i))).flatten().copied().collect();
        *skipped.entry("triangles with non-finite positions (dropped)".into()).or_default() += before - indices.len() / 3;
    }
    // Zero-area triangles (two corners equal, or all three in a line) cover no pixel and have no normal.
    let before = indices.len() / 3;
    let corner = |i: u32| Vec3::from(positions[i as usize]);
    indices = indices.chunks_exact(3).filter(|t| (corner(t[1]) - corner(t[0])).cross(corner(t[2]) - corner(t[0])) != Vec3::ZERO).flatten().copied().collect();
    if indices.len() / 3 < before {
        *skipped.entry("zero-area triangles (dropped)".into()).or_default() += before - indices.len() / 3;
    }
    if indices.is_empty() {
        *skipped.entry("primitives with no triangles left to draw".into()).or_default() += 1;
        return Ok(None);
    }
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
    let uvs: Vec<[f32; 2]> = reader.read_tex_coords(0).map(|t| t.into_f32().collect()).unwrap_or_default();
    if !uvs.is_empty() && uvs.len() != positions.len() {
        bail!("{label}: {} texture coordinates for {} positions", uvs.len(), positions.len());
    }
    Ok(Some(Triangles { positions, normals, uvs, indices }))
}

/// One primitive's vertex attributes and triangle indices, as read.
struct Triangles {
    positions: Vec<[f32; 3]>,
    normals: Vec<[f32; 3]>,
    uvs: Vec<[f32; 2]>,
    indices: Vec<u32>,
}

/// The file's materials as the renderer draws them (blended ones are not drawn: see the module's note).
fn read_materials(doc: &gltf::Document, texture_map: &HashMap<usize, usize>) -> Vec<Material> {
    doc.materials()
        .map(|m| {
            let pbr = m.pbr_metallic_roughness();
            let alpha_cutoff = match m.alpha_mode() {
                gltf::material::AlphaMode::Opaque | gltf::material::AlphaMode::Blend => None,
                gltf::material::AlphaMode::Mask => Some(m.alpha_cutoff().unwrap_or(0.5)),
            };
            Material {
                name: m.name().unwrap_or("").to_string(),
                base_color: pbr.base_color_factor(),
                base_color_texture: pbr.base_color_texture().and_then(|t| texture_map.get(&t.texture().index()).copied()),
                alpha_cutoff,
                double_sided: m.double_sided(),
            }
        })
        .collect()
}

/// Decodes every texture used as a base colour, two at a time. Returns the images, the glTF texture index
/// to image map, and notes for textures that could not be read.
fn load_textures(doc: &gltf::Document, buffers: &[gltf::buffer::Data], base: &Path) -> (Vec<TextureImage>, HashMap<usize, usize>, Vec<String>) {
    let mut wanted: Vec<gltf::Texture> = Vec::new();
    for m in doc.materials() {
        if let Some(info) = m.pbr_metallic_roughness().base_color_texture() {
            if !wanted.iter().any(|t| t.index() == info.texture().index()) {
                wanted.push(info.texture());
            }
        }
    }
    let decode = |tex: &gltf::Texture| -> Result<TextureImage> {
        let image = tex.source();
        let label = format!("texture {} ('{}')", tex.index(), tex.name().or(image.name()).unwrap_or(""));
        let bytes: Vec<u8> = match image.source() {
            gltf::image::Source::View { view, .. } => {
                let data = buffers.get(view.buffer().index()).ok_or_else(|| anyhow!("{label}: missing buffer"))?;
                let end = view.offset() + view.length();
                data.0.get(view.offset()..end).ok_or_else(|| anyhow!("{label}: buffer view past the end of its buffer"))?.to_vec()
            }
            gltf::image::Source::Uri { uri, .. } => read_uri(uri, base).with_context(|| label.clone())?,
        };
        let decoded = image::load_from_memory(&bytes).map_err(|e| anyhow!("{label}: cannot decode: {e}"))?.to_rgba8();
        let (width, height) = decoded.dimensions();
        Ok(TextureImage { name: label, width, height, rgba8: decoded.into_raw() })
    };
    let results: Vec<Result<TextureImage>> = std::thread::scope(|s| {
        let chunks: Vec<_> = wanted.chunks(wanted.len().div_ceil(2).max(1)).collect();
        let handles: Vec<_> = chunks.iter().map(|chunk| (chunk.len(), s.spawn(|| chunk.iter().map(decode).collect::<Vec<_>>()))).collect();
        // A thread that panicked still accounts for each of its textures, so they stay paired with their
        // materials below.
        handles.into_iter().flat_map(|(len, h)| h.join().unwrap_or_else(|_| (0..len).map(|_| Err(anyhow!("the texture decoder panicked"))).collect())).collect()
    });
    let mut images = Vec::new();
    let mut map = HashMap::new();
    let mut notes = Vec::new();
    for (tex, result) in wanted.iter().zip(results) {
        match result {
            Ok(img) => {
                map.insert(tex.index(), images.len());
                images.push(img);
            }
            Err(e) => notes.push(format!("unreadable texture ({e:#})")),
        }
    }
    (images, map, notes)
}

fn read_uri(uri: &str, base: &Path) -> Result<Vec<u8>> {
    use base64::Engine;
    if let Some(rest) = uri.strip_prefix("data:") {
        let (_, data) = rest.split_once(";base64,").ok_or_else(|| anyhow!("data URI is not base64"))?;
        return base64::engine::general_purpose::STANDARD.decode(data).map_err(|e| anyhow!("bad base64 in data URI: {e}"));
    }
    let decoded = percent_decode(uri);
    let path = base.join(&decoded);
    std::fs::read(&path).with_context(|| format!("cannot read {}", path.display()))
}

fn percent_decode(text: &str) -> String {
    let bytes = text.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            if let Some(v) = std::str::from_utf8(&bytes[i + 1..i + 3]).ok().and_then(|h| u8::from_str_radix(h, 16).ok()) {
                out.push(v);
                i += 3;
                continue;
            }
        }
        out.push(bytes[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

#[allow(clippy::too_many_arguments)]
fn visit(
    node: &gltf::Node,
    parent: Mat4,
    depth: usize,
    mesh_map: &[Vec<usize>],
    out: &mut Vec<Instance>,
    cameras: &mut Vec<NamedCamera>,
    skipped: &mut BTreeMap<String, usize>,
) -> Result<()> {
    if depth > MAX_NODE_DEPTH {
        bail!("node {} is nested more than {MAX_NODE_DEPTH} deep (a cycle in the node hierarchy?)", node.index());
    }
    let world = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
    if let Some(mesh) = node.mesh() {
        for &m in &mesh_map[mesh.index()] {
            out.push(Instance { mesh: m, world_from_local: world });
        }
    }
    if let Some(cam) = node.camera() {
        let eye = world.transform_point3(Vec3::ZERO);
        let forward = world.transform_vector3(Vec3::NEG_Z).normalize_or_zero();
        let up = world.transform_vector3(Vec3::Y).normalize_or_zero();
        let base = Camera { up: up.to_array(), ..Camera::look_at(eye.to_array(), (eye + forward).to_array(), 50.0) };
        let camera = match cam.projection() {
            gltf::camera::Projection::Perspective(p) => {
                Camera { fov_y_deg: p.yfov().to_degrees().clamp(1.0, 170.0), near: Some(p.znear()), far: p.zfar(), ..base }
            }
            // ymag is half the view's height; the width follows the image's aspect, as the viewport's does.
            gltf::camera::Projection::Orthographic(o) => {
                Camera { near: Some(o.znear().max(0.0)).filter(|n| *n > 0.0), far: Some(o.zfar()), ..base.orthographic(2.0 * o.ymag().abs()) }
            }
        };
        if camera.validate().is_ok() {
            let name = cam.name().map(str::to_string).unwrap_or_else(|| format!("camera {}", cameras.len()));
            cameras.push(NamedCamera { name, camera });
        } else {
            *skipped.entry("degenerate cameras".into()).or_default() += 1;
        }
    }
    for child in node.children() {
        visit(&child, world, depth + 1, mesh_map, out, cameras, skipped)?;
    }
    Ok(())
}

fn triangulate(mode: gltf::mesh::Mode, idx: &[u32]) -> Vec<u32> {
    match mode {
        gltf::mesh::Mode::TriangleStrip => {
            (2..idx.len()).flat_map(|i| if i % 2 == 0 { [idx[i - 2], idx[i - 1], idx[i]] } else { [idx[i - 1], idx[i - 2], idx[i]] }).collect()
        }
        gltf::mesh::Mode::TriangleFan => (2..idx.len()).flat_map(|i| [idx[0], idx[i - 1], idx[i]]).collect(),
        _ => idx[..idx.len() / 3 * 3].to_vec(),
    }
}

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
        .map(|m| json!({"name": m.name, "pbrMetallicRoughness": {"baseColorFactor": m.base_color, "metallicFactor": 0.0, "roughnessFactor": 1.0}}))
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
