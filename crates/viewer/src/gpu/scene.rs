//! The scene on the GPU: its world-space vertex and index buffers, its textures with their mip chains, and
//! one bind group per material.

use ao_core::gpu::GpuContext;
use wgpu::util::DeviceExt;

use crate::gpu::pipelines::{GBufferExtras, MaterialUniform, Pipelines};
use crate::gpu::targets::next_id;
use crate::model::bounds::Bounds;
use crate::model::scene::{DrawRange, Scene, TextureImage};

/// The scene's see-through instances on the GPU (`gpu::layer` draws them): their own vertex and index
/// buffers, one draw range per instance (the materials' bind groups are the scene's).
pub struct LayerGeometry {
    pub(crate) vertices: wgpu::Buffer,
    pub(crate) indices: wgpu::Buffer,
    pub(crate) draws: Vec<DrawRange>,
}

/// The scene's triangles in world space on the GPU, with one bind group per material.
pub struct GpuScene {
    /// Tells uploads apart, for `Renderer::reuse`.
    pub(crate) id: u64,
    /// The same for every pose of one loaded scene (`reposed`): an accumulation that checks what moved
    /// around each pixel (`temporal_reach`) keeps its history across them.
    pub(crate) lineage: u64,
    /// The upload this one was posed again from (`reposed`), and its vertices' world positions, one per
    /// vertex of `vertices` (`None` where the two poses' vertices do not match one to one).
    pub(crate) predecessor: Option<u64>,
    pub(crate) previous_positions: Option<wgpu::Buffer>,
    /// This pose's vertices' world positions, for the pose after it (empty for a scene without animations).
    positions: std::sync::Arc<Vec<[f32; 3]>>,
    pub(crate) vertices: wgpu::Buffer,
    pub(crate) indices: wgpu::Buffer,
    pub(crate) draws: Vec<DrawRange>,
    pub(crate) materials: Vec<wgpu::BindGroup>,
    /// Per material: drawn with the alpha-mask pipeline.
    pub(crate) masked: Vec<bool>,
    /// Per material: both faces drawn.
    pub(crate) double_sided: Vec<bool>,
    /// The see-through instances, drawn over the lit views (`gpu::layer`); `None` without any.
    pub(crate) layer: Option<LayerGeometry>,
    /// The G-buffer's optional targets the scene draws: emission (a drawn material emits light) and the
    /// shading normal (one has a normal map).
    pub(crate) extras: GBufferExtras,
    pub triangles: usize,
    pub bounds: Bounds,
}

/// Box-filtered mip chain of an RGBA8 image (filtered in its stored encoding).
fn mip_chain(image: &TextureImage, max_size: u32) -> (u32, u32, Vec<Vec<u8>>) {
    let (mut w, mut h) = (image.width.max(1), image.height.max(1));
    let mut level = image.rgba8.clone();
    let halve = |data: &[u8], w: u32, h: u32| {
        let (w2, h2) = ((w / 2).max(1), (h / 2).max(1));
        let mut out = vec![0u8; (w2 * h2 * 4) as usize];
        for y in 0..h2 {
            for x in 0..w2 {
                for c in 0..4 {
                    let mut sum = 0u32;
                    for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                        let (sx, sy) = ((2 * x + dx).min(w - 1), (2 * y + dy).min(h - 1));
                        sum += u32::from(data[((sy * w + sx) * 4 + c) as usize]);
                    }
                    out[((y * w2 + x) * 4 + c) as usize] = ((sum + 2) / 4) as u8;
                }
            }
        }
        (w2, h2, out)
    };
    while w > max_size || h > max_size {
        let (w2, h2, next) = halve(&level, w, h);
        (w, h, level) = (w2, h2, next);
    }
    let (base_w, base_h) = (w, h);
    let mut levels = vec![level];
    while w > 1 || h > 1 {
        let (w2, h2, next) = halve(levels.last().map(Vec::as_slice).unwrap_or(&[]), w, h);
        levels.push(next);
        (w, h) = (w2, h2);
    }
    (base_w, base_h, levels)
}

fn upload_texture(device: &wgpu::Device, queue: &wgpu::Queue, image: &TextureImage) -> wgpu::Texture {
    let max = device.limits().max_texture_dimension_2d.min(4096);
    let (w, h, levels) = mip_chain(image, max);
    let texture = device.create_texture(&wgpu::TextureDescriptor {
        label: Some("scene_texture"),
        size: wgpu::Extent3d { width: w, height: h, depth_or_array_layers: 1 },
        mip_level_count: levels.len() as u32,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        // Colour is sRGB; a normal map's bytes are read as they are.
        format: if image.linear { wgpu::TextureFormat::Rgba8Unorm } else { wgpu::TextureFormat::Rgba8UnormSrgb },
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    for (mip, data) in levels.iter().enumerate() {
        let (mw, mh) = ((w >> mip).max(1), (h >> mip).max(1));
        queue.write_texture(
            wgpu::TexelCopyTextureInfo { texture: &texture, mip_level: mip as u32, origin: wgpu::Origin3d::ZERO, aspect: wgpu::TextureAspect::All },
            data,
            wgpu::TexelCopyBufferLayout { offset: 0, bytes_per_row: Some(mw * 4), rows_per_image: Some(mh) },
            wgpu::Extent3d { width: mw, height: mh, depth_or_array_layers: 1 },
        );
    }
    texture
}

impl GpuScene {
    /// Uploads `scene` with the material layout and defaults of `pipes`.
    pub(crate) fn upload(ctx: &GpuContext, pipes: &Pipelines, scene: &Scene) -> Self {
        let (device, queue) = (&ctx.device, &ctx.queue);
        let geometry = Geometry::upload(device, scene);
        let textures: Vec<wgpu::TextureView> = scene.textures.iter().map(|t| upload_texture(device, queue, t).create_view(&Default::default())).collect();
        let mut samplers = std::collections::HashMap::new();
        for s in scene.materials.iter().flat_map(|m| [m.sampler, m.emissive_sampler, m.normal_sampler, m.metallic_roughness_sampler, m.occlusion_sampler]) {
            samplers.entry(s).or_insert_with(|| super::pipelines::material_sampler(device, &s));
        }
        let materials = scene
            .materials
            .iter()
            .map(|m| {
                let uniform = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("scene_material_uniform"),
                    contents: bytemuck::bytes_of(&MaterialUniform {
                        base_color: m.base_color,
                        emissive: if m.emits() { [m.emissive[0], m.emissive[1], m.emissive[2], 0.0] } else { [0.0; 4] },
                        alpha_cutoff: m.alpha_cutoff.unwrap_or(-1.0),
                        unlit: u32::from(m.unlit),
                        normal_scale: m.normal_scale,
                        normal_map: u32::from(m.normal_texture.is_some_and(|t| t < textures.len())),
                        metallic: m.metallic,
                        roughness: m.roughness,
                        // Without a map (or one that could not be read) the occlusion is 1 + 0 (o - 1) = 1.
                        occlusion_strength: if m.occlusion_texture.is_some_and(|t| t < textures.len()) { m.occlusion_strength } else { 0.0 },
                        specular_f0: m.specular_f0,
                    }),
                    usage: wgpu::BufferUsages::STORAGE,
                });
                let view = m.base_color_texture.and_then(|t| textures.get(t)).unwrap_or(&pipes.white_texture);
                let emissive_view = m.emissive_texture.and_then(|t| textures.get(t)).unwrap_or(&pipes.white_texture);
                let normal_view = m.normal_texture.and_then(|t| textures.get(t)).unwrap_or(&pipes.white_texture);
                // Without a metallic-roughness texture the factors stand alone (white multiplies them by 1).
                let metal_rough_view = m.metallic_roughness_texture.and_then(|t| textures.get(t)).unwrap_or(&pipes.white_texture);
                let occlusion_view = m.occlusion_texture.and_then(|t| textures.get(t)).unwrap_or(&pipes.white_texture);
                device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("scene_material_bind_group"),
                    layout: &pipes.material_layout,
                    entries: &ao_core::gpu::resources(
                        0,
                        [
                            uniform.as_entire_binding(),
                            wgpu::BindingResource::TextureView(view),
                            wgpu::BindingResource::Sampler(&samplers[&m.sampler]),
                            wgpu::BindingResource::TextureView(emissive_view),
                            wgpu::BindingResource::Sampler(&samplers[&m.emissive_sampler]),
                            wgpu::BindingResource::TextureView(normal_view),
                            wgpu::BindingResource::Sampler(&samplers[&m.normal_sampler]),
                            wgpu::BindingResource::TextureView(metal_rough_view),
                            wgpu::BindingResource::Sampler(&samplers[&m.metallic_roughness_sampler]),
                            wgpu::BindingResource::TextureView(occlusion_view),
                            wgpu::BindingResource::Sampler(&samplers[&m.occlusion_sampler]),
                        ],
                    ),
                })
            })
            .collect();
        let masked = scene.materials.iter().map(|m| m.alpha_cutoff.is_some()).collect();
        let double_sided = scene.materials.iter().map(|m| m.double_sided).collect();
        let extras = GBufferExtras::of(scene, device);
        // Built here, so that a scene's first frame does not wait on them.
        pipes.gbuffer_for(extras);
        let id = next_id();
        Self {
            id,
            lineage: id,
            predecessor: None,
            previous_positions: None,
            positions: geometry.positions,
            vertices: geometry.vertices,
            indices: geometry.indices,
            draws: geometry.draws,
            materials,
            masked,
            double_sided,
            layer: geometry.layer,
            extras,
            triangles: geometry.triangles,
            bounds: scene.bounds(),
        }
    }

    /// The same scene in another pose (`Scene::pose`): `scene`'s geometry uploaded again, the textures
    /// and materials kept. `scene` must be the one uploaded, posed otherwise.
    pub(crate) fn reposed_on(&self, ctx: &GpuContext, scene: &Scene) -> Self {
        let geometry = Geometry::upload(&ctx.device, scene);
        Self {
            id: next_id(),
            lineage: self.lineage,
            predecessor: Some(self.id),
            previous_positions: (self.positions.len() == geometry.positions.len() && !self.positions.is_empty()).then(|| {
                ctx.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("scene_previous_positions"),
                    contents: bytemuck::cast_slice(self.positions.as_slice()),
                    usage: wgpu::BufferUsages::VERTEX,
                })
            }),
            positions: geometry.positions,
            vertices: geometry.vertices,
            indices: geometry.indices,
            draws: geometry.draws,
            materials: self.materials.clone(),
            masked: self.masked.clone(),
            double_sided: self.double_sided.clone(),
            layer: geometry.layer,
            extras: self.extras,
            triangles: geometry.triangles,
            bounds: scene.bounds(),
        }
    }
}

/// A scene's geometry on the GPU: what changes when it is posed again.
struct Geometry {
    positions: std::sync::Arc<Vec<[f32; 3]>>,
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    draws: Vec<DrawRange>,
    layer: Option<LayerGeometry>,
    triangles: usize,
}

impl Geometry {
    fn upload(device: &wgpu::Device, scene: &Scene) -> Self {
        let buffer = |label: &str, contents: &[u8], usage: wgpu::BufferUsages| {
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor { label: Some(label), contents, usage })
        };
        let geometry = scene.world_geometry();
        let blended = scene.blended_geometry();
        let layer = (!blended.draws.is_empty()).then(|| LayerGeometry {
            vertices: buffer("layer_vertices", bytemuck::cast_slice(&blended.vertices), wgpu::BufferUsages::VERTEX),
            indices: buffer("layer_indices", bytemuck::cast_slice(&blended.indices), wgpu::BufferUsages::INDEX),
            draws: blended.draws,
        });
        Self {
            // Kept only for a scene that can be posed again (the motion pass reads the pose before).
            positions: std::sync::Arc::new(if scene.animation.is_some() { geometry.vertices.iter().map(|v| v.position).collect() } else { Vec::new() }),
            vertices: buffer("scene_vertices", bytemuck::cast_slice(&geometry.vertices), wgpu::BufferUsages::VERTEX),
            indices: buffer("scene_indices", bytemuck::cast_slice(&geometry.indices), wgpu::BufferUsages::INDEX),
            triangles: geometry.indices.len() / 3,
            draws: geometry.draws,
            layer,
        }
    }
}
