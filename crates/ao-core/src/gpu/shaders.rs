//! The composed WGSL source of each pass: the uniform (`uniform::AoUniform::wgsl`), `common.wgsl`, then the
//! pass's own file.

use crate::gpu::uniform::{AoUniform, TemporalUniform};
use crate::method::Method;

/// `shaders/common.wgsl`: `is_geometry`, depth loading with the optional 16-bit rounding and view-space
/// reconstruction from linear depth, shared by every pass.
pub const COMMON: &str = include_str!("../../shaders/common.wgsl");
/// `shaders/estimate.wgsl`: the estimate pass's frame (bindings, per-pixel rotation and jitter, sample
/// reads, keeping and reshaping the sums, entry point) that every method's `obscurance_sums` and
/// `shape` follow.
pub const ESTIMATE: &str = include_str!("../../shaders/estimate.wgsl");
/// `shaders/ao_filter.wgsl`: the separable cross-bilateral reconstruction filter (a horizontal then a
/// vertical pass).
pub const AO_FILTER: &str = include_str!("../../shaders/ao_filter.wgsl");
/// `shaders/floor.wgsl`: the floor pass, one depth read and one AO write per pixel, that timings are
/// measured against.
pub const FLOOR: &str = include_str!("../../shaders/floor.wgsl");
/// `probe.wgsl`: the adapter probes (`ProbePasses`), stand-alone.
pub const PROBE: &str = include_str!("../../shaders/probe.wgsl");
/// `shaders/depth_mips.wgsl`: one level of the linear-depth pyramid, point-sampled on a rotated grid.
pub const DEPTH_MIPS: &str = include_str!("../../shaders/depth_mips.wgsl");
/// `shaders/half_res.wgsl`: the G-buffer's downsample to half size and the depth- and normal-aware
/// upsample of half-resolution AO.
pub const HALF_RES: &str = include_str!("../../shaders/half_res.wgsl");
/// `shaders/temporal.wgsl`: the accumulation over frames, between the estimate and the filter.
pub const TEMPORAL: &str = include_str!("../../shaders/temporal.wgsl");

/// `common.wgsl` then `pass`, as the pipelines compile it.
pub fn compose(pass: &str) -> String {
    format!("{}\n{COMMON}\n{pass}", AoUniform::wgsl())
}

/// The accumulation pass: the uniforms, `common.wgsl`, then `temporal.wgsl`.
pub fn compose_temporal() -> String {
    format!("{}\n{}", TemporalUniform::wgsl(), compose(TEMPORAL))
}

/// The estimate pass of `method` as its pipeline compiles it: `common.wgsl`, the frame (`estimate.wgsl`),
/// then the method's `obscurance_sums` and `shape`.
pub fn compose_estimate(method: Method) -> String {
    compose_estimator(method.spec().wgsl)
}

/// `common.wgsl`, the estimate frame, then `obscurance_sums` and `shape` from `source` (an
/// `estimate_*.wgsl` file).
pub fn compose_estimator(source: &str) -> String {
    compose_estimator_with(source, None)
}

/// The most samples whose points a pipeline takes as literals. Up to here the sample loop is unrolled and
/// the switch folds away; lavapipe (Mesa 22.3) gave wrong points from the switch from about 80 samples
/// on, where the loop stays a loop, and there the literals would save nothing anyway.
pub const SPIRAL_LITERALS_MAX: u32 = 64;

/// Whether a pipeline of `samples` takes the disk's points as literals.
pub fn spiral_literals(samples: u32) -> bool {
    (1..=SPIRAL_LITERALS_MAX).contains(&samples)
}

/// The estimate of `method` with `spiral_point` answering from constants for `samples`.
pub fn compose_estimate_with_spiral(method: Method, samples: u32) -> String {
    compose_estimator_with(method.spec().wgsl, Some(samples))
}

fn compose_estimator_with(source: &str, spiral: Option<u32>) -> String {
    format!("{}\n{COMMON}\n{ESTIMATE}\n{source}\n{}", AoUniform::wgsl(), spiral_point(spiral))
}

/// `fn spiral_point(i, base)`: point i of the disk's spiral from the pattern buffer at `base`, or, for a
/// pipeline of a fixed count, from a switch over the same f32 values written as literals.
pub fn spiral_point(samples: Option<u32>) -> String {
    let mut cases = String::new();
    if let Some(s) = samples.filter(|&s| spiral_literals(s)) {
        let base = crate::pattern::pattern_base(s) as usize;
        for (i, [x, y]) in crate::pattern::pattern_table()[base..base + s as usize].iter().enumerate() {
            cases.push_str(&format!("        case {i}u: {{ return vec2<f32>({x:?}, {y:?}); }}\n"));
        }
    }
    format!("fn spiral_point(i: u32, base: u32) -> vec2<f32> {{\n    switch i {{\n{cases}        default: {{ return pattern[base + i]; }}\n    }}\n}}\n")
}
