//! The GPU side: the passes, their targets, timestamp timing and small helpers to get a device and read
//! textures back.

mod context;
mod floor;
mod passes;
mod readback;
mod timer;
pub(crate) mod uniform;

pub use context::{adapter_description, validated, GpuContext};
pub use floor::FloorPass;
pub use passes::{filter_runs, io_words_per_pixel, AoInputs, AoPasses, AoTargets, GpuGBuffer, PipelineCache, WORKGROUP_SIZE};
pub use readback::{read_texture_f32, read_texture_level_f32, read_texture_rgba};
pub use timer::{GpuTimer, Pass, PassTime};

/// The composed WGSL source of each pass: `common.wgsl` followed by the pass's own file.
pub mod shaders {
    pub const COMMON: &str = include_str!("../../../../shaders/common.wgsl");
    pub const AO_ESTIMATE: &str = include_str!("../../../../shaders/ao_estimate.wgsl");
    pub const AO_FILTER: &str = include_str!("../../../../shaders/ao_filter.wgsl");
    pub const FLOOR: &str = include_str!("../../../../shaders/floor.wgsl");
    pub const DEPTH_MIPS: &str = include_str!("../../../../shaders/depth_mips.wgsl");
    pub const HALF_RES: &str = include_str!("../../../../shaders/half_res.wgsl");

    /// `common.wgsl` then `pass`, as the pipelines compile it.
    pub fn compose(pass: &str) -> String {
        format!("{COMMON}\n{pass}")
    }
}

/// Field names and byte offsets of the private uniform, and its size, for the layout test.
pub fn uniform_layout() -> (Vec<(&'static str, usize)>, usize) {
    (uniform::AoUniform::field_offsets(), std::mem::size_of::<uniform::AoUniform>())
}
