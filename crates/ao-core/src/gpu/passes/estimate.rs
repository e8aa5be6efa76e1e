//! The estimate pass: one pipeline per method and setting it branches on, the clear for s = 0, and the
//! depth pyramid before it when `depth_mips` is on.

use super::layout::{compute_pipeline, dispatch, resources, view};
use super::{AoInputs, AoPasses, AoTargets, EstimateHints, Recorder};
use crate::gpu::timer::Pass;
use crate::{AoError, AoParams, DepthPrecision, Method};

/// What an estimate does with the sums target (`AoTargets`' sums, `shaders/estimate.wgsl`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(super) enum Sums {
    /// Neither written nor read.
    Off,
    /// Written beside the estimate (`EstimateHints::keep_sums`).
    Keep,
    /// Read instead of sampling, and shaped again (`record_reshape`).
    Reshape,
}

/// What an estimate pipeline is specialised on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(super) struct EstimateVariant {
    method: Method,
    samples: u32,
    directions: u32,
    steps: u32,
    depth_f16: bool,
    lod: bool,
    renormalize: bool,
    depth_mips: bool,
    sums: Sums,
}

/// Whether the estimate for `params` is the one kept for `kept` (made with `EstimateHints::keep_sums`)
/// shaped again, so that `AoPasses::record_reshape` can make it without sampling: any method at full
/// resolution, not accumulating, with s > 0, and `params` differing from `kept` at most in the strength
/// σ (Alchemy's) and the contrast k among the parameters the estimate reads
/// (`AoParams::estimate_inputs`; the filter's may differ either way).
pub fn reshapes(kept: &AoParams, params: &AoParams) -> bool {
    let keeps = |p: &AoParams| !p.half_resolution && p.temporal != crate::Temporal::Accumulate && p.samples > 0;
    let (kept, params) = (kept.estimate_inputs(), params.estimate_inputs());
    keeps(&kept) && keeps(&params) && kept.same_but_shape(&params)
}

/// Checks `params` and that the G-buffer `inputs` are the size of `targets` with the guard band.
fn check_sizes(inputs: &AoInputs<'_>, targets: &AoTargets, params: &AoParams) -> Result<(), AoError> {
    params.validate()?;
    let guard = 2 * params.guard_band_px;
    let (gw, gh) = (inputs.depth.width(), inputs.depth.height());
    if gw != targets.width + guard || gh != targets.height + guard {
        return Err(AoError::Size(format!(
            "G-buffer is {gw}x{gh}, but AO targets of {}x{} with a guard band of {} px need {}x{}",
            targets.width,
            targets.height,
            params.guard_band_px,
            targets.width + guard,
            targets.height + guard
        )));
    }
    if inputs.normal.width() != gw || inputs.normal.height() != gh {
        return Err(AoError::Size(format!("normal texture is {}x{}, depth is {gw}x{gh}", inputs.normal.width(), inputs.normal.height())));
    }
    Ok(())
}

impl AoPasses {
    /// The estimate compiled for `params`' sample count, depth precision and LOD switch.
    fn estimate_pipeline(&self, device: &wgpu::Device, params: &AoParams, sums: Sums) -> Result<wgpu::ComputePipeline, AoError> {
        let (directions, steps) = params.directions_and_steps();
        let key = EstimateVariant {
            method: params.method,
            samples: params.samples,
            directions,
            steps,
            depth_f16: params.depth_precision == DepthPrecision::F16,
            lod: params.lod && params.method.own_fields().contains(&crate::Field::lod),
            renormalize: params.border_renormalize,
            depth_mips: params.depth_mips,
            sums,
        };
        self.estimates.get_or_build(key, || {
            let label = format!(
                "ao_estimate_pipeline method={} s={} directions={} steps={} f16={} lod={} renormalize={} mips={} sums={:?}",
                key.method, key.samples, key.directions, key.steps, key.depth_f16, key.lod, key.renormalize, key.depth_mips, key.sums
            );
            let constants = [
                ("SAMPLES", f64::from(key.samples)),
                ("DIRECTIONS", f64::from(key.directions)),
                ("STEPS", f64::from(key.steps)),
                ("DEPTH_F16", f64::from(u8::from(key.depth_f16))),
                ("LOD", f64::from(u8::from(key.lod))),
                ("RENORMALIZE", f64::from(u8::from(key.renormalize))),
                ("DEPTH_MIPS", f64::from(u8::from(key.depth_mips))),
                ("KEEP_SUMS", f64::from(u8::from(key.sums == Sums::Keep))),
                ("RESHAPE", f64::from(u8::from(key.sums == Sums::Reshape))),
            ];
            let index = Method::ALL.iter().position(|m| *m == key.method).unwrap_or(0);
            // Alchemy at a fixed sample count (no LOD) up to `crate::gpu::shaders::SPIRAL_LITERALS_MAX` gets a
            // module of its own whose `spiral_point` answers from literals (docs/performance.md, "The
            // estimate's per-sample work").
            // A reshape samples nothing, so it takes the shared module.
            if key.method == Method::Alchemy && !key.lod && key.sums != Sums::Reshape && crate::gpu::shaders::spiral_literals(key.samples) {
                let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
                    label: Some("ao_estimate_alchemy_spiral_shader"),
                    source: wgpu::ShaderSource::Wgsl(crate::gpu::shaders::compose_estimate_with_spiral(key.method, key.samples).into()),
                });
                return compute_pipeline(device, &label, &self.estimate_pipeline_layout, &module, "main", &constants);
            }
            compute_pipeline(device, &label, &self.estimate_pipeline_layout, &self.estimate_modules[index], "main", &constants)
        })
    }

    /// Records the estimate alone (s = 0: a clear to A = 1) and writes the uniform the filter uses too.
    pub fn record_estimate(&self, rec: &mut Recorder<'_>, inputs: &AoInputs<'_>, targets: &AoTargets, params: &AoParams) -> Result<(), AoError> {
        self.record_estimate_with(rec, inputs, targets, params, EstimateHints::default())
    }

    /// `record_estimate` with what the caller knows of the frame (`EstimateHints`).
    pub fn record_estimate_with(
        &self,
        rec: &mut Recorder<'_>,
        inputs: &AoInputs<'_>,
        targets: &AoTargets,
        params: &AoParams,
        hints: EstimateHints,
    ) -> Result<(), AoError> {
        check_sizes(inputs, targets, params)?;
        if params.half_resolution && params.samples > 0 {
            return self.record_half_estimate(rec, inputs, targets, params, hints);
        }
        let sums = if hints.keep_sums && reshapes(params, params) { Sums::Keep } else { Sums::Off };
        let Recorder { device, queue, encoder, timer } = rec;
        self.write_uniform(queue, params, &inputs.projection, [targets.width, targets.height]);
        let estimate = if params.samples == 0 { None } else { Some(self.estimate_pipeline(device, params, sums)?) };
        let depth_view = view(inputs.depth);

        let Some(estimate) = estimate else {
            // A = 1 everywhere: clear instead of estimating.
            let raw_view = view(&targets.raw);
            encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("ao_estimate_clear"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &raw_view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations { load: wgpu::LoadOp::Clear(wgpu::Color::WHITE), store: wgpu::StoreOp::Store },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            return Ok(());
        };

        encoder.push_debug_group("ao_estimate");
        // The pyramid is built in the same submission, so its cost counts in the estimate's time.
        let (pyramid, levels) = self.pyramid(device, (inputs.depth.width(), inputs.depth.height()));
        if params.depth_mips {
            self.record_pyramid(device, encoder, &depth_view, &pyramid, levels);
        }
        let bind_group = self.estimate_bind_group(device, inputs, targets, &pyramid, sums, self.accumulates(params));
        dispatch(encoder, "ao_estimate_pass", timer.compute_pass(Pass::AoEstimate), &estimate, &bind_group, (targets.width, targets.height));
        encoder.pop_debug_group();
        Ok(())
    }

    /// The estimate's bindings: the inputs, the pattern, the raw target (or the accumulation's input), the
    /// pyramid, and the sums target where `sums` writes or reads it (stand-ins otherwise).
    fn estimate_bind_group(
        &self,
        device: &wgpu::Device,
        inputs: &AoInputs<'_>,
        targets: &AoTargets,
        pyramid: &wgpu::Texture,
        sums: Sums,
        accumulating: bool,
    ) -> wgpu::BindGroup {
        let (written, read) = match sums {
            Sums::Off => (&self.sums_stand_ins.0, &self.sums_stand_ins.1),
            Sums::Keep => (targets.sums(device), &self.sums_stand_ins.1),
            Sums::Reshape => (&self.sums_stand_ins.0, targets.sums(device)),
        };
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("ao_estimate_bind_group"),
            layout: &self.estimate_layout,
            entries: &resources(
                0,
                [
                    self.uniform.as_entire_binding(),
                    wgpu::BindingResource::TextureView(&view(inputs.depth)),
                    wgpu::BindingResource::TextureView(&view(inputs.normal)),
                    self.pattern.as_entire_binding(),
                    wgpu::BindingResource::TextureView(&view(targets.estimate_target(accumulating))),
                    wgpu::BindingResource::TextureView(&view(pyramid)),
                    wgpu::BindingResource::TextureView(&view(written)),
                    wgpu::BindingResource::TextureView(&view(read)),
                ],
            ),
        })
    }

    /// Makes the raw estimate for `params` from the sums an estimate for `kept` left (recorded with
    /// `EstimateHints::keep_sums` into these `targets`, from the same inputs, nothing recorded into them
    /// since): where `reshapes(kept, params)`, without sampling, the same texels bit for bit as an estimate
    /// for `params`; elsewhere an `AoError::Unsupported` naming why (inputs of another size: `AoError::Size`),
    /// and nothing is recorded. Writes the
    /// uniform the filter uses, as `record_estimate` does; timed as `Pass::AoReshape`.
    pub fn record_reshape(
        &self,
        rec: &mut Recorder<'_>,
        inputs: &AoInputs<'_>,
        targets: &AoTargets,
        kept: &AoParams,
        params: &AoParams,
    ) -> Result<(), AoError> {
        check_sizes(inputs, targets, params)?;
        if !reshapes(kept, params) {
            return Err(AoError::Unsupported(
                "a reshape needs full resolution, no accumulation, s > 0, and the kept estimate's parameters but for sigma and contrast".into(),
            ));
        }
        if !targets.has_sums() {
            return Err(AoError::Unsupported("no estimate has kept its sums in these targets (EstimateHints::keep_sums)".into()));
        }
        let Recorder { device, queue, encoder, timer } = rec;
        self.write_uniform(queue, params, &inputs.projection, [targets.width, targets.height]);
        let pipeline = self.estimate_pipeline(device, params, Sums::Reshape)?;
        let (pyramid, _) = self.pyramid(device, (inputs.depth.width(), inputs.depth.height()));
        let bind_group = self.estimate_bind_group(device, inputs, targets, &pyramid, Sums::Reshape, false);
        dispatch(encoder, "ao_reshape_pass", timer.compute_pass(Pass::AoReshape), &pipeline, &bind_group, (targets.width, targets.height));
        Ok(())
    }
}
