//! The frame: G-buffer pass (`shaders/gbuffer.wgsl`), the ao-core passes, and the shading pass
//! (`shaders/shade.wgsl`), into our own textures. Each view runs only the passes it needs: AO views skip
//! the shading, the raw AO view also skips the filter, and normals and depth views stop after the G-buffer.

use anyhow::{Context, Result};
use ao_core::gpu::{AoInputs, AoPasses, AoTargets, GpuContext, GpuTimer};
use ao_core::AoParams;
use bytemuck::{Pod, Zeroable};
use glam::Mat4;
use wgpu::util::DeviceExt;

use crate::camera::Camera;
use crate::scene::{Scene, WorldVertex};

pub const GBUFFER_WGSL: &str = include_str!("../../../shaders/gbuffer.wgsl");
pub const SHADE_WGSL: &str = include_str!("../../../shaders/shade.wgsl");

const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
const LINEAR_DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Float;
const NORMAL_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
const ALBEDO_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
const LIT_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;

/// What a frame shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum View {
    /// Environment light x albedo x filtered AO.
    Lit,
    /// Filtered AO.
    Ao,
    /// The raw estimate, before reconstruction.
    AoRaw,
    /// View-space normals.
    Normals,
    /// Linear view-space depth.
    Depth,
}

impl View {
    pub fn name(self) -> &'static str {
        match self {
            View::Lit => "lit",
            View::Ao => "ao",
            View::AoRaw => "ao-raw",
            View::Normals => "normals",
            View::Depth => "depth",
        }
    }
    fn needs_ao(self) -> bool {
        matches!(self, View::Lit | View::Ao | View::AoRaw)
    }
    fn needs_filter(self) -> bool {
        matches!(self, View::Lit | View::Ao)
    }
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub struct CameraUniform {
    pub clip_from_world: [[f32; 4]; 4],
    pub view_from_world: [[f32; 4]; 4],
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub struct ShadeUniform {
    pub world_from_view: [[f32; 4]; 4],
    pub sky_zenith: [f32; 4],
    pub sky_horizon: [f32; 4],
    pub ground: [f32; 4],
    pub inv_focal_px: [f32; 2],
    pub center_px: [f32; 2],
    pub guard_band_px: u32,
    pub use_ao: u32,
    pub _pad: [u32; 2],
}

/// The scene's triangles in world space on the GPU.
pub struct GpuScene {
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    index_count: u32,
    pub triangles: usize,
    pub bounds: crate::scene::Bounds,
}

impl GpuScene {
    pub fn new(device: &wgpu::Device, scene: &Scene) -> Self {
        let (vertices, indices) = scene.world_geometry();
        let vertex_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("scene_vertices"),
            contents: bytemuck::cast_slice(&vertices),
            usage: wgpu::BufferUsages::VERTEX,
        });
        let index_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("scene_indices"),
            contents: bytemuck::cast_slice(&indices),
            usage: wgpu::BufferUsages::INDEX,
        });
        Self {
            vertices: vertex_buffer,
            indices: index_buffer,
            index_count: indices.len() as u32,
            triangles: indices.len() / 3,
            bounds: scene.bounds(),
        }
    }
}

/// The size-dependent textures of a frame.
pub struct FrameTargets {
    pub width: u32,
    pub height: u32,
    pub guard_band_px: u32,
    depth: wgpu::Texture,
    pub linear_depth: wgpu::Texture,
    pub normal: wgpu::Texture,
    pub albedo: wgpu::Texture,
    pub ao: AoTargets,
    pub lit: wgpu::Texture,
}

fn target(device: &wgpu::Device, label: &str, w: u32, h: u32, format: wgpu::TextureFormat, usage: wgpu::TextureUsages) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d { width: w, height: h, depth_or_array_layers: 1 },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage,
        view_formats: &[],
    })
}

impl FrameTargets {
    pub fn new(device: &wgpu::Device, width: u32, height: u32, guard_band_px: u32) -> Self {
        let (gw, gh) = (width + 2 * guard_band_px, height + 2 * guard_band_px);
        let attach = wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_SRC;
        Self {
            width,
            height,
            guard_band_px,
            depth: target(device, "gbuffer_depth", gw, gh, DEPTH_FORMAT, wgpu::TextureUsages::RENDER_ATTACHMENT),
            linear_depth: target(device, "gbuffer_linear_depth", gw, gh, LINEAR_DEPTH_FORMAT, attach),
            normal: target(device, "gbuffer_normal", gw, gh, NORMAL_FORMAT, attach),
            albedo: target(device, "gbuffer_albedo", gw, gh, ALBEDO_FORMAT, attach),
            ao: AoTargets::new(device, width, height),
            lit: target(device, "shade_lit", width, height, LIT_FORMAT, attach),
        }
    }
}

/// Pipelines and uniforms of the whole frame.
pub struct Renderer {
    pub ctx: GpuContext,
    gbuffer_pipeline: wgpu::RenderPipeline,
    camera_buffer: wgpu::Buffer,
    camera_bind_group: wgpu::BindGroup,
    shade_pipeline: wgpu::RenderPipeline,
    shade_layout: wgpu::BindGroupLayout,
    shade_buffer: wgpu::Buffer,
    pub ao: AoPasses,
    pub timer: GpuTimer,
}

/// The sky of the procedural environment, linear RGB.
pub const SKY_ZENITH: [f32; 4] = [0.50, 0.68, 1.00, 1.0];
pub const SKY_HORIZON: [f32; 4] = [0.95, 0.95, 0.92, 1.0];
pub const GROUND: [f32; 4] = [0.30, 0.27, 0.24, 1.0];

fn view(texture: &wgpu::Texture) -> wgpu::TextureView {
    texture.create_view(&wgpu::TextureViewDescriptor::default())
}

fn color_target(format: wgpu::TextureFormat) -> Option<wgpu::ColorTargetState> {
    Some(wgpu::ColorTargetState { format, blend: None, write_mask: wgpu::ColorWrites::ALL })
}

fn attachment(view: &wgpu::TextureView) -> Option<wgpu::RenderPassColorAttachment<'_>> {
    Some(wgpu::RenderPassColorAttachment {
        view,
        depth_slice: None,
        resolve_target: None,
        ops: wgpu::Operations { load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT), store: wgpu::StoreOp::Store },
    })
}

impl Renderer {
    /// Builds every pipeline; a device that rejects one gives an error naming it.
    pub fn new(ctx: GpuContext) -> Result<Self> {
        let ao = AoPasses::new(&ctx.device)?;
        let built = ao_core::gpu::validated(&ctx.device, "building the G-buffer and shading pipelines", || Self::build(&ctx))?;
        let (gbuffer_pipeline, camera_buffer, camera_bind_group, shade_pipeline, shade_layout, shade_buffer) = built;
        let timer = GpuTimer::new(&ctx.device, &ctx.queue, ctx.timestamps, 8);
        Ok(Self { ctx, gbuffer_pipeline, camera_buffer, camera_bind_group, shade_pipeline, shade_layout, shade_buffer, ao, timer })
    }

    #[allow(clippy::type_complexity)]
    fn build(ctx: &GpuContext) -> (wgpu::RenderPipeline, wgpu::Buffer, wgpu::BindGroup, wgpu::RenderPipeline, wgpu::BindGroupLayout, wgpu::Buffer) {
        let device = &ctx.device;
        let camera_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("gbuffer_bind_group_layout"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX,
                ty: wgpu::BindingType::Buffer { ty: wgpu::BufferBindingType::Uniform, has_dynamic_offset: false, min_binding_size: None },
                count: None,
            }],
        });
        let camera_buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("gbuffer_camera"),
            size: std::mem::size_of::<CameraUniform>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let camera_bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("gbuffer_bind_group"),
            layout: &camera_layout,
            entries: &[wgpu::BindGroupEntry { binding: 0, resource: camera_buffer.as_entire_binding() }],
        });
        let gbuffer_module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("gbuffer_shader"),
            source: wgpu::ShaderSource::Wgsl(GBUFFER_WGSL.into()),
        });
        let gbuffer_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("gbuffer_pipeline_layout"),
            bind_group_layouts: &[Some(&camera_layout)],
            immediate_size: 0,
        });
        let gbuffer_pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("gbuffer_pipeline"),
            layout: Some(&gbuffer_layout),
            vertex: wgpu::VertexState {
                module: &gbuffer_module,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: std::mem::size_of::<WorldVertex>() as u64,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x4],
                })],
            },
            primitive: wgpu::PrimitiveState { cull_mode: None, ..Default::default() },
            depth_stencil: Some(wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Greater),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module: &gbuffer_module,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &[color_target(LINEAR_DEPTH_FORMAT), color_target(NORMAL_FORMAT), color_target(ALBEDO_FORMAT)],
            }),
            multiview_mask: None,
            cache: None,
        });

        let tex = |binding| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Texture {
                sample_type: wgpu::TextureSampleType::Float { filterable: false },
                view_dimension: wgpu::TextureViewDimension::D2,
                multisampled: false,
            },
            count: None,
        };
        let shade_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("shade_bind_group_layout"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Buffer { ty: wgpu::BufferBindingType::Uniform, has_dynamic_offset: false, min_binding_size: None },
                    count: None,
                },
                tex(1),
                tex(2),
                tex(3),
                tex(4),
            ],
        });
        let shade_module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("shade_shader"),
            source: wgpu::ShaderSource::Wgsl(SHADE_WGSL.into()),
        });
        let shade_pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("shade_pipeline_layout"),
            bind_group_layouts: &[Some(&shade_layout)],
            immediate_size: 0,
        });
        let shade_pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("shade_pipeline"),
            layout: Some(&shade_pipeline_layout),
            vertex: wgpu::VertexState {
                module: &shade_module,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[],
            },
            primitive: Default::default(),
            depth_stencil: None,
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module: &shade_module,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &[color_target(LIT_FORMAT)],
            }),
            multiview_mask: None,
            cache: None,
        });
        let shade_buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("shade_uniform"),
            size: std::mem::size_of::<ShadeUniform>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        (gbuffer_pipeline, camera_buffer, camera_bind_group, shade_pipeline, shade_layout, shade_buffer)
    }

    /// Renders one frame of `view` into `targets` and returns the GPU time of each pass that ran, in ms.
    /// Without timestamp queries each pass is submitted alone and timed on the CPU, which includes
    /// submission overhead.
    pub fn render(
        &mut self,
        scene: &GpuScene,
        camera: &Camera,
        params: &AoParams,
        view_kind: View,
        targets: &FrameTargets,
    ) -> Result<Vec<(&'static str, f64)>> {
        params.validate()?;
        let scope = self.ctx.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let result = self.record_and_submit(scene, camera, params, view_kind, targets);
        if let Some(e) = pollster::block_on(scope.pop()) {
            anyhow::bail!("GPU validation while rendering the {} view: {}", view_kind.name(), e.to_string().replace('\n', " "));
        }
        result
    }

    fn record_and_submit(
        &mut self,
        scene: &GpuScene,
        camera: &Camera,
        params: &AoParams,
        view_kind: View,
        targets: &FrameTargets,
    ) -> Result<Vec<(&'static str, f64)>> {
        let device = &self.ctx.device;
        let queue = &self.ctx.queue;
        let (w, h, g) = (targets.width, targets.height, targets.guard_band_px);
        anyhow::ensure!(g == params.guard_band_px, "frame targets have a guard band of {g} px, parameters ask for {}", params.guard_band_px);
        let (near, far) = camera.near_far(&scene.bounds);
        let view_from_world = camera.view_from_world();
        let clip_from_world = camera.clip_from_view(w, h, g, near, far) * view_from_world;
        queue.write_buffer(
            &self.camera_buffer,
            0,
            bytemuck::bytes_of(&CameraUniform {
                clip_from_world: clip_from_world.to_cols_array_2d(),
                view_from_world: view_from_world.to_cols_array_2d(),
            }),
        );
        let projection = camera.projection(w, h, g);
        let timed = self.timer.enabled();
        let mut cpu_times = Vec::new();
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("frame") });

        // G-buffer.
        {
            let (depth_view, lin, nrm, alb) = (view(&targets.depth), view(&targets.linear_depth), view(&targets.normal), view(&targets.albedo));
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("gbuffer_pass"),
                color_attachments: &[attachment(&lin), attachment(&nrm), attachment(&alb)],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &depth_view,
                    depth_ops: Some(wgpu::Operations { load: wgpu::LoadOp::Clear(0.0), store: wgpu::StoreOp::Discard }),
                    stencil_ops: None,
                }),
                timestamp_writes: self.timer.render_pass("gbuffer"),
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&self.gbuffer_pipeline);
            pass.set_bind_group(0, &self.camera_bind_group, &[]);
            pass.set_vertex_buffer(0, scene.vertices.slice(..));
            pass.set_index_buffer(scene.indices.slice(..), wgpu::IndexFormat::Uint32);
            if scene.index_count > 0 {
                pass.draw_indexed(0..scene.index_count, 0, 0..1);
            }
        }
        if !timed {
            encoder = submit_timed(device, queue, encoder, "gbuffer", &mut cpu_times)?;
        }

        if view_kind.needs_ao() {
            let inputs = AoInputs { depth: &targets.linear_depth, normal: &targets.normal, projection };
            self.ao.record_estimate(device, queue, &mut encoder, &inputs, &targets.ao, params, &mut self.timer)?;
            if !timed {
                let label = if params.samples == 0 { "ao_clear" } else { "ao_estimate" };
                encoder = submit_timed(device, queue, encoder, label, &mut cpu_times)?;
            }
            if view_kind.needs_filter() && ao_core::gpu::filter_runs(params) {
                self.ao.record_filter(device, &mut encoder, &targets.ao, params, &mut self.timer);
                if !timed {
                    encoder = submit_timed(device, queue, encoder, "ao_filter", &mut cpu_times)?;
                }
            }
        }

        if view_kind == View::Lit {
            let world_from_view: Mat4 = view_from_world.inverse();
            queue.write_buffer(
                &self.shade_buffer,
                0,
                bytemuck::bytes_of(&ShadeUniform {
                    world_from_view: world_from_view.to_cols_array_2d(),
                    sky_zenith: SKY_ZENITH,
                    sky_horizon: SKY_HORIZON,
                    ground: GROUND,
                    inv_focal_px: [1.0 / projection.focal_px[0], 1.0 / projection.focal_px[1]],
                    center_px: projection.center_px,
                    guard_band_px: g,
                    use_ao: 1,
                    _pad: [0; 2],
                }),
            );
            let ao_view = view(targets.ao.filtered(params));
            let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("shade_bind_group"),
                layout: &self.shade_layout,
                entries: &[
                    wgpu::BindGroupEntry { binding: 0, resource: self.shade_buffer.as_entire_binding() },
                    wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::TextureView(&view(&targets.linear_depth)) },
                    wgpu::BindGroupEntry { binding: 2, resource: wgpu::BindingResource::TextureView(&view(&targets.normal)) },
                    wgpu::BindGroupEntry { binding: 3, resource: wgpu::BindingResource::TextureView(&view(&targets.albedo)) },
                    wgpu::BindGroupEntry { binding: 4, resource: wgpu::BindingResource::TextureView(&ao_view) },
                ],
            });
            let lit = view(&targets.lit);
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("shade_pass"),
                color_attachments: &[attachment(&lit)],
                depth_stencil_attachment: None,
                timestamp_writes: self.timer.render_pass("shade"),
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&self.shade_pipeline);
            pass.set_bind_group(0, &bind_group, &[]);
            pass.draw(0..3, 0..1);
        }
        self.timer.resolve(&mut encoder);
        if timed {
            queue.submit([encoder.finish()]);
            Ok(self.timer.read(device)?)
        } else {
            if view_kind == View::Lit {
                submit_timed(device, queue, encoder, "shade", &mut cpu_times)?;
            }
            Ok(cpu_times)
        }
    }
}

fn submit_timed(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    encoder: wgpu::CommandEncoder,
    label: &'static str,
    times: &mut Vec<(&'static str, f64)>,
) -> Result<wgpu::CommandEncoder> {
    let start = std::time::Instant::now();
    queue.submit([encoder.finish()]);
    device.poll(wgpu::PollType::wait_indefinitely()).context("waiting for the GPU")?;
    times.push((label, start.elapsed().as_secs_f64() * 1e3));
    Ok(device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("frame") }))
}
