// What the lit views' shading and the see-through layer (blend.wgsl) share: the shading block, the
// environment's irradiance from its order-2 spherical harmonics, and the metal/roughness shading with
// image-based light (docs/lit-frame.md): the split sum for the environment, GGX for the sun, and where the
// AO enters (diffuse ambient x AO, specular ambient x specular occlusion, the sun never). Composed in front of shade.wgsl and of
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

// The metal/roughness material at a surface (glTF 2.0, Appendix B).
struct Pbr {
    base_color: vec3<f32>,
    metallic: f32,
    roughness: f32,              // perceptual; the GGX lobe's alpha is its square
    f0_dielectric: f32,          // a dielectric's reflectance at normal incidence (0.04 at an IOR of 1.5)
}

// The environment's light a surface reflects, split where AO enters it: the diffuse part (with the
// energy multiple scattering returns) and the specular part.
struct Ambient {
    diffuse: vec3<f32>,
    specular: vec3<f32>,
}

const PI: f32 = 3.1415927;
// Perceptual roughness below this makes the sun's GGX lobe a spike (most engines clamp near it).
const MIN_ROUGHNESS: f32 = 0.045;

fn pow5(x: f32) -> f32 {
    let x2 = x * x;
    return x2 * x2 * x;
}

// acos and atan2 within 1e-4 radians (a sixtieth of a texel of a 1024-wide map) at a fraction of the
// exact functions' cost: acos by Abramowitz and Stegun 4.4.45, atan on [0, 1] by a minimax polynomial
// with the octants folded onto it.
fn acos_fast(x: f32) -> f32 {
    let a = abs(x);
    let r = sqrt(max(1.0 - a, 0.0)) * (1.5707288 + a * (-0.2121144 + a * (0.0742610 - 0.0187293 * a)));
    return select(r, 3.1415927 - r, x < 0.0);
}

fn atan2_fast(y: f32, x: f32) -> f32 {
    let ax = abs(x);
    let ay = abs(y);
    let t = min(ax, ay) / max(max(ax, ay), 1.0e-30);
    let t2 = t * t;
    var r = t * (0.99997726 + t2 * (-0.33262347 + t2 * (0.19354346 + t2 * (-0.11643287 + t2 * (0.05265332 - 0.01172120 * t2)))));
    r = select(r, 1.5707963 - r, ay > ax);
    r = select(r, 3.1415927 - r, x < 0.0);
    return select(r, -r, y < 0.0);
}

// `equirect_uv` with the fast functions: for the prefiltered levels, where an error far below a texel is
// not seen (the sky, shown texel for texel, keeps the exact one).
fn equirect_uv_fast(d: vec3<f32>) -> vec2<f32> {
    return vec2<f32>(atan2_fast(d.x, -d.z) / 6.2831853 + 0.5, acos_fast(clamp(d.y, -1.0, 1.0)) / 3.1415927);
}

fn f0_of(m: Pbr) -> vec3<f32> {
    return mix(vec3<f32>(m.f0_dielectric), m.base_color, m.metallic);
}

// Equirectangular map coordinates of world direction `d` (model/environment.rs's mapping).
fn equirect_uv(d: vec3<f32>) -> vec2<f32> {
    return vec2<f32>(atan2(d.x, -d.z) / 6.2831853 + 0.5, acos(clamp(d.y, -1.0, 1.0)) / 3.1415927);
}

// The split sum (Karis 2013) with the multiple-scattering term of Fdez-Aguera 2019: `table` is the BRDF
// table's (A, B) at (n.v, roughness), `irradiance` the environment's E(n), `prefiltered` its radiance
// through the GGX lobe around the reflection direction. In a white furnace a white dielectric returns
// exactly 1 (what the diffuse part loses the specular part gains).
fn ambient_light(m: Pbr, n_dot_v: f32, irradiance: vec3<f32>, prefiltered: vec3<f32>, table: vec2<f32>) -> Ambient {
    let f0 = f0_of(m);
    // Schlick's Fresnel averaged over the lobe, its grazing value lowered with roughness.
    let k_s = f0 + (max(vec3<f32>(1.0 - m.roughness), f0) - f0) * pow5(1.0 - n_dot_v);
    let fss_ess = k_s * table.x + table.y;
    let e_ms = 1.0 - (table.x + table.y);
    let f_avg = f0 + (1.0 - f0) / 21.0;
    let fms_ems = e_ms * fss_ess * f_avg / (1.0 - f_avg * e_ms);
    let k_d = m.base_color * (1.0 - m.metallic) * (1.0 - fss_ess - fms_ems);
    return Ambient((fms_ems + k_d) * irradiance / PI, fss_ess * prefiltered);
}

// `ambient_light` with its two reads: the BRDF table `brdf` at (n.v, roughness) and the prefiltered
// environment `env` (its levels are roughnesses, blended between the two nearest) in the reflection of the
// unit vector `v` towards the camera about the unit normal `n` (world space; `n_dot_v` clamped by the caller).
// The shading pass and the see-through layer bind the two textures in their own groups.
fn environment_light(
    m: Pbr,
    n: vec3<f32>,
    v: vec3<f32>,
    n_dot_v: f32,
    irradiance: vec3<f32>,
    env: texture_2d<f32>,
    env_sampler: sampler,
    brdf: texture_2d<f32>,
    brdf_sampler: sampler,
) -> Ambient {
    let table = textureSampleLevel(brdf, brdf_sampler, vec2<f32>(n_dot_v, m.roughness), 0.0).rg;
    let lod = m.roughness * f32(textureNumLevels(env) - 1u);
    let reflected = textureSampleLevel(env, env_sampler, equirect_uv_fast(reflect(-v, n)), lod).rgb;
    return ambient_light(m, n_dot_v, irradiance, reflected, table);
}

// The sun's light reflected towards `v` (world-space unit vectors; `sun_direction` towards the light, w > 0
// when it is on): Lambert for the diffuse part weighted by 1 - F, GGX with Smith's height-correlated
// visibility and Schlick's Fresnel for the specular part. Never occluded by AO.
fn sun_light(m: Pbr, n: vec3<f32>, v: vec3<f32>, sun_direction: vec4<f32>, sun_color: vec3<f32>) -> vec3<f32> {
    let n_dot_l = dot(n, sun_direction.xyz);
    if sun_direction.w <= 0.0 || n_dot_l <= 0.0 {
        return vec3<f32>(0.0);
    }
    let h = normalize(sun_direction.xyz + v);
    let n_dot_v = max(dot(n, v), 1.0e-4);
    let n_dot_h = max(dot(n, h), 0.0);
    let v_dot_h = max(dot(v, h), 0.0);
    let p = max(m.roughness, MIN_ROUGHNESS);
    let a2 = p * p * p * p;
    let d_denominator = n_dot_h * n_dot_h * (a2 - 1.0) + 1.0;
    let d = a2 / (PI * d_denominator * d_denominator);
    let vis = 0.5 / (n_dot_l * sqrt(n_dot_v * n_dot_v * (1.0 - a2) + a2) + n_dot_v * sqrt(n_dot_l * n_dot_l * (1.0 - a2) + a2));
    let f = f0_of(m) + (1.0 - f0_of(m)) * pow5(1.0 - v_dot_h);
    let diffuse = (1.0 - f) * m.base_color * (1.0 - m.metallic) / PI;
    return (diffuse + f * d * vis) * n_dot_l * sun_color;
}

// Multi-bounce AO (Jimenez, Wu, Pesce and Jarabo 2016): the visibility `ao` raised by the light an
// albedo `albedo` bounces back into the occluded region, per channel (their cubic fit).
fn multibounce(ao: f32, albedo: vec3<f32>) -> vec3<f32> {
    let a = 2.0404 * albedo - 0.3324;
    let b = -4.7951 * albedo + 0.6417;
    let c = 2.7552 * albedo + 0.6903;
    return max(vec3<f32>(ao), ((ao * a + b) * ao + c) * ao);
}

// Specular occlusion from AO (Lagarde and de Rousiers 2014, section 4.10.2): the share of the specular
// lobe the AO lets through, by n.v and the lobe's alpha = roughness^2.
fn specular_occlusion(n_dot_v: f32, ao: f32, roughness: f32) -> f32 {
    return clamp(pow(n_dot_v + ao, exp2(-16.0 * roughness * roughness - 1.0)) - 1.0 + ao, 0.0, 1.0);
}

// How the baked occlusion meets the screen-space AO (`baked_ao`): 0 off, 1 their product, 2 the smaller.
fn combined_ao(ssao: f32, baked: f32, rule: u32) -> f32 {
    switch rule {
        case 1u: { return ssao * baked; }
        case 2u: { return min(ssao, baked); }
        default: { return ssao; }
    }
}

// The radiance a surface sends towards `v` under the environment and the sun: the ambient parts occluded
// by `ao_diffuse` (per channel, multi-bounce applied by the caller) and `ao_specular`, plus the sun.
fn shade_surface(ambient: Ambient, ao_diffuse: vec3<f32>, ao_specular: f32, sun: vec3<f32>) -> vec3<f32> {
    return ambient.diffuse * ao_diffuse + ambient.specular * ao_specular + sun;
}
