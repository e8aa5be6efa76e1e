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

/// A floor (y = 0, normal +y) meeting a wall (z = 0, facing +z) seen by a perspective camera at `eye` looking
/// at `target` (world coordinates, y up): the G-buffer, and the world-to-view map.
fn crease_from(p: &Projection, w: u32, h: u32, eye: [f64; 3], target: [f64; 3]) -> (GBuffer, impl Fn([f64; 3]) -> [f64; 3]) {
    let norm = |v: [f64; 3]| {
        let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        v.map(|c| c / l)
    };
    let cross = |a: [f64; 3], b: [f64; 3]| [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let f = norm([target[0] - eye[0], target[1] - eye[1], target[2] - eye[2]]);
    let right = norm(cross(f, [0.0, 1.0, 0.0]));
    let up = cross(right, f);
    let to_view = move |n: [f64; 3]| [dot(n, right), dot(n, up), -dot(n, f)];
    let gbuffer = synthetic::raycast(w, h, p, |d| {
        // The view-space direction (z = -1) in the world; its parameter is the linear depth.
        let wd: [f64; 3] = std::array::from_fn(|k| d[0] * right[k] + d[1] * up[k] + f[k]);
        let at = |t: f64| -> [f64; 3] { std::array::from_fn(|k| eye[k] + t * wd[k]) };
        let floor = (wd[1] < 0.0).then(|| -eye[1] / wd[1]).filter(|t| at(*t)[2] >= 0.0).map(|t| (t, to_view([0.0, 1.0, 0.0])));
        let wall = (wd[2] < 0.0).then(|| -eye[2] / wd[2]).filter(|t| at(*t)[1] >= 0.0).map(|t| (t, to_view([0.0, 0.0, 1.0])));
        match (floor, wall) {
            (Some(a), Some(b)) => Some(if a.0 <= b.0 { a } else { b }),
            (a, b) => a.or(b),
        }
    })
    .unwrap();
    let to_view_point = move |x: [f64; 3]| to_view([x[0] - eye[0], x[1] - eye[1], x[2] - eye[2]]);
    (gbuffer, to_view_point)
}

#[test]
fn hbao_at_a_crease_point_does_not_change_with_where_it_sits_in_the_frame() {
    // A floor point 0.1 from the wall's foot, seen from an orbit at 35 degrees elevation, and shown off the
    // axis: the camera aims 1.6 to the side of it, so it sits about 22 degrees from the view axis, left or
    // right. Its true AO does not depend on the view; a converged march (16 directions of 32 steps) should
    // not either, beyond what the pixel's footprint moves.
    let (w, h, guard) = (320u32, 180u32, 48u32);
    let p = projection(w, h, guard);
    let point = [0.0, 0.0, 0.1];
    let params = AoParams { method: Method::Hbao, samples: 512, hbao_directions: 16, filter_width: 1, guard_band_px: guard, ..AoParams::scaled_to(1.0) };
    let mut values = Vec::new();
    for azimuth_deg in [-45.0f64, -20.0, 0.0, 20.0, 45.0] {
        for side in [-1.6, 1.6] {
            let (el, az) = (35f64.to_radians(), azimuth_deg.to_radians());
            let eye = [4.0 * el.cos() * az.sin(), 4.0 * el.sin(), 0.1 + 4.0 * el.cos() * az.cos()];
            // Aim beside the point, along the horizontal perpendicular to the line of sight.
            let target = [point[0] + side * az.cos(), point[1], point[2] - side * az.sin()];
            let (gbuffer, to_view) = crease_from(&p, w + 2 * guard, h + 2 * guard, eye, target);
            let [px, py] = p.project(to_view(point));
            let (x, y) = (px.floor() as u32 - guard, py.floor() as u32 - guard);
            let raw = ao_core::cpu::estimate(&gbuffer, &p, &params).unwrap();
            values.push((azimuth_deg, side, raw.get(x, y)));
        }
    }
    let lo = values.iter().map(|v| v.2).fold(f64::INFINITY, f64::min);
    let hi = values.iter().map(|v| v.2).fold(f64::NEG_INFINITY, f64::max);
    eprintln!("HBAO at the crease point across the orbit: {lo:.4} to {hi:.4} ({values:?})");
    assert!(hi - lo < 0.02, "HBAO at a fixed crease point spreads by {:.4} across the orbit: {values:?}", hi - lo);
}
