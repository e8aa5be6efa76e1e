//! Analytic properties of the estimator, checked on the CPU reference and on the GPU.

// Helpers outside #[test] functions unwrap too (clippy.toml allows it inside them): a panic is the report.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod support;

use ao_core::cpu::{self, synthetic};
use ao_core::gpu::AoPasses;
use ao_core::AoParams;
use support::*;

const W: u32 = 96;
const H: u32 = 64;
const G: u32 = 8;

fn params() -> AoParams {
    AoParams { guard_band_px: G, ..AoParams::default() }
}

#[test]
fn an_open_plane_stays_open_with_bias() {
    // In perspective and in an orthographic view, on the CPU and on the GPU.
    let ctx = gpu();
    let passes = ctx.as_ref().map(|c| AoPasses::new(&c.device).unwrap());
    for p in [projection(W, H, G), orthographic(W, H, G)] {
        let plane = synthetic::plane(W + 2 * G, H + 2 * G, &p).unwrap();
        assert!(plane.depth.iter().filter(|d| **d > 0.0).count() * 2 > plane.depth.len(), "the plane should fill most of the view");
        for bias in [1e-4, 1e-3] {
            for radius in [0.1, 0.5, 2.0] {
                let params = AoParams { bias, radius, ..params() };
                let mut runs = vec![("cpu", run_cpu(&plane, p, &params))];
                if let (Some(ctx), Some(passes)) = (&ctx, &passes) {
                    runs.push(("gpu", run_gpu(ctx, passes, &plane, p, &params)));
                }
                for (device, (raw, filtered)) in runs {
                    let min = raw.values.iter().chain(&filtered.values).cloned().fold(f64::INFINITY, f64::min);
                    assert!(min >= 0.999, "{device}, orthographic {}: bias {bias} radius {radius}: min A = {min}", p.orthographic);
                }
            }
        }
    }
}

#[test]
fn scaled_defaults_give_the_same_ao_at_every_scale() {
    // The inner corner at scales 1e-3, 1 and 100, with every length of the parameters scaled alike. (σ is
    // capped at 100, so at larger scales it cannot follow the radius.)
    let p = projection(W, H, G);
    let reference = {
        let g = synthetic::inner_corner(W + 2 * G, H + 2 * G, &p, 4.0).unwrap();
        run_cpu(&g, p, &AoParams { guard_band_px: G, ..AoParams::scaled_to(0.5) }).1
    };
    for scale in [1e-3f32, 100.0] {
        let mut g = synthetic::inner_corner(W + 2 * G, H + 2 * G, &p, 4.0).unwrap();
        g.depth.iter_mut().for_each(|d| *d *= scale);
        let params = AoParams { guard_band_px: G, ..AoParams::scaled_to(0.5 * scale) };
        let (_, filtered) = run_cpu(&g, p, &params);
        let (max, mean, _) = difference(&filtered, &reference);
        assert!(mean < 1e-3 && max < 0.05, "scale {scale}: max {max}, mean {mean}");
    }
}

#[test]
fn no_samples_or_no_strength_gives_exactly_one() {
    let ctx = gpu();
    let passes = ctx.as_ref().map(|c| AoPasses::new(&c.device).unwrap());
    for (name, gbuffer, projection) in scenes(W, H, G) {
        for params in [AoParams { samples: 0, ..params() }, AoParams { sigma: 0.0, ..params() }] {
            let (raw, filtered) = run_cpu(&gbuffer, projection, &params);
            assert!(raw.values.iter().chain(&filtered.values).all(|a| *a == 1.0), "{name} cpu {params:?}");
            if let (Some(ctx), Some(passes)) = (&ctx, &passes) {
                let (raw, filtered) = run_gpu(ctx, passes, &gbuffer, projection, &params);
                assert!(raw.values.iter().chain(&filtered.values).all(|a| *a == 1.0), "{name} gpu {params:?}");
            }
        }
    }
}

fn corner() -> (cpu::GBuffer, ao_core::Projection) {
    let p = projection(W, H, G);
    (synthetic::inner_corner(W + 2 * G, H + 2 * G, &p, 4.0).unwrap(), p)
}

#[test]
fn more_strength_never_lightens_any_pixel_of_the_corner() {
    let (gbuffer, p) = corner();
    let mut previous: Option<cpu::AoImage> = None;
    for sigma in [0.1, 0.5, 1.0, 2.0, 8.0] {
        let (raw, _) = run_cpu(&gbuffer, p, &AoParams { sigma, ..params() });
        if let Some(prev) = &previous {
            for (a, b) in raw.values.iter().zip(&prev.values) {
                assert!(a <= b, "sigma {sigma}: {a} > {b}");
            }
        }
        previous = Some(raw);
    }
}

/// A larger radius spreads the obscurance over more pixels. It does not darken every pixel: the estimator
/// averages `v·n / v·v` over a disk that grows with r while s stays fixed, so right at the crease the sum
/// thins out as r grows (see docs/alchemy-notes.md). What must hold is that the obscured footprint grows and
/// that pixels beyond the old radius only darken.
#[test]
fn a_larger_radius_widens_the_obscured_footprint() {
    let (gbuffer, p) = corner();
    let mut previous: Option<(usize, cpu::AoImage)> = None;
    for radius in [0.05, 0.1, 0.25, 0.5, 1.0] {
        let (raw, filtered) = run_cpu(&gbuffer, p, &AoParams { radius, max_radius_px: 4096.0, ..params() });
        let footprint = filtered.values.iter().filter(|a| **a < 0.95).count();
        if let Some((prev_footprint, prev_raw)) = &previous {
            assert!(footprint > *prev_footprint, "radius {radius}: footprint {footprint} <= {prev_footprint}");
            for (a, b) in raw.values.iter().zip(&prev_raw.values) {
                assert!(*b < 1.0 || a <= b, "radius {radius}: an open pixel got lighter");
            }
        }
        previous = Some((footprint, raw));
    }
}

#[test]
fn the_inner_corner_is_darker_than_the_open_floor() {
    let (gbuffer, p) = corner();
    let params = params();
    let (_, filtered) = run_cpu(&gbuffer, p, &params);
    // Find the crease: per column, the last wall pixel above the first floor pixel. Wall and floor are told
    // apart by their normals.
    let is_floor = |x: u32, y: u32| gbuffer.normal[((y + G) * gbuffer.width + x + G) as usize][1] > 0.6;
    let x = W / 2;
    let crease = (0..H).find(|&y| is_floor(x, y)).expect("floor visible");
    let at_corner = filtered.get(x, crease);
    let open_floor = filtered.get(x, H - 1);
    assert!(at_corner + 0.2 < open_floor, "corner {at_corner} vs open floor {open_floor}");
}

/// Half resolution at a silhouette: an open panel (depth 0.3, facing the camera, nearer than anything behind it) covers the left half of the
/// view in front of the floor-wall crease. Full resolution leaves the panel open (A > 0.99) to its edge. The
/// upsample, which weighs half texels by depth and normal, keeps it so; a plain bilinear upsample of
/// the same half-size image would darken the panel's edge with the crease behind it (a halo).
#[test]
fn half_resolution_keeps_silhouettes_without_halos() {
    let p = projection(W, H, G);
    let (gw, gh) = (W + 2 * G, H + 2 * G);
    let mut g = synthetic::inner_corner(gw, gh, &p, 4.0).unwrap();
    let edge = gw / 2;
    for y in 0..gh {
        for x in 0..edge {
            let i = (y * gw + x) as usize;
            g.depth[i] = 0.3;
            g.normal[i] = [0.0, 0.0, 1.0];
        }
    }
    let params = AoParams { radius: 1.5, ..params() };
    let (_, full) = run_cpu(&g, p, &params);
    let (_, half) = run_cpu(&g, p, &AoParams { half_resolution: true, ..params });
    // The half-size image the upsample started from, and a bilinear upsample of it that ignores depth.
    let hg = cpu::half_gbuffer(&g, G).unwrap();
    let hp = cpu::half_projection(&p, G);
    let hparams = cpu::half_params(&params);
    let small = cpu::filter(&cpu::estimate(&hg, &hp, &hparams).unwrap(), &hg, &hp, &hparams);
    let bilinear = |x: u32, y: u32| {
        let (bx, by, fx, fy) = (x / 2, y / 2, f64::from(x % 2) * 0.5, f64::from(y % 2) * 0.5);
        let at = |dx: u32, dy: u32| small.get((bx + dx).min(small.width - 1), (by + dy).min(small.height - 1));
        (1.0 - fy) * ((1.0 - fx) * at(0, 0) + fx * at(1, 0)) + fy * ((1.0 - fx) * at(0, 1) + fx * at(1, 1))
    };
    let out_edge = edge - G;
    let (mut worst_up, mut worst_bilinear) = (0.0f64, 0.0f64);
    for y in 0..H {
        for x in out_edge - 3..out_edge {
            assert!(full.get(x, y) > 0.99, "the open panel at ({x}, {y}) is not open at full resolution: {}", full.get(x, y));
            worst_up = worst_up.max((half.get(x, y) - full.get(x, y)).abs());
            worst_bilinear = worst_bilinear.max((bilinear(x, y) - full.get(x, y)).abs());
        }
    }
    assert!(worst_up < 0.01, "the upsample darkened the panel's edge by {worst_up}");
    assert!(worst_bilinear > 0.05, "a plain bilinear upsample should show the halo the test guards against ({worst_bilinear})");
    // Across the whole view the half-size AO stays close to the full-size one.
    let (_, mean, _) = difference(&half, &full);
    assert!(mean < 0.05, "mean difference from full resolution {mean}");
}
