// Cross-bilateral reconstruction of the raw estimate (McGuire et al. 2011, "Cross-Bilateral Reconstruction"):
// a Gaussian in screen space, made edge-preserving by a depth-difference weight, run as two separable 1-D
// passes (horizontal, then vertical). Tap weight: exp(-j^2 / (2 sigma^2)) * max(0, 1 - sharpness |z_j - z_0| / z_0).
// Taps outside the image or on pixels without geometry are skipped; the centre tap always counts, so the
// weight sum is never zero. Mirrors `ao_core::cpu::filter_pass`.

@group(0) @binding(0) var<uniform> u: AoUniform;
@group(0) @binding(1) var depth_tex: texture_2d<f32>;
@group(0) @binding(2) var ao_in: texture_2d<f32>;
@group(0) @binding(3) var ao_out: texture_storage_2d<r32float, write>;

fn filtered(p: vec2<i32>, axis: vec2<i32>) -> f32 {
    let guard = vec2<i32>(i32(u.guard_band_px));
    let centre_depth = load_depth(depth_tex, p + guard, u.depth_f16);
    if !is_geometry(centre_depth) {
        return 1.0;
    }
    let size = vec2<i32>(u.out_size);
    let inv_centre_depth = 1.0 / centre_depth;
    var sum = 0.0;
    var weight_sum = 0.0;
    for (var j = -u.filter_radius; j <= u.filter_radius; j++) {
        let t = p + axis * j;
        if any(t < vec2<i32>(0)) || any(t >= size) {
            continue;
        }
        let tap_depth = load_depth(depth_tex, t + guard, u.depth_f16);
        if !is_geometry(tap_depth) {
            continue;
        }
        let fj = f32(j);
        let spatial = exp(-fj * fj * u.inv_two_filter_sigma_sq);
        let edge = max(0.0, 1.0 - u.depth_sharpness * abs(tap_depth - centre_depth) * inv_centre_depth);
        let w = spatial * edge;
        sum += w * textureLoad(ao_in, t, 0).r;
        weight_sum += w;
    }
    return sum / weight_sum;
}

@compute @workgroup_size(8, 8, 1)
fn horizontal(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= u.out_size.x || id.y >= u.out_size.y {
        return;
    }
    textureStore(ao_out, vec2<i32>(id.xy), vec4<f32>(filtered(vec2<i32>(id.xy), vec2<i32>(1, 0)), 0.0, 0.0, 1.0));
}

@compute @workgroup_size(8, 8, 1)
fn vertical(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= u.out_size.x || id.y >= u.out_size.y {
        return;
    }
    textureStore(ao_out, vec2<i32>(id.xy), vec4<f32>(filtered(vec2<i32>(id.xy), vec2<i32>(0, 1)), 0.0, 0.0, 1.0));
}
