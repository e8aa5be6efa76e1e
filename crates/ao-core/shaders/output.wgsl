// The AO the caller samples (ao_core::Ao): the reconstructed AO texel's A written into a render target of
// the caller's format (R8Unorm, R16Float or R32Float), the same size.

@group(0) @binding(0) var ao_in: texture_2d<f32>;

@vertex
fn fullscreen(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    // One triangle over the whole target.
    let uv = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u));
    return vec4<f32>(uv * 2.0 - 1.0, 0.0, 1.0);
}

@fragment
fn copy_ao(@builtin(position) at: vec4<f32>) -> @location(0) vec4<f32> {
    let a = textureLoad(ao_in, vec2<i32>(at.xy), 0).r;
    return vec4<f32>(a, a, a, 1.0);
}
