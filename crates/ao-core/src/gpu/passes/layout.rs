//! Building blocks of the passes' pipelines: bind group layout entries and bind group entries numbered in
//! order, compute pipelines with constants, the cache of specialised pipelines, and what recording a pass
//! is given.

use std::collections::HashMap;
use std::sync::Mutex;

use super::targets::AO_FORMAT;
use crate::error::AoError;
use crate::gpu::context::validated;
use crate::gpu::timer::GpuTimer;
use crate::gpu::uniform::AoUniform;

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

pub(crate) fn texture_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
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
pub(crate) fn params_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    uniform_entry(binding, std::mem::size_of::<AoUniform>())
}

/// A uniform buffer of `size` bytes for a compute pass.
pub(crate) fn uniform_entry(binding: u32, size: usize) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer { ty: wgpu::BufferBindingType::Uniform, has_dynamic_offset: false, min_binding_size: wgpu::BufferSize::new(size as u64) },
        count: None,
    }
}

pub(crate) fn storage_texture_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    storage_texture_entry_as(binding, AO_FORMAT)
}

/// A write-only storage texture of `format` for a compute pass.
pub(crate) fn storage_texture_entry_as(binding: u32, format: wgpu::TextureFormat) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::StorageTexture { access: wgpu::StorageTextureAccess::WriteOnly, format, view_dimension: wgpu::TextureViewDimension::D2 },
        count: None,
    }
}

/// Records one compute pass of `pipeline` with bind group `bind` over a `width` x `height` image, one
/// invocation per pixel in `WORKGROUP_SIZE`-square workgroups.
pub(crate) fn dispatch(
    encoder: &mut wgpu::CommandEncoder,
    label: &str,
    timestamp_writes: Option<wgpu::ComputePassTimestampWrites<'_>>,
    pipeline: &wgpu::ComputePipeline,
    bind: &wgpu::BindGroup,
    (width, height): (u32, u32),
) {
    let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some(label), timestamp_writes });
    pass.set_pipeline(pipeline);
    pass.set_bind_group(0, bind, &[]);
    pass.dispatch_workgroups(width.div_ceil(WORKGROUP_SIZE), height.div_ceil(WORKGROUP_SIZE), 1);
}

pub(crate) fn compute_pipeline(
    device: &wgpu::Device,
    label: &str,
    layout: &wgpu::PipelineLayout,
    module: &wgpu::ShaderModule,
    entry: &str,
    constants: &[(&str, f64)],
) -> Result<wgpu::ComputePipeline, AoError> {
    validated(device, label, || {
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

pub(crate) fn pipeline_layout(device: &wgpu::Device, label: &str, layout: &wgpu::BindGroupLayout) -> wgpu::PipelineLayout {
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

impl<K, V> PipelineCache<K, V> {
    /// How many pipelines it has built: a frame during which this grew compiled one, and its time is
    /// not what the setting costs.
    pub fn built(&self) -> usize {
        self.map.lock().unwrap_or_else(std::sync::PoisonError::into_inner).len()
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

pub(crate) fn view(texture: &wgpu::Texture) -> wgpu::TextureView {
    texture.create_view(&wgpu::TextureViewDescriptor::default())
}

/// A read-only storage buffer for a compute pass.
pub(crate) fn storage_buffer_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer { ty: wgpu::BufferBindingType::Storage { read_only: true }, has_dynamic_offset: false, min_binding_size: None },
        count: None,
    }
}

/// Layout entries numbered in order from `first`: `entries(0, [a, b, c])` binds a at 0, b at 1, c at 2.
pub fn entries<const N: usize>(first: u32, kinds: [fn(u32) -> wgpu::BindGroupLayoutEntry; N]) -> [wgpu::BindGroupLayoutEntry; N] {
    let mut binding = first;
    kinds.map(|make| {
        let entry = make(binding);
        binding += 1;
        entry
    })
}

/// Bind group entries numbered in order from `first`, as `entries` numbered their layout.
pub fn resources<'a, const N: usize>(first: u32, resources: [wgpu::BindingResource<'a>; N]) -> [wgpu::BindGroupEntry<'a>; N] {
    let mut binding = first;
    resources.map(|resource| {
        let entry = wgpu::BindGroupEntry { binding, resource };
        binding += 1;
        entry
    })
}
