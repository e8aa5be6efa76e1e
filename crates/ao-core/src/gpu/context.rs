//! A headless device on whatever adapter wgpu finds (on machines without a GPU: Mesa's lavapipe).

use std::sync::{Arc, Mutex};

use crate::error::AoError;

/// An adapter, its device and queue, and the optional features this crate uses. A clone shares the device.
#[derive(Clone)]
pub struct GpuContext {
    /// The adapter the device was opened on.
    pub adapter: wgpu::Adapter,
    /// The device every pass is built and run on.
    pub device: wgpu::Device,
    /// The device's queue.
    pub queue: wgpu::Queue,
    /// True when passes are timed with timestamp queries; false where the adapter has none, on CPU adapters
    /// (see `from_adapter`) and with `AO_TIMING=cpu`.
    pub timestamps: bool,
    /// Set by the device-lost callback: why the device was lost.
    lost: Arc<Mutex<Option<String>>>,
}

/// Formats the passes and the viewer need, and how they use them.
const REQUIRED_FORMATS: [(wgpu::TextureFormat, wgpu::TextureUsages); 3] = [
    (wgpu::TextureFormat::R32Float, wgpu::TextureUsages::STORAGE_BINDING.union(wgpu::TextureUsages::RENDER_ATTACHMENT)),
    (wgpu::TextureFormat::Rgba16Float, wgpu::TextureUsages::RENDER_ATTACHMENT),
    (wgpu::TextureFormat::Rgba32Float, wgpu::TextureUsages::RENDER_ATTACHMENT),
];

fn check_adapter(adapter: &wgpu::Adapter) -> Result<(), AoError> {
    let name = adapter_description(adapter);
    if !adapter.get_downlevel_capabilities().flags.contains(wgpu::DownlevelFlags::COMPUTE_SHADERS) {
        return Err(AoError::Unsupported(format!(
            "{name} has no compute shaders; use a Vulkan adapter (on a machine without a GPU: apt-get install mesa-vulkan-drivers libvulkan1)"
        )));
    }
    for (format, usage) in REQUIRED_FORMATS {
        let features = adapter.get_texture_format_features(format);
        if !features.allowed_usages.contains(usage) {
            return Err(AoError::Unsupported(format!(
                "{name} cannot use {format:?} as {usage:?}; use a Vulkan adapter (on a machine without a GPU: apt-get install mesa-vulkan-drivers libvulkan1)"
            )));
        }
    }
    Ok(())
}

/// Runs `f` inside a validation error scope and turns a captured error into [`AoError::Validation`].
pub fn validated<T>(device: &wgpu::Device, what: &str, f: impl FnOnce() -> T) -> Result<T, AoError> {
    let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let value = f();
    match pollster::block_on(scope.pop()) {
        None => Ok(value),
        Some(e) => Err(AoError::Validation(format!("{what}: {e}").replace('\n', " "))),
    }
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
    ///
    /// Without `WGPU_BACKEND` it looks at the primary backends (Vulkan, Metal, DX12) first and at OpenGL
    /// only when none has an adapter: OpenGL cannot run the passes (the error then says so), and probing it
    /// through EGL makes Mesa print window-system complaints on a machine without a desktop session.
    pub fn new_headless() -> Result<Self, AoError> {
        let chosen = wgpu::Backends::from_env();
        let mut tried = Vec::new();
        for backends in chosen.map_or_else(|| vec![wgpu::Backends::PRIMARY, wgpu::Backends::GL], |b| vec![b]) {
            let mut descriptor = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
            descriptor.backends = backends;
            let instance = wgpu::Instance::new(descriptor);
            match pollster::block_on(wgpu::util::initialize_adapter_from_env_or_default(&instance, None)) {
                Ok(adapter) => return Self::from_adapter(adapter),
                Err(e) => tried.push(format!("{backends:?}: {e}")),
            }
        }
        Err(AoError::NoAdapter(tried.join("; ")))
    }

    /// Opens a device on a given adapter, after checking that it has what the passes need.
    pub fn from_adapter(adapter: wgpu::Adapter) -> Result<Self, AoError> {
        check_adapter(&adapter)?;
        // lavapipe (a CPU device) has timestamp queries, but around compute passes that use workgroup
        // barriers they report a small fraction of the pass's wall time (docs/performance.md); there, whole
        // submissions are timed instead.
        let timestamps = adapter.features().contains(wgpu::Features::TIMESTAMP_QUERY)
            && adapter.get_info().device_type != wgpu::DeviceType::Cpu
            && std::env::var("AO_TIMING").map(|v| v != "cpu").unwrap_or(true);
        let required_features = if timestamps { wgpu::Features::TIMESTAMP_QUERY } else { wgpu::Features::empty() };
        let limits = adapter.limits();
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("ao_device"),
            required_features,
            // The colour attachment bytes the adapter allows: a renderer's G-buffer with optional targets
            // (the viewer's emission and shading normal) can need more than the default 32.
            required_limits: wgpu::Limits {
                max_color_attachment_bytes_per_sample: limits.max_color_attachment_bytes_per_sample,
                ..wgpu::Limits::default().using_resolution(limits.clone())
            },
            ..Default::default()
        }))
        .map_err(|e| AoError::Device(e.to_string()))?;
        // Work outside an error scope must not abort the program: report it on one line instead. Passes
        // and frames run inside scopes (`validated`) and return their errors.
        device.on_uncaptured_error(Arc::new(|e: wgpu::Error| {
            eprintln!("error: GPU: {}", e.to_string().replace('\n', " "));
        }));
        let lost = Arc::new(Mutex::new(None));
        let flag = Arc::clone(&lost);
        device.set_device_lost_callback(move |reason, message| {
            let why = match reason {
                wgpu::DeviceLostReason::Destroyed => "the device was destroyed".to_string(),
                wgpu::DeviceLostReason::Unknown => "the driver reported it lost".to_string(),
            };
            let text = if message.is_empty() { why } else { format!("{why}: {}", message.replace('\n', " ")) };
            *flag.lock().unwrap_or_else(std::sync::PoisonError::into_inner) = Some(text);
        });
        Ok(Self { adapter, device, queue, timestamps, lost })
    }

    /// Why the device was lost, if it was. Polls the device first, so that a loss the driver has reported
    /// (or a `destroy`) reaches the callback.
    pub fn lost(&self) -> Option<String> {
        let _ = self.device.poll(wgpu::PollType::Poll);
        self.lost.lock().unwrap_or_else(std::sync::PoisonError::into_inner).clone()
    }

    /// The adapter for GPU tests. Without one, outside CI, this says so on stderr and returns `None` so the
    /// test can return early; with `CI=true` a missing adapter fails the test.
    pub fn for_tests() -> Option<Self> {
        match Self::new_headless() {
            Ok(ctx) => {
                eprintln!("GPU tests run on {}", ctx.adapter_description());
                Some(ctx)
            }
            Err(e) => {
                let in_ci = std::env::var("CI").map(|v| v == "true").unwrap_or(false);
                assert!(!in_ci, "CI=true and no GPU adapter: {e}");
                eprintln!("SKIPPED: no GPU adapter ({e})");
                None
            }
        }
    }

    /// One line naming this context's adapter: name, backend and driver ([`adapter_description`]).
    pub fn adapter_description(&self) -> String {
        adapter_description(&self.adapter)
    }
}
