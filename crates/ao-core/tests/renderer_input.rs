//! `Ao`, the passes fed with a renderer's own buffers: hardware depth (standard and reversed Z, finite and
//! infinite far planes, perspective and orthographic) made linear gives the AO of the linear G-buffer, and
//! normals rebuilt from depth match their f64 twin and, on planes, the true normals.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod support;

use ao_core::cpu::{self, AoImage, GBuffer};
use ao_core::gpu::{read_texture_f32, AoPasses, GpuContext, GpuGBuffer};
use ao_core::{Ao, AoFrame, AoParams, DepthProjection, Method, OutputFormat, Projection};
use glam::Mat4;
use support::*;

/// The depth conventions a renderer uses, each a matrix for the scene's projection and its clear value.
fn conventions(p: &Projection, w: u32, h: u32) -> Vec<(&'static str, Mat4, f32)> {
    let (near, far) = (0.05, 1.0e4);
    if p.orthographic {
        let [fx, fy] = p.focal_px;
        let [cx, cy] = p.center_px;
        let (l, r, b, t) = (-cx / fx, (w as f32 - cx) / fx, -(h as f32 - cy) / fy, cy / fy);
        return vec![
            // An orthographic depth is linear in d: a far plane as far as a perspective one's would spend
            // f32's precision on empty space.
            ("orthographic, standard Z", Mat4::orthographic_rh(l, r, b, t, -1.0, 100.0), AoFrame::STANDARD_Z_CLEAR),
            ("orthographic, reversed Z", Mat4::orthographic_rh(l, r, b, t, 100.0, -1.0), AoFrame::REVERSED_Z_CLEAR),
        ];
    }
    let fov = 2.0 * (0.5 * h as f32 / p.focal_px[1]).atan();
    let aspect = w as f32 / h as f32;
    vec![
        ("standard Z", Mat4::perspective_rh(fov, aspect, near, far), AoFrame::STANDARD_Z_CLEAR),
        ("reversed Z", Mat4::perspective_rh(fov, aspect, far, near), AoFrame::REVERSED_Z_CLEAR),
        ("standard Z, infinite far", Mat4::perspective_infinite_rh(fov, aspect, near), AoFrame::STANDARD_Z_CLEAR),
        ("reversed Z, infinite far", Mat4::perspective_infinite_reverse_rh(fov, aspect, near), AoFrame::REVERSED_Z_CLEAR),
    ]
}

/// Draws `gbuffer`'s linear depth into a depth texture of `format` through `m`, as a renderer's own pass
/// would leave it: a full-screen triangle writing `frag_depth`, the clear value where there is no geometry.
fn hardware_depth(ctx: &GpuContext, gbuffer: &GBuffer, m: Mat4, clear: f32, format: wgpu::TextureFormat) -> wgpu::Texture {
    let device = &ctx.device;
    let uploaded = GpuGBuffer::upload(device, &ctx.queue, gbuffer);
    let dp = DepthProjection::from_matrix(m, gbuffer.width, gbuffer.height).unwrap();
    let source = format!(
        "@group(0) @binding(0) var linear: texture_2d<f32>;
         @vertex fn vs(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {{
             let uv = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u));
             return vec4<f32>(uv * 2.0 - 1.0, 0.0, 1.0);
         }}
         @fragment fn fs(@builtin(position) at: vec4<f32>) -> @builtin(frag_depth) f32 {{
             let depth = textureLoad(linear, vec2<i32>(at.xy), 0).r;
             if !(depth > 0.0 && depth < 3.0e38) {{ discard; }}
             let z = -depth;
             return ({:?} * z + {:?}) / ({:?} * z + {:?});
         }}",
        dp.z_c, dp.z_t, dp.w_c, dp.w_t
    );
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor { label: Some("depth_writer"), source: wgpu::ShaderSource::Wgsl(source.into()) });
    let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("depth_writer"),
        layout: None,
        vertex: wgpu::VertexState { module: &module, entry_point: Some("vs"), compilation_options: Default::default(), buffers: &[] },
        primitive: wgpu::PrimitiveState::default(),
        depth_stencil: Some(wgpu::DepthStencilState {
            format,
            depth_write_enabled: Some(true),
            depth_compare: Some(wgpu::CompareFunction::Always),
            stencil: Default::default(),
            bias: Default::default(),
        }),
        multisample: Default::default(),
        fragment: Some(wgpu::FragmentState { module: &module, entry_point: Some("fs"), compilation_options: Default::default(), targets: &[] }),
        multiview_mask: None,
        cache: None,
    });
    let depth = device.create_texture(&wgpu::TextureDescriptor {
        label: Some("renderer_depth"),
        size: wgpu::Extent3d { width: gbuffer.width, height: gbuffer.height, depth_or_array_layers: 1 },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
        view_formats: &[],
    });
    let linear_view = uploaded.depth.create_view(&Default::default());
    let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: None,
        layout: &pipeline.get_bind_group_layout(0),
        entries: &[wgpu::BindGroupEntry { binding: 0, resource: wgpu::BindingResource::TextureView(&linear_view) }],
    });
    let depth_view = depth.create_view(&Default::default());
    let mut encoder = device.create_command_encoder(&Default::default());
    {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("depth_writer"),
            color_attachments: &[],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &depth_view,
                depth_ops: Some(wgpu::Operations { load: wgpu::LoadOp::Clear(clear), store: wgpu::StoreOp::Store }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &bind, &[]);
        pass.draw(0..3, 0..1);
    }
    ctx.queue.submit([encoder.finish()]);
    depth
}

/// Runs `ao` on the frame and reads its R32Float output.
fn run_ao(ctx: &GpuContext, ao: &mut Ao, frame: &AoFrame<'_>, params: &AoParams) -> AoImage {
    let mut encoder = ctx.device.create_command_encoder(&Default::default());
    ao.record(&ctx.device, &ctx.queue, &mut encoder, frame, params).unwrap();
    ctx.queue.submit([encoder.finish()]);
    let (width, height) = ao.size();
    let values = read_texture_f32(&ctx.device, &ctx.queue, ao.output()).unwrap().into_iter().map(f64::from).collect();
    AoImage { width, height, values }
}

#[test]
fn projection_matrices_give_the_pixel_mapping_and_depth_both_ways() {
    let p = Projection::symmetric(160, 90, 50f32.to_radians());
    let m = Mat4::perspective_rh(50f32.to_radians(), 160.0 / 90.0, 0.1, 50.0);
    let dp = DepthProjection::from_matrix(m, 160, 90).unwrap();
    for (a, b) in dp.projection.focal_px.iter().zip(p.focal_px).chain(dp.projection.center_px.iter().zip(p.center_px)) {
        assert!((a - b).abs() < 1e-3, "{dp:?} against {p:?}");
    }
    for depth in [0.1, 0.5, 3.0, 49.0] {
        let back = dp.linear(dp.hardware(depth), 1.0);
        assert!((back - depth).abs() < 1e-9 * depth, "{depth} -> {} -> {back}", dp.hardware(depth));
    }
    // An off-centre frustum moves the principal point the way the matrix moves the image.
    let off = Mat4::frustum_rh_gl_free(-0.05, 0.15, -0.05, 0.05, 0.1, 50.0);
    let dp = DepthProjection::from_matrix(off, 200, 100).unwrap();
    let seen = dp.projection.project([0.0, 0.0, -1.0]);
    assert!((seen[0] - 50.0).abs() < 1e-3 && (seen[1] - 50.0).abs() < 1e-3, "{seen:?}");
    // A left-handed matrix looks down +z: refused by name.
    let err = DepthProjection::from_matrix(Mat4::perspective_lh(1.0, 1.0, 0.1, 10.0), 64, 64).unwrap_err().to_string();
    assert!(err.contains("clip w"), "{err}");
}

/// The same frustum as `Mat4::frustum_rh_gl` with wgpu's 0..1 clip z (glam has no right-handed free one).
trait Frustum {
    fn frustum_rh_gl_free(l: f32, r: f32, b: f32, t: f32, n: f32, f: f32) -> Mat4;
}
impl Frustum for Mat4 {
    fn frustum_rh_gl_free(l: f32, r: f32, b: f32, t: f32, n: f32, f: f32) -> Mat4 {
        Mat4::from_cols(
            glam::vec4(2.0 * n / (r - l), 0.0, 0.0, 0.0),
            glam::vec4(0.0, 2.0 * n / (t - b), 0.0, 0.0),
            glam::vec4((r + l) / (r - l), (t + b) / (t - b), f / (n - f), -1.0),
            glam::vec4(0.0, 0.0, n * f / (n - f), 0.0),
        )
    }
}

#[test]
fn hardware_depth_gives_the_ao_of_the_linear_gbuffer() {
    let Some(ctx) = gpu() else { return };
    let passes = AoPasses::new(&ctx.device).unwrap();
    let (w, h) = (96, 64);
    let mut ao = Ao::new(&ctx.device, w, h, OutputFormat::R32Float).unwrap();
    let mut worst = std::collections::BTreeMap::new();
    let mut failures = Vec::new();
    for method in [Method::Alchemy, Method::Gtao] {
        let params = AoParams { guard_band_px: 0, method, ..AoParams::default() };
        for (name, gbuffer, projection) in scenes(w, h, 0) {
            let (_, expected) = run_gpu(&ctx, &passes, &gbuffer, projection, &params);
            let normals = GpuGBuffer::upload(&ctx.device, &ctx.queue, &gbuffer).normal;
            for (convention, m, clear) in conventions(&projection, w, h) {
                for format in [wgpu::TextureFormat::Depth32Float, wgpu::TextureFormat::Depth24Plus] {
                    let depth = hardware_depth(&ctx, &gbuffer, m, clear, format);
                    let frame = AoFrame { depth: &depth, projection: m, clear_depth: clear, normals: Some(&normals) };
                    let got = run_ao(&ctx, &mut ao, &frame, &params);
                    let (max, mean, at) = difference(&got, &expected);
                    // The renderer's buffer rounds depths before the passes see them: reversed Z in 32 bits keeps
                    // them closest (the GPU-against-CPU bounds), standard Z loses more far away, and 24 bits
                    // more again, at a few pixels where a sample sits on the edge of a test.
                    let reversed = clear == AoFrame::REVERSED_Z_CLEAR;
                    let class = match (format, reversed) {
                        (wgpu::TextureFormat::Depth32Float, true) => "Depth32Float, reversed Z",
                        (wgpu::TextureFormat::Depth32Float, false) => "Depth32Float, standard Z",
                        _ => "Depth24Plus",
                    };
                    let (max_bound, mean_bound) = match class {
                        "Depth32Float, reversed Z" => (2e-3, 2e-4),
                        "Depth32Float, standard Z" => (5e-3, 2e-4),
                        _ => (0.1, 5e-4),
                    };
                    let entry = worst.entry(class).or_insert((0.0f64, 0.0f64));
                    *entry = (entry.0.max(max), entry.1.max(mean));
                    if max > max_bound || mean > mean_bound {
                        failures.push(format!("{method} {name}, {convention}, {format:?}: max {max:.2e} at {at}, mean {mean:.2e}"));
                    }
                }
            }
        }
    }
    eprintln!("worst (max, mean) |Ao from hardware depth - AoPasses on linear depth|: {worst:?}");
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn normals_from_depth_match_their_twin_and_the_planes() {
    let Some(ctx) = gpu() else { return };
    let (w, h) = (96, 64);
    let mut ao = Ao::new(&ctx.device, w, h, OutputFormat::R32Float).unwrap();
    let params = AoParams::default();
    for (name, gbuffer, projection) in scenes(w, h, 0) {
        for (convention, m, clear) in conventions(&projection, w, h).into_iter().take(1) {
            let depth = hardware_depth(&ctx, &gbuffer, m, clear, wgpu::TextureFormat::Depth32Float);
            let frame = AoFrame { depth: &depth, projection: m, clear_depth: clear, normals: None };
            run_ao(&ctx, &mut ao, &frame, &params);
            let linear = read_texture_f32(&ctx.device, &ctx.queue, ao.linear_depth()).unwrap();
            let gpu_normals = read_half_rgba(&ctx, ao.normals_from_depth());
            let dp = DepthProjection::from_matrix(m, w, h).unwrap();
            let twin = cpu::input::normals_from_depth(&linear, w, h, &dp.projection);
            let mut off = 0;
            for (i, (g, c)) in gpu_normals.iter().zip(&twin).enumerate() {
                let d = (0..3).map(|k| (g[k] - c[k]).abs()).fold(0.0f32, f32::max);
                if d > 2e-3 {
                    off += 1;
                    assert!(off <= (w * h / 200) as usize, "{name} {convention}: pixel {i} gpu {g:?} cpu {c:?} (and {off} more)");
                }
            }
            if name.starts_with("plane") {
                // Away from the image's edge a plane's rebuilt normal is its true one.
                let truth = &gbuffer.normal;
                let inner = (2..h - 2).flat_map(|y| (2..w - 2).map(move |x| (y * w + x) as usize));
                let worst = inner.map(|i| (0..3).map(|k| (twin[i][k] - truth[i][k]).abs()).fold(0.0f32, f32::max)).fold(0.0, f32::max);
                assert!(worst < 2e-3, "{name}: rebuilt normals differ from the plane's by {worst}");
            }
        }
    }
}

/// An Rgba16Float texture read back as xyz.
fn read_half_rgba(ctx: &GpuContext, texture: &wgpu::Texture) -> Vec<[f32; 3]> {
    ao_core::gpu::read_texture_rgba(&ctx.device, &ctx.queue, texture).unwrap().into_iter().map(|t| [t[0], t[1], t[2]]).collect()
}

/// `Ao` keeps its bind groups between frames: the output still follows the filter switched off and on
/// again, and a depth texture the renderer brings in place of the last one.
#[test]
fn kept_bind_groups_follow_the_filter_and_the_depth_texture() {
    let Some(ctx) = gpu() else { return };
    let (w, h) = (96, 64);
    let mut ao = Ao::new(&ctx.device, w, h, OutputFormat::R32Float).unwrap();
    let scenes = scenes(w, h, 0);
    let (_, corner, projection) = &scenes[1];
    let (_, sphere, _) = &scenes[2];
    let m = Mat4::perspective_rh(2.0 * (0.5 * h as f32 / projection.focal_px[1]).atan(), w as f32 / h as f32, 0.05, 100.0);
    let filtered = AoParams { guard_band_px: 0, ..AoParams::default() };
    let raw = AoParams { filter_width: 1, ..filtered };
    assert!(ao_core::gpu::filter_runs(&filtered) && !ao_core::gpu::filter_runs(&raw));
    let depths = [corner, sphere].map(|g| hardware_depth(&ctx, g, m, AoFrame::STANDARD_Z_CLEAR, wgpu::TextureFormat::Depth32Float));
    let differ = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
    let mut outputs = Vec::new();
    for (depth, params) in [(&depths[0], &filtered), (&depths[0], &raw), (&depths[0], &filtered), (&depths[1], &filtered)] {
        let frame = AoFrame { depth, projection: m, clear_depth: AoFrame::STANDARD_Z_CLEAR, normals: None };
        let got = run_ao(&ctx, &mut ao, &frame, params).values;
        let target = ao.targets().filtered(params);
        let expected: Vec<f64> = read_texture_f32(&ctx.device, &ctx.queue, target).unwrap().into_iter().map(f64::from).collect();
        let off = differ(&got, &expected);
        assert!(off < 1e-6, "frame {}: the output is not the pass it should copy ({off})", outputs.len());
        outputs.push(got);
    }
    assert!(differ(&outputs[0], &outputs[1]) > 1e-3, "the filter made no difference");
    assert!(differ(&outputs[0], &outputs[2]) < 1e-6, "the same frame twice differs");
    assert!(differ(&outputs[0], &outputs[3]) > 1e-3, "another depth texture gave the same AO");
}
