//! The command line. Without a subcommand it opens the viewer window; `render`, `export-builtin` and
//! `bench` work headless.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use ao_core::gpu::{io_words_per_pixel, GpuContext};
use ao_core::AoParams;
use clap::{Parser, Subcommand};
use serde_json::json;

use crate::camera::Camera;
use crate::environment::Environment;
use crate::output::FileKind;
use crate::recipe::Recipe;
use crate::render::{FrameTargets, GpuScene, Present, Renderer, View, ViewSpec};
use crate::scene::Scene;
use crate::{builtin, gltf_io, output};

#[derive(Parser, Debug)]
#[command(name = "ao-viewer", version, about = "Alchemy screen-space ambient obscurance: view, tune, render, measure")]
#[command(args_conflicts_with_subcommands = true)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
    /// Without a subcommand: open the viewer window.
    #[command(flatten)]
    pub open: OpenArgs,
}

/// Options of the viewer window.
#[derive(clap::Args, Debug, Clone)]
pub struct OpenArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Window size (the 3-D view gets what the side panel leaves).
    #[arg(long, default_value = "1280x720", value_parser = parse_size)]
    pub size: (u32, u32),
    #[arg(long, value_enum, default_value = "lit")]
    pub view: View,
    /// Save a screenshot of the 3-D view after `--frames` frames, then exit.
    #[arg(long, value_name = "OUT.png")]
    pub screenshot: Option<PathBuf>,
    /// Frames to render before `--screenshot` is taken.
    #[arg(long, default_value_t = 3)]
    pub frames: u32,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Render one view of a scene to a PNG or EXR file and print a JSON line describing it.
    Render(RenderArgs),
    /// Write the built-in scene as a binary glTF file.
    ExportBuiltin {
        /// Output path, ending in .glb.
        out: PathBuf,
    },
    /// Time each AO pass at 1280x720 on the built-in scene over a range of settings.
    Bench(BenchArgs),
    /// Ray-trace a reference for a view (the Alchemy obscurance integral with exact visibility, or classic
    /// AO) and measure the screen-space estimate against it.
    Truth(TruthArgs),
    /// The speed/accuracy trade over samples, filter width, shader LOD and resolution scale, against both
    /// ray-traced references: trade.csv, trade.md and trade.png in --out.
    Sweep(crate::sweep::SweepArgs),
    /// Under a time budget, fit samples, filter width, sigma, contrast and radius to a ray-traced reference of
    /// the view; print the best parameters and optionally save them as a preset.
    Fit(crate::fit::FitArgs),
    /// Compare two images (PNG or EXR): print the numbers as one JSON line, optionally write a difference
    /// heat map. Exit 0 when the RMSE is within the threshold, 1 when it is not, 2 on bad input.
    Compare(CompareArgs),
}

/// Which ray-traced reference.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum TruthKind {
    Obscurance,
    Ao,
}

impl From<TruthKind> for ao_truth::Kind {
    fn from(kind: TruthKind) -> Self {
        match kind {
            TruthKind::Obscurance => ao_truth::Kind::Obscurance,
            TruthKind::Ao => ao_truth::Kind::Ao,
        }
    }
}

#[derive(clap::Args, Debug)]
pub struct TruthArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Output file, .exr (one Y channel) or .png (grey).
    #[arg(short, long)]
    pub out: PathBuf,
    #[arg(long, value_enum, default_value = "obscurance")]
    pub kind: TruthKind,
    /// Rays per pixel.
    #[arg(long, default_value_t = 256)]
    pub spp: u32,
    /// Stop after this many seconds even if fewer rays were traced.
    #[arg(long)]
    pub seconds: Option<f64>,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    #[arg(long, default_value = "640x360", value_parser = parse_size)]
    pub size: (u32, u32),
}

#[derive(clap::Args, Debug)]
pub struct CompareArgs {
    pub a: PathBuf,
    pub b: PathBuf,
    /// Write the difference heat map (PNG) here.
    #[arg(short, long, value_name = "DIFF.png")]
    pub out: Option<PathBuf>,
    /// Largest RMSE that still counts as the same image.
    #[arg(long, default_value_t = 0.0)]
    pub threshold: f64,
    /// Signed heat map (blue: B darker than A, red: B brighter) instead of absolute.
    #[arg(long)]
    pub signed: bool,
    /// Multiplies the differences in the heat map.
    #[arg(long, default_value_t = 1.0)]
    pub gain: f32,
}

#[derive(clap::Args, Debug, Clone)]
pub struct SceneArgs {
    /// A .gltf or .glb file, or `builtin`.
    #[arg(default_value = "builtin")]
    pub scene: String,
    /// Preset files (TOML, AoParams field names), applied in order.
    #[arg(long = "preset", value_name = "FILE.toml")]
    pub presets: Vec<PathBuf>,
    /// Set one AO parameter, applied after the presets: --set radius=0.3 --set samples=8.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// Camera file (TOML: eye, target, up, fov_y_deg, near, far). Default: frame the scene's bounds.
    #[arg(long, value_name = "FILE.toml")]
    pub camera: Option<PathBuf>,
    /// Equirectangular environment map (.hdr). Default: a procedural sky.
    #[arg(long, value_name = "FILE.hdr")]
    pub env: Option<PathBuf>,
}

#[derive(clap::Args, Debug)]
pub struct RenderArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Re-render a screenshot from its recipe (its PNG text chunk or sidecar .toml); other scene options are
    /// then ignored except --set, which is applied on top.
    #[arg(long, value_name = "SHOT.png|SHOT.toml")]
    pub from: Option<PathBuf>,
    /// Output file, .png or .exr.
    #[arg(short, long)]
    pub out: PathBuf,
    #[arg(long, value_enum, default_value = "lit")]
    pub view: View,
    /// Image size.
    #[arg(long, default_value = "1280x720", value_parser = parse_size)]
    pub size: (u32, u32),
}

#[derive(clap::Args, Debug)]
pub struct BenchArgs {
    /// Frames timed per configuration (after 3 warm-up frames); the median is reported.
    #[arg(long, default_value_t = 15)]
    pub frames: usize,
    #[arg(long, default_value = "1280x720", value_parser = parse_size)]
    pub size: (u32, u32),
    /// Time whole lit frames (each pass's share) for these scenes at 1280x720 and 640x360 with the default
    /// parameters, instead of the AO passes over a range of settings. Each is SCENE or SCENE=CAMERA.toml.
    #[arg(long, num_args = 1.., value_name = "SCENE")]
    pub frame: Option<Vec<String>>,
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

/// Runs a command; returns the process exit code (errors are returned, and exit 1 in `main`).
pub fn run(cli: Cli) -> Result<i32> {
    match cli.command {
        Some(Command::Render(args)) if args.from.is_none() && args.scene.presets.len() > 1 => contact_sheet(&args).context("render").map(|_| 0),
        Some(Command::Render(args)) => render(&args).context("render").map(|_| 0),
        Some(Command::ExportBuiltin { out }) => export_builtin(&out).map(|_| 0),
        Some(Command::Bench(args)) => bench(&args).context("bench").map(|_| 0),
        Some(Command::Compare(args)) => Ok(compare(&args)),
        Some(Command::Truth(args)) => truth(&args).context("truth").map(|_| 0),
        Some(Command::Sweep(args)) => crate::sweep::run(&args).context("sweep").map(|_| 0),
        Some(Command::Fit(args)) => crate::fit::run(&args).context("fit").map(|_| 0),
        None => crate::app::run(cli.open).map(|_| 0),
    }
}

/// `truth`: the reference for the view, and the estimate's error against it, split into variance (the
/// estimate at s samples against the same estimator at 128) and screen-space bias (128 samples against the
/// reference), and what the filter buys against the 128-sample estimate (`FilterGain`).
fn truth(args: &TruthArgs) -> Result<()> {
    use crate::truth as t;
    let kind = output::file_kind(&args.out)?;
    let Headless { job, mut renderer, gpu_scene, adapter } = headless(&args.scene, args.size)?;
    let (w, h) = args.size;
    let targets = FrameTargets::new(&renderer.ctx.device, w, h, job.params.guard_band_px);
    renderer.render(&gpu_scene, &job.camera, &job.params, &ViewSpec::single(View::Ao), &targets, Present::None)?;
    let samples = t::gbuffer_samples(&renderer, &targets, &job.camera)?;
    let filtered = t::read_ao(&renderer, &targets, &job.params, true)?;
    let raw = t::read_ao(&renderer, &targets, &job.params, false)?;
    let converged = t::converged(&mut renderer, &gpu_scene, &job.camera, &job.params, &targets)?;
    let mask: Vec<bool> = samples.iter().map(Option::is_some).collect();
    let filter = t::filter_gain(&raw, &filtered, &converged, &mask);

    let build = std::time::Instant::now();
    let tracer = ao_truth::Tracer::new(&t::world_triangles(&job.scene));
    let build_s = build.elapsed().as_secs_f64();
    let params = t::truth_params(&job.params, args.kind.into(), args.spp, args.seed, args.seconds.map(std::time::Duration::from_secs_f64));
    let reference = t::trace(&tracer, &samples, &params, true);

    let image = t::reference_image(&reference, w, h);
    let bytes = match kind {
        FileKind::Exr => output::exr_bytes(&output::ViewImage { view: View::Ao, width: w, height: h, channels: 1, data: image.data.clone() })?,
        FileKind::Png => {
            let rgba: Vec<u8> = image.data.iter().flat_map(|v| { let b = (v.clamp(0.0, 1.0) * 255.0).round() as u8; [b, b, b, 255] }).collect();
            output::png_bytes(&output::DisplayImage { width: w, height: h, rgba }, true, &[])?
        }
    };
    output::write_atomic(&args.out, &bytes)?;
    let e_filtered = t::error(&filtered, &reference.values, &samples, w, h)?;
    let e_raw = t::error(&raw, &reference.values, &samples, w, h)?;
    let converged_f64: Vec<f64> = converged.iter().map(|v| f64::from(*v)).collect();
    let variance = t::error(&raw, &converged_f64, &samples, w, h)?;
    let bias = t::error(&converged, &reference.values, &samples, w, h)?;
    println!(
        "{}",
        json!({
            "kind": match args.kind { TruthKind::Obscurance => "obscurance", TruthKind::Ao => "ao" },
            "width": w,
            "height": h,
            "adapter": adapter,
            "scene": job.scene.name,
            "triangles": tracer.triangle_count(),
            "bvh_build_s": build_s + reference.bvh_seconds,
            "bvh": format!("{:?}", tracer.bvh()).to_lowercase(),
            "spp": reference.spp,
            "rays": reference.rays,
            "seconds": reference.seconds,
            "rays_per_second": reference.rays_per_second(),
            "threads": rayon::current_num_threads(),
            "geometry_pixels": samples.iter().filter(|s| s.is_some()).count(),
            "params": params_json(&job.params),
            "error": {
                "filtered": e_filtered,
                "raw": e_raw,
                "variance_rmse": variance.rmse,
                "screen_space_bias_rmse": bias.rmse,
                "screen_space_bias_mean_signed": bias.mean_signed,
            },
            "filter": filter,
            "output": args.out.display().to_string(),
        })
    );
    Ok(())
}

/// `compare`: bad input is reported here and exits 2, so scripts can tell it from "the images differ".
fn compare(args: &CompareArgs) -> i32 {
    let result = (|| -> Result<(crate::compare::Metrics, bool)> {
        let a = crate::compare::load(&args.a)?;
        let b = crate::compare::load(&args.b)?;
        let metrics = crate::compare::compare(&a, &b, None).with_context(|| format!("{} and {}", args.a.display(), args.b.display()))?;
        if let Some(out) = &args.out {
            let (w, h, rgb) = crate::compare::heatmap(&a, &b, args.signed, args.gain)?;
            let image = output::DisplayImage { width: w, height: h, rgba: rgb.chunks_exact(3).flat_map(|p| [p[0], p[1], p[2], 255]).collect() };
            output::write_atomic(out, &output::png_bytes(&image, false, &[])?)?;
        }
        Ok((metrics, metrics.rmse > args.threshold))
    })();
    match result {
        Ok((m, differ)) => {
            let mut line = serde_json::to_value(m).unwrap_or_default();
            if let Some(map) = line.as_object_mut() {
                map.insert("size".into(), json!([m.width, m.height]));
                map.insert("threshold".into(), json!(args.threshold));
                map.insert("differ".into(), json!(differ));
                map.insert("a".into(), json!(args.a.display().to_string()));
                map.insert("b".into(), json!(args.b.display().to_string()));
            }
            println!("{line}");
            i32::from(differ)
        }
        Err(e) => {
            eprintln!("error: compare: {}", format!("{e:#}").replace('\n', " "));
            2
        }
    }
}

/// `render` with two or more presets: one tile per preset of the same view, captioned with the preset's
/// name and its AO time.
fn contact_sheet(args: &RenderArgs) -> Result<()> {
    if output::file_kind(&args.out)? != FileKind::Png {
        bail!("{}: contact sheets are PNG files", args.out.display());
    }
    // The presets are resolved one per tile below; the scene, camera and environment once.
    let shared = SceneArgs { presets: vec![], ..args.scene.clone() };
    let Headless { job, mut renderer, gpu_scene, adapter } = headless(&shared, args.size)?;
    let (scene, camera) = (job.scene, job.camera);
    let (w, h) = args.size;
    let spec = ViewSpec::single(args.view);
    let mut tiles = Vec::new();
    let mut described = Vec::new();
    for preset in &args.scene.presets {
        let one = SceneArgs { presets: vec![preset.clone()], ..args.scene.clone() };
        let params = resolve_params(&scene, &one)?;
        check_size(&renderer.ctx, args.size, &params)?;
        let targets = FrameTargets::new(&renderer.ctx.device, w, h, params.guard_band_px);
        // One frame to warm up, one to time.
        renderer.render(&gpu_scene, &camera, &params, &spec, &targets, Present::Display)?;
        let times = renderer.render(&gpu_scene, &camera, &params, &spec, &targets, Present::Display)?;
        let ao_ms: f64 = times.iter().filter(|(k, _)| k.starts_with("ao_")).map(|(_, v)| v).sum();
        let name = preset.file_stem().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        let lines = vec![name.clone(), format!("AO {ao_ms:.1} ms  s={} r={} filter={}", params.samples, params.radius, params.filter_width)];
        tiles.push((output::read_display(&renderer, &targets)?, lines));
        described.push(json!({"preset": name, "ao_ms": ao_ms, "params": params_json(&params)}));
    }
    let (sw, sh, rgb) = crate::sheet::compose(&tiles)?;
    let image = output::DisplayImage { width: sw, height: sh, rgba: rgb.chunks_exact(3).flat_map(|p| [p[0], p[1], p[2], 255]).collect() };
    output::write_atomic(&args.out, &output::png_bytes(&image, false, &[])?)?;
    println!("{}", json!({"view": args.view.name(), "width": sw, "height": sh, "tile": [w, h], "adapter": adapter, "scene": scene.name, "tiles": described, "output": args.out.display().to_string()}));
    Ok(())
}

/// Loads `builtin` or a glTF file; a scene with nothing to draw is refused.
pub fn load_scene(name: &str) -> Result<Scene> {
    if name == "builtin" {
        return Ok(builtin::scene());
    }
    let path = Path::new(name);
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

/// The parameters for a scene: defaults, the scene's radius unless a preset or `--set` gives one, then the
/// presets in order, then each `--set`.
pub fn resolve_params(scene: &Scene, args: &SceneArgs) -> Result<AoParams> {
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
fn apply_sets(params: &mut AoParams, sets: &[String]) -> Result<()> {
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
                let short: f64 = (x as f32).to_string().parse().unwrap_or(x);
                *v = json!(short);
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
    pub environment: Option<Environment>,
}

pub fn prepare(args: &SceneArgs) -> Result<Job> {
    let scene = load_scene(&args.scene)?;
    let params = resolve_params(&scene, args)?;
    let camera = match &args.camera {
        Some(path) => Camera::load(path)?,
        None => scene.cameras.first().map(|c| c.camera).unwrap_or_else(|| Camera::frame(&scene.bounds())),
    };
    let environment = args.env.as_deref().map(Environment::load).transpose()?;
    Ok(Job { scene, params, camera, environment })
}

/// A scene loaded onto a headless renderer, ready to render `size`.
pub struct Headless {
    pub job: Job,
    pub renderer: Renderer,
    pub gpu_scene: GpuScene,
    pub adapter: String,
}

/// Loads the scene and its settings, opens the adapter, checks `size` against it and uploads the scene.
pub fn headless(args: &SceneArgs, size: (u32, u32)) -> Result<Headless> {
    headless_for(prepare(args)?, size)
}

/// `headless` for a job already resolved.
fn headless_for(job: Job, size: (u32, u32)) -> Result<Headless> {
    let ctx = GpuContext::new_headless()?;
    check_size(&ctx, size, &job.params)?;
    let adapter = ctx.adapter_description();
    let mut renderer = Renderer::new(ctx)?;
    if let Some(env) = &job.environment {
        renderer.set_environment(env);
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

fn render(args: &RenderArgs) -> Result<()> {
    let kind = output::file_kind(&args.out)?;
    let (job, spec, lighting, size) = match &args.from {
        Some(path) => {
            let recipe = Recipe::load(path)?;
            let scene = load_scene(&recipe.scene)?;
            let mut params = recipe.params;
            apply_sets(&mut params, &args.scene.sets)?;
            let environment = recipe.environment.as_deref().map(|e| Environment::load(Path::new(e))).transpose()?;
            (Job { scene, params, camera: recipe.camera, environment }, recipe.view, recipe.lighting, (recipe.width, recipe.height))
        }
        None => (prepare(&args.scene)?, ViewSpec::single(args.view), Default::default(), args.size),
    };
    let Headless { job, mut renderer, gpu_scene, adapter } = headless_for(job, size)?;
    renderer.lighting = lighting;
    let (w, h) = size;
    let targets = FrameTargets::new(&renderer.ctx.device, w, h, job.params.guard_band_px);
    let present = if kind == FileKind::Exr { Present::Linear } else { Present::Display };
    let times = renderer.render(&gpu_scene, &job.camera, &job.params, &spec, &targets, present)?;
    let recipe = Recipe {
        scene: args.from.as_ref().map(|_| job.scene.name.clone()).unwrap_or_else(|| args.scene.scene.clone()),
        environment: job.environment.as_ref().and(args.scene.env.as_ref()).map(|p| p.display().to_string()),
        width: w,
        height: h,
        view: spec,
        adapter: adapter.clone(),
        camera: job.camera,
        lighting: renderer.lighting,
        params: job.params,
    };
    let bytes = match kind {
        FileKind::Png => output::png_bytes(&output::read_display(&renderer, &targets)?, output::is_grey(&spec), &recipe.png_chunks())?,
        FileKind::Exr => output::exr_bytes(&output::read_linear(&renderer, &targets, spec.left)?)?,
    };
    output::write_atomic(&args.out, &bytes)?;
    let ms: serde_json::Map<String, serde_json::Value> = times.iter().map(|(k, v)| (k.to_string(), json!(v))).collect();
    let (estimate_words, filter_words) = io_words_per_pixel(&job.params);
    let (near, far) = job.camera.near_far(&gpu_scene.bounds);
    let line = json!({
        "view": spec.left.name(),
        "width": w,
        "height": h,
        "adapter": adapter,
        "scene": job.scene.name,
        "triangles": gpu_scene.triangles,
        "params": params_json(&job.params),
        "ms": ms,
        "timing": if renderer.timer.enabled() { "gpu-timestamps" } else { "cpu-per-submit" },
        "camera": {"eye": job.camera.eye, "target": job.camera.target, "up": job.camera.up, "fov_y_deg": job.camera.fov_y_deg, "near": near, "far": far},
        "environment": renderer.environment_name,
        "bounds": {"min": gpu_scene.bounds.min.to_array(), "max": gpu_scene.bounds.max.to_array()},
        "io_words_per_pixel": {"ao_estimate": estimate_words, "ao_filter_pass": filter_words},
        "loaded": job.scene.summary(),
        "skipped": job.scene.skipped,
        "output": args.out.display().to_string(),
    });
    println!("{line}");
    Ok(())
}

fn export_builtin(out: &Path) -> Result<()> {
    if out.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() != Some("glb") {
        bail!("export-builtin: {} must end in .glb", out.display());
    }
    let scene = builtin::scene();
    gltf_io::write_glb(&scene, out).with_context(|| format!("export-builtin: {}", out.display()))?;
    println!("{}", json!({"output": out.display().to_string(), "meshes": scene.meshes.len(), "nodes": scene.instances.len(), "triangles": scene.triangle_count()}));
    Ok(())
}

fn bench(args: &BenchArgs) -> Result<()> {
    match &args.frame {
        Some(scenes) => crate::bench::frames(scenes, args.frames),
        None => crate::bench::ao_passes(args.size, args.frames),
    }
}
