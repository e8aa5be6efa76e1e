//! What several commands' arguments share: the scene to load and how, sizes, rays per pixel, and the
//! parsers that spell methods and views the way `--help` lists them.

use std::path::PathBuf;

use crate::gpu::render::View;
use crate::measure::session::SceneSpec;
use crate::model::scene::SceneSource;

/// Rays per pixel of a reference: at least `ao_truth::MIN_SPP`, the fewest that tell the reference's own
/// noise (one ray would report none).
pub(crate) fn spp_range() -> clap::builder::RangedI64ValueParser<u32> {
    clap::value_parser!(u32).range(i64::from(ao_truth::MIN_SPP)..)
}

#[derive(clap::Args, Debug, Clone)]
pub struct SceneArgs {
    /// A .gltf or .glb file, or `builtin`.
    #[arg(default_value = SceneSource::BUILTIN)]
    pub scene: String,
    /// Preset files (TOML, AoParams field names), applied in order.
    #[arg(long = "preset", value_name = "FILE.toml")]
    pub presets: Vec<PathBuf>,
    /// Set one AO parameter, applied after the presets: --set radius=0.3 --set samples=8.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// Camera file (TOML: eye, target, up, fov_y_deg, near, far). Default: the file's first camera, else the scene's bounds framed.
    #[arg(long, value_name = "FILE.toml")]
    pub camera: Option<PathBuf>,
    /// Equirectangular environment map (.hdr). Default: a procedural sky.
    #[arg(long, value_name = "FILE.hdr")]
    pub env: Option<PathBuf>,
    /// The AO reads the normal-mapped normal where a material has a normal map (default: the geometric
    /// normal, which the references integrate around). The references and the normals view keep the geometric one.
    #[arg(long)]
    pub ao_normal_maps: bool,
    /// Pose the scene at `--time` of this animation of the file (its name or its index). Default: the
    /// start of the first.
    #[arg(long, value_name = "NAME|INDEX")]
    pub animation: Option<String>,
    /// Seconds into the animation (`--animation`, else the first) the scene is posed at.
    #[arg(long, value_name = "SECONDS")]
    pub time: Option<f64>,
}

impl SceneArgs {
    /// What to load, for the layers below the command line.
    pub fn spec(&self) -> SceneSpec {
        SceneSpec {
            scene: self.scene.clone(),
            presets: self.presets.clone(),
            sets: self.sets.clone(),
            camera: self.camera.clone(),
            env: self.env.clone(),
            ao_normal_maps: self.ao_normal_maps,
            animation: self.animation.clone(),
            time: self.time,
        }
    }
}

/// Whether progress lines go to stderr: only when it is a terminal, so scripts and logs get the JSON line
/// and real errors alone.
pub(crate) fn show_progress() -> bool {
    std::io::IsTerminal::is_terminal(&std::io::stderr())
}

/// The methods by their spellings, which clap lists in the help and in its errors.
pub(crate) fn method_parser() -> impl clap::builder::TypedValueParser<Value = ao_core::Method> {
    use clap::builder::TypedValueParser;
    clap::builder::PossibleValuesParser::new(ao_core::Method::ALL.map(ao_core::Method::as_str))
        .map(|name: String| name.parse::<ao_core::Method>().unwrap_or_default())
}

/// Parses a view by name, offering the names in `--help` and in the error.
pub(crate) fn view_parser() -> impl clap::builder::TypedValueParser<Value = View> {
    use clap::builder::TypedValueParser;
    clap::builder::PossibleValuesParser::new(View::ALL.map(View::name)).map(|name: String| View::from_name(&name).unwrap_or(View::Lit))
}

pub fn parse_size(text: &str) -> Result<(u32, u32), String> {
    let (w, h) = text.split_once(['x', 'X']).ok_or_else(|| format!("size '{text}' must look like 1280x720"))?;
    let parse = |s: &str| s.trim().parse::<u32>().map_err(|_| format!("size '{text}' must look like 1280x720"));
    let (w, h) = (parse(w)?, parse(h)?);
    if w == 0 || h == 0 {
        return Err(format!("size '{text}' must be at least 1x1"));
    }
    Ok((w, h))
}
