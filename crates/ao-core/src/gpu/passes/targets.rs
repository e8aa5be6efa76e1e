//! The textures the passes read and write: the G-buffer inputs, a CPU G-buffer uploaded, and the AO
//! targets, with what a caller can tell the estimate to skip.

use wgpu::util::DeviceExt;

use crate::cpu;
use crate::error::AoError;
use crate::params::AoParams;
use crate::projection::Projection;

/// The G-buffer textures the passes read and the projection that made them.
pub struct AoInputs<'a> {
    /// `R32Float` linear depth (positive distance along -z; <= 0 or non-finite: no geometry), full
    /// guard-banded size.
    pub depth: &'a wgpu::Texture,
    /// `Rgba16Float` (or `Rgba32Float`) view-space normals, same size.
    pub normal: &'a wgpu::Texture,
    /// The projection of the full guard-banded G-buffer ([`Projection::with_guard_band`] of the view's).
    pub projection: Projection,
}

/// A CPU G-buffer uploaded to textures the passes accept.
pub struct GpuGBuffer {
    /// `R32Float` linear depth, the G-buffer's size.
    pub depth: wgpu::Texture,
    /// `Rgba16Float` view-space normals (w = 0), the G-buffer's size.
    pub normal: wgpu::Texture,
}

impl GpuGBuffer {
    /// Uploads `gbuffer`'s depth as `R32Float` and its normals rounded to `Rgba16Float`, both readable by the
    /// passes (`TEXTURE_BINDING`) and writable by copies (`COPY_DST`).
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

    /// These textures as the passes' inputs, with `projection` (the guard-banded G-buffer's).
    pub fn inputs(&self, projection: Projection) -> AoInputs<'_> {
        AoInputs { depth: &self.depth, normal: &self.normal, projection }
    }
}

/// The size-dependent AO textures: raw estimate, the horizontal pass's output and the filtered result, all
/// `Rgba32Float` (A, linear depth, the normal in two octahedral components) at the AO size (the G-buffer minus its guard band).
/// Channel r is the AO.
#[derive(Clone)]
pub struct AoTargets {
    /// Width of every target, pixels.
    pub width: u32,
    /// Height of every target, pixels.
    pub height: u32,
    pub(super) raw: wgpu::Texture,
    pub(super) temp: wgpu::Texture,
    pub(super) filtered: wgpu::Texture,
    /// `SUMS_FORMAT`: the estimator's sums before the strength and contrast shape them, written with
    /// `EstimateHints::keep_sums` (`AoPasses::record_reshape` reads them). Made by the first estimate that
    /// keeps them, so targets that never do cost nothing for it; shared by clones.
    sums: std::sync::Arc<std::sync::OnceLock<wgpu::Texture>>,
}

/// The format of the sums target: (the sum of the estimator's terms, the samples it averages over).
pub const SUMS_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rg32Float;

/// A texture of AO texels (`AO_FORMAT`) of `width` x `height`, written by compute passes and read by the
/// next, with `extra` uses besides.
pub(crate) fn ao_texture(device: &wgpu::Device, label: &str, width: u32, height: u32, extra: wgpu::TextureUsages) -> wgpu::Texture {
    let usage = wgpu::TextureUsages::STORAGE_BINDING | wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_SRC | extra;
    texture_2d(device, label, width, height, AO_FORMAT, usage)
}

impl AoTargets {
    /// The three targets (raw, the horizontal pass's output, filtered) at `width` x `height` pixels; the
    /// sums target follows when an estimate first keeps its sums.
    pub fn new(device: &wgpu::Device, width: u32, height: u32) -> Self {
        let make = |label| ao_texture(device, label, width, height, wgpu::TextureUsages::COPY_DST | wgpu::TextureUsages::RENDER_ATTACHMENT);
        Self { width, height, raw: make("ao_raw_target"), temp: make("ao_filter_h_target"), filtered: make("ao_filtered_target"), sums: Default::default() }
    }

    /// The sums target, made on first use.
    pub(super) fn sums(&self, device: &wgpu::Device) -> &wgpu::Texture {
        self.sums.get_or_init(|| {
            let usage = wgpu::TextureUsages::STORAGE_BINDING | wgpu::TextureUsages::TEXTURE_BINDING;
            texture_2d(device, "ao_sums_target", self.width, self.height, SUMS_FORMAT, usage)
        })
    }

    /// Whether an estimate has kept its sums in these targets (the sums target exists).
    pub(super) fn has_sums(&self) -> bool {
        self.sums.get().is_some()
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
    pub(crate) fn image(&self, stage: AoStage) -> &wgpu::Texture {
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

/// The format of every AO target: (A, depth, n.x, n.y) per texel, everything a filter tap reads.
pub const AO_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;

/// One of the two AO images a frame makes: the raw estimate or the filtered one.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AoStage {
    /// The estimate before the reconstruction filter (after the accumulation, where one runs).
    Raw,
    /// The reconstruction filter's output.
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
    /// Keep the estimator's sums, so that `AoPasses::record_reshape` can make the estimate for another
    /// strength or contrast without sampling again (where `reshapes` allows it; ignored elsewhere). Costs
    /// one 8-byte write per pixel.
    pub keep_sums: bool,
}

impl Default for EstimateHints {
    fn default() -> Self {
        Self { raw_full_size: true, gbuffer_key: None, keep_sums: false }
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

/// Whether the reconstruction runs for `params` (wider than one tap, and an estimate to filter).
pub fn filter_runs(params: &AoParams) -> bool {
    params.filter_radius() > 0 && params.samples > 0
}

/// Checks `params` and that the G-buffer `inputs` are the size of `targets` with the guard band.
pub(crate) fn check_sizes(inputs: &AoInputs<'_>, targets: &AoTargets, params: &AoParams) -> Result<(), AoError> {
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
    Ok(())
}
