//! Accumulation over frames (`temporal = accumulate`, `shaders/temporal.wgsl`): after the estimate, last
//! frame's accumulated AO is reprojected by depth and both cameras, kept where it shows the same surface, and
//! blended with the new estimate; the result replaces the raw estimate, so the filter, the views and the
//! shading read it as they read a still frame's. `TemporalPass` owns the pipelines; `History` the two
//! ping-pong textures of accumulated AO with their history lengths, rebuilt on resize.

use super::passes::{
    ao_texture, compute_pipeline, dispatch, entries, params_entry, pipeline_layout, resources, storage_texture_entry, texture_entry, uniform_entry, view,
    AoPasses, AoTargets, PipelineCache, Recorder,
};
use super::timer::Pass;
use crate::cpu::temporal::Motion;
use crate::error::AoError;
use crate::gpu::shaders;
use crate::gpu::uniform::TemporalUniform;
use crate::params::AoParams;

/// Two frames of accumulated AO at one AO size, read and written in turn. Each texel is the AO texel's
/// layout with the history length packed beside A in its first channel (`unpack_history`), so a tap of the
/// reprojection is one fetch.
pub struct History {
    /// Width of both textures, pixels: the AO targets' width, which `TemporalPass::record` checks.
    pub width: u32,
    /// Height of both textures, pixels.
    pub height: u32,
    ao: [wgpu::Texture; 2],
    /// Which of the two the last frame wrote.
    latest: usize,
    /// Whether `latest` holds a frame (false after `new` and `reset`).
    valid: bool,
}

/// (A, history length) from a history texel's first channel, which holds A in [0, 1] and the history
/// length n (a whole number of frames, at most 256) as 2n + A (f32 holds A to 6e-5 there;
/// `shaders/temporal.wgsl` writes it).
pub fn unpack_history(v: f32) -> (f32, f32) {
    let count = (0.5 * v).floor();
    (v - 2.0 * count, count)
}

impl History {
    /// Two history textures of `width` x `height` pixels, holding no frame yet (the first accumulation
    /// starts every pixel from its estimate).
    pub fn new(device: &wgpu::Device, width: u32, height: u32) -> Self {
        let make = |label| ao_texture(device, label, width, height, wgpu::TextureUsages::empty());
        Self { width, height, ao: [make("ao_temporal_history_a"), make("ao_temporal_history_b")], latest: 0, valid: false }
    }

    /// Forgets the history: the next frame starts every pixel again (a new scene, a resize, a jump).
    pub fn reset(&mut self) {
        self.valid = false;
    }

    /// Whether the last frame left a history for the next to read.
    pub fn is_valid(&self) -> bool {
        self.valid
    }

    /// The last frame's history: the AO texel with the history length packed into its first channel
    /// (`unpack_history`; 0 where there is no geometry).
    pub fn texture(&self) -> &wgpu::Texture {
        &self.ao[self.latest]
    }
}

/// What moved since the frame a history holds.
#[derive(Clone, Copy, Default)]
pub struct Moves<'a> {
    /// The camera (`None`: every pixel starts again).
    pub camera: Option<&'a Motion>,
    /// The scene's surfaces: per G-buffer pixel (guard band included, a float texture of at least three
    /// channels), how far the surface there moved, this frame's point minus the last one's, in this
    /// frame's view space. Each pixel's surface is carried back by it before the camera's motion, and
    /// `temporal_reach`'s points each by their own, where one that moved otherwise than the pixel counts
    /// as changed. `None`: nothing but the camera moved.
    pub surfaces: Option<&'a wgpu::Texture>,
}

/// The accumulation pipelines.
pub struct TemporalPass {
    layout: wgpu::BindGroupLayout,
    pipeline_layout: wgpu::PipelineLayout,
    module: wgpu::ShaderModule,
    /// Per (has history, previous camera orthographic, surfaces' motion given).
    pipelines: PipelineCache<(bool, bool, bool), wgpu::ComputePipeline>,
    uniform: wgpu::Buffer,
    /// Bound where no motion is given: one texel of none.
    still: wgpu::Texture,
}

impl TemporalPass {
    /// Compiles `shaders/temporal.wgsl` and builds the bind group layout and the uniform buffer; the
    /// pipelines themselves are built on first use, one per (history held, previous camera orthographic).
    pub fn new(device: &wgpu::Device) -> Result<Self, AoError> {
        super::context::validated(device, "building the accumulation pipeline", || {
            let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("ao_temporal_layout"),
                entries: &entries(
                    0,
                    [
                        params_entry,
                        |b| uniform_entry(b, std::mem::size_of::<TemporalUniform>()),
                        texture_entry,
                        texture_entry,
                        storage_texture_entry,
                        storage_texture_entry,
                        texture_entry,
                    ],
                ),
            });
            let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("ao_temporal_shader"),
                source: wgpu::ShaderSource::Wgsl(shaders::compose_temporal().into()),
            });
            let uniform = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("ao_temporal_uniform"),
                size: std::mem::size_of::<TemporalUniform>() as u64,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            let pipeline_layout = pipeline_layout(device, "ao_temporal_pipeline_layout", &layout);
            let still = device.create_texture(&wgpu::TextureDescriptor {
                label: Some("ao_temporal_no_motion"),
                size: wgpu::Extent3d { width: 1, height: 1, depth_or_array_layers: 1 },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: wgpu::TextureFormat::Rgba16Float,
                usage: wgpu::TextureUsages::TEXTURE_BINDING,
                view_formats: &[],
            });
            Ok(Self { layout, pipeline_layout, module, pipelines: PipelineCache::default(), uniform, still })
        })?
    }

    /// Records the accumulation of the estimate `passes` just recorded into `targets` (with the uniform it
    /// wrote; accumulating, the estimate writes the filter's scratch target) into `history` and into the
    /// raw target, where the filter and the views read it. `motion`: how the camera
    /// moved since the frame `history` holds; `None`, or a history that holds no frame, starts every pixel
    /// again. The accumulation's parameters (`temporal_frames`, `temporal_tolerance`, `temporal_view_deg`,
    /// `temporal_blur`) are read from that uniform, so `params` must be the estimate's; `params` itself
    /// gives only the normal tolerance.
    pub fn record(
        &self,
        rec: &mut Recorder<'_>,
        passes: &AoPasses,
        targets: &AoTargets,
        history: &mut History,
        params: &AoParams,
        motion: Option<&Motion>,
    ) -> Result<(), AoError> {
        self.record_moving(rec, passes, targets, history, params, Moves { camera: motion, surfaces: None })
    }

    /// `record` where surfaces of the scene may have moved too (`Moves::surfaces`).
    pub fn record_moving(
        &self,
        rec: &mut Recorder<'_>,
        passes: &AoPasses,
        targets: &AoTargets,
        history: &mut History,
        params: &AoParams,
        Moves { camera: motion, surfaces: moved }: Moves<'_>,
    ) -> Result<(), AoError> {
        let Recorder { device, queue, encoder, timer } = rec;
        if params.samples == 0 {
            return Err(AoError::Params("no estimate to accumulate: samples is 0".into()));
        }
        if !passes.accumulates(params) {
            return Err(AoError::Params("the estimate was not recorded for an accumulation: call AoPasses::set_accumulating(true) before it".into()));
        }
        if (history.width, history.height) != (targets.width, targets.height) {
            return Err(AoError::Size(format!(
                "accumulation history is {}x{}, the AO targets {}x{}",
                history.width, history.height, targets.width, targets.height
            )));
        }
        let motion = motion.filter(|_| history.valid);
        let still = Motion::still(crate::projection::Projection::symmetric(targets.width, targets.height, 1.0));
        let m = motion.unwrap_or(&still);
        queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(&TemporalUniform::new(params, m)));
        let key = (motion.is_some(), m.previous_projection.orthographic, moved.is_some());
        let pipeline = self.pipelines.get_or_build(key, || {
            compute_pipeline(
                device,
                "ao_temporal_pipeline",
                &self.pipeline_layout,
                &self.module,
                "main",
                &[
                    ("HAS_HISTORY", f64::from(u8::from(key.0))),
                    ("PREVIOUS_ORTHOGRAPHIC", f64::from(u8::from(key.1))),
                    ("HAS_MOTION", f64::from(u8::from(key.2))),
                ],
            )
        })?;
        let (read, write) = (history.latest, 1 - history.latest);
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("ao_temporal_bind_group"),
            layout: &self.layout,
            entries: &resources(
                0,
                [
                    passes.uniform_buffer().as_entire_binding(),
                    self.uniform.as_entire_binding(),
                    wgpu::BindingResource::TextureView(&view(targets.estimate_target(true))),
                    wgpu::BindingResource::TextureView(&view(&history.ao[read])),
                    wgpu::BindingResource::TextureView(&view(targets.raw())),
                    wgpu::BindingResource::TextureView(&view(&history.ao[write])),
                    wgpu::BindingResource::TextureView(&view(moved.unwrap_or(&self.still))),
                ],
            ),
        });
        encoder.push_debug_group("ao_temporal");
        dispatch(encoder, "ao_temporal_pass", timer.compute_pass(Pass::AoTemporal), &pipeline, &bind_group, (targets.width, targets.height));
        encoder.pop_debug_group();
        history.latest = write;
        history.valid = true;
        passes.set_filter_history(Some(history.ao[write].clone()));
        Ok(())
    }
}
