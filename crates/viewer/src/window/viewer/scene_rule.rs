//! What a scene opened in the window keeps of the settings before it.

use ao_core::AoParams;

use super::{Measured, Viewer};

impl Viewer {
    /// Drops what was measured on the scene before: the pin and its comparison, the reference and its
    /// error split, the Measure sweep and the fit. None of it holds for another scene. Returns what was
    /// still running and is now stopped ("the reference trace, the fit"), for the notice.
    pub(super) fn forget_measurements(&mut self) -> Vec<&'static str> {
        let mut running = Vec::new();
        if self.measured.reference.as_ref().is_some_and(|r| !r.work.done()) {
            running.push("the reference trace");
        }
        if self.measured.lit_reference.as_ref().is_some_and(|r| !r.finished() && r.error().is_none()) {
            running.push("the lit reference trace");
        }
        if self.measured.measure.as_ref().is_some_and(|m| !m.done()) {
            running.push("the Measure sweep");
        }
        if self.measured.fit.as_ref().is_some_and(|f| !f.done()) {
            running.push("the fit");
        }
        self.measured = Measured::default();
        running
    }
}

impl Viewer {
    /// The rule for a scene opened in the window, however it is opened (dialog, drop, typed path, recent
    /// file, recipe): the lengths that follow the scene's size (radius, σ, ε and the LOD band distance)
    /// become the new scene's defaults, as on the command line; every other setting the user changed
    /// stays. Returns those kept where they differ from the defaults, as "label value", for the notice.
    pub(super) fn adopt_scene_params(&mut self, scene_defaults: &AoParams) -> Vec<String> {
        let params = &mut self.params;
        (params.radius, params.sigma, params.epsilon, params.lod_band_distance) =
            (scene_defaults.radius, scene_defaults.sigma, scene_defaults.epsilon, scene_defaults.lod_band_distance);
        ao_core::params::Field::ALL.iter().filter(|f| params.get(**f) != scene_defaults.get(**f)).map(|f| format!("{} {}", f.label(), params.get(*f))).collect()
    }
}

impl Viewer {
    /// Poses the scene at `t` seconds of its animation `animation` and uploads its geometry again: the
    /// accumulated history starts again (the scene it was made of moved) and what was measured of the
    /// pose before is dropped. On failure the scene stays as it was.
    pub fn pose(&mut self, animation: usize, t: f64) -> anyhow::Result<()> {
        self.loaded.scene.pose_index(animation, t)?;
        self.loaded.gpu = std::sync::Arc::new(self.loaded.gpu.reposed(&self.renderer, &self.loaded.scene));
        (self.loaded.timeline.animation, self.loaded.timeline.t) = (animation, t);
        self.forget_measurements();
        self.dirty = true;
        Ok(())
    }
}
