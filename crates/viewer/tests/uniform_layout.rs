//! What the viewer's Rust and WGSL must agree on, against naga's reading of the WGSL: the uniforms' layouts,
//! the vertex layout, and the view codes the shading pass is compiled with.

// Helpers outside #[test] functions unwrap too (clippy.toml allows it inside them): a panic is the report.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use ao_viewer::gpu::render::{shade_wgsl, CameraUniform, MaterialUniform, ShadeUniform, GBUFFER_WGSL, VERTEX_ATTRIBUTES};
use ao_viewer::model::scene::WorldVertex;
use ao_viewer::model::view::View;

fn struct_layout(source: &str, name: &str) -> (Vec<(String, u32)>, u32) {
    let module = naga::front::wgsl::parse_str(source).unwrap();
    let layout = module
        .types
        .iter()
        .find_map(|(_, t)| match (&t.name, &t.inner) {
            (Some(n), naga::TypeInner::Struct { members, span }) if n == name => {
                Some((members.iter().map(|m| (m.name.clone().unwrap_or_default(), m.offset)).collect(), *span))
            }
            _ => None,
        })
        .unwrap_or_else(|| panic!("no struct {name}"));
    layout
}

#[test]
fn camera_uniform_matches() {
    let (members, size) = struct_layout(GBUFFER_WGSL, "Camera");
    assert_eq!(size as usize, std::mem::size_of::<CameraUniform>());
    assert_eq!(members, vec![("clip_from_world".into(), 0), ("view_from_world".into(), 64)]);
}

#[test]
fn shade_uniform_matches() {
    use std::mem::offset_of;
    let (members, size) = struct_layout(&ao_core::gpu::shaders::compose(&shade_wgsl()), "Shade");
    assert_eq!(size as usize, std::mem::size_of::<ShadeUniform>());
    let offset = |n: &str| members.iter().find(|(m, _)| m == n).map(|(_, o)| *o as usize).unwrap();
    assert_eq!(offset("world_from_view"), offset_of!(ShadeUniform, world_from_view));
    assert_eq!(offset("sh"), offset_of!(ShadeUniform, sh));
    assert_eq!(offset("sun_direction"), offset_of!(ShadeUniform, sun_direction));
    assert_eq!(offset("sun_color"), offset_of!(ShadeUniform, sun_color));
    assert_eq!(offset("split_x"), offset_of!(ShadeUniform, split_x));
    assert_eq!(offset("exposure"), offset_of!(ShadeUniform, exposure));
    assert_eq!(offset("depth_scale"), offset_of!(ShadeUniform, depth_scale));
    assert_eq!(offset("inv_focal_px"), offset_of!(ShadeUniform, inv_focal_px));
    assert_eq!(offset("center_px"), offset_of!(ShadeUniform, center_px));
    assert_eq!(offset("guard_band_px"), offset_of!(ShadeUniform, guard_band_px));
    assert_eq!(offset("orthographic"), offset_of!(ShadeUniform, orthographic));
    assert_eq!(offset("half_raw"), offset_of!(ShadeUniform, half_raw));
}

#[test]
fn material_uniform_matches() {
    let (members, size) = struct_layout(GBUFFER_WGSL, "Material");
    assert_eq!(size as usize, std::mem::size_of::<MaterialUniform>());
    assert_eq!(members[0], ("base_color".into(), std::mem::offset_of!(MaterialUniform, base_color) as u32));
    assert_eq!(members[1], ("emissive".into(), std::mem::offset_of!(MaterialUniform, emissive) as u32));
    assert_eq!(members[2], ("alpha_cutoff".into(), std::mem::offset_of!(MaterialUniform, alpha_cutoff) as u32));
    assert_eq!(members[3], ("unlit".into(), std::mem::offset_of!(MaterialUniform, unlit) as u32));
    assert_eq!(members[4], ("normal_scale".into(), std::mem::offset_of!(MaterialUniform, normal_scale) as u32));
    assert_eq!(members[5], ("normal_map".into(), std::mem::offset_of!(MaterialUniform, normal_map) as u32));
}

#[test]
fn the_vertex_layout_matches_the_vertex_shader_and_the_struct() {
    use std::mem::offset_of;
    let module = naga::front::wgsl::parse_str(GBUFFER_WGSL).unwrap();
    let members = module
        .types
        .iter()
        .find_map(|(_, t)| match &t.inner {
            naga::TypeInner::Struct { members, .. } if t.name.as_deref() == Some("VertexIn") => Some(members.clone()),
            _ => None,
        })
        .expect("VertexIn in gbuffer.wgsl");
    let rust = [
        ("position", offset_of!(WorldVertex, position)),
        ("normal", offset_of!(WorldVertex, normal)),
        ("uv", offset_of!(WorldVertex, uv)),
        ("color", offset_of!(WorldVertex, color)),
        ("emissive_uv", offset_of!(WorldVertex, emissive_uv)),
        ("tangent", offset_of!(WorldVertex, tangent)),
    ];
    assert_eq!(members.len(), VERTEX_ATTRIBUTES.len());
    for (member, attribute) in members.iter().zip(VERTEX_ATTRIBUTES) {
        let name = member.name.clone().unwrap_or_default();
        let Some(naga::Binding::Location { location, .. }) = member.binding else { panic!("{name} has no location") };
        assert_eq!(location, attribute.shader_location, "{name}: location");
        let naga::TypeInner::Vector { size, scalar } = module.types[member.ty].inner else { panic!("{name} is not a vector") };
        let components = size as u64;
        assert_eq!(scalar, naga::Scalar::F32, "{name}");
        assert_eq!(attribute.format.size(), 4 * components, "{name}: {:?} for {components} f32", attribute.format);
        let offset = rust.iter().find(|(n, _)| *n == name).map(|(_, o)| *o as u64).unwrap_or_else(|| panic!("WorldVertex lacks {name}"));
        assert_eq!(attribute.offset, offset, "{name}: offset");
    }
}

/// The shading shader declares no view constant of its own (they come from the views' one declaration)
/// and has a case for every view: each view's constant is used in `shade.wgsl`, and the composed shader
/// parses and validates with them.
#[test]
fn every_view_has_its_case_in_the_shading_shader_and_no_second_declaration() {
    let own = include_str!("../../../shaders/shade.wgsl");
    assert!(!own.contains("const VIEW_"), "shade.wgsl declares a view constant of its own");
    for view in View::ALL {
        assert!(own.contains(view.shader_constant()), "{view:?}: shade.wgsl never uses {}", view.shader_constant());
    }
    let source = ao_core::gpu::shaders::compose(&shade_wgsl());
    let module = naga::front::wgsl::parse_str(&source).unwrap_or_else(|e| panic!("shade.wgsl: {}", e.emit_to_string(&source)));
    naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::default())
        .validate(&module)
        .unwrap_or_else(|e| panic!("shade.wgsl: {e:?}"));
    assert_eq!(module.constants.iter().filter(|(_, c)| c.name.as_deref().is_some_and(|n| n.starts_with("VIEW_"))).count(), View::ALL.len());
}
