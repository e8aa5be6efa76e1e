//! What describes an estimator: [`MethodSpec`], which each method's file declares as its `SPEC`.

use crate::cpu::frame::{Frame, Pixel};
use crate::params::Field;

/// A method's estimate at one pixel on the CPU.
pub type CpuEstimate = fn(&Frame, &Pixel) -> f64;

/// How a method's depth reads are laid out, which fixes what `samples` means for it, its reads per pixel
/// and the symmetry of its pattern.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reads {
    /// `samples` points of the spiral, each read once (symmetric only under a whole turn).
    Points,
    /// `ceil(samples / 2)` points and their mirror images through the pixel (symmetric under half a turn).
    Pairs,
    /// Marches along `per_unit · field` evenly spaced directions of `samples / directions` steps each
    /// (symmetric under a turn by one direction's share).
    Marches {
        /// The method's own whole-number field that sets the direction count (`hbao_directions`,
        /// `gtao_slices`).
        field: Field,
        /// Directions per unit of `field`: 1 for HBAO's directions, 2 for GTAO's slices (one each side).
        per_unit: u32,
    },
}

/// The settings the speed/accuracy sweep runs a method at: every combination of these, leaving out
/// direction counts above the sample budget.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SweepSpec {
    /// (render scale of the whole frame, AO at half resolution).
    pub resolutions: &'static [(f32, bool)],
    /// Sample counts (`samples`) it is run at.
    pub samples: &'static [u32],
    /// Directions the budget is split into (a marching method's); `&[0]` for the others.
    pub directions: &'static [u32],
    /// Reconstruction filter widths in taps (`filter_width`, odd; 1: no filter).
    pub filter_widths: &'static [u32],
    /// Shader LOD off and on (`lod`); `&[false]` for a method without it.
    pub lod: &'static [bool],
}

/// Everything about one estimator.
pub struct MethodSpec {
    /// The name reports and menus show.
    pub title: &'static str,
    /// The estimator's WGSL (`obscurance_sums` and `shape`), composed after the estimate frame.
    pub wgsl: &'static str,
    /// The CPU twin of `wgsl`.
    pub cpu: CpuEstimate,
    /// The parameters it reads besides those every method shares (radius, samples, contrast k, guard band,
    /// border renormalisation, depth mips, resolution, depth precision, max radius, the filter and the
    /// accumulation).
    pub own_fields: &'static [Field],
    /// How its depth reads are laid out.
    pub reads: Reads,
    /// The settings the speed/accuracy sweep runs it at.
    pub sweep: SweepSpec,
    /// Its colour in every plot (sRGB) and that colour's name, for legends.
    pub colour: [u8; 3],
    /// The colour's name in legends and captions ("blue").
    pub colour_name: &'static str,
}
