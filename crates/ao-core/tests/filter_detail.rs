//! The reconstruction keeps fine detail: on synthetic G-buffers with one- and two-pixel grooves, a crease
//! seen from far away and a grooved plane receding to the horizon, the filtered 12-sample estimate is closer
//! to the converged (128-sample) estimate than the raw one, by the filter gain
//! `RMSE(filtered, converged) / RMSE(raw, converged)` <= 0.6, and it moves the mean by at most 0.005. The
//! paper's depth-only weight is measured on the same images, so the test shows what it guards against.
//! CPU reference only (the GPU filter is held to it by `gpu_matches_cpu`).

// Helpers outside #[test] functions unwrap too (clippy.toml allows it inside them): a panic is the report.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use ao_core::cpu::{self, synthetic, AoImage, GBuffer};
use ao_core::{AoParams, FilterEdges, Projection};

const W: u32 = 320;
const H: u32 = 180;
const GUARD: u32 = 16;

fn projection() -> Projection {
    Projection::symmetric(W, H, 60f32.to_radians()).with_guard_band(GUARD)
}

/// Grooves across a floor, spaced out with distance and sized so each is one or two pixels wide on screen
/// (a width w at distance z on a floor 2 below the eye projects to about 2 w f / z^2 pixels).
fn grooves(focal_px: f64) -> Vec<(f64, f64)> {
    (0..40)
        .map(|k| {
            let z = 2.5 * 1.06f64.powi(k);
            let px = if k % 2 == 0 { 1.0 } else { 2.0 };
            (-z, px * z * z / (2.0 * focal_px))
        })
        .collect()
}

fn scenes() -> Vec<(&'static str, GBuffer)> {
    let p = projection();
    let (gw, gh) = (W + 2 * GUARD, H + 2 * GUARD);
    let g = grooves(f64::from(p.focal_px[1]));
    vec![
        ("grooved floor", synthetic::grooved_floor(gw, gh, &p, 0.45, &g, 0.15).unwrap()),
        ("crease from far away", synthetic::inner_corner(gw, gh, &p, 12.0).unwrap()),
        ("grooved plane to the horizon", synthetic::grooved_floor(gw, gh, &p, 0.12, &g, 0.15).unwrap()),
    ]
}

struct Measured {
    gain: f64,
    mean_shift: f64,
}

fn measure(gbuffer: &GBuffer, params: &AoParams) -> Measured {
    let p = projection();
    let raw = cpu::estimate(gbuffer, &p, params).unwrap();
    let converged = cpu::estimate(gbuffer, &p, &AoParams { samples: 128, ..*params }).unwrap();
    let filtered = cpu::filter(&raw, gbuffer, &p, params);
    let geometry: Vec<bool> = (0..W * H).map(|i| gbuffer.depth[((i / W + GUARD) * (W + 2 * GUARD) + i % W + GUARD) as usize] > 0.0).collect();
    let over_geometry = |f: &dyn Fn(usize) -> f64| {
        let (sum, n) = geometry.iter().enumerate().filter(|(_, g)| **g).fold((0.0, 0.0), |(s, n), (i, _)| (s + f(i), n + 1.0));
        sum / n
    };
    let rmse = |a: &AoImage, b: &AoImage| over_geometry(&|i| (a.values[i] - b.values[i]).powi(2)).sqrt();
    let raw_error = rmse(&raw, &converged);
    assert!(raw_error > 0.01, "the raw estimate is too close to converged ({raw_error}) for the gain to mean anything");
    Measured { gain: rmse(&filtered, &converged) / raw_error, mean_shift: over_geometry(&|i| filtered.values[i] - raw.values[i]) }
}

#[test]
fn the_filter_keeps_grooves_creases_and_receding_planes() {
    let params = AoParams { guard_band_px: GUARD, ..AoParams::scaled_to(1.0) };
    let paper = AoParams { filter_edges: FilterEdges::Depth, filter_width: 11, ..params };
    let mut failures = Vec::new();
    for (name, gbuffer) in scenes() {
        let surface = measure(&gbuffer, &params);
        let depth = measure(&gbuffer, &paper);
        eprintln!("{name}: filter gain {:.3} (mean shift {:+.4}); the paper's depth weight {:.3}", surface.gain, surface.mean_shift, depth.gain);
        if surface.gain > 0.6 || surface.mean_shift.abs() > 0.005 {
            failures.push(format!("{name}: gain {:.3}, mean shift {:+.4}", surface.gain, surface.mean_shift));
        }
        // What the default filter is measured against: the paper's weight blurs this detail away.
        if depth.gain <= 1.0 {
            failures.push(format!("{name}: the depth-only filter's gain is {:.3}, so this scene tests nothing", depth.gain));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
