//! The command line: `render`, `export-builtin` and `bench`.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use ao_core::gpu::{io_words_per_pixel, GpuContext};
use ao_core::AoParams;
use clap::{Parser, Subcommand};
use serde_json::json;

use crate::camera::Camera;
use crate::render::{FrameTargets, GpuScene, Renderer, View};
use crate::scene::Scene;
use crate::{builtin, gltf_io, output};

#[derive(Parser, Debug)]
#[command(name = "ao-viewer", version, about = "Alchemy screen-space ambient obscurance: render, measure, compare")]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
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
}

#[derive(clap::Args, Debug)]
pub struct RenderArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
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

pub fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Some(Command::Render(args)) => render(&args).context("render"),
        Some(Command::ExportBuiltin { out }) => export_builtin(&out),
        Some(Command::Bench(args)) => bench(&args).context("bench"),
        None => {
            use clap::CommandFactory;
            Cli::command().print_help()?;
            println!();
            Ok(())
        }
    }
}

/// Loads `builtin` or a glTF file.
pub fn load_scene(name: &str) -> Result<Scene> {
    if name == "builtin" {
        return Ok(builtin::scene());
    }
    let path = Path::new(name);
    let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    if !matches!(ext.as_deref(), Some("gltf" | "glb")) {
        bail!("{name}: the scene must be a .gltf or .glb file, or `builtin`");
    }
    gltf_io::load(path)
}

/// The parameters for a scene: defaults, the scene's radius unless a preset or `--set` gives one, then the
/// presets in order, then each `--set`.
pub fn resolve_params(scene: &Scene, args: &SceneArgs) -> Result<AoParams> {
    let mut params = AoParams { radius: scene.default_radius(), ..AoParams::default() };
    for preset in &args.presets {
        let text = std::fs::read_to_string(preset).with_context(|| format!("{}: cannot read preset", preset.display()))?;
        let table: toml::Table = toml::from_str(&text).map_err(|e| anyhow::anyhow!("{}: {}", preset.display(), e.message()))?;
        for (key, value) in table {
            params.set(&key, &value.to_string()).with_context(|| format!("preset {}", preset.display()))?;
        }
    }
    for set in &args.sets {
        let (key, value) = set.split_once('=').with_context(|| format!("--set '{set}' must look like key=value"))?;
        params.set(key.trim(), value.trim()).context("--set")?;
    }
    Ok(params)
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
}

pub fn prepare(args: &SceneArgs) -> Result<Job> {
    let scene = load_scene(&args.scene)?;
    let params = resolve_params(&scene, args)?;
    let camera = match &args.camera {
        Some(path) => Camera::load(path)?,
        None => Camera::frame(&scene.bounds()),
    };
    Ok(Job { scene, params, camera })
}

fn check_size(ctx: &GpuContext, (w, h): (u32, u32), params: &AoParams) -> Result<()> {
    let max = ctx.device.limits().max_texture_dimension_2d;
    let g = 2 * params.guard_band_px;
    if w + g > max || h + g > max {
        bail!("size {w}x{h} plus a guard band of {} px exceeds the adapter's texture limit of {max} px", params.guard_band_px);
    }
    Ok(())
}

fn render(args: &RenderArgs) -> Result<()> {
    let job = prepare(&args.scene)?;
    let ctx = GpuContext::new_headless()?;
    check_size(&ctx, args.size, &job.params)?;
    let adapter = ctx.adapter_description();
    let mut renderer = Renderer::new(ctx)?;
    let gpu_scene = GpuScene::new(&renderer.ctx.device, &job.scene);
    let (w, h) = args.size;
    let targets = FrameTargets::new(&renderer.ctx.device, w, h, job.params.guard_band_px);
    let times = renderer.render(&gpu_scene, &job.camera, &job.params, args.view, &targets)?;
    let image = output::read_view(&renderer, &targets, &job.params, args.view)?;
    output::write_view(&image, &args.out)?;
    let ms: serde_json::Map<String, serde_json::Value> = times.iter().map(|(k, v)| (k.to_string(), json!(v))).collect();
    let (estimate_words, filter_words) = io_words_per_pixel(&job.params);
    let (near, far) = job.camera.near_far(&gpu_scene.bounds);
    let line = json!({
        "view": args.view.name(),
        "width": w,
        "height": h,
        "adapter": adapter,
        "scene": job.scene.name,
        "triangles": gpu_scene.triangles,
        "params": params_json(&job.params),
        "ms": ms,
        "timing": if renderer.timer.enabled() { "gpu-timestamps" } else { "cpu-per-submit" },
        "camera": {"eye": job.camera.eye, "target": job.camera.target, "up": job.camera.up, "fov_y_deg": job.camera.fov_y_deg, "near": near, "far": far},
        "io_words_per_pixel": {"ao_estimate": estimate_words, "ao_filter_pass": filter_words},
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

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    if v.is_empty() {
        return f64::NAN;
    }
    v[v.len() / 2]
}

fn bench(args: &BenchArgs) -> Result<()> {
    let scene = builtin::scene();
    let ctx = GpuContext::new_headless()?;
    let adapter = ctx.adapter_description();
    let mut renderer = Renderer::new(ctx)?;
    let gpu_scene = GpuScene::new(&renderer.ctx.device, &scene);
    let camera = Camera::frame(&scene.bounds());
    let (w, h) = args.size;
    let base = AoParams { radius: scene.default_radius(), ..AoParams::default() };
    check_size(&renderer.ctx, args.size, &base)?;
    let targets = FrameTargets::new(&renderer.ctx.device, w, h, base.guard_band_px);
    println!("adapter: {adapter}");
    println!("timing: {}", if renderer.timer.enabled() { "GPU timestamps" } else { "CPU time per submission" });
    println!("size: {w}x{h}, scene: builtin ({} triangles), radius {} m, median of {} frames", gpu_scene.triangles, base.radius, args.frames);
    println!();
    println!("| samples | filter width | estimate ms | filter H ms (or both) | filter V ms | AO total ms | frame wall ms | estimate words/px | filter words/px (2 passes) |");
    println!("|---|---|---|---|---|---|---|---|---|");
    for samples in [4u32, 8, 12, 16] {
        for filter_width in [9u32, 13] {
            let params = AoParams { samples, filter_width, ..base };
            let mut per_pass: std::collections::BTreeMap<&str, Vec<f64>> = Default::default();
            let mut wall = Vec::new();
            for frame in 0..args.frames + 3 {
                let start = std::time::Instant::now();
                let times = renderer.render(&gpu_scene, &camera, &params, View::Ao, &targets)?;
                wall.push(start.elapsed().as_secs_f64() * 1e3);
                if frame >= 3 {
                    for (label, ms) in times {
                        per_pass.entry(label).or_default().push(ms);
                    }
                }
            }
            let get = |k: &str| per_pass.get(k).cloned().map(median).unwrap_or(f64::NAN);
            let e = get("ao_estimate");
            // Timestamps time each filter pass; whole-submission timing times both together.
            let (fh, fv) = if renderer.timer.enabled() { (get("ao_filter_h"), get("ao_filter_v")) } else { (get("ao_filter"), 0.0) };
            let total = e + fh + fv;
            let (ew, fw) = io_words_per_pixel(&params);
            let wall = median(wall[3..].to_vec());
            println!("| {samples} | {filter_width} | {e:.2} | {fh:.2} | {fv:.2} | {total:.2} | {wall:.2} | {ew} | {} |", 2 * fw);
        }
    }
    Ok(())
}
