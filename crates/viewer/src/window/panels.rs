//! The side panel's sections: the reference and its error, the Measure panel's sweep, the fit, the pin and
//! comparison, and a control for every AO parameter.

use ao_core::{AoParams, DepthPrecision, FieldRange, FilterEdges, Method, MAX_FILTER_WIDTH};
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
    ui.add(egui::Slider::new(&mut state.reference_spp, 8..=2048).logarithmic(true).text("rays per pixel"));
    if ui.button("Trace reference").on_hover_text("Rays against the scene's triangles from this view's own G-buffer pixels").clicked() {
        let kind = state.reference_kind;
        let result = viewer.start_reference(kind, state.reference_spp);
        viewer.report(result);
    }
    let Some(job) = &viewer.reference else { return };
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
                viewer.reference_view = ReferenceView::Off;
                ui.colored_label(
                    Color32::from_rgb(230, 120, 60),
                    "stale: the camera, size or a parameter it depends on changed since it was traced; trace again (T) to see it or its error",
                );
            }
            let mut view = viewer.reference_view;
            ui.horizontal(|ui| {
                ui.selectable_value(&mut view, ReferenceView::Off, "Live");
                ui.add_enabled_ui(!stale, |ui| {
                    ui.selectable_value(&mut view, ReferenceView::Reference, "Reference");
                    ui.selectable_value(&mut view, ReferenceView::Error, "Error (live − reference)");
                });
            });
            ui.label("R: live, reference, error in turn");
            viewer.reference_view = view;
            let noise = reference.noise_rmse(Some(&job.mask));
            if let Some(m) = &state.reference_metrics {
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
                    ui.label("Error colours: red, live lighter than the reference; blue, darker; full colour at ±0.5.");
                }
            }
            ui.monospace(format!("reference noise {noise:.4} (RMSE it has against its own converged value)"));
            if !stale {
                error_split(ui, viewer);
            }
        }
    }
}

/// Where the error comes from: variance, the estimator's sampling, hidden geometry, with the noise.
fn error_split(ui: &mut egui::Ui, viewer: &mut Viewer) {
    let Some(job) = &viewer.reference else { return };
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
            ui.label("Where the raw estimate's error comes from (RMSE, mean signed):");
            ui.monospace(format!(
                "variance          {:.4} {:+.4}\nestimator sampling {:.4} {:+.4}{sampling_note}\nhidden geometry   {:.4} {:+.4}",
                split.variance.rmse, split.variance.mean_signed, split.sampling.rmse, split.sampling.mean_signed, split.hidden.rmse, split.hidden.mean_signed,
            ))
            .on_hover_text(
                "variance: this sample count against 128 samples; estimator sampling: 128 samples against the hemisphere integral over \
                 the surfaces the depth buffer holds (the screen-space disk is not the hemisphere); hidden geometry: that integral against \
                 the full scene's (surfaces the camera cannot see)",
            );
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
    let running = viewer.measure.as_ref().is_some_and(|m| !m.done());
    ui.add_enabled_ui(!running, |ui| {
        ui.checkbox(&mut viewer.measure_all_methods, "every method (Alchemy, VO, HBAO, GTAO)").on_hover_ui(|ui| {
            let all: usize = Method::ALL.into_iter().map(|m| crate::measure::sweep::configurations(m).len()).sum();
            ui.label(format!("Each method over its own settings, {all} in all; off, the live method's only"));
        });
    });
    if ui
        .add_enabled(ready && !running, egui::Button::new("Measure speed against accuracy"))
        .on_hover_text("The sweep's settings, and the live one, against the reference; needs a current reference")
        .clicked()
    {
        let result = viewer.start_measure();
        viewer.report(result);
    }
    if !ready && viewer.measure.is_none() {
        ui.label("Trace a reference for this view first.");
    }
    let Some(m) = &viewer.measure else { return };
    if !m.done() {
        let n = m.measured();
        ui.add(egui::ProgressBar::new(n as f32 / m.total() as f32).text(format!("{n}/{} settings", m.total())));
        ui.ctx().request_repaint_after(std::time::Duration::from_millis(250));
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
        ui.label("Colours: Alchemy blue, VO green, HBAO red, GTAO purple. Yellow: the Pareto front over every method. Ringed: the live setting.");
    } else {
        ui.label(
            "Blue: full resolution; green: AO at half resolution; orange: the whole frame at half scale. Yellow: the Pareto front. Ringed: the live setting.",
        );
    }
    if let Some(live) = rows.iter().find(|r| r.setting.is(&viewer.params, viewer.render_scale)) {
        ui.label(format!("Live setting: RMSE {:.4}, filter gain {}", live.rmse, live.setting.gain_text(live.filter_gain)))
            .on_hover_text("Filter gain: the filtered AO's RMSE against this view's 128-sample estimate over the raw AO's (below 1: the filter helps)");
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
    let running = viewer.fit.as_ref().is_some_and(|f| !f.done());
    ui.horizontal(|ui| {
        ui.add(egui::Slider::new(&mut state.fit_budget_ms, 0.5..=500.0).logarithmic(true).text("budget (ms)"));
        if ui.add_enabled(ready && !running, egui::Button::new("Fit to reference")).clicked() {
            let result = viewer.start_fit(state.fit_budget_ms);
            viewer.report(result);
        }
    });
    let Some(fit) = &viewer.fit else { return };
    if !fit.done() {
        let n = fit.tried();
        ui.add(egui::ProgressBar::new(n as f32 / fit.total as f32).text(format!("{n}/{} grid points", fit.total)));
        ui.ctx().request_repaint_after(std::time::Duration::from_millis(250));
    }
    if let Some(e) = fit.error() {
        ui.colored_label(Color32::from_rgb(230, 90, 70), e);
    }
    let Some(start) = fit.start() else {
        ui.label("measuring the current settings");
        return;
    };
    let (best, finished) = (fit.best(), fit.done());
    egui::Grid::new("fit_result").striped(true).show(ui, |ui| {
        ui.strong("");
        ui.strong("current");
        ui.strong("fitted");
        ui.end_row();
        let row = |ui: &mut egui::Ui, name: &str, a: String, b: String| {
            ui.label(name);
            ui.label(a);
            ui.label(b);
            ui.end_row();
        };
        let both = |ui: &mut egui::Ui, name: &str, f: &dyn Fn(&Fitted) -> String| row(ui, name, f(&start), best.as_ref().map(f).unwrap_or_else(|| "-".into()));
        both(ui, "RMSE", &|x| format!("{:.4}", x.rmse));
        both(ui, "AO ms", &|x| format!("{:.1}", x.ms));
        both(ui, "samples", &|x| x.params.samples.to_string());
        both(ui, "filter width", &|x| x.params.filter_width.to_string());
        both(ui, "σ", &|x| format!("{:.3}", x.params.sigma));
        both(ui, "k", &|x| format!("{:.3}", x.params.contrast));
        both(ui, "radius", &|x| format!("{:.4}", x.params.radius));
    });
    if best.is_some() && ui.button("Apply the fitted settings").clicked() {
        viewer.apply_fit();
    }
    if finished && best.is_none() {
        ui.colored_label(Color32::from_rgb(230, 120, 60), "no setting fits the budget");
    }
}

/// The Compare section: pin, modes, numbers, and the parameters that differ from the pin.
pub(crate) fn compare_controls(ui: &mut egui::Ui, viewer: &mut Viewer, actions: &mut Vec<Action>) {
    ui.heading("Compare");
    ui.horizontal(|ui| {
        if ui.button("Pin A (P)").on_hover_text("Freeze the current view as A").clicked() {
            actions.push(Action::Pin);
        }
        if viewer.pin.is_some() && ui.button("Unpin").clicked() {
            viewer.pin = None;
            viewer.compare_mode = CompareMode::Off;
        }
    });
    if viewer.pin.is_none() {
        ui.label("Pin a view, change parameters, then compare A with the live view.");
        return;
    }
    let mut mode = viewer.compare_mode;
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
        ui.add(egui::Slider::new(gain, 1.0..=64.0).logarithmic(true).text("gain"));
        ui.label(format!("colour scale: 0 (black) to {:.3} (white){}", 1.0 / *gain, if *signed { ", negative in blue" } else { "" }));
    }
    if mode != viewer.compare_mode {
        viewer.compare_mode = mode;
        viewer.comparison = None;
    }
    if let Some(why) = viewer.pin_mismatch() {
        ui.colored_label(Color32::from_rgb(230, 120, 60), why);
        if ui.button("Go to A's camera and view").on_hover_text("Puts the live view back where A was taken, so wipe and difference work again").clicked() {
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

/// The slider's own range for `field`: its whole valid range, except that a logarithmic range wider than
/// three decades is narrowed to 1.5 decades either side of `around` (the scene's default), so a drag moves
/// the value by steps an artist can control. Typed values may still take the whole valid range.
pub fn slider_range(field: &str, around: f32) -> (f32, f32) {
    let range = FieldRange::of(field);
    let (min, max) = (range.min as f32, range.max as f32);
    let decades = if min > 0.0 { (max / min).log10() } else { f32::INFINITY };
    if !range.logarithmic || decades <= 3.0 || !(around.is_finite() && around > 0.0) {
        return (min, max);
    }
    let spread = 10f32.powf(1.5);
    ((around / spread).max(min), (around * spread).min(max))
}

/// Where a fine drag (shift held) of `dx` points on a slider `width` points wide over `lo..=hi` takes
/// `value`: a tenth of what the same drag does without shift.
pub fn fine_drag(value: f32, dx: f32, width: f32, (lo, hi): (f32, f32), logarithmic: bool) -> f32 {
    let t = 0.1 * dx / width.max(1.0);
    if logarithmic && lo > 0.0 && value > 0.0 {
        value * (hi / lo).powf(t)
    } else {
        value + (hi - lo) * t
    }
}

/// A slider for `field` over `slider_range(field, around)`, with typed entry over the whole valid range
/// and a fine drag with shift.
pub(crate) fn slider_f32(ui: &mut egui::Ui, value: &mut f32, field: &str, around: f32, label: &str, hint: &str) -> bool {
    let range = FieldRange::of(field);
    let (lo, hi) = slider_range(field, around);
    let before = *value;
    let r = ui
        .add(egui::Slider::new(value, lo..=hi).logarithmic(range.logarithmic).text(label).clamping(egui::SliderClamping::Never))
        .on_hover_text(format!("{hint}\nShift + drag: fine. Double-click the number to type any value from {} to {}.", range.min, range.max));
    if r.dragged() && ui.input(|i| i.modifiers.shift) {
        *value = fine_drag(before, r.drag_delta().x, ui.spacing().slider_width, (lo, hi), range.logarithmic);
    }
    let valid = range.f32();
    *value = value.clamp(*valid.start(), *valid.end());
    *value != before
}

pub(crate) fn slider_u32(ui: &mut egui::Ui, value: &mut u32, field: &str, label: &str, hint: &str) -> bool {
    ui.add(egui::Slider::new(value, FieldRange::of(field).u32()).text(label).clamping(egui::SliderClamping::Always)).on_hover_text(hint).changed()
}

/// Sets the radius to `radius`, and σ with it when `sigma_follows` (keeping σ/r: the estimate's sum falls
/// as 1/r for the same geometry, so with σ fixed a larger r comes out lighter, against what an artist
/// raising the radius expects).
pub fn set_radius(p: &mut AoParams, radius: f32, sigma_follows: bool) {
    if sigma_follows && p.radius > 0.0 {
        let range = FieldRange::of("sigma").f32();
        p.sigma = (p.sigma * radius / p.radius).clamp(*range.start(), *range.end());
    }
    p.radius = radius;
}

/// Controls for every `AoParams` field; returns true when one changed. Ranges are the validated ones, so
/// the sliders cannot produce an invalid value. `sigma_follows` is the "σ follows r" switch.
pub fn params_controls(ui: &mut egui::Ui, p: &mut AoParams, defaults: &AoParams, sigma_follows: &mut bool) -> bool {
    let mut changed = false;
    ui.heading("Obscurance");
    ui.spacing_mut().slider_width = 170.0;
    changed |= method_selector(ui, &mut p.method);
    let own = p.method.own_fields();
    let uses = |field: &str| own.contains(&field);
    let mut radius = p.radius;
    if slider_f32(ui, &mut radius, "radius", defaults.radius, "radius r (m)", "World-space sampling radius") {
        set_radius(p, radius, *sigma_follows);
        changed = true;
    }
    ui.checkbox(sigma_follows, "σ follows r")
        .on_hover_text("Moving r scales σ with it (σ/r stays, as in the scene's default σ = r); off, a larger r with the same σ comes out lighter");
    if !*sigma_follows && (p.sigma / p.radius - defaults.sigma / defaults.radius).abs() > 1e-3 * (defaults.sigma / defaults.radius) {
        ui.label(format!(
            "σ/r = {:.3} (the scene's default {:.3}): a larger r with the same σ is lighter",
            p.sigma / p.radius,
            defaults.sigma / defaults.radius
        ));
    }
    ui.add_enabled_ui(uses("sigma"), |ui| {
        changed |= slider_f32(ui, &mut p.sigma, "sigma", defaults.sigma * p.radius / defaults.radius, "sigma σ", "Strength: higher is darker (Alchemy)");
    });
    changed |= slider_f32(ui, &mut p.contrast, "contrast", defaults.contrast, "contrast k", "Exponent: higher is a sharper transition");
    changed |=
        slider_u32(ui, &mut p.samples, "samples", "samples s", "Depth reads per pixel (VO: lines in pairs; HBAO, GTAO: directions × steps); 0 turns AO off");
    changed |= method_controls(ui, p, defaults);
    changed |= slider_f32(
        ui,
        &mut p.max_radius_px,
        "max_radius_px",
        defaults.max_radius_px,
        "radius clamp (px)",
        "Largest screen-space radius, for pixels near the camera",
    );
    changed |= slider_u32(ui, &mut p.guard_band_px, "guard_band_px", "guard band (px)", "Extra G-buffer pixels on every side, for samples near the border");
    changed |= ui
        .checkbox(&mut p.half_resolution, "half resolution (upsampled by depth and normal)")
        .on_hover_text("Estimate and filter a quarter of the pixels, then bring the AO to full size without bleeding across silhouettes")
        .changed();
    changed |= ui
        .checkbox(&mut p.depth_mips, "depth mips (distant samples read a coarser depth)")
        .on_hover_text("SAO's depth pyramid: the estimate's cost stops growing with the radius, at a small error")
        .changed();
    changed |= ui
        .checkbox(&mut p.border_renormalize, "average over samples inside")
        .on_hover_text("Samples past the guard band are left out of the average; off, they count as unoccluded (the paper) and the border comes out too light")
        .changed();
    ui.horizontal(|ui| {
        ui.label("depth precision");
        changed |= ui.selectable_value(&mut p.depth_precision, DepthPrecision::F32, "f32").changed();
        changed |= ui
            .selectable_value(&mut p.depth_precision, DepthPrecision::F16, "16-bit")
            .on_hover_text("Rounds depth to binary16: shows the paper's round-off artifact at β = 0")
            .changed();
    });

    ui.heading("Shader LOD");
    ui.add_enabled_ui(uses("lod"), |ui| {
        changed |= ui.checkbox(&mut p.lod, "fewer sample bands far away").on_hover_text("Alchemy only").changed();
    });
    ui.add_enabled_ui(p.lod && uses("lod"), |ui| {
        changed |= slider_u32(ui, &mut p.lod_samples_per_band, "lod_samples_per_band", "samples per band", "");
        changed |= slider_u32(ui, &mut p.lod_max_bands, "lod_max_bands", "maximum bands", "");
        changed |= slider_f32(
            ui,
            &mut p.lod_band_distance,
            "lod_band_distance",
            defaults.lod_band_distance,
            "band distance (m)",
            "One band is dropped per this much depth",
        );
    });

    changed |= filter_controls(ui, p, defaults);

    if ui.button("Reset to defaults").clicked() {
        *p = *defaults;
        changed = true;
    }
    changed
}

/// The controls of the parameters only some methods read: β and ε (greyed where the method does not read
/// them), HBAO's directions and angle bias, GTAO's slices, and the horizon methods' reads per pixel.
fn method_controls(ui: &mut egui::Ui, p: &mut AoParams, defaults: &AoParams) -> bool {
    let mut changed = false;
    let own = p.method.own_fields();
    let uses = |field: &str| own.contains(&field);
    ui.add_enabled_ui(uses("bias"), |ui| {
        changed |= slider_f32(
            ui,
            &mut p.bias,
            "bias",
            defaults.bias,
            "bias β (m/m)",
            "Alchemy: subtracted as β·|z|; VO: surfaces pushed back by β·|z|. Too high offsets obscurance, too low self-shadows",
        );
    });
    ui.add_enabled_ui(uses("epsilon"), |ui| {
        changed |= slider_f32(
            ui,
            &mut p.epsilon,
            "epsilon",
            defaults.epsilon * (p.radius / defaults.radius).powi(2),
            "epsilon ε (m²)",
            "Keeps the divide finite (Alchemy)",
        );
    });
    if p.method == Method::Hbao {
        changed |=
            slider_u32(ui, &mut p.hbao_directions, "hbao_directions", "directions", "Screen directions marched; steps per direction = samples / directions");
        changed |= slider_f32(
            ui,
            &mut p.hbao_angle_bias,
            "hbao_angle_bias",
            defaults.hbao_angle_bias,
            "angle bias (°)",
            "Added to the tangent angle before a horizon counts",
        );
    }
    if p.method == Method::Gtao {
        changed |= slider_u32(
            ui,
            &mut p.gtao_slices,
            "gtao_slices",
            "slices",
            "Slices through the view vector, two horizons each; steps per side = samples / (2 slices)",
        );
    }
    if matches!(p.method, Method::Hbao | Method::Gtao) {
        let (d, s) = p.directions_and_steps();
        ui.label(format!("{d} directions × {s} steps = {} depth reads", p.reads_per_pixel()));
    }
    changed
}

/// The estimator: one button per method.
pub(crate) fn method_selector(ui: &mut egui::Ui, method: &mut Method) -> bool {
    let mut changed = false;
    ui.horizontal(|ui| {
        ui.label("method");
        for m in Method::ALL {
            let hint = match m {
                Method::Alchemy => "Alchemy AO (McGuire et al. 2011): the estimator this tool is about",
                Method::Vo => "Volumetric Obscurance (Loos and Sloan 2010): free share of a sphere's volume, from line samples",
                Method::Hbao => "Horizon-based AO (Bavoil and Sainz 2008): horizon angles above the plane facing the eye, attenuated with distance",
                Method::Gtao => "Ground-truth AO (Jimenez et al. 2016): two horizons per slice, cosine-weighted visible arc",
            };
            let label = if m == Method::Vo { "VO" } else { m.title() };
            changed |= ui.selectable_value(method, m, label).on_hover_text(hint).changed();
        }
    });
    changed
}

/// The reconstruction filter's width, edge weight and that weight's own controls.
fn filter_controls(ui: &mut egui::Ui, p: &mut AoParams, defaults: &AoParams) -> bool {
    let mut changed = false;
    ui.heading("Reconstruction filter");
    let mut width = p.filter_width;
    if ui
        .add(egui::Slider::new(&mut width, 1..=MAX_FILTER_WIDTH).step_by(2.0).text("filter width (taps)").clamping(egui::SliderClamping::Always))
        .on_hover_text("1 turns the filter off")
        .changed()
    {
        p.filter_width = if width % 2 == 0 { width + 1 } else { width }.min(MAX_FILTER_WIDTH);
        changed = true;
    }
    ui.horizontal(|ui| {
        ui.label("edges");
        changed |= ui
            .selectable_value(&mut p.filter_edges, FilterEdges::Surface, "surface")
            .on_hover_text("Stop at taps off the centre's plane or turned away from its normal: keeps creases and grooves")
            .changed();
        changed |= ui
            .selectable_value(&mut p.filter_edges, FilterEdges::Depth, "depth (paper)")
            .on_hover_text("The paper's weight: relative depth difference only")
            .changed();
    });
    match p.filter_edges {
        FilterEdges::Surface => {
            changed |= slider_f32(
                ui,
                &mut p.filter_plane_sharpness,
                "filter_plane_sharpness",
                defaults.filter_plane_sharpness,
                "plane sharpness",
                "Weight 0 for a tap off the centre's plane by 1/sharpness of its distance (1: 45°); 0 turns it off",
            );
            changed |= slider_f32(
                ui,
                &mut p.filter_normal_sharpness,
                "filter_normal_sharpness",
                defaults.filter_normal_sharpness,
                "normal sharpness",
                "Normal weight max(0, 1 − sharpness·(1 − n₀·nⱼ)); 8: weight 0 from 29°; 0 turns it off",
            );
            changed |= slider_f32(
                ui,
                &mut p.filter_reach,
                "filter_reach",
                defaults.filter_reach,
                "reach (× r)",
                "Taps farther than reach × r from the centre in 3-D get weight 0; 0 turns it off",
            );
        }
        FilterEdges::Depth => {
            changed |= slider_f32(
                ui,
                &mut p.filter_depth_sharpness,
                "filter_depth_sharpness",
                defaults.filter_depth_sharpness,
                "depth sharpness",
                "Edge stopping: weight 0 at a relative depth step of 1/sharpness",
            );
        }
    }
    changed
}

pub(crate) fn view_combo(ui: &mut egui::Ui, id: &str, view: &mut View) -> bool {
    let mut changed = false;
    egui::ComboBox::from_id_salt(id).selected_text(view.label()).show_ui(ui, |ui| {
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
    fn wide_logarithmic_ranges_are_narrowed_around_the_default_and_shift_drags_finely() {
        // The radius's valid range spans ten decades; the slider spans three around the scene's value.
        let (lo, hi) = slider_range("radius", 0.5);
        assert!((hi / lo - 1000.0).abs() < 1.0 && lo < 0.5 && hi > 0.5, "{lo}..{hi}");
        // Narrow or linear ranges stay whole.
        assert_eq!(slider_range("contrast", 1.0), (0.05, 20.0));
        assert_eq!(slider_range("samples", 12.0), (0.0, ao_core::MAX_SAMPLES as f32));
        // A fine drag across the whole slider moves the value a tenth of the way (in the slider's own scale).
        let fine = fine_drag(lo, 200.0, 200.0, (lo, hi), true);
        assert!((fine / lo - 1000f32.powf(0.1)).abs() < 1e-3, "{fine}");
        assert!((fine_drag(1.0, 50.0, 100.0, (0.0, 20.0), false) - 2.0).abs() < 1e-6);
    }

    #[test]
    fn ticks_are_round_and_inside_the_range() {
        assert_eq!(nice_ticks(0.0, 1.0, 5), vec![0.0, 0.2, 0.4, 0.6000000000000001, 0.8, 1.0]);
        let t = nice_ticks(13.2, 87.9, 5);
        assert!(t.first().is_some_and(|v| *v >= 13.2) && t.last().is_some_and(|v| *v <= 87.9) && t.len() >= 3, "{t:?}");
        assert!(nice_ticks(1.0, 1.0, 5).is_empty());
    }
}
