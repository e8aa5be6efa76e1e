//! What every estimator must satisfy, whatever its definition: an open plane is unoccluded, no samples or a
//! vanishing radius give 1, and more occluder never lightens. On the CPU reference and on the GPU.

// Helpers outside #[test] functions unwrap too (clippy.toml allows it inside them): a panic is the report.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod support;

use ao_core::cpu::{synthetic, AoImage, GBuffer};
use ao_core::gpu::{AoPasses, GpuContext};
use ao_core::{AoParams, Method, Projection};
use support::*;

const W: u32 = 96;
const H: u32 = 64;
const G: u32 = 8;

/// (device, raw, filtered) from the CPU and, where there is an adapter, the GPU.
fn runs(gpu: &Option<(GpuContext, AoPasses)>, gbuffer: &GBuffer, p: Projection, params: &AoParams) -> Vec<(&'static str, AoImage, AoImage)> {
    let (raw, filtered) = run_cpu(gbuffer, p, params);
    let mut out = vec![("cpu", raw, filtered)];
    if let Some((ctx, passes)) = gpu {
        let (raw, filtered) = run_gpu(ctx, passes, gbuffer, p, params);
        out.push(("gpu", raw, filtered));
    }
    out
}

fn device() -> Option<(GpuContext, AoPasses)> {
    gpu().map(|ctx| {
        let passes = AoPasses::new(&ctx.device).unwrap();
        (ctx, passes)
    })
}

#[test]
fn every_method_leaves_an_open_plane_open() {
    let gpu = device();
    for p in [projection(W, H, G), orthographic(W, H, G)] {
        let plane = synthetic::plane(W + 2 * G, H + 2 * G, &p).unwrap();
        for method in Method::ALL {
            for (radius, samples) in [(0.1, 4), (0.5, 12), (2.0, 48)] {
                let params = AoParams { method, radius, samples, guard_band_px: G, ..AoParams::default() };
                for (device, raw, filtered) in runs(&gpu, &plane, p, &params) {
                    let min = raw.values.iter().chain(&filtered.values).copied().fold(f64::INFINITY, f64::min);
                    assert!(min >= 0.999, "{method} {device}, orthographic {}: r {radius}, s {samples}: min A = {min}", p.orthographic);
                }
            }
        }
    }
}

#[test]
fn no_samples_or_a_vanishing_radius_gives_one() {
    let gpu = device();
    for (name, gbuffer, p) in scenes(W, H, G) {
        for method in Method::ALL {
            let base = AoParams { method, guard_band_px: G, ..AoParams::default() };
            for (params, exact) in [(AoParams { samples: 0, ..base }, true), (AoParams { radius: 1e-5, ..base }, false)] {
                for (device, raw, filtered) in runs(&gpu, &gbuffer, p, &params) {
                    let min = raw.values.iter().chain(&filtered.values).copied().fold(f64::INFINITY, f64::min);
                    let what = if exact { "s = 0" } else { "r = 1e-5" };
                    assert!(if exact { min == 1.0 } else { min >= 0.999 }, "{method} {device} on {name}, {what}: min A = {min}");
                }
            }
        }
    }
}

/// A floor (y = -1, seen from 1 above) with a wall facing the camera's side at x = 0.4, `height` tall.
fn floor_and_wall(p: &Projection, height: f64) -> GBuffer {
    synthetic::raycast(W + 2 * G, H + 2 * G, p, |dir| {
        let floor = synthetic::plane_hit(dir, [0.0, 1.0, 0.0], -1.0).map(|t| (t, [0.0, 1.0, 0.0]));
        let wall = synthetic::plane_hit(dir, [1.0, 0.0, 0.0], 0.4).filter(|t| dir[1] * t <= -1.0 + height).map(|t| (t, [-1.0, 0.0, 0.0]));
        match (floor, wall) {
            (Some(f), Some(w)) => Some(if w.0 < f.0 { w } else { f }),
            (f, w) => f.or(w),
        }
    })
    .unwrap()
}

#[test]
fn a_taller_wall_darkens_the_floor_beside_it() {
    let gpu = device();
    let p = projection(W, H, G);
    let walls: Vec<GBuffer> = [0.05, 0.15, 0.4, 1.0].iter().map(|h| floor_and_wall(&p, *h)).collect();
    // Floor pixels within 0.4 of the wall's foot, 2 to 4 in front of the camera: floor in every variant.
    let near_wall: Vec<usize> = (0..W * H)
        .filter(|i| {
            let (x, y) = (i % W + G, i / W + G);
            let q = (y * (W + 2 * G) + x) as usize;
            let d = f64::from(walls[3].depth[q]);
            let point = p.unproject([f64::from(x) + 0.5, f64::from(y) + 0.5], d);
            walls.iter().all(|g| g.normal[q][1] > 0.9) && point[0] > 0.0 && point[0] < 0.4 && (2.0..4.0).contains(&d)
        })
        .map(|i| i as usize)
        .collect();
    assert!(near_wall.len() > 100, "only {} floor pixels beside the wall", near_wall.len());
    for method in Method::ALL {
        let params = AoParams { method, samples: 32, guard_band_px: G, ..AoParams::default() };
        let mut previous: Option<Vec<f64>> = None;
        for (k, wall) in walls.iter().enumerate() {
            let means: Vec<f64> = runs(&gpu, wall, p, &params)
                .iter()
                .map(|(_, _, filtered)| near_wall.iter().map(|i| filtered.values[*i]).sum::<f64>() / near_wall.len() as f64)
                .collect();
            if let Some(prev) = &previous {
                for (device, (now, before)) in ["cpu", "gpu"].iter().zip(means.iter().zip(prev)) {
                    assert!(now < before, "{method} {device}: wall {k} is taller but the floor beside it is not darker ({now:.4} vs {before:.4})");
                }
            }
            previous = Some(means);
        }
        let darkest = previous.unwrap()[0];
        eprintln!("{method}: mean A beside the tallest wall {darkest:.3}");
        assert!(darkest < 0.95, "{method}: the tallest wall barely darkens the floor beside it ({darkest:.3})");
    }
}
