//! The viewer's operations without a window: bad input leaves the scene and settings as they were, presets
//! and screenshots round-trip, and a screenshot's recipe restores the exact view.

// Helpers outside #[test] functions unwrap too (clippy.toml allows it inside them): a panic is the report.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use ao_core::gpu::Pass;
use ao_viewer::gpu::render::View;
use ao_viewer::window::viewer::Viewer;

mod support;
use support::{tempdir, viewer};

#[test]
fn bad_files_keep_the_current_scene_and_settings() {
    let Some(mut v) = viewer() else { return };
    let dir = tempdir("bad");
    let before = (v.loaded.scene.triangle_count(), v.params, v.camera());
    let broken = dir.join("broken.glb");
    std::fs::write(&broken, b"glTF\x02\0\0\0\x10\0\0\0").unwrap();
    let bad_preset = dir.join("bad.toml");
    std::fs::write(&bad_preset, "radius = 0.2\nsamples = 4000\n").unwrap();
    let unknown_key = dir.join("unknown.toml");
    std::fs::write(&unknown_key, "radius = 0.2\nshadows = 1\n").unwrap();
    for (path, expect) in [(broken, "broken.glb"), (bad_preset, "samples"), (unknown_key, "shadows"), (dir.join("x.obj"), ".obj")] {
        let err = format!("{:#}", v.open_path(&path).unwrap_err());
        assert!(err.contains(expect), "{}: '{err}' does not mention {expect}", path.display());
        assert_eq!((v.loaded.scene.triangle_count(), v.params, v.camera()), before, "{} changed the state", path.display());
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
    v.measured.compare_mode = CompareMode::Difference { signed: true, gain: 4.0 };
    v.dirty = true;
    v.render().unwrap();
    let c = v.compare_with_pin().unwrap().unwrap().clone();
    assert!(c.metrics.rmse > 0.0 && c.metrics.ssim < 1.0, "{:?}", c.metrics);
    assert_eq!(c.differences, vec![("samples".to_string(), "12".to_string(), "3".to_string())]);
    let heat = c.heat.expect("a heat map in difference mode");
    assert_eq!((heat.width, heat.height), (320, 180), "the heat map is the view's size (its colours are named by the legend)");
    // F12 saves what is shown at render resolution, without a colour bar below it.
    let dir = tempdir("difference-shot");
    let shot = dir.join("difference.png");
    v.screenshot(Some(&shot)).unwrap();
    assert_eq!(image::image_dimensions(&shot).unwrap(), (320, 180));

    // Another camera: no overlay comparison, with a reason.
    v.controller.orbit(60.0, 0.0);
    v.dirty = true;
    v.render().unwrap();
    assert!(v.pin_mismatch().unwrap().contains("another camera"));
    assert!(v.compare_with_pin().unwrap().is_none());
    assert!(v.measured.pin.is_some(), "the pin survives");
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
    let (metrics, map) = v.reference_error().unwrap().map(|(m, map)| (m, map.clone())).unwrap();
    assert!(metrics.rmse > 0.0 && metrics.rmse < 0.5, "{metrics:?}");
    assert_eq!((map.width, map.height), (320, 180), "the error map is the view's size");
    // What the reference does not depend on leaves it current: a classic-AO reference does not change with
    // the sample count, the filter or σ (so a fitted or measured setting can be checked against it) ...
    let traced = v.params;
    let changes: [fn(&mut ao_core::AoParams); 5] = [|p| p.samples = 4, |p| p.filter_width = 13, |p| p.sigma *= 2.0, |p| p.contrast = 2.0, |p| p.lod = true];
    let mut before = metrics;
    for change in changes {
        change(&mut v.params);
        v.dirty = true;
        v.render().unwrap();
        assert!(!v.finished_reference().unwrap().1, "stale after a change the reference does not depend on: {:?}", v.params);
        // One number per frame, whichever view asks: it follows the new frame, and equals the live
        // filtered AO measured afresh against the reference.
        let (now, _) = v.reference_error().unwrap().unwrap();
        let live = v.filtered_ao().unwrap();
        let job = v.measured.reference.as_ref().unwrap();
        let (w, h, mask) = (job.width, job.height, job.mask.clone());
        let a = ao_viewer::measure::truth::reference_image(&reference, w, h);
        let b = ao_viewer::files::compare::FloatImage { width: w, height: h, channels: 1, data: live };
        let fresh = ao_viewer::files::compare::compare(&a, &b, Some(&mask)).unwrap();
        assert_eq!((now.rmse, now.mean_signed), (fresh.rmse, fresh.mean_signed), "{:?}", v.params);
        // (LOD leaves this view's 4 samples as they are: every pixel is inside the first band.)
        if !v.params.lod {
            assert_ne!(now.rmse, before.rmse, "the numbers did not follow {:?}", v.params);
        }
        before = now;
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
    while !v.measured.measure.as_ref().unwrap().done() {
        v.params.samples = 4 + frames_meanwhile % 8;
        v.dirty = true;
        v.render().unwrap();
        frames_meanwhile += 1;
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    let m = v.measured.measure.as_ref().unwrap();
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
    while !v.measured.measure.as_ref().unwrap().done() {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let rows = v.measured.measure.as_ref().unwrap().rows();
    assert_eq!(v.measured.measure.as_ref().unwrap().error(), None);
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
    while !v.measured.fit.as_ref().unwrap().done() {
        v.dirty = true;
        v.render().unwrap();
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    let fit = v.measured.fit.as_ref().unwrap();
    assert_eq!(fit.error(), None);
    assert_eq!(fit.tried(), fit.total);
    let best = fit.best().expect("a generous budget fits something");
    let start = fit.start().expect("the current settings were measured");
    assert!(best.rmse <= start.rmse, "{} > {}", best.rmse, start.rmse);
    // The classic AO reference depends on r: the fit keeps it, so the reference still holds once the fitted
    // settings are applied and its RMSE can be checked against the live view.
    assert_eq!(best.params.radius, start.params.radius);
    v.apply_fit();
    assert_eq!(v.params, best.params);
    v.dirty = true;
    v.render().unwrap();
    assert!(matches!(v.finished_reference(), Some((_, false))), "applying the fit staled the reference");
    let (metrics, _) = v.reference_error().unwrap().expect("the reference holds");
    assert!((metrics.rmse - best.rmse).abs() < 1e-3, "the fit promised {} and the view measures {}", best.rmse, metrics.rmse);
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
    let before = (v.loaded.scene.triangle_count(), v.params, v.camera(), v.view);

    v.renderer.ctx.device.destroy();
    let reason = v.renderer.ctx.lost().expect("a destroyed device reports itself lost");
    assert!(reason.contains("destroyed"), "{reason}");
    // A frame on the lost device does not panic (wgpu drops its work).
    v.dirty = true;
    let _ = v.render();

    let message = v.recover(ao_core::gpu::GpuContext::for_tests().unwrap()).unwrap();
    assert!(message.contains("builtin"), "{message}");
    assert!(v.renderer.ctx.lost().is_none());
    assert_eq!((v.loaded.scene.triangle_count(), v.params, v.camera(), v.view), before, "recovery changed the state");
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
    let passes = |v: &Viewer| v.last_frame.times.iter().map(|t| (t.pass, t.kept)).collect::<Vec<_>>();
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
    // A lit-frame setting: only the shading runs, and the picture changes (the built-in scene's creases
    // lose their reflections' occlusion without specular occlusion).
    let before = v.shown_image().unwrap().0;
    v.params.specular_occlusion = false;
    v.dirty = true;
    v.render().unwrap();
    assert!(passes(&v).contains(&kept_pass(Pass::AoEstimate)) && passes(&v).contains(&kept_pass(Pass::AoFilter)), "{:?}", passes(&v));
    assert!(v.shown_image().unwrap().0.rgba != before.rgba, "turning specular occlusion off changed nothing");
    v.params.specular_occlusion = true;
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
    assert_eq!((v.shown(), v.measured.reference_view), (Shown::Live, ReferenceView::Off));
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
    // With the split off the right view is only remembered: changing it does not part the pin and the view.
    assert_eq!(v.view.split, None);
    v.view.right = View::Depth;
    v.render().unwrap();
    assert_eq!(v.pin_mismatch(), None);
    // The screenshot is what is shown: the wipe, pin left of the divider.
    let dir = tempdir("shown");
    v.compare.wipe_at = 0.25;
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

/// A scene opened in the window gets what the command line gives it: its own lengths (radius, σ, ε, LOD
/// band distance; ε was the old scene's), every setting the user changed kept and named in the notice,
/// and nothing measured on the old scene (pin, reference, fit) carried over.
#[test]
fn a_scene_opened_in_the_window_gets_its_own_lengths_and_says_what_it_kept() {
    let Some(mut v) = viewer() else { return };
    let dir = tempdir("open-scene");
    // A second scene at another size: the built-in one scaled by 10.
    let mut big = ao_viewer::model::builtin::scene();
    for inst in &mut big.instances {
        inst.world_from_local = glam::Mat4::from_scale(glam::Vec3::splat(10.0)) * inst.world_from_local;
    }
    let path = dir.join("big.glb");
    ao_viewer::model::gltf_write::write_glb(&big, &path).unwrap();
    v.params.contrast = 2.0;
    v.params.epsilon *= 3.0;
    v.pin_current().unwrap();
    let summary = v.open_scene(&path.display().to_string()).unwrap();
    let cli = ao_viewer::model::gltf_io::load(&path).unwrap().default_params();
    assert_eq!((v.params.radius, v.params.sigma, v.params.epsilon, v.params.lod_band_distance), (cli.radius, cli.sigma, cli.epsilon, cli.lod_band_distance));
    assert_eq!(v.params.contrast, 2.0, "the user's contrast was not kept");
    assert_eq!(ao_core::AoParams { contrast: cli.contrast, ..v.params }, cli, "only the contrast differs from the command line's settings");
    assert!(summary.contains("kept from before: contrast k 2"), "{summary}");
    // A scene without a camera of its own is framed from outside, and the notice says how to get in.
    assert_eq!(summary.contains("flies in"), v.loaded.scene.cameras.is_empty(), "{summary}");
    assert!(v.measured.pin.is_none(), "the old scene's pin stayed");
}

/// The window's Animation section poses the scene through `Viewer::pose`: the box of the generated sliding
/// scene is where the animation puts it, the recipe records the pose, a recipe restores it, and an
/// animation the file does not have is refused with the pose kept.
#[test]
fn the_window_poses_an_animated_scene_and_a_recipe_restores_the_pose() {
    let Some(mut v) = support::viewer() else { return };
    let dir = support::tempdir("animation");
    let path = dir.path().join("sliding.glb");
    let (scene, animations) = ao_viewer::model::builtin::sliding_box();
    ao_viewer::model::gltf_write::write_animated_glb(&scene, &animations, &path).unwrap();
    v.open_scene(path.to_str().unwrap()).unwrap();
    let box_x = |v: &ao_viewer::window::viewer::Viewer| {
        let scene = &v.loaded.scene;
        let i = scene.instances.iter().find(|i| scene.meshes[i.mesh].name.contains("mesh 2")).unwrap();
        i.world_from_local.transform_point3(glam::Vec3::ZERO).x
    };
    assert!((box_x(&v) + 3.0).abs() < 1e-5, "loaded as the slide starts: {}", box_x(&v));
    v.pose(0, 1.0).unwrap();
    assert!(box_x(&v).abs() < 1e-5, "half way to x = 3 at 1 s: {}", box_x(&v));
    v.render().unwrap();
    let recipe = v.recipe();
    assert_eq!((recipe.animation.as_deref(), recipe.time), (Some("slide"), Some(1.0)));
    let file = dir.path().join("posed.toml");
    std::fs::write(&file, recipe.to_toml().unwrap()).unwrap();
    v.pose(0, 3.5).unwrap();
    v.load_recipe(&file).unwrap();
    assert_eq!(v.loaded.scene.posed(), Some(("slide".to_string(), 1.0)));
    assert!(box_x(&v).abs() < 1e-5);
    assert!(v.pose(3, 1.0).is_err());
    assert!(box_x(&v).abs() < 1e-5, "a refused pose keeps the scene");
}
