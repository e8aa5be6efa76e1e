//! A file's first animation poses the scene at its first key time: every node it moves takes the
//! translation, rotation, scale and morph weights of that instant, below parents the animation leaves
//! alone; and an animated camera under a moved parent follows the parent's own transform. Any animation
//! poses the scene at any time (`Scene::pose`): translations, scales and weights as a hand computation
//! gives them, rotations slerped, skins following their joints; a channel that cannot be played is left
//! out with a note naming it.

// The fixture outside the #[test] function unwraps too (clippy.toml allows it inside them): a panic is the report.
#![allow(clippy::unwrap_used)]

use ao_viewer::files::scratch::Scratch;

mod support;
use support::{f32_bytes, gltf_file};

/// A 2 x 2 quad (node 2, under node 1 at y = 1) whose translation runs from x = 2 at 0.5 s to x = 4 at
/// 1.5 s and whose scale is 2 from 0.5 s; a one-target morph on it (the target lifts every corner by 1)
/// whose weight is 0.25 at 0.5 s and 1 at 1.5 s; and a camera (node 3, also under node 1) moved from z = 5 to
/// z = 6 over the same keys.
fn animated_gltf(dir: &std::path::Path, quantized_turn: bool) -> std::path::PathBuf {
    let mut bin: Vec<u8> = Vec::new();
    let f32s = |v: &[f32], bin: &mut Vec<u8>| v.iter().for_each(|x| bin.extend_from_slice(&x.to_le_bytes()));
    // 0: positions (48 bytes), 1: the morph target's displacements (48), 2: indices (12), 3: times (8),
    // 4: translations (24), 5: scales (24), 6: weights (8), 7: camera translations (24).
    f32s(&[-1.0, 0.0, -1.0, 1.0, 0.0, -1.0, 1.0, 0.0, 1.0, -1.0, 0.0, 1.0], &mut bin);
    f32s(&[0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0], &mut bin);
    for i in [0u16, 2, 1, 0, 3, 2] {
        bin.extend_from_slice(&i.to_le_bytes());
    }
    f32s(&[0.5, 1.5], &mut bin);
    f32s(&[2.0, 0.0, 0.0, 4.0, 0.0, 0.0], &mut bin);
    f32s(&[2.0, 2.0, 2.0, 2.0, 2.0, 2.0], &mut bin);
    f32s(&[0.25, 1.0], &mut bin);
    f32s(&[0.0, 0.0, 5.0, 0.0, 0.0, 6.0], &mut bin);
    // 8: with `quantized_turn`, a rotation of 90 degrees about x as normalized 16-bit integers (as
    // KHR_mesh_quantization and gltfpack write them), at both keys.
    for _ in 0..2 {
        for q in [23170i16, 0, 0, 23170] {
            bin.extend_from_slice(&q.to_le_bytes());
        }
    }
    let turn = if quantized_turn { r#", {"sampler": 4, "target": {"node": 2, "path": "rotation"}}"# } else { "" };
    std::fs::write(dir.join("moving.bin"), &bin).unwrap();
    let json = format!(
        r#"{{"asset": {{"version": "2.0"}}, "scene": 0, "scenes": [{{"nodes": [0, 1]}}],
  "nodes": [{{"mesh": 1}}, {{"translation": [0.0, 1.0, 0.0], "children": [2, 3]}}, {{"mesh": 0, "name": "mover"}}, {{"camera": 0, "name": "dolly"}}],
  "cameras": [{{"type": "perspective", "name": "dolly", "perspective": {{"yfov": 0.8, "znear": 0.1, "zfar": 100.0}}}}],
  "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0}}, "indices": 2, "targets": [{{"POSITION": 1}}]}}], "weights": [0.0]}},
             {{"primitives": [{{"attributes": {{"POSITION": 0}}, "indices": 2}}]}}],
  "animations": [{{"name": "move", "channels": [
      {{"sampler": 0, "target": {{"node": 2, "path": "translation"}}}},
      {{"sampler": 1, "target": {{"node": 2, "path": "scale"}}}},
      {{"sampler": 2, "target": {{"node": 2, "path": "weights"}}}},
      {{"sampler": 3, "target": {{"node": 3, "path": "translation"}}}}{turn}],
    "samplers": [{{"input": 3, "output": 4}}, {{"input": 3, "output": 5}}, {{"input": 3, "output": 6}}, {{"input": 3, "output": 7}}, {{"input": 3, "output": 8}}]}}],
  "buffers": [{{"uri": "moving.bin", "byteLength": {}}}],
  "bufferViews": [{{"buffer": 0, "byteOffset": 0, "byteLength": 48}}, {{"buffer": 0, "byteOffset": 48, "byteLength": 48}},
                  {{"buffer": 0, "byteOffset": 96, "byteLength": 12}}, {{"buffer": 0, "byteOffset": 108, "byteLength": 8}},
                  {{"buffer": 0, "byteOffset": 116, "byteLength": 24}}, {{"buffer": 0, "byteOffset": 140, "byteLength": 24}},
                  {{"buffer": 0, "byteOffset": 164, "byteLength": 8}}, {{"buffer": 0, "byteOffset": 172, "byteLength": 24}},
                  {{"buffer": 0, "byteOffset": 196, "byteLength": 16}}],
  "accessors": [
    {{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-1.0, 0.0, -1.0], "max": [1.0, 0.0, 1.0]}},
    {{"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3", "min": [0.0, 1.0, 0.0], "max": [0.0, 1.0, 0.0]}},
    {{"bufferView": 2, "componentType": 5123, "count": 6, "type": "SCALAR"}},
    {{"bufferView": 3, "componentType": 5126, "count": 2, "type": "SCALAR", "min": [0.5], "max": [1.5]}},
    {{"bufferView": 4, "componentType": 5126, "count": 2, "type": "VEC3"}},
    {{"bufferView": 5, "componentType": 5126, "count": 2, "type": "VEC3"}},
    {{"bufferView": 6, "componentType": 5126, "count": 2, "type": "SCALAR"}},
    {{"bufferView": 7, "componentType": 5126, "count": 2, "type": "VEC3"}},
    {{"bufferView": 8, "componentType": 5122, "normalized": true, "count": 2, "type": "VEC4"}}]}}"#,
        bin.len()
    );
    let path = dir.join("moving.gltf");
    std::fs::write(&path, json).unwrap();
    path
}

#[test]
fn the_first_animation_poses_the_scene_at_its_first_key() {
    let dir = Scratch::new("gltf-animation");
    let scene = ao_viewer::model::gltf_io::load(&animated_gltf(dir.path(), false)).unwrap();
    assert!(scene.skipped.iter().any(|s| s == "1 animations (drawn as 'move' starts unless posed: --animation, --time)"), "{:?}", scene.skipped);
    let moved = scene.meshes.iter().position(|m| m.name.contains("mesh 0")).unwrap();
    let instance = scene.instances.iter().find(|i| i.mesh == moved).unwrap();
    let world: Vec<glam::Vec3> = scene.meshes[moved].positions.iter().map(|p| instance.world_from_local.transform_point3(glam::Vec3::from(*p))).collect();
    // At 0.5 s: translated to x = 2 under the parent's y = 1, scaled 2, the morph lifting the corners by
    // 0.25 (before the scale: 0.5 after it).
    let (min, max) = world.iter().fold((glam::Vec3::splat(f32::MAX), glam::Vec3::splat(f32::MIN)), |(a, b), p| (a.min(*p), b.max(*p)));
    assert!(min.abs_diff_eq(glam::Vec3::new(0.0, 1.5, -2.0), 1e-5) && max.abs_diff_eq(glam::Vec3::new(4.0, 1.5, 2.0), 1e-5), "{min} {max}");
    // The mesh no animation moves stays where the file puts it.
    let still = scene.instances.iter().find(|i| i.mesh != moved).unwrap();
    assert_eq!(still.world_from_local, glam::Mat4::IDENTITY);
    // The camera under the same parent: its eye at the parent's y = 1 and its own z, at every key.
    let (_, path) = &scene.camera_paths[0];
    for (t, z) in [(0.5, 5.0f32), (1.5, 6.0)] {
        let key = path.keys.iter().find(|k| (k.t - t).abs() < 1e-6).unwrap();
        assert!(glam::Vec3::from(key.camera.eye).abs_diff_eq(glam::Vec3::new(0.0, 1.0, z), 1e-5), "at {t} s: {:?}", key.camera.eye);
    }
    assert!(glam::Vec3::from(scene.cameras[0].camera.eye).abs_diff_eq(glam::Vec3::new(0.0, 1.0, 5.0), 1e-5), "the file's camera as the animation starts");
}

/// The world-space box of the moving quad (the fixture's mesh 0).
fn world_corners(scene: &ao_viewer::model::scene::Scene) -> (glam::Vec3, glam::Vec3) {
    let moved = scene.meshes.iter().position(|m| m.name.contains("mesh 0")).unwrap();
    let instance = scene.instances.iter().find(|i| i.mesh == moved).unwrap();
    scene.meshes[moved]
        .positions
        .iter()
        .map(|p| instance.world_from_local.transform_point3(glam::Vec3::from(*p)))
        .fold((glam::Vec3::splat(f32::MAX), glam::Vec3::splat(f32::MIN)), |(a, b), p| (a.min(p), b.max(p)))
}

/// The moving quad's node also turned 90 degrees about x by a rotation stored as normalized 16-bit
/// integers: the quad stands up.
#[test]
fn a_quantized_rotation_channel_turns_its_node() {
    let dir = Scratch::new("gltf-animation-quantized");
    let scene = ao_viewer::model::gltf_io::load(&animated_gltf(dir.path(), true)).unwrap();
    // Turned about x: the quad's z extent (2 after the scale) becomes y about the parent's 1, and the
    // morph's lift (0.5 after the scale) becomes z.
    let (min, max) = world_corners(&scene);
    assert!(min.abs_diff_eq(glam::Vec3::new(0.0, -1.0, 0.5), 1e-3) && max.abs_diff_eq(glam::Vec3::new(4.0, 3.0, 0.5), 1e-3), "{min} {max}");
}

/// The fixture posed between its keys, after them and before them: translation, scale and the morph's
/// weight each interpolated linearly (x from 2 to 4, weight from 0.25 to 1, over 0.5 to 1.5 s).
#[test]
fn an_animation_poses_the_scene_at_any_time() {
    let dir = Scratch::new("gltf-animation-times");
    let mut scene = ao_viewer::model::gltf_io::load(&animated_gltf(dir.path(), false)).unwrap();
    let loaded = world_corners(&scene);
    for (which, t, x, weight) in [("move", 1.0, 3.0f32, 0.625f32), ("0", 1.25, 3.5, 0.8125), ("move", 9.0, 4.0, 1.0), ("move", 0.0, 2.0, 0.25)] {
        scene.pose(which, t).unwrap();
        // Under the parent's y = 1, scaled 2 about the node: x within 2 of its translation, the lift
        // (the weight times 1, scaled 2) above y = 1.
        let (min, max) = world_corners(&scene);
        let y = 1.0 + 2.0 * weight;
        assert!(
            min.abs_diff_eq(glam::Vec3::new(x - 2.0, y, -2.0), 1e-5) && max.abs_diff_eq(glam::Vec3::new(x + 2.0, y, 2.0), 1e-5),
            "{which} at {t} s: {min} {max}"
        );
        assert_eq!(scene.posed(), Some(("move".to_string(), t)));
    }
    // Posed back at its start, it is the scene as loaded.
    scene.pose("move", 0.5).unwrap();
    assert_eq!(world_corners(&scene), loaded);
    // An animation the file does not have is refused, naming those it has, and the pose is kept.
    let err = scene.pose("walk", 1.0).unwrap_err().to_string();
    assert!(err.contains("no animation 'walk'") && err.contains("0 'move'"), "{err}");
    assert!(scene.pose("move", f64::NAN).is_err());
    assert_eq!(world_corners(&scene), loaded);
}

/// A quad's corner (1, 0, 0) on a node turned from 0 to 120 degrees about y over one second: a
/// quarter of the way it has turned 30 degrees (a normalised lerp of the quaternions gives 27.8), and a
/// STEP channel holds its first value until the second key.
#[test]
fn a_rotation_is_slerped_and_a_step_holds() {
    let dir = Scratch::new("gltf-animation-slerp");
    let half = |deg: f32| (deg.to_radians() / 2.0).sin_cos();
    let (s0, c0) = half(0.0);
    let (s1, c1) = half(120.0);
    let quad = [(
        f32_bytes(&[1.0, 0.0, 0.0, 0.0, 0.0, 1.0, -1.0, 0.0, 0.0]),
        r#""componentType": 5126, "count": 3, "type": "VEC3", "min": [-1, 0, 0], "max": [1, 0, 1]"#,
    )];
    let rest = [
        (f32_bytes(&[0.0, 1.0]), r#""componentType": 5126, "count": 2, "type": "SCALAR", "min": [0], "max": [1]"#),
        (f32_bytes(&[0.0, s0, 0.0, c0, 0.0, s1, 0.0, c1]), r#""componentType": 5126, "count": 2, "type": "VEC4""#),
    ];
    let data: Vec<(Vec<u8>, &str)> = quad.into_iter().chain(rest).collect();
    for (interpolation, at_quarter) in [("LINEAR", 30.0f32), ("STEP", 0.0)] {
        let body = format!(
            r#""scenes": [{{"nodes": [0]}}], "nodes": [{{"mesh": 0}}], "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0}}}}]}}],
            "animations": [{{"name": "turn", "channels": [{{"sampler": 0, "target": {{"node": 0, "path": "rotation"}}}}],
                "samplers": [{{"input": 1, "output": 2, "interpolation": "{interpolation}"}}]}}]"#
        );
        let mut scene = ao_viewer::model::gltf_io::load(&gltf_file(dir.path(), interpolation, &body, &data)).unwrap();
        for (t, deg) in [(0.25, at_quarter), (1.0, 120.0)] {
            scene.pose("turn", t).unwrap();
            let corner = scene.instances[0].world_from_local.transform_point3(glam::Vec3::X);
            // Turning about y takes +x towards -z.
            let turned = (-corner.z).atan2(corner.x).to_degrees();
            assert!((turned - deg).abs() < 1e-2, "{interpolation} at {t} s: turned {turned} degrees, not {deg}");
        }
    }
}

/// A skinned triangle whose one joint is moved up by 2 over a second: at half a second every vertex is
/// 1 higher than at rest; the skinned mesh is placed by its joint alone.
#[test]
fn a_skinned_mesh_follows_its_animated_joint() {
    let dir = Scratch::new("gltf-animation-skin");
    let joints: Vec<u8> = [0u8; 12].to_vec();
    let weights = f32_bytes(&[1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]);
    let data: Vec<(Vec<u8>, &str)> = vec![
        (f32_bytes(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0]), r#""componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 0, 1]"#),
        (joints, r#""componentType": 5121, "count": 3, "type": "VEC4""#),
        (weights, r#""componentType": 5126, "count": 3, "type": "VEC4""#),
        (f32_bytes(&[0.0, 1.0]), r#""componentType": 5126, "count": 2, "type": "SCALAR", "min": [0], "max": [1]"#),
        (f32_bytes(&[0.0, 0.0, 0.0, 0.0, 2.0, 0.0]), r#""componentType": 5126, "count": 2, "type": "VEC3""#),
    ];
    let body = r#""scenes": [{"nodes": [0, 1]}], "nodes": [{"mesh": 0, "skin": 0, "translation": [50, 0, 0]}, {"name": "bone"}],
        "skins": [{"joints": [1]}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "JOINTS_0": 1, "WEIGHTS_0": 2}}]}],
        "animations": [{"name": "lift", "channels": [{"sampler": 0, "target": {"node": 1, "path": "translation"}}], "samplers": [{"input": 3, "output": 4}]}]"#;
    let mut scene = ao_viewer::model::gltf_io::load(&gltf_file(dir.path(), "skin", body, &data)).unwrap();
    let ys = |scene: &ao_viewer::model::scene::Scene| scene.meshes[0].positions.iter().map(|p| p[1]).collect::<Vec<f32>>();
    assert_eq!(ys(&scene), vec![0.0; 3]);
    scene.pose("lift", 0.5).unwrap();
    assert_eq!(ys(&scene), vec![1.0; 3]);
    assert_eq!(scene.meshes[0].positions[1][0], 1.0, "the skinned node's own translation does not apply");
    assert_eq!(scene.instances[0].world_from_local, glam::Mat4::IDENTITY);
}

/// Channels that cannot be played (times that do not increase, a NaN value) are left out with a note
/// naming the animation, the channel and why; the file loads, and its good channel plays.
#[test]
fn a_bad_animation_channel_is_skipped_with_a_note() {
    let dir = Scratch::new("gltf-animation-bad");
    let data: Vec<(Vec<u8>, &str)> = vec![
        (f32_bytes(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0]), r#""componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 0, 1]"#),
        (f32_bytes(&[0.0, 1.0, 1.0]), r#""componentType": 5126, "count": 3, "type": "SCALAR", "min": [0], "max": [1]"#),
        (f32_bytes(&[0.0; 9]), r#""componentType": 5126, "count": 3, "type": "VEC3""#),
        (f32_bytes(&[0.0, 1.0]), r#""componentType": 5126, "count": 2, "type": "SCALAR", "min": [0], "max": [1]"#),
        (f32_bytes(&[1.0, 1.0, 1.0, f32::NAN, 1.0, 1.0]), r#""componentType": 5126, "count": 2, "type": "VEC3""#),
        (f32_bytes(&[0.0, 0.0, 0.0, 4.0, 0.0, 0.0]), r#""componentType": 5126, "count": 2, "type": "VEC3""#),
    ];
    let body = r#""scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}], "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
        "animations": [{"name": "bad", "channels": [{"sampler": 0, "target": {"node": 0, "path": "translation"}},
            {"sampler": 1, "target": {"node": 0, "path": "scale"}}, {"sampler": 2, "target": {"node": 0, "path": "translation"}}],
          "samplers": [{"input": 1, "output": 2}, {"input": 3, "output": 4}, {"input": 3, "output": 5}]}]"#;
    let mut scene = ao_viewer::model::gltf_io::load(&gltf_file(dir.path(), "bad", body, &data)).unwrap();
    let notes = scene.skipped.join("; ");
    assert!(notes.contains("animation 'bad' channel 0 (node 0 Translation) skipped: key times do not increase"), "{notes}");
    assert!(notes.contains("animation 'bad' channel 1 (node 0 Scale) skipped: a value is not finite"), "{notes}");
    scene.pose("bad", 0.5).unwrap();
    let moved = scene.instances[0].world_from_local.transform_point3(glam::Vec3::ZERO);
    assert_eq!(moved, glam::Vec3::new(2.0, 0.0, 0.0), "the good channel plays");
}

/// The generated foliage, written and read back: alpha-tested, double-sided cards with their blades'
/// texture, swayed by "wind" about their roots (the tips move, the roots stay on the ground).
#[test]
fn the_generated_foliage_is_alpha_tested_and_sways_about_its_roots() {
    let dir = Scratch::new("gltf-animation-foliage");
    let path = dir.path().join("foliage.glb");
    let (scene, animations) = ao_viewer::model::builtin::foliage();
    ao_viewer::model::gltf_write::write_animated_glb(&scene, &animations, &path).unwrap();
    let mut loaded = ao_viewer::model::gltf_io::load(&path).unwrap();
    let grass = loaded.materials.iter().find(|m| m.name == "grass").unwrap();
    assert_eq!((grass.alpha_cutoff, grass.double_sided), (Some(0.5), true));
    let texture = &loaded.textures[grass.base_color_texture.unwrap()];
    assert_eq!((texture.width, texture.height), (64, 64));
    let cut = texture.rgba8.chunks(4).filter(|p| p[3] == 0).count();
    assert!(cut > 64 * 64 / 4 && cut < 64 * 64 * 9 / 10, "{cut} texels cut out");
    assert_eq!(loaded.instances.len(), 50);
    let at = |s: &ao_viewer::model::scene::Scene, p: glam::Vec3| s.instances[2..].iter().map(|i| i.world_from_local.transform_point3(p)).collect::<Vec<_>>();
    let (tips, roots) = (at(&loaded, glam::Vec3::Y), at(&loaded, glam::Vec3::ZERO));
    loaded.pose("wind", 0.5).unwrap();
    let moved = tips.iter().zip(at(&loaded, glam::Vec3::Y)).filter(|(a, b)| a.distance(*b) > 0.05).count();
    assert!(moved > 40, "only {moved} of 48 cards swayed");
    for (a, b) in roots.iter().zip(at(&loaded, glam::Vec3::ZERO)) {
        assert!(a.distance(b) < 1e-5, "a root moved from {a} to {b}");
    }
}
