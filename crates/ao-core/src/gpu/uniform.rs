//! The private GPU uniform, derived from [`AoParams`] and a [`Projection`], declared once: `wgsl_struct!`
//! writes the Rust struct and the WGSL struct text the shaders are composed with (`shaders::compose`), and
//! `tests/shader_validation.rs` checks every offset against naga's layout of that text.
//!
//! `AoUniform` is the values the passes derive (reciprocals, the projection, the filter's weights) followed
//! by every field of `AoParams` as it is, under its own name (`u.radius`, `u.hbao_angle_bias`): a float as
//! f32, a whole number as u32, a switch as 0 or 1, a choice as its place in the field's list of choices
//! (`FILTER_EDGES_DEPTH` and the like are WGSL constants of those places). A new parameter reaches the
//! shaders without an edit here.

use bytemuck::Zeroable;

use crate::cpu::temporal::Motion;
use crate::params::{AoParams, DepthPrecision, Field, Kind, Value};
use crate::projection::Projection;

/// Declares a `#[repr(C)]` Pod struct whose fields are each given with their WGSL type, and `wgsl_fields()`
/// (the WGSL member list) and `field_offsets()` (for the layout test). The Rust types must have WGSL's
/// alignment: `[f32; 2]` for `vec2<f32>` only where the offset is a multiple of 8, and so on; the layout
/// test fails where they do not.
#[macro_export]
macro_rules! wgsl_struct {
    ($(#[$meta:meta])* $vis:vis struct $name:ident { $( $(#[doc = $doc:literal])* $field:ident : $ty:ty => $wgsl:literal, )* } $(tail $tail:ident : [u32; $count:expr],)?) => {
        $(#[$meta])*
        #[repr(C)]
        #[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
        $vis struct $name {
            $( $(#[doc = $doc])* pub $field: $ty, )*
            $( pub $tail: [u32; $count], )?
        }

        impl $name {
            /// The WGSL members of the fields declared here, one per line (a tail is written by its owner).
            pub fn wgsl_fields() -> String {
                let mut text = String::new();
                $( text.push_str(&format!("    {}: {},\n", stringify!($field), $wgsl)); )*
                text
            }

            /// (field name, byte offset) for every field declared here, for the layout test.
            pub fn field_offsets() -> Vec<(&'static str, usize)> {
                vec![$( (stringify!($field), std::mem::offset_of!(Self, $field)), )*]
            }
        }
    };
}

/// Words of `AoUniform` that hold the fields of `AoParams`, padded so the struct is a whole number of
/// 16-byte rows, as WGSL sizes it.
const PARAM_WORDS: usize = Field::ALL.len().div_ceil(4) * 4;

wgsl_struct! {
    pub(crate) struct AoUniform {
        /// 1 / focal length in pixels (x, y).
        inv_focal_px: [f32; 2] => "vec2<f32>",
        /// Principal point in G-buffer pixels.
        center_px: [f32; 2] => "vec2<f32>",
        /// r · focal_y: r_px = radius_focal / depth (orthographic: radius_focal).
        radius_focal: f32 => "f32",
        /// 2σ.
        two_sigma: f32 => "f32",
        /// 1: round depth reads to binary16.
        depth_f16: u32 => "u32",
        inv_lod_band_distance: f32 => "f32",
        /// AO image size (the G-buffer minus the guard band).
        out_size: [u32; 2] => "vec2<u32>",
        /// Taps on each side of the centre.
        filter_radius: i32 => "i32",
        /// `surface` edges: 1 / (filter_reach · r), 0 when the reach is off.
        inv_reach: f32 => "f32",
        /// 1: `surface` edges, 0: `depth` (the filter itself is compiled for one).
        filter_surface: u32 => "u32",
        /// 1: parallel camera rays (inv_focal_px: scene units per pixel at any depth).
        orthographic: u32 => "u32",
        /// HBAO: sin of the angle bias.
        angle_bias_sin: f32 => "f32",
        /// Accumulation: this frame's turn of every rotation, of 1024 steps.
        frame_rotation: u32 => "u32",
        /// Accumulation: this frame's shift of the first step, of 1024 steps.
        frame_jitter: u32 => "u32",
        _pad2: u32 => "u32",
        _pad0: u32 => "u32",
        _pad1: u32 => "u32",
        /// Gaussian weight of tap offset j at [j / 4][j % 4], j = 0..15.
        filter_weights: [[f32; 4]; 4] => "array<vec4<f32>, 4>",
    }
    tail params: [u32; PARAM_WORDS],
}

// One Gaussian weight per tap offset 0..=radius, four to a vec4: the widest filter must fit.
const _: () = assert!(crate::params::MAX_FILTER_WIDTH / 2 < 4 * 4, "filter_weights holds too few weights for MAX_FILTER_WIDTH");

/// The WGSL type a field of `AoParams` has in the uniform.
fn wgsl_type(field: Field) -> &'static str {
    match field.spec().kind {
        Kind::Float(_) => "f32",
        Kind::Int(_) | Kind::Bool | Kind::Choice(_) => "u32",
    }
}

/// The uniform word of one field's value.
fn word(value: Value, kind: Kind) -> u32 {
    match (value, kind) {
        (Value::Float(v), _) => v.to_bits(),
        (Value::Int(v), _) => v,
        (Value::Bool(v), _) => u32::from(v),
        (Value::Choice(name), Kind::Choice(choices)) => choices.iter().position(|c| c.name == name).unwrap_or(0) as u32,
        (Value::Choice(_), _) => 0,
    }
}

impl AoUniform {
    /// The uniform of frame `frame` (of an accumulation; the pattern is the still frame's unless
    /// `params.temporal` accumulates).
    pub fn new(params: &AoParams, projection: &Projection, out_size: [u32; 2], frame: u32) -> Self {
        let (frame_rotation, frame_jitter) =
            if params.temporal == crate::params::Temporal::Accumulate { crate::pattern::frame_offsets(frame, params.pattern_symmetry()) } else { (0, 0) };
        let mut filter_weights = [[0.0f32; 4]; 4];
        for j in 0..=params.filter_radius() as usize {
            filter_weights[j / 4][j % 4] = crate::cpu::filter::filter_tap_weight(j as i32, params) as f32;
        }
        let mut words = [0u32; PARAM_WORDS];
        for (slot, &field) in words.iter_mut().zip(Field::ALL) {
            *slot = word(params.get(field), field.spec().kind);
        }
        Self {
            inv_focal_px: [1.0 / projection.focal_px[0], 1.0 / projection.focal_px[1]],
            center_px: projection.center_px,
            radius_focal: params.radius * projection.focal_px[1],
            two_sigma: 2.0 * params.sigma,
            depth_f16: u32::from(params.depth_precision == DepthPrecision::F16),
            inv_lod_band_distance: 1.0 / params.lod_band_distance,
            out_size,
            filter_radius: params.filter_radius() as i32,
            inv_reach: params.inv_filter_reach(),
            filter_surface: u32::from(params.filter_edges == crate::params::FilterEdges::Surface),
            orthographic: u32::from(projection.orthographic),
            angle_bias_sin: params.hbao_angle_bias.to_radians().sin(),
            frame_rotation,
            frame_jitter,
            filter_weights,
            params: words,
            ..Zeroable::zeroed()
        }
    }

    /// `struct AoUniform { ... }` as the shaders declare it, followed by one constant per choice of every
    /// choice field (`METHOD_HBAO`, `FILTER_EDGES_DEPTH`: its place in the field's list).
    pub fn wgsl() -> String {
        let mut text = String::from("// Written by ao_core::gpu::uniform from the AoUniform declaration and AoParams's fields.\nstruct AoUniform {\n");
        text.push_str(&Self::wgsl_fields());
        for field in Field::ALL {
            text.push_str(&format!("    {}: {},\n", field.name(), wgsl_type(*field)));
        }
        for pad in Field::ALL.len()..PARAM_WORDS {
            text.push_str(&format!("    _params_pad{pad}: u32,\n"));
        }
        text.push_str("}\n");
        for field in Field::ALL {
            if let Kind::Choice(choices) = field.spec().kind {
                for (i, c) in choices.iter().enumerate() {
                    let name = format!("{}_{}", field.name(), c.name).to_ascii_uppercase();
                    text.push_str(&format!("const {name}: u32 = {i}u;\n"));
                }
            }
        }
        text
    }

    /// Every field and its offset, the parameters' included, for the layout test.
    pub fn layout() -> Vec<(&'static str, usize)> {
        let mut fields: Vec<_> = Self::field_offsets().into_iter().filter(|(name, _)| !name.starts_with('_')).collect();
        let base = std::mem::offset_of!(Self, params);
        fields.extend(Field::ALL.iter().enumerate().map(|(i, f)| (f.name(), base + 4 * i)));
        fields
    }
}

wgsl_struct! {
    /// The accumulation's uniform (`TemporalUniform`, composed in front of `shaders/temporal.wgsl`).
    pub(crate) struct TemporalUniform {
        previous_from_current: [[f32; 4]; 4] => "mat4x4<f32>",
        previous_inv_focal_px: [f32; 2] => "vec2<f32>",
        previous_center_px: [f32; 2] => "vec2<f32>",
        previous_focal_px: [f32; 2] => "vec2<f32>",
        normal_cos: f32 => "f32",
        _pad0: u32 => "u32",
    }
}

impl TemporalUniform {
    pub fn new(params: &AoParams, motion: &Motion) -> Self {
        let p = &motion.previous_projection;
        Self {
            previous_from_current: motion.previous_from_current,
            previous_inv_focal_px: [1.0 / p.focal_px[0], 1.0 / p.focal_px[1]],
            previous_center_px: p.center_px,
            previous_focal_px: p.focal_px,
            normal_cos: params.temporal_normal_deg.to_radians().cos(),
            _pad0: 0,
        }
    }

    /// `struct TemporalUniform { ... }` as `shaders/temporal.wgsl` reads it.
    pub fn wgsl() -> String {
        format!("struct TemporalUniform {{\n{}}}\n", Self::wgsl_fields())
    }
}
