//! The window's lit reference: traced in the background for the view, then the live method's lit frame
//! against it with the split; it stops holding when the camera moves, and a shading setting changes the
//! lit frame's error without tracing again.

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
    let start = std::time::Instant::now();
    while !v.lit_reference.as_ref().unwrap().finished() {
        assert!(v.lit_reference.as_ref().unwrap().error().is_none(), "{:?}", v.lit_reference.as_ref().unwrap().error());
        assert!(start.elapsed().as_secs() < 300, "the lit reference took over 5 minutes");
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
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
