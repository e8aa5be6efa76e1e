// Accumulation over frames (`temporal = accumulate`), after the estimate and before the filter. Each pixel's
// view-space point (its depth through this frame's projection) is carried into the previous view by
// `previous_from_current` and projected with the previous projection; the previous accumulation is read
// there bilinearly from the four texels around it that show the same surface (each texel's point within
// `temporal_tolerance` x depth of the pixel's tangent plane, carried into the previous view too, and its normal within
// `normal_cos`), the weights renormalised over them. Kept: the history length (read the same way, rounded
// to whole frames) grows by one, capped at `temporal_frames`, by how far the view of the point turned and
// by the blur the bilinear fetches gather (`temporal_blur`); the history is clipped to the current
// estimate's 3 x 3 mean +- `temporal_clip` standard deviations, it is kept only where the surroundings
// within `temporal_reach` AO radii are where they were, and
// A = history + (current - history) / length (a running mean, then an
// exponential one). Otherwise the pixel starts again from the current estimate. Mirrors
// `ao_core::cpu::temporal`.

// struct TemporalUniform is written by ao_core::gpu::uniform (its declaration) and composed in front; the
// parameters themselves (temporal_tolerance, temporal_frames, temporal_view_deg) are read from AoUniform.

// Set per pipeline, not read from the uniform (see `AoPasses` on branching on uniform values):
// HAS_HISTORY false after a reset (every pixel starts again); PREVIOUS_ORTHOGRAPHIC for the previous camera.
override HAS_HISTORY: bool = false;
override PREVIOUS_ORTHOGRAPHIC: bool = false;
// HAS_MOTION: `moved` holds how far each G-buffer pixel's surface moved since the last frame.
override HAS_MOTION: bool = false;

// Below this share of the bilinear weight on the same surface the history is not kept
// (`ao_core::cpu::temporal::MIN_WEIGHT`).
const MIN_WEIGHT: f32 = 0.05;
// `temporal_blur` at this or above caps nothing (`ao_core::params::MAX_TEMPORAL_BLUR`).
const MAX_TEMPORAL_BLUR: f32 = 64.0;
// `temporal_clip` at this or above clips nothing (`ao_core::params::MAX_TEMPORAL_CLIP`).
const MAX_TEMPORAL_CLIP: f32 = 16.0;

@group(0) @binding(0) var<uniform> u: AoUniform;
@group(0) @binding(1) var<uniform> t: TemporalUniform;
// This frame's raw estimate (A, depth, encoded normal).
@group(0) @binding(2) var current: texture_2d<f32>;
// The previous frame's accumulation: the same layout with the history length n packed into the first
// channel as 2n + A (`ao_core::gpu::unpack_history`), so one fetch reads a tap.
@group(0) @binding(3) var history: texture_2d<f32>;
// The accumulated AO as the filter and the views read it, and the history for the next frame.
@group(0) @binding(4) var out_ao: texture_storage_2d<rgba32float, write>;
@group(0) @binding(5) var out_history: texture_storage_2d<rgba32float, write>;
// Per G-buffer pixel (guard band included, at the G-buffer's size): how far the surface there moved since
// the last frame, this frame's point minus the last one's, in this frame's view space (read with HAS_MOTION).
@group(0) @binding(6) var moved: texture_2d<f32>;

// How far the surface at AO pixel `p` moved since the last frame (`ao_core::cpu::temporal::displacement`):
// the G-buffer pixel under the AO pixel's centre, at the ratio of their sizes (1 at full resolution).
fn displacement(p: vec2<i32>, size: vec2<u32>) -> vec3<f32> {
    if !HAS_MOTION {
        return vec3<f32>(0.0);
    }
    let guard = f32(u.guard_band_px);
    let at = (vec2<f32>(p) + vec2<f32>(guard + 0.5)) * vec2<f32>(textureDimensions(moved)) / (vec2<f32>(size) + vec2<f32>(2.0 * guard));
    return textureLoad(moved, vec2<i32>(floor(at)), 0).xyz;
}

// The previous view's position of G-buffer pixel `coord` at linear depth `depth`.
fn previous_position(coord: vec2<i32>, depth: f32) -> vec3<f32> {
    let p = (vec2<f32>(coord) + vec2<f32>(0.5) - t.previous_center_px) * t.previous_inv_focal_px;
    if PREVIOUS_ORTHOGRAPHIC {
        return vec3<f32>(p.x, -p.y, -depth);
    }
    return vec3<f32>(p.x * depth, -p.y * depth, -depth);
}

// The current estimate's mean and standard deviation over the 3 x 3 pixels around `p` that hold geometry
// (`ao_core::cpu::temporal::neighbourhood`).
fn neighbourhood(p: vec2<i32>, size: vec2<u32>) -> vec2<f32> {
    var sum = 0.0;
    var squares = 0.0;
    var n = 0.0;
    for (var dy = -1; dy <= 1; dy++) {
        for (var dx = -1; dx <= 1; dx++) {
            let q = p + vec2<i32>(dx, dy);
            if any(q < vec2<i32>(0)) || any(q >= vec2<i32>(size)) {
                continue;
            }
            let c = textureLoad(current, q, 0);
            if is_geometry(c.y) {
                sum += c.x;
                squares += c.x * c.x;
                n += 1.0;
            }
        }
    }
    let mean = sum / n;
    return vec2<f32>(mean, sqrt(max(squares / n - mean * mean, 0.0)));
}

// Whether what surrounds AO pixel `p` (at eight points `temporal_reach` AO radii around it and eight at half
// that, between them) is where it
// was: each point's surface now, carried into the previous view, lies on the surface the previous frame
// shows at its nearest texel there (the taps' tests). Points off either image, or on the sky now, are not
// counted (`ao_core::cpu::temporal::surroundings_kept`).
fn surroundings_kept(p: vec2<i32>, size: vec2<u32>, depth: f32, own: vec3<f32>) -> bool {
    let guard = vec2<i32>(i32(u.guard_band_px));
    let reach = u.temporal_reach * min(radius_px_at(u, depth), u.max_radius_px);
    for (var k = 0u; k < 16u; k++) {
        // Eight points at the reach and eight between them at half of it.
        let angle = f32(k) * 0.7853982 + select(0.0, 0.3926991, k >= 8u);
        let q = p + vec2<i32>(round(vec2<f32>(cos(angle), sin(angle)) * reach * select(1.0, 0.5, k >= 8u)));
        if any(q < vec2<i32>(0)) || any(q >= vec2<i32>(size)) {
            continue;
        }
        let c = textureLoad(current, q, 0);
        if !is_geometry(c.y) {
            continue;
        }
        // Each point carried back by its own motion; one that moved otherwise than the pixel (by more than
        // `temporal_tolerance` of the AO radius) changed what the pixel's AO reads.
        let d = displacement(q, size);
        if HAS_MOTION && length(d - own) > u.temporal_tolerance * u.radius {
            return false;
        }
        let seen = (t.previous_from_current * vec4<f32>(view_position(u, q + guard, c.y) - d, 1.0)).xyz;
        var w = -seen.z;
        if PREVIOUS_ORTHOGRAPHIC {
            w = 1.0;
        } else if !(seen.z < 0.0) {
            continue;
        }
        let pixel = t.previous_center_px + t.previous_focal_px * vec2<f32>(seen.x, -seen.y) / w;
        let r = vec2<i32>(floor(pixel)) - guard;
        if any(r < vec2<i32>(0)) || any(r >= vec2<i32>(size)) {
            continue;
        }
        let h = textureLoad(history, r, 0);
        if !is_geometry(h.y) {
            return false;
        }
        let n = (t.previous_from_current * vec4<f32>(stored_normal(c.zw), 0.0)).xyz;
        let there = previous_position(r + guard, h.y);
        if !(abs(dot(n, there - seen)) <= u.temporal_tolerance * -seen.z) {
            return false;
        }
    }
    return true;
}

@compute @workgroup_size(8, 8, 1)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let size = textureDimensions(out_ao);
    if any(id.xy >= size) {
        return;
    }
    let p = vec2<i32>(id.xy);
    let c = textureLoad(current, p, 0);
    if !is_geometry(c.y) {
        textureStore(out_ao, p, c);
        textureStore(out_history, p, c);
        return;
    }
    var a = c.x;
    var count = 1.0;
    if HAS_HISTORY {
        let guard = vec2<i32>(i32(u.guard_band_px));
        let point = view_position(u, p + guard, c.y);
        let own = displacement(p, size);
        let seen = (t.previous_from_current * vec4<f32>(point - own, 1.0)).xyz;
        let n = (t.previous_from_current * vec4<f32>(stored_normal(c.zw), 0.0)).xyz;
        var in_front = seen.z < 0.0;
        var w = -seen.z;
        if PREVIOUS_ORTHOGRAPHIC {
            in_front = true;
            w = 1.0;
        }
        if in_front {
            // The four texels around the point's place, bilinearly, each kept only where it shows the same
            // surface; their weights renormalised (a nearest texel would fetch from the same side every
            // frame of a sub-pixel move, and the history would drift).
            let pixel = t.previous_center_px + t.previous_focal_px * vec2<f32>(seen.x, -seen.y) / w;
            let f = pixel - vec2<f32>(guard) - vec2<f32>(0.5);
            let base = floor(f);
            let frac = f - base;
            let tolerance = u.temporal_tolerance * -seen.z;
            var total = 0.0;
            var h_a = 0.0;
            var h_count = 0.0;
            for (var k = 0u; k < 4u; k++) {
                let o = vec2<f32>(f32(k & 1u), f32(k >> 1u));
                let wk = mix(1.0 - frac.x, frac.x, o.x) * mix(1.0 - frac.y, frac.y, o.y);
                let q = vec2<i32>(base + o);
                if !(wk > 0.0) || any(q < vec2<i32>(0)) || any(q >= vec2<i32>(size)) {
                    continue;
                }
                let h = textureLoad(history, q, 0);
                let n_k = floor(0.5 * h.x);
                if !is_geometry(h.y) || !(n_k > 0.0) {
                    continue;
                }
                let there = previous_position(q + guard, h.y);
                if abs(dot(n, there - seen)) <= tolerance && dot(n, stored_normal(h.zw)) >= t.normal_cos {
                    total += wk;
                    h_a += wk * (h.x - 2.0 * n_k);
                    h_count += wk * n_k;
                }
            }
            if total >= MIN_WEIGHT && (u.temporal_reach <= 0.0 || surroundings_kept(p, size, c.y, own)) {
                // How far the view of the point turned since the last frame caps the history's length.
                var ray = normalize((t.previous_from_current * vec4<f32>(point, 0.0)).xyz);
                var ray_before = normalize(seen);
                if u.orthographic != 0u {
                    ray = (t.previous_from_current * vec4<f32>(0.0, 0.0, -1.0, 0.0)).xyz;
                }
                if PREVIOUS_ORTHOGRAPHIC {
                    ray_before = vec3<f32>(0.0, 0.0, -1.0);
                }
                // The chord between the two unit rays: the angle in radians, to within 0.1% below 10 degrees.
                let turned = degrees(length(ray - ray_before));
                // 180 degrees or more: the view's turn caps nothing. Nor does a fetch on the texel, or the
                // blur budget at its largest: a history of n frames fetched again each frame gathers
                // about n times one fetch's variance, t (1 - t) per axis (`cpu::temporal::history_cap`).
                let frames = f32(max(u.temporal_frames, 1u));
                var cap = frames;
                if u.temporal_view_deg < 180.0 {
                    cap = u.temporal_view_deg / max(turned, 1.0e-6);
                }
                if u.temporal_blur < MAX_TEMPORAL_BLUR {
                    let blur = frac.x * (1.0 - frac.x) + frac.y * (1.0 - frac.y);
                    cap = min(cap, u.temporal_blur / max(blur, 1.0e-9));
                }
                let longest = floor(clamp(cap, 1.0, frames));
                count = min(floor(h_count / total + 0.5) + 1.0, longest);
                var history_a = h_a / total;
                if u.temporal_clip < MAX_TEMPORAL_CLIP {
                    // Clipped to the current estimate's neighbourhood: what changed is not carried over.
                    let band = neighbourhood(p, size);
                    history_a = clamp(history_a, band.x - u.temporal_clip * band.y, band.x + u.temporal_clip * band.y);
                }
                // Clamped: a weight of 1/n rounded up could carry 1 just past 1, and 2n + A must decode.
                a = clamp(history_a + (c.x - history_a) * (1.0 / count), 0.0, 1.0);
            }
        }
    }
    textureStore(out_ao, p, vec4<f32>(a, c.y, c.zw));
    textureStore(out_history, p, vec4<f32>(2.0 * count + a, c.y, c.zw));
}
