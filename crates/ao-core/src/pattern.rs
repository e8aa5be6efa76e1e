//! The sample pattern shared by the GPU shader and the CPU reference.
//!
//! Alchemy takes its s samples in a disk of projected radius r_px around the pixel, rotated per pixel by a hash
//! of the pixel coordinates (the hash SAO later published: `((3x) ^ (y + x·y)) · 10`, read as an angle in
//! radians). Both sides read the same two tables from here, as f32, so that they pick the same sample pixels:
//! - a unit-disk pattern per sample count: a golden-angle (Vogel) spiral, area-uniform, so that no count
//!   collapses onto one ray;
//! - `ROTATION_STEPS` rotations (cos, sin). The hash angle is reduced modulo 2π in 32-bit fixed point
//!   (`h · round(2³²/2π)`, wrapping) and rounded to the nearest table step (0.35°), which is exact integer
//!   arithmetic on both sides, where a float `cos` of an angle of 10⁶ radians is not.

use crate::params::MAX_SAMPLES;

/// Rotations in the per-pixel table.
pub const ROTATION_STEPS: u32 = 1024;
/// `round(2^32 / 2π)`: turns a radian count into a 32-bit fixed-point fraction of a turn.
pub const TURNS_PER_RADIAN_FIXED: u32 = 683_565_276;
const GOLDEN_ANGLE: f64 = 2.399_963_229_728_653;

/// Alchemy's per-pixel hash, in wrapping u32 arithmetic exactly as the WGSL computes it.
pub fn pixel_hash(x: u32, y: u32) -> u32 {
    (x.wrapping_mul(3) ^ y.wrapping_add(x.wrapping_mul(y))).wrapping_mul(10)
}

/// Index into the rotation table for the pixel at integer coordinates (x, y).
pub fn rotation_index(x: u32, y: u32) -> u32 {
    let turn_fixed = pixel_hash(x, y).wrapping_mul(TURNS_PER_RADIAN_FIXED);
    (turn_fixed.wrapping_add(1 << 21) >> 22) & (ROTATION_STEPS - 1)
}

/// The R2 sequence's two steps (Roberts 2018: the fractional parts of k/g and k/g², g the plastic
/// number), which spread the frames' (rotation, first-step offset) pairs evenly over the unit square: each
/// frame of an accumulation turns every pixel's pattern and shifts its first step by the next point.
const R2: [f64; 2] = [0.754_877_666_246_692_7, 0.569_840_290_998_053_3];

/// Frame `frame`'s turn of every pixel's rotation and shift of the horizon methods' first step, both in
/// 1/1024 steps (the rotation table's and the step offset's resolution, so both stay exact in f32); frame
/// 0 gives (0, 0): the still frame's pattern. `symmetry`: the pattern looks the same turned by 1/symmetry
/// of a turn (HBAO's evenly spaced directions, GTAO's slices, VO's mirrored pairs), so the turn spreads the
/// frames over that fraction: without it, a step near a multiple of the symmetry (R2's 0.755 is near 3/4)
/// would give GTAO's four directions almost the same pattern frame after frame.
pub fn frame_offsets(frame: u32, symmetry: u32) -> (u32, u32) {
    let at = |alpha: f64, share: f64| ((f64::from(frame) * alpha).fract() * share * 1024.0).round() as u32 & (ROTATION_STEPS - 1);
    (at(R2[0], 1.0 / f64::from(symmetry.max(1))), at(R2[1], 1.0))
}

/// Where the unit-disk pattern for `samples` samples starts in [`pattern_table`], after the rotations.
pub fn pattern_base(samples: u32) -> u32 {
    ROTATION_STEPS + samples * samples.saturating_sub(1) / 2
}

/// Most directions in one circle of the direction tables (GTAO's 16 slices take the first half of 32).
pub const MAX_DIRECTIONS: u32 = 32;

/// Where the `n` evenly spaced unit directions of [`pattern_table`] start, after the disk patterns.
pub fn circle_base(n: u32) -> u32 {
    pattern_base(MAX_SAMPLES + 1) + n * n.saturating_sub(1) / 2
}

/// The table both sides read: `ROTATION_STEPS` (cos, sin) pairs, then for s = 1..=MAX_SAMPLES the s points
/// of that count's unit-disk spiral, then for n = 1..=MAX_DIRECTIONS the n unit directions at angles
/// 2π(i + ½)/n (the horizon methods' directions, turned by the pixel's rotation as the disk is).
pub fn pattern_table() -> Vec<[f32; 2]> {
    let mut table = Vec::with_capacity(circle_base(MAX_DIRECTIONS + 1) as usize);
    for k in 0..ROTATION_STEPS {
        let angle = std::f64::consts::TAU * f64::from(k) / f64::from(ROTATION_STEPS);
        table.push([angle.cos() as f32, angle.sin() as f32]);
    }
    for s in 1..=MAX_SAMPLES {
        for i in 0..s {
            let radius = ((f64::from(i) + 0.5) / f64::from(s)).sqrt();
            let angle = f64::from(i) * GOLDEN_ANGLE;
            table.push([(radius * angle.cos()) as f32, (radius * angle.sin()) as f32]);
        }
    }
    for n in 1..=MAX_DIRECTIONS {
        for i in 0..n {
            let angle = std::f64::consts::TAU * (f64::from(i) + 0.5) / f64::from(n);
            table.push([angle.cos() as f32, angle.sin() as f32]);
        }
    }
    table
}

/// `unit` turned by the rotation `rot` (cos, sin), in f32 in the shader's order of operations.
pub fn rotate(unit: [f32; 2], rot: [f32; 2]) -> [f32; 2] {
    [unit[0] * rot[0] - unit[1] * rot[1], unit[0] * rot[1] + unit[1] * rot[0]]
}

/// A second per-pixel number, independent of the rotation: the offset in (0, 1) of the horizon methods'
/// first step, as a multiple of 1/1024 plus a half (exact in f32 on both sides).
pub fn step_jitter(x: u32, y: u32) -> f32 {
    step_jitter_shifted(x, y, 0)
}

/// `step_jitter` shifted by `shift` of 1024 steps (wrapping), as a frame of an accumulation takes it.
pub fn step_jitter_shifted(x: u32, y: u32, shift: u32) -> f32 {
    let h = (x.wrapping_mul(0x9E37_79B1) ^ y.wrapping_mul(0x85EB_CA77)).wrapping_mul(0xC2B2_AE3D);
    (((h >> 22).wrapping_add(shift) & 1023) as f32 + 0.5) * (1.0 / 1024.0)
}

/// Where a horizon method's march starts, pixels from the centre: at any direction a step this far leaves
/// the centre pixel (its offset's larger component is at least 1.3 / √2 > 0.5), as XeGTAO's 1.3 px threshold.
pub const MIN_STEP_PX: f32 = 1.3;

/// The distance in pixels of a horizon method's step at fraction `t` in [0, 1] of its march: from
/// `MIN_STEP_PX` (or the radius, when that is shorter) out to the radius, in the shader's f32 operations.
pub fn step_px(radius_px: f32, t: f32) -> f32 {
    let m = MIN_STEP_PX.min(radius_px);
    m + (radius_px - m) * t
}

/// The pixel a horizon method's step at fraction `t` of the march (`step_px`) reads along the unit direction
/// `dir`, from the centre of G-buffer pixel `pixel`, in f32 in the shader's order of operations.
pub fn march_pixel(pixel: [u32; 2], dir: [f32; 2], radius_px: f32, t: f32) -> [i32; 2] {
    let d = step_px(radius_px, t);
    let qx = (pixel[0] as f32 + 0.5) + dir[0] * d;
    let qy = (pixel[1] as f32 + 0.5) + dir[1] * d;
    [qx.floor() as i32, qy.floor() as i32]
}

/// The integer pixel the i-th sample of a pixel reads, in G-buffer coordinates, computed in f32 in the same
/// order of operations as `shaders/estimate.wgsl` so that both sides pick the same pixel. The rotation comes from
/// the pixel's coordinates in the AO image (`view_pixel`), so the pattern stays put on screen whatever the
/// guard band; the disk is centred on the same pixel in the G-buffer (`pixel`).
pub fn sample_pixel(table: &[[f32; 2]], view_pixel: [u32; 2], pixel: [u32; 2], radius_px: f32, samples: u32, i: u32) -> [i32; 2] {
    sample(table, view_pixel, pixel, radius_px, samples, i).0
}

/// The sample's pixel, as `sample_pixel`, and its offset from the pixel's centre in pixels (what the shader
/// chooses a depth-pyramid level by).
pub fn sample(table: &[[f32; 2]], view_pixel: [u32; 2], pixel: [u32; 2], radius_px: f32, samples: u32, i: u32) -> ([i32; 2], [f32; 2]) {
    sample_turned(table, rotation_index(view_pixel[0], view_pixel[1]), pixel, radius_px, samples, i)
}

/// `sample` with the rotation given by its index in the table (a frame of an accumulation turns it).
pub fn sample_turned(table: &[[f32; 2]], rotation: u32, pixel: [u32; 2], radius_px: f32, samples: u32, i: u32) -> ([i32; 2], [f32; 2]) {
    let rot = table[(rotation & (ROTATION_STEPS - 1)) as usize];
    let unit = table[(pattern_base(samples) + i) as usize];
    let [ox, oy] = rotate(unit, rot);
    let offset = [ox * radius_px, oy * radius_px];
    let qx = (pixel[0] as f32 + 0.5) + offset[0];
    let qy = (pixel[1] as f32 + 0.5) + offset[1];
    ([qx.floor() as i32, qy.floor() as i32], offset)
}

/// The most depth-pyramid levels above full resolution the estimate reads (`AoParams::depth_mips`).
pub const MAX_DEPTH_MIPS: u32 = 5;

/// The pyramid level for a sample `d` pixels away along its larger axis, with `levels` levels above full
/// resolution: 0 below 16 px, one more per doubling (SAO's floor(log2 d) - 3), as the shader's comparisons.
pub fn mip_level(d: f32, levels: u32) -> u32 {
    let (mut level, mut reach) = (0u32, 16.0f32);
    while level < levels && d >= reach {
        level += 1;
        reach *= 2.0;
    }
    level
}

/// How many levels above full resolution a pyramid over a `width` x `height` depth buffer has: halving
/// (a side of 1 stays 1) until both sides are 1, at most `MAX_DEPTH_MIPS`, as a GPU mip chain does.
pub fn mip_levels(width: u32, height: u32) -> u32 {
    let (mut levels, mut w, mut h) = (0u32, width, height);
    while levels < MAX_DEPTH_MIPS && (w > 1 || h > 1) {
        levels += 1;
        w = (w / 2).max(1);
        h = (h / 2).max(1);
    }
    levels
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn direction_circles_are_unit_and_evenly_spaced() {
        let table = pattern_table();
        for n in 1..=MAX_DIRECTIONS {
            let dirs = &table[circle_base(n) as usize..(circle_base(n) + n) as usize];
            let mut sum = [0.0f64; 2];
            for d in dirs {
                assert!((f64::from(d[0]).hypot(f64::from(d[1])) - 1.0).abs() < 1e-6);
                sum[0] += f64::from(d[0]);
                sum[1] += f64::from(d[1]);
            }
            if n >= 2 {
                assert!(sum[0].hypot(sum[1]) < 1e-5, "circle {n} does not sum to zero: {sum:?}");
            }
        }
        // GTAO's slices of n are the first half of the circle of 2n: directions and their opposites cover it.
        let c = &table[circle_base(8) as usize..];
        assert!((c[0][0] + c[4][0]).abs() < 1e-6 && (c[0][1] + c[4][1]).abs() < 1e-6);
    }

    #[test]
    fn a_horizon_march_never_steps_on_its_own_pixel() {
        // The first step of either spacing (HBAO's linear, GTAO's squared) at every budget, along every
        // direction of every pixel's rotated circle, for radii from the minimum offset up.
        let table = pattern_table();
        let mut on_centre = 0;
        for radius_px in [MIN_STEP_PX, 1.5, 2.0, 3.0, 8.0, 32.0, 100.0] {
            for steps in 1..=8u32 {
                for directions in [2u32, 3, 4, 8] {
                    for y in 0..24u32 {
                        for x in 0..24u32 {
                            let f = step_jitter(x, y) * (1.0 / steps as f32);
                            let rot = table[rotation_index(x, y) as usize];
                            for d in 0..directions {
                                let dir = rotate(table[(circle_base(directions) + d) as usize], rot);
                                for t in [f, f * f] {
                                    if march_pixel([x + 40, y + 40], dir, radius_px, t) == [x as i32 + 40, y as i32 + 40] {
                                        on_centre += 1;
                                    }
                                }
                            }
                        }
                    }
                }
            }
        }
        assert_eq!(on_centre, 0, "first steps that read the centre pixel");
        // And the last step still reaches the radius.
        assert_eq!(step_px(32.0, 1.0), 32.0);
    }

    #[test]
    fn the_step_jitter_spreads_over_the_unit_interval() {
        let values: Vec<f32> = (0..64u32).flat_map(|y| (0..64u32).map(move |x| step_jitter(x, y))).collect();
        assert!(values.iter().all(|v| *v > 0.0 && *v < 1.0));
        let mean = values.iter().map(|v| f64::from(*v)).sum::<f64>() / values.len() as f64;
        assert!((mean - 0.5).abs() < 0.02, "mean jitter {mean}");
        let below = values.iter().filter(|v| **v < 0.25).count() as f64 / values.len() as f64;
        assert!((below - 0.25).abs() < 0.03, "a quarter should lie below 0.25: {below}");
    }

    #[test]
    fn hash_follows_c_precedence() {
        // (3x) ^ (y + x*y), times 10.
        assert_eq!(pixel_hash(5, 7), ((15 ^ (7 + 35)) * 10) as u32);
        assert_eq!(pixel_hash(0, 0), 0);
    }

    #[test]
    fn rotation_matches_the_radian_angle_for_small_hashes() {
        for (x, y) in [(1u32, 2u32), (17, 3), (100, 250), (640, 360)] {
            let radians = f64::from(pixel_hash(x, y));
            let turns = (radians / std::f64::consts::TAU).rem_euclid(1.0);
            let step = f64::from(rotation_index(x, y)) / f64::from(ROTATION_STEPS);
            let diff = (turns - step).abs().min(1.0 - (turns - step).abs());
            assert!(diff <= 0.6 / f64::from(ROTATION_STEPS) + 1e-3, "pixel ({x},{y}): {turns} vs {step}");
        }
    }

    #[test]
    fn patterns_stay_in_the_unit_disk_and_spread_out() {
        let table = pattern_table();
        assert_eq!(table.len() as u32, circle_base(MAX_DIRECTIONS + 1));
        for s in 1..=MAX_SAMPLES {
            let base = pattern_base(s) as usize;
            let points = &table[base..base + s as usize];
            let mut mean = [0.0f64; 2];
            for p in points {
                let r2 = p[0] * p[0] + p[1] * p[1];
                assert!(r2 <= 1.0 && r2 > 0.0);
                mean[0] += f64::from(p[0]) / f64::from(s);
                mean[1] += f64::from(p[1]) / f64::from(s);
            }
            if s >= 4 {
                assert!(mean[0].hypot(mean[1]) < 0.3, "pattern {s} is lopsided: {mean:?}");
            }
        }
    }
}
