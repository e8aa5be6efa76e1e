//! `export-builtin`: a generated scene as a binary glTF file: the built-in scene, the sliding box or the
//! foliage (`model::builtin::sliding_box`, `foliage`, with their animations).

use std::path::Path;

use anyhow::{bail, Context, Result};
use serde_json::json;

use crate::{model::builtin, model::gltf_write};

/// The generated scenes `export-builtin --scene` writes.
#[derive(clap::ValueEnum, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Generated {
    /// The built-in scene.
    #[default]
    Builtin,
    /// A box sliding over a floor beside a column, animated ("slide", 4 s).
    SlidingBox,
    /// Alpha-tested grass cards swaying in the wind ("wind", 2 s).
    Foliage,
}

pub(super) fn run(out: &Path, which: Generated) -> Result<()> {
    if out.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() != Some("glb") {
        bail!("export-builtin: {} must end in .glb", out.display());
    }
    let (scene, animations) = match which {
        Generated::Builtin => (builtin::scene(), Vec::new()),
        Generated::SlidingBox => builtin::sliding_box(),
        Generated::Foliage => builtin::foliage(),
    };
    gltf_write::write_animated_glb(&scene, &animations, out).with_context(|| format!("export-builtin: {}", out.display()))?;
    println!(
        "{}",
        json!({"output": out.display().to_string(), "meshes": scene.meshes.len(), "nodes": scene.instances.len(), "triangles": scene.triangle_count(), "animations": animations.len()})
    );
    Ok(())
}
