//! The G-buffer pass (`shaders/gbuffer.wgsl`): the scene's opaque and alpha-masked instances into the
//! frame's depth, linear depth, normal, albedo and material targets, and the optional ones the frame asks for; and
//! what a frame's passes share of it (`Frame`, `GBufferKey`).

use ao_core::gpu::{GpuTimer, Pass};

use crate::gpu::pipelines::{attachment, view, Pipelines};
use crate::gpu::scene::GpuScene;
use crate::gpu::targets::FrameTargets;

/// What a G-buffer was made from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct GBufferKey {
    pub(crate) scene: u64,
    /// Shared by the uploads of one loaded scene in its poses (`GpuScene::lineage`).
    pub(crate) lineage: u64,
    pub(crate) targets: u64,
    pub(crate) clip_from_world: [[f32; 4]; 4],
    pub(crate) view_from_world: [[f32; 4]; 4],
    pub(crate) back_faces: bool,
    pub(crate) ao_normal_maps: bool,
}

/// What the passes of one frame share: what made its G-buffer, the projection, the camera and the depth
/// the depth view shows as white.
pub(crate) struct Frame {
    pub(crate) key: GBufferKey,
    pub(crate) projection: ao_core::Projection,
    pub(crate) view_from_world: glam::Mat4,
    /// The depth the depth view shows as white (`Camera::depth_white`).
    pub(crate) depth_white: f32,
    /// The G-buffer's optional targets.
    pub(crate) extras: crate::gpu::pipelines::GBufferExtras,
    /// The see-through layer is drawn and composited (the scene has see-through surfaces and a lit view shows).
    pub(crate) layer: bool,
    /// Accumulating with `temporal_reach`: the scene was posed again since the last accumulated frame,
    /// from the upload that frame drew, and the surfaces' motion is drawn (`gpu::motion`).
    pub(crate) moving: bool,
    /// The last accumulated frame drew this upload, or the one this was posed again from with `moving`:
    /// a history that follows the scene's poses goes on; otherwise it starts again.
    pub(crate) continuous: bool,
}

impl Frame {
    /// The normals the AO passes read: the G-buffer's, or the shading normal's (`Renderer::ao_normal_maps`).
    pub(crate) fn ao_normal<'a>(&self, targets: &'a FrameTargets) -> &'a wgpu::Texture {
        if self.extras.ao_reads_shading_normal() {
            targets.shading_normal()
        } else {
            &targets.normal
        }
    }
}

/// The G-buffer pass for `frame` (its camera, back faces, optional targets): opaque materials first, with
/// early depth testing, alpha-masked ones after them; instances whose bounds lie outside the view are not
/// drawn.
pub(crate) fn record_gbuffer(
    pipes: &Pipelines,
    timer: &mut GpuTimer,
    encoder: &mut wgpu::CommandEncoder,
    scene: &GpuScene,
    targets: &FrameTargets,
    frame: &Frame,
) {
    let (clip_from_world, back_faces, extras) = (glam::Mat4::from_cols_array_2d(&frame.key.clip_from_world), frame.key.back_faces, frame.extras);
    let (depth_view, lin, nrm, alb, mat) =
        (view(&targets.depth), view(&targets.linear_depth), view(&targets.normal), view(&targets.albedo), view(&targets.material));
    let emi = extras.emission.then(|| view(targets.emission()));
    let shn = extras.normal_map.then(|| view(targets.shading_normal()));
    let views = [Some(&lin), Some(&nrm), Some(&alb), Some(&mat), emi.as_ref(), shn.as_ref()];
    let used = crate::gpu::pipelines::gbuffer_formats(extras).len();
    let attachments: Vec<_> = views[..used].iter().map(|v| v.and_then(attachment)).collect();
    let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some("gbuffer_pass"),
        color_attachments: &attachments,
        depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
            view: &depth_view,
            depth_ops: Some(wgpu::Operations { load: wgpu::LoadOp::Clear(0.0), store: wgpu::StoreOp::Store }),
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
    let frustum = crate::gpu::frustum::Frustum::from_clip(clip_from_world);
    let pipelines = pipes.gbuffer_for(extras);
    for masked in [false, true] {
        for double_sided in [false, true] {
            pass.set_pipeline(&pipelines[usize::from(masked)][usize::from(double_sided)]);
            let mut bound = usize::MAX;
            // With back faces drawn, every material goes through the two-sided pipelines.
            let two_sided = |m: usize| scene.double_sided[m] || back_faces;
            for draw in scene.draws.iter().filter(|d| scene.masked[d.material] == masked && two_sided(d.material) == double_sided) {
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
