//! The see-through layer (`shaders/blend.wgsl`): the scene's BLEND surfaces, drawn after the G-buffer
//! against its depth (tested, not written), farthest first, into a G-buffer-sized target the lit views
//! composite (`through_layer` in `shaders/shade.wgsl`). The AO passes and the references never see these
//! surfaces; the AO, normals and depth views show the opaque scene alone.

use crate::gpu::frustum::Frustum;
use crate::gpu::pipelines::{sampler_entry, scene_depth, texture_entry, uniform_entry, Pipelines, SCENE_VERTICES};
use crate::gpu::scene::GpuScene;
use crate::gpu::targets::{FrameTargets, LAYER_FORMAT};

/// The layer's pipelines (back faces culled, front faces culled) and the layout of its lighting's bind
/// group (the shading block, the environment with its prefiltered levels, the BRDF table).
pub(crate) struct LayerPipelines {
    pipelines: [wgpu::RenderPipeline; 2],
    shade_layout: wgpu::BindGroupLayout,
}

impl LayerPipelines {
    pub(crate) fn new(device: &wgpu::Device, pipes: &Pipelines) -> Self {
        let (camera_layout, material_layout) = (&pipes.camera_layout, &pipes.material_layout);
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("layer_shader"),
            source: wgpu::ShaderSource::Wgsl(crate::gpu::pipelines::BLEND_WGSL.into()),
        });
        let shade_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("layer_shade_layout"),
            entries: &ao_core::gpu::entries(
                0,
                [|b| uniform_entry(b, wgpu::ShaderStages::FRAGMENT), |b| texture_entry(b, true), sampler_entry, |b| texture_entry(b, true), sampler_entry],
            ),
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("layer_pipeline_layout"),
            bind_group_layouts: &[Some(camera_layout), Some(material_layout), Some(&shade_layout)],
            immediate_size: 0,
        });
        // Every texture a see-through material has is read: its emission, its normal map, its
        // metallic-roughness map.
        let constants = [("EMISSION", 1.0), ("NORMAL_MAP", 1.0), ("MATERIAL_MAPS", 1.0)];
        // colour = alpha c + (1 - alpha) colour; what is let through = (1 - alpha) of it.
        let over = wgpu::BlendState {
            color: wgpu::BlendComponent {
                src_factor: wgpu::BlendFactor::SrcAlpha,
                dst_factor: wgpu::BlendFactor::OneMinusSrcAlpha,
                operation: wgpu::BlendOperation::Add,
            },
            alpha: wgpu::BlendComponent {
                src_factor: wgpu::BlendFactor::Zero,
                dst_factor: wgpu::BlendFactor::OneMinusSrcAlpha,
                operation: wgpu::BlendOperation::Add,
            },
        };
        let targets = [Some(wgpu::ColorTargetState { format: LAYER_FORMAT, blend: Some(over), write_mask: wgpu::ColorWrites::ALL })];
        let pipeline = |cull_mode: Option<wgpu::Face>| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(if cull_mode == Some(wgpu::Face::Back) { "layer_front_faces_pipeline" } else { "layer_back_faces_pipeline" }),
                layout: Some(&layout),
                vertex: wgpu::VertexState { module: &module, entry_point: Some("vs_main"), compilation_options: Default::default(), buffers: &SCENE_VERTICES },
                primitive: wgpu::PrimitiveState { cull_mode, ..Default::default() },
                depth_stencil: Some(scene_depth(false)),
                multisample: Default::default(),
                fragment: Some(wgpu::FragmentState {
                    module: &module,
                    entry_point: Some("fs_blend"),
                    compilation_options: wgpu::PipelineCompilationOptions { constants: &constants, ..Default::default() },
                    targets: &targets,
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        Self { pipelines: [pipeline(Some(wgpu::Face::Back)), pipeline(Some(wgpu::Face::Front))], shade_layout }
    }
}

/// Records the layer pass of `scene` into `targets.layer()` under the pipelines' environment: the shading
/// block must hold this frame's lighting by the time the encoder is submitted. `back_faces`: every
/// material two-sided, as in the G-buffer.
pub(crate) fn record(
    pipes: &Pipelines,
    passes: &LayerPipelines,
    encoder: &mut wgpu::CommandEncoder,
    scene: &GpuScene,
    targets: &FrameTargets,
    (clip_from_world, view_from_world): (glam::Mat4, glam::Mat4),
    back_faces: bool,
) {
    let Some(layer) = &scene.layer else { return };
    let shade = pipes.device().create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("layer_shade_bind_group"),
        layout: &passes.shade_layout,
        entries: &ao_core::gpu::resources(
            0,
            [
                pipes.shade_buffer.as_entire_binding(),
                wgpu::BindingResource::TextureView(&pipes.env_texture),
                wgpu::BindingResource::Sampler(&pipes.env_sampler),
                wgpu::BindingResource::TextureView(&pipes.brdf_table),
                wgpu::BindingResource::Sampler(&pipes.table_sampler),
            ],
        ),
    });
    let (color, depth) = (targets.layer().create_view(&Default::default()), targets.depth.create_view(&Default::default()));
    let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some("layer_pass"),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view: &color,
            depth_slice: None,
            resolve_target: None,
            // Nothing drawn yet: nothing added, everything let through.
            ops: wgpu::Operations { load: wgpu::LoadOp::Clear(wgpu::Color { r: 0.0, g: 0.0, b: 0.0, a: 1.0 }), store: wgpu::StoreOp::Store },
        })],
        depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
            view: &depth,
            depth_ops: Some(wgpu::Operations { load: wgpu::LoadOp::Load, store: wgpu::StoreOp::Store }),
            stencil_ops: None,
        }),
        timestamp_writes: None,
        occlusion_query_set: None,
        multiview_mask: None,
    });
    pass.set_bind_group(0, &pipes.camera_bind_group, &[]);
    pass.set_bind_group(2, &shade, &[]);
    pass.set_vertex_buffer(0, layer.vertices.slice(..));
    pass.set_index_buffer(layer.indices.slice(..), wgpu::IndexFormat::Uint32);
    for draw in back_to_front(&layer.draws, clip_from_world, view_from_world) {
        pass.set_bind_group(1, &scene.materials[draw.material], &[]);
        // A two-sided surface draws its back faces first, then its front faces: of a closed shell, the far
        // side before the near one.
        let two_sided = scene.double_sided[draw.material] || back_faces;
        for pipeline in if two_sided { &passes.pipelines[..] } else { &passes.pipelines[..1] }.iter().rev() {
            pass.set_pipeline(pipeline);
            pass.draw_indexed(draw.first_index..draw.first_index + draw.index_count, 0, 0..1);
        }
    }
}

/// The draws the view may see, farthest first (by the view depth of their bounds' centres): blending
/// "over" needs what lies behind drawn before what lies in front.
pub(crate) fn back_to_front(
    draws: &[crate::model::scene::DrawRange],
    clip_from_world: glam::Mat4,
    view_from_world: glam::Mat4,
) -> Vec<&crate::model::scene::DrawRange> {
    let frustum = Frustum::from_clip(clip_from_world);
    let mut seen: Vec<(f32, &crate::model::scene::DrawRange)> =
        draws.iter().filter(|d| frustum.may_see(&d.bounds)).map(|d| (view_from_world.transform_point3(d.bounds.center()).z, d)).collect();
    // View space looks down -z: the most negative z is the farthest.
    seen.sort_by(|a, b| a.0.total_cmp(&b.0));
    seen.into_iter().map(|(_, d)| d).collect()
}
