//! The frame: G-buffer pass (`shaders/gbuffer.wgsl`), the ao-core passes, and the shading/display pass
//! (`shaders/shade.wgsl`), into our own textures. A frame runs only what its views need: the estimate only
//! for views that show AO, the filter only for views that show filtered AO, the lighting only for lit
//! pixels, and no display pass at all when the caller reads raw textures (EXR of AO, depth, normals).

use anyhow::{Context, Result};
use ao_core::gpu::{filter_runs, AoInputs, AoPasses, AoStage, GpuContext, GpuTimer, Recorder};
use ao_core::gpu::{Pass, PassTime};
use ao_core::AoParams;

use crate::gpu::accumulation::{estimate_inputs, Accumulation};
use crate::gpu::gbuffer::{Frame, GBufferKey};
use crate::gpu::light::environment_texture;
use crate::gpu::pipelines::{build, Pipelines};
pub use crate::gpu::pipelines::{shade_wgsl, CameraUniform, MaterialUniform, ShadeUniform, GBUFFER_WGSL, VERTEX_ATTRIBUTES};
pub use crate::gpu::scene::GpuScene;
pub use crate::gpu::targets::{FrameTargets, DISPLAY_FORMAT};
use crate::model::camera::Camera;
use crate::model::environment::{Environment, Lighting};
use crate::model::scene::Scene;
pub use crate::model::view::{View, ViewSpec};

mod shade;

/// What the frame's last pass writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Present {
    /// The 8-bit display texture (screen, PNG).
    Display,
    /// Linear float radiance (EXR of lit views).
    Linear,
    /// Nothing: the caller reads the AO, depth or normal textures themselves.
    None,
}

/// Pipelines, uniforms and the environment of the whole frame.
pub struct Renderer {
    pub ctx: GpuContext,
    pipes: Pipelines,
    /// The environment the shading lights by (its map, irradiance and prefiltered levels), shared with
    /// whatever traces against the same light.
    environment: std::sync::Arc<Environment>,
    pub lighting: Lighting,
    pub ao: AoPasses,
    pub timer: GpuTimer,
    /// Keep the last frame's G-buffer when the scene, the targets and the camera are the same, its raw
    /// estimate when the estimate's parameters are the same too, and its filtered AO when all parameters
    /// are (the interactive viewer: dragging an AO slider re-runs only AO and shading, a filter slider only
    /// the filter and shading, the exposure or the view only the shading). Off for benchmarks and every
    /// headless use, which time or read each pass.
    pub reuse: bool,
    /// Draw the back faces of single-sided materials too (glTF culls them): an open shell seen from inside
    /// (a helmet through its eyehole) then shows its inner surface instead of what lies beyond it.
    pub back_faces: bool,
    /// The AO reads the normal-mapped normal where a material has a normal map, instead of the geometric
    /// one (the default: the references integrate over the geometry's hemisphere; docs/gltf-support.md
    /// measures both). The references and the normals view keep the geometric normal either way.
    pub ao_normal_maps: bool,
    /// What made the last G-buffer, and the optional targets it drew.
    last_gbuffer: Option<(GBufferKey, crate::gpu::pipelines::GBufferExtras)>,
    /// The G-buffer and estimate parameters (`estimate_inputs`) the raw AO target holds.
    last_estimate: Option<(GBufferKey, AoParams)>,
    /// The G-buffer and parameters the filtered AO target holds.
    last_filter: Option<(GBufferKey, AoParams)>,
    /// The G-buffer and estimate parameters whose sums the AO targets keep (`EstimateHints::keep_sums`,
    /// with `reuse`): a frame that changes only the strength or the contrast shapes them again
    /// (`AoPasses::record_reshape`) instead of estimating.
    last_sums: Option<(GBufferKey, AoParams)>,
    /// Per `AoStage` (raw, filtered): the targets (and the projection of their frame) whose full-size image
    /// of that stage is stale because the last frame left it at half size: the raw estimate when no view
    /// read it, the filtered AO when the shading upsampled it as it read it (`ensure` brings it up).
    stale: [Option<(u64, ao_core::Projection)>; 2],
    /// The last frame's AO read the shading-normal target (`Frame::ao_normal`), as `ensure` must too.
    last_ao_normal: bool,
    /// At half resolution, let the shading upsample the filtered AO as it reads it instead of a pass of its
    /// own writing it at full size (the same weights, one full-size pass less). On by default.
    pub fuse_upsample: bool,
    /// Accumulation over frames, made the first time a frame accumulates.
    pub accumulation: Option<Accumulation>,
    /// The see-through layer's pipelines, built when a scene with see-through surfaces is uploaded.
    layer_pipelines: std::sync::OnceLock<crate::gpu::layer::LayerPipelines>,
    /// The surface motion pass's pipeline, built when a moving scene first accumulates.
    motion_pipeline: std::sync::OnceLock<crate::gpu::motion::MotionPipeline>,
}

impl GpuScene {
    /// Uploads `scene` for `renderer`'s pipelines.
    pub fn new(renderer: &Renderer, scene: &Scene) -> Self {
        let gpu = Self::upload(&renderer.ctx, &renderer.pipes, scene);
        // Built here, so that the scene's first lit frame does not wait on them.
        if gpu.layer.is_some() {
            renderer.layer_pipelines();
        }
        gpu
    }

    /// `scene`, uploaded before in another pose, in its pose now (`Scene::pose`): the geometry anew, the
    /// textures and materials kept.
    pub fn reposed(&self, renderer: &Renderer, scene: &Scene) -> Self {
        let mut gpu = self.reposed_on(&renderer.ctx, scene);
        // The optional targets follow the meshes this pose draws (a primitive left out in one pose, where
        // its triangles collapsed, may carry the only normal map).
        gpu.extras = crate::gpu::pipelines::GBufferExtras::of(scene, &renderer.ctx.device);
        renderer.pipes.gbuffer_for(gpu.extras);
        if gpu.layer.is_some() {
            renderer.layer_pipelines();
        }
        gpu
    }
}

/// The time of each pass of a frame, those kept from the last frame included.
pub type PassTimes = Vec<PassTime>;

impl Renderer {
    /// Builds the pipelines every scene uses, with the procedural sky; a device that rejects one gives an
    /// error naming it. (The G-buffer's with optional targets are built by the first scene that has them;
    /// shading pipelines, one per view combination, on first use.)
    pub fn new(ctx: GpuContext) -> Result<Self> {
        let ao = AoPasses::new(&ctx.device)?;
        let pipes = ao_core::gpu::validated(&ctx.device, "building the G-buffer and shading pipelines", || {
            let pipes = build(&ctx);
            pipes.gbuffer_for(crate::gpu::pipelines::GBufferExtras::default());
            pipes
        })?;
        let env = Environment::procedural();
        let mut pipes = pipes;
        pipes.env_texture = environment_texture(&ctx, &env);
        let timer = GpuTimer::new(&ctx.device, &ctx.queue, ctx.timestamps, 8);
        Ok(Self {
            pipes,
            environment: std::sync::Arc::new(env),
            lighting: Lighting::default(),
            ao,
            timer,
            ctx,
            reuse: false,
            back_faces: false,
            ao_normal_maps: false,
            last_gbuffer: None,
            last_estimate: None,
            last_filter: None,
            last_sums: None,
            stale: [None, None],
            last_ao_normal: false,
            fuse_upsample: true,
            accumulation: None,
            layer_pipelines: std::sync::OnceLock::new(),
            motion_pipeline: std::sync::OnceLock::new(),
        })
    }

    /// The see-through layer's pipelines (built on first use).
    fn layer_pipelines(&self) -> &crate::gpu::layer::LayerPipelines {
        self.layer_pipelines.get_or_init(|| crate::gpu::layer::LayerPipelines::new(&self.ctx.device, &self.pipes))
    }

    /// How many pipelines the frame's passes have built so far: a frame during which this grew compiled one.
    pub fn pipelines_built(&self) -> usize {
        self.ao.pipelines_built() + self.pipes.built()
    }

    /// Whether the full-size `stage` image of `targets` is stale, left at half size (see `stale`).
    pub fn is_stale(&self, stage: AoStage, targets: &FrameTargets) -> bool {
        self.stale[stage as usize].is_some_and(|(id, _)| id == targets.id)
    }

    /// Makes the full-size `stage` image of `targets` current after a frame that left it at half size
    /// (see `stale`); the frame must be the last one rendered into `targets`.
    pub fn ensure(&mut self, stage: AoStage, targets: &FrameTargets, params: &AoParams) -> Result<()> {
        let Some((_, projection)) = self.stale[stage as usize].filter(|(id, _)| *id == targets.id) else { return Ok(()) };
        let normal = if self.last_ao_normal { targets.shading_normal() } else { &targets.normal };
        let inputs = AoInputs { depth: &targets.linear_depth, normal, projection };
        let mut encoder = self.ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("half_upsample") });
        self.ao.record_half_upsample(
            &mut Recorder { device: &self.ctx.device, queue: &self.ctx.queue, encoder: &mut encoder, timer: &mut self.timer },
            &inputs,
            &targets.ao,
            params,
            stage,
        )?;
        self.ctx.queue.submit([encoder.finish()]);
        self.stale[stage as usize] = None;
        Ok(())
    }

    /// Replaces the environment map and its irradiance.
    pub fn set_environment(&mut self, env: impl Into<std::sync::Arc<Environment>>) {
        let env = env.into();
        self.pipes.env_texture = environment_texture(&self.ctx, &env);
        self.environment = env;
    }

    /// The environment the lit views are shaded with.
    pub fn environment(&self) -> &std::sync::Arc<Environment> {
        &self.environment
    }

    /// Renders one frame of `spec` into `targets` and returns the time of each pass that ran. Without
    /// timestamp queries each pass is submitted alone and timed on the CPU.
    pub fn render(
        &mut self,
        scene: &GpuScene,
        camera: &Camera,
        params: &AoParams,
        spec: &ViewSpec,
        targets: &FrameTargets,
        present: Present,
    ) -> Result<PassTimes> {
        params.validate()?;
        let scope = self.ctx.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let result = self.record_and_submit(scene, camera, params, spec, targets, present);
        if result.is_err() {
            (self.last_gbuffer, self.last_estimate, self.last_filter, self.last_sums) = (None, None, None, None);
        }
        if let Some(e) = pollster::block_on(scope.pop()) {
            (self.last_gbuffer, self.last_estimate, self.last_filter, self.last_sums) = (None, None, None, None);
            anyhow::bail!("GPU validation while rendering {}: {}", spec.left.name(), e.to_string().replace('\n', " "));
        }
        result
    }

    fn record_and_submit(
        &mut self,
        scene: &GpuScene,
        camera: &Camera,
        params: &AoParams,
        spec: &ViewSpec,
        targets: &FrameTargets,
        present: Present,
    ) -> Result<PassTimes> {
        let (w, h, g) = (targets.width, targets.height, targets.guard_band_px);
        anyhow::ensure!(g == params.guard_band_px, "frame targets have a guard band of {g} px, parameters ask for {}", params.guard_band_px);
        let (near, far) = camera.near_far(&scene.bounds);
        let view_from_world = camera.view_from_world();
        let clip_from_world = camera.clip_from_view(w, h, g, near, far) * view_from_world;
        let (clip, view) = (clip_from_world.to_cols_array_2d(), view_from_world.to_cols_array_2d());
        self.ctx.queue.write_buffer(&self.pipes.camera_buffer, 0, bytemuck::bytes_of(&CameraUniform { clip_from_world: clip, view_from_world: view }));
        // The emission, the shading normal and the material's textures only where a shown view reads
        // them (a lit one, the baked AO).
        let shaded = present != Present::None && spec.views().any(View::reads_material);
        let lit = present != Present::None && spec.views().any(View::is_lit);
        let mut extras = if shaded { scene.extras } else { Default::default() };
        // An AO that reads the normal maps needs the mapped normal in every frame that estimates.
        if self.ao_normal_maps && scene.extras.normal_map {
            (extras.normal_map, extras.ao_normal) = (true, true);
        }
        // Accumulating over a scene posed again since the last accumulated frame, from the upload that frame
        // drew: the surfaces' motion is drawn, and the history follows the pose (`temporal_reach`).
        let last_scene = self.accumulation.as_ref().and_then(crate::gpu::accumulation::Accumulation::last_scene);
        let moving = params.temporal == ao_core::Temporal::Accumulate
            && params.samples > 0
            && params.temporal_reach > 0.0
            && scene.previous_positions.is_some()
            && scene.predecessor.is_some()
            && last_scene == scene.predecessor;
        let frame = Frame {
            key: GBufferKey {
                scene: scene.id,
                lineage: scene.lineage,
                targets: targets.id,
                clip_from_world: clip,
                view_from_world: view,
                back_faces: self.back_faces,
                ao_normal_maps: self.ao_normal_maps,
            },
            projection: camera.projection(w, h, g),
            view_from_world,
            depth_white: camera.depth_white(&scene.bounds),
            extras,
            layer: lit && scene.layer.is_some(),
            moving,
            continuous: moving || last_scene == Some(scene.id),
        };
        self.last_ao_normal = frame.extras.ao_reads_shading_normal();
        let timed = self.timer.enabled();
        let mut cpu_times = Vec::new();
        let mut encoder = self.ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("frame") });

        // Kept where the last one drew at least the optional targets this frame shades with (a lit view
        // after an AO view draws them again; an AO view after a lit one keeps the G-buffer).
        let gbuffer_kept = self.reuse && self.last_gbuffer.is_some_and(|(key, drawn)| key == frame.key && drawn.covers(frame.extras));
        // A G-buffer drawn again only for targets the AO does not read (a lit view after an AO view) has the
        // same depth and normals (no option changes them): the AO made from the last one still holds.
        let ao_inputs_kept = gbuffer_kept
            || self.reuse
                && self.last_gbuffer.is_some_and(|(key, drawn)| key == frame.key && drawn.ao_reads_shading_normal() == frame.extras.ao_reads_shading_normal());
        if gbuffer_kept {
            cpu_times.push(PassTime::kept(Pass::GBuffer));
        } else {
            crate::gpu::gbuffer::record_gbuffer(&self.pipes, &mut self.timer, &mut encoder, scene, targets, &frame);
            if frame.moving {
                self.motion_pipeline.get_or_init(|| crate::gpu::motion::MotionPipeline::new(&self.ctx.device, &self.pipes)).record(
                    &self.pipes,
                    &mut encoder,
                    scene,
                    targets,
                );
            }
            if !timed {
                encoder = submit_timed(&self.ctx.device, &self.ctx.queue, encoder, Pass::GBuffer, &mut cpu_times)?;
            }
        }
        if !gbuffer_kept {
            self.last_gbuffer = Some((frame.key, frame.extras));
        }
        // At half resolution a frame that is shown lets its shading upsample the filtered AO as it reads it.
        let fuse = self.fuse_upsample && present != Present::None && params.half_resolution && params.samples > 0;
        let req = AoRequest { frame: &frame, targets, params, spec, inputs_kept: ao_inputs_kept, fuse };
        encoder = self.record_ao(encoder, &req, &mut cpu_times)?;
        if present != Present::None {
            if frame.layer {
                // Its lighting is the shading block, which `record_shade` writes before this encoder is submitted.
                crate::gpu::layer::record(
                    &self.pipes,
                    self.layer_pipelines(),
                    &mut encoder,
                    scene,
                    targets,
                    (clip_from_world, view_from_world),
                    self.back_faces,
                );
            }
            self.record_shade(&mut encoder, &frame, targets, params, spec, present)?;
        }

        self.timer.resolve(&mut encoder);
        if timed {
            self.ctx.queue.submit([encoder.finish()]);
            Ok(self.timer.read(&self.ctx.device)?)
        } else {
            if present != Present::None {
                submit_timed(&self.ctx.device, &self.ctx.queue, encoder, Pass::Shade, &mut cpu_times)?;
            } else {
                self.ctx.queue.submit([encoder.finish()]);
            }
            Ok(cpu_times)
        }
    }

    /// The estimate and the filter where the views need them, each kept from the last frame when what made
    /// it is unchanged (with `reuse`; `req.inputs_kept`: the depth and normals the AO reads are the last
    /// frame's); the AO uniform is written either way, since the shading reads it.
    fn record_ao(&mut self, encoder: wgpu::CommandEncoder, req: &AoRequest<'_>, cpu_times: &mut PassTimes) -> Result<wgpu::CommandEncoder> {
        let (params, spec, key) = (req.params, req.spec, req.frame.key);
        if !spec.views().any(View::needs_ao) {
            self.ao.write_uniform(&self.ctx.queue, params, &req.frame.projection, req.size());
            return Ok(encoder);
        }
        let filter = spec.views().any(View::needs_filter) && filter_runs(params);
        // At half resolution the raw estimate is brought to full size only for a view that shows it (or
        // where it is the output, the filter not running); `ensure` brings it up for a reader. The health
        // view reads the half-size image itself, where the filter ran.
        let raw_full_size = !filter || spec.views().any(|v| v == View::AoRaw);
        // Accumulating, every frame estimates again with the next turn of the pattern.
        let accumulate = params.temporal == ao_core::Temporal::Accumulate && params.samples > 0;
        let estimate_kept = !accumulate && req.inputs_kept && self.last_estimate == Some((key, estimate_inputs(params)));
        // Only the strength or the contrast changed since an estimate that kept its sums: shape them again.
        let reshape_from =
            if estimate_kept || !req.inputs_kept { None } else { self.last_sums.filter(|(k, kept)| *k == key && ao_core::gpu::reshapes(kept, params)) };
        let mut encoder = if let Some((_, kept)) = reshape_from {
            self.record_reshaped_estimate(encoder, req, &kept, cpu_times)?
        } else if estimate_kept {
            self.record_kept_estimate(encoder, req, raw_full_size, cpu_times)?
        } else {
            self.record_new_estimate(encoder, req, raw_full_size, accumulate, cpu_times)?
        };
        if filter {
            encoder = self.record_ao_filter(encoder, req, estimate_kept, cpu_times)?;
        }
        Ok(encoder)
    }

    /// The estimate for `req` from the sums an estimate for `kept` left.
    fn record_reshaped_estimate(
        &mut self,
        mut encoder: wgpu::CommandEncoder,
        req: &AoRequest<'_>,
        kept: &AoParams,
        cpu_times: &mut PassTimes,
    ) -> Result<wgpu::CommandEncoder> {
        let (device, queue) = (&self.ctx.device, &self.ctx.queue);
        self.ao.set_frame(0);
        self.ao.set_accumulating(false);
        self.ao.record_reshape(
            &mut Recorder { device, queue, encoder: &mut encoder, timer: &mut self.timer },
            &req.inputs(),
            &req.targets.ao,
            kept,
            req.params,
        )?;
        cpu_times.push(PassTime::kept(Pass::AoEstimate));
        if !self.timer.enabled() {
            encoder = submit_timed(device, queue, encoder, Pass::AoReshape, cpu_times)?;
        }
        self.last_estimate = Some((req.frame.key, estimate_inputs(req.params)));
        self.last_filter = None;
        self.stale[AoStage::Raw as usize] = None;
        Ok(encoder)
    }

    /// The last frame's estimate kept: the uniform written for the filter and the shading, and the raw
    /// image brought to full size where a view needs it and it was left at half size.
    fn record_kept_estimate(
        &mut self,
        mut encoder: wgpu::CommandEncoder,
        req: &AoRequest<'_>,
        raw_full_size: bool,
        cpu_times: &mut PassTimes,
    ) -> Result<wgpu::CommandEncoder> {
        let (device, queue) = (&self.ctx.device, &self.ctx.queue);
        // The filter and the shading read the parameters too, and they may have changed.
        self.ao.write_uniform(queue, req.params, &req.frame.projection, req.size());
        cpu_times.push(PassTime::kept(Pass::AoEstimate));
        if raw_full_size && self.is_stale(AoStage::Raw, req.targets) {
            let mut rec = Recorder { device, queue, encoder: &mut encoder, timer: &mut self.timer };
            self.ao.record_half_upsample(&mut rec, &req.inputs(), &req.targets.ao, req.params, AoStage::Raw)?;
            self.stale[AoStage::Raw as usize] = None;
        }
        Ok(encoder)
    }

    /// A new estimate, and the accumulation after it where `accumulate`.
    fn record_new_estimate(
        &mut self,
        mut encoder: wgpu::CommandEncoder,
        req: &AoRequest<'_>,
        raw_full_size: bool,
        accumulate: bool,
        cpu_times: &mut PassTimes,
    ) -> Result<wgpu::CommandEncoder> {
        let (device, queue) = (&self.ctx.device, &self.ctx.queue);
        let (params, key, timed) = (req.params, req.frame.key, self.timer.enabled());
        let inputs = req.inputs();
        // At half resolution an accumulation runs on the half-size estimate, so the raw image is brought
        // to full size after it, not by the estimate.
        let half_accumulation = accumulate && params.half_resolution;
        // With `reuse` (the window), the estimate keeps its sums where a reshape could use them.
        let keep_sums = self.reuse && ao_core::gpu::reshapes(params, params);
        // Only a kept G-buffer keeps its downsampled copy: a frame that drew the G-buffer again (the camera
        // moving, or no reuse) downsamples it again.
        let hints = ao_core::gpu::EstimateHints {
            raw_full_size: raw_full_size && !half_accumulation,
            gbuffer_key: req.inputs_kept.then(|| gbuffer_content_key(&key)),
            keep_sums,
        };
        if accumulate {
            let accumulation = match &mut self.accumulation {
                Some(a) => a,
                slot => slot.insert(Accumulation::new(device)?),
            };
            // A scene posed again keeps its history only where the accumulation checks what moved around each
            // pixel (`temporal_reach`); otherwise it starts again.
            let source = if params.temporal_reach > 0.0 { key.lineage } else { key.scene };
            if params.temporal_reach > 0.0 && !req.frame.continuous {
                accumulation.reset();
            }
            self.ao.set_frame(accumulation.begin((source, key.scene), key.targets, params, key.back_faces, req.frame.extras.ao_reads_shading_normal()));
        } else {
            self.ao.set_frame(0);
        }
        self.ao.set_accumulating(accumulate);
        self.ao.record_estimate_with(
            &mut Recorder { device, queue, encoder: &mut encoder, timer: &mut self.timer },
            &inputs,
            &req.targets.ao,
            params,
            hints,
        )?;
        if !timed {
            let pass = if params.samples == 0 { Pass::AoClear } else { Pass::AoEstimate };
            encoder = submit_timed(device, queue, encoder, pass, cpu_times)?;
        }
        if let Some(accumulation) = self.accumulation.as_mut().filter(|_| accumulate) {
            let (ao_targets, projection) = self.ao.accumulation_targets(device, &inputs, &req.targets.ao, params);
            let mut rec = Recorder { device, queue, encoder: &mut encoder, timer: &mut self.timer };
            let surfaces = req.frame.moving.then(|| req.targets.moved());
            accumulation.record(&mut rec, &self.ao, &ao_targets, params, (req.frame.view_from_world, projection), surfaces)?;
            if half_accumulation && raw_full_size {
                self.ao.record_half_upsample(&mut rec, &inputs, &req.targets.ao, params, AoStage::Raw)?;
            }
            if !timed {
                encoder = submit_timed(device, queue, encoder, Pass::AoTemporal, cpu_times)?;
            }
        }
        self.last_estimate = Some((key, estimate_inputs(params)));
        self.last_filter = None;
        // Only an estimate that keeps its sums writes them: any other (at half resolution, accumulating)
        // leaves the kept ones as they were, still those of `last_sums`.
        if keep_sums {
            self.last_sums = Some((key, estimate_inputs(params)));
        }
        let stale = params.half_resolution && params.samples > 0 && !raw_full_size;
        self.stale[AoStage::Raw as usize] = stale.then_some((req.targets.id, req.frame.projection));
        Ok(encoder)
    }

    /// The filter, kept where the estimate was and the filter's parameters are the last frame's.
    fn record_ao_filter(
        &mut self,
        mut encoder: wgpu::CommandEncoder,
        req: &AoRequest<'_>,
        estimate_kept: bool,
        cpu_times: &mut PassTimes,
    ) -> Result<wgpu::CommandEncoder> {
        let (device, queue) = (&self.ctx.device, &self.ctx.queue);
        let (params, key) = (req.params, req.frame.key);
        let inputs = req.inputs();
        if estimate_kept && self.last_filter == Some((key, params.without_shading())) {
            cpu_times.push(PassTime::kept(Pass::AoFilter));
            if !req.fuse && self.is_stale(AoStage::Filtered, req.targets) {
                let mut rec = Recorder { device, queue, encoder: &mut encoder, timer: &mut self.timer };
                self.ao.record_half_upsample(&mut rec, &inputs, &req.targets.ao, params, AoStage::Filtered)?;
                self.stale[AoStage::Filtered as usize] = None;
            }
            return Ok(encoder);
        }
        self.ao.record_filter_with(
            &mut Recorder { device, queue, encoder: &mut encoder, timer: &mut self.timer },
            &inputs,
            &req.targets.ao,
            params,
            !req.fuse,
        )?;
        if !self.timer.enabled() {
            encoder = submit_timed(device, queue, encoder, Pass::AoFilter, cpu_times)?;
        }
        self.last_filter = Some((key, params.without_shading()));
        self.stale[AoStage::Filtered as usize] = req.fuse.then_some((req.targets.id, req.frame.projection));
        Ok(encoder)
    }
}

/// What `Renderer::record_ao` is asked for: the frame, its targets, the parameters and views, and what is
/// known of the inputs.
struct AoRequest<'a> {
    frame: &'a Frame,
    targets: &'a FrameTargets,
    params: &'a AoParams,
    spec: &'a ViewSpec,
    /// The depth and normals the AO reads are the last frame's.
    inputs_kept: bool,
    /// At half resolution the shading upsamples the filtered AO as it reads it.
    fuse: bool,
}

impl AoRequest<'_> {
    fn size(&self) -> [u32; 2] {
        [self.targets.width, self.targets.height]
    }

    fn inputs(&self) -> AoInputs<'_> {
        AoInputs { depth: &self.targets.linear_depth, normal: self.frame.ao_normal(self.targets), projection: self.frame.projection }
    }
}

/// A key for the G-buffer's content: the downsampled one is kept while it is the same.
fn gbuffer_content_key(key: &GBufferKey) -> u64 {
    use std::hash::{Hash, Hasher};
    let mut h = std::collections::hash_map::DefaultHasher::new();
    (key.scene, key.targets, key.back_faces, key.ao_normal_maps, bytemuck::cast_slice::<[[f32; 4]; 4], u32>(&[key.clip_from_world, key.view_from_world]))
        .hash(&mut h);
    h.finish()
}

fn submit_timed(device: &wgpu::Device, queue: &wgpu::Queue, encoder: wgpu::CommandEncoder, pass: Pass, times: &mut PassTimes) -> Result<wgpu::CommandEncoder> {
    let start = std::time::Instant::now();
    queue.submit([encoder.finish()]);
    device.poll(wgpu::PollType::wait_indefinitely()).context("waiting for the GPU")?;
    times.push(PassTime::ran(pass, start.elapsed().as_secs_f64() * 1e3));
    Ok(device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("frame") }))
}
