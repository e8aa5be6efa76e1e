// Shading pass for the lit view: environment irradiance x albedo x AO. AO modulates the environment term
// only (McGuire et al. 2011: "Environment Only" against "Modulated by Alchemy AO"). The environment is a
// procedural sky: a zenith-to-horizon gradient above a darker ground, whose diffuse irradiance for a normal
// is the same gradient read at the normal's elevation. Pixels without geometry show the sky itself.

struct Shade {
    world_from_view: mat4x4<f32>,
    sky_zenith: vec4<f32>,
    sky_horizon: vec4<f32>,
    ground: vec4<f32>,
    inv_focal_px: vec2<f32>,
    center_px: vec2<f32>,
    guard_band_px: u32,
    use_ao: u32,
    _pad0: u32,
    _pad1: u32,
}

@group(0) @binding(0) var<uniform> shade: Shade;
@group(0) @binding(1) var depth_tex: texture_2d<f32>;
@group(0) @binding(2) var normal_tex: texture_2d<f32>;
@group(0) @binding(3) var albedo_tex: texture_2d<f32>;
@group(0) @binding(4) var ao_tex: texture_2d<f32>;

@vertex
fn vs_main(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    let uv = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u));
    return vec4<f32>(uv * 2.0 - 1.0, 0.0, 1.0);
}

fn environment(dir_world: vec3<f32>) -> vec3<f32> {
    let up = clamp(dir_world.y, -1.0, 1.0);
    if up >= 0.0 {
        return mix(shade.sky_horizon.rgb, shade.sky_zenith.rgb, sqrt(up));
    }
    return mix(shade.sky_horizon.rgb, shade.ground.rgb, sqrt(-up));
}

// Cosine-weighted irradiance of the gradient sky, approximated by the sky at the normal's elevation
// blended towards the hemisphere average: a normal facing up sees mostly sky, facing down mostly ground.
fn irradiance(n_world: vec3<f32>) -> vec3<f32> {
    let t = 0.5 + 0.5 * clamp(n_world.y, -1.0, 1.0);
    let sky = 0.5 * (shade.sky_zenith.rgb + shade.sky_horizon.rgb);
    let ground = 0.5 * (shade.ground.rgb + shade.sky_horizon.rgb);
    return mix(ground, sky, t);
}

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let p = vec2<i32>(frag.xy);
    let g = p + vec2<i32>(i32(shade.guard_band_px));
    let depth = textureLoad(depth_tex, g, 0).r;
    if !(depth > 0.0 && depth < 3.0e38) {
        let v = (vec2<f32>(g) + vec2<f32>(0.5) - shade.center_px) * shade.inv_focal_px;
        let dir_view = normalize(vec3<f32>(v.x, -v.y, -1.0));
        let dir_world = (shade.world_from_view * vec4<f32>(dir_view, 0.0)).xyz;
        return vec4<f32>(environment(dir_world), 1.0);
    }
    let n_view = textureLoad(normal_tex, g, 0).xyz;
    let n_world = (shade.world_from_view * vec4<f32>(n_view, 0.0)).xyz;
    let albedo = textureLoad(albedo_tex, g, 0).rgb;
    var ao = 1.0;
    if shade.use_ao != 0u {
        ao = textureLoad(ao_tex, p, 0).r;
    }
    return vec4<f32>(albedo * irradiance(n_world) * ao, 1.0);
}
