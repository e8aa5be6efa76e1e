//! The pin: a frozen frame with its recipe, and the live view compared with it.

use anyhow::{Context, Result};

use crate::files::output;
use crate::window::compare::{CompareMode, Comparison, Pin};

use super::Viewer;

impl Viewer {
    /// Pixels of the last frame that show geometry.
    fn geometry_mask(&self) -> Result<Vec<bool>> {
        let t = self.targets.as_ref().context("nothing rendered yet")?;
        let depth = ao_core::gpu::read_texture_f32(&self.renderer.ctx.device, &self.renderer.ctx.queue, &t.linear_depth)?;
        let full_w = t.width + 2 * t.guard_band_px;
        let g = t.guard_band_px;
        Ok((0..t.height).flat_map(|y| (0..t.width).map(move |x| ((y + g) * full_w + x + g) as usize)).map(|i| depth[i] > 0.0 && depth[i].is_finite()).collect())
    }

    /// Freezes the current frame as the pin.
    pub fn pin_current(&mut self) -> Result<String> {
        let t = self.targets.as_ref().context("nothing rendered yet")?;
        let image = crate::gpu::readback::read_display(&self.renderer, t)?;
        let ao_ms = self.last_frame.ao_ms.filter(|(method, _)| *method == self.params.method);
        self.measured.pin = Some(Pin { image, grey: output::is_grey(&self.view), recipe: self.shown_recipe(), geometry: self.geometry_mask()?, ao_ms });
        self.compare.pin_generation += 1;
        self.measured.comparison = None;
        if self.measured.compare_mode == CompareMode::Off {
            self.measured.compare_mode = CompareMode::Wipe;
        }
        Ok("pinned the current view as A".into())
    }

    /// Whether the pin was taken at another render size (no camera or view change brings it back).
    pub fn pin_size_differs(&self) -> bool {
        let live = self.recipe();
        self.measured.pin.as_ref().is_some_and(|pin| (pin.recipe.width, pin.recipe.height) != (live.width, live.height))
    }

    /// Why the pin and the live view cannot be laid over each other, if they cannot: another camera or size.
    pub fn pin_mismatch(&self) -> Option<String> {
        let pin = self.measured.pin.as_ref()?;
        let live = self.recipe();
        if self.pin_size_differs() {
            return Some(format!(
                "the pin is {}x{}, the view {}x{}: shown side by side until the view is {}x{} again, or A is pinned again",
                pin.recipe.width, pin.recipe.height, live.width, live.height, pin.recipe.width, pin.recipe.height
            ));
        }
        let (a, b) = (&pin.recipe.camera, &live.camera);
        let scale = self.controller.scale * 1e-5;
        let close = |p: [f32; 3], q: [f32; 3]| (0..3).all(|k| (p[k] - q[k]).abs() <= scale);
        if !(close(a.eye, b.eye) && close(a.target, b.target) && (a.fov_y_deg - b.fov_y_deg).abs() < 1e-4) || pin.recipe.scene != live.scene {
            return Some("the pin was taken from another camera or scene; wipe and difference compare the same view only".into());
        }
        // The right view is remembered while the split is off; only the views shown count.
        let shown = |v: &crate::model::view::ViewSpec| (v.views().collect::<Vec<_>>(), v.split);
        if shown(&pin.recipe.view) != shown(&live.view) {
            let name = |v: &crate::model::view::ViewSpec| match v.split {
                Some(_) => format!("{} | {}", v.left.label(), v.right.label()),
                None => v.left.label().to_string(),
            };
            return Some(format!(
                "the pin shows {}, the live view {}; wipe and difference compare the same view only",
                name(&pin.recipe.view),
                name(&live.view)
            ));
        }
        None
    }

    /// The numbers for the live frame against the pin (and the heat map in difference mode), computed once
    /// per frame.
    pub fn compare_with_pin(&mut self) -> Result<Option<&Comparison>> {
        if self.measured.pin.is_none() || self.pin_mismatch().is_some() {
            self.measured.comparison = None;
            return Ok(None);
        }
        if self.measured.comparison.is_none() {
            let pin = self.measured.pin.as_ref().context("no pin")?;
            let t = self.targets.as_ref().context("nothing rendered yet")?;
            let live = crate::gpu::readback::read_display(&self.renderer, t)?;
            let grey = pin.grey && output::is_grey(&self.view);
            let a = crate::files::compare::FloatImage::from_rgba8(pin.image.width, pin.image.height, &pin.image.rgba, grey);
            let b = crate::files::compare::FloatImage::from_rgba8(live.width, live.height, &live.rgba, grey);
            let live_geometry = self.geometry_mask()?;
            let mask: Vec<bool> = pin.geometry.iter().zip(&live_geometry).map(|(p, l)| *p || *l).collect();
            let metrics = crate::files::compare::compare(&a, &b, Some(&mask))?;
            let heat = match self.measured.compare_mode {
                CompareMode::Difference { signed, gain } => Some(crate::files::compare::heatmap_image(&a, &b, signed, gain)?),
                _ => None,
            };
            let live_recipe = self.recipe();
            let differences = pin.recipe.differences(&live_recipe);
            let frames = (pin.recipe.frames, live_recipe.frames);
            self.measured.comparison = Some(Comparison { metrics, differences, frames, heat });
        }
        Ok(self.measured.comparison.as_ref())
    }
}
