// Probes of the adapter (`ao_core::gpu::ProbePasses`): the simplest passes that do what the AO passes must
// do, so `ao-viewer bench` can say how far each pass is from what this adapter allows.
// `estimate_like`: per pixel with geometry, the centre depth and SAMPLES depths on a spiral spread evenly
// over the disk of the estimate's own screen radius there (RADIUS_SCALE / depth in perspective,
// RADIUS_SCALE in an orthographic view, clamped at MAX_RADIUS_PX; offsets turned by one rotation per
// sample, no trigonometry in the loop),
// one f32 written; no normal, no falloff. Pixels without geometry are skipped, as the estimate skips them.
// `bilateral_1d`: per pixel, TAPS AO texels along x weighted by their depth against the centre's, one texel
// written: one pass of the separable reconstruction at its least.

override SAMPLES: u32 = 12u;
override RADIUS_SCALE: f32 = 300.0;
override MAX_RADIUS_PX: f32 = 256.0;
override ORTHOGRAPHIC: bool = false;
override TAPS: i32 = 13;

@group(0) @binding(0) var probe_depth: texture_2d<f32>;
@group(0) @binding(1) var probe_texels: texture_2d<f32>;
@group(0) @binding(2) var probe_out_f32: texture_storage_2d<r32float, write>;
@group(0) @binding(3) var probe_out_texel: texture_storage_2d<rgba32float, write>;

@compute @workgroup_size(8, 8, 1)
fn estimate_like(@builtin(global_invocation_id) id: vec3<u32>) {
    let size = textureDimensions(probe_out_f32);
    if id.x >= size.x || id.y >= size.y {
        return;
    }
    let c = vec2<i32>(id.xy);
    let last = vec2<i32>(textureDimensions(probe_depth)) - vec2<i32>(1);
    let zc = textureLoad(probe_depth, c, 0).r;
    if !(zc > 0.0 && zc < 3.0e38) {
        textureStore(probe_out_f32, c, vec4<f32>(1.0, 0.0, 0.0, 0.0));
        return;
    }
    var radius_px = RADIUS_SCALE / zc;
    if ORTHOGRAPHIC {
        radius_px = RADIUS_SCALE;
    }
    radius_px = min(radius_px, MAX_RADIUS_PX);
    // The slides' per-pixel angle, then a fixed turn per sample (seven turns over the spiral).
    let start = f32((3 * c.x ^ c.y) + c.x * c.y) * 10.0;
    var dir = vec2<f32>(cos(start), sin(start));
    let step = 43.982297 / f32(SAMPLES);
    let turn = vec2<f32>(cos(step), sin(step));
    var sum = 0.0;
    for (var i = 0u; i < SAMPLES; i++) {
        // Spread evenly over the disk as the estimate's points are (sqrt of the fraction), not crowded near
        // its centre.
        let r = sqrt((f32(i) + 0.5) / f32(SAMPLES)) * radius_px;
        let q = clamp(c + vec2<i32>(dir * r), vec2<i32>(0), last);
        sum += max(zc - textureLoad(probe_depth, q, 0).r, 0.0);
        dir = vec2<f32>(dir.x * turn.x - dir.y * turn.y, dir.x * turn.y + dir.y * turn.x);
    }
    textureStore(probe_out_f32, c, vec4<f32>(sum / f32(SAMPLES), 0.0, 0.0, 0.0));
}

@compute @workgroup_size(8, 8, 1)
fn bilateral_1d(@builtin(global_invocation_id) id: vec3<u32>) {
    let size = textureDimensions(probe_out_texel);
    if id.x >= size.x || id.y >= size.y {
        return;
    }
    let c = vec2<i32>(id.xy);
    let last = vec2<i32>(size) - vec2<i32>(1);
    let centre = textureLoad(probe_texels, c, 0);
    var sum = 0.0;
    var weights = 0.0;
    for (var t = -(TAPS / 2); t <= TAPS / 2; t++) {
        let s = textureLoad(probe_texels, clamp(c + vec2<i32>(t, 0), vec2<i32>(0), last), 0);
        let w = max(0.0, 1.0 - abs(s.y - centre.y) * 10.0);
        sum += s.x * w;
        weights += w;
    }
    textureStore(probe_out_texel, c, vec4<f32>(sum / max(weights, 1e-6), centre.yzw));
}
