//! The frame's last pass: the shading (or display) pass of `shaders/shade.wgsl` into the display or the
//! linear texture, its block and bindings written for the frame, its pipeline specialised on the views.

use anyhow::Result;
use ao_core::gpu::{filter_runs, AoStage, Pass};
use ao_core::AoParams;

use super::{Present, Renderer, ShadeUniform, View, ViewSpec};
use crate::gpu::gbuffer::Frame;
use crate::gpu::pipelines::{attachment, fullscreen_pipeline, view, ShadeVariant};
use crate::gpu::targets::{FrameTargets, DISPLAY_FORMAT, LINEAR_FORMAT};

impl Renderer {
    /// The shading (or display) pass into the display or the linear texture, with the pipeline compiled for
    /// the frame's views.
    pub(super) fn record_shade(
        &mut self,
        encoder: &mut wgpu::CommandEncoder,
        frame: &Frame,
        targets: &FrameTargets,
        params: &AoParams,
        spec: &ViewSpec,
        present: Present,
    ) -> Result<()> {
        let device = &self.ctx.device;
        let l = self.lighting;
        let sun = glam::Vec3::from(l.sun_direction).normalize_or_zero();
        let (gw, gh, guard) = (targets.width + 2 * targets.guard_band_px, targets.height + 2 * targets.guard_band_px, targets.guard_band_px);
        // The raw image the filter read, for the health view's filter mark.
        let half_raw = if params.half_resolution && params.samples > 0 && spec.views().any(|v| v == View::Health) {
            self.ao.half_image(gw, gh, guard, AoStage::Raw)
        } else {
            None
        };
        let p = frame.projection;
        self.ctx.queue.write_buffer(
            &self.pipes.shade_buffer,
            0,
            bytemuck::bytes_of(&ShadeUniform {
                world_from_view: frame.view_from_world.inverse().to_cols_array_2d(),
                sh: self.environment.sh,
                sun_direction: [sun.x, sun.y, sun.z, if l.sun_enabled { 1.0 } else { 0.0 }],
                sun_color: [l.sun_color[0], l.sun_color[1], l.sun_color[2], 1.0],
                inv_focal_px: [1.0 / p.focal_px[0], 1.0 / p.focal_px[1]],
                center_px: p.center_px,
                guard_band_px: targets.guard_band_px,
                split_x: spec.split.map(|f| f.clamp(0.0, 1.0) * targets.width as f32).unwrap_or(f32::INFINITY),
                exposure: l.exposure,
                depth_scale: 1.0 / frame.depth_white,
                orthographic: u32::from(p.orthographic),
                half_raw: u32::from(half_raw.is_some()),
                _pad: [0; 2],
            }),
        );
        let texture = |t: &wgpu::Texture| view(t);
        // The filtered AO at half size where the filter left it so (the shading upsamples it as it reads it).
        let filter = spec.views().any(View::needs_filter) && filter_runs(params);
        let half_filtered = if filter && self.is_stale(AoStage::Filtered, targets) { self.ao.half_image(gw, gh, guard, AoStage::Filtered) } else { None };
        let half_ao = half_filtered.is_some();
        let shading_normal = if frame.extras.normal_map { texture(targets.shading_normal()) } else { texture(&targets.normal) };
        let (depth, normal, albedo, emission, raw, filtered) = (
            texture(&targets.linear_depth),
            texture(&targets.normal),
            texture(&targets.albedo),
            // A scene without emission or normal maps binds stand-ins its shading never reads.
            if frame.extras.emission { texture(targets.emission()) } else { texture(&targets.albedo) },
            texture(targets.ao.raw()),
            texture(half_filtered.as_ref().unwrap_or(targets.ao.filtered(params))),
        );
        let layer = if frame.layer { texture(targets.layer()) } else { texture(&targets.albedo) };
        let material = texture(&targets.material);
        let raw_for_filter = texture(half_raw.as_ref().unwrap_or(targets.ao.raw()));
        // The history view reads the accumulation's history where it has one of this size.
        // At half resolution it is half size; the shading reads it at half the pixel.
        let history = (params.temporal == ao_core::Temporal::Accumulate && params.samples > 0)
            .then(|| self.accumulation.as_ref().and_then(|a| a.history_texture()))
            .flatten()
            .filter(|h| {
                (h.width(), h.height()) == (targets.width, targets.height) || (h.width(), h.height()) == (targets.width.div_ceil(2), targets.height.div_ceil(2))
            })
            .map(texture);
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("shade_bind_group"),
            layout: &self.pipes.shade_layout,
            entries: &ao_core::gpu::resources(
                0,
                [
                    self.pipes.shade_buffer.as_entire_binding(),
                    self.ao.uniform_buffer().as_entire_binding(),
                    wgpu::BindingResource::TextureView(&depth),
                    wgpu::BindingResource::TextureView(&normal),
                    wgpu::BindingResource::TextureView(&albedo),
                    wgpu::BindingResource::TextureView(&raw),
                    wgpu::BindingResource::TextureView(&filtered),
                    wgpu::BindingResource::TextureView(&self.pipes.env_texture),
                    wgpu::BindingResource::Sampler(&self.pipes.env_sampler),
                    wgpu::BindingResource::TextureView(&raw_for_filter),
                    wgpu::BindingResource::TextureView(history.as_ref().unwrap_or(&self.pipes.white_texture)),
                    wgpu::BindingResource::TextureView(&emission),
                    wgpu::BindingResource::TextureView(&shading_normal),
                    wgpu::BindingResource::TextureView(&layer),
                    wgpu::BindingResource::TextureView(&self.pipes.brdf_table),
                    wgpu::BindingResource::TextureView(&material),
                    wgpu::BindingResource::Sampler(&self.pipes.table_sampler),
                ],
            ),
        });
        let linear = present == Present::Linear;
        let output = if linear { view(&targets.linear) } else { view(&targets.display) };
        let split = spec.split.is_some();
        let key = ShadeVariant {
            linear,
            left: spec.left,
            right: if split { spec.right } else { spec.left },
            split,
            half_ao,
            emission: frame.extras.emission,
            normal_map: frame.extras.normal_map,
            layer: frame.layer,
            baked_ao: params.baked_ao,
            specular_occlusion: params.specular_occlusion,
            multibounce: params.multibounce,
        };
        let pipes = &self.pipes;
        let pipeline = pipes.shade_pipelines.get_or_build(key, || -> Result<_> {
            let (entry, format) = if linear { ("fs_linear", LINEAR_FORMAT) } else { ("fs_display", DISPLAY_FORMAT) };
            let constants = [
                ("LEFT_VIEW", f64::from(key.left.code())),
                ("RIGHT_VIEW", f64::from(key.right.code())),
                ("SPLIT", f64::from(u8::from(key.split))),
                ("HALF_AO", f64::from(u8::from(key.half_ao))),
                ("EMISSION", f64::from(u8::from(key.emission))),
                ("NORMAL_MAP", f64::from(u8::from(key.normal_map))),
                ("LAYER", f64::from(u8::from(key.layer))),
                ("BAKED_AO", f64::from(crate::gpu::pipelines::baked_ao_code(key.baked_ao))),
                ("SPECULAR_OCCLUSION", f64::from(u8::from(key.specular_occlusion))),
                ("MULTIBOUNCE", f64::from(u8::from(key.multibounce))),
            ];
            let label = format!("shade_pipeline {entry} {}|{} split={split} half_ao={half_ao}", key.left.name(), key.right.name());
            Ok(fullscreen_pipeline(device, &label, &pipes.shade_pipeline_layout, &pipes.shade_module, entry, format, &constants))
        })?;
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("shade_pass"),
            color_attachments: &[attachment(&output)],
            depth_stencil_attachment: None,
            timestamp_writes: self.timer.render_pass(Pass::Shade),
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &bind_group, &[]);
        pass.draw(0..3, 0..1);
        Ok(())
    }
}
