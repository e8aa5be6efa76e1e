//! Reading a view back from the GPU and writing it: PNG (8-bit; sRGB for the lit view, linear grey for AO
//! views) or EXR (32-bit float, linear: AO views one `Y` channel holding A itself, depth one `Y` channel of
//! linear view-space depth with 0 for no geometry, normals and lit `R`, `G`, `B`). Files are written to a
//! temporary name in the same folder and renamed, so a failed write never leaves half a file.

use std::path::Path;

use anyhow::{bail, Context, Result};
use ao_core::gpu::{read_texture_f32, read_texture_rgba};
use ao_core::AoParams;

use crate::render::{FrameTargets, Renderer, View};

/// A view's pixels on the CPU: `channels` (1 or 3) f32 values per pixel, row-major.
#[derive(Clone, Debug)]
pub struct ViewImage {
    pub view: View,
    pub width: u32,
    pub height: u32,
    pub channels: usize,
    pub data: Vec<f32>,
}

impl ViewImage {
    pub fn pixel(&self, x: u32, y: u32) -> &[f32] {
        let i = (y as usize * self.width as usize + x as usize) * self.channels;
        &self.data[i..i + self.channels]
    }
}

fn crop<T: Copy>(data: &[T], full_width: u32, guard: u32, width: u32, height: u32) -> Vec<T> {
    let mut out = Vec::with_capacity((width * height) as usize);
    for y in 0..height {
        let start = ((y + guard) * full_width + guard) as usize;
        out.extend_from_slice(&data[start..start + width as usize]);
    }
    out
}

/// Reads the texture that holds `view` after a frame rendered for it.
pub fn read_view(renderer: &Renderer, targets: &FrameTargets, params: &AoParams, view: View) -> Result<ViewImage> {
    let (device, queue) = (&renderer.ctx.device, &renderer.ctx.queue);
    let (w, h, g) = (targets.width, targets.height, targets.guard_band_px);
    let full_w = w + 2 * g;
    let (channels, data) = match view {
        View::Ao => (1, read_texture_f32(device, queue, targets.ao.filtered(params))?),
        View::AoRaw => (1, read_texture_f32(device, queue, targets.ao.raw())?),
        View::Depth => (1, crop(&read_texture_f32(device, queue, &targets.linear_depth)?, full_w, g, w, h)),
        View::Normals => {
            let rgba = crop(&read_texture_rgba(device, queue, &targets.normal)?, full_w, g, w, h);
            (3, rgba.iter().flat_map(|p| [p[0], p[1], p[2]]).collect())
        }
        View::Lit => {
            let rgba = read_texture_rgba(device, queue, &targets.lit)?;
            (3, rgba.iter().flat_map(|p| [p[0], p[1], p[2]]).collect())
        }
    };
    Ok(ViewImage { view, width: w, height: h, channels, data })
}

/// Writes `bytes` to `path` through a temporary file in the same folder and a rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or_else(|| Path::new("."));
    let name = path.file_name().with_context(|| format!("{}: not a file name", path.display()))?;
    let tmp = dir.join(format!(".{}.tmp{}", name.to_string_lossy(), std::process::id()));
    std::fs::write(&tmp, bytes).with_context(|| format!("cannot write {}", tmp.display()))?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        anyhow::anyhow!("cannot move {} to {}: {e}", tmp.display(), path.display())
    })
}

fn srgb_encode(linear: f32) -> f32 {
    let c = linear.clamp(0.0, 1.0);
    if c <= 0.003_130_8 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

fn to_u8(v: f32) -> u8 {
    if v.is_nan() {
        return 0;
    }
    (v.clamp(0.0, 1.0) * 255.0).round() as u8
}

/// The 8-bit encoding of a view: sRGB for lit, linear for AO, 0.5 + 0.5 n for normals, depth scaled so the
/// farthest geometry is white (no geometry: black).
pub fn encode_8bit(image: &ViewImage) -> Vec<u8> {
    match image.view {
        View::Lit => image.data.iter().map(|v| to_u8(srgb_encode(*v))).collect(),
        View::Ao | View::AoRaw => image.data.iter().map(|v| to_u8(*v)).collect(),
        View::Normals => image.data.iter().map(|v| to_u8(0.5 + 0.5 * v)).collect(),
        View::Depth => {
            let max = image.data.iter().cloned().filter(|d| d.is_finite() && *d > 0.0).fold(0.0f32, f32::max);
            image.data.iter().map(|d| if *d > 0.0 && max > 0.0 { to_u8(d / max) } else { 0 }).collect()
        }
    }
}

/// Writes a view as PNG or EXR, chosen by the extension of `path`.
pub fn write_view(image: &ViewImage, path: &Path) -> Result<()> {
    let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    let bytes = match ext.as_deref() {
        Some("png") => encode_png(image)?,
        Some("exr") => encode_exr(image)?,
        _ => bail!("{}: the output must end in .png or .exr", path.display()),
    };
    write_atomic(path, &bytes)
}

fn encode_png(image: &ViewImage) -> Result<Vec<u8>> {
    let pixels = encode_8bit(image);
    let color = if image.channels == 1 { image::ExtendedColorType::L8 } else { image::ExtendedColorType::Rgb8 };
    let mut out = Vec::new();
    image::ImageEncoder::write_image(image::codecs::png::PngEncoder::new(&mut out), &pixels, image.width, image.height, color)
        .context("PNG encoding failed")?;
    Ok(out)
}

fn encode_exr(image: &ViewImage) -> Result<Vec<u8>> {
    use exr::prelude::*;
    let names: &[&str] = if image.channels == 1 { &["Y"] } else { &["R", "G", "B"] };
    let channels: SmallVec<[AnyChannel<FlatSamples>; 4]> = names
        .iter()
        .enumerate()
        .map(|(c, name)| {
            let samples = image.data.iter().skip(c).step_by(image.channels).copied().collect();
            AnyChannel::new(*name, FlatSamples::F32(samples))
        })
        .collect();
    let layer = Layer::new(
        (image.width as usize, image.height as usize),
        LayerAttributes::named(image.view.name()),
        Encoding::FAST_LOSSLESS,
        AnyChannels::sort(channels),
    );
    let mut cursor = std::io::Cursor::new(Vec::new());
    Image::from_layer(layer).write().to_buffered(&mut cursor).context("EXR encoding failed")?;
    Ok(cursor.into_inner())
}
