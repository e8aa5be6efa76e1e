//! Image-based light with the split sum (Karis 2013, "Real Shading in Unreal Engine 4"): the GGX
//! microfacet BRDF with Smith's height-correlated visibility (glTF 2.0, Appendix B), the two-channel table
//! of its directional albedo, and the environment prefiltered by the GGX lobe into a chain of
//! equirectangular levels, one roughness each.
//!
//! The table holds, per (n·v, perceptual roughness p), A and B with ∫ f cos θ_l dω = F0·A + B for
//! Schlick's Fresnel, integrated with Hammersley points importance-sampled from GGX (α = p²) and cut at
//! the horizon. `directional_albedo` integrates the same BRDF by deterministic quadrature over the half
//! vectors in f64, so that the table is checked against a sum that shares none of its sampling.
//!
//! The prefiltered level k of L holds, per direction r, the environment averaged over the GGX lobe of
//! roughness k / (L − 1) around r, with n = v = r (Karis's assumption) and weight n·l, read from the
//! box-filtered source at the level each sample's solid angle asks for (filtered importance sampling,
//! Křivánek and Colbert 2008), so that a bright sun in the map does not turn into speckles.

use std::f64::consts::PI;

use glam::DVec3;
use rayon::prelude::*;

/// Rows and columns of the table (n·v across, roughness down).
pub const BRDF_TABLE_SIZE: usize = 32;
/// Points per texel of the table.
const BRDF_TABLE_SAMPLES: u32 = 16384;
/// Levels of the prefiltered chain, the map itself included (roughness 0).
pub const PREFILTER_LEVELS: usize = 6;
/// GGX points per texel of a prefiltered level.
const PREFILTER_SAMPLES: u32 = 96;
/// The smallest perceptual roughness the shading uses, as most engines clamp it (a singular lobe
/// otherwise).
pub const MIN_ROUGHNESS: f64 = 0.045;

/// The i-th of n Hammersley points in the unit square.
pub fn hammersley(i: u32, n: u32) -> (f64, f64) {
    (f64::from(i) / f64::from(n), f64::from(i.reverse_bits()) / 4_294_967_296.0)
}

/// GGX's normal distribution D(h) for α = p².
pub fn ggx_d(n_dot_h: f64, alpha: f64) -> f64 {
    let a2 = alpha * alpha;
    let d = n_dot_h * n_dot_h * (a2 - 1.0) + 1.0;
    a2 / (PI * d * d)
}

/// Smith's height-correlated visibility V = G / (4 n·l n·v) for GGX (glTF 2.0 Appendix B).
pub fn smith_visibility(n_dot_v: f64, n_dot_l: f64, alpha: f64) -> f64 {
    let a2 = alpha * alpha;
    let gv = n_dot_l * (n_dot_v * n_dot_v * (1.0 - a2) + a2).sqrt();
    let gl = n_dot_v * (n_dot_l * n_dot_l * (1.0 - a2) + a2).sqrt();
    let sum = gv + gl;
    if sum > 0.0 {
        0.5 / sum
    } else {
        0.0
    }
}

/// A half vector drawn from GGX's D(h) cos θ_h around +z for the point (u1, u2) of the unit square.
pub fn sample_ggx(u1: f64, u2: f64, alpha: f64) -> DVec3 {
    let phi = 2.0 * PI * u1;
    let cos_theta = ((1.0 - u2) / (1.0 + (alpha * alpha - 1.0) * u2)).max(0.0).sqrt();
    let sin_theta = (1.0 - cos_theta * cos_theta).max(0.0).sqrt();
    DVec3::new(sin_theta * phi.cos(), sin_theta * phi.sin(), cos_theta)
}

/// Two unit vectors perpendicular to `n` and to each other.
pub fn basis(n: DVec3) -> (DVec3, DVec3) {
    let up = if n.z.abs() < 0.999 { DVec3::Z } else { DVec3::X };
    let t = up.cross(n).normalize();
    (t, n.cross(t))
}

/// (A, B) of the split sum at `n_dot_v` and perceptual roughness `roughness` by importance sampling
/// `samples` Hammersley points (how the table is made). Two things make the points go further than plain
/// GGX sampling: each φ_h's points stop where l would pass below the horizon (with v = (s, 0, c), n·l =
/// √(s² cos² φ + c²) cos(2θ_h − ψ), ψ = atan2(s cos φ, c), so l is above it for θ_h < ψ / 2 + π / 4), their
/// weight scaled by the share of the GGX distribution kept. Without the cut the horizon is a jump in the
/// integrand that low-discrepancy points cross slowly: at n·v = 0.016 the plain points erred 1.1e-3 with
/// 65536 a texel, the cut ones 6.5e-4 with as many (4.8e-4 with twice). (Folding φ_h onto the half circle
/// the integrand's symmetry allows made the Hammersley points biased by 2e-3 there: not done.)
fn split_sum_sampled(n_dot_v: f64, roughness: f64, samples: u32) -> (f64, f64) {
    let alpha = roughness * roughness;
    let a2 = alpha * alpha;
    let s = (1.0 - n_dot_v * n_dot_v).max(0.0).sqrt();
    let v = DVec3::new(s, 0.0, n_dot_v);
    let (mut a, mut b) = (0.0, 0.0);
    for i in 0..samples {
        let (u1, t) = hammersley(i, samples);
        let (sin_phi, cos_phi) = (2.0 * PI * u1).sin_cos();
        // cos² θ_max = (1 − sin ψ) / 2, and its GGX CDF value (the inverse of `sample_ggx`'s mapping).
        let c2 = 0.5 * (1.0 - s * cos_phi / (s * s * cos_phi * cos_phi + n_dot_v * n_dot_v).sqrt());
        let kept = (1.0 - c2) / (1.0 + c2 * (a2 - 1.0));
        let u2 = t * kept;
        let cos_theta = ((1.0 - u2) / (1.0 + (a2 - 1.0) * u2)).max(0.0).sqrt();
        let sin_theta = (1.0 - cos_theta * cos_theta).max(0.0).sqrt();
        let h = DVec3::new(sin_theta * cos_phi, sin_theta * sin_phi, cos_theta);
        let l = 2.0 * v.dot(h) * h - v;
        let (n_dot_l, n_dot_h, v_dot_h) = (l.z, h.z, v.dot(h).max(0.0));
        if n_dot_l > 0.0 && n_dot_h > 0.0 {
            // f cos / pdf with pdf = D n·h / (4 v·h): the D cancels.
            let weight = kept * smith_visibility(n_dot_v, n_dot_l, alpha) * 4.0 * n_dot_l * v_dot_h / n_dot_h;
            let fc = (1.0 - v_dot_h).powi(5);
            a += (1.0 - fc) * weight;
            b += fc * weight;
        }
    }
    (a / f64::from(samples), b / f64::from(samples))
}

/// (A, B) with F0·A + B = ∫ f(v, l) cos θ_l dω for GGX with Smith's height-correlated visibility and
/// Schlick's Fresnel, by midpoint quadrature in f64 over the hemisphere of half vectors h (`theta_steps`
/// by 4·`theta_steps` cells, evenly spaced in θ_h and φ_h; dω_l = 4 v·h dω_h), l the reflection of v about
/// h, cells whose l lies below the horizon left out. Independent of the table's sampling: the reference it
/// is tested against. The quadrature runs over h rather than l because at grazing n·v the lobe in l is
/// squeezed across the plane of incidence to about 2 (n·v) α radians, finer than any affordable grid in l,
/// while in h it keeps its width α.
pub fn directional_albedo(n_dot_v: f64, roughness: f64, theta_steps: usize) -> (f64, f64) {
    let alpha = roughness.max(1e-4).powi(2);
    let v = DVec3::new((1.0 - n_dot_v * n_dot_v).max(0.0).sqrt(), 0.0, n_dot_v);
    let phi_steps = 4 * theta_steps;
    let d_theta = 0.5 * PI / theta_steps as f64;
    let d_phi = 2.0 * PI / phi_steps as f64;
    let (mut a, mut b) = (0.0, 0.0);
    for i in 0..theta_steps {
        let theta = (i as f64 + 0.5) * d_theta;
        let (sin_t, cos_t) = theta.sin_cos();
        for j in 0..phi_steps {
            let phi = (j as f64 + 0.5) * d_phi;
            let h = DVec3::new(sin_t * phi.cos(), sin_t * phi.sin(), cos_t);
            let v_dot_h = v.dot(h);
            let l = 2.0 * v_dot_h * h - v;
            if v_dot_h <= 0.0 || l.z <= 0.0 {
                continue;
            }
            let f = ggx_d(cos_t, alpha) * smith_visibility(n_dot_v, l.z, alpha);
            let d_omega_l = 4.0 * v_dot_h * sin_t * d_theta * d_phi;
            let fc = (1.0 - v_dot_h).powi(5);
            a += (1.0 - fc) * f * l.z * d_omega_l;
            b += fc * f * l.z * d_omega_l;
        }
    }
    (a, b)
}

/// The split sum's table: `BRDF_TABLE_SIZE`² texels of (A, B), n·v = (i + ½) / size across, perceptual
/// roughness = (j + ½) / size down. Made once per process.
pub fn brdf_table() -> &'static [[f32; 2]] {
    static TABLE: std::sync::OnceLock<Vec<[f32; 2]>> = std::sync::OnceLock::new();
    TABLE.get_or_init(|| {
        let n = BRDF_TABLE_SIZE;
        (0..n * n)
            .into_par_iter()
            .map(|k| {
                let (i, j) = (k % n, k / n);
                // Where the horizon cuts the lobe (n·v below 0.16) the points converge slowest: four times as many.
                let samples = if i < 5 { 4 * BRDF_TABLE_SAMPLES } else { BRDF_TABLE_SAMPLES };
                let (a, b) = split_sum_sampled((i as f64 + 0.5) / n as f64, (j as f64 + 0.5) / n as f64, samples);
                [a as f32, b as f32]
            })
            .collect()
    })
}

/// The BRDF table's (A, B) at (n·v, roughness), bilinear between texel centres as the GPU samples it.
pub fn brdf_at(n_dot_v: f64, roughness: f64) -> [f64; 2] {
    let (t, n) = (brdf_table(), BRDF_TABLE_SIZE);
    let texel = |c: f64| (c * n as f64 - 0.5).clamp(0.0, (n - 1) as f64);
    let (x, y) = (texel(n_dot_v), texel(roughness));
    let (x0, y0) = (x.floor() as usize, y.floor() as usize);
    let (x1, y1) = ((x0 + 1).min(n - 1), (y0 + 1).min(n - 1));
    let (fx, fy) = (x - x0 as f64, y - y0 as f64);
    let v = |i: usize, j: usize, c: usize| f64::from(t[j * n + i][c]);
    [0, 1].map(|c| (v(x0, y0, c) * (1.0 - fx) + v(x1, y0, c) * fx) * (1.0 - fy) + (v(x0, y1, c) * (1.0 - fx) + v(x1, y1, c) * fx) * fy)
}

/// One level of an equirectangular map: linear RGB, row-major, top row up.
#[derive(Clone, Debug, PartialEq)]
pub struct Level {
    pub width: u32,
    pub height: u32,
    pub texels: Vec<[f32; 3]>,
}

/// The direction of map coordinates (u, v) in [0, 1]² (`model::environment`'s mapping).
pub fn direction_of(u: f64, v: f64) -> DVec3 {
    let phi = (u - 0.5) * 2.0 * PI;
    let theta = v * PI;
    DVec3::new(theta.sin() * phi.sin(), theta.cos(), -theta.sin() * phi.cos())
}

/// The map coordinates of unit direction `d`.
pub fn coordinates_of(d: DVec3) -> (f64, f64) {
    (d.x.atan2(-d.z) / (2.0 * PI) + 0.5, d.y.clamp(-1.0, 1.0).acos() / PI)
}

impl Level {
    /// Bilinear lookup at map coordinates (u, v): u wraps, v clamps (as the GPU's sampler).
    pub fn sample(&self, u: f64, v: f64) -> DVec3 {
        let (w, h) = (self.width as i64, self.height as i64);
        let x = u * w as f64 - 0.5;
        let y = (v * h as f64 - 0.5).clamp(0.0, (h - 1) as f64);
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let texel = |xi: i64, yi: i64| {
            let t = self.texels[(yi.clamp(0, h - 1) * w + xi.rem_euclid(w)) as usize];
            DVec3::new(f64::from(t[0]), f64::from(t[1]), f64::from(t[2]))
        };
        let (x0, y0) = (x0 as i64, y0 as i64);
        let top = texel(x0, y0) * (1.0 - fx) + texel(x0 + 1, y0) * fx;
        let bottom = texel(x0, y0 + 1) * (1.0 - fx) + texel(x0 + 1, y0 + 1) * fx;
        top * (1.0 - fy) + bottom * fy
    }

    /// Half the width and height (at least 1), each texel the mean of the four it covers.
    pub fn halved(&self) -> Level {
        let (w2, h2) = ((self.width / 2).max(1), (self.height / 2).max(1));
        let mut texels = Vec::with_capacity((w2 * h2) as usize);
        for y in 0..h2 {
            for x in 0..w2 {
                let mut acc = [0.0f32; 3];
                for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                    let (sx, sy) = ((2 * x + dx).min(self.width - 1), (2 * y + dy).min(self.height - 1));
                    let t = self.texels[(sy * self.width + sx) as usize];
                    for k in 0..3 {
                        acc[k] += 0.25 * t[k];
                    }
                }
                texels.push(acc);
            }
        }
        Level { width: w2, height: h2, texels }
    }
}

/// How many levels a map of `width` x `height` gets: `PREFILTER_LEVELS`, fewer where halving would run
/// out of texels.
pub fn level_count(width: u32, height: u32) -> usize {
    let halvings = width.min(height).max(1).ilog2() as usize;
    (halvings + 1).min(PREFILTER_LEVELS)
}

/// The perceptual roughness prefiltered into level `k` of `levels`.
pub fn level_roughness(k: usize, levels: usize) -> f64 {
    if levels <= 1 {
        0.0
    } else {
        k as f64 / (levels - 1) as f64
    }
}

/// The prefiltered chain of `base`: level 0 is `base` itself; level k (half the size of level k − 1)
/// the environment through the GGX lobe of roughness `level_roughness(k, levels)`.
pub fn prefilter(base: &Level) -> Vec<Level> {
    let levels = level_count(base.width, base.height);
    // The box-filtered pyramid the samples read, by their footprint.
    let mut pyramid = vec![base.clone()];
    while pyramid.last().is_some_and(|l| l.width > 1 || l.height > 1) {
        let next = pyramid.last().map(Level::halved);
        pyramid.extend(next);
    }
    let texel_solid_angle = 4.0 * PI / (f64::from(base.width) * f64::from(base.height));
    let mut chain = vec![base.clone()];
    for k in 1..levels {
        let (width, height) = ((base.width >> k).max(1), (base.height >> k).max(1));
        let alpha = level_roughness(k, levels).powi(2);
        let texels = (0..width * height)
            .into_par_iter()
            .map(|t| {
                let (x, y) = (t % width, t / width);
                let r = direction_of((f64::from(x) + 0.5) / f64::from(width), (f64::from(y) + 0.5) / f64::from(height));
                let (tx, ty) = basis(r);
                let (mut sum, mut weight) = (DVec3::ZERO, 0.0);
                for i in 0..PREFILTER_SAMPLES {
                    let (u1, u2) = hammersley(i, PREFILTER_SAMPLES);
                    let hl = sample_ggx(u1, u2, alpha);
                    let h = tx * hl.x + ty * hl.y + r * hl.z;
                    let l = 2.0 * r.dot(h) * h - r;
                    let n_dot_l = r.dot(l);
                    if n_dot_l <= 0.0 {
                        continue;
                    }
                    // With n = v, the pdf of l is D / 4; one sample stands for 1 / (count · pdf) steradians.
                    let pdf = ggx_d(hl.z, alpha) / 4.0;
                    let sample_solid_angle = 1.0 / (f64::from(PREFILTER_SAMPLES) * pdf.max(1e-12));
                    let lod = (0.5 * (sample_solid_angle / texel_solid_angle).log2() + 1.0).clamp(0.0, (pyramid.len() - 1) as f64);
                    let (u, v) = coordinates_of(l);
                    let (lo, frac) = (lod.floor() as usize, lod.fract());
                    let mut c = pyramid[lo].sample(u, v);
                    if frac > 0.0 && lo + 1 < pyramid.len() {
                        c = c * (1.0 - frac) + pyramid[lo + 1].sample(u, v) * frac;
                    }
                    sum += c * n_dot_l;
                    weight += n_dot_l;
                }
                let c = if weight > 0.0 { sum / weight } else { DVec3::ZERO };
                [c.x as f32, c.y as f32, c.z as f32]
            })
            .collect();
        chain.push(Level { width, height, texels });
    }
    chain
}

/// Reading a chain as the shading does: level `roughness · (levels − 1)`, blended between the two
/// nearest, each sampled bilinearly.
pub fn sample_chain(chain: &[Level], d: DVec3, roughness: f64) -> DVec3 {
    let (u, v) = coordinates_of(d);
    let lod = (roughness.clamp(0.0, 1.0) * (chain.len().max(1) - 1) as f64).clamp(0.0, (chain.len().max(1) - 1) as f64);
    let (lo, frac) = (lod.floor() as usize, lod.fract());
    let c = chain[lo].sample(u, v);
    if frac > 0.0 && lo + 1 < chain.len() {
        c * (1.0 - frac) + chain[lo + 1].sample(u, v) * frac
    } else {
        c
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The table against the f64 quadrature of the same BRDF, at texel centres over the roughnesses where
    /// the lobe is wide enough for the quadrature's cells (p >= 0.2), grazing columns included: within
    /// 1e-3 everywhere. Below n·v = 0.15 the quadrature takes twice the cells (it converges as 1 / steps
    /// there: 800 steps lie within 1e-4 of 4 million of the table's points).
    #[test]
    fn the_brdf_table_matches_an_f64_quadrature_within_1e_3() {
        let table = brdf_table();
        let n = BRDF_TABLE_SIZE;
        let cells: Vec<(usize, usize)> = [6, 10, 14, 20, 26, 31].into_iter().flat_map(|j| [0, 1, 3, 4, 6, 10, 15, 20, 25, 31].map(|i| (i, j))).collect();
        let errors: Vec<(bool, f64)> = cells
            .par_iter()
            .map(|&(i, j)| {
                let (n_dot_v, roughness) = ((i as f64 + 0.5) / n as f64, (j as f64 + 0.5) / n as f64);
                let grazing = n_dot_v < 0.15;
                let (a, b) = directional_albedo(n_dot_v, roughness, if grazing { 800 } else { 400 });
                let t = table[j * n + i];
                let err = (f64::from(t[0]) - a).abs().max((f64::from(t[1]) - b).abs());
                assert!(err < 1e-3, "n·v {n_dot_v:.3}, roughness {roughness:.3}: table ({}, {}), quadrature ({a:.5}, {b:.5})", t[0], t[1]);
                (grazing, err)
            })
            .collect();
        let worst = |g: bool| errors.iter().filter(|e| e.0 == g).map(|e| e.1).fold(0.0, f64::max);
        println!("largest difference from the quadrature: {:.2e} from n·v 0.15, {:.2e} below", worst(false), worst(true));
    }

    /// The table's A + B is the single-scattering albedo: never above 1, near 1 for a smooth surface and
    /// well below it for a rough one (the energy multiple scattering would return).
    #[test]
    fn the_single_scattering_albedo_never_exceeds_one_and_loses_energy_when_rough() {
        let table = brdf_table();
        let n = BRDF_TABLE_SIZE;
        for t in table {
            assert!(t[0] >= 0.0 && t[1] >= 0.0 && t[0] + t[1] <= 1.0 + 1e-3, "{t:?}");
        }
        let albedo = |i: usize, j: usize| table[j * n + i][0] + table[j * n + i][1];
        assert!(albedo(n / 2, 2) > 0.95, "smooth: {}", albedo(n / 2, 2));
        assert!(albedo(n / 2, n - 1) < 0.85, "rough: {}", albedo(n / 2, n - 1));
    }

    #[test]
    fn a_uniform_environment_prefilters_to_itself_at_every_level() {
        let base = Level { width: 64, height: 32, texels: vec![[1.0, 1.0, 1.0]; 64 * 32] };
        let chain = prefilter(&base);
        assert_eq!(chain.len(), PREFILTER_LEVELS);
        for (k, level) in chain.iter().enumerate() {
            assert_eq!((level.width, level.height), (64 >> k, 32 >> k));
            for t in &level.texels {
                assert!((t[0] - 1.0).abs() < 1e-2, "level {k}: {t:?}");
            }
        }
    }

    /// A small bright patch: the smooth levels keep it small and bright, the rough ones spread it, and
    /// every level keeps about the patch's power (the lobe's weights sum to one).
    #[test]
    fn prefiltering_spreads_a_bright_patch_by_roughness_and_keeps_its_power() {
        let (w, h) = (128u32, 64u32);
        let patch = DVec3::new(0.3, 0.5, -0.8).normalize();
        let texels = (0..w * h)
            .map(|t| {
                let d = direction_of((f64::from(t % w) + 0.5) / f64::from(w), (f64::from(t / w) + 0.5) / f64::from(h));
                if d.dot(patch) > 0.97 {
                    [50.0, 50.0, 50.0]
                } else {
                    [0.1, 0.1, 0.1]
                }
            })
            .collect();
        let chain = prefilter(&Level { width: w, height: h, texels });
        let power = |l: &Level| {
            let mut sum = 0.0;
            for y in 0..l.height {
                let theta = (f64::from(y) + 0.5) / f64::from(l.height) * PI;
                for x in 0..l.width {
                    sum += f64::from(l.texels[(y * l.width + x) as usize][0]) * theta.sin();
                }
            }
            sum * 2.0 * PI * PI / f64::from(l.width * l.height)
        };
        let p0 = power(&chain[0]);
        let at = |k: usize, d: DVec3| sample_chain(&chain, d, level_roughness(k, chain.len())).x;
        let away = DVec3::new(-0.3, 0.5, 0.8).normalize();
        for (k, level) in chain.iter().enumerate().skip(1) {
            let p = power(level);
            assert!((p / p0 - 1.0).abs() < 0.1, "level {k}: power {p} against {p0}");
            assert!(at(k, patch) > at(k, away), "level {k}");
        }
        assert!(at(1, patch) > 3.0 * at(chain.len() - 1, patch), "{} {}", at(1, patch), at(chain.len() - 1, patch));
    }
}
