// Cross-bilateral reconstruction of the raw estimate (McGuire et al. 2011, "Cross-Bilateral Reconstruction"):
// a Gaussian in screen space, made edge-preserving by a depth-difference weight, run as two separable 1-D
// passes (horizontal, then vertical). Tap weight: g(j) * max(0, 1 - sharpness |z_j - z_0| / z_0), with the
// Gaussian g(j) precomputed in the uniform. Taps outside the image or on pixels without geometry are
// skipped; the centre tap always counts, so the weight sum is never zero. Mirrors `ao_core::cpu::filter_pass`.
//
// The estimate packs (A, depth) into one rg32float texel, so each tap is one fetch. (A variant that staged a
// row of texels in workgroup memory measured no faster on lavapipe, so the simple form stays.)

@group(0) @binding(0) var<uniform> u: AoUniform;
@group(0) @binding(1) var ao_in: texture_2d<f32>;
@group(0) @binding(2) var ao_out: texture_storage_2d<rg32float, write>;

// Taps on each side of the centre, set per pipeline (see `AoPasses`); equals the parameter buffer's
// `filter_radius`. As a constant it lets the compiler unroll the tap loop.
override FILTER_RADIUS: i32 = 1;

fn filter_weight(j: i32) -> f32 {
    let k = u32(abs(j));
    return u.filter_weights[k / 4u][k % 4u];
}

fn filter_at(p: vec2<i32>, axis: vec2<i32>) {
    let size = vec2<i32>(textureDimensions(ao_in));
    if any(p >= size) {
        return;
    }
    let centre = textureLoad(ao_in, p, 0).rg;
    var result = vec2<f32>(1.0, centre.y);
    if is_geometry(centre.y) {
        let inv_centre_depth = 1.0 / centre.y;
        var sum = 0.0;
        var weight_sum = 0.0;
        for (var j = -FILTER_RADIUS; j <= FILTER_RADIUS; j++) {
            let t = p + axis * j;
            if any(t < vec2<i32>(0)) || any(t >= size) {
                continue;
            }
            let tap = textureLoad(ao_in, t, 0).rg;
            if !is_geometry(tap.y) {
                continue;
            }
            let edge = max(0.0, 1.0 - u.depth_sharpness * abs(tap.y - centre.y) * inv_centre_depth);
            let w = filter_weight(j) * edge;
            sum += w * tap.x;
            weight_sum += w;
        }
        result.x = sum / weight_sum;
    }
    textureStore(ao_out, p, vec4<f32>(result, 0.0, 1.0));
}

@compute @workgroup_size(8, 8, 1)
fn horizontal(@builtin(global_invocation_id) id: vec3<u32>) {
    filter_at(vec2<i32>(id.xy), vec2<i32>(1, 0));
}

@compute @workgroup_size(8, 8, 1)
fn vertical(@builtin(global_invocation_id) id: vec3<u32>) {
    filter_at(vec2<i32>(id.xy), vec2<i32>(0, 1));
}
