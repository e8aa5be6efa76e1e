//! The viewer's parts, each owning one concern, so that a reader knows what a field belongs to and a reset
//! of a concern is one assignment.

use std::path::PathBuf;
use std::sync::Arc;

use ao_core::AoParams;

use crate::gpu::render::{GpuScene, PassTimes};
use crate::model::scene::Scene;
use crate::window::background::{FitState, LitReferenceJob, Measure, ReferenceJob};
use crate::window::compare::{CompareMode, Comparison, Pin};

/// The scene on screen and what came with it.
pub struct Loaded {
    pub scene: Scene,
    /// `builtin` or the scene's path.
    pub source: String,
    /// Shared with the Measure panel's thread.
    pub(super) gpu: Arc<GpuScene>,
    pub environment_path: Option<PathBuf>,
    /// What "Reset" returns to: the defaults for this scene.
    pub default_params: AoParams,
    /// The scene's animation shown and its time (`window::timeline`).
    pub timeline: crate::window::timeline::Timeline,
}

/// What the last frame took and was rendered with.
#[derive(Default)]
pub struct LastFrame {
    pub times: PassTimes,
    /// The AO passes' time (estimate and filter) the last time the estimate ran, with the method it ran.
    pub ao_ms: Option<(ao_core::Method, f64)>,
    /// The right method's AO time in the last split frame.
    pub right_ao_ms: Option<(ao_core::Method, f64)>,
    /// Its wall time, ms.
    pub ms: f64,
    /// The last frame rendered at the parameters' own resolution, ms.
    pub(super) full_resolution_ms: f64,
    /// The parameters it was rendered with (`frame_params` then).
    pub(super) params: AoParams,
    /// Counts rendered frames, so views derived from the live image know when to update.
    pub generation: u64,
}

/// The frame time above which dragging a slider renders the AO at half resolution, by default (ms).
pub const DEFAULT_DRAG_BUDGET_MS: f64 = 50.0;

/// How a slider drag renders: at half resolution where full resolution is too slow.
pub struct Drag {
    /// While a slider of the panel is dragged, the AO renders at half resolution when the last
    /// full-resolution frame took longer than this many ms (0: never); full resolution again on release.
    pub budget_ms: f64,
    /// A slider of the panel is being dragged (set by the window before each frame): the AO parameters
    /// when the drag began, and whether the drag has changed them since (a drag of the exposure or the
    /// camera's controls moves no AO parameter and keeps full resolution).
    pub(super) slider: Option<(AoParams, bool)>,
    /// In a drag that has moved only the strength or the contrast, the wall time of its last frame at
    /// full resolution (which shapes the kept sums again where it can): what such a drag is judged by.
    pub(super) shaping_ms: Option<f64>,
    /// The frame on screen rendered its AO at half resolution because a slider was being dragged.
    pub half: bool,
}

impl Default for Drag {
    fn default() -> Self {
        Self { budget_ms: DEFAULT_DRAG_BUDGET_MS, slider: None, shaping_ms: None, half: false }
    }
}

/// What the 3-D view shows instead of the live image, from the reference.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ReferenceView {
    #[default]
    Off,
    /// The reference itself, as grey.
    Reference,
    /// Live filtered AO minus the reference, signed, with a legend.
    Error,
}

/// What the scene on screen has been measured and compared against: the references, the Measure sweep,
/// the fit and the pin, each with its last result. All of it belongs to one scene and is forgotten with
/// it (`Viewer::forget_measurements`).
#[derive(Default)]
pub struct Measured {
    pub reference: Option<ReferenceJob>,
    /// The lit frame's reference (`lit_reference`), with its last split.
    pub lit_reference: Option<LitReferenceJob>,
    pub reference_view: ReferenceView,
    /// The live AO against the reference, for which reference (its generation) and frame.
    pub(super) reference_error: Option<((u64, u64), crate::files::compare::Metrics, crate::files::output::DisplayImage)>,
    /// The last error split: for which reference (its generation) and parameters.
    pub(super) error_split: Option<(u64, AoParams, crate::measure::truth::ErrorSplit)>,
    pub measure: Option<Measure>,
    pub fit: Option<FitState>,
    pub pin: Option<Pin>,
    pub compare_mode: CompareMode,
    /// The numbers for the current live frame against the pin; recomputed after each new frame.
    pub comparison: Option<Comparison>,
}

/// How the pin and the split are shown, kept when the scene changes.
pub struct CompareView {
    /// With the view split: the method right of the divider (`None`: the live method on both sides).
    pub right_method: Option<ao_core::Method>,
    /// Where the right method's image waits while the live method renders (see `render_right_method`).
    pub(super) split_scratch: Option<wgpu::Texture>,
    /// Where the wipe divider sits, as a fraction of the width.
    pub wipe_at: f32,
    /// In flick mode: whether the pin is showing.
    pub flick_pin: bool,
    /// Counts pins, so the UI knows when to upload a new one.
    pub pin_generation: u64,
}

impl Default for CompareView {
    fn default() -> Self {
        Self { right_method: None, split_scratch: None, wipe_at: 0.5, flick_pin: false, pin_generation: 0 }
    }
}

/// Where screenshots go and how many this session has taken.
pub struct Screenshots {
    pub dir: PathBuf,
    pub(super) count: u32,
}
