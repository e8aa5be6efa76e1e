//! The `ao-viewer` binary as a user runs it: exit codes, the JSON line, the files it writes, and the
//! messages bad input gets.

// Helpers outside #[test] functions unwrap too (clippy.toml allows it inside them): a panic is the report.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::PathBuf;
use std::process::{Command, Output};

use ao_core::gpu::GpuContext;
use ao_viewer::files::scratch::Scratch;

fn ao_viewer(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ao-viewer")).args(args).output().unwrap()
}

fn tempdir(name: &str) -> Scratch {
    Scratch::new(&format!("cli-{name}"))
}

/// Our own error line: the one starting with "error: " (drivers may print their own lines on stderr).
fn error_line(out: &Output) -> String {
    let stderr = String::from_utf8_lossy(&out.stderr);
    let ours: Vec<&str> = stderr.lines().filter(|l| l.starts_with("error: ") && !l.contains("XDG_RUNTIME_DIR")).collect();
    assert_eq!(ours.len(), 1, "expected one error line, got: {stderr}");
    ours[0].to_string()
}

fn json_line(out: &Output) -> serde_json::Value {
    assert!(out.status.success(), "failed: {}", String::from_utf8_lossy(&out.stderr));
    let stdout = String::from_utf8_lossy(&out.stdout);
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(lines.len(), 1, "expected one JSON line, got: {stdout}");
    serde_json::from_str(lines[0]).unwrap()
}

#[test]
fn render_writes_a_single_channel_exr_and_describes_it() {
    if GpuContext::for_tests().is_none() {
        return;
    }
    let dir = tempdir("exr");
    let out_path = dir.join("ao.exr");
    let out = ao_viewer(&["render", "builtin", "-o", out_path.to_str().unwrap(), "--view", "ao", "--size", "160x90", "--set", "samples=8"]);
    let json = json_line(&out);
    for key in ["view", "width", "height", "adapter", "triangles", "params", "ms"] {
        assert!(json.get(key).is_some(), "missing key {key} in {json}");
    }
    assert_eq!(json["view"], "ao");
    assert_eq!((json["width"].as_u64(), json["height"].as_u64()), (Some(160), Some(90)));
    assert_eq!(json["params"]["samples"], 8);
    for field in ao_core::AoParams::field_names() {
        assert!(json["params"].get(&field).is_some(), "params lacks {field}");
    }
    assert!(json["ms"].get("ao_estimate").is_some(), "{}", json["ms"]);
    assert_eq!(json["triangles"].as_u64().unwrap() as usize, ao_viewer::model::builtin::scene().triangle_count());
    assert_eq!((json["see_through_triangles"].as_u64(), json["ao_normal_maps"].as_bool()), (Some(0), Some(false)), "{json}");

    let image = exr::prelude::read_first_flat_layer_from_file(&out_path).unwrap();
    let layer = &image.layer_data;
    assert_eq!(layer.channel_data.list.len(), 1, "AO EXR must hold one channel");
    let values = layer.channel_data.list[0].sample_data.values_as_f32().collect::<Vec<_>>();
    assert_eq!(values.len(), 160 * 90);
    assert!(values.iter().all(|a| (0.0..=1.0).contains(a)));
    assert!(values.iter().any(|a| *a < 0.5), "no obscured pixel in the AO image");
}

#[test]
fn exported_builtin_renders_like_the_builtin() {
    if GpuContext::for_tests().is_none() {
        return;
    }
    let dir = tempdir("export");
    let glb = dir.join("builtin.glb");
    let out = ao_viewer(&["export-builtin", glb.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let a = json_line(&ao_viewer(&["render", "builtin", "-o", dir.join("a.png").to_str().unwrap(), "--size", "96x54"]));
    let b = json_line(&ao_viewer(&["render", glb.to_str().unwrap(), "-o", dir.join("b.png").to_str().unwrap(), "--size", "96x54"]));
    assert_eq!(a["triangles"], b["triangles"]);
    assert_eq!(a["params"]["radius"], b["params"]["radius"]);
    let (ia, ib) = (image::open(dir.join("a.png")).unwrap().to_rgb8(), image::open(dir.join("b.png")).unwrap().to_rgb8());
    let max = ia.as_raw().iter().zip(ib.as_raw()).map(|(x, y)| x.abs_diff(*y)).max().unwrap();
    assert!(max <= 2, "the exported scene renders differently (max channel difference {max})");
}

#[test]
fn bad_parameters_are_refused_with_the_key_named() {
    let dir = tempdir("bad");
    let out_path = dir.join("x.png");
    let out = out_path.to_str().unwrap();
    for (args, expect) in [
        (vec!["render", "-o", out, "--set", "radiuss=1"], vec!["radiuss", "radius"]),
        (vec!["render", "-o", out, "--set", "samples=600"], vec!["samples", "512"]),
        (vec!["render", "-o", out, "--set", "filter_width=4"], vec!["filter_width", "odd"]),
        (vec!["render", "-o", out, "--set", "bias"], vec!["bias", "key=value"]),
        (vec!["render", "-o", out, "--set", "depth_precision=8"], vec!["depth_precision"]),
    ] {
        let result = ao_viewer(&args);
        assert!(!result.status.success(), "{args:?} succeeded");
        let line = error_line(&result);
        for word in expect {
            assert!(line.contains(word), "{args:?}: '{line}' does not mention {word}");
        }
    }
    assert!(!out_path.exists(), "a refused render wrote its output");
}

#[test]
fn bad_files_are_named() {
    let dir = tempdir("files");
    let out = dir.join("x.png");
    let preset = dir.join("p.toml");
    std::fs::write(&preset, "radius = 0.5\nstrength = 2\n").unwrap();
    let camera = dir.join("c.toml");
    std::fs::write(&camera, "eye = [0, 1, 5]\ntarget = [0, 1, 5]\n").unwrap();
    let broken = dir.join("broken.glb");
    std::fs::write(&broken, b"glTF\x02\0\0\0garbage").unwrap();
    for (args, expect) in [
        (vec!["render", "missing.glb", "-o", out.to_str().unwrap()], "missing.glb"),
        (vec!["render", broken.to_str().unwrap(), "-o", out.to_str().unwrap()], "broken.glb"),
        (vec!["render", "scene.obj", "-o", out.to_str().unwrap()], ".gltf or .glb"),
        (vec!["render", "--preset", preset.to_str().unwrap(), "-o", out.to_str().unwrap()], "strength"),
        (vec!["render", "--camera", camera.to_str().unwrap(), "-o", out.to_str().unwrap()], "c.toml"),
        (vec!["export-builtin", dir.join("x.obj").to_str().unwrap()], ".glb"),
    ] {
        let result = ao_viewer(&args);
        assert!(!result.status.success(), "{args:?} succeeded");
        let line = error_line(&result);
        assert!(line.contains(expect), "{args:?}: '{line}' does not mention {expect}");
    }
}

#[test]
fn shipped_presets_load_and_are_valid() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../assets/presets");
    let scene = ao_viewer::model::builtin::scene();
    let mut count = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let args = ao_viewer::measure::session::SceneSpec { presets: vec![path.clone()], ..ao_viewer::measure::session::SceneSpec::builtin() };
        let params = ao_viewer::measure::session::resolve_params(&scene, &args).unwrap_or_else(|e| panic!("{}: {e:#}", path.display()));
        assert_ne!(params, scene.default_params(), "{} changes nothing", path.display());
        count += 1;
    }
    assert!(count >= 3, "only {count} presets in {}", dir.display());
}

#[test]
fn compare_reports_numbers_and_exit_codes() {
    let dir = tempdir("compare");
    let write = |name: &str, f: &dyn Fn(u32, u32) -> u8| {
        let path = dir.join(name);
        image::GrayImage::from_fn(40, 20, |x, y| image::Luma([f(x, y)])).save(&path).unwrap();
        path
    };
    let a = write("a.png", &|_, _| 100);
    let b = write("b.png", &|x, _| if x < 10 { 151 } else { 100 });
    let small = dir.join("small.png");
    image::GrayImage::new(10, 10).save(&small).unwrap();
    let run = |args: &[&std::path::Path]| {
        let mut cmd = vec!["compare"];
        let strs: Vec<String> = args.iter().map(|p| p.display().to_string()).collect();
        cmd.extend(strs.iter().map(String::as_str));
        ao_viewer(&cmd)
    };
    let same = run(&[&a, &a]);
    assert_eq!(same.status.code(), Some(0));
    let json: serde_json::Value = serde_json::from_slice(&same.stdout).unwrap();
    assert_eq!((json["rmse"].as_f64(), json["max_abs"].as_f64(), json["ssim"].as_f64()), (Some(0.0), Some(0.0), Some(1.0)));

    let diff_png = dir.join("diff.png");
    let differ = ao_viewer(&["compare", a.to_str().unwrap(), b.to_str().unwrap(), "-o", diff_png.to_str().unwrap()]);
    assert_eq!(differ.status.code(), Some(1));
    let json: serde_json::Value = serde_json::from_slice(&differ.stdout).unwrap();
    // A quarter of the pixels are brighter by 51/255 = 0.2.
    assert!((json["mean_signed"].as_f64().unwrap() - 0.05).abs() < 1e-6, "{json}");
    assert!((json["max_abs"].as_f64().unwrap() - 0.2).abs() < 1e-6, "{json}");
    assert!((json["differing_pixel_fraction"].as_f64().unwrap() - 0.25).abs() < 1e-9, "{json}");
    assert!((json["rmse"].as_f64().unwrap() - 0.1).abs() < 1e-6, "{json}");
    assert_eq!(json["size"], serde_json::json!([40, 20]));
    assert!(diff_png.exists());
    let lenient = ao_viewer(&["compare", a.to_str().unwrap(), b.to_str().unwrap(), "--threshold", "0.2"]);
    assert_eq!(lenient.status.code(), Some(0));

    let missing = dir.join("missing.png");
    for (args, expect) in [([a.as_path(), small.as_path()], "40x20"), ([a.as_path(), missing.as_path()], "missing.png")] {
        let out = run(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(error_line(&out).contains(expect), "{}", error_line(&out));
    }
}

#[test]
fn a_screenshot_re_renders_from_its_own_metadata() {
    if GpuContext::for_tests().is_none() {
        return;
    }
    let dir = tempdir("from");
    let first = dir.join("first.png");
    let again = dir.join("again.png");
    json_line(&ao_viewer(&["render", "-o", first.to_str().unwrap(), "--size", "160x90", "--view", "ao", "--set", "samples=5", "--set", "radius=0.4"]));
    let json = json_line(&ao_viewer(&["render", "--from", first.to_str().unwrap(), "-o", again.to_str().unwrap()]));
    assert_eq!(json["params"]["samples"], 5);
    assert_eq!((json["width"].as_u64(), json["height"].as_u64()), (Some(160), Some(90)));
    let out = ao_viewer(&["compare", first.to_str().unwrap(), again.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stdout));
    // EXR files compare as floats: the same recipe gives the same values, another sample count does not.
    let (e1, e2, e3) = (dir.join("a.exr"), dir.join("b.exr"), dir.join("c.exr"));
    for (path, samples) in [(&e1, "5"), (&e2, "5"), (&e3, "9")] {
        json_line(&ao_viewer(&["render", "-o", path.to_str().unwrap(), "--size", "160x90", "--view", "ao", "--set", &format!("samples={samples}")]));
    }
    assert_eq!(ao_viewer(&["compare", e1.to_str().unwrap(), e2.to_str().unwrap()]).status.code(), Some(0));
    let differ = ao_viewer(&["compare", e1.to_str().unwrap(), e3.to_str().unwrap()]);
    assert_eq!(differ.status.code(), Some(1));
}

#[test]
fn several_presets_make_a_contact_sheet() {
    if GpuContext::for_tests().is_none() {
        return;
    }
    let dir = tempdir("sheet");
    let sheet = dir.join("sheet.png");
    let presets = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../assets/presets");
    let a = presets.join("paper-xbox360.toml");
    let b = presets.join("paper-geforce580.toml");
    let json =
        json_line(&ao_viewer(&["render", "--preset", a.to_str().unwrap(), "--preset", b.to_str().unwrap(), "--size", "120x80", "-o", sheet.to_str().unwrap()]));
    assert_eq!(json["tiles"].as_array().unwrap().len(), 2);
    assert_eq!(json["tiles"][0]["preset"], "paper-xbox360");
    let image = image::open(&sheet).unwrap();
    assert_eq!(image.width(), 240);
    assert!(image.height() > 80, "no caption strip");
}

#[test]
fn truth_writes_a_reference_and_measures_the_estimate() {
    if GpuContext::for_tests().is_none() {
        return;
    }
    let dir = tempdir("truth");
    let (a, b) = (dir.join("a.exr"), dir.join("b.exr"));
    let mut lines = Vec::new();
    for path in [&a, &b] {
        lines.push(json_line(&ao_viewer(&["truth", "-o", path.to_str().unwrap(), "--spp", "16", "--size", "192x108"])));
    }
    let json = &lines[0];
    assert_eq!(json["spp"], 16);
    assert_eq!(json["rays"].as_u64().unwrap(), 16 * json["geometry_pixels"].as_u64().unwrap());
    assert!(json["rays_per_second"].as_f64().unwrap() > 0.0);
    for key in ["filtered", "raw"] {
        let rmse = json["error"][key]["rmse"].as_f64().unwrap();
        assert!(rmse > 0.0 && rmse < 1.0, "{key}: {rmse}");
    }
    assert!(json["error"]["variance_rmse"].as_f64().unwrap() > 0.0);
    // The bias split in two: the signed parts add up to the whole, pixel by pixel, so their means do too.
    let e = &json["error"];
    let f = |k: &str| e[k].as_f64().unwrap_or_else(|| panic!("no {k} in {e}"));
    assert!((f("sampling_mean_signed") + f("hidden_mean_signed") - f("screen_space_bias_mean_signed")).abs() < 1e-9, "{e}");
    assert!(f("sampling_rmse") > 0.0 && f("hidden_rmse") >= 0.0);
    assert!(f("reference_noise_rmse") > 0.0 && f("seen_reference_noise_rmse") > 0.0);
    assert!((0.0..1.0).contains(&e["filtered"]["flip"].as_f64().unwrap()) && e["filtered"]["flip"].as_f64().unwrap() > 0.0, "{e}");
    assert_eq!(json["masks"], "no alpha-masked materials");
    // What the filter buys against the 128-sample estimate: closer, and the mean kept.
    let filter = &json["filter"];
    let (gain, raw, filtered) = (filter["gain"].as_f64().unwrap(), filter["raw_rmse"].as_f64().unwrap(), filter["filtered_rmse"].as_f64().unwrap());
    assert!(gain > 0.0 && gain < 1.0 && (gain - filtered / raw).abs() < 1e-9, "{filter}");
    assert!(filter["mean_shift"].as_f64().unwrap().abs() < 0.01, "{filter}");
    // Deterministic for a seed: the same file twice.
    assert_eq!(ao_viewer(&["compare", a.to_str().unwrap(), b.to_str().unwrap()]).status.code(), Some(0));
    let image = exr::prelude::read_first_flat_layer_from_file(&a).unwrap();
    let values: Vec<f32> = image.layer_data.channel_data.list[0].sample_data.values_as_f32().collect();
    assert!(values.iter().all(|v| (0.0..=1.0).contains(v)));
    assert!(values.iter().any(|v| *v < 0.5), "the reference shows no obscurance");
}

#[test]
fn render_creates_the_output_folder_and_writes_nothing_on_refusal() {
    if GpuContext::for_tests().is_none() {
        return;
    }
    let root = tempdir("folders");
    let dir = root.join("new").join("deeper");
    let out = dir.join("x.png");
    json_line(&ao_viewer(&["render", "-o", out.to_str().unwrap(), "--size", "32x18"]));
    assert!(out.exists());
    let leftovers: Vec<_> = std::fs::read_dir(&dir).unwrap().filter_map(|e| e.ok()).filter(|e| e.file_name().to_string_lossy().contains(".tmp")).collect();
    assert!(leftovers.is_empty(), "temporary files left behind");
}

#[test]
fn sweep_writes_the_trade_table_and_plot() {
    if GpuContext::for_tests().is_none() {
        return;
    }
    let dir = tempdir("sweep");
    let json = json_line(&ao_viewer(&["sweep", "--out", dir.to_str().unwrap(), "--size", "160x90", "--frames", "1", "--spp", "4"]));
    // Alchemy's 210 settings, VO's 36, HBAO's 138 (four splits of each budget) and GTAO's 102 (three).
    assert_eq!(json["rows"], 486);
    let csv = std::fs::read_to_string(dir.join("trade.csv")).unwrap();
    assert_eq!(csv.lines().count(), 487, "a header and 486 rows");
    // The filter gain column: 1 where the filter does not run, below 1 for 12 samples and the default filter.
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let column = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (method, samples, width, scale, gain, split) =
        (column("method"), column("samples"), column("filter_width"), column("scale"), column("filter_gain"), column("split"));
    let (front_obs, front_ao) = (column("pareto_obscurance"), column("pareto_ao"));
    let rows: Vec<Vec<&str>> = csv.lines().skip(1).map(|l| l.split(',').collect()).collect();
    for m in ["alchemy", "vo", "hbao", "gtao"] {
        let gain_of = |s: &str, f: &str| -> f64 {
            let row =
                rows.iter().find(|r| r[method] == m && r[samples] == s && r[width] == f && r[scale] == "1" && matches!(r[split], "0" | "3" | "2")).unwrap();
            row[gain].parse().unwrap()
        };
        assert_eq!(gain_of("12", "1"), 1.0, "{m}");
        assert!(gain_of("12", "7") < 1.0, "{m}: {csv}");
        // Each method has its own front.
        assert!(rows.iter().any(|r| r[method] == m && r[front_obs] == "true") && rows.iter().any(|r| r[method] == m && r[front_ao] == "true"), "{m}: no front");
        // HBAO over 2, 3, 4 and 8 directions, GTAO over 1, 2 and 4 slices; no split for the others.
        let mut splits: Vec<&str> = rows.iter().filter(|r| r[method] == m).map(|r| r[split]).collect();
        splits.sort_unstable();
        splits.dedup();
        let expected: &[&str] = match m {
            "hbao" => &["2", "3", "4", "8"],
            "gtao" => &["1", "2", "4"],
            _ => &["0"],
        };
        assert_eq!(splits, expected, "{m}");
    }
    let md = std::fs::read_to_string(dir.join("trade.md")).unwrap();
    assert!(md.contains("◆") && md.contains("Adapter:") && md.contains("| GTAO |"), "{md}");
    let only = tempdir("sweep-gtao");
    let json = json_line(&ao_viewer(&["sweep", "--out", only.to_str().unwrap(), "--size", "160x90", "--frames", "1", "--spp", "4", "--methods", "gtao"]));
    assert_eq!((json["rows"].as_u64(), json["methods"][0].as_str()), (Some(102), Some("gtao")));
    let plot = image::open(dir.join("trade.png")).unwrap();
    assert_eq!((plot.width(), plot.height()), (1000, 650));
}

#[test]
fn fit_finds_settings_no_worse_than_the_start_within_the_budget() {
    if GpuContext::for_tests().is_none() {
        return;
    }
    let dir = tempdir("fit");
    let preset = dir.join("fitted.toml");
    let json = json_line(&ao_viewer(&["fit", "--budget-ms", "1000", "--size", "64x36", "--spp", "8", "--save-preset", preset.to_str().unwrap()]));
    let (start, best) = (json["start"]["rmse"].as_f64().unwrap(), json["best"]["rmse"].as_f64().unwrap());
    assert!(best <= start, "fit made it worse: {best} > {start}");
    assert!(json["best"]["ms"].as_f64().unwrap() <= 1000.0);
    // The saved preset is a valid one.
    let text = std::fs::read_to_string(&preset).unwrap();
    ao_core::AoParams::from_toml(&text).unwrap();
    // An impossible budget is refused with a message.
    let out = ao_viewer(&["fit", "--budget-ms", "0", "--size", "64x36", "--spp", "4"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(error_line(&out).contains("budget"));
}

/// Against the obscurance integral the fit keeps every parameter the integral was traced with (r, σ, β, ε,
/// k) and tunes only the estimator's own: samples and filter width.
#[test]
fn fit_keeps_what_the_reference_was_traced_with() {
    if GpuContext::for_tests().is_none() {
        return;
    }
    let json = json_line(&ao_viewer(&["fit", "--budget-ms", "10000", "--size", "96x54", "--spp", "8", "--kind", "obscurance"]));
    for field in ["radius", "sigma", "bias", "epsilon", "contrast"] {
        assert_eq!(json["best"]["params"][field], json["start"]["params"][field], "{field}: {json}");
    }
    assert!(json["best"]["rmse"].as_f64().unwrap() <= json["start"]["rmse"].as_f64().unwrap(), "{json}");
}

/// For a horizon method the fit also tries other splits of the reads: HBAO with 8 reads over 8 directions
/// marches one step per direction, and the fit leaves it for fewer directions and more steps.
#[test]
fn fit_moves_a_horizon_methods_reads_between_directions_and_steps() {
    if GpuContext::for_tests().is_none() {
        return;
    }
    let json = json_line(&ao_viewer(&[
        "fit",
        "--budget-ms",
        "10000",
        "--size",
        "160x90",
        "--spp",
        "32",
        "--samples",
        "8",
        "--filter-width",
        "7",
        "--set",
        "method=hbao",
        "--set",
        "hbao_directions=8",
    ]));
    let directions = |which: &str| json[which]["params"]["hbao_directions"].as_u64().unwrap();
    let rmse = |which: &str| json[which]["rmse"].as_f64().unwrap();
    assert_eq!((json["best"]["params"]["method"].as_str(), directions("start")), (Some("hbao"), 8));
    assert!(directions("best") < 8, "the fit kept 8 directions of one step each: {json}");
    assert!(rmse("best") < rmse("start"), "{json}");
}

/// With no Vulkan driver to load (the loader pointed at a driver list that does not exist), the program
/// exits 1 with one line that says how to get a software adapter. Nothing is written.
#[test]
fn no_adapter_at_all_says_how_to_get_lavapipe() {
    let dir = tempdir("no-adapter");
    let out_png = dir.join("out.png");
    let out = Command::new(env!("CARGO_BIN_EXE_ao-viewer"))
        .args(["render", "-o", out_png.to_str().unwrap(), "--size", "32x18"])
        .env("WGPU_BACKEND", "vulkan")
        .env("VK_ICD_FILENAMES", dir.join("no-such-driver.json"))
        .env("VK_DRIVER_FILES", dir.join("no-such-driver.json"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1), "stderr: {}", String::from_utf8_lossy(&out.stderr));
    let line = error_line(&out);
    assert!(line.contains("no GPU adapter") && line.contains("apt-get install mesa-vulkan-drivers"), "{line}");
    assert!(!out_png.exists());
}

/// A headless command on a machine without a desktop session says nothing on stderr when it succeeds (the
/// window-system probing that made Mesa complain about XDG_RUNTIME_DIR is not done headless).
#[test]
fn headless_commands_are_quiet_without_a_desktop_session() {
    if GpuContext::for_tests().is_none() {
        return;
    }
    let dir = tempdir("quiet");
    let (png, exr) = (dir.join("quiet.png"), dir.join("quiet.exr"));
    for args in [vec!["render", "-o", png.to_str().unwrap(), "--size", "64x36"], vec!["truth", "-o", exr.to_str().unwrap(), "--size", "48x27", "--spp", "4"]] {
        let output = Command::new(env!("CARGO_BIN_EXE_ao-viewer"))
            .args(&args)
            .env_remove("XDG_RUNTIME_DIR")
            .env_remove("WGPU_BACKEND")
            .env_remove("NODEVICE_SELECT")
            .output()
            .unwrap();
        assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
        // Progress lines go to a terminal only; here stderr is a pipe.
        assert_eq!(String::from_utf8_lossy(&output.stderr), "", "stderr of a successful {}", args[0]);
    }
}

#[test]
fn an_orthographic_camera_file_renders_and_traces() {
    if GpuContext::for_tests().is_none() {
        return;
    }
    let dir = tempdir("ortho");
    let camera = dir.join("ortho.toml");
    std::fs::write(&camera, "eye = [6.0, 5.0, 8.0]\ntarget = [0.0, 0.5, 0.0]\nprojection = \"orthographic\"\northo_height = 7.0\n").unwrap();
    let png = dir.join("ortho.png");
    let json = json_line(&ao_viewer(&["render", "--camera", camera.to_str().unwrap(), "-o", png.to_str().unwrap(), "--size", "96x54", "--view", "ao"]));
    assert_eq!((json["camera"]["projection"].as_str(), json["camera"]["ortho_height"].as_f64()), (Some("orthographic"), Some(7.0)), "{json}");
    let reference = dir.join("ortho-ref.png");
    let json = json_line(&ao_viewer(&[
        "truth",
        "--camera",
        camera.to_str().unwrap(),
        "-o",
        reference.to_str().unwrap(),
        "--size",
        "96x54",
        "--spp",
        "16",
        "--kind",
        "ao",
    ]));
    let rmse = json["error"]["filtered"]["rmse"].as_f64().unwrap();
    assert!(rmse > 0.0 && rmse < 0.3, "{json}");
    // A camera file with a wrong projection is refused with the key named.
    std::fs::write(&camera, "eye = [6.0, 5.0, 8.0]\ntarget = [0.0, 0.5, 0.0]\nprojection = \"fisheye\"\n").unwrap();
    let out = ao_viewer(&["render", "--camera", camera.to_str().unwrap(), "-o", png.to_str().unwrap(), "--size", "96x54"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1));
    assert!(stderr.contains("fisheye") && stderr.contains("ortho.toml"), "{stderr}");
}

#[test]
fn bench_times_each_configuration_against_the_floor() {
    if GpuContext::for_tests().is_none() {
        return;
    }
    let out = ao_viewer(&["bench", "builtin", "--json", "--size", "64x36", "--frames", "1", "--rounds", "2", "--set", "samples=4,8", "--set", "lod=true"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let lines: Vec<serde_json::Value> = String::from_utf8_lossy(&out.stdout).lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    // Two configurations, two rounds, alternating.
    let settings: Vec<&str> = lines.iter().map(|l| l["settings"].as_str().unwrap()).collect();
    assert_eq!(settings, ["samples=4 lod=true", "samples=8 lod=true", "samples=4 lod=true", "samples=8 lod=true"]);
    for l in &lines {
        assert_eq!(l["params"]["lod"], true, "{l}");
        assert_eq!((l["scene"].as_str(), l["size"][0].as_u64(), l["view"].as_str()), (Some("builtin"), Some(64), Some("lit")));
        let floor = l["floor_ms"].as_f64().unwrap();
        let estimate = l["ms"]["ao_estimate"].as_f64().unwrap();
        assert!(floor > 0.0 && l["frame_ms"].as_f64().unwrap() > 0.0 && l["tuning_frame_ms"].as_f64().unwrap() > 0.0, "{l}");
        assert!((l["x_floor"]["ao_estimate"].as_f64().unwrap() - estimate / floor).abs() < 1e-9 * (1.0 + estimate / floor), "{l}");
        assert!(l["adapter"].as_str().is_some_and(|a| !a.is_empty()) && l["timing"].as_str().is_some(), "{l}");
        // The probes at the setting's own reads and filter width, and the passes as multiples of them.
        let (probe, bilateral) = (l["probe"]["estimate_ms"].as_f64().unwrap(), l["probe"]["bilateral_ms"].as_f64().unwrap());
        assert!(probe > 0.0 && bilateral > 0.0, "{l}");
        assert_eq!((l["probe"]["reads"].as_u64(), l["probe"]["taps"].as_u64()), (l["params"]["samples"].as_u64(), l["params"]["filter_width"].as_u64()), "{l}");
        assert!((l["x_probe"]["estimate"].as_f64().unwrap() - estimate / probe).abs() < 1e-9 * (1.0 + estimate / probe), "{l}");
    }
    assert_eq!(lines[0]["params"]["samples"], 4);
    // A key without values is refused.
    let out = ao_viewer(&["bench", "builtin", "--json", "--set", "samples="]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no value"));
}

/// The method is a parameter like any other: `--set`, presets and a screenshot's recipe carry it, and a
/// wrong name is refused with the names that exist.
#[test]
fn the_method_travels_through_set_presets_and_screenshots() {
    if GpuContext::for_tests().is_none() {
        return;
    }
    let dir = tempdir("method");
    let (hbao, again, alchemy) = (dir.join("hbao.png"), dir.join("again.png"), dir.join("alchemy.png"));
    let json = json_line(&ao_viewer(&[
        "render",
        "-o",
        hbao.to_str().unwrap(),
        "--size",
        "160x90",
        "--view",
        "ao",
        "--set",
        "method=hbao",
        "--set",
        "hbao_directions=6",
    ]));
    assert_eq!((json["params"]["method"].as_str(), json["params"]["hbao_directions"].as_u64()), (Some("hbao"), Some(6)));
    let json = json_line(&ao_viewer(&["render", "--from", hbao.to_str().unwrap(), "-o", again.to_str().unwrap()]));
    assert_eq!(json["params"]["method"].as_str(), Some("hbao"), "the recipe lost the method");
    assert_eq!(ao_viewer(&["compare", hbao.to_str().unwrap(), again.to_str().unwrap()]).status.code(), Some(0));
    json_line(&ao_viewer(&["render", "-o", alchemy.to_str().unwrap(), "--size", "160x90", "--view", "ao"]));
    assert_eq!(ao_viewer(&["compare", hbao.to_str().unwrap(), alchemy.to_str().unwrap()]).status.code(), Some(1), "HBAO rendered like Alchemy");
    let preset = dir.join("gtao.toml");
    std::fs::write(&preset, "method = \"gtao\"\ngtao_slices = 3\n").unwrap();
    let json = json_line(&ao_viewer(&["render", "-o", dir.join("p.png").to_str().unwrap(), "--size", "160x90", "--preset", preset.to_str().unwrap()]));
    assert_eq!((json["params"]["method"].as_str(), json["params"]["gtao_slices"].as_u64()), (Some("gtao"), Some(3)));
    let out = ao_viewer(&["render", "-o", dir.join("bad.png").to_str().unwrap(), "--size", "160x90", "--set", "method=ssao"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && stderr.contains("method") && stderr.contains("gtao"), "{stderr}");
}

/// A reference of one ray would report no noise of its own (the spread of one term is 0), so every command
/// that traces one refuses fewer than two rays per pixel, naming the option, before it does any work.
#[test]
fn references_of_fewer_than_two_rays_are_refused() {
    let dir = tempdir("spp");
    let out = dir.join("out");
    let out = out.to_str().unwrap();
    for args in [vec!["truth", "-o", out], vec!["sweep", "--out", out], vec!["fit", "--budget-ms", "5"], vec!["compare-methods", "--out", out]] {
        for spp in ["0", "1"] {
            let mut all = args.clone();
            all.extend(["--spp", spp]);
            let o = ao_viewer(&all);
            let stderr = String::from_utf8_lossy(&o.stderr);
            assert_eq!(o.status.code(), Some(2), "{all:?} was not refused: {stderr}");
            assert!(stderr.contains("--spp") && stderr.contains("2.."), "{all:?}: the error does not name the option and its range: {stderr}");
        }
    }
    assert!(!dir.join("out").exists(), "a refused command wrote its output");
}
