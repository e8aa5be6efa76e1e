//! Reading a frame back from the GPU and writing it: PNG from the display texture (8-bit; sRGB for lit views,
//! the value itself for AO, depth and LOD views, one grey channel when the image shows only one of those),
//! with text chunks that carry the recipe; EXR from the linear pass (32-bit float: AO, depth and LOD views one
//! `Y` channel holding the value itself, depth 0 where there is no geometry; normals and lit views `R`, `G`,
//! `B`). Files are written to a temporary name in the same folder and renamed, so a failed write never leaves
//! half a file and never harms an existing one.

use std::path::Path;

use anyhow::{bail, Context, Result};
use ao_core::gpu::read_texture_rgba;

use crate::render::{FrameTargets, Renderer, View, ViewSpec};

/// A view's linear values on the CPU: `channels` (1 or 3) f32 values per pixel, row-major.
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

/// The display texture's bytes: RGBA, sRGB-encoded where the view is lit.
#[derive(Clone, Debug)]
pub struct DisplayImage {
    pub width: u32,
    pub height: u32,
    pub rgba: Vec<u8>,
}

/// Views whose display is one grey value per pixel.
pub fn is_grey(spec: &ViewSpec) -> bool {
    let grey = |v: View| matches!(v, View::Ao | View::AoRaw | View::Depth | View::Lod);
    grey(spec.left) && (spec.split.is_none() || grey(spec.right))
}

fn channels(view: View) -> usize {
    if matches!(view, View::Ao | View::AoRaw | View::Depth | View::Lod) {
        1
    } else {
        3
    }
}

/// Reads the linear values of a frame rendered with `Present::Linear` for `view`.
pub fn read_linear(renderer: &Renderer, targets: &FrameTargets, view: View) -> Result<ViewImage> {
    let rgba = read_texture_rgba(&renderer.ctx.device, &renderer.ctx.queue, &targets.linear)?;
    let channels = channels(view);
    let data = rgba.iter().flat_map(|p| p[..channels].to_vec()).collect();
    Ok(ViewImage { view, width: targets.width, height: targets.height, channels, data })
}

/// Reads the display texture of a frame rendered with `Present::Display`.
pub fn read_display(renderer: &Renderer, targets: &FrameTargets) -> Result<DisplayImage> {
    let rgba = read_texture_rgba(&renderer.ctx.device, &renderer.ctx.queue, &targets.display)?;
    let bytes = rgba.iter().flat_map(|p| p.map(|c| (c * 255.0).round() as u8)).collect();
    Ok(DisplayImage { width: targets.width, height: targets.height, rgba: bytes })
}

/// Writes `bytes` to `path` through a temporary file in the same folder and a rename, creating the folder
/// when it does not exist.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or_else(|| Path::new("."));
    let name = path.file_name().with_context(|| format!("{}: not a file name", path.display()))?;
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create the folder {}", dir.display()))?;
    let tmp = dir.join(format!(".{}.tmp{}", name.to_string_lossy(), std::process::id()));
    std::fs::write(&tmp, bytes).with_context(|| format!("cannot write {}", tmp.display()))?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        anyhow::anyhow!("cannot move {} to {}: {e}", tmp.display(), path.display())
    })
}

/// The output format `path` asks for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FileKind {
    Png,
    Exr,
}

pub fn file_kind(path: &Path) -> Result<FileKind> {
    match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
        Some("png") => Ok(FileKind::Png),
        Some("exr") => Ok(FileKind::Exr),
        _ => bail!("{}: the output must end in .png or .exr", path.display()),
    }
}

/// PNG bytes of a display image, grey or RGB, with `text` as tEXt chunks (keyword, value).
pub fn png_bytes(image: &DisplayImage, grey: bool, text: &[(String, String)]) -> Result<Vec<u8>> {
    let mut out = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut out, image.width, image.height);
        encoder.set_color(if grey { png::ColorType::Grayscale } else { png::ColorType::Rgb });
        encoder.set_depth(png::BitDepth::Eight);
        if !grey {
            encoder.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
        }
        for (key, value) in text {
            encoder.add_itxt_chunk(key.clone(), value.clone()).context("PNG text chunk")?;
        }
        let mut writer = encoder.write_header().context("PNG header")?;
        let pixels: Vec<u8> = if grey {
            image.rgba.chunks_exact(4).map(|p| p[0]).collect()
        } else {
            image.rgba.chunks_exact(4).flat_map(|p| [p[0], p[1], p[2]]).collect()
        };
        writer.write_image_data(&pixels).context("PNG encoding failed")?;
    }
    Ok(out)
}

/// Reads the text chunks of a PNG file (tEXt, zTXt and iTXt), keyword to value.
pub fn png_text(path: &Path) -> Result<Vec<(String, String)>> {
    let file = std::fs::File::open(path).with_context(|| format!("{}: cannot open", path.display()))?;
    let decoder = png::Decoder::new(std::io::BufReader::new(file));
    let reader = decoder.read_info().with_context(|| format!("{}: not a PNG file", path.display()))?;
    let info = reader.info();
    let mut out: Vec<(String, String)> = info.uncompressed_latin1_text.iter().map(|t| (t.keyword.clone(), t.text.clone())).collect();
    for t in &info.utf8_text {
        if let Ok(text) = t.get_text() {
            out.push((t.keyword.clone(), text));
        }
    }
    for t in &info.compressed_latin1_text {
        if let Ok(text) = t.get_text() {
            out.push((t.keyword.clone(), text));
        }
    }
    Ok(out)
}

/// EXR bytes of linear values: one `Y` channel, or `R`, `G`, `B`.
pub fn exr_bytes(image: &ViewImage) -> Result<Vec<u8>> {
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
