//! The scene as the renderer sees it: meshes (positions, normals, texture coordinates, indices, a
//! material, tangents where it is normal-mapped), instances that place them in the world, materials (base
//! colour, metallic and roughness, baked occlusion, alpha cut-out, emission, normal map), decoded textures, the file's cameras, and bounds. Loading keeps only what shading
//! uses and lists what it skipped.

use glam::{Mat3, Mat4, Vec3};

use crate::model::bounds::Bounds;
use crate::model::camera::Camera;

/// One triangle mesh with one material.
#[derive(Clone, Debug, Default)]
pub struct Mesh {
    pub name: String,
    pub positions: Vec<[f32; 3]>,
    pub normals: Vec<[f32; 3]>,
    /// Texture coordinates (the set the base colour texture reads); empty when the mesh has none.
    pub uvs: Vec<[f32; 2]>,
    /// Linear RGBA vertex colours (`COLOR_0`), which multiply the base colour; empty when the mesh has none.
    pub colors: Vec<[f32; 4]>,
    /// Texture coordinates the emissive texture reads, where they differ from `uvs` (another set, or
    /// another texture transform); empty when the emissive texture reads `uvs`.
    pub emissive_uvs: Vec<[f32; 2]>,
    /// Tangents (xyz) with the bitangent's sign (w), for a normal-mapped material: the file's, or
    /// MikkTSpace's; empty when the mesh has no normal map.
    pub tangents: Vec<[f32; 4]>,
    pub indices: Vec<u32>,
    pub material: usize,
}

impl Mesh {
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }
}

/// A dielectric's reflectance at normal incidence with glTF's default index of refraction, 1.5.
pub const DIELECTRIC_F0: f32 = 0.04;

/// What shading uses of a material.
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    pub name: String,
    /// Linear RGBA factor.
    pub base_color: [f32; 4],
    /// Index into `Scene::textures` (sRGB).
    pub base_color_texture: Option<usize>,
    /// Alpha below this is cut out in the G-buffer; `None` is opaque.
    pub alpha_cutoff: Option<f32>,
    /// glTF's `BLEND`: see-through, its alpha the coverage. Instances of such meshes are in
    /// `Scene::blended`, drawn over the lit views and kept out of the G-buffer, the AO and the references.
    pub blend: bool,
    /// Both faces are drawn; single-sided materials have their back faces culled.
    pub double_sided: bool,
    /// How the base colour texture is read.
    pub sampler: Sampler,
    /// `KHR_materials_unlit`: the lit view shows the base colour as it is, without light or AO.
    pub unlit: bool,
    /// Emitted linear radiance: `emissiveFactor` times `KHR_materials_emissive_strength`; added to the lit
    /// image, neither lit nor occluded.
    pub emissive: [f32; 3],
    /// Index into `Scene::textures` (sRGB), multiplying `emissive`.
    pub emissive_texture: Option<usize>,
    /// How the emissive texture is read.
    pub emissive_sampler: Sampler,
    /// Index into `Scene::textures` (linear): a tangent-space normal map, read through the base colour's
    /// texture coordinates, for the lit views' shading (the AO keeps the geometric normal).
    pub normal_texture: Option<usize>,
    /// glTF's `normalTexture.scale`: multiplies the map's x and y.
    pub normal_scale: f32,
    /// How the normal map is read.
    pub normal_sampler: Sampler,
    /// glTF's `metallicFactor` (0 dielectric, 1 metal), multiplying the texture's blue channel.
    pub metallic: f32,
    /// glTF's `roughnessFactor`, perceptual roughness (the GGX lobe's α is its square), multiplying the
    /// texture's green channel.
    pub roughness: f32,
    /// Index into `Scene::textures` (linear): `metallicRoughnessTexture`, read through the base colour's
    /// texture coordinates.
    pub metallic_roughness_texture: Option<usize>,
    /// How the metallic-roughness texture is read.
    pub metallic_roughness_sampler: Sampler,
    /// Index into `Scene::textures` (linear): `occlusionTexture`, baked ambient occlusion in its red
    /// channel, read through the base colour's texture coordinates.
    pub occlusion_texture: Option<usize>,
    /// glTF's `occlusionTexture.strength`: the occlusion applied is `1 + strength (o - 1)`.
    pub occlusion_strength: f32,
    /// How the occlusion texture is read.
    pub occlusion_sampler: Sampler,
    /// A dielectric's reflectance at normal incidence: 0.04 (an index of refraction of 1.5), or what
    /// `KHR_materials_ior` and `KHR_materials_specular`'s factors make of it. A metal reflects its base
    /// colour instead.
    pub specular_f0: f32,
}

impl Material {
    pub fn plain(name: &str, base_color: [f32; 4]) -> Self {
        Self {
            name: name.into(),
            base_color,
            base_color_texture: None,
            alpha_cutoff: None,
            blend: false,
            double_sided: false,
            sampler: Sampler::default(),
            unlit: false,
            emissive: [0.0; 3],
            emissive_texture: None,
            emissive_sampler: Sampler::default(),
            normal_texture: None,
            normal_scale: 1.0,
            normal_sampler: Sampler::default(),
            metallic: 0.0,
            roughness: 1.0,
            metallic_roughness_texture: None,
            metallic_roughness_sampler: Sampler::default(),
            occlusion_texture: None,
            occlusion_strength: 1.0,
            occlusion_sampler: Sampler::default(),
            specular_f0: DIELECTRIC_F0,
        }
    }

    /// A rough dielectric of base colour `base_color` (what `plain` makes) with metallic `metallic` and
    /// perceptual roughness `roughness`.
    pub fn pbr(name: &str, base_color: [f32; 4], metallic: f32, roughness: f32) -> Self {
        Self { metallic, roughness, ..Self::plain(name, base_color) }
    }

    /// Whether the material emits light (an unlit one shows its base colour alone, so never does).
    pub fn emits(&self) -> bool {
        !self.unlit && self.emissive.iter().any(|&c| c > 0.0)
    }
}

/// A texture sampler: wrap modes along u and v, and whether magnification and minification take the
/// nearest texel instead of filtering. The default repeats and filters, as glTF's does.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Sampler {
    pub wrap: [ao_truth::Wrap; 2],
    pub nearest_mag: bool,
    pub nearest_min: bool,
}

/// A decoded texture: RGBA8, row-major, sRGB-encoded colour or (`linear`) data such as a normal map.
#[derive(Clone, Debug)]
pub struct TextureImage {
    pub name: String,
    pub width: u32,
    pub height: u32,
    pub rgba8: Vec<u8>,
    /// The bytes are data read as they are (a normal map), not sRGB colour.
    pub linear: bool,
}

/// A mesh placed in the world.
#[derive(Clone, Copy, Debug)]
pub struct Instance {
    pub mesh: usize,
    pub world_from_local: Mat4,
}

/// A viewpoint stored in the scene file.
#[derive(Clone, Debug)]
pub struct NamedCamera {
    pub name: String,
    pub camera: Camera,
}

/// Where a scene comes from, as the command line, recipes and the window spell it: the built-in scene
/// (`builtin`) or a glTF file's path.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum SceneSource {
    Builtin,
    File(std::path::PathBuf),
}

impl SceneSource {
    /// How the built-in scene is spelt.
    pub const BUILTIN: &'static str = "builtin";

    /// The source `text` names: `builtin`, or a file's path.
    pub fn parse(text: &str) -> Self {
        if text == Self::BUILTIN {
            Self::Builtin
        } else {
            Self::File(text.into())
        }
    }

    /// The source `path` names (a path spelt `builtin` is the built-in scene).
    pub fn of_path(path: &std::path::Path) -> Self {
        if path.as_os_str() == Self::BUILTIN {
            Self::Builtin
        } else {
            Self::File(path.to_path_buf())
        }
    }

    /// How the source is spelt: `builtin` or the path.
    pub fn text(&self) -> String {
        match self {
            Self::Builtin => Self::BUILTIN.to_string(),
            Self::File(path) => path.display().to_string(),
        }
    }
}

/// Everything loaded from a file or generated, plus a summary of what loading skipped.
#[derive(Clone, Debug, Default)]
pub struct Scene {
    pub name: String,
    pub meshes: Vec<Mesh>,
    /// The opaque and alpha-masked instances: the G-buffer, the AO and the references see these.
    pub instances: Vec<Instance>,
    /// Instances of see-through (`Material::blend`) meshes: drawn over the lit views in a layer of their
    /// own (`gpu::layer`), neither occluding nor receiving AO (glass neither shades a crease nor is one).
    pub blended: Vec<Instance>,
    pub materials: Vec<Material>,
    pub textures: Vec<TextureImage>,
    pub cameras: Vec<NamedCamera>,
    /// The file's animated cameras as camera paths (`model::gltf_anim`), named by their camera.
    pub camera_paths: Vec<(String, crate::model::path::CameraPath)>,
    /// One line per kind of item the loader ignored or repaired ("3 Lines primitives", ...).
    pub skipped: Vec<String>,
    /// A file's animations and what poses the scene at any of their times; `None` without any.
    pub animation: Option<Animated>,
}

/// One animation of a file: its name and the span of its key times in seconds.
#[derive(Clone, Debug, PartialEq)]
pub struct AnimationInfo {
    pub name: String,
    pub start: f64,
    pub end: f64,
}

/// What can pose a scene's meshes at a time of one of its animations (`model::gltf_rig::Rig`).
pub trait Posable: Send + Sync {
    fn animations(&self) -> Vec<AnimationInfo>;
    /// An animation by its name or its index; the error lists the file's.
    fn find(&self, which: &str) -> anyhow::Result<usize>;
    /// The meshes and instances (opaque and see-through together) at `t` seconds of `animation`.
    fn place_at(&self, animation: usize, t: f64) -> anyhow::Result<(Vec<Mesh>, Vec<Instance>)>;
}

/// A scene's animations, and the one it is posed at now.
#[derive(Clone)]
pub struct Animated {
    pub rig: std::sync::Arc<dyn Posable>,
    pub animations: Vec<AnimationInfo>,
    /// The animation and time the meshes show; `None` at the start of the first, as loaded.
    pub posed: Option<(usize, f64)>,
}

impl std::fmt::Debug for Animated {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Animated").field("animations", &self.animations).field("posed", &self.posed).finish()
    }
}

/// One vertex of the world-space vertex buffer.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct WorldVertex {
    pub position: [f32; 3],
    pub normal: [f32; 3],
    pub uv: [f32; 2],
    /// Linear RGBA, multiplying the base colour (white where the mesh has no vertex colours).
    pub color: [f32; 4],
    /// Where the emissive texture is read.
    pub emissive_uv: [f32; 2],
    /// World-space tangent and the bitangent's sign (zero where the mesh has no normal map).
    pub tangent: [f32; 4],
}

/// The indices of one instance, drawn with one material, and its world-space bounds (for culling).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DrawRange {
    pub first_index: u32,
    pub index_count: u32,
    pub material: usize,
    pub bounds: Bounds,
}

/// The flattened scene: world-space vertices, indices, and draw ranges sorted by material.
pub struct WorldGeometry {
    pub vertices: Vec<WorldVertex>,
    pub indices: Vec<u32>,
    pub draws: Vec<DrawRange>,
}

impl Scene {
    /// The animation `which` names (a name or an index) and a time in it: the meshes and instances are
    /// posed there. A scene without animations, an unknown name or a time that is not finite is refused
    /// and the scene is left as it was.
    pub fn pose(&mut self, which: &str, t: f64) -> anyhow::Result<()> {
        let Some(animated) = &self.animation else { anyhow::bail!("{}: the scene has no animations", self.name) };
        let index = animated.rig.find(which)?;
        self.pose_index(index, t)
    }

    /// Where `animation` (a name or an index; the first where only a time is given) and `time` (seconds;
    /// the animation's start where only an animation is given) pose the scene; `None` when neither is
    /// given. Refused for a scene without animations and for an animation it does not have.
    pub fn pose_asked(&self, animation: Option<&str>, time: Option<f64>) -> anyhow::Result<Option<(usize, f64)>> {
        if animation.is_none() && time.is_none() {
            return Ok(None);
        }
        let Some(animated) = &self.animation else { anyhow::bail!("{}: the scene has no animations", self.name) };
        let index = animated.rig.find(animation.unwrap_or("0"))?;
        Ok(Some((index, time.unwrap_or_else(|| animated.animations.get(index).map_or(0.0, |a| a.start)))))
    }

    /// `pose` by the animation's index.
    pub fn pose_index(&mut self, index: usize, t: f64) -> anyhow::Result<()> {
        let Some(animated) = &mut self.animation else { anyhow::bail!("{}: the scene has no animations", self.name) };
        if index >= animated.animations.len() {
            anyhow::bail!("{}: no animation {index} (it has {})", self.name, animated.animations.len());
        }
        let (meshes, instances) = animated.rig.place_at(index, t)?;
        animated.posed = Some((index, t));
        self.place(meshes, instances);
        Ok(())
    }

    /// Takes `meshes` and their `instances`, the see-through ones (`Material::blend`) apart in `blended`.
    pub fn place(&mut self, meshes: Vec<Mesh>, instances: Vec<Instance>) {
        let see_through = |i: &Instance| meshes.get(i.mesh).and_then(|m| self.materials.get(m.material)).is_some_and(|m| m.blend);
        (self.blended, self.instances) = instances.into_iter().partition(see_through);
        self.meshes = meshes;
    }

    /// The animation and time the scene is posed at, the animation by its name where that names it alone
    /// (and does not read as an index), else by its index: what `pose` finds it by again.
    pub fn posed(&self) -> Option<(String, f64)> {
        let animated = self.animation.as_ref()?;
        let (i, t) = animated.posed?;
        let name = &animated.animations.get(i)?.name;
        let unique = animated.animations.iter().filter(|a| a.name == *name).count() == 1 && name.parse::<usize>().is_err();
        Some((if unique { name.clone() } else { i.to_string() }, t))
    }

    /// Triangles after instancing (the see-through ones not counted: `blended_triangle_count`).
    pub fn triangle_count(&self) -> usize {
        self.instances.iter().map(|i| self.meshes[i.mesh].triangle_count()).sum()
    }

    /// See-through triangles after instancing.
    pub fn blended_triangle_count(&self) -> usize {
        self.blended.iter().map(|i| self.meshes[i.mesh].triangle_count()).sum()
    }

    /// Whether a drawn mesh has a normal map (and tangents): only then does the frame keep a shading
    /// normal target.
    pub fn has_normal_maps(&self) -> bool {
        self.instances.iter().any(|i| {
            let mesh = &self.meshes[i.mesh];
            !mesh.tangents.is_empty() && self.materials.get(mesh.material).is_some_and(|m| m.normal_texture.is_some())
        })
    }

    /// Whether a material (drawn or see-through) has a metallic-roughness or an occlusion texture: only then
    /// does the G-buffer sample them.
    pub fn has_material_maps(&self) -> bool {
        self.materials.iter().any(|m| m.metallic_roughness_texture.is_some() || m.occlusion_texture.is_some())
    }

    /// Whether a drawn mesh's material has a baked occlusion map (`occlusionTexture`).
    pub fn has_occlusion_maps(&self) -> bool {
        self.instances.iter().any(|i| self.materials.get(self.meshes[i.mesh].material).is_some_and(|m| m.occlusion_texture.is_some()))
    }

    /// Whether a drawn mesh's material emits light: only then does the frame keep an emission target.
    pub fn has_emission(&self) -> bool {
        self.instances.iter().any(|i| self.materials.get(self.meshes[i.mesh].material).is_some_and(Material::emits))
    }

    /// The box around every instance, the see-through ones included (a glass model is framed by its glass,
    /// and the far plane reaches it).
    pub fn bounds(&self) -> Bounds {
        let mut b = Bounds::empty();
        for inst in self.instances.iter().chain(&self.blended) {
            for p in &self.meshes[inst.mesh].positions {
                let w = inst.world_from_local.transform_point3(Vec3::from(*p));
                if w.is_finite() {
                    b.include(w);
                }
            }
        }
        b
    }

    /// One line: what was loaded and what was skipped.
    pub fn summary(&self) -> String {
        let count = |n: usize, one: &str, many: &str| format!("{n} {}", if n == 1 { one } else { many });
        let mut line = format!(
            "{}: {}, {}, {}, {}, {}",
            self.name,
            count(self.meshes.len(), "mesh", "meshes"),
            count(self.instances.len() + self.blended.len(), "instance", "instances"),
            count(self.triangle_count(), "triangle", "triangles"),
            count(self.materials.len(), "material", "materials"),
            count(self.textures.len(), "texture", "textures")
        );
        let blended = self.blended_triangle_count();
        if blended > 0 {
            line.push_str(&format!(", {} (over the lit views, not in the AO)", count(blended, "see-through triangle", "see-through triangles")));
        }
        if !self.skipped.is_empty() {
            line.push_str(&format!("; skipped or repaired: {}", self.skipped.join(", ")));
        }
        line
    }

    /// Flattens the (opaque and alpha-masked) instances into world space (normals by the inverse
    /// transpose, so non-uniform scale keeps them perpendicular), instances of the same material next to
    /// each other.
    pub fn world_geometry(&self) -> WorldGeometry {
        self.flatten(&self.instances)
    }

    /// The see-through instances (`blended`) flattened as `world_geometry` flattens the others, one draw
    /// range per instance.
    pub fn blended_geometry(&self) -> WorldGeometry {
        self.flatten(&self.blended)
    }

    fn flatten(&self, instances: &[Instance]) -> WorldGeometry {
        let mut order: Vec<usize> = (0..instances.len()).collect();
        order.sort_by_key(|i| self.meshes[instances[*i].mesh].material);
        let mut vertices = Vec::new();
        let mut indices = Vec::with_capacity(instances.iter().map(|i| self.meshes[i.mesh].indices.len()).sum());
        let mut draws: Vec<DrawRange> = Vec::new();
        for i in order {
            let inst = &instances[i];
            let mesh = &self.meshes[inst.mesh];
            let base = vertices.len() as u32;
            let linear = Mat3::from_mat4(inst.world_from_local);
            let normal_matrix = linear.inverse().transpose();
            // A mirroring transform flips the winding; keep front faces front-facing.
            let mirrored = linear.determinant() < 0.0;
            for (k, (p, n)) in mesh.positions.iter().zip(&mesh.normals).enumerate() {
                let n = (normal_matrix * Vec3::from(*n)).normalize_or_zero();
                let uv = mesh.uvs.get(k).copied().unwrap_or([0.0, 0.0]);
                vertices.push(WorldVertex {
                    position: inst.world_from_local.transform_point3(Vec3::from(*p)).to_array(),
                    normal: n.to_array(),
                    uv,
                    color: mesh.colors.get(k).copied().unwrap_or([1.0; 4]),
                    emissive_uv: mesh.emissive_uvs.get(k).copied().unwrap_or(uv),
                    tangent: mesh.tangents.get(k).map_or([0.0; 4], |t| {
                        // Tangents follow the surface (the linear part, not its inverse transpose); a
                        // mirroring transform flips the bitangent.
                        let w = if mirrored { -t[3] } else { t[3] };
                        (linear * Vec3::new(t[0], t[1], t[2])).normalize_or_zero().extend(w).to_array()
                    }),
                });
            }
            let first_index = indices.len() as u32;
            let mut bounds = Bounds::empty();
            for v in &vertices[base as usize..] {
                bounds.include(Vec3::from(v.position));
            }
            for tri in mesh.indices.chunks_exact(3) {
                if mirrored {
                    indices.extend([base + tri[0], base + tri[2], base + tri[1]]);
                } else {
                    indices.extend(tri.iter().map(|i| base + i));
                }
            }
            let count = indices.len() as u32 - first_index;
            if count > 0 {
                draws.push(DrawRange { first_index, index_count: count, material: mesh.material, bounds });
            }
        }
        WorldGeometry { vertices, indices, draws }
    }

    /// The view a scene opens with when no camera is given: its first own camera, else all of its bounds
    /// framed for an image `aspect` (width over height) wide.
    pub fn default_camera(&self, aspect: f32) -> Camera {
        self.cameras.first().map(|c| c.camera).unwrap_or_else(|| Camera::frame(&self.bounds(), aspect))
    }

    /// The AO parameters a scene starts with: the paper's typical values, with the lengths taken from the
    /// scene's size. The radius is 4% of the bounding diagonal; σ carries a length too (the slides' 2πu/s
    /// became 2σ/s, u a distance), so it is `SIGMA_PER_RADIUS` times the radius, which keeps the look the
    /// same at every scene scale; ε (an area) scales with r², matching the slides' 1e-5 m² at r = 0.5 m;
    /// LOD drops a band per half diagonal of depth.
    pub fn default_params(&self) -> ao_core::AoParams {
        let radius = self.default_radius();
        let d = self.bounds().diagonal();
        // Three significant digits, in decimal: the band distance reads 8.74, not 8.7412815.
        let band = if d.is_finite() && d > 0.0 {
            (significant(0.5 * f64::from(d), 3) as f32).clamp(1e-6, 1e9)
        } else {
            ao_core::AoParams::default().lod_band_distance
        };
        ao_core::AoParams::scaled_to(radius).with_lod_band_distance(band)
    }

    /// The default AO radius for this scene: 4% of its bounding diagonal, to two significant digits.
    pub fn default_radius(&self) -> f32 {
        let d = self.bounds().diagonal();
        if !(d.is_finite() && d > 0.0) {
            return ao_core::AoParams::default().radius;
        }
        // Rounded in decimal, so the radius reads as two digits (0.22, not 0.22000001).
        (significant(0.04 * f64::from(d), 2) as f32).clamp(1e-5, 1e5)
    }
}

/// `x` rounded in decimal to `digits` significant digits (at least one).
pub fn significant(x: f64, digits: usize) -> f64 {
    let decimals = digits.max(1) - 1;
    format!("{x:.decimals$e}").parse().unwrap_or(x)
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

#[cfg(test)]
mod tests {

    #[test]
    fn a_scene_source_reads_back_as_it_is_spelt() {
        use super::SceneSource;
        assert_eq!(SceneSource::parse("builtin"), SceneSource::Builtin);
        assert_eq!(SceneSource::of_path(std::path::Path::new("builtin")), SceneSource::Builtin);
        assert_eq!(SceneSource::parse("a/b.glb"), SceneSource::File("a/b.glb".into()));
        for text in ["builtin", "a/b.glb"] {
            assert_eq!(SceneSource::parse(text).text(), text);
        }
        assert_eq!(crate::model::builtin::scene().name, SceneSource::BUILTIN);
    }
    #[test]
    fn the_summary_counts_in_the_singular_and_the_plural() {
        let mesh = super::Mesh {
            name: "quad".into(),
            positions: vec![[0.0; 3], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]],
            normals: vec![[0.0, 0.0, 1.0]; 4],
            uvs: vec![[0.0; 2]; 4],
            indices: vec![0, 1, 2, 0, 2, 3],
            material: 0,
            ..Default::default()
        };
        let instance = super::Instance { mesh: 0, world_from_local: glam::Mat4::IDENTITY };
        let scene = super::Scene { name: "quad".into(), meshes: vec![mesh], instances: vec![instance], ..Default::default() };
        let line = scene.summary();
        assert!(line.contains("1 mesh,") && line.contains("1 instance,") && line.contains("2 triangles") && line.contains("0 textures"), "{line}");
    }
}
