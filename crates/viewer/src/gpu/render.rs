//! The frame: G-buffer pass (`shaders/gbuffer.wgsl`), the ao-core passes, and the shading/display pass
//! (`shaders/shade.wgsl`), into our own textures. A frame runs only what its views need: the estimate only
//! for views that show AO, the filter only for views that show filtered AO, the lighting only for lit
//! pixels, and no display pass at all when the caller reads raw textures (EXR of AO, depth, normals).

use anyhow::{Context, Result};
use ao_core::gpu::{filter_runs, AoInputs, AoPasses, AoTargets, GpuContext, GpuTimer};
use ao_core::gpu::{Pass, PassTime};
use ao_core::AoParams;
use bytemuck::{Pod, Zeroable};
use wgpu::util::DeviceExt;

use crate::model::bounds::Bounds;
use crate::model::camera::Camera;
use crate::model::environment::{Environment, Lighting};
use crate::model::scene::{DrawRange, Scene, TextureImage, WorldVertex};
pub use crate::model::view::{View, ViewSpec};

pub const GBUFFER_WGSL: &str = include_str!("../../../../shaders/gbuffer.wgsl");
pub const SHADE_WGSL: &str = include_str!("../../../../shaders/shade.wgsl");

const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
const LINEAR_DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Float;
const NORMAL_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
const ALBEDO_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
/// `WorldVertex` as the G-buffer's vertex shader reads it (`VertexIn` in `shaders/gbuffer.wgsl`; a test
/// holds the locations, formats and offsets to both).
pub const VERTEX_ATTRIBUTES: [wgpu::VertexAttribute; 3] = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x2];

/// What the screen and PNG files show.
pub const DISPLAY_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
const LINEAR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;

/// What the frame's last pass writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Present {
    /// The 8-bit display texture (screen, PNG).
    Display,
    /// Linear float radiance (EXR of lit views).
    Linear,
    /// Nothing: the caller reads the AO, depth or normal textures themselves.
    None,
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub struct CameraUniform {
    pub clip_from_world: [[f32; 4]; 4],
    pub view_from_world: [[f32; 4]; 4],
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub struct MaterialUniform {
    pub base_color: [f32; 4],
    pub alpha_cutoff: f32,
    pub _pad: [u32; 3],
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub struct ShadeUniform {
    pub world_from_view: [[f32; 4]; 4],
    pub sh: [[f32; 4]; 9],
    pub sun_direction: [f32; 4],
    pub sun_color: [f32; 4],
    pub inv_focal_px: [f32; 2],
    pub center_px: [f32; 2],
    pub guard_band_px: u32,
    pub split_x: f32,
    pub exposure: f32,
    pub depth_scale: f32,
    pub _pad: [u32; 4],
}

/// The scene's triangles in world space on the GPU, with one bind group per material.
pub struct GpuScene {
    /// Tells uploads apart, for `Renderer::reuse`.
    id: u64,
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    draws: Vec<DrawRange>,
    materials: Vec<wgpu::BindGroup>,
    /// Per material: drawn with the alpha-mask pipeline.
    masked: Vec<bool>,
    /// Per material: both faces drawn.
    double_sided: Vec<bool>,
    pub triangles: usize,
    pub bounds: Bounds,
}

/// Box-filtered mip chain of an RGBA8 image (filtered in its stored encoding).
fn mip_chain(image: &TextureImage, max_size: u32) -> (u32, u32, Vec<Vec<u8>>) {
    let (mut w, mut h) = (image.width.max(1), image.height.max(1));
    let mut level = image.rgba8.clone();
    let halve = |data: &[u8], w: u32, h: u32| {
        let (w2, h2) = ((w / 2).max(1), (h / 2).max(1));
        let mut out = vec![0u8; (w2 * h2 * 4) as usize];
        for y in 0..h2 {
            for x in 0..w2 {
                for c in 0..4 {
                    let mut sum = 0u32;
                    for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                        let (sx, sy) = ((2 * x + dx).min(w - 1), (2 * y + dy).min(h - 1));
                        sum += u32::from(data[((sy * w + sx) * 4 + c) as usize]);
                    }
                    out[((y * w2 + x) * 4 + c) as usize] = ((sum + 2) / 4) as u8;
                }
            }
        }
        (w2, h2, out)
    };
    while w > max_size || h > max_size {
        let (w2, h2, next) = halve(&level, w, h);
        (w, h, level) = (w2, h2, next);
    }
    let (base_w, base_h) = (w, h);
    let mut levels = vec![level];
    while w > 1 || h > 1 {
        let (w2, h2, next) = halve(levels.last().map(Vec::as_slice).unwrap_or(&[]), w, h);
        levels.push(next);
        (w, h) = (w2, h2);
    }
    (base_w, base_h, levels)
}

fn upload_texture(device: &wgpu::Device, queue: &wgpu::Queue, image: &TextureImage) -> wgpu::Texture {
    let max = device.limits().max_texture_dimension_2d.min(4096);
    let (w, h, levels) = mip_chain(image, max);
    let texture = device.create_texture(&wgpu::TextureDescriptor {
        label: Some("scene_base_color_texture"),
        size: wgpu::Extent3d { width: w, height: h, depth_or_array_layers: 1 },
        mip_level_count: levels.len() as u32,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Rgba8UnormSrgb,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    for (mip, data) in levels.iter().enumerate() {
        let (mw, mh) = ((w >> mip).max(1), (h >> mip).max(1));
        queue.write_texture(
            wgpu::TexelCopyTextureInfo { texture: &texture, mip_level: mip as u32, origin: wgpu::Origin3d::ZERO, aspect: wgpu::TextureAspect::All },
            data,
            wgpu::TexelCopyBufferLayout { offset: 0, bytes_per_row: Some(mw * 4), rows_per_image: Some(mh) },
            wgpu::Extent3d { width: mw, height: mh, depth_or_array_layers: 1 },
        );
    }
    texture
}

impl GpuScene {
    pub fn new(renderer: &Renderer, scene: &Scene) -> Self {
        let (device, queue) = (&renderer.ctx.device, &renderer.ctx.queue);
        let geometry = scene.world_geometry();
        let vertices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("scene_vertices"),
            contents: bytemuck::cast_slice(&geometry.vertices),
            usage: wgpu::BufferUsages::VERTEX,
        });
        let indices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("scene_indices"),
            contents: bytemuck::cast_slice(&geometry.indices),
            usage: wgpu::BufferUsages::INDEX,
        });
        let textures: Vec<wgpu::TextureView> = scene.textures.iter().map(|t| upload_texture(device, queue, t).create_view(&Default::default())).collect();
        let materials = scene
            .materials
            .iter()
            .map(|m| {
                let uniform = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("scene_material_uniform"),
                    contents: bytemuck::bytes_of(&MaterialUniform { base_color: m.base_color, alpha_cutoff: m.alpha_cutoff.unwrap_or(-1.0), _pad: [0; 3] }),
                    usage: wgpu::BufferUsages::STORAGE,
                });
                let view = m.base_color_texture.and_then(|t| textures.get(t)).unwrap_or(&renderer.pipes.white_texture);
                device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("scene_material_bind_group"),
                    layout: &renderer.pipes.material_layout,
                    entries: &[
                        wgpu::BindGroupEntry { binding: 0, resource: uniform.as_entire_binding() },
                        wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::TextureView(view) },
                        wgpu::BindGroupEntry { binding: 2, resource: wgpu::BindingResource::Sampler(&renderer.pipes.material_sampler) },
                    ],
                })
            })
            .collect();
        let masked = scene.materials.iter().map(|m| m.alpha_cutoff.is_some()).collect();
        let double_sided = scene.materials.iter().map(|m| m.double_sided).collect();
        Self {
            id: next_id(),
            vertices,
            indices,
            draws: geometry.draws,
            materials,
            masked,
            double_sided,
            triangles: geometry.indices.len() / 3,
            bounds: scene.bounds(),
        }
    }
}

/// A number no other scene upload or set of targets has, so a frame can tell whether it draws into the
/// same targets from the same scene as the last one.
fn next_id() -> u64 {
    static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
    NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
}

/// The size-dependent textures of a frame.
pub struct FrameTargets {
    /// Tells sets of targets apart, for `Renderer::reuse`.
    id: u64,
    pub width: u32,
    pub height: u32,
    pub guard_band_px: u32,
    depth: wgpu::Texture,
    pub linear_depth: wgpu::Texture,
    pub normal: wgpu::Texture,
    pub albedo: wgpu::Texture,
    pub ao: AoTargets,
    pub display: wgpu::Texture,
    pub linear: wgpu::Texture,
}

fn target(device: &wgpu::Device, label: &str, w: u32, h: u32, format: wgpu::TextureFormat, usage: wgpu::TextureUsages) -> wgpu::Texture {
    // The display texture can also be viewed without sRGB decoding: egui samples textures as stored bytes.
    let view_formats: &[wgpu::TextureFormat] = if format == DISPLAY_FORMAT { &[wgpu::TextureFormat::Rgba8Unorm] } else { &[] };
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d { width: w, height: h, depth_or_array_layers: 1 },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage,
        view_formats,
    })
}

impl FrameTargets {
    /// A view of the display texture's stored bytes, as egui samples its textures.
    pub fn display_view_for_ui(&self) -> wgpu::TextureView {
        self.display.create_view(&wgpu::TextureViewDescriptor { format: Some(wgpu::TextureFormat::Rgba8Unorm), ..Default::default() })
    }

    pub fn new(device: &wgpu::Device, width: u32, height: u32, guard_band_px: u32) -> Self {
        let (gw, gh) = (width + 2 * guard_band_px, height + 2 * guard_band_px);
        let attach = wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_SRC;
        Self {
            id: next_id(),
            width,
            height,
            guard_band_px,
            depth: target(device, "gbuffer_depth", gw, gh, DEPTH_FORMAT, wgpu::TextureUsages::RENDER_ATTACHMENT),
            linear_depth: target(device, "gbuffer_linear_depth", gw, gh, LINEAR_DEPTH_FORMAT, attach),
            normal: target(device, "gbuffer_normal", gw, gh, NORMAL_FORMAT, attach),
            albedo: target(device, "gbuffer_albedo", gw, gh, ALBEDO_FORMAT, attach),
            ao: AoTargets::new(device, width, height),
            display: target(device, "shade_display", width, height, DISPLAY_FORMAT, attach),
            linear: target(device, "shade_linear", width, height, LINEAR_FORMAT, attach),
        }
    }
}

/// Pipelines, uniforms and the environment of the whole frame.
pub struct Renderer {
    pub ctx: GpuContext,
    pipes: Pipelines,
    env_texture: wgpu::TextureView,
    env_sh: [[f32; 4]; 9],
    pub environment_name: String,
    pub lighting: Lighting,
    pub ao: AoPasses,
    pub timer: GpuTimer,
    /// Keep the last frame's G-buffer when the scene, the targets and the camera are the same, its raw
    /// estimate when the estimate's parameters are the same too, and its filtered AO when all parameters
    /// are (the interactive viewer: dragging an AO slider re-runs only AO and shading, a filter slider only
    /// the filter and shading, the exposure or the view only the shading). Off for benchmarks and every
    /// headless use, which time or read each pass.
    pub reuse: bool,
    last_gbuffer: Option<GBufferKey>,
    /// The G-buffer and estimate parameters (`estimate_inputs`) the raw AO target holds.
    last_estimate: Option<(GBufferKey, AoParams)>,
    /// The G-buffer and parameters the filtered AO target holds.
    last_filter: Option<(GBufferKey, AoParams)>,
}

/// The parameters with the filter's own set to their defaults: what the raw estimate depends on.
fn estimate_inputs(p: &AoParams) -> AoParams {
    let d = AoParams::default();
    AoParams {
        filter_width: d.filter_width,
        filter_edges: d.filter_edges,
        filter_depth_sharpness: d.filter_depth_sharpness,
        filter_plane_sharpness: d.filter_plane_sharpness,
        filter_normal_sharpness: d.filter_normal_sharpness,
        filter_reach: d.filter_reach,
        ..*p
    }
}

/// What a G-buffer was made from.
#[derive(Clone, Copy, Debug, PartialEq)]
struct GBufferKey {
    scene: u64,
    targets: u64,
    clip_from_world: [[f32; 4]; 4],
    view_from_world: [[f32; 4]; 4],
}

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

/// A uniform buffer written each frame through the queue.
fn uniform_buffer(device: &wgpu::Device, label: &str, size: usize) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: size as u64,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

fn uniform_entry(binding: u32, visibility: wgpu::ShaderStages) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty: wgpu::BindingType::Buffer { ty: wgpu::BufferBindingType::Uniform, has_dynamic_offset: false, min_binding_size: None },
        count: None,
    }
}

/// Parameter blocks the fragment shaders branch on (the view, the light switch, the LOD and 16-bit switches)
/// are bound as read-only storage buffers, not uniform buffers: lavapipe (Mesa 22.3) specialises a shader on
/// uniform-buffer values that steer its control flow and leaks memory each time, 1.6 MB per frame in the
/// shading pass alone (see `ao_core::gpu::passes`). The shading pass also measured faster this way.
fn storage_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Buffer { ty: wgpu::BufferBindingType::Storage { read_only: true }, has_dynamic_offset: false, min_binding_size: None },
        count: None,
    }
}

fn texture_entry(binding: u32, filterable: bool) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Float { filterable },
            view_dimension: wgpu::TextureViewDimension::D2,
            multisampled: false,
        },
        count: None,
    }
}

fn sampler_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
        count: None,
    }
}

fn fullscreen_pipeline(
    device: &wgpu::Device,
    label: &str,
    layout: &wgpu::PipelineLayout,
    module: &wgpu::ShaderModule,
    entry: &str,
    format: wgpu::TextureFormat,
    constants: &[(&str, f64)],
) -> wgpu::RenderPipeline {
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(label),
        layout: Some(layout),
        vertex: wgpu::VertexState { module, entry_point: Some("vs_main"), compilation_options: Default::default(), buffers: &[] },
        primitive: Default::default(),
        depth_stencil: None,
        multisample: Default::default(),
        fragment: Some(wgpu::FragmentState {
            module,
            entry_point: Some(entry),
            compilation_options: wgpu::PipelineCompilationOptions { constants, ..Default::default() },
            targets: &[color_target(format)],
        }),
        multiview_mask: None,
        cache: None,
    })
}

/// Everything of the G-buffer and shading passes that does not change with the scene or the frame.
struct Pipelines {
    /// G-buffer pipelines by [alpha-masked][double-sided].
    gbuffer: [[wgpu::RenderPipeline; 2]; 2],
    camera_buffer: wgpu::Buffer,
    camera_bind_group: wgpu::BindGroup,
    material_layout: wgpu::BindGroupLayout,
    material_sampler: wgpu::Sampler,
    white_texture: wgpu::TextureView,
    shade_module: wgpu::ShaderModule,
    shade_pipeline_layout: wgpu::PipelineLayout,
    /// Shading pipelines by (linear output, left view, right view, split), built on first use.
    shade_pipelines: std::collections::HashMap<(bool, u32, u32, bool), wgpu::RenderPipeline>,
    shade_layout: wgpu::BindGroupLayout,
    shade_buffer: wgpu::Buffer,
    env_sampler: wgpu::Sampler,
}

fn build(ctx: &GpuContext) -> Pipelines {
    let device = &ctx.device;
    let camera_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("gbuffer_camera_layout"),
        entries: &[uniform_entry(0, wgpu::ShaderStages::VERTEX)],
    });
    let material_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("gbuffer_material_layout"),
        entries: &[storage_entry(0), texture_entry(1, true), sampler_entry(2)],
    });
    let camera_buffer = uniform_buffer(device, "gbuffer_camera", std::mem::size_of::<CameraUniform>());
    let camera_bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("gbuffer_camera_bind_group"),
        layout: &camera_layout,
        entries: &[wgpu::BindGroupEntry { binding: 0, resource: camera_buffer.as_entire_binding() }],
    });
    let material_sampler = device.create_sampler(&wgpu::SamplerDescriptor {
        label: Some("gbuffer_material_sampler"),
        address_mode_u: wgpu::AddressMode::Repeat,
        address_mode_v: wgpu::AddressMode::Repeat,
        mag_filter: wgpu::FilterMode::Linear,
        min_filter: wgpu::FilterMode::Linear,
        mipmap_filter: wgpu::MipmapFilterMode::Linear,
        ..Default::default()
    });
    let white = device.create_texture_with_data(
        &ctx.queue,
        &wgpu::TextureDescriptor {
            label: Some("gbuffer_white_texture"),
            size: wgpu::Extent3d { width: 1, height: 1, depth_or_array_layers: 1 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Rgba8UnormSrgb,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        },
        wgpu::util::TextureDataOrder::LayerMajor,
        &[255, 255, 255, 255],
    );
    let gbuffer_module =
        device.create_shader_module(wgpu::ShaderModuleDescriptor { label: Some("gbuffer_shader"), source: wgpu::ShaderSource::Wgsl(GBUFFER_WGSL.into()) });
    let gbuffer_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("gbuffer_pipeline_layout"),
        bind_group_layouts: &[Some(&camera_layout), Some(&material_layout)],
        immediate_size: 0,
    });
    let gbuffer_pipeline = |entry: &str, cull_mode: Option<wgpu::Face>| {
        device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(&format!("gbuffer_{entry}_{}_pipeline", if cull_mode.is_some() { "culled" } else { "two_sided" })),
            layout: Some(&gbuffer_layout),
            vertex: wgpu::VertexState {
                module: &gbuffer_module,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: std::mem::size_of::<WorldVertex>() as u64,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &VERTEX_ATTRIBUTES,
                })],
            },
            primitive: wgpu::PrimitiveState { cull_mode, ..Default::default() },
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
                entry_point: Some(entry),
                compilation_options: Default::default(),
                targets: &[color_target(LINEAR_DEPTH_FORMAT), color_target(NORMAL_FORMAT), color_target(ALBEDO_FORMAT)],
            }),
            multiview_mask: None,
            cache: None,
        })
    };
    // [opaque, masked] x [single-sided (back faces culled), double-sided]
    let gbuffer = [
        [gbuffer_pipeline("fs_opaque", Some(wgpu::Face::Back)), gbuffer_pipeline("fs_opaque", None)],
        [gbuffer_pipeline("fs_masked", Some(wgpu::Face::Back)), gbuffer_pipeline("fs_masked", None)],
    ];

    let shade_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("shade_bind_group_layout"),
        entries: &[
            storage_entry(0),
            storage_entry(1),
            texture_entry(2, false),
            texture_entry(3, false),
            texture_entry(4, false),
            texture_entry(5, false),
            texture_entry(6, false),
            texture_entry(7, true),
            sampler_entry(8),
        ],
    });
    let shade_module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("shade_shader"),
        source: wgpu::ShaderSource::Wgsl(ao_core::gpu::shaders::compose(SHADE_WGSL).into()),
    });
    let shade_pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("shade_pipeline_layout"),
        bind_group_layouts: &[Some(&shade_layout)],
        immediate_size: 0,
    });
    let shade_buffer = uniform_buffer(device, "shade_uniform", std::mem::size_of::<ShadeUniform>());
    let env_sampler = device.create_sampler(&wgpu::SamplerDescriptor {
        label: Some("shade_env_sampler"),
        address_mode_u: wgpu::AddressMode::Repeat,
        address_mode_v: wgpu::AddressMode::ClampToEdge,
        mag_filter: wgpu::FilterMode::Linear,
        min_filter: wgpu::FilterMode::Linear,
        ..Default::default()
    });
    Pipelines {
        gbuffer,
        camera_buffer,
        camera_bind_group,
        material_layout,
        material_sampler,
        white_texture: white.create_view(&Default::default()),
        shade_module,
        shade_pipeline_layout,
        shade_pipelines: std::collections::HashMap::new(),
        shade_layout,
        shade_buffer,
        env_sampler,
    }
}

fn environment_texture(ctx: &GpuContext, env: &Environment) -> wgpu::TextureView {
    ctx.device
        .create_texture_with_data(
            &ctx.queue,
            &wgpu::TextureDescriptor {
                label: Some("shade_environment"),
                size: wgpu::Extent3d { width: env.width, height: env.height, depth_or_array_layers: 1 },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: wgpu::TextureFormat::Rgba16Float,
                usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
                view_formats: &[],
            },
            wgpu::util::TextureDataOrder::LayerMajor,
            bytemuck::cast_slice(&env.rgba16()),
        )
        .create_view(&Default::default())
}

/// The six planes of a view frustum, for culling instances by their bounds (Gribb and Hartmann's plane
/// extraction from the clip matrix; depth is [0, 1], reversed, so near and far are w ± z rows alike).
struct Frustum {
    planes: [glam::Vec4; 6],
}

impl Frustum {
    fn from_clip(m: glam::Mat4) -> Self {
        let (r0, r1, r2, r3) = (m.row(0), m.row(1), m.row(2), m.row(3));
        Self { planes: [r3 + r0, r3 - r0, r3 + r1, r3 - r1, r2, r3 - r2] }
    }

    /// False only when the box is entirely outside one plane.
    fn may_see(&self, b: &Bounds) -> bool {
        if !b.is_valid() {
            return true;
        }
        self.planes.iter().all(|p| {
            let corner = glam::Vec3::new(
                if p.x >= 0.0 { b.max.x } else { b.min.x },
                if p.y >= 0.0 { b.max.y } else { b.min.y },
                if p.z >= 0.0 { b.max.z } else { b.min.z },
            );
            p.truncate().dot(corner) + p.w >= 0.0
        })
    }
}

/// The time of each pass of a frame, those kept from the last frame included.
pub type PassTimes = Vec<PassTime>;

impl Renderer {
    /// Builds every pipeline with the procedural sky; a device that rejects one gives an error naming it.
    pub fn new(ctx: GpuContext) -> Result<Self> {
        let ao = AoPasses::new(&ctx.device)?;
        let pipes = ao_core::gpu::validated(&ctx.device, "building the G-buffer and shading pipelines", || build(&ctx))?;
        let env = Environment::procedural();
        let env_texture = environment_texture(&ctx, &env);
        let timer = GpuTimer::new(&ctx.device, &ctx.queue, ctx.timestamps, 8);
        Ok(Self {
            pipes,
            env_texture,
            env_sh: env.sh,
            environment_name: env.name,
            lighting: Lighting::default(),
            ao,
            timer,
            ctx,
            reuse: false,
            last_gbuffer: None,
            last_estimate: None,
            last_filter: None,
        })
    }

    /// Replaces the environment map and its irradiance.
    pub fn set_environment(&mut self, env: &Environment) {
        self.env_texture = environment_texture(&self.ctx, env);
        self.env_sh = env.sh;
        self.environment_name = env.name.clone();
    }

    /// Renders one frame of `spec` into `targets` and returns the time of each pass that ran. Without
    /// timestamp queries each pass is submitted alone and timed on the CPU.
    pub fn render(
        &mut self,
        scene: &GpuScene,
        camera: &Camera,
        params: &AoParams,
        spec: &ViewSpec,
        targets: &FrameTargets,
        present: Present,
    ) -> Result<PassTimes> {
        params.validate()?;
        let scope = self.ctx.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let result = self.record_and_submit(scene, camera, params, spec, targets, present);
        if result.is_err() {
            (self.last_gbuffer, self.last_estimate, self.last_filter) = (None, None, None);
        }
        if let Some(e) = pollster::block_on(scope.pop()) {
            (self.last_gbuffer, self.last_estimate, self.last_filter) = (None, None, None);
            anyhow::bail!("GPU validation while rendering {}: {}", spec.left.name(), e.to_string().replace('\n', " "));
        }
        result
    }

    fn record_and_submit(
        &mut self,
        scene: &GpuScene,
        camera: &Camera,
        params: &AoParams,
        spec: &ViewSpec,
        targets: &FrameTargets,
        present: Present,
    ) -> Result<PassTimes> {
        let device = &self.ctx.device;
        let queue = &self.ctx.queue;
        let (w, h, g) = (targets.width, targets.height, targets.guard_band_px);
        anyhow::ensure!(g == params.guard_band_px, "frame targets have a guard band of {g} px, parameters ask for {}", params.guard_band_px);
        let (near, far) = camera.near_far(&scene.bounds);
        let view_from_world = camera.view_from_world();
        let clip_from_world = camera.clip_from_view(w, h, g, near, far) * view_from_world;
        queue.write_buffer(
            &self.pipes.camera_buffer,
            0,
            bytemuck::bytes_of(&CameraUniform { clip_from_world: clip_from_world.to_cols_array_2d(), view_from_world: view_from_world.to_cols_array_2d() }),
        );
        let projection = camera.projection(w, h, g);
        let timed = self.timer.enabled();
        let mut cpu_times = Vec::new();
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("frame") });

        let key = GBufferKey {
            scene: scene.id,
            targets: targets.id,
            clip_from_world: clip_from_world.to_cols_array_2d(),
            view_from_world: view_from_world.to_cols_array_2d(),
        };
        let gbuffer_kept = self.reuse && self.last_gbuffer == Some(key);
        if gbuffer_kept {
            cpu_times.push(PassTime::kept(Pass::GBuffer));
        } else {
            record_gbuffer(&self.pipes, &mut self.timer, &mut encoder, scene, targets, clip_from_world);
            if !timed {
                encoder = submit_timed(device, queue, encoder, Pass::GBuffer, &mut cpu_times)?;
            }
        }
        self.last_gbuffer = Some(key);

        if spec.views().any(View::needs_ao) {
            let filter = spec.views().any(View::needs_filter) && filter_runs(params);
            let estimate_kept = gbuffer_kept && self.last_estimate == Some((key, estimate_inputs(params)));
            if estimate_kept {
                // The filter and the shading read the parameters too, and they may have changed.
                self.ao.write_uniform(queue, params, &projection, [w, h]);
                cpu_times.push(PassTime::kept(Pass::AoEstimate));
            } else {
                let inputs = AoInputs { depth: &targets.linear_depth, normal: &targets.normal, projection };
                self.ao.record_estimate(device, queue, &mut encoder, &inputs, &targets.ao, params, &mut self.timer)?;
                if !timed {
                    let pass = if params.samples == 0 { Pass::AoClear } else { Pass::AoEstimate };
                    encoder = submit_timed(device, queue, encoder, pass, &mut cpu_times)?;
                }
                self.last_estimate = Some((key, estimate_inputs(params)));
                self.last_filter = None;
            }
            if filter {
                if estimate_kept && self.last_filter == Some((key, *params)) {
                    cpu_times.push(PassTime::kept(Pass::AoFilter));
                } else {
                    self.ao.record_filter(device, &mut encoder, &targets.ao, params, &mut self.timer)?;
                    if !timed {
                        encoder = submit_timed(device, queue, encoder, Pass::AoFilter, &mut cpu_times)?;
                    }
                    self.last_filter = Some((key, *params));
                }
            }
        } else {
            self.ao.write_uniform(queue, params, &projection, [w, h]);
        }

        if present != Present::None {
            let split_x = spec.split.map(|f| f.clamp(0.0, 1.0) * w as f32).unwrap_or(f32::INFINITY);
            let l = self.lighting;
            let sun = glam::Vec3::from(l.sun_direction).normalize_or_zero();
            queue.write_buffer(
                &self.pipes.shade_buffer,
                0,
                bytemuck::bytes_of(&ShadeUniform {
                    world_from_view: view_from_world.inverse().to_cols_array_2d(),
                    sh: self.env_sh,
                    sun_direction: [sun.x, sun.y, sun.z, if l.sun_enabled { 1.0 } else { 0.0 }],
                    sun_color: [l.sun_color[0], l.sun_color[1], l.sun_color[2], 1.0],
                    inv_focal_px: [1.0 / projection.focal_px[0], 1.0 / projection.focal_px[1]],
                    center_px: projection.center_px,
                    guard_band_px: g,
                    split_x,
                    exposure: l.exposure,
                    depth_scale: 1.0 / far,
                    _pad: [0; 4],
                }),
            );
            let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("shade_bind_group"),
                layout: &self.pipes.shade_layout,
                entries: &[
                    wgpu::BindGroupEntry { binding: 0, resource: self.pipes.shade_buffer.as_entire_binding() },
                    wgpu::BindGroupEntry { binding: 1, resource: self.ao.uniform_buffer().as_entire_binding() },
                    wgpu::BindGroupEntry { binding: 2, resource: wgpu::BindingResource::TextureView(&view(&targets.linear_depth)) },
                    wgpu::BindGroupEntry { binding: 3, resource: wgpu::BindingResource::TextureView(&view(&targets.normal)) },
                    wgpu::BindGroupEntry { binding: 4, resource: wgpu::BindingResource::TextureView(&view(&targets.albedo)) },
                    wgpu::BindGroupEntry { binding: 5, resource: wgpu::BindingResource::TextureView(&view(targets.ao.raw())) },
                    wgpu::BindGroupEntry { binding: 6, resource: wgpu::BindingResource::TextureView(&view(targets.ao.filtered(params))) },
                    wgpu::BindGroupEntry { binding: 7, resource: wgpu::BindingResource::TextureView(&self.env_texture) },
                    wgpu::BindGroupEntry { binding: 8, resource: wgpu::BindingResource::Sampler(&self.pipes.env_sampler) },
                ],
            });
            let linear = present == Present::Linear;
            let output = if linear { view(&targets.linear) } else { view(&targets.display) };
            let split = spec.split.is_some();
            let key = (linear, spec.left.code(), if split { spec.right.code() } else { spec.left.code() }, split);
            let pipes = &mut self.pipes;
            let pipeline = pipes.shade_pipelines.entry(key).or_insert_with(|| {
                let (entry, format) = if linear { ("fs_linear", LINEAR_FORMAT) } else { ("fs_display", DISPLAY_FORMAT) };
                let constants = [("LEFT_VIEW", f64::from(key.1)), ("RIGHT_VIEW", f64::from(key.2)), ("SPLIT", f64::from(u8::from(key.3)))];
                let label = format!("shade_pipeline {entry} {}|{} split={split}", key.1, key.2);
                fullscreen_pipeline(device, &label, &pipes.shade_pipeline_layout, &pipes.shade_module, entry, format, &constants)
            });
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("shade_pass"),
                color_attachments: &[attachment(&output)],
                depth_stencil_attachment: None,
                timestamp_writes: self.timer.render_pass(Pass::Shade),
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, &bind_group, &[]);
            pass.draw(0..3, 0..1);
        }
        self.timer.resolve(&mut encoder);
        if timed {
            queue.submit([encoder.finish()]);
            Ok(self.timer.read(device)?)
        } else {
            if present != Present::None {
                submit_timed(device, queue, encoder, Pass::Shade, &mut cpu_times)?;
            } else {
                queue.submit([encoder.finish()]);
            }
            Ok(cpu_times)
        }
    }
}

/// The G-buffer pass: opaque materials first, with early depth testing, alpha-masked ones after them;
/// instances whose bounds lie outside the view are not drawn.
fn record_gbuffer(
    pipes: &Pipelines,
    timer: &mut GpuTimer,
    encoder: &mut wgpu::CommandEncoder,
    scene: &GpuScene,
    targets: &FrameTargets,
    clip_from_world: glam::Mat4,
) {
    let (depth_view, lin, nrm, alb) = (view(&targets.depth), view(&targets.linear_depth), view(&targets.normal), view(&targets.albedo));
    let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some("gbuffer_pass"),
        color_attachments: &[attachment(&lin), attachment(&nrm), attachment(&alb)],
        depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
            view: &depth_view,
            depth_ops: Some(wgpu::Operations { load: wgpu::LoadOp::Clear(0.0), store: wgpu::StoreOp::Discard }),
            stencil_ops: None,
        }),
        timestamp_writes: timer.render_pass(Pass::GBuffer),
        occlusion_query_set: None,
        multiview_mask: None,
    });
    pass.set_bind_group(0, &pipes.camera_bind_group, &[]);
    if !scene.draws.is_empty() {
        pass.set_vertex_buffer(0, scene.vertices.slice(..));
        pass.set_index_buffer(scene.indices.slice(..), wgpu::IndexFormat::Uint32);
    }
    let frustum = Frustum::from_clip(clip_from_world);
    for masked in [false, true] {
        for double_sided in [false, true] {
            pass.set_pipeline(&pipes.gbuffer[usize::from(masked)][usize::from(double_sided)]);
            let mut bound = usize::MAX;
            for draw in scene.draws.iter().filter(|d| scene.masked[d.material] == masked && scene.double_sided[d.material] == double_sided) {
                if !frustum.may_see(&draw.bounds) {
                    continue;
                }
                if bound != draw.material {
                    pass.set_bind_group(1, &scene.materials[draw.material], &[]);
                    bound = draw.material;
                }
                pass.draw_indexed(draw.first_index..draw.first_index + draw.index_count, 0, 0..1);
            }
        }
    }
}

fn submit_timed(device: &wgpu::Device, queue: &wgpu::Queue, encoder: wgpu::CommandEncoder, pass: Pass, times: &mut PassTimes) -> Result<wgpu::CommandEncoder> {
    let start = std::time::Instant::now();
    queue.submit([encoder.finish()]);
    device.poll(wgpu::PollType::wait_indefinitely()).context("waiting for the GPU")?;
    times.push(PassTime::ran(pass, start.elapsed().as_secs_f64() * 1e3));
    Ok(device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("frame") }))
}
