//! glTF 2.0 in and out. Reading keeps what shading uses: positions, normals (generated when absent),
//! texture coordinates (with `KHR_texture_transform` applied), indices (strips and fans converted to
//! lists), the default scene's node hierarchy (matrix or TRS), base-colour and emissive factors and textures (sRGB),
//! alpha mask as a cut-out, and cameras as viewpoints. The geometry is what the file describes after
//! decoding and posing: Draco primitives (`gltf_draco`), meshopt-compressed views and quantized
//! attributes (`gltf_data`), morph targets at the node's or mesh's weights and skins posed by their
//! joints (`gltf_mesh`), GPU instancing (`gltf_nodes`); the renderer and both tracers see the same
//! triangles. Instances of blended (`BLEND`, see-through) materials go to `Scene::blended`: ambient
//! obscurance belongs to opaque surfaces, and glass neither occludes nor receives it, so they are not in
//! the G-buffer, the AO or the references; the lit views draw them over the shaded image.
//! Everything else is counted in `Scene::skipped`. A texture that is missing or cannot be decoded is
//! skipped with a note; the material keeps its factor.

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail, Context, Result};

use super::gltf_data::{read_uri, Views};
use super::{gltf_mesh, gltf_nodes};
use ao_truth::Wrap;

use super::gltf_rig::{Rig, RigPrimitive};
use crate::model::scene::{Animated, Material, NamedCamera, Posable, Sampler, Scene, TextureImage};

/// Extensions a file may require that change only how a surface is shaded: drawn with the core
/// metallic-roughness material (base colour factor and texture) and noted in `skipped`.
const SHADING_ONLY: &[&str] = &[
    "KHR_materials_clearcoat",
    "KHR_materials_iridescence",
    "KHR_materials_sheen",
    "KHR_materials_transmission",
    "KHR_materials_volume",
    "KHR_materials_anisotropy",
    "KHR_materials_dispersion",
    "KHR_materials_variants",
    "KHR_materials_pbrSpecularGlossiness",
    "KHR_texture_basisu",
    "EXT_texture_webp",
    "KHR_lights_punctual",
    "EXT_lights_image_based",
];
/// Extensions a file may require that loading applies: compressed and quantized geometry, GPU instancing,
/// texture transforms, unlit materials, emissive strength, and the dielectric reflectance of an index of
/// refraction and a specular factor (`KHR_materials_specular`'s textures are not read: noted).
const APPLIED: &[&str] = &[
    "KHR_materials_emissive_strength",
    "KHR_materials_ior",
    "KHR_materials_specular",
    "KHR_draco_mesh_compression",
    "KHR_mesh_quantization",
    "EXT_meshopt_compression",
    "EXT_mesh_gpu_instancing",
    "KHR_texture_transform",
    "KHR_materials_unlit",
];

/// Loads a `.gltf` or `.glb` file.
pub fn load(path: &Path) -> Result<Scene> {
    let bytes = std::fs::read(path).with_context(|| format!("{}: cannot read", path.display()))?;
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let base = path.parent().map(Path::to_path_buf).unwrap_or_else(|| PathBuf::from("."));
    let scene = load_slice(&bytes, &base, name).with_context(|| path.display().to_string())?;
    // Missing images also say so where a person running the command line looks, once per file.
    for note in scene.skipped.iter().filter(|n| n.contains("unreadable texture")) {
        eprintln!("warning: {}: {note}", path.display());
    }
    Ok(scene)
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
    let (json, blob): (std::borrow::Cow<[u8]>, Option<Vec<u8>>) = if bytes.starts_with(b"glTF") {
        let glb = std::panic::catch_unwind(|| gltf::Glb::from_slice(bytes))
            .map_err(|_| anyhow!("not a readable glTF file: the parser failed on it"))?
            .map_err(|e| anyhow!("not a readable glTF file: {e}"))?;
        (glb.json, glb.bin.map(std::borrow::Cow::into_owned))
    } else {
        (bytes.into(), None)
    };
    let mut value: serde_json::Value = serde_json::from_slice(&json).map_err(|e| anyhow!("not a readable glTF file: {e}"))?;
    tolerate(&mut value);
    let root: gltf::json::Root = serde_json::from_value(value).map_err(|e| anyhow!("not a readable glTF file: {e}"))?;
    // Shading-only extensions the file uses, required or not: the load note says they are drawn as the
    // core material (a glass of KHR_materials_transmission draws opaque).
    let mut shading_only: Vec<(String, bool)> = root
        .extensions_used
        .iter()
        // (A texture extension that is only used has a fallback image, which is read.)
        .filter(|e| SHADING_ONLY.contains(&e.as_str()) && (root.extensions_required.contains(e) || !e.contains("_texture_")))
        .map(|e| (e.clone(), root.extensions_required.contains(e)))
        .collect();
    shading_only.sort();
    for ext in root.extensions_required.iter().map(String::as_str) {
        if SHADING_ONLY.contains(&ext) {
            if !shading_only.iter().any(|(e, _)| e == ext) {
                shading_only.push((ext.to_string(), true));
            }
        } else if !APPLIED.contains(&ext) {
            let known: Vec<&str> = APPLIED.iter().chain(SHADING_ONLY).copied().collect();
            bail!("requires the extension {ext}, which is not supported (supported: {})", known.join(", "));
        }
    }
    check_primitive_accessors(&root)?;
    // Validation after the extension check, so an unsupported compression extension gets its own message.
    // The gltf crate does not know every extension handled here, so it validates the file with the
    // required ones (all handled by now) taken off. Its validation can still panic on files it did not
    // expect; that is an error here too.
    // The crate also insists that every accessor has a buffer view, where the spec lets one without
    // read as zeros (and Draco primitives' accessors have none): the copy it validates points those at
    // view 0, and the document used is the file's own.
    let mut root = root;
    root.extensions_required.clear();
    let mut checked = root.clone();
    if !checked.buffer_views.is_empty() {
        for accessor in &mut checked.accessors {
            if accessor.buffer_view.is_none() && accessor.sparse.is_none() {
                accessor.buffer_view = Some(gltf::json::Index::new(0));
            }
        }
    }
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| gltf::Document::from_json(checked)))
        .map_err(|_| anyhow!("invalid glTF: the parser failed on this file"))?
        .map_err(|e| anyhow!("invalid glTF: {e}"))?;
    let document = gltf::Document::from_json_without_validation(root);
    let buffers = super::gltf_data::buffers(&document, blob.as_deref(), base).context("cannot load its buffers")?;
    let mut scene = from_document(&document, &buffers, base, name)?;
    for (ext, required) in shading_only {
        let what = match ext.as_str() {
            "KHR_lights_punctual" => "lights not drawn (the environment and the sun light the scene)",
            "EXT_lights_image_based" => "the file's image-based light is not used (the viewer's environment lights the scene)",
            "KHR_materials_transmission" | "KHR_materials_volume" => "drawn opaque, with the core material",
            _ => "drawn with the core material",
        };
        scene.skipped.push(format!("{}{ext}: {what}", if required { "required " } else { "" }));
    }
    Ok(scene)
}

/// What the spec allows and the gltf crate's types do not, made explicit before they read the JSON: a
/// scene without `nodes` (an empty scene), and a texture whose image is named only by an extension
/// (KTX2, WebP, ...), which then names that image.
fn tolerate(value: &mut serde_json::Value) {
    if let Some(scenes) = value.get_mut("scenes").and_then(serde_json::Value::as_array_mut) {
        for scene in scenes.iter_mut().filter_map(serde_json::Value::as_object_mut) {
            scene.entry("nodes").or_insert_with(|| serde_json::json!([]));
        }
    }
    if let Some(textures) = value.get_mut("textures").and_then(serde_json::Value::as_array_mut) {
        for texture in textures.iter_mut().filter_map(serde_json::Value::as_object_mut) {
            if texture.contains_key("source") {
                continue;
            }
            let from_extension =
                texture.get("extensions").and_then(serde_json::Value::as_object).and_then(|e| e.values().find_map(|x| x.get("source")).cloned());
            if let Some(source) = from_extension {
                texture.insert("source".into(), source);
            }
        }
    }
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
    let views = Views::new(doc, buffers)?;
    let mut skipped: BTreeMap<String, usize> = BTreeMap::new();

    let (textures, texture_map, texture_notes) = load_textures(doc, &views, base);
    for (note, count) in texture_notes {
        *skipped.entry(note).or_default() += count;
    }
    let mut materials = read_materials(doc, &texture_map, &mut skipped);
    let default_material = materials.len();
    materials.push(Material::plain("default", [1.0; 4]));

    // Each glTF mesh's drawable primitives as the file holds them, with their material and whether a
    // normal map is drawn on them; texture transforms are applied to the coordinates here, so the
    // G-buffer, shading and the tracers' alpha masks all read the transformed ones.
    let mut primitives: Vec<Vec<RigPrimitive>> = Vec::new();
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
            // The vertices carry the base colour texture's coordinates (or the emissive texture's, where
            // there is no base colour texture), and the emissive texture's own where it reads others.
            let base = uv_source(prim.material().pbr_metallic_roughness().base_color_texture());
            let emissive = uv_source(prim.material().emissive_texture());
            let main = base.or(emissive).unwrap_or_default();
            let own = emissive.filter(|e| base.is_some_and(|b| b != *e));
            // A normal map is read through the same coordinates (nearly always so); one that reads others
            // is left out, and said.
            // (Only a map that was decoded: one that could not be read draws nothing and needs no tangents.)
            let normal = prim.material().normal_texture().filter(|n| texture_map.contains_key(&(n.texture().index(), true))).map(|n| normal_uv_source(&n));
            let normal_mapped = normal.is_some_and(|n| n == main || (base.is_none() && emissive.is_none()));
            if normal.is_some() && !normal_mapped {
                *skipped.entry("normal maps reading other texture coordinates than the base colour (drawn without)".into()).or_default() += 1;
            }
            let main = if base.is_none() && emissive.is_none() { normal.unwrap_or_default() } else { main };
            let mut read = gltf_mesh::read(&prim, &label, &views, main.set, own.map(|e| e.set), normal_mapped)?;
            main.apply(&mut read.uvs);
            if let Some(e) = own {
                e.apply(&mut read.emissive_uvs);
            }
            ours.push(RigPrimitive { label, primitive: read, material: prim.material().index().unwrap_or(default_material), normal_mapped });
        }
        primitives.push(ours);
    }

    // Drawn as the first animation starts (a file's rest pose where it has none).
    let (rig, notes) = Rig::new(doc, &views, primitives)?;
    for note in notes {
        *skipped.entry(note).or_default() += 1;
    }
    let pose = rig.pose(None);
    let world = rig.world(&pose)?;
    let (meshes, instances) = rig.place(&pose, &world, &mut skipped)?;
    let scene = doc.default_scene().or_else(|| doc.scenes().next()).ok_or_else(|| anyhow!("the file has no scene"))?;
    let mut cameras = Vec::new();
    for node in gltf_nodes::scene_order(&scene)? {
        if let Some(cam) = node.camera() {
            match gltf_nodes::node_camera(&cam, world[node.index()]) {
                Some(camera) => {
                    let name = cam.name().map(str::to_string).unwrap_or_else(|| format!("camera {}", cameras.len()));
                    cameras.push(NamedCamera { name, camera });
                }
                None => *skipped.entry("degenerate cameras".into()).or_default() += 1,
            }
        }
    }
    let camera_paths = rig.first_tracks().map_or_else(Vec::new, |tracks| crate::model::gltf_anim::camera_paths(doc, tracks));
    let animation = (doc.animations().count() > 0).then(|| {
        let what = match rig.first_animation() {
            Some(name) => format!("animations (drawn as '{name}' starts unless posed: --animation, --time)"),
            None => "animations (none readable; drawn at rest)".into(),
        };
        *skipped.entry(what).or_default() += doc.animations().count();
        let rig = std::sync::Arc::new(rig);
        Animated { animations: rig.animations(), rig, posed: None }
    });
    let skipped = skipped.into_iter().map(|(what, n)| format!("{n} {what}")).collect();
    let mut scene = Scene { name, materials, textures, cameras, camera_paths, skipped, animation, ..Default::default() };
    scene.place(meshes, instances);
    Ok(scene)
}

/// The file's materials as the renderer draws them. A metallic-roughness or occlusion texture that reads
/// other texture coordinates than the material's other maps is left out (its factor kept), with a note.
fn read_materials(doc: &gltf::Document, texture_map: &TextureMap, skipped: &mut BTreeMap<String, usize>) -> Vec<Material> {
    doc.materials()
        .map(|m| {
            let pbr = m.pbr_metallic_roughness();
            let alpha_cutoff = match m.alpha_mode() {
                gltf::material::AlphaMode::Opaque | gltf::material::AlphaMode::Blend => None,
                gltf::material::AlphaMode::Mask => Some(m.alpha_cutoff().unwrap_or(0.5)),
            };
            // The coordinates the vertices carry for this material (as `from_document` picks them).
            // (A normal map counts only where it was decoded, as there.)
            let decoded_normal = m.normal_texture().filter(|n| texture_map.contains_key(&(n.texture().index(), true)));
            let main =
                uv_source(pbr.base_color_texture()).or(uv_source(m.emissive_texture())).or(decoded_normal.map(|n| normal_uv_source(&n))).unwrap_or_default();
            let mut same_uvs = |what: &str, source: UvSource| {
                let same = source == main;
                if !same {
                    *skipped.entry(format!("{what} textures reading other texture coordinates than the base colour (factor used)")).or_default() += 1;
                }
                same
            };
            let metal_rough = pbr.metallic_roughness_texture().filter(|t| same_uvs("metallic-roughness", uv_source(Some(t.clone())).unwrap_or_default()));
            let occlusion = m.occlusion_texture().filter(|t| same_uvs("occlusion", occlusion_uv_source(t)));
            let linear = |index: usize| texture_map.get(&(index, true)).copied();
            // KHR_materials_ior sets the dielectric's reflectance, KHR_materials_specular scales it (its
            // colour taken by its largest channel; its textures are not read).
            // (In f64, so that the default index of 1.5 gives 0.04 exactly, as typed.)
            let ior = f64::from(m.ior().unwrap_or(1.5));
            let f0_ior = ((ior - 1.0) / (ior + 1.0)).powi(2);
            let specular = m.specular().map_or(1.0, |s| f64::from(s.specular_factor() * s.specular_color_factor().into_iter().fold(0.0, f32::max)));
            if m.specular().is_some_and(|s| s.specular_texture().is_some() || s.specular_color_texture().is_some()) {
                *skipped.entry("KHR_materials_specular textures (factors used)".into()).or_default() += 1;
            }
            Material {
                name: m.name().unwrap_or("").to_string(),
                base_color: pbr.base_color_factor(),
                base_color_texture: pbr.base_color_texture().and_then(|t| texture_map.get(&(t.texture().index(), false)).copied()),
                alpha_cutoff,
                blend: m.alpha_mode() == gltf::material::AlphaMode::Blend,
                double_sided: m.double_sided(),
                sampler: pbr.base_color_texture().map(|t| sampler(&t.texture().sampler())).unwrap_or_default(),
                unlit: m.unlit(),
                emissive: m.emissive_factor().map(|c| c * m.emissive_strength().unwrap_or(1.0)),
                emissive_texture: m.emissive_texture().and_then(|t| texture_map.get(&(t.texture().index(), false)).copied()),
                emissive_sampler: m.emissive_texture().map(|t| sampler(&t.texture().sampler())).unwrap_or_default(),
                normal_texture: m.normal_texture().and_then(|t| linear(t.texture().index())),
                normal_scale: m.normal_texture().map_or(1.0, |t| t.scale()),
                normal_sampler: m.normal_texture().map(|t| sampler(&t.texture().sampler())).unwrap_or_default(),
                metallic: pbr.metallic_factor().clamp(0.0, 1.0),
                roughness: pbr.roughness_factor().clamp(0.0, 1.0),
                metallic_roughness_texture: metal_rough.as_ref().and_then(|t| linear(t.texture().index())),
                metallic_roughness_sampler: metal_rough.as_ref().map(|t| sampler(&t.texture().sampler())).unwrap_or_default(),
                occlusion_texture: occlusion.as_ref().and_then(|t| linear(t.texture().index())),
                occlusion_strength: occlusion.as_ref().map_or(1.0, |t| t.strength().clamp(0.0, 1.0)),
                occlusion_sampler: occlusion.as_ref().map(|t| sampler(&t.texture().sampler())).unwrap_or_default(),
                specular_f0: (f0_ior * specular).clamp(0.0, 1.0) as f32,
            }
        })
        .collect()
}

/// Which texture coordinates a texture reads: the set (after a transform's override) and the transform.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct UvSource {
    set: u32,
    /// Offset, rotation (radians) and scale of `KHR_texture_transform`.
    transform: Option<([f32; 2], f32, [f32; 2])>,
}

impl UvSource {
    fn apply(&self, uvs: &mut [[f32; 2]]) {
        if let Some((offset, rotation, scale)) = self.transform {
            gltf_mesh::transform_uvs(uvs, offset, rotation, scale);
        }
    }
}

fn uv_source(info: Option<gltf::texture::Info>) -> Option<UvSource> {
    let info = info?;
    let t = info.texture_transform();
    Some(UvSource { set: t.as_ref().and_then(|t| t.tex_coord()).unwrap_or(info.tex_coord()), transform: t.map(|t| (t.offset(), t.rotation(), t.scale())) })
}

/// `uv_source` for a normal texture, whose type in the gltf crate does not read `KHR_texture_transform`.
fn normal_uv_source(n: &gltf::material::NormalTexture) -> UvSource {
    transformed_uv_source(n.tex_coord(), n.extension_value("KHR_texture_transform"))
}

/// `uv_source` for an occlusion texture, whose type in the gltf crate does not read `KHR_texture_transform`.
fn occlusion_uv_source(o: &gltf::material::OcclusionTexture) -> UvSource {
    let t = o.extension_value("KHR_texture_transform");
    transformed_uv_source(o.tex_coord(), t)
}

/// A texture's coordinates from its `texCoord` and the JSON of its `KHR_texture_transform`, if any.
fn transformed_uv_source(tex_coord: u32, t: Option<&serde_json::Value>) -> UvSource {
    let pair = |key: &str, default: [f32; 2]| {
        t.and_then(|t| t.get(key))
            .and_then(|v| v.as_array())
            .map_or(default, |a| [0, 1].map(|i| a.get(i).and_then(serde_json::Value::as_f64).map_or(default[i], |x| x as f32)))
    };
    let rotation = t.and_then(|t| t.get("rotation")).and_then(serde_json::Value::as_f64).unwrap_or(0.0) as f32;
    let set = t.and_then(|t| t.get("texCoord")).and_then(serde_json::Value::as_u64).map_or(tex_coord, |s| s as u32);
    UvSource { set, transform: t.map(|_| (pair("offset", [0.0, 0.0]), rotation, pair("scale", [1.0, 1.0]))) }
}

/// A glTF sampler as the renderer and the tracers' masks read it.
fn sampler(s: &gltf::texture::Sampler) -> Sampler {
    use gltf::texture::{MagFilter, MinFilter, WrappingMode};
    let wrap = |w: WrappingMode| match w {
        WrappingMode::Repeat => Wrap::Repeat,
        WrappingMode::ClampToEdge => Wrap::Clamp,
        WrappingMode::MirroredRepeat => Wrap::Mirror,
    };
    Sampler {
        wrap: [wrap(s.wrap_s()), wrap(s.wrap_t())],
        nearest_mag: s.mag_filter() == Some(MagFilter::Nearest),
        nearest_min: matches!(s.min_filter(), Some(MinFilter::Nearest | MinFilter::NearestMipmapNearest | MinFilter::NearestMipmapLinear)),
    }
}

/// The images decoded, by glTF texture index and whether they are read as linear data (normal,
/// metallic-roughness and occlusion maps).
type TextureMap = HashMap<(usize, bool), usize>;

/// Decodes every texture used as a base colour, an emission (sRGB), a normal map, a metallic-roughness or
/// an occlusion map (linear), two at a
/// time. Returns the images, the map from glTF texture to image, and notes for textures that could not
/// be read.
fn load_textures(doc: &gltf::Document, views: &Views, base: &Path) -> (Vec<TextureImage>, TextureMap, Vec<(String, usize)>) {
    let mut wanted: Vec<(gltf::Texture, bool)> = Vec::new();
    for m in doc.materials() {
        let colour = [m.pbr_metallic_roughness().base_color_texture(), m.emissive_texture()].into_iter().flatten().map(|i| (i.texture(), false));
        let data = [
            m.normal_texture().map(|n| n.texture()),
            m.pbr_metallic_roughness().metallic_roughness_texture().map(|t| t.texture()),
            m.occlusion_texture().map(|o| o.texture()),
        ];
        for (texture, linear) in colour.chain(data.into_iter().flatten().map(|t| (t, true))) {
            if !wanted.iter().any(|(t, l)| t.index() == texture.index() && *l == linear) {
                wanted.push((texture, linear));
            }
        }
    }
    let decode = |(tex, linear): &(gltf::Texture, bool)| -> Result<TextureImage> {
        let image = tex.source();
        // Named by the file's name for it, else by its image's index and where it comes from.
        let label = match (tex.name().or(image.name()), image.source()) {
            (Some(name), _) => format!("texture {} ('{name}')", tex.index()),
            (None, gltf::image::Source::Uri { uri, .. }) if !uri.starts_with("data:") => format!("texture {} (image {}, '{uri}')", tex.index(), image.index()),
            (None, _) => format!("texture {} (image {}, embedded)", tex.index(), image.index()),
        };
        let (bytes, mime): (Vec<u8>, Option<&str>) = match image.source() {
            gltf::image::Source::View { view, mime_type } => {
                (views.bytes(view.index()).ok_or_else(|| anyhow!("{label}: no buffer view {}", view.index()))?.to_vec(), Some(mime_type))
            }
            gltf::image::Source::Uri { uri, mime_type } => (read_uri(uri, base).with_context(|| label.clone())?, mime_type),
        };
        // KTX2 (KHR_texture_basisu's container) has no maintained pure-Rust Basis Universal transcoder.
        if bytes.starts_with(&[0xAB, b'K', b'T', b'X', b' ', b'2', b'0', 0xBB]) || mime == Some("image/ktx2") {
            bail!("{label}: a KTX2 / Basis Universal image (KHR_texture_basisu), which is not decoded");
        }
        let decoded = image::load_from_memory(&bytes).map_err(|e| anyhow!("{label}: cannot decode: {e}"))?.to_rgba8();
        let (width, height) = decoded.dimensions();
        Ok(TextureImage { name: label, width, height, rgba8: decoded.into_raw(), linear: *linear })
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
    let mut failed = Vec::new();
    // An image that fails as colour and as data is one image that could not be read.
    let mut failed_images = std::collections::HashSet::new();
    for ((tex, linear), result) in wanted.iter().zip(results) {
        match result {
            Ok(img) => {
                map.insert((tex.index(), *linear), images.len());
                images.push(img);
            }
            Err(e) if failed_images.insert(tex.source().index()) => failed.push(format!("{e:#}")),
            Err(_) => {}
        }
    }
    (images, map, unreadable_note(&failed))
}

/// One note for every texture that could not be read, counted, the first three named: a file with a
/// dozen missing images gets one line, not a dozen.
fn unreadable_note(failed: &[String]) -> Vec<(String, usize)> {
    if failed.is_empty() {
        return Vec::new();
    }
    let shown: Vec<&str> = failed.iter().take(3).map(String::as_str).collect();
    let more = if failed.len() > 3 { format!("; and {} more", failed.len() - 3) } else { String::new() };
    let what = if failed.len() == 1 { "texture" } else { "textures" };
    vec![(format!("unreadable {what}, drawn with the material's factors ({}{more})", shown.join("; ")), failed.len())]
}
