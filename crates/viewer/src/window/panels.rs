//! The side panel's sections: the reference and its error, the Measure panel's sweep, the fit, the pin and
//! comparison, and a control for every AO parameter.

use ao_core::{AoParams, DepthPrecision, FieldRange, FilterEdges, MAX_FILTER_WIDTH};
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
                ui.colored_label(Color32::from_rgb(230, 120, 60), "stale: the camera, size or parameters changed since it was traced");
            }
            let mut view = viewer.reference_view;
            ui.horizontal(|ui| {
                ui.selectable_value(&mut view, ReferenceView::Off, "Live");
                ui.selectable_value(&mut view, ReferenceView::Reference, "Reference");
                ui.add_enabled_ui(!stale, |ui| ui.selectable_value(&mut view, ReferenceView::Error, "Error (live − reference)"));
            });
            viewer.reference_view = view;
            if let Some(m) = &state.reference_metrics {
                if !stale {
                    ui.monospace(format!(
                        "filtered AO against it, {} pixels:\nRMSE {:.4}  max {:.3}\nmean signed {:+.4}  SSIM {:.4}",
                        m.pixels, m.rmse, m.max_abs, m.mean_signed, m.ssim
                    ));
                    ui.label("Error colours: red, live lighter than the reference; blue, darker; full colour at ±0.5.");
                }
            }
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
    if ui
        .add_enabled(ready && !running, egui::Button::new("Measure speed against accuracy"))
        .on_hover_text("112 settings against the reference; needs a current reference")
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
    ui.label("Blue: full resolution; orange: half. Yellow: the Pareto front. Ringed: the live setting.");
    if let Some(live) = rows.iter().find(|r| r.setting.is(&viewer.params, viewer.render_scale)) {
        ui.label(format!("Live setting: RMSE {:.4}, filter gain {}", live.rmse, live.setting.gain_text(live.filter_gain)))
            .on_hover_text("Filter gain: the filtered AO's RMSE against this view's 128-sample estimate over the raw AO's (below 1: the filter helps)");
    }
}

/// Time against RMSE for the measured rows, with the Pareto front and the live setting ringed; hovering a
/// point shows its setting, clicking it applies it.
fn trade_plot(ui: &mut egui::Ui, viewer: &mut Viewer, rows: &[MeasuredRow]) {
    let (rect, response) = ui.allocate_exact_size(egui::vec2(ui.available_width().min(320.0), 200.0), egui::Sense::click());
    let painter = ui.painter_at(rect);
    painter.rect_filled(rect, 2.0, Color32::from_gray(24));
    let max_ms = rows.iter().map(|r| r.ms).fold(1e-3, f64::max) * 1.05;
    let max_err = rows.iter().map(|r| r.rmse).fold(1e-3, f64::max) * 1.05;
    let plot = rect.shrink2(egui::vec2(28.0, 16.0));
    let to_screen = |ms: f64, err: f64| egui::pos2(plot.left() + (ms / max_ms) as f32 * plot.width(), plot.bottom() - (err / max_err) as f32 * plot.height());
    painter.line_segment([plot.left_bottom(), plot.right_bottom()], egui::Stroke::new(1.0, Color32::GRAY));
    painter.line_segment([plot.left_bottom(), plot.left_top()], egui::Stroke::new(1.0, Color32::GRAY));
    painter.text(
        plot.right_bottom() + egui::vec2(0.0, 2.0),
        egui::Align2::RIGHT_TOP,
        format!("AO ms (max {max_ms:.1})"),
        egui::FontId::proportional(10.0),
        Color32::GRAY,
    );
    painter.text(
        plot.left_top() - egui::vec2(2.0, 14.0),
        egui::Align2::LEFT_TOP,
        format!("RMSE (max {max_err:.3})"),
        egui::FontId::proportional(10.0),
        Color32::GRAY,
    );
    let mut front: Vec<(f64, f64)> =
        rows.iter().filter(|r| !rows.iter().any(|o| (o.ms <= r.ms && o.rmse < r.rmse) || (o.ms < r.ms && o.rmse <= r.rmse))).map(|r| (r.ms, r.rmse)).collect();
    front.sort_by(|a, b| a.0.total_cmp(&b.0));
    painter.add(egui::Shape::line(front.iter().map(|(x, y)| to_screen(*x, *y)).collect(), egui::Stroke::new(1.5, Color32::from_rgb(255, 200, 40))));

    let mut nearest: Option<(usize, f32)> = None;
    let pointer = response.hover_pos();
    for (i, r) in rows.iter().enumerate() {
        let p = to_screen(r.ms, r.rmse);
        let colour = if r.setting.scale < 1.0 { Color32::from_rgb(240, 140, 60) } else { Color32::from_rgb(90, 150, 240) };
        painter.circle_filled(p, 2.5, colour);
        if r.setting.is(&viewer.params, viewer.render_scale) {
            painter.circle_stroke(p, 6.0, egui::Stroke::new(1.5, Color32::WHITE));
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
            "scale {} · {} samples · filter {} · LOD {}\n{:.1} ms · RMSE {:.4} · filter gain {}\nclick to apply",
            s.scale,
            s.samples,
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
        return;
    }
    match viewer.compare_with_pin() {
        Ok(Some(c)) => {
            let m = c.metrics;
            ui.label(format!("over {} geometry pixels:", m.pixels));
            ui.monospace(format!(
                "RMSE {:.5}  max {:.4}\nmean signed {:+.5}\nSSIM {:.5}  PSNR {}",
                m.rmse,
                m.max_abs,
                m.mean_signed,
                m.ssim,
                m.psnr.map(|p| format!("{p:.2} dB")).unwrap_or_else(|| "inf".into())
            ));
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

/// A slider over `field`'s valid range (`ao_core::FIELD_RANGES`), logarithmic where the range spans decades.
pub(crate) fn slider_f32(ui: &mut egui::Ui, value: &mut f32, field: &str, label: &str, hint: &str) -> bool {
    let range = FieldRange::of(field);
    let r = ui.add(egui::Slider::new(value, range.f32()).logarithmic(range.logarithmic).text(label).clamping(egui::SliderClamping::Always)).on_hover_text(hint);
    r.changed()
}

pub(crate) fn slider_u32(ui: &mut egui::Ui, value: &mut u32, field: &str, label: &str, hint: &str) -> bool {
    ui.add(egui::Slider::new(value, FieldRange::of(field).u32()).text(label).clamping(egui::SliderClamping::Always)).on_hover_text(hint).changed()
}

/// Controls for every `AoParams` field; returns true when one changed. Ranges are the validated ones, so
/// the sliders cannot produce an invalid value.
pub fn params_controls(ui: &mut egui::Ui, p: &mut AoParams, defaults: &AoParams) -> bool {
    let mut changed = false;
    ui.heading("Obscurance");
    changed |= slider_f32(ui, &mut p.radius, "radius", "radius r (m)", "World-space sampling radius");
    changed |= slider_f32(ui, &mut p.sigma, "sigma", "sigma σ", "Strength: higher is darker");
    changed |= slider_f32(ui, &mut p.contrast, "contrast", "contrast k", "Exponent: higher is a sharper transition");
    changed |= slider_u32(ui, &mut p.samples, "samples", "samples s", "Samples per pixel; 0 turns AO off");
    changed |= slider_f32(ui, &mut p.bias, "bias", "bias β (m/m)", "Subtracted as β·|z|: too high offsets obscurance, too low self-shadows");
    changed |= slider_f32(ui, &mut p.epsilon, "epsilon", "epsilon ε (m²)", "Keeps the divide finite");
    changed |= slider_f32(ui, &mut p.max_radius_px, "max_radius_px", "radius clamp (px)", "Largest screen-space radius, for pixels near the camera");
    changed |= slider_u32(ui, &mut p.guard_band_px, "guard_band_px", "guard band (px)", "Extra G-buffer pixels on every side, for samples near the border");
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
    changed |= ui.checkbox(&mut p.lod, "fewer sample bands far away").changed();
    ui.add_enabled_ui(p.lod, |ui| {
        changed |= slider_u32(ui, &mut p.lod_samples_per_band, "lod_samples_per_band", "samples per band", "");
        changed |= slider_u32(ui, &mut p.lod_max_bands, "lod_max_bands", "maximum bands", "");
        changed |= slider_f32(ui, &mut p.lod_band_distance, "lod_band_distance", "band distance (m)", "One band is dropped per this much depth");
    });

    changed |= filter_controls(ui, p);

    if ui.button("Reset to defaults").clicked() {
        *p = *defaults;
        changed = true;
    }
    changed
}

/// The reconstruction filter's width, edge weight and that weight's own controls.
fn filter_controls(ui: &mut egui::Ui, p: &mut AoParams) -> bool {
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
                "plane sharpness",
                "Weight 0 for a tap off the centre's plane by 1/sharpness of its distance (1: 45°); 0 turns it off",
            );
            changed |= slider_f32(
                ui,
                &mut p.filter_normal_sharpness,
                "filter_normal_sharpness",
                "normal sharpness",
                "Normal weight max(0, 1 − sharpness·(1 − n₀·nⱼ)); 8: weight 0 from 29°; 0 turns it off",
            );
            changed |= slider_f32(
                ui,
                &mut p.filter_reach,
                "filter_reach",
                "reach (× r)",
                "Taps farther than reach × r from the centre in 3-D get weight 0; 0 turns it off",
            );
        }
        FilterEdges::Depth => {
            changed |= slider_f32(
                ui,
                &mut p.filter_depth_sharpness,
                "filter_depth_sharpness",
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
