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

/// Where the unit-disk pattern for `samples` samples starts in [`pattern_table`], after the rotations.
pub fn pattern_base(samples: u32) -> u32 {
    ROTATION_STEPS + samples * samples.saturating_sub(1) / 2
}

/// The table both sides read: `ROTATION_STEPS` (cos, sin) pairs, then for s = 1..=MAX_SAMPLES the s points
/// of that count's unit-disk spiral.
pub fn pattern_table() -> Vec<[f32; 2]> {
    let mut table = Vec::with_capacity(pattern_base(MAX_SAMPLES + 1) as usize);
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
    table
}

/// The integer pixel the i-th sample of a pixel reads, in G-buffer coordinates, computed in f32 in the same
/// order of operations as `ao_estimate.wgsl` so that both sides pick the same pixel. The rotation comes from
/// the pixel's coordinates in the AO image (`view_pixel`), so the pattern stays put on screen whatever the
/// guard band; the disk is centred on the same pixel in the G-buffer (`pixel`).
pub fn sample_pixel(table: &[[f32; 2]], view_pixel: [u32; 2], pixel: [u32; 2], radius_px: f32, samples: u32, i: u32) -> [i32; 2] {
    sample(table, view_pixel, pixel, radius_px, samples, i).0
}

/// The sample's pixel, as `sample_pixel`, and its offset from the pixel's centre in pixels (what the shader
/// chooses a depth-pyramid level by).
pub fn sample(table: &[[f32; 2]], view_pixel: [u32; 2], pixel: [u32; 2], radius_px: f32, samples: u32, i: u32) -> ([i32; 2], [f32; 2]) {
    let rot = table[rotation_index(view_pixel[0], view_pixel[1]) as usize];
    let unit = table[(pattern_base(samples) + i) as usize];
    let ox = unit[0] * rot[0] - unit[1] * rot[1];
    let oy = unit[0] * rot[1] + unit[1] * rot[0];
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
        assert_eq!(table.len() as u32, pattern_base(MAX_SAMPLES + 1));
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
