//! Measurement shared by the window and the command line: ray-traced references and the error against
//! them, the speed/accuracy sweep, and the fit to a reference.

pub mod fit;
pub mod lit;
pub mod method_reports;
pub mod methods;
pub mod motion;
pub mod session;
pub mod sweep;
pub mod truth;
