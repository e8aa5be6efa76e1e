// A renderer's own buffers brought to what the AO passes read (ao_core::Ao): its hardware depth made linear
// (`linearize`), and view-space normals rebuilt from that depth where the renderer has none (`normals`).
// Stand-alone: the uniform is declared here, written by ao_core::gpu::ao::InputUniform.

struct InputUniform {
    // The projection matrix's clip z and w rows on view-space z: hardware depth d = (z_c z + z_t) / (w_c z + w_t).
    z_c: f32,
    z_t: f32,
    w_c: f32,
    w_t: f32,
    // The pixel mapping of ao_core::Projection.
    focal_px: vec2<f32>,
    center_px: vec2<f32>,
    // The hardware depth the renderer clears to: no geometry there (1 standard, 0 reversed Z).
    clear_depth: f32,
    orthographic: u32,
    _pad: vec2<u32>,
}

@group(0) @binding(0) var<uniform> u: InputUniform;
@group(0) @binding(1) var hardware_depth: texture_depth_2d;
@group(0) @binding(2) var linear_out: texture_storage_2d<r32float, write>;

fn is_geometry(depth: f32) -> bool {
    return depth > 0.0 && depth < 3.0e38;
}

// Linear depth (positive distance along -z) from hardware depth d: z solves d (w_c z + w_t) = z_c z + z_t,
// so depth = -z = (d w_t - z_t) / (d w_c - z_c).
// 0 where there is no geometry: the clear value, or a depth outside (0, +inf).
@compute @workgroup_size(8, 8, 1)
fn linearize(@builtin(global_invocation_id) id: vec3<u32>) {
    let size = textureDimensions(linear_out);
    if id.x >= size.x || id.y >= size.y {
        return;
    }
    let c = vec2<i32>(id.xy);
    let d = textureLoad(hardware_depth, c, 0);
    var depth = 0.0;
    if d != u.clear_depth {
        depth = (d * u.w_t - u.z_t) / (d * u.w_c - u.z_c);
    }
    if !is_geometry(depth) {
        depth = 0.0;
    }
    textureStore(linear_out, c, vec4<f32>(depth, 0.0, 0.0, 0.0));
}
