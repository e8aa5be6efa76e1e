//! The GPU frame: frame targets, the G-buffer and shading passes, and the renderer that runs them with
//! ao-core's passes in between.

pub mod accumulation;
pub(crate) mod frustum;
pub(crate) mod gbuffer;
pub(crate) mod layer;
pub(crate) mod light;
pub(crate) mod motion;
pub mod pipelines;
pub mod readback;
pub mod render;
pub mod scene;
pub mod targets;
