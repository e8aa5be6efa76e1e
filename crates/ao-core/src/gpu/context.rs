//! A headless device on whatever adapter wgpu finds (on machines without a GPU: Mesa's lavapipe).

use crate::AoError;

/// An adapter, its device and queue, and the optional features this crate uses.
pub struct GpuContext {
    pub adapter: wgpu::Adapter,
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    /// True when the device can write timestamps at pass boundaries.
    pub timestamps: bool,
}

/// One line naming the adapter: name, backend and driver.
pub fn adapter_description(adapter: &wgpu::Adapter) -> String {
    let info = adapter.get_info();
    let driver = if info.driver_info.is_empty() { info.driver.clone() } else { format!("{} {}", info.driver, info.driver_info) };
    format!("{} ({:?}, {})", info.name, info.backend, driver.trim())
}

impl GpuContext {
    /// Finds an adapter (respecting `WGPU_BACKEND` and `WGPU_ADAPTER_NAME`) and opens a device on it,
    /// asking for timestamp queries where the adapter has them.
    pub fn new_headless() -> Result<Self, AoError> {
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        let adapter = pollster::block_on(wgpu::util::initialize_adapter_from_env_or_default(&instance, None))
            .map_err(|e| AoError::NoAdapter(e.to_string()))?;
        Self::from_adapter(adapter)
    }

    /// Opens a device on a given adapter.
    pub fn from_adapter(adapter: wgpu::Adapter) -> Result<Self, AoError> {
        let timestamps = adapter.features().contains(wgpu::Features::TIMESTAMP_QUERY);
        let required_features = if timestamps { wgpu::Features::TIMESTAMP_QUERY } else { wgpu::Features::empty() };
        let limits = adapter.limits();
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("ao_device"),
            required_features,
            required_limits: wgpu::Limits::default().using_resolution(limits),
            ..Default::default()
        }))
        .map_err(|e| AoError::Device(e.to_string()))?;
        Ok(Self { adapter, device, queue, timestamps })
    }

    pub fn adapter_description(&self) -> String {
        adapter_description(&self.adapter)
    }
}
