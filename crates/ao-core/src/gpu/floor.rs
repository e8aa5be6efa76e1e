//! The floor pass (`shaders/floor.wgsl`): one texel read and one written per pixel, the least a
//! full-screen pass costs on the adapter, so that benchmarks can say how far each pass is from it.

use std::time::Instant;

use super::passes::{compute_pipeline, dispatch, entries, pipeline_layout, resources, storage_texture_entry, texture_entry, AO_FORMAT};
use crate::error::AoError;

/// The floor pass's compute pipeline (`shaders/floor.wgsl`), built once and timed with [`FloorPass::time`].
pub struct FloorPass {
    pipeline: wgpu::ComputePipeline,
    layout: wgpu::BindGroupLayout,
}

impl FloorPass {
    /// Compiles `shaders/floor.wgsl` and builds its pipeline on `device`.
    pub fn new(device: &wgpu::Device) -> Result<Self, AoError> {
        let module =
            device.create_shader_module(wgpu::ShaderModuleDescriptor { label: Some("floor"), source: wgpu::ShaderSource::Wgsl(super::shaders::FLOOR.into()) });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("floor_layout"),
            entries: &entries(0, [texture_entry, storage_texture_entry]),
        });
        let pipeline = compute_pipeline(device, "floor", &pipeline_layout(device, "floor_pipeline_layout", &layout), &module, "floor_pass", &[])?;
        Ok(Self { pipeline, layout })
    }

    /// The median wall time, ms, of `frames` lone submissions of the pass (after 3 unmeasured ones),
    /// reading `input` (a one-channel float texture at least `width` x `height`) and writing a texture of
    /// that size: the same way the passes are timed where the adapter's timestamps are not used.
    pub fn time(&self, device: &wgpu::Device, queue: &wgpu::Queue, input: &wgpu::Texture, width: u32, height: u32, frames: usize) -> Result<f64, AoError> {
        let output = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("floor_out"),
            size: wgpu::Extent3d { width, height, depth_or_array_layers: 1 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: AO_FORMAT,
            usage: wgpu::TextureUsages::STORAGE_BINDING,
            view_formats: &[],
        });
        let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("floor_bind"),
            layout: &self.layout,
            entries: &resources(
                0,
                [
                    wgpu::BindingResource::TextureView(&input.create_view(&Default::default())),
                    wgpu::BindingResource::TextureView(&output.create_view(&Default::default())),
                ],
            ),
        });
        time_dispatch((device, queue), (&self.pipeline, &bind), (width, height), frames, "the floor pass")
    }
}

/// The median wall time, ms, of `frames` lone submissions of `pipeline` with `bind` over `size` (width,
/// height) in the passes' workgroups (after 3 unmeasured ones); `what` names it in an error.
pub(crate) fn time_dispatch(
    (device, queue): (&wgpu::Device, &wgpu::Queue),
    (pipeline, bind): (&wgpu::ComputePipeline, &wgpu::BindGroup),
    (width, height): (u32, u32),
    frames: usize,
    what: &str,
) -> Result<f64, AoError> {
    let mut times = Vec::with_capacity(frames);
    for i in 0..frames + 3 {
        let start = Instant::now();
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("timed_pass") });
        dispatch(&mut encoder, "timed_pass", None, pipeline, bind, (width, height));
        queue.submit([encoder.finish()]);
        device.poll(wgpu::PollType::wait_indefinitely()).map_err(|e| AoError::Readback(format!("waiting for {what}: {e}")))?;
        if i >= 3 {
            times.push(start.elapsed().as_secs_f64() * 1e3);
        }
    }
    times.sort_by(f64::total_cmp);
    Ok(times.get(times.len() / 2).copied().unwrap_or(f64::NAN))
}
