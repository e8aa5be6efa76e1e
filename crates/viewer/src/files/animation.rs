//! Animated previews: frames (each one or more images shown side by side) as an animated PNG, which every
//! browser and most viewers play, written with the `png` crate the screenshots already use.

use anyhow::{bail, Result};

use crate::files::output::DisplayImage;

/// Pixels of background between tiles shown side by side.
const GAP_PX: u32 = 4;

/// The tiles of one frame side by side on a dark background.
fn side_by_side(tiles: &[DisplayImage]) -> DisplayImage {
    let height = tiles.iter().map(|t| t.height).max().unwrap_or(0);
    let width = tiles.iter().map(|t| t.width).sum::<u32>() + GAP_PX * tiles.len().saturating_sub(1) as u32;
    let mut rgba = [24u8, 24, 24, 255].repeat((width * height) as usize);
    let mut left = 0;
    for t in tiles {
        for y in 0..t.height {
            let src = (y * t.width * 4) as usize;
            let dst = ((y * width + left) * 4) as usize;
            rgba[dst..dst + (t.width * 4) as usize].copy_from_slice(&t.rgba[src..src + (t.width * 4) as usize]);
        }
        left += t.width + GAP_PX;
    }
    DisplayImage { width, height, rgba }
}

/// An animated PNG of `frames` at `fps`, looping forever.
pub fn apng(frames: &[Vec<DisplayImage>], fps: f64) -> Result<Vec<u8>> {
    let images: Vec<DisplayImage> = frames.iter().map(|tiles| side_by_side(tiles)).collect();
    let Some(first) = images.first() else { bail!("an animation needs at least one frame") };
    if images.iter().any(|i| (i.width, i.height) != (first.width, first.height)) {
        bail!("the frames of an animation must all be the same size");
    }
    let mut bytes = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut bytes, first.width, first.height);
        encoder.set_color(png::ColorType::Rgba);
        encoder.set_depth(png::BitDepth::Eight);
        encoder.set_animated(images.len() as u32, 0)?;
        let delay_ms = (1000.0 / fps.max(1e-3)).round().clamp(1.0, 65_535.0) as u16;
        encoder.set_frame_delay(delay_ms, 1000)?;
        let mut writer = encoder.write_header()?;
        for image in &images {
            writer.write_image_data(&image.rgba)?;
        }
        writer.finish()?;
    }
    Ok(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_animation_holds_every_frame_side_by_side() {
        let tile = |v: u8| DisplayImage { width: 3, height: 2, rgba: [v, v, v, 255].repeat(6) };
        let frames = vec![vec![tile(10), tile(200)], vec![tile(50), tile(90)]];
        let bytes = apng(&frames, 30.0).unwrap();
        let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
        let mut reader = decoder.read_info().unwrap();
        assert_eq!(reader.info().animation_control().map(|a| a.num_frames), Some(2));
        assert_eq!((reader.info().width, reader.info().height), (3 + GAP_PX + 3, 2));
        let mut buf = vec![0; reader.output_buffer_size().unwrap()];
        reader.next_frame(&mut buf).unwrap();
        // Left tile, the gap, then the right tile.
        assert_eq!((buf[0], buf[(3 * 4) as usize], buf[((3 + GAP_PX) * 4) as usize]), (10, 24, 200));
    }
}
