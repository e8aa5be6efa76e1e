//! What the window's UI keeps between frames, and what it asks the app to do.

use std::path::PathBuf;

/// What the UI asks the app to do after this frame's UI ran.
#[derive(Clone, Debug, PartialEq)]
pub enum Action {
    OpenPath(PathBuf),
    SavePreset(PathBuf),
    Screenshot,
    FrameAll,
    Pin,
    Flick,
    /// Trace a reference for the view with the Reference section's kind and rays per pixel.
    TraceReference,
    /// Live, the reference, its error, in turn (those the reference allows).
    CycleReference,
    /// Start the Measure panel's sweep against the current reference.
    Measure,
    /// Open a file dialog for this purpose.
    OpenDialog(crate::window::dialog::Purpose),
    /// Save a screenshot to this file.
    ScreenshotTo(std::path::PathBuf),
    /// Show this view (the View menu's left view), and leave the reference and compare displays.
    ShowView(crate::model::view::View),
    Quit,
}

/// UI state that is not part of the viewer.
pub struct UiState {
    pub show_panel: bool,
    /// The timing overlay over the 3-D view.
    pub show_overlay: bool,
    /// The overlay folded to one line (a click on it folds and unfolds it).
    pub overlay_folded: bool,
    pub path_text: String,
    pub preset_text: String,
    /// Size in physical pixels of the 3-D view rectangle last frame.
    pub view_size_px: (u32, u32),
    /// The pinned image as an egui texture, and the pin generation it shows.
    pub(crate) pin_texture: Option<(u64, egui::TextureHandle)>,
    pub(crate) heat_texture: Option<egui::TextureHandle>,
    /// The reference (as grey) or its error map, and what it shows: (reference generation, showing error,
    /// live frame generation).
    pub(crate) reference_texture: Option<((u64, bool, u64), egui::TextureHandle)>,
    pub reference_kind: ao_truth::Kind,
    pub reference_spp: u32,
    pub fit_budget_ms: f64,
    /// The open file dialog, if any.
    pub dialog: Option<crate::window::dialog::FileDialog>,
    /// Files opened recently (remembered between runs).
    pub recent: crate::files::recent::Recent,
}

impl Default for UiState {
    fn default() -> Self {
        Self {
            show_panel: true,
            show_overlay: true,
            overlay_folded: false,
            path_text: String::new(),
            preset_text: "preset.toml".into(),
            view_size_px: (1, 1),
            pin_texture: None,
            heat_texture: None,
            reference_texture: None,
            // The kind the defaults were fitted to, so a first reference measures them against their own target.
            reference_kind: ao_truth::Kind::Ao,
            reference_spp: 128,
            fit_budget_ms: 30.0,
            dialog: None,
            recent: crate::files::recent::Recent::load_from(None).0,
        }
    }
}

impl UiState {
    /// Drops the egui textures made for the pin, the difference and the reference, so they are made again
    /// (after the device, and with it every texture, was lost).
    pub fn forget_textures(&mut self) {
        self.pin_texture = None;
        self.heat_texture = None;
        self.reference_texture = None;
    }
}
