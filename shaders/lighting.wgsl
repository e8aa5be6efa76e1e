// What the lit views' shading and the see-through layer (blend.wgsl) share: the shading block and the
// environment's irradiance from its order-2 spherical harmonics. Composed in front of shade.wgsl and of
// blend.wgsl (`SHADE_WGSL`, `BLEND_WGSL` in crates/viewer/src/gpu/pipelines.rs).

struct Shade {
    world_from_view: mat4x4<f32>,
    sh: array<vec4<f32>, 9>,
    sun_direction: vec4<f32>,    // xyz towards the light (world); w: 1 when the light is on
    sun_color: vec4<f32>,
    inv_focal_px: vec2<f32>,
    center_px: vec2<f32>,
    guard_band_px: u32,
    split_x: f32,                // pixels; the right view starts here (the views are LEFT_VIEW, RIGHT_VIEW)
    exposure: f32,
    depth_scale: f32,            // 1 / the depth shown as white
    orthographic: u32,           // 1: parallel camera rays
    half_raw: u32,               // 1: ao_raw_half_tex is the half-size raw estimate the filter ran on
    _pad2: u32,
    _pad3: u32,
}

// The irradiance at world-space unit normal `n` from the environment's nine coefficients (rgb each).
fn sh_irradiance(sh: array<vec4<f32>, 9>, n: vec3<f32>) -> vec3<f32> {
    let e = sh[0].xyz * 0.282095
        + sh[1].xyz * (0.488603 * n.y)
        + sh[2].xyz * (0.488603 * n.z)
        + sh[3].xyz * (0.488603 * n.x)
        + sh[4].xyz * (1.092548 * n.x * n.y)
        + sh[5].xyz * (1.092548 * n.y * n.z)
        + sh[6].xyz * (0.315392 * (3.0 * n.z * n.z - 1.0))
        + sh[7].xyz * (1.092548 * n.x * n.z)
        + sh[8].xyz * (0.546274 * (n.x * n.x - n.y * n.y));
    return max(e, vec3<f32>(0.0));
}

// A surface's radiance under the environment (times `ao`, the share of it that reaches the surface) and
// the sun: Lambertian, albedo `albedo`, world-space unit normal `n`, the sun as `sun_direction` (w > 0: on)
// and `sun_color`.
fn lambert(albedo: vec3<f32>, irradiance: vec3<f32>, ao: f32, n: vec3<f32>, sun_direction: vec4<f32>, sun_color: vec3<f32>) -> vec3<f32> {
    var radiance = albedo * irradiance * (ao / 3.1415927);
    if sun_direction.w > 0.0 {
        radiance += albedo * (max(dot(n, sun_direction.xyz), 0.0) / 3.1415927) * sun_color;
    }
    return radiance;
}
