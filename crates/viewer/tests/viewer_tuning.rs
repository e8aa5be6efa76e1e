//! The viewer's tuning without a window: a slow frame drops to half resolution while a slider moves an AO
//! parameter, and a fit and the Measure sweep can be stopped part way.

// Helpers outside #[test] functions unwrap too (clippy.toml allows it inside them): a panic is the report.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use ao_core::gpu::Pass;
use ao_viewer::gpu::render::View;
use ao_viewer::window::viewer::Viewer;

mod support;
use support::{tempdir, traced, viewer};

/// A slider dragged while full-resolution frames are over the budget renders the AO at half resolution
/// (the same image as half resolution chosen outright), and its release renders full resolution again;
/// the parameters themselves never change, and with the budget at 0 a drag renders at full resolution.
#[test]
fn a_slow_frame_drops_to_half_resolution_while_a_slider_is_dragged() {
    let Some(mut v) = viewer() else { return };
    v.view.left = View::Ao;
    let shown = |v: &mut Viewer| {
        v.dirty = true;
        v.render().unwrap();
        ao_viewer::gpu::readback::read_display(&v.renderer, v.targets().unwrap()).unwrap().rgba
    };
    let (r1, r2) = (v.params.radius, v.params.radius * 1.5);
    v.params.radius = r2;
    let full = shown(&mut v);
    v.params.half_resolution = true;
    let half = shown(&mut v);
    v.params.half_resolution = false;
    assert!(full != half, "half resolution made no difference");

    // Every frame is over a budget of a microsecond.
    v.drag.budget_ms = 1e-3;
    v.params.radius = r1;
    shown(&mut v);
    v.set_slider_drag(true);
    v.params.radius = r2;
    assert!(shown(&mut v) == half, "a drag over budget does not render as half resolution does");
    assert!(v.drag.half && !v.params.half_resolution && v.frame_params().half_resolution);
    // A screenshot taken mid-drag says what it shows.
    let dir = tempdir("drag");
    let shot = dir.join("mid-drag.png");
    v.screenshot(Some(&shot)).unwrap();
    let recipe = std::fs::read_to_string(shot.with_extension("toml")).unwrap();
    assert!(recipe.contains("half_resolution = true"), "{recipe}");
    // The same radius through the rest of the drag: still half resolution (the drag moved r once).
    v.set_slider_drag(true);
    assert!(shown(&mut v) == half && v.drag.half);
    // The release asks for a frame of its own, at full resolution.
    v.set_slider_drag(false);
    assert!(v.dirty, "the release did not ask for a full-resolution frame");
    v.render().unwrap();
    assert!(!v.drag.half);
    assert!(ao_viewer::gpu::readback::read_display(&v.renderer, v.targets().unwrap()).unwrap().rgba == full, "the release does not show full resolution");

    // A drag that moves no AO parameter (the exposure's slider) keeps full resolution, and its AO.
    v.set_slider_drag(true);
    v.renderer.lighting.exposure *= 1.25;
    v.dirty = true;
    v.render().unwrap();
    assert!(!v.drag.half, "the exposure's drag dropped the AO to half resolution");
    assert!(v.last_frame.times.iter().any(|t| t.pass == Pass::AoEstimate && t.kept), "the exposure's drag ran the AO again");
    v.set_slider_drag(false);
    v.renderer.lighting.exposure /= 1.25;
    // Budget 0: never.
    v.drag.budget_ms = 0.0;
    v.set_slider_drag(true);
    assert!(shown(&mut v) == full && !v.drag.half);
    v.set_slider_drag(false);
    // A budget no frame reaches: never either.
    v.drag.budget_ms = 1e9;
    v.set_slider_drag(true);
    assert!(shown(&mut v) == full && !v.drag.half);
}

/// A drag of the strength or the contrast alone is judged by its own frames, which shape the kept sums
/// again: its first frame renders at full resolution even when estimating frames are over the budget, and
/// the drag drops to half only once one of its frames is. A drag of a filter slider is judged as before.
#[test]
fn a_strength_drag_is_judged_by_its_own_reshaping_frames() {
    let Some(mut v) = viewer() else { return };
    v.view.left = View::Ao;
    let ran = |v: &Viewer, pass: Pass| v.last_frame.times.iter().any(|t| t.pass == pass && !t.kept);
    let frame = |v: &mut Viewer| {
        v.dirty = true;
        v.render().unwrap();
    };
    v.params.radius *= 1.2;
    frame(&mut v);
    assert!(ran(&v, Pass::AoEstimate));
    // No budget is reached: the whole drag reshapes at full resolution.
    v.drag.budget_ms = 1e9;
    v.set_slider_drag(true);
    for _ in 0..2 {
        v.params.sigma *= 1.3;
        v.set_slider_drag(true);
        frame(&mut v);
        assert!(!v.drag.half && ran(&v, Pass::AoReshape) && !ran(&v, Pass::AoEstimate), "{:?}", v.last_frame.times);
    }
    v.set_slider_drag(false);
    frame(&mut v);
    // Every frame over a microsecond. A filter slider's drag drops at once (the last full frame was over).
    v.drag.budget_ms = 1e-3;
    v.set_slider_drag(true);
    v.params.filter_width = 9;
    v.set_slider_drag(true);
    frame(&mut v);
    assert!(v.drag.half, "a filter drag over the budget should drop to half resolution");
    v.set_slider_drag(false);
    frame(&mut v);
    // The contrast's drag: its first frame reshapes at full resolution, and being over the budget, the next drops.
    v.set_slider_drag(true);
    v.params.contrast = 1.4;
    v.set_slider_drag(true);
    frame(&mut v);
    assert!(!v.drag.half && ran(&v, Pass::AoReshape), "{:?}", v.last_frame.times);
    v.params.contrast = 1.5;
    v.set_slider_drag(true);
    frame(&mut v);
    assert!(v.drag.half, "a reshape over the budget should drop the drag to half resolution");
    // The release renders full resolution again, by reshaping the full-resolution sums the half-resolution
    // frames left alone; a new drag of σ starts with a full frame again.
    v.set_slider_drag(false);
    frame(&mut v);
    assert!(!v.drag.half && ran(&v, Pass::AoReshape) && !ran(&v, Pass::AoEstimate), "{:?}", v.last_frame.times);
    v.set_slider_drag(true);
    v.params.sigma *= 1.1;
    v.set_slider_drag(true);
    frame(&mut v);
    assert!(!v.drag.half && ran(&v, Pass::AoReshape), "{:?}", v.last_frame.times);
    v.set_slider_drag(false);
}

/// A fit stopped part way ends after the grid point it was trying, without an error, keeps the best of
/// the points it tried, and that best can be applied like a finished fit's.
#[test]
fn a_stopped_fit_keeps_its_best_so_far() {
    let Some(mut v) = viewer() else { return };
    traced(&mut v);
    v.start_fit(1000.0).unwrap();
    let fit = v.measured.fit.as_ref().unwrap();
    while fit.tried() < 2 {
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    let left = fit.remaining_s().expect("a pace once points were tried");
    assert!(left.is_finite() && left > 0.0, "{left}");
    assert!(!fit.stopped());
    fit.stop();
    assert!(fit.stopped());
    assert_eq!(fit.remaining_s(), None, "a stopped fit has no rest of its grid to time");
    while !fit.done() {
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    assert_eq!(fit.error(), None);
    let tried = fit.tried();
    assert!(tried >= 2 && tried < fit.total, "{tried} of {}", fit.total);
    assert_eq!(fit.remaining_s(), None);
    let best = fit.best().expect("a generous budget fits one of the points tried");
    v.apply_fit();
    assert_eq!(v.params, best.params);
}

/// A budget no grid point meets ends the fit after its cheapest point (4 samples, no filter), which
/// every other point reads at least as much as, with its time to say how far off the budget is.
#[test]
fn a_fit_whose_cheapest_point_is_over_budget_ends_there() {
    let Some(mut v) = viewer() else { return };
    traced(&mut v);
    // Far below what any AO pass takes on any adapter at this size.
    v.start_fit(1e-6).unwrap();
    let fit = v.measured.fit.as_ref().unwrap();
    while !fit.done() {
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    assert_eq!(fit.error(), None);
    assert_eq!(fit.tried(), 1, "the fit went on past its cheapest point");
    assert!(fit.best().is_none());
    let fastest = fit.fastest_ms().expect("the cheapest point's time");
    assert!(fastest > 1e-6 && fastest.is_finite(), "{fastest}");
}

/// The Measure sweep can be stopped part way, keeping what it measured, and says how long the rest would
/// take while it runs; opening another scene stops it and the notice says so.
#[test]
fn the_measure_sweep_stops_on_request_and_when_another_scene_opens() {
    let Some(mut v) = viewer() else { return };
    traced(&mut v);
    v.start_measure().unwrap();
    let m = v.measured.measure.as_ref().unwrap();
    while m.measured() < 2 {
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    let left = m.remaining_s().expect("a pace once settings were measured");
    assert!(left.is_finite() && left > 0.0, "{left}");
    m.stop();
    assert_eq!(m.remaining_s(), None, "a stopped sweep has no rest to time");
    while !m.done() {
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    assert_eq!(m.error(), None);
    let measured = m.measured();
    assert!(measured >= 2 && measured < m.total(), "{measured} of {}", m.total());
    assert_eq!(m.rows().len(), measured);

    v.start_measure().unwrap();
    let notice = v.open_scene("builtin").unwrap();
    assert!(notice.contains("stopped") && notice.contains("Measure"), "{notice}");
    assert!(v.measured.measure.is_none());
}
