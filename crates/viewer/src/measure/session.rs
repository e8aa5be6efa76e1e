//! A headless session: the scene, its parameters, camera and environment resolved from what the user named
//! (a scene file or `builtin`, presets, `--set`s, a camera file, an environment map), and a renderer with
//! the scene uploaded. The command line and the window both start here.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use ao_core::gpu::GpuContext;
use ao_core::AoParams;
use serde_json::json;

use crate::gpu::render::{GpuScene, Renderer};
use crate::model::camera::Camera;
use crate::model::environment::Environment;
use crate::model::scene::{Scene, SceneSource};
use crate::model::{builtin, gltf_io};

/// What to load, as the user named it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SceneSpec {
    /// A .gltf or .glb file, or `builtin`.
    pub scene: String,
    /// Preset files, applied in order.
    pub presets: Vec<PathBuf>,
    /// `key=value` settings, applied after the presets.
    pub sets: Vec<String>,
    /// A camera file; without one the scene's first camera, or its bounds framed.
    pub camera: Option<PathBuf>,
    /// An equirectangular .hdr; without one a procedural sky.
    pub env: Option<PathBuf>,
    /// The AO reads the normal maps (`Renderer::ao_normal_maps`).
    pub ao_normal_maps: bool,
    /// The animation (name or index) the scene is posed in, and the time in seconds; either alone means
    /// the first animation, or its start.
    pub animation: Option<String>,
    pub time: Option<f64>,
}

impl SceneSpec {
    /// The built-in scene with its defaults.
    pub fn builtin() -> Self {
        Self { scene: SceneSource::BUILTIN.into(), ..Self::default() }
    }
}

/// Loads `builtin` or a glTF file; a scene with nothing to draw is refused.
pub fn load_scene(name: &str) -> Result<Scene> {
    let path = match SceneSource::parse(name) {
        SceneSource::Builtin => return Ok(builtin::scene()),
        SceneSource::File(path) => path,
    };
    let path = path.as_path();
    let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    if !matches!(ext.as_deref(), Some("gltf" | "glb")) {
        bail!("{name}: the scene must be a .gltf or .glb file, or `builtin`");
    }
    let scene = gltf_io::load(path)?;
    if scene.triangle_count() == 0 {
        bail!("{name}: the scene has no triangles to draw ({})", scene.summary());
    }
    Ok(scene)
}

/// Poses `scene` at `time` seconds of `animation` (a name or an index; the first where only a time is
/// given, its start where only an animation is); nothing asked, nothing done.
pub fn pose_scene(scene: &mut Scene, animation: Option<&str>, time: Option<f64>) -> Result<()> {
    match scene.pose_asked(animation, time)? {
        Some((index, t)) => scene.pose_index(index, t),
        None => Ok(()),
    }
}

/// The parameters for a scene: defaults, the scene's radius unless a preset or `--set` gives one, then the
/// presets in order, then each `--set`.
pub fn resolve_params(scene: &Scene, args: &SceneSpec) -> Result<AoParams> {
    let mut params = scene.default_params();
    for preset in &args.presets {
        let text = std::fs::read_to_string(preset).with_context(|| format!("{}: cannot read preset", preset.display()))?;
        let table: toml::Table = toml::from_str(&text).map_err(|e| anyhow::anyhow!("{}: {}", preset.display(), e.message()))?;
        for (key, value) in table {
            params.set(&key, &value.to_string()).with_context(|| format!("preset {}", preset.display()))?;
        }
    }
    apply_sets(&mut params, &args.sets)?;
    Ok(params)
}

/// Applies `--set key=value` arguments in order; the first bad one is the error.
pub fn apply_sets(params: &mut AoParams, sets: &[String]) -> Result<()> {
    for set in sets {
        let (key, value) = set.split_once('=').with_context(|| format!("--set '{set}' must look like key=value"))?;
        params.set(key.trim(), value.trim()).context("--set")?;
    }
    Ok(())
}

/// Every AoParams field by name. The fields are f32; each float is written with the shortest decimal that
/// reads back as the same f32 (0.0001, not 0.00009999999747378752).
pub fn params_json(params: &AoParams) -> serde_json::Value {
    let mut value = serde_json::to_value(params).unwrap_or_default();
    if let Some(map) = value.as_object_mut() {
        for v in map.values_mut() {
            if let Some(x) = v.as_f64().filter(|_| v.is_f64()) {
                *v = json!(ao_core::params::decimal(x as f32));
            }
        }
    }
    value
}

/// Everything one render needs, resolved from the command line.
pub struct Job {
    pub scene: Scene,
    pub params: AoParams,
    pub camera: Camera,
    pub environment: Option<std::sync::Arc<Environment>>,
    /// The AO reads the normal maps (`Renderer::ao_normal_maps`).
    pub ao_normal_maps: bool,
}

pub fn prepare(args: &SceneSpec, aspect: f32) -> Result<Job> {
    let mut scene = load_scene(&args.scene)?;
    pose_scene(&mut scene, args.animation.as_deref(), args.time)?;
    let params = resolve_params(&scene, args)?;
    let camera = match &args.camera {
        Some(path) => Camera::load(path)?,
        None => scene.default_camera(aspect),
    };
    let environment = args.env.as_deref().map(Environment::load).transpose()?.map(std::sync::Arc::new);
    Ok(Job { scene, params, camera, environment, ao_normal_maps: args.ao_normal_maps })
}

/// A scene loaded onto a headless renderer, ready to render `size`.
pub struct Headless {
    pub job: Job,
    pub renderer: Renderer,
    pub gpu_scene: GpuScene,
    pub adapter: String,
}

/// Loads the scene and its settings, opens the adapter, checks `size` against it and uploads the scene.
pub fn headless(args: &SceneSpec, size: (u32, u32)) -> Result<Headless> {
    headless_for(prepare(args, size.0 as f32 / size.1.max(1) as f32)?, size)
}

/// `headless` for a job already resolved.
pub fn headless_for(job: Job, size: (u32, u32)) -> Result<Headless> {
    let ctx = GpuContext::new_headless()?;
    check_size(&ctx, size, &job.params)?;
    let adapter = ctx.adapter_description();
    let mut renderer = Renderer::new(ctx)?;
    renderer.ao_normal_maps = job.ao_normal_maps;
    if let Some(env) = &job.environment {
        renderer.set_environment(env.clone());
    }
    let gpu_scene = GpuScene::new(&renderer, &job.scene);
    Ok(Headless { job, renderer, gpu_scene, adapter })
}

pub fn check_size(ctx: &GpuContext, (w, h): (u32, u32), params: &AoParams) -> Result<()> {
    let max = ctx.device.limits().max_texture_dimension_2d;
    let g = 2 * params.guard_band_px;
    if w + g > max || h + g > max {
        bail!("size {w}x{h} plus a guard band of {} px exceeds the adapter's texture limit of {max} px", params.guard_band_px);
    }
    Ok(())
}
