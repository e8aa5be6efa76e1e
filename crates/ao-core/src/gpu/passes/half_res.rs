//! Half resolution: the G-buffer point-sampled to half size, the estimate and filter there, and the
//! upsample back to full size weighted by depth and normal (`shaders/half_res.wgsl`).

use super::layout::{compute_pipeline, dispatch, resources, view};
use super::{AoInputs, AoPasses, AoStage, AoTargets, EstimateHints, Recorder};
use crate::{cpu, AoError, AoParams, Projection};

/// The half-resolution G-buffer and AO targets for a full G-buffer of `size` with a guard band of `guard`.
pub(super) struct Half {
    size: (u32, u32, u32),
    depth: wgpu::Texture,
    normal: wgpu::Texture,
    targets: AoTargets,
}

impl AoPasses {
    /// The half-resolution resources for a full G-buffer of `gw` x `gh` with `guard` px of guard band.
    pub(super) fn half_resources(&self, device: &wgpu::Device, gw: u32, gh: u32, guard: u32) -> (wgpu::Texture, wgpu::Texture, AoTargets) {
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

    pub(super) fn half_pipelines(&self, device: &wgpu::Device, guard: u32) -> Result<(wgpu::ComputePipeline, wgpu::ComputePipeline), AoError> {
        let key = (guard, guard / 2);
        self.half_pipelines.get_or_build(key, || {
            let constants = [("FULL_GUARD", f64::from(key.0)), ("HALF_GUARD", f64::from(key.1))];
            let down = compute_pipeline(device, "half_downsample_pipeline", &self.down_pipeline_layout, &self.half_module, "downsample", &constants)?;
            let up = compute_pipeline(device, "half_upsample_pipeline", &self.up_pipeline_layout, &self.half_module, "upsample", &constants)?;
            Ok((down, up))
        })
    }

    /// The estimate at half resolution: the G-buffer point-sampled to half size (kept while `hints`'
    /// G-buffer key stays the same), the estimate there, and its raw AO brought to full size when
    /// `hints.raw_full_size` (the filter, when it runs, does the same with its output).
    pub(super) fn record_half_estimate(
        &self,
        rec: &mut Recorder<'_>,
        inputs: &AoInputs<'_>,
        targets: &AoTargets,
        params: &AoParams,
        hints: EstimateHints,
    ) -> Result<(), AoError> {
        let device = rec.device;
        let guard = params.guard_band_px;
        let (gw, gh) = (inputs.depth.width(), inputs.depth.height());
        let (depth, normal, half) = self.half_resources(device, gw, gh, guard);
        let (down, _) = self.half_pipelines(device, guard)?;
        let kept = {
            let mut slot = self.half_source.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
            let source = hints.gbuffer_key.map(|key| (key, gw, gh, guard));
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
            dispatch(rec.encoder, "half_downsample_pass", None, &down, &bind, (depth.width(), depth.height()));
        }
        let half_inputs = AoInputs { depth: &depth, normal: &normal, projection: cpu::half_projection(&inputs.projection, guard) };
        self.record_estimate(rec, &half_inputs, &half, &cpu::half_params(params))?;
        if !hints.raw_full_size {
            return Ok(());
        }
        self.record_upsample(device, rec.encoder, inputs, &half.raw, &targets.raw, guard)
    }

    /// The half-resolution image of `stage` held for a full G-buffer of `gw` x `gh` with `guard` px of
    /// guard band (what `record_estimate_with` or `record_filter_with` left at half size), if one is held.
    pub fn half_image(&self, gw: u32, gh: u32, guard: u32, stage: AoStage) -> Option<wgpu::Texture> {
        let slot = self.half.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        slot.as_ref().filter(|h| h.size == (gw, gh, guard)).map(|h| h.targets.image(stage).clone())
    }

    /// Brings the last half-resolution image of `stage` (left at half size by `record_estimate_with`
    /// without `raw_full_size`, or by `record_filter_with` without `filtered_full_size`, for these `inputs`
    /// and `params`) to full size in `targets`. Errors when the half-size image held is for another
    /// G-buffer size.
    pub fn record_half_upsample(
        &self,
        rec: &mut Recorder<'_>,
        inputs: &AoInputs<'_>,
        targets: &AoTargets,
        params: &AoParams,
        stage: AoStage,
    ) -> Result<(), AoError> {
        let (gw, gh, guard) = (inputs.depth.width(), inputs.depth.height(), params.guard_band_px);
        let half =
            self.half_image(gw, gh, guard, stage).ok_or_else(|| AoError::Size(format!("no half-resolution {stage:?} image held for a {gw}x{gh} G-buffer")))?;
        self.record_upsample(rec.device, rec.encoder, inputs, &half, targets.image(stage), guard)
    }

    /// Brings the half-size AO texture `half` to `out` (full AO size), reading the full G-buffer.
    pub(super) fn record_upsample(
        &self,
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        inputs: &AoInputs<'_>,
        half: &wgpu::Texture,
        out: &wgpu::Texture,
        guard: u32,
    ) -> Result<(), AoError> {
        let (_, up) = self.half_pipelines(device, guard)?;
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

    /// Where an accumulation of `params` runs: `targets` and the projection of `inputs` at full resolution;
    /// at half resolution the half-size targets the estimate wrote and their projection.
    pub fn accumulation_targets(&self, device: &wgpu::Device, inputs: &AoInputs<'_>, targets: &AoTargets, params: &AoParams) -> (AoTargets, Projection) {
        if !(params.half_resolution && params.samples > 0) {
            return (targets.clone(), inputs.projection);
        }
        let (gw, gh) = (inputs.depth.width(), inputs.depth.height());
        let (_, _, half) = self.half_resources(device, gw, gh, params.guard_band_px);
        (half, cpu::half_projection(&inputs.projection, params.guard_band_px))
    }
}
