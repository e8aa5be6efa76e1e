//! The depth pyramid `depth_mips` reads (`shaders/depth_mips.wgsl`): levels 1 and up of the linear depth,
//! each from the one below, kept while the depth buffer's size stays.

use std::sync::Mutex;

use super::layout::{dispatch, entries, pipeline_layout, resources, storage_texture_entry_as, texture_entry};
use crate::error::AoError;
use crate::gpu::readback::read_texture_level_f32;
use crate::gpu::shaders;
use crate::pattern;

/// Levels 1 and up of the depth pyramid, for a depth buffer of `size`.
struct Pyramid {
    size: (u32, u32),
    texture: wgpu::Texture,
    levels: u32,
}

/// The pyramid's pipeline and the pyramid last made.
pub(crate) struct DepthPyramid {
    layout: wgpu::BindGroupLayout,
    pipeline: wgpu::ComputePipeline,
    /// Made again when the depth buffer's size changes.
    slot: Mutex<Option<Pyramid>>,
}

impl DepthPyramid {
    pub(crate) fn new(device: &wgpu::Device) -> Self {
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("depth_mips_bind_group_layout"),
            entries: &entries(0, [texture_entry, |b| storage_texture_entry_as(b, wgpu::TextureFormat::R32Float)]),
        });
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("depth_mips_shader"),
            source: wgpu::ShaderSource::Wgsl(shaders::DEPTH_MIPS.into()),
        });
        let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some("depth_mips_pipeline"),
            layout: Some(&pipeline_layout(device, "depth_mips_pipeline_layout", &layout)),
            module: &module,
            entry_point: Some("downsample"),
            compilation_options: Default::default(),
            cache: None,
        });
        Self { layout, pipeline, slot: Mutex::new(None) }
    }

    /// The pyramid texture for a depth buffer of `size` (levels 1 and up, at least one texel, so it can be
    /// bound when `depth_mips` is off).
    pub(crate) fn texture(&self, device: &wgpu::Device, size: (u32, u32)) -> (wgpu::Texture, u32) {
        let mut slot = self.slot.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        if let Some(p) = slot.as_ref().filter(|p| p.size == size) {
            return (p.texture.clone(), p.levels);
        }
        let levels = pattern::mip_levels(size.0, size.1);
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("depth_mips"),
            size: wgpu::Extent3d { width: (size.0 / 2).max(1), height: (size.1 / 2).max(1), depth_or_array_layers: 1 },
            mip_level_count: levels.max(1),
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::R32Float,
            usage: wgpu::TextureUsages::STORAGE_BINDING | wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        *slot = Some(Pyramid { size, texture: texture.clone(), levels });
        (texture, levels)
    }

    /// The pyramid last made, level 1 first: (width, height, depths).
    pub(crate) fn read(&self, device: &wgpu::Device, queue: &wgpu::Queue) -> Result<Vec<(u32, u32, Vec<f32>)>, AoError> {
        let slot = self.slot.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        let Some(p) = slot.as_ref() else { return Ok(Vec::new()) };
        (0..p.levels)
            .map(|m| {
                let (w, h) = ((p.texture.width() >> m).max(1), (p.texture.height() >> m).max(1));
                Ok((w, h, read_texture_level_f32(device, queue, &p.texture, m)?))
            })
            .collect()
    }

    /// Records the pyramid's levels from `depth`, each from the one below.
    pub(crate) fn record(&self, device: &wgpu::Device, encoder: &mut wgpu::CommandEncoder, depth: &wgpu::TextureView, pyramid: &wgpu::Texture, levels: u32) {
        let level_view = |m: u32| pyramid.create_view(&wgpu::TextureViewDescriptor { base_mip_level: m, mip_level_count: Some(1), ..Default::default() });
        for m in 0..levels {
            let src = if m == 0 { depth.clone() } else { level_view(m - 1) };
            let dst = level_view(m);
            let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("depth_mips_bind_group"),
                layout: &self.layout,
                entries: &resources(0, [wgpu::BindingResource::TextureView(&src), wgpu::BindingResource::TextureView(&dst)]),
            });
            let (w, h) = ((pyramid.width() >> m).max(1), (pyramid.height() >> m).max(1));
            dispatch(encoder, "depth_mips_pass", None, &self.pipeline, &bind, (w, h));
        }
    }
}
