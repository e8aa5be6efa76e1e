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

/// A corridor 2 wide and 2.2 high, with ribs across its walls every 0.7, seen by a perspective camera at its
/// middle, turned by `yaw_rad` towards the right-hand wall. The left wall then still faces the eye, but its
/// view-space normal points away from the view axis (n.z < 0), which a normal stored without its sign
/// loses. Each pixel is labelled with the wall it shows: -1 left, 1 right, 0 anything else.
fn corridor(p: &Projection, yaw_rad: f64) -> (GBuffer, Vec<i8>) {
    let (gw, gh) = (W + 2 * GUARD, H + 2 * GUARD);
    let (s, c) = yaw_rad.sin_cos();
    // View to world: a turn about y by -yaw (the view's -z turns towards +x).
    let to_world = move |v: [f64; 3]| [v[0] * c - v[2] * s, v[1], v[0] * s + v[2] * c];
    let to_view = move |w: [f64; 3]| [w[0] * c + w[2] * s, w[1], -w[0] * s + w[2] * c];
    let half_width = 1.0;
    let (floor_y, ceiling_y) = (-1.0, 1.2);
    // Ribs: slabs 0.1 deep standing out of each wall, RIB_LENGTH long every RIB_PITCH along the corridor.
    const RIB_PITCH: f64 = 0.7;
    const RIB_LENGTH: f64 = 0.15;
    let rib = |z: f64| z.rem_euclid(RIB_PITCH) < RIB_LENGTH;
    let hit = |dir: [f64; 3]| -> Option<(f64, [f64; 3], i8)> {
        let w = to_world(dir);
        let mut best: Option<(f64, [f64; 3], i8)> = None;
        let mut offer = |t: f64, n: [f64; 3], label: i8| {
            if t > 0.0 && best.is_none_or(|b| t < b.0) {
                best = Some((t, n, label));
            }
        };
        if w[1] < 0.0 {
            offer(floor_y / w[1], [0.0, 1.0, 0.0], 0);
        }
        if w[1] > 0.0 {
            offer(ceiling_y / w[1], [0.0, -1.0, 0.0], 0);
        }
        for (side, label) in [(-1.0, -1i8), (1.0, 1i8)] {
            if w[0] * side <= 0.0 {
                continue;
            }
            // The ribs' faces 0.1 in front of the wall; between them the ray may meet a rib's side.
            let t_face = side * (half_width - 0.1) / w[0];
            let z_face = w[2] * t_face;
            let t_wall = side * half_width / w[0];
            let z_wall = w[2] * t_wall;
            if rib(z_face) {
                offer(t_face, [-side, 0.0, 0.0], label);
                continue;
            }
            let side_z = if z_wall > z_face { (z_face / RIB_PITCH).ceil() * RIB_PITCH } else { (z_face / RIB_PITCH).floor() * RIB_PITCH + RIB_LENGTH };
            if (side_z - z_face) * (side_z - z_wall) <= 0.0 {
                offer(side_z / w[2], [0.0, 0.0, if z_wall > z_face { -1.0 } else { 1.0 }], 0);
            } else {
                offer(t_wall, [-side, 0.0, 0.0], label);
            }
        }
        // The ray parameter is the linear depth, as the view-space direction has z = -1.
        best.map(|(t, n, label)| (t, to_view(n), label))
    };
    let gbuffer = synthetic::raycast(gw, gh, p, |dir| hit(dir).map(|(t, n, _)| (t, n))).unwrap();
    let mut labels = Vec::with_capacity((W * H) as usize);
    for y in GUARD..H + GUARD {
        for x in GUARD..W + GUARD {
            let dir = p.unproject([f64::from(x) + 0.5, f64::from(y) + 0.5], 1.0);
            labels.push(hit(dir).map_or(0, |h| h.2));
        }
    }
    (gbuffer, labels)
}

/// The angle between the view ray and the surface at AO pixel `i`, degrees.
fn incidence_deg(gbuffer: &GBuffer, i: usize) -> f64 {
    let (x, y) = (i as u32 % W + GUARD, i as u32 / W + GUARD);
    let d = projection().unproject([f64::from(x) + 0.5, f64::from(y) + 0.5], 1.0);
    let n = gbuffer.normal[(y * (W + 2 * GUARD) + x) as usize].map(f64::from);
    let cos = -(d[0] * n[0] + d[1] * n[1] + d[2] * n[2]) / (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
    cos.clamp(-1.0, 1.0).asin().to_degrees()
}

/// The filter gain over the pixels `labels` marks with `label`.
fn gain_over(gbuffer: &GBuffer, labels: &[i8], label: i8, params: &AoParams) -> f64 {
    let p = projection();
    let raw = cpu::estimate(gbuffer, &p, params).unwrap();
    let converged = cpu::estimate(gbuffer, &p, &AoParams { samples: 128, ..*params }).unwrap();
    let filtered = cpu::filter(&raw, gbuffer, &p, params);
    let rmse = |a: &AoImage| {
        let (sum, n) = labels
            .iter()
            .enumerate()
            .filter(|(_, l)| **l == label)
            .fold((0.0, 0.0), |(s, n), (i, _)| (s + (a.values[i] - converged.values[i]).powi(2), n + 1.0));
        assert!(n > 300.0, "only {n} pixels show wall {label}");
        (sum / n).sqrt()
    };
    let raw_error = rmse(&raw);
    assert!(raw_error > 0.01, "wall {label}: the raw estimate is too close to converged ({raw_error}) for the gain to mean anything");
    rmse(&filtered) / raw_error
}

#[test]
fn a_wall_whose_normal_points_away_from_the_view_axis_is_filtered_like_the_one_facing_it() {
    let params = AoParams { guard_band_px: GUARD, ..AoParams::scaled_to(0.5) };
    let mut failures = Vec::new();
    for yaw_deg in [15.0f64, 25.0, 30.0] {
        let (gbuffer, labels) = corridor(&projection(), yaw_deg.to_radians());
        // The premise: the left wall's normals point away from the view axis.
        let turned = labels.iter().enumerate().filter(|(_, l)| **l == -1).all(|(i, _)| {
            let g = ((i as u32 / W + GUARD) * (W + 2 * GUARD) + i as u32 % W + GUARD) as usize;
            gbuffer.normal[g][2] < 0.0
        });
        assert!(turned, "at {yaw_deg} degrees the left wall's normals do not all point away from the view axis");
        // Grazing views keep fewer taps whatever the normal, and the turned-away wall is the more grazing
        // one, so the two walls are compared over the pixels that see them at the same angles.
        let matched: Vec<i8> = labels.iter().enumerate().map(|(i, l)| if (6.0..16.0).contains(&incidence_deg(&gbuffer, i)) { *l } else { 0 }).collect();
        let left = gain_over(&gbuffer, &matched, -1, &params);
        let right = gain_over(&gbuffer, &matched, 1, &params);
        eprintln!("turned {yaw_deg} degrees: filter gain on the wall turned away {left:.3}, on the wall facing the view {right:.3}");
        if left > right + 0.06 {
            failures.push(format!("{yaw_deg} degrees: gain {left:.3} on the turned-away wall against {right:.3} on the other"));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
