//! Tangents for normal-mapped meshes without their own, as glTF asks: MikkTSpace (`bevy_mikktspace`),
//! over the triangles' positions, normals and texture coordinates. MikkTSpace gives a tangent per corner
//! of each triangle; corners that share a vertex are averaged into that vertex (they agree except where
//! the tangent space splits, along UV seams the vertices already do not share).

use glam::Vec3;

struct Corners<'a> {
    positions: &'a [[f32; 3]],
    normals: &'a [[f32; 3]],
    uvs: &'a [[f32; 2]],
    indices: &'a [u32],
    /// Per vertex: the sum of its corners' tangents and of their bitangent signs.
    sums: Vec<(Vec3, f32)>,
}

impl Corners<'_> {
    fn vertex(&self, face: usize, vert: usize) -> usize {
        self.indices[face * 3 + vert] as usize
    }
}

impl bevy_mikktspace::Geometry for Corners<'_> {
    fn num_faces(&self) -> usize {
        self.indices.len() / 3
    }
    fn num_vertices_of_face(&self, _face: usize) -> usize {
        3
    }
    fn position(&self, face: usize, vert: usize) -> [f32; 3] {
        self.positions[self.vertex(face, vert)]
    }
    fn normal(&self, face: usize, vert: usize) -> [f32; 3] {
        self.normals[self.vertex(face, vert)]
    }
    fn tex_coord(&self, face: usize, vert: usize) -> [f32; 2] {
        self.uvs[self.vertex(face, vert)]
    }
    fn set_tangent(&mut self, tangent_space: Option<bevy_mikktspace::TangentSpace>, face: usize, vert: usize) {
        if let Some(t) = tangent_space {
            let [x, y, z, w] = t.tangent_encoded();
            let v = self.vertex(face, vert);
            self.sums[v].0 += Vec3::new(x, y, z);
            self.sums[v].1 += w;
        }
    }
}

/// MikkTSpace tangents (xyz, and w the bitangent's sign as glTF defines it: bitangent = w · normal ×
/// tangent, pointing up the image, towards decreasing v) for a triangle list; a vertex no triangle gives
/// one gets a tangent perpendicular to its normal.
pub fn generate(positions: &[[f32; 3]], normals: &[[f32; 3]], uvs: &[[f32; 2]], indices: &[u32]) -> Vec<[f32; 4]> {
    let mut corners = Corners { positions, normals, uvs, indices, sums: vec![(Vec3::ZERO, 0.0); positions.len()] };
    // The crate's error type has no values: generation cannot fail.
    let _ = bevy_mikktspace::generate_tangents(&mut corners);
    corners
        .sums
        .iter()
        .zip(normals)
        .map(|((t, w), n)| {
            let n = Vec3::from(*n);
            // Kept perpendicular to the vertex normal, as the G-buffer's frame expects.
            let t = (*t - n * n.dot(*t)).try_normalize().unwrap_or_else(|| n.any_orthonormal_vector());
            // MikkTSpace's sign makes n × t point along increasing v; glTF's bitangent points the other
            // way, up the image (its v runs down the image and a normal map's +Y is up), so it flips.
            t.extend(if *w < 0.0 { 1.0 } else { -1.0 }).to_array()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_quad_gets_the_tangent_along_increasing_u_and_the_sign_of_its_v() {
        // The xy unit square facing +z, u along +x. With v along -y (the image upright, as glTF lays it
        // out) the bitangent n × t = +y is up the image: w = 1; with v along +y (the image mirrored) w = -1.
        let positions = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]];
        let normals = [[0.0, 0.0, 1.0]; 4];
        let indices = [0, 1, 2, 0, 2, 3];
        for (uvs, sign) in [([[0.0, 1.0], [1.0, 1.0], [1.0, 0.0], [0.0, 0.0]], 1.0), ([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]], -1.0)] {
            for t in super::generate(&positions, &normals, &uvs, &indices) {
                assert!((t[0] - 1.0).abs() < 1e-5 && t[1].abs() < 1e-5 && t[2].abs() < 1e-5, "{t:?}");
                assert_eq!(t[3], sign, "{t:?}");
            }
        }
    }
}
