// Cross-bilateral reconstruction of the raw estimate (McGuire et al. 2011, "Cross-Bilateral Reconstruction"):
// a Gaussian in screen space made edge-preserving, run as two separable 1-D passes (horizontal, then
// vertical). Tap weight: g(j) * edge(j), with the Gaussian g(j) precomputed in the uniform and edge(j) one of
// - `surface` (SURFACE = true), the product of
//     plane:  max(0, 1 - plane_sharpness * |n_0 . (P_j - P_0)| / (|j| pixels at the centre's depth)),
//     normal: max(0, 1 - normal_sharpness * (1 - n_0 . n_j)),
//     reach:  max(0, 1 - |P_j - P_0| / (reach * r)).
//   A receding floor keeps its taps (they lie on the plane), a step or a groove stops them even where depth
//   is continuous (they leave the plane or turn their normal), and no tap reaches beyond a share of the
//   estimate's own radius (a grazing floor, where one pixel spans much of r, keeps only its nearest taps).
// - `depth` (the paper's): max(0, 1 - depth_sharpness * |z_j - z_0| / z_0).
// Taps outside the image or on pixels without geometry are skipped; the centre tap always counts, so the
// weight sum is never zero. Mirrors `ao_core::cpu::filter_pass`.
//
// Each texel is (A, depth, octahedral normal), written by the estimate, so a tap is one fetch; both passes write the
// same layout. (A variant that staged a row of texels in workgroup memory measured no faster on lavapipe, so
// the simple form stays.)
//
// Positions are kept in units of the centre's depth, so nothing overflows at extreme depths: with
// rho = z_j / z_0, the tap's offset from the centre is z_0 ((rho - 1) ray_0 + rho j d), where ray_0 is the
// centre's view ray at depth 1 and d the step of that ray per pixel along the pass's axis (one of its
// components is a constant 0 in each entry point, so the compiler drops it).

@group(0) @binding(0) var<uniform> u: AoUniform;
@group(0) @binding(1) var ao_in: texture_2d<f32>;
@group(0) @binding(2) var ao_out: texture_storage_2d<rgba32float, write>;
// Accumulation's history (its first channel 2n + A for a history of n frames), read with `TEMPORAL` (a 1x1
// stand-in otherwise).
@group(0) @binding(3) var history: texture_2d<f32>;

// Taps on each side of the centre and the edge weight, set per pipeline (see `AoPasses`); they equal the
// parameter buffer's `filter_radius` and `filter_edges`. As constants they let the compiler unroll the tap
// loop and drop the weight not used.
override FILTER_RADIUS: i32 = 1;
override SURFACE: bool = true;
// The AO is accumulated over frames: the centre weighs 1 + temporal_sharpen (n - 1) for a history of n.
override TEMPORAL: bool = false;

fn filter_weight(j: i32) -> f32 {
    let k = u32(abs(j));
    return u.filter_weights[k / 4u][k % 4u];
}

fn filter_at(p: vec2<i32>, axis: vec2<i32>) {
    let size = vec2<i32>(textureDimensions(ao_in));
    if any(p >= size) {
        return;
    }
    let centre = textureLoad(ao_in, p, 0);
    var result = vec4<f32>(1.0, centre.yzw);
    if is_geometry(centre.y) {
        let c = filter_centre(u, p, centre, axis);
        var sum = 0.0;
        var weight_sum = 0.0;
        var centre_weight = 1.0;
        if TEMPORAL {
            centre_weight = 1.0 + u.temporal_sharpen * max(floor(0.5 * textureLoad(history, p, 0).x) - 1.0, 0.0);
        }
        for (var j = -FILTER_RADIUS; j <= FILTER_RADIUS; j++) {
            let t = p + axis * j;
            if any(t < vec2<i32>(0)) || any(t >= size) {
                continue;
            }
            let tap = textureLoad(ao_in, t, 0);
            if !is_geometry(tap.y) {
                continue;
            }
            let w = select(filter_weight(j) * filter_edge(u, SURFACE, c, tap, j), centre_weight, j == 0);
            sum += w * tap.x;
            weight_sum += w;
        }
        result.x = sum / weight_sum;
    }
    textureStore(ao_out, p, result);
}

@compute @workgroup_size(8, 8, 1)
fn horizontal(@builtin(global_invocation_id) id: vec3<u32>) {
    filter_at(vec2<i32>(id.xy), vec2<i32>(1, 0));
}

@compute @workgroup_size(8, 8, 1)
fn vertical(@builtin(global_invocation_id) id: vec3<u32>) {
    filter_at(vec2<i32>(id.xy), vec2<i32>(0, 1));
}
