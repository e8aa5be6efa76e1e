//! Renders the built-in scene with each shipped preset (and the defaults) and compares the AO and lit
//! views against reference images in `tests/reference/`. The references and the tolerance were set on
//! llvmpipe (LLVM 15.0.6, 256 bits), Vulkan, Mesa 22.3.6; see `tests/reference/README.md`. A missing
//! reference fails; `AO_UPDATE_REFERENCES=1` writes them. On failure the actual image and a difference heat
//! map are written to `target/regression/` so the failure can be looked at.

// Helpers outside #[test] functions unwrap too (clippy.toml allows it inside them): a panic is the report.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};

use ao_core::gpu::GpuContext;
use ao_viewer::files::compare::{self, FloatImage};
use ao_viewer::files::output;
use ao_viewer::gpu::readback::read_display;
use ao_viewer::gpu::render::{FrameTargets, GpuScene, Present, Renderer, View, ViewSpec};
use ao_viewer::measure::session::{resolve_params, SceneSpec};
use ao_viewer::model::builtin;
use ao_viewer::model::camera::Camera;

/// Largest RMSE against a reference (values 0 to 1). Renders on the adapter that set the references match
/// exactly; this leaves room for another driver's rounding, not for a change in the look.
const TOLERANCE_RMSE: f64 = 0.003;
const W: u32 = 256;
const H: u32 = 144;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf()
}

#[test]
fn shipped_presets_render_like_their_references() {
    let Some(ctx) = GpuContext::for_tests() else { return };
    let update = std::env::var("AO_UPDATE_REFERENCES").is_ok_and(|v| v == "1");
    let scene = builtin::scene();
    let camera = Camera::frame(&scene.bounds(), W as f32 / H as f32);
    let mut renderer = Renderer::new(ctx).unwrap();
    let gpu_scene = GpuScene::new(&renderer, &scene);
    let mut presets: Vec<Option<PathBuf>> = vec![None];
    let mut files: Vec<PathBuf> = std::fs::read_dir(root().join("../../assets/presets")).unwrap().map(|e| e.unwrap().path()).collect();
    files.sort();
    presets.extend(files.into_iter().map(Some));
    let out_dir = root().join("../../target/regression");
    let mut failures = Vec::new();
    let mut compared = 0;
    for preset in &presets {
        let args = SceneSpec { presets: preset.iter().cloned().collect(), ..SceneSpec::builtin() };
        let params = resolve_params(&scene, &args).unwrap();
        let name = preset.as_ref().map(|p| p.file_stem().unwrap().to_string_lossy().into_owned()).unwrap_or_else(|| "defaults".into());
        let targets = FrameTargets::new(&renderer.ctx.device, W, H, params.guard_band_px);
        for view in [View::Ao, View::Lit] {
            renderer.render(&gpu_scene, &camera, &params, &ViewSpec::single(view), &targets, Present::Display).unwrap();
            let display = read_display(&renderer, &targets).unwrap();
            let grey = view == View::Ao;
            let actual = FloatImage::from_rgba8(W, H, &display.rgba, grey);
            let file = format!("builtin-{name}-{}.png", view.name());
            let reference_path = root().join("tests/reference").join(&file);
            if update {
                output::write_atomic(&reference_path, &output::png_bytes(&display, grey, &[]).unwrap()).unwrap();
                continue;
            }
            let Ok(reference) = compare::load(&reference_path) else {
                failures.push(format!("{file}: no reference at {} (AO_UPDATE_REFERENCES=1 writes it)", reference_path.display()));
                continue;
            };
            let m = compare::compare(&reference, &actual, None).unwrap();
            compared += 1;
            if m.rmse > TOLERANCE_RMSE {
                std::fs::create_dir_all(&out_dir).unwrap();
                let stem = file.trim_end_matches(".png");
                output::write_atomic(&out_dir.join(format!("{stem}-actual.png")), &output::png_bytes(&display, grey, &[]).unwrap()).unwrap();
                let diff = compare::heatmap(&reference, &actual, true, 4.0).unwrap();
                output::write_atomic(&out_dir.join(format!("{stem}-difference.png")), &output::png_bytes(&diff, false, &[]).unwrap()).unwrap();
                failures.push(format!("{file}: RMSE {:.4} > {TOLERANCE_RMSE} (max {:.3}); see {}", m.rmse, m.max_abs, out_dir.display()));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    assert!(update || compared == presets.len() * 2, "compared {compared} images");
}
