//! A glTF file's default scene as something that can be posed: the primitives as the file holds them,
//! every node's rest transform, mesh, skin, morph weights and instanced copies, each skin's joints, and
//! every animation's tracks. `place` turns a pose (`gltf_anim::pose_at`, or the file's rest) into our
//! meshes and instances: node transforms composed, morph targets blended at their weights, skins posed by
//! their joints, copies placed. Loading draws the pose at the start of the first animation; a file with
//! animations keeps its rig in the scene (`Scene::animation`), so any animation can be posed at any time.

use std::collections::{BTreeMap, HashMap};

use anyhow::{bail, Result};
use glam::{Mat4, Quat, Vec3};

use super::gltf_anim::{self, Pose, Tracks};
use super::gltf_data::Views;
use super::{gltf_mesh, gltf_nodes};
use crate::model::scene::{AnimationInfo, Instance, Mesh, Posable};

/// One primitive of a glTF mesh as read: its label, its data, its material and whether a normal map is
/// drawn on it.
pub struct RigPrimitive {
    pub label: String,
    pub primitive: gltf_mesh::Primitive,
    pub material: usize,
    pub normal_mapped: bool,
}

struct RigNode {
    rest: (Vec3, Quat, Vec3),
    /// The file's matrix or TRS, exactly (a matrix need not decompose).
    rest_matrix: Mat4,
    mesh: Option<usize>,
    skin: Option<usize>,
    /// The node's morph weights, else its mesh's.
    weights: Vec<f32>,
    /// `EXT_mesh_gpu_instancing`'s copies in the node's space (one identity without it).
    copies: Vec<Mat4>,
}

/// See the module's documentation.
pub struct Rig {
    primitives: Vec<Vec<RigPrimitive>>,
    nodes: Vec<RigNode>,
    parent: Vec<Option<usize>>,
    /// The default scene's nodes, parents before children.
    order: Vec<usize>,
    skins: Vec<(Vec<usize>, Vec<Mat4>)>,
    animations: Vec<Tracks>,
}

impl Rig {
    /// Reads the default scene's nodes and skins and every animation of `doc`; the notes name each
    /// animation channel left out and why.
    pub fn new(doc: &gltf::Document, views: &Views, primitives: Vec<Vec<RigPrimitive>>) -> Result<(Self, Vec<String>)> {
        let scene = doc.default_scene().or_else(|| doc.scenes().next()).ok_or_else(|| anyhow::anyhow!("the file has no scene"))?;
        let order: Vec<usize> = gltf_nodes::scene_order(&scene)?.iter().map(gltf::Node::index).collect();
        // Instanced copies and skins are read only for the meshes the default scene draws: a broken
        // extension or skin elsewhere in the file does not stop it loading.
        let drawn: std::collections::BTreeSet<usize> = order.iter().copied().filter(|n| doc.nodes().nth(*n).is_some_and(|n| n.mesh().is_some())).collect();
        let mut nodes = Vec::new();
        for node in doc.nodes() {
            let (t, r, s) = node.transform().decomposed();
            let weights = node.weights().or(node.mesh().and_then(|m| m.weights())).unwrap_or(&[]).to_vec();
            nodes.push(RigNode {
                rest: (Vec3::from(t), Quat::from_array(r), Vec3::from(s)),
                rest_matrix: Mat4::from_cols_array_2d(&node.transform().matrix()),
                mesh: node.mesh().map(|m| m.index()),
                skin: node.skin().map(|s| s.index()),
                weights,
                copies: if drawn.contains(&node.index()) { gltf_nodes::instance_transforms(&node, doc, views)? } else { vec![Mat4::IDENTITY] },
            });
        }
        let used: std::collections::BTreeSet<usize> = doc.nodes().filter(|n| drawn.contains(&n.index())).filter_map(|n| n.skin().map(|s| s.index())).collect();
        let skins = doc
            .skins()
            .map(|s| if used.contains(&s.index()) { gltf_nodes::skin_joints(&s, views) } else { Ok((Vec::new(), Vec::new())) })
            .collect::<Result<Vec<_>>>()?;
        let mut notes = Vec::new();
        let animations = (0..doc.animations().count())
            .map(|i| {
                let (tracks, n) = gltf_anim::read_animation(doc, views, i);
                notes.extend(n);
                tracks
            })
            .collect();
        Ok((Self { primitives, nodes, parent: gltf_nodes::parents(doc)?, order, skins, animations }, notes))
    }

    /// The pose at `t` seconds of animation `animation`; the start of the first animation without one
    /// (the rest pose where the file has none).
    pub fn pose(&self, at: Option<(usize, f32)>) -> Pose {
        let rest: Vec<(Vec3, Quat, Vec3)> = self.nodes.iter().map(|n| n.rest).collect();
        match at.or_else(|| self.animations.first().map(|a| (0, a.start))) {
            Some((i, t)) if i < self.animations.len() => gltf_anim::pose_at(&self.animations[i], &rest, t),
            _ => Pose { local: vec![None; self.nodes.len()], ..Default::default() },
        }
    }

    /// Every node's world transform in `pose`.
    pub fn world(&self, pose: &Pose) -> Result<Vec<Mat4>> {
        let local: Vec<Mat4> = self.nodes.iter().enumerate().map(|(i, n)| pose.local.get(i).copied().flatten().unwrap_or(n.rest_matrix)).collect();
        gltf_nodes::compose(&self.parent, &local)
    }

    /// The first animation's tracks (what its camera paths follow), where it has a readable channel.
    pub fn first_tracks(&self) -> Option<&Tracks> {
        self.animations.first().filter(|a| !a.is_empty())
    }

    /// The first animation's name, for the load note.
    pub fn first_animation(&self) -> Option<&str> {
        self.first_tracks().map(|a| a.name.as_str())
    }

    /// The default scene's meshes and instances in `pose` (`world`: its node transforms). A glTF mesh at
    /// one set of morph weights becomes our meshes once, however many nodes place it; one whose weights
    /// an animation sets, once per node, so every pose of the file has the same meshes in the same order.
    pub fn place(&self, pose: &Pose, world: &[Mat4], skipped: &mut BTreeMap<String, usize>) -> Result<(Vec<Mesh>, Vec<Instance>)> {
        let mut meshes: Vec<Mesh> = Vec::new();
        let mut instances = Vec::new();
        let mut built: HashMap<(usize, Option<usize>, Vec<u32>), Vec<usize>> = HashMap::new();
        let moves_weights = |n: usize| self.animations.iter().any(|a| a.moves_weights(n));
        for &n in &self.order {
            let node = &self.nodes[n];
            let Some(mesh) = node.mesh else { continue };
            let Some(prims) = self.primitives.get(mesh) else { bail!("node {n} names mesh {mesh}, which the file does not have") };
            let weights = pose.weights.get(&n).map(Vec::as_slice).unwrap_or(&node.weights);
            if let Some(skin) = node.skin {
                // A skinned mesh is placed by its joints alone; the node's own transform does not apply.
                let Some((joints, binds)) = self.skins.get(skin) else { bail!("node {n} names skin {skin}, which the file does not have") };
                let matrices: Vec<Mat4> = joints.iter().zip(binds).map(|(j, b)| world.get(*j).copied().unwrap_or(Mat4::IDENTITY) * *b).collect();
                for id in build(prims, weights, Some(&matrices), &mut meshes, skipped) {
                    instances.push(Instance { mesh: id, world_from_local: Mat4::IDENTITY });
                }
            } else {
                let key = (mesh, moves_weights(n).then_some(n), weights.iter().map(|w| w.to_bits()).collect());
                let ids = match built.get(&key) {
                    Some(ids) => ids.clone(),
                    None => {
                        let ids = build(prims, weights, None, &mut meshes, skipped);
                        built.insert(key, ids.clone());
                        ids
                    }
                };
                for copy in &node.copies {
                    instances.extend(ids.iter().map(|&id| Instance { mesh: id, world_from_local: world[n] * *copy }));
                }
            }
        }
        Ok((meshes, instances))
    }

    fn find(&self, which: &str) -> Result<usize> {
        if let Some(i) = self.animations.iter().position(|a| a.name == which) {
            return Ok(i);
        }
        match which.trim().parse::<usize>() {
            Ok(i) if i < self.animations.len() => Ok(i),
            _ => {
                let names: Vec<String> = self.animations.iter().enumerate().map(|(i, a)| format!("{i} '{}'", a.name)).collect();
                bail!("the file has no animation '{which}' (it has {})", if names.is_empty() { "none".to_string() } else { names.join(", ") })
            }
        }
    }
}

impl Posable for Rig {
    fn animations(&self) -> Vec<AnimationInfo> {
        self.animations.iter().map(|a| AnimationInfo { name: a.name.clone(), start: f64::from(a.start), end: f64::from(a.end) }).collect()
    }

    fn find(&self, which: &str) -> Result<usize> {
        Rig::find(self, which)
    }

    fn place_at(&self, animation: usize, t: f64) -> Result<(Vec<Mesh>, Vec<Instance>)> {
        if !t.is_finite() {
            bail!("the time {t} is not a number of seconds");
        }
        let pose = self.pose(Some((animation, t as f32)));
        let world = self.world(&pose)?;
        self.place(&pose, &world, &mut BTreeMap::new())
    }
}

/// Our meshes of one glTF mesh's primitives at `weights`, posed by `joints` where skinned; their indices
/// in `meshes`.
fn build(prims: &[RigPrimitive], weights: &[f32], joints: Option<&[Mat4]>, meshes: &mut Vec<Mesh>, skipped: &mut BTreeMap<String, usize>) -> Vec<usize> {
    let mut ids = Vec::new();
    for RigPrimitive { label, primitive, material, normal_mapped } in prims {
        let Some(t) = primitive.triangles(weights, joints, skipped) else { continue };
        // Tangents only where a normal map needs them: the file's, else MikkTSpace's.
        let tangents = match (normal_mapped, t.tangents) {
            (false, _) => Vec::new(),
            (true, Some(file)) => file,
            (true, None) if !t.uvs.is_empty() => {
                *skipped.entry("normal-mapped primitives without tangents (MikkTSpace tangents generated)".into()).or_default() += 1;
                crate::model::tangents::generate(&t.positions, &t.normals, &t.uvs, &t.indices)
            }
            (true, None) => {
                *skipped.entry("normal maps on primitives without texture coordinates (drawn without)".into()).or_default() += 1;
                Vec::new()
            }
        };
        ids.push(meshes.len());
        meshes.push(Mesh {
            name: label.clone(),
            positions: t.positions,
            normals: t.normals,
            uvs: t.uvs,
            emissive_uvs: t.emissive_uvs,
            tangents,
            colors: t.colors,
            indices: t.indices,
            material: *material,
        });
    }
    ids
}
