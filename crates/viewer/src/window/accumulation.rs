//! The overlay's line saying how long an accumulating view's history is (the Accumulation section's
//! controls are built from the fields' declarations, `params_ui`).

use ao_core::{AoParams, Temporal};

/// The overlay's line for an accumulating view: frames accumulated and the longest history now.
pub fn overlay_line(frames: u32, params: &AoParams) -> Option<String> {
    (params.temporal == Temporal::Accumulate).then(|| {
        let longest = frames.min(params.temporal_frames);
        let state = if longest >= params.temporal_frames { "converged" } else { "converging" };
        format!("accumulating: history {longest} of {} frames ({state})", params.temporal_frames)
    })
}
