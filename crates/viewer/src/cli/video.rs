//! `video`: every frame of a camera path rendered to `DIR/frame_00000.png` (or `.exr`), one JSON line per
//! frame (its time, camera and pass times, the flicker from the frame before, and with `--converged` the
//! error to the frame's converged estimate, `AoParams::converged`), and a closing summary line. With `--against-off` each frame is
//! also rendered without accumulation, so the summary compares the two in the same run; `--preview` writes
//! an animated PNG of the frames (the two side by side with `--against-off`).

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use ao_core::{AoParams, Temporal};
use serde_json::json;

use super::args::{parse_size, view_parser, SceneArgs};
use crate::files::output;
use crate::gpu::render::{FrameTargets, Present, Renderer, View, ViewSpec};
use crate::measure::motion::{flicker, rmse_over_geometry, rmse_where, MotionFrame};
use crate::measure::session::{headless, params_json};
use crate::measure::truth as t;
use crate::model::camera::Camera;
use crate::model::path::CameraPath;

/// The files `video` writes a frame to: 8-bit PNG (display values) or float EXR (the linear values).
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrameFormat {
    Png,
    Exr,
}

#[derive(clap::Args, Debug)]
pub struct VideoArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// The camera path (TOML: fps and [[key]] entries of t, eye, target and a camera file's fields), or
    /// `scene` for the scene file's first animated camera (`scene:N` for the N-th, from 1).
    #[arg(long, value_name = "FILE.toml|scene")]
    pub path: PathBuf,
    /// Frames per second of path time (default: the path file's; 30 for a scene's animated camera).
    #[arg(long)]
    pub fps: Option<f64>,
    /// Output folder (made if missing).
    #[arg(short, long)]
    pub out: PathBuf,
    /// Frame file format.
    #[arg(long, value_enum, default_value_t = FrameFormat::Png)]
    pub format: FrameFormat,
    #[arg(long, default_value = "lit", value_parser = view_parser())]
    pub view: View,
    /// Frame size.
    #[arg(long, default_value = "640x360", value_parser = parse_size)]
    pub size: (u32, u32),
    /// Also render each frame without accumulation (`temporal = off`): the summary gives both flickers, and
    /// the preview shows the two side by side (off left).
    #[arg(long)]
    pub against_off: bool,
    /// Also measure each frame's error to its own converged estimate (unfiltered, no accumulation: 128 samples, or for HBAO and GTAO 16 directions of 32 steps).
    #[arg(long)]
    pub converged: bool,
    /// Write an animated PNG of the frames (the displayed view) for docs and sharing.
    #[arg(long, value_name = "FILE.png")]
    pub preview: Option<PathBuf>,
}

/// One setting's run over the path: its targets, the last frame read, and the figures so far.
struct Run {
    params: AoParams,
    targets: FrameTargets,
    last: Option<MotionFrame>,
    flicker: Vec<f64>,
    error: Vec<f64>,
    /// From frame 1, with `--converged`: the error where the converged estimate changed since the frame
    /// before (by more than `CHANGED`: what moved, and its shadow), and where it did not.
    changed: Vec<f64>,
    unchanged: Vec<f64>,
}

/// A converged AO that moved by more than this since the last frame marks a pixel as changed.
const CHANGED: f32 = 0.02;

impl Run {
    fn new(renderer: &Renderer, params: AoParams, (w, h): (u32, u32)) -> Self {
        let targets = FrameTargets::new(&renderer.ctx.device, w, h, params.guard_band_px);
        Self { targets, params, last: None, flicker: Vec::new(), error: Vec::new(), changed: Vec::new(), unchanged: Vec::new() }
    }

    /// Renders the frame, measures it against the last one (and the converged estimate), returns
    /// (pass times, flicker, error).
    fn frame(
        &mut self,
        renderer: &mut Renderer,
        h: &Headless<'_>,
        camera: &Camera,
        converged: Option<&[f32]>,
        converged_before: Option<&[f32]>,
        present: Present,
    ) -> Result<(serde_json::Value, Option<f64>, Option<f64>)> {
        let times = renderer.render(h.gpu_scene, camera, &self.params, &h.spec, &self.targets, present)?;
        let ms: serde_json::Map<String, serde_json::Value> = times.iter().map(|t| (t.pass.label().to_string(), json!(t.ms))).collect();
        let frame = MotionFrame::read(renderer, &self.targets, camera, &self.params)?;
        let f = self.last.as_ref().map(|last| flicker(last, &frame, &self.params).0);
        let e = converged.map(|c| rmse_over_geometry(&frame, &frame.ao, c));
        if let (Some(c), Some(before)) = (converged, converged_before) {
            let moved = |i: usize| (c[i] - before[i]).abs() > CHANGED;
            self.changed.push(rmse_where(&frame, &frame.ao, c, moved));
            self.unchanged.push(rmse_where(&frame, &frame.ao, c, |i| !moved(i)));
        }
        self.flicker.extend(f);
        self.error.extend(e);
        self.last = Some(frame);
        Ok((json!(ms), f, e))
    }

    fn summary(&self) -> serde_json::Value {
        let mean = |v: &[f64]| if v.is_empty() { f64::NAN } else { v.iter().sum::<f64>() / v.len() as f64 };
        // The error in motion over the second half, once an accumulation has had time to fill.
        let second = &self.error[self.error.len() / 2..];
        let unchanged_second = &self.unchanged[self.unchanged.len() / 2..];
        json!({"temporal": self.params.temporal.as_str(), "flicker_rmse": rms(&self.flicker), "error_rmse": rms(&self.error), "error_second_half_rmse": rms(second),
            "error_per_frame": self.error, "flicker_per_frame": self.flicker, "flicker_mean": mean(&self.flicker),
            "changed_error_per_frame": self.changed, "unchanged_error_second_half_rmse": rms(unchanged_second)})
    }
}

fn rms(v: &[f64]) -> f64 {
    if v.is_empty() {
        f64::NAN
    } else {
        (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt()
    }
}

/// What every frame shares.
struct Headless<'a> {
    gpu_scene: &'a crate::gpu::render::GpuScene,
    spec: ViewSpec,
}

/// The scene posed at `t` seconds of the path's animation (where it names one), uploaded anew; the wall
/// time each part took, ms (posing on the CPU, then the upload).
fn posed_at(
    path: &CameraPath,
    job: &mut crate::measure::session::Job,
    renderer: &Renderer,
    gpu_scene: &mut crate::gpu::render::GpuScene,
    t: f64,
) -> Result<Option<(f64, f64)>> {
    let Some(animation) = &path.animation else { return Ok(None) };
    let start = std::time::Instant::now();
    job.scene.pose(&animation.which(), t).context("the camera path's animation")?;
    let posed = start.elapsed().as_secs_f64() * 1e3;
    *gpu_scene = gpu_scene.reposed(renderer, &job.scene);
    Ok(Some((posed, start.elapsed().as_secs_f64() * 1e3 - posed)))
}

/// The path `--path` names: a file, or one of the scene's animated cameras.
fn resolve_path(args: &VideoArgs, scene: &crate::model::scene::Scene) -> Result<CameraPath> {
    let text = args.path.to_string_lossy();
    let mut path = match text.strip_prefix("scene") {
        Some(rest) if rest.is_empty() || rest.starts_with(':') => {
            let n: usize = if rest.is_empty() { 1 } else { rest[1..].parse().with_context(|| format!("--path {text}: expected scene or scene:N"))? };
            let Some((_, path)) = n.checked_sub(1).and_then(|i| scene.camera_paths.get(i)) else {
                let n = scene.camera_paths.len();
                bail!("--path {text}: {} has {n} animated camera{}", scene.name, if n == 1 { "" } else { "s" });
            };
            path.clone()
        }
        _ => CameraPath::load(&args.path)?,
    };
    if let Some(fps) = args.fps {
        path.fps = fps;
        path.validate()?;
    }
    Ok(path)
}

pub fn run(args: &VideoArgs) -> Result<()> {
    let exr = args.format == FrameFormat::Exr;
    if args.preview.as_ref().is_some_and(|p| output::file_kind(p).ok() != Some(output::FileKind::Png)) {
        bail!("--preview writes an animated PNG: give it a .png name");
    }
    std::fs::create_dir_all(&args.out).with_context(|| format!("{}: cannot make the output folder", args.out.display()))?;
    let start = std::time::Instant::now();
    let crate::measure::session::Headless { mut job, mut renderer, mut gpu_scene, adapter } = headless(&args.scene.spec(), args.size)?;
    let path = resolve_path(args, &job.scene)?;
    let spec = ViewSpec::single(args.view);
    let present = if exr { Present::Linear } else { Present::Display };
    let mut runs = vec![Run::new(&renderer, job.params, args.size)];
    if args.against_off && job.params.temporal != Temporal::Off {
        runs.push(Run::new(&renderer, AoParams { temporal: Temporal::Off, ..job.params }, args.size));
    }
    let converged_params = job.params.converged();
    let converged_targets = FrameTargets::new(&renderer.ctx.device, args.size.0, args.size.1, job.params.guard_band_px);
    let mut preview = Vec::new();
    let mut converged_before: Option<Vec<f32>> = None;
    let frames = path.frame_count();
    for k in 0..frames {
        let camera = path.frame_camera(k);
        let pose_ms = posed_at(&path, &mut job, &renderer, &mut gpu_scene, path.frame_time(k))?;
        let h = Headless { gpu_scene: &gpu_scene, spec };
        let converged = if args.converged { Some(t::converged(&mut renderer, &gpu_scene, &camera, &converged_params, &converged_targets)?) } else { None };
        let mut line = json!({"frame": k, "t": path.frame_time(k), "camera": {"eye": camera.eye, "target": camera.target, "fov_y_deg": camera.fov_y_deg, "projection": camera.projection.name()}});
        if let Some((pose, upload)) = pose_ms {
            line["pose_ms"] = json!({"pose": pose, "upload": upload});
        }
        let mut tiles = Vec::new();
        // The setting asked for last, so its frame is the one in the targets written below.
        for run in runs.iter_mut().rev() {
            let (ms, f, e) = run.frame(&mut renderer, &h, &camera, converged.as_deref(), converged_before.as_deref(), present)?;
            let key = run.params.temporal.as_str();
            line[key] = json!({"ms": ms, "flicker_rmse": f, "error_rmse": e});
            if args.preview.is_some() {
                tiles.push(crate::gpu::readback::read_display(&renderer, &run.targets)?);
            }
        }
        let shown = &runs[0];
        let file = args.out.join(format!("frame_{k:05}.{}", if exr { "exr" } else { "png" }));
        let bytes = if exr {
            output::exr_bytes(&crate::gpu::readback::read_linear(&renderer, &shown.targets, args.view)?)?
        } else {
            output::png_bytes(&crate::gpu::readback::read_display(&renderer, &shown.targets)?, output::is_grey(&spec), &[])?
        };
        output::write_atomic(&file, &bytes)?;
        line["output"] = json!(file.display().to_string());
        println!("{line}");
        if !tiles.is_empty() {
            preview.push(tiles);
        }
        converged_before = converged;
    }
    if let Some(file) = &args.preview {
        output::write_atomic(file, &crate::files::animation::apng(&preview, path.fps)?)?;
    }
    let summaries: Vec<serde_json::Value> = runs.iter().map(Run::summary).collect();
    let ratio = |key: &str| {
        let v = |s: &serde_json::Value| s[key].as_f64().unwrap_or(f64::NAN);
        summaries.get(1).map(|off| v(&summaries[0]) / v(off))
    };
    // Ghosting: the worst frame's error with accumulation over the same frame's without, from frame 1 on
    // (frame 0 is the still frame's pattern in both, equal by construction).
    let worst = runs
        .get(1)
        .filter(|off| off.error.len() > 1)
        .map(|off| runs[0].error.iter().zip(&off.error).skip(1).map(|(on, off)| on / off).fold(f64::NEG_INFINITY, f64::max));
    // Where the converged AO changed (a moving object and its shadow): the mean and the worst frame's ratio
    // of the error with accumulation to without, over frames where such pixels exist.
    let changed: Vec<f64> =
        runs.get(1).map_or(Vec::new(), |off| runs[0].changed.iter().zip(&off.changed).map(|(on, off)| on / off).filter(|r| r.is_finite()).collect());
    let changed_mean = (!changed.is_empty()).then(|| changed.iter().sum::<f64>() / changed.len() as f64);
    let changed_worst = changed.iter().copied().reduce(f64::max);
    println!(
        "{}",
        json!({"summary": true, "frames": frames, "fps": path.fps, "interpolation": path.interpolation.name(), "scene": job.scene.name, "view": args.view.name(),
            "width": args.size.0, "height": args.size.1, "adapter": adapter, "params": params_json(&job.params), "runs": summaries,
            "flicker_ratio_to_off": ratio("flicker_rmse"), "error_second_half_ratio_to_off": ratio("error_second_half_rmse"),
            "worst_frame_error_ratio_to_off": worst,
            "changed_error_ratio_to_off": changed_mean, "changed_worst_frame_ratio_to_off": changed_worst,
            "unchanged_error_second_half_ratio_to_off": ratio("unchanged_error_second_half_rmse"),
            "seconds": start.elapsed().as_secs_f64(), "out": args.out.display().to_string(),
            "preview": args.preview.as_ref().map(|p| p.display().to_string())})
    );
    Ok(())
}
