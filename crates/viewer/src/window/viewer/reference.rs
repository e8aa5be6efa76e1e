//! The ray-traced reference of the view: tracing it in the background, whether it is still current, its
//! error split, and what the 3-D view shows of it (or of the pin).

use anyhow::{bail, Context, Result};

use crate::files::output::{self, DisplayImage};
use crate::gpu::render::FrameTargets;
use crate::window::background::ReferenceJob;
use crate::window::compare::CompareMode;

use super::{ReferenceView, Shown, Viewer};

impl Viewer {
    /// Starts tracing a reference for the current frame's pixels in a background thread (rayon spreads it
    /// across cores); the UI stays responsive and shows the progress.
    pub fn start_reference(&mut self, kind: ao_truth::Kind, spp: u32) -> Result<String> {
        let t = self.targets.as_ref().context("nothing rendered yet")?;
        let view = crate::measure::truth::gbuffer_view(&self.renderer, t, &self.camera())?;
        let mask = view.mask();
        let geometry = crate::measure::truth::TraceGeometry::of(&self.loaded.scene);
        let params = crate::measure::truth::truth_params(&self.params, kind, spp, 1, None);
        let work = ReferenceJob::spawn(geometry, view, params)?;
        let generation = self.measured.reference.as_ref().map(|r| r.generation + 1).unwrap_or(0);
        self.measured.reference = Some(ReferenceJob { kind, spp, work, recipe: self.recipe(), width: t.width, height: t.height, mask, generation });
        // Lower case but for the abbreviation ("a classic AO reference").
        let label = kind.label().to_lowercase().replace(" ao", " AO");
        let article = if label.starts_with(['a', 'e', 'i', 'o', 'u']) { "an" } else { "a" };
        Ok(format!("tracing {article} {label} reference, {spp} rays per pixel"))
    }

    /// The finished reference, if any, and whether the view has changed since it was traced.
    pub fn finished_reference(&self) -> Option<(ao_truth::Reference, bool)> {
        let job = self.measured.reference.as_ref()?;
        let reference = job.result()?;
        Some((reference, self.reference_stale(job)))
    }

    /// The live filtered AO against the finished reference: the numbers and the signed heat map. Measured
    /// once per rendered frame and reference and kept, so every place that shows the numbers (the Reference
    /// section in any view, the Error view's legend, the tests) shows the same ones.
    /// The map is lent, not copied: the panel asks for the numbers every UI frame.
    pub fn reference_error(&mut self) -> Result<Option<(crate::files::compare::Metrics, &DisplayImage)>> {
        let (Some(job), Some((reference, false))) = (self.measured.reference.as_ref(), self.finished_reference()) else { return Ok(None) };
        let key = (job.generation, self.last_frame.generation);
        // A frame dropped to half resolution by a slider's drag is not what the parameters render: the
        // numbers of the last full frame stay until the release renders one.
        if self.measured.reference_error.as_ref().map(|(k, _, _)| *k) != Some(key) && !self.drag.half {
            let t = self.targets.as_ref().context("nothing rendered yet")?;
            // Read as the frame on screen was rendered (a parameter changed since renders next frame).
            let live = crate::measure::truth::read_ao(&self.renderer, t, &self.last_frame.params, true)?;
            let a = crate::measure::truth::reference_image(&reference, job.width, job.height);
            let b = crate::files::compare::FloatImage { width: job.width, height: job.height, channels: 1, data: live };
            let metrics = crate::files::compare::compare(&a, &b, Some(&job.mask))?;
            let map = crate::files::compare::heatmap_image(&a, &b, true, 2.0)?;
            self.measured.reference_error = Some((key, metrics, map));
        }
        Ok(self.measured.reference_error.as_ref().filter(|(k, _, _)| k.0 == job.generation).map(|(_, metrics, map)| (*metrics, map)))
    }
}

impl Viewer {
    /// Where the live AO's error against the current reference comes from (`ErrorSplit`), once the
    /// depth-buffer integral is traced too. It renders the view's 128-sample estimate (into targets of its
    /// own), so it is computed once per reference and estimate setting (the filter's do not count) and kept.
    pub fn error_split(&mut self) -> Result<Option<crate::measure::truth::ErrorSplit>> {
        let (Some(job), Some((full, false))) = (self.measured.reference.as_ref(), self.finished_reference()) else { return Ok(None) };
        let Some(seen) = job.seen() else { return Ok(None) };
        // The split reads the raw estimate, never the filter's output: a filter setting changed in the Error
        // view measures the filtered AO again (`reference_error`) without rendering the 128-sample estimate.
        let estimate = crate::gpu::accumulation::estimate_inputs(&self.params);
        if let Some((generation, params, split)) = &self.measured.error_split {
            if *generation == job.generation && *params == estimate {
                return Ok(Some(*split));
            }
        }
        // The split reads the live raw estimate: only once the frame on screen was rendered with these
        // parameters at their own resolution. Until then the last split of this reference stays.
        if !self.frame_is_current() {
            return Ok(self.measured.error_split.as_ref().filter(|(generation, _, _)| *generation == job.generation).map(|(_, _, split)| *split));
        }
        let (generation, mask) = (job.generation, job.mask.clone());
        let t = self.targets.as_ref().context("nothing rendered yet")?;
        let raw = crate::measure::truth::read_raw(&mut self.renderer, t, &self.params)?;
        let scratch = FrameTargets::new(&self.renderer.ctx.device, t.width, t.height, self.params.guard_band_px);
        let camera = self.camera();
        let converged = crate::measure::truth::converged(&mut self.renderer, &self.loaded.gpu, &camera, &self.params, &scratch)?;
        let split = crate::measure::truth::ErrorSplit::measure(&raw, &converged, &seen, &full, &mask);
        self.measured.error_split = Some((generation, estimate, split));
        Ok(Some(split))
    }
}

impl Viewer {
    /// Whether the reference is finished and still holds for the live view (without copying it).
    fn reference_current(&self) -> bool {
        self.measured.reference.as_ref().is_some_and(|job| job.finished() && !self.reference_stale(job))
    }

    /// Whether the live view changed since `job` was traced in a way the reference depends on.
    fn reference_stale(&self, job: &ReferenceJob) -> bool {
        !self.reference_changes(job).is_empty()
    }

    /// What changed since `job` was traced that the reference depends on, in words ("the camera",
    /// "radius r (m) 0.7 → 1.05"); empty while it holds.
    pub fn reference_changes(&self, job: &ReferenceJob) -> Vec<String> {
        let live = self.recipe();
        let mut changes = Vec::new();
        if live.scene != job.recipe.scene {
            changes.push("the scene".to_string());
        }
        if live.camera != job.recipe.camera {
            changes.push("the camera".to_string());
        }
        if (live.width, live.height) != (job.width, job.height) {
            changes.push(format!("the size {}x{} → {}x{}", job.width, job.height, live.width, live.height));
        }
        for &field in crate::measure::truth::reference_fields(job.kind) {
            let (was, now) = (job.recipe.params.get(field), live.params.get(field));
            if was != now {
                changes.push(format!("{} {was} → {now}", field.label()));
            }
        }
        changes
    }

    /// What the 3-D view shows: the reference or its error when chosen in the Reference section and the
    /// reference is current for this view (a stale one is never shown: the View menu's view is), else the
    /// pin against the live view when a compare mode is on, else the live view.
    pub fn shown(&self) -> Shown {
        if self.measured.reference_view != ReferenceView::Off && self.reference_current() {
            return if self.measured.reference_view == ReferenceView::Error { Shown::ReferenceError } else { Shown::Reference };
        }
        if self.measured.pin.is_none() {
            return Shown::Live;
        }
        match (self.measured.compare_mode, self.pin_mismatch()) {
            (CompareMode::Off, _) => Shown::Live,
            (CompareMode::Wipe | CompareMode::Flick | CompareMode::Difference { .. }, Some(_)) => Shown::Compare(CompareMode::SideBySide),
            (mode, _) => Shown::Compare(mode),
        }
    }

    /// The image the 3-D view shows (`shown`), at render resolution without the UI drawn over it; whether
    /// it is grey; and what it is, when it is not the live render.
    pub fn shown_image(&mut self) -> Result<(DisplayImage, bool, Option<String>)> {
        let t = self.targets.as_ref().context("nothing rendered yet")?;
        let live = crate::gpu::readback::read_display(&self.renderer, t)?;
        let live_grey = output::is_grey(&self.view);
        match self.shown() {
            Shown::Live => Ok((live, live_grey, None)),
            Shown::Reference => {
                let job = self.measured.reference.as_ref().context("no reference")?;
                let reference = job.result().context("the reference is not finished")?;
                let what = format!("the ray-traced {} reference, {} rays per pixel", job.kind.label().to_lowercase(), reference.spp);
                Ok((DisplayImage::grey(job.width, job.height, &reference.values), true, Some(what)))
            }
            Shown::ReferenceError => {
                let map = self.reference_error()?.context("the reference is not current")?.1.clone();
                Ok((map, false, Some("live filtered AO minus the reference (orange: lighter, blue: darker; full colour at ±0.5)".into())))
            }
            Shown::Compare(mode) => {
                let pin = self.measured.pin.as_ref().context("nothing is pinned")?;
                let grey = pin.grey && live_grey;
                let a = &pin.image;
                match mode {
                    CompareMode::Wipe => {
                        let split = (self.compare.wipe_at * live.width as f32).round() as usize;
                        let mut rgba = live.rgba.clone();
                        for (row, pinned) in rgba.chunks_exact_mut(4 * live.width as usize).zip(a.rgba.chunks_exact(4 * a.width as usize)) {
                            let n = 4 * split.min(row.len() / 4).min(pinned.len() / 4);
                            row[..n].copy_from_slice(&pinned[..n]);
                        }
                        Ok((
                            DisplayImage { rgba, ..live },
                            grey,
                            Some(format!("pin A left of {:.2} of the width, the live view right of it", self.compare.wipe_at)),
                        ))
                    }
                    CompareMode::Flick if self.compare.flick_pin => Ok((a.clone(), pin.grey, Some("pin A".into()))),
                    CompareMode::Difference { signed, gain } => {
                        let heat = self.compare_with_pin()?.and_then(|c| c.heat.clone()).context("no difference to show")?;
                        Ok((heat, false, Some(format!("live minus pin A, {}, gain {gain}", if signed { "signed" } else { "absolute" }))))
                    }
                    CompareMode::SideBySide => Ok((side_by_side(a, &live), grey, Some("pin A (left) and the live view (right), each at half size".into()))),
                    CompareMode::Flick | CompareMode::Off => Ok((live, live_grey, None)),
                }
            }
        }
    }
}

/// `a` and `b` at half size side by side, centred vertically on the window's dark grey, as the 3-D view
/// draws them (each 2x2 block averaged).
fn side_by_side(a: &DisplayImage, b: &DisplayImage) -> DisplayImage {
    let (w, h) = (b.width, b.height);
    let mut rgba: Vec<u8> = [26u8, 26, 26, 255].repeat((w * h) as usize);
    let (hw, hh) = (w / 2, h / 2);
    for (image, x0) in [(a, 0), (b, hw)] {
        for y in 0..hh.min(image.height / 2) {
            for x in 0..hw.min(image.width / 2) {
                let at = |dx: u32, dy: u32, c: usize| u32::from(image.rgba[(((2 * y + dy) * image.width + 2 * x + dx) * 4) as usize + c]);
                let out = (((y + h / 4) * w + x0 + x) * 4) as usize;
                for c in 0..4 {
                    rgba[out + c] = ((at(0, 0, c) + at(1, 0, c) + at(0, 1, c) + at(1, 1, c) + 2) / 4) as u8;
                }
            }
        }
    }
    DisplayImage { width: w, height: h, rgba }
}

impl Viewer {
    /// Shows `view` (the View menu's left view) and leaves the reference display, so the view chosen is
    /// the view shown.
    pub fn show_view(&mut self, view: crate::model::view::View) {
        self.view.left = view;
        self.measured.reference_view = ReferenceView::Off;
        self.dirty = true;
    }

    /// The live view, the reference, its error, in turn; the reference's two only while it holds for
    /// this view.
    pub fn cycle_reference(&mut self) -> Result<String> {
        if !self.reference_current() {
            self.measured.reference_view = ReferenceView::Off;
            bail!("no reference holds for this view: trace one (T, or the Reference section)");
        }
        self.measured.reference_view = match self.measured.reference_view {
            ReferenceView::Off => ReferenceView::Reference,
            ReferenceView::Reference => ReferenceView::Error,
            ReferenceView::Error => ReferenceView::Off,
        };
        Ok(match self.measured.reference_view {
            ReferenceView::Off => "showing the live view",
            ReferenceView::Reference => "showing the reference",
            ReferenceView::Error => "showing live minus the reference",
        }
        .into())
    }
}
