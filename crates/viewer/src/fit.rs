//! Fit to reference: under a time budget for the AO passes, the settings (samples, filter width, σ, k,
//! radius) whose filtered AO is closest (RMSE over pixels with geometry) to a ray-traced reference of the
//! view. The reference is traced once, with the starting parameters, and then held fixed: the fit tunes the
//! estimator to match that image. Samples and filter width are tried on a grid and kept when their median
//! time fits the budget; σ, k and r are then tuned for each by a coordinate search in log space.

use std::path::PathBuf;

use anyhow::{bail, Result};
use ao_core::AoParams;

use crate::cli::{headless, Headless, SceneArgs, TruthKind};
use crate::compare::{compare, FloatImage};
use crate::render::{FrameTargets, GpuScene, Present, Renderer, View, ViewSpec};
use crate::truth as t;

#[derive(clap::Args, Debug)]
pub struct FitArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Largest median time of the AO passes, ms.
    #[arg(long)]
    pub budget_ms: f64,
    #[arg(long, value_enum, default_value = "ao")]
    pub kind: TruthKind,
    #[arg(long, default_value = "320x180", value_parser = crate::cli::parse_size)]
    pub size: (u32, u32),
    /// Rays per pixel of the reference.
    #[arg(long, default_value_t = 64)]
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

/// Renders candidate settings and scores them against a fixed reference.
pub struct Fitter<'a> {
    pub renderer: &'a mut Renderer,
    pub scene: &'a GpuScene,
    pub camera: &'a crate::camera::Camera,
    pub targets: &'a FrameTargets,
    pub reference: &'a FloatImage,
    pub mask: &'a [bool],
    pub renders: usize,
}

/// The (samples, filter width) grid the fit tries.
pub fn grid() -> Vec<(u32, u32)> {
    [4u32, 8, 12, 16, 24, 32].into_iter().flat_map(|s| [1u32, 5, 7, 9, 13].map(|f| (s, f))).collect()
}

/// The best of a fit so far: parameters, RMSE, AO ms.
pub type Best = Option<(AoParams, f64, f64)>;

impl Fitter<'_> {
    /// Tries one grid point: measured against the budget, tuned when it fits; keeps it in `best` if closer.
    /// Returns the point's time, its tuned parameters and their RMSE.
    pub fn try_point(&mut self, base: &AoParams, (samples, filter_width): (u32, u32), budget_ms: f64, best: &mut Best) -> Result<Option<(f64, AoParams, f64)>> {
        let p = AoParams { samples, filter_width, ..*base };
        let ms = self.ms(&p)?;
        if ms > budget_ms {
            return Ok(None);
        }
        let (tuned, err) = self.tune(p)?;
        if best.as_ref().is_none_or(|b| err < b.1) {
            *best = Some((tuned, err, ms));
        }
        Ok(Some((ms, tuned, err)))
    }

    pub fn rmse(&mut self, params: &AoParams) -> Result<f64> {
        self.renderer.render(self.scene, self.camera, params, &ViewSpec::single(View::Ao), self.targets, Present::None)?;
        self.renders += 1;
        let ao = t::read_ao(self.renderer, self.targets, params, true)?;
        let image = FloatImage { width: self.targets.width, height: self.targets.height, channels: 1, data: ao };
        Ok(compare(self.reference, &image, Some(self.mask))?.rmse)
    }

    pub fn ms(&mut self, params: &AoParams) -> Result<f64> {
        crate::sweep::median_ao_ms(self.renderer, self.scene, self.camera, params, self.targets, 2, 3)
    }

    /// Coordinate search over σ, k and r in log space, from `start`.
    pub fn tune(&mut self, start: AoParams) -> Result<(AoParams, f64)> {
        let mut best = start;
        let mut best_err = self.rmse(&best)?;
        let mut step = 2.0f32;
        for _ in 0..4 {
            for field in 0..3 {
                for factor in [step, 1.0 / step] {
                    let mut p = best;
                    match field {
                        0 => p.sigma = (p.sigma * factor).clamp(0.0, 100.0),
                        1 => p.contrast = (p.contrast * factor).clamp(0.05, 20.0),
                        _ => p.radius = (p.radius * factor).clamp(1e-5, 1e5),
                    }
                    if p.validate().is_err() {
                        continue;
                    }
                    let err = self.rmse(&p)?;
                    if err < best_err {
                        (best, best_err) = (p, err);
                    }
                }
            }
            step = step.sqrt();
        }
        Ok((best, best_err))
    }
}

pub fn run(args: &FitArgs) -> Result<()> {
    let Headless { job, mut renderer, gpu_scene, adapter } = headless(&args.scene, args.size)?;
    let (w, h) = args.size;
    let targets = FrameTargets::new(&renderer.ctx.device, w, h, job.params.guard_band_px);
    renderer.render(&gpu_scene, &job.camera, &job.params, &ViewSpec::single(View::Depth), &targets, Present::None)?;
    let samples = t::gbuffer_samples(&renderer, &targets, &job.camera)?;
    let mask: Vec<bool> = samples.iter().map(Option::is_some).collect();
    let kind = args.kind.into();
    let tracer = ao_truth::Tracer::new(&t::world_triangles(&job.scene));
    let traced = t::trace(&tracer, &samples, &t::truth_params(&job.params, kind, args.spp, 1, None), true);
    let reference = t::reference_image(&traced, w, h);
    let mut fitter = Fitter { renderer: &mut renderer, scene: &gpu_scene, camera: &job.camera, targets: &targets, reference: &reference, mask: &mask, renders: 0 };

    let start_err = fitter.rmse(&job.params)?;
    let start_ms = fitter.ms(&job.params)?;
    let mut best: Best = None;
    let mut tried = Vec::new();
    let points: Vec<(u32, u32)> = grid()
        .into_iter()
        .filter(|(s, f)| args.samples.is_none_or(|want| want == *s) && args.filter_width.is_none_or(|want| want == *f))
        .collect();
    if points.is_empty() {
        bail!("the grid has no point with samples {:?} and filter width {:?}; it holds samples 4, 8, 12, 16, 24, 32 and widths 1, 5, 7, 9, 13", args.samples, args.filter_width);
    }
    for (k, point) in points.iter().enumerate() {
        eprint!("\rfit: {}/{} grid points", k + 1, points.len());
        if let Some((ms, tuned, err)) = fitter.try_point(&job.params, *point, args.budget_ms, &mut best)? {
            tried.push(serde_json::json!({"samples": point.0, "filter_width": point.1, "ms": ms, "rmse": err,
                "sigma": tuned.sigma, "contrast": tuned.contrast, "radius": tuned.radius}));
        }
    }
    eprintln!();
    let Some((params, err, ms)) = best else {
        bail!("no setting fits a budget of {} ms (the fastest tried took longer); raise --budget-ms or lower --size", args.budget_ms);
    };
    if let Some(path) = &args.save_preset {
        crate::output::write_atomic(path, params.to_toml().as_bytes())?;
    }
    println!(
        "{}",
        serde_json::json!({
            "adapter": adapter, "scene": job.scene.name, "size": [w, h], "budget_ms": args.budget_ms,
            "kind": format!("{kind:?}").to_lowercase(), "reference_spp": traced.spp,
            "start": {"params": crate::cli::params_json(&job.params), "rmse": start_err, "ms": start_ms},
            "best": {"params": crate::cli::params_json(&params), "rmse": err, "ms": ms},
            "tried": tried, "renders": fitter.renders,
            "preset": args.save_preset.as_ref().map(|p| p.display().to_string()),
        })
    );
    Ok(())
}
