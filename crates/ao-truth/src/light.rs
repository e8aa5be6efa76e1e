//! Light arriving at each pixel through lobes the caller draws, with the visibility of the scene: the
//! integral a lit reference needs (`∫ f(ω) L(ω) V_r(ω) cos θ dω` for a BRDF f and an environment L), while
//! the tracer knows neither. For every ray the caller's lobe gives a direction and the weight
//! `f cos θ / pdf` (RGB), and the caller's environment the radiance from that direction; the ray counts
//! where it travels `radius` without a hit. The same rays, every one counted, give the unoccluded integral,
//! so that the two differ only by visibility and not by noise.

use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use glam34::Vec3A;
use rayon::prelude::*;

use crate::integrate::{with_scene, Rng};
use crate::{Sample, Tracer, MIN_SPP};

/// What the integral draws at each pixel.
pub trait Lobes: Sync {
    /// How many lobes each pixel has (a diffuse and a specular one, say); each gets its own rays and sums.
    fn count(&self) -> usize;
    /// A direction of lobe `lobe` at pixel `pixel` for the point `(u1, u2)` of the unit square, and its
    /// weight `f cos θ / pdf` per channel; `None` where the draw falls outside the surface's hemisphere
    /// (the ray carries nothing).
    fn draw(&self, pixel: usize, lobe: usize, u1: f32, u2: f32) -> Option<([f32; 3], [f32; 3])>;
    /// The radiance arriving from direction `dir` when nothing blocks it.
    fn radiance(&self, dir: [f32; 3]) -> [f32; 3];
}

/// One pixel's light per lobe with and without visibility, and its standard error.
type PixelLight = (Vec<[f64; 3]>, Vec<[f64; 3]>, f64);

/// Per pixel and lobe, the light the lobe gathers with visibility (`seen`) and without (`open`), RGB;
/// zeros where there is no geometry.
#[derive(Clone, Debug, PartialEq)]
pub struct Light {
    /// `[pixel][lobe]`.
    pub seen: Vec<Vec<[f64; 3]>>,
    pub open: Vec<Vec<[f64; 3]>>,
    /// The standard error of each pixel's seen light summed over lobes, by channel's mean.
    pub std_error: Vec<f64>,
    /// Rays per pixel and lobe.
    pub spp: u32,
    pub rays: u64,
    pub seconds: f64,
}

/// Integrates `lobes` at every pixel (`None`: no geometry) with `spp` rays a lobe, each blocked by a hit
/// within `radius`; deterministic for `seed`.
pub fn integrate_light(tracer: &Tracer, pixels: &[Option<Sample>], lobes: &dyn Lobes, radius: f32, spp: u32, seed: u64) -> Light {
    with_scene(tracer, None, |scene, _| {
        let start = Instant::now();
        let rays = AtomicU64::new(0);
        let scale = tracer.scale;
        let n = spp.max(MIN_SPP);
        let lobe_count = lobes.count();
        let results: Vec<PixelLight> = pixels
            .par_iter()
            .enumerate()
            .map(|(i, px)| {
                let (mut seen, mut open) = (vec![[0.0f64; 3]; lobe_count], vec![[0.0f64; 3]; lobe_count]);
                let Some(px) = px else { return (seen, open, 0.0) };
                let normal = Vec3A::from(px.normal).normalize_or_zero();
                if normal == Vec3A::ZERO {
                    return (seen, open, 0.0);
                }
                let origin = Vec3A::from(px.position) + normal * (scale * 1e-6 + px.depth.abs() * 1e-5);
                let mut rng = Rng::new(seed, i as u64, 0);
                // Per ray, the seen light summed over the lobes' k-th rays, for the standard error.
                let (mut sum, mut sum_sq) = (0.0f64, 0.0f64);
                let mut per_ray = vec![0.0f64; n as usize];
                for lobe in 0..lobe_count {
                    for (k, ray_sum) in per_ray.iter_mut().enumerate() {
                        // Stratified in the second coordinate, as the AO reference is.
                        let (u1, u2) = (rng.unit(), (k as f32 + rng.unit()) / n as f32);
                        let Some((dir, weight)) = lobes.draw(i, lobe, u1, u2) else { continue };
                        let d = Vec3A::from(dir);
                        // Directions below the geometric surface are blocked by it.
                        if d.dot(normal) <= 0.0 {
                            continue;
                        }
                        let light = lobes.radiance(dir);
                        let blocked = scene.occluded(origin, d, radius);
                        let mut term = 0.0;
                        for c in 0..3 {
                            let v = f64::from(weight[c]) * f64::from(light[c]);
                            open[lobe][c] += v;
                            if !blocked {
                                seen[lobe][c] += v;
                                term += v / 3.0;
                            }
                        }
                        *ray_sum += term;
                    }
                }
                rays.fetch_add(u64::from(n) * lobe_count as u64, Ordering::Relaxed);
                for t in &per_ray {
                    sum += t;
                    sum_sq += t * t;
                }
                let count = f64::from(n);
                let mean = sum / count;
                let spread = ((sum_sq / count - mean * mean).max(0.0) / (count - 1.0).max(1.0)).sqrt();
                for lobe in 0..lobe_count {
                    for c in 0..3 {
                        seen[lobe][c] /= count;
                        open[lobe][c] /= count;
                    }
                }
                (seen, open, spread)
            })
            .collect();
        let mut light = Light { seen: Vec::new(), open: Vec::new(), std_error: Vec::new(), spp: n, rays: 0, seconds: 0.0 };
        for (seen, open, error) in results {
            light.seen.push(seen);
            light.open.push(open);
            light.std_error.push(error);
        }
        light.rays = rays.into_inner();
        light.seconds = start.elapsed().as_secs_f64();
        light
    })
}
