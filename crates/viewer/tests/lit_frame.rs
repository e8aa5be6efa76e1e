//! The lit frame against what the metal/roughness model must give: a white furnace (a uniform environment
//! of radiance 1, no sun) keeps a rough white dielectric near 1 and turns a red metal towards white at its
//! rim only; a smooth metal reflects a generated environment's bright patch where its reflection vector
//! points, and nowhere else; the file's occlusion map meets the screen-space AO by the rule `baked_ao`
//! names, with its strength, in the diffuse light alone.

// The helpers outside the #[test] functions unwrap too (clippy.toml allows it inside them): a panic is the report.
#![allow(clippy::unwrap_used)]

use ao_core::{AoParams, BakedAo};
use ao_viewer::gpu::render::{FrameTargets, GpuScene, Present, Renderer, View, ViewSpec};
use ao_viewer::model::camera::Camera;
use ao_viewer::model::environment::Environment;
use ao_viewer::model::scene::{Instance, Material, Mesh, Sampler, Scene, TextureImage};
use glam::Vec3;

mod support;

const SIZE: u32 = 96;

/// A UV sphere of radius `radius` at the origin.
fn sphere(radius: f32) -> Mesh {
    let (rings, segments) = (48u32, 96u32);
    let mut m = Mesh { name: "sphere".into(), ..Default::default() };
    for r in 0..=rings {
        let theta = std::f32::consts::PI * r as f32 / rings as f32;
        for s in 0..=segments {
            let phi = std::f32::consts::TAU * s as f32 / segments as f32;
            let n = Vec3::new(theta.sin() * phi.cos(), theta.cos(), theta.sin() * phi.sin());
            m.positions.push((n * radius).to_array());
            m.normals.push(n.to_array());
        }
    }
    for r in 0..rings {
        for s in 0..segments {
            let (a, b) = (r * (segments + 1) + s, (r + 1) * (segments + 1) + s);
            m.indices.extend([a, a + 1, b, a + 1, b + 1, b]);
        }
    }
    m
}

fn one_mesh(mesh: Mesh, material: Material) -> Scene {
    Scene {
        name: "test".into(),
        meshes: vec![mesh],
        instances: vec![Instance { mesh: 0, world_from_local: glam::Mat4::IDENTITY }],
        materials: vec![material],
        ..Default::default()
    }
}

/// The linear image of `view` (RGB per pixel; a one-channel view repeated) and the view-space normals.
fn render(renderer: &mut Renderer, scene: &Scene, camera: &Camera, params: &AoParams, view: View) -> Vec<[f32; 3]> {
    let gpu = GpuScene::new(renderer, scene);
    let targets = FrameTargets::new(&renderer.ctx.device, SIZE, SIZE, params.guard_band_px);
    renderer.render(&gpu, camera, params, &ViewSpec::single(view), &targets, Present::Linear).unwrap();
    let image = ao_viewer::gpu::readback::read_linear(renderer, &targets, view).unwrap();
    image.data.chunks_exact(image.channels).map(|c| [c[0], c[1 % c.len()], c[2 % c.len()]]).collect()
}

fn sphere_camera() -> Camera {
    Camera { near: Some(0.5), far: Some(20.0), ..Camera::look_at([0.0, 0.0, 3.2], [0.0, 0.0, 0.0], 50.0) }
}

#[test]
fn a_white_furnace_keeps_a_rough_white_dielectric_near_one() {
    let Some(ctx) = ao_core::gpu::GpuContext::for_tests() else { return };
    let mut renderer = Renderer::new(ctx).unwrap();
    renderer.set_environment(Environment::uniform([1.0; 3]));
    let camera = sphere_camera();
    for roughness in [0.3, 0.6, 1.0] {
        let scene = one_mesh(sphere(1.0), Material::pbr("white", [1.0; 4], 0.0, roughness));
        let params = scene.default_params();
        let normals = render(&mut renderer, &scene, &camera, &params, View::Normals);
        let env = render(&mut renderer, &scene, &camera, &params, View::Env);
        let on_sphere: Vec<[f32; 3]> = env.iter().zip(&normals).filter(|(_, n)| n[2] > 0.05).map(|(c, _)| *c).collect();
        assert!(on_sphere.len() > (SIZE * SIZE / 4) as usize, "roughness {roughness}: {} sphere pixels", on_sphere.len());
        let (lo, hi) = on_sphere.iter().flatten().fold((f32::INFINITY, 0.0f32), |(lo, hi), &c| (lo.min(c), hi.max(c)));
        println!("roughness {roughness}: white furnace radiance {lo:.4} to {hi:.4}");
        assert!(lo >= 0.8 && hi <= 1.2, "roughness {roughness}: {lo} to {hi}");
    }
}

#[test]
fn a_red_metal_is_red_at_its_centre_and_turns_white_towards_its_rim() {
    let Some(ctx) = ao_core::gpu::GpuContext::for_tests() else { return };
    let mut renderer = Renderer::new(ctx).unwrap();
    renderer.set_environment(Environment::uniform([1.0; 3]));
    let camera = sphere_camera();
    let scene = one_mesh(sphere(1.0), Material::pbr("red metal", [1.0, 0.0, 0.0, 1.0], 1.0, 0.3));
    let params = scene.default_params();
    let normals = render(&mut renderer, &scene, &camera, &params, View::Normals);
    let env = render(&mut renderer, &scene, &camera, &params, View::Env);
    // n·v from the view-space normal and the pixel's ray (50 degrees across the square image).
    let focal = 0.5 * SIZE as f32 / (25.0f32).to_radians().tan();
    let n_dot_v = |i: usize| {
        let (x, y) = ((i as u32 % SIZE) as f32 + 0.5 - 0.5 * SIZE as f32, (i as u32 / SIZE) as f32 + 0.5 - 0.5 * SIZE as f32);
        -Vec3::from(normals[i]).dot(Vec3::new(x / focal, -y / focal, -1.0).normalize())
    };
    let mean = |lo: f32, hi: f32| {
        let picked: Vec<[f32; 3]> = (0..env.len()).filter(|&i| n_dot_v(i) > lo && n_dot_v(i) <= hi).map(|i| env[i]).collect();
        assert!(!picked.is_empty(), "no pixel with n·v in ({lo}, {hi}]");
        picked.iter().fold([0.0f32; 3], |a, c| [a[0] + c[0], a[1] + c[1], a[2] + c[2]]).map(|s| s / picked.len() as f32)
    };
    let centre = mean(0.97, 1.0);
    let rim = mean(0.05, 0.25);
    println!("red metal: centre {centre:?}, rim {rim:?}");
    assert!(centre[0] > 0.8 && centre[1] <= 0.12 && centre[2] <= 0.12, "centre {centre:?}");
    assert!(rim[1] > centre[1] + 0.1 && rim[2] > centre[2] + 0.1, "rim {rim:?} against centre {centre:?}");
    // Without the Fresnel term the rim would stay as red as the centre: the metal has no diffuse light.
    let chalk = one_mesh(sphere(1.0), Material::pbr("red chalk", [1.0, 0.0, 0.0, 1.0], 0.0, 1.0));
    let chalk_env = render(&mut renderer, &chalk, &camera, &chalk.default_params(), View::Env);
    let middle = (SIZE / 2 * SIZE + SIZE / 2) as usize;
    assert!((chalk_env[middle][0] - env[middle][0]).abs() > 0.02 || chalk_env[middle][1] > env[middle][1], "the metal shades as chalk does");
}

/// A mirror floor (metal, roughness 0.05) seen from `eye`, under an environment dark but for a patch 10
/// degrees across where the ray through the image's centre reflects to; `material` makes the floor's
/// material (its metallic and roughness from factors or from a texture).
fn mirror_image(renderer: &mut Renderer, eye: Vec3, material: impl Fn(f32) -> (Material, Vec<TextureImage>), roughness: f32) -> Vec<[f32; 3]> {
    let ray = (Vec3::ZERO - eye).normalize();
    let patch = Vec3::new(ray.x, -ray.y, ray.z);
    let env = Environment::from_fn("patch", 256, 128, |d| if d.dot(patch) > 0.985 { [20.0; 3] } else { [0.05; 3] });
    renderer.set_environment(env.clone());
    let floor = Mesh {
        name: "floor".into(),
        positions: vec![[-30.0, 0.0, 30.0], [30.0, 0.0, 30.0], [30.0, 0.0, -30.0], [-30.0, 0.0, -30.0]],
        normals: vec![[0.0, 1.0, 0.0]; 4],
        uvs: vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]],
        indices: vec![0, 1, 2, 0, 2, 3],
        ..Default::default()
    };
    let (m, textures) = material(roughness);
    let scene = Scene { textures, ..one_mesh(floor, m) };
    let camera = Camera { near: Some(0.5), far: Some(80.0), ..Camera::look_at(eye.to_array(), [0.0; 3], 40.0) };
    render(renderer, &scene, &camera, &scene.default_params(), View::Env)
}

#[test]
fn a_smooth_metal_reflects_the_bright_patch_where_its_reflection_points_and_only_there() {
    let Some(ctx) = ao_core::gpu::GpuContext::for_tests() else { return };
    let mut renderer = Renderer::new(ctx).unwrap();
    let factors = |roughness: f32| (Material::pbr("mirror", [0.95, 0.95, 0.95, 1.0], 1.0, roughness), Vec::new());
    // Metallic and roughness from the texture's blue and green (glTF), the factors 1: swapped channels
    // would make a rough dielectric that shows no patch.
    let textured = |roughness: f32| {
        let texel = [0, (roughness * 255.0).round() as u8, 255, 255];
        let map = TextureImage { name: "metal-rough".into(), width: 1, height: 1, rgba8: texel.to_vec(), linear: true };
        (Material { metallic_roughness_texture: Some(0), ..Material::pbr("mirror", [0.95, 0.95, 0.95, 1.0], 1.0, 1.0) }, vec![map])
    };
    let c = SIZE / 2;
    // Looking down the -z axis, and from the side and front, so that the reflection points at +x, -x, +z
    // and -z of the map.
    for eye in [Vec3::new(0.0, 2.0, 4.0), Vec3::new(2.0, 2.0, -3.0), Vec3::new(-3.0, 1.5, 1.0)] {
        for (what, material) in [("factors", &factors as &dyn Fn(f32) -> (Material, Vec<TextureImage>)), ("texture", &textured)] {
            let image = mirror_image(&mut renderer, eye, material, 0.05);
            let at = |x: u32, y: u32| image[(y * SIZE + x) as usize][0];
            // The patch covers the centre; the reflection points into the dark sky a quarter of the image away.
            assert!(at(c, c) > 5.0, "{eye} {what}: centre {}", at(c, c));
            for (x, y) in [(c, 8), (c, SIZE - 8), (8, c), (SIZE - 8, c)] {
                assert!(at(x, y) < 0.5, "{eye} {what}: ({x}, {y}) {}", at(x, y));
            }
            let brightest = (0..SIZE * SIZE).max_by(|&a, &b| image[a as usize][0].total_cmp(&image[b as usize][0])).unwrap();
            let (bx, by) = (brightest % SIZE, brightest / SIZE);
            assert!(bx.abs_diff(c) <= 6 && by.abs_diff(c) <= 6, "{eye} {what}: the brightest pixel is at ({bx}, {by})");
            // A rough metal spreads the patch: the centre is far dimmer.
            let spread = mirror_image(&mut renderer, eye, material, 0.8);
            assert!(spread[(c * SIZE + c) as usize][0] < 0.5 * at(c, c), "{eye} {what}: rough centre {}", spread[(c * SIZE + c) as usize][0]);
        }
    }
}

/// A grey metal (F0 = 0.5) in the white furnace faces the camera at the sphere's centre, where the split
/// sum reduces to F0 A + B plus multiple scattering: checked against A and B from the f64 quadrature (not
/// the table), so that a wrong table shows; a white surface would return 1 whatever the table held.
#[test]
fn a_grey_metal_in_the_furnace_returns_the_quadratures_albedo() {
    let Some(ctx) = ao_core::gpu::GpuContext::for_tests() else { return };
    let mut renderer = Renderer::new(ctx).unwrap();
    renderer.set_environment(Environment::uniform([1.0; 3]));
    let camera = sphere_camera();
    for roughness in [0.3f32, 0.6, 0.9] {
        let scene = one_mesh(sphere(1.0), Material::pbr("grey metal", [0.5, 0.5, 0.5, 1.0], 1.0, roughness));
        let env = render(&mut renderer, &scene, &camera, &scene.default_params(), View::Env);
        let centre = env[(SIZE / 2 * SIZE + SIZE / 2) as usize][0];
        // n·v a little under 1 at the pixel's centre; (1 - n·v)^5 is negligible there.
        let (a, b) = ao_viewer::model::ibl::directional_albedo(0.999, f64::from(roughness), 400);
        let (f0, e_ms) = (0.5, 1.0 - (a + b));
        let fss_ess = f0 * a + b;
        let f_avg = f0 + (1.0 - f0) / 21.0;
        let expected = fss_ess + e_ms * fss_ess * f_avg / (1.0 - f_avg * e_ms);
        println!("grey metal, roughness {roughness}: {centre:.4} against {expected:.4}");
        assert!((f64::from(centre) - expected).abs() < 5e-3, "roughness {roughness}: {centre} against {expected}");
    }
}

/// The sun's light on the sphere's centre pixel against GGX evaluated on the CPU for that pixel's normal and
/// view ray with the same D, visibility and Fresnel, for a dielectric and metals, in a black environment.
#[test]
fn the_suns_light_is_lambert_and_ggx() {
    let Some(ctx) = ao_core::gpu::GpuContext::for_tests() else { return };
    let mut renderer = Renderer::new(ctx).unwrap();
    renderer.set_environment(Environment::uniform([0.0; 3]));
    let camera = sphere_camera();
    for (deg, metallic, roughness) in [(30.0f32, 0.0f32, 0.5f32), (50.0, 1.0, 0.3), (10.0, 1.0, 0.2)] {
        let l = Vec3::new(deg.to_radians().sin(), 0.0, deg.to_radians().cos());
        renderer.lighting =
            ao_viewer::model::environment::Lighting { sun_enabled: true, sun_direction: l.to_array(), sun_color: [2.0, 2.0, 2.0], exposure: 1.0 };
        let base = 0.8f64;
        let scene = one_mesh(sphere(1.0), Material::pbr("paint", [base as f32, base as f32, base as f32, 1.0], metallic, roughness));
        let params = AoParams { samples: 0, ..scene.default_params() };
        let lit = render(&mut renderer, &scene, &camera, &params, View::Lit);
        let normals = render(&mut renderer, &scene, &camera, &params, View::Normals);
        let i = (SIZE / 2 * SIZE + SIZE / 2) as usize;
        let got = f64::from(lit[i][0]);
        // The pixel's own normal and view ray (the camera looks down -z from +z: view space is world
        // space), since a narrow lobe changes fast with the angle between them.
        let focal = 0.5 * f64::from(SIZE) / 25f64.to_radians().tan();
        let v = -glam::DVec3::new(0.5 / focal, -0.5 / focal, -1.0).normalize();
        let (n, l) = (Vec3::from(normals[i]).as_dvec3().normalize(), l.as_dvec3());
        let h = (l + v).normalize();
        let alpha = f64::from(roughness).powi(2);
        let f0 = 0.04 + (base - 0.04) * f64::from(metallic);
        let f = f0 + (1.0 - f0) * (1.0 - v.dot(h)).powi(5);
        let specular = ao_viewer::model::ibl::ggx_d(n.dot(h), alpha) * ao_viewer::model::ibl::smith_visibility(n.dot(v), n.dot(l), alpha) * f;
        let diffuse = (1.0 - f) * base * (1.0 - f64::from(metallic)) / std::f64::consts::PI;
        let expected = (diffuse + specular) * n.dot(l) * 2.0;
        println!("sun at {deg} degrees, metallic {metallic}, roughness {roughness}: {got:.4} against {expected:.4}");
        assert!((got - expected).abs() < 0.02 * expected + 2e-3, "{deg} {metallic} {roughness}: {got} against {expected}");
    }
}

/// A floor and a wall meeting in a crease, their material's occlusion map `baked` on the half x < 0 and 1
/// on the other, at strength `strength`.
fn baked_crease(baked: f32, strength: f32) -> Scene {
    let s = 2.0;
    let quad = |name: &str, corners: [[f32; 3]; 4], normal: [f32; 3]| Mesh {
        name: name.into(),
        positions: corners.to_vec(),
        normals: vec![normal; 4],
        // u runs along x, from 0 at x = -s to 1 at x = s.
        uvs: corners.iter().map(|p| [(p[0] + s) / (2.0 * s), 0.5]).collect(),
        indices: vec![0, 1, 2, 0, 2, 3],
        material: 0,
        ..Default::default()
    };
    let meshes = vec![
        quad("floor", [[-s, 0.0, s], [s, 0.0, s], [s, 0.0, -s], [-s, 0.0, -s]], [0.0, 1.0, 0.0]),
        quad("wall", [[-s, 0.0, -s * 0.25], [s, 0.0, -s * 0.25], [s, s, -s * 0.25], [-s, s, -s * 0.25]], [0.0, 0.0, 1.0]),
    ];
    let texel = (baked * 255.0).round() as u8;
    let map = TextureImage { name: "occlusion".into(), width: 2, height: 1, rgba8: vec![texel, 0, 0, 255, 255, 0, 0, 255], linear: true };
    let nearest = Sampler { nearest_mag: true, nearest_min: true, ..Default::default() };
    let material = Material {
        occlusion_texture: Some(0),
        occlusion_strength: strength,
        occlusion_sampler: nearest,
        ..Material::pbr("painted", [0.7, 0.7, 0.7, 1.0], 0.0, 0.5)
    };
    Scene {
        name: "crease".into(),
        instances: (0..2).map(|mesh| Instance { mesh, world_from_local: glam::Mat4::IDENTITY }).collect(),
        meshes,
        materials: vec![material],
        textures: vec![map],
        ..Default::default()
    }
}

#[test]
fn the_occlusion_map_meets_the_screen_space_ao_by_the_rule_and_its_strength_in_the_diffuse_light_alone() {
    let Some(ctx) = ao_core::gpu::GpuContext::for_tests() else { return };
    let mut renderer = Renderer::new(ctx).unwrap();
    let camera = Camera { near: Some(0.5), far: Some(20.0), ..Camera::look_at([0.0, 1.6, 3.0], [0.0, 0.3, -0.5], 55.0) };
    let scene = baked_crease(0.3, 1.0);
    // Specular occlusion off, so that the lit frame is S + D · ao per pixel, with S and D the specular and
    // diffuse ambient parts (the sun is off).
    let params = AoParams { specular_occlusion: false, ..scene.default_params() };
    let ao = render(&mut renderer, &scene, &camera, &params, View::Ao);
    let baked = render(&mut renderer, &scene, &camera, &params, View::BakedAo);
    let env = render(&mut renderer, &scene, &camera, &params, View::Env);
    let lit_baked = render(&mut renderer, &scene, &camera, &params, View::LitBaked);
    let normals = render(&mut renderer, &scene, &camera, &params, View::Normals);
    let geometry: Vec<usize> = (0..ao.len()).filter(|&i| normals[i].iter().any(|c| c.abs() > 0.1)).collect();
    let dark: Vec<usize> = geometry.iter().copied().filter(|&i| baked[i][0] < 0.5).collect();
    assert!(dark.len() > 400 && dark.len() < geometry.len() - 400, "{} of {} pixels on the baked half", dark.len(), geometry.len());
    for &i in &geometry {
        let expected = if dark.contains(&i) { 0.3 } else { 1.0 };
        assert!((baked[i][0] - expected).abs() < 2.0 / 255.0, "pixel {i}: baked {}", baked[i][0]);
    }
    // The crease darkens the screen-space AO, so that the rules differ there.
    assert!(dark.iter().any(|&i| ao[i][0] < 0.6), "no crease in the AO");
    for rule in [BakedAo::Off, BakedAo::Multiply, BakedAo::Min] {
        let lit = render(&mut renderer, &scene, &camera, &AoParams { baked_ao: rule, ..params }, View::Lit);
        let mut worst = 0.0f32;
        for &i in &dark {
            let (a, b) = (ao[i][0], baked[i][0]);
            let c = match rule {
                BakedAo::Off => a,
                BakedAo::Multiply => a * b,
                BakedAo::Min => a.min(b),
            };
            for k in 0..3 {
                // From lit-baked = S + D b and env = S + D: D and S.
                let d = (env[i][k] - lit_baked[i][k]) / (1.0 - b);
                let s = env[i][k] - d;
                worst = worst.max((lit[i][k] - (s + d * c)).abs() / env[i][k].max(1e-3));
            }
        }
        println!("{rule:?}: largest relative difference from S + D c(ao, baked): {worst:.4}");
        assert!(worst < 1e-3, "{rule:?}: {worst}");
    }
    // The map's strength: 1 + s (o - 1).
    let half = baked_crease(0.3, 0.5);
    let baked_half = render(&mut renderer, &half, &camera, &params, View::BakedAo);
    for &i in &dark {
        assert!((baked_half[i][0] - 0.65).abs() < 2.0 / 255.0, "strength 0.5: {}", baked_half[i][0]);
    }
    // Specular occlusion on darkens the lit frame further where the AO is dark, and only the lit views
    // change: the AO is the same whatever the shading's settings.
    let with_so = render(&mut renderer, &scene, &camera, &AoParams { specular_occlusion: true, ..params }, View::Lit);
    let without = render(&mut renderer, &scene, &camera, &params, View::Lit);
    assert!(dark.iter().any(|&i| with_so[i][0] < without[i][0] - 1e-3));
    assert!(geometry.iter().all(|&i| with_so[i][0] <= without[i][0] + 1e-4));
    let ao_again = render(&mut renderer, &scene, &camera, &AoParams { baked_ao: BakedAo::Off, multibounce: true, ..params }, View::Ao);
    assert_eq!(ao, ao_again);
}

/// The lit reference of `scene` (`measure::lit`) at `spp` rays a lobe, with the lit pixels.
fn lit_reference(renderer: &mut Renderer, scene: &Scene, camera: &Camera, env: &Environment, spp: u32) -> (Vec<bool>, Vec<glam::DVec3>, Vec<glam::DVec3>) {
    use ao_viewer::measure::lit;
    let params = scene.default_params();
    let gpu = GpuScene::new(renderer, scene);
    let targets = FrameTargets::new(&renderer.ctx.device, SIZE, SIZE, params.guard_band_px);
    let shot = lit::Shot { scene: &gpu, camera, targets: &targets };
    let env_view = lit::render_rgb(renderer, shot, &params, View::Env).unwrap();
    let (samples, pixels) = lit::lit_pixels(renderer, &targets, camera, &gpu).unwrap();
    let tracer = ao_viewer::measure::truth::tracer(scene);
    let reference = lit::trace_lit(&tracer, &samples, &pixels, env, params.radius, spp, 7);
    (reference.mask, reference.traced, env_view)
}

/// Where nothing occludes, the traced lit frame (GGX and cosine lobes sampled by Monte Carlo, the map read
/// texel by texel) is what the split sum and the harmonics give: in a white furnace within 0.02 on the
/// sphere's mean for a dielectric and a coloured metal (measured: white 0.9999 traced against 1.0003;
/// gold's blue 0.356 against 0.369, the shading's roughness-dependent Fresnel at grazing angles).
#[test]
fn the_lit_reference_of_an_open_surface_agrees_with_the_shading() {
    let Some(ctx) = ao_core::gpu::GpuContext::for_tests() else { return };
    let mut renderer = Renderer::new(ctx).unwrap();
    let furnace = Environment::uniform([1.0; 3]);
    renderer.set_environment(furnace.clone());
    let camera = sphere_camera();
    for material in [Material::pbr("white", [1.0; 4], 0.0, 0.5), Material::pbr("gold", [1.0, 0.78, 0.34, 1.0], 1.0, 0.35)] {
        let scene = one_mesh(sphere(1.0), material.clone());
        let (mask, traced, shaded) = lit_reference(&mut renderer, &scene, &camera, &furnace, 256);
        let lit: Vec<usize> = (0..mask.len()).filter(|&i| mask[i]).collect();
        assert!(lit.len() > (SIZE * SIZE / 4) as usize);
        let mean = |img: &[glam::DVec3]| lit.iter().fold(glam::DVec3::ZERO, |a, &i| a + img[i]) / lit.len() as f64;
        let (t, s) = (mean(&traced), mean(&shaded));
        println!("{}: traced {t:.4}, shaded {s:.4}", material.name);
        assert!((t - s).abs().max_element() < 0.02, "{}: traced {t}, shaded {s}", material.name);
    }
}

/// A box on a floor: the traced lit frame is darker than the open light where the box hides the sky
/// (at the contact), and the same far from it.
#[test]
fn the_lit_reference_darkens_where_geometry_hides_the_environment() {
    let Some(ctx) = ao_core::gpu::GpuContext::for_tests() else { return };
    let mut renderer = Renderer::new(ctx).unwrap();
    let env = Environment::procedural();
    let scene = baked_crease(1.0, 0.0);
    let camera = Camera { near: Some(0.5), far: Some(20.0), ..Camera::look_at([0.0, 1.6, 3.0], [0.0, 0.3, -0.5], 55.0) };
    let (mask, traced, shaded) = lit_reference(&mut renderer, &scene, &camera, &env, 64);
    let params = scene.default_params();
    let ao = render(&mut renderer, &scene, &camera, &params, View::Ao);
    let (creased, open): (Vec<usize>, Vec<usize>) = (0..mask.len()).filter(|&i| mask[i]).partition(|&i| ao[i][0] < 0.7);
    assert!(!creased.is_empty() && !open.is_empty());
    let ratio = |set: &[usize]| set.iter().map(|&i| traced[i].x / shaded[i].x.max(1e-6)).sum::<f64>() / set.len() as f64;
    let (in_crease, in_open) = (ratio(&creased), ratio(&open));
    println!("traced / unoccluded shading: {in_crease:.3} in the crease, {in_open:.3} in the open");
    assert!(in_crease < in_open - 0.1, "{in_crease} {in_open}");
    assert!(in_open > 0.85, "{in_open}");
}

/// A lit view after an AO view of the same frame draws the G-buffer again for the targets only the
/// shading reads (here the emission), keeps the estimate and the filter made from the same depth and
/// normals, and shades exactly what a frame made from scratch shades.
#[test]
fn a_lit_view_after_an_ao_view_keeps_the_ao_and_matches_a_fresh_frame() {
    use ao_core::gpu::Pass;
    let Some(ctx) = ao_core::gpu::GpuContext::for_tests() else { return };
    let mut renderer = Renderer::new(ctx).unwrap();
    let mut scene = support::corner(2, 1.0);
    scene.materials[0].emissive = [0.3, 0.1, 0.0];
    let camera = Camera::look_at([1.2, 0.9, 1.4], [0.0, 0.2, 0.0], 60.0);
    let params = scene.default_params();
    let gpu = GpuScene::new(&renderer, &scene);
    let targets = FrameTargets::new(&renderer.ctx.device, SIZE, SIZE, params.guard_band_px);
    renderer.reuse = true;
    let frame = |renderer: &mut Renderer, view: View| renderer.render(&gpu, &camera, &params, &ViewSpec::single(view), &targets, Present::Linear).unwrap();
    frame(&mut renderer, View::Ao);
    let times = frame(&mut renderer, View::Lit);
    let kept = |pass: Pass| times.iter().find(|t| t.pass == pass).map(|t| t.kept);
    assert_eq!(kept(Pass::GBuffer), Some(false), "the emission was not drawn for the lit view: {times:?}");
    assert_eq!(kept(Pass::AoEstimate), Some(true), "the estimate ran again for the same depth and normals: {times:?}");
    assert_eq!(kept(Pass::AoFilter), Some(true), "the filter ran again: {times:?}");
    let after_ao = ao_viewer::gpu::readback::read_linear(&renderer, &targets, View::Lit).unwrap();
    renderer.reuse = false;
    let fresh = render(&mut renderer, &scene, &camera, &params, View::Lit);
    let after: Vec<[f32; 3]> = after_ao.data.chunks_exact(after_ao.channels).map(|c| [c[0], c[1], c[2]]).collect();
    assert!(after.iter().any(|c| c[0] > c[2] + 0.1), "the emission is not in the lit frame");
    assert!(after == fresh, "the lit frame over a kept AO differs from a fresh one");
}
