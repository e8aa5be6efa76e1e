//! The 3-D view: the live image (or the reference, or the pin against the live view), the split and wipe
//! dividers, the camera's mouse handling, and the timing overlay.

use egui::{Color32, RichText};

use crate::files::output::DisplayImage;
use crate::window::compare::CompareMode;
use crate::window::state::UiState;
use crate::window::viewer::{ReferenceView, Viewer};

fn display_image(image: &DisplayImage) -> egui::ColorImage {
    color_image(image.width, image.height, &image.rgba, 4)
}

fn color_image(width: u32, height: u32, rgb_or_rgba: &[u8], channels: usize) -> egui::ColorImage {
    let pixels = rgb_or_rgba.chunks_exact(channels).map(|p| Color32::from_rgb(p[0], p[1], p[2])).collect();
    egui::ColorImage::new([width as usize, height as usize], pixels)
}

/// Uploads the reference or its error map when it changed and returns its texture.
pub(crate) fn reference_texture(ui: &egui::Ui, viewer: &Viewer, state: &mut UiState) -> Option<egui::TextureId> {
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

    camera_input(ui, viewer, state, &response, rect);
    timing_overlay(ui, viewer, rect, clamped);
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

/// The camera from the mouse over the 3-D view (orbit, pan, fly, zoom), and the split or wipe divider when
/// a drag starts on it.
fn camera_input(ui: &egui::Ui, viewer: &mut Viewer, state: &UiState, response: &egui::Response, rect: egui::Rect) {
    let ppp = ui.ctx().pixels_per_point();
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
}

/// The timing overlay: each pass's time (or that it was kept), the radius in pixels, the render size and
/// the adapter.
fn timing_overlay(ui: &egui::Ui, viewer: &Viewer, rect: egui::Rect, clamped: bool) {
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
}
