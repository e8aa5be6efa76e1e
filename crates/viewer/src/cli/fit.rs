//! `fit`: the settings closest to a reference of the view under a time budget (`measure::fit`), printed as
//! JSON and optionally saved as a preset.

use std::path::PathBuf;

use anyhow::{bail, Result};

use super::args::{spp_range, SceneArgs};
use crate::gpu::render::{FrameTargets, Present, View, ViewSpec};
use crate::measure::fit::{grid, Best, Fitted, Fitter};
use crate::measure::session::{headless, params_json, Headless};
use crate::measure::truth as t;

#[derive(clap::Args, Debug)]
pub struct FitArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Largest median time of the AO passes, ms.
    #[arg(long)]
    pub budget_ms: f64,
    #[arg(long, default_value = "ao", value_parser = super::truth::kind_parser())]
    pub kind: ao_truth::Kind,
    #[arg(long, default_value = "320x180", value_parser = super::args::parse_size)]
    pub size: (u32, u32),
    /// Rays per pixel of the reference (at least 2, the fewest that tell the reference's noise).
    #[arg(long, default_value_t = 64, value_parser = spp_range())]
    pub spp: u32,
    /// Write the best parameters as a preset here.
    #[arg(long, value_name = "FILE.toml")]
    pub save_preset: Option<PathBuf>,
    /// Try only this sample count (default: the whole grid).
    #[arg(long)]
    pub samples: Option<u32>,
    /// Try only this filter width (default: the whole grid).
    #[arg(long)]
    pub filter_width: Option<u32>,
}

pub fn run(args: &FitArgs) -> Result<()> {
    let Headless { job, mut renderer, gpu_scene, adapter } = headless(&args.scene.spec(), args.size)?;
    let (w, h) = args.size;
    let targets = FrameTargets::new(&renderer.ctx.device, w, h, job.params.guard_band_px);
    renderer.render(&gpu_scene, &job.camera, &job.params, &ViewSpec::single(View::Depth), &targets, Present::None)?;
    let samples = t::gbuffer_samples(&renderer, &targets, &job.camera)?;
    let mask: Vec<bool> = samples.iter().map(Option::is_some).collect();
    let kind = args.kind;
    let tracer = t::tracer(&job.scene);
    let progress = super::args::show_progress();
    let traced = t::trace(&tracer, &samples, &t::truth_params(&job.params, kind, args.spp, 1, None), progress);
    let reference = t::reference_image(&traced, w, h);
    let mut fitter = Fitter {
        renderer: &mut renderer,
        scene: &gpu_scene,
        camera: &job.camera,
        targets: &targets,
        reference: &reference,
        mask: &mask,
        held: t::reference_fields(kind),
        renders: 0,
    };

    let mut tried = Vec::new();
    let points: Vec<(u32, u32)> =
        grid().into_iter().filter(|(s, f)| args.samples.is_none_or(|want| want == *s) && args.filter_width.is_none_or(|want| want == *f)).collect();
    if points.is_empty() {
        bail!(
            "the grid has no point with samples {:?} and filter width {:?}; it holds samples 4, 8, 12, 16, 24, 32 and widths 1, 5, 7, 9, 13",
            args.samples,
            args.filter_width
        );
    }
    let mut start = None;
    let mut fastest_ms = f64::INFINITY;
    let best: Best = fitter.fit(
        &job.params,
        &points,
        args.budget_ms,
        &|| false,
        |fitted| start = Some(fitted),
        |k, point, ms, result, _| {
            fastest_ms = fastest_ms.min(ms);
            if progress {
                eprint!("\rfit: {}/{} grid points", k + 1, points.len());
            }
            if let Some(f) = result {
                tried.push(serde_json::json!({"samples": point.0, "filter_width": point.1, "ms": f.ms, "rmse": f.rmse,
                    "sigma": f.params.sigma, "contrast": f.params.contrast, "radius": f.params.radius}));
            }
        },
    )?;
    if progress {
        eprintln!();
    }
    let start = start.unwrap_or(Fitted { params: job.params, rmse: f64::NAN, ms: f64::NAN });
    let Some(Fitted { params, rmse: err, ms }) = best else {
        bail!("no setting fits a budget of {} ms (the fastest grid point took {fastest_ms:.1} ms); raise --budget-ms or lower --size", args.budget_ms);
    };
    if let Some(path) = &args.save_preset {
        crate::files::output::write_atomic(path, params.to_toml()?.as_bytes())?;
    }
    let noise = traced.noise_rmse(Some(&mask));
    println!(
        "{}",
        serde_json::json!({
            "adapter": adapter, "scene": job.scene.name, "size": [w, h], "budget_ms": args.budget_ms,
            "kind": kind.name(), "reference_spp": traced.spp, "reference_noise_rmse": noise,
            // Whether the fit's improvement is larger than the reference's noise (otherwise it is not real).
            "improvement_beyond_noise": t::distinct(start.rmse, err, noise),
            "start": {"params": params_json(&start.params), "rmse": start.rmse, "ms": start.ms},
            "best": {"params": params_json(&params), "rmse": err, "ms": ms},
            "tried": tried, "renders": fitter.renders,
            "preset": args.save_preset.as_ref().map(|p| p.display().to_string()),
        })
    );
    Ok(())
}
