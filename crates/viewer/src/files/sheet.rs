//! Contact sheets: several renders of the same view side by side, each with a caption strip below it
//! (text set in the Hack font that the UI uses too, rasterised with ab_glyph).

use ab_glyph::{Font, FontRef, PxScale, ScaleFont};
use anyhow::{anyhow, Result};

use crate::files::output::DisplayImage;

const CAPTION_PX: f32 = 14.0;

/// Draws `text` in white on dark grey into an RGB strip `width` wide.
fn caption(width: u32, lines: &[String]) -> Result<(u32, Vec<u8>)> {
    let font = FontRef::try_from_slice(epaint_default_fonts::HACK_REGULAR).map_err(|e| anyhow!("caption font: {e}"))?;
    let scaled = font.as_scaled(PxScale::from(CAPTION_PX));
    let line_h = (scaled.height() + scaled.line_gap()).ceil() as u32;
    let height = line_h * lines.len() as u32 + 6;
    let mut strip = vec![32u8; (width * height * 3) as usize];
    for (row, line) in lines.iter().enumerate() {
        let mut x = 4.0f32;
        let baseline = 3.0 + row as f32 * line_h as f32 + scaled.ascent();
        for ch in line.chars() {
            let id = font.glyph_id(ch);
            let glyph = id.with_scale_and_position(PxScale::from(CAPTION_PX), ab_glyph::point(x, baseline));
            x += scaled.h_advance(id);
            if let Some(outline) = font.outline_glyph(glyph) {
                let b = outline.px_bounds();
                outline.draw(|gx, gy, coverage| {
                    let (px, py) = (b.min.x as i64 + i64::from(gx), b.min.y as i64 + i64::from(gy));
                    if px >= 0 && py >= 0 && (px as u32) < width && (py as u32) < height {
                        let i = ((py as u32 * width + px as u32) * 3) as usize;
                        let v = (32.0 + coverage * (235.0 - 32.0)) as u8;
                        for c in 0..3 {
                            strip[i + c] = strip[i + c].max(v);
                        }
                    }
                });
            }
        }
    }
    Ok((height, strip))
}

/// Lays `tiles` out in a grid (as square as it gets) with their captions; all tiles have one size.
pub fn compose(tiles: &[(DisplayImage, Vec<String>)]) -> Result<DisplayImage> {
    let first = tiles.first().ok_or_else(|| anyhow!("a contact sheet needs at least one tile"))?;
    let (tw, th) = (first.0.width, first.0.height);
    let lines = tiles.iter().map(|t| t.1.len()).max().unwrap_or(1);
    let (cap_h, _) = caption(tw, &vec![String::new(); lines])?;
    let cols = (tiles.len() as f64).sqrt().ceil() as u32;
    let rows = (tiles.len() as u32).div_ceil(cols);
    let (cell_w, cell_h) = (tw, th + cap_h);
    let (w, h) = (cols * cell_w, rows * cell_h);
    let mut out: Vec<u8> = std::iter::repeat_n([32u8, 32, 32, 255], (w * h) as usize).flatten().collect();
    for (k, (image, text)) in tiles.iter().enumerate() {
        let (cx, cy) = ((k as u32 % cols) * cell_w, (k as u32 / cols) * cell_h);
        for y in 0..th {
            for x in 0..tw {
                let src = ((y * tw + x) * 4) as usize;
                let dst = (((cy + y) * w + cx + x) * 4) as usize;
                out[dst..dst + 3].copy_from_slice(&image.rgba[src..src + 3]);
            }
        }
        let mut padded = text.clone();
        padded.resize(lines, String::new());
        let (_, strip) = caption(tw, &padded)?;
        for y in 0..cap_h {
            for x in 0..tw {
                let src = ((y * tw + x) * 3) as usize;
                let dst = (((cy + th + y) * w + cx + x) * 4) as usize;
                out[dst..dst + 3].copy_from_slice(&strip[src..src + 3]);
            }
        }
    }
    Ok(DisplayImage { width: w, height: h, rgba: out })
}
