//! The egui controls: the side panel (its sections are in `panels`) with the views, lighting, presets, files
//! and screenshots, and the keyboard shortcuts. The 3-D view is in `viewport`.

use std::path::PathBuf;

use crate::gpu::render::View;
use crate::window::panels::{compare_controls, fit_controls, measure_controls, params_controls, reference_controls, view_combo};
use crate::window::state::{Action, UiState};
use crate::window::viewer::Viewer;

/// The side panel. Returns actions for the app.
pub fn side_panel(ui: &mut egui::Ui, viewer: &mut Viewer, state: &mut UiState) -> Vec<Action> {
    let mut actions = Vec::new();
    egui::ScrollArea::vertical().show(ui, |ui| {
        let mut changed = view_section(ui, viewer);
        ui.separator();
        changed |= params_controls(ui, &mut viewer.params, &viewer.default_params);
        ui.separator();
        compare_controls(ui, viewer, &mut actions);
        ui.separator();
        reference_controls(ui, viewer, state);
        measure_controls(ui, viewer);
        fit_controls(ui, viewer, state);
        ui.separator();
        changed |= lighting_section(ui, viewer);
        ui.separator();
        changed |= camera_section(ui, viewer, &mut actions);
        ui.separator();
        files_section(ui, viewer, state, &mut actions);
        if changed {
            viewer.dirty = true;
        }
    });
    actions
}

/// The views, the split and the render scale; returns whether the frame must be redrawn.
fn view_section(ui: &mut egui::Ui, viewer: &mut Viewer) -> bool {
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
        ui.label("Health, first that holds: magenta bad G-buffer values (treated as open), red radius clamped, blue ε dominates, yellow 16-bit steps exceed β, green LOD dropped samples, orange the filter keeps no neighbour, grey healthy.");
    }
    changed |= ui
        .add(egui::Slider::new(&mut viewer.render_scale, 0.25..=1.0).text("render scale"))
        .on_hover_text("Render at a fraction of the view's pixels")
        .changed();
    changed
}

/// Exposure, the directional light and the environment; returns whether the frame must be redrawn.
fn lighting_section(ui: &mut egui::Ui, viewer: &mut Viewer) -> bool {
    let mut changed = false;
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
    changed
}

/// Frame all, the field of view and the scene's own cameras; returns whether the frame must be redrawn.
fn camera_section(ui: &mut egui::Ui, viewer: &mut Viewer, actions: &mut Vec<Action>) -> bool {
    let mut changed = false;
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
    changed
}

/// Opening files, saving presets, the shipped presets and screenshots.
fn files_section(ui: &mut egui::Ui, viewer: &Viewer, state: &mut UiState, actions: &mut Vec<Action>) {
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
