//! See-through (BLEND) surfaces on the GPU: drawn over the lit views, farthest first, hidden behind opaque
//! surfaces in front of them, never occluded and never occluding in the AO. Each expected pixel comes from
//! renders of the same surfaces drawn opaque: a stack of glass panes of alpha a_i over a background B must
//! read a_n Q_n + (1 - a_n)(... + (1 - a_1) B), Porter and Duff's over, with Q_i a pane's own radiance.

// The helper outside the #[test] function unwraps too (clippy.toml allows it inside them): a panic is the report.
#![allow(clippy::unwrap_used)]

use ao_viewer::gpu::render::{FrameTargets, GpuScene, Present, Renderer, View, ViewSpec};
use ao_viewer::model::camera::Camera;
use ao_viewer::model::scene::{Instance, Material, Mesh, Scene};

const SIZE: u32 = 64;
const FOV_DEG: f32 = 50.0;
const EYE_Z: f32 = 3.0;
/// The panes' alphas: the far one (red, material 2) and the near one (blue, material 1, which a draw
/// order by material would draw first).
const FAR_ALPHA: f32 = 0.5;
const NEAR_ALPHA: f32 = 0.4;

/// A quad facing +z at depth `z`, spanning x0..x1 and y0..y1.
fn quad(name: &str, [x0, x1, y0, y1]: [f32; 4], z: f32, material: usize) -> Mesh {
    Mesh {
        name: name.into(),
        positions: vec![[x0, y0, z], [x1, y0, z], [x1, y1, z], [x0, y1, z]],
        normals: vec![[0.0, 0.0, 1.0]; 4],
        indices: vec![0, 1, 2, 0, 2, 3],
        material,
        ..Default::default()
    }
}

/// Which of the two panes are drawn, and how.
#[derive(Clone, Copy, PartialEq)]
enum Pane {
    Absent,
    Solid,
    Glass,
}

/// A grey background wall, a small opaque grey card in front of part of the far pane, a floor under
/// everything (so the AO has creases), and the two panes as asked.
fn scene(far: Pane, near: Pane) -> Scene {
    let grey = Material::plain("grey", [0.6, 0.6, 0.6, 1.0]);
    let pane = |name: &str, color: [f32; 3], alpha: f32, glass: bool| Material {
        blend: glass,
        ..Material::plain(name, if glass { [color[0], color[1], color[2], alpha] } else { [color[0], color[1], color[2], 1.0] })
    };
    let materials = vec![grey, pane("near", [0.1, 0.2, 0.9], NEAR_ALPHA, near == Pane::Glass), pane("far", [0.9, 0.1, 0.1], FAR_ALPHA, far == Pane::Glass)];
    let floor = Mesh {
        name: "floor".into(),
        positions: vec![[-3.0, -1.0, 2.0], [3.0, -1.0, 2.0], [3.0, -1.0, -1.0], [-3.0, -1.0, -1.0]],
        normals: vec![[0.0, 1.0, 0.0]; 4],
        indices: vec![0, 1, 2, 0, 2, 3],
        material: 0,
        ..Default::default()
    };
    let meshes = vec![
        quad("wall", [-3.0, 3.0, -1.0, 2.0], 0.0, 0),
        quad("card", [-1.0, -0.4, 0.0, 0.5], 1.5, 0),
        floor,
        quad("far pane", [-1.0, 0.3, -0.5, 0.5], 0.5, 2),
        quad("near pane", [-0.3, 1.0, -0.5, 0.5], 1.0, 1),
    ];
    let at = |mesh| Instance { mesh, world_from_local: glam::Mat4::IDENTITY };
    let mut scene = Scene { name: "panes".into(), meshes, instances: (0..3).map(at).collect(), materials, ..Default::default() };
    for (mesh, pane) in [(3, far), (4, near)] {
        match pane {
            Pane::Absent => {}
            Pane::Solid => scene.instances.push(at(mesh)),
            Pane::Glass => scene.blended.push(at(mesh)),
        }
    }
    scene
}

/// The linear image of `view` (RGB per pixel), with the same AO parameters for every scene (the bounds,
/// and so the scene's defaults, change with the panes).
fn render(renderer: &mut Renderer, scene: &Scene, view: View) -> Vec<[f32; 3]> {
    let camera = Camera { near: Some(0.5), far: Some(20.0), ..Camera::look_at([0.0, 0.0, EYE_Z], [0.0, 0.0, 0.0], FOV_DEG) };
    let params = self::scene(Pane::Absent, Pane::Absent).default_params();
    let gpu = GpuScene::new(renderer, scene);
    let targets = FrameTargets::new(&renderer.ctx.device, SIZE, SIZE, params.guard_band_px);
    renderer.render(&gpu, &camera, &params, &ViewSpec::single(view), &targets, Present::Linear).unwrap();
    let image = ao_viewer::gpu::readback::read_linear(renderer, &targets, view).unwrap();
    image.data.chunks_exact(image.channels).map(|c| [c[0], c[1 % c.len()], c[2 % c.len()]]).collect()
}

/// The pixel a point at (x, y) on the plane z shows.
fn pixel(x: f32, y: f32, z: f32) -> usize {
    let t = (0.5 * FOV_DEG).to_radians().tan();
    let (sx, sy) = (x / (EYE_Z - z) / t, y / (EYE_Z - z) / t);
    let (px, py) = ((0.5 + 0.5 * sx) * SIZE as f32, (0.5 - 0.5 * sy) * SIZE as f32);
    py as usize * SIZE as usize + px as usize
}

fn close(got: [f32; 3], want: [f32; 3], what: &str) {
    for c in 0..3 {
        let tolerance = 1e-3 + 3e-3 * want[c].abs();
        assert!((got[c] - want[c]).abs() <= tolerance, "{what}: channel {c} reads {}, expected {} (all: {got:?} against {want:?})", got[c], want[c]);
    }
}

fn over(alpha: f32, front: [f32; 3], behind: [f32; 3]) -> [f32; 3] {
    std::array::from_fn(|c| alpha * front[c] + (1.0 - alpha) * behind[c])
}

#[test]
fn see_through_panes_blend_over_the_lit_views_in_depth_order_and_leave_the_ao_alone() {
    let Some(ctx) = ao_core::gpu::GpuContext::for_tests() else { return };
    let mut renderer = Renderer::new(ctx).unwrap();
    let far_only = pixel(-0.7, -0.2, 0.5);
    let both = pixel(0.0, -0.1, 1.0);
    let behind_card = pixel(-0.5, 0.15, 1.5);
    let wall_only = pixel(1.2, -0.75, 0.0);
    let glass = scene(Pane::Glass, Pane::Glass);
    assert_eq!((glass.triangle_count(), glass.blended_triangle_count()), (6, 4));

    // Environment only: nothing is occluded, so each pane's radiance is the one it has drawn solid.
    let env = |r: &mut Renderer, far, near| render(r, &scene(far, near), View::Env);
    let background = env(&mut renderer, Pane::Absent, Pane::Absent);
    let far_solid = env(&mut renderer, Pane::Solid, Pane::Absent);
    let near_solid = env(&mut renderer, Pane::Absent, Pane::Solid);
    let seen = env(&mut renderer, Pane::Glass, Pane::Glass);
    close(seen[far_only], over(FAR_ALPHA, far_solid[far_only], background[far_only]), "env, the far pane over the wall");
    let stacked = over(NEAR_ALPHA, near_solid[both], over(FAR_ALPHA, far_solid[both], background[both]));
    close(seen[both], stacked, "env, the near pane over the far one over the wall");
    // Drawn nearest first, the far pane would have covered the near one: that reads differently.
    let wrong_order = over(FAR_ALPHA, far_solid[both], over(NEAR_ALPHA, near_solid[both], background[both]));
    assert!((0..3).any(|c| (wrong_order[c] - stacked[c]).abs() > 0.02), "the test cannot tell the two orders apart");
    assert_eq!(seen[behind_card], background[behind_card], "the card in front of the far pane hides it");
    assert_eq!(seen[wall_only], background[wall_only], "a pixel no pane covers changed");

    // Lit: the panes are not occluded, the wall behind them keeps its AO.
    let lit_background = render(&mut renderer, &scene(Pane::Absent, Pane::Absent), View::Lit);
    let lit = render(&mut renderer, &glass, View::Lit);
    close(lit[far_only], over(FAR_ALPHA, far_solid[far_only], lit_background[far_only]), "lit, the far pane over the wall");
    assert_eq!(lit[wall_only], lit_background[wall_only], "lit: a pixel no pane covers changed");

    // The AO, the normals and the depth are the opaque scene's alone.
    for view in [View::Ao, View::Normals, View::Depth] {
        assert_eq!(render(&mut renderer, &glass, view), render(&mut renderer, &scene(Pane::Absent, Pane::Absent), view), "{view:?} sees the panes");
    }
}

/// One two-sided see-through mesh of two quads, the near one (blue vertices, facing the camera) first in
/// its indices and the far one (red, facing away: the camera sees its back) second, over the grey wall;
/// `solid` draws only quad `Some(k)` of it, opaque.
fn shell(solid: Option<usize>) -> Scene {
    let corners = |z: f32, toward_camera: bool| {
        let c = [[-0.8, -0.5, z], [0.8, -0.5, z], [0.8, 0.5, z], [-0.8, 0.5, z]];
        if toward_camera {
            c
        } else {
            [c[1], c[0], c[3], c[2]]
        }
    };
    let quads = [(corners(1.0, true), [0.1, 0.2, 0.9, 1.0]), (corners(0.5, false), [0.9, 0.1, 0.1, 1.0])];
    let mut mesh = Mesh { name: "shell".into(), material: 1, ..Default::default() };
    for (k, (c, color)) in quads.iter().enumerate() {
        if solid.is_some_and(|s| s != k) {
            continue;
        }
        let base = mesh.positions.len() as u32;
        mesh.positions.extend(c);
        mesh.normals.extend([[0.0, 0.0, if k == 0 { 1.0 } else { -1.0 }]; 4]);
        mesh.colors.extend([*color; 4]);
        mesh.indices.extend([0, 1, 2, 0, 2, 3].map(|i| base + i));
    }
    let glass =
        Material { blend: solid.is_none(), double_sided: true, ..Material::plain("shell", [1.0, 1.0, 1.0, if solid.is_none() { FAR_ALPHA } else { 1.0 }]) };
    let at = |mesh| Instance { mesh, world_from_local: glam::Mat4::IDENTITY };
    let mut scene = Scene {
        name: "shell".into(),
        meshes: vec![quad("wall", [-3.0, 3.0, -1.0, 2.0], 0.0, 0), mesh],
        materials: vec![Material::plain("grey", [0.6, 0.6, 0.6, 1.0]), glass],
        instances: vec![at(0)],
        ..Default::default()
    };
    if solid.is_some() {
        scene.instances.push(at(1));
    } else {
        scene.blended.push(at(1));
    }
    scene
}

#[test]
fn a_two_sided_see_through_mesh_draws_its_far_side_first() {
    let Some(ctx) = ao_core::gpu::GpuContext::for_tests() else { return };
    let mut renderer = Renderer::new(ctx).unwrap();
    let both = pixel(0.0, 0.0, 1.0);
    let mut wall = shell(Some(0));
    wall.instances.pop();
    let background = render(&mut renderer, &wall, View::Env);
    let (near, far) = (render(&mut renderer, &shell(Some(0)), View::Env), render(&mut renderer, &shell(Some(1)), View::Env));
    let seen = render(&mut renderer, &shell(None), View::Env);
    let right = over(FAR_ALPHA, near[both], over(FAR_ALPHA, far[both], background[both]));
    let wrong = over(FAR_ALPHA, far[both], over(FAR_ALPHA, near[both], background[both]));
    assert!((0..3).any(|c| (right[c] - wrong[c]).abs() > 0.02), "the test cannot tell the two orders apart");
    close(seen[both], right, "the shell's near side over its far side over the wall");
}
