//! The background jobs that measure against the reference: the sweep of the Measure panel and the fit.

use std::sync::atomic::Ordering;
use std::sync::{Arc, Mutex};

use anyhow::{bail, Context, Result};
use ao_core::AoParams;

use crate::gpu::render::{FrameTargets, GpuScene, Renderer};
use crate::model::camera::Camera;
use crate::window::background::{lock, Background, FitProgress, FitState, Measure, MeasuredRow};

use super::Viewer;

impl Viewer {
    /// The finished reference for the current view as an image, and its geometry mask; `needed_for` ends the
    /// message when there is none.
    fn current_reference(&self, needed_for: &str) -> Result<(crate::files::compare::FloatImage, Vec<bool>)> {
        let (Some(job), Some((reference, false))) = (self.measured.reference.as_ref(), self.finished_reference()) else {
            bail!("trace a reference for this view first (Reference section); {needed_for}");
        };
        Ok((crate::measure::truth::reference_image(&reference, job.width, job.height), job.mask.clone()))
    }

    /// Starts measuring every sweep configuration against the finished, current reference.
    pub fn start_measure(&mut self) -> Result<String> {
        let (reference, mask) = self.current_reference("the sweep measures against it")?;
        let methods = if self.measure_all_methods { ao_core::Method::ALL.to_vec() } else { vec![self.params.method] };
        let mut configs: Vec<_> = methods.into_iter().flat_map(crate::measure::sweep::configurations).collect();
        // The live setting is always measured, so the plot can ring it.
        let live = crate::measure::sweep::Setting::of(&self.params, self.render_scale);
        if !configs.contains(&live) {
            configs.insert(0, live);
        }
        let total = configs.len();
        let work = MeasureWork {
            ctx: self.renderer.ctx.clone(),
            scene: Arc::clone(&self.loaded.gpu),
            camera: self.controller.camera(),
            params: self.params,
            configs,
            reference,
            mask,
        };
        // A running sweep is stopped when this one replaces it.
        self.measured.measure = Some(Measure { total, work: Background::spawn("ao-measure", "measuring", move |rows, stop| work.run(rows, stop))? });
        Ok(format!("measuring {total} settings against the reference"))
    }

    /// Applies a measured configuration to the live view.
    pub fn apply_measured(&mut self, row: usize) {
        if let Some(measured) = self.measured.measure.as_ref().and_then(|m| m.rows().get(row).copied()) {
            self.params = measured.setting.params(&self.params);
            self.render_scale = measured.setting.scale;
            self.dirty = true;
        }
    }
}

/// What the Measure panel's thread needs: the device (shared), the scene's GPU buffers (shared), and
/// copies of the view and the reference.
struct MeasureWork {
    ctx: ao_core::gpu::GpuContext,
    scene: Arc<GpuScene>,
    camera: Camera,
    params: AoParams,
    configs: Vec<crate::measure::sweep::Setting>,
    reference: crate::files::compare::FloatImage,
    mask: Vec<bool>,
}

impl MeasureWork {
    /// Each setting through `sweep::measure` (targets of its own: the live view is untouched), against the
    /// reference and the view's converged estimate.
    fn run(self, rows: &Mutex<Vec<MeasuredRow>>, stop: &dyn Fn() -> bool) -> Result<()> {
        let mut renderer = Renderer::new(self.ctx)?;
        let (w, h) = (self.reference.width, self.reference.height);
        let full = FrameTargets::new(&renderer.ctx.device, w, h, self.params.guard_band_px);
        let converged = crate::measure::truth::converged(&mut renderer, &self.scene, &self.camera, &self.params, &full)?;
        let references = [self.reference];
        let truths = crate::measure::sweep::Truths { width: w, height: h, references: &references, converged: &converged, mask: &self.mask };
        for &setting in &self.configs {
            if stop() {
                break;
            }
            let mut shot = crate::measure::sweep::Shot { renderer: &mut renderer, scene: &self.scene, camera: &self.camera };
            let m = crate::measure::sweep::measure(&mut shot, &self.params, setting, &truths, crate::measure::sweep::Frames::WINDOW)?;
            lock(rows).push(MeasuredRow { setting, ms: m.ms, rmse: m.errors[0].rmse, filter_gain: m.filter.gain });
        }
        Ok(())
    }
}

impl Viewer {
    /// Starts a fit of the current settings to the finished, current reference under `budget_ms`, on a
    /// thread of its own with its own renderer on the same device and scene.
    pub fn start_fit(&mut self, budget_ms: f64) -> Result<String> {
        let (reference, mask) = self.current_reference("the fit matches it")?;
        let held = crate::measure::truth::reference_fields(self.measured.reference.as_ref().context("no reference")?.kind);
        let (ctx, scene, camera, params) = (self.renderer.ctx.clone(), Arc::clone(&self.loaded.gpu), self.controller.camera(), self.params);
        let grid = crate::measure::fit::grid();
        let total = grid.len();
        let work = Background::spawn("ao-fit", "fitting", move |progress: &FitProgress, stop| {
            let mut renderer = Renderer::new(ctx)?;
            let targets = FrameTargets::new(&renderer.ctx.device, reference.width, reference.height, params.guard_band_px);
            let mut fitter = crate::measure::fit::Fitter {
                renderer: &mut renderer,
                scene: &scene,
                camera: &camera,
                targets: &targets,
                reference: &reference,
                mask: &mask,
                held,
                renders: 0,
            };
            fitter.fit(
                &params,
                &grid,
                budget_ms,
                stop,
                |fitted| *lock(&progress.start) = Some(fitted),
                |_, _, ms, _, best| {
                    let mut fastest = lock(&progress.fastest_ms);
                    *fastest = Some(fastest.map_or(ms, |f| f.min(ms)));
                    drop(fastest);
                    *lock(&progress.best) = *best;
                    progress.tried.fetch_add(1, Ordering::AcqRel);
                },
            )?;
            Ok(())
        })?;
        self.measured.fit = Some(FitState { budget_ms, total, work });
        Ok(format!("fitting to the reference within {budget_ms:.1} ms"))
    }

    /// Applies the fit's best parameters.
    pub fn apply_fit(&mut self) {
        if let Some(fitted) = self.measured.fit.as_ref().and_then(FitState::best) {
            self.params = fitted.params;
            self.dirty = true;
        }
    }
}
