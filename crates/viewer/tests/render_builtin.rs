//! The built-in scene through the whole GPU path (G-buffer, AO, shading) on whatever adapter wgpu finds.

// Helpers outside #[test] functions unwrap too (clippy.toml allows it inside them): a panic is the report.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use ao_core::gpu::GpuContext;
use ao_viewer::gpu::readback::{read_display, read_linear};
use ao_viewer::gpu::render::{FrameTargets, GpuScene, Present, Renderer, View, ViewSpec};
use ao_viewer::model::camera::Camera;
use ao_viewer::{measure::session, model::builtin};
use glam::Vec3;

const W: u32 = 480;
const H: u32 = 270;

/// Pixel of a world point in the view (no guard band).
fn pixel_of(camera: &Camera, p: Vec3) -> (u32, u32) {
    let v = camera.view_from_world().transform_point3(p);
    let proj = camera.projection(W, H, 0);
    let [x, y] = proj.project([v.x, v.y, v.z].map(f64::from)).map(|c| c as f32);
    assert!(x >= 0.0 && y >= 0.0 && x < W as f32 && y < H as f32, "{p} is off screen at ({x}, {y})");
    (x as u32, y as u32)
}

/// The built-in scene, framed, with its default parameters, on the test adapter.
struct Setup {
    renderer: Renderer,
    gpu_scene: GpuScene,
    camera: Camera,
    params: ao_core::AoParams,
    targets: FrameTargets,
}

fn setup() -> Option<Setup> {
    let ctx = GpuContext::for_tests()?;
    let scene = builtin::scene();
    let renderer = Renderer::new(ctx).unwrap();
    let gpu_scene = GpuScene::new(&renderer, &scene);
    let params = scene.default_params();
    let targets = FrameTargets::new(&renderer.ctx.device, W, H, params.guard_band_px);
    Some(Setup { renderer, gpu_scene, camera: Camera::frame(&scene.bounds(), W as f32 / H as f32), params, targets })
}

fn mean_around(image: &ao_viewer::files::output::ViewImage, (x, y): (u32, u32)) -> f32 {
    let mut sum = 0.0;
    for dy in -1i32..=1 {
        for dx in -1i32..=1 {
            sum += image.pixel((x as i32 + dx) as u32, (y as i32 + dy) as u32)[0];
        }
    }
    sum / 9.0
}

#[test]
fn corners_and_contacts_are_darker_than_open_floor() {
    let Some(ctx) = GpuContext::for_tests() else { return };
    let scene = builtin::scene();
    let camera = Camera::frame(&scene.bounds(), W as f32 / H as f32);
    let params = session::resolve_params(&scene, &session::SceneSpec::builtin()).unwrap();
    let mut renderer = Renderer::new(ctx).unwrap();
    let gpu_scene = GpuScene::new(&renderer, &scene);
    let targets = FrameTargets::new(&renderer.ctx.device, W, H, params.guard_band_px);

    renderer.render(&gpu_scene, &camera, &params, &ViewSpec::single(View::Ao), &targets, Present::Linear).unwrap();
    let ao = read_linear(&renderer, &targets, View::Ao).unwrap();
    assert!(ao.data.iter().all(|a| a.is_finite() && (0.0..=1.0).contains(a)), "AO outside [0, 1] or not finite");

    let open_floor = mean_around(&ao, pixel_of(&camera, Vec3::new(3.5, 0.0, 3.5)));
    let room_corner = mean_around(&ao, pixel_of(&camera, Vec3::new(-4.9, 0.05, -3.9)));
    let wall_crease = mean_around(&ao, pixel_of(&camera, Vec3::new(-1.0, 0.05, -3.95)));
    // Floor just outside the big sphere's contact point, on the camera's side.
    let sphere_contact = mean_around(&ao, pixel_of(&camera, Vec3::new(0.3, 0.0, -0.6) + Vec3::new(0.25, 0.0, 0.25)));
    // Floor at the foot of the turned box, on the camera's side.
    let box_contact = mean_around(&ao, pixel_of(&camera, Vec3::new(2.6, 0.02, 0.4) + Vec3::new(0.0, 0.0, 0.75)));
    eprintln!("open {open_floor} corner {room_corner} crease {wall_crease} sphere {sphere_contact} box {box_contact}");
    assert!(open_floor > 0.97, "open floor is not open: {open_floor}");
    for (what, value) in [("room corner", room_corner), ("wall crease", wall_crease), ("sphere contact", sphere_contact), ("box contact", box_contact)] {
        assert!(value < open_floor - 0.15, "{what} ({value}) is not darker than open floor ({open_floor})");
    }

    renderer.render(&gpu_scene, &camera, &params, &ViewSpec::single(View::Lit), &targets, Present::Linear).unwrap();
    let lit = read_linear(&renderer, &targets, View::Lit).unwrap();
    assert!(lit.data.iter().all(|v| v.is_finite()), "lit image has non-finite values");
    let mean = lit.data.iter().sum::<f32>() / lit.data.len() as f32;
    let var = lit.data.iter().map(|v| (v - mean).powi(2)).sum::<f32>() / lit.data.len() as f32;
    assert!(mean > 0.05 && var.sqrt() > 0.02, "lit image looks blank: mean {mean}, std {}", var.sqrt());
    // The AO darkens the lit crease too.
    let lit_at = |p: (u32, u32)| lit.pixel(p.0, p.1)[1];
    assert!(lit_at(pixel_of(&camera, Vec3::new(-4.9, 0.05, -3.9))) < lit_at(pixel_of(&camera, Vec3::new(3.5, 0.0, 3.5))));
}

#[test]
fn raw_and_filtered_views_differ_and_samples_zero_is_open() {
    let Some(Setup { mut renderer, gpu_scene, camera, params, targets }) = setup() else { return };
    let times = renderer.render(&gpu_scene, &camera, &params, &ViewSpec::single(View::AoRaw), &targets, Present::Linear).unwrap();
    assert!(!times.iter().any(|t| t.pass.is_filter()), "raw view ran the filter: {times:?}");
    let raw = read_linear(&renderer, &targets, View::AoRaw).unwrap();
    renderer.render(&gpu_scene, &camera, &params, &ViewSpec::single(View::Ao), &targets, Present::Linear).unwrap();
    let filtered = read_linear(&renderer, &targets, View::Ao).unwrap();
    let changed = raw.data.iter().zip(&filtered.data).filter(|(a, b)| (*a - *b).abs() > 1e-3).count();
    assert!(changed > 1000, "the filter changed only {changed} pixels");

    let off = ao_core::AoParams { samples: 0, ..params };
    let times = renderer.render(&gpu_scene, &camera, &off, &ViewSpec::single(View::Ao), &targets, Present::Linear).unwrap();
    assert!(!times.iter().any(|t| t.pass == ao_core::gpu::Pass::AoEstimate), "s = 0 still ran the estimate: {times:?}");
    let open = read_linear(&renderer, &targets, View::Ao).unwrap();
    assert!(open.data.iter().all(|a| *a == 1.0));
}

#[test]
fn a_split_view_shows_raw_left_and_filtered_right() {
    let Some(Setup { mut renderer, gpu_scene, camera, params, targets }) = setup() else { return };
    let spec = |left, right, split| ViewSpec { left, right, split };
    renderer.render(&gpu_scene, &camera, &params, &spec(View::AoRaw, View::Ao, Some(0.5)), &targets, Present::Display).unwrap();
    let split = read_display(&renderer, &targets).unwrap();
    renderer.render(&gpu_scene, &camera, &params, &ViewSpec::single(View::AoRaw), &targets, Present::Display).unwrap();
    let raw = read_display(&renderer, &targets).unwrap();
    renderer.render(&gpu_scene, &camera, &params, &ViewSpec::single(View::Ao), &targets, Present::Display).unwrap();
    let filtered = read_display(&renderer, &targets).unwrap();
    let px = |img: &ao_viewer::files::output::DisplayImage, x: u32, y: u32| img.rgba[((y * W + x) * 4) as usize];
    let (mut left_same, mut right_same, mut n) = (0, 0, 0);
    for y in 0..H {
        for x in [W / 4, W / 8, 3 * W / 8] {
            left_same += usize::from(px(&split, x, y).abs_diff(px(&raw, x, y)) <= 1);
            right_same += usize::from(px(&split, W - 1 - x, y).abs_diff(px(&filtered, W - 1 - x, y)) <= 1);
            n += 1;
        }
    }
    assert_eq!(left_same, n, "left half is not the raw view");
    assert_eq!(right_same, n, "right half is not the filtered view");
    // The AO display stores A itself: compare with the linear value.
    renderer.render(&gpu_scene, &camera, &params, &ViewSpec::single(View::Ao), &targets, Present::Linear).unwrap();
    let linear = read_linear(&renderer, &targets, View::Ao).unwrap();
    // (The sky has a colour of its own on screen; its grey level is white, as saved.)
    let level = |i: u32| f32::from(ao_viewer::files::output::grey_level(&filtered.rgba[(i * 4) as usize..(i * 4 + 4) as usize])) / 255.0;
    let worst = (0..W * H).map(|i| (level(i) - linear.data[i as usize]).abs()).fold(0.0, f32::max);
    assert!(worst <= 1.5 / 255.0, "display AO differs from A by {worst}");
}

#[test]
fn the_health_view_flags_each_limit() {
    let Some(Setup { mut renderer, gpu_scene, camera, params: base, targets }) = setup() else { return };
    let floor = pixel_of(&camera, Vec3::new(3.5, 0.0, 3.5));
    let mut colour = |params: ao_core::AoParams| {
        renderer.render(&gpu_scene, &camera, &params, &ViewSpec::single(View::Health), &targets, Present::Linear).unwrap();
        let image = read_linear(&renderer, &targets, View::Health).unwrap();
        let p = image.pixel(floor.0, floor.1);
        [p[0], p[1], p[2]]
    };
    let healthy = colour(base);
    assert!(healthy.iter().all(|c| (c - healthy[0]).abs() < 1e-6 && (0.15..=0.3).contains(c)), "healthy floor should be dim grey: {healthy:?}");
    let clamped = colour(ao_core::AoParams { max_radius_px: 1.0, ..base });
    assert!(clamped[0] > 0.9 && clamped[2] < 0.3, "clamped radius should be red: {clamped:?}");
    let eps = colour(ao_core::AoParams { epsilon: 1e3, ..base });
    assert!(eps[2] > 0.9 && eps[0] < 0.3, "dominant epsilon should be blue: {eps:?}");
    let f16 = colour(ao_core::AoParams { depth_precision: ao_core::DepthPrecision::F16, bias: 0.0, ..base });
    assert!(f16[0] > 0.8 && f16[1] > 0.8 && f16[2] < 0.3, "16-bit steps above the bias should be yellow: {f16:?}");
    let lod = colour(ao_core::AoParams { lod: true, lod_band_distance: 1e-3, ..base });
    assert!(lod[1] > 0.8 && lod[0] < 0.3, "dropped LOD bands should be green: {lod:?}");
    // A reach far below one pixel's spacing: the filter keeps no neighbour.
    let isolated = colour(ao_core::AoParams { filter_reach: 1e-3, ..base });
    assert!(isolated[0] > 0.9 && (isolated[1] - 0.55).abs() < 0.05 && isolated[2] < 0.3, "a filter with no neighbour should be orange: {isolated:?}");
}

/// The health view's orange mark is where the CPU reference's filter keeps none of the four nearest
/// neighbours, at full resolution and at half, where the filter runs on the half-size image and a full
/// pixel takes the mark of its half texel. A short reach stops the filter from a depth on, so that the
/// mark covers part of the view.
#[test]
fn the_health_views_filter_mark_is_where_the_filter_keeps_no_neighbour() {
    use ao_core::cpu;
    let Some(Setup { mut renderer, gpu_scene, camera, params: base, targets }) = setup() else { return };
    // Only the filter's mark: no clamp, no dominant epsilon, no LOD, 32-bit depth.
    let params = ao_core::AoParams { max_radius_px: 4096.0, epsilon: 1e-9, lod: false, depth_precision: ao_core::DepthPrecision::F32, ..base };
    // Half-size pixels are twice as far apart: twice the reach stops the filter on about as much.
    for (half, filter_reach) in [(false, 0.1), (true, 0.2)] {
        let params = ao_core::AoParams { half_resolution: half, filter_reach, ..params };
        renderer.render(&gpu_scene, &camera, &params, &ViewSpec::single(View::Health), &targets, Present::Linear).unwrap();
        let image = read_linear(&renderer, &targets, View::Health).unwrap();
        let (device, queue) = (&renderer.ctx.device, &renderer.ctx.queue);
        let depth = ao_core::gpu::read_texture_f32(device, queue, &targets.linear_depth).unwrap();
        let normal: Vec<[f32; 3]> = ao_core::gpu::read_texture_rgba(device, queue, &targets.normal).unwrap().into_iter().map(|n| [n[0], n[1], n[2]]).collect();
        let g = targets.guard_band_px;
        let gbuffer = cpu::GBuffer::new(W + 2 * g, H + 2 * g, depth, normal).unwrap();
        let projection = camera.projection(W, H, g);
        let (isolated, half_w) = if half {
            let hb = cpu::half_gbuffer(&gbuffer, g).unwrap();
            (cpu::filter_isolated(&hb, &cpu::half_projection(&projection, g), &cpu::half_params(&params), W.div_ceil(2), H.div_ceil(2)), W.div_ceil(2))
        } else {
            (cpu::filter_isolated(&gbuffer, &projection, &params, W, H), W)
        };
        let (mut geometry, mut marked, mut agree) = (0usize, 0usize, 0usize);
        for y in 0..H {
            for x in 0..W {
                if !ao_core::is_geometry(gbuffer.depth[((y + g) * (W + 2 * g) + x + g) as usize]) {
                    continue;
                }
                let (qx, qy) = if half { (x / 2, y / 2) } else { (x, y) };
                let expected = isolated[(qy * half_w + qx) as usize];
                let p = image.pixel(x, y);
                let orange = (p[0] - 1.0).abs() < 0.01 && (p[1] - 0.55).abs() < 0.01 && (p[2] - 0.1).abs() < 0.01;
                geometry += 1;
                marked += usize::from(expected);
                agree += usize::from(orange == expected);
            }
        }
        let share = marked as f64 / geometry as f64;
        let disagree = 1.0 - agree as f64 / geometry as f64;
        eprintln!("half_resolution {half}: the CPU isolates {:.1}% of geometry pixels; the health view differs at {:.3}%", 100.0 * share, 100.0 * disagree);
        assert!(share > 0.05 && share < 0.95, "the reach should stop the filter on part of the view, not {:.1}%", 100.0 * share);
        assert!(disagree < 0.002, "half_resolution {half}: the health view's filter mark differs from the CPU's at {:.2}% of pixels", 100.0 * disagree);
    }
}
