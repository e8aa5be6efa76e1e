//! Fit to reference: under a time budget for the AO passes, the settings (samples, filter width, σ, k,
//! radius; σ only for Alchemy, the one method with a strength) of the starting parameters' method whose
//! filtered AO is closest (RMSE over pixels with geometry) to a ray-traced reference of the
//! view. The reference is traced once, with the starting parameters, and then held fixed: the fit tunes the
//! estimator to match that image. Samples and filter width are tried on a grid and kept when their median
//! time fits the budget; σ, k and r are then tuned for each by a coordinate search in log space, except
//! those the reference itself was traced with (`truth::reference_fields`: r for classic AO; r, σ, β, ε and
//! k for the obscurance integral). Tuning those would change the question instead of the answer: the
//! reference would no longer hold for the fitted settings and its RMSE could not be checked.

use anyhow::Result;
use ao_core::{AoParams, Field};

use crate::files::compare::{compare_without_flip, FloatImage};
use crate::gpu::render::{FrameTargets, GpuScene, Present, Renderer, View, ViewSpec};
use crate::measure::truth as t;

/// Renders candidate settings and scores them against a fixed reference.
pub struct Fitter<'a> {
    pub renderer: &'a mut Renderer,
    pub scene: &'a GpuScene,
    pub camera: &'a crate::model::camera::Camera,
    pub targets: &'a FrameTargets,
    pub reference: &'a FloatImage,
    pub mask: &'a [bool],
    /// The fields the reference depends on (`truth::reference_fields` of its kind): never tuned.
    pub held: &'static [Field],
    pub renders: usize,
}

/// The (samples, filter width) grid the fit tries.
pub fn grid() -> Vec<(u32, u32)> {
    [4u32, 8, 12, 16, 24, 32].into_iter().flat_map(|s| [1u32, 5, 7, 9, 13].map(|f| (s, f))).collect()
}

/// Settings measured against the reference: the parameters, their RMSE and their median AO time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fitted {
    pub params: AoParams,
    pub rmse: f64,
    pub ms: f64,
}

/// The best of a fit so far.
pub type Best = Option<Fitted>;

impl Fitter<'_> {
    /// Tries one grid point: measured against the budget, tuned when it fits; keeps it in `best` if closer.
    /// Returns its AO time and the point tuned, or `None` where it does not fit the budget.
    pub fn try_point(&mut self, base: &AoParams, (samples, filter_width): (u32, u32), budget_ms: f64, best: &mut Best) -> Result<(f64, Option<Fitted>)> {
        let p = AoParams { samples, filter_width, ..*base };
        let ms = self.ms(&p)?;
        if ms > budget_ms {
            return Ok((ms, None));
        }
        let (params, rmse) = self.tune(p)?;
        let fitted = Fitted { params, rmse, ms };
        if best.as_ref().is_none_or(|b| rmse < b.rmse) {
            *best = Some(fitted);
        }
        Ok((ms, Some(fitted)))
    }

    /// The whole fit, written once for the command and the window: the starting settings `base` measured
    /// (`on_start`), then each of `points` tried against `budget_ms` and tuned where it fits
    /// (`on_point(how many tried before, point, its AO ms, the point tuned or None, the best so far)`).
    /// The cheapest point goes first: where it reads no more samples and filter taps than any other and
    /// is over the budget, no point fits and the fit ends there. `stop` ends it before the next point.
    /// Returns the best found.
    pub fn fit(
        &mut self,
        base: &AoParams,
        points: &[(u32, u32)],
        budget_ms: f64,
        stop: &dyn Fn() -> bool,
        on_start: impl FnOnce(Fitted),
        mut on_point: impl FnMut(usize, (u32, u32), f64, Option<Fitted>, &Best),
    ) -> Result<Best> {
        on_start(Fitted { params: *base, rmse: self.rmse(base)?, ms: self.ms(base)? });
        let mut order: Vec<(u32, u32)> = points.to_vec();
        if let Some(cheapest) = (0..order.len()).min_by_key(|&i| order[i]) {
            order.swap(0, cheapest);
        }
        let dominates = order.first().is_some_and(|&(s, f)| order.iter().all(|&(s2, f2)| s <= s2 && f <= f2));
        let mut best: Best = None;
        for (k, &point) in order.iter().enumerate() {
            if stop() {
                break;
            }
            let (ms, result) = self.try_point(base, point, budget_ms, &mut best)?;
            on_point(k, point, ms, result, &best);
            if k == 0 && result.is_none() && dominates {
                break;
            }
        }
        Ok(best)
    }

    /// The RMSE of `params`' filtered AO against the reference. Rendered as the window renders (`reuse`):
    /// the camera never moves, so the G-buffer is kept, and a candidate that changes only σ or k shapes the
    /// last estimate's sums again instead of sampling (kept and reshaped frames equal fresh ones).
    pub fn rmse(&mut self, params: &AoParams) -> Result<f64> {
        let reuse = std::mem::replace(&mut self.renderer.reuse, true);
        let rendered = self.renderer.render(self.scene, self.camera, params, &ViewSpec::single(View::Ao), self.targets, Present::None);
        self.renderer.reuse = reuse;
        rendered?;
        self.renders += 1;
        let ao = t::read_ao(self.renderer, self.targets, params, true)?;
        let image = FloatImage { width: self.targets.width, height: self.targets.height, channels: 1, data: ao };
        Ok(compare_without_flip(self.reference, &image, Some(self.mask))?.rmse)
    }

    pub fn ms(&mut self, params: &AoParams) -> Result<f64> {
        use crate::measure::sweep::{median_ao_ms, Frames, Shot};
        median_ao_ms(&mut Shot { renderer: self.renderer, scene: self.scene, camera: self.camera }, params, self.targets, Frames::WINDOW)
    }

    /// Coordinate search from `start` in log space over σ (for the methods that have it: Alchemy), k, r and,
    /// for HBAO and GTAO, how the reads split into directions (HBAO's directions, GTAO's slices, as whole
    /// numbers no more directions than reads); σ, k and r only where the reference does not hold them.
    pub fn tune(&mut self, start: AoParams) -> Result<(AoParams, f64)> {
        let mut best = start;
        let mut best_err = self.rmse(&best)?;
        let mut step = 2.0f32;
        let first = if start.method.reads(Field::sigma) { 0 } else { 1 };
        let split = match start.method.spec().reads {
            ao_core::method::Reads::Marches { field, per_unit } => Some((field, per_unit)),
            _ => None,
        };
        let last = if split.is_some() { 4 } else { 3 };
        for _ in 0..4 {
            for field in first..last {
                for factor in [step, 1.0 / step] {
                    let mut p = best;
                    let tuned = [Field::sigma, Field::contrast, Field::radius];
                    if tuned.get(field).is_some_and(|f| self.held.contains(f)) {
                        continue;
                    }
                    match field {
                        0 => p.sigma = clamped(Field::sigma, p.sigma * factor),
                        1 => p.contrast = clamped(Field::contrast, p.contrast * factor),
                        2 => p.radius = clamped(Field::radius, p.radius * factor),
                        _ => {
                            let Some((field, per_unit)) = split else { continue };
                            let most = (p.samples / per_unit).clamp(1, field.range().map_or(1, |r| r.max as u32));
                            let n = ((p.split() as f32 * factor).round() as u32).clamp(1, most);
                            p = p.with_split(n);
                        }
                    }
                    if p == best || p.validate().is_err() {
                        continue;
                    }
                    let err = self.rmse(&p)?;
                    if err < best_err {
                        (best, best_err) = (p, err);
                    }
                }
            }
            step = step.sqrt();
        }
        Ok((best, best_err))
    }
}

/// `value` moved into the valid range of the float `field`.
fn clamped(field: Field, value: f32) -> f32 {
    field.range().map_or(value, |r| r.clamp_f32(value))
}
