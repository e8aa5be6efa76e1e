//! One glTF primitive's triangles: positions, normals, texture coordinates and indices read through
//! `gltf_data` (so quantized and meshopt-compressed attributes read as plain ones do), morph targets
//! blended at the given weights, and skins posed by their joints.

use std::collections::BTreeMap;

use anyhow::{anyhow, bail, Result};
use glam::{Mat3, Mat4, Vec3};

use super::gltf_data::{normalize, read_indices, read_vec, Views};
use super::gltf_draco;
use super::scene::generate_normals;

/// One primitive's attributes as the file holds them, before morphing and skinning.
#[derive(Clone, Debug)]
pub struct Primitive {
    pub positions: Vec<[f32; 3]>,
    /// `None` where the file has none (generated after morphing and skinning).
    pub normals: Option<Vec<[f32; 3]>>,
    /// The file's `TANGENT`s, read only for a normal-mapped material; `None` where it has none.
    pub tangents: Option<Vec<[f32; 4]>>,
    pub uvs: Vec<[f32; 2]>,
    /// The emissive texture's own coordinates where it reads another set than `uvs` (else empty).
    pub emissive_uvs: Vec<[f32; 2]>,
    /// Linear RGBA vertex colours (`COLOR_0`, RGB ones with alpha 1); empty where the file has none.
    pub colors: Vec<[f32; 4]>,
    /// Triangle list indices, degenerate and non-finite triangles not yet removed.
    pub indices: Vec<u32>,
    pub targets: Vec<MorphTarget>,
    pub joints: Option<Joints>,
}

/// One morph target: position and normal displacements, either absent.
#[derive(Clone, Debug)]
pub struct MorphTarget {
    pub positions: Option<Vec<[f32; 3]>>,
    pub normals: Option<Vec<[f32; 3]>>,
}

/// Per vertex of a skinned primitive: four joints (indices into the skin's joint list) and their weights.
#[derive(Clone, Debug)]
pub struct Joints {
    pub joints: Vec<[f32; 4]>,
    pub weights: Vec<[f32; 4]>,
}

/// What a primitive becomes: the triangles a mesh draws.
pub struct Triangles {
    pub positions: Vec<[f32; 3]>,
    pub normals: Vec<[f32; 3]>,
    pub uvs: Vec<[f32; 2]>,
    pub emissive_uvs: Vec<[f32; 2]>,
    pub colors: Vec<[f32; 4]>,
    /// The file's tangents, posed with the positions; `None` where it has none.
    pub tangents: Option<Vec<[f32; 4]>>,
    pub indices: Vec<u32>,
}

/// Applies a `KHR_texture_transform` to texture coordinates: scale, then rotate by `rotation` radians
/// (counter-clockwise in UV space as the extension defines it), then offset.
pub fn transform_uvs(uvs: &mut [[f32; 2]], offset: [f32; 2], rotation: f32, scale: [f32; 2]) {
    let (s, c) = rotation.sin_cos();
    for uv in uvs {
        let (u, v) = (uv[0] * scale[0], uv[1] * scale[1]);
        *uv = [c * u + s * v + offset[0], -s * u + c * v + offset[1]];
    }
}

/// Converts strips and fans to lists.
pub fn triangulate(mode: gltf::mesh::Mode, idx: &[u32]) -> Vec<u32> {
    match mode {
        gltf::mesh::Mode::TriangleStrip => {
            (2..idx.len()).flat_map(|i| if i % 2 == 0 { [idx[i - 2], idx[i - 1], idx[i]] } else { [idx[i - 1], idx[i - 2], idx[i]] }).collect()
        }
        gltf::mesh::Mode::TriangleFan => (2..idx.len()).flat_map(|i| [idx[0], idx[i - 1], idx[i]]).collect(),
        _ => idx[..idx.len() / 3 * 3].to_vec(),
    }
}

/// Reads `prim`'s attributes, texture coordinates from set `uv_set` (the one its base colour texture
/// reads) and, where the emissive texture reads another one, from `emissive_uv_set` too; an error names
/// `label` and what is malformed.
pub fn read(prim: &gltf::Primitive, label: &str, views: &Views, uv_set: u32, emissive_uv_set: Option<u32>, tangents: bool) -> Result<Primitive> {
    let draco = prim.extension_value("KHR_draco_mesh_compression").map(|ext| gltf_draco::decode(ext, views, label)).transpose()?;
    let draco = draco.as_ref();
    let positions = attribute::<3>(prim, gltf::Semantic::Positions, views, draco, label)?.ok_or_else(|| anyhow!("{label}: no POSITION attribute"))?;
    let n = positions.len();
    let same_count = |name: &str, len: usize| -> Result<()> {
        if len != n {
            bail!("{label}: {len} {name} for {n} positions");
        }
        Ok(())
    };
    let normals = attribute::<3>(prim, gltf::Semantic::Normals, views, draco, label)?;
    if let Some(v) = &normals {
        same_count("normals", v.len())?;
    }
    let uvs = attribute::<2>(prim, gltf::Semantic::TexCoords(uv_set), views, draco, label)?.unwrap_or_default();
    if !uvs.is_empty() {
        same_count("texture coordinates", uvs.len())?;
    }
    let tangents = if tangents { attribute::<4>(prim, gltf::Semantic::Tangents, views, draco, label)? } else { None };
    if let Some(t) = &tangents {
        same_count("tangents", t.len())?;
    }
    let emissive_uvs = match emissive_uv_set {
        Some(set) => attribute::<2>(prim, gltf::Semantic::TexCoords(set), views, draco, label)?.unwrap_or_default(),
        None => Vec::new(),
    };
    if !emissive_uvs.is_empty() {
        same_count("emissive texture coordinates", emissive_uvs.len())?;
    }
    let colors = match prim.get(&gltf::Semantic::Colors(0)).map(|a| a.dimensions()) {
        Some(gltf::accessor::Dimensions::Vec3) => {
            attribute::<3>(prim, gltf::Semantic::Colors(0), views, draco, label)?.unwrap_or_default().into_iter().map(|[r, g, b]| [r, g, b, 1.0]).collect()
        }
        Some(_) => attribute::<4>(prim, gltf::Semantic::Colors(0), views, draco, label)?.unwrap_or_default(),
        None => Vec::new(),
    };
    if !colors.is_empty() {
        same_count("vertex colours", colors.len())?;
    }
    let raw_indices = match (draco, prim.indices()) {
        (Some(d), _) => d.indices.clone(),
        (None, Some(a)) => read_indices(&a, views, &format!("{label} indices"))?,
        (None, None) => (0..n as u32).collect(),
    };
    if let Some(bad) = raw_indices.iter().find(|i| **i as usize >= n) {
        bail!("{label}: index {bad} is out of range for {n} vertices");
    }
    let mut targets = Vec::new();
    for (t, target) in prim.morph_targets().enumerate() {
        let read = |a: Option<gltf::Accessor>, what: &str| -> Result<Option<Vec<[f32; 3]>>> {
            a.map(|a| {
                let v = read_vec::<3>(&a, views, &format!("{label} morph target {t} {what}"))?;
                same_count(&format!("morph target {t} {what} displacements"), v.len())?;
                Ok(v)
            })
            .transpose()
        };
        targets.push(MorphTarget { positions: read(target.positions(), "POSITION")?, normals: read(target.normals(), "NORMAL")? });
    }
    let joints =
        match (attribute::<4>(prim, gltf::Semantic::Joints(0), views, draco, label)?, attribute::<4>(prim, gltf::Semantic::Weights(0), views, draco, label)?) {
            (Some(j), Some(w)) => {
                same_count("joint sets", j.len())?;
                same_count("weight sets", w.len())?;
                Some(Joints { joints: j, weights: w })
            }
            _ => None,
        };
    let indices = if draco.is_some() { raw_indices } else { triangulate(prim.mode(), &raw_indices) };
    Ok(Primitive { positions, normals, tangents, uvs, emissive_uvs, colors, indices, targets, joints })
}

/// The attribute `semantic` of `prim` as `N`-component elements: from its Draco data when the primitive
/// is compressed and the extension holds it, otherwise from its accessor. `None` when it has none.
fn attribute<const N: usize>(
    prim: &gltf::Primitive,
    semantic: gltf::Semantic,
    views: &Views,
    draco: Option<&gltf_draco::Decoded>,
    label: &str,
) -> Result<Option<Vec<[f32; N]>>> {
    let Some(accessor) = prim.get(&semantic) else { return Ok(None) };
    let name = semantic.to_string();
    if let Some(decoded) = draco {
        // Draco hands integer attributes back as their integers; the accessor says whether they are
        // normalized, and they are then mapped as an accessor's would be.
        let (normalized, t) = (accessor.normalized(), accessor.data_type());
        if let Some(values) = decoded.attribute::<N>(&name, |v| if normalized { normalize(v, t) } else { v }) {
            return Ok(Some(values));
        }
    }
    read_vec::<N>(&accessor, views, &format!("{label} {name}")).map(Some)
}

impl Primitive {
    /// The triangles at morph `weights` (missing weights count as 0), posed by `joint_matrices` (each
    /// joint's world transform times its inverse bind matrix) when given, with non-finite and zero-area
    /// triangles dropped and noted in `skipped`. `None` when nothing is left to draw.
    pub fn triangles(&self, weights: &[f32], joint_matrices: Option<&[Mat4]>, skipped: &mut BTreeMap<String, usize>) -> Option<Triangles> {
        let mut positions = self.positions.clone();
        let mut normals = self.normals.clone();
        // glTF: a primitive without normals has its tangents ignored (they are made again from the
        // generated normals).
        let mut tangents = self.tangents.clone().filter(|_| self.normals.is_some());
        for (k, MorphTarget { positions: dp, normals: dn }) in self.targets.iter().enumerate() {
            let w = weights.get(k).copied().unwrap_or(0.0);
            if w == 0.0 {
                continue;
            }
            if let Some(dp) = dp {
                for (p, d) in positions.iter_mut().zip(dp) {
                    *p = (Vec3::from(*p) + w * Vec3::from(*d)).to_array();
                }
            }
            if let (Some(normals), Some(dn)) = (normals.as_mut(), dn) {
                for (n, d) in normals.iter_mut().zip(dn) {
                    *n = (Vec3::from(*n) + w * Vec3::from(*d)).to_array();
                }
            }
        }
        if let (Some(matrices), Some(Joints { joints, weights: jweights })) = (joint_matrices, &self.joints) {
            for (i, (j, w)) in joints.iter().zip(jweights).enumerate() {
                let mut skin = Mat4::ZERO;
                for c in 0..4 {
                    if w[c] != 0.0 {
                        let m = matrices.get(j[c] as usize).copied().unwrap_or(Mat4::IDENTITY);
                        skin += m * w[c];
                    }
                }
                positions[i] = skin.transform_point3(Vec3::from(positions[i])).to_array();
                if let Some(normals) = normals.as_mut() {
                    let normal_matrix = Mat3::from_mat4(skin).inverse().transpose();
                    normals[i] = (normal_matrix * Vec3::from(normals[i])).normalize_or_zero().to_array();
                }
                if let Some(tangents) = tangents.as_mut() {
                    // A mirroring skin flips the bitangent, as a mirroring node transform does.
                    let [x, y, z, w] = tangents[i];
                    let w = if Mat3::from_mat4(skin).determinant() < 0.0 { -w } else { w };
                    tangents[i] = skin.transform_vector3(Vec3::new(x, y, z)).normalize_or_zero().extend(w).to_array();
                }
            }
        }
        let mut indices = self.indices.clone();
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
        indices =
            indices.chunks_exact(3).filter(|t| (corner(t[1]) - corner(t[0])).cross(corner(t[2]) - corner(t[0])) != Vec3::ZERO).flatten().copied().collect();
        if indices.len() / 3 < before {
            *skipped.entry("zero-area triangles (dropped)".into()).or_default() += before - indices.len() / 3;
        }
        if indices.is_empty() {
            *skipped.entry("primitives with no triangles left to draw".into()).or_default() += 1;
            return None;
        }
        let normals = match normals {
            Some(n) => n,
            None => {
                *skipped.entry("primitives without normals (generated)".into()).or_default() += 1;
                generate_normals(&positions, &indices)
            }
        };
        Some(Triangles { positions, normals, uvs: self.uvs.clone(), emissive_uvs: self.emissive_uvs.clone(), colors: self.colors.clone(), tangents, indices })
    }
}
