//! Work the window runs on threads of its own so it stays live: the reference trace, the Measure panel's
//! sweep and the fit, all on one mechanism (`Background`), each with the progress its panel shows.

use std::sync::atomic::{AtomicBool, AtomicU32, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use anyhow::{Context, Result};

use crate::files::recipe::Recipe;
use crate::measure::fit::Fitted;
use crate::measure::lit::{LitPixel, LitReference, LitSplit};

/// One measured setting of the Measure panel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeasuredRow {
    pub setting: crate::measure::sweep::Setting,
    pub ms: f64,
    /// The filtered AO's RMSE against the reference.
    pub rmse: f64,
    /// RMSE(filtered, converged) / RMSE(raw, converged).
    pub filter_gain: f64,
}

/// Work on a thread of its own that reports its progress into `S` (the Measure panel's sweep, the fit).
/// Dropping it asks the thread to stop after the step it is taking.
pub(crate) struct Background<S> {
    shared: Arc<BackgroundShared<S>>,
    /// When the thread was started.
    started: std::time::Instant,
}

struct BackgroundShared<S> {
    progress: S,
    /// Why the work stopped early, if it did.
    error: Mutex<Option<String>>,
    finished: AtomicBool,
    cancel: AtomicBool,
}

impl<S: Default + Send + Sync + 'static> Background<S> {
    /// Runs `work(progress, stop)` on a thread named `name`; `stop()` turns true once the handle is
    /// dropped. An error is kept with `what` in front of it.
    pub(crate) fn spawn(name: &str, what: &'static str, work: impl FnOnce(&S, &dyn Fn() -> bool) -> Result<()> + Send + 'static) -> Result<Self> {
        let shared =
            Arc::new(BackgroundShared { progress: S::default(), error: Mutex::new(None), finished: AtomicBool::new(false), cancel: AtomicBool::new(false) });
        let worker = Arc::clone(&shared);
        std::thread::Builder::new()
            .name(name.into())
            .spawn(move || {
                if let Err(e) = work(&worker.progress, &|| worker.cancel.load(Ordering::Acquire)) {
                    *lock(&worker.error) = Some(format!("{what}: {e:#}"));
                }
                worker.finished.store(true, Ordering::Release);
            })
            .with_context(|| format!("cannot start the {name} thread"))?;
        Ok(Self { shared, started: std::time::Instant::now() })
    }
}

impl<S> Background<S> {
    pub(crate) fn progress(&self) -> &S {
        &self.shared.progress
    }
    pub(crate) fn done(&self) -> bool {
        self.shared.finished.load(Ordering::Acquire)
    }
    pub(crate) fn error(&self) -> Option<String> {
        lock(&self.shared.error).clone()
    }
    /// Asks the thread to stop after the step it is taking (what it reported so far stays).
    pub(crate) fn cancel(&self) {
        self.shared.cancel.store(true, Ordering::Release);
    }
    pub(crate) fn cancelled(&self) -> bool {
        self.shared.cancel.load(Ordering::Acquire)
    }
    /// Seconds the rest of `total` steps would take at the pace of the `done` taken so far; `None` before
    /// the first step, once cancelled and once finished.
    pub(crate) fn time_left_s(&self, done: usize, total: usize) -> Option<f64> {
        (done > 0 && !self.done() && !self.cancelled()).then(|| self.started.elapsed().as_secs_f64() / done as f64 * total.saturating_sub(done) as f64)
    }
}

impl<S> Drop for Background<S> {
    fn drop(&mut self) {
        self.shared.cancel.store(true, Ordering::Release);
    }
}

/// A lock that a panicked holder did not leave unusable (the data are plain rows and messages).
pub(crate) fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// The speed/accuracy sweep of the Measure panel against the finished reference, run by a thread of its
/// own with its own renderer on the same device and scene, so the window stays responsive. Dropping it
/// stops the thread after the setting it is measuring.
pub struct Measure {
    pub(crate) total: usize,
    pub(crate) work: Background<Mutex<Vec<MeasuredRow>>>,
}

impl Measure {
    pub fn total(&self) -> usize {
        self.total
    }
    /// Stops the sweep after the setting it is measuring; the settings measured so far stay.
    pub fn stop(&self) {
        self.work.cancel();
    }
    /// Whether `stop` was asked for.
    pub fn stopped(&self) -> bool {
        self.work.cancelled()
    }
    /// Seconds the rest of the sweep would take at its pace so far (`None` before the first setting,
    /// once stopped and once done).
    pub fn remaining_s(&self) -> Option<f64> {
        self.work.time_left_s(self.measured(), self.total)
    }
    /// Settings measured so far.
    pub fn measured(&self) -> usize {
        lock(self.work.progress()).len()
    }
    pub fn rows(&self) -> Vec<MeasuredRow> {
        lock(self.work.progress()).clone()
    }
    /// Why the sweep stopped early, if it did.
    pub fn error(&self) -> Option<String> {
        self.work.error()
    }
    pub fn done(&self) -> bool {
        self.work.done()
    }
}

/// What the reference's thread reports: the full scene's reference first, then the integral over what the
/// depth buffer holds (for the error split).
#[derive(Default)]
pub struct ReferenceProgress {
    /// Rays per pixel traced so far, of the full reference and of the depth-buffer one.
    done: AtomicU32,
    seen_done: AtomicU32,
    result: Mutex<Option<ao_truth::Reference>>,
    seen: Mutex<Option<ao_truth::Reference>>,
}

/// A ray-traced reference for the view, traced in the background on the same mechanism as the Measure
/// panel's sweep and the fit.
pub struct ReferenceJob {
    pub kind: ao_truth::Kind,
    pub spp: u32,
    pub(crate) work: Background<ReferenceProgress>,
    /// What the reference was traced for; the view is stale when the live recipe differs.
    pub recipe: Recipe,
    pub width: u32,
    pub height: u32,
    /// Pixels with geometry.
    pub mask: Vec<bool>,
    pub generation: u64,
}

impl ReferenceJob {
    /// Traces the view's pixels with `params` on a thread of its own: against the whole scene, then
    /// against what its depth buffer holds.
    pub(crate) fn spawn(
        geometry: crate::measure::truth::TraceGeometry,
        view: crate::measure::truth::GBufferView,
        params: ao_truth::TruthParams,
    ) -> Result<Background<ReferenceProgress>> {
        Background::spawn("ao-reference", "tracing", move |progress: &ReferenceProgress, stop| {
            let tracer = geometry.tracer();
            let reference = ao_truth::integrate(&tracer, &view.samples, &params, |d, _| progress.done.store(d, Ordering::Relaxed));
            *lock(&progress.result) = Some(reference);
            if stop() {
                return Ok(());
            }
            let seen = crate::measure::truth::trace_seen(&tracer, &view, &params, |d, _| progress.seen_done.store(d, Ordering::Relaxed));
            *lock(&progress.seen) = Some(seen);
            Ok(())
        })
    }

    /// Rays per pixel traced so far.
    pub fn rays_done(&self) -> u32 {
        self.work.progress().done.load(Ordering::Relaxed)
    }

    /// Rays per pixel of the depth-buffer integral traced so far.
    pub fn seen_rays_done(&self) -> u32 {
        self.work.progress().seen_done.load(Ordering::Relaxed)
    }

    /// The integral over what the depth buffer holds, once traced.
    pub fn seen(&self) -> Option<ao_truth::Reference> {
        lock(&self.work.progress().seen).clone()
    }

    /// Whether the reference is traced.
    pub fn finished(&self) -> bool {
        lock(&self.work.progress().result).is_some()
    }

    /// The reference, once traced.
    pub fn result(&self) -> Option<ao_truth::Reference> {
        lock(&self.work.progress().result).clone()
    }

    /// Why tracing stopped, if it failed.
    pub fn error(&self) -> Option<String> {
        self.work.error()
    }
}

/// What the fit's thread reports.
#[derive(Default)]
pub(crate) struct FitProgress {
    pub(crate) tried: AtomicUsize,
    /// The current settings: (parameters, RMSE, AO ms).
    pub(crate) start: Mutex<Option<Fitted>>,
    pub(crate) best: Mutex<crate::measure::fit::Best>,
    /// The AO time of the fastest grid point measured so far.
    pub(crate) fastest_ms: Mutex<Option<f64>>,
}

/// Fit to reference in the viewer, run by a thread of its own (like the Measure panel's sweep). Dropping it
/// stops the thread after the grid point it is trying.
pub struct FitState {
    pub budget_ms: f64,
    pub total: usize,
    pub(crate) work: Background<FitProgress>,
}

impl FitState {
    /// Grid points tried so far.
    pub fn tried(&self) -> usize {
        self.work.progress().tried.load(Ordering::Acquire)
    }
    pub fn done(&self) -> bool {
        self.work.done()
    }
    /// The current settings measured, once they are.
    pub fn start(&self) -> Option<Fitted> {
        *lock(&self.work.progress().start)
    }
    pub fn best(&self) -> crate::measure::fit::Best {
        *lock(&self.work.progress().best)
    }
    /// The AO time of the fastest grid point measured so far.
    pub fn fastest_ms(&self) -> Option<f64> {
        *lock(&self.work.progress().fastest_ms)
    }
    pub fn error(&self) -> Option<String> {
        self.work.error()
    }
    /// Stops the fit after the grid point it is trying; its best so far stays and can be applied.
    pub fn stop(&self) {
        self.work.cancel();
    }
    /// Whether `stop` was asked for.
    pub fn stopped(&self) -> bool {
        self.work.cancelled()
    }
    /// Seconds the rest of the grid would take at the pace so far (`None` before the first point).
    pub fn remaining_s(&self) -> Option<f64> {
        self.work.time_left_s(self.tried(), self.total)
    }
}

/// What the lit reference's thread hands back: the traced light and the classic AO of the same pixels.
#[derive(Default)]
pub(crate) struct LitProgress {
    pub(crate) result: Mutex<Option<(LitReference, Vec<f64>)>>,
}

/// A lit reference of the view, traced on a thread of its own.
pub struct LitReferenceJob {
    /// Rays per pixel and lobe.
    pub spp: u32,
    pub(crate) work: Background<LitProgress>,
    pub(crate) pixels: Vec<Option<LitPixel>>,
    /// What it was traced for; it no longer holds when the live recipe differs in what it depends on.
    pub recipe: Recipe,
    /// The last split measured, and for which parameters.
    pub(crate) split: Option<(ao_core::AoParams, LitSplit)>,
}

impl LitReferenceJob {
    /// Whether the tracing is done.
    pub fn finished(&self) -> bool {
        lock(&self.work.progress().result).is_some()
    }

    /// Why tracing stopped, if it failed.
    pub fn error(&self) -> Option<String> {
        self.work.error()
    }
}
