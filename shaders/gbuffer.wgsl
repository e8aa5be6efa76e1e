// G-buffer pass: linear view-space depth, view-space normal and linear base colour for every pixel of the
// guard-banded image. Depth is the positive distance along -z (the AO passes' convention); pixels no
// triangle covers keep the clear value 0, "no geometry". Back faces get their normal flipped so that
// single-sided walls seen from inside still face the camera. Alpha-masked materials are cut out here. The
// base colour is the material's factor times the vertex colour times its texture. Scenes with emissive
// materials draw with the `_emissive` entry points, which also write the emitted radiance (the material's
// emissive factor times its emissive texture) to a fourth target.

struct Camera {
    clip_from_world: mat4x4<f32>,
    view_from_world: mat4x4<f32>,
}

struct Material {
    base_color: vec4<f32>,
    emissive: vec4<f32>,         // rgb: linear radiance (factor x strength); 0 where nothing is emitted
    alpha_cutoff: f32,           // < 0: opaque
    unlit: u32,                  // 1: KHR_materials_unlit (albedo alpha 0 tells the shading)
    _pad1: u32,
    _pad2: u32,
}

@group(0) @binding(0) var<uniform> camera: Camera;
@group(1) @binding(0) var<storage, read> material: Material;
@group(1) @binding(1) var base_color_tex: texture_2d<f32>;
@group(1) @binding(2) var base_color_sampler: sampler;
@group(1) @binding(3) var emissive_tex: texture_2d<f32>;
@group(1) @binding(4) var emissive_sampler: sampler;

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
    @location(3) color: vec4<f32>,
    @location(4) emissive_uv: vec2<f32>,
}

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) view_position: vec3<f32>,
    @location(1) view_normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
    @location(3) color: vec4<f32>,
    @location(4) emissive_uv: vec2<f32>,
}

@vertex
fn vs_main(v: VertexIn) -> VertexOut {
    var out: VertexOut;
    out.clip = camera.clip_from_world * vec4<f32>(v.position, 1.0);
    out.view_position = (camera.view_from_world * vec4<f32>(v.position, 1.0)).xyz;
    out.view_normal = (camera.view_from_world * vec4<f32>(v.normal, 0.0)).xyz;
    out.uv = v.uv;
    out.color = v.color;
    out.emissive_uv = v.emissive_uv;
    return out;
}

struct GBufferOut {
    @location(0) depth: vec4<f32>,
    @location(1) normal: vec4<f32>,
    @location(2) albedo: vec4<f32>,
}

fn write_gbuffer(in: VertexOut, front: bool, color: vec4<f32>) -> GBufferOut {
    var out: GBufferOut;
    out.depth = vec4<f32>(-in.view_position.z, 0.0, 0.0, 0.0);
    let len_sq = dot(in.view_normal, in.view_normal);
    var n = vec3<f32>(0.0);
    if len_sq > 1.0e-20 {
        n = in.view_normal * inverseSqrt(len_sq);
    }
    if !front {
        n = -n;
    }
    out.normal = vec4<f32>(n, 0.0);
    out.albedo = vec4<f32>(color.rgb, select(1.0, 0.0, material.unlit != 0u));
    return out;
}

// Opaque materials: no discard, so the depth test can run before the shader.
@fragment
fn fs_opaque(in: VertexOut, @builtin(front_facing) front: bool) -> GBufferOut {
    let color = material.base_color * in.color * textureSample(base_color_tex, base_color_sampler, in.uv);
    return write_gbuffer(in, front, color);
}

// Alpha-masked materials, drawn after the opaque ones.
@fragment
fn fs_masked(in: VertexOut, @builtin(front_facing) front: bool) -> GBufferOut {
    let color = material.base_color * in.color * textureSample(base_color_tex, base_color_sampler, in.uv);
    if color.a < material.alpha_cutoff {
        discard;
    }
    return write_gbuffer(in, front, color);
}

struct GBufferEmissiveOut {
    @location(0) depth: vec4<f32>,
    @location(1) normal: vec4<f32>,
    @location(2) albedo: vec4<f32>,
    @location(3) emission: vec4<f32>,
}

// Sampled before any discard, in uniform control flow.
fn emitted(in: VertexOut) -> vec4<f32> {
    return vec4<f32>(material.emissive.rgb * textureSample(emissive_tex, emissive_sampler, in.emissive_uv).rgb, 0.0);
}

@fragment
fn fs_opaque_emissive(in: VertexOut, @builtin(front_facing) front: bool) -> GBufferEmissiveOut {
    let color = material.base_color * in.color * textureSample(base_color_tex, base_color_sampler, in.uv);
    let e = emitted(in);
    let g = write_gbuffer(in, front, color);
    return GBufferEmissiveOut(g.depth, g.normal, g.albedo, e);
}

@fragment
fn fs_masked_emissive(in: VertexOut, @builtin(front_facing) front: bool) -> GBufferEmissiveOut {
    let color = material.base_color * in.color * textureSample(base_color_tex, base_color_sampler, in.uv);
    let e = emitted(in);
    if color.a < material.alpha_cutoff {
        discard;
    }
    let g = write_gbuffer(in, front, color);
    return GBufferEmissiveOut(g.depth, g.normal, g.albedo, e);
}
