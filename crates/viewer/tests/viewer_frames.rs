//! The viewer's frames without a window: half resolution keeps and brings up only what is read, a split
//! compares two methods on one frame, an accumulating view renders until its history is full, and the path
//! player records, plays, saves and opens paths.

// Helpers outside #[test] functions unwrap too (clippy.toml allows it inside them): a panic is the report.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use ao_core::gpu::Pass;
use ao_viewer::gpu::render::View;
use ao_viewer::window::viewer::Viewer;

mod support;
use support::{tempdir, viewer};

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
    assert!(v.last_frame.times.iter().any(|t| t.pass == Pass::AoEstimate && t.kept), "{:?}", v.last_frame.times);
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
    v.compare.right_method = Some(Method::Hbao);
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
    assert_eq!(v.last_frame.right_ao_ms.map(|(m, _)| m), Some(Method::Hbao));
    assert_eq!(v.last_frame.ao_ms.map(|(m, _)| m), Some(Method::Alchemy));

    // The pin: Alchemy pinned, HBAO live.
    v.view.split = None;
    v.compare.right_method = None;
    display(&mut v);
    v.pin_current().unwrap();
    assert_eq!(v.measured.pin.as_ref().and_then(|p| p.ao_ms).map(|(m, _)| m), Some(Method::Alchemy));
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
    assert!(v.last_frame.times.iter().any(|t| t.pass == Pass::AoEstimate && t.kept), "{:?}", v.last_frame.times);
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
        assert!(v.last_frame.times.iter().any(|t| t.pass == Pass::GBuffer && t.kept), "{:?}", v.last_frame.times);
        v.renderer.reuse = false;
        let fresh = frame(&mut v);
        assert_eq!(tuned, fresh, "step {step}: a tuning frame on the kept half-size G-buffer differs from a fresh one");
        v.controller.orbit(35.0, -8.0);
    }
}

/// At full resolution a frame that changes only the strength or the contrast shapes the kept estimate's
/// sums again instead of estimating; its raw and filtered AO equal a fresh frame's, and a change of the
/// radius estimates again.
#[test]
fn a_strength_or_contrast_change_reshapes_the_kept_estimate_as_a_fresh_frame_makes_it() {
    let Some(mut v) = viewer() else { return };
    v.view = ao_viewer::model::view::ViewSpec::single(View::Ao);
    let frame = |v: &mut Viewer| {
        v.dirty = true;
        v.render().unwrap();
        (v.raw_estimate().unwrap(), v.filtered_ao().unwrap())
    };
    let ran = |v: &Viewer, pass: Pass| v.last_frame.times.iter().any(|t| t.pass == pass && !t.kept);
    v.renderer.reuse = true;
    // A radius of its own, so the first frame estimates (with reuse, keeping the sums).
    v.params.radius *= 1.01;
    let first = frame(&mut v);
    assert!(ran(&v, Pass::AoEstimate), "{:?}", v.last_frame.times);
    for step in 0..3 {
        if step == 1 {
            v.params.contrast = 1.7;
        } else {
            v.params.sigma *= 1.8;
        }
        let tuned = frame(&mut v);
        assert!(ran(&v, Pass::AoReshape) && !ran(&v, Pass::AoEstimate), "step {step}: {:?}", v.last_frame.times);
        v.renderer.reuse = false;
        let fresh = frame(&mut v);
        v.renderer.reuse = true;
        assert_eq!(tuned, fresh, "step {step}: the reshaped frame differs from a fresh one");
        assert_ne!(tuned.0, first.0, "step {step}: the new strength or contrast changed nothing");
        // The fresh frame (without reuse) wrote no sums, so those kept before it still hold: the next
        // tuning frame reshapes them, and equals a fresh frame too.
        v.params.sigma *= 1.1;
        let after = frame(&mut v);
        assert!(ran(&v, Pass::AoReshape) && !ran(&v, Pass::AoEstimate), "step {step}: {:?}", v.last_frame.times);
        v.renderer.reuse = false;
        assert_eq!(after, frame(&mut v), "step {step}: a reshape after a fresh frame differs from a fresh one");
        v.renderer.reuse = true;
    }
    v.params.radius *= 1.5;
    frame(&mut v);
    assert!(ran(&v, Pass::AoEstimate) && !ran(&v, Pass::AoReshape), "a new radius must estimate again: {:?}", v.last_frame.times);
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
    assert!(v.last_frame.times.iter().any(|t| t.pass == Pass::AoTemporal && !t.kept), "no accumulation pass ran");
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
    let with_samples = v.last_frame.ao_ms.unwrap().1;
    v.params.samples = 0;
    v.dirty = true;
    v.render().unwrap();
    let without = v.last_frame.ao_ms.unwrap().1;
    eprintln!("AO time: {with_samples:.3} ms at 12 samples, {without:.3} ms at 0");
    assert!(without < with_samples, "the AO time stayed at {without} ms after samples went to 0 (was {with_samples})");
}
