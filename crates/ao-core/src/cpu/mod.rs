//! CPU reference of the estimators (Alchemy here, VO, HBAO and GTAO in `methods`) and the cross-bilateral
//! filter (both edge weights), in f64.
//!
//! The maths is `shaders/estimate*.wgsl` and `shaders/ao_filter.wgsl` restated: the same estimators
//! (Alchemy: McGuire et al. 2011, "Equation" slide), the same sample pattern ([`crate::pattern`]) and the same choice of
//! sample pixel. Only the pixel choice and the quantities it depends on (r_px, the LOD band) are computed in
//! f32, in the shader's order of operations, so that GPU and CPU read the same pixels and can be compared
//! pixel for pixel; everything summed is f64.

mod estimate;
pub(crate) mod filter;
pub(crate) mod frame;
pub(crate) mod gbuffer;
pub(crate) mod half_res;
pub mod input;
pub mod synthetic;
pub mod temporal;
pub(crate) mod vector;

pub use estimate::{estimate, estimate_frame};
pub use filter::{estimate_and_filter, filter, filter_accumulated, filter_isolated, filter_pass, filter_pass_with, filter_tap_weight, Axis};
pub use frame::{depth_pyramid, Frame, Pixel};
pub use gbuffer::{AoImage, GBuffer};
pub use half_res::{half_gbuffer, half_params, half_projection, upsample};
