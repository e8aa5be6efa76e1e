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
//! Cut-out (alpha-masked) triangles are traced as the G-buffer draws them: a ray passes through wherever the
//! material's alpha (base-colour texture alpha, bilinear at full resolution with wrapping, times the factor)
//! is below its cut-off. Every triangle occludes from both sides, single-sided or not: a back face culled by
//! the rasteriser still blocks light.
//!
//! `integrate_seen` restricts the scene to what a depth buffer holds: a ray's hit counts only where that
//! point is visible from the camera (its depth within a tolerance of the depth buffer's at its pixel); rays
//! go on through hidden surfaces. The gap between it and `integrate` is the obscurance by geometry the
//! camera cannot see.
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

/// The fewest rays per pixel a reference is traced with: the spread of a single ray's term says nothing of
/// the mean's standard error, which one ray would report as 0 (a noiseless reference).
pub const MIN_SPP: u32 = 2;

/// The parameters the references share with the estimator (same units and conventions as `AoParams`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TruthParams {
    pub kind: Kind,
    pub radius: f32,
    pub sigma: f32,
    pub contrast: f32,
    pub bias: f32,
    pub epsilon: f32,
    /// Rays per pixel to stop at; at least `MIN_SPP` are traced.
    pub spp: u32,
    /// Rays per pixel per pass (progress is reported after each pass); at least `MIN_SPP`, so that a time
    /// budget never stops a reference before it can tell its own noise.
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

/// A material's alpha as the cut-out test reads it: alpha = `factor` × the texture's alpha (8 bits, linear,
/// row-major, sampled bilinearly with wrapping), cut where alpha < `cutoff`.
#[derive(Clone, Debug, PartialEq)]
pub struct AlphaMask {
    pub width: u32,
    pub height: u32,
    pub alpha: Vec<u8>,
    pub factor: f32,
    pub cutoff: f32,
}

impl AlphaMask {
    /// A mask without a texture: the factor alone decides.
    pub fn constant(factor: f32, cutoff: f32) -> Self {
        Self { width: 1, height: 1, alpha: vec![255], factor, cutoff }
    }

    /// Alpha at `uv` (bilinear between texel centres, wrapping like a repeat sampler).
    pub fn alpha_at(&self, uv: [f32; 2]) -> f32 {
        let (w, h) = (self.width.max(1) as i64, self.height.max(1) as i64);
        if self.alpha.len() < (w * h) as usize || !(uv[0].is_finite() && uv[1].is_finite()) {
            return self.factor;
        }
        let x = f64::from(uv[0]) * w as f64 - 0.5;
        let y = f64::from(uv[1]) * h as f64 - 0.5;
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = ((x - x0) as f32, (y - y0) as f32);
        let texel = |dx: i64, dy: i64| {
            let tx = (x0 as i64 + dx).rem_euclid(w);
            let ty = (y0 as i64 + dy).rem_euclid(h);
            f32::from(self.alpha[(ty * w + tx) as usize]) / 255.0
        };
        let top = texel(0, 0) * (1.0 - fx) + texel(1, 0) * fx;
        let bottom = texel(0, 1) * (1.0 - fx) + texel(1, 1) * fx;
        self.factor * (top * (1.0 - fy) + bottom * fy)
    }

    /// Whether the surface is there (not cut out) at `uv`.
    pub fn solid_at(&self, uv: [f32; 2]) -> bool {
        self.alpha_at(uv) >= self.cutoff
    }
}

/// A triangle of a cut-out material: its corners' texture coordinates and its mask (an index into the
/// masks given to `Tracer::with_cut_outs`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CutOut {
    pub uvs: [[f32; 2]; 3],
    pub mask: u32,
}

/// A view's depth buffer, for `integrate_seen`: linear depth per pixel (row-major, `width` × `height`, the
/// guard band included; non-finite or non-positive where there is no geometry) and the projection of a
/// world point to (pixel x, pixel y, linear depth) in that buffer's coordinates (pixel centres at .5).
pub struct DepthView<'a> {
    pub width: u32,
    pub height: u32,
    pub depth: &'a [f32],
    pub project: &'a (dyn Fn([f32; 3]) -> Option<[f32; 3]> + Sync),
    /// A hit at linear depth z counts as seen when z ≤ (1 + tolerance) × the largest depth of the 3 × 3
    /// pixels around it (the neighbourhood covers the depth's slope across a pixel).
    pub tolerance: f32,
}

impl DepthView<'_> {
    /// The relative depth tolerance `integrate_seen` is documented with.
    pub const TOLERANCE: f32 = 2e-3;

    /// Whether the world point `p` is in the depth buffer: on screen (guard band included) and not behind
    /// what the buffer holds there.
    pub fn sees(&self, p: [f32; 3]) -> bool {
        let Some([x, y, z]) = (self.project)(p) else { return false };
        if !(x.is_finite() && y.is_finite() && z.is_finite()) || x < 0.0 || y < 0.0 || x >= self.width as f32 || y >= self.height as f32 {
            return false;
        }
        let (cx, cy) = (x as i64, y as i64);
        let mut deepest = f32::NEG_INFINITY;
        for dy in -1..=1 {
            for dx in -1..=1 {
                let (px, py) = (cx + dx, cy + dy);
                if px < 0 || py < 0 || px >= i64::from(self.width) || py >= i64::from(self.height) {
                    continue;
                }
                let d = self.depth[(py * i64::from(self.width) + px) as usize];
                if d > 0.0 && d < 3.0e38 {
                    deepest = deepest.max(d);
                }
            }
        }
        z <= deepest * (1.0 + self.tolerance)
    }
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

/// One BVH's worth of triangles (the opaque ones, or the cut-outs) as obvhs holds them.
struct ObvhsSet {
    bvh: CwBvh,
    /// In obvhs's primitive order, edges precomputed.
    triangles: Vec<RtTriangle>,
    /// Index into `Tracer::source` of each of `triangles`.
    source: Vec<u32>,
}

/// The triangles of a scene in world space, ready to be traced.
pub struct Tracer {
    bvh: Bvh,
    /// The finite triangles as given.
    source: Vec<Triangle>,
    /// Per triangle of `source`: its cut-out, if its material has one.
    cut: Vec<Option<CutOut>>,
    masks: Vec<AlphaMask>,
    /// Indices into `source` of the solid triangles and of the cut-outs (each set gets its own BVH, so
    /// the solid one keeps the fast any-hit query).
    solid_ids: Vec<u32>,
    cut_ids: Vec<u32>,
    /// With obvhs: its BVHs. Embree's are built by `integrate` itself (its binding ties a scene to a borrow
    /// of the device).
    obvhs: Option<[Option<ObvhsSet>; 2]>,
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
        Self::with_cut_outs(triangles, &[], Vec::new(), bvh)
    }

    /// Triangles some of which are cut out: `cut[i]` (when `cut` is not empty, one per triangle) names the
    /// mask of triangle i in `masks`. A cut-out naming a mask that is not there is traced as solid.
    pub fn with_cut_outs(triangles: &[[[f32; 3]; 3]], cut: &[Option<CutOut>], masks: Vec<AlphaMask>, bvh: Bvh) -> Self {
        let mut source = Vec::with_capacity(triangles.len());
        let mut cuts = Vec::with_capacity(triangles.len());
        for (i, t) in triangles.iter().enumerate() {
            if !t.iter().flatten().all(|c| c.is_finite()) {
                continue;
            }
            source.push(Triangle { v0: Vec3A::from(t[0]), v1: Vec3A::from(t[1]), v2: Vec3A::from(t[2]) });
            cuts.push(cut.get(i).copied().flatten().filter(|c| (c.mask as usize) < masks.len()));
        }
        let (mut lo, mut hi) = (Vec3A::splat(f32::INFINITY), Vec3A::splat(f32::NEG_INFINITY));
        for t in &source {
            for v in [t.v0, t.v1, t.v2] {
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
        let scale = if source.is_empty() { 1.0 } else { (hi - lo).length().max(1e-12) };
        let (cut_ids, solid_ids): (Vec<u32>, Vec<u32>) = (0..source.len() as u32).partition(|i| cuts[*i as usize].is_some());
        let obvhs = (bvh == Bvh::Obvhs).then(|| {
            [&solid_ids, &cut_ids].map(|ids| {
                (!ids.is_empty()).then(|| {
                    let tris: Vec<Triangle> = ids.iter().map(|i| source[*i as usize]).collect();
                    let bvh = obvhs::cwbvh::builder::build_cwbvh_from_tris(&tris, obvhs::BvhBuildParams::medium_build(), &mut Duration::default());
                    let triangles = bvh.primitive_indices.iter().map(|i| RtTriangle::from(&tris[*i as usize])).collect();
                    let source = bvh.primitive_indices.iter().map(|i| ids[*i as usize]).collect();
                    ObvhsSet { bvh, triangles, source }
                })
            })
        });
        Self { bvh, source, cut: cuts, masks, solid_ids, cut_ids, obvhs, scale }
    }

    pub fn triangle_count(&self) -> usize {
        self.source.len()
    }

    /// How many of the triangles are cut-outs.
    pub fn cut_out_count(&self) -> usize {
        self.cut_ids.len()
    }

    /// The BVH that answers this tracer's rays.
    pub fn bvh(&self) -> Bvh {
        self.bvh
    }

    /// Whether triangle `i` of `source` is there where the ray `origin + t·dir` meets it.
    fn solid_at(&self, i: u32, origin: Vec3A, dir: Vec3A, t: f32) -> bool {
        let Some(cut) = self.cut[i as usize] else { return true };
        let tri = &self.source[i as usize];
        let p = origin + dir * t;
        // Barycentric coordinates of the hit from sub-triangle areas (projected on the normal).
        let n = (tri.v1 - tri.v0).cross(tri.v2 - tri.v0);
        let area = n.length_squared();
        if area <= 0.0 {
            return true;
        }
        let b1 = (p - tri.v0).cross(tri.v2 - tri.v0).dot(n) / area;
        let b2 = (tri.v1 - tri.v0).cross(p - tri.v0).dot(n) / area;
        let b0 = 1.0 - b1 - b2;
        let uv = [0, 1].map(|k| b0 * cut.uvs[0][k] + b1 * cut.uvs[1][k] + b2 * cut.uvs[2][k]);
        self.masks[cut.mask as usize].solid_at(uv)
    }
}

/// The questions a reference asks of one set of triangles.
trait Rays: Sync {
    /// Distance to the first surface along `dir` within `tmax`, if any.
    fn first_hit(&self, origin: Vec3A, dir: Vec3A, tmax: f32) -> Option<f32>;
    /// Whether anything lies along `dir` within `tmax`.
    fn occluded(&self, origin: Vec3A, dir: Vec3A, tmax: f32) -> bool;
    /// The first surface in [tmin, tmax]: its distance and its index into `Tracer::source`.
    fn closest(&self, origin: Vec3A, dir: Vec3A, tmin: f32, tmax: f32) -> Option<(f32, u32)>;
}

impl Rays for ObvhsSet {
    fn first_hit(&self, origin: Vec3A, dir: Vec3A, tmax: f32) -> Option<f32> {
        self.closest(origin, dir, 0.0, tmax).map(|(t, _)| t)
    }
    fn occluded(&self, origin: Vec3A, dir: Vec3A, tmax: f32) -> bool {
        !self.bvh.ray_traverse_miss(Ray::new(origin, dir, 0.0, tmax), |ray, id| self.triangles[id].intersect(ray))
    }
    fn closest(&self, origin: Vec3A, dir: Vec3A, tmin: f32, tmax: f32) -> Option<(f32, u32)> {
        let mut hit = RayHit::none();
        self.bvh
            .ray_traverse(Ray::new(origin, dir, tmin, tmax), &mut hit, |ray, id| self.triangles[id].intersect(ray))
            .then(|| (hit.t, self.source[hit.primitive_id as usize]))
    }
}

struct EmbreeRays<'a> {
    scene: embree::CommittedScene<'a>,
    source: &'a [u32],
}

fn embree_ray(origin: Vec3A, dir: Vec3A, tmin: f32, tmax: f32) -> embree::Ray {
    embree::Ray::segment(cgmath::Vector3::new(origin.x, origin.y, origin.z), cgmath::Vector3::new(dir.x, dir.y, dir.z), tmin, tmax)
}

impl Rays for EmbreeRays<'_> {
    fn first_hit(&self, origin: Vec3A, dir: Vec3A, tmax: f32) -> Option<f32> {
        let mut hit = embree::RayHit::new(embree_ray(origin, dir, 0.0, tmax));
        self.scene.intersect(&mut embree::IntersectContext::coherent(), &mut hit);
        hit.hit.hit().then_some(hit.ray.tfar)
    }
    fn occluded(&self, origin: Vec3A, dir: Vec3A, tmax: f32) -> bool {
        let mut ray = embree_ray(origin, dir, 0.0, tmax);
        self.scene.occluded(&mut embree::IntersectContext::coherent(), &mut ray);
        // Embree marks an occluded ray by setting its far end to -inf.
        ray.tfar < 0.0
    }
    fn closest(&self, origin: Vec3A, dir: Vec3A, tmin: f32, tmax: f32) -> Option<(f32, u32)> {
        let mut hit = embree::RayHit::new(embree_ray(origin, dir, tmin, tmax));
        self.scene.intersect(&mut embree::IntersectContext::coherent(), &mut hit);
        hit.hit.hit().then(|| (hit.ray.tfar, self.source[hit.hit.primID as usize]))
    }
}

/// Builds an Embree scene of the triangles `ids` of `source`.
fn embree_scene<'d>(device: &'d embree::Device, source: &[Triangle], ids: &[u32]) -> embree::Scene<'d> {
    let n = ids.len();
    let mut mesh = embree::TriangleMesh::unanimated(device, n, 3 * n);
    {
        let mut vertices = mesh.vertex_buffer.map();
        for (i, id) in ids.iter().enumerate() {
            let t = &source[*id as usize];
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
    let mut scene = embree::Scene::new(device);
    scene.attach_geometry(geometry);
    scene
}

/// The whole scene as a reference sees it: the solid set, the cut-out set, and, for `integrate_seen`, the
/// depth buffer that decides which hits count.
struct Scene<'a> {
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

    fn occluded(&self, origin: Vec3A, dir: Vec3A, tmax: f32) -> bool {
        if self.seen.is_some() {
            return self.first_hit(origin, dir, tmax).is_some();
        }
        self.solid.is_some_and(|set| set.occluded(origin, dir, tmax)) || self.cut.is_some_and(|set| self.first_counted(set, origin, dir, tmax).is_some())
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
    /// The standard error of each value (its Monte Carlo noise: the spread of the per-ray terms over the
    /// square root of their number, carried through A = max(0, 1 − O)^k); 0 where there is no geometry.
    pub std_error: Vec<f64>,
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

    /// The reference's own noise over the pixels `mask` selects (all when `None`): the root mean square of
    /// the per-pixel standard errors, which is the RMSE the reference would show against its own converged
    /// value. An error figure near it cannot be told from zero, and two that differ by less are one.
    pub fn noise_rmse(&self, mask: Option<&[bool]>) -> f64 {
        let (mut sum, mut n) = (0.0, 0usize);
        for (i, e) in self.std_error.iter().enumerate() {
            if mask.is_none_or(|m| m.get(i).copied().unwrap_or(false)) {
                sum += e * e;
                n += 1;
            }
        }
        (sum / n.max(1) as f64).sqrt()
    }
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
    if let Some([solid, cut]) = &tracer.obvhs {
        let scene = Scene { tracer, solid: solid.as_ref().map(|s| s as &dyn Rays), cut: cut.as_ref().map(|s| s as &dyn Rays), seen: view };
        return integrate_with(&scene, pixels, params, progress);
    }
    let build = Instant::now();
    let device = embree::Device::new();
    let solid_scene = (!tracer.solid_ids.is_empty()).then(|| embree_scene(&device, &tracer.source, &tracer.solid_ids));
    let cut_scene = (!tracer.cut_ids.is_empty()).then(|| embree_scene(&device, &tracer.source, &tracer.cut_ids));
    let solid = solid_scene.as_ref().map(|s| EmbreeRays { scene: s.commit(), source: &tracer.solid_ids });
    let cut = cut_scene.as_ref().map(|s| EmbreeRays { scene: s.commit(), source: &tracer.cut_ids });
    let bvh_seconds = build.elapsed().as_secs_f64();
    let scene = Scene { tracer, solid: solid.as_ref().map(|s| s as &dyn Rays), cut: cut.as_ref().map(|s| s as &dyn Rays), seen: view };
    Reference { bvh_seconds, ..integrate_with(&scene, pixels, params, progress) }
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
    fn a_reference_never_claims_to_be_noiseless_from_one_ray() {
        // At the foot of a wall half the rays hit: any two or more rays with both outcomes have a spread.
        let pixels: Vec<_> = (0..64).map(|i| at(1e-2, 0.1 + i as f32 * 0.05)).collect();
        let t = &corners(1)[0];
        for (spp, per_pass) in [(0, 1), (1, 1), (1, 1024)] {
            let r = integrate(
                t,
                &pixels,
                &TruthParams { spp, spp_per_pass: per_pass, time_budget: Some(std::time::Duration::ZERO), ..params(Kind::Ao, spp) },
                |_, _| {},
            );
            assert_eq!(r.spp, MIN_SPP, "spp {spp}, {per_pass} per pass");
            assert!(r.std_error.iter().any(|&e| e > 0.1), "spp {spp}: every pixel reports no noise");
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

    /// A floor-level point under a horizontal quad at height h whose mask is a checkerboard of cells c wide
    /// (cut-off 0.5): classic AO by direct quadrature over the hemisphere (a ray at θ meets the quad at
    /// distance h / cos θ, beyond r it escapes; within r it escapes where the cell it meets is open).
    fn checkerboard_ao(x: f64, z: f64, h: f64, c: f64, r: f64) -> f64 {
        let (nt, np) = (1500, 3000);
        let mut open = 0.0;
        for i in 0..nt {
            let theta = (i as f64 + 0.5) / nt as f64 * std::f64::consts::FRAC_PI_2;
            let weight = theta.cos() * theta.sin() * (std::f64::consts::FRAC_PI_2 / nt as f64) * (std::f64::consts::TAU / np as f64) / std::f64::consts::PI;
            for j in 0..np {
                let phi = (j as f64 + 0.5) / np as f64 * std::f64::consts::TAU;
                let escapes = h / theta.cos() > r || {
                    let (hx, hz) = (x + h * theta.tan() * phi.cos(), z + h * theta.tan() * phi.sin());
                    ((hx / c).floor() + (hz / c).floor()) as i64 % 2 != 0
                };
                if escapes {
                    open += weight;
                }
            }
        }
        open
    }

    #[test]
    fn cut_outs_let_rays_through_where_their_mask_is_open() {
        // An 8 x 8 texture of 2 x 2 checker cells (4 x 4 texels each), repeated so that a cell is c wide:
        // solid where floor(x / c) + floor(z / c) is even. Bilinear sampling crosses 0.5 exactly at the
        // cells' edges, so the traced mask is the quadrature's.
        let (h, c, r) = (1.0f32, 1.0f32, 4.0f32);
        let alpha: Vec<u8> = (0..64).map(|i| if ((i % 8) / 4 + (i / 8) / 4) % 2 == 0 { 255 } else { 0 }).collect();
        let mask = AlphaMask { width: 8, height: 8, alpha, factor: 1.0, cutoff: 0.5 };
        let s = 40.0f32;
        let corners = [[-s, h, -s], [s, h, -s], [s, h, s], [-s, h, s]];
        let uv = |p: [f32; 3]| [p[0] / (2.0 * c), p[2] / (2.0 * c)];
        let tris = [[corners[0], corners[1], corners[2]], [corners[0], corners[2], corners[3]]];
        let cut: Vec<Option<CutOut>> = tris.iter().map(|t| Some(CutOut { uvs: t.map(uv), mask: 0 })).collect();
        let params = TruthParams { radius: r, ..params(Kind::Ao, 100_000) };
        // Under the centre of a solid cell, of an open one, and under an edge between them.
        let points = [(0.5f32, 0.5f32), (1.5, 0.5), (1.0, 0.25)];
        let pixels: Vec<_> = points.iter().map(|(x, z)| at(*x, *z)).collect();
        let solid_quad = f64::from(h / r).powi(2);
        for bvh in [Bvh::Embree, Bvh::Obvhs] {
            let masked = integrate(&Tracer::with_cut_outs(&tris, &cut, vec![mask.clone()], bvh), &pixels, &params, |_, _| {});
            let ignored = integrate(&Tracer::with_bvh(&tris, bvh), &pixels, &params, |_, _| {});
            for (k, (x, z)) in points.iter().enumerate() {
                let expected = checkerboard_ao(f64::from(*x), f64::from(*z), f64::from(h), f64::from(c), f64::from(r));
                let traced = masked.values[k];
                assert!((traced - expected).abs() < 4.0 * masked.std_error[k] + 2e-3, "{bvh:?} at ({x}, {z}): traced {traced}, quadrature {expected}");
                assert!(
                    (ignored.values[k] - solid_quad).abs() < 4.0 * ignored.std_error[k] + 1e-3,
                    "{bvh:?}: solid quad {}, expected {solid_quad}",
                    ignored.values[k]
                );
                assert!(traced - ignored.values[k] > 0.2, "{bvh:?} at ({x}, {z}): the mask changed nothing ({traced} against {})", ignored.values[k]);
            }
            // The open cell lets more light through than the solid one.
            assert!(masked.values[1] > masked.values[0] + 0.05, "{bvh:?}: {:?}", masked.values);
        }
    }

    #[test]
    fn a_mask_without_texture_is_its_factor_against_the_cutoff() {
        assert!(AlphaMask::constant(0.6, 0.5).solid_at([0.3, 0.7]));
        assert!(!AlphaMask::constant(0.4, 0.5).solid_at([0.3, 0.7]));
        // Bilinear with wrapping: halfway between the last and the first texel of a row.
        let mask = AlphaMask { width: 2, height: 1, alpha: vec![0, 255], factor: 1.0, cutoff: 0.5 };
        assert!((mask.alpha_at([0.0, 0.5]) - 0.5).abs() < 1e-6);
        assert!((mask.alpha_at([0.75, 0.5]) - 1.0).abs() < 1e-6);
        assert!((mask.alpha_at([1.25, 0.5]) - 0.0).abs() < 1e-6);
    }

    #[test]
    fn single_sided_surfaces_occlude_from_behind() {
        // The same quad wound either way: a ray meets it from behind as surely as from the front.
        let h = 1.0;
        let up = [[-5.0, h, -5.0], [5.0, h, -5.0], [5.0, h, 5.0]];
        let down = [up[0], up[2], up[1]];
        let p = TruthParams { radius: 4.0, ..params(Kind::Ao, 20_000) };
        for bvh in [Bvh::Embree, Bvh::Obvhs] {
            let a = integrate(&Tracer::with_bvh(&[up], bvh), &[at(2.0, -1.0)], &p, |_, _| {});
            let b = integrate(&Tracer::with_bvh(&[down], bvh), &[at(2.0, -1.0)], &p, |_, _| {});
            assert!((a.values[0] - b.values[0]).abs() < 1e-3, "{bvh:?}: {} against {}", a.values[0], b.values[0]);
            assert!(a.values[0] < 0.5, "{bvh:?}: {}", a.values[0]);
        }
    }

    /// A pinhole camera for the depth-buffer tests: eye, unit axes, tan of the half field of view.
    struct Pinhole {
        eye: Vec3A,
        forward: Vec3A,
        right: Vec3A,
        up: Vec3A,
        tan: f32,
        width: u32,
        height: u32,
    }

    impl Pinhole {
        fn new(eye: [f32; 3], target: [f32; 3], fov_deg: f32, width: u32, height: u32) -> Self {
            let eye = Vec3A::from(eye);
            let forward = (Vec3A::from(target) - eye).normalize();
            let right = forward.cross(Vec3A::Y).normalize();
            let up = right.cross(forward);
            Self { eye, forward, right, up, tan: (fov_deg.to_radians() / 2.0).tan(), width, height }
        }
        fn ray(&self, x: u32, y: u32) -> Vec3A {
            let aspect = self.width as f32 / self.height as f32;
            let sx = ((x as f32 + 0.5) / self.width as f32 * 2.0 - 1.0) * self.tan * aspect;
            let sy = (1.0 - (y as f32 + 0.5) / self.height as f32 * 2.0) * self.tan;
            (self.forward + self.right * sx + self.up * sy).normalize()
        }
        fn project(&self, p: [f32; 3]) -> Option<[f32; 3]> {
            let q = Vec3A::from(p) - self.eye;
            let z = q.dot(self.forward);
            (z > 0.0).then(|| {
                let aspect = self.width as f32 / self.height as f32;
                let x = (q.dot(self.right) / z / (self.tan * aspect) + 1.0) * 0.5 * self.width as f32;
                let y = (1.0 - q.dot(self.up) / z / self.tan) * 0.5 * self.height as f32;
                [x, y, z]
            })
        }
        /// The view by brute force over the triangles: per pixel its linear depth (0: nothing) and the
        /// sample (position, normal facing the camera, depth).
        fn render(&self, tris: &[[[f32; 3]; 3]]) -> (Vec<f32>, Vec<Option<Sample>>) {
            let mut depth = Vec::new();
            let mut samples = Vec::new();
            for y in 0..self.height {
                for x in 0..self.width {
                    let dir = self.ray(x, y);
                    let mut best: Option<(f32, Vec3A)> = None;
                    for t in tris {
                        let tri = RtTriangle::from(&Triangle { v0: t[0].into(), v1: t[1].into(), v2: t[2].into() });
                        let d = tri.intersect(&Ray::new(self.eye, dir, 0.0, f32::INFINITY));
                        if d.is_finite() && best.is_none_or(|(b, _)| d < b) {
                            let n = (Vec3A::from(t[1]) - Vec3A::from(t[0])).cross(Vec3A::from(t[2]) - Vec3A::from(t[0])).normalize();
                            best = Some((d, if n.dot(dir) > 0.0 { -n } else { n }));
                        }
                    }
                    match best {
                        Some((d, n)) => {
                            let p = self.eye + dir * d;
                            let z = (p - self.eye).dot(self.forward);
                            depth.push(z);
                            samples.push(Some(Sample { position: p.to_array(), normal: n.to_array(), depth: z }));
                        }
                        None => {
                            depth.push(0.0);
                            samples.push(None);
                        }
                    }
                }
            }
            (depth, samples)
        }
    }

    /// The 12 triangles of an axis-aligned box.
    fn cuboid(lo: [f32; 3], hi: [f32; 3]) -> Vec<[[f32; 3]; 3]> {
        let c = |i: usize| [if i & 1 == 0 { lo[0] } else { hi[0] }, if i & 2 == 0 { lo[1] } else { hi[1] }, if i & 4 == 0 { lo[2] } else { hi[2] }];
        let faces = [[0, 1, 3, 2], [4, 6, 7, 5], [0, 4, 5, 1], [2, 3, 7, 6], [0, 2, 6, 4], [1, 5, 7, 3]];
        faces.iter().flat_map(|f| quad(c(f[0]), c(f[1]), c(f[2]), c(f[3]))).collect()
    }

    #[test]
    fn where_the_camera_sees_everything_the_depth_buffer_integral_is_the_full_one() {
        // A floor and a wall meeting in a crease, framed so that everything within r of the pixels tested
        // is on screen: the same rays meet the same (seen) surfaces.
        let s = 100.0;
        let mut tris = Vec::new();
        tris.extend(quad([-s, 0.0, -s], [s, 0.0, -s], [s, 0.0, s], [-s, 0.0, s]));
        tris.extend(quad([0.0, 0.0, -s], [0.0, s, -s], [0.0, s, s], [0.0, 0.0, s]));
        let camera = Pinhole::new([3.0, 2.0, 0.0], [0.4, 0.3, 0.0], 70.0, 96, 72);
        let (depth, samples) = camera.render(&tris);
        let project = |p: [f32; 3]| camera.project(p);
        let view = DepthView { width: 96, height: 72, depth: &depth, project: &project, tolerance: DepthView::TOLERANCE };
        // The floor pixels within 0.6 of the crease and 0.5 of the middle.
        let near: Vec<Option<Sample>> = samples.iter().map(|s| s.filter(|s| s.normal[1] > 0.9 && s.position[0] < 0.6 && s.position[2].abs() < 0.5)).collect();
        assert!(near.iter().flatten().count() > 50);
        for kind in Kind::ALL {
            let p = TruthParams { radius: 0.5, sigma: 0.5, ..params(kind, 256) };
            for bvh in [Bvh::Embree, Bvh::Obvhs] {
                let tracer = Tracer::with_bvh(&tris, bvh);
                let full = integrate(&tracer, &near, &p, |_, _| {});
                let seen = integrate_seen(&tracer, &near, &p, Some(&view), |_, _| {});
                let mask: Vec<bool> = near.iter().map(Option::is_some).collect();
                let noise = full.noise_rmse(Some(&mask));
                let worst = full.values.iter().zip(&seen.values).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
                assert!(worst <= noise, "{kind:?} {bvh:?}: seen and full differ by {worst} (noise {noise})");
                assert!(full.values.iter().zip(&mask).any(|(v, m)| *m && *v < 0.9), "{kind:?}: the crease occludes nothing");
            }
        }
    }

    #[test]
    fn geometry_the_camera_cannot_see_is_the_hidden_term() {
        // A slab hovering over a floor, seen from above and in front: the floor just in front of it is seen,
        // and so is the slab's front face, but not its underside, which shades that floor. Far from the
        // slab nothing is within r, and both integrals are exactly 1.
        let s = 50.0;
        let mut tris = quad([-s, 0.0, -s], [s, 0.0, -s], [s, 0.0, s], [-s, 0.0, s]).to_vec();
        tris.extend(cuboid([-1.0, 0.3, -1.0], [1.0, 0.6, 1.0]));
        let camera = Pinhole::new([0.0, 3.0, 4.0], [0.0, 0.0, 0.5], 60.0, 96, 72);
        let (depth, samples) = camera.render(&tris);
        let project = |p: [f32; 3]| camera.project(p);
        let view = DepthView { width: 96, height: 72, depth: &depth, project: &project, tolerance: DepthView::TOLERANCE };
        let floor = |s: &Sample| s.normal[1] > 0.9 && s.position[1].abs() < 1e-3;
        let front: Vec<bool> =
            samples.iter().map(|s| s.is_some_and(|s| floor(&s) && s.position[0].abs() < 0.7 && s.position[2] > 1.02 && s.position[2] < 1.3)).collect();
        let far: Vec<bool> = samples.iter().map(|s| s.is_some_and(|s| floor(&s) && (s.position[2] > 2.2 || s.position[0].abs() > 2.2))).collect();
        assert!(front.iter().filter(|m| **m).count() > 20 && far.iter().filter(|m| **m).count() > 20);
        let p = TruthParams { radius: 1.0, ..params(Kind::Ao, 2048) };
        for bvh in [Bvh::Embree, Bvh::Obvhs] {
            let tracer = Tracer::with_bvh(&tris, bvh);
            let full = integrate(&tracer, &samples, &p, |_, _| {});
            let seen = integrate_seen(&tracer, &samples, &p, Some(&view), |_, _| {});
            let mean = |mask: &[bool]| {
                let d: Vec<f64> = (0..samples.len()).filter(|i| mask[*i]).map(|i| seen.values[i] - full.values[i]).collect();
                d.iter().sum::<f64>() / d.len() as f64
            };
            let (hidden_front, noise) = (mean(&front), full.noise_rmse(Some(&front)));
            assert!(hidden_front > 4.0 * noise, "{bvh:?}: hidden term in front of the slab {hidden_front} (noise {noise})");
            for i in (0..samples.len()).filter(|i| far[*i]) {
                assert_eq!((full.values[i], seen.values[i]), (1.0, 1.0), "{bvh:?}: pixel {i}");
            }
        }
    }

    #[test]
    fn an_occluder_behind_a_wall_is_hidden_only_where_it_shades() {
        // A wall across the view at z = 2 with a gap |x| < 0.5 the camera looks through; behind the wall's
        // right panel stands a box the camera cannot see. The floor seen through the gap next to the box is
        // shaded by it: the hidden term is positive there (the depth buffer's integral is lighter). In front
        // of the wall, whose faces the camera sees, the hidden term is nil though the wall occludes.
        let s = 30.0;
        let mut tris = quad([-s, 0.0, -s], [s, 0.0, -s], [s, 0.0, s], [-s, 0.0, s]).to_vec();
        tris.extend(cuboid([-6.0, 0.0, 2.0], [-0.5, 4.0, 2.1]));
        tris.extend(cuboid([0.5, 0.0, 2.0], [6.0, 4.0, 2.1]));
        tris.extend(cuboid([1.2, 0.0, -1.4], [2.0, 0.8, -0.6]));
        let camera = Pinhole::new([0.0, 1.5, 5.0], [0.0, 0.0, -1.0], 90.0, 160, 120);
        let (depth, samples) = camera.render(&tris);
        let project = |p: [f32; 3]| camera.project(p);
        let view = DepthView { width: 160, height: 120, depth: &depth, project: &project, tolerance: DepthView::TOLERANCE };
        let box_hidden = [Vec3A::new(1.2, 0.4, -1.0), Vec3A::new(1.2, 0.7, -0.6)].iter().all(|p| !view.sees(p.to_array()));
        assert!(box_hidden, "the box should be out of the camera's sight");
        let floor = |s: &Sample| s.normal[1] > 0.9 && s.position[1].abs() < 1e-3;
        let region = |f: &dyn Fn(&Sample) -> bool| -> Vec<bool> { samples.iter().map(|s| s.is_some_and(|s| floor(&s) && f(&s))).collect() };
        let shaded = region(&|s| s.position[2] > -1.4 && s.position[2] < -0.6 && s.position[0] > 0.75 && s.position[0] < 1.15);
        // (Away from the gap, whose side faces are edge-on to the camera, thinner than a pixel, so the depth
        // buffer does not hold them either; and not so far out that what shades them is off screen.)
        let in_front = region(&|s| s.position[2] > 2.15 && s.position[2] < 2.8 && s.position[0].abs() > 1.6 && s.position[0].abs() < 2.4);
        let count = |m: &[bool]| m.iter().filter(|m| **m).count();
        assert!(count(&shaded) >= 4 && count(&in_front) > 50, "{} shaded, {} in front", count(&shaded), count(&in_front));
        let p = TruthParams { radius: 1.0, ..params(Kind::Ao, 2048) };
        for bvh in [Bvh::Embree, Bvh::Obvhs] {
            let tracer = Tracer::with_bvh(&tris, bvh);
            let full = integrate(&tracer, &samples, &p, |_, _| {});
            let seen = integrate_seen(&tracer, &samples, &p, Some(&view), |_, _| {});
            let hidden = |mask: &[bool]| -> Vec<f64> { (0..samples.len()).filter(|i| mask[*i]).map(|i| seen.values[i] - full.values[i]).collect() };
            let there = hidden(&shaded);
            let noise = full.noise_rmse(Some(&shaded));
            let mean = there.iter().sum::<f64>() / there.len() as f64;
            assert!(mean > 4.0 * noise, "{bvh:?}: hidden term next to the box {mean} (noise {noise})");
            let front: Vec<usize> = (0..samples.len()).filter(|i| in_front[*i]).collect();
            assert!(front.iter().any(|i| full.values[*i] < 0.9), "{bvh:?}: the wall should occlude the floor in front of it");
            // A few rays per thousand may meet the wall within a pixel of where it meets the floor, where the
            // depth test's tolerance decides; nothing more.
            let worst = front.iter().map(|i| (seen.values[*i] - full.values[*i]).abs()).fold(0.0, f64::max);
            let front_noise = full.noise_rmse(Some(&in_front));
            assert!(worst < 0.01 && worst < front_noise, "{bvh:?}: in front of the wall the hidden term reaches {worst} (noise {front_noise})");
        }
    }
}
