//! The viewer's uniforms against naga's layout of the WGSL structs they mirror.

// Helpers outside #[test] functions unwrap too (clippy.toml allows it inside them): a panic is the report.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use ao_viewer::gpu::render::{CameraUniform, MaterialUniform, ShadeUniform, GBUFFER_WGSL, SHADE_WGSL};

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
    let (members, size) = struct_layout(&ao_core::gpu::shaders::compose(SHADE_WGSL), "Shade");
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
}

#[test]
fn material_uniform_matches() {
    let (members, size) = struct_layout(GBUFFER_WGSL, "Material");
    assert_eq!(size as usize, std::mem::size_of::<MaterialUniform>());
    assert_eq!(members[0], ("base_color".into(), std::mem::offset_of!(MaterialUniform, base_color) as u32));
    assert_eq!(members[1], ("alpha_cutoff".into(), std::mem::offset_of!(MaterialUniform, alpha_cutoff) as u32));
}
