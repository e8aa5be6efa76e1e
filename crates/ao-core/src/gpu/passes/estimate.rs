//! The estimate pass: one pipeline per method and setting it branches on, the clear for s = 0, and the
//! depth pyramid before it when `depth_mips` is on.

use wgpu::util::DeviceExt;

use super::layout::PipelineCache;
use super::layout::{compute_pipeline, dispatch, entries, params_entry, pipeline_layout, resources, storage_buffer_entry, storage_texture_entry};
use super::layout::{storage_texture_entry_as, texture_entry, view, Recorder};
use super::targets::{texture_2d, AoInputs, AoTargets, SUMS_FORMAT};
use crate::error::AoError;
use crate::gpu::shaders;
use crate::gpu::timer::Pass;
use crate::method::Method;
use crate::params::{AoParams, DepthPrecision, Field, Temporal};
use crate::pattern;

/// What an estimate does with the sums target (`AoTargets`' sums, `shaders/estimate.wgsl`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) enum Sums {
    /// Neither written nor read.
    Off,
    /// Written beside the estimate (`EstimateHints::keep_sums`).
    Keep,
    /// Read instead of sampling, and shaped again (`record_reshape`).
    Reshape,
}

/// What an estimate pipeline is specialised on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
struct EstimateVariant {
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
    let keeps = |p: &AoParams| !p.half_resolution && p.temporal != Temporal::Accumulate && p.samples > 0;
    let (kept, params) = (kept.estimate_inputs(), params.estimate_inputs());
    keeps(&kept) && keeps(&params) && kept.same_but_shape(&params)
}

/// The estimate's layout, one module per method, its pipelines, the sample pattern and the sums' stand-ins.
pub(crate) struct EstimatePass {
    layout: wgpu::BindGroupLayout,
    pipeline_layout: wgpu::PipelineLayout,
    /// One module per method, in `Method::ALL` order.
    modules: Vec<wgpu::ShaderModule>,
    pipelines: PipelineCache<EstimateVariant, wgpu::ComputePipeline>,
    pattern: wgpu::Buffer,
    /// 1x1 sums textures bound where the estimate neither writes nor reads the sums target: (written, read).
    sums_stand_ins: (wgpu::Texture, wgpu::Texture),
}

/// One estimate dispatch besides its inputs and targets: the pipeline, the uniform, the depth pyramid, what
/// becomes of the sums (a reshape is labelled and timed as one) and whether an accumulation takes the result.
pub(crate) struct EstimateRun<'a> {
    pub pipeline: &'a wgpu::ComputePipeline,
    pub uniform: &'a wgpu::Buffer,
    pub pyramid: &'a wgpu::Texture,
    pub sums: Sums,
    pub accumulating: bool,
}

impl EstimatePass {
    pub(crate) fn new(device: &wgpu::Device) -> Self {
        let modules = Method::ALL
            .iter()
            .map(|method| {
                device.create_shader_module(wgpu::ShaderModuleDescriptor {
                    label: Some(&format!("ao_estimate_{method}_shader")),
                    source: wgpu::ShaderSource::Wgsl(shaders::compose_estimate(*method).into()),
                })
            })
            .collect();
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("ao_estimate_bind_group_layout"),
            entries: &entries(
                0,
                [
                    params_entry,
                    texture_entry,
                    texture_entry,
                    storage_buffer_entry,
                    storage_texture_entry,
                    texture_entry,
                    |b| storage_texture_entry_as(b, SUMS_FORMAT),
                    texture_entry,
                ],
            ),
        });
        let pattern = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("ao_pattern_table"),
            contents: bytemuck::cast_slice(&pattern::pattern_table()),
            usage: wgpu::BufferUsages::STORAGE,
        });
        Self {
            pipeline_layout: pipeline_layout(device, "ao_estimate_pipeline_layout", &layout),
            layout,
            modules,
            pipelines: PipelineCache::default(),
            pattern,
            sums_stand_ins: (
                texture_2d(device, "ao_sums_written_stand_in", 1, 1, SUMS_FORMAT, wgpu::TextureUsages::STORAGE_BINDING),
                texture_2d(device, "ao_sums_read_stand_in", 1, 1, SUMS_FORMAT, wgpu::TextureUsages::TEXTURE_BINDING),
            ),
        }
    }

    /// How many pipelines it has built.
    pub(crate) fn built(&self) -> usize {
        self.pipelines.built()
    }

    /// The estimate compiled for `params`' sample count, depth precision and LOD switch.
    pub(crate) fn pipeline(&self, device: &wgpu::Device, params: &AoParams, sums: Sums) -> Result<wgpu::ComputePipeline, AoError> {
        let (directions, steps) = params.directions_and_steps();
        let key = EstimateVariant {
            method: params.method,
            samples: params.samples,
            directions,
            steps,
            depth_f16: params.depth_precision == DepthPrecision::F16,
            lod: params.lod && params.method.own_fields().contains(&Field::lod),
            renormalize: params.border_renormalize,
            depth_mips: params.depth_mips,
            sums,
        };
        self.pipelines.get_or_build(key, || {
            // Every field the pipeline is specialised on, as the key's derived Debug spells them.
            let label = format!("ao_estimate_pipeline {key:?}");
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
            // Alchemy at a fixed sample count (no LOD) up to `shaders::SPIRAL_LITERALS_MAX` gets a
            // module of its own whose `spiral_point` answers from literals (docs/performance.md, "The
            // estimate's per-sample work").
            // A reshape samples nothing, so it takes the shared module.
            if key.method == Method::Alchemy && !key.lod && key.sums != Sums::Reshape && shaders::spiral_literals(key.samples) {
                let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
                    label: Some("ao_estimate_alchemy_spiral_shader"),
                    source: wgpu::ShaderSource::Wgsl(shaders::compose_estimate_with_spiral(key.method, key.samples).into()),
                });
                return compute_pipeline(device, &label, &self.pipeline_layout, &module, "main", &constants);
            }
            compute_pipeline(device, &label, &self.pipeline_layout, &self.modules[index], "main", &constants)
        })
    }

    /// Records one estimate dispatch over `targets` from `inputs`.
    pub(crate) fn record(&self, rec: &mut Recorder<'_>, inputs: &AoInputs<'_>, targets: &AoTargets, run: &EstimateRun<'_>) {
        let bind_group = self.bind_group(rec.device, inputs, targets, run);
        let (label, pass) = if run.sums == Sums::Reshape { ("ao_reshape_pass", Pass::AoReshape) } else { ("ao_estimate_pass", Pass::AoEstimate) };
        dispatch(rec.encoder, label, rec.timer.compute_pass(pass), run.pipeline, &bind_group, (targets.width, targets.height));
    }

    /// The estimate's bindings: the inputs, the pattern, the raw target (or the accumulation's input), the
    /// pyramid, and the sums target where `sums` writes or reads it (stand-ins otherwise).
    fn bind_group(&self, device: &wgpu::Device, inputs: &AoInputs<'_>, targets: &AoTargets, run: &EstimateRun<'_>) -> wgpu::BindGroup {
        let (written, read) = match run.sums {
            Sums::Off => (&self.sums_stand_ins.0, &self.sums_stand_ins.1),
            Sums::Keep => (targets.sums(device), &self.sums_stand_ins.1),
            Sums::Reshape => (&self.sums_stand_ins.0, targets.sums(device)),
        };
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("ao_estimate_bind_group"),
            layout: &self.layout,
            entries: &resources(
                0,
                [
                    run.uniform.as_entire_binding(),
                    wgpu::BindingResource::TextureView(&view(inputs.depth)),
                    wgpu::BindingResource::TextureView(&view(inputs.normal)),
                    self.pattern.as_entire_binding(),
                    wgpu::BindingResource::TextureView(&view(targets.estimate_target(run.accumulating))),
                    wgpu::BindingResource::TextureView(&view(run.pyramid)),
                    wgpu::BindingResource::TextureView(&view(written)),
                    wgpu::BindingResource::TextureView(&view(read)),
                ],
            ),
        })
    }
}

/// Clears `targets`' raw target to A = 1 (the estimate for s = 0).
pub(crate) fn record_clear(encoder: &mut wgpu::CommandEncoder, targets: &AoTargets) {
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
}
