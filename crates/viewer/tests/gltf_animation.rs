//! A file's first animation poses the scene at its first key time: every node it moves takes the
//! translation, rotation, scale and morph weights of that instant, below parents the animation leaves
//! alone; and an animated camera under a moved parent follows the parent's own transform.

// The fixture outside the #[test] function unwraps too (clippy.toml allows it inside them): a panic is the report.
#![allow(clippy::unwrap_used)]

use ao_viewer::files::scratch::Scratch;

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
    assert!(scene.skipped.iter().any(|s| s == "1 animations (not played; drawn as 'move' starts)"), "{:?}", scene.skipped);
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
