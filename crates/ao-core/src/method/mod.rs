//! The estimators, one file each beside its shader: `method/alchemy.rs` with `shaders/estimate_alchemy.wgsl`,
//! and so on. A file holds the method's descriptor ([`MethodSpec`]: its title, shader, CPU twin,
//! the fields it reads, how its reads split, the sweep's settings and its plot colour) and the CPU twin
//! itself, in f64, following the shader line by line (the sample pixels in f32 in the shader's order of
//! operations, so both sides read the same depths). The command line, the errors, the panel, the sweep and
//! compare-methods read the descriptors. A method is named in two places: its line in the `methods!` list
//! below and its variant in `method/name.rs`, with its spelling, label and hint (in the order of
//! `Method::ALL`; a test holds every spelling to parse back to its variant).
//!
//! A method's shader defines `fn obscurance_sums(p: Pixel) -> vec2<f32>` (what it adds up over its
//! samples) and `fn shape(sums: vec2<f32>) -> f32` (A from them, with the strength and the contrast) on top
//! of the estimate frame (`shaders/estimate.wgsl`, whose `obscurance` joins them, keeping or reshaping the
//! sums) and names, in a `// uses:` header, what it takes from that frame and from
//! `common.wgsl`; `tests/shader_validation.rs` holds the header to the code.

mod horizon;
pub(crate) mod name;
mod spec;

pub use name::Method;
pub use spec::{CpuEstimate, MethodSpec, Reads, SweepSpec};

use crate::params::{AoParams, Field, Value};

/// Declares each method's module (`method/<module>.rs`) and [`Method::spec`], which finds its descriptor.
/// The enum itself, with each method's spelling, label and hint, is in `method/name.rs`, below the
/// parameters that hold one.
macro_rules! methods {
    ($( $variant:ident => $module:ident ),* $(,)?) => {
        $( pub mod $module; )*

        impl Method {
            /// Everything about this method.
            pub fn spec(self) -> &'static MethodSpec {
                match self {
                    $( Method::$variant => &$module::SPEC, )*
                }
            }
        }
    };
}

methods! {
    Alchemy => alchemy,
    Vo => vo,
    Hbao => hbao,
    Gtao => gtao,
}

impl Method {
    /// The name a report or a menu shows.
    pub fn title(self) -> &'static str {
        self.spec().title
    }

    /// The parameters this method reads besides those every method shares ([`MethodSpec::own_fields`]).
    pub fn own_fields(self) -> &'static [Field] {
        self.spec().own_fields
    }

    /// Whether this method reads `field` (its own or one every method shares).
    pub fn reads(self, field: Field) -> bool {
        field.methods().contains(&self)
    }
}

impl Field {
    /// The methods that read this field: every method unless it is some method's own
    /// ([`Method::own_fields`]).
    pub fn methods(self) -> Vec<Method> {
        let owners: Vec<Method> = Method::ALL.into_iter().filter(|m| m.own_fields().contains(&self)).collect();
        if owners.is_empty() {
            Method::ALL.to_vec()
        } else {
            owners
        }
    }
}

/// Directions a marching method's converged estimate splits its reads into (HBAO 16 directions, GTAO 8
/// slices of two).
pub const CONVERGED_DIRECTIONS: u32 = 16;

/// What a parameter set means for the method it names: how many depths it reads and how, which only the
/// method's descriptor knows.
impl AoParams {
    /// The converged estimate of these parameters, what an accumulation of them is measured against:
    /// unfiltered and not accumulated, `CONVERGED_SAMPLES` points for the methods that read points, and for
    /// a marching method `MAX_SAMPLES` reads over `CONVERGED_DIRECTIONS` directions (32 steps each), since
    /// its limit depends on its directions and steps, which an accumulation turns and shifts frame by
    /// frame, and not only on its reads.
    pub fn converged(&self) -> AoParams {
        let p = AoParams { temporal: crate::params::Temporal::Off, filter_width: 1, ..*self };
        match self.method.spec().reads {
            Reads::Marches { per_unit, .. } => AoParams { samples: crate::params::MAX_SAMPLES, ..p }.with_split(CONVERGED_DIRECTIONS / per_unit),
            Reads::Points | Reads::Pairs => AoParams { samples: crate::params::CONVERGED_SAMPLES, ..p },
        }
    }

    /// Samples a pixel at linear depth `depth` evaluates: `samples` without LOD (or with another method than
    /// Alchemy, which alone has it), otherwise
    /// `min(samples, lod_samples_per_band · bands(depth))`.
    pub fn samples_at_depth(&self, depth: f32) -> u32 {
        if !self.lod || !self.method.own_fields().contains(&Field::lod) {
            return self.samples;
        }
        // The shader multiplies by the reciprocal the uniform carries; doing the same here keeps band edges on
        // the same pixels.
        let inv_distance = 1.0 / self.lod_band_distance;
        let dropped = (depth * inv_distance).floor();
        let bands = (self.lod_max_bands as f32 - dropped).clamp(0.0, self.lod_max_bands as f32) as u32;
        self.samples.min(bands * self.lod_samples_per_band)
    }

    /// (directions, steps along each) a marching method takes ([`Reads::Marches`]): HBAO's
    /// directions, GTAO's two per slice. (1, samples) for the others, which read `samples` depths each their
    /// own way.
    pub fn directions_and_steps(&self) -> (u32, u32) {
        match self.method.spec().reads {
            Reads::Marches { field, per_unit } => {
                let directions = per_unit * self.split();
                debug_assert!(field.range().is_some(), "{field} splits the reads but is not a number");
                (directions, (self.samples / directions).max(1))
            }
            Reads::Points | Reads::Pairs => (1, self.samples),
        }
    }

    /// The value of the field that splits a marching method's reads (HBAO's directions, GTAO's slices); 0
    /// for the methods without one.
    pub fn split(&self) -> u32 {
        match self.method.spec().reads {
            Reads::Marches { field, .. } => match self.get(field) {
                Value::Int(v) => v,
                _ => 0,
            },
            Reads::Points | Reads::Pairs => 0,
        }
    }

    /// The same parameters with the split field of a marching method (`split`) set to `split`; unchanged
    /// for the methods without one.
    pub fn with_split(mut self, split: u32) -> Self {
        if let Reads::Marches { field, .. } = self.method.spec().reads {
            // The field is a whole number (the descriptor test holds it), so this cannot fail.
            let _ = self.put(field, Value::Int(split));
        }
        self
    }

    /// The sample pattern looks the same turned by 1/this of a turn: 1 for Alchemy's spiral, 2 for VO's
    /// mirrored pairs, the number of evenly spaced directions for HBAO and GTAO (what an accumulation's
    /// per-frame turn is spread over, `pattern::frame_offsets`).
    pub fn pattern_symmetry(&self) -> u32 {
        match self.method.spec().reads {
            Reads::Points => 1,
            Reads::Pairs => 2,
            Reads::Marches { .. } => self.directions_and_steps().0,
        }
    }

    /// Depths one pixel reads: `samples` for Alchemy, the pairs' `2·ceil(samples/2)` for VO, directions
    /// times steps for the horizon methods; 0 when `samples` is 0.
    pub fn reads_per_pixel(&self) -> u32 {
        if self.samples == 0 {
            return 0;
        }
        match self.method.spec().reads {
            Reads::Points => self.samples,
            Reads::Pairs => 2 * self.samples.div_ceil(2),
            Reads::Marches { .. } => {
                let (d, s) = self.directions_and_steps();
                d * s
            }
        }
    }

    /// These parameters with the reconstruction filter's own set to their defaults: what the raw estimate
    /// depends on (two parameter sets with the same estimate inputs make the same raw estimate).
    pub fn estimate_inputs(&self) -> AoParams {
        let d = AoParams::default();
        AoParams {
            filter_width: d.filter_width,
            filter_edges: d.filter_edges,
            filter_depth_sharpness: d.filter_depth_sharpness,
            filter_plane_sharpness: d.filter_plane_sharpness,
            filter_normal_sharpness: d.filter_normal_sharpness,
            filter_reach: d.filter_reach,
            temporal_sharpen: d.temporal_sharpen,
            ..self.without_shading()
        }
    }

    /// These parameters with the lit frame's fields (`Section::Shading`) set to their defaults: what the
    /// AO passes depend on (a change of the shading alone runs neither the estimate nor the filter again).
    pub fn without_shading(&self) -> AoParams {
        let d = AoParams::default();
        AoParams { baked_ao: d.baked_ao, specular_occlusion: d.specular_occlusion, multibounce: d.multibounce, ..*self }
    }

    /// Whether `other` is these parameters with at most the strength σ and the contrast k changed: what a
    /// reshape of kept sums can make (`ao_core::gpu::reshapes`).
    pub fn same_but_shape(&self, other: &AoParams) -> bool {
        AoParams { sigma: self.sigma, contrast: self.contrast, ..*other } == *self
    }

    /// Half-width of the filter kernel in taps.
    pub fn filter_radius(&self) -> u32 {
        self.filter_width / 2
    }

    /// `1 / (filter_reach · r)`, or 0 where the reach weight is off (reach 0, or a product too small to invert).
    pub fn inv_filter_reach(&self) -> f32 {
        let reach = self.filter_reach * self.radius;
        if reach > 0.0 && (1.0 / reach).is_finite() {
            1.0 / reach
        } else {
            0.0
        }
    }

    /// Standard deviation of the filter's spatial Gaussian, pixels: half the kernel's half-width.
    pub fn filter_sigma_px(&self) -> f32 {
        (self.filter_radius() as f32 * 0.5).max(0.5)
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
            assert!(names.insert(m.as_str()) && colours.insert(spec.colour), "{m}: its name or colour is another method's");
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
