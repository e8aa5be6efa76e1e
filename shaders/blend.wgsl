// See-through (glTF BLEND) surfaces, composed after gbuffer.wgsl and lighting.wgsl: the G-buffer's vertex
// stage, material bindings and `surface`, lit as the lit views light an opaque surface (the environment's
// irradiance and the sun, with the normal map where there is one, plus emission), never occluded: glass
// neither receives ambient obscurance nor casts it, and the AO passes never see it. Drawn after the
// G-buffer against its depth (tested, not written), back to front, into a layer whose colour is the
// accumulated radiance and whose alpha the light still let through: each surface blends as
// colour = alpha c + (1 - alpha) colour, left = (1 - alpha) left, so that the shading's lit pixel is
// layer.rgb + layer.a x (the opaque surface behind), which is Porter and Duff's over for the whole stack.

@group(2) @binding(0) var<uniform> shade: Shade;

@fragment
fn fs_blend(in: VertexOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    let s = surface(in);
    let alpha = clamp(s.color.a, 0.0, 1.0);
    // Unlit materials show their base colour as it is.
    if material.unlit != 0u {
        return vec4<f32>(s.color.rgb, alpha);
    }
    let g = write_gbuffer(in, front, s);
    var n_view = g.normal.xyz;
    if dot(g.shading_normal.xyz, g.shading_normal.xyz) > 0.25 {
        n_view = g.shading_normal.xyz;
    }
    if !(dot(n_view, n_view) > 0.0) {
        n_view = vec3<f32>(0.0, 0.0, 1.0);
    }
    let n = normalize((shade.world_from_view * vec4<f32>(n_view, 0.0)).xyz);
    let radiance = lambert(s.color.rgb, sh_irradiance(shade.sh, n), 1.0, n, shade.sun_direction, shade.sun_color.rgb) + s.emitted;
    return vec4<f32>(radiance, alpha);
}
