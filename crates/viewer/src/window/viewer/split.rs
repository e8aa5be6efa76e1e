//! The split view with another method right of the divider: that method's frame rendered first on the
//! same G-buffer, its columns kept aside, and copied over the live method's frame.

use anyhow::{Context, Result};
use ao_core::AoParams;

use crate::gpu::render::Present;
use crate::model::camera::Camera;

use super::Viewer;

impl Viewer {
    /// Renders the frame with `method` (and the live parameters otherwise) and keeps its display image in a
    /// texture of its own; returns it and the first column right of the divider at `at`.
    pub(super) fn render_right_method(&mut self, camera: &Camera, method: ao_core::Method, at: f32) -> Result<(wgpu::Texture, u32)> {
        let targets = self.targets.as_ref().context("no targets")?;
        // The right of the divider does not accumulate: one history serves the live method, and a second
        // method through it would start it again every frame.
        let params = AoParams { method, temporal: ao_core::Temporal::Off, ..self.frame_params() };
        let times = self.renderer.render(&self.loaded.gpu, camera, &params, &self.view, targets, Present::Display)?;
        self.last_frame.right_ao_ms = Some((method, crate::measure::sweep::ao_ms(&times)));
        let (w, h) = (targets.width, targets.height);
        // Kept between frames; made again when the view's size changes.
        let scratch = match self.compare.split_scratch.as_ref().filter(|t| (t.width(), t.height()) == (w, h)) {
            Some(t) => t.clone(),
            None => {
                let t = self.renderer.ctx.device.create_texture(&wgpu::TextureDescriptor {
                    label: Some("right_method_display"),
                    size: wgpu::Extent3d { width: w, height: h, depth_or_array_layers: 1 },
                    mip_level_count: 1,
                    sample_count: 1,
                    dimension: wgpu::TextureDimension::D2,
                    format: crate::gpu::targets::DISPLAY_FORMAT,
                    usage: wgpu::TextureUsages::COPY_DST | wgpu::TextureUsages::COPY_SRC,
                    view_formats: &[],
                });
                self.compare.split_scratch = Some(t.clone());
                t
            }
        };
        // Only the columns right of the divider are shown from it.
        let x0 = ((at.clamp(0.0, 1.0) * w as f32).ceil() as u32).min(w);
        crate::gpu::targets::copy_columns(&self.renderer.ctx, &targets.display, &scratch, x0, w, h);
        Ok((scratch, x0))
    }
}
