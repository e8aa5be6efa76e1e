//! The reconstruction: both 1-D passes of the cross-bilateral filter, compiled per radius and edge weight,
//! with the accumulation's history lengths when the centre weighs by them.

use std::sync::Mutex;

use super::layout::PipelineCache;
use super::layout::{compute_pipeline, dispatch, entries, params_entry, pipeline_layout, resources, storage_texture_entry, texture_entry, view, Recorder};
use super::targets::AoTargets;
use crate::error::AoError;
use crate::gpu::shaders;
use crate::gpu::timer::Pass;
use crate::params::{AoParams, FilterEdges, Temporal};

/// What a pair of filter pipelines is specialised on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
struct FilterVariant {
    radius: u32,
    edges: FilterEdges,
    /// The centre weighs by its history length (`temporal_sharpen`).
    temporal: bool,
}

/// The filter's layout, module and pipelines, and the history it may weigh its centre by.
pub(crate) struct FilterPass {
    layout: wgpu::BindGroupLayout,
    pipeline_layout: wgpu::PipelineLayout,
    module: wgpu::ShaderModule,
    /// (horizontal, vertical) per filter radius and edge weight.
    pipelines: PipelineCache<FilterVariant, (wgpu::ComputePipeline, wgpu::ComputePipeline)>,
    /// The history of the accumulation the filter runs after (`set_history`).
    history: Mutex<Option<wgpu::Texture>>,
    /// A 1x1 texture bound in its place when the filter does not read it.
    history_stand_in: wgpu::Texture,
}

impl FilterPass {
    pub(crate) fn new(device: &wgpu::Device) -> Self {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("ao_filter_shader"),
            source: wgpu::ShaderSource::Wgsl(shaders::compose(shaders::AO_FILTER).into()),
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("ao_filter_bind_group_layout"),
            entries: &entries(0, [params_entry, texture_entry, storage_texture_entry, texture_entry]),
        });
        Self {
            pipeline_layout: pipeline_layout(device, "ao_filter_pipeline_layout", &layout),
            layout,
            module,
            pipelines: PipelineCache::default(),
            history: Mutex::new(None),
            history_stand_in: device.create_texture(&wgpu::TextureDescriptor {
                label: Some("ao_filter_history_stand_in"),
                size: wgpu::Extent3d { width: 1, height: 1, depth_or_array_layers: 1 },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: wgpu::TextureFormat::R32Float,
                usage: wgpu::TextureUsages::TEXTURE_BINDING,
                view_formats: &[],
            }),
        }
    }

    /// How many pipelines it has built.
    pub(crate) fn built(&self) -> usize {
        self.pipelines.built()
    }

    /// The history whose lengths the filter weighs its centre by: the one `set_history` gave, when `params`
    /// accumulate with a `temporal_sharpen` above 0.
    fn history(&self, params: &AoParams, targets: &AoTargets) -> Option<wgpu::Texture> {
        if params.temporal != Temporal::Accumulate || params.temporal_sharpen <= 0.0 {
            return None;
        }
        let history = self.history.lock().unwrap_or_else(std::sync::PoisonError::into_inner).clone();
        history.filter(|c| (c.width(), c.height()) == (targets.width, targets.height))
    }

    /// Sets the history of the accumulation the next filter runs after.
    pub(crate) fn set_history(&self, history: Option<wgpu::Texture>) {
        *self.history.lock().unwrap_or_else(std::sync::PoisonError::into_inner) = history;
    }

    /// Both filter passes compiled for `params`' filter radius and edge weight.
    fn pipelines(&self, device: &wgpu::Device, params: &AoParams, temporal: bool) -> Result<(wgpu::ComputePipeline, wgpu::ComputePipeline), AoError> {
        let key = FilterVariant { radius: params.filter_radius(), edges: params.filter_edges, temporal };
        self.pipelines.get_or_build(key, || {
            let surface = key.edges == FilterEdges::Surface;
            let constants =
                [("FILTER_RADIUS", f64::from(key.radius)), ("SURFACE", f64::from(u8::from(surface))), ("TEMPORAL", f64::from(u8::from(key.temporal)))];
            let make = |entry, axis| {
                let label = format!("ao_filter_{axis}_pipeline radius={} edges={}", key.radius, key.edges);
                compute_pipeline(device, &label, &self.pipeline_layout, &self.module, entry, &constants)
            };
            Ok((make("horizontal", "h")?, make("vertical", "v")?))
        })
    }

    /// Records both passes over `targets`' raw estimate into its filtered target, at the targets' own size,
    /// reading the parameters from `uniform`.
    pub(crate) fn record(&self, rec: &mut Recorder<'_>, uniform: &wgpu::Buffer, targets: &AoTargets, params: &AoParams) -> Result<(), AoError> {
        let Recorder { device, encoder, timer, .. } = rec;
        let count = self.history(params, targets);
        let (filter_h, filter_v) = self.pipelines(device, params, count.is_some())?;
        let count_view = view(count.as_ref().unwrap_or(&self.history_stand_in));
        encoder.push_debug_group("ao_filter");
        for (pass_kind, pipeline, input, output) in
            [(Pass::AoFilterH, &filter_h, &targets.raw, &targets.temp), (Pass::AoFilterV, &filter_v, &targets.temp, &targets.filtered)]
        {
            let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("ao_filter_bind_group"),
                layout: &self.layout,
                entries: &resources(
                    0,
                    [
                        uniform.as_entire_binding(),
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
