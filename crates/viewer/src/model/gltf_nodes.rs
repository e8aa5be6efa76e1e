//! Where a glTF file's meshes go: every node's world transform, the default scene's nodes in the order
//! they are met, the copies `EXT_mesh_gpu_instancing` asks for, a skin's joints and inverse binds, and
//! the viewpoints of camera nodes.

use anyhow::{anyhow, bail, Result};
use glam::{Mat4, Quat, Vec3};

use super::camera::Camera;
use super::gltf_data::{read_vec, Views};

/// Nodes nested deeper than this are refused (a cycle, or a file built to exhaust the stack).
pub const MAX_NODE_DEPTH: usize = 256;

/// Every node's parent (by index), checked: a node that two nodes claim as their child is refused.
pub fn parents(doc: &gltf::Document) -> Result<Vec<Option<usize>>> {
    let mut parent: Vec<Option<usize>> = vec![None; doc.nodes().count()];
    for node in doc.nodes() {
        for child in node.children() {
            if let Some(previous) = parent[child.index()].replace(node.index()) {
                if previous != node.index() {
                    bail!("node {} is the child of both node {previous} and node {}", child.index(), node.index());
                }
            }
        }
    }
    Ok(parent)
}

/// The world transform of every node (its parents' transforms times its own `local` one), whether or not
/// the default scene holds it: a skin's joints may hang anywhere.
pub fn compose(parent: &[Option<usize>], local: &[Mat4]) -> Result<Vec<Mat4>> {
    let mut world: Vec<Option<Mat4>> = vec![None; local.len()];
    for start in 0..local.len() {
        // Walk up to the first node whose transform is known (or a root), then back down.
        let mut chain = vec![start];
        while world[*chain.last().unwrap_or(&start)].is_none() {
            let Some(up) = parent[chain[chain.len() - 1]] else { break };
            if chain.len() > MAX_NODE_DEPTH {
                bail!("node {start} is nested more than {MAX_NODE_DEPTH} deep (a cycle in the node hierarchy?)");
            }
            chain.push(up);
        }
        let mut above = match world[chain[chain.len() - 1]] {
            Some(m) => {
                chain.pop();
                m
            }
            None => Mat4::IDENTITY,
        };
        for &n in chain.iter().rev() {
            above *= local[n];
            world[n] = Some(above);
        }
    }
    Ok(world.into_iter().map(|m| m.unwrap_or(Mat4::IDENTITY)).collect())
}

/// The nodes of `scene`, parents before children, in the file's order.
pub fn scene_order<'a>(scene: &gltf::Scene<'a>) -> Result<Vec<gltf::Node<'a>>> {
    fn walk<'a>(node: gltf::Node<'a>, depth: usize, out: &mut Vec<gltf::Node<'a>>) -> Result<()> {
        if depth > MAX_NODE_DEPTH {
            bail!("node {} is nested more than {MAX_NODE_DEPTH} deep (a cycle in the node hierarchy?)", node.index());
        }
        let children: Vec<gltf::Node<'a>> = node.children().collect();
        out.push(node);
        for child in children {
            walk(child, depth + 1, out)?;
        }
        Ok(())
    }
    let mut out = Vec::new();
    for node in scene.nodes() {
        walk(node, 0, &mut out)?;
    }
    Ok(out)
}

/// The copies of `node`'s mesh that `EXT_mesh_gpu_instancing` places, each a transform in the node's
/// space (translation, rotation and scale per copy, any of them absent); one identity when the node has
/// no such extension.
pub fn instance_transforms(node: &gltf::Node, doc: &gltf::Document, views: &Views) -> Result<Vec<Mat4>> {
    let Some(ext) = node.extension_value("EXT_mesh_gpu_instancing") else { return Ok(vec![Mat4::IDENTITY]) };
    let label = format!("node {} EXT_mesh_gpu_instancing", node.index());
    let attributes = ext.get("attributes").and_then(|a| a.as_object()).ok_or_else(|| anyhow!("{label}: no attributes"))?;
    let accessor = |name: &str| -> Result<Option<gltf::Accessor>> {
        let Some(value) = attributes.get(name) else { return Ok(None) };
        let index = value.as_u64().ok_or_else(|| anyhow!("{label}: {name} is not an accessor index"))? as usize;
        doc.accessors().nth(index).map(Some).ok_or_else(|| anyhow!("{label}: {name} names accessor {index}, which the file does not have"))
    };
    let translations = accessor("TRANSLATION")?.map(|a| read_vec::<3>(&a, views, &format!("{label} TRANSLATION"))).transpose()?;
    let rotations = accessor("ROTATION")?.map(|a| read_vec::<4>(&a, views, &format!("{label} ROTATION"))).transpose()?;
    let scales = accessor("SCALE")?.map(|a| read_vec::<3>(&a, views, &format!("{label} SCALE"))).transpose()?;
    let counts: Vec<usize> =
        [translations.as_ref().map(Vec::len), rotations.as_ref().map(Vec::len), scales.as_ref().map(Vec::len)].into_iter().flatten().collect();
    let Some(&count) = counts.first() else { bail!("{label}: none of TRANSLATION, ROTATION and SCALE") };
    if counts.iter().any(|c| *c != count) {
        bail!("{label}: its attributes hold different counts ({counts:?})");
    }
    Ok((0..count)
        .map(|i| {
            let t = translations.as_ref().map_or(Vec3::ZERO, |v| Vec3::from(v[i]));
            let r = rotations.as_ref().map_or(Quat::IDENTITY, |v| Quat::from_array(v[i]).normalize());
            let s = scales.as_ref().map_or(Vec3::ONE, |v| Vec3::from(v[i]));
            Mat4::from_scale_rotation_translation(s, if r.is_finite() { r } else { Quat::IDENTITY }, t)
        })
        .collect())
}

/// A skin's joints (node indices) and their inverse bind matrices (identity where the skin gives none).
pub fn skin_joints(skin: &gltf::Skin, views: &Views) -> Result<(Vec<usize>, Vec<Mat4>)> {
    let label = format!("skin {}", skin.index());
    let inverse_binds = match skin.inverse_bind_matrices() {
        Some(a) => read_vec::<16>(&a, views, &format!("{label} inverseBindMatrices"))?,
        None => Vec::new(),
    };
    let joints: Vec<usize> = skin.joints().map(|j| j.index()).collect();
    if !inverse_binds.is_empty() && inverse_binds.len() < joints.len() {
        bail!("{label}: {} inverse bind matrices for {} joints", inverse_binds.len(), joints.len());
    }
    let binds = (0..joints.len()).map(|k| inverse_binds.get(k).map_or(Mat4::IDENTITY, Mat4::from_cols_array)).collect();
    Ok((joints, binds))
}

/// The viewpoint of a camera node placed at `world`; `None` when it is degenerate.
pub fn node_camera(cam: &gltf::Camera, world: Mat4) -> Option<Camera> {
    let eye = world.transform_point3(Vec3::ZERO);
    let forward = world.transform_vector3(Vec3::NEG_Z).normalize_or_zero();
    let up = world.transform_vector3(Vec3::Y).normalize_or_zero();
    let base = Camera { up: up.to_array(), ..Camera::look_at(eye.to_array(), (eye + forward).to_array(), 50.0) };
    let camera = match cam.projection() {
        gltf::camera::Projection::Perspective(p) => Camera { fov_y_deg: p.yfov().to_degrees().clamp(1.0, 170.0), near: Some(p.znear()), far: p.zfar(), ..base },
        // ymag is half the view's height; the width follows the image's aspect, as the viewport's does.
        gltf::camera::Projection::Orthographic(o) => {
            Camera { near: Some(o.znear().max(0.0)).filter(|n| *n > 0.0), far: Some(o.zfar()), ..base.orthographic(2.0 * o.ymag().abs()) }
        }
    };
    camera.validate().is_ok().then_some(camera)
}
