//! Half resolution: the G-buffer point-sampled to half size, and the upsample of half-resolution AO back
//! to full size weighted by depth and normal (`shaders/half_res.wgsl`). The estimate and the filter run
//! between them at half size (`AoPasses`).

use std::sync::Mutex;

use super::layout::PipelineCache;
use super::layout::{compute_pipeline, dispatch, entries, pipeline_layout, resources, storage_texture_entry, storage_texture_entry_as, texture_entry, view};
use super::targets::{AoInputs, AoStage, AoTargets};
use crate::error::AoError;
use crate::gpu::shaders;

/// The half-resolution G-buffer and AO targets for a full G-buffer of `size` with a guard band of `guard`.
struct Half {
    size: (u32, u32, u32),
    depth: wgpu::Texture,
    normal: wgpu::Texture,
    targets: AoTargets,
}

/// The half-size G-buffer and targets with the downsample and upsample pipelines.
pub(crate) struct HalfRes {
    module: wgpu::ShaderModule,
    down_layout: wgpu::BindGroupLayout,
    down_pipeline_layout: wgpu::PipelineLayout,
    up_layout: wgpu::BindGroupLayout,
    up_pipeline_layout: wgpu::PipelineLayout,
    /// (downsample, upsample) per (full guard, half guard).
    pipelines: PipelineCache<(u32, u32), (wgpu::ComputePipeline, wgpu::ComputePipeline)>,
    half: Mutex<Option<Half>>,
    /// The G-buffer key (`EstimateHints::gbuffer_key`) and size the half-size G-buffer was last
    /// downsampled from.
    source: Mutex<Option<(u64, u32, u32, u32)>>,
}

impl HalfRes {
    pub(crate) fn new(device: &wgpu::Device) -> Self {
        let down_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("half_down_bind_group_layout"),
            entries: &entries(
                0,
                [
                    texture_entry,
                    texture_entry,
                    |b| storage_texture_entry_as(b, wgpu::TextureFormat::R32Float),
                    |b| storage_texture_entry_as(b, wgpu::TextureFormat::Rgba16Float),
                ],
            ),
        });
        let up_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("half_up_bind_group_layout"),
            // After the downsample's four: both entry points live in one module.
            entries: &entries(4, [texture_entry, texture_entry, texture_entry, storage_texture_entry]),
        });
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("half_res_shader"),
            source: wgpu::ShaderSource::Wgsl(shaders::compose(shaders::HALF_RES).into()),
        });
        Self {
            module,
            down_pipeline_layout: pipeline_layout(device, "half_down_pipeline_layout", &down_layout),
            up_pipeline_layout: pipeline_layout(device, "half_up_pipeline_layout", &up_layout),
            down_layout,
            up_layout,
            pipelines: PipelineCache::default(),
            half: Mutex::new(None),
            source: Mutex::new(None),
        }
    }

    /// How many pipelines it has built.
    pub(crate) fn built(&self) -> usize {
        self.pipelines.built()
    }

    /// The half-resolution resources for a full G-buffer of `gw` x `gh` with `guard` px of guard band.
    pub(crate) fn resources(&self, device: &wgpu::Device, gw: u32, gh: u32, guard: u32) -> (wgpu::Texture, wgpu::Texture, AoTargets) {
        let mut slot = self.half.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        if let Some(h) = slot.as_ref().filter(|h| h.size == (gw, gh, guard)) {
            return (h.depth.clone(), h.normal.clone(), h.targets.clone());
        }
        let (w, h) = ((gw - 2 * guard).div_ceil(2), (gh - 2 * guard).div_ceil(2));
        let half_guard = guard / 2;
        let make = |label, format| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: wgpu::Extent3d { width: w + 2 * half_guard, height: h + 2 * half_guard, depth_or_array_layers: 1 },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage: wgpu::TextureUsages::STORAGE_BINDING | wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_SRC,
                view_formats: &[],
            })
        };
        let half = Half {
            size: (gw, gh, guard),
            depth: make("half_depth", wgpu::TextureFormat::R32Float),
            normal: make("half_normal", wgpu::TextureFormat::Rgba16Float),
            targets: AoTargets::new(device, w, h),
        };
        let out = (half.depth.clone(), half.normal.clone(), half.targets.clone());
        *slot = Some(half);
        out
    }

    fn pipelines(&self, device: &wgpu::Device, guard: u32) -> Result<(wgpu::ComputePipeline, wgpu::ComputePipeline), AoError> {
        let key = (guard, guard / 2);
        self.pipelines.get_or_build(key, || {
            let constants = [("FULL_GUARD", f64::from(key.0)), ("HALF_GUARD", f64::from(key.1))];
            let down = compute_pipeline(device, "half_downsample_pipeline", &self.down_pipeline_layout, &self.module, "downsample", &constants)?;
            let up = compute_pipeline(device, "half_upsample_pipeline", &self.up_pipeline_layout, &self.module, "upsample", &constants)?;
            Ok((down, up))
        })
    }

    /// The half-size G-buffer and targets for `inputs` with `guard` px of guard band, the G-buffer
    /// point-sampled into them unless it was downsampled from the same `gbuffer_key` and size last time.
    pub(crate) fn record_downsample(
        &self,
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        inputs: &AoInputs<'_>,
        guard: u32,
        gbuffer_key: Option<u64>,
    ) -> Result<(wgpu::Texture, wgpu::Texture, AoTargets), AoError> {
        let (gw, gh) = (inputs.depth.width(), inputs.depth.height());
        let (depth, normal, half) = self.resources(device, gw, gh, guard);
        let (down, _) = self.pipelines(device, guard)?;
        let kept = {
            let mut slot = self.source.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
            let source = gbuffer_key.map(|key| (key, gw, gh, guard));
            let kept = source.is_some() && *slot == source;
            *slot = source;
            kept
        };
        if !kept {
            let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("half_down_bind_group"),
                layout: &self.down_layout,
                entries: &resources(
                    0,
                    [
                        wgpu::BindingResource::TextureView(&view(inputs.depth)),
                        wgpu::BindingResource::TextureView(&view(inputs.normal)),
                        wgpu::BindingResource::TextureView(&view(&depth)),
                        wgpu::BindingResource::TextureView(&view(&normal)),
                    ],
                ),
            });
            dispatch(encoder, "half_downsample_pass", None, &down, &bind, (depth.width(), depth.height()));
        }
        Ok((depth, normal, half))
    }

    /// The half-resolution image of `stage` held for a full G-buffer of `gw` x `gh` with `guard` px of
    /// guard band, if one is held.
    pub(crate) fn image(&self, gw: u32, gh: u32, guard: u32, stage: AoStage) -> Option<wgpu::Texture> {
        let slot = self.half.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        slot.as_ref().filter(|h| h.size == (gw, gh, guard)).map(|h| h.targets.image(stage).clone())
    }

    /// Brings the half-size AO texture `half` to `out` (full AO size), reading the full G-buffer.
    pub(crate) fn record_upsample(
        &self,
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        inputs: &AoInputs<'_>,
        half: &wgpu::Texture,
        out: &wgpu::Texture,
        guard: u32,
    ) -> Result<(), AoError> {
        let (_, up) = self.pipelines(device, guard)?;
        let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("half_up_bind_group"),
            layout: &self.up_layout,
            entries: &resources(
                4,
                [
                    wgpu::BindingResource::TextureView(&view(inputs.depth)),
                    wgpu::BindingResource::TextureView(&view(inputs.normal)),
                    wgpu::BindingResource::TextureView(&view(half)),
                    wgpu::BindingResource::TextureView(&view(out)),
                ],
            ),
        });
        dispatch(encoder, "half_upsample_pass", None, &up, &bind, (out.width(), out.height()));
        Ok(())
    }
}
