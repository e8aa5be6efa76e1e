// The floor a full-screen pass cannot go below on an adapter: each invocation reads one texel of the
// linear depth and writes one texel of the AO format, at the AO image's size, in the estimate's workgroup
// shape. `ao-viewer bench` reports every pass as a multiple of it.

@group(0) @binding(0) var floor_in: texture_2d<f32>;
@group(0) @binding(1) var floor_out: texture_storage_2d<rgba32float, write>;

@compute @workgroup_size(8, 8, 1)
fn floor_pass(@builtin(global_invocation_id) id: vec3<u32>) {
    let size = textureDimensions(floor_out);
    if id.x >= size.x || id.y >= size.y {
        return;
    }
    let v = textureLoad(floor_in, vec2<i32>(id.xy), 0).r;
    textureStore(floor_out, vec2<i32>(id.xy), vec4<f32>(v, 0.0, 0.0, 1.0));
}
