//! Synthetic G-buffers with known geometry, for tests and demonstrations: each is ray-cast exactly through
//! every pixel centre of a camera described by `projection`.

use crate::cpu::gbuffer::GBuffer;
use crate::error::AoError;
use crate::projection::Projection;

/// A surface hit: linear depth and view-space normal.
pub type Hit = Option<(f64, [f64; 3])>;

/// Casts a ray through every pixel centre; `hit(origin-free direction)` returns the distance along the
/// ray's -z component (the linear depth) and the normal. For perspective projections (rays from the eye).
pub fn raycast(width: u32, height: u32, projection: &Projection, hit: impl Fn([f64; 3]) -> Hit) -> Result<GBuffer, AoError> {
    raycast_from(width, height, projection, |_, dir| hit(dir))
}

/// Casts the camera ray of every pixel centre, for either projection: `hit(origin, direction)` with the
/// direction's z = -1 (from the eye in perspective; from the pixel's point on the plane z = 0, along -z,
/// in an orthographic view), returning the linear depth of the hit and the normal.
pub fn raycast_from(width: u32, height: u32, projection: &Projection, hit: impl Fn([f64; 3], [f64; 3]) -> Hit) -> Result<GBuffer, AoError> {
    let mut depth = Vec::with_capacity((width * height) as usize);
    let mut normal = Vec::with_capacity((width * height) as usize);
    for y in 0..height {
        for x in 0..width {
            let pixel = [f64::from(x) + 0.5, f64::from(y) + 0.5];
            let (origin, dir) =
                if projection.orthographic { (projection.unproject(pixel, 0.0), [0.0, 0.0, -1.0]) } else { ([0.0; 3], projection.unproject(pixel, 1.0)) };
            match hit(origin, dir) {
                Some((d, n)) => {
                    depth.push(d as f32);
                    normal.push(n.map(|c| c as f32));
                }
                None => {
                    depth.push(0.0);
                    normal.push([0.0; 3]);
                }
            }
        }
    }
    GBuffer::new(width, height, depth, normal)
}

/// Nearest positive hit of a ray from the origin with direction `dir` (z = -1) on the plane
/// `dot(n, p) = offset`, as a linear depth.
pub fn plane_hit(dir: [f64; 3], n: [f64; 3], offset: f64) -> Option<f64> {
    plane_hit_from([0.0; 3], dir, n, offset)
}

/// The same from `origin` (on the plane z = 0): the ray parameter is the linear depth.
pub fn plane_hit_from(origin: [f64; 3], dir: [f64; 3], n: [f64; 3], offset: f64) -> Option<f64> {
    let denom = n[0] * dir[0] + n[1] * dir[1] + n[2] * dir[2];
    if denom.abs() < 1e-12 {
        return None;
    }
    let t = (offset - (n[0] * origin[0] + n[1] * origin[1] + n[2] * origin[2])) / denom;
    (t > 0.0).then_some(t)
}

/// Nearest positive hit with a sphere, as a linear depth, and the outward normal there.
pub fn sphere_hit(dir: [f64; 3], centre: [f64; 3], radius: f64) -> Option<(f64, [f64; 3])> {
    let a = dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2];
    let b = -2.0 * (dir[0] * centre[0] + dir[1] * centre[1] + dir[2] * centre[2]);
    let c = centre[0] * centre[0] + centre[1] * centre[1] + centre[2] * centre[2] - radius * radius;
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        return None;
    }
    let t = (-b - disc.sqrt()) / (2.0 * a);
    if t <= 0.0 {
        return None;
    }
    let p = dir.map(|d| d * t);
    let n = [(p[0] - centre[0]) / radius, (p[1] - centre[1]) / radius, (p[2] - centre[2]) / radius];
    Some((t, n))
}

/// A view looking down at a ground plane y = -height_below_eye, tilted by `pitch_rad`, in view space.
fn ground(pitch_rad: f64, height_below_eye: f64) -> ([f64; 3], f64) {
    // The world's up vector seen from a camera pitched down by `pitch_rad`.
    let up = [0.0, pitch_rad.cos(), pitch_rad.sin()];
    (up, -height_below_eye)
}

/// An open floor seen from above at an angle.
pub fn plane(width: u32, height: u32, projection: &Projection) -> Result<GBuffer, AoError> {
    let (n, offset) = ground(0.6, 2.0);
    raycast_from(width, height, projection, |o, dir| plane_hit_from(o, dir, n, offset).map(|t| (t, n)))
}

/// The inside of a corner where the floor meets a wall facing the camera: the wall's normal points at the
/// camera, the floor's up. `wall_depth` is the wall's distance along the view axis.
pub fn inner_corner(width: u32, height: u32, projection: &Projection, wall_depth: f64) -> Result<GBuffer, AoError> {
    let (floor_n, floor_offset) = ground(0.5, 1.0);
    // A wall perpendicular to the floor, facing the camera: normal = horizontal component towards the eye.
    let wall_n = [0.0, -floor_n[2], floor_n[1]];
    let wall_offset = -wall_depth * floor_n[1];
    raycast_from(width, height, projection, |o, dir| {
        let floor = plane_hit_from(o, dir, floor_n, floor_offset).map(|t| (t, floor_n));
        let wall = plane_hit_from(o, dir, wall_n, wall_offset).map(|t| (t, wall_n));
        nearest(floor, wall)
    })
}

/// A sphere resting on the floor.
pub fn sphere_on_plane(width: u32, height: u32, projection: &Projection) -> Result<GBuffer, AoError> {
    let (n, offset) = ground(0.5, 1.0);
    let radius = 0.5;
    // Centre: 4 units ahead along the floor direction, `radius` above the floor.
    let forward = [0.0, n[2], -n[1]];
    let c: [f64; 3] = std::array::from_fn(|k| forward[k] * 4.0 + n[k] * (offset + radius));
    raycast_from(width, height, projection, |o, dir| {
        let floor = plane_hit_from(o, dir, n, offset).map(|t| (t, n));
        nearest(floor, sphere_hit(dir, std::array::from_fn(|k| c[k] - o[k]), radius))
    })
}

/// A floor pitched down by `pitch_rad`, 2 units below the eye, cut by grooves of rectangular section that
/// run across the view (along world x): each groove is `(z_start, width)` in world z (the floor recedes
/// along -z) and `depth` deep. Narrow grooves far away are one or two pixels wide.
pub fn grooved_floor(width: u32, height: u32, projection: &Projection, pitch_rad: f64, grooves: &[(f64, f64)], depth: f64) -> Result<GBuffer, AoError> {
    let (s, c) = pitch_rad.sin_cos();
    let to_world = move |v: [f64; 3]| [v[0], v[1] * c + v[2] * s, -v[1] * s + v[2] * c];
    let to_view = move |w: [f64; 3]| [w[0], w[1] * c - w[2] * s, w[1] * s + w[2] * c];
    let eye_height = 2.0;
    raycast(width, height, projection, |dir| {
        let w = to_world(dir);
        if w[1] >= 0.0 {
            return None;
        }
        // Linear depth along the view axis is the ray parameter, since `dir` has z = -1 in view space.
        let t_top = eye_height / -w[1];
        let z_top = w[2] * t_top;
        let Some(&(z0, gw)) = grooves.iter().find(|(z0, gw)| z_top >= *z0 && z_top <= z0 + gw) else {
            return Some((t_top, to_view([0.0, 1.0, 0.0])));
        };
        let t_bottom = (eye_height + depth) / -w[1];
        // The ray moves towards -z (away from the eye), so it can meet the groove's far wall (z = z0, facing +z).
        if w[2] < 0.0 {
            let t_wall = z0 / w[2];
            if t_wall > t_top && t_wall < t_bottom {
                return Some((t_wall, to_view([0.0, 0.0, 1.0])));
            }
        } else if w[2] > 0.0 {
            let t_wall = (z0 + gw) / w[2];
            if t_wall > t_top && t_wall < t_bottom {
                return Some((t_wall, to_view([0.0, 0.0, -1.0])));
            }
        }
        Some((t_bottom, to_view([0.0, 1.0, 0.0])))
    })
}

/// A rough terrain: a height field y = h(x, z) of sums of sines, found by marching each ray.
pub fn height_field(width: u32, height: u32, projection: &Projection) -> Result<GBuffer, AoError> {
    let pitch: f64 = 0.55;
    let (s, c) = pitch.sin_cos();
    // view -> world rotation for a camera pitched down, at height 2.
    let to_world = move |v: [f64; 3]| [v[0], v[1] * c + v[2] * s, -v[1] * s + v[2] * c];
    let to_view = move |w: [f64; 3]| [w[0], w[1] * c - w[2] * s, w[1] * s + w[2] * c];
    let eye_height = 2.0;
    let h = |x: f64, z: f64| 0.25 * (1.7 * x).sin() * (1.3 * z).cos() + 0.1 * (4.1 * x + 2.3 * z).sin();
    let grad = |x: f64, z: f64| {
        let dx = 0.25 * 1.7 * (1.7 * x).cos() * (1.3 * z).cos() + 0.1 * 4.1 * (4.1 * x + 2.3 * z).cos();
        let dz = -0.25 * 1.3 * (1.7 * x).sin() * (1.3 * z).sin() + 0.1 * 2.3 * (4.1 * x + 2.3 * z).cos();
        (dx, dz)
    };
    raycast(width, height, projection, |dir| {
        let w = to_world(dir);
        let f = |t: f64| eye_height + w[1] * t - h(w[0] * t, w[2] * t);
        let (mut t0, step) = (0.0, 0.02);
        let mut t1 = step;
        while t1 < 40.0 {
            if f(t1) < 0.0 {
                for _ in 0..60 {
                    let mid = 0.5 * (t0 + t1);
                    if f(mid) < 0.0 {
                        t1 = mid
                    } else {
                        t0 = mid
                    }
                }
                let (x, z) = (w[0] * t1, w[2] * t1);
                let (dx, dz) = grad(x, z);
                let len = (dx * dx + 1.0 + dz * dz).sqrt();
                let n = to_view([-dx / len, 1.0 / len, -dz / len]);
                return Some((t1, n));
            }
            t0 = t1;
            t1 += step;
        }
        None
    })
}

fn nearest(a: Hit, b: Hit) -> Hit {
    match (a, b) {
        (Some(a), Some(b)) => Some(if a.0 <= b.0 { a } else { b }),
        (a, None) => a,
        (None, b) => b,
    }
}
