//! `render`: one view to PNG or EXR with a JSON line, or a contact sheet of presets.

use std::path::{Path, PathBuf};

use anyhow::{bail, Result};
use ao_core::gpu::io_words_per_pixel;
use serde_json::json;

use crate::files::output;
use crate::files::output::FileKind;
use crate::files::recipe::Recipe;
use crate::gpu::render::{FrameTargets, Present, View, ViewSpec};
use crate::measure::session::{apply_sets, check_size, headless, headless_for, load_scene, params_json, prepare, resolve_params, Headless, Job, SceneSpec};
use crate::model::environment::Environment;

use super::args::{parse_size, view_parser, SceneArgs};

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

/// `render` with two or more presets: one tile per preset of the same view, captioned with the preset's
/// name and its AO time.
pub(super) fn contact_sheet(args: &RenderArgs) -> Result<()> {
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

pub(super) fn run(args: &RenderArgs) -> Result<()> {
    let kind = output::file_kind(&args.out)?;
    let (job, spec, (lighting, back_faces), size, recipe_frames) = match &args.from {
        Some(path) => {
            let recipe = Recipe::load(path)?;
            let mut scene = load_scene(&recipe.scene)?;
            crate::measure::session::pose_scene(&mut scene, recipe.animation.as_deref(), recipe.time)?;
            let mut params = recipe.params;
            apply_sets(&mut params, &args.scene.sets)?;
            let environment = recipe.environment.as_deref().map(|e| Environment::load(Path::new(e))).transpose()?.map(std::sync::Arc::new);
            let job = Job { scene, params, camera: recipe.camera, environment, ao_normal_maps: recipe.ao_normal_maps };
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
        ao_normal_maps: renderer.ao_normal_maps,
        frames: if job.params.temporal == ao_core::Temporal::Accumulate { frames } else { 1 },
        animation: job.scene.posed().map(|(name, _)| name),
        time: job.scene.posed().map(|(_, t)| t),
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
        // Drawn over the lit views, not in the G-buffer, the AO or the references.
        "see_through_triangles": job.scene.blended_triangle_count(),
        "ao_normal_maps": renderer.ao_normal_maps,
        "params": params_json(&job.params),
        "ms": ms,
        "timing": if renderer.timer.enabled() { "gpu-timestamps" } else { "cpu-per-submit" },
        "camera": {"eye": job.camera.eye, "target": job.camera.target, "up": job.camera.up, "fov_y_deg": job.camera.fov_y_deg, "near": near, "far": far,
            "projection": job.camera.projection.name(), "ortho_height": job.camera.is_orthographic().then(|| job.camera.view_height_at_target())},
        "environment": renderer.environment().name,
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
