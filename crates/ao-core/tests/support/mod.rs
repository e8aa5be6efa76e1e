//! Helpers shared by the integration tests.
#![allow(dead_code)]

use ao_core::cpu::{self, AoImage, GBuffer};
use ao_core::gpu::{read_texture_f32, AoPasses, AoTargets, GpuContext, GpuGBuffer, GpuTimer, Recorder};
use ao_core::{AoParams, Projection};

/// The adapter for GPU tests (see `GpuContext::for_tests`).
pub fn gpu() -> Option<GpuContext> {
    GpuContext::for_tests()
}

/// The G-buffer size, guard band included, for an AO image of `w` x `h`.
pub fn projection(w: u32, h: u32, guard: u32) -> Projection {
    Projection::symmetric(w, h, 60f32.to_radians()).with_guard_band(guard)
}

/// An orthographic view of the same size, 2 scene units tall (the synthetic scenes sit in front of the plane
/// z = 0 that its rays start from).
pub fn orthographic(w: u32, h: u32, guard: u32) -> Projection {
    Projection::orthographic(w, h, 2.0).with_guard_band(guard)
}

/// Runs both GPU passes; returns (raw, filtered) as f64 images.
pub fn run_gpu(ctx: &GpuContext, passes: &AoPasses, gbuffer: &GBuffer, projection: Projection, params: &AoParams) -> (AoImage, AoImage) {
    let [w, h] = gbuffer.out_size(params.guard_band_px).unwrap();
    let uploaded = GpuGBuffer::upload(&ctx.device, &ctx.queue, gbuffer);
    let targets = AoTargets::new(&ctx.device, w, h);
    let mut timer = GpuTimer::new(&ctx.device, &ctx.queue, false, 0);
    let mut encoder = ctx.device.create_command_encoder(&Default::default());
    let mut rec = Recorder { device: &ctx.device, queue: &ctx.queue, encoder: &mut encoder, timer: &mut timer };
    passes.record(&mut rec, &uploaded.inputs(projection), &targets, params, true).unwrap();
    ctx.queue.submit([encoder.finish()]);
    let read = |t| {
        let values = read_texture_f32(&ctx.device, &ctx.queue, t).unwrap().into_iter().map(f64::from).collect();
        AoImage { width: w, height: h, values }
    };
    (read(targets.raw()), read(targets.filtered(params)))
}

/// Runs the CPU reference; returns (raw, filtered).
pub fn run_cpu(gbuffer: &GBuffer, projection: Projection, params: &AoParams) -> (AoImage, AoImage) {
    cpu::estimate_and_filter(gbuffer, &projection, params).unwrap()
}

/// (max |a - b|, mean |a - b|, index of the max).
pub fn difference(a: &AoImage, b: &AoImage) -> (f64, f64, usize) {
    assert_eq!((a.width, a.height), (b.width, b.height));
    let mut max = 0.0f64;
    let mut at = 0;
    let mut sum = 0.0;
    for (i, (x, y)) in a.values.iter().zip(&b.values).enumerate() {
        let d = (x - y).abs();
        assert!(d.is_finite(), "non-finite value at {i}: {x} vs {y}");
        if d > max {
            max = d;
            at = i;
        }
        sum += d;
    }
    (max, sum / a.values.len() as f64, at)
}

/// The named synthetic G-buffers of the ao-core tests, each `w` x `h` plus the guard band.
pub fn scenes(w: u32, h: u32, guard: u32) -> Vec<(&'static str, GBuffer, Projection)> {
    let p = projection(w, h, guard);
    let o = orthographic(w, h, guard);
    let (gw, gh) = (w + 2 * guard, h + 2 * guard);
    // One- to three-pixel grooves across the floor.
    let grooves: Vec<(f64, f64)> = (0..12).map(|k| (-2.5 - 0.8 * f64::from(k), 0.02 + 0.02 * f64::from(k % 3))).collect();
    vec![
        ("plane", cpu::synthetic::plane(gw, gh, &p).unwrap(), p),
        ("inner_corner", cpu::synthetic::inner_corner(gw, gh, &p, 4.0).unwrap(), p),
        ("sphere_on_plane", cpu::synthetic::sphere_on_plane(gw, gh, &p).unwrap(), p),
        ("height_field", cpu::synthetic::height_field(gw, gh, &p).unwrap(), p),
        ("grooved_floor", cpu::synthetic::grooved_floor(gw, gh, &p, 0.45, &grooves, 0.15).unwrap(), p),
        ("plane (orthographic)", cpu::synthetic::plane(gw, gh, &o).unwrap(), o),
        ("inner_corner (orthographic)", cpu::synthetic::inner_corner(gw, gh, &o, 4.0).unwrap(), o),
        ("sphere_on_plane (orthographic)", cpu::synthetic::sphere_on_plane(gw, gh, &o).unwrap(), o),
    ]
}
