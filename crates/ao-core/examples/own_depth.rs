//! A renderer of its own, in a few lines of plain wgpu: it draws a floor and three boxes into its own
//! `Depth32Float` depth buffer (reversed Z, infinite far plane), hands that buffer and its projection
//! matrix to `ao_core::Ao` with no normals (they are rebuilt from depth), and writes the AO it gets back
//! as a grey PNG.
//!
//!     cargo run --release -p ao-core --example own_depth -- [OUT.png]

use ao_core::{Ao, AoFrame, AoParams, OutputFormat};
use glam::{Mat4, Vec3};

/// The view's size.
pub const SIZE: (u32, u32) = (640, 360);

/// The camera: above and in front of the boxes, looking at the floor between them.
pub fn matrices() -> (Mat4, Mat4) {
    let view = Mat4::look_at_rh(Vec3::new(0.0, 3.2, 6.0), Vec3::new(0.0, 0.3, 0.0), Vec3::Y);
    let projection = Mat4::perspective_infinite_reverse_rh(50f32.to_radians(), SIZE.0 as f32 / SIZE.1 as f32, 0.1);
    (view, projection)
}

/// The boxes, as (centre, half size), all resting on the floor y = 0.
pub const BOXES: [([f32; 3], [f32; 3]); 3] = [([-1.6, 0.5, 0.0], [0.5, 0.5, 0.5]), ([0.4, 0.35, -0.4], [0.6, 0.35, 0.35]), ([1.8, 0.8, 0.6], [0.3, 0.8, 0.3])];

/// World-space triangles: a 16 m floor and the boxes.
fn triangles() -> Vec<[f32; 3]> {
    let quad = |a: Vec3, b: Vec3, c: Vec3, d: Vec3| [a, b, c, a, c, d].map(|v| v.to_array());
    let mut out: Vec<[f32; 3]> = quad(Vec3::new(-8.0, 0.0, -8.0), Vec3::new(-8.0, 0.0, 8.0), Vec3::new(8.0, 0.0, 8.0), Vec3::new(8.0, 0.0, -8.0)).to_vec();
    for (c, h) in BOXES {
        let (c, h) = (Vec3::from(c), Vec3::from(h));
        let corner = |x: f32, y: f32, z: f32| c + h * Vec3::new(x, y, z);
        for (a, b, cc, d) in [
            (corner(-1., 1., -1.), corner(-1., 1., 1.), corner(1., 1., 1.), corner(1., 1., -1.)),
            (corner(-1., -1., 1.), corner(1., -1., 1.), corner(1., 1., 1.), corner(-1., 1., 1.)),
            (corner(1., -1., -1.), corner(-1., -1., -1.), corner(-1., 1., -1.), corner(1., 1., -1.)),
            (corner(1., -1., 1.), corner(1., -1., -1.), corner(1., 1., -1.), corner(1., 1., 1.)),
            (corner(-1., -1., -1.), corner(-1., -1., 1.), corner(-1., 1., 1.), corner(-1., 1., -1.)),
        ] {
            out.extend(quad(a, b, cc, d));
        }
    }
    out
}

const DEPTH_ONLY: &str = "
struct Camera { clip_from_world: mat4x4<f32> }
@group(0) @binding(0) var<uniform> camera: Camera;
@vertex fn vs(@location(0) p: vec3<f32>) -> @builtin(position) vec4<f32> {
    return camera.clip_from_world * vec4<f32>(p, 1.0);
}";

/// Draws the scene's depth, runs the AO on it and returns the R8 AO image, row by row.
pub fn render(device: &wgpu::Device, queue: &wgpu::Queue) -> Result<Vec<u8>, Box<dyn std::error::Error>> {
    use wgpu::util::DeviceExt;
    let (w, h) = SIZE;
    let (view, projection) = matrices();

    // The renderer's own depth pass.
    let depth = device.create_texture(&wgpu::TextureDescriptor {
        label: Some("depth"),
        size: wgpu::Extent3d { width: w, height: h, depth_or_array_layers: 1 },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Depth32Float,
        // TEXTURE_BINDING so the AO passes can read it.
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
        view_formats: &[],
    });
    let vertices = triangles();
    let vertex_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: None,
        contents: bytemuck::cast_slice(&vertices),
        usage: wgpu::BufferUsages::VERTEX,
    });
    let camera = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: None,
        contents: bytemuck::cast_slice(&(projection * view).to_cols_array()),
        usage: wgpu::BufferUsages::UNIFORM,
    });
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor { label: None, source: wgpu::ShaderSource::Wgsl(DEPTH_ONLY.into()) });
    let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("depth_only"),
        layout: None,
        vertex: wgpu::VertexState {
            module: &module,
            entry_point: Some("vs"),
            compilation_options: Default::default(),
            buffers: &[Some(wgpu::VertexBufferLayout {
                array_stride: 12,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &wgpu::vertex_attr_array![0 => Float32x3],
            })],
        },
        primitive: wgpu::PrimitiveState::default(),
        depth_stencil: Some(wgpu::DepthStencilState {
            format: wgpu::TextureFormat::Depth32Float,
            depth_write_enabled: Some(true),
            // Reversed Z: nearer is larger.
            depth_compare: Some(wgpu::CompareFunction::Greater),
            stencil: Default::default(),
            bias: Default::default(),
        }),
        multisample: Default::default(),
        fragment: None,
        multiview_mask: None,
        cache: None,
    });
    let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: None,
        layout: &pipeline.get_bind_group_layout(0),
        entries: &[wgpu::BindGroupEntry { binding: 0, resource: camera.as_entire_binding() }],
    });
    let mut encoder = device.create_command_encoder(&Default::default());
    {
        let depth_view = depth.create_view(&Default::default());
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("depth_pass"),
            color_attachments: &[],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &depth_view,
                depth_ops: Some(wgpu::Operations { load: wgpu::LoadOp::Clear(AoFrame::REVERSED_Z_CLEAR), store: wgpu::StoreOp::Store }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &bind, &[]);
        pass.set_vertex_buffer(0, vertex_buffer.slice(..));
        pass.draw(0..vertices.len() as u32, 0..1);
    }

    // The AO: made once (kept between frames in a real renderer), recorded after the depth pass.
    let mut ao = Ao::new(device, w, h, OutputFormat::R8Unorm)?;
    let params = AoParams { radius: 0.6, ..AoParams::default() };
    let frame = AoFrame { depth: &depth, projection, clear_depth: AoFrame::REVERSED_Z_CLEAR, normals: None };
    ao.record(device, queue, &mut encoder, &frame, &params)?;

    // Read the AO back (rows padded to 256 bytes).
    let row = w.div_ceil(256) * 256;
    let readback = device.create_buffer(&wgpu::BufferDescriptor {
        label: None,
        size: u64::from(row * h),
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    encoder.copy_texture_to_buffer(
        ao.output().as_image_copy(),
        wgpu::TexelCopyBufferInfo { buffer: &readback, layout: wgpu::TexelCopyBufferLayout { offset: 0, bytes_per_row: Some(row), rows_per_image: None } },
        wgpu::Extent3d { width: w, height: h, depth_or_array_layers: 1 },
    );
    queue.submit([encoder.finish()]);
    readback.slice(..).map_async(wgpu::MapMode::Read, |_| {});
    device.poll(wgpu::PollType::wait_indefinitely())?;
    let mapped = readback.slice(..).get_mapped_range()?;
    Ok(mapped.chunks_exact(row as usize).flat_map(|r| r[..w as usize].to_vec()).collect())
}

/// The pixel where the world point `p` lands.
pub fn pixel_of(p: Vec3) -> (u32, u32) {
    let (view, projection) = matrices();
    let ndc = (projection * view).project_point3(p);
    (((ndc.x + 1.0) * 0.5 * SIZE.0 as f32) as u32, ((1.0 - ndc.y) * 0.5 * SIZE.1 as f32) as u32)
}

#[allow(dead_code)]
fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args().nth(1).unwrap_or_else(|| "ao_own_depth.png".into());
    // Any wgpu device will do; this one finds a GPU or Mesa's lavapipe.
    let ctx = ao_core::gpu::GpuContext::new_headless()?;
    let ao = render(&ctx.device, &ctx.queue)?;
    image::GrayImage::from_raw(SIZE.0, SIZE.1, ao).ok_or("size")?.save(&out)?;
    println!("{out}: AO of {}x{} from a Depth32Float buffer, normals rebuilt from depth, on {}", SIZE.0, SIZE.1, ctx.adapter_description());
    Ok(())
}
