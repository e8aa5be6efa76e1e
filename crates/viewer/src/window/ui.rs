//! The egui controls: the side panel (its sections are in `panels`) with the views, lighting, presets, files
//! and screenshots, and the keyboard shortcuts. The 3-D view is in `viewport`.

use std::path::PathBuf;

use crate::gpu::render::View;
use crate::window::panels::{compare_controls, fit_controls, lit_reference_controls, measure_controls, reference_controls, view_combo};
use crate::window::params_ui::params_controls;
use crate::window::state::{Action, UiState};
use crate::window::viewer::Viewer;

/// The open file dialog, drawn over everything; its choice becomes an action.
pub fn file_dialog(ctx: &egui::Context, state: &mut UiState) -> Vec<Action> {
    use crate::window::dialog::{Outcome, Purpose};
    let Some(dialog) = state.dialog.as_mut() else { return Vec::new() };
    match dialog.show(ctx) {
        Outcome::StillOpen => Vec::new(),
        Outcome::Cancelled => {
            state.dialog = None;
            Vec::new()
        }
        Outcome::Chosen(path) => {
            let purpose = dialog.purpose;
            state.dialog = None;
            vec![match purpose {
                Purpose::Open => Action::OpenPath(path),
                Purpose::SavePreset => Action::SavePreset(path),
                Purpose::SaveScreenshot => Action::ScreenshotTo(path),
            }]
        }
    }
}

/// The side panel. Returns actions for the app.
pub fn side_panel(ui: &mut egui::Ui, viewer: &mut Viewer, state: &mut UiState) -> Vec<Action> {
    let mut actions = Vec::new();
    // A panel narrower than its rows (a small window gives it less than 415 points) scrolls sideways too,
    // so every control can still be reached.
    let narrow = ui.available_width() < 390.0;
    egui::ScrollArea::new([narrow, true]).show(ui, |ui| {
        let mut changed = view_section(ui, viewer);
        ui.separator();
        changed |= params_controls(ui, &mut viewer.params, &viewer.loaded.default_params, &mut viewer.sigma_follows_radius);
        drag_budget_control(ui, viewer);
        ui.separator();
        compare_controls(ui, viewer, &mut actions);
        ui.separator();
        reference_controls(ui, viewer, state);
        lit_reference_controls(ui, viewer, state);
        measure_controls(ui, viewer);
        fit_controls(ui, viewer, state);
        ui.separator();
        changed |= lighting_section(ui, viewer);
        ui.separator();
        changed |= camera_section(ui, viewer, &mut actions);
        ui.separator();
        changed |= path_section(ui, viewer);
        ui.separator();
        if viewer.loaded.scene.animation.is_some() {
            animation_section(ui, viewer);
            ui.separator();
        }
        files_section(ui, viewer, state, &mut actions);
        ui.separator();
        help_section(ui);
        if changed {
            viewer.dirty = true;
        }
    });
    actions
}

/// How slow a frame may be before dragging a slider drops the AO to half resolution until the release.
fn drag_budget_control(ui: &mut egui::Ui, viewer: &mut Viewer) {
    ui.add(egui::Slider::new(&mut viewer.drag.budget_ms, 0.0..=1000.0).text("half-res drag over (ms)").update_while_editing(false))
        .on_hover_text(
            "While a slider of this panel moves an AO parameter and full-resolution frames take longer than this, the AO renders at half resolution, so the view keeps up with the hand (the overlay says so); releasing the slider renders full resolution again. A drag of σ or k alone reshapes the kept estimate instead of sampling, and is judged by its own frames. 0: never.",
        );
}

/// The views, the split and the render scale; returns whether the frame must be redrawn.
fn view_section(ui: &mut egui::Ui, viewer: &mut Viewer) -> bool {
    ui.heading("View");
    let mut left = viewer.view.left;
    let mut changed = false;
    if view_combo(ui, "view_left", &mut left) {
        // Choosing a view shows it, whatever the Reference section showed.
        viewer.show_view(left);
        changed = true;
    }
    let mut split = viewer.view.split.is_some();
    if ui.checkbox(&mut split, "split view").on_hover_text("Two views side by side; drag the divider by its handle").changed() {
        viewer.view.split = split.then_some(0.5);
        // The main view stays; the right side gets the other of filtered and raw AO when it would repeat it.
        if split && viewer.view.left == viewer.view.right {
            viewer.view.right = if viewer.view.left == View::AoRaw { View::Ao } else { View::AoRaw };
        }
        changed = true;
    }
    if let Some(mut at) = viewer.view.split {
        ui.horizontal(|ui| {
            ui.label("right:");
            changed |= view_combo(ui, "view_right", &mut viewer.view.right);
        });
        ui.horizontal(|ui| {
            ui.label("right method:");
            let current = viewer.compare.right_method;
            let name = |m: Option<ao_core::Method>| m.map_or("the same", |m| m.title());
            egui::ComboBox::from_id_salt("right_method").selected_text(name(current)).show_ui(ui, |ui| {
                for choice in std::iter::once(None).chain(ao_core::Method::ALL.map(Some)) {
                    if ui.selectable_value(&mut viewer.compare.right_method, choice, name(choice)).changed() {
                        changed = true;
                    }
                }
            });
        })
        .response
        .on_hover_text("Right of the divider, the same views with another method and the parameters they share: two methods on one frame");
        if ui.add(egui::Slider::new(&mut at, 0.0..=1.0).text("divider").update_while_editing(false)).changed() {
            viewer.view.split = Some(at);
            changed = true;
        }
    }
    // Each coded view's key is drawn over the view itself (`viewport::legend`), not here, so that choosing a
    // view does not move the controls below.
    // One row, so that the controls below stay where they are.
    ui.horizontal(|ui| {
        changed |= ui
            .checkbox(&mut viewer.renderer.back_faces, "draw back faces")
            .on_hover_text("Single-sided surfaces are culled from behind, as glTF asks; drawn, an open shell seen from inside shows its inner surface (and its AO) instead of what lies beyond")
            .changed();
        changed |= ui
            .checkbox(&mut viewer.renderer.ao_normal_maps, "AO reads normal maps")
            .on_hover_text("The AO reads the normal-mapped normal where a material has a normal map, for detail the mesh lacks; off (the default), the geometric normal, which the ray-traced references integrate around and which measured closer to them (docs/gltf-support.md)")
            .changed();
    });
    changed |= ui
        .add(egui::Slider::new(&mut viewer.render_scale, 0.25..=1.0).text("render scale").update_while_editing(false))
        .on_hover_text("Render at a fraction of the view's pixels")
        .changed();
    changed
}

/// Exposure, the directional light and the environment; returns whether the frame must be redrawn.
fn lighting_section(ui: &mut egui::Ui, viewer: &mut Viewer) -> bool {
    let mut changed = false;
    ui.heading("Lighting");
    let l = &mut viewer.renderer.lighting;
    changed |= ui.add(egui::Slider::new(&mut l.exposure, 0.05..=20.0).logarithmic(true).text("exposure").update_while_editing(false)).changed();
    changed |= ui.checkbox(&mut l.sun_enabled, "directional light (not modulated by AO)").changed();
    ui.add_enabled_ui(l.sun_enabled, |ui| {
        let mut dir = glam::Vec3::from(l.sun_direction);
        let (mut az, mut el) = (dir.x.atan2(dir.z).to_degrees(), dir.y.clamp(-1.0, 1.0).asin().to_degrees());
        let a = ui
            .add(egui::Slider::new(&mut az, -180.0..=180.0).text("azimuth (°)").custom_formatter(|v, _| format!("{v:.1}")).update_while_editing(false))
            .changed();
        let e = ui
            .add(egui::Slider::new(&mut el, -10.0..=90.0).text("elevation (°)").custom_formatter(|v, _| format!("{v:.1}")).update_while_editing(false))
            .changed();
        if a || e {
            let (az, el) = (az.to_radians(), el.to_radians());
            dir = glam::Vec3::new(el.cos() * az.sin(), el.sin(), el.cos() * az.cos());
            l.sun_direction = dir.to_array();
            changed = true;
        }
        let mut intensity = l.sun_color[0] / 1.0;
        if ui.add(egui::Slider::new(&mut intensity, 0.0..=20.0).text("intensity").update_while_editing(false)).changed() {
            l.sun_color = [intensity, intensity * 0.95, intensity * 0.875];
            changed = true;
        }
    });
    ui.label(format!("environment: {}", viewer.renderer.environment().name));
    if viewer.loaded.environment_path.is_some() && ui.button("Use the procedural sky").clicked() {
        viewer.procedural_environment();
    }
    changed
}

/// Frame all, the field of view and the scene's own cameras; returns whether the frame must be redrawn.
fn camera_section(ui: &mut egui::Ui, viewer: &mut Viewer, actions: &mut Vec<Action>) -> bool {
    let mut changed = false;
    ui.heading("Camera");
    let own: Vec<String> = viewer.loaded.scene.cameras.iter().map(|c| c.name.clone()).collect();
    let shipped = crate::files::shipped::cameras_for(&viewer.loaded.source);
    ui.horizontal(|ui| {
        if ui.button("Frame all (F)").clicked() {
            actions.push(Action::FrameAll);
        }
        egui::ComboBox::from_id_salt("cameras").selected_text(format!("Cameras ({})", own.len() + shipped.len())).show_ui(ui, |ui| {
            if own.is_empty() && shipped.is_empty() {
                ui.label("this scene has no cameras of its own, and none is shipped for it");
            }
            for (i, name) in own.iter().enumerate() {
                if ui.selectable_label(false, format!("{name} (the scene's)")).clicked() {
                    viewer.use_scene_camera(i);
                }
            }
            for (name, path) in &shipped {
                if ui.selectable_label(false, format!("{name} (assets/cameras)")).clicked() {
                    actions.push(Action::OpenPath(path.clone()));
                }
            }
        });
    });
    let mut orthographic = viewer.controller.projection == crate::model::camera::ProjectionKind::Orthographic;
    if ui.checkbox(&mut orthographic, "orthographic (numpad 5)").on_hover_text("Parallel camera rays; the view keeps its height at the target").changed() {
        let message = viewer.toggle_projection();
        viewer.report(Ok(message));
        changed = true;
    }
    if orthographic {
        let scale = viewer.controller.scale;
        let mut height = viewer.controller.ortho_height;
        let range = (scale * 1e-4)..=(scale * 100.0);
        if ui
            .add(egui::Slider::new(&mut height, range).logarithmic(true).text("view height (m)").update_while_editing(false))
            .on_hover_text("The wheel zooms it")
            .changed()
        {
            viewer.controller.ortho_height = height;
            changed = true;
        }
    } else {
        let mut fov = viewer.controller.fov_y_deg;
        if ui.add(egui::Slider::new(&mut fov, 5.0..=120.0).text("field of view (°)").update_while_editing(false)).changed() {
            viewer.controller.fov_y_deg = fov;
            changed = true;
        }
    }
    ui.label("Orbit: left drag. Pan: middle drag or shift + left drag. Zoom: wheel. Fly: right drag + W A S D (Q/E down/up).");
    changed
}

/// Opening files, saving presets, the shipped presets and screenshots.
fn files_section(ui: &mut egui::Ui, viewer: &mut Viewer, state: &mut UiState, actions: &mut Vec<Action>) {
    ui.heading("Files");
    // Wrapped: at the panel's default width the third button went past its edge.
    ui.horizontal_wrapped(|ui| {
        use crate::window::dialog::Purpose;
        if ui.button("Open… (Ctrl+O)").clicked() {
            actions.push(Action::OpenDialog(Purpose::Open));
        }
        if ui.button("Save preset… (Ctrl+S)").clicked() {
            actions.push(Action::OpenDialog(Purpose::SavePreset));
        }
        if ui.button("Save screenshot as…").on_hover_text("Ctrl+Shift+S").clicked() {
            actions.push(Action::OpenDialog(Purpose::SaveScreenshot));
        }
    });
    let recent = state.recent.existing();
    if !recent.is_empty() {
        egui::ComboBox::from_id_salt("recent_files").selected_text("Recent files").show_ui(ui, |ui| {
            for file in recent {
                if ui.selectable_label(false, file.display().to_string()).clicked() {
                    actions.push(Action::OpenPath(file));
                }
            }
        });
    }
    ui.label("Path of a scene (.gltf, .glb), preset or recipe (.toml), camera or camera path (.toml), screenshot (.png) or environment (.hdr); Enter opens it. Files can also be dropped on the window.");
    let path = ui.text_edit_singleline(&mut state.path_text);
    let entered = path.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
    ui.horizontal(|ui| {
        if (ui.button("Open").clicked() || entered) && !state.path_text.trim().is_empty() {
            actions.push(Action::OpenPath(PathBuf::from(state.path_text.trim())));
        }
        if ui.button("Built-in scene").clicked() {
            actions.push(Action::OpenPath(PathBuf::from(crate::model::scene::SceneSource::BUILTIN)));
        }
    });
    ui.horizontal(|ui| {
        let field = ui.text_edit_singleline(&mut state.preset_text);
        let entered = field.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
        if ui.button("Save preset").clicked() || entered {
            actions.push(Action::SavePreset(PathBuf::from(state.preset_text.trim())));
        }
    });
    let presets = crate::files::shipped::list("presets");
    if !presets.is_empty() {
        egui::ComboBox::from_id_salt("shipped_presets").selected_text("Shipped presets").show_ui(ui, |ui| {
            for (name, path) in presets {
                if ui.selectable_label(false, name).clicked() {
                    actions.push(Action::OpenPath(path));
                }
            }
        });
    }
    if ui.button("Screenshot (F12)").on_hover_text("Saves what the 3-D view shows, without the panel, with its recipe").clicked() {
        actions.push(Action::Screenshot);
    }
    ui.horizontal(|ui| {
        ui.label("folder");
        let mut folder = viewer.screenshots.dir.display().to_string();
        if ui.text_edit_singleline(&mut folder).changed() {
            viewer.screenshots.dir = PathBuf::from(folder);
        }
    });
    let full = std::path::absolute(&viewer.screenshots.dir).unwrap_or_else(|_| viewer.screenshots.dir.clone());
    ui.horizontal_wrapped(|ui| {
        ui.label(format!("Screenshots go to {}", full.display()));
        if full.is_dir() && ui.button("Open folder").clicked() {
            let opened = std::process::Command::new("xdg-open").arg(&full).spawn();
            viewer.report(opened.map(|_| format!("opened {}", full.display())).map_err(|e| anyhow::anyhow!("cannot open {} (xdg-open: {e})", full.display())));
        }
    });
    if ui.button("Quit").clicked() {
        actions.push(Action::Quit);
    }
}

/// Every shortcut, as the README lists them.
fn help_section(ui: &mut egui::Ui) {
    egui::CollapsingHeader::new("Keyboard and mouse").default_open(false).show(ui, |ui| {
        // Rows that wrap at the panel's width: a grid's cells do not, and widened the panel for good.
        for (keys, what) in SHORTCUTS {
            ui.horizontal_wrapped(|ui| {
                ui.monospace(keys);
                ui.label(what);
            });
        }
        ui.label("Shortcuts work whatever has the focus, except while a text field is being edited.");
    });
}

/// Every keyboard shortcut, as (keys, what they do): listed in the panel's help and the README.
pub const SHORTCUTS: [(&str, &str); 18] = [
    ("Tab", "hide or show the side panel"),
    ("F", "frame all: the whole scene in view"),
    ("1 … 9, 0, -", "show a view: lit, environment only, AO filtered, AO raw, normals, depth, LOD map, health, history, baked AO, lit with baked AO only"),
    ("P", "pin the current view as A"),
    ("X", "flick between A and the live view"),
    ("T", "trace a reference for this view"),
    ("R", "show the live view, the reference, its error, in turn"),
    ("M", "measure speed against accuracy (needs a current reference)"),
    ("O", "hide or show the timing overlay"),
    ("numpad 5", "perspective or orthographic"),
    ("F12", "save a screenshot of what the view shows, with its recipe"),
    ("Ctrl+O", "open a file (dialog)"),
    ("Ctrl+S", "save the parameters as a preset (dialog)"),
    ("Ctrl+Shift+S", "save a screenshot as (dialog)"),
    ("Shift + drag on a slider", "fine adjustment"),
    ("left drag / shift + left or middle drag", "orbit / pan"),
    ("wheel", "zoom"),
    ("right drag + W A S D, Q/E", "fly, down/up"),
];

/// Keyboard shortcuts: they work whatever has the keyboard focus, unless a text field is being edited
/// (Tab is taken before egui sees it, in the app, so that it never moves the focus instead).
pub fn shortcuts(ctx: &egui::Context, state: &mut UiState) -> Vec<Action> {
    let mut actions = Vec::new();
    if ctx.text_edit_focused() || state.dialog.is_some() {
        return actions;
    }
    // The dialogs' shortcuts, by the modifiers each key event carried (a frame can hold the whole press
    // and release of Ctrl, so the frame's final modifiers may be none). Ctrl+Shift+S before Ctrl+S.
    ctx.input_mut(|i| {
        use crate::window::dialog::Purpose;
        use egui::{Key, KeyboardShortcut, Modifiers};
        if i.consume_shortcut(&KeyboardShortcut::new(Modifiers::COMMAND | Modifiers::SHIFT, Key::S)) {
            actions.push(Action::OpenDialog(Purpose::SaveScreenshot));
        } else if i.consume_shortcut(&KeyboardShortcut::new(Modifiers::COMMAND, Key::S)) {
            actions.push(Action::OpenDialog(Purpose::SavePreset));
        } else if i.consume_shortcut(&KeyboardShortcut::new(Modifiers::COMMAND, Key::O)) {
            actions.push(Action::OpenDialog(Purpose::Open));
        }
    });
    if !actions.is_empty() {
        return actions;
    }
    ctx.input(|i| {
        if i.modifiers.command || i.modifiers.alt {
            return;
        }
        let pressed = |key| i.key_pressed(key);
        if pressed(egui::Key::F12) {
            actions.push(Action::Screenshot);
        }
        if pressed(egui::Key::F) && !i.pointer.secondary_down() {
            actions.push(Action::FrameAll);
        }
        if pressed(egui::Key::P) {
            actions.push(Action::Pin);
        }
        if pressed(egui::Key::X) {
            actions.push(Action::Flick);
        }
        if pressed(egui::Key::T) {
            actions.push(Action::TraceReference);
        }
        if pressed(egui::Key::R) {
            actions.push(Action::CycleReference);
        }
        if pressed(egui::Key::M) {
            actions.push(Action::Measure);
        }
        if pressed(egui::Key::O) {
            state.show_overlay = !state.show_overlay;
        }
        for view in View::ALL {
            if egui::Key::from_name(view.key()).is_some_and(pressed) {
                actions.push(Action::ShowView(view));
            }
        }
    });
    actions
}

/// The Camera path section (`window::player`): keys from the current camera, play, pause, scrub, save and
/// open; true when the view's camera changed.
fn path_section(ui: &mut egui::Ui, viewer: &mut Viewer) -> bool {
    let mut moved = false;
    ui.heading("Camera path");
    let keys = viewer.player.path.keys.len();
    let (t0, t1) = viewer.player.path.span();
    ui.label(if keys == 0 {
        "no keys: add the current camera, move, add again".to_string()
    } else {
        format!("{keys} keys over {:.1} s ({} frames at {} fps)", t1 - t0, viewer.player.path.frame_count(), viewer.player.path.fps)
    });
    ui.horizontal(|ui| {
        if ui.button("Add this camera").on_hover_text("A key a second after the last").clicked() {
            let camera = viewer.camera();
            viewer.player.add_key(camera);
        }
        if ui.add_enabled(keys > 0, egui::Button::new("Remove last")).clicked() {
            viewer.player.path.keys.pop();
            viewer.player.pause();
        }
        let playing = viewer.player.is_playing();
        if ui.add_enabled(keys >= 2, egui::Button::new(if playing { "Pause" } else { "Play" })).clicked() {
            if playing {
                viewer.player.pause();
            } else {
                viewer.player.play();
            }
        }
    });
    if keys >= 2 {
        let mut t = viewer.player.t;
        if ui.add(egui::Slider::new(&mut t, t0..=t1).text("time (s)").update_while_editing(false)).changed() {
            viewer.player.pause();
            viewer.player.t = t;
            viewer.controller = crate::model::camera::OrbitController::from_camera(&viewer.player.path.camera_at(t), viewer.controller.scale);
            moved = true;
            path_animation(viewer);
        }
    }
    ui.horizontal(|ui| {
        ui.add(egui::TextEdit::singleline(&mut viewer.player.file).desired_width(150.0));
        let file = std::path::PathBuf::from(&viewer.player.file);
        if ui.add_enabled(keys >= 2, egui::Button::new("Save")).clicked() {
            let result = viewer.player.save(&file);
            viewer.report(result);
        }
        if ui.button("Open").clicked() {
            let result = viewer.player.open(&file);
            viewer.report(result);
        }
    });
    if let Some(camera) = viewer.player.advance() {
        viewer.controller = crate::model::camera::OrbitController::from_camera(&camera, viewer.controller.scale);
        ui.ctx().request_repaint();
        moved = true;
        path_animation(viewer);
    }
    moved
}

/// A camera path that names an animation (`animation =`) poses the scene at the path's time as it plays or
/// is scrubbed, as `video` does.
fn path_animation(viewer: &mut Viewer) {
    let Some(which) = viewer.player.path.animation.as_ref().map(crate::model::path::PathAnimation::which) else { return };
    let found = viewer.loaded.scene.animation.as_ref().map(|a| a.rig.find(&which));
    let result = match found {
        Some(Ok(index)) => viewer.pose(index, viewer.player.t),
        Some(Err(e)) => Err(e),
        None => Err(anyhow::anyhow!("the camera path plays the animation '{which}', and the scene has none")),
    };
    if let Err(e) = result {
        viewer.player.pause();
        viewer.report(Err(e));
    }
}

/// The Animation section (`window::timeline`): the scene's glTF animations, chosen, played, paused,
/// scrubbed, at a speed, looping or not.
fn animation_section(ui: &mut egui::Ui, viewer: &mut Viewer) {
    let Some(animations) = viewer.loaded.scene.animation.as_ref().map(|a| a.animations.clone()) else { return };
    ui.heading("Animation");
    let timeline = &mut viewer.loaded.timeline;
    let (mut animation, mut t) = (timeline.animation.min(animations.len().saturating_sub(1)), timeline.t);
    let mut pose = false;
    egui::ComboBox::from_id_salt("animation").selected_text(animations.get(animation).map_or("", |a| a.name.as_str())).show_ui(ui, |ui| {
        for (i, a) in animations.iter().enumerate() {
            if ui.selectable_value(&mut animation, i, format!("{} ({:.2} s)", a.name, a.end - a.start)).changed() {
                t = a.start;
                pose = true;
            }
        }
    });
    let Some(info) = animations.get(animation) else { return };
    // A new animation or time shown is where playing goes on from.
    (timeline.animation, timeline.t) = (animation, t);
    ui.horizontal(|ui| {
        let playing = timeline.is_playing();
        if ui.button(if playing { "Pause" } else { "Play" }).clicked() {
            if playing {
                timeline.pause();
            } else {
                timeline.play(info);
            }
        }
        ui.checkbox(&mut timeline.looping, "loop");
        ui.add(egui::DragValue::new(&mut timeline.speed).range(-8.0..=8.0).speed(0.01).suffix("x")).on_hover_text("Speed: seconds of animation per second");
    });
    if ui.add(egui::Slider::new(&mut t, info.start..=info.end.max(info.start)).text("time (s)").fixed_decimals(2).update_while_editing(false)).changed() {
        timeline.pause();
        timeline.t = t;
        pose = true;
    }
    if let Some(now) = timeline.advance(info) {
        t = now;
        pose = true;
    }
    if timeline.is_playing() {
        ui.ctx().request_repaint();
    }
    if pose {
        let result = viewer.pose(animation, t);
        if let Err(e) = result {
            viewer.report(Err(e));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every view has a key of its own that egui knows, and the help names the keys.
    #[test]
    fn every_view_has_a_key_of_its_own() {
        let keys: Vec<egui::Key> = View::ALL.iter().map(|v| egui::Key::from_name(v.key()).unwrap_or_else(|| panic!("{v:?}: no key {:?}", v.key()))).collect();
        for (i, k) in keys.iter().enumerate() {
            assert!(!keys[..i].contains(k), "{:?} shares its key", View::ALL[i]);
        }
        let (listed, _) = SHORTCUTS[2];
        assert!(listed.ends_with(View::ALL[View::ALL.len() - 1].key()), "the help lists {listed}");
    }
}
