//! The scene model: scenes and their bounds, cameras and camera paths, environments and their image-based light, the built-in scene, glTF reading and
//! writing, and which views exist. No GPU, window or command-line code.

pub mod bounds;
pub mod builtin;
pub mod camera;
pub mod environment;
pub mod gltf_anim;
pub mod gltf_data;
pub mod gltf_draco;
pub mod gltf_io;
pub mod gltf_mesh;
pub mod gltf_meshopt;
pub mod gltf_nodes;
pub mod gltf_rig;
pub mod gltf_write;
pub mod ibl;
pub mod io;
pub mod path;
pub mod scene;
pub mod tangents;
pub mod view;
