//! Ray-traced references for the pixels of a view: the integral the Alchemy estimator approximates, with
//! exact visibility in 3-D instead of the depth buffer, and classic ambient occlusion. Both are computed for
//! exactly the G-buffer pixels the screen-space passes see (their world position and normal).
//!
//! Definitions (docs/accuracy.md has them with the derivation):
//! - `Obscurance`: O = (σ/π) ∫_Ω H(r − t) · max(0, t·(ω·n) − β·|z_C|) / (t² + ε) dω over the hemisphere
//!   around n, with t the distance to the first surface along ω, and A = max(0, 1 − O)^k. With uniform
//!   hemisphere directions the Monte Carlo form is (2σ/N) Σ max(0, v·n − β|z_C|)/(v·v + ε) with v = t·ω: the
//!   slides' estimator, with the samples taken along rays instead of from the depth buffer.
//! - `Ao`: A = (1/π) ∫_Ω V_r(ω) (ω·n) dω, binary visibility within r, estimated with cosine-weighted
//!   directions as the share of rays that travel r without a hit.
//!
//! Sampling is progressive and deterministic for a seed: pass p of pixel i uses a generator seeded by
//! (seed, i, p), whatever the thread layout. Rayon spreads pixels across cores. Embree (the system's
//! libembree3) answers the rays by default; obvhs (a compressed wide BVH, CWBVH, in Rust) is the other
//! choice (`Bvh`), about half as fast on these short rays (docs/performance.md).

use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

use glam34::Vec3A;
use obvhs::cwbvh::CwBvh;
use obvhs::ray::{Ray, RayHit};
use obvhs::rt_triangle::RtTriangle;
use obvhs::triangle::Triangle;
use rayon::prelude::*;

/// Which reference to compute.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// The Alchemy obscurance integral with exact visibility.
    Obscurance,
    /// Classic ambient occlusion: cosine-weighted, binary visibility within r.
    Ao,
}

impl Kind {
    pub const ALL: [Kind; 2] = [Kind::Obscurance, Kind::Ao];

    /// The name the command line and JSON use: `obscurance` or `ao`.
    pub fn name(self) -> &'static str {
        match self {
            Kind::Obscurance => "obscurance",
            Kind::Ao => "ao",
        }
    }

    pub fn from_name(name: &str) -> Option<Kind> {
        Kind::ALL.into_iter().find(|k| k.name() == name)
    }

    /// How a person reads it.
    pub fn label(self) -> &'static str {
        match self {
            Kind::Obscurance => "Obscurance integral",
            Kind::Ao => "Classic AO",
        }
    }
}

/// The parameters the references share with the estimator (same units and conventions as `AoParams`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TruthParams {
    pub kind: Kind,
    pub radius: f32,
    pub sigma: f32,
    pub contrast: f32,
    pub bias: f32,
    pub epsilon: f32,
    /// Rays per pixel to stop at.
    pub spp: u32,
    /// Rays per pixel per pass (progress is reported after each pass).
    pub spp_per_pass: u32,
    /// Stop after the pass that exceeds this, if given.
    pub time_budget: Option<Duration>,
    pub seed: u64,
}

/// One pixel to integrate: its world-space position and unit normal, and its linear depth (for the bias).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    pub position: [f32; 3],
    pub normal: [f32; 3],
    pub depth: f32,
}

/// Which BVH answers the rays.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Bvh {
    /// Embree 3, the default.
    Embree,
    /// obvhs's compressed wide BVH.
    Obvhs,
}

impl Bvh {
    /// `AO_TRUTH_BVH=obvhs` picks obvhs; anything else, or nothing, Embree.
    pub fn from_env() -> Self {
        match std::env::var("AO_TRUTH_BVH").as_deref() {
            Ok("obvhs") => Bvh::Obvhs,
            _ => Bvh::Embree,
        }
    }
}

/// The triangles of a scene in world space, ready to be traced.
pub struct Tracer {
    bvh: Bvh,
    /// The finite triangles as given.
    source: Vec<Triangle>,
    /// With obvhs: its BVH and the triangles in its primitive order, edges precomputed. Embree's BVH is
    /// built by `integrate` itself (its binding ties the scene to a borrow of the device).
    obvhs: Option<(CwBvh, Vec<RtTriangle>)>,
    /// Size of the scene, for the ray offset that avoids hitting the surface a ray starts on.
    scale: f32,
}

impl Tracer {
    /// Prepares world-space triangles (`[v0, v1, v2]`) for the BVH `Bvh::from_env` names. Triangles with
    /// non-finite corners are left out.
    pub fn new(triangles: &[[[f32; 3]; 3]]) -> Self {
        Self::with_bvh(triangles, Bvh::from_env())
    }

    pub fn with_bvh(triangles: &[[[f32; 3]; 3]], bvh: Bvh) -> Self {
        let source: Vec<Triangle> = triangles
            .iter()
            .filter(|t| t.iter().flatten().all(|c| c.is_finite()))
            .map(|t| Triangle { v0: Vec3A::from(t[0]), v1: Vec3A::from(t[1]), v2: Vec3A::from(t[2]) })
            .collect();
        let (mut lo, mut hi) = (Vec3A::splat(f32::INFINITY), Vec3A::splat(f32::NEG_INFINITY));
        for t in &source {
            for v in [t.v0, t.v1, t.v2] {
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
        let scale = if source.is_empty() { 1.0 } else { (hi - lo).length().max(1e-12) };
        let obvhs = (bvh == Bvh::Obvhs && !source.is_empty()).then(|| {
            let cwbvh = obvhs::cwbvh::builder::build_cwbvh_from_tris(&source, obvhs::BvhBuildParams::medium_build(), &mut Duration::default());
            let ordered = cwbvh.primitive_indices.iter().map(|i| RtTriangle::from(&source[*i as usize])).collect();
            (cwbvh, ordered)
        });
        Self { bvh, source, obvhs, scale }
    }

    pub fn triangle_count(&self) -> usize {
        self.source.len()
    }

    /// The BVH that answers this tracer's rays.
    pub fn bvh(&self) -> Bvh {
        self.bvh
    }
}

/// The two questions a reference asks of the scene.
trait Rays: Sync {
    /// Distance to the first surface along `dir` within `tmax`, if any.
    fn first_hit(&self, origin: Vec3A, dir: Vec3A, tmax: f32) -> Option<f32>;
    /// Whether anything lies along `dir` within `tmax`.
    fn occluded(&self, origin: Vec3A, dir: Vec3A, tmax: f32) -> bool;
}

/// A scene without triangles.
struct Empty;

impl Rays for Empty {
    fn first_hit(&self, _: Vec3A, _: Vec3A, _: f32) -> Option<f32> {
        None
    }
    fn occluded(&self, _: Vec3A, _: Vec3A, _: f32) -> bool {
        false
    }
}

struct ObvhsRays<'a> {
    bvh: &'a CwBvh,
    triangles: &'a [RtTriangle],
}

impl Rays for ObvhsRays<'_> {
    fn first_hit(&self, origin: Vec3A, dir: Vec3A, tmax: f32) -> Option<f32> {
        let mut hit = RayHit::none();
        self.bvh.ray_traverse(Ray::new(origin, dir, 0.0, tmax), &mut hit, |ray, id| self.triangles[id].intersect(ray)).then_some(hit.t)
    }
    fn occluded(&self, origin: Vec3A, dir: Vec3A, tmax: f32) -> bool {
        !self.bvh.ray_traverse_miss(Ray::new(origin, dir, 0.0, tmax), |ray, id| self.triangles[id].intersect(ray))
    }
}

struct EmbreeRays<'a>(embree::CommittedScene<'a>);

fn embree_ray(origin: Vec3A, dir: Vec3A, tmax: f32) -> embree::Ray {
    embree::Ray::segment(cgmath::Vector3::new(origin.x, origin.y, origin.z), cgmath::Vector3::new(dir.x, dir.y, dir.z), 0.0, tmax)
}

impl Rays for EmbreeRays<'_> {
    fn first_hit(&self, origin: Vec3A, dir: Vec3A, tmax: f32) -> Option<f32> {
        let mut hit = embree::RayHit::new(embree_ray(origin, dir, tmax));
        self.0.intersect(&mut embree::IntersectContext::coherent(), &mut hit);
        hit.hit.hit().then_some(hit.ray.tfar)
    }
    fn occluded(&self, origin: Vec3A, dir: Vec3A, tmax: f32) -> bool {
        let mut ray = embree_ray(origin, dir, tmax);
        self.0.occluded(&mut embree::IntersectContext::coherent(), &mut ray);
        // Embree marks an occluded ray by setting its far end to -inf.
        ray.tfar < 0.0
    }
}

/// SplitMix64: small, fast, and good enough to seed and draw sample directions.
struct Rng(u64);

impl Rng {
    fn new(seed: u64, pixel: u64, pass: u64) -> Self {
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
    fn unit(&mut self) -> f32 {
        (self.next() >> 40) as f32 * (1.0 / (1u64 << 24) as f32)
    }
}

/// A unit vector perpendicular to `n`, and the third axis.
fn basis(n: Vec3A) -> (Vec3A, Vec3A) {
    let helper = if n.x.abs() < 0.9 { Vec3A::X } else { Vec3A::Y };
    let t = n.cross(helper).normalize();
    (t, n.cross(t))
}

/// The result of integrating a view.
#[derive(Clone, Debug, PartialEq)]
pub struct Reference {
    /// A per pixel, row-major; 1 where there is no geometry.
    pub values: Vec<f64>,
    /// Rays per pixel actually traced.
    pub spp: u32,
    pub rays: u64,
    /// Tracing time (after the BVH was built).
    pub seconds: f64,
    /// Time to build the BVH inside `integrate` (Embree's; obvhs's is built by `Tracer::new`).
    pub bvh_seconds: f64,
}

impl Reference {
    pub fn rays_per_second(&self) -> f64 {
        self.rays as f64 / self.seconds.max(1e-9)
    }
}

/// Integrates every pixel (`None`: no geometry, A = 1). `progress(done_spp, total_spp)` is called after
/// each pass. With Embree, its BVH is built here first (`Reference::bvh_seconds`).
pub fn integrate(tracer: &Tracer, pixels: &[Option<Sample>], params: &TruthParams, progress: impl FnMut(u32, u32)) -> Reference {
    if tracer.source.is_empty() {
        return integrate_with(&Empty, tracer.scale, pixels, params, progress);
    }
    if let Some((bvh, triangles)) = &tracer.obvhs {
        return integrate_with(&ObvhsRays { bvh, triangles }, tracer.scale, pixels, params, progress);
    }
    let build = Instant::now();
    let device = embree::Device::new();
    let n = tracer.source.len();
    let mut mesh = embree::TriangleMesh::unanimated(&device, n, 3 * n);
    {
        let mut vertices = mesh.vertex_buffer.map();
        for (i, t) in tracer.source.iter().enumerate() {
            for (k, p) in [t.v0, t.v1, t.v2].iter().enumerate() {
                vertices[3 * i + k] = cgmath::Vector4::new(p.x, p.y, p.z, 0.0);
            }
        }
        let mut indices = mesh.index_buffer.map();
        for i in 0..n {
            let first = 3 * i as u32;
            indices[i] = cgmath::Vector3::new(first, first + 1, first + 2);
        }
    }
    let mut geometry = embree::Geometry::Triangle(mesh);
    geometry.commit();
    let mut scene = embree::Scene::new(&device);
    scene.attach_geometry(geometry);
    let rays = EmbreeRays(scene.commit());
    let bvh_seconds = build.elapsed().as_secs_f64();
    Reference { bvh_seconds, ..integrate_with(&rays, tracer.scale, pixels, params, progress) }
}

fn integrate_with(tracer: &impl Rays, scale: f32, pixels: &[Option<Sample>], params: &TruthParams, mut progress: impl FnMut(u32, u32)) -> Reference {
    let start = Instant::now();
    let rays = AtomicU64::new(0);
    // Per pixel: (sum of the estimator's terms or of escaped rays, rays so far).
    let mut sums = vec![0.0f64; pixels.len()];
    let per_pass = params.spp_per_pass.max(1);
    let total = params.spp.max(1);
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
            let mut local = 0.0f64;
            for k in 0..n {
                // The azimuth is stratified over the pass's n rays, one stratum each, in order: unbiased,
                // a little less noisy than independent samples, and consecutive rays leave in neighbouring
                // directions, so they meet the same BVH nodes while those are in cache.
                let (u1, u2) = (rng.unit(), (k as f32 + rng.unit()) / n as f32);
                let phi = std::f32::consts::TAU * u2;
                match params.kind {
                    Kind::Obscurance => {
                        // Uniform over the hemisphere: cos θ uniform in [0, 1).
                        let cos_t = u1;
                        let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
                        let dir = t1 * (sin_t * phi.cos()) + t2 * (sin_t * phi.sin()) + normal * cos_t;
                        if let Some(t) = tracer.first_hit(origin, dir, params.radius) {
                            let vn = f64::from(t) * f64::from(cos_t) - f64::from(params.bias) * f64::from(px.depth.abs());
                            local += vn.max(0.0) / (f64::from(t) * f64::from(t) + f64::from(params.epsilon));
                        }
                    }
                    Kind::Ao => {
                        // Cosine-weighted: sin θ = sqrt(u1).
                        let sin_t = u1.sqrt();
                        let cos_t = (1.0 - u1).max(0.0).sqrt();
                        let dir = t1 * (sin_t * phi.cos()) + t2 * (sin_t * phi.sin()) + normal * cos_t;
                        if !tracer.occluded(origin, dir, params.radius) {
                            local += 1.0;
                        }
                    }
                }
            }
            *sum += local;
            rays.fetch_add(u64::from(n), Ordering::Relaxed);
        });
        done += n;
        pass += 1;
        progress(done, total);
        if params.time_budget.is_some_and(|b| start.elapsed() >= b) {
            break;
        }
    }
    let values = sums
        .iter()
        .zip(pixels)
        .map(|(sum, px)| match px {
            None => 1.0,
            Some(_) => match params.kind {
                Kind::Obscurance => {
                    let o = 2.0 * f64::from(params.sigma) / f64::from(done) * sum;
                    (1.0 - o).max(0.0).powf(f64::from(params.contrast))
                }
                Kind::Ao => sum / f64::from(done),
            },
        })
        .collect();
    Reference { values, spp: done, rays: rays.into_inner(), seconds: start.elapsed().as_secs_f64(), bvh_seconds: 0.0 }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quad(a: [f32; 3], b: [f32; 3], c: [f32; 3], d: [f32; 3]) -> [[[f32; 3]; 3]; 2] {
        [[a, b, c], [a, c, d]]
    }

    /// A floor (y = 0) and, optionally, walls at x = 0 and z = 0, each 200 units across, for each BVH.
    fn corners(walls: usize) -> [Tracer; 2] {
        let s = 100.0;
        let mut tris = Vec::new();
        tris.extend(quad([-s, 0.0, -s], [s, 0.0, -s], [s, 0.0, s], [-s, 0.0, s]));
        if walls >= 1 {
            tris.extend(quad([0.0, 0.0, -s], [0.0, s, -s], [0.0, s, s], [0.0, 0.0, s]));
        }
        if walls >= 2 {
            tris.extend(quad([-s, 0.0, 0.0], [s, 0.0, 0.0], [s, s, 0.0], [-s, s, 0.0]));
        }
        [Tracer::with_bvh(&tris, Bvh::Embree), Tracer::with_bvh(&tris, Bvh::Obvhs)]
    }

    fn params(kind: Kind, spp: u32) -> TruthParams {
        TruthParams { kind, radius: 50.0, sigma: 1.0, contrast: 1.0, bias: 0.0, epsilon: 1e-5, spp, spp_per_pass: 1024, time_budget: None, seed: 7 }
    }

    fn at(x: f32, z: f32) -> Option<Sample> {
        Some(Sample { position: [x, 0.0, z], normal: [0.0, 1.0, 0.0], depth: 1.0 })
    }

    #[test]
    fn an_open_plane_is_fully_open() {
        for t in corners(0) {
            for kind in [Kind::Obscurance, Kind::Ao] {
                let r = integrate(&t, &[at(0.3, -0.2)], &params(kind, 4096), |_, _| {});
                assert_eq!(r.values[0], 1.0, "{kind:?} with {:?}", t.bvh());
            }
        }
    }

    #[test]
    fn each_bvh_is_the_one_asked_for() {
        let [embree, obvhs] = corners(1);
        assert_eq!((embree.bvh(), obvhs.bvh()), (Bvh::Embree, Bvh::Obvhs));
        assert_eq!(Tracer::with_bvh(&[], Bvh::Embree).triangle_count(), 0);
        let nothing = integrate(&Tracer::with_bvh(&[], Bvh::Embree), &[at(0.0, 0.0)], &params(Kind::Ao, 16), |_, _| {});
        assert_eq!(nothing.values[0], 1.0);
    }

    #[test]
    fn both_bvhs_give_the_same_reference() {
        // The same rays against the same triangles: classic AO counts the same escapes (binary answers),
        // the obscurance integral differs only by the last bits of the hit distances.
        let pixels: Vec<_> = (0..64).map(|i| at(0.05 + i as f32 * 0.07, 0.1 + (i % 8) as f32 * 0.3)).collect();
        let [embree, obvhs] = corners(2);
        let a = integrate(&embree, &pixels, &params(Kind::Ao, 256), |_, _| {});
        let b = integrate(&obvhs, &pixels, &params(Kind::Ao, 256), |_, _| {});
        assert_eq!(a.values, b.values);
        let a = integrate(&embree, &pixels, &params(Kind::Obscurance, 256), |_, _| {});
        let b = integrate(&obvhs, &pixels, &params(Kind::Obscurance, 256), |_, _| {});
        for (x, y) in a.values.iter().zip(&b.values) {
            assert!((x - y).abs() < 1e-4, "{x} against {y}");
        }
    }

    #[test]
    fn classic_ao_in_corners_matches_closed_forms() {
        // At the foot of one wall, the wall hides the half hemisphere x < 0: by symmetry of the cosine
        // weight the visible share is exactly 1/2. In the corner of two walls and the floor it is 1/4.
        for (one_wall, two_walls) in corners(1).iter().zip(&corners(2)) {
            let one = integrate(one_wall, &[at(1e-2, 5.0)], &params(Kind::Ao, 200_000), |_, _| {});
            assert!((one.values[0] - 0.5).abs() < 0.005, "one wall with {:?}: {}", one_wall.bvh(), one.values[0]);
            let two = integrate(two_walls, &[at(1e-2, 1e-2)], &params(Kind::Ao, 200_000), |_, _| {});
            assert!((two.values[0] - 0.25).abs() < 0.0025, "corner with {:?}: {}", two_walls.bvh(), two.values[0]);
        }
    }

    #[test]
    fn the_obscurance_integral_matches_its_closed_form_at_a_wall() {
        // A point on the floor at distance d from a wall at x = 0 (height and width effectively infinite,
        // radius effectively infinite): O = (σ/π) ∫ cosθ / t dω over the directions that meet the wall.
        // Numerically integrated here on a fine grid in (θ, φ) for comparison.
        let d = 0.5f64;
        let mut exact = 0.0;
        let (nt, np) = (2000, 4000);
        for i in 0..nt {
            let theta = (i as f64 + 0.5) / nt as f64 * std::f64::consts::FRAC_PI_2;
            for j in 0..np {
                let phi = (j as f64 + 0.5) / np as f64 * std::f64::consts::TAU;
                let dx = theta.sin() * phi.cos();
                if dx < 0.0 {
                    let t = d / -dx;
                    if t <= 50.0 {
                        exact += theta.cos() / t * theta.sin() * (std::f64::consts::FRAC_PI_2 / nt as f64) * (std::f64::consts::TAU / np as f64);
                    }
                }
            }
        }
        let expected = (1.0 - exact / std::f64::consts::PI * 0.1).max(0.0);
        for wall in corners(1) {
            let traced = integrate(&wall, &[at(d as f32, 3.0)], &TruthParams { sigma: 0.1, ..params(Kind::Obscurance, 400_000) }, |_, _| {});
            assert!((traced.values[0] - expected).abs() < 0.01 * expected, "traced {} with {:?}, expected {expected}", traced.values[0], wall.bvh());
        }
    }

    #[test]
    fn the_same_seed_gives_the_same_reference() {
        let [t, _] = corners(2);
        let pixels: Vec<_> = (0..64).map(|i| at(0.1 + i as f32 * 0.05, 0.2)).collect();
        let a = integrate(&t, &pixels, &params(Kind::Obscurance, 64), |_, _| {});
        let b = integrate(&t, &pixels, &params(Kind::Obscurance, 64), |_, _| {});
        assert_eq!(a.values, b.values);
        let c = integrate(&t, &pixels, &TruthParams { seed: 8, ..params(Kind::Obscurance, 64) }, |_, _| {});
        assert_ne!(a.values, c.values);
    }
}
