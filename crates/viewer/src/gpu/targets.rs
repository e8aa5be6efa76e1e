//! The size-dependent textures of a frame: the G-buffer (with its guard band), the AO targets and the
//! display and linear outputs.

use ao_core::gpu::AoTargets;

pub(crate) const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
pub(crate) const LINEAR_DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Float;
pub(crate) const NORMAL_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
pub(crate) const ALBEDO_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
/// The surface's metallic, perceptual roughness, baked occlusion (with its strength) and the square root
/// of a dielectric's reflectance at normal incidence, packed as four 8-bit unsigned normalised values
/// (`pack4x8unorm`): 4 bytes a pixel against Rgba8Unorm's 8 as WebGPU counts colour attachments, so that
/// the G-buffer with one optional target stays within the 32 bytes every device allows.
pub(crate) const MATERIAL_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Uint;
/// Emitted radiance, HDR (only for scenes with emissive materials).
pub(crate) const EMISSION_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
/// The normal-mapped normal the lit views shade with (only for scenes with normal maps).
pub(crate) const SHADING_NORMAL_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
/// How far each pixel's surface moved since the last frame (`gpu::motion`): xyz, view space.
pub(crate) const MOVED_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
/// The see-through layer: the radiance its surfaces add and the share they let through (only for scenes
/// with see-through surfaces).
pub(crate) const LAYER_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
/// What the screen and PNG files show.
pub const DISPLAY_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
pub(crate) const LINEAR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;

/// A number no other scene upload or set of targets has, so a frame can tell whether it draws into the
/// same targets from the same scene as the last one.
pub(crate) fn next_id() -> u64 {
    static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
    NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
}

/// The size-dependent textures of a frame.
pub struct FrameTargets {
    /// Tells sets of targets apart, for `Renderer::reuse`.
    pub(crate) id: u64,
    pub width: u32,
    pub height: u32,
    pub guard_band_px: u32,
    /// The G-buffer pass's hardware depth (`Depth32Float`, reversed Z, guard-banded size): what a
    /// renderer of its own would hand `ao_core::Ao`.
    pub depth: wgpu::Texture,
    pub linear_depth: wgpu::Texture,
    pub normal: wgpu::Texture,
    pub albedo: wgpu::Texture,
    /// Metallic, roughness, baked occlusion and sqrt(F0), packed (`MATERIAL_FORMAT`).
    pub material: wgpu::Texture,
    /// Emitted radiance, the shading normal, the see-through layer and the surfaces' motion: made on first
    /// use, by a scene with emissive, normal-mapped or see-through materials or one that moves
    /// (`emission`, `shading_normal`, `layer`, `moved`).
    extras: [std::sync::OnceLock<wgpu::Texture>; 4],
    device: wgpu::Device,
    pub ao: AoTargets,
    pub display: wgpu::Texture,
    pub linear: wgpu::Texture,
}

fn target(device: &wgpu::Device, label: &str, w: u32, h: u32, format: wgpu::TextureFormat, usage: wgpu::TextureUsages) -> wgpu::Texture {
    // The display texture can also be viewed without sRGB decoding: egui samples textures as stored bytes.
    let view_formats: &[wgpu::TextureFormat] = if format == DISPLAY_FORMAT { &[wgpu::TextureFormat::Rgba8Unorm] } else { &[] };
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d { width: w, height: h, depth_or_array_layers: 1 },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage,
        view_formats,
    })
}

impl FrameTargets {
    /// The G-buffer's emitted radiance (made on first use).
    pub fn emission(&self) -> &wgpu::Texture {
        self.extra(0, "gbuffer_emission", EMISSION_FORMAT)
    }

    /// The G-buffer's normal-mapped shading normal, view space (made on first use).
    pub fn shading_normal(&self) -> &wgpu::Texture {
        self.extra(1, "gbuffer_shading_normal", SHADING_NORMAL_FORMAT)
    }

    /// The see-through layer (`gpu::layer`; made on first use).
    pub fn layer(&self) -> &wgpu::Texture {
        self.extra(2, "layer", LAYER_FORMAT)
    }

    /// How far each pixel's surface moved since the last frame (`gpu::motion`; made on first use).
    pub fn moved(&self) -> &wgpu::Texture {
        self.extra(3, "gbuffer_moved", MOVED_FORMAT)
    }

    fn extra(&self, k: usize, label: &str, format: wgpu::TextureFormat) -> &wgpu::Texture {
        self.extras[k].get_or_init(|| {
            let (gw, gh) = (self.width + 2 * self.guard_band_px, self.height + 2 * self.guard_band_px);
            let usage = wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_SRC;
            target(&self.device, label, gw, gh, format, usage)
        })
    }

    /// A view of the display texture's stored bytes, as egui samples its textures.
    pub fn display_view_for_ui(&self) -> wgpu::TextureView {
        self.display.create_view(&wgpu::TextureViewDescriptor { format: Some(wgpu::TextureFormat::Rgba8Unorm), ..Default::default() })
    }

    pub fn new(device: &wgpu::Device, width: u32, height: u32, guard_band_px: u32) -> Self {
        let (gw, gh) = (width + 2 * guard_band_px, height + 2 * guard_band_px);
        let attach = wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_SRC;
        Self {
            id: next_id(),
            width,
            height,
            guard_band_px,
            depth: target(device, "gbuffer_depth", gw, gh, DEPTH_FORMAT, wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING),
            linear_depth: target(device, "gbuffer_linear_depth", gw, gh, LINEAR_DEPTH_FORMAT, attach),
            normal: target(device, "gbuffer_normal", gw, gh, NORMAL_FORMAT, attach),
            albedo: target(device, "gbuffer_albedo", gw, gh, ALBEDO_FORMAT, attach),
            material: target(device, "gbuffer_material", gw, gh, MATERIAL_FORMAT, attach),
            extras: Default::default(),
            device: device.clone(),
            ao: AoTargets::new(device, width, height),
            // Copied into, too: a split between two methods puts the second one's half over the first.
            display: target(device, "shade_display", width, height, DISPLAY_FORMAT, attach | wgpu::TextureUsages::COPY_DST),
            linear: target(device, "shade_linear", width, height, LINEAR_FORMAT, attach),
        }
    }
}

/// Copies columns `x0..w` (all `h` rows) of `from` into the same place in `to`.
pub fn copy_columns(ctx: &ao_core::gpu::GpuContext, from: &wgpu::Texture, to: &wgpu::Texture, x0: u32, w: u32, h: u32) {
    if x0 >= w {
        return;
    }
    let mut encoder = ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("copy_columns") });
    let origin = wgpu::Origin3d { x: x0, y: 0, z: 0 };
    encoder.copy_texture_to_texture(
        wgpu::TexelCopyTextureInfo { texture: from, mip_level: 0, origin, aspect: wgpu::TextureAspect::All },
        wgpu::TexelCopyTextureInfo { texture: to, mip_level: 0, origin, aspect: wgpu::TextureAspect::All },
        wgpu::Extent3d { width: w - x0, height: h, depth_or_array_layers: 1 },
    );
    ctx.queue.submit([encoder.finish()]);
}
