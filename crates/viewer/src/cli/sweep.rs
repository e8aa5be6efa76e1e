//! `sweep`: the speed/accuracy trade of `measure::sweep` for one view, written as `trade.csv`, `trade.md` and
//! `trade.png`.

use std::path::PathBuf;

use anyhow::{Context, Result};

use super::args::{spp_range, SceneArgs};
use crate::files::compare::FloatImage;
use crate::gpu::render::{FrameTargets, Present, View, ViewSpec};
use crate::measure::session::{headless, Headless};
use crate::measure::sweep::{configurations, mark_pareto, measure, write_reports, Conditions, Frames, Row, Shot, Truths};
use crate::measure::truth as t;

#[derive(clap::Args, Debug)]
pub struct SweepArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Folder for trade.csv, trade.md and trade.png.
    #[arg(long)]
    pub out: PathBuf,
    /// Display resolution (the references' resolution).
    #[arg(long, default_value = "640x360", value_parser = super::args::parse_size)]
    pub size: (u32, u32),
    /// Timed frames per configuration (after 2 warm-up frames); the median is kept.
    #[arg(long, default_value_t = 5)]
    pub frames: usize,
    /// Rays per pixel of each reference (at least 2, the fewest that tell the reference's noise).
    #[arg(long, default_value_t = 64, value_parser = spp_range())]
    pub spp: u32,
    /// The methods swept, each over its own settings (comma-separated).
    #[arg(long, value_delimiter = ',', default_values_t = ao_core::Method::ALL, value_parser = super::args::method_parser())]
    pub methods: Vec<ao_core::Method>,
    /// Also measure every setting in motion: the flicker over a standard 8-frame orthographic pan of one
    /// pixel a frame from the sweep's camera (`flicker_in_motion`; with `--set temporal=accumulate`, each
    /// setting accumulating).
    #[arg(long)]
    pub motion: bool,
}

pub fn run(args: &SweepArgs) -> Result<()> {
    std::fs::create_dir_all(&args.out).with_context(|| format!("cannot create {}", args.out.display()))?;
    let Headless { job, mut renderer, gpu_scene, adapter } = headless(&args.scene.spec(), args.size)?;
    let (w, h) = args.size;

    // The references, at the display resolution, for the G-buffer the passes see.
    let full = FrameTargets::new(&renderer.ctx.device, w, h, job.params.guard_band_px);
    renderer.render(&gpu_scene, &job.camera, &job.params, &ViewSpec::single(View::Depth), &full, Present::None)?;
    let samples = t::gbuffer_samples(&renderer, &full, &job.camera)?;
    let mask: Vec<bool> = samples.iter().map(Option::is_some).collect();
    let tracer = t::tracer(&job.scene);
    let progress = super::args::show_progress();
    if progress {
        eprintln!("sweep: tracing the references ({} rays per pixel)", args.spp);
    }
    let traced: Vec<ao_truth::Reference> =
        ao_truth::Kind::ALL.into_iter().map(|kind| t::trace(&tracer, &samples, &t::truth_params(&job.params, kind, args.spp, 1, None), progress)).collect();
    let noise = [traced[0].noise_rmse(Some(&mask)), traced[1].noise_rmse(Some(&mask))];
    let refs: Vec<FloatImage> = traced.iter().map(|r| t::reference_image(r, w, h)).collect();

    let mut rows = Vec::new();
    let total: usize = args.methods.iter().map(|m| configurations(*m).len()).sum();
    for &method in &args.methods {
        // Each method's filter gain is against its own converged estimate.
        let base = ao_core::AoParams { method, ..job.params };
        let converged = t::converged(&mut renderer, &gpu_scene, &job.camera, &base, &full)?;
        let truths = Truths { width: w, height: h, references: &refs, converged: &converged, mask: &mask };
        for setting in configurations(method) {
            if progress {
                eprint!("\rsweep: {:3}/{total} configurations", rows.len() + 1);
            }
            let mut shot = Shot { renderer: &mut renderer, scene: &gpu_scene, camera: &job.camera };
            let mut r = row(setting, &measure(&mut shot, &base, setting, &truths, Frames { warm_up: 2, timed: args.frames })?);
            if args.motion {
                // At the setting's own render scale, one pixel of that image a frame.
                let size = (((w as f32 * setting.scale).round() as u32).max(1), ((h as f32 * setting.scale).round() as u32).max(1));
                let pan = crate::measure::motion::standard_pan(&job.camera, size.1);
                r.flicker = Some(crate::measure::motion::path_flicker(&mut renderer, &gpu_scene, &pan, &setting.params(&base), size)?);
            }
            rows.push(r);
        }
    }
    if progress {
        eprintln!();
    }
    mark_pareto(&mut rows, noise);
    write_reports(&args.out, &rows, &adapter, &job.scene.name, &Conditions { size: args.size, frames: args.frames, spp: args.spp, noise })?;
    println!(
        "{}",
        serde_json::json!({"rows": rows.len(), "adapter": adapter, "scene": job.scene.name, "size": [w, h], "out": args.out.display().to_string(),
            "methods": args.methods.iter().map(|m| m.as_str()).collect::<Vec<_>>(),
            "reference_noise_rmse": {"obscurance": noise[0], "ao": noise[1]},
            "pareto_obscurance": rows.iter().filter(|r| r.pareto_obscurance).count(), "pareto_ao": rows.iter().filter(|r| r.pareto_ao).count()})
    );
    Ok(())
}

/// One measured setting as a row of the trade (its front marks set later by `mark_pareto`).
fn row(setting: crate::measure::sweep::Setting, m: &crate::measure::sweep::Measured) -> Row {
    Row::new(setting, m.ms, m.filter.gain, [&m.errors[0], &m.errors[1]])
}
