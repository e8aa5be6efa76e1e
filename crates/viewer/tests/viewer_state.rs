//! The viewer's operations without a window: bad input leaves the scene and settings as they were, presets
//! and screenshots round-trip, and a screenshot's recipe restores the exact view.

// Helpers outside #[test] functions unwrap too (clippy.toml allows it inside them): a panic is the report.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use ao_core::gpu::{GpuContext, Pass};
use ao_viewer::files::scratch::Scratch;
use ao_viewer::gpu::render::{Renderer, View};
use ao_viewer::measure::session::SceneSpec;
use ao_viewer::window::viewer::{Viewer, WindowOptions};

fn viewer() -> Option<Viewer> {
    let ctx = GpuContext::for_tests()?;
    let args = WindowOptions {
        scene: SceneSpec::builtin(),
        size: (320, 180),
        view: ao_viewer::model::view::ViewSpec::single(View::Lit),
        right_method: None,
        screenshot: None,
        frames: 1,
    };
    let mut v = Viewer::new(Renderer::new(ctx).unwrap(), &args).unwrap();
    v.ensure_targets(320, 180);
    v.render().unwrap();
    Some(v)
}

fn tempdir(name: &str) -> Scratch {
    Scratch::new(&format!("state-{name}"))
}

#[test]
fn bad_files_keep_the_current_scene_and_settings() {
    let Some(mut v) = viewer() else { return };
    let dir = tempdir("bad");
    let before = (v.scene.triangle_count(), v.params, v.camera());
    let broken = dir.join("broken.glb");
    std::fs::write(&broken, b"glTF\x02\0\0\0\x10\0\0\0").unwrap();
    let bad_preset = dir.join("bad.toml");
    std::fs::write(&bad_preset, "radius = 0.2\nsamples = 4000\n").unwrap();
    let unknown_key = dir.join("unknown.toml");
    std::fs::write(&unknown_key, "radius = 0.2\nshadows = 1\n").unwrap();
    for (path, expect) in [(broken, "broken.glb"), (bad_preset, "samples"), (unknown_key, "shadows"), (dir.join("x.obj"), ".obj")] {
        let err = format!("{:#}", v.open_path(&path).unwrap_err());
        assert!(err.contains(expect), "{}: '{err}' does not mention {expect}", path.display());
        assert_eq!((v.scene.triangle_count(), v.params, v.camera()), before, "{} changed the state", path.display());
    }
    v.render().unwrap();
}

#[test]
fn presets_and_screenshots_round_trip() {
    let Some(mut v) = viewer() else { return };
    let dir = tempdir("round");
    v.params.samples = 7;
    v.params.radius = 0.42;
    let preset = dir.join("p.toml");
    v.save_preset(&preset).unwrap();
    v.params.samples = 3;
    v.open_path(&preset).unwrap();
    assert_eq!((v.params.samples, v.params.radius), (7, 0.42));

    v.view.left = View::Ao;
    v.controller.orbit(40.0, -10.0);
    v.dirty = true;
    v.render().unwrap();
    let shot = dir.join("shot.png");
    v.screenshot(Some(&shot)).unwrap();
    let (params, camera, view) = (v.params, v.camera(), v.view);
    // Change everything, then restore from the screenshot itself.
    v.params.samples = 2;
    v.controller.orbit(-100.0, 30.0);
    v.view.left = View::Normals;
    v.open_path(&shot).unwrap();
    assert_eq!(v.params, params);
    assert_eq!(v.view, view);
    let restored = v.camera();
    for k in 0..3 {
        assert!((restored.eye[k] - camera.eye[k]).abs() < 1e-4 && (restored.target[k] - camera.target[k]).abs() < 1e-4);
    }
    // The AO view's screenshot is one grey channel holding A.
    let image = image::open(&shot).unwrap();
    assert_eq!(image.color(), image::ColorType::L8);
}

#[test]
fn a_pin_compares_with_the_live_view() {
    use ao_viewer::window::compare::CompareMode;
    let Some(mut v) = viewer() else { return };
    v.pin_current().unwrap();
    let same = v.compare_with_pin().unwrap().unwrap().clone();
    assert_eq!(same.metrics.rmse, 0.0);
    assert!(same.differences.is_empty(), "{:?}", same.differences);
    assert!(same.metrics.pixels > 1000 && same.metrics.pixels < 320 * 180, "geometry pixels only: {}", same.metrics.pixels);

    // Pins survive parameter changes; the numbers and the differing keys follow.
    v.params.samples = 3;
    v.compare_mode = CompareMode::Difference { signed: true, gain: 4.0 };
    v.dirty = true;
    v.render().unwrap();
    let c = v.compare_with_pin().unwrap().unwrap().clone();
    assert!(c.metrics.rmse > 0.0 && c.metrics.ssim < 1.0, "{:?}", c.metrics);
    assert_eq!(c.differences, vec![("samples".to_string(), "12".to_string(), "3".to_string())]);
    let heat = c.heat.expect("a heat map in difference mode");
    assert!(heat.width == 320 && heat.height > 180);

    // Another camera: no overlay comparison, with a reason.
    v.controller.orbit(60.0, 0.0);
    v.dirty = true;
    v.render().unwrap();
    assert!(v.pin_mismatch().unwrap().contains("another camera"));
    assert!(v.compare_with_pin().unwrap().is_none());
    assert!(v.pin.is_some(), "the pin survives");
}

#[test]
fn a_reference_traces_in_the_background_and_measures_the_live_view() {
    let Some(mut v) = viewer() else { return };
    v.start_reference(ao_truth::Kind::Ao, 16).unwrap();
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(60);
    while v.finished_reference().is_none() {
        assert!(std::time::Instant::now() < deadline, "the reference did not finish");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let (reference, stale) = v.finished_reference().unwrap();
    assert!(!stale);
    assert_eq!(reference.spp, 16);
    let (metrics, map) = v.reference_error().unwrap().unwrap();
    assert!(metrics.rmse > 0.0 && metrics.rmse < 0.5, "{metrics:?}");
    assert!(map.width == 320 && map.height > 180);
    // What the reference does not depend on leaves it current: a classic-AO reference does not change with
    // the sample count, the filter or σ (so a fitted or measured setting can be checked against it) ...
    let traced = v.params;
    let changes: [fn(&mut ao_core::AoParams); 5] = [|p| p.samples = 4, |p| p.filter_width = 13, |p| p.sigma *= 2.0, |p| p.contrast = 2.0, |p| p.lod = true];
    for change in changes {
        change(&mut v.params);
        v.dirty = true;
        v.render().unwrap();
        assert!(!v.finished_reference().unwrap().1, "stale after a change the reference does not depend on: {:?}", v.params);
    }
    assert!(v.reference_error().unwrap().is_some());
    // ... and the radius does change it.
    v.params.radius *= 1.5;
    assert!(v.finished_reference().unwrap().1, "a new radius should make it stale");
    v.params = traced;
    assert!(!v.finished_reference().unwrap().1);
    // Moving the camera makes it stale: no error map for another view.
    v.controller.orbit(30.0, 0.0);
    v.dirty = true;
    v.render().unwrap();
    assert!(v.finished_reference().unwrap().1);
    assert!(v.reference_error().unwrap().is_none());
}

#[test]
fn failed_writes_report_the_error_and_leave_existing_files_intact() {
    let dir = tempdir("writes");
    let existing = dir.join("keep.toml");
    std::fs::write(&existing, "radius = 0.3\n").unwrap();
    // A folder that cannot be created (its parent is a file).
    let blocked = existing.join("sub").join("p.toml");
    let err = format!("{:#}", ao_viewer::files::output::write_atomic(&blocked, b"x").unwrap_err());
    assert!(err.contains("keep.toml"), "{err}");
    // A target that cannot be replaced (it is a folder): the write fails, nothing is left behind.
    let folder = dir.join("taken.toml");
    std::fs::create_dir_all(&folder).unwrap();
    assert!(ao_viewer::files::output::write_atomic(&folder, b"radius = 1.0\n").is_err());
    assert!(folder.is_dir());
    let leftovers: Vec<_> = std::fs::read_dir(&dir).unwrap().filter_map(|e| e.ok()).filter(|e| e.file_name().to_string_lossy().contains(".tmp")).collect();
    assert!(leftovers.is_empty(), "temporary files left behind");
    assert_eq!(std::fs::read_to_string(&existing).unwrap(), "radius = 0.3\n");
    // The viewer reports a failed preset save and keeps its settings.
    let Some(v) = viewer() else { return };
    let before = v.params;
    assert!(v.save_preset(&blocked).is_err());
    assert_eq!(v.params, before);
}

#[test]
fn the_measure_panel_sweeps_against_the_reference_and_applies_a_point() {
    let Some(mut v) = viewer() else { return };
    assert!(v.start_measure().is_err(), "measuring needs a reference first");
    v.start_reference(ao_truth::Kind::Ao, 8).unwrap();
    while v.finished_reference().is_none() {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    v.start_measure().unwrap();
    // The sweep runs on its own thread: the live view keeps rendering meanwhile.
    let mut frames_meanwhile = 0;
    while !v.measure.as_ref().unwrap().done() {
        v.params.samples = 4 + frames_meanwhile % 8;
        v.dirty = true;
        v.render().unwrap();
        frames_meanwhile += 1;
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    let m = v.measure.as_ref().unwrap();
    assert_eq!(m.error(), None);
    let rows = m.rows();
    assert_eq!((m.measured(), rows.len()), (210, 210));
    assert!(frames_meanwhile > 0);
    v.params.samples = 12;
    assert!(rows.iter().all(|r| r.ms.is_finite() && r.rmse > 0.0 && r.rmse < 1.0), "{rows:?}");
    // Zero samples is the cheapest and, against AO, not the closest.
    let zero = rows.iter().filter(|r| r.setting.samples == 0).map(|r| r.rmse).fold(f64::INFINITY, f64::min);
    let best = rows.iter().map(|r| r.rmse).fold(f64::INFINITY, f64::min);
    assert!(best < zero);
    // The filter gain: exactly 1 where no filter runs, below 1 for the default filter at full resolution.
    let gain = |s: u32, f: u32| {
        rows.iter().find(|r| r.setting.scale == 1.0 && r.setting.samples == s && r.setting.filter_width == f && !r.setting.lod).unwrap().filter_gain
    };
    assert_eq!(gain(12, 1), 1.0);
    assert!(gain(12, 7) < 1.0, "the default filter does not help: gain {}", gain(12, 7));
    let pick = rows.iter().position(|r| r.setting.scale == 0.5 && r.setting.samples == 8 && r.setting.filter_width == 5 && !r.setting.lod).unwrap();
    v.apply_measured(pick);
    assert_eq!((v.params.samples, v.params.filter_width, v.params.lod, v.render_scale), (8, 5, false, 0.5));

    // Every method: each over its own settings, the live one among them; a point of another method applies
    // that method.
    v.measure_all_methods = true;
    v.start_measure().unwrap();
    while !v.measure.as_ref().unwrap().done() {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let rows = v.measure.as_ref().unwrap().rows();
    assert_eq!(v.measure.as_ref().unwrap().error(), None);
    for method in ao_core::Method::ALL {
        assert!(rows.iter().filter(|r| r.setting.method == method).count() >= 36, "{method}: too few rows");
    }
    let gtao = rows
        .iter()
        .position(|r| r.setting.method == ao_core::Method::Gtao && r.setting.samples == 16 && r.setting.filter_width == 7 && !r.setting.half)
        .unwrap();
    v.apply_measured(gtao);
    assert_eq!((v.params.method, v.params.samples, v.params.filter_width), (ao_core::Method::Gtao, 16, 7));
}

#[test]
fn fitting_in_the_viewer_is_no_worse_than_the_current_settings() {
    let Some(mut v) = viewer() else { return };
    assert!(v.start_fit(100.0).is_err(), "fitting needs a reference first");
    v.start_reference(ao_truth::Kind::Ao, 8).unwrap();
    while v.finished_reference().is_none() {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    v.start_fit(1000.0).unwrap();
    // The fit runs on its own thread; the live view keeps rendering meanwhile.
    while !v.fit.as_ref().unwrap().done() {
        v.dirty = true;
        v.render().unwrap();
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    let fit = v.fit.as_ref().unwrap();
    assert_eq!(fit.error(), None);
    assert_eq!(fit.tried(), fit.total);
    let best = fit.best().expect("a generous budget fits something");
    let start = fit.start().expect("the current settings were measured");
    assert!(best.rmse <= start.rmse, "{} > {}", best.rmse, start.rmse);
    v.apply_fit();
    assert_eq!(v.params, best.params);
}

#[test]
fn a_lost_device_is_rebuilt_with_the_scene_and_settings_kept() {
    let Some(mut v) = viewer() else { return };
    let dir = tempdir("lost");
    v.params.samples = 9;
    v.params.radius = 0.5;
    v.view = ao_viewer::gpu::render::ViewSpec::single(View::Ao);
    v.dirty = true;
    v.render().unwrap();
    let before_shot = dir.join("before.png");
    v.screenshot(Some(&before_shot)).unwrap();
    let before = (v.scene.triangle_count(), v.params, v.camera(), v.view);

    v.renderer.ctx.device.destroy();
    let reason = v.renderer.ctx.lost().expect("a destroyed device reports itself lost");
    assert!(reason.contains("destroyed"), "{reason}");
    // A frame on the lost device does not panic (wgpu drops its work).
    v.dirty = true;
    let _ = v.render();

    let message = v.recover(GpuContext::for_tests().unwrap()).unwrap();
    assert!(message.contains("builtin"), "{message}");
    assert!(v.renderer.ctx.lost().is_none());
    assert_eq!((v.scene.triangle_count(), v.params, v.camera(), v.view), before, "recovery changed the state");
    v.ensure_targets(320, 180);
    v.render().unwrap();
    let after_shot = dir.join("after.png");
    v.screenshot(Some(&after_shot)).unwrap();
    let (a, b) = (image::open(&before_shot).unwrap().to_rgba8(), image::open(&after_shot).unwrap().to_rgba8());
    assert_eq!(a.dimensions(), b.dimensions());
    assert!(a == b, "the view after recovery differs from the view before the loss");
}

/// Interactive frames redo only what changed, and what they keep is what they would have made.
#[test]
fn frames_redo_only_what_changed() {
    let Some(mut v) = viewer() else { return };
    let dir = tempdir("reuse");
    // (pass, kept) of the last frame.
    let passes = |v: &Viewer| v.last_times.iter().map(|t| (t.pass, t.kept)).collect::<Vec<_>>();
    let (ran, kept_pass) = (|p: Pass| (p, false), |p: Pass| (p, true));
    // An AO parameter: the G-buffer is kept, AO and shading run.
    v.params.samples = 7;
    v.dirty = true;
    v.render().unwrap();
    assert!(passes(&v).contains(&kept_pass(Pass::GBuffer)) && passes(&v).contains(&ran(Pass::AoEstimate)), "{:?}", passes(&v));
    // A filter parameter: the raw estimate is kept too, the filter runs.
    v.params.filter_width = 5;
    v.dirty = true;
    v.render().unwrap();
    assert!(passes(&v).contains(&kept_pass(Pass::AoEstimate)) && passes(&v).contains(&ran(Pass::AoFilter)), "{:?}", passes(&v));
    let kept = dir.join("kept.png");
    v.screenshot(Some(&kept)).unwrap();
    // The exposure: only the shading runs.
    let lighting = v.renderer.lighting;
    v.renderer.lighting.exposure *= 1.5;
    v.dirty = true;
    v.render().unwrap();
    assert!(passes(&v).contains(&kept_pass(Pass::AoEstimate)) && passes(&v).contains(&kept_pass(Pass::AoFilter)), "{:?}", passes(&v));
    // The camera: everything runs.
    let camera = v.controller;
    v.controller.orbit(20.0, 0.0);
    v.dirty = true;
    v.render().unwrap();
    assert!(!passes(&v).iter().any(|(_, k)| *k), "{:?}", passes(&v));
    // The kept frame against the same settings made from scratch.
    v.controller = camera;
    v.renderer.lighting = lighting;
    v.renderer.reuse = false;
    v.dirty = true;
    v.render().unwrap();
    assert!(!passes(&v).iter().any(|(_, k)| *k), "{:?}", passes(&v));
    let fresh = dir.join("fresh.png");
    v.screenshot(Some(&fresh)).unwrap();
    let (a, b) = (image::open(&kept).unwrap().to_rgba8(), image::open(&fresh).unwrap().to_rgba8());
    assert!(a == b, "a frame that kept the G-buffer differs from one made from scratch");
}

/// The mean filtered AO over the pixels with geometry, for the viewer's current frame.
fn mean_ao(v: &Viewer) -> f64 {
    let t = v.targets().unwrap();
    let ao = ao_viewer::measure::truth::read_ao(&v.renderer, t, &v.params, true).unwrap();
    let depth = ao_core::gpu::read_texture_f32(&v.renderer.ctx.device, &v.renderer.ctx.queue, &t.linear_depth).unwrap();
    let (g, full_w) = (t.guard_band_px, t.width + 2 * t.guard_band_px);
    let mut sum = 0.0;
    let mut n = 0;
    for y in 0..t.height {
        for x in 0..t.width {
            if ao_core::is_geometry(depth[((y + g) * full_w + x + g) as usize]) {
                sum += f64::from(ao[(y * t.width + x) as usize]);
                n += 1;
            }
        }
    }
    sum / f64::from(n)
}

/// "σ follows r": moving the radius scales σ with it (σ/r stays), so a larger radius darkens what it newly
/// reaches; with σ left where it was, the same larger radius comes out lighter than that (the surprise the
/// switch is there to avoid: an artist raising r expects more AO, not less).
#[test]
fn sigma_follows_the_radius_and_keeps_the_darkness() {
    use ao_viewer::window::params_ui::set_radius;
    let Some(mut v) = viewer() else { return };
    let start = v.params;
    let before = mean_ao(&v);
    let mut follows = start;
    set_radius(&mut follows, start.radius * 2.0, true);
    assert!(
        (follows.sigma / follows.radius - start.sigma / start.radius).abs() < 1e-6,
        "σ/r changed: {} -> {}",
        start.sigma / start.radius,
        follows.sigma / follows.radius
    );
    let mut fixed = start;
    set_radius(&mut fixed, start.radius * 2.0, false);
    assert_eq!(fixed.sigma, start.sigma);
    let mut mean = |p: ao_core::AoParams| {
        v.params = p;
        v.dirty = true;
        v.render().unwrap();
        mean_ao(&v)
    };
    let (with, without) = (mean(follows), mean(fixed));
    eprintln!("mean filtered AO: {before:.4} at r, {with:.4} at 2r with σ following, {without:.4} at 2r with σ fixed");
    assert!(with < before - 0.01, "a larger radius with σ following should reach more occluders and darken: {before} -> {with}");
    assert!(without > with + 0.01, "a fixed σ should make the larger radius lighter than σ following: {without} against {with}");
}

/// What the 3-D view shows follows the View menu, the Reference section and the Compare section: a stale
/// reference is never shown, choosing a view shows it, and a pin of another view is shown side by side
/// (never wiped or differenced against it) until "go to A" brings the view back.
#[test]
fn the_view_shown_follows_the_menus() {
    use ao_viewer::window::compare::CompareMode;
    use ao_viewer::window::viewer::{ReferenceView, Shown};
    let Some(mut v) = viewer() else { return };
    assert_eq!(v.shown(), Shown::Live);
    assert!(v.cycle_reference().is_err(), "no reference yet");
    v.start_reference(ao_truth::Kind::Ao, 4).unwrap();
    while v.finished_reference().is_none() {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    v.cycle_reference().unwrap();
    assert_eq!(v.shown(), Shown::Reference);
    v.cycle_reference().unwrap();
    assert_eq!(v.shown(), Shown::ReferenceError);
    // The camera moves: the stale reference gives way to the live view.
    let camera = v.controller;
    v.controller.orbit(25.0, 0.0);
    v.dirty = true;
    v.render().unwrap();
    assert_eq!(v.shown(), Shown::Live);
    v.controller = camera;
    v.dirty = true;
    v.render().unwrap();
    assert_eq!(v.shown(), Shown::ReferenceError, "back at the traced camera the reference holds again");
    // Choosing a view shows it.
    v.show_view(View::Normals);
    assert_eq!((v.shown(), v.reference_view), (Shown::Live, ReferenceView::Off));
    v.render().unwrap();
    // A pin of another view: side by side only, with the reason; "go to A" brings the view back.
    v.pin_current().unwrap();
    assert_eq!(v.shown(), Shown::Compare(CompareMode::Wipe));
    v.show_view(View::Ao);
    v.render().unwrap();
    assert!(v.pin_mismatch().unwrap().contains("the pin shows"), "{:?}", v.pin_mismatch());
    assert_eq!(v.shown(), Shown::Compare(CompareMode::SideBySide));
    assert!(v.compare_with_pin().unwrap().is_none());
    v.go_to_pin().unwrap();
    v.render().unwrap();
    assert_eq!((v.shown(), v.view.left), (Shown::Compare(CompareMode::Wipe), View::Normals));
    // The screenshot is what is shown: the wipe, pin left of the divider.
    let dir = tempdir("shown");
    v.wipe_at = 0.25;
    let path = dir.join("wipe.png");
    v.screenshot(Some(&path)).unwrap();
    let recipe = ao_viewer::files::recipe::Recipe::load(&path).unwrap();
    assert!(recipe.shows.unwrap().starts_with("pin A left of 0.25"));
}

#[test]
fn the_projection_toggles_keeping_the_view_and_survives_a_screenshot() {
    use ao_viewer::model::camera::ProjectionKind;
    let Some(mut v) = viewer() else { return };
    let dir = tempdir("ortho");
    let before = v.camera();
    let height = before.view_height_at_target();
    let radius_px = v.radius_px_at_target();
    v.toggle_projection();
    let ortho = v.camera();
    assert_eq!(ortho.projection, ProjectionKind::Orthographic);
    // Same eye and target; the view's height at the target kept, so the radius in pixels there too.
    assert_eq!((ortho.eye, ortho.target), (before.eye, before.target));
    assert!((ortho.view_height_at_target() - height).abs() < 1e-4 * height, "{} against {height}", ortho.view_height_at_target());
    assert!((v.radius_px_at_target() - radius_px).abs() < 1e-3 * radius_px);
    // The wheel zooms the orthographic height, not the eye.
    let distance = v.controller.distance;
    v.controller.zoom(3.0);
    assert_eq!(v.controller.distance, distance);
    assert!((v.camera().view_height_at_target() - height * 0.9f32.powi(3)).abs() < 1e-4 * height);
    // Frame all keeps the projection.
    v.frame_all();
    assert!(v.camera().is_orthographic());
    // The screenshot's recipe carries it, and opening the screenshot restores it.
    v.dirty = true;
    v.render().unwrap();
    let shot = dir.join("ortho.png");
    v.screenshot(Some(&shot)).unwrap();
    let saved = v.camera();
    let sidecar = std::fs::read_to_string(shot.with_extension("toml")).unwrap();
    assert!(sidecar.contains("projection = \"orthographic\"") && sidecar.contains("ortho_height"), "{sidecar}");
    v.toggle_projection();
    assert_eq!(v.camera().projection, ProjectionKind::Perspective);
    v.open_path(&shot).unwrap();
    assert_eq!((v.camera().projection, v.camera().ortho_height), (saved.projection, saved.ortho_height));
    // Back to perspective: the eye moves to where the perspective view shows the same height.
    let h = v.camera().view_height_at_target();
    v.toggle_projection();
    assert!((v.camera().view_height_at_target() - h).abs() < 1e-3 * h);
}

#[test]
fn at_half_resolution_a_kept_estimate_filters_as_a_fresh_one() {
    // The filter alone reruns on a kept half-size estimate: it must read the half image's parameters, as a
    // frame made from scratch does.
    let Some(mut v) = viewer() else { return };
    let dir = tempdir("half");
    v.view.left = View::Ao;
    v.params.half_resolution = true;
    v.dirty = true;
    v.render().unwrap();
    v.params.filter_width = 9;
    v.dirty = true;
    v.render().unwrap();
    assert!(v.last_times.iter().any(|t| t.pass == Pass::AoEstimate && t.kept), "{:?}", v.last_times);
    let kept = dir.join("kept.png");
    v.screenshot(Some(&kept)).unwrap();
    v.renderer.reuse = false;
    v.dirty = true;
    v.render().unwrap();
    let fresh = dir.join("fresh.png");
    v.screenshot(Some(&fresh)).unwrap();
    let (a, b) = (image::open(&kept).unwrap().to_luma8(), image::open(&fresh).unwrap().to_luma8());
    assert!(a == b, "a kept half-resolution estimate filtered differently from a fresh one");
    // And the half-size AO is not the full-size one (the switch does something).
    v.params.half_resolution = false;
    v.dirty = true;
    v.render().unwrap();
    let full = dir.join("full.png");
    v.screenshot(Some(&full)).unwrap();
    assert!(image::open(&full).unwrap().to_luma8() != b, "half and full resolution gave the same image");
}

/// Two methods on one frame: with the view split and another method chosen for the right side, the left of
/// the divider is the live method's image and the right the other's, pixel for pixel; the pin keeps its
/// method's AO time, and the differing keys name the method.
#[test]
fn a_split_and_a_pin_compare_two_methods_on_one_frame() {
    use ao_core::Method;
    let Some(mut v) = viewer() else { return };
    v.view = ao_viewer::model::view::ViewSpec::single(View::Ao);
    let display = |v: &mut Viewer| {
        v.dirty = true;
        v.render().unwrap();
        ao_viewer::gpu::readback::read_display(&v.renderer, v.targets().unwrap()).unwrap()
    };
    let alchemy = display(&mut v);
    v.params.method = Method::Hbao;
    let hbao = display(&mut v);
    assert_ne!(alchemy.rgba, hbao.rgba, "HBAO rendered like Alchemy");
    v.params.method = Method::Alchemy;
    v.view.split = Some(0.5);
    v.right_method = Some(Method::Hbao);
    let split = display(&mut v);
    let (w, h) = (split.width as usize, split.height as usize);
    let x0 = w.div_ceil(2);
    for y in 0..h {
        for x in (0..x0 - 2).chain(x0 + 2..w) {
            let i = 4 * (y * w + x);
            let expected = if x < x0 { &alchemy.rgba[i..i + 3] } else { &hbao.rgba[i..i + 3] };
            assert_eq!(&split.rgba[i..i + 3], expected, "pixel ({x}, {y})");
        }
    }
    assert_eq!(v.right_ao_ms.map(|(m, _)| m), Some(Method::Hbao));
    assert_eq!(v.last_ao_ms.map(|(m, _)| m), Some(Method::Alchemy));

    // The pin: Alchemy pinned, HBAO live.
    v.view.split = None;
    v.right_method = None;
    display(&mut v);
    v.pin_current().unwrap();
    assert_eq!(v.pin.as_ref().and_then(|p| p.ao_ms).map(|(m, _)| m), Some(Method::Alchemy));
    v.params.method = Method::Hbao;
    display(&mut v);
    let c = v.compare_with_pin().unwrap().unwrap().clone();
    assert!(c.metrics.rmse > 0.0);
    let bare = |s: &str| s.trim_matches('"').to_string();
    assert!(c.differences.iter().any(|(k, a, b)| k == "method" && bare(a) == "alchemy" && bare(b) == "hbao"), "{:?}", c.differences);
}

/// At half resolution a frame that shows only the filtered AO leaves the raw estimate at half size (a
/// full-resolution pass saved); reading it brings it up, equal to the raw of a frame that shows it, and
/// switching to the raw view on the kept estimate shows it without estimating again.
#[test]
fn a_half_resolution_raw_estimate_is_brought_up_only_when_read() {
    use ao_viewer::measure::truth as t;
    let Some(mut v) = viewer() else { return };
    v.params.half_resolution = true;
    v.view = ao_viewer::model::view::ViewSpec::single(View::Ao);
    v.dirty = true;
    v.render().unwrap();
    let targets = v.targets().unwrap();
    assert!(v.renderer.is_stale(ao_core::gpu::AoStage::Raw, targets), "the filtered view should leave the raw estimate at half size");
    assert!(t::read_ao(&v.renderer, targets, &v.params, false).is_err(), "a stale raw image was read");
    let filtered = v.filtered_ao().unwrap();
    let brought_up = v.raw_estimate().unwrap();
    v.renderer.reuse = false;
    v.view = ao_viewer::model::view::ViewSpec::single(View::AoRaw);
    v.dirty = true;
    v.render().unwrap();
    let shown = t::read_ao(&v.renderer, v.targets().unwrap(), &v.params, false).unwrap();
    assert_eq!(brought_up, shown, "the raw estimate brought up later differs from one a frame showed");
    assert_ne!(brought_up, filtered);
    // Kept estimate, raw view: the upsample runs, the estimate does not.
    v.renderer.reuse = true;
    v.view = ao_viewer::model::view::ViewSpec::single(View::Ao);
    v.dirty = true;
    v.render().unwrap();
    v.view = ao_viewer::model::view::ViewSpec::single(View::AoRaw);
    v.dirty = true;
    v.render().unwrap();
    assert!(v.last_times.iter().any(|t| t.pass == Pass::AoEstimate && t.kept), "{:?}", v.last_times);
    assert!(!v.renderer.is_stale(ao_core::gpu::AoStage::Raw, v.targets().unwrap()));
    assert_eq!(t::read_ao(&v.renderer, v.targets().unwrap(), &v.params, false).unwrap(), shown);
}

/// At half resolution the shading upsamples the filtered AO as it reads it: the lit and AO images are those
/// of a frame whose upsample pass wrote the full-size filtered AO, the full-size image cannot be read until
/// it is brought up, and brought up it equals the pass's.
#[test]
fn the_shading_upsamples_half_resolution_ao_as_the_upsample_pass_does() {
    use ao_viewer::measure::truth as t;
    let Some(mut v) = viewer() else { return };
    v.params.half_resolution = true;
    let mut frames = Vec::new();
    for fused in [true, false] {
        v.renderer.fuse_upsample = fused;
        let mut images = Vec::new();
        for view in [View::Lit, View::Ao] {
            v.view = ao_viewer::model::view::ViewSpec::single(view);
            v.dirty = true;
            v.render().unwrap();
            images.push(ao_viewer::gpu::readback::read_display(&v.renderer, v.targets().unwrap()).unwrap().rgba);
        }
        let targets = v.targets().unwrap();
        assert_eq!(v.renderer.is_stale(ao_core::gpu::AoStage::Filtered, targets), fused);
        assert_eq!(t::read_ao(&v.renderer, targets, &v.params, true).is_err(), fused, "a stale filtered image was read (or a current one refused)");
        let filtered = v.filtered_ao().unwrap();
        frames.push((images, filtered));
    }
    let ((fused_images, fused_filtered), (pass_images, pass_filtered)) = (&frames[0], &frames[1]);
    for (k, (a, b)) in fused_images.iter().zip(pass_images).enumerate() {
        let worst = a.iter().zip(b).map(|(x, y)| x.abs_diff(*y)).max().unwrap();
        assert!(worst <= 1, "view {k}: the shading's upsample differs from the pass's by {worst}/255");
    }
    assert_eq!(fused_filtered, pass_filtered, "the filtered AO brought up later differs from the pass's");
}

/// At half resolution a tuning frame (G-buffer kept, an AO parameter changed) keeps the downsampled
/// G-buffer too; its image equals a frame made from scratch, and after the camera moves the downsample
/// follows the new G-buffer.
#[test]
fn a_kept_g_buffer_keeps_its_half_resolution_copy_and_matches_a_fresh_frame() {
    let Some(mut v) = viewer() else { return };
    v.params.half_resolution = true;
    v.view = ao_viewer::model::view::ViewSpec::single(View::Ao);
    let frame = |v: &mut Viewer| {
        v.dirty = true;
        v.render().unwrap();
        v.filtered_ao().unwrap()
    };
    for step in 0..2 {
        v.renderer.reuse = true;
        frame(&mut v);
        v.params.sigma *= 1.5;
        frame(&mut v);
        v.params.contrast = 1.3 + 0.2 * step as f32;
        let tuned = frame(&mut v);
        assert!(v.last_times.iter().any(|t| t.pass == Pass::GBuffer && t.kept), "{:?}", v.last_times);
        v.renderer.reuse = false;
        let fresh = frame(&mut v);
        assert_eq!(tuned, fresh, "step {step}: a tuning frame on the kept half-size G-buffer differs from a fresh one");
        v.controller.orbit(35.0, -8.0);
    }
}

#[test]
fn an_accumulating_still_view_keeps_rendering_until_its_history_is_full_and_a_new_setting_starts_it_again() {
    let Some(mut v) = viewer() else { return };
    v.params.temporal = ao_core::Temporal::Accumulate;
    v.params.temporal_frames = 6;
    v.dirty = true;
    let mut frames = 0;
    while v.dirty && frames < 20 {
        v.render().unwrap();
        frames += 1;
    }
    assert_eq!(frames, 6, "a still view should render until its history of 6 frames is full");
    assert_eq!(v.renderer.accumulation.as_ref().unwrap().frames(), 6);
    assert!(v.last_times.iter().any(|t| t.pass == Pass::AoTemporal && !t.kept), "no accumulation pass ran");
    // The recipe says how many frames the image holds.
    assert_eq!(v.recipe().frames, 6);
    // A parameter the estimate reads starts the history again; the filter's does not.
    v.params.filter_width = 5;
    v.dirty = true;
    v.render().unwrap();
    assert_eq!(v.renderer.accumulation.as_ref().unwrap().frames(), 7, "a filter change restarted the history");
    v.params.radius *= 1.5;
    v.dirty = true;
    v.render().unwrap();
    assert_eq!(v.renderer.accumulation.as_ref().unwrap().frames(), 1, "a radius change kept the old history");
    // Once it has converged, a view that moves and stops converges again from where it stopped.
    while v.dirty {
        v.render().unwrap();
    }
    v.controller.orbit(30.0, 0.0);
    v.dirty = true;
    let mut after = 0;
    while v.dirty && after < 20 {
        v.render().unwrap();
        after += 1;
    }
    assert_eq!(after, 6, "after a move the still view should render its 6 frames again");
    assert_eq!(v.recipe().frames, 6);
    // A view without AO does not accumulate, so it does not keep redrawing.
    v.view = ao_viewer::model::view::ViewSpec::single(View::Normals);
    v.dirty = true;
    v.render().unwrap();
    assert!(!v.dirty, "the normals view kept redrawing");
}

#[test]
fn the_path_player_takes_keys_from_the_view_plays_them_and_saves_and_opens_path_files() {
    let Some(mut v) = viewer() else { return };
    let dir = tempdir("player");
    let start = v.camera();
    v.player.add_key(start);
    v.controller.orbit(120.0, -40.0);
    let turned = v.camera();
    v.player.add_key(turned);
    assert_eq!(v.player.path.keys.len(), 2);
    assert_eq!(v.player.path.keys[1].t, 1.0);
    // Half way through, the camera is half way between the keys (a linear path).
    let mid = v.player.path.camera_at(0.5);
    for k in 0..3 {
        assert!((mid.eye[k] - 0.5 * (start.eye[k] + turned.eye[k])).abs() < 1e-4);
    }
    v.player.play();
    assert!(v.player.is_playing());
    std::thread::sleep(std::time::Duration::from_millis(50));
    let shown = v.player.advance().unwrap();
    assert!(v.player.t > 0.0 && v.player.t < 1.0, "t = {}", v.player.t);
    assert_ne!(shown.eye, start.eye);
    v.player.pause();
    assert!(v.player.advance().is_none());
    // Saved, it opens through the viewer's open path (a .toml with [[key]] entries is a path).
    let file = dir.join("orbit.toml");
    v.player.save(&file).unwrap();
    v.player.path.keys.clear();
    let message = v.open_path(&file).unwrap();
    assert!(message.contains("2 keys"), "{message}");
    assert_eq!(v.player.path.keys[1].camera.eye, turned.eye);
    // A broken path file is refused with the key named, and the loaded path stays.
    std::fs::write(&file, std::fs::read_to_string(&file).unwrap().replace("t = 1.0", "t = -1.0")).unwrap();
    let err = format!("{:#}", v.open_path(&file).unwrap_err());
    assert!(err.contains("key 2"), "{err}");
    assert_eq!(v.player.path.keys.len(), 2);
}

#[test]
fn the_ao_time_shown_follows_a_switch_to_no_samples() {
    let Some(mut v) = viewer() else { return };
    v.view = ao_viewer::model::view::ViewSpec::single(View::Ao);
    v.dirty = true;
    v.render().unwrap();
    let with_samples = v.last_ao_ms.unwrap().1;
    v.params.samples = 0;
    v.dirty = true;
    v.render().unwrap();
    let without = v.last_ao_ms.unwrap().1;
    eprintln!("AO time: {with_samples:.3} ms at 12 samples, {without:.3} ms at 0");
    assert!(without < with_samples, "the AO time stayed at {without} ms after samples went to 0 (was {with_samples})");
}
