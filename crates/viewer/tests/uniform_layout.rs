//! The viewer's uniforms against naga's layout of the WGSL structs they mirror.

use ao_viewer::render::{CameraUniform, ShadeUniform, GBUFFER_WGSL, SHADE_WGSL};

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
    let (members, size) = struct_layout(SHADE_WGSL, "Shade");
    assert_eq!(size as usize, std::mem::size_of::<ShadeUniform>());
    let offset = |n: &str| members.iter().find(|(m, _)| m == n).map(|(_, o)| *o as usize).unwrap();
    assert_eq!(offset("world_from_view"), offset_of!(ShadeUniform, world_from_view));
    assert_eq!(offset("sky_zenith"), offset_of!(ShadeUniform, sky_zenith));
    assert_eq!(offset("sky_horizon"), offset_of!(ShadeUniform, sky_horizon));
    assert_eq!(offset("ground"), offset_of!(ShadeUniform, ground));
    assert_eq!(offset("inv_focal_px"), offset_of!(ShadeUniform, inv_focal_px));
    assert_eq!(offset("center_px"), offset_of!(ShadeUniform, center_px));
    assert_eq!(offset("guard_band_px"), offset_of!(ShadeUniform, guard_band_px));
    assert_eq!(offset("use_ao"), offset_of!(ShadeUniform, use_ao));
}
