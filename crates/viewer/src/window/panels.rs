//! The side panel's sections: the reference and its error, the Measure panel's sweep, the fit, the pin and
//! comparison (the AO parameters' controls are in `params_ui`).

use ao_core::Method;
use egui::Color32;

use crate::gpu::render::View;
use crate::measure::fit::Fitted;
use crate::window::background::MeasuredRow;
use crate::window::compare::CompareMode;
use crate::window::state::{Action, UiState};
use crate::window::viewer::{ReferenceView, Viewer};

/// The Reference section: trace a ray-traced reference for the view in the background, then show it or
/// the live AO's error against it.
pub(crate) fn reference_controls(ui: &mut egui::Ui, viewer: &mut Viewer, state: &mut UiState) {
    ui.heading("Reference (ray traced)");
    ui.horizontal(|ui| {
        for kind in ao_truth::Kind::ALL {
            ui.selectable_value(&mut state.reference_kind, kind, kind.label());
        }
    });
    ui.label(
        "The defaults (σ = 0.6 r, k = 1) were fitted to classic AO: at them the filtered AO is 0.05-0.20 RMSE from it on the \
         tuning scenes (docs/accuracy.md). The obscurance integral is the estimator's own quantity, for checking σ, k, β and ε.",
    );
    ui.add(egui::Slider::new(&mut state.reference_spp, 8..=2048).logarithmic(true).text("rays per pixel").update_while_editing(false));
    if ui.button("Trace reference").on_hover_text("Rays against the scene's triangles from this view's own G-buffer pixels").clicked() {
        let kind = state.reference_kind;
        let result = viewer.start_reference(kind, state.reference_spp);
        viewer.report(result);
    }
    let Some(job) = &viewer.measured.reference else { return };
    let done = job.rays_done();
    if let Some(e) = job.error() {
        ui.colored_label(Color32::from_rgb(230, 90, 70), e);
        return;
    }
    match viewer.finished_reference() {
        None => {
            ui.add(egui::ProgressBar::new(done as f32 / job.spp.max(1) as f32).text(format!("{done}/{} rays per pixel", job.spp)));
            ui.ctx().request_repaint_after(std::time::Duration::from_millis(200));
        }
        Some((reference, stale)) => {
            ui.label(format!(
                "{}: {} rays per pixel, {:.2} Mrays/s, {:.1} s",
                job.kind.label(),
                reference.spp,
                reference.rays_per_second() / 1e6,
                reference.seconds
            ));
            if stale {
                // A stale reference is not shown: the View menu's view is.
                viewer.measured.reference_view = ReferenceView::Off;
                let changes = viewer.measured.reference.as_ref().map(|job| viewer.reference_changes(job)).unwrap_or_default();
                ui.colored_label(
                    Color32::from_rgb(230, 120, 60),
                    format!("stale: {} changed since it was traced; trace again (T) to see it or its error", changes.join(", ")),
                );
            }
            let mut view = viewer.measured.reference_view;
            ui.horizontal(|ui| {
                ui.selectable_value(&mut view, ReferenceView::Off, "Live");
                ui.add_enabled_ui(!stale, |ui| {
                    ui.selectable_value(&mut view, ReferenceView::Reference, "Reference");
                    ui.selectable_value(&mut view, ReferenceView::Error, "Error (live − reference)");
                });
            });
            ui.label("R: live, reference, error in turn");
            viewer.measured.reference_view = view;
            let noise = reference.noise_rmse(Some(&job.mask));
            if let Some((m, _)) = viewer.reference_error().ok().flatten() {
                if !stale {
                    ui.monospace(format!(
                        "filtered AO against it, {} pixels:\nRMSE {:.4}  max {:.3}\nmean signed {:+.4}  SSIM {:.4}\nFLIP {:.4}",
                        m.pixels,
                        m.rmse,
                        m.max_abs,
                        m.mean_signed,
                        m.ssim,
                        m.flip.unwrap_or(f64::NAN)
                    ));
                    ui.label("Error colours: orange, live lighter than the reference; blue, darker; black, equal; full colour at ±0.5.");
                }
            }
            ui.monospace(format!("reference noise {noise:.4} (RMSE it has against its own converged value)"));
            // Folded until asked for, so a finished trace does not push the sections below down a screen.
            if !stale {
                egui::CollapsingHeader::new("Where the error comes from").id_salt("error_split_fold").show(ui, |ui| error_split(ui, viewer));
            }
        }
    }
}

/// The lit reference: trace the lit frame with true visibility in the background, then show the live
/// method's lit frame against it and what of that error the shading and the AO model account for.
pub(crate) fn lit_reference_controls(ui: &mut egui::Ui, viewer: &mut Viewer, state: &mut UiState) {
    ui.label("The lit frame: the environment's light on each pixel's material, with true visibility within r (no sun).");
    if ui.button("Trace the lit frame").on_hover_text("Diffuse and specular rays from this view's pixels, as many per pixel as above for each").clicked() {
        let result = viewer.start_lit_reference(state.reference_spp);
        viewer.report(result);
    }
    let Some(job) = &viewer.measured.lit_reference else { return };
    if let Some(e) = job.error() {
        ui.colored_label(Color32::from_rgb(230, 90, 70), e);
        return;
    }
    if !job.finished() {
        ui.horizontal(|ui| {
            ui.spinner();
            ui.label(format!("tracing the lit frame, {} rays per pixel for each lobe", job.spp));
        });
        ui.ctx().request_repaint_after(std::time::Duration::from_millis(200));
        return;
    }
    let changes = viewer.lit_reference_changes();
    if !changes.is_empty() {
        ui.colored_label(Color32::from_rgb(230, 120, 60), format!("stale: {} changed since it was traced; trace again", changes.join(", ")));
        return;
    }
    match viewer.lit_split() {
        Ok(Some(split)) => {
            egui::Grid::new("lit_split").striped(true).show(ui, |ui| {
                ui.strong("");
                ui.strong("RMSE");
                ui.strong("of the mean");
                ui.end_row();
                let method = split.methods.first().map(|(m, e)| (m.clone(), *e));
                let mut rows = Vec::new();
                if let Some((m, e)) = method {
                    rows.push((format!("lit frame ({m})"), "The live lit frame (sun off) against the traced one", e));
                }
                rows.push((
                    "shading".to_string(),
                    "The environment-only view against the traced light without visibility: the shading's own approximations",
                    split.shading,
                ));
                rows.push(("a perfect AO".to_string(), "The traced AO applied as the shading applies an AO: what no scalar AO can fix", split.model));
                for (name, hint, e) in rows {
                    ui.label(name).on_hover_text(hint);
                    ui.monospace(format!("{:.4}", e.rmse));
                    ui.monospace(format!("{:.1}%", 100.0 * e.relative));
                    ui.end_row();
                }
            });
            ui.monospace(format!("reference noise {:.4}", split.noise));
        }
        Ok(None) => {}
        Err(e) => {
            ui.colored_label(Color32::from_rgb(230, 90, 70), format!("lit reference: {e:#}"));
        }
    }
}

/// Where the error comes from: variance, the estimator's sampling, hidden geometry, with the noise.
fn error_split(ui: &mut egui::Ui, viewer: &mut Viewer) {
    let Some(job) = &viewer.measured.reference else { return };
    if job.seen().is_none() {
        let done = job.seen_rays_done();
        ui.add(egui::ProgressBar::new(done as f32 / job.spp.max(1) as f32).text(format!("depth-buffer integral for the split: {done}/{}", job.spp)));
        ui.ctx().request_repaint_after(std::time::Duration::from_millis(200));
        return;
    }
    match viewer.error_split() {
        Ok(Some(split)) => {
            // Only the sampling term is measured against a traced integral (the depth-buffer one), so only it
            // can sit inside a reference's noise: the variance term involves no reference, and the hidden
            // term is a difference along the same rays, whose noise mostly cancels.
            let sampling_note = if split.sampling.rmse <= split.seen_noise { "  (inside the noise)" } else { "" };
            ui.label("The raw estimate's error, term by term:");
            // One short hint per row, on its name, so a hint never covers the numbers.
            egui::Grid::new("error_split").striped(true).show(ui, |ui| {
                ui.strong("");
                ui.strong("RMSE");
                ui.strong("mean signed");
                ui.end_row();
                let rows = [
                    ("variance", "This sample count against the converged estimate (128 samples; HBAO and GTAO 16 directions of 32 steps)", split.variance, ""),
                    (
                        "estimator sampling",
                        "The converged estimate against the hemisphere integral over the surfaces the depth buffer holds (the screen-space disk is not the hemisphere)",
                        split.sampling,
                        sampling_note,
                    ),
                    ("hidden geometry", "That integral against the full scene's: surfaces the camera cannot see", split.hidden, ""),
                ];
                for (name, hint, term, note) in rows {
                    ui.label(name).on_hover_text(hint);
                    ui.monospace(format!("{:.4}{note}", term.rmse));
                    ui.monospace(format!("{:+.4}", term.mean_signed));
                    ui.end_row();
                }
            });
        }
        Ok(None) => {}
        Err(e) => {
            ui.colored_label(Color32::from_rgb(230, 90, 70), format!("error split: {e:#}"));
        }
    }
}

/// The Measure panel: the sweep against the reference (run by its own thread), drawn as AO time against
/// RMSE with the Pareto front as the settings come in; the live setting is ringed; clicking a point
/// applies it.
pub(crate) fn measure_controls(ui: &mut egui::Ui, viewer: &mut Viewer) {
    ui.heading("Measure");
    let ready = matches!(viewer.finished_reference(), Some((_, false)));
    let running = viewer.measured.measure.as_ref().is_some_and(|m| !m.done());
    ui.add_enabled_ui(!running, |ui| {
        ui.checkbox(&mut viewer.measure_all_methods, format!("every method ({})", Method::ALL.map(Method::label).join(", "))).on_hover_ui(|ui| {
            let all: usize = Method::ALL.into_iter().map(|m| crate::measure::sweep::configurations(m).len()).sum();
            ui.label(format!("Each method over its own settings, {all} in all; off, the live method's only"));
        });
    });
    if ui
        .add_enabled(ready && !running, egui::Button::new("Measure speed against accuracy"))
        .on_hover_text(format!(
            "The sweep's settings, and the live one, against the reference; needs a current reference. Each time is the median of {} frames after {} warm-up frames of the AO passes alone, on a renderer of its own (the overlay shows the live view's last frame).",
            crate::measure::sweep::TIMED_FRAMES,
            crate::measure::sweep::WARM_UP_FRAMES
        ))
        .clicked()
    {
        let result = viewer.start_measure();
        viewer.report(result);
    }
    if !ready && viewer.measured.measure.is_none() {
        ui.label("Trace a reference for this view first.");
    }
    let Some(m) = &viewer.measured.measure else { return };
    let n = m.measured();
    if !m.done() {
        ui.add(egui::ProgressBar::new(n as f32 / m.total() as f32).text(format!("{n}/{} settings{}", m.total(), time_left(m.remaining_s()))));
        if m.stopped() {
            ui.label("stopping after this setting");
        } else if ui.button("Stop measuring").on_hover_text("Stop after the setting being measured; the settings measured so far stay").clicked() {
            m.stop();
        }
        ui.ctx().request_repaint_after(std::time::Duration::from_millis(250));
    } else if m.stopped() && n < m.total() {
        ui.label(format!("stopped after {n} of {} settings", m.total()));
    }
    if let Some(e) = m.error() {
        ui.colored_label(Color32::from_rgb(230, 90, 70), e);
    }
    let rows = m.rows();
    if rows.is_empty() {
        return;
    }
    trade_plot(ui, viewer, &rows);
    if several_methods(&rows) {
        let colours: Vec<String> = Method::ALL.iter().map(|m| format!("{} {}", m.label(), m.spec().colour_name)).collect();
        ui.label(format!("Colours: {}. Yellow: the Pareto front over every method. Ringed: the live setting.", colours.join(", ")));
    } else {
        ui.label(
            "Blue: full resolution; green: AO at half resolution; orange: the whole frame at half scale. Yellow: the Pareto front. Ringed: the live setting.",
        );
    }
    if let Some(live) = rows.iter().find(|r| r.setting.is(&viewer.params, viewer.render_scale)) {
        ui.label(format!("Live setting: RMSE {:.4}, filter gain {}", live.rmse, live.setting.gain_text(live.filter_gain)))
            .on_hover_text("Filter gain: the filtered AO's RMSE against this view's converged estimate over the raw AO's (below 1: the filter helps)");
    }
}

/// ", about N s left" (minutes from 90 s) for a progress bar, or nothing before the pace is known.
fn time_left(seconds: Option<f64>) -> String {
    match seconds {
        Some(s) if s >= 90.0 => format!(", about {:.0} min left", s / 60.0),
        Some(s) => format!(", about {s:.0} s left"),
        None => String::new(),
    }
}

/// Whether the measured rows hold more than one method.
fn several_methods(rows: &[MeasuredRow]) -> bool {
    rows.iter().any(|r| r.setting.method != rows[0].setting.method)
}

/// Time against RMSE for the measured rows, with the Pareto front and the live setting ringed; hovering a
/// point shows its setting, clicking it applies it.
fn trade_plot(ui: &mut egui::Ui, viewer: &mut Viewer, rows: &[MeasuredRow]) {
    let (rect, response) = ui.allocate_exact_size(egui::vec2(ui.available_width().min(340.0), 220.0), egui::Sense::click());
    let painter = ui.painter_at(rect);
    painter.rect_filled(rect, 2.0, Color32::from_gray(24));
    // The axes cover the data (with a little room), not zero to the maximum.
    let span = |values: &mut dyn Iterator<Item = f64>| {
        let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
        let pad = ((hi - lo) * 0.06).max(hi.abs() * 0.02).max(1e-6);
        ((lo - pad).max(0.0), hi + pad)
    };
    let (x0, x1) = span(&mut rows.iter().map(|r| r.ms));
    let (y0, y1) = span(&mut rows.iter().map(|r| r.rmse));
    let plot = egui::Rect::from_min_max(rect.min + egui::vec2(44.0, 18.0), rect.max - egui::vec2(10.0, 30.0));
    let to_screen = |ms: f64, err: f64| {
        egui::pos2(plot.left() + ((ms - x0) / (x1 - x0)) as f32 * plot.width(), plot.bottom() - ((err - y0) / (y1 - y0)) as f32 * plot.height())
    };
    let axis = egui::Stroke::new(1.0, Color32::GRAY);
    painter.line_segment([plot.left_bottom(), plot.right_bottom()], axis);
    painter.line_segment([plot.left_bottom(), plot.left_top()], axis);
    let small = egui::FontId::proportional(10.0);
    for t in nice_ticks(x0, x1, 5) {
        let x = to_screen(t, y0).x;
        painter.line_segment([egui::pos2(x, plot.bottom()), egui::pos2(x, plot.bottom() + 4.0)], axis);
        painter.text(egui::pos2(x, plot.bottom() + 5.0), egui::Align2::CENTER_TOP, tick_label(t), small.clone(), Color32::GRAY);
    }
    for t in nice_ticks(y0, y1, 5) {
        let y = to_screen(x0, t).y;
        painter.line_segment([egui::pos2(plot.left() - 4.0, y), egui::pos2(plot.left(), y)], axis);
        painter.text(egui::pos2(plot.left() - 6.0, y), egui::Align2::RIGHT_CENTER, tick_label(t), small.clone(), Color32::GRAY);
    }
    painter.text(rect.center_bottom() + egui::vec2(0.0, -2.0), egui::Align2::CENTER_BOTTOM, "AO passes, ms", small.clone(), Color32::GRAY);
    painter.text(rect.left_top() + egui::vec2(4.0, 2.0), egui::Align2::LEFT_TOP, "RMSE against the reference", small, Color32::GRAY);
    let mut front: Vec<(f64, f64)> =
        rows.iter().filter(|r| !rows.iter().any(|o| (o.ms <= r.ms && o.rmse < r.rmse) || (o.ms < r.ms && o.rmse <= r.rmse))).map(|r| (r.ms, r.rmse)).collect();
    front.sort_by(|a, b| a.0.total_cmp(&b.0));
    painter.add(egui::Shape::line(front.iter().map(|(x, y)| to_screen(*x, *y)).collect(), egui::Stroke::new(1.5, Color32::from_rgb(255, 200, 40))));

    let mut nearest: Option<(usize, f32)> = None;
    let pointer = response.hover_pos();
    let by_method = several_methods(rows);
    for (i, r) in rows.iter().enumerate() {
        let p = to_screen(r.ms, r.rmse);
        let colour = if by_method {
            let c = crate::measure::sweep::method_colour(r.setting.method);
            Color32::from_rgb(c.0, c.1, c.2)
        } else if r.setting.half {
            Color32::from_rgb(90, 200, 110)
        } else if r.setting.scale < 1.0 {
            Color32::from_rgb(240, 140, 60)
        } else {
            Color32::from_rgb(90, 150, 240)
        };
        painter.circle_filled(p, 2.5, colour);
        if r.setting.is(&viewer.params, viewer.render_scale) {
            painter.circle_stroke(p, 6.0, egui::Stroke::new(2.0, Color32::WHITE));
            painter.text(p + egui::vec2(8.0, -8.0), egui::Align2::LEFT_BOTTOM, "live", egui::FontId::proportional(11.0), Color32::WHITE);
        }
        if let Some(ptr) = pointer {
            let d = p.distance(ptr);
            if d < 8.0 && nearest.is_none_or(|(_, best)| d < best) {
                nearest = Some((i, d));
            }
        }
    }
    if let Some((i, _)) = nearest {
        let r = rows[i];
        let s = r.setting;
        response.clone().on_hover_text(format!(
            "{} · resolution {} · {} samples{} · filter {} · LOD {}\n{:.1} ms · RMSE {:.4} · filter gain {}\nclick to apply",
            s.method.title(),
            s.resolution_text(),
            s.samples,
            if s.split > 0 { format!(" ({} directions × steps)", s.split_text()) } else { String::new() },
            s.filter_width,
            if s.lod { "on" } else { "off" },
            r.ms,
            r.rmse,
            s.gain_text(r.filter_gain)
        ));
        if response.clicked() {
            viewer.apply_measured(i);
        }
    }
}

/// About `count` round values (1, 2 or 5 times a power of ten apart) from `lo` to `hi`.
pub fn nice_ticks(lo: f64, hi: f64, count: usize) -> Vec<f64> {
    if hi <= lo || !lo.is_finite() || !hi.is_finite() {
        return Vec::new();
    }
    let raw = (hi - lo) / count.max(1) as f64;
    let power = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0].into_iter().map(|m| m * power).find(|s| *s >= raw).unwrap_or(10.0 * power);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last).map(|i| i as f64 * step).collect()
}

/// A tick's value with as many decimals as it needs (at most 4).
fn tick_label(v: f64) -> String {
    let text = format!("{v:.4}");
    text.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// Fit to reference: under a time budget, the samples, filter width, σ, k and r closest to the reference,
/// shown next to the current settings.
pub(crate) fn fit_controls(ui: &mut egui::Ui, viewer: &mut Viewer, state: &mut UiState) {
    let ready = matches!(viewer.finished_reference(), Some((_, false)));
    let running = viewer.measured.fit.as_ref().is_some_and(|f| !f.done());
    ui.horizontal_wrapped(|ui| {
        ui.add(egui::Slider::new(&mut state.fit_budget_ms, 0.5..=10_000.0).logarithmic(true).text("budget (ms)").update_while_editing(false))
            .on_hover_text("The AO passes' median time a setting may take on this adapter (0.5 to 10000 ms)");
        if ui.add_enabled(ready && !running, egui::Button::new("Fit to reference")).clicked() {
            let result = viewer.start_fit(state.fit_budget_ms);
            viewer.report(result);
        }
    });
    if let Some(job) = &viewer.measured.reference {
        let held: Vec<&str> = crate::measure::truth::reference_fields(job.kind).iter().map(|f| f.label()).collect();
        let (what, pronoun) = if held.len() == 1 { ("it", "it") } else { ("them", "they") };
        ui.label(format!(
            "Keeps {} as traced: the {} reference depends on {what}, so it still holds for the fitted settings and {pronoun} can be checked against it.",
            held.join(", "),
            job.kind.label()
        ));
    }
    let Some(fit) = &viewer.measured.fit else { return };
    let n = fit.tried();
    if !fit.done() {
        ui.add(egui::ProgressBar::new(n as f32 / fit.total as f32).text(format!("{n}/{} grid points{}", fit.total, time_left(fit.remaining_s()))));
        if fit.stopped() {
            ui.label("stopping after this grid point");
        } else if ui.button("Stop the fit").on_hover_text("Stop after the grid point being tried; the best so far stays and can be applied").clicked() {
            fit.stop();
        }
        ui.ctx().request_repaint_after(std::time::Duration::from_millis(250));
    } else if fit.stopped() && n < fit.total {
        ui.label(format!("stopped after {n} of {} grid points", fit.total));
    }
    if let Some(e) = fit.error() {
        ui.colored_label(Color32::from_rgb(230, 90, 70), e);
    }
    let Some(start) = fit.start() else {
        ui.label("measuring the current settings");
        return;
    };
    let (best, finished, tried, stopped_early) = (fit.best(), fit.done(), fit.tried(), fit.stopped() && fit.tried() < fit.total);
    let (budget_ms, fastest_ms) = (fit.budget_ms, fit.fastest_ms());
    // The columns say which of them the live view now shows: the settings the fit started from stop being
    // "current" once the fitted ones are applied or anything else changes.
    let applied = best.as_ref().is_some_and(|b| b.params == viewer.params);
    egui::Grid::new("fit_result").striped(true).show(ui, |ui| {
        ui.strong("");
        ui.strong(if start.params == viewer.params { "current" } else { "started from" });
        let complete = finished && !stopped_early;
        ui.strong(match (applied, complete) {
            (true, true) => "fitted (applied)",
            (true, false) => "best so far (applied)",
            (false, true) => "fitted",
            (false, false) => "best so far",
        });
        ui.end_row();
        let row = |ui: &mut egui::Ui, name: &str, a: String, b: String| {
            ui.label(name);
            ui.label(a);
            ui.label(b);
            ui.end_row();
        };
        let both = |ui: &mut egui::Ui, name: &str, f: &dyn Fn(&Fitted) -> String| row(ui, name, f(&start), best.as_ref().map(f).unwrap_or_else(|| "-".into()));
        both(ui, "RMSE", &|x| format!("{:.4}", x.rmse));
        both(ui, "AO ms (median)", &|x| format!("{:.1}", x.ms));
        both(ui, "samples", &|x| x.params.samples.to_string());
        both(ui, "filter width", &|x| x.params.filter_width.to_string());
        both(ui, "σ", &|x| format!("{:.3}", x.params.sigma));
        both(ui, "k", &|x| format!("{:.3}", x.params.contrast));
        both(ui, "radius", &|x| format!("{:.4}", x.params.radius));
    });
    if let Some(b) = best.as_ref().filter(|b| b.rmse > start.rmse) {
        ui.label(format!(
            "The best within {:.1} ms is {:.4} RMSE further from the reference than the {} settings, which take {:.1} ms.",
            budget_ms,
            b.rmse - start.rmse,
            if start.params == viewer.params { "current" } else { "starting" },
            start.ms
        ));
    }
    let label = if finished && !stopped_early { "Apply the fitted settings" } else { "Apply the best so far" };
    if best.is_some() && !applied && ui.button(label).clicked() {
        viewer.apply_fit();
    }
    if finished && best.is_none() {
        let what = match (stopped_early, tried) {
            (true, 0) => "stopped before any grid point was tried",
            (true, _) => "none of the grid points tried fits the budget",
            (false, _) => "no setting fits the budget",
        };
        let fastest = fastest_ms.map(|ms| format!(": the fastest grid point tried takes {ms:.1} ms")).unwrap_or_default();
        ui.colored_label(Color32::from_rgb(230, 120, 60), format!("{what}{fastest}"));
    }
}

/// The Compare section: pin, modes, numbers, and the parameters that differ from the pin.
pub(crate) fn compare_controls(ui: &mut egui::Ui, viewer: &mut Viewer, actions: &mut Vec<Action>) {
    ui.heading("Compare");
    ui.horizontal(|ui| {
        if ui.button("Pin A (P)").on_hover_text("Freeze the current view as A").clicked() {
            actions.push(Action::Pin);
        }
        if viewer.measured.pin.is_some() && ui.button("Unpin").clicked() {
            viewer.measured.pin = None;
            viewer.measured.compare_mode = CompareMode::Off;
        }
    });
    if viewer.measured.pin.is_none() {
        ui.label("Pin a view, change parameters, then compare A with the live view.");
        return;
    }
    let mut mode = viewer.measured.compare_mode;
    ui.horizontal_wrapped(|ui| {
        ui.selectable_value(&mut mode, CompareMode::Off, "Live");
        ui.selectable_value(&mut mode, CompareMode::Wipe, "Wipe");
        ui.selectable_value(&mut mode, CompareMode::Flick, "Flick (X)");
        let diff = if let CompareMode::Difference { .. } = mode { mode } else { CompareMode::Difference { signed: false, gain: 4.0 } };
        ui.selectable_value(&mut mode, diff, "Difference");
        ui.selectable_value(&mut mode, CompareMode::SideBySide, "Side by side");
    });
    if let CompareMode::Difference { signed, gain } = &mut mode {
        ui.checkbox(signed, "signed (red: live brighter, blue: darker)");
        ui.add(egui::Slider::new(gain, 1.0..=64.0).logarithmic(true).text("gain").update_while_editing(false));
        ui.label(format!("colour scale: 0 (black) to {:.3} (white){}", 1.0 / *gain, if *signed { ", negative in blue" } else { "" }));
    }
    if mode != viewer.measured.compare_mode {
        viewer.measured.compare_mode = mode;
        viewer.measured.comparison = None;
    }
    if let Some(why) = viewer.pin_mismatch() {
        ui.colored_label(Color32::from_rgb(230, 120, 60), why);
        if !viewer.pin_size_differs()
            && ui.button("Go to A's camera and view").on_hover_text("Puts the live view back where A was taken, so wipe and difference work again").clicked()
        {
            let result = viewer.go_to_pin();
            viewer.report(result);
        }
        return;
    }
    match viewer.compare_with_pin() {
        Ok(Some(c)) => {
            let m = c.metrics;
            ui.label(format!("over {} geometry pixels:", m.pixels));
            ui.monospace(format!(
                "RMSE {:.5}  max {:.4}\nmean signed {:+.5}\nSSIM {:.5}  PSNR {}\nFLIP {:.5}",
                m.rmse,
                m.max_abs,
                m.mean_signed,
                m.ssim,
                m.psnr.map(|p| format!("{p:.2} dB")).unwrap_or_else(|| "inf".into()),
                m.flip.unwrap_or(f64::NAN)
            ))
            .on_hover_text("FLIP: the perceived difference (LDR-FLIP at 67 pixels per degree), 0 to 1, averaged over the pixels");
            if c.frames.0 != c.frames.1 {
                ui.label(format!("accumulated frames (the images' state): A {}, live {}", c.frames.0, c.frames.1));
            }
            if c.differences.is_empty() {
                ui.label("same parameters");
            } else {
                egui::Grid::new("pin_differences").striped(true).show(ui, |ui| {
                    ui.strong("key");
                    ui.strong("A");
                    ui.strong("live");
                    ui.end_row();
                    for (k, a, b) in &c.differences {
                        ui.label(k);
                        ui.label(a);
                        ui.label(b);
                        ui.end_row();
                    }
                });
            }
        }
        Ok(None) => {}
        Err(e) => {
            ui.colored_label(Color32::RED, format!("{e:#}"));
        }
    }
}

pub(crate) fn view_combo(ui: &mut egui::Ui, id: &str, view: &mut View) -> bool {
    let mut changed = false;
    // Tall enough for every view without a scroll bar.
    egui::ComboBox::from_id_salt(id).selected_text(view.label()).height(400.0).show_ui(ui, |ui| {
        for v in View::ALL {
            changed |= ui.selectable_value(view, v, v.label()).changed();
        }
    });
    changed
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round_and_inside_the_range() {
        assert_eq!(nice_ticks(0.0, 1.0, 5), vec![0.0, 0.2, 0.4, 0.6000000000000001, 0.8, 1.0]);
        let t = nice_ticks(13.2, 87.9, 5);
        assert!(t.first().is_some_and(|v| *v >= 13.2) && t.last().is_some_and(|v| *v <= 87.9) && t.len() >= 3, "{t:?}");
        assert!(nice_ticks(1.0, 1.0, 5).is_empty());
    }
}
