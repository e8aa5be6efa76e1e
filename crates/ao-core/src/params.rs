//! The parameters of the Alchemy estimator and its reconstruction filter.
//!
//! `AoParams` is the single source of truth: the command line's `--set key=value`, preset files, screenshot
//! metadata and the GPU uniform are all derived from it. Names follow the slides (McGuire et al. 2011, the
//! "Equation" slide): r = `radius`, σ = `sigma`, s = `samples`, β = `bias`, ε = `epsilon`, k = `contrast`.

use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt;

use crate::AoError;

/// Largest sample count the sample-pattern table holds. Above `CONVERGED_SAMPLES` so that the horizon
/// methods can march 32 steps along each of 16 directions.
pub const MAX_SAMPLES: u32 = 512;
/// The sample count whose unfiltered estimate the tool calls converged: the variance split and the filter
/// gain measure against it.
pub const CONVERGED_SAMPLES: u32 = 128;
/// Widest reconstruction filter, in taps.
pub const MAX_FILTER_WIDTH: u32 = 31;
/// σ over r in the scene defaults (`AoParams::scaled_to`). Fitted against classic-AO references of the
/// shared scenes and the built-in one with 12 samples and the default filter (docs/accuracy.md): σ = 0.6 r
/// with k = 1 came within 1% of the best rule tried and cut the RMSE by a quarter (geometric mean) from
/// σ = r.
pub const SIGMA_PER_RADIUS: f32 = 0.6;

/// Precision of the linear depth the estimator and the filter read.
///
/// `F16` rounds every depth read to IEEE binary16, which reproduces the paper's "round-off errors at 16-bit
/// depth precision" on purpose (the "Bias" slide).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum DepthPrecision {
    /// 32-bit float linear depth (the default).
    #[default]
    F32,
    /// Depth rounded to 16-bit float on every read.
    F16,
}

impl DepthPrecision {
    /// The spelling used in presets, `--set` and JSON output.
    pub fn as_str(self) -> &'static str {
        match self {
            DepthPrecision::F32 => "f32",
            DepthPrecision::F16 => "16",
        }
    }

    /// Applies this precision to one depth value, exactly as the shaders do (`round_to_f16`: nearest binary16, ties to even).
    pub fn quantize(self, depth: f32) -> f32 {
        match self {
            DepthPrecision::F32 => depth,
            DepthPrecision::F16 => half::f16::from_f32(depth).to_f32(),
        }
    }
}

impl fmt::Display for DepthPrecision {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl Serialize for DepthPrecision {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.as_str())
    }
}

impl<'de> Deserialize<'de> for DepthPrecision {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Raw {
            Text(String),
            Bits(i64),
        }
        let parsed = match Raw::deserialize(deserializer)? {
            Raw::Text(text) => match text.to_ascii_lowercase().as_str() {
                "f32" | "32" => Some(DepthPrecision::F32),
                "16" | "f16" => Some(DepthPrecision::F16),
                _ => None,
            },
            Raw::Bits(32) => Some(DepthPrecision::F32),
            Raw::Bits(16) => Some(DepthPrecision::F16),
            Raw::Bits(_) => None,
        };
        parsed.ok_or_else(|| serde::de::Error::custom("depth_precision must be \"f32\" or \"16\""))
    }
}

/// What stops the reconstruction filter at an edge.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FilterEdges {
    /// The tap's distance from the centre's tangent plane and the angle between their normals (the
    /// default): receding floors and walls keep their taps; steps, creases and grooves stop them.
    #[default]
    Surface,
    /// The paper's weight: the tap's depth relative to the centre's, `1 - sharpness·|z_j - z_0| / z_0`.
    Depth,
}

impl FilterEdges {
    /// The spelling used in presets, `--set` and JSON output.
    pub fn as_str(self) -> &'static str {
        match self {
            FilterEdges::Surface => "surface",
            FilterEdges::Depth => "depth",
        }
    }
}

impl fmt::Display for FilterEdges {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Which obscurance estimator the estimate pass runs. Every one reads the same G-buffer (guard band included),
/// writes the same texel, and is reconstructed by the same filter and upsample.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Alchemy AO (McGuire, Osman, Bukowski, Hennessy 2011), the project's estimator: `samples` points in a
    /// disk of radius r, each adding `max(0, v·n - β|z|) / (v·v + ε)`, scaled by 2σ/s.
    #[default]
    Alchemy,
    /// Volumetric Obscurance (Loos and Sloan 2010): `samples` lines through the sphere of radius r around the
    /// point, in mirrored pairs; each line is occupied from the depth buffer's surface back (a height field),
    /// and A = min(1, 2·free volume / sphere volume)^k, so that an open plane gives 1. β pushes the surfaces
    /// back by β|z|.
    Vo,
    /// Horizon-based AO (Bavoil and Sainz 2008): `hbao_directions` screen directions, `samples / directions`
    /// steps along each out to r; per direction the sum of `W·(sin h_i - sin h_(i-1))` over the steps where
    /// the horizon rises above the tangent (plus `hbao_angle_bias`), angles measured from the plane
    /// perpendicular to the view vector, `W = 1 - d²/r²`; A = max(0, 1 - mean)^k.
    Hbao,
    /// Ground-truth AO (Jimenez, Wu, Pesce, Jarabo 2016): `gtao_slices` slices through the view vector, two
    /// horizons per slice found by `samples / (2·slices)` steps on each side out to r, and the exact
    /// cosine-weighted visible arc about the normal projected into the slice; A = visibility^k.
    Gtao,
}

impl Method {
    /// Every method, in the order menus and reports list them.
    pub const ALL: [Method; 4] = [Method::Alchemy, Method::Vo, Method::Hbao, Method::Gtao];

    /// The spelling used in presets, `--set` and JSON output.
    pub fn as_str(self) -> &'static str {
        match self {
            Method::Alchemy => "alchemy",
            Method::Vo => "vo",
            Method::Hbao => "hbao",
            Method::Gtao => "gtao",
        }
    }

    /// The name a report or a menu shows.
    pub fn title(self) -> &'static str {
        match self {
            Method::Alchemy => "Alchemy",
            Method::Vo => "Volumetric Obscurance",
            Method::Hbao => "HBAO",
            Method::Gtao => "GTAO",
        }
    }

    /// The parameters this method reads besides those every method shares (radius, samples, contrast k,
    /// guard band, border renormalisation, depth mips, resolution, depth precision, max radius, the filter).
    pub fn own_fields(self) -> &'static [&'static str] {
        match self {
            Method::Alchemy => &["bias", "sigma", "epsilon", "lod", "lod_samples_per_band", "lod_max_bands", "lod_band_distance"],
            Method::Vo => &["bias"],
            Method::Hbao => &["hbao_directions", "hbao_angle_bias"],
            Method::Gtao => &["gtao_slices"],
        }
    }
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl std::str::FromStr for Method {
    type Err = AoError;
    fn from_str(text: &str) -> Result<Self, AoError> {
        Method::ALL
            .into_iter()
            .find(|m| m.as_str().eq_ignore_ascii_case(text.trim()))
            .ok_or_else(|| AoError::BadValue { key: "method".into(), message: format!("unknown method {text:?}; the methods are alchemy, vo, hbao, gtao") })
    }
}

/// Whether the AO is accumulated over frames.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Temporal {
    /// Every frame stands alone: the images are exactly those of a still frame.
    #[default]
    Off,
    /// Each frame turns the sample pattern (an R2 sequence over the per-pixel rotation and the horizon
    /// methods' first step), reprojects last frame's accumulated estimate by depth and both cameras, rejects
    /// it where the surface was not seen, and blends: a running mean over the first `temporal_frames`
    /// frames, then an exponential one with weight 1 / `temporal_frames`. The filter runs on the result.
    Accumulate,
}

impl Temporal {
    /// The spelling used in presets, `--set` and JSON output.
    pub fn as_str(self) -> &'static str {
        match self {
            Temporal::Off => "off",
            Temporal::Accumulate => "accumulate",
        }
    }
}

impl fmt::Display for Temporal {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Every parameter of the obscurance estimate and the reconstruction filter.
///
/// Distances are in scene units (metres for glTF). `Default` gives the slides' typical values.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AoParams {
    /// The estimator: `alchemy` (the default), `vo`, `hbao` or `gtao` (see [`Method`]).
    pub method: Method,
    /// r: world-space sampling radius, scene units. Default 0.5. Range 1e-5 to 1e5.
    pub radius: f32,
    /// β: shadow bias in scene units per unit of depth, subtracted as `β·|z_C|`. Default 1e-4. Range 0 to 1.
    pub bias: f32,
    /// σ: strength; higher is darker. Default 1.0. Range 0 to 100.
    pub sigma: f32,
    /// k: contrast exponent applied to the clamped sum. Default 1.0. Range 0.05 to 20.
    pub contrast: f32,
    /// s: samples per pixel (the maximum when shader LOD is on). 0 turns AO off (A = 1). Default 12.
    /// Range 0 to 512 (512 lets a horizon method march 16 directions of 32 steps).
    pub samples: u32,
    /// ε: added to `v·v` so the divide stays finite, scene units squared. Default 1e-5. Range 1e-12 to 1e6.
    pub epsilon: f32,
    /// Taps of each 1-D bilateral pass; odd; 1 turns the filter off. The spatial Gaussian's standard
    /// deviation is a quarter of the width less one tap (1.5 px at 7). Default 7. Range 1 to 31.
    pub filter_width: u32,
    /// What stops the filter at an edge: `surface` (plane and normal weights, the default) or `depth` (the
    /// paper's depth-difference weight).
    pub filter_edges: FilterEdges,
    /// `depth` edges: a tap whose depth differs from the centre's by a fraction `1 / filter_depth_sharpness`
    /// of the centre depth gets weight 0. 0 makes the filter a plain Gaussian. Default 10. Range 0 to 1000.
    pub filter_depth_sharpness: f32,
    /// `surface` edges: a tap whose distance from the centre's tangent plane is `1 / filter_plane_sharpness`
    /// of its distance from the centre (measured across the view, in the centre's depth) gets weight 0; 1
    /// stops taps off the plane by 45 degrees or more. 0 turns the plane weight off. Default 1. Range 0 to
    /// 1000.
    pub filter_plane_sharpness: f32,
    /// `surface` edges: the normal weight is `max(0, 1 - filter_normal_sharpness · (1 - n_0·n_j))`; 8 gives
    /// a tap weight 0 from 29 degrees between the normals. 0 turns it off. Default 8. Range 0 to 1000.
    pub filter_normal_sharpness: f32,
    /// `surface` edges: a tap farther than `filter_reach · r` from the centre in 3-D gets weight 0, falling
    /// linearly from 1 at the centre. The filter stays inside the estimate's own footprint: a floor seen at a
    /// grazing angle, where each pixel spans a large share of r, keeps only its nearest taps. 0 turns it
    /// off. Default 0.3. Range 0 to 100.
    pub filter_reach: f32,
    /// Shader LOD: evaluate fewer bands of samples on distant pixels (Alchemy only). Default off.
    pub lod: bool,
    /// Samples in one LOD band. Default 4. Range 1 to 32.
    pub lod_samples_per_band: u32,
    /// Bands a pixel nearer than `lod_band_distance` evaluates. Default 3. Range 1 to 16.
    pub lod_max_bands: u32,
    /// Depth, scene units, over which a pixel loses one band: bands = max_bands - floor(depth / distance).
    /// Default 10. Range 1e-6 to 1e9.
    pub lod_band_distance: f32,
    /// Extra pixels of G-buffer rendered on every side of the view so samples near the border find depth.
    /// Default 16. Range 0 to 512.
    pub guard_band_px: u32,
    /// Samples that land outside the G-buffer (past the guard band) are left out of the average, which is
    /// then taken over the samples that landed inside; off, they count as unoccluded, as in the paper, and a
    /// strip along the border as wide as the radius in pixels beyond the band comes out too light. Default
    /// on.
    pub border_renormalize: bool,
    /// Depth mips (SAO): samples far from the pixel read a level of a depth pyramid chosen by their distance
    /// in pixels (level floor(log2 d) - 3 for d pixels along the sample's larger axis, up to 5), so that the
    /// estimate's cost stops growing with the radius; off reads every sample at full resolution, the paper's
    /// estimator exactly. Default off.
    pub depth_mips: bool,
    /// Estimate and filter at half resolution (the G-buffer point-sampled to half size), then bring the AO
    /// to full size with an upsample weighted by depth and normal. About a quarter of the pixels to
    /// estimate; detail finer than two pixels is lost. Default off.
    pub half_resolution: bool,
    /// HBAO: screen directions marched per pixel; the steps along each are `samples / hbao_directions`
    /// (at least 1). Default 3 (4 steps each at the default 12 reads): at 12 reads and the default filter,
    /// 3 directions measured closer to classic AO than 4 on every scene and camera tried, and stay as
    /// smooth; 2 measure closer still but leave a mottle the filter does not remove (docs/comparison.md).
    /// Range 1 to 16.
    pub hbao_directions: u32,
    /// HBAO: angle bias, degrees, added to the tangent angle before a horizon counts (hides the facets of
    /// coarse meshes). Default 10. Range 0 to 60.
    pub hbao_angle_bias: f32,
    /// GTAO: slices per pixel, each with two horizons; the steps on each side are `samples / (2·slices)`
    /// (at least 1). Default 2. Range 1 to 16.
    pub gtao_slices: u32,
    /// Clamp on the screen-space sampling radius, pixels (the slides' near-plane limitation). Default 256.
    /// Range 1 to 4096.
    pub max_radius_px: f32,
    /// Precision of the depth the passes read. Default `f32`.
    pub depth_precision: DepthPrecision,
    /// Accumulation over frames: `off` (the default) or `accumulate` (see [`Temporal`]). Every method; at
    /// half resolution the half-size estimate accumulates, before its filter and upsample.
    pub temporal: Temporal,
    /// Accumulation: the history length, frames. A pixel's history is the running mean of its first
    /// `temporal_frames` frames, then an exponential mean with weight 1 / `temporal_frames`, so a still
    /// view converges to about that many frames' samples and a change shows within a few times that.
    /// Default 16. Range 1 to 256.
    pub temporal_frames: u32,
    /// Accumulation: last frame's value is kept where its surface lies within this fraction of the depth
    /// of the pixel's tangent plane (and within `temporal_normal_deg`); elsewhere the pixel starts a new
    /// history. Default 0.02. Range 0 to 1.
    pub temporal_tolerance: f32,
    /// Accumulation: the largest angle, degrees, between a pixel's normal and last frame's normal at the
    /// same surface point for the history to be kept. Default 30. Range 0 to 180.
    pub temporal_normal_deg: f32,
    /// Accumulation: how far the view of a surface point may turn, degrees, over the frames its history
    /// spans. Screen-space AO depends on the view, so a history taken from views far from this one is out
    /// of date: where the view turned by a degrees since the last frame, the history is at most
    /// `temporal_view_deg / a` frames long (never more than `temporal_frames`). 180 turns it off. Default 10.
    /// Range 0.1 to 180.
    pub temporal_view_deg: f32,
    /// Accumulation: the filter's weight on a pixel's own value grows with its history, to 1 +
    /// `temporal_sharpen` · (n − 1) for a history of n frames, so a converged pixel keeps its detail
    /// instead of taking its neighbours' blur; 0 filters as on a still frame. Default 0: measured on the
    /// built-in scene, FlightHelmet and Sponza, 0.25 to 1 did not lower the error to the 128-sample
    /// estimate (docs/motion.md), and above 0 the filter reads the history too. Range 0 to 16.
    pub temporal_sharpen: f32,
}

impl Default for AoParams {
    fn default() -> Self {
        Self {
            method: Method::Alchemy,
            radius: 0.5,
            bias: 1e-4,
            sigma: 1.0,
            contrast: 1.0,
            samples: 12,
            epsilon: 1e-5,
            filter_width: 7,
            filter_edges: FilterEdges::Surface,
            filter_depth_sharpness: 10.0,
            filter_plane_sharpness: 1.0,
            filter_normal_sharpness: 8.0,
            filter_reach: 0.3,
            lod: false,
            lod_samples_per_band: 4,
            lod_max_bands: 3,
            lod_band_distance: 10.0,
            guard_band_px: 16,
            border_renormalize: true,
            depth_mips: false,
            half_resolution: false,
            hbao_directions: 3,
            hbao_angle_bias: 10.0,
            gtao_slices: 2,
            max_radius_px: 256.0,
            depth_precision: DepthPrecision::F32,
            temporal: Temporal::Off,
            temporal_frames: 16,
            temporal_tolerance: 0.02,
            temporal_normal_deg: 30.0,
            temporal_view_deg: 10.0,
            temporal_sharpen: 0.0,
        }
    }
}

/// One numeric field's valid range and unit: the one table validation, the viewer's sliders, the fit's
/// clamps and the docs read.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FieldRange {
    pub field: &'static str,
    pub min: f64,
    pub max: f64,
    /// Scene units (`m` for glTF), `px`, or empty for a plain number.
    pub unit: &'static str,
    /// Whether the range spans decades, so a slider over it should be logarithmic.
    pub logarithmic: bool,
}

const fn range(field: &'static str, min: f64, max: f64, unit: &'static str, logarithmic: bool) -> FieldRange {
    FieldRange { field, min, max, unit, logarithmic }
}

/// Every numeric field of `AoParams` with its range.
pub const FIELD_RANGES: [FieldRange; 24] = [
    range("radius", 1e-5, 1e5, "m", true),
    range("bias", 0.0, 1.0, "m/m", true),
    range("sigma", 0.0, 100.0, "m", true),
    range("contrast", 0.05, 20.0, "", true),
    range("samples", 0.0, MAX_SAMPLES as f64, "", false),
    range("epsilon", 1e-12, 1e6, "m²", true),
    range("filter_width", 1.0, MAX_FILTER_WIDTH as f64, "taps", false),
    range("filter_depth_sharpness", 0.0, 1000.0, "", true),
    range("filter_plane_sharpness", 0.0, 1000.0, "", true),
    range("filter_normal_sharpness", 0.0, 1000.0, "", true),
    range("filter_reach", 0.0, 100.0, "× r", true),
    range("lod_samples_per_band", 1.0, 32.0, "", false),
    range("lod_max_bands", 1.0, 16.0, "", false),
    range("lod_band_distance", 1e-6, 1e9, "m", true),
    range("guard_band_px", 0.0, 512.0, "px", false),
    range("hbao_directions", 1.0, 16.0, "", false),
    range("hbao_angle_bias", 0.0, 60.0, "°", false),
    range("gtao_slices", 1.0, 16.0, "", false),
    range("max_radius_px", 1.0, 4096.0, "px", true),
    range("temporal_frames", 1.0, 256.0, "frames", true),
    range("temporal_tolerance", 0.0, 1.0, "× depth", false),
    range("temporal_normal_deg", 0.0, 180.0, "°", false),
    range("temporal_view_deg", 0.1, 180.0, "°", true),
    range("temporal_sharpen", 0.0, 16.0, "", false),
];

impl FieldRange {
    /// The row for `field`. Every numeric field has one (a test holds the table to the struct).
    pub fn of(field: &str) -> FieldRange {
        FIELD_RANGES.iter().copied().find(|r| r.field == field).unwrap_or(FieldRange { field: "", min: f64::MIN, max: f64::MAX, unit: "", logarithmic: false })
    }

    pub fn f32(&self) -> std::ops::RangeInclusive<f32> {
        self.min as f32..=self.max as f32
    }

    pub fn u32(&self) -> std::ops::RangeInclusive<u32> {
        self.min as u32..=self.max as u32
    }

    /// `value` moved into the range.
    pub fn clamp_f32(&self, value: f32) -> f32 {
        value.clamp(self.min as f32, self.max as f32)
    }
}

fn check_f32(field: &'static str, value: f32) -> Result<(), AoError> {
    let range = FieldRange::of(field).f32();
    let (min, max) = (*range.start(), *range.end());
    if value.is_finite() && range.contains(&value) {
        Ok(())
    } else {
        Err(AoError::OutOfRange { field, value: value.to_string(), range: format!("{min:e} to {max:e}") })
    }
}

fn check_u32(field: &'static str, value: u32) -> Result<(), AoError> {
    let range = FieldRange::of(field).u32();
    let (min, max) = (*range.start(), *range.end());
    if range.contains(&value) {
        Ok(())
    } else {
        Err(AoError::OutOfRange { field, value: value.to_string(), range: format!("{min} to {max}") })
    }
}

impl AoParams {
    /// Checks every field against its documented range; the error names the first field that is out.
    pub fn validate(&self) -> Result<(), AoError> {
        check_f32("radius", self.radius)?;
        check_f32("bias", self.bias)?;
        check_f32("sigma", self.sigma)?;
        check_f32("contrast", self.contrast)?;
        check_u32("samples", self.samples)?;
        check_f32("epsilon", self.epsilon)?;
        check_u32("filter_width", self.filter_width)?;
        if self.filter_width % 2 == 0 {
            return Err(AoError::OutOfRange {
                field: "filter_width",
                value: self.filter_width.to_string(),
                range: format!("odd numbers 1 to {MAX_FILTER_WIDTH}"),
            });
        }
        check_f32("filter_depth_sharpness", self.filter_depth_sharpness)?;
        check_f32("filter_plane_sharpness", self.filter_plane_sharpness)?;
        check_f32("filter_normal_sharpness", self.filter_normal_sharpness)?;
        check_f32("filter_reach", self.filter_reach)?;
        check_u32("lod_samples_per_band", self.lod_samples_per_band)?;
        check_u32("lod_max_bands", self.lod_max_bands)?;
        check_f32("lod_band_distance", self.lod_band_distance)?;
        check_u32("guard_band_px", self.guard_band_px)?;
        check_u32("hbao_directions", self.hbao_directions)?;
        check_f32("hbao_angle_bias", self.hbao_angle_bias)?;
        check_u32("gtao_slices", self.gtao_slices)?;
        check_f32("max_radius_px", self.max_radius_px)?;
        check_u32("temporal_frames", self.temporal_frames)?;
        check_f32("temporal_tolerance", self.temporal_tolerance)?;
        check_f32("temporal_normal_deg", self.temporal_normal_deg)?;
        check_f32("temporal_view_deg", self.temporal_view_deg)?;
        check_f32("temporal_sharpen", self.temporal_sharpen)?;
        Ok(())
    }

    /// The field names, in declaration order, as presets and `--set` spell them.
    pub fn field_names() -> Vec<String> {
        match toml::Table::try_from(AoParams::default()) {
            Ok(table) => table.keys().cloned().collect(),
            Err(_) => Vec::new(),
        }
    }

    /// Sets one field from text, as `--set key=value` gives it, and validates the result. On error `self`
    /// is left unchanged and the message names the key and what it accepts.
    pub fn set(&mut self, key: &str, value: &str) -> Result<(), AoError> {
        let mut table = toml::Table::try_from(*self).map_err(|e| AoError::Params(e.to_string()))?;
        if !table.contains_key(key) {
            return Err(AoError::UnknownKey { key: key.to_string(), known: Self::field_names().join(", ") });
        }
        let parsed: toml::Value = match toml::from_str::<toml::Table>(&format!("v = {value}")) {
            Ok(mut t) => t.remove("v").unwrap_or_else(|| toml::Value::String(value.to_string())),
            Err(_) => toml::Value::String(value.to_string()),
        };
        let parsed = match (&table[key], parsed) {
            // Integers are accepted where floats are expected, so `radius=2` works.
            (toml::Value::Float(_), toml::Value::Integer(i)) => toml::Value::Float(i as f64),
            (_, other) => other,
        };
        table.insert(key.to_string(), parsed);
        let candidate: AoParams =
            table.try_into().map_err(|e: toml::de::Error| AoError::BadValue { key: key.to_string(), message: e.message().to_string() })?;
        candidate.validate()?;
        *self = candidate;
        Ok(())
    }

    /// Parses a TOML preset: every key must be a field name; missing keys keep their defaults.
    pub fn from_toml(text: &str) -> Result<Self, AoError> {
        let params: AoParams = toml::from_str(text).map_err(|e| AoError::Params(e.message().to_string()))?;
        params.validate()?;
        Ok(params)
    }

    /// Writes every field as TOML.
    pub fn to_toml(&self) -> Result<String, AoError> {
        toml::to_string(self).map_err(|e| AoError::Params(format!("cannot write the parameters as TOML: {e}")))
    }

    /// Samples a pixel at linear depth `depth` evaluates: `samples` without LOD (or with another method than
    /// Alchemy, which alone has it), otherwise
    /// `min(samples, lod_samples_per_band · bands(depth))`.
    pub fn samples_at_depth(&self, depth: f32) -> u32 {
        if !self.lod || self.method != Method::Alchemy {
            return self.samples;
        }
        // The shader multiplies by the reciprocal the uniform carries; doing the same here keeps band edges on
        // the same pixels.
        let inv_distance = 1.0 / self.lod_band_distance;
        let dropped = (depth * inv_distance).floor();
        let bands = (self.lod_max_bands as f32 - dropped).clamp(0.0, self.lod_max_bands as f32) as u32;
        self.samples.min(bands * self.lod_samples_per_band)
    }

    /// The defaults with every length scaled to a radius of `radius`: σ = `SIGMA_PER_RADIUS` · r (σ carries
    /// a length: the slides' 2πu/s became 2σ/s) and ε = 4·10⁻⁵·r² (an area; 1e-5 at the slides' r = 0.5).
    /// Results are then the same at every scene scale up to r = 166, where σ reaches the top of its range.
    pub fn scaled_to(radius: f32) -> Self {
        let radius = radius.clamp(1e-5, 1e5);
        Self { radius, sigma: (SIGMA_PER_RADIUS * radius).min(100.0), epsilon: (4e-5 * radius * radius).clamp(1e-12, 1e6), ..Self::default() }
    }

    /// The same parameters with another LOD band distance.
    pub fn with_lod_band_distance(self, distance: f32) -> Self {
        Self { lod_band_distance: distance, ..self }
    }

    /// (directions, steps along each) the horizon methods march: HBAO's directions, GTAO's two per slice.
    /// (1, samples) for the others, which read `samples` depths each their own way.
    pub fn directions_and_steps(&self) -> (u32, u32) {
        let directions = match self.method {
            Method::Hbao => self.hbao_directions,
            Method::Gtao => 2 * self.gtao_slices,
            Method::Alchemy | Method::Vo => return (1, self.samples),
        };
        (directions, (self.samples / directions).max(1))
    }

    /// The sample pattern looks the same turned by 1/this of a turn: 1 for Alchemy's spiral, 2 for VO's
    /// mirrored pairs, the number of evenly spaced directions for HBAO and GTAO (what an accumulation's
    /// per-frame turn is spread over, `pattern::frame_offsets`).
    pub fn pattern_symmetry(&self) -> u32 {
        match self.method {
            Method::Alchemy => 1,
            Method::Vo => 2,
            Method::Hbao | Method::Gtao => self.directions_and_steps().0,
        }
    }

    /// Depths one pixel reads: `samples` for Alchemy, the pairs' `2·ceil(samples/2)` for VO, directions
    /// times steps for the horizon methods; 0 when `samples` is 0.
    pub fn reads_per_pixel(&self) -> u32 {
        if self.samples == 0 {
            return 0;
        }
        match self.method {
            Method::Alchemy => self.samples,
            Method::Vo => 2 * self.samples.div_ceil(2),
            Method::Hbao | Method::Gtao => {
                let (d, s) = self.directions_and_steps();
                d * s
            }
        }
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

    #[test]
    fn defaults_are_valid_and_round_trip_through_toml() {
        let params = AoParams::default();
        params.validate().unwrap();
        let text = params.to_toml().unwrap();
        assert_eq!(AoParams::from_toml(&text).unwrap(), params);
        assert!(text.contains("depth_precision = \"f32\""));
    }

    #[test]
    fn set_parses_each_kind_of_value() {
        let mut p = AoParams::default();
        p.set("radius", "2").unwrap();
        assert_eq!(p.radius, 2.0);
        p.set("samples", "4").unwrap();
        assert_eq!(p.samples, 4);
        p.set("depth_precision", "16").unwrap();
        assert_eq!(p.depth_precision, DepthPrecision::F16);
        p.set("depth_precision", "f32").unwrap();
        assert_eq!(p.depth_precision, DepthPrecision::F32);
        p.set("lod", "true").unwrap();
        assert!(p.lod);
    }

    #[test]
    fn set_refuses_bad_input_and_keeps_the_old_value() {
        let mut p = AoParams::default();
        let err = p.set("radiuss", "1").unwrap_err().to_string();
        assert!(err.contains("radiuss") && err.contains("radius"), "{err}");
        let err = p.set("sigma", "1000").unwrap_err().to_string();
        assert!(err.contains("sigma") && err.contains("100"), "{err}");
        let err = p.set("filter_width", "8").unwrap_err().to_string();
        assert!(err.contains("filter_width") && err.contains("odd"), "{err}");
        let err = p.set("samples", "many").unwrap_err().to_string();
        assert!(err.contains("samples"), "{err}");
        let err = p.set("radius", "nan").unwrap_err().to_string();
        assert!(err.contains("radius"), "{err}");
        assert_eq!(p, AoParams::default());
    }

    #[test]
    fn presets_with_unknown_keys_are_refused() {
        let err = AoParams::from_toml("radius = 1.0\nshadow = 3\n").unwrap_err().to_string();
        assert!(err.contains("shadow"), "{err}");
    }

    #[test]
    fn every_numeric_field_has_one_range_and_the_ranges_are_what_validation_enforces() {
        let defaults = toml::Table::try_from(AoParams::default()).unwrap();
        let numeric: std::collections::BTreeSet<&str> = defaults.iter().filter(|(_, v)| v.is_float() || v.is_integer()).map(|(k, _)| k.as_str()).collect();
        let table: std::collections::BTreeSet<&str> = FIELD_RANGES.iter().map(|r| r.field).collect();
        assert_eq!(numeric, table, "FIELD_RANGES must list every numeric field once");
        assert_eq!(table.len(), FIELD_RANGES.len(), "a field is listed twice");
        for r in FIELD_RANGES {
            let value = |v: f64| if defaults[r.field].is_integer() { format!("{}", v as i64) } else { format!("{v:e}") };
            // Just inside passes; just outside fails, naming the field (the odd-width rule aside).
            let mut p = AoParams::default();
            assert!(p.set(r.field, &value(r.min)).is_ok() && p.set(r.field, &value(r.max)).is_ok(), "{}: the ends of its range are refused", r.field);
            let below = if defaults[r.field].is_integer() { r.min - 1.0 } else { r.min - r.min.abs().max(1e-30) * 0.5 - 1e-30 };
            if below >= 0.0 || defaults[r.field].is_float() {
                let err = p.set(r.field, &value(below)).err().map(|e| e.to_string()).unwrap_or_default();
                assert!(err.contains(r.field), "{}: {below} below its range was accepted ({err})", r.field);
            }
            let above = if defaults[r.field].is_integer() { r.max + 2.0 } else { r.max * 2.0 + 1.0 };
            let err = p.set(r.field, &value(above)).err().map(|e| e.to_string()).unwrap_or_default();
            assert!(err.contains(r.field), "{}: {above} above its range was accepted", r.field);
        }
    }

    /// The field docs state the ranges the table holds (the docs are generated from nothing, so they are
    /// checked against it).
    #[test]
    fn the_field_docs_state_the_tables_ranges() {
        let source = include_str!("params.rs");
        for r in FIELD_RANGES {
            let decl = format!("    pub {}:", r.field);
            let at = source.find(&decl).unwrap_or_else(|| panic!("no declaration of {}", r.field));
            let docs: Vec<&str> = source[..at].lines().rev().take_while(|l| l.trim_start().starts_with("///")).collect();
            let text: String = docs.iter().rev().map(|l| l.trim_start().trim_start_matches("///").trim()).collect::<Vec<_>>().join(" ");
            let range = text.split("Range ").nth(1).unwrap_or_else(|| panic!("{}: its doc states no range: {text}", r.field));
            // "1e-5 to 1e5. ..." or "0 to 1000." (a sentence's full stop follows the second number).
            let mut numbers = range.split_whitespace().map(|w| w.trim_end_matches('.').parse::<f64>());
            let (min, max) = (numbers.next().and_then(Result::ok), numbers.nth(1).and_then(Result::ok));
            assert_eq!((min, max), (Some(r.min), Some(r.max)), "{}: the doc says 'Range {range}', the table {} to {}", r.field, r.min, r.max);
        }
    }

    #[test]
    fn lod_drops_one_band_per_distance_step() {
        let p = AoParams { lod: true, samples: 12, lod_samples_per_band: 4, lod_max_bands: 3, lod_band_distance: 10.0, ..Default::default() };
        assert_eq!(p.samples_at_depth(1.0), 12);
        assert_eq!(p.samples_at_depth(15.0), 8);
        assert_eq!(p.samples_at_depth(25.0), 4);
        assert_eq!(p.samples_at_depth(35.0), 0);
        let off = AoParams { lod: false, ..p };
        assert_eq!(off.samples_at_depth(35.0), 12);
    }
}
