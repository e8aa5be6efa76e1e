//! Writing a frame read back from the GPU (`gpu::readback`): PNG from the display texture (8-bit; sRGB for lit views,
//! the value itself for AO, depth and LOD views, one grey channel when the image shows only one of those),
//! with text chunks that carry the recipe; EXR from the linear pass (32-bit float: AO, depth and LOD views one
//! `Y` channel holding the value itself, depth 0 where there is no geometry; normals and lit views `R`, `G`,
//! `B`). Files are written to a temporary name in the same folder and renamed, so a failed write never leaves
//! half a file and never harms an existing one.

use std::path::Path;

use crate::model::view::{View, ViewSpec};
use anyhow::{bail, Context, Result};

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

/// A value in [0, 1] shown as one 8-bit grey level (clamped, rounded in its own precision).
pub trait GreyLevel: Copy {
    fn level(self) -> u8;
}

impl GreyLevel for f32 {
    fn level(self) -> u8 {
        (self.clamp(0.0, 1.0) * 255.0).round() as u8
    }
}

impl GreyLevel for f64 {
    fn level(self) -> u8 {
        (self.clamp(0.0, 1.0) * 255.0).round() as u8
    }
}

impl DisplayImage {
    /// One value per pixel (AO, a reference), row-major, as opaque grey.
    pub fn grey<T: GreyLevel>(width: u32, height: u32, values: &[T]) -> Self {
        let rgba = values.iter().flat_map(|v| {
            let b = v.level();
            [b, b, b, 255]
        });
        Self { width, height, rgba: rgba.collect() }
    }
}

/// Views whose display is one grey value per pixel.
pub fn is_grey(spec: &ViewSpec) -> bool {
    let grey = |v: View| v.needs().grey;
    grey(spec.left) && (spec.split.is_none() || grey(spec.right))
}

/// Channels of a view's linear image: 1 for AO (screen-space or baked), depth and LOD, 3 for the others.
pub fn channels(view: View) -> usize {
    if matches!(view, View::Ao | View::AoRaw | View::Depth | View::Lod | View::BakedAo) {
        1
    } else {
        3
    }
}

pub use crate::model::io::write_atomic;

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

/// The sky's colour in the grey views' display (`SKY_IN_GREY_VIEWS` in `shaders/shade.wgsl`), 8-bit sRGB.
pub const SKY_IN_GREY_VIEWS: [u8; 3] = [82, 97, 128];

/// The grey level of a grey view's display pixel (RGBA): its value, or white (no occlusion) where the
/// pixel is not grey (the sky's colour, the divider), as saved files and comparisons read it.
pub fn grey_level(pixel: &[u8]) -> u8 {
    if pixel[0] == pixel[1] && pixel[1] == pixel[2] {
        pixel[0]
    } else {
        255
    }
}

/// PNG bytes of a display image, grey or RGB, with `text` as tEXt chunks (keyword, value); a grey image
/// is written by `grey_level`.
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
        let pixels: Vec<u8> =
            if grey { image.rgba.chunks_exact(4).map(grey_level).collect() } else { image.rgba.chunks_exact(4).flat_map(|p| [p[0], p[1], p[2]]).collect() };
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A grey view's file keeps its grey values and writes the sky's colour (not grey) as white.
    #[test]
    fn a_grey_file_writes_the_sky_white() {
        let [r, g, b] = SKY_IN_GREY_VIEWS;
        let image = DisplayImage { width: 2, height: 1, rgba: vec![90, 90, 90, 255, r, g, b, 255] };
        let bytes = png_bytes(&image, true, &[]).unwrap();
        let decoded = image::load_from_memory(&bytes).unwrap().to_luma8();
        assert_eq!(decoded.as_raw(), &vec![90, 255]);
    }
}
