//! The surface motion pass (`gpu::motion`): when a scene posed again accumulates with `temporal_reach`,
//! each pixel gets how far its surface moved since the last frame, this frame's point minus the last one's
//! in view space: the sliding box's pixels its slide, the still floor and wall none, a skinned and a
//! morphed surface the difference of their posed positions; without `temporal_reach` the pass does not
//! run.

#![allow(clippy::unwrap_used)]

use ao_viewer::files::scratch::Scratch;
use ao_viewer::gpu::render::{FrameTargets, GpuScene, Present, Renderer, View, ViewSpec};
use ao_viewer::model::camera::Camera;

mod support;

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

/// A skinned quad whose joint rises 2 m in a second and a morphed one whose target lifts it 1 m as its
/// weight goes from 0 to 1: from 0.25 s to 0.5 s their pixels move up by 0.5 m and 0.25 m, the
/// positions' difference, in view space.
#[test]
fn skinned_and_morphed_surfaces_move_by_their_positions_difference() {
    let Some(ctx) = ao_core::gpu::GpuContext::for_tests() else { return };
    let mut renderer = Renderer::new(ctx).unwrap();
    let dir = Scratch::new("motion-vectors-skin");
    let quad = |x0: f32| support::f32_bytes(&[x0, -1.0, 0.0, x0 + 2.0, -1.0, 0.0, x0 + 2.0, 1.0, 0.0, x0, 1.0, 0.0]);
    let position = r#""componentType": 5126, "count": 4, "type": "VEC3", "min": [-3, -1, 0], "max": [3, 1, 0]"#;
    let data: Vec<(Vec<u8>, &str)> = vec![
        (quad(-2.5), position),
        (quad(0.5), position),
        ([0u8, 1, 2, 0, 2, 3].iter().flat_map(|i| u16::from(*i).to_le_bytes()).collect(), r#""componentType": 5123, "count": 6, "type": "SCALAR""#),
        (vec![0u8; 16], r#""componentType": 5121, "count": 4, "type": "VEC4""#),
        (support::f32_bytes(&[1.0, 0.0, 0.0, 0.0].repeat(4)), r#""componentType": 5126, "count": 4, "type": "VEC4""#),
        (support::f32_bytes(&[0.0, 1.0, 0.0].repeat(4)), r#""componentType": 5126, "count": 4, "type": "VEC3""#),
        (support::f32_bytes(&[0.0, 1.0]), r#""componentType": 5126, "count": 2, "type": "SCALAR", "min": [0], "max": [1]"#),
        (support::f32_bytes(&[0.0, 0.0, 0.0, 0.0, 2.0, 0.0]), r#""componentType": 5126, "count": 2, "type": "VEC3""#),
        (support::f32_bytes(&[0.0, 1.0]), r#""componentType": 5126, "count": 2, "type": "SCALAR""#),
    ];
    let body = r#""scenes": [{"nodes": [0, 1, 2]}], "nodes": [{"mesh": 0, "skin": 0}, {"mesh": 1}, {"name": "bone"}],
        "skins": [{"joints": [2]}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "JOINTS_0": 3, "WEIGHTS_0": 4}, "indices": 2}]},
                   {"primitives": [{"attributes": {"POSITION": 1}, "indices": 2, "targets": [{"POSITION": 5}]}], "weights": [0.0]}],
        "animations": [{"name": "rise", "channels": [{"sampler": 0, "target": {"node": 2, "path": "translation"}},
            {"sampler": 1, "target": {"node": 1, "path": "weights"}}],
          "samplers": [{"input": 6, "output": 7}, {"input": 6, "output": 8}]}]"#;
    let path = support::gltf_file(dir.path(), "rise", body, &data);
    let mut scene = ao_viewer::model::gltf_io::load(&path).unwrap();
    let camera = Camera::look_at([0.0, 1.0, 7.0], [0.0, 1.0, 0.0], 50.0);
    let params = ao_core::AoParams { temporal: ao_core::Temporal::Accumulate, temporal_reach: 1.0, ..scene.default_params() };
    let targets = FrameTargets::new(&renderer.ctx.device, 96, 54, params.guard_band_px);
    let spec = ViewSpec::single(View::Ao);
    scene.pose("rise", 0.25).unwrap();
    let before = GpuScene::new(&renderer, &scene);
    renderer.render(&before, &camera, &params, &spec, &targets, Present::None).unwrap();
    scene.pose("rise", 0.5).unwrap();
    let after = before.reposed(&renderer, &scene);
    renderer.render(&after, &camera, &params, &spec, &targets, Present::None).unwrap();
    let moved = ao_core::gpu::read_texture_rgba(&renderer.ctx.device, &renderer.ctx.queue, targets.moved()).unwrap();
    let up = |m: f32| camera.view_from_world().transform_vector3(glam::Vec3::new(0.0, m, 0.0));
    let count = |v: glam::Vec3| moved.iter().filter(|m| glam::Vec3::new(m[0], m[1], m[2]).abs_diff_eq(v, 2e-3)).count();
    let (skinned, morphed, still) = (count(up(0.5)), count(up(0.25)), count(glam::Vec3::ZERO));
    assert!(skinned > 100 && morphed > 100, "skinned {skinned}, morphed {morphed} pixels");
    assert_eq!(skinned + morphed + still, moved.len(), "pixels moved by neither quad's motion");
}
