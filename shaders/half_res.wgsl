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

// A depth step of a tenth of the depth gives weight 0; normals weigh by the fourth power of their cosine.
const UP_DEPTH_SHARPNESS: f32 = 10.0;

@compute @workgroup_size(8, 8, 1)
fn upsample(@builtin(global_invocation_id) id: vec3<u32>) {
    if any(id.xy >= textureDimensions(up_out)) {
        return;
    }
    let p = vec2<i32>(id.xy);
    let g = p + vec2<i32>(FULL_GUARD);
    let d = textureLoad(up_depth, g, 0).r;
    let n_raw = textureLoad(up_normal, g, 0).xyz;
    let n_len_sq = dot(n_raw, n_raw);
    var n = vec3<f32>(0.0);
    if n_len_sq > 1.0e-12 && n_len_sq < 1.0e30 {
        n = n_raw * inverseSqrt(n_len_sq);
    }
    if !is_geometry(d) {
        textureStore(up_out, p, vec4<f32>(1.0, d, n.xy));
        return;
    }
    // Full pixel x sits at x / 2 in half texels: on a texel when x is even, halfway between two when odd.
    let base = p >> vec2<u32>(1u);
    let centre = vec2<f32>(p) * 0.5;
    let last = vec2<i32>(textureDimensions(up_half)) - vec2<i32>(1);
    var sum = 0.0;
    var weight_sum = 0.0;
    var nearest_a = 1.0;
    var nearest_step = 3.0e38;
    for (var k = 0; k < 4; k++) {
        let t = min(base + vec2<i32>(k & 1, k >> 1u), last);
        let tap = textureLoad(up_half, t, 0);
        if !is_geometry(tap.y) {
            continue;
        }
        let off = abs(vec2<f32>(t) - centre);
        let spatial = (1.5 - off.x) * (1.5 - off.y);
        let step = abs(tap.y - d) / d;
        let n_t = stored_normal(tap.zw);
        let facing = max(0.0, dot(n_t, stored_normal(n.xy)));
        let w = spatial * max(0.0, 1.0 - UP_DEPTH_SHARPNESS * step) * (facing * facing) * (facing * facing);
        sum += w * tap.x;
        weight_sum += w;
        if step < nearest_step {
            nearest_step = step;
            nearest_a = tap.x;
        }
    }
    // No texel on this surface (a sliver thinner than a half pixel): the nearest in depth.
    var a = nearest_a;
    if weight_sum > 1.0e-4 {
        a = sum / weight_sum;
    }
    textureStore(up_out, p, vec4<f32>(a, d, n.xy));
}
