//! `export-builtin`: the built-in scene as a binary glTF file.

use std::path::Path;

use anyhow::{bail, Context, Result};
use serde_json::json;

use crate::{model::builtin, model::gltf_write};

pub(super) fn run(out: &Path) -> Result<()> {
    if out.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() != Some("glb") {
        bail!("export-builtin: {} must end in .glb", out.display());
    }
    let scene = builtin::scene();
    gltf_write::write_glb(&scene, out).with_context(|| format!("export-builtin: {}", out.display()))?;
    println!(
        "{}",
        json!({"output": out.display().to_string(), "meshes": scene.meshes.len(), "nodes": scene.instances.len(), "triangles": scene.triangle_count()})
    );
    Ok(())
}
