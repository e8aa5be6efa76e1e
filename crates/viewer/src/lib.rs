//! ao-viewer: loads glTF scenes or the built-in scene, renders them deferred with environment light
//! modulated by Alchemy AO (from `ao-core`), and writes or measures what it renders.

pub mod app;
pub mod bench;
pub mod builtin;
pub mod camera;
pub mod cli;
pub mod compare;
pub mod environment;
pub mod fit;
pub mod gltf_io;
pub mod output;
pub mod recipe;
pub mod render;
pub mod scene;
pub mod sheet;
pub mod sweep;
pub mod truth;
pub mod ui;
pub mod viewer;
