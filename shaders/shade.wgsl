// Shading and display (after McGuire et al. 2011: "Environment Only" against "Modulated by Alchemy AO").
// Lit = the metal/roughness material under the environment's image-based light (diffuse: irradiance from
// order-2 spherical harmonics; specular: the split sum over the prefiltered map and the BRDF table) with
// the AO applied as engines apply it (lighting.wgsl: diffuse x AO met with the baked occlusion, optionally
// multi-bounce; specular x specular occlusion), plus the sun (never occluded) and emission; unlit
// materials (KHR_materials_unlit) show their albedo as it is. Pixels without geometry show the map itself. Every view is produced here, so that a split view can put any two side by side:
// fs_display writes what the screen and PNG files show (tone-mapped sRGB for lit views; AO, normals and
// depth as their values in 8 bits), fs_linear writes the lit views' linear radiance for EXR files.
// Compiled after common.wgsl (AoUniform, samples_at_depth) and lighting.wgsl (Shade, the irradiance).

// struct Shade and the lighting are in lighting.wgsl, composed in front.

// The sky's colour in the grey views (sRGB; `files::output::SKY_IN_GREY_VIEWS` is the same).
const SKY_IN_GREY_VIEWS: vec3<f32> = vec3<f32>(0.32, 0.38, 0.5);

// The views' constants (VIEW_LIT, VIEW_AO, ...) come from their one declaration (`declare_views!` in
// crates/viewer/src/model/view.rs), composed in front of this file.

// Set per pipeline (`Renderer::render` keeps one per combination): the view shown left of the split (or
// everywhere), the view right of it, and whether the image is split. As constants they let the compiler drop
// every view but the one a pixel shows, which made the lit view's shading about a quarter faster on
// lavapipe than branching on the block's fields.
override LEFT_VIEW: u32 = 0u;
override RIGHT_VIEW: u32 = 0u;
override SPLIT: bool = false;
// `ao_filtered_tex` holds the half-resolution filtered AO (`half_resolution`), brought to full size here
// with the upsample's own weights instead of by a pass of its own.
override HALF_AO: bool = false;
// The G-buffer has an emission target (`emission_tex`): the scene has emissive materials.
override EMISSION: bool = false;
// The G-buffer has a shading-normal target (`shading_normal_tex`): the scene has normal maps.
override NORMAL_MAP: bool = false;
// The scene has see-through surfaces, drawn into `layer_tex` (blend.wgsl), which the lit views composite.
override LAYER: bool = false;
// The lit frame's settings (`baked_ao`, `specular_occlusion`, `multibounce`): how the baked occlusion
// meets the screen-space AO (0 off, 1 multiply, 2 min), and the two corrections.
override BAKED_AO: u32 = 2u;
override SPECULAR_OCCLUSION: bool = true;
override MULTIBOUNCE: bool = false;

@group(0) @binding(0) var<storage, read> shade: Shade;
@group(0) @binding(1) var<storage, read> u: AoUniform;
@group(0) @binding(2) var depth_tex: texture_2d<f32>;
@group(0) @binding(3) var normal_tex: texture_2d<f32>;
@group(0) @binding(4) var albedo_tex: texture_2d<f32>;
@group(0) @binding(5) var ao_raw_tex: texture_2d<f32>;
@group(0) @binding(6) var ao_filtered_tex: texture_2d<f32>;
@group(0) @binding(7) var env_tex: texture_2d<f32>;
@group(0) @binding(8) var env_sampler: sampler;
// The raw estimate where the filter read it: at half resolution the half-size image (`shade.half_raw`),
// else the same texture as `ao_raw_tex`. Only the health view's filter mark reads it.
@group(0) @binding(9) var ao_raw_half_tex: texture_2d<f32>;
// Accumulation's history (first channel 2n + A for a history of n frames; a white stand-in when nothing
// accumulates), for the history view.
@group(0) @binding(10) var history_tex: texture_2d<f32>;
// Emitted radiance, written by the G-buffer only when `EMISSION` is set.
@group(0) @binding(11) var emission_tex: texture_2d<f32>;
// The normal-mapped normal, view space, where a material has a normal map (zero elsewhere); written by
// the G-buffer only when `NORMAL_MAP` is set. The lit views shade with it; the AO keeps the G-buffer's.
@group(0) @binding(12) var shading_normal_tex: texture_2d<f32>;
// The see-through layer (rgb: the radiance its surfaces add; a: the share of what lies behind them that
// they let through), G-buffer sized; read only with `LAYER`.
@group(0) @binding(13) var layer_tex: texture_2d<f32>;
// The split sum's BRDF table: (A, B) at (n.v, perceptual roughness).
@group(0) @binding(14) var brdf_table: texture_2d<f32>;
// The G-buffer's material, packed (`material_at`).
@group(0) @binding(15) var material_tex: texture_2d<u32>;
@group(0) @binding(16) var table_sampler: sampler;

// What every pixel reads of the `Shade` block, handed from the vertex shader to the fragments as flat
// varyings. On lavapipe a storage-buffer read in a fragment shader costs per pixel about what a texture
// read does, and the lit view read fifteen of them: as varyings, the lit view's shading of the built-in
// scene at 640x360 went from 40 to 5 ms (docs/performance.md). The sky's rarer reads stay in the block.
struct Constants {
    @builtin(position) position: vec4<f32>,
    // world_from_view's rotation columns.
    @location(0) @interpolate(flat) view_x: vec4<f32>,
    @location(1) @interpolate(flat) view_y: vec4<f32>,
    @location(2) @interpolate(flat) view_z: vec4<f32>,
    @location(3) @interpolate(flat) sun_direction: vec4<f32>,
    @location(4) @interpolate(flat) sun_color: vec4<f32>,
    // The guard band in pixels, the exposure, the split's x, the depth scale.
    @location(5) @interpolate(flat) misc: vec4<f32>,
    @location(6) @interpolate(flat) sh0: vec4<f32>,
    @location(7) @interpolate(flat) sh1: vec4<f32>,
    @location(8) @interpolate(flat) sh2: vec4<f32>,
    @location(9) @interpolate(flat) sh3: vec4<f32>,
    @location(10) @interpolate(flat) sh4: vec4<f32>,
    @location(11) @interpolate(flat) sh5: vec4<f32>,
    @location(12) @interpolate(flat) sh6: vec4<f32>,
    @location(13) @interpolate(flat) sh7: vec4<f32>,
    @location(14) @interpolate(flat) sh8: vec4<f32>,
    // The principal point and 1 / focal length in pixels, for the sky's view rays; 1 / focal is 0 in an
    // orthographic view, whose rays all run along the view axis.
    @location(15) @interpolate(flat) camera: vec4<f32>,
}

// The fragment's copy of the constants, set first thing by each fragment entry point.
var<private> k: Constants;

@vertex
fn vs_main(@builtin(vertex_index) i: u32) -> Constants {
    let uv = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u));
    let m = shade.world_from_view;
    return Constants(
        vec4<f32>(uv * 2.0 - 1.0, 0.0, 1.0),
        m[0], m[1], m[2],
        shade.sun_direction,
        shade.sun_color,
        vec4<f32>(f32(shade.guard_band_px), shade.exposure, shade.split_x, shade.depth_scale),
        shade.sh[0], shade.sh[1], shade.sh[2], shade.sh[3], shade.sh[4], shade.sh[5], shade.sh[6], shade.sh[7], shade.sh[8],
        vec4<f32>(shade.center_px, select(shade.inv_focal_px, vec2<f32>(0.0), shade.orthographic != 0u)),
    );
}

fn view_to_world(v: vec3<f32>) -> vec3<f32> {
    return k.view_x.xyz * v.x + k.view_y.xyz * v.y + k.view_z.xyz * v.z;
}

fn irradiance(n: vec3<f32>) -> vec3<f32> {
    return sh_irradiance(array<vec4<f32>, 9>(k.sh0, k.sh1, k.sh2, k.sh3, k.sh4, k.sh5, k.sh6, k.sh7, k.sh8), n);
}

fn environment(d: vec3<f32>) -> vec3<f32> {
    return textureSampleLevel(env_tex, env_sampler, equirect_uv(d), 0.0).rgb;
}

// The G-buffer's material at pixel `g`: metallic, perceptual roughness, baked occlusion, sqrt(F0 of a
// dielectric).
fn material_at(g: vec2<i32>) -> vec4<f32> {
    return unpack4x8unorm(textureLoad(material_tex, g, 0).r);
}

// The world-space unit vector from the surface at G-buffer pixel `g` towards the camera.
fn towards_camera(g: vec2<i32>) -> vec3<f32> {
    let v = (vec2<f32>(g) + vec2<f32>(0.5) - k.camera.xy) * k.camera.zw;
    return -view_to_world(normalize(vec3<f32>(v.x, -v.y, -1.0)));
}

// Khronos PBR Neutral tone mapping: leaves colours below 0.8 nearly untouched, compresses highlights.
fn tone_map(c: vec3<f32>) -> vec3<f32> {
    let start = 0.76;
    let desat = 0.15;
    let x = min(c.r, min(c.g, c.b));
    let offset = select(0.04, x - 6.25 * x * x, x < 0.08);
    var color = c - offset;
    let peak = max(color.r, max(color.g, color.b));
    if peak < start {
        return color;
    }
    let d = 1.0 - start;
    let new_peak = 1.0 - d * d / (peak + d - start);
    color *= new_peak / peak;
    let g = 1.0 - 1.0 / (desat * (peak - new_peak) + 1.0);
    return mix(color, vec3<f32>(new_peak), g);
}

fn srgb_to_linear(c: vec3<f32>) -> vec3<f32> {
    let lo = c / 12.92;
    let hi = pow((c + 0.055) / 1.055, vec3<f32>(2.4));
    return select(hi, lo, c <= vec3<f32>(0.04045));
}

// The filtered AO at AO pixel `p` with geometry (depth `depth`, G-buffer normal `n_view`).
fn filtered_ao(p: vec2<i32>, depth: f32, n_view: vec3<f32>) -> f32 {
    if HALF_AO {
        return upsampled_ao(ao_filtered_tex, p, depth, upsample_normal(n_view));
    }
    return textureLoad(ao_filtered_tex, p, 0).r;
}

struct Evaluated {
    value: vec3<f32>,
    is_radiance: bool,
}

// The radiance of a lit view (`view`: lit, lit with the baked AO alone, or environment only) at output
// pixel `p`, G-buffer pixel `g`, before the see-through layer: the sky where there is no geometry.
fn lit_radiance(view: u32, p: vec2<i32>, g: vec2<i32>, depth: f32, geometry: bool, n_view: vec3<f32>) -> vec3<f32> {
    if !geometry {
        return environment(-towards_camera(g));
    }
    var n_shade = n_view;
    if NORMAL_MAP {
        let mapped = textureLoad(shading_normal_tex, g, 0).xyz;
        if dot(mapped, mapped) > 0.25 {
            n_shade = mapped;
        }
    }
    let n = normalize(view_to_world(n_shade));
    let surface = textureLoad(albedo_tex, g, 0);
    // Unlit materials (albedo alpha 0) show their base colour, neither lit nor occluded.
    if surface.a < 0.5 {
        return surface.rgb;
    }
    let mat = material_at(g);
    let m = Pbr(surface.rgb, mat.r, mat.g, mat.a * mat.a);
    let v = towards_camera(g);
    let n_dot_v = clamp(dot(n, v), 1.0e-4, 1.0);
    let ambient = environment_light(m, n, v, n_dot_v, irradiance(n), env_tex, env_sampler, brdf_table, table_sampler);
    // The ambient light's visibility: the screen-space AO met with the baked occlusion (lit), the baked
    // occlusion alone (lit-baked), none (environment only, which has no sun either).
    var ao = 1.0;
    var sun = vec3<f32>(0.0);
    if view == VIEW_LIT {
        ao = combined_ao(filtered_ao(p, depth, n_view), mat.b, BAKED_AO);
    } else if view == VIEW_LIT_BAKED {
        ao = mat.b;
    }
    if view != VIEW_ENV_ONLY {
        sun = sun_light(m, n, v, k.sun_direction, k.sun_color.rgb);
    }
    var ao_diffuse = vec3<f32>(ao);
    if MULTIBOUNCE {
        ao_diffuse = multibounce(ao, m.base_color * (1.0 - m.metallic));
    }
    var ao_specular = 1.0;
    if SPECULAR_OCCLUSION {
        ao_specular = specular_occlusion(n_dot_v, ao, m.roughness);
    }
    var radiance = shade_surface(ambient, ao_diffuse, ao_specular, sun);
    // Emitted light is neither lit nor occluded.
    if EMISSION {
        radiance += textureLoad(emission_tex, g, 0).rgb;
    }
    return radiance;
}

// `radiance` seen through the see-through layer at G-buffer pixel `g` (blend.wgsl): what the layer's
// surfaces add, plus what they let through of it.
fn through_layer(g: vec2<i32>, radiance: vec3<f32>) -> vec3<f32> {
    if LAYER {
        let layer = textureLoad(layer_tex, g, 0);
        return layer.rgb + layer.a * radiance;
    }
    return radiance;
}

// The value of `view` at output pixel `p`: radiance for lit views, the raw quantity for the others.
fn evaluate(view: u32, p: vec2<i32>) -> Evaluated {
    let g = p + vec2<i32>(i32(k.misc.x));
    let depth = textureLoad(depth_tex, g, 0).r;
    let geometry = is_geometry(depth);
    let n_view = textureLoad(normal_tex, g, 0).xyz;
    switch view {
        case VIEW_LIT, VIEW_ENV_ONLY, VIEW_LIT_BAKED: {
            return Evaluated(through_layer(g, lit_radiance(view, p, g, depth, geometry, n_view)), true);
        }
        case VIEW_BAKED_AO: {
            var baked = 1.0;
            if geometry {
                baked = material_at(g).b;
            }
            return Evaluated(vec3<f32>(baked), false);
        }
        case VIEW_AO: {
            var ao = 1.0;
            if geometry {
                ao = filtered_ao(p, depth, n_view);
            }
            return Evaluated(vec3<f32>(ao), false);
        }
        case VIEW_AO_RAW: {
            return Evaluated(vec3<f32>(textureLoad(ao_raw_tex, p, 0).r), false);
        }
        case VIEW_NORMALS: {
            return Evaluated(n_view, false);
        }
        case VIEW_DEPTH: {
            return Evaluated(vec3<f32>(select(0.0, depth, geometry)), false);
        }
        case VIEW_HEALTH: {
            return Evaluated(health(depth, n_view, p), false);
        }
        case VIEW_HISTORY: {
            if !geometry {
                return Evaluated(vec3<f32>(0.0), false);
            }
            // The history is the AO image's size or, at half resolution, half of it.
            let q = p * vec2<i32>(textureDimensions(history_tex)) / vec2<i32>(textureDimensions(ao_raw_tex));
            let n = floor(0.5 * textureLoad(history_tex, q, 0).r);
            // Shaded by the surface's facing, so objects of one history length stand apart.
            let facing = 0.55 + 0.45 * clamp(n_view.z * inverseSqrt(max(dot(n_view, n_view), 1e-12)), 0.0, 1.0);
            if !(n > 0.0) {
                return Evaluated(facing * vec3<f32>(0.05, 0.08, 0.3), false);
            }
            let full = clamp((n - 1.0) / max(f32(u.temporal_frames) - 1.0, 1.0), 0.0, 1.0);
            return Evaluated(facing * mix(vec3<f32>(0.9, 0.15, 0.1), vec3<f32>(0.2, 0.85, 0.3), full), false);
        }
        case VIEW_LOD, default: {
            // Shader LOD map: the share of the maximum sample count this pixel evaluates.
            var share = 0.0;
            if geometry && u.samples > 0u {
                share = f32(samples_at_depth(u, depth)) / f32(u.samples);
            }
            return Evaluated(vec3<f32>(share), false);
        }
    }
}

// Numerical health: where the estimate works near a numerical limit, one colour per pixel for the first
// condition that holds, in this order. Magenta: a NaN, infinite or negative depth, or a zero or non-finite
// normal, which the estimate treats as open. Red: the screen radius was clamped. Blue: epsilon is larger
// than the squared distance to the nearest sample pixel, so it dominates the denominator there. Yellow:
// 16-bit depth steps exceed the bias. Green: shader LOD dropped samples. Orange: the reconstruction filter
// keeps none of the pixel's four nearest neighbours (each is stopped by an edge weight), so the filter
// cannot lower its noise. Dim grey, lighter where the surface faces the camera so that the geometry
// reads: none of these.
fn health(depth: f32, n: vec3<f32>, p: vec2<i32>) -> vec3<f32> {
    let n_len_sq = dot(n, n);
    let depth_bad = !(depth > 0.0 && depth < 3.0e38) && depth != 0.0;
    let normal_bad = depth > 0.0 && !(n_len_sq > 1.0e-12 && n_len_sq < 1.0e30);
    if depth_bad || normal_bad {
        return vec3<f32>(1.0, 0.0, 1.0);
    }
    if !is_geometry(depth) {
        return vec3<f32>(0.0);
    }
    if radius_px_at(u, depth) > u.max_radius_px {
        return vec3<f32>(1.0, 0.15, 0.1);
    }
    var pixel_size = depth * u.inv_focal_px.y;
    if u.orthographic != 0u {
        pixel_size = u.inv_focal_px.y;
    }
    if u.epsilon > pixel_size * pixel_size {
        return vec3<f32>(0.15, 0.3, 1.0);
    }
    if u.depth_f16 != 0u && 0.5 * exp2(floor(log2(depth)) - 10.0) > u.bias * depth {
        return vec3<f32>(1.0, 0.9, 0.1);
    }
    if samples_at_depth(u, depth) < u.samples {
        return vec3<f32>(0.1, 0.9, 0.2);
    }
    // At half resolution the filter ran on the half-size image, with the parameters in `u`: the pixel is
    // marked where its half texel is.
    let q = select(p, p >> vec2<u32>(1u), shade.half_raw != 0u);
    if u.filter_radius > 0 && u.samples > 0u && filter_isolated(q) {
        return vec3<f32>(1.0, 0.55, 0.1);
    }
    return vec3<f32>(0.15 + 0.15 * clamp(n.z * inverseSqrt(n_len_sq), 0.0, 1.0));
}

// Whether the filter's edge weight stops all four nearest neighbours of pixel `p` of the image the filter
// read (see `health`; `ao_core::cpu::filter_isolated` on the CPU).
fn filter_isolated(p: vec2<i32>) -> bool {
    let size = vec2<i32>(textureDimensions(ao_raw_half_tex));
    let centre = textureLoad(ao_raw_half_tex, p, 0);
    // A half texel on no surface (the full pixel is a sliver the half image missed): the filter leaves it
    // at 1 and the upsample takes its neighbours instead, so its neighbours do not count.
    if !is_geometry(centre.y) {
        return false;
    }
    for (var k = 0; k < 4; k++) {
        let axis = select(vec2<i32>(0, 1), vec2<i32>(1, 0), k < 2);
        let j = select(1, -1, k % 2 == 1);
        let t = p + axis * j;
        if any(t < vec2<i32>(0)) || any(t >= size) {
            continue;
        }
        let tap = textureLoad(ao_raw_half_tex, t, 0);
        if is_geometry(tap.y) && filter_edge(u, u.filter_surface != 0u, filter_centre(u, p, centre, axis), tap, j) > 0.0 {
            return false;
        }
    }
    return true;
}

fn view_at(p: vec2<i32>) -> u32 {
    if SPLIT && f32(p.x) + 0.5 >= k.misc.z {
        return RIGHT_VIEW;
    }
    return LEFT_VIEW;
}

@fragment
fn fs_display(input: Constants) -> @location(0) vec4<f32> {
    k = input;
    let frag = input.position;
    let p = vec2<i32>(frag.xy);
    // A one-pixel divider where the split view changes sides.
    if SPLIT && abs(frag.x - k.misc.z) < 0.5 {
        return vec4<f32>(1.0, 0.85, 0.2, 1.0);
    }
    let view = view_at(p);
    let e = evaluate(view, p);
    if e.is_radiance {
        return vec4<f32>(tone_map(e.value * k.misc.y), 1.0);
    }
    // In the grey views the sky has a colour of its own, so a silhouette against it does not vanish into
    // an unoccluded white (a saved grey file writes it as white: `files::output::png_bytes`).
    let grey_view = view == VIEW_AO || view == VIEW_AO_RAW || view == VIEW_LOD || view == VIEW_BAKED_AO;
    if grey_view && !is_geometry(textureLoad(depth_tex, p + vec2<i32>(i32(k.misc.x)), 0).r) {
        return vec4<f32>(srgb_to_linear(SKY_IN_GREY_VIEWS), 1.0);
    }
    // The target is sRGB: decode first so the stored 8-bit value is the quantity itself.
    var shown = e.value;
    if view == VIEW_NORMALS {
        shown = 0.5 + 0.5 * e.value;
    } else if view == VIEW_HEALTH || view == VIEW_HISTORY {
        shown = e.value;
    } else if view == VIEW_DEPTH {
        shown = e.value * k.misc.w;
    }
    return vec4<f32>(srgb_to_linear(clamp(shown, vec3<f32>(0.0), vec3<f32>(1.0))), 1.0);
}

@fragment
fn fs_linear(input: Constants) -> @location(0) vec4<f32> {
    k = input;
    let p = vec2<i32>(input.position.xy);
    return vec4<f32>(evaluate(view_at(p), p).value, 1.0);
}
