//! The triangles as rays see them: the BVH (Embree or obvhs) over the solid triangles and another over the
//! cut-outs, with the alpha test for the latter.

use glam34::Vec3A;
use obvhs::cwbvh::CwBvh;
use obvhs::ray::{Ray, RayHit};
use obvhs::rt_triangle::RtTriangle;
use obvhs::triangle::Triangle;

use std::time::Duration;

use crate::mask::{AlphaMask, CutOut};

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
pub(crate) struct ObvhsSet {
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
    pub(crate) source: Vec<Triangle>,
    /// Per triangle of `source`: its cut-out, if its material has one.
    cut: Vec<Option<CutOut>>,
    masks: Vec<AlphaMask>,
    /// Indices into `source` of the solid triangles and of the cut-outs (each set gets its own BVH, so
    /// the solid one keeps the fast any-hit query).
    pub(crate) solid_ids: Vec<u32>,
    pub(crate) cut_ids: Vec<u32>,
    /// With obvhs: its BVHs. Embree's are built by `integrate` itself (its binding ties a scene to a borrow
    /// of the device).
    pub(crate) obvhs: Option<[Option<ObvhsSet>; 2]>,
    /// Size of the scene, for the ray offset that avoids hitting the surface a ray starts on.
    pub(crate) scale: f32,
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
    pub(crate) fn solid_at(&self, i: u32, origin: Vec3A, dir: Vec3A, t: f32) -> bool {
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
pub(crate) trait Rays: Sync {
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

pub(crate) struct EmbreeRays<'a> {
    pub(crate) scene: embree::CommittedScene<'a>,
    pub(crate) source: &'a [u32],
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
pub(crate) fn embree_scene<'d>(device: &'d embree::Device, source: &[Triangle], ids: &[u32]) -> embree::Scene<'d> {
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
