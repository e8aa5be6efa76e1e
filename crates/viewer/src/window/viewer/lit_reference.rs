//! The lit reference in the window (`measure::lit`): the environment's light on the view's materials with
//! true visibility within r, traced in the background for the view's own pixels, and the live method's lit
//! frame against it, split into what the shading's approximations cost and what a perfect scalar AO would
//! leave; measured once per parameters and kept.

use anyhow::{Context, Result};

use crate::gpu::render::{FrameTargets, Present, View, ViewSpec};
use crate::measure::lit::{self, LitSplit};
use crate::window::background::{lock, Background, LitProgress, LitReferenceJob};

use super::Viewer;

impl Viewer {
    /// Starts tracing the lit reference of the current view with `spp` rays per pixel for each lobe (and as
    /// many for the classic AO of the split's model term). The view is rendered lit into targets of its own
    /// first, so that the G-buffer holds every material input whatever view is shown.
    pub fn start_lit_reference(&mut self, spp: u32) -> Result<String> {
        let (width, height) = {
            let t = self.targets.as_ref().context("nothing rendered yet")?;
            (t.width, t.height)
        };
        let targets = FrameTargets::new(&self.renderer.ctx.device, width, height, self.params.guard_band_px);
        let camera = self.camera();
        self.renderer.render(&self.loaded.gpu, &camera, &self.params, &ViewSpec::single(View::Lit), &targets, Present::Linear)?;
        let (samples, pixels) = lit::lit_pixels(&self.renderer, &targets, &camera, &self.loaded.gpu)?;
        let geometry = crate::measure::truth::TraceGeometry::of(&self.loaded.scene);
        let environment = self.renderer.environment().clone();
        let radius = self.params.radius;
        let truth = crate::measure::truth::truth_params(&self.params, ao_truth::Kind::Ao, spp, 1, None);
        let traced = pixels.clone();
        let work = Background::spawn("ao-lit-reference", "tracing the lit frame", move |progress: &LitProgress, _stop| {
            let tracer = geometry.tracer();
            let reference = lit::trace_lit(&tracer, &samples, &traced, &environment, radius, spp, 1);
            let ao = ao_truth::integrate(&tracer, &samples, &truth, |_, _| {});
            *lock(&progress.result) = Some((reference, ao.values));
            Ok(())
        })?;
        self.measured.lit_reference = Some(LitReferenceJob { spp, work, pixels, recipe: self.recipe(), split: None });
        Ok(format!("tracing the lit frame, {spp} rays per pixel for each lobe"))
    }

    /// What changed since the lit reference was traced that it depends on, in words; empty while it
    /// holds (the scene, the camera, the size, the radius, the environment: the AO's other settings and
    /// the shading's change the lit frame measured against it, not the reference).
    pub fn lit_reference_changes(&self) -> Vec<String> {
        let Some(job) = &self.measured.lit_reference else { return Vec::new() };
        let (was, now) = (&job.recipe, self.recipe());
        let mut changes = Vec::new();
        for (what, changed) in [
            ("the scene", was.scene != now.scene),
            ("the camera", was.camera != now.camera),
            ("the size", (was.width, was.height) != (now.width, now.height)),
            ("the radius", was.params.radius != now.params.radius),
            ("the environment", was.environment != now.environment),
        ] {
            if changed {
                changes.push(what.to_string());
            }
        }
        changes
    }

    /// The live method's lit frame against the finished lit reference, with the split; `None` while it is
    /// being traced or when it no longer holds for the view.
    pub fn lit_split(&mut self) -> Result<Option<LitSplit>> {
        if !self.lit_reference_changes().is_empty() {
            return Ok(None);
        }
        let Some(mut job) = self.measured.lit_reference.take() else { return Ok(None) };
        let result = self.measure_lit(&mut job);
        self.measured.lit_reference = Some(job);
        result
    }

    fn measure_lit(&mut self, job: &mut LitReferenceJob) -> Result<Option<LitSplit>> {
        if let Some((params, split)) = &job.split {
            if *params == self.params {
                return Ok(Some(split.clone()));
            }
        }
        let Some((reference, ao)) = lock(&job.work.progress().result).clone() else { return Ok(None) };
        let targets = FrameTargets::new(&self.renderer.ctx.device, job.recipe.width, job.recipe.height, self.params.guard_band_px);
        let camera = self.camera();
        let shot = lit::Shot { scene: &self.loaded.gpu, camera: &camera, targets: &targets };
        let split = lit::measure(&mut self.renderer, shot, &self.params, (&job.pixels, &reference), &ao, &[self.params.method])?;
        job.split = Some((self.params, split.clone()));
        Ok(Some(split))
    }
}
