//! ao-viewer: loads glTF scenes or the built-in scene, renders them deferred with environment light
//! modulated by Alchemy AO (from `ao-core`), and writes or measures what it renders.
//!
//! The modules form layers that import one way, each only from the layers below it (`tests/layers.rs`
//! fails when an import goes upwards or sideways, or when a module outside its layer uses wgpu, egui,
//! winit or clap):
//!
//! ```text
//!   window (egui, winit)          cli (clap; one file per command)
//!            \                       /
//!             measure: the headless session, references, sweep, fit
//!                          |
//!             gpu: targets, G-buffer, shading, the renderer over ao-core, readback
//!                          |
//!             files: images (PNG, EXR), recipes, contact sheets, image comparison
//!                          |
//!             model: scene, bounds, camera, environment, built-in scene, glTF I/O, views
//! ```

pub mod cli;
pub mod files;
pub mod gpu;
pub mod measure;
pub mod model;
pub mod window;
