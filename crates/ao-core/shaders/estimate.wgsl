// The estimate pass's frame, shared by every obscurance estimator: bindings, the pipeline constants, the
// per-pixel rotation and step jitter, sample-depth reads (depth mips included) and the entry point. Each method
// (shaders/estimate_alchemy.wgsl, estimate_vo.wgsl, estimate_hbao.wgsl, estimate_gtao.wgsl) follows this file
// and defines `obscurance_sums(p: Pixel) -> vec2<f32>`, called only for pixels with geometry and a normal,
// and `shape(sums) -> f32`, which makes A of them with the strength and the contrast (`obscurance`). The output
// texel is (A, depth, the normal in two components: `encode_normal`), everything the filter's taps read, in one fetch, whatever the method.

@group(0) @binding(0) var<uniform> u: AoUniform;
@group(0) @binding(1) var depth_tex: texture_2d<f32>;
@group(0) @binding(2) var normal_tex: texture_2d<f32>;
@group(0) @binding(3) var<storage, read> pattern: array<vec2<f32>>;
@group(0) @binding(4) var ao_out: texture_storage_2d<rgba32float, write>;
// Levels 1 and up of the depth pyramid (shaders/depth_mips.wgsl), read with `DEPTH_MIPS`.
@group(0) @binding(5) var depth_mips: texture_2d<f32>;
// An estimator's sums before its strength and contrast shape them (`AoTargets`' sums target), written
// with `KEEP_SUMS` and read back with `RESHAPE` (1x1 stand-ins otherwise): see `AoPasses::record_reshape`.
@group(0) @binding(6) var sums_out: texture_storage_2d<rg32float, write>;
@group(0) @binding(7) var sums_in: texture_2d<f32>;

// Set per pipeline (see `AoPasses`): the sample count s (the maximum under LOD), 16-bit depth, shader LOD.
// DIRECTIONS and STEPS: the horizon methods' directions (GTAO: two per slice) and steps along each.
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
override DIRECTIONS: u32 = 1u;
override STEPS: u32 = 1u;
// `KEEP_SUMS`: the estimator also writes its sums per pixel. `RESHAPE`: it reads the sums an earlier
// estimate kept instead of sampling, and shapes them with this uniform's strength and contrast (a tuning
// frame in which only those changed).
override KEEP_SUMS: bool = false;
override RESHAPE: bool = false;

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

// The pixel's rotation index turned by this frame's offset (0 outside an accumulation).
fn frame_rotation_index(p: vec2<u32>) -> u32 {
    return (rotation_index(p) + u.frame_rotation) & (ROTATION_STEPS - 1u);
}

fn pattern_base(samples: u32) -> u32 {
    return ROTATION_STEPS + samples * (samples - 1u) / 2u;
}

// Where the `count` evenly spaced unit directions start (`ao_core::pattern::circle_base`).
fn circle_base(count: u32) -> u32 {
    return pattern_base(MAX_SAMPLES + 1u) + count * (count - 1u) / 2u;
}

const MAX_SAMPLES: u32 = 512u;

// `unit` turned by the rotation `rot` (cos, sin), as `ao_core::pattern::rotate`.
fn rotate(unit: vec2<f32>, rot: vec2<f32>) -> vec2<f32> {
    return vec2<f32>(unit.x * rot.x - unit.y * rot.y, unit.x * rot.y + unit.y * rot.x);
}

// The horizon methods' first-step offset in (0, 1), shifted by this frame's offset
// (`ao_core::pattern::step_jitter_shifted`).
fn step_jitter(p: vec2<u32>) -> f32 {
    let h = ((p.x * 0x9E3779B1u) ^ (p.y * 0x85EBCA77u)) * 0xC2B2AE3Du;
    return (f32(((h >> 22u) + u.frame_jitter) & 1023u) + 0.5) * (1.0 / 1024.0);
}

// A horizon method's steps start MIN_STEP_PX out (`ao_core::pattern::MIN_STEP_PX`): at any direction a
// step that far leaves the centre pixel, which an unshifted first step often read and threw away.
const MIN_STEP_PX: f32 = 1.3;

// The distance in pixels of a step at fraction `t` in [0, 1] of the march: from MIN_STEP_PX (or the radius,
// when it is shorter) out to the radius (`ao_core::pattern::step_px`).
fn step_px(radius_px: f32, t: f32) -> f32 {
    let m = min(MIN_STEP_PX, radius_px);
    return m + (radius_px - m) * t;
}

// The pixel of the step at fraction `t` of the march along unit direction `dir` from the centre of G-buffer
// pixel `g` (`ao_core::pattern::march_pixel`).
fn march_pixel(g: vec2<i32>, dir: vec2<f32>, radius_px: f32, t: f32) -> vec2<i32> {
    let d = step_px(radius_px, t);
    return vec2<i32>(floor(vec2<f32>(g) + vec2<f32>(0.5) + dir * d));
}

fn inside(q: vec2<i32>) -> bool {
    return all(q >= vec2<i32>(0)) && all(q < vec2<i32>(textureDimensions(depth_tex)));
}

// A horizon method's step at fraction `t` of the march along `dir` from G-buffer pixel `g` (view-space position `c`): the
// view-space vector to it and its squared length, (v, v . v). The length is -1 where the march left the
// G-buffer (it stops there) and 0 where the sample does not count: the pixel itself, no geometry, or
// farther than r (`ao_core::cpu::methods::march_sample`).
fn march_sample(g: vec2<i32>, c: vec3<f32>, dir: vec2<f32>, radius_px: f32, t: f32, mips: bool) -> vec4<f32> {
    let q = march_pixel(g, dir, radius_px, t);
    if !inside(q) {
        return vec4<f32>(0.0, 0.0, 0.0, -1.0);
    }
    if all(q == g) {
        return vec4<f32>(0.0);
    }
    let z = sample_depth(q, dir * step_px(radius_px, t), mips);
    if !is_geometry(z) {
        return vec4<f32>(0.0);
    }
    let v = view_position(u, q, z) - c;
    let vv = dot(v, v);
    if vv > u.radius * u.radius || !(vv > 0.0) {
        return vec4<f32>(0.0);
    }
    return vec4<f32>(v, vv);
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

// One pixel an estimator works on (`ao_core::cpu::Pixel`): its place in the AO image (which the rotation
// follows, so the pattern does not move with the guard band) and in the G-buffer, its depth and unit normal,
// its radius in pixels (clamped) and view-space position, its rotation (cos, sin), and whether its radius
// reaches the depth pyramid (`sample_depth`).
struct Pixel {
    out_px: vec2<u32>,
    g: vec2<i32>,
    depth: f32,
    n: vec3<f32>,
    radius_px: f32,
    c: vec3<f32>,
    rot: vec2<f32>,
    mips: bool,
}

// A at pixel `p`: the estimator's sums shaped, written beside the texel with `KEEP_SUMS`; with `RESHAPE` the
// sums an earlier estimate kept, shaped with this uniform's strength and contrast.
fn obscurance(p: Pixel) -> f32 {
    if RESHAPE {
        return shape(textureLoad(sums_in, vec2<i32>(p.out_px), 0).xy);
    }
    let sums = obscurance_sums(p);
    if KEEP_SUMS {
        textureStore(sums_out, vec2<i32>(p.out_px), vec4<f32>(sums, 0.0, 0.0));
    }
    return shape(sums);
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
    // The filter reads (A, depth, encoded normal) as one texel (a pixel without a normal stores 0, 0: the
    // normal facing the camera).
    var a = 1.0;
    if is_geometry(depth) && any(n != vec3<f32>(0.0)) {
        let radius_px = min(radius_px_at(u, depth), u.max_radius_px);
        let rot = pattern[frame_rotation_index(id.xy)];
        a = obscurance(Pixel(id.xy, g, depth, n, radius_px, view_position(u, g, depth), rot, DEPTH_MIPS && radius_px >= 16.0));
    }
    textureStore(ao_out, vec2<i32>(id.xy), vec4<f32>(a, depth, encode_normal(n)));
}
