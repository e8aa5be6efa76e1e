//! The GPU passes against the f64 CPU reference on synthetic G-buffers, over a matrix of parameters.
//! Tolerances (max |diff| <= 2e-3, mean <= 2e-4, raw and filtered) were set on Mesa lavapipe.

// Helpers outside #[test] functions unwrap too (clippy.toml allows it inside them): a panic is the report.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod support;

use ao_core::gpu::AoPasses;
use ao_core::{AoParams, DepthPrecision, FilterEdges, Method};
use support::*;

fn matrix() -> Vec<(String, AoParams)> {
    let base = AoParams { guard_band_px: 8, ..AoParams::default() };
    let mut cases = vec![("defaults".to_string(), base)];
    for samples in [1, 4, 12, 31] {
        cases.push((format!("samples={samples}"), AoParams { samples, ..base }));
    }
    for radius in [0.05, 0.25, 1.0, 3.0] {
        cases.push((format!("radius={radius}"), AoParams { radius, ..base }));
    }
    for (sigma, contrast) in [(0.3, 1.0), (2.0, 0.5), (1.0, 3.0)] {
        cases.push((format!("sigma={sigma},contrast={contrast}"), AoParams { sigma, contrast, ..base }));
    }
    cases.push(("bias=0.01".into(), AoParams { bias: 0.01, ..base }));
    cases.push(("bias=0".into(), AoParams { bias: 0.0, ..base }));
    cases.push(("epsilon=0.01".into(), AoParams { epsilon: 0.01, ..base }));
    cases.push(("filter_width=1".into(), AoParams { filter_width: 1, ..base }));
    cases.push(("filter_width=31".into(), AoParams { filter_width: 31, ..base }));
    cases.push(("edges=depth".into(), AoParams { filter_edges: FilterEdges::Depth, ..base }));
    cases.push(("edges=depth,sharpness=0".into(), AoParams { filter_edges: FilterEdges::Depth, filter_depth_sharpness: 0.0, ..base }));
    cases.push(("edges=depth,width=13".into(), AoParams { filter_edges: FilterEdges::Depth, filter_width: 13, ..base }));
    cases.push(("plane_sharpness=0".into(), AoParams { filter_plane_sharpness: 0.0, ..base }));
    cases.push(("plane_sharpness=20".into(), AoParams { filter_plane_sharpness: 20.0, ..base }));
    cases.push(("normal_sharpness=0".into(), AoParams { filter_normal_sharpness: 0.0, ..base }));
    cases.push(("normal_sharpness=200".into(), AoParams { filter_normal_sharpness: 200.0, ..base }));
    cases.push(("reach=0".into(), AoParams { filter_reach: 0.0, ..base }));
    cases.push(("reach=0.05".into(), AoParams { filter_reach: 0.05, ..base }));
    cases.push(("max_radius_px=4".into(), AoParams { max_radius_px: 4.0, ..base }));
    cases.push(("lod".into(), AoParams { lod: true, lod_band_distance: 2.0, ..base }));
    cases.push(("depth16".into(), AoParams { depth_precision: DepthPrecision::F16, ..base }));
    cases.push(("guard0".into(), AoParams { guard_band_px: 0, ..base }));
    cases.push(("guard0,no renormalize".into(), AoParams { guard_band_px: 0, border_renormalize: false, ..base }));
    cases.push(("no renormalize".into(), AoParams { border_renormalize: false, ..base }));
    for radius in [0.5, 3.0, 20.0] {
        cases.push((format!("depth_mips,radius={radius}"), AoParams { depth_mips: true, radius, max_radius_px: 4096.0, ..base }));
    }
    cases.push(("depth_mips,depth16".into(), AoParams { depth_mips: true, radius: 3.0, depth_precision: DepthPrecision::F16, ..base }));
    cases.push(("half_resolution".into(), AoParams { half_resolution: true, ..base }));
    cases.push(("half_resolution,radius=3".into(), AoParams { half_resolution: true, radius: 3.0, ..base }));
    cases.push(("half_resolution,guard0,width=1".into(), AoParams { half_resolution: true, guard_band_px: 0, filter_width: 1, ..base }));
    cases.push(("half_resolution,guard=7".into(), AoParams { half_resolution: true, guard_band_px: 7, ..base }));
    cases.push(("depth_mips,guard0".into(), AoParams { depth_mips: true, radius: 3.0, guard_band_px: 0, ..base }));
    for method in Method::ALL.into_iter().filter(|m| *m != Method::Alchemy) {
        let m = AoParams { method, ..base };
        cases.push((format!("{method}"), m));
        for samples in [1, 7, 32] {
            cases.push((format!("{method},samples={samples}"), AoParams { samples, ..m }));
        }
        cases.push((format!("{method},radius=3"), AoParams { radius: 3.0, ..m }));
        cases.push((format!("{method},radius=0.05"), AoParams { radius: 0.05, ..m }));
        cases.push((format!("{method},contrast=2.5"), AoParams { contrast: 2.5, ..m }));
        cases.push((format!("{method},directions=7,slices=5,samples=40"), AoParams { hbao_directions: 7, gtao_slices: 5, samples: 40, ..m }));
        cases.push((format!("{method},bias=0.01,angle_bias=0"), AoParams { bias: 0.01, hbao_angle_bias: 0.0, ..m }));
        cases.push((format!("{method},depth16"), AoParams { depth_precision: DepthPrecision::F16, ..m }));
        cases.push((format!("{method},guard0,no renormalize"), AoParams { guard_band_px: 0, border_renormalize: false, ..m }));
        cases.push((format!("{method},guard0"), AoParams { guard_band_px: 0, ..m }));
        cases.push((format!("{method},depth_mips"), AoParams { depth_mips: true, radius: 3.0, max_radius_px: 4096.0, ..m }));
        cases.push((format!("{method},half_resolution"), AoParams { half_resolution: true, ..m }));
        cases.push((format!("{method},lod (ignored)"), AoParams { lod: true, lod_band_distance: 2.0, ..m }));
    }
    cases
}

#[test]
fn gpu_matches_cpu_reference_on_synthetic_gbuffers() {
    let Some(ctx) = gpu() else { return };
    let passes = AoPasses::new(&ctx.device).unwrap();
    let (w, h) = (96, 64);
    let mut failures = Vec::new();
    let mut worst = (0.0f64, String::new());
    for (label, params) in matrix() {
        for (name, gbuffer, projection) in scenes(w, h, params.guard_band_px) {
            let (gpu_raw, gpu_filtered) = run_gpu(&ctx, &passes, &gbuffer, projection, &params);
            let (cpu_raw, cpu_filtered) = run_cpu(&gbuffer, projection, &params);
            for (which, g, c) in [("raw", &gpu_raw, &cpu_raw), ("filtered", &gpu_filtered, &cpu_filtered)] {
                let (max, mean, at) = difference(g, c);
                if max > worst.0 {
                    worst = (max, format!("{name} {label} {which}"));
                }
                if max > 2e-3 || mean > 2e-4 {
                    failures.push(format!(
                        "{name} [{label}] {which}: max {max:.2e} at ({}, {}) gpu {} cpu {}, mean {mean:.2e}",
                        at as u32 % w,
                        at as u32 / w,
                        g.values[at],
                        c.values[at]
                    ));
                }
            }
        }
    }
    eprintln!("worst max |gpu - cpu|: {:.2e} ({})", worst.0, worst.1);
    assert!(failures.is_empty(), "GPU and CPU differ:\n{}", failures.join("\n"));
}

#[test]
fn the_reference_is_not_trivially_open() {
    // Guards the comparison above: on the corner and the sphere the estimate must actually darken pixels,
    // or matching would prove nothing.
    for method in Method::ALL {
        let params = AoParams { guard_band_px: 8, method, ..AoParams::default() };
        for (name, gbuffer, projection) in scenes(96, 64, 8) {
            let (raw, _) = run_cpu(&gbuffer, projection, &params);
            let dark = raw.values.iter().filter(|a| **a < 0.8).count();
            let min = raw.values.iter().copied().fold(1.0, f64::min);
            if name.starts_with("inner_corner") || name.starts_with("sphere_on_plane") {
                assert!(dark > 10, "{method} on {name}: only {dark} pixels below 0.8");
            } else if !name.starts_with("plane") {
                // The height field's bumps and the 1-3 px grooves are shallow: every method must see them,
                // VO least (its lines through the grooves hold little volume).
                assert!(min < 0.95, "{method} on {name}: nothing below 0.95 (darkest {min})");
            }
        }
    }
}

#[test]
fn the_depth_pyramid_is_the_cpu_one() {
    let Some(ctx) = gpu() else { return };
    let passes = AoPasses::new(&ctx.device).unwrap();
    let params = AoParams { guard_band_px: 8, depth_mips: true, radius: 3.0, ..AoParams::default() };
    for (name, gbuffer, projection) in scenes(96, 64, 8) {
        run_gpu(&ctx, &passes, &gbuffer, projection, &params);
        let gpu_levels = passes.read_depth_pyramid(&ctx.device, &ctx.queue).unwrap();
        let cpu_levels = ao_core::cpu::depth_pyramid(&gbuffer);
        assert_eq!(gpu_levels.len(), cpu_levels.len(), "{name}");
        assert_eq!(cpu_levels.len(), 5, "{name}: a 112 x 80 buffer has five levels above full resolution");
        for (m, (g, c)) in gpu_levels.iter().zip(&cpu_levels).enumerate() {
            assert_eq!((g.0, g.1), (c.0, c.1), "{name} level {}", m + 1);
            assert_eq!(g.2, c.2, "{name} level {}: the texels differ", m + 1);
        }
    }
}
