//! The viewer window: the event loop, the egui panel, and the viewer's state.

pub mod accumulation;
pub mod app;
pub mod background;
pub mod compare;
pub mod dialog;
pub mod input;
pub mod panels;
pub mod params_ui;
pub mod player;
pub mod state;
pub mod timeline;
pub mod ui;
pub mod viewer;
pub mod viewport;
