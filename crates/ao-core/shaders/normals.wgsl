// View-space normals rebuilt from linear depth (ao_core::Ao, for a renderer without a normal buffer).
// Composed after input.wgsl's uniform (the same InputUniform, binding 0).

@group(0) @binding(3) var linear_in: texture_2d<f32>;
@group(0) @binding(4) var normal_out: texture_storage_2d<rgba16float, write>;

fn is_geometry_n(depth: f32) -> bool {
    return depth > 0.0 && depth < 3.0e38;
}

fn position(c: vec2<i32>, depth: f32) -> vec3<f32> {
    let p = (vec2<f32>(c) + vec2<f32>(0.5) - u.center_px) / u.focal_px;
    if u.orthographic != 0u {
        return vec3<f32>(p.x, -p.y, -depth);
    }
    return vec3<f32>(p.x * depth, -p.y * depth, -depth);
}

fn depth_at(c: vec2<i32>, size: vec2<i32>) -> f32 {
    if c.x < 0 || c.y < 0 || c.x >= size.x || c.y >= size.y {
        return 0.0;
    }
    return textureLoad(linear_in, c, 0).r;
}

// The difference of positions along `step` on the side whose depth is nearer the centre's (across an edge
// the other side belongs to another surface); zero when neither neighbour has geometry.
fn tangent(c: vec2<i32>, p: vec3<f32>, depth: f32, step: vec2<i32>, size: vec2<i32>) -> vec3<f32> {
    let da = depth_at(c + step, size);
    let db = depth_at(c - step, size);
    let a = is_geometry_n(da);
    let b = is_geometry_n(db);
    if a && (!b || abs(da - depth) <= abs(db - depth)) {
        return position(c + step, da) - p;
    }
    if b {
        return p - position(c - step, db);
    }
    return vec3<f32>(0.0);
}

@compute @workgroup_size(8, 8, 1)
fn normals(@builtin(global_invocation_id) id: vec3<u32>) {
    let size = vec2<i32>(textureDimensions(normal_out));
    let c = vec2<i32>(id.xy);
    if c.x >= size.x || c.y >= size.y {
        return;
    }
    let depth = depth_at(c, size);
    if !is_geometry_n(depth) {
        textureStore(normal_out, c, vec4<f32>(0.0));
        return;
    }
    let p = position(c, depth);
    // Towards the eye: along -p in perspective, +z in an orthographic view.
    var eye = vec3<f32>(0.0, 0.0, 1.0);
    if u.orthographic == 0u {
        eye = normalize(-p);
    }
    // Columns grow to the right (+x), rows downwards (-y): (down) x (right) faces the eye.
    let n = cross(tangent(c, p, depth, vec2<i32>(0, 1), size), tangent(c, p, depth, vec2<i32>(1, 0), size));
    let len = length(n);
    var normal = eye;
    if len > 0.0 {
        normal = n / len;
        if dot(normal, eye) < 0.0 {
            normal = -normal;
        }
    }
    textureStore(normal_out, c, vec4<f32>(normal, 0.0));
}
