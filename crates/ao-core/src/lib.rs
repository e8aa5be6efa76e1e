//! Alchemy screen-space ambient obscurance (McGuire, Osman, Bukowski, Hennessy, HPG 2011).
//!
//! This crate holds the two passes of the algorithm, the obscurance estimate and the cross-bilateral
//! reconstruction filter, on wgpu with the WGSL in `shaders/`, and [`cpu`], the same maths in f64 so every GPU
//! result can be checked pixel for pixel. It knows no scene, window or file format: it takes a linear depth
//! texture, a view-space normal texture and a [`Projection`], and writes AO textures.

#![warn(missing_docs)]

/// The README's examples, compiled as doctests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;

pub mod cpu;
pub mod gpu;
pub mod method;
pub mod params;
pub mod pattern;

pub use gpu::ao::{Ao, AoFrame, DepthProjection, OutputFormat};
pub use method::{Method, MethodSpec};
pub use params::{
    AoParams, BakedAo, ChoiceField, DepthPrecision, Field, FieldRange, FilterEdges, Temporal, Value, CONVERGED_SAMPLES, MAX_FILTER_WIDTH, MAX_SAMPLES,
};

/// What can go wrong in this crate. Every message names the field, size or feature involved.
#[derive(Debug, thiserror::Error)]
pub enum AoError {
    /// A parameter's value lies outside its declared range, is not finite, or is even where only odd values
    /// are valid.
    #[error("{field} = {value} is out of range (allowed: {range})")]
    OutOfRange {
        /// The parameter's name, as presets and `--set` spell it.
        field: &'static str,
        /// The refused value, as text.
        value: String,
        /// What the parameter accepts ("0 to 512", "odd numbers 1 to 31").
        range: String,
    },
    /// `--set` or a lookup named no parameter.
    #[error("unknown AO parameter '{key}' (known: {known})")]
    UnknownKey {
        /// The name as given.
        key: String,
        /// Every parameter name, comma-separated.
        known: String,
    },
    /// A parameter's value did not parse, or is of another kind than the field (text for a number, a
    /// spelling that names no choice).
    #[error("bad value for AO parameter '{key}': {message}")]
    BadValue {
        /// The parameter's name.
        key: String,
        /// What was wrong with the value.
        message: String,
    },
    /// A preset that does not parse or cannot be written, or parameters that do not fit together (an
    /// accumulation with `samples` 0, say).
    #[error("AO parameters: {0}")]
    Params(String),
    /// Sizes that do not fit: an empty image, a G-buffer with no pixels inside its guard band, or textures,
    /// targets and histories whose sizes disagree (or no half-resolution image held for a G-buffer's size).
    #[error("size: {0}")]
    Size(String),
    /// wgpu found no adapter on any backend it tried; the text lists each backend and its error.
    #[error("no GPU adapter found ({0}); on a machine without a GPU install Mesa's lavapipe: apt-get install mesa-vulkan-drivers libvulkan1")]
    NoAdapter(String),
    /// The adapter refused to open a device.
    #[error("GPU device request failed: {0}")]
    Device(String),
    /// Something the passes cannot work with: an adapter without compute shaders or a texture format's
    /// usage they need, an input texture of the wrong format or usage, or a projection matrix that is
    /// neither a right-handed perspective nor orthographic.
    #[error("the GPU adapter cannot run the AO passes: {0}")]
    Unsupported(String),
    /// wgpu reported a validation error inside a pass's or frame's error scope ([`gpu::validated`]).
    #[error("GPU validation: {0}")]
    Validation(String),
    /// Waiting for the GPU or mapping a buffer to read a texture or timestamps back failed, or the texture's
    /// format is not one that can be read back.
    #[error("GPU readback failed: {0}")]
    Readback(String),
}

/// Whether a linear depth marks a pixel with geometry: positive and finite (the shaders' `is_geometry`:
/// NaN, zero, negative and infinite depths are sky).
pub fn is_geometry(depth: f32) -> bool {
    depth > 0.0 && depth < 3.0e38
}

/// A projection in pixels, for the full (guard-banded) G-buffer. Perspective (a pinhole): a view-space
/// point (x, y, z) with z < 0 lands at pixel `(center_px.x + focal_px.x · x / -z, center_px.y - focal_px.y ·
/// y / -z)`. Orthographic (parallel rays along -z): at `(center_px.x + focal_px.x · x, center_px.y -
/// focal_px.y · y)` whatever z. Pixel rows grow downwards.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Projection {
    /// Perspective: pixels per scene unit at depth 1 (the slides' "projection scale"); orthographic: pixels
    /// per scene unit at every depth.
    pub focal_px: [f32; 2],
    /// Principal point in pixels.
    pub center_px: [f32; 2],
    /// Parallel camera rays.
    #[serde(default)]
    pub orthographic: bool,
}

impl Projection {
    /// A symmetric perspective with square pixels for an image of `width` x `height` and vertical field of
    /// view `fov_y_rad`.
    pub fn symmetric(width: u32, height: u32, fov_y_rad: f32) -> Self {
        let focal = 0.5 * height as f32 / (0.5 * fov_y_rad).tan();
        Self { focal_px: [focal, focal], center_px: [0.5 * width as f32, 0.5 * height as f32], orthographic: false }
    }

    /// An orthographic projection with square pixels for an image of `width` x `height` that shows
    /// `view_height` scene units from top to bottom.
    pub fn orthographic(width: u32, height: u32, view_height: f32) -> Self {
        let scale = height as f32 / view_height;
        Self { focal_px: [scale, scale], center_px: [0.5 * width as f32, 0.5 * height as f32], orthographic: true }
    }

    /// Where the view-space point `p` (z < 0) lands, in pixels: the mapping above.
    pub fn project(&self, p: [f64; 3]) -> [f64; 2] {
        let [fx, fy] = self.focal_px.map(f64::from);
        let [cx, cy] = self.center_px.map(f64::from);
        let w = if self.orthographic { 1.0 } else { -p[2] };
        [cx + fx * p[0] / w, cy - fy * p[1] / w]
    }

    /// The view-space point at linear depth `depth` on the ray through the pixel position `pixel` (a pixel's
    /// centre is its integer coordinates plus 0.5): the inverse of `project`. The shaders' `view_position`
    /// is the same in f32.
    pub fn unproject(&self, pixel: [f64; 2], depth: f64) -> [f64; 3] {
        let [fx, fy] = self.focal_px.map(f64::from);
        let [cx, cy] = self.center_px.map(f64::from);
        let w = if self.orthographic { 1.0 } else { depth };
        [(pixel[0] - cx) / fx * w, -(pixel[1] - cy) / fy * w, -depth]
    }

    /// Pixels per scene unit (vertically) at linear depth `depth`: `focal_px.y / depth` in perspective, the
    /// same everywhere in an orthographic view.
    pub fn pixels_per_unit(&self, depth: f32) -> f32 {
        if self.orthographic {
            self.focal_px[1]
        } else {
            self.focal_px[1] * (1.0 / depth)
        }
    }

    /// The projection of a G-buffer that adds `guard_px` on every side of a view with this projection.
    pub fn with_guard_band(&self, guard_px: u32) -> Self {
        let g = guard_px as f32;
        Self { focal_px: self.focal_px, center_px: [self.center_px[0] + g, self.center_px[1] + g], orthographic: self.orthographic }
    }
}
