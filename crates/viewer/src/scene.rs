//! The scene as the renderer sees it: meshes (positions, normals, indices, a base colour), instances that
//! place them in the world, and bounds. Loading keeps only what shading uses.

use glam::{Mat3, Mat4, Vec3};

/// One triangle mesh with one material's base colour (linear RGBA).
#[derive(Clone, Debug, Default)]
pub struct Mesh {
    pub name: String,
    pub positions: Vec<[f32; 3]>,
    pub normals: Vec<[f32; 3]>,
    pub indices: Vec<u32>,
    pub base_color: [f32; 4],
}

impl Mesh {
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }
}

/// A mesh placed in the world.
#[derive(Clone, Copy, Debug)]
pub struct Instance {
    pub mesh: usize,
    pub world_from_local: Mat4,
}

/// Axis-aligned bounds in world space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds {
    pub min: Vec3,
    pub max: Vec3,
}

impl Bounds {
    pub fn empty() -> Self {
        Self { min: Vec3::splat(f32::INFINITY), max: Vec3::splat(f32::NEG_INFINITY) }
    }
    pub fn include(&mut self, p: Vec3) {
        self.min = self.min.min(p);
        self.max = self.max.max(p);
    }
    pub fn is_valid(&self) -> bool {
        self.min.is_finite() && self.max.is_finite() && self.min.cmple(self.max).all()
    }
    pub fn center(&self) -> Vec3 {
        0.5 * (self.min + self.max)
    }
    pub fn diagonal(&self) -> f32 {
        (self.max - self.min).length()
    }
}

/// Everything loaded from a file or generated, plus a summary of what loading skipped.
#[derive(Clone, Debug, Default)]
pub struct Scene {
    pub name: String,
    pub meshes: Vec<Mesh>,
    pub instances: Vec<Instance>,
    /// One line per kind of item the loader ignored ("3 line primitives", ...).
    pub skipped: Vec<String>,
}

/// World-space vertices of every instance, ready for one vertex buffer.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct WorldVertex {
    pub position: [f32; 3],
    pub normal: [f32; 3],
    pub color: [f32; 4],
}

impl Scene {
    /// Triangles after instancing.
    pub fn triangle_count(&self) -> usize {
        self.instances.iter().map(|i| self.meshes[i.mesh].triangle_count()).sum()
    }

    pub fn bounds(&self) -> Bounds {
        let mut b = Bounds::empty();
        for inst in &self.instances {
            for p in &self.meshes[inst.mesh].positions {
                let w = inst.world_from_local.transform_point3(Vec3::from(*p));
                if w.is_finite() {
                    b.include(w);
                }
            }
        }
        b
    }

    /// Flattens the instances into world space (normals by the inverse transpose, so non-uniform scale
    /// keeps them perpendicular).
    pub fn world_geometry(&self) -> (Vec<WorldVertex>, Vec<u32>) {
        let mut vertices = Vec::new();
        let mut indices = Vec::with_capacity(self.triangle_count() * 3);
        for inst in &self.instances {
            let mesh = &self.meshes[inst.mesh];
            let base = vertices.len() as u32;
            let normal_matrix = Mat3::from_mat4(inst.world_from_local).inverse().transpose();
            // A mirroring transform flips the winding; keep triangles front-facing.
            let mirrored = Mat3::from_mat4(inst.world_from_local).determinant() < 0.0;
            for (p, n) in mesh.positions.iter().zip(&mesh.normals) {
                let n = (normal_matrix * Vec3::from(*n)).normalize_or_zero();
                vertices.push(WorldVertex {
                    position: inst.world_from_local.transform_point3(Vec3::from(*p)).to_array(),
                    normal: n.to_array(),
                    color: mesh.base_color,
                });
            }
            for tri in mesh.indices.chunks_exact(3) {
                if mirrored {
                    indices.extend([base + tri[0], base + tri[2], base + tri[1]]);
                } else {
                    indices.extend(tri.iter().map(|i| base + i));
                }
            }
        }
        (vertices, indices)
    }

    /// The default AO radius for this scene: 4% of its bounding diagonal, to two significant digits.
    pub fn default_radius(&self) -> f32 {
        let d = self.bounds().diagonal();
        if !(d.is_finite() && d > 0.0) {
            return ao_core::AoParams::default().radius;
        }
        let r = 0.04 * d;
        let scale = 10f32.powf(r.log10().floor() - 1.0);
        ((r / scale).round() * scale).clamp(1e-5, 1e5)
    }
}

/// Smooth per-vertex normals, area-weighted from the faces, for meshes that have none.
pub fn generate_normals(positions: &[[f32; 3]], indices: &[u32]) -> Vec<[f32; 3]> {
    let mut acc = vec![Vec3::ZERO; positions.len()];
    for tri in indices.chunks_exact(3) {
        let [a, b, c] = [tri[0], tri[1], tri[2]].map(|i| Vec3::from(positions[i as usize]));
        let face = (b - a).cross(c - a);
        if face.is_finite() {
            for i in tri {
                acc[*i as usize] += face;
            }
        }
    }
    acc.into_iter().map(|n| n.normalize_or_zero().to_array()).collect()
}
