//! Accumulation over frames: the GPU pass does what its f64 CPU twin does, frame after frame, for a still
//! camera and a moving one; a still camera converges towards the converged estimate (`AoParams::converged`); pixels the camera
//! has not seen before start again from the frame's own estimate; and `temporal = off` leaves every frame
//! as it was.

// Helpers outside #[test] functions unwrap too (clippy.toml allows it inside them): a panic is the report.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod support;

use ao_core::cpu::temporal::{accumulate, Accumulated, Motion};
use ao_core::cpu::{self, synthetic, AoImage, GBuffer};
use ao_core::gpu::{read_texture_f32, unpack_history, AoPasses, AoTargets, GpuContext, GpuGBuffer, GpuTimer, History, Recorder, TemporalPass};
use ao_core::method::Reads;
use ao_core::{AoParams, Method, Projection, Temporal};
use support::*;

const W: u32 = 96;
const H: u32 = 64;
const G: u32 = 8;

/// Frames of a sequence: each one's G-buffer and the camera's motion since the one before.
type Frames = Vec<(GBuffer, Option<Motion>)>;

fn params(method: Method) -> AoParams {
    AoParams { method, temporal: Temporal::Accumulate, guard_band_px: G, ..AoParams::scaled_to(0.5) }
}

/// An inner corner seen by an orthographic camera moved `shift` pixels to the right (the scene moves left
/// on screen by as much), so consecutive frames reproject exactly.
fn panned_corner(p: &Projection, shift: f64) -> GBuffer {
    let dx = shift / f64::from(p.focal_px[0]);
    let (floor_n, floor_offset) = ([0.0, 0.87758, 0.47943], -1.0);
    let wall_n = [0.0, -floor_n[2], floor_n[1]];
    synthetic::raycast_from(W + 2 * G, H + 2 * G, p, |o, dir| {
        let o = [o[0] + dx, o[1], o[2]];
        let floor = synthetic::plane_hit_from(o, dir, floor_n, floor_offset).map(|t| (t, floor_n));
        let wall = synthetic::plane_hit_from(o, dir, wall_n, -4.0 * floor_n[1]).map(|t| (t, wall_n));
        match (floor, wall) {
            (Some(a), Some(b)) => Some(if a.0 <= b.0 { a } else { b }),
            (a, b) => a.or(b),
        }
    })
    .unwrap()
}

/// The view-to-view matrix of an orthographic camera moved `pixels` to the right: a point keeps its place in
/// the world, so in the previous view it sits `pixels` further right.
fn pan_motion(p: &Projection, pixels: f64) -> Motion {
    let mut m = Motion::still(*p);
    m.previous_from_current[3][0] = (pixels / f64::from(p.focal_px[0])) as f32;
    m
}

/// Turns `v` about +y by `a` radians.
fn turn(v: [f64; 3], a: f64) -> [f64; 3] {
    let (s, c) = a.sin_cos();
    [c * v[0] + s * v[2], v[1], -s * v[0] + c * v[2]]
}

/// A camera at the origin turning about +y by `step_rad` a frame, looking at a floor (y = -1) and a wall
/// (z = -4): frame k's G-buffer and the motion from frame k - 1. In perspective the eye stays put, so every
/// point is seen along the same ray; an orthographic camera's rays turn with it.
fn turning_frames(p: &Projection, n: usize, step_rad: f64) -> Frames {
    (0..n)
        .map(|k| {
            let yaw = k as f64 * step_rad;
            let gbuffer = synthetic::raycast_from(W + 2 * G, H + 2 * G, p, |o, dir| {
                let (o, w) = (turn(o, yaw), turn(dir, yaw));
                let floor = (w[1] < 0.0).then(|| (-1.0 - o[1]) / w[1]).map(|t| (t, turn([0.0, 1.0, 0.0], -yaw)));
                let wall = (w[2] < 0.0).then(|| (-4.0 - o[2]) / w[2]).filter(|t| o[1] + w[1] * t >= -1.0).map(|t| (t, turn([0.0, 0.0, 1.0], -yaw)));
                match (floor, wall) {
                    (Some(a), Some(b)) => Some(if a.0 <= b.0 { a } else { b }),
                    (a, b) => a.or(b),
                }
            })
            .unwrap();
            // previous_from_current = view_prev * view_current^-1: a turn by step_rad about +y, column-major.
            let (sn, c) = (step_rad.sin() as f32, step_rad.cos() as f32);
            let mut m = Motion::still(*p);
            m.previous_from_current = [[c, 0.0, -sn, 0.0], [0.0, 1.0, 0.0, 0.0], [sn, 0.0, c, 0.0], [0.0, 0.0, 0.0, 1.0]];
            (gbuffer, (k > 0).then_some(m))
        })
        .collect()
}

/// Accumulates `frames` frames on the CPU: frame k's G-buffer and the motion since frame k - 1.
fn cpu_frames(frames: &[(GBuffer, Option<Motion>)], p: &Projection, params: &AoParams) -> Vec<Accumulated> {
    let mut out: Vec<Accumulated> = Vec::new();
    for (k, (gbuffer, motion)) in frames.iter().enumerate() {
        let raw = cpu::estimate_frame(gbuffer, p, params, k as u32).unwrap();
        let previous = out.last().zip(motion.as_ref());
        out.push(accumulate(&raw, gbuffer, p, params, previous));
    }
    out
}

/// The same on the GPU: per frame the accumulated AO, the history lengths and the filtered AO.
fn gpu_frames(ctx: &GpuContext, frames: &[(GBuffer, Option<Motion>)], p: &Projection, params: &AoParams) -> Vec<(Vec<f32>, Vec<f32>, Vec<f32>)> {
    gpu_frames_moving(ctx, frames, None, p, params)
}

/// `gpu_frames` with, where given, each frame's surfaces' motion (`moved`, per G-buffer pixel) handed to
/// the pass as `Moves::surfaces`.
fn gpu_frames_moving(
    ctx: &GpuContext,
    frames: &[(GBuffer, Option<Motion>)],
    moved: Option<&[Vec<[f32; 3]>]>,
    p: &Projection,
    params: &AoParams,
) -> Vec<(Vec<f32>, Vec<f32>, Vec<f32>)> {
    let passes = AoPasses::new(&ctx.device).unwrap();
    let temporal = TemporalPass::new(&ctx.device).unwrap();
    let targets = AoTargets::new(&ctx.device, W, H);
    let mut history = History::new(&ctx.device, W, H);
    let mut timer = GpuTimer::new(&ctx.device, &ctx.queue, false, 0);
    let mut out = Vec::new();
    for (k, (gbuffer, motion)) in frames.iter().enumerate() {
        let uploaded = GpuGBuffer::upload(&ctx.device, &ctx.queue, gbuffer);
        let surfaces = moved.map(|m| {
            let texels: Vec<f32> = m[k].iter().flat_map(|v| [v[0], v[1], v[2], 0.0]).collect();
            wgpu::util::DeviceExt::create_texture_with_data(
                &ctx.device,
                &ctx.queue,
                &wgpu::TextureDescriptor {
                    label: Some("moved"),
                    size: wgpu::Extent3d { width: gbuffer.width, height: gbuffer.height, depth_or_array_layers: 1 },
                    mip_level_count: 1,
                    sample_count: 1,
                    dimension: wgpu::TextureDimension::D2,
                    format: wgpu::TextureFormat::Rgba32Float,
                    usage: wgpu::TextureUsages::TEXTURE_BINDING,
                    view_formats: &[],
                },
                wgpu::util::TextureDataOrder::LayerMajor,
                bytemuck::cast_slice(&texels),
            )
        });
        passes.set_frame(k as u32);
        passes.set_accumulating(true);
        let mut encoder = ctx.device.create_command_encoder(&Default::default());
        let mut rec = Recorder { device: &ctx.device, queue: &ctx.queue, encoder: &mut encoder, timer: &mut timer };
        passes.record_estimate(&mut rec, &uploaded.inputs(*p), &targets, params).unwrap();
        let moves = ao_core::gpu::Moves { camera: motion.as_ref(), surfaces: surfaces.as_ref() };
        temporal.record_moving(&mut rec, &passes, &targets, &mut history, params, moves).unwrap();
        ctx.queue.submit([encoder.finish()]);
        let raw = read_texture_f32(&ctx.device, &ctx.queue, targets.raw()).unwrap();
        let count: Vec<f32> = read_texture_f32(&ctx.device, &ctx.queue, history.texture()).unwrap().into_iter().map(|v| unpack_history(v).1).collect();
        let mut encoder = ctx.device.create_command_encoder(&Default::default());
        let mut rec = Recorder { device: &ctx.device, queue: &ctx.queue, encoder: &mut encoder, timer: &mut timer };
        passes.record_filter(&mut rec, &uploaded.inputs(*p), &targets, params).unwrap();
        ctx.queue.submit([encoder.finish()]);
        let filtered = read_texture_f32(&ctx.device, &ctx.queue, targets.filtered(params)).unwrap();
        out.push((raw, count, filtered));
    }
    out
}

/// A still camera on the inner corner whose wall moves towards the camera by `step` a frame (an object
/// moving in the scene), as `panned_corner` builds the corner.
fn moving_wall_frames(p: &Projection, n: usize, step: f64) -> Frames {
    let (floor_n, floor_offset) = ([0.0, 0.87758, 0.47943], -1.0);
    let wall_n = [0.0, -floor_n[2], floor_n[1]];
    (0..n)
        .map(|k| {
            let gbuffer = synthetic::raycast_from(W + 2 * G, H + 2 * G, p, |o, dir| {
                let floor = synthetic::plane_hit_from(o, dir, floor_n, floor_offset).map(|t| (t, floor_n));
                let wall = synthetic::plane_hit_from(o, dir, wall_n, -4.0 * floor_n[1] + step * k as f64).map(|t| (t, wall_n));
                match (floor, wall) {
                    (Some(a), Some(b)) => Some(if a.0 <= b.0 { a } else { b }),
                    (a, b) => a.or(b),
                }
            })
            .unwrap();
            (gbuffer, (k > 0).then(|| Motion::still(*p)))
        })
        .collect()
}

fn still_frames(gbuffer: &GBuffer, p: &Projection, n: usize) -> Frames {
    (0..n).map(|k| (gbuffer.clone(), (k > 0).then(|| Motion::still(*p)))).collect()
}

fn pan_frames(p: &Projection, n: usize) -> Frames {
    pan_frames_by(p, n, 1.0)
}

/// An orthographic pan of `pixels` a frame.
fn pan_frames_by(p: &Projection, n: usize, pixels: f64) -> Frames {
    (0..n).map(|k| (panned_corner(p, k as f64 * pixels), (k > 0).then(|| pan_motion(p, pixels)))).collect()
}

#[test]
fn the_gpu_accumulates_as_the_cpu_does() {
    let Some(ctx) = gpu() else { return };
    let p = projection(W, H, G);
    let o = orthographic(W, H, G);
    let corner = synthetic::inner_corner(W + 2 * G, H + 2 * G, &p, 4.0).unwrap();
    let cases: Vec<(&str, Frames, Projection)> = vec![
        ("still corner", still_frames(&corner, &p, 6), p),
        ("still corner, history clipped", still_frames(&corner, &p, 6), p),
        ("moving wall, surroundings checked", moving_wall_frames(&p, 6, 0.3), p),
        ("orthographic pan, surroundings checked", pan_frames(&o, 6), o),
        ("orthographic pan", pan_frames(&o, 6), o),
        ("sub-pixel orthographic pan", pan_frames_by(&o, 6, 0.37), o),
        ("sub-pixel turn without a view cap", turning_frames(&p, 6, 0.01), p),
        ("turning camera", turning_frames(&p, 6, 0.01), p),
        ("turning orthographic camera", turning_frames(&o, 6, 0.01), o),
    ];
    let mut worst = 0.0f64;
    for (name, frames, proj) in &cases {
        for method in Method::ALL {
            // The filter's centre weighs by the history here, so that path is held to the CPU too.
            // The sub-pixel pan against a blur budget small enough to cap its history at 2 frames; the turn
            // against one that caps each pixel by where its own fetch falls, with the view cap off (180).
            let (blur, view_deg) = match *name {
                "sub-pixel orthographic pan" => (0.5, params(method).temporal_view_deg),
                "sub-pixel turn without a view cap" => (0.3, 180.0),
                _ => (params(method).temporal_blur, params(method).temporal_view_deg),
            };
            let clip = if name.ends_with("clipped") { 1.0 } else { params(method).temporal_clip };
            let reach = if name.ends_with("surroundings checked") { 1.0 } else { params(method).temporal_reach };
            let params = AoParams {
                temporal_frames: 4,
                temporal_sharpen: 0.5,
                temporal_blur: blur,
                temporal_view_deg: view_deg,
                temporal_clip: clip,
                temporal_reach: reach,
                ..params(method)
            };
            let cpu = cpu_frames(frames, proj, &params);
            let gpu = gpu_frames(&ctx, frames, proj, &params);
            for (k, (c, (g, count, filtered))) in cpu.iter().zip(&gpu).enumerate() {
                // The filter after the accumulation, its centre weighed by the history length.
                let cpu_filtered = cpu::filter_accumulated(c, &frames[k].0, proj, &params);
                let worst_filtered = cpu_filtered.values.iter().zip(filtered).map(|(a, b)| (a - f64::from(*b)).abs()).fold(0.0, f64::max);
                assert!(worst_filtered < 2e-3, "{name}, {method}, frame {k}: filtered accumulation differs by {worst_filtered}");
                let mut counts_differ = 0;
                for i in 0..c.values.len() {
                    let d = (c.values[i] - f64::from(g[i])).abs();
                    assert!(d.is_finite(), "{name}, {method}, frame {k}: non-finite at {i}");
                    worst = worst.max(d);
                    assert!(d < 2e-3, "{name}, {method}, frame {k}: pixel {i} GPU {} CPU {} (counts {} / {})", g[i], c.values[i], count[i], c.count[i]);
                    counts_differ += usize::from((count[i] - c.count[i]).abs() > 1e-3);
                }
                assert_eq!(counts_differ, 0, "{name}, {method}, frame {k}: history lengths differ at {counts_differ} pixels");
            }
            // A turn of 0.57 degrees a frame caps the history at 10 / 0.57 frames, more than 4: it is kept.
            if name.starts_with("turning") {
                let kept = cpu.last().unwrap().count.iter().filter(|c| **c > 3.0).count();
                assert!(kept as f64 > 0.7 * f64::from(W * H), "{method}: only {kept} pixels kept their history through a slow turn");
            }
            // The blur budget caps the turn's pixels each by its own fetch: their histories differ.
            if *name == "sub-pixel turn without a view cap" {
                let counts: std::collections::BTreeSet<u32> = cpu.last().unwrap().count.iter().filter(|c| **c > 0.0).map(|c| *c as u32).collect();
                assert!(counts.len() >= 3, "{method}: the blur cap gave the turn only the history lengths {counts:?}");
            }
            // The pan keeps the history of all but the column that came into view.
            if *name == "orthographic pan" {
                let last = cpu.last().unwrap();
                let full = last.count.iter().filter(|c| **c > 3.99).count();
                assert!(full as f64 > 0.8 * f64::from(W * H), "{method}: only {full} pixels kept their history through the pan");
            }
        }
    }
    eprintln!("accumulation, GPU against CPU: worst {worst:.2e}");
}

fn rmse(a: &AoImage, b: &AoImage) -> f64 {
    (a.values.iter().zip(&b.values).map(|(x, y)| (x - y).powi(2)).sum::<f64>() / a.values.len() as f64).sqrt()
}

#[test]
fn a_still_camera_converges_towards_the_converged_estimate() {
    // Converged: the method's converged estimate (`AoParams::converged`), which for the marching methods
    // reads 16 directions of 32 steps, not the mean of their own few directions over frames.
    let p = projection(W, H, G);
    for (name, gbuffer) in [
        ("corner", synthetic::inner_corner(W + 2 * G, H + 2 * G, &p, 4.0).unwrap()),
        ("height field", synthetic::height_field(W + 2 * G, H + 2 * G, &p).unwrap()),
    ] {
        for method in Method::ALL {
            let params = params(method);
            let converged = cpu::estimate(&gbuffer, &p, &params.converged()).unwrap();
            let frames = cpu_frames(&still_frames(&gbuffer, &p, 16), &p, &params);
            let first = rmse(&frames[0].image(), &converged);
            let last = rmse(&frames[15].image(), &converged);
            eprintln!("{name}, {method}: error to the converged estimate {first:.4} after 1 frame, {last:.4} after 16 ({:.2}x)", last / first);
            // A marching method's accumulation converges to the mean of its own few-step horizons (each
            // frame's horizon is the highest of its own steps, below the highest of 32), not to the
            // many-step estimate: measured 0.55x (HBAO) and 0.76x (GTAO) on the corner, 0.28x and 0.61x on
            // the height field. The point methods reach 0.27x to 0.39x.
            let bound = if matches!(method.spec().reads, Reads::Marches { .. }) { 0.8 } else { 0.5 };
            assert!(last < bound * first, "{name}, {method}: 16 still frames brought the error only from {first:.4} to {last:.4}");
        }
    }
}

#[test]
fn pixels_seen_for_the_first_time_start_from_their_own_estimate() {
    // An orthographic pan: the column that enters on the right has no history.
    let o = orthographic(W, H, G);
    let params = params(Method::Alchemy);
    let frames = pan_frames(&o, 3);
    let acc = cpu_frames(&frames, &o, &params);
    let raw = cpu::estimate_frame(&frames[2].0, &o, &params, 2).unwrap();
    for y in 0..H {
        let i = (y * W + W - 1) as usize;
        if acc[2].count[i] > 0.0 {
            assert_eq!(acc[2].count[i], 1.0, "row {y}: the entering column kept a history");
            assert_eq!(acc[2].values[i], raw.values[i], "row {y}: a new pixel's value is not the frame's own");
        }
    }
    // A camera that moves along its axis by a quarter of the scene's depth: every surface is farther
    // from where the history saw it than the tolerance, so every pixel starts again.
    let mut jump = Motion::still(o);
    jump.previous_from_current[3][2] = 1.0;
    let moved = accumulate(&raw, &frames[2].0, &o, &params, Some((&acc[1], &jump)));
    let kept = moved.count.iter().filter(|c| **c > 1.0).count();
    assert_eq!(kept, 0, "{kept} pixels kept a history across a jump along the view axis");
}

#[test]
fn a_fast_turn_shortens_the_history() {
    // An orthographic camera turning 3 degrees a frame against temporal_view_deg 10: the history is at
    // most 3.3 frames long, whatever temporal_frames allows.
    let p = orthographic(W, H, G);
    let params = AoParams { temporal_frames: 16, ..params(Method::Alchemy) };
    let acc = cpu_frames(&turning_frames(&p, 8, 3f64.to_radians()), &p, &params);
    let longest = acc.last().unwrap().count.iter().copied().fold(0.0f32, f32::max);
    assert_eq!(longest, 3.0, "history length on a turn of 3 degrees a frame");
    let slow = cpu_frames(&turning_frames(&p, 8, 0.1f64.to_radians()), &p, &params);
    let longest_slow = slow.last().unwrap().count.iter().copied().fold(0.0f32, f32::max);
    assert!(longest_slow > 7.99, "a turn of 0.1 degrees a frame should keep every frame: {longest_slow}");
}

#[test]
fn a_history_that_is_not_a_number_is_dropped_not_carried() {
    // The CPU twin reads a NaN in the previous accumulation as no history, as the GPU's unpacking does:
    // every pixel starts again from its own estimate.
    let p = projection(W, H, G);
    let corner = synthetic::inner_corner(W + 2 * G, H + 2 * G, &p, 4.0).unwrap();
    let params = params(Method::Alchemy);
    let frames = still_frames(&corner, &p, 2);
    let mut first = cpu_frames(&frames[..1], &p, &params).remove(0);
    first.values.iter_mut().for_each(|v| *v = f64::NAN);
    let raw = cpu::estimate_frame(&corner, &p, &params, 1).unwrap();
    let next = accumulate(&raw, &corner, &p, &params, Some((&first, &Motion::still(p))));
    assert!(next.values.iter().all(|v| v.is_finite()), "a NaN history was carried forward");
    assert_eq!(next.values, raw.values, "without a history every pixel is its own estimate");
}

/// How far each G-buffer pixel of a `moving_wall_frames` frame moved since the one before: the wall by
/// `step` along its normal (its plane's offset grew by as much), the floor not at all.
fn wall_motion(gbuffer: &GBuffer, step: f64) -> Vec<[f32; 3]> {
    let wall_n = [0.0f32, -0.47943, 0.87758];
    gbuffer
        .normal
        .iter()
        .map(|n| if n[0] * wall_n[0] + n[1] * wall_n[1] + n[2] * wall_n[2] > 0.99 { wall_n.map(|c| c * step as f32) } else { [0.0; 3] })
        .collect()
}

#[test]
fn moving_surfaces_accumulate_on_the_gpu_as_on_the_cpu() {
    // The wall moves towards the camera each frame; given its motion, each wall pixel is carried back by
    // it, and the surroundings test tells points that moved with the pixel from those that did not.
    let Some(ctx) = gpu() else { return };
    let p = projection(W, H, G);
    let step = 0.3;
    let frames = moving_wall_frames(&p, 5, step);
    let params = AoParams { temporal_frames: 4, temporal_reach: 1.0, ..params(Method::Alchemy) };
    let moved: Vec<Vec<[f32; 3]>> =
        frames.iter().enumerate().map(|(k, (g, _))| if k == 0 { vec![[0.0; 3]; g.depth.len()] } else { wall_motion(g, step) }).collect();
    let mut cpu_out: Vec<Accumulated> = Vec::new();
    for (k, (gbuffer, motion)) in frames.iter().enumerate() {
        let raw = cpu::estimate_frame(gbuffer, &p, &params, k as u32).unwrap();
        let previous = cpu_out.last().zip(motion.as_ref());
        cpu_out.push(ao_core::cpu::temporal::accumulate_moving(&raw, gbuffer, &p, &params, previous, Some(&moved[k])));
    }
    // Without the wall's motion the wall's pixels would reproject to where it is not: they keep fewer
    // histories than with it.
    let without = cpu_frames(&frames, &p, &params);
    let kept = |a: &Accumulated| a.count.iter().filter(|c| **c > 1.5).count();
    assert!(kept(&cpu_out[4]) > kept(&without[4]) + 100, "with the motion {} kept, without {}", kept(&cpu_out[4]), kept(&without[4]));
    let gpu_out = gpu_frames_moving(&ctx, &frames, Some(&moved), &p, &params);
    for (k, (c, (g, count, _))) in cpu_out.iter().zip(&gpu_out).enumerate() {
        let worst = c.values.iter().zip(g).map(|(a, b)| (a - f64::from(*b)).abs()).fold(0.0, f64::max);
        assert!(worst < 2e-3, "frame {k}: the GPU differs by {worst}");
        let differ = c.count.iter().zip(count).filter(|(a, b)| (**a - **b).abs() > 1e-3).count();
        assert_eq!(differ, 0, "frame {k}: history lengths differ at {differ} pixels");
    }
}

#[test]
fn a_pixel_whose_surroundings_moved_starts_again() {
    // The wall of the corner moves towards the camera between two frames: without the surroundings test
    // the floor keeps its history right up to the wall, where its AO changed; with it (one AO radius)
    // the floor within reach of the wall starts again, and the floor far from it keeps its history.
    let p = projection(W, H, G);
    let frames = moving_wall_frames(&p, 2, 0.3);
    let kept = |reach: f32| {
        let params = AoParams { temporal_reach: reach, ..params(Method::Alchemy) };
        let last = cpu_frames(&frames, &p, &params).pop().unwrap();
        (0..H).map(|y| (0..W).filter(|x| last.count[(y * W + x) as usize] > 1.5).count()).collect::<Vec<usize>>()
    };
    let (without, with) = (kept(0.0), kept(1.0));
    let (all_without, all_with): (usize, usize) = (without.iter().sum(), with.iter().sum());
    assert!(all_with + 200 < all_without, "the test kept {all_with} histories of {all_without}");
    // The bottom row is floor far from the wall: it keeps its history either way.
    assert_eq!(with[(H - 1) as usize], without[(H - 1) as usize], "the far floor's histories");
    assert!(with[(H - 1) as usize] > (W as usize) / 2);
}

#[test]
fn a_history_far_from_the_current_neighbourhood_is_clipped_to_it() {
    // A history of 0 everywhere (fully occluded) over a corner whose estimate is lighter: clipped to 0
    // standard deviations it is the current 3 x 3 mean at each pixel, so the blend is mean + (A - mean) / 2;
    // unclipped (16), A / 2.
    let p = projection(W, H, G);
    let corner = synthetic::inner_corner(W + 2 * G, H + 2 * G, &p, 4.0).unwrap();
    let frames = still_frames(&corner, &p, 2);
    let raw = cpu::estimate_frame(&corner, &p, &params(Method::Alchemy), 1).unwrap();
    for clip in [0.0f32, ao_core::params::MAX_TEMPORAL_CLIP] {
        let params = AoParams { temporal_clip: clip, ..params(Method::Alchemy) };
        let mut first = cpu_frames(&frames[..1], &p, &params).remove(0);
        first.values.iter_mut().for_each(|v| *v = 0.0);
        let next = accumulate(&raw, &corner, &p, &params, Some((&first, &Motion::still(p))));
        let (x, y) = (W / 2, H / 2);
        let depth_at = |qx: u32, qy: u32| corner.depth[((qy + G) * corner.width + qx + G) as usize];
        let (mean, _) = ao_core::cpu::temporal::neighbourhood(&raw, x, y, depth_at);
        let a = raw.get(x, y);
        let history = if clip == 0.0 { mean } else { 0.0 };
        let expected = history + (a - history) / 2.0;
        let got = next.values[(y * W + x) as usize];
        assert!((got - expected).abs() < 1e-9, "clip {clip}: {got}, not {expected}");
        assert!(mean > 0.3, "the corner's estimate should be lighter than the history: {mean}");
    }
}

#[test]
fn a_view_turn_of_180_degrees_and_a_fetch_on_the_texel_cap_no_history() {
    // A view turning 40 degrees a frame: against 179 degrees a history is at most 4 frames long; 180 turns
    // the cap off, whatever the turn, and the history runs to temporal_frames. A turn too small to
    // measure caps nothing either way, and a cap below one frame is one frame.
    let base = AoParams { temporal_frames: 16, ..params(Method::Alchemy) };
    let cap = |view_deg: f32, turned: f64| ao_core::cpu::temporal::history_cap(&AoParams { temporal_view_deg: view_deg, ..base }, turned, 0.0);
    assert_eq!(cap(179.0, 40.0), 4.0);
    assert_eq!(cap(180.0, 40.0), 16.0);
    assert_eq!(cap(180.0, 114.6), 16.0);
    assert_eq!(cap(10.0, 0.0), 16.0);
    assert_eq!(cap(10.0, 30.0), 1.0);
    // A fetch halfway between texels on one axis (a variance of 0.25) against a budget of 2 texels²: 8
    // frames; on the texel, or with the budget at its largest, no cap.
    let blurred = |budget: f32, blur: f64| ao_core::cpu::temporal::history_cap(&AoParams { temporal_blur: budget, ..base }, 0.0, blur);
    assert_eq!(blurred(2.0, 0.25), 8.0);
    assert_eq!(blurred(2.0, 0.0), 16.0);
    assert_eq!(blurred(ao_core::params::MAX_TEMPORAL_BLUR, 0.5), 16.0);
    // The accumulation takes it: an orthographic camera turning 3 degrees a frame keeps every frame
    // against 180 degrees where 10 keep 3.
    let p = orthographic(W, H, G);
    let frames = turning_frames(&p, 8, 3f64.to_radians());
    let longest = |view_deg: f32| {
        let acc = cpu_frames(&frames, &p, &AoParams { temporal_view_deg: view_deg, ..base });
        acc.last().unwrap().count.iter().copied().fold(0.0f32, f32::max)
    };
    assert_eq!(longest(10.0), 3.0);
    assert_eq!(longest(180.0), 8.0);
}

#[test]
fn without_accumulation_every_frame_is_the_still_frame() {
    let p = projection(W, H, G);
    let gbuffer = synthetic::sphere_on_plane(W + 2 * G, H + 2 * G, &p).unwrap();
    for method in Method::ALL {
        let off = AoParams { temporal: Temporal::Off, ..params(method) };
        let still = cpu::estimate(&gbuffer, &p, &off).unwrap();
        assert_eq!(cpu::estimate_frame(&gbuffer, &p, &off, 7).unwrap(), still, "{method}: frame 7 without accumulation");
        // With it, frame 0 is the still frame's pattern and later frames turn it.
        let on = params(method);
        assert_eq!(cpu::estimate_frame(&gbuffer, &p, &on, 0).unwrap().values, still.values, "{method}: frame 0");
        assert_ne!(cpu::estimate_frame(&gbuffer, &p, &on, 1).unwrap().values, still.values, "{method}: frame 1 did not turn the pattern");
    }
}

#[test]
fn the_accumulation_stays_finite_and_in_range_at_the_extremes_of_its_fields() {
    // Every temporal field at both ends of its range, over a pan and a turn, on the CPU and (for the
    // extremes together) on the GPU: values finite and in [0, 1], history lengths within their cap.
    let o = orthographic(W, H, G);
    let p = projection(W, H, G);
    let sequences = [("pan", pan_frames(&o, 4), o), ("turn", turning_frames(&p, 4, 0.05), p)];
    let base = params(Method::Alchemy);
    let mut cases = vec![base];
    for (lo, hi) in [
        (AoParams { temporal_frames: 1, ..base }, AoParams { temporal_frames: 256, ..base }),
        (AoParams { temporal_tolerance: 0.0, ..base }, AoParams { temporal_tolerance: 1.0, ..base }),
        (AoParams { temporal_normal_deg: 0.0, ..base }, AoParams { temporal_normal_deg: 180.0, ..base }),
        (AoParams { temporal_view_deg: 0.1, ..base }, AoParams { temporal_view_deg: 180.0, ..base }),
        (AoParams { temporal_blur: 0.01, ..base }, AoParams { temporal_blur: 64.0, ..base }),
        (AoParams { temporal_sharpen: 0.0, ..base }, AoParams { temporal_sharpen: 16.0, ..base }),
    ] {
        cases.push(lo);
        cases.push(hi);
    }
    for params in &cases {
        params.validate().unwrap();
        for (name, frames, proj) in &sequences {
            let acc = cpu_frames(frames, proj, params);
            for (k, a) in acc.iter().enumerate() {
                let filtered = cpu::filter_accumulated(a, &frames[k].0, proj, params);
                let bad = a.values.iter().chain(&filtered.values).filter(|v| !(v.is_finite() && (0.0..=1.0).contains(*v))).count();
                assert_eq!(bad, 0, "{name}, frame {k}, {params:?}: {bad} values non-finite or out of [0, 1]");
                assert!(a.count.iter().all(|c| *c >= 0.0 && *c <= params.temporal_frames as f32), "{name}, frame {k}: a history past its cap");
            }
        }
    }
    let Some(ctx) = gpu() else { return };
    let extreme =
        AoParams { temporal_frames: 256, temporal_tolerance: 1.0, temporal_normal_deg: 180.0, temporal_view_deg: 180.0, temporal_sharpen: 16.0, ..base };
    for (name, frames, proj) in &sequences {
        for (k, (raw, count, filtered)) in gpu_frames(&ctx, frames, proj, &extreme).iter().enumerate() {
            let bad = raw.iter().chain(filtered).filter(|v| !(v.is_finite() && (0.0..=1.0).contains(*v))).count();
            assert_eq!(bad, 0, "GPU {name}, frame {k}: {bad} values non-finite or out of [0, 1]");
            assert!(count.iter().all(|c| c.is_finite() && *c >= 0.0 && *c <= 256.0));
        }
    }
}
