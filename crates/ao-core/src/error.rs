//! The crate's one error type.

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
    /// wgpu reported a validation error inside a pass's or frame's error scope ([`crate::gpu::validated`]).
    #[error("GPU validation: {0}")]
    Validation(String),
    /// Waiting for the GPU or mapping a buffer to read a texture or timestamps back failed, or the texture's
    /// format is not one that can be read back.
    #[error("GPU readback failed: {0}")]
    Readback(String),
}
