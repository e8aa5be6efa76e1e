//! Normal maps: the lit views shade with the normal-mapped normal, in the tangent frame the mesh's
//! texture coordinates give (MikkTSpace's where the file has no tangents), while the AO keeps the
//! geometric normal; and a glTF file's normal map, scale and tangents load as they must.

// Helpers outside #[test] functions unwrap too (clippy.toml allows it inside them): a panic is the report.
#![allow(clippy::unwrap_used)]

use ao_viewer::gpu::render::{Renderer, View};
use ao_viewer::model::scene::{Instance, Material, Mesh, Scene, TextureImage};

mod support;

const SIZE: u32 = 48;

/// A unit quad facing the camera (+z) with its image upright, as glTF lays textures out: u along +x, v
/// (which runs down the image) along -y; a one-texel normal map `texel` (or none), its tangents generated
/// as loading does.
fn quad(texel: Option<[u8; 3]>) -> Scene {
    let positions = vec![[-0.5, -0.5, 0.0], [0.5, -0.5, 0.0], [0.5, 0.5, 0.0], [-0.5, 0.5, 0.0]];
    let normals = vec![[0.0, 0.0, 1.0]; 4];
    let uvs = vec![[0.0, 1.0], [1.0, 1.0], [1.0, 0.0], [0.0, 0.0]];
    let indices = vec![0, 1, 2, 0, 2, 3];
    let tangents = if texel.is_some() { ao_viewer::model::tangents::generate(&positions, &normals, &uvs, &indices) } else { Vec::new() };
    let mesh = Mesh { name: "quad".into(), positions, normals, uvs, tangents, indices, ..Default::default() };
    let textures =
        texel.map(|[r, g, b]| TextureImage { name: "normal".into(), width: 1, height: 1, rgba8: vec![r, g, b, 255], linear: true }).into_iter().collect();
    let material = Material { normal_texture: texel.map(|_| 0), ..Material::plain("grey", [0.5, 0.5, 0.5, 1.0]) };
    Scene {
        name: "quad".into(),
        meshes: vec![mesh],
        instances: vec![Instance { mesh: 0, world_from_local: glam::Mat4::IDENTITY }],
        materials: vec![material],
        textures,
        ..Default::default()
    }
}

/// The centre pixel's first channel of `view` with the sun towards `sun` (world space).
fn centre(renderer: &mut Renderer, scene: &Scene, view: View, sun: [f32; 3]) -> f32 {
    renderer.lighting.sun_enabled = true;
    renderer.lighting.sun_direction = sun;
    let camera = ao_viewer::model::camera::Camera {
        near: Some(0.5),
        far: Some(10.0),
        ..ao_viewer::model::camera::Camera::look_at([0.0, 0.0, 2.0], [0.0, 0.0, 0.0], 40.0)
    };
    let image = support::render_linear(renderer, scene, &camera, view, SIZE);
    image.data[((SIZE / 2 * SIZE + SIZE / 2) * image.channels as u32) as usize]
}

#[test]
fn the_lit_views_shade_with_the_mapped_normal_and_the_ao_with_the_geometric_one() {
    let Some(ctx) = ao_core::gpu::GpuContext::for_tests() else { return };
    let mut renderer = Renderer::new(ctx).unwrap();
    assert!(quad(Some([128, 128, 255])).has_normal_maps() && !quad(None).has_normal_maps());
    // A map tilted 45 degrees towards +u (tangent-space (0.707, 0, 0.707), red), and a flat one.
    let (tilted, flat, none) = (quad(Some([218, 128, 218])), quad(Some([128, 128, 255])), quad(None));
    let (east, west) = ([1.0, 0.0, 0.3], [-1.0, 0.0, 0.3]);
    for view in [View::Lit, View::Env] {
        let plain = centre(&mut renderer, &none, view, east);
        let f = centre(&mut renderer, &flat, view, east);
        assert!((f - plain).abs() < 0.01 * plain, "{view:?}: a flat normal map shades {f}, no map {plain}");
    }
    // Facing +u, the surface turns towards a sun in the east and away from one in the west.
    let (lit_east, lit_west) = (centre(&mut renderer, &tilted, View::Lit, east), centre(&mut renderer, &tilted, View::Lit, west));
    let (flat_east, flat_west) = (centre(&mut renderer, &flat, View::Lit, east), centre(&mut renderer, &flat, View::Lit, west));
    assert!(lit_east > 1.2 * flat_east && lit_west < 0.8 * flat_west, "tilted: east {lit_east} west {lit_west}; flat: east {flat_east} west {flat_west}");
    // A map tilted towards the image's up (+y, green: glTF's normal maps have +Y up) faces a sun above.
    let up_tilted = quad(Some([128, 218, 218]));
    let (north, south) = ([0.0, 1.0, 0.3], [0.0, -1.0, 0.3]);
    let (lit_north, lit_south) = (centre(&mut renderer, &up_tilted, View::Lit, north), centre(&mut renderer, &up_tilted, View::Lit, south));
    let (flat_north, flat_south) = (centre(&mut renderer, &flat, View::Lit, north), centre(&mut renderer, &flat, View::Lit, south));
    assert!(
        lit_north > 1.2 * flat_north && lit_south < 0.8 * flat_south,
        "tilted up: north {lit_north} south {lit_south}; flat: north {flat_north} south {flat_south}"
    );
    // The AO reads the geometric normal: the same with the map as without it.
    assert_eq!(centre(&mut renderer, &tilted, View::Ao, east), centre(&mut renderer, &none, View::Ao, east));
    assert_eq!(centre(&mut renderer, &tilted, View::Normals, east), centre(&mut renderer, &none, View::Normals, east));
}

/// A scene with both optional G-buffer targets (an emissive material and a normal-mapped one) renders
/// every view, and the lit one carries both.
#[test]
fn emission_and_normal_maps_together() {
    let Some(ctx) = ao_core::gpu::GpuContext::for_tests() else { return };
    let mut renderer = Renderer::new(ctx).unwrap();
    let mut both = quad(Some([218, 128, 218]));
    both.materials[0].emissive = [0.25, 0.0, 0.0];
    assert!(both.has_emission() && both.has_normal_maps());
    let mut mapped = quad(Some([218, 128, 218]));
    mapped.materials[0].emissive = [0.0; 3];
    let east = [1.0, 0.0, 0.3];
    let (with, without) = (centre(&mut renderer, &both, View::Lit, east), centre(&mut renderer, &mapped, View::Lit, east));
    assert!((with - without - 0.25).abs() < 2e-3, "emission adds {} to the mapped quad, not 0.25", with - without);
    for view in [View::Ao, View::Normals, View::Depth, View::Env] {
        assert!(centre(&mut renderer, &both, view, east).is_finite());
    }
}

/// The quad of `quad(texel)` laid down as a floor (its image's up towards -z) in front of a wall at
/// z = -0.5 without a map.
fn floor_before_wall(texel: Option<[u8; 3]>) -> Scene {
    let mut scene = quad(texel);
    scene.instances[0].world_from_local = glam::Mat4::from_rotation_x(-std::f32::consts::FRAC_PI_2);
    scene.meshes.push(Mesh {
        name: "wall".into(),
        positions: vec![[-0.5, 0.0, -0.5], [0.5, 0.0, -0.5], [0.5, 0.6, -0.5], [-0.5, 0.6, -0.5]],
        normals: vec![[0.0, 0.0, 1.0]; 4],
        indices: vec![0, 1, 2, 0, 2, 3],
        material: 1,
        ..Default::default()
    });
    scene.materials.push(Material::plain("wall", [0.5, 0.5, 0.5, 1.0]));
    scene.instances.push(Instance { mesh: 1, world_from_local: glam::Mat4::IDENTITY });
    scene
}

/// The mean of `view`'s first channel over the image, and the image, with the AO reading the normal
/// maps or not.
fn mean_of(renderer: &mut Renderer, scene: &Scene, view: View, ao_normal_maps: bool) -> (f32, Vec<f32>) {
    renderer.ao_normal_maps = ao_normal_maps;
    let camera = ao_viewer::model::camera::Camera {
        near: Some(0.3),
        far: Some(10.0),
        ..ao_viewer::model::camera::Camera::look_at([0.0, 1.2, 1.4], [0.0, 0.0, -0.2], 40.0)
    };
    let image = support::render_linear(renderer, scene, &camera, view, SIZE);
    let first: Vec<f32> = image.data.iter().step_by(image.channels).copied().collect();
    (first.iter().sum::<f32>() / first.len() as f32, first)
}

#[test]
fn with_ao_normal_maps_the_ao_reads_the_mapped_normal_and_the_normals_view_keeps_the_geometric_one() {
    let Some(ctx) = ao_core::gpu::GpuContext::for_tests() else { return };
    let mut renderer = Renderer::new(ctx).unwrap();
    // The floor's map tilted 45 degrees towards the wall (the image's up); a flat map; none.
    let (tilted, flat, none) = (floor_before_wall(Some([128, 218, 218])), floor_before_wall(Some([128, 128, 255])), floor_before_wall(None));
    let (plain, plain_image) = mean_of(&mut renderer, &none, View::Ao, true);
    // Off, the map changes nothing in the AO.
    assert_eq!(mean_of(&mut renderer, &tilted, View::Ao, false).1, plain_image, "off, the AO read the map");
    // On, a flat map reads as the geometry does, and a tilted one turns the floor towards the wall and
    // into itself: darker.
    let (with_flat, _) = mean_of(&mut renderer, &flat, View::Ao, true);
    assert!((with_flat - plain).abs() < 1e-3, "a flat map moved the mean AO from {plain} to {with_flat}");
    let (with_tilt, _) = mean_of(&mut renderer, &tilted, View::Ao, true);
    assert!(with_tilt < plain - 0.02, "the tilted map left the mean AO at {with_tilt} (no map: {plain})");
    // The normals view (and so the references, which read the same target) keeps the geometric normal.
    assert_eq!(mean_of(&mut renderer, &tilted, View::Normals, true).1, mean_of(&mut renderer, &none, View::Normals, true).1);
    renderer.ao_normal_maps = false;
}

/// The accumulated AO of `scene` after each frame, counted in frames, the AO reading the normal maps or not
/// as `mapped` says frame by frame.
fn accumulated_frames(renderer: &mut Renderer, scene: &Scene, mapped: &[bool]) -> Vec<u32> {
    use ao_viewer::gpu::render::{FrameTargets, GpuScene, Present, ViewSpec};
    let gpu_scene = GpuScene::new(renderer, scene);
    let camera = ao_viewer::model::camera::Camera {
        near: Some(0.3),
        far: Some(10.0),
        ..ao_viewer::model::camera::Camera::look_at([0.0, 1.2, 1.4], [0.0, 0.0, -0.2], 40.0)
    };
    let params = ao_core::AoParams { temporal: ao_core::Temporal::Accumulate, temporal_frames: 8, ..scene.default_params() };
    let targets = FrameTargets::new(&renderer.ctx.device, SIZE, SIZE, params.guard_band_px);
    let frames = mapped
        .iter()
        .map(|&on| {
            renderer.ao_normal_maps = on;
            renderer.render(&gpu_scene, &camera, &params, &ViewSpec::single(View::Ao), &targets, Present::None).unwrap();
            renderer.accumulation.as_ref().unwrap().frames()
        })
        .collect();
    renderer.ao_normal_maps = false;
    frames
}

#[test]
fn switching_the_ao_to_the_normal_maps_starts_the_accumulated_history_again() {
    let Some(ctx) = ao_core::gpu::GpuContext::for_tests() else { return };
    let mut renderer = Renderer::new(ctx).unwrap();
    let switch = [false, false, false, true, true, false];
    // The tilted map changes the AO: each switch starts the history again.
    let tilted = accumulated_frames(&mut renderer, &floor_before_wall(Some([128, 218, 218])), &switch);
    assert_eq!(tilted, [1, 2, 3, 1, 2, 1], "the history on a normal-mapped floor");
    // Without a map the switch changes nothing the AO reads, and the history goes on.
    let plain = accumulated_frames(&mut renderer, &floor_before_wall(None), &switch);
    assert_eq!(plain, [1, 2, 3, 4, 5, 6], "the history on a floor without a map");
}
