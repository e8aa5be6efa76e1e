//! Reading a rendered frame back to the CPU as the image types `files::output` writes.

use anyhow::Result;
use ao_core::gpu::read_texture_rgba;

use crate::files::output::{channels, DisplayImage, ViewImage};
use crate::gpu::render::{FrameTargets, Renderer};
use crate::model::view::View;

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
