//! The real window under Xvfb on the real adapter: the app renders the built-in scene, saves a screenshot
//! through its own screenshot path, and the screenshot shows AO darkening the room corner; it does so again
//! after its device is destroyed mid-run; and a storm of resizes neither crashes it nor grows its memory.
//! Needs `xvfb-run` and `xdotool` (`.ci/run` installs them); without them the tests say so, and fail under
//! CI=true.

// Helpers outside #[test] functions unwrap too (clippy.toml allows it inside them): a panic is the report.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::PathBuf;
use std::process::Command;

use ao_core::gpu::GpuContext;
use ao_viewer::files::recipe::Recipe;
use glam::Vec3;

/// One virtual X server at a time: `xvfb-run -a` picks a free display number by looking for lock files, so
/// servers started at the same moment by parallel tests can pick the same one and one viewer finds no
/// server. Each test holds this while its server runs.
static ONE_SERVER: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn one_server() -> std::sync::MutexGuard<'static, ()> {
    ONE_SERVER.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// Whether `command` is on the PATH; without it the test says so, and under CI=true fails.
fn have(command: &str, package: &str) -> bool {
    let found = Command::new("sh").args(["-c", &format!("command -v {command}")]).output().map(|o| o.status.success()).unwrap_or(false);
    if !found {
        let in_ci = std::env::var("CI").map(|v| v == "true").unwrap_or(false);
        assert!(!in_ci, "CI=true and {command} is missing (apt-get install {package})");
        eprintln!("SKIPPED: {command} is not installed (apt-get install {package})");
    }
    found
}

fn have_xvfb() -> bool {
    have("xvfb-run", "xvfb")
}

fn pixel_of(recipe: &Recipe, p: Vec3) -> (u32, u32) {
    let v = recipe.camera.view_from_world().transform_point3(p);
    let proj = recipe.camera.projection(recipe.width, recipe.height, 0);
    let [x, y] = proj.project([v.x, v.y, v.z].map(f64::from)).map(|c| c as f32);
    (x as u32, y as u32)
}

/// Runs the viewer under Xvfb with `--screenshot` after `frames` frames and returns its stderr, after
/// checking that it exited cleanly and that the screenshot shows the built-in scene with AO in the corner.
fn screenshot_through_the_window(name: &str, frames: u32, env: &[(&str, &str)]) -> String {
    let dir = std::env::temp_dir().join(format!("ao-viewer-window-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let shot: PathBuf = dir.join("shot.png");
    let _server = one_server();
    let out = Command::new("xvfb-run")
        .args(["-a", "-s", "-screen 0 1400x800x24", env!("CARGO_BIN_EXE_ao-viewer"), "--size", "1200x700", "--screenshot"])
        .arg(&shot)
        .args(["--frames", &frames.to_string()])
        .envs(env.iter().copied())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "the viewer failed: {stderr}");
    let recipe = Recipe::load(&shot.with_extension("toml")).unwrap();
    assert_eq!(Recipe::load(&shot).unwrap(), recipe, "the PNG's recipe and the sidecar differ");
    let image = image::open(&shot).unwrap().to_rgb8();
    assert_eq!((image.width(), image.height()), (recipe.width, recipe.height));
    assert!(recipe.width > 400 && recipe.height > 400, "the 3-D view is only {}x{}", recipe.width, recipe.height);

    let luma: Vec<f32> = image.pixels().map(|p| 0.2126 * f32::from(p[0]) + 0.7152 * f32::from(p[1]) + 0.0722 * f32::from(p[2])).collect();
    let mean = luma.iter().sum::<f32>() / luma.len() as f32;
    let std = (luma.iter().map(|l| (l - mean).powi(2)).sum::<f32>() / luma.len() as f32).sqrt();
    assert!(mean > 20.0 && std > 10.0, "the screenshot looks blank: mean {mean}, std {std}");

    let around = |(x, y): (u32, u32)| {
        let mut sum = 0.0;
        for dy in 0..3 {
            for dx in 0..3 {
                sum += luma[((y + dy - 1) * recipe.width + x + dx - 1) as usize];
            }
        }
        sum / 9.0
    };
    // The floor at the room corner against the same floor out in the open: same albedo and normal, so the
    // difference is the AO.
    let corner = around(pixel_of(&recipe, Vec3::new(-4.85, 0.0, -3.85)));
    let open = around(pixel_of(&recipe, Vec3::new(-1.0, 0.0, 3.0)));
    assert!(corner < open * 0.8, "the corner ({corner}) is not darker than open floor ({open})");
    stderr
}

#[test]
fn the_window_renders_and_saves_a_screenshot_with_ao() {
    if !have_xvfb() || GpuContext::for_tests().is_none() {
        return;
    }
    screenshot_through_the_window("plain", 3, &[]);
}

/// The device is destroyed before the second frame (the viewer's fault-injection switch): the viewer says
/// so, rebuilds its renderer on a new device, uploads the scene again, and the screenshot taken after it is
/// the same view with AO.
#[test]
fn the_window_survives_a_lost_device() {
    if !have_xvfb() || GpuContext::for_tests().is_none() {
        return;
    }
    let stderr = screenshot_through_the_window("lost", 5, &[("AO_VIEWER_LOSE_DEVICE_AT_FRAME", "2")]);
    assert!(stderr.contains("GPU device lost (the device was destroyed)"), "no loss reported: {stderr}");
    assert!(stderr.contains("renderer rebuilt on"), "no recovery reported: {stderr}");
}

/// Two thousand resizes of the real window, down to 1x1 and up to 900x600: the viewer survives, goes idle
/// again, and its resident memory stays within 10% of what it was before the storm.
#[test]
fn a_resize_storm_neither_crashes_nor_grows_memory() {
    if !have_xvfb() || !have("xdotool", "xdotool") || GpuContext::for_tests().is_none() {
        return;
    }
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/resize_storm.sh");
    let _server = one_server();
    let out = Command::new("xvfb-run").args(["-a", "-s", "-screen 0 1400x900x24", "bash", script, env!("CARGO_BIN_EXE_ao-viewer"), "2"]).output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    eprintln!("{stdout}");
    let kb = |prefix: &str| stdout.lines().find_map(|l| l.strip_prefix(prefix)).and_then(|v| v.trim().parse::<f64>().ok());
    let before = kb("rss_kb before ").unwrap_or_else(|| panic!("no memory reading before the storm: {stdout} {}", String::from_utf8_lossy(&out.stderr)));
    let after = kb("rss_kb round 2 ").unwrap_or_else(|| panic!("the storm did not finish: {stdout} {}", String::from_utf8_lossy(&out.stderr)));
    assert!(stdout.lines().any(|l| l == "alive"), "the viewer did not survive the storm: {}", String::from_utf8_lossy(&out.stderr));
    let growth = after / before - 1.0;
    eprintln!("resident memory {:.1} MB before, {:.1} MB after 2000 resizes ({:+.1}%)", before / 1024.0, after / 1024.0, growth * 100.0);
    assert!(growth < 0.10, "resident memory grew {:.1}% over 2000 resizes ({before} kB -> {after} kB)", growth * 100.0);
}

/// A resize with no other input redraws the 3-D view at the new size (it used to keep the old frame,
/// stretched, until the mouse moved): the last frame after the resize was rendered for the new window.
#[test]
fn a_resize_redraws_the_view_without_other_input() {
    if !have_xvfb() || !have("xdotool", "xdotool") || GpuContext::for_tests().is_none() {
        return;
    }
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/resize_redraw.sh");
    let _server = one_server();
    let out = Command::new("xvfb-run").args(["-a", "-s", "-screen 0 1400x900x24", "bash", script, env!("CARGO_BIN_EXE_ao-viewer")]).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{}{stderr}", String::from_utf8_lossy(&out.stdout));
    // "frame N: window WxH, rendered WxH"
    let frame = |line: &str| -> Option<((u32, u32), (u32, u32))> {
        let rest = line.strip_prefix("frame ")?;
        let (_, rest) = rest.split_once(": window ")?;
        let (window, rendered) = rest.split_once(", rendered ")?;
        let size = |s: &str| s.split_once('x').and_then(|(w, h)| Some((w.trim().parse().ok()?, h.trim().parse().ok()?)));
        Some((size(window)?, size(rendered)?))
    };
    let (before, after) = stderr.split_once("resized").unwrap_or_else(|| panic!("no resize happened: {stderr}"));
    let last_before = before.lines().rev().find_map(frame).unwrap_or_else(|| panic!("no frame before the resize: {stderr}"));
    let last_after = after.lines().rev().find_map(frame).unwrap_or_else(|| panic!("no frame after the resize: {stderr}"));
    assert_eq!(last_after.0, (1100, 700), "the window was not resized: {stderr}");
    assert_ne!(last_after.0, last_before.0);
    // The 3-D view is the window less the side panel: wider by what the window gained.
    let gained = last_after.0 .0 as i64 - last_before.0 .0 as i64;
    let grew = last_after.1 .0 as i64 - last_before.1 .0 as i64;
    assert!(
        (grew - gained).abs() <= 2 && last_after.1 .1 > last_before.1 .1,
        "after the resize the view was still rendered for the old window: {last_before:?} -> {last_after:?}\n{stderr}"
    );
}
