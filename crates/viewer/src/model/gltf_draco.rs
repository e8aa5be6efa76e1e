//! `KHR_draco_mesh_compression` primitives, decoded with `draco-core` (a pure-Rust decoder of Google's
//! Draco bitstream; no C++ to build, and the workspace's own code stays free of `unsafe`). A decoded
//! primitive gives its triangle indices and, per glTF attribute the extension names, the values of each
//! point as floats; attributes the extension does not name (morph targets among them) still come from
//! their accessors.

use std::collections::HashMap;

use anyhow::{anyhow, bail, Result};
use draco_core::{DecoderBuffer, Mesh, MeshDecoder};

use super::gltf_data::Views;

/// One decoded primitive.
pub struct Decoded {
    pub indices: Vec<u32>,
    /// glTF attribute name ("POSITION", "TEXCOORD_0", ...) to its values, `components` per point.
    attributes: HashMap<String, Vec<f32>>,
    pub points: usize,
}

impl Decoded {
    /// The values of `name` as `N`-component elements, if the extension holds that attribute, each
    /// passed through `map` (integer attributes come back as their integers).
    pub fn attribute<const N: usize>(&self, name: &str, map: impl Fn(f32) -> f32) -> Option<Vec<[f32; N]>> {
        let values = self.attributes.get(name)?;
        let components = values.len() / self.points.max(1);
        Some((0..self.points).map(|p| std::array::from_fn(|c| if c < components { map(values[p * components + c]) } else { 0.0 })).collect())
    }
}

/// Decodes the primitive whose extension object is `ext`, its bitstream in one of `views`.
pub fn decode(ext: &serde_json::Value, views: &Views, label: &str) -> Result<Decoded> {
    let view =
        ext.get("bufferView").and_then(serde_json::Value::as_u64).ok_or_else(|| anyhow!("{label}: KHR_draco_mesh_compression has no bufferView"))? as usize;
    let bytes = views.bytes(view).ok_or_else(|| anyhow!("{label}: KHR_draco_mesh_compression names buffer view {view}, which the file does not have"))?;
    let mut mesh = Mesh::new();
    MeshDecoder::new().decode(&mut DecoderBuffer::new(bytes), &mut mesh).map_err(|e| anyhow!("{label}: its Draco data does not decode: {e}"))?;
    let points = mesh.num_points();
    let indices: Vec<u32> = mesh.faces().iter().flat_map(|f| f.map(u32::from)).collect();
    if let Some(bad) = indices.iter().find(|i| **i as usize >= points) {
        bail!("{label}: its Draco data names point {bad} of {points}");
    }
    let mut attributes = HashMap::new();
    let named = ext.get("attributes").and_then(serde_json::Value::as_object).ok_or_else(|| anyhow!("{label}: KHR_draco_mesh_compression has no attributes"))?;
    for (name, id) in named {
        let id = id.as_u64().ok_or_else(|| anyhow!("{label}: the Draco attribute id of {name} is not a number"))? as u32;
        let attribute = mesh.attribute_by_unique_id(id).ok_or_else(|| anyhow!("{label}: its Draco data has no attribute {id} (for {name})"))?;
        let components = usize::from(attribute.num_components());
        attributes.insert(name.clone(), attribute.read_f32s(points, components));
    }
    Ok(Decoded { indices, attributes, points })
}
