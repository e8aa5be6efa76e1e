//! The surface motion pass (`shaders/motion.wgsl`): where the scene was posed again since the last
//! accumulated frame, how far each pixel's surface moved, for the accumulation to carry it back by
//! (`ao_core::gpu::Moves`). Drawn after the G-buffer into `FrameTargets::moved`, with its depth.

use crate::gpu::pipelines::{Pipelines, SCENE_VERTICES};
use crate::gpu::scene::GpuScene;
use crate::gpu::targets::{FrameTargets, DEPTH_FORMAT, MOVED_FORMAT};

pub(crate) const MOTION_WGSL: &str = include_str!("../../../../shaders/motion.wgsl");

/// The pass's pipeline.
pub struct MotionPipeline {
    pipeline: wgpu::RenderPipeline,
}

/// The pose before's world positions, one per vertex of the scene's vertex buffer, at location 6.
const PREVIOUS_ATTRIBUTES: [wgpu::VertexAttribute; 1] = wgpu::vertex_attr_array![6 => Float32x3];

impl MotionPipeline {
    pub(crate) fn new(device: &wgpu::Device, pipes: &Pipelines) -> Self {
        let module =
            device.create_shader_module(wgpu::ShaderModuleDescriptor { label: Some("motion_shader"), source: wgpu::ShaderSource::Wgsl(MOTION_WGSL.into()) });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("motion_pipeline_layout"),
            bind_group_layouts: &[Some(&pipes.camera_layout)],
            immediate_size: 0,
        });
        let [Some(scene_vertices)] = SCENE_VERTICES.clone() else { unreachable!("the scene's vertex layout") };
        let buffers = [
            Some(scene_vertices),
            Some(wgpu::VertexBufferLayout { array_stride: 12, step_mode: wgpu::VertexStepMode::Vertex, attributes: &PREVIOUS_ATTRIBUTES }),
        ];
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("motion_pipeline"),
            layout: Some(&layout),
            vertex: wgpu::VertexState { module: &module, entry_point: Some("vs_main"), compilation_options: Default::default(), buffers: &buffers },
            primitive: wgpu::PrimitiveState { cull_mode: None, ..Default::default() },
            // Only the fragment the G-buffer kept: the same clip position, so the same depth.
            depth_stencil: Some(wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(false),
                depth_compare: Some(wgpu::CompareFunction::Equal),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState { format: MOVED_FORMAT, blend: None, write_mask: wgpu::ColorWrites::ALL })],
            }),
            multiview_mask: None,
            cache: None,
        });
        Self { pipeline }
    }

    /// Draws `scene`'s motion since its pose before (`GpuScene::previous_positions`) into `targets.moved`;
    /// nothing is drawn (and every pixel stays 0) for a scene without one.
    pub(crate) fn record(&self, pipes: &Pipelines, encoder: &mut wgpu::CommandEncoder, scene: &GpuScene, targets: &FrameTargets) {
        let (moved, depth) = (targets.moved().create_view(&Default::default()), targets.depth.create_view(&Default::default()));
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("motion_pass"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &moved,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations { load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT), store: wgpu::StoreOp::Store },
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
        let Some(previous) = scene.previous_positions.as_ref().filter(|_| !scene.draws.is_empty()) else { return };
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &pipes.camera_bind_group, &[]);
        pass.set_vertex_buffer(0, scene.vertices.slice(..));
        pass.set_vertex_buffer(1, previous.slice(..));
        pass.set_index_buffer(scene.indices.slice(..), wgpu::IndexFormat::Uint32);
        for draw in &scene.draws {
            pass.draw_indexed(draw.first_index..draw.first_index + draw.index_count, 0, 0..1);
        }
    }
}
