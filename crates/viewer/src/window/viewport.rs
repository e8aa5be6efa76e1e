//! The 3-D view: the live image (or the reference, or the pin against the live view), the split and wipe
//! dividers, the camera's mouse handling, and the timing overlay.

use egui::{Color32, RichText};

use crate::files::output::DisplayImage;
use crate::model::view::View;
use crate::window::compare::CompareMode;
use crate::window::state::UiState;
use crate::window::viewer::{Shown, Viewer};

fn display_image(image: &DisplayImage) -> egui::ColorImage {
    color_image(image.width, image.height, &image.rgba, 4)
}

fn color_image(width: u32, height: u32, rgb_or_rgba: &[u8], channels: usize) -> egui::ColorImage {
    let pixels = rgb_or_rgba.chunks_exact(channels).map(|p| Color32::from_rgb(p[0], p[1], p[2])).collect();
    egui::ColorImage::new([width as usize, height as usize], pixels)
}

/// Uploads the reference (`error` false) or its error map when it changed and returns its texture.
pub(crate) fn reference_texture(ui: &egui::Ui, viewer: &mut Viewer, state: &mut UiState, error: bool) -> Option<egui::TextureId> {
    let job = viewer.measured.reference.as_ref()?;
    let key = (job.generation, error, if error { viewer.last_frame.generation } else { 0 });
    if state.reference_texture.as_ref().map(|(k, _)| *k) != Some(key) {
        let image = if error {
            let (_, map) = viewer.reference_error().ok().flatten()?;
            display_image(map)
        } else {
            let job = viewer.measured.reference.as_ref()?;
            let reference = job.result()?;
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

/// Draws the pin against the live view in `mode` (as `Viewer::shown` decided it).
fn draw_compare(ui: &mut egui::Ui, viewer: &mut Viewer, state: &mut UiState, live: egui::TextureId, mode: CompareMode, rect: egui::Rect) {
    let full = egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0));
    if let Some(pin) = &viewer.measured.pin {
        if state.pin_texture.as_ref().map(|(g, _)| *g) != Some(viewer.compare.pin_generation) {
            let image = display_image(&pin.image);
            state.pin_texture = Some((viewer.compare.pin_generation, ui.ctx().load_texture("ao_pin", image, egui::TextureOptions::LINEAR)));
        }
    }
    let Some(pin) = state.pin_texture.as_ref().map(|(_, t)| t.id()) else { return };
    let painter = ui.painter();
    // On a dark tag, so that it reads over white AO as over a dark view.
    let label = |at: egui::Pos2, align: egui::Align2, text: &str| {
        let galley = painter.layout_no_wrap(text.to_string(), egui::FontId::proportional(18.0), Color32::YELLOW);
        let tag = align.anchor_size(at, galley.size()).expand(4.0);
        painter.rect_filled(tag, 3.0, Color32::from_black_alpha(180));
        painter.galley(tag.min + egui::vec2(4.0, 4.0), galley, Color32::YELLOW);
    };
    match mode {
        CompareMode::Wipe => {
            painter.image(live, rect, full, Color32::WHITE);
            let x = rect.left() + viewer.compare.wipe_at * rect.width();
            let left = egui::Rect::from_min_max(rect.min, egui::pos2(x, rect.bottom()));
            painter.image(pin, left, egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(viewer.compare.wipe_at, 1.0)), Color32::WHITE);
            // Either side of the wipe's line, where the eye already is.
            label(egui::pos2(x - 10.0, rect.bottom() - 60.0), egui::Align2::RIGHT_BOTTOM, "A");
            label(egui::pos2(x + 10.0, rect.bottom() - 60.0), egui::Align2::LEFT_BOTTOM, "live");
        }
        CompareMode::Flick => {
            painter.image(if viewer.compare.flick_pin { pin } else { live }, rect, full, Color32::WHITE);
            label(
                rect.center_bottom() + egui::vec2(0.0, -12.0),
                egui::Align2::CENTER_BOTTOM,
                if viewer.compare.flick_pin { "A (X: live)" } else { "live (X: A)" },
            );
        }
        CompareMode::Difference { .. } => {
            let heat = viewer.compare_with_pin().ok().flatten().and_then(|c| c.heat.as_ref()).map(display_image);
            if let Some(image) = heat {
                let handle = ui.ctx().load_texture("ao_difference", image, egui::TextureOptions::NEAREST);
                ui.painter().image(handle.id(), rect, full, Color32::WHITE);
                state.heat_texture = Some(handle);
            }
        }
        CompareMode::SideBySide => {
            let half = egui::vec2(rect.width() * 0.5, rect.height() * 0.5);
            let top = rect.top() + rect.height() * 0.25;
            let left = egui::Rect::from_min_size(egui::pos2(rect.left(), top), half);
            let right = egui::Rect::from_min_size(egui::pos2(rect.center().x, top), half);
            painter.image(pin, left, full, Color32::WHITE);
            painter.image(live, right, full, Color32::WHITE);
            label(left.left_top() + egui::vec2(6.0, 6.0), egui::Align2::LEFT_TOP, "A");
            label(right.left_top() + egui::vec2(6.0, 6.0), egui::Align2::LEFT_TOP, "live");
        }
        CompareMode::Off => {
            painter.image(live, rect, full, Color32::WHITE);
        }
    }
}

/// Where the divider is grabbed: this many points either side of it.
const DIVIDER_GRAB: f32 = 10.0;

fn divider_id() -> egui::Id {
    egui::Id::unique("ao_split_divider_drag")
}

/// The divider the 3-D view has now, as a fraction of its width: the wipe's when a wipe is shown, else the
/// split view's; and whether it is the wipe's.
fn divider(viewer: &Viewer) -> Option<(f32, bool)> {
    match viewer.shown() {
        Shown::Compare(CompareMode::Wipe) => Some((viewer.compare.wipe_at, true)),
        Shown::Live => viewer.view.split.map(|s| (s, false)),
        _ => None,
    }
}

/// The divider as a line with a grip in the middle, brighter while hovered or dragged.
fn draw_divider(ui: &egui::Ui, rect: egui::Rect, at: f32, active: bool) {
    let x = rect.left() + at * rect.width();
    let colour = if active { Color32::from_rgb(255, 230, 120) } else { Color32::from_rgb(255, 200, 40) };
    let painter = ui.painter();
    painter.vline(x, rect.y_range(), egui::Stroke::new(2.0, colour));
    let grip = egui::Rect::from_center_size(egui::pos2(x, rect.center().y), egui::vec2(14.0, 44.0));
    painter.rect_filled(grip, 4.0, colour);
    for dy in [-8.0, 0.0, 8.0] {
        painter.hline(grip.x_range().shrink(3.0), grip.center().y + dy, egui::Stroke::new(1.0, Color32::from_black_alpha(160)));
    }
}

/// The 3-D view: what `Viewer::shown` says (the live image, the reference or its error, or the pin against
/// the live view), the divider, the legend of coded views, the timing overlay, notices, and camera input.
pub fn view_panel(ui: &mut egui::Ui, viewer: &mut Viewer, state: &mut UiState, texture: Option<egui::TextureId>, clamped: bool) {
    let rect = ui.available_rect_before_wrap();
    let ppp = ui.ctx().pixels_per_point();
    state.view_size_px = (((rect.width() * ppp).round() as u32).max(1), ((rect.height() * ppp).round() as u32).max(1));
    let response = ui.allocate_rect(rect, egui::Sense::click_and_drag());
    let full = egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0));
    let shown = viewer.shown();
    match (shown, texture) {
        (Shown::Reference | Shown::ReferenceError, _) => {
            if let Some(id) = reference_texture(ui, viewer, state, shown == Shown::ReferenceError) {
                ui.painter().image(id, rect, full, Color32::WHITE);
            }
        }
        (Shown::Compare(mode), Some(live)) => draw_compare(ui, viewer, state, live, mode, rect),
        (_, Some(live)) => {
            ui.painter().image(live, rect, full, Color32::WHITE);
        }
        (_, None) => {}
    }

    camera_input(ui, viewer, state, &response, rect);
    if let Some((at, _)) = divider(viewer) {
        let dragging = ui.memory(|m| m.data.get_temp::<bool>(divider_id()).unwrap_or(false));
        let near = response.hover_pos().is_some_and(|p| (p.x - (rect.left() + at * rect.width())).abs() < DIVIDER_GRAB);
        if near || dragging {
            ui.ctx().set_cursor_icon(egui::CursorIcon::ResizeHorizontal);
        }
        draw_divider(ui, rect, at, near || dragging);
        if let (Shown::Live, Some((left, right))) = (viewer.shown(), split_labels(viewer)) {
            // What each side shows, either side of the divider.
            let x = rect.left() + at * rect.width();
            let painter = ui.painter();
            let font = egui::FontId::proportional(14.0);
            // Just above the divider's grip: clear of the overlay (top left) and of a legend (bottom left).
            let y = rect.center().y - 40.0;
            for (text, align, dx) in [(left, egui::Align2::RIGHT_BOTTOM, -10.0), (right, egui::Align2::LEFT_BOTTOM, 10.0)] {
                let galley_rect = painter.text(egui::pos2(x + dx, y), align, &text, font.clone(), Color32::TRANSPARENT);
                painter.rect_filled(galley_rect.expand(3.0), 3.0, Color32::from_black_alpha(170));
                painter.text(egui::pos2(x + dx, y), align, &text, font.clone(), Color32::from_rgb(255, 220, 120));
            }
        }
    }
    legend(ui, viewer, rect);
    if state.show_overlay {
        timing_overlay(ui, viewer, state, rect, clamped);
    }
    notice(ui, viewer, rect);
}

/// The labels of a split view's two sides: each side's view, and its method where the right side runs
/// another one.
fn split_labels(viewer: &Viewer) -> Option<(String, String)> {
    viewer.view.split?;
    let live = viewer.params.method;
    let right_method = viewer.compare.right_method.filter(|m| *m != live);
    // A side names its method only where its view shows AO.
    let side = |view: View, method: ao_core::Method| {
        if right_method.is_some() && (view.needs_ao() || view == View::Lit) {
            format!("{} · {}", view.label(), method.title())
        } else {
            view.label().to_string()
        }
    };
    Some((side(viewer.view.left, live), side(viewer.view.right, right_method.unwrap_or(live))))
}

/// One line of a legend: its parts, each with the colour it names (a swatch drawn before it) or none.
type LegendLine = Vec<(Option<Color32>, String)>;

fn plain(text: impl Into<String>) -> LegendLine {
    vec![(None, text.into())]
}

/// The colour a view's shader writes as `(r, g, b)` (its stored value is the quantity itself).
fn swatch(r: f32, g: f32, b: f32) -> Option<Color32> {
    let level = |c: f32| (c.clamp(0.0, 1.0) * 255.0).round() as u8;
    Some(Color32::from_rgb(level(r), level(g), level(b)))
}

/// The colour key of what is shown, when its colours code something (health, the LOD map, an error or
/// difference map), at the bottom left of the view; a colour named has its swatch beside it.
fn legend(ui: &egui::Ui, viewer: &Viewer, rect: egui::Rect) {
    let views = [Some(viewer.view.left), viewer.view.split.map(|_| viewer.view.right)];
    let mut lines: Vec<LegendLine> = Vec::new();
    match viewer.shown() {
        Shown::ReferenceError => lines.push(plain("live − reference: orange, live lighter; blue, darker; black, equal; full colour at ±0.5")),
        Shown::Compare(CompareMode::Difference { signed, gain }) => lines.push(plain(crate::files::compare::difference_legend(signed, gain))),
        Shown::Live => {
            if views.iter().flatten().any(|v| matches!(v, View::Ao | View::AoRaw | View::Lod | View::BakedAo)) {
                let [r, g, b] = crate::files::output::SKY_IN_GREY_VIEWS;
                lines.push(vec![(Some(Color32::from_rgb(r, g, b)), "the sky: no surface (written white in a saved grey file)".into())]);
            }
            if views.contains(&Some(View::Health)) {
                // The colours of `health` in shaders/shade.wgsl.
                lines.push(vec![
                    (None, "health, the first that holds:".into()),
                    (swatch(1.0, 0.0, 1.0), "bad G-buffer value".into()),
                    (swatch(1.0, 0.15, 0.1), "radius clamped".into()),
                    (swatch(0.15, 0.3, 1.0), "ε dominates".into()),
                    (swatch(1.0, 0.9, 0.1), "16-bit steps exceed β".into()),
                    (swatch(0.1, 0.9, 0.2), "LOD dropped samples".into()),
                    (swatch(1.0, 0.55, 0.1), "the filter keeps no neighbour".into()),
                    (swatch(0.25, 0.25, 0.25), "healthy (grey, lighter facing the camera)".into()),
                ]);
            }
            if views.contains(&Some(View::Depth)) {
                let bounds = viewer.loaded.scene.bounds();
                let (_, far) = viewer.camera().near_far(&bounds);
                let white = viewer.camera().depth_white(&bounds);
                lines.push(plain(format!(
                    "depth: linear, black at the eye · white at {} m ({}) · the sky black",
                    crate::window::params_ui::number_text(f64::from(white)),
                    if white < far { "the scene's farthest point" } else { "the far plane" }
                )));
            }
            if views.contains(&Some(View::Lod)) {
                lines.push(plain(format!(
                    "LOD map: white, every sample evaluated; darker, the share evaluated (black: none); bands of samples drop with depth{}",
                    if viewer.params.lod { "" } else { " (shader LOD is off: every pixel evaluates all its samples)" }
                )));
            }
            if views.contains(&Some(View::BakedAo)) {
                lines.push(plain(format!(
                    "baked AO: the file's occlusion map with its strength, white where a material has none{}",
                    if viewer.loaded.scene.has_occlusion_maps() { "" } else { " (this scene has no occlusion map: all white)" }
                )));
            }
            if views.contains(&Some(View::History)) {
                // The colours of the history view in shaders/shade.wgsl, shaded there by the surface's facing.
                let mut line = vec![
                    (None, "history:".into()),
                    (swatch(0.9, 0.15, 0.1), "one frame (newly seen or started again)".into()),
                    (swatch(0.2, 0.85, 0.3), format!("{} frames (the full history)", viewer.params.temporal_frames)),
                    (swatch(0.05, 0.08, 0.3), "nothing accumulates".into()),
                    (None, "· each lighter where it faces the camera".into()),
                ];
                if viewer.params.temporal == ao_core::Temporal::Off {
                    line.push((None, "(temporal is off: turn it to accumulate)".into()));
                }
                lines.push(line);
            }
        }
        _ => {}
    }
    if lines.is_empty() {
        return;
    }
    let at = rect.left_bottom() + egui::vec2(8.0, -8.0);
    egui::Area::new(egui::Id::unique("ao_legend")).fixed_pos(at).pivot(egui::Align2::LEFT_BOTTOM).constrain_to(rect).interactable(false).show(ui.ctx(), |ui| {
        ui.set_max_width((rect.width() - 16.0).max(80.0));
        egui::Frame::NONE.fill(Color32::from_black_alpha(170)).inner_margin(6.0).corner_radius(4.0).show(ui, |ui| {
            for line in &lines {
                ui.horizontal_wrapped(|ui| {
                    ui.spacing_mut().item_spacing.x = 4.0;
                    for (colour, text) in line {
                        if let Some(c) = colour {
                            let (square, _) = ui.allocate_exact_size(egui::vec2(10.0, 10.0), egui::Sense::hover());
                            ui.painter().rect_filled(square, 2.0, *c);
                        }
                        ui.label(RichText::new(text).color(Color32::WHITE).size(12.0));
                    }
                });
            }
        });
    });
}

/// The last message, at the top right of the view, wrapped to fit it; messages that are not errors go by
/// themselves after a few seconds.
fn notice(ui: &egui::Ui, viewer: &mut Viewer, rect: egui::Rect) {
    if viewer.notice.as_ref().is_some_and(|n| n.expired()) {
        viewer.notice = None;
    }
    let Some(notice) = viewer.notice.clone() else { return };
    if !notice.is_error {
        ui.ctx().request_repaint_after(std::time::Duration::from_secs_f32(crate::window::viewer::NOTICE_SECONDS + 0.1));
    }
    let width = (rect.width() * 0.5).clamp(120.0, 520.0).min(rect.width() - 16.0);
    egui::Area::new(egui::Id::unique("ao_notice")).fixed_pos(rect.right_top() + egui::vec2(-8.0, 8.0)).pivot(egui::Align2::RIGHT_TOP).constrain_to(rect).show(
        ui.ctx(),
        |ui| {
            ui.set_max_width(width);
            let color = if notice.is_error { Color32::from_rgb(200, 40, 40) } else { Color32::from_rgb(40, 90, 160) };
            egui::Frame::NONE.fill(color).inner_margin(6.0).corner_radius(4.0).show(ui, |ui| {
                ui.horizontal_top(|ui| {
                    if ui.button("×").clicked() {
                        viewer.notice = None;
                    }
                    ui.add(egui::Label::new(RichText::new(&notice.text).color(Color32::WHITE)).wrap());
                });
            });
        },
    );
}

/// The camera from the mouse over the 3-D view (orbit, pan, fly, zoom), and the split or wipe divider when
/// the press lands on it: the divider is grabbed at the press (not after the drag threshold), and while it
/// is held the camera does not move.
fn camera_input(ui: &egui::Ui, viewer: &mut Viewer, state: &UiState, response: &egui::Response, rect: egui::Rect) {
    let ppp = ui.ctx().pixels_per_point();
    let (shift, dt) = ui.input(|i| (i.modifiers.shift, i.stable_dt.min(0.1)));
    let delta = response.drag_delta() * ppp;
    let mut moved = false;
    let (pressed, down, origin, pointer) =
        ui.input(|i| (i.pointer.primary_pressed(), i.pointer.primary_down(), i.pointer.press_origin(), i.pointer.interact_pos()));
    if let Some((at, _)) = divider(viewer) {
        let x = rect.left() + at * rect.width();
        if pressed && response.hovered() && origin.is_some_and(|o| rect.contains(o) && (o.x - x).abs() < DIVIDER_GRAB) {
            ui.memory_mut(|m| m.data.insert_temp(divider_id(), true));
        }
    }
    // A drag that ends in this frame still takes the pointer's last position: a move and the release
    // arriving together (a slow frame) left the divider short of where it was let go.
    let dragging_divider = ui.memory(|m| m.data.get_temp::<bool>(divider_id()).unwrap_or(false));
    if !down {
        ui.memory_mut(|m| m.data.remove::<bool>(divider_id()));
    }
    if dragging_divider {
        if let (Some(pos), Some((_, wipe))) = (pointer, divider(viewer)) {
            let at = ((pos.x - rect.left()) / rect.width()).clamp(0.0, 1.0);
            if wipe {
                viewer.compare.wipe_at = at;
            } else {
                viewer.view.split = Some(at);
                viewer.dirty = true;
            }
        }
    } else {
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
}

/// When the overlay's AO time was measured: only a frame that ran the estimate (or cleared it, at s = 0)
/// has its own; one that kept it, reshaped it for a new σ or k, or showed no AO at all, shows the time of
/// the frame that last ran it (the cost of the setting, which σ and k do not change).
fn ao_time_when(times: &[ao_core::gpu::PassTime], samples: u32) -> &'static str {
    let reshaped = times.iter().any(|t| t.pass == ao_core::gpu::Pass::AoReshape && !t.kept);
    match times.iter().find(|t| t.pass == ao_core::gpu::Pass::AoEstimate) {
        Some(t) if !t.kept => "this frame",
        Some(_) if reshaped => "when last estimated (σ/k reshaped this frame)",
        Some(_) => "when last run (kept this frame)",
        None if samples == 0 => "this frame",
        None => "when last run (no AO in this view)",
    }
}

/// What the view shows, in words, for the overlay's first line: the view (both sides of a split), the
/// reference or its error, or the pin's comparison.
fn shown_label(viewer: &Viewer) -> String {
    let live = match viewer.view.split {
        Some(_) => format!("{} | {}", viewer.view.left.label(), viewer.view.right.label()),
        None => viewer.view.left.label().to_string(),
    };
    match viewer.shown() {
        Shown::Live => live,
        Shown::Reference => "the reference (grey)".into(),
        Shown::ReferenceError => "live − reference".into(),
        Shown::Compare(CompareMode::Wipe) => format!("pin | {live} (wipe)"),
        Shown::Compare(CompareMode::Flick) => format!("{live}, flicking with the pin"),
        Shown::Compare(CompareMode::Difference { .. }) => format!("{live} − pin"),
        Shown::Compare(CompareMode::SideBySide | CompareMode::Off) => format!("pin | {live} (side by side)"),
    }
}

/// The timing overlay: each pass's time (or that it was kept), the radius in pixels, the render size and
/// the adapter. It can be dragged anywhere over the view (off the model it covers), and a click folds it
/// to its first line and the AO's (O hides it).
fn timing_overlay(ui: &egui::Ui, viewer: &Viewer, state: &mut UiState, rect: egui::Rect, clamped: bool) {
    let mut lines = vec![format!("frame {:.1} ms · {}", viewer.last_frame.ms, shown_label(viewer))];
    for t in &viewer.last_frame.times {
        if t.kept {
            lines.push(format!("{}: kept from the last frame", t.pass.label()));
        } else {
            lines.push(format!("{}: {:.2} ms", t.pass.label(), t.ms));
        }
    }
    let reads = viewer.params.reads_per_pixel();
    match viewer.last_frame.ao_ms {
        Some((method, ms)) if method == viewer.params.method => {
            let when = ao_time_when(&viewer.last_frame.times, viewer.params.samples);
            lines.push(format!("AO {}: {ms:.2} ms {when}, {reads} reads/px", method.title()))
        }
        _ => lines.push(format!("AO {}: {reads} reads/px", viewer.params.method.title())),
    }
    if let Some((method, ms)) =
        viewer.last_frame.right_ao_ms.filter(|(m, _)| viewer.view.split.is_some() && viewer.compare.right_method == Some(*m) && *m != viewer.params.method)
    {
        lines.push(format!("AO {} (right of the divider): {ms:.2} ms", method.title()));
    }
    if let Some((method, ms)) =
        viewer.measured.pin.as_ref().and_then(|p| p.ao_ms).filter(|_| viewer.measured.compare_mode != crate::window::compare::CompareMode::Off)
    {
        lines.push(format!("pin AO {}: {ms:.2} ms", method.title()));
    }
    // The frames since the camera last moved: what a still view has converged over.
    let frames = viewer.renderer.accumulation.as_ref().map_or(0, |a| a.still_frames());
    lines.extend(crate::window::accumulation::overlay_line(frames, &viewer.params));
    lines.push(format!("radius at target: {:.1} px", viewer.radius_px_at_target()));
    if let Some(t) = viewer.targets() {
        lines.push(format!("render {}x{}", t.width, t.height));
    }
    if viewer.drag.half {
        lines.push(format!("AO at half resolution while the slider moves (frames over {:.0} ms); full on release", viewer.drag.budget_ms));
    }
    lines.push(viewer.renderer.ctx.adapter_description());
    if clamped {
        lines.push("render size clamped to the adapter's texture limit".into());
    }
    if state.overlay_folded {
        // The frame time and the AO line, side by side.
        let ao = lines.iter().find(|l| l.starts_with("AO ")).cloned().unwrap_or_default();
        lines = vec![format!("▸ {} · {ao}", lines[0])];
    } else {
        lines[0] = format!("▾ {}", lines[0]);
    }
    let overlay = egui::Area::new(egui::Id::unique("ao_timing_overlay")).default_pos(rect.left_top() + egui::vec2(8.0, 8.0)).constrain_to(rect).movable(true);
    let mut fold = false;
    overlay.show(ui.ctx(), |ui| {
        ui.set_max_width((rect.width() - 16.0).max(60.0));
        // Dark grey with a faint edge, so it stays visible over a black view (the error and history views).
        let frame = egui::Frame::NONE.fill(Color32::from_rgba_unmultiplied(28, 28, 28, 190)).stroke(egui::Stroke::new(1.0, Color32::from_white_alpha(40)));
        frame.inner_margin(6.0).corner_radius(4.0).show(ui, |ui| {
            for (i, line) in lines.iter().enumerate() {
                let text = RichText::new(line).color(Color32::WHITE).monospace().size(11.0);
                if i == 0 {
                    // The first line folds and unfolds the overlay; the rest of it drags it.
                    let first = ui.add(egui::Label::new(text).selectable(false).sense(egui::Sense::click()));
                    fold |= first.on_hover_text("Click to fold or unfold; drag the overlay to move it; O hides it").clicked();
                } else {
                    ui.add(egui::Label::new(text).selectable(false));
                }
            }
        });
    });
    if fold {
        state.overlay_folded = !state.overlay_folded;
        // Lay the overlay out at its new size before the next press: egui hit-tests an area by the rect
        // of its last frame, and a drag right after the click otherwise fell through to the camera.
        ui.ctx().request_repaint();
    }
}

#[cfg(test)]
mod tests {
    use ao_core::gpu::{Pass, PassTime};

    #[test]
    fn the_ao_time_says_when_it_was_measured() {
        let ran = [PassTime::ran(Pass::GBuffer, 3.0), PassTime::ran(Pass::AoEstimate, 5.0)];
        let kept = [PassTime::ran(Pass::GBuffer, 3.0), PassTime::kept(Pass::AoEstimate)];
        let none = [PassTime::ran(Pass::GBuffer, 3.0), PassTime::ran(Pass::Shade, 1.0)];
        assert_eq!(super::ao_time_when(&ran, 12), "this frame");
        assert_eq!(super::ao_time_when(&kept, 12), "when last run (kept this frame)");
        let reshaped = [PassTime::kept(Pass::AoEstimate), PassTime::ran(Pass::AoReshape, 2.0)];
        assert_eq!(super::ao_time_when(&reshaped, 12), "when last estimated (σ/k reshaped this frame)");
        assert_eq!(super::ao_time_when(&none, 12), "when last run (no AO in this view)");
        assert_eq!(super::ao_time_when(&none, 0), "this frame");
    }
}
