//! The GPU side: the passes, their targets, timestamp timing and small helpers to get a device and read
//! textures back.

pub mod ao;
mod context;
mod floor;
mod passes;
mod probe;
mod readback;
pub mod shaders;
mod temporal;
mod timer;
pub(crate) mod uniform;

pub use context::{adapter_description, validated, GpuContext};
pub use floor::FloorPass;
pub use passes::{
    entries, filter_runs, io_words_per_pixel, reshapes, resources, AoInputs, AoPasses, AoStage, AoTargets, EstimateHints, GpuGBuffer, PipelineCache, Recorder,
    WORKGROUP_SIZE,
};
pub use probe::{EstimateLike, ProbePasses};
pub use readback::{read_texture_f32, read_texture_level_f32, read_texture_rgba, read_texture_u32};
pub use temporal::{unpack_history, History, Moves, TemporalPass};
pub use timer::{GpuTimer, Pass, PassTime};

/// Field names and byte offsets of the private uniform, and its size, for the layout test.
pub fn uniform_layout() -> (Vec<(&'static str, usize)>, usize) {
    (uniform::AoUniform::layout(), std::mem::size_of::<uniform::AoUniform>())
}

/// The same for the accumulation's uniform (`TemporalUniform` in `shaders/temporal.wgsl`).
pub fn temporal_uniform_layout() -> (Vec<(&'static str, usize)>, usize) {
    (
        uniform::TemporalUniform::field_offsets().into_iter().filter(|(name, _)| !name.starts_with('_')).collect(),
        std::mem::size_of::<uniform::TemporalUniform>(),
    )
}
