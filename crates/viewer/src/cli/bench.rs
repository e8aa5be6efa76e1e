//! Benchmarks that print numbers: the AO passes over a range of settings, and whole interactive frames.
//! Each configuration renders 3 warm-up frames, then reports medians.

use std::collections::BTreeMap;

use std::path::PathBuf;

use anyhow::Result;
use ao_core::gpu::{io_words_per_pixel, EstimateLike, GpuContext, Pass};
use ao_core::{AoParams, FilterEdges};

use crate::gpu::render::{FrameTargets, GpuScene, Present, Renderer, View, ViewSpec};
use crate::measure::session::{apply_sets, check_size, load_scene};
use crate::measure::sweep::{median, Shot};
use crate::model::camera::Camera;

use super::args::{parse_size, view_parser};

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
    /// floor_ms and each pass as a multiple of it (x_floor), the probes (probe: estimate_ms, bilateral_ms) and
    /// the estimate and filter as multiples of them (x_probe), adapter, timing.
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

pub(super) fn run(args: &BenchArgs) -> Result<()> {
    if args.scene.is_some() || args.camera.is_some() || args.json {
        let scene = args.scene.as_deref().unwrap_or(crate::model::scene::SceneSource::BUILTIN);
        return configurations(&Configurations {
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
            frames(scenes, &sizes, &args.sets, args.frames)
        }
        None => ao_passes(args.size.unwrap_or((1280, 720)), &args.sets, args.frames),
    }
}

const WARM_UP: usize = 3;

/// Median time per pass label and median wall time of whole frames.
struct Timing {
    passes: BTreeMap<Pass, f64>,
    frame_ms: f64,
}

impl Timing {
    /// The summed median time of the passes `which` selects.
    fn ms(&self, which: impl Fn(Pass) -> bool) -> f64 {
        self.passes.iter().filter(|(p, _)| which(**p)).map(|(_, ms)| ms).sum()
    }
}

/// Times `frames` frames after the warm-up, frame `i` rendered with `params(i)`.
fn time_frames(
    shot: &mut Shot<'_>,
    params: impl Fn(usize) -> AoParams,
    spec: &ViewSpec,
    targets: &FrameTargets,
    present: Present,
    frames: usize,
) -> Result<Timing> {
    let mut per_pass: BTreeMap<Pass, Vec<f64>> = BTreeMap::new();
    let mut wall = Vec::new();
    for frame in 0..frames + WARM_UP {
        let start = std::time::Instant::now();
        let times = shot.renderer.render(shot.scene, shot.camera, &params(frame), spec, targets, present)?;
        if frame >= WARM_UP {
            wall.push(start.elapsed().as_secs_f64() * 1e3);
            for t in times {
                per_pass.entry(t.pass).or_default().push(t.ms);
            }
        }
    }
    Ok(Timing { passes: per_pass.into_iter().map(|(k, v)| (k, median(v))).collect(), frame_ms: median(wall) })
}

/// The AO parameter a tuning frame moves, by a part in a million so that the work stays the same.
#[derive(Clone, Copy)]
enum Tuned {
    /// The radius: the estimate runs again.
    Radius,
    /// The strength σ: the estimate's kept sums are shaped again where `ao_core::gpu::reshapes` allows it
    /// (at full resolution); σ is Alchemy's, so for the other methods this shows what the reshape costs.
    Strength,
}

/// `params` on frame `frame` of a tuning run: `tuned` nudged on odd frames.
fn nudged(params: &AoParams, tuned: Tuned, frame: usize) -> AoParams {
    let f = if frame % 2 == 0 { 1.0 } else { 1.000001 };
    match tuned {
        Tuned::Radius => AoParams { radius: params.radius * f, ..*params },
        Tuned::Strength => AoParams { sigma: params.sigma * f, ..*params },
    }
}

/// Median wall time of frames in which only an AO parameter changes (`params_at` of the frame, as
/// `nudged` makes them): with `Renderer::reuse`, as in the viewer, the G-buffer is kept.
fn time_tuning_frames(shot: &mut Shot<'_>, params_at: impl Fn(usize) -> AoParams, spec: &ViewSpec, targets: &FrameTargets, frames: usize) -> Result<f64> {
    shot.renderer.reuse = true;
    let timing = time_frames(shot, params_at, spec, targets, Present::Display, frames);
    shot.renderer.reuse = false;
    Ok(timing?.frame_ms)
}

fn header(renderer: &Renderer) {
    println!("adapter: {}", renderer.ctx.adapter_description());
    println!("timing: {}", if renderer.timer.enabled() { "GPU timestamps per pass" } else { "CPU time per pass, each submitted alone" });
}

/// The filters the AO-pass benchmark compares: the default (surface edges, 7 taps) against the paper's
/// depth-only weight at its widths.
const FILTERS: [(FilterEdges, u32); 4] = [(FilterEdges::Surface, 7), (FilterEdges::Depth, 11), (FilterEdges::Surface, 9), (FilterEdges::Depth, 13)];

/// The AO passes on the built-in scene at s = 4, 8, 12, 16 with each filter of `FILTERS`, in two rounds
/// that alternate the configurations, so drift in the machine's speed shows as a difference between rounds
/// rather than between filters.
pub fn ao_passes((w, h): (u32, u32), sets: &[String], frames: usize) -> Result<()> {
    let scene = load_scene(crate::model::scene::SceneSource::BUILTIN)?;
    let mut renderer = Renderer::new(GpuContext::new_headless()?)?;
    let gpu_scene = GpuScene::new(&renderer, &scene);
    let camera = Camera::frame(&scene.bounds(), w as f32 / h as f32);
    let mut base = scene.default_params();
    apply_sets(&mut base, sets)?;
    check_size(&renderer.ctx, (w, h), &base)?;
    let targets = FrameTargets::new(&renderer.ctx.device, w, h, base.guard_band_px);
    header(&renderer);
    println!("size: {w}x{h}, scene: builtin ({} triangles), radius {} m, median of {frames} frames", gpu_scene.triangles, base.radius);
    println!();
    println!("| round | samples | filter | estimate ms | filter ms (H+V) | AO total ms | estimate words/px | filter words/px (H+V) |");
    println!("|---|---|---|---|---|---|---|---|");
    let mut shot = Shot { renderer: &mut renderer, scene: &gpu_scene, camera: &camera };
    for round in 1..=2 {
        for samples in [4u32, 8, 12, 16] {
            for (filter_edges, filter_width) in FILTERS {
                let params = AoParams { samples, filter_width, filter_edges, ..base };
                let t = time_frames(&mut shot, |_| params, &ViewSpec::single(View::Ao), &targets, Present::None, frames)?;
                let estimate = t.ms(|p| p == Pass::AoEstimate);
                let filter = t.ms(Pass::is_filter);
                let (ew, fw) = io_words_per_pixel(&params);
                println!(
                    "| {round} | {samples} | {filter_edges} {filter_width} | {estimate:.1} | {filter:.1} | {:.1} | {ew} | {} |",
                    estimate + filter,
                    2 * fw
                );
            }
        }
    }
    Ok(())
}

/// Whole lit frames at each of `sizes` for each scene, the scene's default parameters with `sets` applied, with each pass's share.
pub fn frames(scenes: &[String], sizes: &[(u32, u32)], sets: &[String], frames: usize) -> Result<()> {
    let mut renderer = Renderer::new(GpuContext::new_headless()?)?;
    header(&renderer);
    println!("view: lit (G-buffer, AO estimate, filter, shading), default parameters, median of {frames} frames");
    println!("tuning AO: frames in which only an AO parameter changes, so the viewer keeps the G-buffer");
    println!();
    println!("| scene | triangles | size | samples | filter | frame ms | fps | G-buffer | AO estimate | AO filter | shading | tuning AO ms | tuning fps |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for entry in scenes {
        // SCENE or SCENE=CAMERA.toml
        let (name, camera_file) = match entry.split_once('=') {
            Some((n, c)) => (n, Some(c)),
            None => (entry.as_str(), None),
        };
        let scene = load_scene(name)?;
        let gpu_scene = GpuScene::new(&renderer, &scene);
        let camera = match camera_file {
            Some(path) => Camera::load(std::path::Path::new(path))?,
            None => scene.default_camera(sizes.first().map(|&(w, h)| w as f32 / h as f32).unwrap_or(16.0 / 9.0)),
        };
        let mut params = scene.default_params();
        apply_sets(&mut params, sets)?;
        for &(w, h) in sizes {
            check_size(&renderer.ctx, (w, h), &params)?;
            let targets = FrameTargets::new(&renderer.ctx.device, w, h, params.guard_band_px);
            let mut shot = Shot { renderer: &mut renderer, scene: &gpu_scene, camera: &camera };
            let t = time_frames(&mut shot, |_| params, &ViewSpec::single(View::Lit), &targets, Present::Display, frames)?;
            let tuning = time_tuning_frames(&mut shot, |f| nudged(&params, Tuned::Radius, f), &ViewSpec::single(View::Lit), &targets, frames)?;
            let sum: f64 = t.passes.values().sum();
            let share = |which: fn(Pass) -> bool| {
                let ms = t.ms(which);
                format!("{ms:.1} ms ({:.0}%)", 100.0 * ms / sum.max(1e-9))
            };
            println!(
                "| {} | {} | {w}x{h} | {} | {} | {:.1} | {:.1} | {} | {} | {} | {} | {tuning:.1} | {:.1} |",
                scene.name,
                gpu_scene.triangles,
                params.samples,
                params.filter_width,
                t.frame_ms,
                1000.0 / t.frame_ms,
                share(|p| p == Pass::GBuffer),
                share(|p| p == Pass::AoEstimate),
                share(Pass::is_filter),
                share(|p| p == Pass::Shade),
                1000.0 / tuning,
            );
        }
    }
    Ok(())
}

/// Every combination of the values in `sets` (`key=v1,v2,...`), as lists of `key=value`, in the order
/// given (the last key varies fastest).
pub fn grid(sets: &[String]) -> Result<Vec<Vec<String>>> {
    let mut combos: Vec<Vec<String>> = vec![Vec::new()];
    for set in sets {
        let (key, values) = set.split_once('=').ok_or_else(|| anyhow::anyhow!("--set '{set}' must look like key=value or key=v1,v2"))?;
        let values: Vec<&str> = values.split(',').map(str::trim).filter(|v| !v.is_empty()).collect();
        if values.is_empty() {
            anyhow::bail!("--set '{set}' names no value");
        }
        combos = combos.into_iter().flat_map(|c| values.iter().map(move |v| [c.clone(), vec![format!("{}={v}", key.trim())]].concat())).collect();
    }
    Ok(combos)
}

/// What `configurations` times.
pub struct Configurations<'a> {
    pub scene: &'a str,
    pub camera: Option<&'a std::path::Path>,
    pub size: (u32, u32),
    pub sets: &'a [String],
    pub frames: usize,
    pub rounds: usize,
    pub json: bool,
    pub view: View,
}

/// One line per configuration (each combination of the `--set` values) and round: the median time of each
/// pass of a whole lit frame, the frame's wall time, a tuning frame's (camera still, an AO parameter
/// changed, the G-buffer kept) and the floor pass measured just before it, with each pass as a multiple of
/// the floor. Rounds alternate the configurations, so a drift in the machine's speed shows between rounds.
pub fn configurations(c: &Configurations) -> Result<()> {
    let (w, h) = c.size;
    let scene = load_scene(c.scene)?;
    let mut renderer = Renderer::new(GpuContext::new_headless()?)?;
    let gpu_scene = GpuScene::new(&renderer, &scene);
    let camera = match c.camera {
        Some(path) => Camera::load(path)?,
        None => scene.default_camera(w as f32 / h as f32),
    };
    let combos = grid(c.sets)?;
    let mut configs = Vec::with_capacity(combos.len());
    for combo in &combos {
        let mut params = scene.default_params();
        apply_sets(&mut params, combo)?;
        check_size(&renderer.ctx, (w, h), &params)?;
        configs.push((combo.join(" "), params));
    }
    let floor = ao_core::gpu::FloorPass::new(&renderer.ctx.device)?;
    let probes = ao_core::gpu::ProbePasses::new(&renderer.ctx.device)?;
    let adapter = renderer.ctx.adapter_description();
    let timing = if renderer.timer.enabled() { "GPU timestamps per pass" } else { "CPU time per pass, each submitted alone" };
    if !c.json {
        header(&renderer);
        println!(
            "scene: {} ({} triangles), {w}x{h}, {} camera, {} view, median of {} frames; floor: one texel read and written per pixel; \
             probes: the estimate-like pass (the setting's reads per pixel over its radius at the target, one depth read each, one f32 written) \
             and one 1-D bilateral pass of the filter's width (one texel per tap); filter / probe counts two bilateral passes",
            scene.name,
            gpu_scene.triangles,
            camera.projection.name(),
            c.view.name(),
            c.frames
        );
        println!();
        println!(
            "| round | settings | G-buffer ms | estimate ms | filter ms | shade ms | AO ms | frame ms | tuning frame ms | σ tuning frame ms | floor ms | estimate / floor | filter / floor | estimate probe ms | bilateral probe ms | estimate / probe | filter / probe |"
        );
        println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    }
    for round in 1..=c.rounds.max(1) {
        for (label, params) in &configs {
            let targets = FrameTargets::new(&renderer.ctx.device, w, h, params.guard_band_px);
            let floor_ms = floor.time(&renderer.ctx.device, &renderer.ctx.queue, &targets.linear_depth, w, h, c.frames)?;
            // The probes at this setting's own work: its reads per pixel over its own screen radius at each
            // pixel's depth (clamped as the estimate clamps it), on this frame's depth (rendered first), and
            // one bilateral pass of its filter width.
            renderer.render(&gpu_scene, &camera, params, &ViewSpec::single(View::Depth), &targets, Present::None)?;
            let projection = camera.projection(w, h, params.guard_band_px);
            let scale = if projection.orthographic { projection.pixels_per_unit(1.0) * params.radius } else { projection.focal_px[1] * params.radius };
            let (ctx, reads) = (&renderer.ctx, params.reads_per_pixel());
            let estimate_probe = probes.time_estimate_like(
                &ctx.device,
                &ctx.queue,
                &targets.linear_depth,
                (w, h),
                EstimateLike { samples: reads, radius_scale: scale, max_radius_px: params.max_radius_px, orthographic: projection.orthographic },
                c.frames,
            )?;
            let radius_px = (camera.projection(w, h, 0).pixels_per_unit((glam::Vec3::from(camera.eye) - glam::Vec3::from(camera.target)).length())
                * params.radius)
                .min(params.max_radius_px);
            let bilateral_probe = probes.time_bilateral(&ctx.device, &ctx.queue, w, h, params.filter_width, c.frames)?;
            let mut shot = Shot { renderer: &mut renderer, scene: &gpu_scene, camera: &camera };
            let spec = ViewSpec::single(c.view);
            let t = time_frames(&mut shot, |_| *params, &spec, &targets, Present::Display, c.frames)?;
            let tuning = time_tuning_frames(&mut shot, |f| nudged(params, Tuned::Radius, f), &spec, &targets, c.frames)?;
            let tuning_sigma = time_tuning_frames(&mut shot, |f| nudged(params, Tuned::Strength, f), &spec, &targets, c.frames)?;
            let (estimate, filter) = (t.ms(|p| p == Pass::AoEstimate), t.ms(Pass::is_filter));
            if c.json {
                let ms: serde_json::Map<String, serde_json::Value> = t.passes.iter().map(|(p, ms)| (p.label().to_string(), serde_json::json!(ms))).collect();
                let ratio: serde_json::Map<String, serde_json::Value> =
                    t.passes.iter().map(|(p, ms)| (p.label().to_string(), serde_json::json!(ms / floor_ms.max(1e-9)))).collect();
                println!(
                    "{}",
                    serde_json::json!({
                        "scene": scene.name, "size": [w, h], "round": round, "settings": label, "view": c.view.name(),
                        "camera": {"eye": camera.eye, "target": camera.target, "projection": camera.projection.name()},
                        "params": crate::measure::session::params_json(params),
                        "ms": ms, "ao_ms": t.ms(Pass::is_ao), "frame_ms": t.frame_ms, "tuning_frame_ms": tuning,
                        "tuning_sigma_frame_ms": tuning_sigma,
                        "floor_ms": floor_ms, "x_floor": ratio, "adapter": adapter, "timing": timing,
                        "probe": {"estimate_ms": estimate_probe, "bilateral_ms": bilateral_probe, "reads": reads, "radius_px": radius_px, "taps": params.filter_width},
                        "x_probe": {"estimate": estimate / estimate_probe.max(1e-9), "filter": filter / (2.0 * bilateral_probe).max(1e-9)},
                    })
                );
            } else {
                println!(
                    "| {round} | {} | {:.1} | {estimate:.1} | {filter:.1} | {:.1} | {:.1} | {:.1} | {tuning:.1} | {tuning_sigma:.1} | {floor_ms:.2} | {:.1} | {:.1} | {estimate_probe:.1} | {bilateral_probe:.1} | {:.2} | {:.2} |",
                    if label.is_empty() { "defaults" } else { label },
                    t.ms(|p| p == Pass::GBuffer),
                    t.ms(|p| p == Pass::Shade),
                    t.ms(Pass::is_ao),
                    t.frame_ms,
                    estimate / floor_ms.max(1e-9),
                    filter / floor_ms.max(1e-9),
                    estimate / estimate_probe.max(1e-9),
                    filter / (2.0 * bilateral_probe).max(1e-9),
                );
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::grid;

    #[test]
    fn the_grid_is_every_combination_in_order() {
        let g = grid(&["samples=4,12".into(), "lod=true".into(), "filter_width=1, 7".into()]).unwrap();
        let lines: Vec<String> = g.iter().map(|c| c.join(" ")).collect();
        assert_eq!(
            lines,
            [
                "samples=4 lod=true filter_width=1",
                "samples=4 lod=true filter_width=7",
                "samples=12 lod=true filter_width=1",
                "samples=12 lod=true filter_width=7"
            ]
        );
        assert_eq!(grid(&[]).unwrap(), vec![Vec::<String>::new()]);
        assert!(grid(&["samples".into()]).unwrap_err().to_string().contains("key=value"));
        assert!(grid(&["samples=".into()]).unwrap_err().to_string().contains("no value"));
    }
}
