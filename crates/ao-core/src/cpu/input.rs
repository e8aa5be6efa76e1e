//! The input passes of [`crate::gpu::ao::Ao`] in f64: hardware depth made linear (`DepthProjection::linear`) and
//! view-space normals rebuilt from linear depth, as `shaders/input.wgsl` and `shaders/normals.wgsl` do.

use crate::projection::{is_geometry, Projection};

/// Linear depth for each hardware depth of `hardware` (row-major), 0 where there is no geometry.
pub fn linearize(hardware: &[f32], projection: &crate::gpu::ao::DepthProjection, clear_depth: f32) -> Vec<f32> {
    hardware.iter().map(|&d| projection.linear(f64::from(d), f64::from(clear_depth)) as f32).collect()
}

/// View-space unit normals rebuilt from the linear depth `depth` of a `width` x `height` image: at each pixel
/// with geometry, the cross product of the position differences towards the row and column neighbours on
/// the side whose depth is nearer the centre's, turned to face the eye; facing the eye where no neighbour has
/// geometry; zero where the pixel has none.
pub fn normals_from_depth(depth: &[f32], width: u32, height: u32, projection: &Projection) -> Vec<[f32; 3]> {
    let (w, h) = (width as i64, height as i64);
    let at = |x: i64, y: i64| -> f64 {
        if x < 0 || y < 0 || x >= w || y >= h {
            0.0
        } else {
            f64::from(depth[(y * w + x) as usize])
        }
    };
    let position = |x: i64, y: i64, d: f64| projection.unproject([x as f64 + 0.5, y as f64 + 0.5], d);
    let sub = |a: [f64; 3], b: [f64; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let mut out = Vec::with_capacity(depth.len());
    for y in 0..h {
        for x in 0..w {
            let d = at(x, y);
            if !is_geometry(d as f32) {
                out.push([0.0; 3]);
                continue;
            }
            let p = position(x, y, d);
            let tangent = |sx: i64, sy: i64| -> [f64; 3] {
                let (da, db) = (at(x + sx, y + sy), at(x - sx, y - sy));
                let (a, b) = (is_geometry(da as f32), is_geometry(db as f32));
                if a && (!b || (da - d).abs() <= (db - d).abs()) {
                    sub(position(x + sx, y + sy, da), p)
                } else if b {
                    sub(p, position(x - sx, y - sy, db))
                } else {
                    [0.0; 3]
                }
            };
            let (down, right) = (tangent(0, 1), tangent(1, 0));
            let n = [down[1] * right[2] - down[2] * right[1], down[2] * right[0] - down[0] * right[2], down[0] * right[1] - down[1] * right[0]];
            let eye = if projection.orthographic {
                [0.0, 0.0, 1.0]
            } else {
                let l = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
                [-p[0] / l, -p[1] / l, -p[2] / l]
            };
            let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
            let mut normal = if len > 0.0 { [n[0] / len, n[1] / len, n[2] / len] } else { eye };
            if normal[0] * eye[0] + normal[1] * eye[1] + normal[2] * eye[2] < 0.0 {
                normal = normal.map(|c| -c);
            }
            out.push(normal.map(|c| c as f32));
        }
    }
    out
}
