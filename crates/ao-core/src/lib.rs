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
mod error;
pub mod gpu;
pub mod method;
pub mod params;
pub mod pattern;
mod projection;

pub use error::AoError;
pub use gpu::ao::{Ao, AoFrame, DepthProjection, OutputFormat};
pub use method::{Method, MethodSpec};
pub use params::{
    AoParams, BakedAo, ChoiceField, DepthPrecision, Field, FieldRange, FilterEdges, Temporal, Value, CONVERGED_SAMPLES, MAX_FILTER_WIDTH, MAX_SAMPLES,
};
pub use projection::{is_geometry, Projection};
