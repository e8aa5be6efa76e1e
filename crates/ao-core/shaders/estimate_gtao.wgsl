// Ground-truth AO (Jimenez, Wu, Pesce, Jarabo, "Practical Realtime Strategies for Accurate Indirect
// Occlusion", 2016). Follows shaders/estimate.wgsl; mirrors `ao_core::method::gtao`.
// DIRECTIONS / 2 slices, each the plane through the view vector V and one screen direction (the first half of
// the circle of DIRECTIONS, turned by the pixel's rotation). On each side STEPS samples at ((j + jitter) /
// STEPS)^2 of the march from MIN_STEP_PX out to the radius (`step_px`) find the horizon. The normal projected into the slice has angle g from V and length
// |n_p|; a sample v within r rises above the tangent by e, sin e = (n . v) / (|n_p| |v|), and the horizon on
// that side is g +- (pi/2 - e) for the highest (e >= 0: the hemisphere clamp). For samples on the slice this is
// the paper's horizon from the largest cosine to V; measured from the surface, a sample that pixel snapping
// moved off the slice but that lies on a plane through the point still rises by exactly 0, so an open plane
// is open. The slice's cosine-weighted visible arc is |n_p| (a(h1) + a(h2)),
// a(h) = (-cos(2h - g) + cos g + 2h sin g) / 4.
// The slices' sum is divided by the same sum for open horizons (|n_p| (cos g + g sin g)), so an open plane
// gives exactly 1 at any slice count; both sums converge to the cosine-weighted integral. A = that ratio^k.
//
// uses: DIRECTIONS, Pixel, SAMPLES, STEPS, circle_base, march_sample, pattern, rotate, step_jitter, u
// uses u: contrast, orthographic

const HALF_PI: f32 = 1.5707963;

fn visible_arc(h: f32, g: f32) -> f32 {
    return 0.25 * (-cos(2.0 * h - g) + cos(g) + 2.0 * h * sin(g));
}

// The sine of the highest elevation above the tangent plane of the samples along `dir` within the radius, over
// the slice's share of the normal `np_len` (0: none above it).
fn horizon_sin(g: vec2<i32>, c: vec3<f32>, n: vec3<f32>, np_len: f32, dir: vec2<f32>, radius_px: f32, jitter: f32, mips: bool) -> f32 {
    var best = 0.0;
    for (var j = 0u; j < STEPS; j++) {
        let f = (f32(j) + jitter) * (1.0 / f32(STEPS));
        let m = march_sample(g, c, dir, radius_px, f * f, mips);
        if m.w < 0.0 {
            break;
        }
        if m.w == 0.0 {
            continue;
        }
        best = max(best, dot(m.xyz, n) / (np_len * sqrt(m.w)));
    }
    return min(best, 1.0);
}

// (the visible arcs' integral, the open hemisphere's); an open integral of 0 means the pixel is open.
fn obscurance_sums(p: Pixel) -> vec2<f32> {
    if SAMPLES == 0u {
        return vec2<f32>(0.0);
    }
    let jitter = step_jitter(p.out_px);
    let base = circle_base(DIRECTIONS);
    var view_dir = vec3<f32>(0.0, 0.0, 1.0);
    if u.orthographic == 0u {
        view_dir = normalize(-p.c);
    }
    var seen = 0.0;
    var open = 0.0;
    for (var i = 0u; i < DIRECTIONS / 2u; i++) {
        let dir = rotate(pattern[base + i], p.rot);
        let dir3 = vec3<f32>(dir.x, -dir.y, 0.0);
        let ortho = normalize(dir3 - view_dir * dot(dir3, view_dir));
        let axis = cross(ortho, view_dir);
        let np = p.n - axis * dot(p.n, axis);
        let np_len = length(np);
        if !(np_len > 1.0e-6) {
            continue;
        }
        let gamma = atan2(dot(np, ortho), dot(np, view_dir));
        let h2 = max(gamma + HALF_PI - asin(horizon_sin(p.g, p.c, p.n, np_len, dir, p.radius_px, jitter, p.mips)), 0.0);
        let h1 = min(gamma - HALF_PI + asin(horizon_sin(p.g, p.c, p.n, np_len, -dir, p.radius_px, jitter, p.mips)), 0.0);
        seen += np_len * (visible_arc(h1, gamma) + visible_arc(h2, gamma));
        open += np_len * (cos(gamma) + gamma * sin(gamma));
    }
    return vec2<f32>(seen, open);
}

fn shape(sums: vec2<f32>) -> f32 {
    if !(sums.y > 0.0) {
        return 1.0;
    }
    return pow(clamp(sums.x / sums.y, 0.0, 1.0), u.contrast);
}
