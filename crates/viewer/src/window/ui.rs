//! The egui controls: a side panel with every AO parameter, the views, lighting, presets, files and
//! screenshots; the 3-D view with its timing overlay; and the camera's mouse and keyboard handling.

use std::path::PathBuf;

use ao_core::{AoParams, DepthPrecision, FieldRange, FilterEdges, MAX_FILTER_WIDTH};
use egui::{Color32, RichText};

use crate::files::output::DisplayImage;
use crate::gpu::render::View;
use crate::window::viewer::{CompareMode, ReferenceView, Viewer};

/// What the UI asks the app to do after this frame's UI ran.
#[derive(Clone, Debug, PartialEq)]
pub enum Action {
    OpenPath(PathBuf),
    SavePreset(PathBuf),
    Screenshot,
    FrameAll,
    Pin,
    Flick,
    Quit,
}

/// UI state that is not part of the viewer.
pub struct UiState {
    pub show_panel: bool,
    pub path_text: String,
    pub preset_text: String,
    /// Size in physical pixels of the 3-D view rectangle last frame.
    pub view_size_px: (u32, u32),
    /// The pinned image as an egui texture, and the pin generation it shows.
    pin_texture: Option<(u64, egui::TextureHandle)>,
    heat_texture: Option<egui::TextureHandle>,
    /// The reference (as grey) or its error map, and what it shows: (reference generation, showing error,
    /// live frame generation).
    reference_texture: Option<((u64, bool, u64), egui::TextureHandle)>,
    reference_metrics: Option<crate::files::compare::Metrics>,
    pub reference_kind: ao_truth::Kind,
    pub reference_spp: u32,
    pub fit_budget_ms: f64,
}

impl Default for UiState {
    fn default() -> Self {
        Self {
            show_panel: true,
            path_text: String::new(),
            preset_text: "preset.toml".into(),
            view_size_px: (1, 1),
            pin_texture: None,
            heat_texture: None,
            reference_texture: None,
            reference_metrics: None,
            reference_kind: ao_truth::Kind::Obscurance,
            reference_spp: 128,
            fit_budget_ms: 30.0,
        }
    }
}

impl UiState {
    /// Drops the egui textures made for the pin, the difference and the reference, so they are made again
    /// (after the device, and with it every texture, was lost).
    pub fn forget_textures(&mut self) {
        self.pin_texture = None;
        self.heat_texture = None;
        self.reference_texture = None;
    }
}

fn display_image(image: &DisplayImage) -> egui::ColorImage {
    color_image(image.width, image.height, &image.rgba, 4)
}

fn color_image(width: u32, height: u32, rgb_or_rgba: &[u8], channels: usize) -> egui::ColorImage {
    let pixels = rgb_or_rgba.chunks_exact(channels).map(|p| Color32::from_rgb(p[0], p[1], p[2])).collect();
    egui::ColorImage::new([width as usize, height as usize], pixels)
}

/// The Reference section: trace a ray-traced reference for the view in the background, then show it or
/// the live AO's error against it.
fn reference_controls(ui: &mut egui::Ui, viewer: &mut Viewer, state: &mut UiState) {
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
fn measure_controls(ui: &mut egui::Ui, viewer: &mut Viewer) {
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
    ui.label("Blue: full resolution; orange: half. Yellow: the Pareto front. Ringed: the live setting.");
    if let Some(live) = rows.iter().find(|r| r.setting.is(&viewer.params, viewer.render_scale)) {
        ui.label(format!("Live setting: RMSE {:.4}, filter gain {}", live.rmse, live.setting.gain_text(live.filter_gain)))
            .on_hover_text("Filter gain: the filtered AO's RMSE against this view's 128-sample estimate over the raw AO's (below 1: the filter helps)");
    }
}

/// Fit to reference: under a time budget, the samples, filter width, σ, k and r closest to the reference,
/// shown next to the current settings.
fn fit_controls(ui: &mut egui::Ui, viewer: &mut Viewer, state: &mut UiState) {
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
        let b = |f: &dyn Fn(&(AoParams, f64, f64)) -> String| best.as_ref().map(f).unwrap_or_else(|| "-".into());
        row(ui, "RMSE", format!("{:.4}", start.1), b(&|x| format!("{:.4}", x.1)));
        row(ui, "AO ms", format!("{:.1}", start.2), b(&|x| format!("{:.1}", x.2)));
        row(ui, "samples", start.0.samples.to_string(), b(&|x| x.0.samples.to_string()));
        row(ui, "filter width", start.0.filter_width.to_string(), b(&|x| x.0.filter_width.to_string()));
        row(ui, "σ", format!("{:.3}", start.0.sigma), b(&|x| format!("{:.3}", x.0.sigma)));
        row(ui, "k", format!("{:.3}", start.0.contrast), b(&|x| format!("{:.3}", x.0.contrast)));
        row(ui, "radius", format!("{:.4}", start.0.radius), b(&|x| format!("{:.4}", x.0.radius)));
    });
    if best.is_some() && ui.button("Apply the fitted settings").clicked() {
        viewer.apply_fit();
    }
    if finished && best.is_none() {
        ui.colored_label(Color32::from_rgb(230, 120, 60), "no setting fits the budget");
    }
}

/// Uploads the reference or its error map when it changed and returns its texture.
fn reference_texture(ui: &egui::Ui, viewer: &Viewer, state: &mut UiState) -> Option<egui::TextureId> {
    let job = viewer.reference.as_ref()?;
    let (reference, stale) = viewer.finished_reference()?;
    let error = viewer.reference_view == ReferenceView::Error && !stale;
    let key = (job.generation, error, if error { viewer.frame_generation } else { 0 });
    if state.reference_texture.as_ref().map(|(k, _)| *k) != Some(key) {
        let image = if error {
            let (metrics, map) = viewer.reference_error().ok().flatten()?;
            state.reference_metrics = Some(metrics);
            display_image(&map)
        } else {
            let grey: Vec<u8> = reference
                .values
                .iter()
                .flat_map(|v| {
                    let b = (v.clamp(0.0, 1.0) * 255.0).round() as u8;
                    [b, b, b]
                })
                .collect();
            color_image(job.width, job.height, &grey, 3)
        };
        state.reference_texture = Some((key, ui.ctx().load_texture("ao_reference", image, egui::TextureOptions::NEAREST)));
    }
    state.reference_texture.as_ref().map(|(_, t)| t.id())
}

/// The Compare section: pin, modes, numbers, and the parameters that differ from the pin.
fn compare_controls(ui: &mut egui::Ui, viewer: &mut Viewer, actions: &mut Vec<Action>) {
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
fn slider_f32(ui: &mut egui::Ui, value: &mut f32, field: &str, label: &str, hint: &str) -> bool {
    let range = FieldRange::of(field);
    let r = ui.add(egui::Slider::new(value, range.f32()).logarithmic(range.logarithmic).text(label).clamping(egui::SliderClamping::Always)).on_hover_text(hint);
    r.changed()
}

fn slider_u32(ui: &mut egui::Ui, value: &mut u32, field: &str, label: &str, hint: &str) -> bool {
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

    if ui.button("Reset to defaults").clicked() {
        *p = *defaults;
        changed = true;
    }
    changed
}

fn view_combo(ui: &mut egui::Ui, id: &str, view: &mut View) -> bool {
    let mut changed = false;
    egui::ComboBox::from_id_salt(id).selected_text(view.label()).show_ui(ui, |ui| {
        for v in View::ALL {
            changed |= ui.selectable_value(view, v, v.label()).changed();
        }
    });
    changed
}

/// The side panel. Returns actions for the app.
pub fn side_panel(ui: &mut egui::Ui, viewer: &mut Viewer, state: &mut UiState) -> Vec<Action> {
    let mut actions = Vec::new();
    egui::ScrollArea::vertical().show(ui, |ui| {
        ui.heading("View");
        let mut changed = view_combo(ui, "view_left", &mut viewer.view.left);
        let mut split = viewer.view.split.is_some();
        if ui.checkbox(&mut split, "split view").on_hover_text("Two views side by side; drag the divider").changed() {
            viewer.view.split = split.then_some(0.5);
            if split && viewer.view.left == viewer.view.right {
                viewer.view.left = View::AoRaw;
                viewer.view.right = View::Ao;
            }
            changed = true;
        }
        if let Some(mut at) = viewer.view.split {
            ui.horizontal(|ui| {
                ui.label("right:");
                changed |= view_combo(ui, "view_right", &mut viewer.view.right);
            });
            if ui.add(egui::Slider::new(&mut at, 0.0..=1.0).text("divider")).changed() {
                viewer.view.split = Some(at);
                changed = true;
            }
        }
        if viewer.view.left == View::Health || (viewer.view.split.is_some() && viewer.view.right == View::Health) {
            ui.label("Health, first that holds: magenta bad G-buffer values (treated as open), red radius clamped, blue ε dominates, yellow 16-bit steps exceed β, green LOD dropped samples, grey healthy.");
        }
        changed |= ui.add(egui::Slider::new(&mut viewer.render_scale, 0.25..=1.0).text("render scale")).on_hover_text("Render at a fraction of the view's pixels").changed();
        ui.separator();
        changed |= params_controls(ui, &mut viewer.params, &viewer.default_params);
        ui.separator();

        compare_controls(ui, viewer, &mut actions);
        ui.separator();
        reference_controls(ui, viewer, state);
        measure_controls(ui, viewer);
        fit_controls(ui, viewer, state);
        ui.separator();

        ui.heading("Lighting");
        let l = &mut viewer.renderer.lighting;
        changed |= ui.add(egui::Slider::new(&mut l.exposure, 0.05..=20.0).logarithmic(true).text("exposure")).changed();
        changed |= ui.checkbox(&mut l.sun_enabled, "directional light (not modulated by AO)").changed();
        ui.add_enabled_ui(l.sun_enabled, |ui| {
            let mut dir = glam::Vec3::from(l.sun_direction);
            let (mut az, mut el) = (dir.x.atan2(dir.z).to_degrees(), dir.y.clamp(-1.0, 1.0).asin().to_degrees());
            let a = ui.add(egui::Slider::new(&mut az, -180.0..=180.0).text("azimuth (°)")).changed();
            let e = ui.add(egui::Slider::new(&mut el, -10.0..=90.0).text("elevation (°)")).changed();
            if a || e {
                let (az, el) = (az.to_radians(), el.to_radians());
                dir = glam::Vec3::new(el.cos() * az.sin(), el.sin(), el.cos() * az.cos());
                l.sun_direction = dir.to_array();
                changed = true;
            }
            let mut intensity = l.sun_color[0] / 1.0;
            if ui.add(egui::Slider::new(&mut intensity, 0.0..=20.0).text("intensity")).changed() {
                l.sun_color = [intensity, intensity * 0.95, intensity * 0.875];
                changed = true;
            }
        });
        ui.label(format!("environment: {}", viewer.renderer.environment_name));
        if viewer.environment_path.is_some() && ui.button("Use the procedural sky").clicked() {
            viewer.procedural_environment();
        }
        ui.separator();

        ui.heading("Camera");
        if ui.button("Frame all (F)").clicked() {
            actions.push(Action::FrameAll);
        }
        let mut fov = viewer.controller.fov_y_deg;
        if ui.add(egui::Slider::new(&mut fov, 5.0..=120.0).text("field of view (°)")).changed() {
            viewer.controller.fov_y_deg = fov;
            changed = true;
        }
        let names: Vec<String> = viewer.scene.cameras.iter().map(|c| c.name.clone()).collect();
        for (i, name) in names.iter().enumerate() {
            if ui.button(format!("Camera: {name}")).clicked() {
                viewer.use_scene_camera(i);
            }
        }
        ui.label("Orbit: left drag. Pan: middle drag or shift + left drag. Zoom: wheel. Fly: right drag + W A S D (Q/E down/up).");
        ui.separator();

        ui.heading("Files");
        ui.label("Path of a scene (.gltf, .glb), preset or recipe (.toml), screenshot (.png) or environment (.hdr); files can also be dropped on the window.");
        ui.text_edit_singleline(&mut state.path_text);
        ui.horizontal(|ui| {
            if ui.button("Open").clicked() && !state.path_text.trim().is_empty() {
                actions.push(Action::OpenPath(PathBuf::from(state.path_text.trim())));
            }
            if ui.button("Built-in scene").clicked() {
                actions.push(Action::OpenPath(PathBuf::from("builtin")));
            }
        });
        ui.horizontal(|ui| {
            ui.text_edit_singleline(&mut state.preset_text);
            if ui.button("Save preset").clicked() {
                actions.push(Action::SavePreset(PathBuf::from(state.preset_text.trim())));
            }
        });
        let presets_dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/presets");
        if let Ok(entries) = std::fs::read_dir(&presets_dir) {
            let mut files: Vec<PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).filter(|p| p.extension().is_some_and(|e| e == "toml")).collect();
            files.sort();
            egui::ComboBox::from_id_salt("shipped_presets").selected_text("Shipped presets").show_ui(ui, |ui| {
                for f in files {
                    let name = f.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
                    if ui.selectable_label(false, name).clicked() {
                        actions.push(Action::OpenPath(f.clone()));
                    }
                }
            });
        }
        if ui.button("Screenshot (F12)").clicked() {
            actions.push(Action::Screenshot);
        }
        ui.label(format!("Screenshots go to {}", viewer.screenshot_dir.display()));
        if ui.button("Quit").clicked() {
            actions.push(Action::Quit);
        }
        if changed {
            viewer.dirty = true;
        }
    });
    actions
}

/// Draws the live view, or the live view against the pin in the chosen compare mode.
fn draw_view(ui: &mut egui::Ui, viewer: &mut Viewer, state: &mut UiState, texture: Option<egui::TextureId>, rect: egui::Rect) {
    let full = egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0));
    let painter = ui.painter();
    let Some(live) = texture else { return };
    if let Some(pin) = &viewer.pin {
        if state.pin_texture.as_ref().map(|(g, _)| *g) != Some(viewer.pin_generation) {
            let image = display_image(&pin.image);
            state.pin_texture = Some((viewer.pin_generation, ui.ctx().load_texture("ao_pin", image, egui::TextureOptions::LINEAR)));
        }
    }
    let pinned = state.pin_texture.as_ref().map(|(_, t)| t.id());
    let mismatch = viewer.pin_mismatch();
    let mode = match (viewer.pin.is_some(), viewer.compare_mode, &mismatch) {
        (false, _, _) => CompareMode::Off,
        // Another camera: only side by side makes sense.
        (true, CompareMode::Wipe | CompareMode::Flick | CompareMode::Difference { .. }, Some(_)) => CompareMode::SideBySide,
        (true, m, _) => m,
    };
    match (mode, pinned) {
        (CompareMode::Wipe, Some(pin)) => {
            painter.image(live, rect, full, Color32::WHITE);
            let x = rect.left() + viewer.wipe_at * rect.width();
            let left = egui::Rect::from_min_max(rect.min, egui::pos2(x, rect.bottom()));
            painter.image(pin, left, egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(viewer.wipe_at, 1.0)), Color32::WHITE);
            painter.vline(x, rect.y_range(), egui::Stroke::new(1.5, Color32::from_rgb(255, 200, 40)));
            painter.text(rect.left_bottom() + egui::vec2(8.0, -60.0), egui::Align2::LEFT_BOTTOM, "A", egui::FontId::proportional(18.0), Color32::YELLOW);
            painter.text(rect.right_bottom() + egui::vec2(-8.0, -60.0), egui::Align2::RIGHT_BOTTOM, "live", egui::FontId::proportional(18.0), Color32::YELLOW);
        }
        (CompareMode::Flick, Some(pin)) => {
            painter.image(if viewer.flick_pin { pin } else { live }, rect, full, Color32::WHITE);
            let label = if viewer.flick_pin { "A (X: live)" } else { "live (X: A)" };
            painter.text(rect.right_top() + egui::vec2(-8.0, 8.0), egui::Align2::RIGHT_TOP, label, egui::FontId::proportional(18.0), Color32::YELLOW);
        }
        (CompareMode::Difference { .. }, Some(_)) => {
            let heat = viewer.compare_with_pin().ok().flatten().and_then(|c| c.heat.clone());
            if let Some(map) = heat {
                let handle = ui.ctx().load_texture("ao_difference", display_image(&map), egui::TextureOptions::NEAREST);
                ui.painter().image(handle.id(), rect, full, Color32::WHITE);
                state.heat_texture = Some(handle);
            }
        }
        (CompareMode::SideBySide, Some(pin)) => {
            let half = egui::vec2(rect.width() * 0.5, rect.height() * 0.5);
            let top = rect.top() + rect.height() * 0.25;
            let left = egui::Rect::from_min_size(egui::pos2(rect.left(), top), half);
            let right = egui::Rect::from_min_size(egui::pos2(rect.center().x, top), half);
            painter.image(pin, left, full, Color32::WHITE);
            painter.image(live, right, full, Color32::WHITE);
            painter.text(left.left_top() + egui::vec2(6.0, 6.0), egui::Align2::LEFT_TOP, "A", egui::FontId::proportional(18.0), Color32::YELLOW);
            painter.text(right.left_top() + egui::vec2(6.0, 6.0), egui::Align2::LEFT_TOP, "live", egui::FontId::proportional(18.0), Color32::YELLOW);
        }
        _ => {
            painter.image(live, rect, full, Color32::WHITE);
        }
    }
}

fn divider_id() -> egui::Id {
    egui::Id::unique("ao_split_divider_drag")
}

/// The 3-D view: the rendered image, the timing overlay, notices, and camera input.
pub fn view_panel(ui: &mut egui::Ui, viewer: &mut Viewer, state: &mut UiState, texture: Option<egui::TextureId>, clamped: bool) {
    let rect = ui.available_rect_before_wrap();
    let ppp = ui.ctx().pixels_per_point();
    state.view_size_px = (((rect.width() * ppp).round() as u32).max(1), ((rect.height() * ppp).round() as u32).max(1));
    let response = ui.allocate_rect(rect, egui::Sense::click_and_drag());
    let reference = if viewer.reference_view == ReferenceView::Off { None } else { reference_texture(ui, viewer, state) };
    match reference {
        Some(id) => {
            ui.painter().image(id, rect, egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0)), Color32::WHITE);
        }
        None => draw_view(ui, viewer, state, texture, rect),
    }

    // Camera input.
    let (shift, dt) = ui.input(|i| (i.modifiers.shift, i.stable_dt.min(0.1)));
    let delta = response.drag_delta() * ppp;
    let mut moved = false;
    let wipe = viewer.pin.is_some() && viewer.compare_mode == CompareMode::Wipe && viewer.pin_mismatch().is_none();
    let divider = if wipe { Some(viewer.wipe_at) } else { viewer.view.split };
    if let Some(split) = divider {
        // Dragging near the divider (the split view's, or the wipe's) moves it.
        let divider_x = rect.left() + split * rect.width();
        if response.dragged_by(egui::PointerButton::Primary) {
            if let Some(pos) = response.interact_pointer_pos() {
                if (response.drag_started() && (pos.x - divider_x).abs() < 6.0) || ui.memory(|m| m.data.get_temp::<bool>(divider_id()).unwrap_or(false)) {
                    ui.memory_mut(|m| m.data.insert_temp(divider_id(), true));
                    let at = ((pos.x - rect.left()) / rect.width()).clamp(0.0, 1.0);
                    if wipe {
                        viewer.wipe_at = at;
                    } else {
                        viewer.view.split = Some(at);
                        viewer.dirty = true;
                    }
                }
            }
        } else {
            ui.memory_mut(|m| m.data.remove::<bool>(divider_id()));
        }
    }
    let dragging_divider = ui.memory(|m| m.data.get_temp::<bool>(divider_id()).unwrap_or(false));
    if !dragging_divider {
        if response.dragged_by(egui::PointerButton::Primary) && !shift {
            viewer.controller.orbit(delta.x, delta.y);
            moved |= delta != egui::Vec2::ZERO;
        }
        if response.dragged_by(egui::PointerButton::Middle) || (response.dragged_by(egui::PointerButton::Primary) && shift) {
            viewer.controller.pan(delta.x, delta.y, state.view_size_px.1 as f32);
            moved |= delta != egui::Vec2::ZERO;
        }
    }
    if response.dragged_by(egui::PointerButton::Secondary) {
        viewer.controller.look(delta.x, delta.y);
        let keys = ui.input(|i| {
            let k = |key| if i.key_down(key) { 1.0 } else { 0.0 };
            (k(egui::Key::W) - k(egui::Key::S), k(egui::Key::D) - k(egui::Key::A), k(egui::Key::E) - k(egui::Key::Q))
        });
        if keys != (0.0, 0.0, 0.0) {
            viewer.controller.fly(keys.0, keys.1, keys.2, dt);
            ui.ctx().request_repaint();
        }
        moved = true;
    }
    if response.hovered() {
        let scroll = ui.input(|i| i.smooth_scroll_delta.y);
        if scroll != 0.0 {
            viewer.controller.zoom(scroll / 50.0);
            moved = true;
        }
    }
    if moved {
        viewer.dirty = true;
    }

    // Overlay: timings, adapter, radius on screen.
    let mut lines = vec![format!("frame {:.1} ms", viewer.frame_ms)];
    for t in &viewer.last_times {
        if t.kept {
            lines.push(format!("{}: kept from the last frame", t.pass.label()));
        } else {
            lines.push(format!("{}: {:.2} ms", t.pass.label(), t.ms));
        }
    }
    lines.push(format!("radius at target: {:.1} px", viewer.radius_px_at_target()));
    if let Some(t) = viewer.targets() {
        lines.push(format!("render {}x{}", t.width, t.height));
    }
    lines.push(viewer.renderer.ctx.adapter_description());
    if clamped {
        lines.push("render size clamped to the adapter's texture limit".into());
    }
    let overlay = egui::Area::new(egui::Id::unique("ao_timing_overlay")).fixed_pos(rect.left_top() + egui::vec2(8.0, 8.0)).interactable(false);
    overlay.show(ui.ctx(), |ui| {
        egui::Frame::NONE.fill(Color32::from_black_alpha(150)).inner_margin(6.0).corner_radius(4.0).show(ui, |ui| {
            for line in &lines {
                ui.label(RichText::new(line).color(Color32::WHITE).monospace().size(11.0));
            }
        });
    });
    if let Some(notice) = viewer.notice.clone() {
        egui::Area::new(egui::Id::unique("ao_notice")).fixed_pos(rect.left_bottom() + egui::vec2(8.0, -40.0)).show(ui.ctx(), |ui| {
            let color = if notice.is_error { Color32::from_rgb(200, 40, 40) } else { Color32::from_rgb(40, 90, 160) };
            egui::Frame::NONE.fill(color).inner_margin(6.0).corner_radius(4.0).show(ui, |ui| {
                ui.horizontal(|ui| {
                    ui.label(RichText::new(&notice.text).color(Color32::WHITE));
                    if ui.button("×").clicked() {
                        viewer.notice = None;
                    }
                });
            });
        });
    }
}

/// Keyboard shortcuts that work anywhere: F frames all, F12 takes a screenshot, Tab hides the panel.
pub fn shortcuts(ctx: &egui::Context, state: &mut UiState) -> Vec<Action> {
    let mut actions = Vec::new();
    if ctx.egui_wants_keyboard_input() {
        return actions;
    }
    ctx.input(|i| {
        if i.key_pressed(egui::Key::F12) {
            actions.push(Action::Screenshot);
        }
        if i.key_pressed(egui::Key::F) && !i.pointer.secondary_down() {
            actions.push(Action::FrameAll);
        }
        if i.key_pressed(egui::Key::Tab) {
            state.show_panel = !state.show_panel;
        }
        if i.key_pressed(egui::Key::P) {
            actions.push(Action::Pin);
        }
        if i.key_pressed(egui::Key::X) {
            actions.push(Action::Flick);
        }
    });
    actions
}
