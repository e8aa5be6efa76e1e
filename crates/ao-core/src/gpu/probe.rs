//! Probes of the adapter (`shaders/probe.wgsl`): an estimate-like pass (one depth read per sample, no
//! normal, one f32 written) and one pass of a 1-D bilateral (one AO texel read per tap, one written), each
//! the least its AO pass must do. `ao-viewer bench` times them just before each configuration and reports
//! the estimate and the filter as multiples of them, so any machine says how far the passes are from its
//! own limit. Timed as the floor pass is (`FloorPass::time`).

use super::floor::time_dispatch;
use super::passes::{compute_pipeline, pipeline_layout, resources, storage_texture_entry_as, texture_2d, texture_entry, PipelineCache, AO_FORMAT};
use crate::error::AoError;

/// The probes' pipelines, one per sample count or tap count, built the first time each is timed.
pub struct ProbePasses {
    layout: wgpu::BindGroupLayout,
    pipeline_layout: wgpu::PipelineLayout,
    module: wgpu::ShaderModule,
    estimates: PipelineCache<(u32, u32, u32, bool), wgpu::ComputePipeline>,
    bilaterals: PipelineCache<u32, wgpu::ComputePipeline>,
}

fn texture(device: &wgpu::Device, label: &str, width: u32, height: u32, format: wgpu::TextureFormat) -> wgpu::Texture {
    texture_2d(device, label, width, height, format, wgpu::TextureUsages::STORAGE_BINDING | wgpu::TextureUsages::TEXTURE_BINDING)
}

impl ProbePasses {
    /// Compiles `shaders/probe.wgsl` on `device`.
    pub fn new(device: &wgpu::Device) -> Result<Self, AoError> {
        let module =
            device.create_shader_module(wgpu::ShaderModuleDescriptor { label: Some("probe"), source: wgpu::ShaderSource::Wgsl(super::shaders::PROBE.into()) });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("probe_layout"),
            entries: &[texture_entry(0), texture_entry(1), storage_texture_entry_as(2, wgpu::TextureFormat::R32Float), storage_texture_entry_as(3, AO_FORMAT)],
        });
        let pipeline_layout = pipeline_layout(device, "probe_pipeline_layout", &layout);
        Ok(Self { layout, pipeline_layout, module, estimates: PipelineCache::default(), bilaterals: PipelineCache::default() })
    }

    fn bind(
        &self,
        device: &wgpu::Device,
        depth: &wgpu::Texture,
        texels: &wgpu::Texture,
        out_f32: &wgpu::Texture,
        out_texel: &wgpu::Texture,
    ) -> wgpu::BindGroup {
        let v = |t: &wgpu::Texture| t.create_view(&Default::default());
        let (a, b, c, d) = (v(depth), v(texels), v(out_f32), v(out_texel));
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("probe_bind"),
            layout: &self.layout,
            entries: &resources(
                0,
                [
                    wgpu::BindingResource::TextureView(&a),
                    wgpu::BindingResource::TextureView(&b),
                    wgpu::BindingResource::TextureView(&c),
                    wgpu::BindingResource::TextureView(&d),
                ],
            ),
        })
    }

    /// The median wall time, ms, of the estimate-like probe at `probe.samples` reads per pixel, reading `depth`
    /// (linear depth, a one-channel float texture at least `width` x `height`): each pixel with geometry
    /// samples a spiral of the estimate's own screen radius there, `radius_scale / depth` px in perspective
    /// (`radius_scale`: the projection's pixels per unit at depth 1 times the radius) or `radius_scale` px in
    /// an orthographic view, clamped at `max_radius_px`.
    pub fn time_estimate_like(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        depth: &wgpu::Texture,
        (width, height): (u32, u32),
        probe: EstimateLike,
        frames: usize,
    ) -> Result<f64, AoError> {
        let EstimateLike { samples, radius_scale, max_radius_px, orthographic } = probe;
        let key = (samples.max(1), radius_scale.to_bits(), max_radius_px.to_bits(), orthographic);
        let pipeline = self.estimates.get_or_build(key, || {
            compute_pipeline(
                device,
                "probe_estimate_like",
                &self.pipeline_layout,
                &self.module,
                "estimate_like",
                &[
                    ("SAMPLES", f64::from(samples.max(1))),
                    ("RADIUS_SCALE", f64::from(radius_scale)),
                    ("MAX_RADIUS_PX", f64::from(max_radius_px)),
                    ("ORTHOGRAPHIC", f64::from(u8::from(orthographic))),
                ],
            )
        })?;
        let out_f32 = texture(device, "probe_out", width, height, wgpu::TextureFormat::R32Float);
        let texel = texture(device, "probe_texel", 1, 1, AO_FORMAT);
        let bind = self.bind(device, depth, &texel, &out_f32, &texel_out(device));
        time_dispatch((device, queue), (&pipeline, &bind), (width, height), frames, "the estimate-like probe")
    }

    /// The median wall time, ms, of one 1-D bilateral pass of `taps` taps over AO texels of `width` x
    /// `height`.
    pub fn time_bilateral(&self, device: &wgpu::Device, queue: &wgpu::Queue, width: u32, height: u32, taps: u32, frames: usize) -> Result<f64, AoError> {
        let taps = taps.max(1) | 1;
        let pipeline = self.bilaterals.get_or_build(taps, || {
            compute_pipeline(device, "probe_bilateral_1d", &self.pipeline_layout, &self.module, "bilateral_1d", &[("TAPS", f64::from(taps))])
        })?;
        let texels = texture(device, "probe_texels", width, height, AO_FORMAT);
        let out = texture(device, "probe_texels_out", width, height, AO_FORMAT);
        let depth = texture(device, "probe_depth", 1, 1, wgpu::TextureFormat::R32Float);
        let out_f32 = texture(device, "probe_out", 1, 1, wgpu::TextureFormat::R32Float);
        let bind = self.bind(device, &depth, &texels, &out_f32, &out);
        time_dispatch((device, queue), (&pipeline, &bind), (width, height), frames, "the bilateral probe")
    }
}

/// A 1x1 texel target for the binding a probe does not write.
fn texel_out(device: &wgpu::Device) -> wgpu::Texture {
    texture(device, "probe_texel_out", 1, 1, AO_FORMAT)
}

/// What the estimate-like probe reads: `samples` depths per pixel over the estimate's screen radius,
/// `radius_scale / depth` px in perspective (`radius_scale`: the projection's pixels per unit at depth 1
/// times the radius) or `radius_scale` px in an orthographic view, clamped at `max_radius_px`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EstimateLike {
    /// Depth reads per pixel.
    pub samples: u32,
    /// Pixels per unit at depth 1 (perspective) or everywhere (orthographic), times the radius.
    pub radius_scale: f32,
    /// The estimate's clamp on the screen radius, px.
    pub max_radius_px: f32,
    /// Parallel rays: the radius in pixels is the same at every depth.
    pub orthographic: bool,
}
