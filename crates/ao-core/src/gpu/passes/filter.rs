//! The reconstruction: both 1-D passes of the cross-bilateral filter, compiled per radius and edge weight,
//! with the accumulation's history lengths when the centre weighs by them.

use super::layout::{compute_pipeline, dispatch, resources, view};
use super::{filter_runs, AoInputs, AoPasses, AoTargets, Recorder};
use crate::gpu::timer::Pass;
use crate::{cpu, AoError, AoParams, FilterEdges};

/// What a pair of filter pipelines is specialised on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(super) struct FilterVariant {
    radius: u32,
    edges: FilterEdges,
    /// The centre weighs by its history length (`temporal_sharpen`).
    temporal: bool,
}

impl AoPasses {
    /// The history whose lengths the filter weighs its centre by: the one `set_filter_history` gave, when `params`
    /// accumulate with a `temporal_sharpen` above 0.
    fn filter_history(&self, params: &AoParams, targets: &AoTargets) -> Option<wgpu::Texture> {
        if params.temporal != crate::Temporal::Accumulate || params.temporal_sharpen <= 0.0 {
            return None;
        }
        let history = self.filter_history.lock().unwrap_or_else(std::sync::PoisonError::into_inner).clone();
        history.filter(|c| (c.width(), c.height()) == (targets.width, targets.height))
    }

    /// Both filter passes compiled for `params`' filter radius and edge weight.
    fn filter_pipelines(&self, device: &wgpu::Device, params: &AoParams, temporal: bool) -> Result<(wgpu::ComputePipeline, wgpu::ComputePipeline), AoError> {
        let key = FilterVariant { radius: params.filter_radius(), edges: params.filter_edges, temporal };
        self.filters.get_or_build(key, || {
            let surface = key.edges == FilterEdges::Surface;
            let constants =
                [("FILTER_RADIUS", f64::from(key.radius)), ("SURFACE", f64::from(u8::from(surface))), ("TEMPORAL", f64::from(u8::from(key.temporal)))];
            let make = |entry, axis| {
                let label = format!("ao_filter_{axis}_pipeline radius={} edges={}", key.radius, key.edges);
                compute_pipeline(device, &label, &self.filter_pipeline_layout, &self.filter_module, entry, &constants)
            };
            Ok((make("horizontal", "h")?, make("vertical", "v")?))
        })
    }

    /// The history of the accumulation the next filter runs after (`TemporalPass::record` sets it): with
    /// `temporal = accumulate` the filter's centre weighs by its history lengths (`temporal_sharpen`).
    pub fn set_filter_history(&self, history: Option<wgpu::Texture>) {
        *self.filter_history.lock().unwrap_or_else(std::sync::PoisonError::into_inner) = history;
    }

    /// Records both filter passes over the raw estimate, with the uniform the last `record_estimate` wrote
    /// (the same `params`). Does nothing where the filter does not run (width 1 or s = 0).
    pub fn record_filter(&self, rec: &mut Recorder<'_>, inputs: &AoInputs<'_>, targets: &AoTargets, params: &AoParams) -> Result<(), AoError> {
        self.record_filter_with(rec, inputs, targets, params, true)
    }

    /// `record_filter`, where at half resolution the filtered image is brought to full size only when
    /// `filtered_full_size`; otherwise it stays at half size (`half_filtered`) for a pass that upsamples it
    /// as it reads it (the shading does), and `record_half_upsample` brings it up later.
    pub fn record_filter_with(
        &self,
        rec: &mut Recorder<'_>,
        inputs: &AoInputs<'_>,
        targets: &AoTargets,
        params: &AoParams,
        filtered_full_size: bool,
    ) -> Result<(), AoError> {
        if !filter_runs(params) {
            return Ok(());
        }
        if params.half_resolution {
            // The half-size image, then its filtered AO brought to full size.
            let (gw, gh) = (inputs.depth.width(), inputs.depth.height());
            let (_, _, half) = self.half_resources(rec.device, gw, gh, params.guard_band_px);
            self.record_filter(rec, inputs, &half, &cpu::half_params(params))?;
            if !filtered_full_size {
                return Ok(());
            }
            return self.record_upsample(rec.device, rec.encoder, inputs, &half.filtered, &targets.filtered, params.guard_band_px);
        }
        let Recorder { device, encoder, timer, .. } = rec;
        let count = self.filter_history(params, targets);
        let (filter_h, filter_v) = self.filter_pipelines(device, params, count.is_some())?;
        let count_view = view(count.as_ref().unwrap_or(&self.history_stand_in));
        encoder.push_debug_group("ao_filter");
        for (pass_kind, pipeline, input, output) in
            [(Pass::AoFilterH, &filter_h, &targets.raw, &targets.temp), (Pass::AoFilterV, &filter_v, &targets.temp, &targets.filtered)]
        {
            let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("ao_filter_bind_group"),
                layout: &self.filter_layout,
                entries: &resources(
                    0,
                    [
                        self.uniform.as_entire_binding(),
                        wgpu::BindingResource::TextureView(&view(input)),
                        wgpu::BindingResource::TextureView(&view(output)),
                        wgpu::BindingResource::TextureView(&count_view),
                    ],
                ),
            });
            dispatch(encoder, pass_kind.label(), timer.compute_pass(pass_kind), pipeline, &bind_group, (targets.width, targets.height));
        }
        encoder.pop_debug_group();
        Ok(())
    }
}
