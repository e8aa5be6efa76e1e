//! The command line: its arguments, and one function per command. Without a subcommand `main` opens the
//! viewer window; every command works headless.

pub mod bench;
pub mod compare_methods;
pub mod fit;
pub mod sweep;
pub mod video;

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use ao_core::gpu::io_words_per_pixel;
use clap::{Parser, Subcommand};
use serde_json::json;

use crate::files::output::FileKind;
use crate::files::recipe::Recipe;
use crate::gpu::render::{FrameTargets, Present, View, ViewSpec};
use crate::measure::session::{apply_sets, check_size, headless, headless_for, load_scene, params_json, prepare, resolve_params, Headless, Job, SceneSpec};
use crate::model::environment::Environment;
use crate::{files::output, model::builtin, model::gltf_io};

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
    #[arg(long, default_value = "lit", value_parser = view_parser())]
    pub view: View,
    /// Open with the view split: `--view` left of the divider, this view right of it.
    #[arg(long, value_name = "VIEW", value_parser = view_parser())]
    pub split: Option<View>,
    /// With the view split, render the right of the divider with this method and the parameters it shares
    /// with the live one. Without `--split`, splits `--view` with itself.
    #[arg(long, value_name = "METHOD", value_parser = method_parser())]
    pub split_method: Option<ao_core::Method>,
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
    Sweep(sweep::SweepArgs),
    /// Under a time budget, fit samples, filter width, sigma, contrast and radius to a ray-traced reference of
    /// the view; print the best parameters and optionally save them as a preset.
    Fit(fit::FitArgs),
    /// Compare two images (PNG or EXR): print the numbers as one JSON line, optionally write a difference
    /// heat map. Exit 0 when the RMSE is within the threshold, 1 when it is not, 2 on bad input.
    Compare(CompareArgs),
    /// The talk's comparison of methods on scenes the tool generates: contact shadows (AO profiles beside
    /// resting and hovering objects) and viewing angle (fixed points from grazing to overhead), for Alchemy,
    /// VO, HBAO and GTAO against ray-traced references; plots, images, CSV and comparison.md in --out.
    CompareMethods(compare_methods::CompareMethodsArgs),
    /// Render every frame of a camera path (frame files in --out, a JSON line per frame, a summary with the
    /// flicker between frames), with or without accumulation over frames.
    Video(video::VideoArgs),
}

/// Parses a reference kind by name (`obscurance`, `ao`), offering the names in `--help` and in the error.
/// Rays per pixel of a reference: at least `ao_truth::MIN_SPP`, the fewest that tell the reference's own
/// noise (one ray would report none).
pub(crate) fn spp_range() -> clap::builder::RangedI64ValueParser<u32> {
    clap::value_parser!(u32).range(i64::from(ao_truth::MIN_SPP)..)
}

fn kind_parser() -> impl clap::builder::TypedValueParser<Value = ao_truth::Kind> {
    use clap::builder::TypedValueParser;
    clap::builder::PossibleValuesParser::new(ao_truth::Kind::ALL.map(ao_truth::Kind::name))
        .map(|name: String| ao_truth::Kind::from_name(&name).unwrap_or(ao_truth::Kind::Obscurance))
}

#[derive(clap::Args, Debug)]
pub struct TruthArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Output file, .exr (one Y channel) or .png (grey).
    #[arg(short, long)]
    pub out: PathBuf,
    #[arg(long, default_value = "obscurance", value_parser = kind_parser())]
    pub kind: ao_truth::Kind,
    /// Rays per pixel (at least 2, the fewest that tell the reference's noise).
    #[arg(long, default_value_t = 256, value_parser = spp_range())]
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

impl SceneArgs {
    /// What to load, for the layers below the command line.
    pub fn spec(&self) -> SceneSpec {
        SceneSpec { scene: self.scene.clone(), presets: self.presets.clone(), sets: self.sets.clone(), camera: self.camera.clone(), env: self.env.clone() }
    }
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
    #[arg(long, default_value = "lit", value_parser = view_parser())]
    pub view: View,
    /// Image size.
    #[arg(long, default_value = "1280x720", value_parser = parse_size)]
    pub size: (u32, u32),
    /// Frames to render with the camera still before writing the last; with `temporal = accumulate` they
    /// accumulate (without, every frame is the same). Default: the recipe's with --from, else 1.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=4096))]
    pub frames: Option<u32>,
}

#[derive(clap::Args, Debug)]
pub struct BenchArgs {
    /// Time this scene (a .gltf, .glb or `builtin`) with its default parameters and `--set` (whose values
    /// may be lists, `--set samples=4,12`: every combination is timed), one line per configuration and
    /// round, instead of the built-in AO-pass table.
    pub scene: Option<String>,
    /// Camera file for SCENE (default: the scene's own camera, or its bounds framed).
    #[arg(long)]
    pub camera: Option<PathBuf>,
    /// One JSON line per configuration: scene, size, params, median ms per pass, frame_ms, tuning_frame_ms,
    /// floor_ms and each pass as a multiple of it (x_floor), adapter, timing.
    #[arg(long)]
    pub json: bool,
    /// Rounds over the configurations (alternating them), with SCENE.
    #[arg(long, default_value_t = 2)]
    pub rounds: usize,
    /// The view the timed frames show, with SCENE.
    #[arg(long, default_value = "lit", value_parser = view_parser())]
    pub view: View,
    /// Frames timed per configuration (after 3 warm-up frames); the median is reported.
    #[arg(long, default_value_t = 15)]
    pub frames: usize,
    /// Render size. Default: 1280x720 for the AO passes; 1280x720 and 640x360 for `--frame`.
    #[arg(long, value_parser = parse_size)]
    pub size: Option<(u32, u32)>,
    /// Set an AO parameter for every configuration, after the scene's defaults (`--set filter_width=9`);
    /// the AO-pass table still varies samples and the filter over its own grid.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// Time whole lit frames (each pass's share) for these scenes at 1280x720 and 640x360 with the default
    /// parameters, instead of the AO passes over a range of settings. Each is SCENE or SCENE=CAMERA.toml.
    #[arg(long, num_args = 1.., value_name = "SCENE")]
    pub frame: Option<Vec<String>>,
}

/// Whether progress lines go to stderr: only when it is a terminal, so scripts and logs get the JSON line
/// and real errors alone.
fn show_progress() -> bool {
    std::io::IsTerminal::is_terminal(&std::io::stderr())
}

/// Parses a view by name, offering the names in `--help` and in the error.
/// The methods by their spellings, which clap lists in the help and in its errors.
pub(crate) fn method_parser() -> impl clap::builder::TypedValueParser<Value = ao_core::Method> {
    use clap::builder::TypedValueParser;
    clap::builder::PossibleValuesParser::new(ao_core::Method::ALL.map(ao_core::Method::as_str))
        .map(|name: String| name.parse::<ao_core::Method>().unwrap_or_default())
}

fn view_parser() -> impl clap::builder::TypedValueParser<Value = View> {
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

/// Runs a command; returns the process exit code (errors are returned, and exit 1 in `main`). Without a
/// command `main` opens the window.
pub fn run(command: Command) -> Result<i32> {
    match command {
        Command::Render(args) if args.from.is_none() && args.scene.presets.len() > 1 => contact_sheet(&args).context("render").map(|_| 0),
        Command::Render(args) => render(&args).context("render").map(|_| 0),
        Command::ExportBuiltin { out } => export_builtin(&out).map(|_| 0),
        Command::Bench(args) => bench(&args).context("bench").map(|_| 0),
        Command::Compare(args) => Ok(compare(&args)),
        Command::Truth(args) => truth(&args).context("truth").map(|_| 0),
        Command::Sweep(args) => sweep::run(&args).context("sweep").map(|_| 0),
        Command::Fit(args) => fit::run(&args).context("fit").map(|_| 0),
        Command::CompareMethods(args) => compare_methods::run(&args).context("compare-methods").map(|_| 0),
        Command::Video(args) => video::run(&args).context("video").map(|_| 0),
    }
}

/// `truth`: the reference for the view, and the estimate's error against it split three ways: variance
/// (the estimate at s samples against the same estimator at 128), the estimator's own sampling (128 samples
/// against the integral over what the depth buffer holds) and hidden geometry (that integral against the
/// full scene's); with the reference's own noise beside them, and what the filter buys against the
/// 128-sample estimate (`FilterGain`).
fn truth(args: &TruthArgs) -> Result<()> {
    use crate::measure::truth as t;
    let kind = output::file_kind(&args.out)?;
    let Headless { job, mut renderer, gpu_scene, adapter } = headless(&args.scene.spec(), args.size)?;
    let (w, h) = args.size;
    let targets = FrameTargets::new(&renderer.ctx.device, w, h, job.params.guard_band_px);
    renderer.render(&gpu_scene, &job.camera, &job.params, &ViewSpec::single(View::Ao), &targets, Present::None)?;
    let view = t::gbuffer_view(&renderer, &targets, &job.camera)?;
    let samples = &view.samples;
    let filtered = t::read_ao(&renderer, &targets, &job.params, true)?;
    let raw = t::read_raw(&mut renderer, &targets, &job.params)?;
    let converged = t::converged(&mut renderer, &gpu_scene, &job.camera, &job.params, &targets)?;
    let mask = view.mask();
    let filter = t::filter_gain(&raw, &filtered, &converged, &mask);

    let build = std::time::Instant::now();
    let geometry = t::TraceGeometry::of(&job.scene);
    let tracer = geometry.tracer();
    let build_s = build.elapsed().as_secs_f64();
    let params = t::truth_params(&job.params, args.kind, args.spp, args.seed, args.seconds.map(std::time::Duration::from_secs_f64));
    let reference = t::trace(&tracer, samples, &params, show_progress());
    let seen = t::trace_seen(&tracer, &view, &params, |done, total| {
        if show_progress() {
            eprint!("\rtruth, depth buffer only: {done}/{total} rays per pixel");
        }
    });
    if show_progress() {
        eprintln!();
    }

    let image = t::reference_image(&reference, w, h);
    let bytes = match kind {
        FileKind::Exr => output::exr_bytes(&output::ViewImage { view: View::Ao, width: w, height: h, channels: 1, data: image.data.clone() })?,
        FileKind::Png => output::png_bytes(&output::DisplayImage::grey(w, h, &image.data), true, &[])?,
    };
    output::write_atomic(&args.out, &bytes)?;
    let split = t::ErrorSplit::measure(&raw, &converged, &seen, &reference, &mask);
    let masks = if tracer.cut_out_count() > 0 {
        format!("{} triangles of alpha-masked materials traced with their masks ({} masks)", tracer.cut_out_count(), geometry.masks.len())
    } else {
        "no alpha-masked materials".to_string()
    };
    let e_filtered = t::error(&filtered, &reference.values, samples, w, h)?;
    let e_raw = t::error(&raw, &reference.values, samples, w, h)?;
    println!(
        "{}",
        json!({
            "kind": args.kind.name(),
            "width": w,
            "height": h,
            "adapter": adapter,
            "scene": job.scene.name,
            "loaded": format!("{}; tracer: {masks}", job.scene.summary()),
            "skipped": job.scene.skipped,
            "triangles": tracer.triangle_count(),
            "cut_out_triangles": tracer.cut_out_count(),
            "masks": masks,
            "bvh_build_s": build_s + reference.bvh_seconds,
            "bvh": format!("{:?}", tracer.bvh()).to_lowercase(),
            "spp": reference.spp,
            "rays": reference.rays,
            "seconds": reference.seconds,
            "rays_per_second": reference.rays_per_second(),
            "seen_seconds": seen.seconds,
            "threads": rayon::current_num_threads(),
            "geometry_pixels": samples.iter().filter(|s| s.is_some()).count(),
            "params": params_json(&job.params),
            "error": {
                "filtered": e_filtered,
                "raw": e_raw,
                "variance_rmse": split.variance.rmse,
                "sampling_rmse": split.sampling.rmse,
                "sampling_mean_signed": split.sampling.mean_signed,
                "hidden_rmse": split.hidden.rmse,
                "hidden_mean_signed": split.hidden.mean_signed,
                "screen_space_bias_rmse": split.bias.rmse,
                "screen_space_bias_mean_signed": split.bias.mean_signed,
                "reference_noise_rmse": split.noise,
                "seen_reference_noise_rmse": split.seen_noise,
                "filtered_rmse_significant": split.significant(e_filtered.rmse),
            },
            "filter": filter,
            "output": args.out.display().to_string(),
        })
    );
    Ok(())
}

/// `compare`: bad input is reported here and exits 2, so scripts can tell it from "the images differ".
fn compare(args: &CompareArgs) -> i32 {
    let result = (|| -> Result<(crate::files::compare::Metrics, bool)> {
        let a = crate::files::compare::load(&args.a)?;
        let b = crate::files::compare::load(&args.b)?;
        let metrics = crate::files::compare::compare(&a, &b, None).with_context(|| format!("{} and {}", args.a.display(), args.b.display()))?;
        if let Some(out) = &args.out {
            let image = crate::files::compare::heatmap(&a, &b, args.signed, args.gain)?;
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
    let shared = SceneSpec { presets: vec![], ..args.scene.spec() };
    let Headless { job, mut renderer, gpu_scene, adapter } = headless(&shared, args.size)?;
    let (scene, camera) = (job.scene, job.camera);
    let (w, h) = args.size;
    let spec = ViewSpec::single(args.view);
    let mut tiles = Vec::new();
    let mut described = Vec::new();
    for preset in &args.scene.presets {
        let one = SceneSpec { presets: vec![preset.clone()], ..args.scene.spec() };
        let params = resolve_params(&scene, &one)?;
        check_size(&renderer.ctx, args.size, &params)?;
        let targets = FrameTargets::new(&renderer.ctx.device, w, h, params.guard_band_px);
        // One frame to warm up, one to time.
        renderer.render(&gpu_scene, &camera, &params, &spec, &targets, Present::Display)?;
        let times = renderer.render(&gpu_scene, &camera, &params, &spec, &targets, Present::Display)?;
        let ao_ms = crate::measure::sweep::ao_ms(&times);
        let name = preset.file_stem().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        let lines = vec![name.clone(), format!("AO {ao_ms:.1} ms  s={} r={} filter={}", params.samples, params.radius, params.filter_width)];
        tiles.push((crate::gpu::readback::read_display(&renderer, &targets)?, lines));
        described.push(json!({"preset": name, "ao_ms": ao_ms, "params": params_json(&params)}));
    }
    let image = crate::files::sheet::compose(&tiles)?;
    let (sw, sh) = (image.width, image.height);
    output::write_atomic(&args.out, &output::png_bytes(&image, false, &[])?)?;
    println!(
        "{}",
        json!({"view": args.view.name(), "width": sw, "height": sh, "tile": [w, h], "adapter": adapter, "scene": scene.name, "tiles": described, "output": args.out.display().to_string()})
    );
    Ok(())
}

fn render(args: &RenderArgs) -> Result<()> {
    let kind = output::file_kind(&args.out)?;
    let (job, spec, (lighting, back_faces), size, recipe_frames) = match &args.from {
        Some(path) => {
            let recipe = Recipe::load(path)?;
            let scene = load_scene(&recipe.scene)?;
            let mut params = recipe.params;
            apply_sets(&mut params, &args.scene.sets)?;
            let environment = recipe.environment.as_deref().map(|e| Environment::load(Path::new(e))).transpose()?;
            let job = Job { scene, params, camera: recipe.camera, environment };
            (job, recipe.view, (recipe.lighting, recipe.back_faces), (recipe.width, recipe.height), recipe.frames)
        }
        None => {
            let job = prepare(&args.scene.spec(), args.size.0 as f32 / args.size.1.max(1) as f32)?;
            (job, ViewSpec::single(args.view), (Default::default(), false), args.size, 1)
        }
    };
    let frames = args.frames.unwrap_or(recipe_frames).clamp(1, 4096);
    let Headless { job, mut renderer, gpu_scene, adapter } = headless_for(job, size)?;
    renderer.lighting = lighting;
    renderer.back_faces = back_faces;
    let (w, h) = size;
    let targets = FrameTargets::new(&renderer.ctx.device, w, h, job.params.guard_band_px);
    let present = if kind == FileKind::Exr { Present::Linear } else { Present::Display };
    let mut times = Vec::new();
    for _ in 0..frames {
        times = renderer.render(&gpu_scene, &job.camera, &job.params, &spec, &targets, present)?;
    }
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
        shows: None,
        back_faces: renderer.back_faces,
        frames: if job.params.temporal == ao_core::Temporal::Accumulate { frames } else { 1 },
    };
    let bytes = match kind {
        FileKind::Png => output::png_bytes(&crate::gpu::readback::read_display(&renderer, &targets)?, output::is_grey(&spec), &recipe.png_chunks()?)?,
        FileKind::Exr => output::exr_bytes(&crate::gpu::readback::read_linear(&renderer, &targets, spec.left)?)?,
    };
    output::write_atomic(&args.out, &bytes)?;
    let ms: serde_json::Map<String, serde_json::Value> = times.iter().map(|t| (t.pass.label().to_string(), json!(t.ms))).collect();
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
        "camera": {"eye": job.camera.eye, "target": job.camera.target, "up": job.camera.up, "fov_y_deg": job.camera.fov_y_deg, "near": near, "far": far,
            "projection": job.camera.projection.name(), "ortho_height": job.camera.is_orthographic().then(|| job.camera.view_height_at_target())},
        "environment": renderer.environment_name,
        "bounds": {"min": gpu_scene.bounds.min.to_array(), "max": gpu_scene.bounds.max.to_array()},
        "io_words_per_pixel": {"ao_estimate": estimate_words, "ao_filter_pass": filter_words},
        "frames": frames,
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
    println!(
        "{}",
        json!({"output": out.display().to_string(), "meshes": scene.meshes.len(), "nodes": scene.instances.len(), "triangles": scene.triangle_count()})
    );
    Ok(())
}

fn bench(args: &BenchArgs) -> Result<()> {
    if args.scene.is_some() || args.camera.is_some() || args.json {
        let scene = args.scene.as_deref().unwrap_or("builtin");
        return bench::configurations(&bench::Configurations {
            scene,
            camera: args.camera.as_deref(),
            size: args.size.unwrap_or((1280, 720)),
            sets: &args.sets,
            frames: args.frames,
            rounds: args.rounds,
            json: args.json,
            view: args.view,
        });
    }
    match &args.frame {
        Some(scenes) => {
            let sizes = args.size.map_or_else(|| vec![(1280, 720), (640, 360)], |size| vec![size]);
            bench::frames(scenes, &sizes, &args.sets, args.frames)
        }
        None => bench::ao_passes(args.size.unwrap_or((1280, 720)), &args.sets, args.frames),
    }
}
