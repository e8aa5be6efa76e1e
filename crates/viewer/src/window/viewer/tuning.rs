//! A tuning frame on a slow adapter: while a slider moves an AO parameter and full-resolution frames are
//! over the budget, the AO renders at half resolution until the release; what the frame on screen was
//! rendered with, for whatever measures or saves it.

use ao_core::AoParams;

use super::Viewer;
use crate::files::recipe::Recipe;

impl Viewer {
    /// Whether a slider of the panel is being dragged. Its release renders the frame again at full
    /// resolution when the drag had dropped it to half.
    pub fn set_slider_drag(&mut self, dragging: bool) {
        if self.drag.slider.is_some() && !dragging && self.drag.half {
            self.dirty = true;
        }
        if !dragging || self.drag.slider.is_none() {
            self.drag.shaping_ms = None;
        }
        self.drag.slider = match (dragging, self.drag.slider) {
            (false, _) => None,
            (true, None) => Some((self.params, false)),
            (true, Some((start, _))) => Some((start, self.drag_moves_ao())),
        };
    }

    /// Whether the slider being dragged has moved an AO parameter since the drag began.
    fn drag_moves_ao(&self) -> bool {
        self.drag.slider.is_some_and(|(start, moved)| moved || start != self.params)
    }

    /// Records the time of the frame just rendered (`built`: the renderer's pipelines before it) as what a
    /// drag is judged by: a frame at the parameters' own resolution is the full frame's, or, in a drag of σ
    /// or k alone, the drag's own; one that compiled a pipeline is not what the drag costs, so the next
    /// frame of such a drag renders at full resolution again and measures it.
    pub(crate) fn note_frame_ms(&mut self, ms: f64, built: usize) {
        self.last_frame.ms = ms;
        if !self.drag.half && self.drag_shapes_only() {
            self.drag.shaping_ms = (self.renderer.pipelines_built() == built).then_some(ms);
        } else if !self.drag.half {
            self.last_frame.full_resolution_ms = ms;
        }
    }

    /// Whether the slider being dragged has moved the strength σ or the contrast k and nothing else since
    /// the drag began: its frames shape the kept estimate's sums again where they can
    /// (`ao_core::gpu::reshapes`), so they cost less than frames that estimate.
    pub(crate) fn drag_shapes_only(&self) -> bool {
        self.drag.slider.is_some_and(|(start, _)| start != self.params && start.same_but_shape(&self.params))
    }

    /// The parameters the next frame renders with: the live ones, at half resolution while a dragged slider
    /// has moved an AO parameter and the last full-resolution frame took longer than `drag_budget_ms`.
    /// A drag of σ or k alone is judged by its own frames instead: its first renders at full resolution
    /// (a reshape where one applies), and the drag drops to half only once such a frame is over the budget.
    pub fn frame_params(&self) -> AoParams {
        let over = |ms: f64| self.drag.budget_ms > 0.0 && ms > self.drag.budget_ms;
        let slow = if self.drag_shapes_only() { self.drag.shaping_ms.is_some_and(over) } else { over(self.last_frame.full_resolution_ms) };
        AoParams { half_resolution: self.params.half_resolution || (self.drag_moves_ao() && slow), ..self.params }
    }

    /// The recipe of the frame on screen: `recipe`, with the parameters that frame was rendered with where
    /// a slider's drag dropped it to half resolution (so a screenshot or a pin taken then says so).
    pub fn shown_recipe(&self) -> Recipe {
        let mut recipe = self.recipe();
        if self.drag.half {
            recipe.params = self.last_frame.params;
        }
        recipe
    }

    /// Whether the frame on screen was rendered with the live parameters as they are now (none changed
    /// since, and no drag dropped it to half resolution): what a measurement of it must wait for.
    pub fn frame_is_current(&self) -> bool {
        self.last_frame.params == self.params
    }
}
