//! The estimators, one file each beside its shader: `method/alchemy.rs` with `shaders/estimate_alchemy.wgsl`,
//! and so on. A file holds the method's descriptor ([`MethodSpec`]: its name, title, hint, shader, CPU twin,
//! the fields it reads, how its reads split, the sweep's settings and its plot colour) and the CPU twin
//! itself, in f64, following the shader line by line (the sample pixels in f32 in the shader's order of
//! operations, so both sides read the same depths). The command line, the errors, the panel, the sweep and
//! compare-methods read the descriptors; the `methods!` list below is the one place a method is named.
//!
//! A method's shader defines `fn obscurance_sums(p: Pixel) -> vec2<f32>` (what it adds up over its
//! samples) and `fn shape(sums: vec2<f32>) -> f32` (A from them, with the strength and the contrast) on top
//! of the estimate frame (`shaders/estimate.wgsl`, whose `obscurance` joins them, keeping or reshaping the
//! sums) and names, in a `// uses:` header, what it takes from that frame and from
//! `common.wgsl`; `tests/shader_validation.rs` holds the header to the code.

mod horizon;

use crate::cpu::{Frame, Pixel};
use crate::params::{Choice, ChoiceField, Field};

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
    /// Spelling (presets, `--set`, JSON), the control's short label and its hint.
    pub choice: Choice,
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

/// Declares each method's module (`method/<module>.rs`), the `Method` enum and its registry.
macro_rules! methods {
    ($( $variant:ident => $module:ident ),* $(,)?) => {
        $( pub mod $module; )*

        /// Which obscurance estimator the estimate pass runs. Every one reads the same G-buffer (guard band
        /// included), writes the same texel, and is reconstructed by the same filter and upsample. Each is
        /// described by its module's `SPEC` ([`Method::spec`]).
        #[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub enum Method {
            #[default]
            $(
                #[doc = concat!("See [`crate::method::", stringify!($module), "`].")]
                $variant,
            )*
        }

        impl Method {
            /// Every method, in the order menus and reports list them.
            pub const ALL: [Method; [$( stringify!($variant), )*].len()] = [$( Method::$variant, )*];

            /// Everything about this method.
            pub fn spec(self) -> &'static MethodSpec {
                match self {
                    $( Method::$variant => &$module::SPEC, )*
                }
            }
        }

        impl ChoiceField for Method {
            const ALL: &'static [Self] = &Method::ALL;
            const CHOICES: &'static [Choice] = &[$( $module::SPEC.choice, )*];
        }
    };
}

methods! {
    Alchemy => alchemy,
    Vo => vo,
    Hbao => hbao,
    Gtao => gtao,
}

crate::params::choice_field!(Method, "method");

impl Method {
    /// The name a report or a menu shows.
    pub fn title(self) -> &'static str {
        self.spec().title
    }

    /// The short label a button shows ("VO").
    pub fn label(self) -> &'static str {
        self.spec().choice.label
    }

    /// The parameters this method reads besides those every method shares ([`MethodSpec::own_fields`]).
    pub fn own_fields(self) -> &'static [Field] {
        self.spec().own_fields
    }

    /// Whether this method reads `field` (its own or one every method shares).
    pub fn reads(self, field: Field) -> bool {
        field.methods().contains(&self)
    }

    /// The methods' spellings, for help texts and errors: "alchemy, vo, hbao, gtao".
    pub fn names() -> String {
        Method::ALL.iter().map(|m| m.as_str()).collect::<Vec<_>>().join(", ")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Kind;

    #[test]
    fn the_descriptors_agree_with_themselves_and_the_fields() {
        let mut names = std::collections::BTreeSet::new();
        let mut colours = std::collections::BTreeSet::new();
        for m in Method::ALL {
            let spec = m.spec();
            assert!(names.insert(spec.choice.name) && colours.insert(spec.colour), "{m}: its name or colour is another method's");
            assert_eq!(m.as_str().parse::<Method>().ok(), Some(m));
            assert!(spec.wgsl.contains("fn obscurance_sums(p: Pixel) -> vec2<f32>"), "{m}: its WGSL defines no obscurance_sums");
            assert!(spec.wgsl.contains("fn shape(sums: vec2<f32>) -> f32"), "{m}: its WGSL defines no shape");
            if let Reads::Marches { field, per_unit } = spec.reads {
                assert!(matches!(field.spec().kind, Kind::Int(_)) && per_unit >= 1, "{m}: {field} cannot split its reads");
                assert!(spec.own_fields.contains(&field), "{m}: its split field {field} is not among its own");
            }
            let s = &spec.sweep;
            assert!(!s.resolutions.is_empty() && !s.samples.is_empty() && !s.directions.is_empty() && !s.filter_widths.is_empty() && !s.lod.is_empty());
            assert!(s.lod == [false] || spec.own_fields.contains(&Field::lod), "{m}: the sweep turns on a LOD the method does not have");
        }
        assert!(Method::names().contains("alchemy, vo"));
    }
}
