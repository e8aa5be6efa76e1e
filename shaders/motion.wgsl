// Surface motion pass, for accumulating over a scene that moves: every pixel of the guard-banded image
// gets how far the surface it shows moved since the last frame, this frame's point minus the last one's,
// in this frame's view space (what `ao_core::gpu::Moves::surfaces` reads). It draws the scene's triangles
// with each vertex's world position now and at the pose before, and keeps only the fragment the G-buffer
// kept: the depth test is `Equal` against the G-buffer's depth, the clip position computed as the
// G-buffer's `vs_main` computes it. Pixels without geometry, or with none drawn, stay 0.

struct Camera {
    clip_from_world: mat4x4<f32>,
    view_from_world: mat4x4<f32>,
}

@group(0) @binding(0) var<uniform> camera: Camera;

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) moved: vec3<f32>,
}

@vertex
fn vs_main(@location(0) position: vec3<f32>, @location(6) previous: vec3<f32>) -> VertexOut {
    var out: VertexOut;
    out.clip = camera.clip_from_world * vec4<f32>(position, 1.0);
    out.moved = (camera.view_from_world * vec4<f32>(position - previous, 0.0)).xyz;
    return out;
}

@fragment
fn fs_main(v: VertexOut) -> @location(0) vec4<f32> {
    return vec4<f32>(v.moved, 0.0);
}
