//! The fields with a fixed set of values, each variant listed once with its spelling, label and hint.

use super::field::{choice_field, Choice, ChoiceField};

/// Precision of the linear depth the estimator and the filter read.
///
/// `F16` rounds every depth read to IEEE binary16, which reproduces the paper's "round-off errors at 16-bit
/// depth precision" on purpose (the "Bias" slide).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum DepthPrecision {
    /// 32-bit float linear depth (the default).
    #[default]
    F32,
    /// Depth rounded to 16-bit float on every read.
    F16,
}

impl ChoiceField for DepthPrecision {
    const ALL: &'static [Self] = &[DepthPrecision::F32, DepthPrecision::F16];
    const CHOICES: &'static [Choice] = &[
        Choice { name: "f32", label: "f32", hint: "32-bit float depth" },
        Choice { name: "16", label: "16-bit", hint: "Rounds depth to binary16: shows the paper's round-off artifact at β = 0" },
    ];

    /// Also `32` and `f16`.
    fn from_name(name: &str) -> Option<Self> {
        match name.trim().to_ascii_lowercase().as_str() {
            "f32" | "32" => Some(DepthPrecision::F32),
            "16" | "f16" => Some(DepthPrecision::F16),
            _ => None,
        }
    }
}
choice_field!(DepthPrecision, "depth_precision");

impl DepthPrecision {
    /// Applies this precision to one depth value, exactly as the shaders do (`round_to_f16`: nearest binary16, ties to even).
    pub fn quantize(self, depth: f32) -> f32 {
        match self {
            DepthPrecision::F32 => depth,
            DepthPrecision::F16 => half::f16::from_f32(depth).to_f32(),
        }
    }
}

/// What stops the reconstruction filter at an edge.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum FilterEdges {
    /// The tap's distance from the centre's tangent plane and the angle between their normals (the
    /// default): receding floors and walls keep their taps; steps, creases and grooves stop them.
    #[default]
    Surface,
    /// The paper's weight: the tap's depth relative to the centre's, `1 - sharpness·|z_j - z_0| / z_0`.
    Depth,
}

impl ChoiceField for FilterEdges {
    const ALL: &'static [Self] = &[FilterEdges::Surface, FilterEdges::Depth];
    const CHOICES: &'static [Choice] = &[
        Choice { name: "surface", label: "surface", hint: "Stop at taps off the centre's plane or turned away from its normal: keeps creases and grooves" },
        Choice { name: "depth", label: "depth (paper)", hint: "The paper's weight: relative depth difference only" },
    ];
}
choice_field!(FilterEdges, "filter_edges");

/// Whether the AO is accumulated over frames.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Temporal {
    /// Every frame stands alone: the images are exactly those of a still frame.
    #[default]
    Off,
    /// Each frame turns the sample pattern (an R2 sequence over the per-pixel rotation and the horizon
    /// methods' first step), reprojects last frame's accumulated estimate by depth and both cameras, rejects
    /// it where the surface was not seen, and blends: a running mean over the first `temporal_frames`
    /// frames, then an exponential one with weight 1 / `temporal_frames`. The filter runs on the result.
    Accumulate,
}

impl ChoiceField for Temporal {
    const ALL: &'static [Self] = &[Temporal::Off, Temporal::Accumulate];
    const CHOICES: &'static [Choice] = &[
        Choice { name: "off", label: "off", hint: "Every frame stands alone" },
        Choice {
            name: "accumulate",
            label: "accumulate",
            hint: "Each frame turns the sample pattern and blends into last frame's AO, carried to where each surface is now; a still view converges",
        },
    ];
}
choice_field!(Temporal, "temporal");

/// How a renderer's lit frame meets the material's own baked occlusion (glTF's `occlusionTexture`) with
/// the screen-space AO. ao-core computes neither: this is the setting the viewer's shading reads, kept
/// with the others so that presets and recipes carry it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum BakedAo {
    /// The baked map is ignored: screen-space AO alone.
    Off,
    /// Their product: both darken, so a crease baked into the map and found again on screen is darkened
    /// twice.
    Multiply,
    /// The smaller of the two (the default, as Bevy's PBR shader does): a crease the map already holds
    /// is not darkened twice, and the screen-space AO adds what the map cannot know (contact with other
    /// objects).
    #[default]
    Min,
}

impl ChoiceField for BakedAo {
    const ALL: &'static [Self] = &[BakedAo::Off, BakedAo::Multiply, BakedAo::Min];
    const CHOICES: &'static [Choice] = &[
        Choice { name: "off", label: "off", hint: "Ignore the file's occlusion map: screen-space AO alone" },
        Choice { name: "multiply", label: "multiply", hint: "Baked × screen-space: a crease both see is darkened twice" },
        Choice { name: "min", label: "min", hint: "The smaller of the two (Bevy): no double darkening" },
    ];
}
choice_field!(BakedAo, "baked_ao");
