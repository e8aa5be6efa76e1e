// Horizon-based AO (Bavoil and Sainz, "Image-Space Horizon-Based Ambient Occlusion", 2008). Follows
// shaders/estimate.wgsl; mirrors `ao_core::method::hbao`.
// DIRECTIONS screen directions (evenly spaced, turned by the pixel's rotation), STEPS samples along each at
// a minimum offset plus (j + jitter) / STEPS of the rest of the radius (`step_fraction`). Angles are elevations
// above the plane perpendicular to the view vector V = -P/|P| (the paper's view plane on the axis, and at any
// pixel the plane the slice turns about): the tangent angle t where the tangent plane cuts the plane the samples lie in,
// the horizon h_i the largest elevation found so far, starting at t + angle bias (a sample's elevation is
// taken as t plus its rise above the tangent, below). Each step that raises the horizon adds W(d) (sin h_i - sin h_(i-1)) with W(d) = 1 - d^2 / r^2; samples farther than r add nothing, a
// march leaving the G-buffer stops. A = max(0, 1 - sum / DIRECTIONS)^k.
//
// uses: DIRECTIONS, Pixel, SAMPLES, STEPS, circle_base, march_sample, pattern, rotate, step_jitter, u
// uses u: angle_bias_sin, contrast, orthographic, radius

// sin(t + e) from the sines and cosines of t and e; 1 where t + e passes the vertical.
fn elevated(sin_t: f32, cos_t: f32, sin_e: f32, cos_e: f32) -> f32 {
    if cos_t * cos_e - sin_t * sin_e < 0.0 {
        return 1.0;
    }
    return sin_t * cos_e + cos_t * sin_e;
}

// (the sum over directions, 1); (0, 0) where the pixel is open.
fn obscurance_sums(p: Pixel) -> vec2<f32> {
    if SAMPLES == 0u {
        return vec2<f32>(0.0);
    }
    let jitter = step_jitter(p.out_px);
    let base = circle_base(DIRECTIONS);
    let radius_sq = u.radius * u.radius;
    let inv_radius_sq = 1.0 / radius_sq;
    let sin_b = u.angle_bias_sin;
    let cos_b = sqrt(max(0.0, 1.0 - sin_b * sin_b));
    var ray = p.c;
    if u.orthographic != 0u {
        ray = vec3<f32>(0.0, 0.0, -1.0);
    }
    // Elevations are taken from the plane perpendicular to the view vector V (towards the eye), about which
    // the slices turn; the eye-space xy plane would add a dependence on where the pixel is in the frame.
    let view_dir = -normalize(ray);
    var total = 0.0;
    for (var d = 0u; d < DIRECTIONS; d++) {
        let dir = rotate(pattern[base + d], p.rot);
        // Rows grow downwards, view y upwards. The samples along the direction lie in the plane through the
        // eye, the point and the direction (perspective) or along the view axis (orthographic); the tangent
        // is where the tangent plane cuts that plane, pointing along the direction.
        let dir3 = vec3<f32>(dir.x, -dir.y, 0.0);
        let tangent = ray * dot(p.n, dir3) - dir3 * dot(p.n, ray);
        let len_t = length(tangent);
        var sin_t = 0.0;
        if len_t > 1.0e-12 {
            sin_t = clamp(dot(tangent, view_dir) / len_t, -1.0, 1.0);
        }
        let cos_t = sqrt(max(0.0, 1.0 - sin_t * sin_t));
        // A sample's elevation e above the tangent, measured from the normal's share in the plane
        // (sin e = n . v / (|n_s| |v|)), and its horizon angle h = t + e: for samples on the plane the
        // paper's elevation above the view plane; for one that pixel snapping moved off it but that lies on a
        // plane through the point, exactly t.
        let axis = normalize(cross(dir3, ray));
        let ns_len = length(p.n - axis * dot(p.n, axis));
        if !(ns_len > 1.0e-6) {
            continue;
        }
        var sin_e = sin_b;
        var sin_h = elevated(sin_t, cos_t, sin_b, cos_b);
        var sum = 0.0;
        for (var j = 0u; j < STEPS; j++) {
            let m = march_sample(p.g, p.c, dir, p.radius_px, (f32(j) + jitter) * (1.0 / f32(STEPS)), p.mips);
            if m.w < 0.0 {
                break;
            }
            if m.w == 0.0 {
                continue;
            }
            let s = min(dot(m.xyz, p.n) / (ns_len * sqrt(m.w)), 1.0);
            if s > sin_e {
                sin_e = s;
                let h = elevated(sin_t, cos_t, s, sqrt(max(0.0, 1.0 - s * s)));
                sum += (1.0 - m.w * inv_radius_sq) * (h - sin_h);
                sin_h = h;
            }
        }
        total += sum;
    }
    return vec2<f32>(total, 1.0);
}

fn shape(sums: vec2<f32>) -> f32 {
    if sums.y == 0.0 {
        return 1.0;
    }
    return pow(max(0.0, 1.0 - sums.x / f32(DIRECTIONS)), u.contrast);
}
