//! A tuning frame that changes only the strength σ or the contrast k shapes the sums an earlier estimate
//! (of any method) kept (`AoPasses::record_reshape`) instead of sampling again: the raw AO it makes must be the estimate's
//! for the new σ and k, bit for bit, and it must refuse what it cannot make.

// Helpers outside #[test] functions unwrap too (clippy.toml allows it inside them): a panic is the report.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod support;

use ao_core::cpu::GBuffer;
use ao_core::gpu::{read_texture_f32, reshapes, AoPasses, AoTargets, EstimateHints, GpuContext, GpuGBuffer, GpuTimer, Recorder};
use ao_core::{AoError, AoParams, Method, Projection, Temporal};
use support::{gpu, scenes};

const W: u32 = 80;
const H: u32 = 56;

/// The raw AO of an estimate for `params`; with `then`, the estimate keeps its sums and is then shaped
/// again for `then`.
fn raw(ctx: &GpuContext, passes: &AoPasses, gbuffer: &GBuffer, projection: Projection, params: &AoParams, then: Option<&AoParams>) -> Vec<f32> {
    let uploaded = GpuGBuffer::upload(&ctx.device, &ctx.queue, gbuffer);
    let targets = AoTargets::new(&ctx.device, W, H);
    let mut timer = GpuTimer::new(&ctx.device, &ctx.queue, false, 0);
    let inputs = uploaded.inputs(projection);
    let mut encoder = ctx.device.create_command_encoder(&Default::default());
    let mut rec = Recorder { device: &ctx.device, queue: &ctx.queue, encoder: &mut encoder, timer: &mut timer };
    passes.record_estimate_with(&mut rec, &inputs, &targets, params, EstimateHints { keep_sums: then.is_some(), ..Default::default() }).unwrap();
    ctx.queue.submit([encoder.finish()]);
    if let Some(next) = then {
        let mut encoder = ctx.device.create_command_encoder(&Default::default());
        let mut rec = Recorder { device: &ctx.device, queue: &ctx.queue, encoder: &mut encoder, timer: &mut timer };
        passes.record_reshape(&mut rec, &inputs, &targets, params, next).unwrap();
        ctx.queue.submit([encoder.finish()]);
    }
    read_texture_f32(&ctx.device, &ctx.queue, targets.raw()).unwrap()
}

fn settings() -> Vec<(&'static str, AoParams)> {
    let base = AoParams { radius: 1.2, sigma: 0.7, contrast: 1.0, guard_band_px: 6, ..AoParams::default() };
    assert!(base.border_renormalize, "the settings below take renormalised borders as the default");
    let paper = AoParams { border_renormalize: false, ..base };
    vec![
        ("defaults (borders renormalised)", base),
        ("no guard band", AoParams { guard_band_px: 0, ..base }),
        ("shader LOD", AoParams { lod: true, ..base }),
        ("64 samples (the points as literals)", AoParams { samples: 64, ..base }),
        ("100 samples (the points from the buffer)", AoParams { samples: 100, ..base }),
        ("depth mips", AoParams { depth_mips: true, radius: 4.0, ..base }),
        ("the paper's form: borders not renormalised", paper),
        ("not renormalised, shader LOD", AoParams { lod: true, ..paper }),
        ("not renormalised, 64 samples", AoParams { samples: 64, ..paper }),
        ("volumetric obscurance", AoParams { method: Method::Vo, ..base }),
        ("HBAO", AoParams { method: Method::Hbao, ..base }),
        ("GTAO", AoParams { method: Method::Gtao, ..base }),
        ("GTAO, no guard band", AoParams { method: Method::Gtao, guard_band_px: 0, ..base }),
        ("VO, not renormalised", AoParams { method: Method::Vo, ..paper }),
        ("HBAO, not renormalised", AoParams { method: Method::Hbao, ..paper }),
    ]
}

#[test]
fn a_reshaped_estimate_is_the_estimate_for_the_new_strength_and_contrast() {
    let Some(ctx) = gpu() else { return };
    let passes = AoPasses::new(&ctx.device).unwrap();
    let mut failures = Vec::new();
    for (label, params) in settings() {
        let next = AoParams { sigma: params.sigma * 2.3, contrast: 0.6, ..params };
        assert!(reshapes(&params, &next), "{label}: a change of sigma and k alone must reshape");
        for (name, gbuffer, projection) in scenes(W, H, params.guard_band_px) {
            let reshaped = raw(&ctx, &passes, &gbuffer, projection, &params, Some(&next));
            let estimated = raw(&ctx, &passes, &gbuffer, projection, &next, None);
            let before = raw(&ctx, &passes, &gbuffer, projection, &params, None);
            let differ = reshaped.iter().zip(&estimated).filter(|(a, b)| a.to_bits() != b.to_bits()).count();
            if differ > 0 {
                failures.push(format!("{name} [{label}]: {differ} of {} texels differ from the estimate", reshaped.len()));
            }
            // The new σ and k change the AO wherever anything is obscured: the reshape did something.
            let obscured = before.iter().filter(|a| **a < 0.99).count();
            let changed = before.iter().zip(&reshaped).filter(|(a, b)| (*a - *b).abs() > 1e-4).count();
            if obscured > 0 && changed == 0 {
                failures.push(format!("{name} [{label}]: {obscured} obscured texels, none changed by the new sigma and k"));
            }
        }
    }
    assert!(failures.is_empty(), "reshaped estimates differ:\n{}", failures.join("\n"));
}

#[test]
fn only_a_change_of_strength_or_contrast_reshapes() {
    let base = AoParams::default();
    assert!(reshapes(&base, &AoParams { sigma: base.sigma * 3.0, ..base }));
    assert!(reshapes(&base, &AoParams { contrast: 2.0, ..base }));
    // The filter's own parameters do not reach the estimate.
    assert!(reshapes(&base, &AoParams { filter_width: 13, contrast: 2.0, ..base }));
    for (what, other) in [
        ("the radius", AoParams { radius: base.radius * 1.5, ..base }),
        ("the bias", AoParams { bias: base.bias + 0.01, ..base }),
        ("the sample count", AoParams { samples: base.samples + 1, ..base }),
        ("another method", AoParams { method: Method::Gtao, ..base }),
        ("half resolution", AoParams { half_resolution: true, ..base }),
        ("accumulation", AoParams { temporal: Temporal::Accumulate, ..base }),
        ("s = 0", AoParams { samples: 0, ..base }),
    ] {
        assert!(!reshapes(&base, &other), "{what} changes the sums, so it must not reshape");
    }
}

#[test]
fn a_reshape_that_cannot_be_made_is_refused() {
    let Some(ctx) = gpu() else { return };
    let passes = AoPasses::new(&ctx.device).unwrap();
    let (_, gbuffer, projection) = scenes(W, H, 0).swap_remove(1);
    let uploaded = GpuGBuffer::upload(&ctx.device, &ctx.queue, &gbuffer);
    let targets = AoTargets::new(&ctx.device, W, H);
    let mut timer = GpuTimer::new(&ctx.device, &ctx.queue, false, 0);
    let mut encoder = ctx.device.create_command_encoder(&Default::default());
    let mut rec = Recorder { device: &ctx.device, queue: &ctx.queue, encoder: &mut encoder, timer: &mut timer };
    let kept = AoParams { guard_band_px: 0, ..AoParams::default() };
    let err = passes.record_reshape(&mut rec, &uploaded.inputs(projection), &targets, &kept, &AoParams { radius: 2.0, ..kept }).unwrap_err();
    assert!(matches!(err, AoError::Unsupported(_)), "{err}");
    assert!(err.to_string().contains("sigma and contrast"), "{err}");
    // Targets no estimate kept its sums in.
    let err = passes.record_reshape(&mut rec, &uploaded.inputs(projection), &targets, &kept, &AoParams { contrast: 2.0, ..kept }).unwrap_err();
    assert!(matches!(err, AoError::Unsupported(_)) && err.to_string().contains("keep_sums"), "{err}");
    let small = AoTargets::new(&ctx.device, W / 2, H);
    let err = passes.record_reshape(&mut rec, &uploaded.inputs(projection), &small, &kept, &AoParams { contrast: 2.0, ..kept }).unwrap_err();
    assert!(matches!(err, AoError::Size(_)), "{err}");
}
