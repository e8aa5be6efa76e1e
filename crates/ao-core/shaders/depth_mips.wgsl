// One level of the linear-depth pyramid the estimate reads distant samples from (`depth_mips`, after SAO,
// McGuire, Mara and Luebke 2012): each texel takes one texel of the level below, on a rotated grid, (2x +
// (y & 1 ^ 1), 2y + (x & 1 ^ 1)). A point sample keeps depths that exist in the scene, where an average
// across a silhouette would invent a surface between the two; the grid's rotation keeps the chosen texels
// from lining up across levels. `ao_core::cpu::depth_pyramid` builds the same levels.

@group(0) @binding(0) var mip_src: texture_2d<f32>;
@group(0) @binding(1) var mip_dst: texture_storage_2d<r32float, write>;

@compute @workgroup_size(8, 8, 1)
fn downsample(@builtin(global_invocation_id) id: vec3<u32>) {
    if any(id.xy >= textureDimensions(mip_dst)) {
        return;
    }
    let p = vec2<i32>(id.xy);
    // Clamped where a side of 1 stays 1.
    let s = min(2 * p + vec2<i32>((p.y & 1) ^ 1, (p.x & 1) ^ 1), vec2<i32>(textureDimensions(mip_src)) - vec2<i32>(1));
    textureStore(mip_dst, p, vec4<f32>(textureLoad(mip_src, s, 0).r, 0.0, 0.0, 0.0));
}
