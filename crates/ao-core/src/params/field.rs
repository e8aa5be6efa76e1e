//! What a parameter is, apart from its value: its name, kind, range, unit, label and hint, declared once
//! beside the field in `params/mod.rs` (the `declare_params!` table) and read from there by validation,
//! `--set`, presets, the viewer's controls and the docs' table.

use crate::error::AoError;

/// A numeric field's valid range and unit: what validation enforces, the viewer's sliders span, the fit
/// clamps to and the docs state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FieldRange {
    /// The least valid value, in `unit`.
    pub min: f64,
    /// The greatest valid value, in `unit`.
    pub max: f64,
    /// Scene units (`m` for glTF), `px`, or empty for a plain number.
    pub unit: &'static str,
    /// Whether the range spans decades, so a slider over it should be logarithmic.
    pub logarithmic: bool,
    /// Only odd values are valid (the filter's width, which has a centre tap).
    pub odd: bool,
}

impl FieldRange {
    /// The range with `f32` bounds, as a float field is validated against it.
    pub fn f32(&self) -> std::ops::RangeInclusive<f32> {
        self.min as f32..=self.max as f32
    }

    /// The range with `u32` bounds (truncated), as a whole-number field is validated against it.
    pub fn u32(&self) -> std::ops::RangeInclusive<u32> {
        self.min as u32..=self.max as u32
    }

    /// `value` moved into the range.
    pub fn clamp_f32(&self, value: f32) -> f32 {
        value.clamp(self.min as f32, self.max as f32)
    }

    /// `value` moved into the range (and onto an odd number where only odd ones are valid).
    pub fn clamp_u32(&self, value: u32) -> u32 {
        let value = value.clamp(self.min as u32, self.max as u32);
        if self.odd && value % 2 == 0 {
            if value < self.max as u32 {
                value + 1
            } else {
                value - 1
            }
        } else {
            value
        }
    }
}

/// A float field over `min..=max`.
pub const fn float(min: f64, max: f64, unit: &'static str, logarithmic: bool) -> Kind {
    Kind::Float(FieldRange { min, max, unit, logarithmic, odd: false })
}

/// A whole-number field over `min..=max`.
pub const fn int(min: f64, max: f64, unit: &'static str, logarithmic: bool) -> Kind {
    Kind::Int(FieldRange { min, max, unit, logarithmic, odd: false })
}

/// A whole-number field over the odd numbers of `min..=max`.
pub const fn odd_int(min: f64, max: f64, unit: &'static str) -> Kind {
    Kind::Int(FieldRange { min, max, unit, logarithmic: false, odd: true })
}

/// One spelling of a field with a fixed set of values.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Choice {
    /// As presets, `--set` and JSON spell it.
    pub name: &'static str,
    /// As a control shows it.
    pub label: &'static str,
    /// What a control's hover text says of it.
    pub hint: &'static str,
}

/// What values a field takes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Kind {
    /// An `f32` within the range.
    Float(FieldRange),
    /// A `u32` within the range (odd only where the range says so).
    Int(FieldRange),
    /// A switch: on or off.
    Bool,
    /// One of a fixed set, in the order controls list them.
    Choice(&'static [Choice]),
}

/// Where a field's control sits in the viewer's panel (in declaration order within its section).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Section {
    /// The estimate: the method and its parameters, the guard band, depth mips, resolution and depth
    /// precision.
    Obscurance,
    /// Shader LOD: `lod` and its bands (Alchemy only).
    Lod,
    /// The cross-bilateral reconstruction filter.
    Filter,
    /// Accumulation over frames: `temporal` and the fields it enables.
    Accumulation,
    /// How the renderer's lit frame applies the AO: baked occlusion, multi-bounce, specular occlusion.
    /// ao-core reads none of these.
    Shading,
}

impl Section {
    /// Every section, in the panel's order.
    pub const ALL: [Section; 5] = [Section::Obscurance, Section::Lod, Section::Filter, Section::Accumulation, Section::Shading];

    /// The section's heading.
    pub fn title(self) -> &'static str {
        match self {
            Section::Obscurance => "Obscurance",
            Section::Lod => "Shader LOD",
            Section::Filter => "Reconstruction filter",
            Section::Accumulation => "Accumulation",
            Section::Shading => "AO in the lit frame",
        }
    }
}

/// One field's value, whatever its type.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Value {
    /// A float field's value.
    Float(f32),
    /// A whole-number field's value.
    Int(u32),
    /// A switch's value.
    Bool(bool),
    /// A choice, by its spelling.
    Choice(&'static str),
}

impl std::fmt::Display for Value {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Value::Float(v) => write!(f, "{v}"),
            Value::Int(v) => write!(f, "{v}"),
            Value::Bool(v) => write!(f, "{v}"),
            Value::Choice(v) => f.write_str(v),
        }
    }
}

/// A type a field can have, and its conversion to and from a [`Value`].
pub trait FieldValue: Sized {
    /// This value as a [`Value`] of the field's kind.
    fn to_value(&self) -> Value;
    /// `None` when `value` is of another kind or names no choice.
    fn from_value(value: Value) -> Option<Self>;
}

impl FieldValue for f32 {
    fn to_value(&self) -> Value {
        Value::Float(*self)
    }
    fn from_value(value: Value) -> Option<Self> {
        match value {
            Value::Float(v) => Some(v),
            Value::Int(v) => Some(v as f32),
            _ => None,
        }
    }
}

impl FieldValue for u32 {
    fn to_value(&self) -> Value {
        Value::Int(*self)
    }
    fn from_value(value: Value) -> Option<Self> {
        match value {
            Value::Int(v) => Some(v),
            _ => None,
        }
    }
}

impl FieldValue for bool {
    fn to_value(&self) -> Value {
        Value::Bool(*self)
    }
    fn from_value(value: Value) -> Option<Self> {
        match value {
            Value::Bool(v) => Some(v),
            _ => None,
        }
    }
}

/// A field type with a fixed set of values: an enum whose variants are listed once, with their spellings,
/// labels and hints, in `CHOICES` (the same order as `ALL`).
pub trait ChoiceField: Copy + PartialEq + 'static {
    /// Every value, in the order controls list them.
    const ALL: &'static [Self];
    /// Each value's spelling, label and hint, in the order of `ALL`.
    const CHOICES: &'static [Choice];

    /// This value's entry in `CHOICES`.
    fn choice(self) -> &'static Choice {
        let at = Self::ALL.iter().position(|v| *v == self).unwrap_or(0);
        &Self::CHOICES[at]
    }

    /// The value spelled `name` (case does not matter).
    fn from_name(name: &str) -> Option<Self> {
        Self::CHOICES.iter().position(|c| c.name.eq_ignore_ascii_case(name.trim())).map(|at| Self::ALL[at])
    }
}

/// Declares a [`ChoiceField`] enum's serde, `Display`, `as_str` and `FieldValue` from its `CHOICES`.
macro_rules! choice_field {
    ($ty:ident, $field:literal) => {
        impl $ty {
            /// The spelling used in presets, `--set` and JSON output.
            pub fn as_str(self) -> &'static str {
                <Self as $crate::params::field::ChoiceField>::choice(self).name
            }
        }
        impl std::fmt::Display for $ty {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.as_str())
            }
        }
        impl $crate::params::field::FieldValue for $ty {
            fn to_value(&self) -> $crate::params::field::Value {
                $crate::params::field::Value::Choice(self.as_str())
            }
            fn from_value(value: $crate::params::field::Value) -> Option<Self> {
                match value {
                    $crate::params::field::Value::Choice(name) => <Self as $crate::params::field::ChoiceField>::from_name(name),
                    _ => None,
                }
            }
        }
        impl std::str::FromStr for $ty {
            type Err = $crate::error::AoError;
            fn from_str(text: &str) -> Result<Self, $crate::error::AoError> {
                <Self as $crate::params::field::ChoiceField>::from_name(text).ok_or_else(|| $crate::error::AoError::BadValue {
                    key: $field.into(),
                    message: format!("{text:?} is not one of {}", $crate::params::field::choice_list(<Self as $crate::params::field::ChoiceField>::CHOICES)),
                })
            }
        }
        impl serde::Serialize for $ty {
            fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
                serializer.serialize_str(self.as_str())
            }
        }
        impl<'de> serde::Deserialize<'de> for $ty {
            fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
                // A spelling, or a number where a choice is spelt as one (`depth_precision = 16`).
                #[derive(serde::Deserialize)]
                #[serde(untagged)]
                enum Raw {
                    Text(String),
                    Number(i64),
                }
                let text = match <Raw as serde::Deserialize>::deserialize(deserializer)? {
                    Raw::Text(text) => text,
                    Raw::Number(n) => n.to_string(),
                };
                text.parse::<$ty>().map_err(|_| {
                    serde::de::Error::custom(format!(
                        "{} must be {}",
                        $field,
                        $crate::params::field::choice_list(<Self as $crate::params::field::ChoiceField>::CHOICES)
                    ))
                })
            }
        }
    };
}
pub(crate) use choice_field;

/// "\"a\", \"b\" or \"c\"".
pub fn choice_list(choices: &[Choice]) -> String {
    let names: Vec<String> = choices.iter().map(|c| format!("{:?}", c.name)).collect();
    match names.split_last() {
        Some((last, rest)) if !rest.is_empty() => format!("{} or {last}", rest.join(", ")),
        Some((last, _)) => last.clone(),
        None => String::new(),
    }
}

/// Whether `value` is valid for the field `name` of kind `kind`; the error names the field and what it
/// accepts.
pub(crate) fn check(name: &'static str, kind: Kind, value: Value) -> Result<(), AoError> {
    let out = |range: String| AoError::OutOfRange { field: name, value: value.to_string(), range };
    match (kind, value) {
        (Kind::Float(r), Value::Float(v)) => {
            let range = r.f32();
            if v.is_finite() && range.contains(&v) {
                Ok(())
            } else {
                Err(out(format!("{:e} to {:e}", range.start(), range.end())))
            }
        }
        (Kind::Int(r), Value::Int(v)) => {
            let range = r.u32();
            if !range.contains(&v) {
                Err(out(format!("{} to {}", range.start(), range.end())))
            } else if r.odd && v % 2 == 0 {
                Err(out(format!("odd numbers {} to {}", range.start(), range.end())))
            } else {
                Ok(())
            }
        }
        _ => Ok(()),
    }
}

/// Declares `AoParams` and everything that follows from its fields. Each entry is
///
/// ```text
/// /// doc comment
/// name: type = default, kind, Section [if other_field == value], "control label", "control hint";
/// ```
///
/// and yields the struct field with its doc, its `Default`, a `Field` variant of the same name (so a
/// misspelt field is a compile error), its `FieldSpec`, and `AoParams::get` / `AoParams::put` arms.
macro_rules! declare_params {
    (@when) => { None };
    (@when $when:ident, $value:expr) => { Some((Field::$when, $value)) };
    ($( $(#[doc = $doc:literal])* $name:ident : $ty:ty = $default:expr, $kind:expr, $section:ident $(if $when:ident == $value:expr)?, $label:literal, $hint:literal; )*) => {
        /// Every parameter of the obscurance estimate, the reconstruction filter and the accumulation.
        ///
        /// Distances are in scene units (metres for glTF). `Default` gives the slides' typical values.
        #[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
        #[serde(default, deny_unknown_fields)]
        pub struct AoParams {
            $( $(#[doc = $doc])* pub $name: $ty, )*
        }

        impl Default for AoParams {
            fn default() -> Self {
                Self { $( $name: $default, )* }
            }
        }

        /// One field of [`AoParams`], named as the field is.
        #[allow(non_camel_case_types)]
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub enum Field {
            $(
                #[doc = concat!("See [`AoParams::", stringify!($name), "`].")]
                $name,
            )*
        }

        impl Field {
            /// Every field, in declaration order.
            pub const ALL: &'static [Field] = &[$( Field::$name, )*];

            /// Everything about this field but its value.
            pub fn spec(self) -> &'static FieldSpec {
                &SPECS[self as usize]
            }
        }

        const SPECS: &[FieldSpec] = &[$(
            FieldSpec {
                name: stringify!($name),
                kind: $kind,
                section: Section::$section,
                when: declare_params!(@when $($when, $value)?),
                label: $label,
                hint: $hint,
                doc: concat!($($doc, "\n",)*),
            },
        )*];

        impl AoParams {
            /// The value of `field`.
            pub fn get(&self, field: Field) -> Value {
                match field {
                    $( Field::$name => FieldValue::to_value(&self.$name), )*
                }
            }

            /// Sets `field` to `value` without validating it; an error when `value` is of another kind.
            pub fn put(&mut self, field: Field, value: Value) -> Result<(), AoError> {
                match field {
                    $( Field::$name => {
                        self.$name = FieldValue::from_value(value).ok_or_else(|| AoError::BadValue {
                            key: stringify!($name).into(),
                            message: format!("{value} is not a value of this field"),
                        })?;
                    } )*
                }
                Ok(())
            }
        }
    };
}
pub(crate) use declare_params;
