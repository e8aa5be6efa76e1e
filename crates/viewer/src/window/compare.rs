//! The pin and what the live view is compared with it by: a frozen image with its recipe, the ways of
//! showing the two together, and the numbers and differences between them.

use crate::files::output::DisplayImage;
use crate::files::recipe::Recipe;

/// A frozen image to compare the live view against, with the recipe that made it.
#[derive(Clone, Debug)]
pub struct Pin {
    pub image: DisplayImage,
    pub grey: bool,
    pub recipe: Recipe,
    /// Pixels that showed geometry (the numbers are computed over these, or the live view's).
    pub geometry: Vec<bool>,
    /// The AO passes' time when it was pinned, with the method (the overlay shows it beside the live one).
    pub ao_ms: Option<(ao_core::Method, f64)>,
}

/// How the pinned image and the live view are shown together.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum CompareMode {
    /// The live view only.
    #[default]
    Off,
    /// The pin left of a draggable divider, live to its right.
    Wipe,
    /// The pin or the live view, toggled with a key.
    Flick,
    /// A heat map of live − pin.
    Difference { signed: bool, gain: f32 },
    /// Both, each at half width (allowed even when the cameras differ).
    SideBySide,
}

/// The live view against the pin: the numbers and the parameters that differ.
#[derive(Clone, Debug)]
pub struct Comparison {
    pub metrics: crate::files::compare::Metrics,
    /// (key, pinned value, live value) for every setting of the recipe that differs.
    pub differences: Vec<(String, String, String)>,
    /// Frames accumulated into the pinned and the live image: a state of each image, not a setting.
    pub frames: (u32, u32),
    pub heat: Option<DisplayImage>,
}
