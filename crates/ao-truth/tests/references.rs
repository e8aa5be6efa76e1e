//! The references against closed forms, each BVH against the other, cut-outs, and the seen/hidden split.

use ao_truth::*;
use glam34::Vec3A;
use obvhs::ray::Ray;
use obvhs::rt_triangle::RtTriangle;
use obvhs::triangle::Triangle;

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
    let mask = AlphaMask { width: 8, height: 8, alpha, factor: 1.0, cutoff: 0.5, wrap: [Wrap::Repeat; 2] };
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
    let mask = AlphaMask { width: 2, height: 1, alpha: vec![0, 255], factor: 1.0, cutoff: 0.5, wrap: [Wrap::Repeat; 2] };
    assert!((mask.alpha_at([0.0, 0.5]) - 0.5).abs() < 1e-6);
    assert!((mask.alpha_at([0.75, 0.5]) - 1.0).abs() < 1e-6);
    assert!((mask.alpha_at([1.25, 0.5]) - 0.0).abs() < 1e-6);
    // Clamped, u = 1.25 stays on the last texel; mirrored, it reads the row backwards (texel 1 again at
    // u = 1.25, texel 0 at u = 1.75).
    let clamped = AlphaMask { wrap: [Wrap::Clamp, Wrap::Repeat], ..mask.clone() };
    assert!((clamped.alpha_at([1.25, 0.5]) - 1.0).abs() < 1e-6);
    assert!((clamped.alpha_at([-0.5, 0.5]) - 0.0).abs() < 1e-6);
    let mirrored = AlphaMask { wrap: [Wrap::Mirror, Wrap::Repeat], ..mask };
    assert!((mirrored.alpha_at([1.25, 0.5]) - 1.0).abs() < 1e-6);
    assert!((mirrored.alpha_at([1.75, 0.5]) - 0.0).abs() < 1e-6);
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
