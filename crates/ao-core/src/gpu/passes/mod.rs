//! The AO passes on wgpu: the obscurance estimate (`shaders/estimate.wgsl` with one of the estimators
//! `shaders/estimate_{alchemy,vo,hbao,gtao}.wgsl`) and the separable
//! cross-bilateral reconstruction (`shaders/ao_filter.wgsl`, a horizontal and a vertical entry point).
//!
//! `AoPasses` owns pipelines, layouts and the constant pattern table; `AoTargets` owns the size-dependent AO
//! textures and is rebuilt on resize. Work the view does not need is skipped: s = 0 clears the raw target to
//! 1 without running the estimate, and the filter runs only when asked for and wider than one tap.
//!
//! Each pass is a part of its own file (`EstimatePass`, `FilterPass`, `HalfRes`, `DepthPyramid`) that knows
//! nothing of the others; `AoPasses` here holds them with what they share (the uniform, the frame and the
//! accumulation's state) and decides which run, in what order and at what size.

mod estimate;
mod filter;
mod half_res;
mod layout;
mod pyramid;
mod targets;

pub use estimate::reshapes;
pub(crate) use layout::{compute_pipeline, dispatch, params_entry, pipeline_layout, storage_texture_entry, texture_entry, uniform_entry};
pub use layout::{entries, resources, PipelineCache, Recorder, WORKGROUP_SIZE};
pub(crate) use layout::{storage_texture_entry_as, view};
pub(crate) use targets::{ao_texture, texture_2d};
pub use targets::{filter_runs, AoInputs, AoStage, AoTargets, EstimateHints, GpuGBuffer, AO_FORMAT};

use std::sync::atomic::{AtomicBool, AtomicU32, Ordering};

use estimate::{record_clear, EstimatePass, EstimateRun, Sums};
use filter::FilterPass;
use half_res::HalfRes;
use pyramid::DepthPyramid;
use targets::check_sizes;

use crate::cpu::half_res::{half_params, half_projection};
use crate::error::AoError;
use crate::gpu::context::validated;
use crate::gpu::uniform::AoUniform;
use crate::params::{AoParams, Temporal};
use crate::projection::Projection;

/// Pipelines, layouts and constant buffers of the estimate and the filter.
///
/// The values the passes branch on and loop over (the sample count, 16-bit depth, shader LOD, the filter
/// radius) are pipeline-overridable constants, so each setting gets a pipeline compiled for it, built the
/// first time it is used and kept. With them known at compile time the compiler can unroll the loops and drop
/// the branches, which measured clearly faster on lavapipe (docs/performance.md, "Parameter buffers and
/// pipeline constants").
pub struct AoPasses {
    estimate: EstimatePass,
    filter: FilterPass,
    half: HalfRes,
    pyramid: DepthPyramid,
    uniform: wgpu::Buffer,
    /// The frame of an accumulation the next uniform is written for (`set_frame`).
    frame: AtomicU32,
    /// Whether a `TemporalPass` accumulates the next estimates (`set_accumulating`).
    accumulating: AtomicBool,
}

impl AoPasses {
    /// Builds the pipelines; a shader or layout the device rejects comes back as an error.
    pub fn new(device: &wgpu::Device) -> Result<Self, AoError> {
        validated(device, "building the AO pipelines", || Self {
            estimate: EstimatePass::new(device),
            filter: FilterPass::new(device),
            half: HalfRes::new(device),
            pyramid: DepthPyramid::new(device),
            uniform: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("ao_uniform"),
                size: std::mem::size_of::<AoUniform>() as u64,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
            frame: AtomicU32::new(0),
            accumulating: AtomicBool::new(false),
        })
    }

    /// Sets the frame of an accumulation the next estimates are for: with `temporal = accumulate` the
    /// pattern turns by `pattern::frame_offsets(frame)` (frame 0 is the still frame's pattern); without, it
    /// is ignored.
    pub fn set_frame(&self, frame: u32) {
        self.frame.store(frame, Ordering::Relaxed);
    }

    /// Says whether a `TemporalPass` will accumulate the next estimates (`Accumulation` in the viewer sets
    /// it each frame). Only then does an estimate with `temporal = accumulate` leave its result for the
    /// accumulation instead of in the raw target; without it such an estimate is a still frame's estimate
    /// with the frame's turn of the pattern, in the raw target as always.
    pub fn set_accumulating(&self, accumulating: bool) {
        self.accumulating.store(accumulating, Ordering::Relaxed);
    }

    /// Whether the estimates for `params` are accumulated (`set_accumulating` and `temporal = accumulate`).
    pub fn accumulates(&self, params: &AoParams) -> bool {
        params.temporal == Temporal::Accumulate && self.accumulating.load(Ordering::Relaxed)
    }

    /// How many pipelines the passes have built so far (`PipelineCache::built`).
    pub fn pipelines_built(&self) -> usize {
        self.estimate.built() + self.filter.built() + self.half.built()
    }

    /// The frame `set_frame` last set.
    pub fn frame(&self) -> u32 {
        self.frame.load(Ordering::Relaxed)
    }

    /// Writes the uniform for `params` (the estimate does this itself; views that only need the parameters,
    /// such as a shader-LOD map, call it directly).
    pub fn write_uniform(&self, queue: &wgpu::Queue, params: &AoParams, projection: &Projection, out_size: [u32; 2]) {
        // At half resolution the passes that read it run on the half-size image.
        let uniform = if params.half_resolution {
            AoUniform::new(&half_params(params), &half_projection(projection, params.guard_band_px), out_size.map(|v| v.div_ceil(2)), self.frame())
        } else {
            AoUniform::new(params, projection, out_size, self.frame())
        };
        queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(&uniform));
    }

    /// The uniform buffer (`AoUniform` in `shaders/common.wgsl`), for passes that read the parameters.
    pub fn uniform_buffer(&self) -> &wgpu::Buffer {
        &self.uniform
    }

    /// Records the estimate and, when `filter` is true, the reconstruction, for one frame.
    ///
    /// The uniform is written through `queue`, so record at most once per submission. Timed passes are
    /// `Pass::AoEstimate`, `Pass::AoFilterH` and `Pass::AoFilterV`.
    pub fn record(&self, rec: &mut Recorder<'_>, inputs: &AoInputs<'_>, targets: &AoTargets, params: &AoParams, filter: bool) -> Result<(), AoError> {
        self.record_estimate(rec, inputs, targets, params)?;
        if filter {
            self.record_filter(rec, inputs, targets, params)?;
        }
        Ok(())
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
        self.write_uniform(rec.queue, params, &inputs.projection, [targets.width, targets.height]);
        if params.samples == 0 {
            // A = 1 everywhere: clear instead of estimating.
            record_clear(rec.encoder, targets);
            return Ok(());
        }
        let pipeline = self.estimate.pipeline(rec.device, params, sums)?;
        rec.encoder.push_debug_group("ao_estimate");
        // The pyramid is built in the same submission, so its cost counts in the estimate's time.
        let (pyramid, levels) = self.pyramid.texture(rec.device, (inputs.depth.width(), inputs.depth.height()));
        if params.depth_mips {
            self.pyramid.record(rec.device, rec.encoder, &view(inputs.depth), &pyramid, levels);
        }
        let run = EstimateRun { pipeline: &pipeline, uniform: &self.uniform, pyramid: &pyramid, sums, accumulating: self.accumulates(params) };
        self.estimate.record(rec, inputs, targets, &run);
        rec.encoder.pop_debug_group();
        Ok(())
    }

    /// The estimate at half resolution: the G-buffer point-sampled to half size (kept while `hints`'
    /// G-buffer key stays the same), the estimate there, and its raw AO brought to full size when
    /// `hints.raw_full_size` (the filter, when it runs, does the same with its output).
    fn record_half_estimate(
        &self,
        rec: &mut Recorder<'_>,
        inputs: &AoInputs<'_>,
        targets: &AoTargets,
        params: &AoParams,
        hints: EstimateHints,
    ) -> Result<(), AoError> {
        let guard = params.guard_band_px;
        let (depth, normal, half) = self.half.record_downsample(rec.device, rec.encoder, inputs, guard, hints.gbuffer_key)?;
        let half_inputs = AoInputs { depth: &depth, normal: &normal, projection: half_projection(&inputs.projection, guard) };
        self.record_estimate(rec, &half_inputs, &half, &half_params(params))?;
        if !hints.raw_full_size {
            return Ok(());
        }
        self.half.record_upsample(rec.device, rec.encoder, inputs, &half.raw, &targets.raw, guard)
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
        self.write_uniform(rec.queue, params, &inputs.projection, [targets.width, targets.height]);
        let pipeline = self.estimate.pipeline(rec.device, params, Sums::Reshape)?;
        let (pyramid, _) = self.pyramid.texture(rec.device, (inputs.depth.width(), inputs.depth.height()));
        let run = EstimateRun { pipeline: &pipeline, uniform: &self.uniform, pyramid: &pyramid, sums: Sums::Reshape, accumulating: false };
        self.estimate.record(rec, inputs, targets, &run);
        Ok(())
    }

    /// The history of the accumulation the next filter runs after (`TemporalPass::record` sets it): with
    /// `temporal = accumulate` the filter's centre weighs by its history lengths (`temporal_sharpen`).
    pub fn set_filter_history(&self, history: Option<wgpu::Texture>) {
        self.filter.set_history(history);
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
        if !params.half_resolution {
            return self.filter.record(rec, &self.uniform, targets, params);
        }
        // The half-size image, then its filtered AO brought to full size.
        let (gw, gh) = (inputs.depth.width(), inputs.depth.height());
        let (_, _, half) = self.half.resources(rec.device, gw, gh, params.guard_band_px);
        self.record_filter(rec, inputs, &half, &half_params(params))?;
        if !filtered_full_size {
            return Ok(());
        }
        self.half.record_upsample(rec.device, rec.encoder, inputs, &half.filtered, &targets.filtered, params.guard_band_px)
    }

    /// The half-resolution image of `stage` held for a full G-buffer of `gw` x `gh` with `guard` px of
    /// guard band (what `record_estimate_with` or `record_filter_with` left at half size), if one is held.
    pub fn half_image(&self, gw: u32, gh: u32, guard: u32, stage: AoStage) -> Option<wgpu::Texture> {
        self.half.image(gw, gh, guard, stage)
    }

    /// Brings the last half-resolution image of `stage` (left at half size by `record_estimate_with`
    /// without `raw_full_size`, or by `record_filter_with` without `filtered_full_size`, for these `inputs`
    /// and `params`) to full size in `targets`. Errors when the half-size image held is for another
    /// G-buffer size.
    pub fn record_half_upsample(
        &self,
        rec: &mut Recorder<'_>,
        inputs: &AoInputs<'_>,
        targets: &AoTargets,
        params: &AoParams,
        stage: AoStage,
    ) -> Result<(), AoError> {
        let (gw, gh, guard) = (inputs.depth.width(), inputs.depth.height(), params.guard_band_px);
        let half =
            self.half_image(gw, gh, guard, stage).ok_or_else(|| AoError::Size(format!("no half-resolution {stage:?} image held for a {gw}x{gh} G-buffer")))?;
        self.half.record_upsample(rec.device, rec.encoder, inputs, &half, targets.image(stage), guard)
    }

    /// Where an accumulation of `params` runs: `targets` and the projection of `inputs` at full resolution;
    /// at half resolution the half-size targets the estimate wrote and their projection.
    pub fn accumulation_targets(&self, device: &wgpu::Device, inputs: &AoInputs<'_>, targets: &AoTargets, params: &AoParams) -> (AoTargets, Projection) {
        if !(params.half_resolution && params.samples > 0) {
            return (targets.clone(), inputs.projection);
        }
        let (gw, gh) = (inputs.depth.width(), inputs.depth.height());
        let (_, _, half) = self.half.resources(device, gw, gh, params.guard_band_px);
        (half, half_projection(&inputs.projection, params.guard_band_px))
    }

    /// The depth pyramid the last estimate with `depth_mips` read, level 1 first: (width, height, depths), as
    /// `cpu::depth_pyramid` gives them (for tests).
    pub fn read_depth_pyramid(&self, device: &wgpu::Device, queue: &wgpu::Queue) -> Result<Vec<(u32, u32, Vec<f32>)>, AoError> {
        self.pyramid.read(device, queue)
    }
}

/// 32-bit words of memory traffic per pixel for the estimate and for one filter pass, counted as the
/// paper's performance table counts them: the estimate reads the centre depth (1), the normal (2 as
/// `Rgba16Float`), one depth per sample (s) and writes (A, depth, normal) (4); a filter pass reads one such
/// texel per tap and writes one.
pub fn io_words_per_pixel(params: &AoParams) -> (u32, u32) {
    let estimate = if params.samples == 0 { 4 } else { 1 + 2 + params.samples + 4 };
    let filter = if filter_runs(params) { 4 * params.filter_width + 4 } else { 0 };
    (estimate, filter)
}
