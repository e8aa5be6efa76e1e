// Half-resolution AO (`half_resolution`): the G-buffer point-sampled to half size (each half pixel is the
// full pixel at twice its place in the AO image), the estimate and the filter run there, and the result is
// brought back to full size by an upsample that weighs each of the four nearest half texels by distance,
// depth and normal, so AO does not bleed across a silhouette. Mirrors `ao_core::cpu::half_gbuffer` and
// `ao_core::cpu::upsample`.

// Guard bands of the full and the half G-buffer, px (set per pipeline).
override FULL_GUARD: i32 = 0;
override HALF_GUARD: i32 = 0;

@group(0) @binding(0) var down_depth: texture_2d<f32>;
@group(0) @binding(1) var down_normal: texture_2d<f32>;
@group(0) @binding(2) var half_depth: texture_storage_2d<r32float, write>;
@group(0) @binding(3) var half_normal: texture_storage_2d<rgba16float, write>;

@compute @workgroup_size(8, 8, 1)
fn downsample(@builtin(global_invocation_id) id: vec3<u32>) {
    if any(id.xy >= textureDimensions(half_depth)) {
        return;
    }
    let h = vec2<i32>(id.xy);
    let size = vec2<i32>(textureDimensions(down_depth));
    let f = clamp(2 * (h - vec2<i32>(HALF_GUARD)) + vec2<i32>(FULL_GUARD), vec2<i32>(0), size - vec2<i32>(1));
    textureStore(half_depth, h, vec4<f32>(textureLoad(down_depth, f, 0).r, 0.0, 0.0, 0.0));
    textureStore(half_normal, h, vec4<f32>(textureLoad(down_normal, f, 0).xyz, 0.0));
}

@group(0) @binding(4) var up_depth: texture_2d<f32>;
@group(0) @binding(5) var up_normal: texture_2d<f32>;
@group(0) @binding(6) var up_half: texture_2d<f32>;
@group(0) @binding(7) var up_out: texture_storage_2d<rgba32float, write>;

@compute @workgroup_size(8, 8, 1)
fn upsample(@builtin(global_invocation_id) id: vec3<u32>) {
    if any(id.xy >= textureDimensions(up_out)) {
        return;
    }
    let p = vec2<i32>(id.xy);
    let g = p + vec2<i32>(FULL_GUARD);
    let d = textureLoad(up_depth, g, 0).r;
    let n = upsample_normal(textureLoad(up_normal, g, 0).xyz);
    if !is_geometry(d) {
        textureStore(up_out, p, vec4<f32>(1.0, d, encode_normal(n)));
        return;
    }
    let a = upsampled_ao(up_half, p, d, n);
    textureStore(up_out, p, vec4<f32>(a, d, encode_normal(n)));
}
