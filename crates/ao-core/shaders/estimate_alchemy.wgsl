// Alchemy obscurance estimate, the "Equation" slide of McGuire et al. 2011:
//   A = max(0, 1 - (2 sigma / s) * sum_i max(0, v_i . n - beta |z_C|) / (v_i . v_i + epsilon))^k
// with the samples Q_i taken in a disk of world radius r projected to r_px = r * focal / |z_C| (clamped), the
// per-pixel rotation from Alchemy's hash, and the 3-D test |v_i| <= r the slides' earlier form carries as
// H(r - |v_i|). Follows shaders/estimate.wgsl. Mirrors `ao_core::method::alchemy` line by line; the sample
// pixel is computed in f32 in the same order of operations as `ao_core::pattern::sample_pixel`.
//
// uses: LOD, Pixel, RENORMALIZE, SAMPLES, depth_tex, is_geometry, pattern_base, rotate, sample_depth, samples_at_depth, u, view_position
// uses u: bias, contrast, epsilon, radius, samples, two_sigma

// The sum of the equation's terms and the samples it is averaged over, (sum, count); a count of 0 means
// the pixel is open (no samples at its depth, or none inside the image when renormalising).
fn obscurance_sums(p: Pixel) -> vec2<f32> {
    var s = SAMPLES;
    if LOD {
        s = samples_at_depth(u, p.depth);
    }
    if s == 0u {
        return vec2<f32>(0.0);
    }
    let base = pattern_base(s);
    let size = vec2<i32>(textureDimensions(depth_tex));
    let centre = vec2<f32>(p.g) + vec2<f32>(0.5);
    let bias_depth = u.bias * p.depth;
    let radius_sq = u.radius * u.radius;
    var sum = 0.0;
    var outside = 0u;
    for (var i = 0u; i < SAMPLES; i++) {
        if i >= s {
            break;
        }
        // `spiral_point` is composed after this file: at a fixed sample count a switch over the points as
        // literals, which the unrolled loop folds (0.8x the time of reading them from the pattern buffer).
        let unit = spiral_point(i, base);
        let offset = rotate(unit, p.rot) * p.radius_px;
        let q = vec2<i32>(floor(centre + offset));
        if any(q < vec2<i32>(0)) || any(q >= size) {
            outside += 1u;
            continue;
        }
        let q_depth = sample_depth(q, offset, p.mips);
        if !is_geometry(q_depth) {
            continue;
        }
        let v = view_position(u, q, q_depth) - p.c;
        let vv = dot(v, v);
        if vv > radius_sq {
            continue;
        }
        sum += max(0.0, dot(v, p.n) - bias_depth) / (vv + u.epsilon);
    }
    var counted = s;
    if RENORMALIZE {
        counted = s - outside;
    }
    return vec2<f32>(sum, f32(counted));
}

// A = max(0, 1 - (2 sigma / count) sum)^k from the sums: what the strength and the contrast do. Where the
// count is every sample (no LOD, no renormalising) it is taken from the uniform, not from the sums: in the
// estimate the count is then a compile-time constant, and a compiler may divide by a constant otherwise
// than by a value read back, so the reshape would not be the estimate to the bit.
fn shape(sums: vec2<f32>) -> f32 {
    if sums.y == 0.0 {
        return 1.0;
    }
    var count = sums.y;
    if !LOD && !RENORMALIZE {
        count = f32(u.samples);
    }
    let open = max(0.0, 1.0 - u.two_sigma / count * sums.x);
    return pow(open, u.contrast);
}
