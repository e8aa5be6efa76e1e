//! Everything of the G-buffer and shading passes that does not change with the scene or the frame: their
//! shaders, uniform blocks, layouts and pipelines, and the environment texture (`gpu::light`
//! makes it and the BRDF table).

use ao_core::gpu::{GpuContext, PipelineCache};
use bytemuck::{Pod, Zeroable};
use wgpu::util::DeviceExt;

use crate::gpu::targets::{ALBEDO_FORMAT, DEPTH_FORMAT, EMISSION_FORMAT, LINEAR_DEPTH_FORMAT, MATERIAL_FORMAT, NORMAL_FORMAT, SHADING_NORMAL_FORMAT};
use crate::model::scene::WorldVertex;
use crate::model::view::View;

pub const GBUFFER_WGSL: &str = include_str!("../../../../shaders/gbuffer.wgsl");
/// The shading pass: the views' constants (`View::wgsl_constants`), the lighting it shares with the
/// see-through layer, then `shade.wgsl` (compiled after ao-core's `common.wgsl`).
pub fn shade_wgsl() -> String {
    View::wgsl_constants() + include_str!("../../../../shaders/lighting.wgsl") + include_str!("../../../../shaders/shade.wgsl")
}
/// The see-through layer: the G-buffer's vertex stage and materials, the lighting, then `blend.wgsl`.
pub const BLEND_WGSL: &str = concat!(
    include_str!("../../../../shaders/gbuffer.wgsl"),
    include_str!("../../../../shaders/lighting.wgsl"),
    include_str!("../../../../shaders/blend.wgsl")
);

/// `WorldVertex` as the G-buffer's vertex shader reads it (`VertexIn` in `shaders/gbuffer.wgsl`; a test
/// holds the locations, formats and offsets to both).
pub const VERTEX_ATTRIBUTES: [wgpu::VertexAttribute; 6] =
    wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x2, 3 => Float32x4, 4 => Float32x2, 5 => Float32x4];

/// The scene's vertex buffer as the G-buffer and the see-through layer read it.
pub(crate) const SCENE_VERTICES: [Option<wgpu::VertexBufferLayout<'static>>; 1] = [Some(wgpu::VertexBufferLayout {
    array_stride: std::mem::size_of::<WorldVertex>() as u64,
    step_mode: wgpu::VertexStepMode::Vertex,
    attributes: &VERTEX_ATTRIBUTES,
})];

/// The scene's depth test (reversed Z: nearer is greater), writing depth (the G-buffer) or only testing
/// against it (the see-through layer).
pub(crate) fn scene_depth(write: bool) -> wgpu::DepthStencilState {
    wgpu::DepthStencilState {
        format: DEPTH_FORMAT,
        depth_write_enabled: Some(write),
        depth_compare: Some(wgpu::CompareFunction::Greater),
        stencil: Default::default(),
        bias: Default::default(),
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
pub struct MaterialUniform {
    pub base_color: [f32; 4],
    /// Linear emitted radiance in rgb (w unused).
    pub emissive: [f32; 4],
    pub alpha_cutoff: f32,
    /// 1: `KHR_materials_unlit`, the base colour shown as it is.
    pub unlit: u32,
    /// glTF's `normalTexture.scale`.
    pub normal_scale: f32,
    /// 1: the material has a normal map (binding 5).
    pub normal_map: u32,
    /// glTF's `metallicFactor`, times the metallic-roughness texture's blue channel (binding 7).
    pub metallic: f32,
    /// glTF's `roughnessFactor` (perceptual), times the texture's green channel.
    pub roughness: f32,
    /// `occlusionTexture.strength` (binding 9), 0 where the material has no occlusion map.
    pub occlusion_strength: f32,
    /// A dielectric's reflectance at normal incidence (`Material::specular_f0`).
    pub specular_f0: f32,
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
    /// 1: parallel camera rays (the sky behind the scene is the one direction the camera looks in).
    pub orthographic: u32,
    /// 1: binding 9 holds the half-size raw estimate the filter ran on (the health view's filter mark).
    pub half_raw: u32,
    pub _pad: [u32; 2],
}

pub(crate) fn view(texture: &wgpu::Texture) -> wgpu::TextureView {
    texture.create_view(&wgpu::TextureViewDescriptor::default())
}

pub(crate) fn color_target(format: wgpu::TextureFormat) -> Option<wgpu::ColorTargetState> {
    Some(wgpu::ColorTargetState { format, blend: None, write_mask: wgpu::ColorWrites::ALL })
}

pub(crate) fn attachment(view: &wgpu::TextureView) -> Option<wgpu::RenderPassColorAttachment<'_>> {
    Some(wgpu::RenderPassColorAttachment {
        view,
        depth_slice: None,
        resolve_target: None,
        ops: wgpu::Operations { load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT), store: wgpu::StoreOp::Store },
    })
}

/// A uniform buffer written each frame through the queue.
pub(crate) fn uniform_buffer(device: &wgpu::Device, label: &str, size: usize) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: size as u64,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

pub(crate) fn uniform_entry(binding: u32, visibility: wgpu::ShaderStages) -> wgpu::BindGroupLayoutEntry {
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
pub(crate) fn storage_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    storage_entry_in(binding, wgpu::ShaderStages::FRAGMENT)
}

/// A read-only storage buffer seen by the given stages.
pub(crate) fn storage_entry_in(binding: u32, visibility: wgpu::ShaderStages) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty: wgpu::BindingType::Buffer { ty: wgpu::BufferBindingType::Storage { read_only: true }, has_dynamic_offset: false, min_binding_size: None },
        count: None,
    }
}

pub(crate) fn texture_entry(binding: u32, filterable: bool) -> wgpu::BindGroupLayoutEntry {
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

/// An unsigned-integer texture read with `textureLoad` in the fragment stage.
pub(crate) fn uint_texture_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Texture { sample_type: wgpu::TextureSampleType::Uint, view_dimension: wgpu::TextureViewDimension::D2, multisampled: false },
        count: None,
    }
}

pub(crate) fn sampler_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
        count: None,
    }
}

pub(crate) fn fullscreen_pipeline(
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

/// What a shading pipeline is specialised on: linear (EXR) or display output, the view on each side,
/// whether the frame is split, and whether the filtered AO it reads is the half-resolution image (which it
/// then upsamples itself).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) struct ShadeVariant {
    pub(crate) linear: bool,
    pub(crate) left: View,
    pub(crate) right: View,
    pub(crate) split: bool,
    pub(crate) half_ao: bool,
    /// The G-buffer has an emission target (the scene has emissive materials), added to lit views.
    pub(crate) emission: bool,
    /// The G-buffer has a shading-normal target (the scene has normal maps), which lit views shade with.
    pub(crate) normal_map: bool,
    /// The scene has see-through surfaces: lit views composite the layer they were drawn into.
    pub(crate) layer: bool,
    /// The lit frame's settings (`AoParams::baked_ao`, `specular_occlusion`, `multibounce`).
    pub(crate) baked_ao: ao_core::BakedAo,
    pub(crate) specular_occlusion: bool,
    pub(crate) multibounce: bool,
}

/// `baked_ao` as `shaders/lighting.wgsl`'s `combined_ao` numbers it.
pub(crate) fn baked_ao_code(rule: ao_core::BakedAo) -> u32 {
    match rule {
        ao_core::BakedAo::Off => 0,
        ao_core::BakedAo::Multiply => 1,
        ao_core::BakedAo::Min => 2,
    }
}

/// Which of the G-buffer's optional targets a scene draws (the emission, the shading normal), and whether
/// its material target reads the metallic-roughness and occlusion textures (a scene with none has its
/// factors written without sampling).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub(crate) struct GBufferExtras {
    pub(crate) emission: bool,
    pub(crate) normal_map: bool,
    pub(crate) material_maps: bool,
    /// The shading-normal target holds the geometric normal where no map applies, so that the AO can
    /// read it (`Renderer::ao_normal_maps`); needs `normal_map`.
    pub(crate) ao_normal: bool,
}

/// Everything of the G-buffer and shading passes that does not change with the scene or the frame.
pub(crate) struct Pipelines {
    /// G-buffer pipelines by [alpha-masked][double-sided] for each set of optional targets, built when a
    /// scene that needs them is first uploaded.
    gbuffer: PipelineCache<GBufferExtras, [[wgpu::RenderPipeline; 2]; 2]>,
    gbuffer_module: wgpu::ShaderModule,
    gbuffer_layout: wgpu::PipelineLayout,
    device: wgpu::Device,
    pub(crate) camera_layout: wgpu::BindGroupLayout,
    pub(crate) camera_buffer: wgpu::Buffer,
    pub(crate) camera_bind_group: wgpu::BindGroup,
    pub(crate) material_layout: wgpu::BindGroupLayout,
    pub(crate) white_texture: wgpu::TextureView,
    pub(crate) shade_module: wgpu::ShaderModule,
    pub(crate) shade_pipeline_layout: wgpu::PipelineLayout,
    /// Shading pipelines by variant, built on first use.
    pub(crate) shade_pipelines: PipelineCache<ShadeVariant, wgpu::RenderPipeline>,
    pub(crate) shade_layout: wgpu::BindGroupLayout,
    pub(crate) shade_buffer: wgpu::Buffer,
    /// The environment with its prefiltered levels as mips (`environment_texture`): the procedural sky
    /// until `Renderer::set_environment` replaces it.
    pub(crate) env_texture: wgpu::TextureView,
    /// Reads the environment and its prefiltered levels (u wraps, levels blended).
    pub(crate) env_sampler: wgpu::Sampler,
    /// Reads the BRDF table (clamped, bilinear).
    pub(crate) table_sampler: wgpu::Sampler,
    /// The split sum's BRDF table.
    pub(crate) brdf_table: wgpu::TextureView,
}

pub(crate) fn build(ctx: &GpuContext) -> Pipelines {
    let device = &ctx.device;
    let camera_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("gbuffer_camera_layout"),
        entries: &ao_core::gpu::entries(0, [|b| uniform_entry(b, wgpu::ShaderStages::VERTEX)]),
    });
    let material_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("gbuffer_material_layout"),
        // The material's block, then (texture, sampler) for base colour, emission, normal, metallic-roughness
        // and occlusion.
        entries: &ao_core::gpu::entries(
            0,
            [
                storage_entry,
                |b| texture_entry(b, true),
                sampler_entry,
                |b| texture_entry(b, true),
                sampler_entry,
                |b| texture_entry(b, true),
                sampler_entry,
                |b| texture_entry(b, true),
                sampler_entry,
                |b| texture_entry(b, true),
                sampler_entry,
            ],
        ),
    });
    let camera_buffer = uniform_buffer(device, "gbuffer_camera", std::mem::size_of::<CameraUniform>());
    let camera_bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("gbuffer_camera_bind_group"),
        layout: &camera_layout,
        entries: &ao_core::gpu::resources(0, [camera_buffer.as_entire_binding()]),
    });
    let white_texture = white_texture(ctx);
    let gbuffer_module =
        device.create_shader_module(wgpu::ShaderModuleDescriptor { label: Some("gbuffer_shader"), source: wgpu::ShaderSource::Wgsl(GBUFFER_WGSL.into()) });
    let gbuffer_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("gbuffer_pipeline_layout"),
        bind_group_layouts: &[Some(&camera_layout), Some(&material_layout)],
        immediate_size: 0,
    });

    let shade_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("shade_bind_group_layout"),
        // In the order of shaders/shade.wgsl's bindings: the shading block (the vertex shader hands its
        // per-pixel constants to the fragments), the AO uniform, depth, normal, albedo, raw and filtered AO,
        // the environment and its sampler, the half-size raw AO, the history, emission, the shading normal,
        // the see-through layer, the BRDF table, the material texel and the table's sampler.
        entries: &ao_core::gpu::entries(
            0,
            [
                |b| storage_entry_in(b, wgpu::ShaderStages::VERTEX_FRAGMENT),
                storage_entry,
                |b| texture_entry(b, false),
                |b| texture_entry(b, false),
                |b| texture_entry(b, false),
                |b| texture_entry(b, false),
                |b| texture_entry(b, false),
                |b| texture_entry(b, true),
                sampler_entry,
                |b| texture_entry(b, false),
                |b| texture_entry(b, false),
                |b| texture_entry(b, false),
                |b| texture_entry(b, false),
                |b| texture_entry(b, false),
                |b| texture_entry(b, true),
                uint_texture_entry,
                sampler_entry,
            ],
        ),
    });
    let shade_module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("shade_shader"),
        source: wgpu::ShaderSource::Wgsl(ao_core::gpu::shaders::compose(&shade_wgsl()).into()),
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
        // The prefiltered chain's levels are roughnesses, blended between the two nearest.
        mipmap_filter: wgpu::MipmapFilterMode::Linear,
        ..Default::default()
    });
    let table_sampler = device.create_sampler(&wgpu::SamplerDescriptor {
        label: Some("shade_brdf_table_sampler"),
        mag_filter: wgpu::FilterMode::Linear,
        min_filter: wgpu::FilterMode::Linear,
        ..Default::default()
    });
    let brdf_table = crate::gpu::light::brdf_table_texture(ctx);
    // A stand-in until the renderer uploads its environment.
    let env_texture = white_texture.clone();
    Pipelines {
        gbuffer: PipelineCache::default(),
        gbuffer_module,
        gbuffer_layout,
        device: device.clone(),
        camera_layout,
        camera_buffer,
        camera_bind_group,
        material_layout,
        white_texture,
        shade_module,
        shade_pipeline_layout,
        shade_pipelines: PipelineCache::default(),
        shade_layout,
        shade_buffer,
        env_texture,
        env_sampler,
        table_sampler,
        brdf_table,
    }
}

/// The 1x1 white texture materials without a base-colour texture sample.
fn white_texture(ctx: &GpuContext) -> wgpu::TextureView {
    let white = ctx.device.create_texture_with_data(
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
    white.create_view(&Default::default())
}

impl Pipelines {
    /// The device the pipelines were built on.
    pub(crate) fn device(&self) -> &wgpu::Device {
        &self.device
    }

    /// How many G-buffer and shading pipelines have been built so far.
    pub fn built(&self) -> usize {
        self.gbuffer.built() + self.shade_pipelines.built()
    }

    /// The G-buffer pipelines for a scene's optional targets, by [alpha-masked][double-sided].
    pub(crate) fn gbuffer_for(&self, extras: GBufferExtras) -> [[wgpu::RenderPipeline; 2]; 2] {
        let Ok(pipelines) = self
            .gbuffer
            .get_or_build(extras, || Ok::<_, std::convert::Infallible>(gbuffer_pipelines(&self.device, &self.gbuffer_module, &self.gbuffer_layout, extras)));
        pipelines
    }
}

/// The G-buffer's colour target formats for `extras`: depth, normal, albedo and material, then the emission and the
/// shading normal where the scene has them (a gap where it has the second only; nothing after the last).
pub(crate) fn gbuffer_formats(extras: GBufferExtras) -> Vec<Option<wgpu::TextureFormat>> {
    let formats = [
        Some(LINEAR_DEPTH_FORMAT),
        Some(NORMAL_FORMAT),
        Some(ALBEDO_FORMAT),
        Some(MATERIAL_FORMAT),
        extras.emission.then_some(EMISSION_FORMAT),
        extras.normal_map.then_some(SHADING_NORMAL_FORMAT),
    ];
    let used = formats.iter().rposition(Option::is_some).map_or(0, |i| i + 1);
    formats[..used].to_vec()
}

/// The colour attachment bytes per pixel the G-buffer's targets for `extras` take, counted as WebGPU
/// does (each target aligned to its component size).
fn gbuffer_bytes(extras: GBufferExtras) -> u32 {
    gbuffer_formats(extras)
        .into_iter()
        .flatten()
        .fold(0, |total, f| total.next_multiple_of(f.target_component_alignment().unwrap_or(1)) + f.target_pixel_byte_cost().unwrap_or(0))
}

impl GBufferExtras {
    /// The AO reads the shading-normal target (mapped normals, the geometric one elsewhere).
    pub(crate) fn ao_reads_shading_normal(self) -> bool {
        self.ao_normal && self.normal_map
    }

    /// Whether a G-buffer drawn with these targets has every one of `other`'s.
    pub(crate) fn covers(self, other: Self) -> bool {
        (self.emission || !other.emission)
            && (self.normal_map || !other.normal_map)
            && (self.material_maps || !other.material_maps)
            && self.ao_normal == other.ao_normal
    }

    /// The optional targets a scene asks for, as far as the device's colour attachment bytes allow: both
    /// take 40 bytes a pixel with the rest of the G-buffer, over WebGPU's guaranteed 32, and a device that
    /// allows no more draws the emission and shades with the geometric normal.
    /// The optional targets `scene` draws (emission where a material emits, the shading normal where one
    /// has a normal map, the material maps), within `device`'s limits.
    pub(crate) fn of(scene: &crate::model::scene::Scene, device: &wgpu::Device) -> Self {
        Self { emission: scene.has_emission(), normal_map: scene.has_normal_maps(), material_maps: scene.has_material_maps(), ao_normal: false }.within(device)
    }

    pub(crate) fn within(self, device: &wgpu::Device) -> Self {
        if gbuffer_bytes(self) <= device.limits().max_color_attachment_bytes_per_sample {
            self
        } else {
            Self { normal_map: false, ao_normal: false, ..self }
        }
    }
}

/// The G-buffer pipelines by [opaque, alpha-masked][single-sided (back faces culled), double-sided], for
/// the optional targets `extras`.
fn gbuffer_pipelines(
    device: &wgpu::Device,
    gbuffer_module: &wgpu::ShaderModule,
    gbuffer_layout: &wgpu::PipelineLayout,
    extras: GBufferExtras,
) -> [[wgpu::RenderPipeline; 2]; 2] {
    let targets: Vec<_> = gbuffer_formats(extras).into_iter().map(|f| f.and_then(color_target)).collect();
    let constants = [
        ("EMISSION", f64::from(u8::from(extras.emission))),
        ("NORMAL_MAP", f64::from(u8::from(extras.normal_map))),
        ("AO_NORMAL", f64::from(u8::from(extras.ao_reads_shading_normal()))),
        ("MATERIAL_MAPS", f64::from(u8::from(extras.material_maps))),
    ];
    let gbuffer_pipeline = |entry: &str, cull_mode: Option<wgpu::Face>| {
        device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(&format!("gbuffer_{entry}_{}_pipeline", if cull_mode.is_some() { "culled" } else { "two_sided" })),
            layout: Some(gbuffer_layout),
            vertex: wgpu::VertexState {
                module: gbuffer_module,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &SCENE_VERTICES,
            },
            primitive: wgpu::PrimitiveState { cull_mode, ..Default::default() },
            depth_stencil: Some(scene_depth(true)),
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module: gbuffer_module,
                entry_point: Some(entry),
                compilation_options: wgpu::PipelineCompilationOptions { constants: &constants, ..Default::default() },
                targets: &targets,
            }),
            multiview_mask: None,
            cache: None,
        })
    };
    [
        [gbuffer_pipeline("fs_opaque", Some(wgpu::Face::Back)), gbuffer_pipeline("fs_opaque", None)],
        [gbuffer_pipeline("fs_masked", Some(wgpu::Face::Back)), gbuffer_pipeline("fs_masked", None)],
    ]
}

/// The sampler a material's base colour texture is read with: its wrap modes and filters, mipmaps
/// blended.
pub(crate) fn material_sampler(device: &wgpu::Device, sampler: &crate::model::scene::Sampler) -> wgpu::Sampler {
    let address = |w: ao_truth::Wrap| match w {
        ao_truth::Wrap::Repeat => wgpu::AddressMode::Repeat,
        ao_truth::Wrap::Clamp => wgpu::AddressMode::ClampToEdge,
        ao_truth::Wrap::Mirror => wgpu::AddressMode::MirrorRepeat,
    };
    let filter = |nearest: bool| if nearest { wgpu::FilterMode::Nearest } else { wgpu::FilterMode::Linear };
    device.create_sampler(&wgpu::SamplerDescriptor {
        label: Some("gbuffer_material_sampler"),
        address_mode_u: address(sampler.wrap[0]),
        address_mode_v: address(sampler.wrap[1]),
        mag_filter: filter(sampler.nearest_mag),
        min_filter: filter(sampler.nearest_min),
        mipmap_filter: wgpu::MipmapFilterMode::Linear,
        ..Default::default()
    })
}

#[cfg(test)]
mod tests {
    use super::{gbuffer_bytes, GBufferExtras};

    #[test]
    fn the_gbuffer_fits_webgpus_32_bytes_a_pixel_with_one_optional_target_and_takes_40_with_both() {
        let extras = |emission, normal_map| GBufferExtras { emission, normal_map, ..Default::default() };
        assert_eq!(gbuffer_bytes(extras(false, false)), 24);
        assert_eq!(gbuffer_bytes(extras(true, false)), 32);
        assert_eq!(gbuffer_bytes(extras(false, true)), 32);
        // Over the 32 every WebGPU device allows (the combination failed validation under the default limit).
        assert_eq!(gbuffer_bytes(extras(true, true)), 40);
        assert!(extras(true, true).covers(extras(false, true)) && !extras(false, true).covers(extras(true, false)));
    }
}
