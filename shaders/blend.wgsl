// See-through (glTF BLEND) surfaces, composed after gbuffer.wgsl and lighting.wgsl: the G-buffer's vertex
// stage, material bindings and `surface`, lit as the lit views light an opaque surface (the metal/roughness
// material under the environment's diffuse and specular light and the sun, with the normal map where
// there is one, plus emission), never occluded: glass
// neither receives ambient obscurance nor casts it, and the AO passes never see it. Drawn after the
// G-buffer against its depth (tested, not written), back to front, into a layer whose colour is the
// accumulated radiance and whose alpha the light still let through: each surface blends as
// colour = alpha c + (1 - alpha) colour, left = (1 - alpha) left, so that the shading's lit pixel is
// layer.rgb + layer.a x (the opaque surface behind), which is Porter and Duff's over for the whole stack.

@group(2) @binding(0) var<uniform> shade: Shade;
@group(2) @binding(1) var env_tex: texture_2d<f32>;
@group(2) @binding(2) var env_sampler: sampler;
@group(2) @binding(3) var brdf_table: texture_2d<f32>;
@group(2) @binding(4) var table_sampler: sampler;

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
    // Towards the camera: from the surface to the eye, or along the view axis in an orthographic view.
    var v_view = -normalize(in.view_position);
    if shade.orthographic != 0u {
        v_view = vec3<f32>(0.0, 0.0, 1.0);
    }
    let v = normalize((shade.world_from_view * vec4<f32>(v_view, 0.0)).xyz);
    let m = Pbr(s.color.rgb, s.metallic, s.roughness, material.specular_f0);
    let n_dot_v = clamp(dot(n, v), 1.0e-4, 1.0);
    let ambient = environment_light(m, n, v, n_dot_v, sh_irradiance(shade.sh, n), env_tex, env_sampler, brdf_table, table_sampler);
    let sun = sun_light(m, n, v, shade.sun_direction, shade.sun_color.rgb);
    let radiance = shade_surface(ambient, vec3<f32>(1.0), 1.0, sun) + s.emitted;
    return vec4<f32>(radiance, alpha);
}
