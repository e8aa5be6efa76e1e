//! The Monte Carlo integration over each pixel's hemisphere, progressive and deterministic for a seed.

use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use glam34::Vec3A;
use rayon::prelude::*;

use crate::seen::DepthView;
use crate::tracer::{embree_scene, EmbreeRays, Rays, Tracer};
use crate::{Kind, Reference, Sample, TruthParams, MIN_SPP};

/// The whole scene as a reference sees it: the solid set, the cut-out set, and, for `integrate_seen`, the
/// depth buffer that decides which hits count.
pub(crate) struct Scene<'a> {
    tracer: &'a Tracer,
    solid: Option<&'a dyn Rays>,
    cut: Option<&'a dyn Rays>,
    seen: Option<&'a DepthView<'a>>,
}

impl Scene<'_> {
    /// The first hit in `set` within `tmax` that counts: solid where it is met and, with a depth view,
    /// seen by the camera; rays go on through the others.
    fn first_counted(&self, set: &dyn Rays, origin: Vec3A, dir: Vec3A, tmax: f32) -> Option<f32> {
        let mut tmin = 0.0f32;
        // A bound on the surfaces one ray may pass through, so a degenerate case cannot loop for ever.
        for _ in 0..256 {
            let (t, id) = set.closest(origin, dir, tmin, tmax)?;
            let seen = self.seen.is_none_or(|view| view.sees((origin + dir * t).to_array()));
            if seen && self.tracer.solid_at(id, origin, dir, t) {
                return Some(t);
            }
            // Step past this surface: a relative step, and an absolute one near the origin.
            tmin = t + (t * 1e-6).max(self.tracer.scale * 1e-7);
        }
        None
    }

    fn first_hit(&self, origin: Vec3A, dir: Vec3A, tmax: f32) -> Option<f32> {
        let solid = self.solid.and_then(|set| if self.seen.is_none() { set.first_hit(origin, dir, tmax) } else { self.first_counted(set, origin, dir, tmax) });
        let reach = solid.unwrap_or(tmax);
        let cut = self.cut.and_then(|set| self.first_counted(set, origin, dir, reach));
        cut.or(solid)
    }

    pub(crate) fn occluded(&self, origin: Vec3A, dir: Vec3A, tmax: f32) -> bool {
        if self.seen.is_some() {
            return self.first_hit(origin, dir, tmax).is_some();
        }
        self.solid.is_some_and(|set| set.occluded(origin, dir, tmax)) || self.cut.is_some_and(|set| self.first_counted(set, origin, dir, tmax).is_some())
    }
}

/// SplitMix64: small, fast, and good enough to seed and draw sample directions.
pub(crate) struct Rng(u64);

impl Rng {
    pub(crate) fn new(seed: u64, pixel: u64, pass: u64) -> Self {
        let mut r = Rng(seed ^ pixel.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ pass.wrapping_mul(0xD1B5_4A32_D192_ED03));
        r.next();
        r
    }
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub(crate) fn unit(&mut self) -> f32 {
        (self.next() >> 40) as f32 * (1.0 / (1u64 << 24) as f32)
    }
}

/// A unit vector perpendicular to `n`, and the third axis.
fn basis(n: Vec3A) -> (Vec3A, Vec3A) {
    let helper = if n.x.abs() < 0.9 { Vec3A::X } else { Vec3A::Y };
    let t = n.cross(helper).normalize();
    (t, n.cross(t))
}

/// Integrates every pixel (`None`: no geometry, A = 1) against the whole scene. `progress(done_spp,
/// total_spp)` is called after each pass. With Embree, its BVHs are built here first
/// (`Reference::bvh_seconds`).
pub fn integrate(tracer: &Tracer, pixels: &[Option<Sample>], params: &TruthParams, progress: impl FnMut(u32, u32)) -> Reference {
    integrate_seen(tracer, pixels, params, None, progress)
}

/// As `integrate`, but with `view`, against only what that depth buffer holds: a hit counts where the
/// camera sees it (`DepthView::sees`), and rays pass through the surfaces it cannot see. The same seed
/// draws the same rays as `integrate`, so where every surface is seen the two agree exactly.
pub fn integrate_seen(tracer: &Tracer, pixels: &[Option<Sample>], params: &TruthParams, view: Option<&DepthView>, progress: impl FnMut(u32, u32)) -> Reference {
    with_scene(tracer, view, |scene, bvh_seconds| Reference { bvh_seconds, ..integrate_with(scene, pixels, params, progress) })
}

/// Runs `f` on the scene as a reference sees it, with `view` deciding which hits count, and the seconds
/// its BVHs took to build here (Embree's; obvhs's were built with the tracer: 0).
pub(crate) fn with_scene<R>(tracer: &Tracer, view: Option<&DepthView>, f: impl FnOnce(&Scene, f64) -> R) -> R {
    if let Some([solid, cut]) = &tracer.obvhs {
        let scene = Scene { tracer, solid: solid.as_ref().map(|s| s as &dyn Rays), cut: cut.as_ref().map(|s| s as &dyn Rays), seen: view };
        return f(&scene, 0.0);
    }
    let build = Instant::now();
    let device = embree::Device::new();
    let solid_scene = (!tracer.solid_ids.is_empty()).then(|| embree_scene(&device, &tracer.source, &tracer.solid_ids));
    let cut_scene = (!tracer.cut_ids.is_empty()).then(|| embree_scene(&device, &tracer.source, &tracer.cut_ids));
    let solid = solid_scene.as_ref().map(|s| EmbreeRays { scene: s.commit(), source: &tracer.solid_ids });
    let cut = cut_scene.as_ref().map(|s| EmbreeRays { scene: s.commit(), source: &tracer.cut_ids });
    let bvh_seconds = build.elapsed().as_secs_f64();
    let scene = Scene { tracer, solid: solid.as_ref().map(|s| s as &dyn Rays), cut: cut.as_ref().map(|s| s as &dyn Rays), seen: view };
    f(&scene, bvh_seconds)
}

fn integrate_with(scene: &Scene, pixels: &[Option<Sample>], params: &TruthParams, mut progress: impl FnMut(u32, u32)) -> Reference {
    let start = Instant::now();
    let rays = AtomicU64::new(0);
    let scale = scene.tracer.scale;
    // Per pixel: the sum of the per-ray terms (the estimator's term, or 1 for an escaped ray) and of their
    // squares.
    let mut sums = vec![[0.0f64; 2]; pixels.len()];
    let per_pass = params.spp_per_pass.max(MIN_SPP);
    let total = params.spp.max(MIN_SPP);
    let mut done = 0u32;
    let mut pass = 0u64;
    while done < total {
        let n = per_pass.min(total - done);
        sums.par_iter_mut().zip(pixels.par_iter()).enumerate().for_each(|(i, (sum, px))| {
            let Some(px) = px else { return };
            let normal = Vec3A::from(px.normal).normalize_or_zero();
            if normal == Vec3A::ZERO {
                return;
            }
            let (t1, t2) = basis(normal);
            let origin = Vec3A::from(px.position) + normal * (scale * 1e-6 + px.depth.abs() * 1e-5);
            let mut rng = Rng::new(params.seed, i as u64, pass);
            let mut local = [0.0f64; 2];
            for k in 0..n {
                // The azimuth is stratified over the pass's n rays, one stratum each, in order: unbiased,
                // a little less noisy than independent samples, and consecutive rays leave in neighbouring
                // directions, so they meet the same BVH nodes while those are in cache.
                let (u1, u2) = (rng.unit(), (k as f32 + rng.unit()) / n as f32);
                let phi = std::f32::consts::TAU * u2;
                let term = match params.kind {
                    Kind::Obscurance => {
                        // Uniform over the hemisphere: cos θ uniform in [0, 1).
                        let cos_t = u1;
                        let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
                        let dir = t1 * (sin_t * phi.cos()) + t2 * (sin_t * phi.sin()) + normal * cos_t;
                        scene.first_hit(origin, dir, params.radius).map_or(0.0, |t| {
                            let vn = f64::from(t) * f64::from(cos_t) - f64::from(params.bias) * f64::from(px.depth.abs());
                            vn.max(0.0) / (f64::from(t) * f64::from(t) + f64::from(params.epsilon))
                        })
                    }
                    Kind::Ao => {
                        // Cosine-weighted: sin θ = sqrt(u1).
                        let sin_t = u1.sqrt();
                        let cos_t = (1.0 - u1).max(0.0).sqrt();
                        let dir = t1 * (sin_t * phi.cos()) + t2 * (sin_t * phi.sin()) + normal * cos_t;
                        if scene.occluded(origin, dir, params.radius) {
                            0.0
                        } else {
                            1.0
                        }
                    }
                };
                local[0] += term;
                local[1] += term * term;
            }
            sum[0] += local[0];
            sum[1] += local[1];
            rays.fetch_add(u64::from(n), Ordering::Relaxed);
        });
        done += n;
        pass += 1;
        progress(done, total);
        if params.time_budget.is_some_and(|b| start.elapsed() >= b) {
            break;
        }
    }
    let count = f64::from(done);
    let (sigma, k) = (f64::from(params.sigma), f64::from(params.contrast));
    let mut values = Vec::with_capacity(pixels.len());
    let mut std_error = Vec::with_capacity(pixels.len());
    for ([sum, sum_sq], px) in sums.iter().zip(pixels) {
        if px.is_none() {
            values.push(1.0);
            std_error.push(0.0);
            continue;
        }
        let mean = sum / count;
        let spread = ((sum_sq / count - mean * mean).max(0.0) / (count - 1.0).max(1.0)).sqrt();
        match params.kind {
            Kind::Obscurance => {
                // A = max(0, 1 − O)^k with O = 2σ·mean: the error carried through by a central difference,
                // which holds where the derivative does not (k < 1 near O = 1, the clamp at 0).
                let a = |o: f64| (1.0 - o).max(0.0).powf(k);
                let (o, o_err) = (2.0 * sigma * mean, 2.0 * sigma * spread);
                values.push(a(o));
                std_error.push(0.5 * (a(o - o_err) - a(o + o_err)).abs());
            }
            Kind::Ao => {
                values.push(mean);
                std_error.push(spread);
            }
        }
    }
    Reference { values, std_error, spp: done, rays: rays.into_inner(), seconds: start.elapsed().as_secs_f64(), bvh_seconds: 0.0 }
}
