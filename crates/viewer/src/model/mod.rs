//! The scene model: scenes and their bounds, cameras, environments, the built-in scene, glTF reading and
//! writing, and which views exist. No GPU, window or command-line code.

pub mod bounds;
pub mod builtin;
pub mod camera;
pub mod environment;
pub mod gltf_io;
pub mod io;
pub mod scene;
pub mod view;
