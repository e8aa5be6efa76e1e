//! The Accumulation section of the panel: `temporal` and the knobs of accumulation over frames, and the
//! overlay's line saying how long the history is.

use ao_core::{AoParams, Temporal};

use crate::window::panels::{slider_f32, slider_u32};

/// Controls for `temporal` and its fields; true when one changed.
pub fn temporal_controls(ui: &mut egui::Ui, p: &mut AoParams, defaults: &AoParams) -> bool {
    let mut changed = false;
    ui.heading("Accumulation");
    ui.horizontal(|ui| {
        ui.label("temporal");
        changed |= ui.selectable_value(&mut p.temporal, Temporal::Off, "off").on_hover_text("Every frame stands alone").changed();
        changed |= ui
            .selectable_value(&mut p.temporal, Temporal::Accumulate, "accumulate")
            .on_hover_text("Each frame turns the sample pattern and blends into last frame's AO, carried to where each surface is now; a still view converges")
            .changed();
    });
    ui.add_enabled_ui(p.temporal == Temporal::Accumulate, |ui| {
        changed |= slider_u32(
            ui,
            &mut p.temporal_frames,
            "temporal_frames",
            "history (frames)",
            "A still pixel averages this many frames, then follows changes exponentially",
        );
        changed |= slider_f32(
            ui,
            &mut p.temporal_tolerance,
            "temporal_tolerance",
            defaults.temporal_tolerance,
            "surface tolerance (× depth)",
            "Last frame's value is kept where its surface lies this close to the pixel's plane; elsewhere the pixel starts again",
        );
        changed |= slider_f32(
            ui,
            &mut p.temporal_normal_deg,
            "temporal_normal_deg",
            defaults.temporal_normal_deg,
            "normal tolerance (°)",
            "Largest angle between this frame's normal and last frame's for the history to be kept",
        );
        changed |= slider_f32(
            ui,
            &mut p.temporal_view_deg,
            "temporal_view_deg",
            defaults.temporal_view_deg,
            "view turn over a history (°)",
            "Screen-space AO depends on the view: where the view of a point turns fast, its history is shortened so it spans at most this angle",
        );
        changed |= slider_f32(
            ui,
            &mut p.temporal_sharpen,
            "temporal_sharpen",
            defaults.temporal_sharpen,
            "filter centre weight per frame",
            "The filter weighs a pixel's own value by 1 + this × (history − 1); 0 filters as a still frame",
        );
    });
    changed
}

/// The overlay's line for an accumulating view: frames accumulated and the longest history now.
pub fn overlay_line(frames: u32, params: &AoParams) -> Option<String> {
    (params.temporal == Temporal::Accumulate).then(|| {
        let longest = frames.min(params.temporal_frames);
        let state = if longest >= params.temporal_frames { "converged" } else { "converging" };
        format!("accumulating: history {longest} of {} frames ({state})", params.temporal_frames)
    })
}
