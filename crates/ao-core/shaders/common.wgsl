// Shared by the AO passes (McGuire, Osman, Bukowski, Hennessy, HPG 2011): the uniform every pass reads,
// depth loading with the optional 16-bit rounding, and view-space reconstruction from linear depth.
// Conventions: view space is right-handed, the camera looks down -z; "depth" is the positive distance -z_view;
// depth <= 0 or non-finite marks a pixel with no geometry. No bindings live here, so any shader may include it.

// struct AoUniform is written by ao_core::gpu::uniform (the derived values, then every AoParams field by
// its own name) and composed in front of this file.

fn is_geometry(depth: f32) -> bool {
    // NaN fails both comparisons; +inf fails the second.
    return depth > 0.0 && depth < 3.0e38;
}

// Rounds to the nearest IEEE binary16 value, ties to even, and back to f32: bit-exact with the CPU's
// `half::f16::from_f32`. Written with integer ops because `quantizeToF16` needs a capability that not every
// adapter has, and its rounding mode is the implementation's choice.
fn round_to_f16(x: f32) -> f32 {
    let bits = bitcast<u32>(x);
    let sign = bits & 0x80000000u;
    let a = bits & 0x7fffffffu;
    if a >= 0x7f800000u {
        return x;
    }
    if a >= 0x477ff000u {
        // 65520 and above round to infinity.
        return bitcast<f32>(sign | 0x7f800000u);
    }
    if a < 0x38800000u {
        // Below binary16's smallest normal: a multiple of 2^-24. Scaling by powers of two is exact.
        let r = round(bitcast<f32>(a) * 16777216.0) * (1.0 / 16777216.0);
        return bitcast<f32>(sign | bitcast<u32>(r));
    }
    let lsb = (a >> 13u) & 1u;
    return bitcast<f32>(sign | ((a + 0xfffu + lsb) & ~0x1fffu));
}

fn load_depth(tex: texture_2d<f32>, coord: vec2<i32>, depth_f16: u32) -> f32 {
    let d = textureLoad(tex, coord, 0).r;
    if depth_f16 != 0u {
        return round_to_f16(d);
    }
    return d;
}

// View-space position of the centre of G-buffer pixel `coord` at linear depth `depth`.
fn view_position(u: AoUniform, coord: vec2<i32>, depth: f32) -> vec3<f32> {
    let p = (vec2<f32>(coord) + vec2<f32>(0.5) - u.center_px) * u.inv_focal_px;
    if u.orthographic != 0u {
        return vec3<f32>(p.x, -p.y, -depth);
    }
    return vec3<f32>(p.x * depth, -p.y * depth, -depth);
}

// The AO radius in pixels at linear depth `depth`, before the clamp.
fn radius_px_at(u: AoUniform, depth: f32) -> f32 {
    if u.orthographic != 0u {
        return u.radius_focal;
    }
    return u.radius_focal * (1.0 / depth);
}

// Samples a pixel at linear depth `depth` evaluates (shader LOD): all of them without LOD, otherwise
// min(samples, samples_per_band * bands) with one band dropped per `lod_band_distance` of depth.
fn samples_at_depth(u: AoUniform, depth: f32) -> u32 {
    if u.lod == 0u {
        return u.samples;
    }
    let dropped = floor(depth * u.inv_lod_band_distance);
    let max_bands = f32(u.lod_max_bands);
    let bands = u32(clamp(max_bands - dropped, 0.0, max_bands));
    return min(u.samples, bands * u.lod_samples_per_band);
}

// The estimate stores the unit normal beside A in two components, octahedrally (the unit sphere unfolded onto
// the square [-1, 1]^2, the lower half folded out to the corners), so the sign of z is kept: a surface that
// faces the eye can still have a view-space normal turned away from the view axis (a wall beside a camera
// turned away from it), and its plane weight needs the true normal. f32 components keep it to ~1e-7.
// A pixel with no normal stores (0, 0), which decodes to the normal facing the camera.
fn encode_normal(n: vec3<f32>) -> vec2<f32> {
    let l1 = abs(n.x) + abs(n.y) + abs(n.z);
    if !(l1 > 0.0) {
        return vec2<f32>(0.0);
    }
    let p = n.xy * (1.0 / l1);
    if n.z >= 0.0 {
        return p;
    }
    let s = select(vec2<f32>(-1.0), vec2<f32>(1.0), p >= vec2<f32>(0.0));
    return (vec2<f32>(1.0) - abs(p.yx)) * s;
}

fn stored_normal(e: vec2<f32>) -> vec3<f32> {
    let z = 1.0 - abs(e.x) - abs(e.y);
    let fold = max(-z, 0.0);
    let s = select(vec2<f32>(-1.0), vec2<f32>(1.0), e >= vec2<f32>(0.0));
    return normalize(vec3<f32>(e - s * fold, z));
}

// What the reconstruction filter's edge weight needs of a centre texel (A, depth, encoded normal) at AO pixel `p`
// for taps along `axis`, worked out once per pixel (see shaders/ao_filter.wgsl for the weights).
struct FilterCentre {
    depth: f32,
    inv_depth: f32,
    n0: vec3<f32>,
    // The view ray through the centre at depth 1, and its step per pixel along the axis.
    ray0: vec3<f32>,
    step: vec3<f32>,
    // The plane sharpness over the world size of one step at depth 1; the centre depth over the reach.
    plane_scale: f32,
    reach_scale: f32,
}

fn filter_centre(u: AoUniform, p: vec2<i32>, centre: vec4<f32>, axis: vec2<i32>) -> FilterCentre {
    // Rows grow downwards, view y upwards. Orthographic: the step is a fixed length in the scene, so over
    // the centre's depth it is the same relative step the perspective one is at depth 1.
    var step = vec3<f32>(vec2<f32>(axis) * u.inv_focal_px * vec2<f32>(1.0, -1.0), 0.0);
    if u.orthographic != 0u {
        step = step * (1.0 / centre.y);
    }
    return FilterCentre(
        centre.y,
        1.0 / centre.y,
        stored_normal(centre.zw),
        view_position(u, p + vec2<i32>(i32(u.guard_band_px)), 1.0),
        step,
        u.filter_plane_sharpness * inverseSqrt(dot(step, step)),
        centre.y * u.inv_reach,
    );
}

// The edge weight of `tap`, `j` pixels from the centre: the surface weights (plane, normal, reach) or the
// paper's depth weight. Shared by the filter and the health view, so the two cannot disagree.
fn filter_edge(u: AoUniform, surface: bool, c: FilterCentre, tap: vec4<f32>, j: i32) -> f32 {
    if !surface {
        return max(0.0, 1.0 - u.filter_depth_sharpness * abs(tap.y - c.depth) * c.inv_depth);
    }
    let rho = tap.y * c.inv_depth;
    // The tap's offset from the centre over the centre's depth. Formed as a vector, so an overflow is an
    // infinity the guards below catch, never inf - inf.
    var offset = (rho - 1.0) * c.ray0 + (rho * f32(j)) * c.step;
    if u.orthographic != 0u {
        offset = f32(j) * c.step - vec3<f32>(0.0, 0.0, rho - 1.0);
    }
    let plane_ratio = abs(dot(c.n0, offset)) * (c.plane_scale / f32(max(abs(j), 1)));
    let plane = select(0.0, max(0.0, 1.0 - plane_ratio), plane_ratio <= 1.0e30);
    let normal = max(0.0, 1.0 - u.filter_normal_sharpness * (1.0 - dot(c.n0, stored_normal(tap.zw))));
    let reach = sqrt(dot(offset, offset)) * c.reach_scale;
    let near = select(0.0, max(0.0, 1.0 - reach), reach <= 1.0e30);
    return plane * normal * near;
}

// A depth step of a tenth of the depth gives weight 0; normals weigh by the fourth power of their cosine.
const UP_DEPTH_SHARPNESS: f32 = 10.0;

// The half-resolution AO at full-size AO pixel `p` (depth `d` > 0, unit normal `n` or 0): the four nearest
// texels of `half` weighted by distance (a tent 1.5 texels wide), depth and normal, or the texel nearest in
// depth where none weighs anything. Shared by the upsample pass (shaders/half_res.wgsl) and the shading,
// which applies it to the filtered half-size image directly. Mirrors `ao_core::cpu::upsample`.
fn upsampled_ao(half: texture_2d<f32>, p: vec2<i32>, d: f32, n: vec3<f32>) -> f32 {
    // Full pixel x sits at x / 2 in half texels: on a texel when x is even, halfway between two when odd.
    let base = p >> vec2<u32>(1u);
    let centre = vec2<f32>(p) * 0.5;
    let last = vec2<i32>(textureDimensions(half)) - vec2<i32>(1);
    var sum = 0.0;
    var weight_sum = 0.0;
    var nearest_a = 1.0;
    var nearest_step = 3.0e38;
    // A pixel without a normal weighs its texels as facing the camera, as the filter decodes it.
    let n0 = select(n, vec3<f32>(0.0, 0.0, 1.0), all(n == vec3<f32>(0.0)));
    for (var k = 0; k < 4; k++) {
        let t = min(base + vec2<i32>(k & 1, k >> 1u), last);
        let tap = textureLoad(half, t, 0);
        if !is_geometry(tap.y) {
            continue;
        }
        let off = abs(vec2<f32>(t) - centre);
        let spatial = (1.5 - off.x) * (1.5 - off.y);
        let step = abs(tap.y - d) / d;
        let n_t = stored_normal(tap.zw);
        let facing = max(0.0, dot(n_t, n0));
        let w = spatial * max(0.0, 1.0 - UP_DEPTH_SHARPNESS * step) * (facing * facing) * (facing * facing);
        sum += w * tap.x;
        weight_sum += w;
        if step < nearest_step {
            nearest_step = step;
            nearest_a = tap.x;
        }
    }
    // No texel on this surface (a sliver thinner than a half pixel): the nearest in depth.
    if weight_sum > 1.0e-4 {
        return sum / weight_sum;
    }
    return nearest_a;
}

// The unit normal of a G-buffer normal as the upsample takes it: 0 where it is zero or not finite.
fn upsample_normal(n_raw: vec3<f32>) -> vec3<f32> {
    let n_len_sq = dot(n_raw, n_raw);
    if n_len_sq > 1.0e-12 && n_len_sq < 1.0e30 {
        return n_raw * inverseSqrt(n_len_sq);
    }
    return vec3<f32>(0.0);
}
