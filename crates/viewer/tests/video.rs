//! `video`: frames along a camera path, identical to `render` without accumulation; accumulation lowers
//! the flicker of an orthographic pan against the same frames without it; bad path files are refused by key
//! and field.

// Helpers outside #[test] functions unwrap too: a panic is the report.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::process::{Command, Output};

use ao_core::gpu::GpuContext;
use ao_viewer::files::scratch::Scratch;

fn ao_viewer(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ao-viewer")).args(args).output().unwrap()
}

/// `video` of the built-in scene along `path` into `out` at `size`, AO view, with `extra` arguments.
fn video_builtin(path: &std::path::Path, out: &std::path::Path, size: &str, extra: &[&str]) -> Output {
    let base = ["video", "builtin", "--path", path.to_str().unwrap(), "-o", out.to_str().unwrap(), "--size", size, "--view", "ao"];
    ao_viewer(&[&base[..], extra].concat())
}

fn lines(out: &Output) -> Vec<serde_json::Value> {
    assert!(out.status.success(), "failed: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8_lossy(&out.stdout).lines().map(|l| serde_json::from_str(l).unwrap()).collect()
}

const KEY_A: &str = "eye = [6.0, 5.0, 9.0]\ntarget = [0.0, 1.0, 0.0]\nfov_y_deg = 45.0\n";
const KEY_B: &str = "eye = [7.0, 4.5, 8.0]\ntarget = [0.2, 1.0, 0.0]\nfov_y_deg = 45.0\n";
const KEY_C: &str = "eye = [8.0, 4.0, 6.5]\ntarget = [0.4, 1.0, 0.0]\nfov_y_deg = 45.0\n";

#[test]
fn without_accumulation_a_frame_is_what_render_makes_from_its_camera() {
    if GpuContext::for_tests().is_none() {
        return;
    }
    let dir = Scratch::new("video-render");
    let path = dir.path().join("path.toml");
    std::fs::write(&path, format!("fps = 1\n[[key]]\nt = 0.0\n{KEY_A}[[key]]\nt = 1.0\n{KEY_B}[[key]]\nt = 2.0\n{KEY_C}")).unwrap();
    let out = dir.path().join("frames");
    let run = lines(&video_builtin(&path, &out, "96x54", &[]));
    assert_eq!(run.len(), 4, "three frames and a summary: {run:?}");
    assert_eq!(run[3]["frames"], 3);
    // Frame 1 sits on the middle key: its camera, rendered alone.
    let camera = dir.path().join("camera.toml");
    std::fs::write(&camera, KEY_B).unwrap();
    let alone = dir.path().join("alone.png");
    lines(&ao_viewer(&["render", "builtin", "--camera", camera.to_str().unwrap(), "--size", "96x54", "--view", "ao", "-o", alone.to_str().unwrap()]));
    let frame = out.join("frame_00001.png");
    let compared = ao_viewer(&["compare", frame.to_str().unwrap(), alone.to_str().unwrap(), "--threshold", "0"]);
    let c = lines(&compared);
    assert_eq!((c[0]["rmse"].as_f64(), c[0]["max_abs"].as_f64()), (Some(0.0), Some(0.0)), "frame 1 and render differ: {c:?}");
    // The other frames differ from it: the camera moved.
    let first = out.join("frame_00000.png");
    let c = lines(&ao_viewer(&["compare", first.to_str().unwrap(), alone.to_str().unwrap(), "--threshold", "1"]));
    assert!(c[0]["max_abs"].as_f64().unwrap() > 0.0);
}

#[test]
fn accumulation_lowers_the_flicker_of_a_pan() {
    if GpuContext::for_tests().is_none() {
        return;
    }
    let dir = Scratch::new("video-pan");
    let path = dir.path().join("pan.toml");
    // An orthographic pan of one pixel a frame at 160x90 (6 units tall: 1/15 unit a pixel), 8 frames.
    let key =
        |t: f64, x: f64| format!("[[key]]\nt = {t}\neye = [{x}, 5.0, 7.0]\ntarget = [{x}, 0.3, 0.0]\nprojection = \"orthographic\"\northo_height = 6.0\n");
    std::fs::write(&path, format!("fps = 1\n{}{}", key(0.0, 0.0), key(7.0, 7.0 * 6.0 / 90.0))).unwrap();
    let out = dir.path().join("frames");
    let preview = dir.path().join("preview.png");
    let run = lines(&video_builtin(&path, &out, "160x90", &["--set", "temporal=accumulate", "--against-off", "--preview", preview.to_str().unwrap()]));
    let summary = run.last().unwrap();
    let ratio = summary["flicker_ratio_to_off"].as_f64().unwrap();
    eprintln!("flicker with accumulation / without: {ratio:.3}");
    assert!(ratio < 0.5, "accumulation left the flicker at {ratio:.3} of without: {summary}");
    assert!(std::fs::metadata(&preview).unwrap().len() > 1000, "no preview written");
    assert!(out.join("frame_00007.png").exists());
}

#[test]
fn bad_camera_paths_are_refused_naming_the_key_and_the_field() {
    let dir = Scratch::new("video-bad");
    for (text, expect) in [
        (format!("fps = 1\n[[key]]\nt = 0.0\n{KEY_A}"), "at least two"),
        (format!("fps = 1\n[[key]]\nt = 1.0\n{KEY_A}[[key]]\nt = 1.0\n{KEY_B}"), "key 2: t"),
        (format!("fps = 1\n[[key]]\nt = 0.0\n{KEY_A}[[key]]\nt = 1.0\n{}", KEY_B.replace("4.5", "nan")), "key 2: eye"),
        (format!("fps = 1\n[[key]]\nt = 0.0\n{KEY_A}zoom = 2\n[[key]]\nt = 1.0\n{KEY_B}"), "zoom"),
    ] {
        let path = dir.path().join("bad.toml");
        std::fs::write(&path, &text).unwrap();
        let out = ao_viewer(&["video", "builtin", "--path", path.to_str().unwrap(), "-o", dir.path().join("x").to_str().unwrap()]);
        assert!(!out.status.success(), "{text:?} was accepted");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains(expect) && stderr.contains("bad.toml"), "{text:?}: {stderr}");
    }
}

#[test]
fn an_accumulated_render_records_its_frames_and_renders_again_from_its_recipe() {
    if GpuContext::for_tests().is_none() {
        return;
    }
    let dir = Scratch::new("video-recipe");
    let p = |name: &str| dir.path().join(name).to_str().unwrap().to_string();
    let base = ["render", "builtin", "--size", "96x54", "--view", "ao"];
    let run = |extra: &[&str]| lines(&ao_viewer(&[&base[..], extra].concat()));
    let accumulated = run(&["--set", "temporal=accumulate", "--frames", "8", "-o", &p("acc.png")]);
    assert_eq!(accumulated[0]["frames"], 8);
    run(&["--from", &p("acc.png"), "-o", &p("again.png")]);
    let same = lines(&ao_viewer(&["compare", &p("acc.png"), &p("again.png"), "--threshold", "0"]));
    assert_eq!(same[0]["max_abs"].as_f64(), Some(0.0), "render --from did not accumulate the recipe's frames: {same:?}");
    // One frame of an accumulation is the still frame; eight differ from it.
    run(&["--set", "temporal=accumulate", "-o", &p("one.png")]);
    run(&["-o", &p("off.png")]);
    let first = lines(&ao_viewer(&["compare", &p("one.png"), &p("off.png"), "--threshold", "0"]));
    assert_eq!(first[0]["max_abs"].as_f64(), Some(0.0), "frame 0 of an accumulation is not the still frame");
    let moved = lines(&ao_viewer(&["compare", &p("acc.png"), &p("off.png"), "--threshold", "1"]));
    assert!(moved[0]["max_abs"].as_f64().unwrap() > 0.0, "eight accumulated frames equal one");
}

#[test]
fn sweep_measures_each_setting_in_motion() {
    if GpuContext::for_tests().is_none() {
        return;
    }
    let dir = Scratch::new("video-sweep");
    let out = dir.path().join("sweep");
    let run =
        ao_viewer(&["sweep", "builtin", "--out", out.to_str().unwrap(), "--size", "96x54", "--spp", "2", "--frames", "1", "--methods", "alchemy", "--motion"]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let csv = std::fs::read_to_string(out.join("trade.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (samples, width, scale, lod, half, flicker) =
        (col("samples"), col("filter_width"), col("scale"), col("lod"), col("half_resolution"), col("flicker_in_motion"));
    let at = |s: &str| -> f64 {
        let line = csv
            .lines()
            .skip(1)
            .map(|l| l.split(',').collect::<Vec<_>>())
            .find(|c| c[samples] == s && c[width] == "1" && c[scale] == "1" && c[lod] == "false" && c[half] == "false")
            .unwrap();
        line[flicker].parse().unwrap()
    };
    let (few, many) = (at("4"), at("32"));
    eprintln!("flicker in motion, unfiltered: 4 samples {few:.4}, 32 samples {many:.4}");
    assert!(many < few && many > 0.0, "32 samples flicker {many} against 4 samples {few}");
    assert!(std::fs::read_to_string(out.join("trade.md")).unwrap().contains("flicker in motion"));
}

/// A glTF file with a floor quad and a camera node whose translation is animated over three keys (0, 1 and
/// 2 s: x = 0, 1, 3), written beside `dir`'s `anim.bin`.
fn animated_camera_gltf(dir: &std::path::Path) -> std::path::PathBuf {
    let mut bin: Vec<u8> = Vec::new();
    let f32s = |v: &[f32], bin: &mut Vec<u8>| v.iter().for_each(|x| bin.extend_from_slice(&x.to_le_bytes()));
    // 0: quad positions (4 x vec3), 48 bytes; 1: indices (6 x u16) padded to 12 bytes; 2: times; 3: translations.
    f32s(&[-5.0, 0.0, -5.0, 5.0, 0.0, -5.0, 5.0, 0.0, 5.0, -5.0, 0.0, 5.0], &mut bin);
    for i in [0u16, 2, 1, 0, 3, 2] {
        bin.extend_from_slice(&i.to_le_bytes());
    }
    f32s(&[0.0, 1.0, 2.0], &mut bin);
    f32s(&[0.0, 2.0, 6.0, 1.0, 2.0, 6.0, 3.0, 2.0, 6.0], &mut bin);
    std::fs::write(dir.join("anim.bin"), &bin).unwrap();
    let json = format!(
        r#"{{"asset": {{"version": "2.0"}}, "scene": 0, "scenes": [{{"nodes": [0, 1]}}],
  "nodes": [{{"mesh": 0}}, {{"camera": 0, "name": "dolly", "translation": [0.0, 2.0, 6.0], "rotation": [-0.2588190, 0.0, 0.0, 0.9659258]}}],
  "cameras": [{{"type": "perspective", "name": "dolly", "perspective": {{"yfov": 0.8, "znear": 0.1, "zfar": 100.0}}}}],
  "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0}}, "indices": 1}}]}}],
  "animations": [{{"channels": [{{"sampler": 0, "target": {{"node": 1, "path": "translation"}}}}], "samplers": [{{"input": 2, "output": 3, "interpolation": "LINEAR"}}]}}],
  "buffers": [{{"uri": "anim.bin", "byteLength": {}}}],
  "bufferViews": [{{"buffer": 0, "byteOffset": 0, "byteLength": 48}}, {{"buffer": 0, "byteOffset": 48, "byteLength": 12}}, {{"buffer": 0, "byteOffset": 60, "byteLength": 12}}, {{"buffer": 0, "byteOffset": 72, "byteLength": 36}}],
  "accessors": [
    {{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-5.0, 0.0, -5.0], "max": [5.0, 0.0, 5.0]}},
    {{"bufferView": 1, "componentType": 5123, "count": 6, "type": "SCALAR"}},
    {{"bufferView": 2, "componentType": 5126, "count": 3, "type": "SCALAR", "min": [0.0], "max": [2.0]}},
    {{"bufferView": 3, "componentType": 5126, "count": 3, "type": "VEC3"}}]}}"#,
        bin.len()
    );
    let path = dir.join("animated.gltf");
    std::fs::write(&path, json).unwrap();
    path
}

#[test]
fn a_files_animated_camera_is_a_path() {
    let dir = Scratch::new("video-gltf-camera");
    let file = animated_camera_gltf(dir.path());
    let scene = ao_viewer::model::gltf_io::load(&file).unwrap();
    assert_eq!(scene.camera_paths.len(), 1, "{:?}", scene.camera_paths.iter().map(|p| &p.0).collect::<Vec<_>>());
    let (name, path) = &scene.camera_paths[0];
    assert_eq!(name, "dolly");
    // The file's keys, and the animation sampled at 30 frames a second between them (2 s: 61 keys).
    assert_eq!(path.keys.len(), 61);
    // The node's own rotation looks 30 degrees down; the eye follows the translation keys.
    for (t, x) in [(0.0, 0.0f32), (1.0, 1.0), (2.0, 3.0)] {
        let key = path.keys.iter().find(|k| (k.t - t).abs() < 1e-6).unwrap();
        assert!((key.camera.eye[0] - x).abs() < 1e-5 && (key.camera.eye[1] - 2.0).abs() < 1e-5, "{key:?}");
        let dir = glam::Vec3::from(key.camera.target) - glam::Vec3::from(key.camera.eye);
        assert!((dir.y / dir.length() + 0.5).abs() < 1e-3, "looks {dir:?}, not 30 degrees down");
        assert!((key.camera.fov_y_deg - 0.8f32.to_degrees()).abs() < 1e-3);
    }
    // Half way between the keys at 1 s and 2 s the eye is half way (linear glTF keys, linear path).
    assert!((path.camera_at(1.5).eye[0] - 2.0).abs() < 1e-5);
    if GpuContext::for_tests().is_none() {
        return;
    }
    let out = dir.path().join("frames");
    let run =
        lines(&ao_viewer(&["video", file.to_str().unwrap(), "--path", "scene", "--fps", "2", "-o", out.to_str().unwrap(), "--size", "64x36", "--view", "ao"]));
    assert_eq!(run.last().unwrap()["frames"], 5, "2 s at 2 frames a second: {run:?}");
    let missing = ao_viewer(&["video", file.to_str().unwrap(), "--path", "scene:2", "-o", out.to_str().unwrap()]);
    assert!(!missing.status.success() && String::from_utf8_lossy(&missing.stderr).contains("1 animated camera"));
}

/// A camera node 2 up and 6 back under a parent whose scale is animated from 1 to 2 over 2 s (LINEAR), in
/// `dir`'s `scaled.gltf` and `scaled.bin`.
fn scaled_parent_camera_gltf(dir: &std::path::Path) -> std::path::PathBuf {
    let mut bin: Vec<u8> = Vec::new();
    for x in [0.0f32, 2.0, 1.0, 1.0, 1.0, 2.0, 2.0, 2.0] {
        bin.extend_from_slice(&x.to_le_bytes());
    }
    std::fs::write(dir.join("scaled.bin"), &bin).unwrap();
    let json = r#"{"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
  "nodes": [{"name": "rig", "children": [1]}, {"camera": 0, "name": "on the rig", "translation": [0.0, 2.0, 6.0]}],
  "cameras": [{"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1, "zfar": 100.0}}],
  "animations": [{"channels": [{"sampler": 0, "target": {"node": 0, "path": "scale"}}], "samplers": [{"input": 0, "output": 1, "interpolation": "LINEAR"}]}],
  "buffers": [{"uri": "scaled.bin", "byteLength": 32}],
  "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 8}, {"buffer": 0, "byteOffset": 8, "byteLength": 24}],
  "accessors": [
    {"bufferView": 0, "componentType": 5126, "count": 2, "type": "SCALAR", "min": [0.0], "max": [2.0]},
    {"bufferView": 1, "componentType": 5126, "count": 2, "type": "VEC3"}]}"#;
    let path = dir.join("scaled.gltf");
    std::fs::write(&path, json).unwrap();
    path
}

#[test]
fn an_animated_ancestor_scale_moves_the_camera() {
    let dir = Scratch::new("video-gltf-scaled-camera");
    let scene = ao_viewer::model::gltf_io::load(&scaled_parent_camera_gltf(dir.path())).unwrap();
    let (name, path) = scene.camera_paths.first().expect("a camera under a scaled parent is a path");
    assert_eq!(name, "camera 0");
    // The parent's scale grows from 1 to 2: the eye moves out from (0, 2, 6) to (0, 4, 12).
    for (t, k) in [(0.0, 1.0f32), (1.0, 1.5), (2.0, 2.0)] {
        let eye = glam::Vec3::from(path.camera_at(t).eye);
        assert!((eye - glam::Vec3::new(0.0, 2.0 * k, 6.0 * k)).length() < 1e-4, "at {t} s the eye is at {eye}");
    }
}

#[test]
fn the_history_view_shows_the_history_growing_along_a_path() {
    if GpuContext::for_tests().is_none() {
        return;
    }
    let dir = Scratch::new("video-history");
    let path = dir.path().join("pan.toml");
    let key =
        |t: f64, x: f64| format!("[[key]]\nt = {t}\neye = [{x}, 5.0, 7.0]\ntarget = [{x}, 0.3, 0.0]\nprojection = \"orthographic\"\northo_height = 6.0\n");
    std::fs::write(&path, format!("fps = 1\n{}{}", key(0.0, 0.0), key(5.0, 5.0 * 6.0 / 90.0))).unwrap();
    let out = dir.path().join("frames");
    let p = out.to_str().unwrap();
    lines(&ao_viewer(&[
        "video",
        "builtin",
        "--path",
        path.to_str().unwrap(),
        "-o",
        p,
        "--size",
        "160x90",
        "--view",
        "history",
        "--set",
        "temporal=accumulate",
        "--set",
        "temporal_frames=4",
    ]));
    // Red: one frame of history; green: the full four (by hue: the view shades each by its facing).
    let share = |file: &str, colour: fn(&image::Rgba<u8>) -> bool| {
        let img = image::open(out.join(file)).unwrap().to_rgba8();
        let lit: Vec<&image::Rgba<u8>> = img.pixels().filter(|p| p[0] > 40 || p[1] > 40).collect();
        lit.iter().filter(|p| colour(p)).count() as f64 / lit.len().max(1) as f64
    };
    let red = |p: &image::Rgba<u8>| p[0] > 100 && u16::from(p[0]) > 3 * u16::from(p[1]);
    let green = |p: &image::Rgba<u8>| p[1] > 100 && u16::from(p[1]) > 2 * u16::from(p[0]);
    assert!(share("frame_00000.png", red) > 0.99, "frame 0 should be all one-frame history");
    let full = share("frame_00005.png", green);
    assert!(full > 0.9, "after 5 frames of a pan only {full:.3} of the pixels have the full history");
}

#[test]
fn accumulation_runs_at_half_resolution_too() {
    if GpuContext::for_tests().is_none() {
        return;
    }
    let dir = Scratch::new("video-half");
    let path = dir.path().join("still.toml");
    std::fs::write(&path, format!("fps = 1\n[[key]]\nt = 0.0\n{KEY_A}[[key]]\nt = 7.0\n{KEY_A}")).unwrap();
    let out = dir.path().join("frames");
    let run = lines(&video_builtin(&path, &out, "160x90", &["--set", "temporal=accumulate", "--set", "half_resolution=true", "--against-off", "--converged"]));
    let summary = run.last().unwrap();
    let errors = |run: usize| summary["runs"][run]["error_per_frame"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect::<Vec<_>>();
    let (on, off) = (errors(0), errors(1));
    eprintln!("half resolution, still: error {:.4} after 8 frames against {:.4} for one", on[7], off[0]);
    assert!(on[7] < 0.6 * off[0], "eight accumulated half-resolution frames: {on:?} against {off:?}");
    // The ghosting figure is the worst ratio from frame 1 on: frame 0 is the same in both runs.
    let worst = on.iter().zip(&off).skip(1).map(|(a, b)| a / b).fold(f64::NEG_INFINITY, f64::max);
    let reported = summary["worst_frame_error_ratio_to_off"].as_f64().unwrap();
    assert!((reported - worst).abs() < 1e-9 * worst, "reported {reported}, frames 1 and later give {worst}");
    assert!(worst < 1.0 && (on[0] - off[0]).abs() < 1e-12, "{on:?} against {off:?}");
}

/// A still camera watching the sliding box's animation (`animation = "slide"` in the path, two equal
/// keys): frame k is posed at its path time, so without accumulation it is exactly what `render
/// --animation slide --time t_k` makes; the box moves between frames, and a recipe written by `render`
/// reproduces its pose.
#[test]
fn a_paths_animation_poses_each_frame_at_its_time() {
    if GpuContext::for_tests().is_none() {
        return;
    }
    let dir = Scratch::new("video-animation");
    let scene = dir.path().join("sliding.glb");
    lines(&ao_viewer(&["export-builtin", scene.to_str().unwrap(), "--scene", "sliding-box"]));
    let key = "eye = [0.0, 4.0, 7.0]\ntarget = [0.0, 0.3, 0.0]\nfov_y_deg = 50.0\n";
    let path = dir.path().join("still.toml");
    std::fs::write(&path, format!("fps = 2\nanimation = \"slide\"\n[[key]]\nt = 0.0\n{key}[[key]]\nt = 1.5\n{key}")).unwrap();
    let out = dir.path().join("frames");
    let base = ["video", scene.to_str().unwrap(), "--path", path.to_str().unwrap(), "-o", out.to_str().unwrap(), "--size", "96x54", "--view", "ao"];
    let run = lines(&ao_viewer(&base));
    assert_eq!(run.len(), 5, "four frames and a summary: {run:?}");
    let camera = dir.path().join("camera.toml");
    std::fs::write(&camera, key).unwrap();
    let alone = dir.path().join("alone.png");
    let rendered = ["render", scene.to_str().unwrap(), "--camera", camera.to_str().unwrap(), "--size", "96x54", "--view", "ao"];
    let line = lines(&ao_viewer(&[&rendered[..], &["--animation", "slide", "--time", "1.0", "-o", alone.to_str().unwrap()]].concat()));
    let frame = out.join("frame_00002.png");
    let c = lines(&ao_viewer(&["compare", frame.to_str().unwrap(), alone.to_str().unwrap(), "--threshold", "0"]));
    assert_eq!((c[0]["rmse"].as_f64(), c[0]["max_abs"].as_f64()), (Some(0.0), Some(0.0)), "frame 2 (t = 1 s) and render differ: {c:?}");
    let first = out.join("frame_00000.png");
    let c = lines(&ao_viewer(&["compare", first.to_str().unwrap(), frame.to_str().unwrap(), "--threshold", "1"]));
    assert!(c[0]["max_abs"].as_f64().unwrap() > 0.1, "the box did not move: {c:?}");
    // The image's recipe holds the pose: rendered from it, the same image.
    assert!(line[0]["loaded"].as_str().unwrap().contains("animations"), "{line:?}");
    let again = dir.path().join("again.png");
    lines(&ao_viewer(&["render", "--from", alone.to_str().unwrap(), "-o", again.to_str().unwrap()]));
    let c = lines(&ao_viewer(&["compare", again.to_str().unwrap(), alone.to_str().unwrap(), "--threshold", "0"]));
    assert_eq!(c[0]["max_abs"].as_f64(), Some(0.0), "render --from lost the pose: {c:?}");
    // An animation the file does not have is refused, naming the ones it has.
    let bad = ao_viewer(&[&rendered[..], &["--animation", "walk", "-o", again.to_str().unwrap()]].concat());
    assert!(!bad.status.success() && String::from_utf8_lossy(&bad.stderr).contains("0 'slide'"), "{}", String::from_utf8_lossy(&bad.stderr));
}
