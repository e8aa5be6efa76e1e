//! The AO passes on wgpu: the obscurance estimate (`shaders/estimate.wgsl` with one of the estimators
//! `shaders/estimate_{alchemy,vo,hbao,gtao}.wgsl`) and the separable
//! cross-bilateral reconstruction (`shaders/ao_filter.wgsl`, a horizontal and a vertical entry point).
//!
//! `AoPasses` owns pipelines, layouts and the constant pattern table; `AoTargets` owns the size-dependent AO
//! textures and is rebuilt on resize. Work the view does not need is skipped: s = 0 clears the raw target to
//! 1 without running the estimate, and the filter runs only when asked for and wider than one tap.

use std::collections::HashMap;
use std::sync::Mutex;

use wgpu::util::DeviceExt;

use super::shaders;
use super::timer::{GpuTimer, Pass};
use super::uniform::AoUniform;
use crate::{cpu, pattern, AoError, AoParams, DepthPrecision, FilterEdges, Method, Projection};

/// The G-buffer textures the passes read and the projection that made them.
pub struct AoInputs<'a> {
    /// `R32Float` linear depth (positive distance along -z; <= 0 or non-finite: no geometry), full
    /// guard-banded size.
    pub depth: &'a wgpu::Texture,
    /// `Rgba16Float` (or `Rgba32Float`) view-space normals, same size.
    pub normal: &'a wgpu::Texture,
    pub projection: Projection,
}

/// A CPU G-buffer uploaded to textures the passes accept.
pub struct GpuGBuffer {
    pub depth: wgpu::Texture,
    pub normal: wgpu::Texture,
}

impl GpuGBuffer {
    pub fn upload(device: &wgpu::Device, queue: &wgpu::Queue, gbuffer: &cpu::GBuffer) -> Self {
        let size = wgpu::Extent3d { width: gbuffer.width, height: gbuffer.height, depth_or_array_layers: 1 };
        let desc = |label, format| wgpu::TextureDescriptor {
            label: Some(label),
            size,
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        };
        let depth = device.create_texture_with_data(
            queue,
            &desc("ao_input_depth", wgpu::TextureFormat::R32Float),
            wgpu::util::TextureDataOrder::LayerMajor,
            bytemuck::cast_slice(&gbuffer.depth),
        );
        let normals: Vec<u16> = gbuffer.normal.iter().flat_map(|n| [n[0], n[1], n[2], 0.0].map(|c| half::f16::from_f32(c).to_bits())).collect();
        let normal = device.create_texture_with_data(
            queue,
            &desc("ao_input_normal", wgpu::TextureFormat::Rgba16Float),
            wgpu::util::TextureDataOrder::LayerMajor,
            bytemuck::cast_slice(&normals),
        );
        Self { depth, normal }
    }

    pub fn inputs(&self, projection: Projection) -> AoInputs<'_> {
        AoInputs { depth: &self.depth, normal: &self.normal, projection }
    }
}

/// The size-dependent AO textures: raw estimate, the horizontal pass's output and the filtered result, all
/// `Rgba32Float` (A, linear depth, the normal in two octahedral components) at the AO size (the G-buffer minus its guard band).
/// Channel r is the AO.
#[derive(Clone)]
pub struct AoTargets {
    pub width: u32,
    pub height: u32,
    raw: wgpu::Texture,
    temp: wgpu::Texture,
    filtered: wgpu::Texture,
}

/// A texture of AO texels (`AO_FORMAT`) of `width` x `height`, written by compute passes and read by the
/// next, with `extra` uses besides.
pub(super) fn ao_texture(device: &wgpu::Device, label: &str, width: u32, height: u32, extra: wgpu::TextureUsages) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d { width, height, depth_or_array_layers: 1 },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: AO_FORMAT,
        usage: wgpu::TextureUsages::STORAGE_BINDING | wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_SRC | extra,
        view_formats: &[],
    })
}

impl AoTargets {
    pub fn new(device: &wgpu::Device, width: u32, height: u32) -> Self {
        let make = |label| ao_texture(device, label, width, height, wgpu::TextureUsages::COPY_DST | wgpu::TextureUsages::RENDER_ATTACHMENT);
        Self { width, height, raw: make("ao_raw_target"), temp: make("ao_filter_h_target"), filtered: make("ao_filtered_target") }
    }

    /// The raw estimate (accumulating: the accumulated one).
    pub fn raw(&self) -> &wgpu::Texture {
        &self.raw
    }

    /// Where the estimate writes: the raw target, or, when an accumulation follows
    /// (`AoPasses::accumulates`), the filter's scratch target, from which the accumulation reads this
    /// frame's estimate and writes the raw target.
    pub(crate) fn estimate_target(&self, accumulating: bool) -> &wgpu::Texture {
        if accumulating {
            &self.temp
        } else {
            &self.raw
        }
    }

    /// The raw estimate or the filter's output (whether or not the filter ran).
    fn image(&self, stage: AoStage) -> &wgpu::Texture {
        match stage {
            AoStage::Raw => &self.raw,
            AoStage::Filtered => &self.filtered,
        }
    }

    /// The reconstructed AO for `params`: the filter's output, or the raw estimate where the filter did not
    /// run (width 1 or s = 0).
    pub fn filtered(&self, params: &AoParams) -> &wgpu::Texture {
        if filter_runs(params) {
            &self.filtered
        } else {
            &self.raw
        }
    }
}

/// Side of the square workgroup of every AO pass (`@workgroup_size(8, 8, 1)` in the WGSL; a test holds
/// them equal).
pub const WORKGROUP_SIZE: u32 = 8;

/// The format of every AO target: (A, depth, n.x, n.y) per texel, everything a filter tap reads.
pub const AO_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;

/// One of the two AO images a frame makes: the raw estimate or the filtered one.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AoStage {
    Raw,
    Filtered,
}

/// What a caller knows about a frame that lets the estimate skip work (`AoPasses::record_estimate_with`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct EstimateHints {
    /// At half resolution, bring the raw estimate to full size (it costs a full-resolution pass; the
    /// filter's output is brought up either way, and where the filter does not run that is the raw
    /// estimate, so ask for it then). `record_half_upsample` brings it up later.
    pub raw_full_size: bool,
    /// A key for the G-buffer's content: at half resolution, the downsampled G-buffer is kept while the
    /// key stays the same (a tuning frame on a kept G-buffer). `None`: always downsample.
    pub gbuffer_key: Option<u64>,
}

impl Default for EstimateHints {
    fn default() -> Self {
        Self { raw_full_size: true, gbuffer_key: None }
    }
}

/// Whether the reconstruction runs for `params` (wider than one tap, and an estimate to filter).
pub fn filter_runs(params: &AoParams) -> bool {
    params.filter_radius() > 0 && params.samples > 0
}

/// What an estimate pipeline is specialised on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
struct EstimateVariant {
    method: Method,
    samples: u32,
    directions: u32,
    steps: u32,
    depth_f16: bool,
    lod: bool,
    renormalize: bool,
    depth_mips: bool,
}

/// The half-resolution G-buffer and AO targets for a full G-buffer of `size` with a guard band of `guard`.
struct Half {
    size: (u32, u32, u32),
    depth: wgpu::Texture,
    normal: wgpu::Texture,
    targets: AoTargets,
}

/// Levels 1 and up of the depth pyramid, for a depth buffer of `size`.
struct Pyramid {
    size: (u32, u32),
    texture: wgpu::Texture,
    levels: u32,
}

/// What a pair of filter pipelines is specialised on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
struct FilterVariant {
    radius: u32,
    edges: FilterEdges,
    /// The centre weighs by its history length (`temporal_sharpen`).
    temporal: bool,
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
}

pub(super) fn texture_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Float { filterable: false },
            view_dimension: wgpu::TextureViewDimension::D2,
            multisampled: false,
        },
        count: None,
    }
}

/// The parameters are a uniform buffer, but neither pass branches or loops on a value read from it. lavapipe
/// (Mesa 22.3) specialises a shader on uniform-buffer values that steer its control flow and leaks memory on
/// every dispatch that does so (0.4 MB per frame for these two passes), whether or not the values changed.
/// What the passes branch on is a pipeline constant instead (`AoPasses`), and image sizes come from
/// `textureDimensions`.
pub(super) fn params_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    uniform_entry(binding, std::mem::size_of::<AoUniform>())
}

/// A uniform buffer of `size` bytes for a compute pass.
pub(super) fn uniform_entry(binding: u32, size: usize) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer { ty: wgpu::BufferBindingType::Uniform, has_dynamic_offset: false, min_binding_size: wgpu::BufferSize::new(size as u64) },
        count: None,
    }
}

pub(super) fn storage_texture_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    storage_texture_entry_as(binding, AO_FORMAT)
}

/// A write-only storage texture of `format` for a compute pass.
fn storage_texture_entry_as(binding: u32, format: wgpu::TextureFormat) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::StorageTexture { access: wgpu::StorageTextureAccess::WriteOnly, format, view_dimension: wgpu::TextureViewDimension::D2 },
        count: None,
    }
}

pub(super) fn compute_pipeline(
    device: &wgpu::Device,
    label: &str,
    layout: &wgpu::PipelineLayout,
    module: &wgpu::ShaderModule,
    entry: &str,
    constants: &[(&str, f64)],
) -> Result<wgpu::ComputePipeline, AoError> {
    super::validated(device, label, || {
        device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some(label),
            layout: Some(layout),
            module,
            entry_point: Some(entry),
            compilation_options: wgpu::PipelineCompilationOptions { constants, ..Default::default() },
            cache: None,
        })
    })
}

pub(super) fn pipeline_layout(device: &wgpu::Device, label: &str, layout: &wgpu::BindGroupLayout) -> wgpu::PipelineLayout {
    device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor { label: Some(label), bind_group_layouts: &[Some(layout)], immediate_size: 0 })
}

/// Pipelines specialised on a key (a named variant struct), each built the first time it is asked for and
/// kept: the AO passes' and the viewer's shading pass's. Shared across threads (the window's background
/// work renders with its own renderer on the same device).
pub struct PipelineCache<K, V> {
    map: Mutex<HashMap<K, V>>,
}

impl<K, V> Default for PipelineCache<K, V> {
    fn default() -> Self {
        Self { map: Mutex::new(HashMap::new()) }
    }
}

impl<K: std::hash::Hash + Eq, V: Clone> PipelineCache<K, V> {
    /// The pipeline for `key`, built by `make` when missing. A poisoned lock only means another thread
    /// panicked while building; the map itself is still valid.
    pub fn get_or_build<E>(&self, key: K, make: impl FnOnce() -> Result<V, E>) -> Result<V, E> {
        let mut map = self.map.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        if let Some(v) = map.get(&key) {
            return Ok(v.clone());
        }
        let v = make()?;
        map.insert(key, v.clone());
        Ok(v)
    }
}

pub(super) fn view(texture: &wgpu::Texture) -> wgpu::TextureView {
    texture.create_view(&wgpu::TextureViewDescriptor::default())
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
            entries: &[
                params_entry(0),
                texture_entry(1),
                texture_entry(2),
                wgpu::BindGroupLayoutEntry {
                    binding: 3,
                    visibility: wgpu::ShaderStages::COMPUTE,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Storage { read_only: true },
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                    count: None,
                },
                storage_texture_entry(4),
                texture_entry(5),
            ],
        });
        let mip_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("depth_mips_bind_group_layout"),
            entries: &[texture_entry(0), storage_texture_entry_as(1, wgpu::TextureFormat::R32Float)],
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
            entries: &[
                texture_entry(0),
                texture_entry(1),
                storage_texture_entry_as(2, wgpu::TextureFormat::R32Float),
                storage_texture_entry_as(3, wgpu::TextureFormat::Rgba16Float),
            ],
        });
        let up_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("half_up_bind_group_layout"),
            entries: &[texture_entry(4), texture_entry(5), texture_entry(6), storage_texture_entry(7)],
        });
        let half_module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("half_res_shader"),
            source: wgpu::ShaderSource::Wgsl(shaders::compose(shaders::HALF_RES).into()),
        });
        let filter_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("ao_filter_bind_group_layout"),
            entries: &[params_entry(0), texture_entry(1), storage_texture_entry(2), texture_entry(3)],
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
        }
    }

    /// The half-resolution resources for a full G-buffer of `gw` x `gh` with `guard` px of guard band.
    fn half_resources(&self, device: &wgpu::Device, gw: u32, gh: u32, guard: u32) -> (wgpu::Texture, wgpu::Texture, AoTargets) {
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

    fn half_pipelines(&self, device: &wgpu::Device, guard: u32) -> Result<(wgpu::ComputePipeline, wgpu::ComputePipeline), AoError> {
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
    #[allow(clippy::too_many_arguments)]
    fn record_half_estimate(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        inputs: &AoInputs<'_>,
        targets: &AoTargets,
        params: &AoParams,
        timer: &mut GpuTimer,
        hints: EstimateHints,
    ) -> Result<(), AoError> {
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
                entries: &[
                    wgpu::BindGroupEntry { binding: 0, resource: wgpu::BindingResource::TextureView(&view(inputs.depth)) },
                    wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::TextureView(&view(inputs.normal)) },
                    wgpu::BindGroupEntry { binding: 2, resource: wgpu::BindingResource::TextureView(&view(&depth)) },
                    wgpu::BindGroupEntry { binding: 3, resource: wgpu::BindingResource::TextureView(&view(&normal)) },
                ],
            });
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("half_downsample_pass"), timestamp_writes: None });
            pass.set_pipeline(&down);
            pass.set_bind_group(0, &bind, &[]);
            pass.dispatch_workgroups(depth.width().div_ceil(WORKGROUP_SIZE), depth.height().div_ceil(WORKGROUP_SIZE), 1);
        }
        let half_inputs = AoInputs { depth: &depth, normal: &normal, projection: cpu::half_projection(&inputs.projection, guard) };
        self.record_estimate(device, queue, encoder, &half_inputs, &half, &cpu::half_params(params), timer)?;
        if !hints.raw_full_size {
            return Ok(());
        }
        self.record_upsample(device, encoder, inputs, &half.raw, &targets.raw, guard)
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
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        inputs: &AoInputs<'_>,
        targets: &AoTargets,
        params: &AoParams,
        stage: AoStage,
    ) -> Result<(), AoError> {
        let (gw, gh, guard) = (inputs.depth.width(), inputs.depth.height(), params.guard_band_px);
        let half =
            self.half_image(gw, gh, guard, stage).ok_or_else(|| AoError::Size(format!("no half-resolution {stage:?} image held for a {gw}x{gh} G-buffer")))?;
        self.record_upsample(device, encoder, inputs, &half, targets.image(stage), guard)
    }

    /// Brings the half-size AO texture `half` to `out` (full AO size), reading the full G-buffer.
    fn record_upsample(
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
            entries: &[
                wgpu::BindGroupEntry { binding: 4, resource: wgpu::BindingResource::TextureView(&view(inputs.depth)) },
                wgpu::BindGroupEntry { binding: 5, resource: wgpu::BindingResource::TextureView(&view(inputs.normal)) },
                wgpu::BindGroupEntry { binding: 6, resource: wgpu::BindingResource::TextureView(&view(half)) },
                wgpu::BindGroupEntry { binding: 7, resource: wgpu::BindingResource::TextureView(&view(out)) },
            ],
        });
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("half_upsample_pass"), timestamp_writes: None });
        pass.set_pipeline(&up);
        pass.set_bind_group(0, &bind, &[]);
        pass.dispatch_workgroups(out.width().div_ceil(WORKGROUP_SIZE), out.height().div_ceil(WORKGROUP_SIZE), 1);
        Ok(())
    }

    /// The pyramid texture for a depth buffer of `size` (levels 1 and up, at least one texel, so it can be
    /// bound when `depth_mips` is off).
    fn pyramid(&self, device: &wgpu::Device, size: (u32, u32)) -> (wgpu::Texture, u32) {
        let mut slot = self.pyramid.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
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

    /// The depth pyramid the last estimate with `depth_mips` read, level 1 first: (width, height, depths), as
    /// `cpu::depth_pyramid` gives them (for tests).
    pub fn read_depth_pyramid(&self, device: &wgpu::Device, queue: &wgpu::Queue) -> Result<Vec<(u32, u32, Vec<f32>)>, AoError> {
        let slot = self.pyramid.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        let Some(p) = slot.as_ref() else { return Ok(Vec::new()) };
        (0..p.levels)
            .map(|m| {
                let (w, h) = ((p.texture.width() >> m).max(1), (p.texture.height() >> m).max(1));
                Ok((w, h, super::readback::read_texture_level_f32(device, queue, &p.texture, m)?))
            })
            .collect()
    }

    /// Records the pyramid's levels from `depth`, each from the one below.
    fn record_pyramid(&self, device: &wgpu::Device, encoder: &mut wgpu::CommandEncoder, depth: &wgpu::TextureView, pyramid: &wgpu::Texture, levels: u32) {
        let level_view = |m: u32| pyramid.create_view(&wgpu::TextureViewDescriptor { base_mip_level: m, mip_level_count: Some(1), ..Default::default() });
        for m in 0..levels {
            let src = if m == 0 { depth.clone() } else { level_view(m - 1) };
            let dst = level_view(m);
            let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("depth_mips_bind_group"),
                layout: &self.mip_layout,
                entries: &[
                    wgpu::BindGroupEntry { binding: 0, resource: wgpu::BindingResource::TextureView(&src) },
                    wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::TextureView(&dst) },
                ],
            });
            let (w, h) = ((pyramid.width() >> m).max(1), (pyramid.height() >> m).max(1));
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("depth_mips_pass"), timestamp_writes: None });
            pass.set_pipeline(&self.mip_pipeline);
            pass.set_bind_group(0, &bind, &[]);
            pass.dispatch_workgroups(w.div_ceil(WORKGROUP_SIZE), h.div_ceil(WORKGROUP_SIZE), 1);
        }
    }

    /// The estimate compiled for `params`' sample count, depth precision and LOD switch.
    fn estimate_pipeline(&self, device: &wgpu::Device, params: &AoParams) -> Result<wgpu::ComputePipeline, AoError> {
        let (directions, steps) = params.directions_and_steps();
        let key = EstimateVariant {
            method: params.method,
            samples: params.samples,
            directions,
            steps,
            depth_f16: params.depth_precision == DepthPrecision::F16,
            lod: params.lod && params.method.own_fields().contains(&crate::Field::lod),
            renormalize: params.border_renormalize,
            depth_mips: params.depth_mips,
        };
        self.estimates.get_or_build(key, || {
            let label = format!(
                "ao_estimate_pipeline method={} s={} directions={} steps={} f16={} lod={} renormalize={} mips={}",
                key.method, key.samples, key.directions, key.steps, key.depth_f16, key.lod, key.renormalize, key.depth_mips
            );
            let constants = [
                ("SAMPLES", f64::from(key.samples)),
                ("DIRECTIONS", f64::from(key.directions)),
                ("STEPS", f64::from(key.steps)),
                ("DEPTH_F16", f64::from(u8::from(key.depth_f16))),
                ("LOD", f64::from(u8::from(key.lod))),
                ("RENORMALIZE", f64::from(u8::from(key.renormalize))),
                ("DEPTH_MIPS", f64::from(u8::from(key.depth_mips))),
            ];
            let index = Method::ALL.iter().position(|m| *m == key.method).unwrap_or(0);
            compute_pipeline(device, &label, &self.estimate_pipeline_layout, &self.estimate_modules[index], "main", &constants)
        })
    }

    /// The history whose lengths the filter weighs its centre by: the one `set_filter_history` gave, when `params`
    /// accumulate with a `temporal_sharpen` above 0.
    fn filter_history(&self, params: &AoParams, targets: &AoTargets) -> Option<wgpu::Texture> {
        if params.temporal != crate::Temporal::Accumulate || params.temporal_sharpen <= 0.0 {
            return None;
        }
        let history = self.filter_history.lock().unwrap_or_else(std::sync::PoisonError::into_inner).clone();
        history.filter(|c| (c.width(), c.height()) == (targets.width, targets.height))
    }

    /// Both filter passes compiled for `params`' filter radius and edge weight.
    fn filter_pipelines(&self, device: &wgpu::Device, params: &AoParams, temporal: bool) -> Result<(wgpu::ComputePipeline, wgpu::ComputePipeline), AoError> {
        let key = FilterVariant { radius: params.filter_radius(), edges: params.filter_edges, temporal };
        self.filters.get_or_build(key, || {
            let surface = key.edges == FilterEdges::Surface;
            let constants =
                [("FILTER_RADIUS", f64::from(key.radius)), ("SURFACE", f64::from(u8::from(surface))), ("TEMPORAL", f64::from(u8::from(key.temporal)))];
            let make = |entry, axis| {
                let label = format!("ao_filter_{axis}_pipeline radius={} edges={}", key.radius, key.edges);
                compute_pipeline(device, &label, &self.filter_pipeline_layout, &self.filter_module, entry, &constants)
            };
            Ok((make("horizontal", "h")?, make("vertical", "v")?))
        })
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

    /// Sets the frame of an accumulation the next estimates are for: with `temporal = accumulate` the
    /// pattern turns by `pattern::frame_offsets(frame)` (frame 0 is the still frame's pattern); without, it
    /// is ignored.
    pub fn set_frame(&self, frame: u32) {
        self.frame.store(frame, std::sync::atomic::Ordering::Relaxed);
    }

    /// The history of the accumulation the next filter runs after (`TemporalPass::record` sets it): with
    /// `temporal = accumulate` the filter's centre weighs by its history lengths (`temporal_sharpen`).
    pub fn set_filter_history(&self, history: Option<wgpu::Texture>) {
        *self.filter_history.lock().unwrap_or_else(std::sync::PoisonError::into_inner) = history;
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
    #[allow(clippy::too_many_arguments)]
    pub fn record(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        inputs: &AoInputs<'_>,
        targets: &AoTargets,
        params: &AoParams,
        filter: bool,
        timer: &mut GpuTimer,
    ) -> Result<(), AoError> {
        self.record_estimate(device, queue, encoder, inputs, targets, params, timer)?;
        if filter {
            self.record_filter(device, encoder, inputs, targets, params, timer)?;
        }
        Ok(())
    }

    /// Records the estimate alone (s = 0: a clear to A = 1) and writes the uniform the filter uses too.
    #[allow(clippy::too_many_arguments)]
    pub fn record_estimate(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        inputs: &AoInputs<'_>,
        targets: &AoTargets,
        params: &AoParams,
        timer: &mut GpuTimer,
    ) -> Result<(), AoError> {
        self.record_estimate_with(device, queue, encoder, inputs, targets, params, timer, EstimateHints::default())
    }

    /// `record_estimate` with what the caller knows of the frame (`EstimateHints`).
    #[allow(clippy::too_many_arguments)]
    pub fn record_estimate_with(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        inputs: &AoInputs<'_>,
        targets: &AoTargets,
        params: &AoParams,
        timer: &mut GpuTimer,
        hints: EstimateHints,
    ) -> Result<(), AoError> {
        params.validate()?;
        let guard = 2 * params.guard_band_px;
        let (gw, gh) = (inputs.depth.width(), inputs.depth.height());
        if gw != targets.width + guard || gh != targets.height + guard {
            return Err(AoError::Size(format!(
                "G-buffer is {gw}x{gh}, but AO targets of {}x{} with a guard band of {} px need {}x{}",
                targets.width,
                targets.height,
                params.guard_band_px,
                targets.width + guard,
                targets.height + guard
            )));
        }
        if inputs.normal.width() != gw || inputs.normal.height() != gh {
            return Err(AoError::Size(format!("normal texture is {}x{}, depth is {gw}x{gh}", inputs.normal.width(), inputs.normal.height())));
        }
        if params.half_resolution && params.samples > 0 {
            return self.record_half_estimate(device, queue, encoder, inputs, targets, params, timer, hints);
        }
        self.write_uniform(queue, params, &inputs.projection, [targets.width, targets.height]);
        let estimate = if params.samples == 0 { None } else { Some(self.estimate_pipeline(device, params)?) };
        let groups = [targets.width.div_ceil(WORKGROUP_SIZE), targets.height.div_ceil(WORKGROUP_SIZE)];
        let depth_view = view(inputs.depth);

        let Some(estimate) = estimate else {
            // A = 1 everywhere: clear instead of estimating.
            let raw_view = view(&targets.raw);
            encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("ao_estimate_clear"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &raw_view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations { load: wgpu::LoadOp::Clear(wgpu::Color::WHITE), store: wgpu::StoreOp::Store },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            return Ok(());
        };

        encoder.push_debug_group("ao_estimate");
        // The pyramid is built in the same submission, so its cost counts in the estimate's time.
        let (pyramid, levels) = self.pyramid(device, (gw, gh));
        if params.depth_mips {
            self.record_pyramid(device, encoder, &depth_view, &pyramid, levels);
        }
        {
            let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("ao_estimate_bind_group"),
                layout: &self.estimate_layout,
                entries: &[
                    wgpu::BindGroupEntry { binding: 0, resource: self.uniform.as_entire_binding() },
                    wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::TextureView(&depth_view) },
                    wgpu::BindGroupEntry { binding: 2, resource: wgpu::BindingResource::TextureView(&view(inputs.normal)) },
                    wgpu::BindGroupEntry { binding: 3, resource: self.pattern.as_entire_binding() },
                    wgpu::BindGroupEntry { binding: 4, resource: wgpu::BindingResource::TextureView(&view(targets.estimate_target(self.accumulates(params)))) },
                    wgpu::BindGroupEntry { binding: 5, resource: wgpu::BindingResource::TextureView(&view(&pyramid)) },
                ],
            });
            let mut pass = encoder
                .begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("ao_estimate_pass"), timestamp_writes: timer.compute_pass(Pass::AoEstimate) });
            pass.set_pipeline(&estimate);
            pass.set_bind_group(0, &bind_group, &[]);
            pass.dispatch_workgroups(groups[0], groups[1], 1);
        }
        encoder.pop_debug_group();
        Ok(())
    }

    /// Records both filter passes over the raw estimate, with the uniform the last `record_estimate` wrote
    /// (the same `params`). Does nothing where the filter does not run (width 1 or s = 0).
    pub fn record_filter(
        &self,
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        inputs: &AoInputs<'_>,
        targets: &AoTargets,
        params: &AoParams,
        timer: &mut GpuTimer,
    ) -> Result<(), AoError> {
        self.record_filter_with(device, encoder, inputs, targets, params, timer, true)
    }

    /// `record_filter`, where at half resolution the filtered image is brought to full size only when
    /// `filtered_full_size`; otherwise it stays at half size (`half_filtered`) for a pass that upsamples it
    /// as it reads it (the shading does), and `record_half_upsample` brings it up later.
    #[allow(clippy::too_many_arguments)]
    pub fn record_filter_with(
        &self,
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        inputs: &AoInputs<'_>,
        targets: &AoTargets,
        params: &AoParams,
        timer: &mut GpuTimer,
        filtered_full_size: bool,
    ) -> Result<(), AoError> {
        if !filter_runs(params) {
            return Ok(());
        }
        if params.half_resolution {
            // The half-size image, then its filtered AO brought to full size.
            let (gw, gh) = (inputs.depth.width(), inputs.depth.height());
            let (_, _, half) = self.half_resources(device, gw, gh, params.guard_band_px);
            self.record_filter(device, encoder, inputs, &half, &cpu::half_params(params), timer)?;
            if !filtered_full_size {
                return Ok(());
            }
            return self.record_upsample(device, encoder, inputs, &half.filtered, &targets.filtered, params.guard_band_px);
        }
        let count = self.filter_history(params, targets);
        let (filter_h, filter_v) = self.filter_pipelines(device, params, count.is_some())?;
        let count_view = view(count.as_ref().unwrap_or(&self.history_stand_in));
        encoder.push_debug_group("ao_filter");
        let (w, h) = (targets.width, targets.height);
        for (pass_kind, pipeline, input, output, groups) in [
            (Pass::AoFilterH, &filter_h, &targets.raw, &targets.temp, [w.div_ceil(WORKGROUP_SIZE), h.div_ceil(WORKGROUP_SIZE)]),
            (Pass::AoFilterV, &filter_v, &targets.temp, &targets.filtered, [w.div_ceil(WORKGROUP_SIZE), h.div_ceil(WORKGROUP_SIZE)]),
        ] {
            let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("ao_filter_bind_group"),
                layout: &self.filter_layout,
                entries: &[
                    wgpu::BindGroupEntry { binding: 0, resource: self.uniform.as_entire_binding() },
                    wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::TextureView(&view(input)) },
                    wgpu::BindGroupEntry { binding: 2, resource: wgpu::BindingResource::TextureView(&view(output)) },
                    wgpu::BindGroupEntry { binding: 3, resource: wgpu::BindingResource::TextureView(&count_view) },
                ],
            });
            let mut pass =
                encoder.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some(pass_kind.label()), timestamp_writes: timer.compute_pass(pass_kind) });
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, &bind_group, &[]);
            pass.dispatch_workgroups(groups[0], groups[1], 1);
        }
        encoder.pop_debug_group();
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
