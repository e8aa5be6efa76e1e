//! Building blocks of the passes' pipelines: bind group layout entries and bind group entries numbered in
//! order, compute pipelines with constants, and the cache of specialised pipelines.

use std::collections::HashMap;
use std::sync::Mutex;

use super::targets::AO_FORMAT;
use crate::gpu::uniform::AoUniform;
use crate::AoError;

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
    use crate::gpu::WORKGROUP_SIZE;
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
    crate::gpu::validated(device, label, || {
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

/// A 2-D texture of `width` x `height`, one mip level, one sample, for `usage`.
pub(crate) fn texture_2d(
    device: &wgpu::Device,
    label: &str,
    width: u32,
    height: u32,
    format: wgpu::TextureFormat,
    usage: wgpu::TextureUsages,
) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d { width, height, depth_or_array_layers: 1 },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage,
        view_formats: &[],
    })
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
pub(crate) fn entries<const N: usize>(first: u32, kinds: [fn(u32) -> wgpu::BindGroupLayoutEntry; N]) -> [wgpu::BindGroupLayoutEntry; N] {
    let mut binding = first;
    kinds.map(|make| {
        let entry = make(binding);
        binding += 1;
        entry
    })
}

/// Bind group entries numbered in order from `first`, as `entries` numbered their layout.
pub(crate) fn resources<'a, const N: usize>(first: u32, resources: [wgpu::BindingResource<'a>; N]) -> [wgpu::BindGroupEntry<'a>; N] {
    let mut binding = first;
    resources.map(|resource| {
        let entry = wgpu::BindGroupEntry { binding, resource };
        binding += 1;
        entry
    })
}
