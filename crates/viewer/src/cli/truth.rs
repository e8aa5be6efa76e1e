//! `truth`: a ray-traced reference for a view and the estimate's error against it.

use std::path::PathBuf;

use anyhow::Result;
use serde_json::json;

use crate::files::output;
use crate::files::output::FileKind;
use crate::gpu::render::{FrameTargets, Present, View, ViewSpec};
use crate::measure::session::{headless, params_json, Headless};

use super::args::{parse_size, show_progress, spp_range, SceneArgs};

pub(super) fn kind_parser() -> impl clap::builder::TypedValueParser<Value = ao_truth::Kind> {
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

/// `truth`: the reference for the view, and the estimate's error against it split three ways: variance
/// (the estimate at s samples against the same estimator converged, `AoParams::converged`), the estimator's
/// own sampling (the converged estimate against the integral over what the depth buffer holds) and hidden geometry (that integral against the
/// full scene's); with the reference's own noise beside them, and what the filter buys against the
/// converged estimate (`FilterGain`).
pub(super) fn run(args: &TruthArgs) -> Result<()> {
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
