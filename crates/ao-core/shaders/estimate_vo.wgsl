// Volumetric Obscurance (Loos and Sloan, "Volumetric Obscurance", I3D 2010), line-sample form. Follows
// shaders/estimate.wgsl; mirrors `ao_core::method::vo`.
// The sphere of radius r around the point is cut into lines parallel to the view axis. A line at lateral
// distance d spans depths z_C - h to z_C + h, h = sqrt(r^2 - d^2); the depth buffer's surface at the line's
// pixel, pushed back by beta |z_C|, is taken as the front of solid matter (a height field), so the line's free
// length is clamp(z_s + beta |z_C| - (z_C - h), 0, 2h). The lines come in mirrored pairs: Alchemy's disk
// points for ceil(s / 2) samples and their reflections through the pixel (q' = 2g - q), which makes a plane
// through the point exactly half free in orthographic views. A = min(1, 2 free / total)^k: 1 on an open plane.
//
// uses: Pixel, RENORMALIZE, SAMPLES, inside, is_geometry, pattern, pattern_base, rotate, sample_depth, u, view_position
// uses u: bias, contrast, radius

// The free length of the line at pixel `q` (`offset` pixels from the centre, for the depth-mip level).
fn line_free(q: vec2<i32>, offset: vec2<f32>, depth: f32, h: f32, bias_depth: f32, mips: bool) -> f32 {
    if !inside(q) {
        return 2.0 * h;
    }
    let z = sample_depth(q, offset, mips);
    if !is_geometry(z) {
        return 2.0 * h;
    }
    return clamp(z + bias_depth - (depth - h), 0.0, 2.0 * h);
}

// (the free length of the lines, their total length); a total of 0 means the pixel is open.
fn obscurance_sums(p: Pixel) -> vec2<f32> {
    if SAMPLES == 0u {
        return vec2<f32>(0.0);
    }
    let pairs = (SAMPLES + 1u) / 2u;
    let base = pattern_base(pairs);
    let centre = vec2<f32>(p.g) + vec2<f32>(0.5);
    let radius_sq = u.radius * u.radius;
    let bias_depth = u.bias * p.depth;
    var free = 0.0;
    var total = 0.0;
    for (var i = 0u; i < pairs; i++) {
        let offset = rotate(pattern[base + i], p.rot) * p.radius_px;
        let q = vec2<i32>(floor(centre + offset));
        let mirror = 2 * p.g - q;
        // Both lines of the pair lie at the same lateral distance, measured in the point's depth plane.
        let lateral = view_position(u, q, p.depth).xy - p.c.xy;
        let dd = dot(lateral, lateral);
        if dd >= radius_sq {
            continue;
        }
        if RENORMALIZE && !(inside(q) && inside(mirror)) {
            continue;
        }
        let h = sqrt(radius_sq - dd);
        free += line_free(q, offset, p.depth, h, bias_depth, p.mips) + line_free(mirror, -offset, p.depth, h, bias_depth, p.mips);
        total += 4.0 * h;
    }
    return vec2<f32>(free, total);
}

fn shape(sums: vec2<f32>) -> f32 {
    if !(sums.y > 0.0) {
        return 1.0;
    }
    return pow(min(1.0, 2.0 * sums.x / sums.y), u.contrast);
}
