//! The viewer window: the event loop, the egui panel, and the viewer's state.

pub mod app;
pub mod background;
pub mod ui;
pub mod viewer;
