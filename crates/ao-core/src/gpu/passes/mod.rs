//! The AO passes on wgpu: the obscurance estimate (`shaders/estimate.wgsl` with one of the estimators
//! `shaders/estimate_{alchemy,vo,hbao,gtao}.wgsl`) and the separable
//! cross-bilateral reconstruction (`shaders/ao_filter.wgsl`, a horizontal and a vertical entry point).
//!
//! `AoPasses` owns pipelines, layouts and the constant pattern table; `AoTargets` owns the size-dependent AO
//! textures and is rebuilt on resize. Work the view does not need is skipped: s = 0 clears the raw target to
//! 1 without running the estimate, and the filter runs only when asked for and wider than one tap.

mod estimate;
mod filter;
mod half_res;
mod layout;
mod pyramid;
mod targets;

use std::sync::Mutex;

use wgpu::util::DeviceExt;

pub use estimate::reshapes;
use layout::storage_buffer_entry;
pub use layout::PipelineCache;
pub(crate) use layout::{compute_pipeline, dispatch, params_entry, pipeline_layout, storage_texture_entry, texture_entry, uniform_entry, view};
pub(crate) use layout::{entries, resources};
pub(crate) use layout::{storage_texture_entry_as, texture_2d};
pub(crate) use targets::ao_texture;
pub use targets::{AoInputs, AoStage, AoTargets, EstimateHints, GpuGBuffer, AO_FORMAT, SUMS_FORMAT};

use estimate::EstimateVariant;
use filter::FilterVariant;
use half_res::Half;
use pyramid::Pyramid;

use super::shaders;
use super::timer::GpuTimer;
use super::uniform::AoUniform;
use crate::{cpu, pattern, AoError, AoParams, Method, Projection};

/// What recording a pass needs besides its own inputs: the device, the queue (the estimate writes the
/// uniform through it), the encoder the passes go into and the timer that times them.
pub struct Recorder<'a> {
    /// The device pipelines, bind groups and scratch textures are made on.
    pub device: &'a wgpu::Device,
    /// The queue uniforms and buffers are written through before the encoder is submitted.
    pub queue: &'a wgpu::Queue,
    /// The encoder the passes are recorded into; the caller submits it.
    pub encoder: &'a mut wgpu::CommandEncoder,
    /// Hands out the passes' timestamp slots (none where the device has no timestamps).
    pub timer: &'a mut GpuTimer,
}

/// Side of the square workgroup of every AO pass (`@workgroup_size(8, 8, 1)` in the WGSL; a test holds
/// them equal).
pub const WORKGROUP_SIZE: u32 = 8;

/// Whether the reconstruction runs for `params` (wider than one tap, and an estimate to filter).
pub fn filter_runs(params: &AoParams) -> bool {
    params.filter_radius() > 0 && params.samples > 0
}

/// Pipelines, layouts and constant buffers of the estimate and the filter.
///
/// The values the passes branch on and loop over (the sample count, 16-bit depth, shader LOD, the filter
/// radius) are pipeline-overridable constants, so each setting gets a pipeline compiled for it, built the
/// first time it is used and kept. With them known at compile time the compiler can unroll the loops and drop
/// the branches, which measured clearly faster on lavapipe (docs/performance.md, "Parameter buffers and
/// pipeline constants").
pub struct AoPasses {
    estimate_layout: wgpu::BindGroupLayout,
    estimate_pipeline_layout: wgpu::PipelineLayout,
    /// One module per method, in `Method::ALL` order.
    estimate_modules: Vec<wgpu::ShaderModule>,
    estimates: PipelineCache<EstimateVariant, wgpu::ComputePipeline>,
    filter_layout: wgpu::BindGroupLayout,
    filter_pipeline_layout: wgpu::PipelineLayout,
    filter_module: wgpu::ShaderModule,
    /// (horizontal, vertical) per filter radius and edge weight.
    filters: PipelineCache<FilterVariant, (wgpu::ComputePipeline, wgpu::ComputePipeline)>,
    uniform: wgpu::Buffer,
    pattern: wgpu::Buffer,
    mip_layout: wgpu::BindGroupLayout,
    mip_pipeline: wgpu::ComputePipeline,
    /// The depth pyramid, made again when the depth buffer's size changes.
    pyramid: Mutex<Option<Pyramid>>,
    half_module: wgpu::ShaderModule,
    down_layout: wgpu::BindGroupLayout,
    down_pipeline_layout: wgpu::PipelineLayout,
    up_layout: wgpu::BindGroupLayout,
    up_pipeline_layout: wgpu::PipelineLayout,
    /// (downsample, upsample) per (full guard, half guard).
    half_pipelines: PipelineCache<(u32, u32), (wgpu::ComputePipeline, wgpu::ComputePipeline)>,
    half: Mutex<Option<Half>>,
    /// The G-buffer key (`EstimateHints::gbuffer_key`) and size the half-size G-buffer was last
    /// downsampled from.
    half_source: Mutex<Option<(u64, u32, u32, u32)>>,
    /// The frame of an accumulation the next uniform is written for (`set_frame`).
    frame: std::sync::atomic::AtomicU32,
    /// Whether a `TemporalPass` accumulates the next estimates (`set_accumulating`).
    accumulating: std::sync::atomic::AtomicBool,
    /// The history of the accumulation the filter runs after (`set_filter_history`).
    filter_history: Mutex<Option<wgpu::Texture>>,
    /// A 1x1 texture bound in its place when the filter does not read it.
    history_stand_in: wgpu::Texture,
    /// 1x1 sums textures bound where the estimate neither writes nor reads the sums target: (written, read).
    sums_stand_ins: (wgpu::Texture, wgpu::Texture),
}

impl AoPasses {
    /// Builds the pipelines; a shader or layout the device rejects comes back as an error.
    pub fn new(device: &wgpu::Device) -> Result<Self, AoError> {
        super::validated(device, "building the AO pipelines", || Self::build(device))
    }

    fn build(device: &wgpu::Device) -> Self {
        let estimate_modules = Method::ALL
            .iter()
            .map(|method| {
                device.create_shader_module(wgpu::ShaderModuleDescriptor {
                    label: Some(&format!("ao_estimate_{method}_shader")),
                    source: wgpu::ShaderSource::Wgsl(shaders::compose_estimate(*method).into()),
                })
            })
            .collect();
        let filter_module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("ao_filter_shader"),
            source: wgpu::ShaderSource::Wgsl(shaders::compose(shaders::AO_FILTER).into()),
        });
        let estimate_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("ao_estimate_bind_group_layout"),
            entries: &entries(
                0,
                [
                    params_entry,
                    texture_entry,
                    texture_entry,
                    storage_buffer_entry,
                    storage_texture_entry,
                    texture_entry,
                    |b| storage_texture_entry_as(b, SUMS_FORMAT),
                    texture_entry,
                ],
            ),
        });
        let mip_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("depth_mips_bind_group_layout"),
            entries: &entries(0, [texture_entry, |b| storage_texture_entry_as(b, wgpu::TextureFormat::R32Float)]),
        });
        let mip_module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("depth_mips_shader"),
            source: wgpu::ShaderSource::Wgsl(shaders::DEPTH_MIPS.into()),
        });
        let mip_pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some("depth_mips_pipeline"),
            layout: Some(&pipeline_layout(device, "depth_mips_pipeline_layout", &mip_layout)),
            module: &mip_module,
            entry_point: Some("downsample"),
            compilation_options: Default::default(),
            cache: None,
        });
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
        let half_module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("half_res_shader"),
            source: wgpu::ShaderSource::Wgsl(shaders::compose(shaders::HALF_RES).into()),
        });
        let filter_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("ao_filter_bind_group_layout"),
            entries: &entries(0, [params_entry, texture_entry, storage_texture_entry, texture_entry]),
        });
        let estimate_pipeline_layout = pipeline_layout(device, "ao_estimate_pipeline_layout", &estimate_layout);
        let filter_pipeline_layout = pipeline_layout(device, "ao_filter_pipeline_layout", &filter_layout);
        let uniform = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("ao_uniform"),
            size: std::mem::size_of::<AoUniform>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let pattern = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("ao_pattern_table"),
            contents: bytemuck::cast_slice(&pattern::pattern_table()),
            usage: wgpu::BufferUsages::STORAGE,
        });
        Self {
            estimate_layout,
            estimate_pipeline_layout,
            estimate_modules,
            estimates: PipelineCache::default(),
            filter_layout,
            filter_pipeline_layout,
            filter_module,
            filters: PipelineCache::default(),
            uniform,
            pattern,
            mip_layout,
            mip_pipeline,
            pyramid: Mutex::new(None),
            down_pipeline_layout: pipeline_layout(device, "half_down_pipeline_layout", &down_layout),
            up_pipeline_layout: pipeline_layout(device, "half_up_pipeline_layout", &up_layout),
            half_module,
            down_layout,
            up_layout,
            half_pipelines: PipelineCache::default(),
            half: Mutex::new(None),
            half_source: Mutex::new(None),
            frame: std::sync::atomic::AtomicU32::new(0),
            accumulating: std::sync::atomic::AtomicBool::new(false),
            filter_history: Mutex::new(None),
            history_stand_in: device.create_texture(&wgpu::TextureDescriptor {
                label: Some("ao_filter_history_stand_in"),
                size: wgpu::Extent3d { width: 1, height: 1, depth_or_array_layers: 1 },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: wgpu::TextureFormat::R32Float,
                usage: wgpu::TextureUsages::TEXTURE_BINDING,
                view_formats: &[],
            }),
            sums_stand_ins: (
                texture_2d(device, "ao_sums_written_stand_in", 1, 1, SUMS_FORMAT, wgpu::TextureUsages::STORAGE_BINDING),
                texture_2d(device, "ao_sums_read_stand_in", 1, 1, SUMS_FORMAT, wgpu::TextureUsages::TEXTURE_BINDING),
            ),
        }
    }

    /// Sets the frame of an accumulation the next estimates are for: with `temporal = accumulate` the
    /// pattern turns by `pattern::frame_offsets(frame)` (frame 0 is the still frame's pattern); without, it
    /// is ignored.
    pub fn set_frame(&self, frame: u32) {
        self.frame.store(frame, std::sync::atomic::Ordering::Relaxed);
    }

    /// Says whether a `TemporalPass` will accumulate the next estimates (`Accumulation` in the viewer sets
    /// it each frame). Only then does an estimate with `temporal = accumulate` leave its result for the
    /// accumulation instead of in the raw target; without it such an estimate is a still frame's estimate
    /// with the frame's turn of the pattern, in the raw target as always.
    pub fn set_accumulating(&self, accumulating: bool) {
        self.accumulating.store(accumulating, std::sync::atomic::Ordering::Relaxed);
    }

    /// Whether the estimates for `params` are accumulated (`set_accumulating` and `temporal = accumulate`).
    pub fn accumulates(&self, params: &AoParams) -> bool {
        params.temporal == crate::Temporal::Accumulate && self.accumulating.load(std::sync::atomic::Ordering::Relaxed)
    }

    /// How many pipelines the passes have built so far (`PipelineCache::built`).
    pub fn pipelines_built(&self) -> usize {
        self.estimates.built() + self.filters.built() + self.half_pipelines.built()
    }

    /// The frame `set_frame` last set.
    pub fn frame(&self) -> u32 {
        self.frame.load(std::sync::atomic::Ordering::Relaxed)
    }

    /// Writes the uniform for `params` (the estimate does this itself; views that only need the parameters,
    /// such as a shader-LOD map, call it directly).
    pub fn write_uniform(&self, queue: &wgpu::Queue, params: &AoParams, projection: &Projection, out_size: [u32; 2]) {
        // At half resolution the passes that read it run on the half-size image.
        let uniform = if params.half_resolution {
            AoUniform::new(&cpu::half_params(params), &cpu::half_projection(projection, params.guard_band_px), out_size.map(|v| v.div_ceil(2)), self.frame())
        } else {
            AoUniform::new(params, projection, out_size, self.frame())
        };
        queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(&uniform));
    }

    /// The uniform buffer (`AoUniform` in `shaders/common.wgsl`), for passes that read the parameters.
    pub fn uniform_buffer(&self) -> &wgpu::Buffer {
        &self.uniform
    }

    /// Records the estimate and, when `filter` is true, the reconstruction, for one frame.
    ///
    /// The uniform is written through `queue`, so record at most once per submission. Timed passes are
    /// `Pass::AoEstimate`, `Pass::AoFilterH` and `Pass::AoFilterV`.
    pub fn record(&self, rec: &mut Recorder<'_>, inputs: &AoInputs<'_>, targets: &AoTargets, params: &AoParams, filter: bool) -> Result<(), AoError> {
        self.record_estimate(rec, inputs, targets, params)?;
        if filter {
            self.record_filter(rec, inputs, targets, params)?;
        }
        Ok(())
    }
}

/// 32-bit words of memory traffic per pixel for the estimate and for one filter pass, counted as the
/// paper's performance table counts them: the estimate reads the centre depth (1), the normal (2 as
/// `Rgba16Float`), one depth per sample (s) and writes (A, depth, normal) (4); a filter pass reads one such
/// texel per tap and writes one.
pub fn io_words_per_pixel(params: &AoParams) -> (u32, u32) {
    let estimate = if params.samples == 0 { 4 } else { 1 + 2 + params.samples + 4 };
    let filter = if filter_runs(params) { 4 * params.filter_width + 4 } else { 0 };
    (estimate, filter)
}
