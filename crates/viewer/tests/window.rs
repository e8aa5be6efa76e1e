//! The real window under Xvfb on the real adapter: the app renders the built-in scene, saves a screenshot
//! through its own screenshot path, and the screenshot shows AO darkening the room corner; it does so again
//! after its device is destroyed mid-run; a storm of resizes neither crashes it nor leaks memory by the frame; a
//! resize redraws by itself; what is on screen (captured with xwd) is the view chosen and what F12 saves;
//! the keyboard works after Tab; the dividers move from their handles without moving the camera; a slider
//! dragged on slow frames follows the pointer and keeps its value on release. Needs
//! `Xvfb`, `xdotool` and `xwd` (`.ci/run` installs them); without them the tests say so, and fail under
//! CI=true.

// Helpers outside #[test] functions unwrap too (clippy.toml allows it inside them): a panic is the report.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::PathBuf;
use std::process::Command;

use ao_core::gpu::GpuContext;
use ao_viewer::files::recipe::Recipe;
use ao_viewer::files::scratch::Scratch;
use ao_viewer::model::builtin;
use ao_viewer::model::camera::Camera;
use ao_viewer::model::view::View;
use glam::Vec3;

/// One virtual X server at a time, so that the viewers under test do not share two cores with each other.
static ONE_SERVER: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// A virtual X server of its own for one test, started with `-displayfd` (the server picks a free display
/// number itself and writes it once it accepts connections) and stopped and waited for when dropped, so that
/// no test starts while an old server is still tearing down its socket. `xvfb-run -a` did neither: it picks
/// the number from lock files before starting the server and kills the server without waiting, and a viewer
/// started right after a server had gone could find no server at its display.
struct Screen {
    server: std::process::Child,
    display: String,
    /// The server's stdout, held open for its life: a closed pipe would kill it on its next write.
    _stdout: std::io::BufReader<std::process::ChildStdout>,
    _one: std::sync::MutexGuard<'static, ()>,
}

impl Screen {
    /// A server with one screen of `size` ("WxHxD").
    fn start(size: &str) -> Self {
        use std::io::BufRead;
        let one = ONE_SERVER.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        // Its messages go to a file: a pipe nobody reads fills up and stalls the server (its keymap
        // compiler's warnings come with every client that loads a keymap).
        let log = std::env::temp_dir().join(format!("ao-viewer-xvfb-{}.log", std::process::id()));
        let mut server = Command::new("Xvfb")
            .args(["-displayfd", "1", "-screen", "0", size, "-nolisten", "tcp"])
            .stdin(std::process::Stdio::null())
            .stdout(std::process::Stdio::piped())
            .stderr(std::fs::File::create(&log).expect("cannot write the Xvfb log"))
            .spawn()
            .expect("cannot start Xvfb");
        let mut number = String::new();
        let mut stdout = std::io::BufReader::new(server.stdout.take().unwrap());
        let _ = stdout.read_line(&mut number);
        if number.trim().parse::<u32>().is_err() {
            let _ = server.kill();
            let _ = server.wait();
            panic!("Xvfb did not start: {}", std::fs::read_to_string(&log).unwrap_or_default());
        }
        let number = number.trim().to_string();
        // The server has said it accepts connections; a client must get one before the test starts (a
        // viewer once found no server at a display that had just been announced).
        let socket = format!("/tmp/.X11-unix/X{number}");
        let listening = (0..100).any(|_| {
            std::os::unix::net::UnixStream::connect(&socket).is_ok() || {
                std::thread::sleep(std::time::Duration::from_millis(100));
                false
            }
        });
        let screen = Self { server, display: format!(":{number}"), _stdout: stdout, _one: one };
        assert!(listening, "Xvfb announced display :{number} but accepts no connection at {socket}: {}", std::fs::read_to_string(&log).unwrap_or_default());
        screen
    }

    /// `program` to be run on this server's display, with a configuration folder of its own (empty), so
    /// that the recent files of other runs do not change the panel's layout under the scripts' clicks.
    fn command(&self, program: &str) -> Command {
        static RUN: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
        let run = RUN.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let config = std::env::temp_dir().join(format!("ao-viewer-window-config-{}-{run}", std::process::id()));
        let _ = std::fs::remove_dir_all(&config);
        let mut command = Command::new(program);
        command.env("DISPLAY", &self.display).env_remove("XAUTHORITY").env_remove("WAYLAND_DISPLAY").env("AO_VIEWER_CONFIG_DIR", &config);
        command
    }
}

impl Drop for Screen {
    /// Stops the server with SIGTERM, so that it removes its lock file and socket itself (SIGKILL left both
    /// behind for the next server to find), and kills it only if it has not gone within five seconds.
    fn drop(&mut self) {
        let _ = Command::new("kill").args(["-TERM", &self.server.id().to_string()]).status();
        for _ in 0..50 {
            if matches!(self.server.try_wait(), Ok(Some(_))) {
                return;
            }
            std::thread::sleep(std::time::Duration::from_millis(100));
        }
        let _ = self.server.kill();
        let _ = self.server.wait();
    }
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
    have("Xvfb", "xvfb")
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
    let dir = Scratch::new(&format!("window-{name}"));
    let shot: PathBuf = dir.join("shot.png");
    let screen = Screen::start("1400x800x24");
    let out = screen
        .command(env!("CARGO_BIN_EXE_ao-viewer"))
        .args(["--size", "1200x700", "--screenshot"])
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

/// Fifteen hundred resizes of the real window, down to 1x1 and up to 900x600, in batches of 25 with a
/// pause to draw after each (about 100 frames a round of 500): the viewer survives, goes idle again, and
/// once its heap has settled (after the first round) its resident memory grows by less than 128 kB per
/// frame drawn over the other two rounds. The bound is per frame, not a share of the whole, so a busy
/// machine does not move it (a share did: +21.7% against a bound of 10% with a build beside it): a settled
/// heap read +9.7 kB a frame with another viewer busy beside it, and a leak of 1 MB a frame put in for the
/// check read 1034 kB (lavapipe once leaked 1.65 MB, docs/reliability.md).
#[test]
fn a_resize_storm_neither_crashes_nor_grows_memory() {
    if !have_xvfb() || !have("xdotool", "xdotool") || GpuContext::for_tests().is_none() {
        return;
    }
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/resize_storm.sh");
    let out = Screen::start("1400x900x24").command("bash").args([script, env!("CARGO_BIN_EXE_ao-viewer"), "3"]).output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    eprintln!("{stdout}");
    // "rss_kb round 1 <kb> frames <n>": (kb, n).
    let reading = |prefix: &str| {
        stdout.lines().find_map(|l| l.strip_prefix(prefix)).and_then(|v| {
            let parts: Vec<&str> = v.split_whitespace().collect();
            match parts[..] {
                [kb, "frames", n] => Some((kb.parse::<f64>().ok()?, n.parse::<f64>().ok()?)),
                _ => None,
            }
        })
    };
    let missing = |what: &str| format!("no memory reading {what}: {stdout} {}", String::from_utf8_lossy(&out.stderr));
    let before = reading("rss_kb before ").unwrap_or_else(|| panic!("{}", missing("before the storm")));
    let settled = reading("rss_kb round 1 ").unwrap_or_else(|| panic!("{}", missing("after the first thousand")));
    let after = reading("rss_kb round 3 ").unwrap_or_else(|| panic!("{}", missing("after the storm")));
    assert!(stdout.lines().any(|l| l == "alive"), "the viewer did not survive the storm: {}", String::from_utf8_lossy(&out.stderr));
    let frames = after.1 - settled.1;
    assert!(frames >= 100.0, "only {frames} frames were drawn over a thousand resizes: too few to measure a leak by");
    let per_frame = (after.0 - settled.0) / frames;
    eprintln!(
        "resident memory {:.1} MB before, {:.1} MB settled, {:.1} MB after 1500 resizes: {per_frame:+.1} kB a frame over {frames} frames",
        before.0 / 1024.0,
        settled.0 / 1024.0,
        after.0 / 1024.0
    );
    assert!(per_frame < 128.0, "resident memory grew {per_frame:.1} kB a frame over {frames} frames ({} kB -> {} kB)", settled.0, after.0);
}

/// A resize with no other input redraws the 3-D view at the new size (it used to keep the old frame,
/// stretched, until the mouse moved): the last frame after the resize was rendered for the new window.
#[test]
fn a_resize_redraws_the_view_without_other_input() {
    if !have_xvfb() || !have("xdotool", "xdotool") || GpuContext::for_tests().is_none() {
        return;
    }
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/resize_redraw.sh");
    let out = Screen::start("1400x900x24").command("bash").args([script, env!("CARGO_BIN_EXE_ao-viewer")]).output().unwrap();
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

/// The window's pixels from an `xwd` dump (ZPixmap, 32 bits per pixel, either byte order) as RGB.
fn read_xwd(path: &std::path::Path) -> image::RgbImage {
    let data = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let word = |i: usize| u32::from_be_bytes(data[4 * i..4 * i + 4].try_into().unwrap());
    let (header, format, width, height, byte_order, bits, line, colours) = (word(0), word(2), word(4), word(5), word(7), word(11), word(12), word(19));
    assert!(format == 2 && bits == 32, "{}: not a 32-bit ZPixmap dump (format {format}, {bits} bits)", path.display());
    let start = header as usize + 12 * colours as usize;
    image::RgbImage::from_fn(width, height, |x, y| {
        let p = &data[start + (y * line + 4 * x) as usize..][..4];
        // LSB first: B G R x; MSB first: x R G B.
        if byte_order == 0 {
            image::Rgb([p[2], p[1], p[0]])
        } else {
            image::Rgb([p[1], p[2], p[3]])
        }
    })
}

/// Mean absolute difference per channel of `a` and `b` over the middle of the image (clear of the notice
/// at the top right and the legend at the bottom left), in 8-bit levels.
fn middle_difference(a: &image::RgbImage, b: &image::RgbImage) -> f64 {
    assert_eq!(a.dimensions(), b.dimensions(), "the capture and the screenshot differ in size");
    let (w, h) = a.dimensions();
    let (mut sum, mut n) = (0.0, 0u64);
    for y in h / 5..h * 17 / 20 {
        for x in w / 20..w * 19 / 20 {
            for c in 0..3 {
                sum += (f64::from(a.get_pixel(x, y)[c]) - f64::from(b.get_pixel(x, y)[c])).abs();
                n += 1;
            }
        }
    }
    sum / n as f64
}

/// How far from grey the middle of the image is: the mean of max − min channel, in 8-bit levels.
fn colourfulness(image: &image::RgbImage) -> f64 {
    let n = image.pixels().len() as f64;
    image.pixels().map(|p| f64::from(p.0.iter().max().unwrap() - p.0.iter().min().unwrap())).sum::<f64>() / n
}

/// Runs `script` (one of this folder's) under Xvfb in a fresh folder and returns the folder.
fn run_window_script(script: &str, name: &str) -> Scratch {
    let dir = Scratch::new(&format!("window-{name}"));
    let script = format!("{}/tests/{script}", env!("CARGO_MANIFEST_DIR"));
    let screen = Screen::start("1200x800x24");
    let out = screen.command("bash").args([&script, env!("CARGO_BIN_EXE_ao-viewer")]).current_dir(&dir).output().unwrap();
    assert!(out.status.success(), "{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    dir
}

/// What is on screen is what the View menu and the Reference section say, and F12 saves exactly that,
/// with the keyboard alone after Tab hid the panel: the reference when R shows it; after the camera moved
/// (the reference is stale) the View menu's filtered AO, not the old reference; then the lit view; and F
/// frames the whole scene at the view's aspect.
#[test]
fn the_view_on_screen_is_the_view_chosen_and_f12_saves_it() {
    if !have_xvfb() || !have("xdotool", "xdotool") || !have("xwd", "x11-apps") || GpuContext::for_tests().is_none() {
        return;
    }
    let dir = run_window_script("shown_view.sh", "shown");
    let shot = |n: u32| dir.join(format!("screenshots/ao-{n:04}.png"));
    let recipes: Vec<Recipe> = (1..=4).map(|n| Recipe::load(&shot(n).with_extension("toml")).unwrap()).collect();
    for (n, r) in recipes.iter().enumerate() {
        // Tab hid the panel: the 3-D view is the whole window.
        assert_eq!((r.width, r.height), (900, 560), "screenshot {} is {}x{}: the panel did not hide", n + 1, r.width, r.height);
    }
    for n in 1..=3 {
        let mut capture = read_xwd(&dir.join(format!("cap-{n}.xwd")));
        // A grey view's file holds each pixel's grey level: the sky, coloured on screen, is white in it.
        let recipe = &recipes[n as usize - 1];
        if recipe.shows.is_none() && ao_viewer::files::output::is_grey(&recipe.view) {
            for p in capture.pixels_mut() {
                let level = ao_viewer::files::output::grey_level(&[p[0], p[1], p[2], 255]);
                *p = image::Rgb([level; 3]);
            }
        }
        let saved = image::open(shot(n)).unwrap().to_rgb8();
        let difference = middle_difference(&capture, &saved);
        assert!(difference < 1.5, "step {n}: the screen and the F12 screenshot differ by {difference:.2} levels on average");
    }
    let shows = |n: usize| recipes[n - 1].shows.clone().unwrap_or_default();
    assert!(shows(1).contains("reference"), "R did not show the reference: {:?}", recipes[0].shows);
    assert!(colourfulness(&image::open(shot(1)).unwrap().to_rgb8()) < 1.0, "the reference is shown in grey");
    // The camera moved: the stale reference gives way to the view chosen (3: filtered AO).
    assert_ne!(recipes[1].camera, recipes[0].camera, "the drag did not move the camera");
    assert_eq!((recipes[1].view.left, recipes[1].shows.as_deref()), (View::Ao, None), "after the camera moved the screen showed {:?}", recipes[1].shows);
    assert_eq!((recipes[2].view.left, recipes[2].shows.as_deref()), (View::Lit, None));
    assert!(colourfulness(&image::open(shot(3)).unwrap().to_rgb8()) > 10.0, "the lit view is not in colour");
    // F: the whole scene framed for the 900x560 view at the current field of view, from the direction the
    // drag orbited to (not back to the default one).
    let framed = recipes[2].camera.framed_like(&builtin::scene().bounds(), 900.0 / 560.0);
    let default = Camera::frame_with(&builtin::scene().bounds(), 900.0 / 560.0, recipes[2].camera.fov_y_deg);
    assert!(!close3(framed.eye, default.eye), "the drag did not turn the camera away from the default direction");
    assert!(close3(recipes[3].camera.eye, framed.eye) && close3(recipes[3].camera.target, framed.target), "F framed {:?}, not {framed:?}", recipes[3].camera);
}

fn close3(a: [f32; 3], b: [f32; 3]) -> bool {
    (0..3).all(|k| (a[k] - b[k]).abs() < 1e-3)
}

/// The split view's divider and the wipe's move when dragged from their handle at once, without a pause
/// first, and the camera does not move (so the pin stays comparable).
#[test]
fn dividers_move_from_their_handle_and_leave_the_camera() {
    if !have_xvfb() || !have("xdotool", "xdotool") || GpuContext::for_tests().is_none() {
        return;
    }
    let dir = run_window_script("divider.sh", "divider");
    let recipes: Vec<Recipe> = (1..=3).map(|n| Recipe::load(&dir.join(format!("screenshots/ao-{n:04}.toml"))).unwrap()).collect();
    let split = |r: &Recipe| r.view.split.unwrap();
    assert!((split(&recipes[0]) - 0.5).abs() < 1e-6);
    assert!((split(&recipes[1]) - 650.0 / 900.0).abs() < 0.02, "the split divider went to {}", split(&recipes[1]));
    assert_eq!(recipes[1].camera, recipes[0].camera, "dragging the split divider moved the camera");
    assert_eq!(recipes[2].camera, recipes[0].camera, "dragging the wipe divider moved the camera");
    let shows = recipes[2].shows.clone().unwrap_or_default();
    let at: f32 =
        shows.strip_prefix("pin A left of ").and_then(|s| s.split(' ').next()).and_then(|s| s.parse().ok()).unwrap_or_else(|| panic!("not a wipe: {shows}"));
    assert!((at - 250.0 / 900.0).abs() < 0.02, "the wipe divider went to {at}");
}

/// The file dialogs, driven by keys alone under Xvfb: a broken file chosen in Open is refused and the
/// scene kept; Open then loads a scene, which joins the recent files (saved in the configuration folder);
/// Save preset and Save screenshot as write where the names typed say.
#[test]
fn the_file_dialogs_open_and_save_from_the_keyboard() {
    if !have_xvfb() || !have("xdotool", "xdotool") || GpuContext::for_tests().is_none() {
        return;
    }
    let dir = Scratch::new("window-dialogs");
    let export = Command::new(env!("CARGO_BIN_EXE_ao-viewer")).arg("export-builtin").arg(dir.join("scene.glb")).output().unwrap();
    assert!(export.status.success(), "{}", String::from_utf8_lossy(&export.stderr));
    std::fs::write(dir.join("broken.glb"), b"glTF not really").unwrap();
    let config = dir.join("config");
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/file_dialogs.sh");
    let screen = Screen::start("1400x900x24");
    let out = screen.command("bash").args([script, env!("CARGO_BIN_EXE_ao-viewer")]).current_dir(&dir).env("AO_VIEWER_CONFIG_DIR", &config).output().unwrap();
    let (stdout, stderr) = (String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success() && stdout.contains("dialog ctrl+shift+s"), "{stdout}{stderr}");
    // The preset and the screenshot were saved where the dialogs started (the working folder), the
    // preset with its extension added.
    let preset = dir.join("mine.toml");
    assert!(preset.is_file(), "no preset: {stdout}{stderr}");
    let recipe = Recipe::load(&dir.join("view-after.toml")).unwrap_or_else(|e| panic!("no screenshot recipe: {e:#}\n{stdout}{stderr}"));
    // The broken file was refused; the scene that opened afterwards is the exported one.
    assert!(recipe.scene.ends_with("scene.glb"), "the screenshot shows {}", recipe.scene);
    let recent = std::fs::read_to_string(config.join("recent.toml")).unwrap();
    assert!(recent.contains("scene.glb") && !recent.contains("broken.glb"), "{recent}");
}

/// The tuning controls obey the hand (keys and mouse alone, `tuning_controls.sh`): numpad 5 renders
/// orthographic (the image changes, not only the checkbox); "0.1" typed into the radius, one key drawn
/// at a time, gives 0.1 (each keystroke was clamped and written back: 0.00001); a shift-drag moves the
/// slider by about a tenth of what the same plain drag does (it did as much); opening the help section at
/// the end of the panel leaves the panel's width (it halved the 3-D view).
#[test]
fn the_tuning_controls_obey_the_keys_and_the_mouse() {
    if !have_xvfb() || !have("xdotool", "xdotool") || GpuContext::for_tests().is_none() {
        return;
    }
    let dir = run_window_script("tuning_controls.sh", "tuning");
    let shot = |n: u32| dir.join(format!("screenshots/ao-{n:04}"));
    let recipes: Vec<Recipe> = (1..=7).map(|n| Recipe::load(&shot(n).with_extension("toml")).unwrap()).collect();
    assert!(recipes[1].camera.is_orthographic() && !recipes[0].camera.is_orthographic(), "numpad 5 did not switch the camera");
    let image = |n: u32| image::open(shot(n).with_extension("png")).unwrap().to_rgb8();
    assert!(middle_difference(&image(1), &image(2)) > 1.0, "the orthographic image is the perspective one");
    assert_eq!(recipes[2].params.radius, 0.1, "typing 0.1 into the radius gave {}", recipes[2].params.radius);
    // Both drags start at radius 0.1 and move 40 px on the slider's logarithmic scale: compare the logs.
    let plain = (recipes[3].params.radius / 0.1).ln();
    let fine = (recipes[4].params.radius / 0.1).ln();
    assert!(plain > 0.5, "the plain drag moved the radius from 0.1 to {}", recipes[3].params.radius);
    assert!(
        fine > 0.0 && fine < 0.2 * plain,
        "the shift-drag moved the radius to {} (the plain drag to {})",
        recipes[4].params.radius,
        recipes[3].params.radius
    );
    for (n, r) in recipes.iter().enumerate() {
        assert_eq!(r.width, recipes[0].width, "screenshot {}: the 3-D view is {} wide, at the start {}", n + 1, r.width, recipes[0].width);
    }
}

/// The Camera path section obeys the hand (`path_player.sh`): two keys added around an orbit, Play, and
/// Pause stops the path (the script fails when the viewer does not go idle); a file name typed into the
/// section's field is where Save writes (not the default `path.toml`). The
/// screenshot after the pause shows a camera on the path: between the two keys' eyes, looking at their
/// target.
#[test]
fn the_camera_path_plays_pauses_and_saves_where_it_was_typed() {
    if !have_xvfb() || !have("xdotool", "xdotool") || GpuContext::for_tests().is_none() {
        return;
    }
    let dir = run_window_script("path_player.sh", "path");
    assert!(!dir.join("path.toml").exists(), "the path went to the default file, not the one typed");
    let path = ao_viewer::model::path::CameraPath::load(&dir.join("played.toml")).unwrap();
    assert_eq!(path.keys.len(), 2);
    let (a, b) = (Vec3::from(path.keys[0].camera.eye), Vec3::from(path.keys[1].camera.eye));
    assert!(a.distance(b) > 1.0, "the orbit between the keys did not move the camera: {a} {b}");
    let shot = Recipe::load(&dir.join("screenshots/ao-0001.toml")).unwrap();
    let eye = Vec3::from(shot.camera.eye);
    let along = ((eye - a).dot(b - a) / (b - a).length_squared()).clamp(0.0, 1.0);
    assert!(eye.distance(a + along * (b - a)) < 1e-3, "the paused camera {eye} is not on the path from {a} to {b}");
    assert!(close3(shot.camera.target, path.keys[0].camera.target), "the paused camera looks at {:?}", shot.camera.target);
}

/// A slider follows the hand on slow frames (`slider_drags.sh`: every frame 250 ms, a move every 0.1 s, the
/// pointer going on to the 3-D view as the button is released): for a plain linear slider, logarithmic
/// floats, whole numbers from 0 and odd ones, the value moves the pointer's way from the press to half way
/// to the end, and the release keeps the end's value. The release used to set every one of them to its
/// rail's left end (σ 0.42 -> 4.2e-4, samples 12 -> 0): egui took the pointer's place after the release as
/// the release's. Then ε's handle shows its value when r has moved the range its slider centres on.
#[test]
fn a_slider_dragged_on_slow_frames_follows_the_pointer_and_keeps_its_value_on_release() {
    use ao_core::params::Value;
    use ao_core::Field;
    if !have_xvfb() || !have("xdotool", "xdotool") || GpuContext::for_tests().is_none() {
        return;
    }
    let dir = run_window_script("slider_drags.sh", "sliders");
    let recipe = |n: usize| Recipe::load(&dir.join(format!("screenshots/ao-{n:04}.toml"))).unwrap();
    let defaults = builtin::scene().default_params();
    let rows: [(&str, Option<Field>, f64); 7] = [
        ("render scale", None, -1.0),
        ("radius", Some(Field::radius), 1.0),
        ("bias", Some(Field::bias), -1.0),
        ("sigma", Some(Field::sigma), 1.0),
        ("contrast", Some(Field::contrast), -1.0),
        ("samples", Some(Field::samples), 1.0),
        ("filter width", Some(Field::filter_width), -1.0),
    ];
    for (row, (name, field, direction)) in rows.into_iter().enumerate() {
        let value = |n: usize| {
            let r = recipe(4 * row + n);
            match field.map(|f| r.params.get(f)) {
                None => f64::from(r.width),
                Some(Value::Float(v)) => f64::from(v),
                Some(Value::Int(v)) => f64::from(v),
                Some(other) => panic!("{name}: {other:?}"),
            }
        };
        let [press, half, end, released] = [1, 2, 3, 4].map(value);
        let whole = matches!(field, Some(Field::samples | Field::filter_width));
        let moved = |a: f64, b: f64| if whole { direction * (b - a) >= 0.0 } else { direction * (b - a) > 0.0 };
        assert!(
            moved(press, half) && moved(half, end) && direction * (end - press) > 0.0,
            "{name}: the drag went {press} -> {half} -> {end} (direction {direction})"
        );
        assert_eq!(released, end, "{name}: the release set {released}, the pointer held it at {end}");
        if let Some(f) = field.filter(|_| !whole) {
            let Value::Float(around) = defaults.get(f) else { unreachable!() };
            let (lo, hi) = ao_viewer::window::params_ui::slider_range(f, around, released as f32);
            assert!(released > f64::from(lo) && released < f64::from(hi), "{name}: {released} is at an end of {lo}..{hi}");
        }
    }
    // ε's handle shows its value after r moved the range ε's slider centres on: a press where the handle is
    // (the rail's middle) keeps ε, give or take the slider's rounding (it jumped 30-fold, to the middle of the
    // range around 6.4e-4).
    let last = recipe(29);
    assert_eq!(last.params.radius, 4.0, "typing 4 into the radius gave {}", last.params.radius);
    let epsilon = last.params.epsilon;
    assert!((epsilon / defaults.epsilon - 1.0).abs() < 0.1, "pressing ε's handle moved it from {} to {epsilon}", defaults.epsilon);
}
