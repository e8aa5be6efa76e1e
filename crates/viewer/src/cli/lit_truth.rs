//! `lit-truth`: the lit reference for a view (`measure::lit`) and every method's lit frame against it, with
//! the error split into what the shading's approximations cost and what no scalar AO can fix.

use std::path::PathBuf;

use anyhow::Result;
use serde_json::json;

use crate::files::output;
use crate::files::output::FileKind;
use crate::gpu::render::{FrameTargets, Present, View, ViewSpec};
use crate::measure::lit;
use crate::measure::session::{headless, params_json, Headless};

use super::args::{parse_size, show_progress, spp_range, SceneArgs};

#[derive(clap::Args, Debug)]
pub struct LitTruthArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Output file for the traced lit frame: .exr (linear RGB) or .png (sRGB, clamped at 1).
    #[arg(short, long)]
    pub out: PathBuf,
    /// Rays per pixel for each of the two lobes (diffuse, specular); the classic AO reference of the model
    /// term takes as many.
    #[arg(long, default_value_t = 64, value_parser = spp_range())]
    pub spp: u32,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    #[arg(long, default_value = "640x360", value_parser = parse_size)]
    pub size: (u32, u32),
}

pub(super) fn run(args: &LitTruthArgs) -> Result<()> {
    use crate::measure::truth as t;
    let kind = output::file_kind(&args.out)?;
    let Headless { job, mut renderer, gpu_scene, adapter } = headless(&args.scene.spec(), args.size)?;
    let (w, h) = args.size;
    let targets = FrameTargets::new(&renderer.ctx.device, w, h, job.params.guard_band_px);
    // A lit frame draws every G-buffer target the shading reads (the shading normal, the emission).
    renderer.render(&gpu_scene, &job.camera, &job.params, &ViewSpec::single(View::Lit), &targets, Present::Linear)?;
    let (samples, pixels) = lit::lit_pixels(&renderer, &targets, &job.camera, &gpu_scene)?;
    let tracer = t::TraceGeometry::of(&job.scene).tracer();
    let environment = renderer.environment().clone();
    let reference = lit::trace_lit(&tracer, &samples, &pixels, &environment, job.params.radius, args.spp, args.seed);
    let ao = t::trace(&tracer, &samples, &t::truth_params(&job.params, ao_truth::Kind::Ao, args.spp, args.seed, None), show_progress());
    let shot = lit::Shot { scene: &gpu_scene, camera: &job.camera, targets: &targets };
    let split = lit::measure(&mut renderer, shot, &job.params, (&pixels, &reference), &ao.values, &ao_core::Method::ALL)?;

    let data: Vec<f32> = reference.traced.iter().flat_map(|c| [c.x as f32, c.y as f32, c.z as f32]).collect();
    let bytes = match kind {
        FileKind::Exr => output::exr_bytes(&output::ViewImage { view: View::Lit, width: w, height: h, channels: 3, data })?,
        FileKind::Png => {
            let encode = |c: f32| {
                let c = c.clamp(0.0, 1.0);
                let s = if c <= 0.003_130_8 { 12.92 * c } else { 1.055 * c.powf(1.0 / 2.4) - 0.055 };
                (s * 255.0).round() as u8
            };
            let rgba = data.chunks_exact(3).flat_map(|c| [encode(c[0]), encode(c[1]), encode(c[2]), 255]).collect();
            output::png_bytes(&output::DisplayImage { width: w, height: h, rgba }, false, &[])?
        }
    };
    output::write_atomic(&args.out, &bytes)?;
    let methods: serde_json::Map<String, serde_json::Value> = split.methods.iter().map(|(m, e)| (m.clone(), json!(e))).collect();
    println!(
        "{}",
        json!({
            "width": w,
            "height": h,
            "adapter": adapter,
            "scene": job.scene.name,
            "environment": environment.name,
            "spp": reference.spp,
            "rays": reference.rays + ao.rays,
            "seconds": reference.seconds + ao.seconds,
            "pixels": reference.mask.iter().filter(|m| **m).count(),
            "params": params_json(&job.params),
            "error": {
                "methods": methods,
                "shading": split.shading,
                "model": split.model,
                "reference_noise_rmse": split.noise,
            },
            "output": args.out.display().to_string(),
        })
    );
    Ok(())
}
