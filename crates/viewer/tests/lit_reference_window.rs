//! The window's lit reference: traced in the background for the view, then the live method's lit frame
//! against it with the split; it stops holding when the camera moves, and a shading setting changes the
//! lit frame's error without tracing again; it traces the light the window shades with, whatever became of
//! the file that light came from.

// The helpers outside the #[test] function unwrap too (clippy.toml allows it inside them): a panic is the report.
#![allow(clippy::unwrap_used)]

mod support;

#[test]
fn the_lit_reference_traces_in_the_background_and_measures_the_live_lit_frame() {
    let Some(mut v) = support::viewer() else { return };
    // Shown as an AO view: the lit reference renders the lit frame for itself.
    v.show_view(ao_viewer::gpu::render::View::Ao);
    v.render().unwrap();
    let message = v.start_lit_reference(16).unwrap();
    assert!(message.contains("16 rays"), "{message}");
    finish_lit_reference(&mut v);
    let split = v.lit_split().unwrap().expect("a finished lit reference that holds gives a split");
    let (method, total) = &split.methods[0];
    assert_eq!(method, v.params.method.as_str());
    for e in [total, &split.shading, &split.model] {
        assert!(e.rmse.is_finite() && e.rmse > 0.0 && e.relative < 0.5, "{split:?}");
    }
    // The perfect AO leaves less than the live one does.
    assert!(split.model.rmse < total.rmse, "{split:?}");
    // Without specular occlusion the lit frame measures differently, against the same reference.
    v.params.specular_occlusion = false;
    let other = v.lit_split().unwrap().unwrap();
    assert_ne!(other.methods[0].1.rmse, total.rmse);
    // A moved camera: the reference no longer holds, and says why.
    v.controller.orbit(15.0, 0.0);
    v.render().unwrap();
    assert_eq!(v.lit_reference_changes(), vec!["the camera".to_string()]);
    assert!(v.lit_split().unwrap().is_none());
}

fn finish_lit_reference(v: &mut ao_viewer::window::viewer::Viewer) {
    let start = std::time::Instant::now();
    while !v.measured.lit_reference.as_ref().unwrap().finished() {
        assert!(v.measured.lit_reference.as_ref().unwrap().error().is_none(), "{:?}", v.measured.lit_reference.as_ref().unwrap().error());
        assert!(start.elapsed().as_secs() < 300, "the lit reference took over 5 minutes");
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
}

/// An environment opened from a file and the file then removed: the lit reference traces the light the
/// window shades with (it does not read the file again), so the shading's own error stays small, where
/// the procedural sky in its place would leave the traced light nothing like the shaded one.
#[test]
fn the_lit_reference_traces_the_environment_the_window_shades_with_after_its_file_is_gone() {
    let Some(mut v) = support::viewer() else { return };
    let dir = support::tempdir("lit-reference-environment");
    let path = dir.join("grey.hdr");
    let (w, h) = (64u32, 32u32);
    let texels = vec![image::Rgb([2.0f32, 2.0, 2.0]); (w * h) as usize];
    image::codecs::hdr::HdrEncoder::new(std::fs::File::create(&path).unwrap()).encode(&texels, w as usize, h as usize).unwrap();
    v.open_environment(&path).unwrap();
    std::fs::remove_file(&path).unwrap();
    v.render().unwrap();
    v.start_lit_reference(8).unwrap();
    finish_lit_reference(&mut v);
    let split = v.lit_split().unwrap().expect("a finished lit reference that holds gives a split");
    assert!(split.shading.relative < 0.1, "the traced light is not the shaded one: {split:?}");
}
