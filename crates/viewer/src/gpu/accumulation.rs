//! The frame's side of accumulation over frames (`temporal = accumulate`): ao-core's pass and history for
//! one set of frame targets, the count of frames accumulated (the pattern's frame index), and the camera
//! of the last one, from which the next frame's motion follows. The history starts again when the targets,
//! the scene or a parameter the estimate reads change, so a slider never drags the old setting's AO along.

use anyhow::Context;
use ao_core::cpu::temporal::Motion;
use ao_core::gpu::{AoPasses, AoTargets, History, Recorder, TemporalPass};
use ao_core::{AoParams, Projection};

/// What a history belongs to: a change of any of it starts the history again. The parameters are those
/// the estimate reads (the filter runs after the accumulation, so its own may change freely).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Source {
    scene: u64,
    targets: u64,
    back_faces: bool,
    /// The AO reads the normal-mapped normal.
    mapped_normals: bool,
    params: AoParams,
}

/// What the last accumulated frame was made from.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Made {
    source: Source,
    view_from_world: glam::Mat4,
    projection: Projection,
    /// The scene upload the frame drew (`GpuScene::id`).
    scene: u64,
}

pub struct Accumulation {
    pass: TemporalPass,
    history: Option<History>,
    /// The frame `begin` opened.
    source: Option<Source>,
    last: Option<Made>,
    frames: u32,
    /// Frames accumulated since the history started again or the camera last moved.
    still: u32,
    /// The scene upload of the frame `begin` opened.
    upload: u64,
}

impl Accumulation {
    pub fn new(device: &wgpu::Device) -> anyhow::Result<Self> {
        Ok(Self { pass: TemporalPass::new(device)?, history: None, source: None, last: None, frames: 0, still: 0, upload: 0 })
    }

    /// Frames accumulated since the history last started again.
    pub fn frames(&self) -> u32 {
        self.frames
    }

    /// Frames accumulated with the camera still: since the history started again or the camera last moved.
    pub fn still_frames(&self) -> u32 {
        self.still
    }

    /// The last frame's history (history lengths packed beside A, `ao_core::gpu::unpack_history`), for
    /// the view that shows them.
    pub fn history_texture(&self) -> Option<&wgpu::Texture> {
        self.history.as_ref().filter(|h| h.is_valid()).map(History::texture)
    }

    /// The scene upload (`GpuScene::id`) the last accumulated frame drew.
    pub fn last_scene(&self) -> Option<u64> {
        self.last.map(|m| m.scene)
    }

    /// Starts the history again at the next frame.
    pub fn reset(&mut self) {
        self.last = None;
        self.frames = 0;
        self.still = 0;
        if let Some(h) = &mut self.history {
            h.reset();
        }
    }

    /// The frame index the next estimate is for (set it on `AoPasses` before recording the estimate),
    /// starting the history again first when what the frame is made from changed: the scene (`scene`:
    /// what keys the history, an upload or all poses of one scene; `upload`: the upload drawn), the
    /// targets, the back faces drawn, whether the AO reads the normal-mapped normal (`mapped_normals`) or
    /// a parameter the estimate reads.
    pub fn begin(&mut self, (scene, upload): (u64, u64), targets: u64, params: &AoParams, back_faces: bool, mapped_normals: bool) -> u32 {
        let source = Source { scene, targets, back_faces, mapped_normals, params: estimate_inputs(params) };
        self.upload = upload;
        if self.last.is_none_or(|m| m.source != source) {
            self.reset();
        }
        self.source = Some(source);
        self.frames
    }

    /// Records the accumulation of the raw estimate just recorded into `targets` (for the frame `begin`
    /// opened), which it then replaces. `surfaces`: how far each G-buffer pixel's surface moved since the
    /// last accumulated frame (`gpu::motion`), where the scene was posed again since.
    pub fn record(
        &mut self,
        rec: &mut Recorder<'_>,
        passes: &AoPasses,
        targets: &AoTargets,
        params: &AoParams,
        (view_from_world, projection): (glam::Mat4, Projection),
        surfaces: Option<&wgpu::Texture>,
    ) -> anyhow::Result<()> {
        let source = self.source.context("an accumulation frame recorded without begin")?;
        let history = match &mut self.history {
            Some(h) if (h.width, h.height) == (targets.width, targets.height) => h,
            slot => slot.insert(History::new(rec.device, targets.width, targets.height)),
        };
        let motion = self
            .last
            .map(|m| Motion { previous_projection: m.projection, previous_from_current: (m.view_from_world * view_from_world.inverse()).to_cols_array_2d() });
        self.pass.record_moving(rec, passes, targets, history, params, ao_core::gpu::Moves { camera: motion.as_ref(), surfaces })?;
        let moved = self.last.is_none_or(|m| m.view_from_world != view_from_world || m.projection != projection);
        self.last = Some(Made { source, view_from_world, projection, scene: self.upload });
        self.frames = self.frames.saturating_add(1);
        self.still = if moved { 1 } else { self.still.saturating_add(1) };
        Ok(())
    }
}

/// The parameters the raw estimate depends on (`AoParams::estimate_inputs`).
pub(crate) fn estimate_inputs(p: &AoParams) -> AoParams {
    p.estimate_inputs()
}
