// Alchemy obscurance estimate, the "Equation" slide of McGuire et al. 2011:
//   A = max(0, 1 - (2 sigma / s) * sum_i max(0, v_i . n - beta |z_C|) / (v_i . v_i + epsilon))^k
// with the samples Q_i taken in a disk of world radius r projected to r_px = r * focal / |z_C| (clamped), the
// per-pixel rotation from Alchemy's hash, and the 3-D test |v_i| <= r the slides' earlier form carries as
// H(r - |v_i|). Mirrors `ao_core::cpu::estimate` line by line; the sample pixel is computed in f32 in the same
// order of operations as `ao_core::pattern::sample_pixel`. The output texel is (A, depth, n.x, n.y),
// everything the filter's taps read, in one fetch.

@group(0) @binding(0) var<uniform> u: AoUniform;
@group(0) @binding(1) var depth_tex: texture_2d<f32>;
@group(0) @binding(2) var normal_tex: texture_2d<f32>;
@group(0) @binding(3) var<storage, read> pattern: array<vec2<f32>>;
@group(0) @binding(4) var ao_out: texture_storage_2d<rgba32float, write>;
// Levels 1 and up of the depth pyramid (shaders/depth_mips.wgsl), read with `DEPTH_MIPS`.
@group(0) @binding(5) var depth_mips: texture_2d<f32>;

// Set per pipeline (see `AoPasses`): the sample count s (the maximum under LOD), 16-bit depth, shader LOD.
// They equal the parameter buffer's `samples`, `depth_f16` and `lod_enabled`; as constants, the compiler can
// unroll the sample loop and drop the branches that do not apply.
override SAMPLES: u32 = 1u;
override DEPTH_F16: bool = false;
override LOD: bool = false;
// `border_renormalize`: samples that land outside the G-buffer are left out of the average instead of
// counting as unoccluded.
override RENORMALIZE: bool = false;
// `depth_mips`: a sample `d` pixels away (along its larger axis) reads the pyramid level floor(log2(d)) - 3,
// so that samples spread over a large radius read nearby memory (SAO's choice of level).
override DEPTH_MIPS: bool = false;

// The pyramid level for a sample `d` pixels away: 0 below 16 px, then one more per doubling, at most the
// levels there are. Comparisons against powers of two, exact in f32 on every adapter (a log2 is not).
fn mip_level(d: f32, levels: u32) -> u32 {
    var level = 0u;
    var reach = 16.0;
    loop {
        if level >= levels || d < reach {
            break;
        }
        level += 1u;
        reach *= 2.0;
    }
    return level;
}

// The depth a sample at G-buffer pixel `q`, `offset` pixels from the centre, reads.
// `mips`: the pixel's radius reaches 16 px, so some of its samples may read the pyramid (an offset is at
// most the radius, so below it every sample reads level 0, and the per-sample choice is skipped).
fn sample_depth(q: vec2<i32>, offset: vec2<f32>, mips: bool) -> f32 {
    if DEPTH_MIPS && mips {
        let level = mip_level(max(abs(offset.x), abs(offset.y)), textureNumLevels(depth_mips));
        if level > 0u {
            // The level's size from the base's, by the mip chain's own rule: on lavapipe textureDimensions with
            // a level computed at run time came back wrong, and the clamp then read zeros.
            let size = max(vec2<i32>(textureDimensions(depth_mips)) >> vec2<u32>(level - 1u), vec2<i32>(1));
            let t = min(q >> vec2<u32>(level), size - vec2<i32>(1));
            let d = textureLoad(depth_mips, t, level - 1u).r;
            if DEPTH_F16 {
                return round_to_f16(d);
            }
            return d;
        }
    }
    return load_depth(depth_tex, q, u32(DEPTH_F16));
}

const ROTATION_STEPS: u32 = 1024u;
const TURNS_PER_RADIAN_FIXED: u32 = 683565276u;

fn rotation_index(p: vec2<u32>) -> u32 {
    let h = ((3u * p.x) ^ (p.y + p.x * p.y)) * 10u;
    return ((h * TURNS_PER_RADIAN_FIXED + (1u << 21u)) >> 22u) & (ROTATION_STEPS - 1u);
}

fn pattern_base(samples: u32) -> u32 {
    return ROTATION_STEPS + samples * (samples - 1u) / 2u;
}

// The unit normal at a G-buffer pixel; zero, NaN and infinite normals give no direction to integrate around
// and come back as 0 (the pixel is open).
fn unit_normal(g: vec2<i32>) -> vec3<f32> {
    let n_raw = textureLoad(normal_tex, g, 0).xyz;
    let n_len_sq = dot(n_raw, n_raw);
    if !(n_len_sq > 1.0e-12 && n_len_sq < 1.0e30) {
        return vec3<f32>(0.0);
    }
    return n_raw * inverseSqrt(n_len_sq);
}

fn obscurance(out_px: vec2<u32>, g: vec2<i32>, depth: f32, n: vec3<f32>) -> f32 {
    if !is_geometry(depth) || all(n == vec3<f32>(0.0)) {
        return 1.0;
    }
    var s = SAMPLES;
    if LOD {
        s = samples_at_depth(u, depth);
    }
    if s == 0u {
        return 1.0;
    }
    let radius_px = min(radius_px_at(u, depth), u.max_radius_px);
    let c = view_position(u, g, depth);
    // The rotation follows the pixel's place in the AO image, so the pattern does not move with the guard band.
    let rot = pattern[rotation_index(out_px)];
    let base = pattern_base(s);
    let size = vec2<i32>(textureDimensions(depth_tex));
    let centre = vec2<f32>(g) + vec2<f32>(0.5);
    let bias_depth = u.bias * depth;
    let radius_sq = u.radius * u.radius;
    let mips = DEPTH_MIPS && radius_px >= 16.0;
    var sum = 0.0;
    var outside = 0u;
    for (var i = 0u; i < SAMPLES; i++) {
        if i >= s {
            break;
        }
        let unit = pattern[base + i];
        let ox = unit.x * rot.x - unit.y * rot.y;
        let oy = unit.x * rot.y + unit.y * rot.x;
        let offset = vec2<f32>(ox, oy) * radius_px;
        let q = vec2<i32>(floor(centre + offset));
        if any(q < vec2<i32>(0)) || any(q >= size) {
            outside += 1u;
            continue;
        }
        let q_depth = sample_depth(q, offset, mips);
        if !is_geometry(q_depth) {
            continue;
        }
        let v = view_position(u, q, q_depth) - c;
        let vv = dot(v, v);
        if vv > radius_sq {
            continue;
        }
        sum += max(0.0, dot(v, n) - bias_depth) / (vv + u.epsilon);
    }
    var counted = s;
    if RENORMALIZE {
        counted = s - outside;
        if counted == 0u {
            return 1.0;
        }
    }
    let open = max(0.0, 1.0 - u.two_sigma / f32(counted) * sum);
    return pow(open, u.contrast);
}

@compute @workgroup_size(8, 8, 1)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    // The size comes from the texture, not from `u`: see `AoPasses` on branching on uniform values.
    if any(id.xy >= textureDimensions(ao_out)) {
        return;
    }
    let g = vec2<i32>(id.xy) + vec2<i32>(i32(u.guard_band_px));
    let depth = load_depth(depth_tex, g, u32(DEPTH_F16));
    let n = unit_normal(g);
    // The filter reads (A, depth, n.x, n.y) as one texel (a pixel without a normal stores 0, 0: the normal
    // facing the camera).
    textureStore(ao_out, vec2<i32>(id.xy), vec4<f32>(obscurance(id.xy, g, depth, n), depth, n.xy));
}
