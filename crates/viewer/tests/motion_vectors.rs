//! The surface motion pass (`gpu::motion`): when a scene posed again accumulates with `temporal_reach`,
//! each pixel gets how far its surface moved since the last frame, this frame's point minus the last one's
//! in view space: the sliding box's pixels its slide, the still floor and wall none; without
//! `temporal_reach` the pass does not run.

#![allow(clippy::unwrap_used)]

use ao_viewer::files::scratch::Scratch;
use ao_viewer::gpu::render::{FrameTargets, GpuScene, Present, Renderer, View, ViewSpec};
use ao_viewer::model::camera::Camera;

#[test]
fn a_sliding_box_gives_its_pixels_its_slide_and_the_still_floor_none() {
    let Some(ctx) = ao_core::gpu::GpuContext::for_tests() else { return };
    let mut renderer = Renderer::new(ctx).unwrap();
    let dir = Scratch::new("motion-vectors");
    let path = dir.path().join("sliding.glb");
    let (scene, animations) = ao_viewer::model::builtin::sliding_box();
    ao_viewer::model::gltf_write::write_animated_glb(&scene, &animations, &path).unwrap();
    let camera = Camera::look_at([0.0, 4.0, 7.0], [0.0, 0.3, 0.0], 50.0);
    let spec = ViewSpec::single(View::Ao);
    // The box slides 6 m in 2 s along +x: from 0.5 s to 0.6 s, by 0.3 m.
    let slide = camera.view_from_world().transform_vector3(glam::Vec3::new(0.3, 0.0, 0.0));
    for reach in [1.0f32, 0.0] {
        let mut scene = ao_viewer::model::gltf_io::load(&path).unwrap();
        let params = ao_core::AoParams { temporal: ao_core::Temporal::Accumulate, temporal_reach: reach, ..scene.default_params() };
        let targets = FrameTargets::new(&renderer.ctx.device, 96, 54, params.guard_band_px);
        scene.pose("slide", 0.5).unwrap();
        let before = GpuScene::new(&renderer, &scene);
        renderer.render(&before, &camera, &params, &spec, &targets, Present::None).unwrap();
        scene.pose("slide", 0.6).unwrap();
        let after = before.reposed(&renderer, &scene);
        renderer.render(&after, &camera, &params, &spec, &targets, Present::None).unwrap();
        let moved = ao_core::gpu::read_texture_rgba(&renderer.ctx.device, &renderer.ctx.queue, targets.moved()).unwrap();
        let (mut sliding, mut still, mut other) = (0, 0, 0);
        for m in &moved {
            let v = glam::Vec3::new(m[0], m[1], m[2]);
            if v.length() < 1e-4 {
                still += 1;
            } else if v.abs_diff_eq(slide, 2e-3) {
                sliding += 1;
            } else {
                other += 1;
            }
        }
        if reach > 0.0 {
            assert!(sliding > 40, "only {sliding} pixels moved with the box ({other} otherwise)");
            assert!(still > 10 * sliding, "{still} still pixels against {sliding} moving");
            assert_eq!(other, 0, "{other} pixels moved by neither the slide nor nothing");
        } else {
            assert_eq!((sliding, other), (0, 0), "without temporal_reach the pass drew motion");
        }
    }
}
