// G-buffer pass: linear view-space depth, view-space normal and linear base colour for every pixel of the
// guard-banded image. Depth is the positive distance along -z (the AO passes' convention); pixels no
// triangle covers keep the clear value 0, "no geometry". Back faces get their normal flipped so that
// single-sided walls seen from inside still face the camera. Alpha-masked materials are cut out here. The
// base colour is the material's factor times the vertex colour times its texture; the material target
// holds, packed as four 8-bit values, metallic and perceptual roughness (factors times the texture's blue and green, glTF's
// metallicRoughnessTexture), the baked occlusion 1 + strength (o - 1) (glTF's occlusionTexture, red), and
// the square root of a dielectric's reflectance at normal incidence (0.2 for glTF's default 0.04).
// Two targets only scenes that need them get (`EMISSION`, `NORMAL_MAP`, set per pipeline; a pipeline
// without one has no target at its location and the output is dropped): the emitted radiance (the
// material's emissive factor times its emissive texture), and the normal-mapped normal the lit views
// shade with (zero for a material without a normal map). The normal target keeps the interpolated
// vertex normal, which the AO reads unless `AO_NORMAL`.

struct Camera {
    clip_from_world: mat4x4<f32>,
    view_from_world: mat4x4<f32>,
}

struct Material {
    base_color: vec4<f32>,
    emissive: vec4<f32>,         // rgb: linear radiance (factor x strength); 0 where nothing is emitted
    alpha_cutoff: f32,           // < 0: opaque
    unlit: u32,                  // 1: KHR_materials_unlit (albedo alpha 0 tells the shading)
    normal_scale: f32,           // glTF's normalTexture.scale
    normal_map: u32,             // 1: normal_tex is the material's tangent-space normal map
    metallic: f32,               // metallicFactor, times metal_rough_tex's blue
    roughness: f32,              // roughnessFactor (perceptual), times metal_rough_tex's green
    occlusion_strength: f32,     // occlusionTexture.strength; 0 without an occlusion map
    specular_f0: f32,            // a dielectric's reflectance at normal incidence
}

override EMISSION: bool = false;
override NORMAL_MAP: bool = false;
// The AO reads the shading-normal target (`Renderer::ao_normal_maps`): where no map applies it holds the
// vertex normal instead of zero.
override AO_NORMAL: bool = false;
// Some material has a metallic-roughness or an occlusion texture; without, the factors stand alone.
override MATERIAL_MAPS: bool = false;

@group(0) @binding(0) var<uniform> camera: Camera;
@group(1) @binding(0) var<storage, read> material: Material;
@group(1) @binding(1) var base_color_tex: texture_2d<f32>;
@group(1) @binding(2) var base_color_sampler: sampler;
@group(1) @binding(3) var emissive_tex: texture_2d<f32>;
@group(1) @binding(4) var emissive_sampler: sampler;
@group(1) @binding(5) var normal_tex: texture_2d<f32>;
@group(1) @binding(6) var normal_sampler: sampler;
@group(1) @binding(7) var metal_rough_tex: texture_2d<f32>;
@group(1) @binding(8) var metal_rough_sampler: sampler;
@group(1) @binding(9) var occlusion_tex: texture_2d<f32>;
@group(1) @binding(10) var occlusion_sampler: sampler;

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
    @location(3) color: vec4<f32>,
    @location(4) emissive_uv: vec2<f32>,
    @location(5) tangent: vec4<f32>,
}

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) view_position: vec3<f32>,
    @location(1) view_normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
    @location(3) color: vec4<f32>,
    @location(4) emissive_uv: vec2<f32>,
    // View-space tangent, and the bitangent's sign in w.
    @location(5) view_tangent: vec4<f32>,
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
    out.view_tangent = vec4<f32>((camera.view_from_world * vec4<f32>(v.tangent.xyz, 0.0)).xyz, v.tangent.w);
    return out;
}

struct GBufferOut {
    @location(0) depth: vec4<f32>,
    @location(1) normal: vec4<f32>,
    @location(2) albedo: vec4<f32>,
    @location(3) material: vec4<u32>,
    @location(4) emission: vec4<f32>,
    @location(5) shading_normal: vec4<f32>,
}

// What the material's textures give a fragment, sampled before any discard (in uniform control flow).
struct Surface {
    color: vec4<f32>,
    emitted: vec3<f32>,
    // The normal map's value in [-1, 1], x and y scaled; zero without a map.
    mapped: vec3<f32>,
    metallic: f32,
    roughness: f32,
    // The baked occlusion with its strength applied (1 without a map).
    occlusion: f32,
}

fn surface(in: VertexOut) -> Surface {
    var s: Surface;
    s.color = material.base_color * in.color * textureSample(base_color_tex, base_color_sampler, in.uv);
    s.emitted = vec3<f32>(0.0);
    if EMISSION {
        s.emitted = material.emissive.rgb * textureSample(emissive_tex, emissive_sampler, in.emissive_uv).rgb;
    }
    s.metallic = clamp(material.metallic, 0.0, 1.0);
    s.roughness = clamp(material.roughness, 0.0, 1.0);
    s.occlusion = 1.0;
    if MATERIAL_MAPS {
        let metal_rough = textureSample(metal_rough_tex, metal_rough_sampler, in.uv);
        s.metallic = clamp(material.metallic * metal_rough.b, 0.0, 1.0);
        s.roughness = clamp(material.roughness * metal_rough.g, 0.0, 1.0);
        s.occlusion = 1.0 + material.occlusion_strength * (textureSample(occlusion_tex, occlusion_sampler, in.uv).r - 1.0);
    }
    s.mapped = vec3<f32>(0.0);
    if NORMAL_MAP {
        let m = textureSample(normal_tex, normal_sampler, in.uv).xyz * 2.0 - 1.0;
        s.mapped = select(vec3<f32>(0.0), vec3<f32>(m.xy * material.normal_scale, m.z), material.normal_map != 0u);
    }
    return s;
}

fn write_gbuffer(in: VertexOut, front: bool, s: Surface) -> GBufferOut {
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
    out.albedo = vec4<f32>(s.color.rgb, select(1.0, 0.0, material.unlit != 0u));
    out.material = vec4<u32>(pack4x8unorm(vec4<f32>(s.metallic, s.roughness, s.occlusion, sqrt(material.specular_f0))), 0u, 0u, 0u);
    out.emission = vec4<f32>(s.emitted, 0.0);
    out.shading_normal = vec4<f32>(0.0);
    if NORMAL_MAP && dot(s.mapped, s.mapped) > 0.0 {
        // The tangent frame around the (already flipped) normal: the tangent made perpendicular to it,
        // the bitangent n x t times the tangent's sign; a back face flips the frame with its normal.
        var t = in.view_tangent.xyz - n * dot(n, in.view_tangent.xyz);
        if !front {
            t = -t;
        }
        let t_len_sq = dot(t, t);
        if t_len_sq > 1.0e-20 && len_sq > 1.0e-20 {
            t = t * inverseSqrt(t_len_sq);
            var b = cross(n, t) * select(-1.0, 1.0, in.view_tangent.w >= 0.0);
            if !front {
                b = -b;
            }
            let mapped = t * s.mapped.x + b * s.mapped.y + n * s.mapped.z;
            let m_len_sq = dot(mapped, mapped);
            if m_len_sq > 1.0e-20 {
                out.shading_normal = vec4<f32>(mapped * inverseSqrt(m_len_sq), 0.0);
            }
        }
    }
    if AO_NORMAL && !(dot(out.shading_normal.xyz, out.shading_normal.xyz) > 0.0) {
        out.shading_normal = out.normal;
    }
    return out;
}

// Opaque materials: no discard, so the depth test can run before the shader.
@fragment
fn fs_opaque(in: VertexOut, @builtin(front_facing) front: bool) -> GBufferOut {
    return write_gbuffer(in, front, surface(in));
}

// Alpha-masked materials, drawn after the opaque ones.
@fragment
fn fs_masked(in: VertexOut, @builtin(front_facing) front: bool) -> GBufferOut {
    let s = surface(in);
    if s.color.a < material.alpha_cutoff {
        discard;
    }
    return write_gbuffer(in, front, s);
}
