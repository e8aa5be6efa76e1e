//! Numerical stability at the extremes: every AoParams field at its minimum, its maximum and a step
//! inside, in f32 and 16-bit depth, over G-buffers at the extremes (a camera a hair from a wall, a floor at a
//! grazing angle, geometry next to sky, scenes scaled by 1e-3 and 1e4, and degenerate input: NaN, infinite,
//! negative and huge depths, zero and NaN normals). Each case runs the GPU passes and the CPU reference and
//! asserts: everything finite, A in [0, 1], s = 0 or σ = 0 gives exactly 1, and GPU against CPU within the
//! tolerances of `gpu_matches_cpu.rs`. `AO_STABILITY_EXHAUSTIVE=1` adds every pair of extremes.

// Helpers outside #[test] functions unwrap too (clippy.toml allows it inside them): a panic is the report.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod support;

use ao_core::cpu::{self, synthetic, AoImage, GBuffer};
use ao_core::gpu::AoPasses;
use ao_core::{AoParams, DepthPrecision, FilterEdges, Method, Projection};
use support::*;

const W: u32 = 48;
const H: u32 = 32;

/// A plane facing the camera at `depth`.
fn wall(w: u32, h: u32, p: &Projection, depth: f64) -> GBuffer {
    let n = [0.0, 0.0, 1.0];
    synthetic::raycast(w, h, p, |dir| synthetic::plane_hit(dir, n, -depth).map(|t| (t, n))).unwrap()
}

/// A floor seen almost edge-on (the camera pitched down by 0.02 rad).
fn grazing_floor(w: u32, h: u32, p: &Projection) -> GBuffer {
    let pitch: f64 = 0.02;
    let up = [0.0, pitch.cos(), pitch.sin()];
    synthetic::raycast(w, h, p, |dir| synthetic::plane_hit(dir, up, -0.05).map(|t| (t, up))).unwrap()
}

/// A sphere alone against the sky.
fn sphere_on_sky(w: u32, h: u32, p: &Projection) -> GBuffer {
    synthetic::raycast(w, h, p, |dir| synthetic::sphere_hit(dir, [0.0, 0.0, -3.0], 1.0)).unwrap()
}

/// The inner corner with bad values written into it on purpose.
fn degenerate(w: u32, h: u32, p: &Projection) -> GBuffer {
    let mut g = synthetic::inner_corner(w, h, p, 4.0).unwrap();
    let n = g.depth.len();
    for (i, bad) in [f32::NAN, f32::INFINITY, -1.0, 1e30, f32::NEG_INFINITY, 0.0].iter().enumerate() {
        for k in (i * 7..n).step_by(37) {
            g.depth[k] = *bad;
        }
    }
    for k in (3..n).step_by(23) {
        g.normal[k] = [0.0; 3];
    }
    for k in (5..n).step_by(29) {
        g.normal[k] = [f32::NAN, 0.0, 1.0];
    }
    g
}

fn scaled(mut g: GBuffer, scale: f32) -> GBuffer {
    g.depth.iter_mut().for_each(|d| *d *= scale);
    g
}

/// (name, G-buffer, projection, scene scale)
fn gbuffers(guard: u32) -> Vec<(&'static str, GBuffer, Projection, f32)> {
    let p = projection(W, H, guard);
    let (gw, gh) = (W + 2 * guard, H + 2 * guard);
    vec![
        ("plane", synthetic::plane(gw, gh, &p).unwrap(), p, 1.0),
        ("inner_corner", synthetic::inner_corner(gw, gh, &p, 4.0).unwrap(), p, 1.0),
        ("height_field", synthetic::height_field(gw, gh, &p).unwrap(), p, 1.0),
        ("hair_from_a_wall", wall(gw, gh, &p, 1e-3), p, 1.0),
        ("grazing_floor", grazing_floor(gw, gh, &p), p, 1.0),
        ("sphere_on_sky", sphere_on_sky(gw, gh, &p), p, 1.0),
        ("degenerate", degenerate(gw, gh, &p), p, 1.0),
        ("corner_scaled_1e-3", scaled(synthetic::inner_corner(gw, gh, &p, 4.0).unwrap(), 1e-3), p, 1e-3),
        ("corner_scaled_1e4", scaled(synthetic::inner_corner(gw, gh, &p, 4.0).unwrap(), 1e4), p, 1e4),
    ]
}

/// Every field at its minimum, its maximum and one step inside, one at a time, around `base`.
fn extremes(base: AoParams) -> Vec<(String, AoParams)> {
    let mut cases = vec![("base".to_string(), base)];
    let mut add = |label: &str, p: AoParams| cases.push((label.to_string(), p));
    for radius in [1e-5, 1e-4, 1e4, 1e5] {
        add(&format!("radius={radius}"), AoParams { radius, ..base });
    }
    for bias in [0.0, 1e-6, 0.5, 1.0] {
        add(&format!("bias={bias}"), AoParams { bias, ..base });
    }
    for sigma in [0.0, 1e-3, 5e4, 1e5] {
        add(&format!("sigma={sigma}"), AoParams { sigma, ..base });
    }
    for contrast in [0.05, 0.1, 10.0, 20.0] {
        add(&format!("contrast={contrast}"), AoParams { contrast, ..base });
    }
    for samples in [0, 1, 2, 127, 128, ao_core::MAX_SAMPLES - 1, ao_core::MAX_SAMPLES] {
        add(&format!("samples={samples}"), AoParams { samples, ..base });
    }
    for epsilon in [1e-12, 1e-11, 1e5, 1e6] {
        add(&format!("epsilon={epsilon}"), AoParams { epsilon, ..base });
    }
    for filter_width in [1, 3, 29, 31] {
        add(&format!("filter_width={filter_width}"), AoParams { filter_width, ..base });
    }
    for filter_depth_sharpness in [0.0, 1e-3, 999.0, 1000.0] {
        add(&format!("depth edges, sharpness={filter_depth_sharpness}"), AoParams { filter_edges: FilterEdges::Depth, filter_depth_sharpness, ..base });
    }
    for filter_plane_sharpness in [0.0, 1e-3, 999.0, 1000.0] {
        add(&format!("plane_sharpness={filter_plane_sharpness}"), AoParams { filter_plane_sharpness, ..base });
    }
    for filter_normal_sharpness in [0.0, 1e-3, 999.0, 1000.0] {
        add(&format!("normal_sharpness={filter_normal_sharpness}"), AoParams { filter_normal_sharpness, ..base });
    }
    for filter_reach in [0.0, 1e-3, 99.0, 100.0] {
        add(&format!("reach={filter_reach}"), AoParams { filter_reach, ..base });
    }
    for (spb, bands, distance) in [(1, 1, 1e-6), (1, 16, 1e9), (32, 16, 1.0), (32, 1, 1e-3)] {
        add(
            &format!("lod={spb}x{bands}@{distance}"),
            AoParams { lod: true, lod_samples_per_band: spb, lod_max_bands: bands, lod_band_distance: distance, samples: 128, ..base },
        );
    }
    for max_radius_px in [1.0, 2.0, 4095.0, 4096.0] {
        add(&format!("max_radius_px={max_radius_px}"), AoParams { max_radius_px, ..base });
    }
    add("border_renormalize=false", AoParams { border_renormalize: false, ..base });
    // The depth pyramid at the radius extremes: every sample at full resolution, and every one far out.
    for max_radius_px in [1.0, 4096.0] {
        add(&format!("depth_mips,max_radius_px={max_radius_px}"), AoParams { depth_mips: true, max_radius_px, samples: 128, ..base });
        add(&format!("half_resolution,max_radius_px={max_radius_px}"), AoParams { half_resolution: true, max_radius_px, samples: 128, ..base });
    }
    add("half_resolution,width=31", AoParams { half_resolution: true, filter_width: 31, ..base });
    // The comparison methods at the ends of what they read.
    for method in Method::ALL.into_iter().filter(|m| *m != Method::Alchemy) {
        let m = AoParams { method, ..base };
        for radius in [1e-5, 1e5] {
            add(&format!("{method},radius={radius}"), AoParams { radius, ..m });
        }
        for samples in [0, 1, 128, ao_core::MAX_SAMPLES] {
            add(&format!("{method},samples={samples}"), AoParams { samples, ..m });
        }
        for contrast in [0.05, 20.0] {
            add(&format!("{method},contrast={contrast}"), AoParams { contrast, ..m });
        }
        for max_radius_px in [1.0, 4096.0] {
            add(&format!("{method},max_radius_px={max_radius_px}"), AoParams { max_radius_px, samples: 128, ..m });
        }
        add(&format!("{method},depth_mips"), AoParams { depth_mips: true, max_radius_px: 4096.0, samples: 128, ..m });
        // Each of the method's own fields at both ends of its declared range.
        for &field in method.own_fields() {
            let Some(r) = field.range() else { continue };
            for end in [r.min, r.max] {
                let mut p = AoParams { samples: 128, ..m };
                let value = match field.spec().kind {
                    ao_core::params::Kind::Float(_) => ao_core::Value::Float(end as f32),
                    _ => ao_core::Value::Int(end as u32),
                };
                p.put(field, value).unwrap();
                add(&format!("{method},{field}={end}"), p);
            }
        }
    }
    cases
}

struct Checked {
    failures: Vec<String>,
    cases: usize,
    worst: (f64, String),
}

fn check_image(label: &str, image: &AoImage, failures: &mut Vec<String>) {
    if let Some(bad) = image.values.iter().position(|a| !a.is_finite() || *a < 0.0 || *a > 1.0) {
        failures.push(format!("{label}: value {} at pixel {bad}", image.values[bad]));
    }
}

/// One G-buffer `name` under one setting `label` on the GPU (`ctx`, `passes`) and the CPU.
fn run_case(
    (ctx, passes): (&ao_core::gpu::GpuContext, &AoPasses),
    (name, label): (&str, &str),
    g: &GBuffer,
    p: Projection,
    params: &AoParams,
    out: &mut Checked,
) {
    params.validate().unwrap_or_else(|e| panic!("{label}: {e}"));
    let full = format!("{name} [{label}, depth {}]", params.depth_precision);
    let (gpu_raw, gpu_filtered) = run_gpu(ctx, passes, g, p, params);
    let (cpu_raw, cpu_filtered) = run_cpu(g, p, params);
    for (which, img) in [("gpu raw", &gpu_raw), ("gpu filtered", &gpu_filtered), ("cpu raw", &cpu_raw), ("cpu filtered", &cpu_filtered)] {
        check_image(&format!("{full} {which}"), img, &mut out.failures);
    }
    if params.samples == 0 || (params.sigma == 0.0 && params.method == Method::Alchemy) {
        for (which, img) in [("gpu", &gpu_filtered), ("cpu", &cpu_filtered), ("gpu raw", &gpu_raw)] {
            if img.values.iter().any(|a| *a != 1.0) {
                out.failures.push(format!("{full} {which}: s = 0 or σ = 0 but A ≠ 1"));
            }
        }
    }
    for (which, gpu, cpu) in [("raw", &gpu_raw, &cpu_raw), ("filtered", &gpu_filtered, &cpu_filtered)] {
        if gpu.values.iter().chain(&cpu.values).any(|v| !v.is_finite()) {
            continue;
        }
        let (max, mean, at) = difference(gpu, cpu);
        if max > out.worst.0 {
            out.worst = (max, format!("{full} {which}"));
        }
        // f32 against f64 rounding in v·n is multiplied by σ/(v·v): with σ far larger than r (σ/r = 1e5 when
        // σ = 50 and r = 0.5 mm; σ's range reaches 1e5) it shows at single pixels, in proportion to σ/r. The bound grows with it
        // above σ/r = 1e4; at the scaled defaults σ/r = 1 and the bound is the plain one.
        let amplification = f64::from((params.sigma / params.radius) / 1e4).max(1.0);
        if max > 2e-3 * amplification || mean > 2e-4 * amplification {
            out.failures.push(format!("{full} {which}: |gpu - cpu| max {max:.2e} (gpu {} cpu {} at {at}), mean {mean:.2e}", gpu.values[at], cpu.values[at]));
        }
    }
    out.cases += 1;
}

fn run_matrix(pairs: bool) -> Checked {
    let mut out = Checked { failures: Vec::new(), cases: 0, worst: (0.0, String::new()) };
    let Some(ctx) = gpu() else { return out };
    let passes = AoPasses::new(&ctx.device).unwrap();
    for guard in [0u32, 8, 40] {
        for (name, g, p, scale) in gbuffers(guard) {
            let base = AoParams { guard_band_px: guard, ..AoParams::scaled_to(0.5 * scale) };
            let mut cases = extremes(base);
            if pairs {
                let singles = cases.clone();
                for (i, (la, a)) in singles.iter().enumerate() {
                    for (lb, b) in singles.iter().skip(i + 1) {
                        cases.push((format!("{la}+{lb}"), merge(base, a, b)));
                    }
                }
            }
            for (label, params) in cases {
                for precision in [DepthPrecision::F32, DepthPrecision::F16] {
                    let params = AoParams { depth_precision: precision, ..params };
                    run_case((&ctx, &passes), (name, &format!("guard={guard} {label}")), &g, p, &params, &mut out);
                }
            }
        }
    }
    out
}

/// `base` with the fields that `a` and `b` change from it.
fn merge(base: AoParams, a: &AoParams, b: &AoParams) -> AoParams {
    let mut m = toml::Table::try_from(base).unwrap();
    let (ta, tb) = (toml::Table::try_from(*a).unwrap(), toml::Table::try_from(*b).unwrap());
    for (k, v) in ta.iter().chain(tb.iter()) {
        if m.get(k) != Some(v) && toml::Table::try_from(base).unwrap().get(k) != Some(v) {
            m.insert(k.clone(), v.clone());
        }
    }
    m.try_into().unwrap()
}

#[test]
fn every_extreme_stays_finite_in_range_and_matches_the_reference() {
    let exhaustive = std::env::var("AO_STABILITY_EXHAUSTIVE").is_ok_and(|v| v == "1");
    let out = run_matrix(exhaustive);
    if out.cases == 0 {
        return; // no adapter, reported by gpu()
    }
    eprintln!("{} cases; worst |gpu - cpu| {:.2e} ({})", out.cases, out.worst.0, out.worst.1);
    assert!(out.failures.is_empty(), "{} of {} cases failed:\n{}", out.failures.len(), out.cases, out.failures.join("\n"));
}

#[test]
fn an_open_plane_stays_open_at_every_scale() {
    let p = projection(W, H, 8);
    for scale in [1e-3f32, 1.0, 1e4] {
        let g = scaled(synthetic::plane(W + 16, H + 16, &p).unwrap(), scale);
        for precision in [DepthPrecision::F32, DepthPrecision::F16] {
            let params = AoParams {
                guard_band_px: 8,
                depth_precision: precision,
                bias: if precision == DepthPrecision::F16 { 1e-3 } else { 1e-4 },
                ..AoParams::scaled_to(0.5 * scale)
            };
            let (raw, filtered) = run_cpu(&g, p, &params);
            let min = raw.values.iter().chain(&filtered.values).cloned().fold(1.0, f64::min);
            assert!(min >= 0.999, "scale {scale}, depth {precision}: min A {min}");
        }
    }
}

/// Continuous parameters have no cliffs: a 0.1% change moves the mean AO by less than 1%.
#[test]
fn small_parameter_changes_make_small_output_changes() {
    let p = projection(W, H, 8);
    let g = synthetic::height_field(W + 16, H + 16, &p).unwrap();
    let base = AoParams { guard_band_px: 8, ..AoParams::scaled_to(0.5) };
    let nudged = |f: &dyn Fn(&mut AoParams)| {
        let mut q = base;
        f(&mut q);
        q
    };
    let mean = |img: &AoImage| img.values.iter().sum::<f64>() / img.values.len() as f64;
    let reference = run_cpu(&g, p, &base).1;
    let depth_edges = AoParams { filter_edges: FilterEdges::Depth, ..base };
    let depth_reference = run_cpu(&g, p, &depth_edges).1;
    let depth_nudged = AoParams { filter_depth_sharpness: depth_edges.filter_depth_sharpness * 1.001, ..depth_edges };
    let (_, depth_mean_abs, _) = difference(&run_cpu(&g, p, &depth_nudged).1, &depth_reference);
    assert!(depth_mean_abs < 0.01, "depth sharpness: mean |Δ| {depth_mean_abs}");
    for (label, q) in [
        ("radius", nudged(&|q| q.radius *= 1.001)),
        ("sigma", nudged(&|q| q.sigma *= 1.001)),
        ("contrast", nudged(&|q| q.contrast *= 1.001)),
        ("bias", nudged(&|q| q.bias *= 1.001)),
        ("epsilon", nudged(&|q| q.epsilon *= 1.001)),
        ("plane sharpness", nudged(&|q| q.filter_plane_sharpness *= 1.001)),
        ("normal sharpness", nudged(&|q| q.filter_normal_sharpness *= 1.001)),
        ("reach", nudged(&|q| q.filter_reach *= 1.001)),
        ("max_radius_px", nudged(&|q| q.max_radius_px *= 1.001)),
    ] {
        let filtered = run_cpu(&g, p, &q).1;
        let (max, mean_abs, _) = difference(&filtered, &reference);
        let shift = (mean(&filtered) - mean(&reference)).abs();
        assert!(shift < 0.01 && mean_abs < 0.01, "{label}: mean AO moved by {shift}, mean |Δ| {mean_abs}, max {max}");
    }
}

/// The paper's "Bias" slide: at 16-bit depth with β = 0 an open plane shadows itself from round-off, and a
/// bias removes it. Linear depth rounded to binary16 is off by up to 2⁻¹² of the depth, so β has to reach
/// 5e-4 here (the slides' 1e-4 halves it); see docs/stability.md.
#[test]
fn bias_removes_16_bit_self_shadowing_on_an_open_plane() {
    let p = projection(W, H, 8);
    let g = synthetic::plane(W + 16, H + 16, &p).unwrap();
    let count = |bias: f32, precision: DepthPrecision| {
        // σ = r, as the counts in docs/stability.md were taken (the defaults' lighter σ hides some of it).
        let params = AoParams { guard_band_px: 8, bias, depth_precision: precision, filter_width: 1, sigma: 0.5, ..AoParams::scaled_to(0.5) };
        let (raw, _) = run_cpu(&g, p, &params);
        raw.values.iter().filter(|a| **a < 0.99).count()
    };
    let biases = [0.0, 1e-4, 2.5e-4, 5e-4, 1e-3];
    let f16: Vec<usize> = biases.iter().map(|b| count(*b, DepthPrecision::F16)).collect();
    let f32_unbiased = count(0.0, DepthPrecision::F32);
    eprintln!("self-shadowed pixels of {} at 16-bit depth for β = {biases:?}: {f16:?}; f32 with β = 0: {f32_unbiased}", W * H);
    assert!(f16[0] >= (W * H / 50) as usize, "16-bit depth with β = 0 should self-shadow: {}", f16[0]);
    assert!(f16.windows(2).all(|w| w[1] <= w[0]), "more bias never adds self-shadowing: {f16:?}");
    assert!(f16[1] < f16[0], "β = 1e-4 should reduce it: {f16:?}");
    assert_eq!(f16[4], 0, "β = 1e-3 should remove it: {f16:?}");
    assert_eq!(f32_unbiased, 0, "f32 depth does not shadow itself");
}

/// The slides' near-plane limitation: without a clamp the screen radius grows without bound near the
/// camera; with it, a wall a hair away keeps a bounded radius and stays open.
#[test]
fn the_radius_clamp_bounds_the_screen_radius_near_the_camera() {
    let p = projection(W, H, 8);
    let g = wall(W + 16, H + 16, &p, 1e-3);
    let depth = 1e-3f32;
    let params = AoParams { guard_band_px: 8, ..AoParams::scaled_to(0.5) };
    let unclamped = params.radius * p.focal_px[1] / depth;
    assert!(unclamped > 1e4, "the test wants an exploding radius: {unclamped}");
    for max_radius_px in [1.0, 16.0, 4096.0] {
        let (raw, filtered) = run_cpu(&g, p, &AoParams { max_radius_px, ..params });
        let min = raw.values.iter().chain(&filtered.values).cloned().fold(1.0, f64::min);
        assert!(min >= 0.999, "clamp {max_radius_px}: the wall went dark ({min})");
    }
}

/// The slides' guard-band limitation: with no guard band, pixels at the border lose the samples that
/// fall off screen; a guard band as wide as the sampling radius gives them back.
#[test]
fn a_guard_band_restores_obscurance_at_the_border() {
    let big = 64u32;
    let p_full = projection(W, H, big);
    let full = synthetic::inner_corner(W + 2 * big, H + 2 * big, &p_full, 4.0).unwrap();
    // The paper's treatment of samples past the band: they count as unoccluded.
    let params = AoParams { filter_width: 1, samples: 32, border_renormalize: false, ..AoParams::scaled_to(0.5) };
    // The reference: the same view computed with a very wide guard band.
    let reference = cpu::estimate(&full, &p_full, &AoParams { guard_band_px: big, ..params }).unwrap();
    let crop = |guard: u32, border_renormalize: bool| {
        let off = big - guard;
        let (w, h) = (W + 2 * guard, H + 2 * guard);
        let mut depth = Vec::new();
        let mut normal = Vec::new();
        for y in 0..h {
            for x in 0..w {
                let i = ((y + off) * full.width + x + off) as usize;
                depth.push(full.depth[i]);
                normal.push(full.normal[i]);
            }
        }
        let g = GBuffer::new(w, h, depth, normal).unwrap();
        cpu::estimate(&g, &projection(W, H, guard), &AoParams { guard_band_px: guard, border_renormalize, ..params }).unwrap()
    };
    let border_difference = |img: &AoImage, f: fn(f64) -> f64| {
        let mut sum = 0.0;
        let mut n = 0;
        for y in 0..H {
            for x in [0, 1, W - 2, W - 1] {
                sum += f(img.get(x, y) - reference.get(x, y));
                n += 1;
            }
        }
        sum / n as f64
    };
    let border_error = |img: &AoImage| border_difference(img, f64::abs);
    let border_bias = |img: &AoImage| border_difference(img, |d| d);
    let none = border_error(&crop(0, false));
    let wide = border_error(&crop(32, false));
    eprintln!("mean border |ΔA| against the reference: guard 0: {none:.4}, guard 32: {wide:.4}");
    assert!(none > 0.005, "without a guard band the border should lose obscurance: {none}");
    assert!(wide < 1e-9, "a 32 px guard band should restore it exactly: {wide} against {none}");
    // Averaging over the samples that landed inside removes the bias (the border no longer comes out
    // lighter on average); what is left is the noise of using fewer samples.
    let (bias_open, bias_renormalized) = (border_bias(&crop(0, false)), border_bias(&crop(0, true)));
    eprintln!("mean border ΔA at guard 0: samples outside open {bias_open:+.4}, averaged over samples inside {bias_renormalized:+.4}");
    assert!(bias_open > 0.005, "samples outside counted open should lighten the border: {bias_open}");
    assert!(
        bias_renormalized.abs() < 0.5 * bias_open,
        "averaging over the samples inside should remove most of the bias: {bias_renormalized} against {bias_open}"
    );
}
