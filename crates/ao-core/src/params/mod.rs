//! The parameters of the Alchemy estimator, its reconstruction filter and the accumulation over frames.
//!
//! `AoParams` is the single source of truth: the command line's `--set key=value`, preset files, screenshot
//! metadata, the viewer's controls, the docs' table (`docs/parameters.md`) and the GPU uniform are all
//! derived from it. Each field is declared once, in the `declare_params!` table below: its doc, type,
//! default, kind and range, and its control's label and hint. Names follow the slides (McGuire et al.
//! 2011, the "Equation" slide): r = `radius`, σ = `sigma`, s = `samples`, β = `bias`, ε = `epsilon`, k =
//! `contrast`.

mod choice;
pub mod docs;
pub(crate) mod field;

pub use choice::{BakedAo, DepthPrecision, FilterEdges, Temporal};
pub use field::{choice_list, Choice, ChoiceField, FieldRange, FieldValue, Kind, Section, Value};
use field::{declare_params, float, int, odd_int};

use crate::error::AoError;
use crate::method::name::Method;

/// Largest sample count the sample-pattern table holds. Above `CONVERGED_SAMPLES` so that the horizon
/// methods can march 32 steps along each of 16 directions.
pub const MAX_SAMPLES: u32 = 512;
/// The sample count whose unfiltered estimate the tool calls converged: the variance split and the filter
/// gain measure against it.
pub const CONVERGED_SAMPLES: u32 = 128;
/// Widest reconstruction filter, in taps.
pub const MAX_FILTER_WIDTH: u32 = 31;
/// `temporal_blur`'s largest value, which turns its cap off (`shaders/temporal.wgsl` holds the same).
pub const MAX_TEMPORAL_BLUR: f32 = 64.0;
/// `temporal_clip`'s largest value, which turns the clip off (`shaders/temporal.wgsl` holds the same).
pub const MAX_TEMPORAL_CLIP: f32 = 16.0;
/// `v` as the decimal it prints as (the shortest text that reads back to it), in f64: a value derived from
/// typed ones in f64 from these rounds once, to the f32 nearest the decimal result, so 0.6 · 0.7 gives the
/// 0.42 a user would type rather than f32 arithmetic's 0.42000002.
pub fn decimal(v: f32) -> f64 {
    v.to_string().parse().unwrap_or(f64::from(v))
}

/// σ over r in the scene defaults (`AoParams::scaled_to`). Fitted against classic-AO references of the
/// shared scenes and the built-in one with 12 samples and the default filter (docs/accuracy.md): σ = 0.6 r
/// with k = 1 came within 1% of the best rule tried and cut the RMSE by a quarter (geometric mean) from
/// σ = r.
pub const SIGMA_PER_RADIUS: f32 = 0.6;

/// Everything about a field but its value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FieldSpec {
    /// The field's name, as presets, `--set`, recipes and JSON spell it.
    pub name: &'static str,
    /// What values it takes (and, for a number, its range and unit).
    pub kind: Kind,
    /// Where its control sits in the viewer's panel.
    pub section: Section,
    /// The field only matters while another field has this value (the LOD bands while `lod` is on, say):
    /// its control is greyed out otherwise.
    pub when: Option<(Field, Value)>,
    /// The control's label.
    pub label: &'static str,
    /// The control's hover text.
    pub hint: &'static str,
    /// The field's documentation (its doc comment).
    pub doc: &'static str,
}

declare_params! {
    /// The estimator: `alchemy` (the default), `vo`, `hbao` or `gtao` (see [`Method`]).
    method: Method = Method::Alchemy, Kind::Choice(Method::CHOICES), Obscurance, "method", "The estimator";
    /// r: world-space sampling radius, scene units. Default 0.5. Range 1e-5 to 1e5.
    radius: f32 = 0.5, float(1e-5, 1e5, "m", true), Obscurance, "radius r (m)", "World-space sampling radius";
    /// β: shadow bias in scene units per unit of depth, subtracted as `β·|z_C|`. Default 1e-4. Range 0 to 1.
    bias: f32 = 1e-4, float(0.0, 1.0, "m/m", true), Obscurance, "bias β (m/m)",
        "Alchemy subtracts β·|z| from each sample's term, VO pushes the surface back by β·|z|. Raise it when flat surfaces shade themselves; too high, thin contact shadows fade";
    /// σ: strength; higher is darker. Default 1.0. Range 0 to 1e5. The top is r's own, so that σ can follow
    /// r over r's whole range (`AoParams::scaled_to`, the viewer's "σ follows r").
    sigma: f32 = 1.0, float(0.0, 1e5, "m", true), Obscurance, "sigma σ", "Strength: higher is darker (Alchemy)";
    /// k: contrast exponent applied to the clamped sum. Default 1.0. Range 0.05 to 20.
    contrast: f32 = 1.0, float(0.05, 20.0, "", true), Obscurance, "contrast k", "Exponent on the result: higher darkens what is occluded and sharpens the transition";
    /// s: samples per pixel (the maximum when shader LOD is on). 0 turns AO off (A = 1). Default 12.
    /// Range 0 to 512 (512 lets a horizon method march 16 directions of 32 steps).
    samples: u32 = 12, int(0.0, MAX_SAMPLES as f64, "", true), Obscurance, "samples s",
        "Depth reads per pixel (VO: lines in pairs; HBAO, GTAO: directions × steps); 0 turns AO off";
    /// ε: added to `v·v` so the divide stays finite, scene units squared. Default 1e-5. Range 1e-12 to 1e6.
    epsilon: f32 = 1e-5, float(1e-12, 1e6, "m²", true), Obscurance, "epsilon ε (m²)", "Keeps the divide finite (Alchemy)";
    /// Taps of each 1-D bilateral pass; odd; 1 turns the filter off. The spatial Gaussian's standard
    /// deviation is a quarter of the width less one tap (1.5 px at 7). Default 7. Range 1 to 31.
    filter_width: u32 = 7, odd_int(1.0, MAX_FILTER_WIDTH as f64, "taps"), Filter, "filter width (taps)", "1 turns the filter off";
    /// What stops the filter at an edge: `surface` (plane and normal weights, the default) or `depth` (the
    /// paper's depth-difference weight).
    filter_edges: FilterEdges = FilterEdges::Surface, Kind::Choice(FilterEdges::CHOICES), Filter, "edges", "What stops the filter at an edge";
    /// `depth` edges: a tap whose depth differs from the centre's by a fraction `1 / filter_depth_sharpness`
    /// of the centre depth gets weight 0. 0 makes the filter a plain Gaussian. Default 10. Range 0 to 1000.
    filter_depth_sharpness: f32 = 10.0, float(0.0, 1000.0, "", true), Filter if filter_edges == Value::Choice("depth"), "depth sharpness",
        "Edge stopping: weight 0 at a relative depth step of 1/sharpness";
    /// `surface` edges: a tap whose distance from the centre's tangent plane is `1 / filter_plane_sharpness`
    /// of its distance from the centre (measured across the view, in the centre's depth) gets weight 0; 1
    /// stops taps off the plane by 45 degrees or more. 0 turns the plane weight off. Default 1. Range 0 to
    /// 1000.
    filter_plane_sharpness: f32 = 1.0, float(0.0, 1000.0, "", true), Filter if filter_edges == Value::Choice("surface"), "plane sharpness",
        "Weight 0 for a tap off the centre's plane by 1/sharpness of its distance (1: 45°); 0 turns it off";
    /// `surface` edges: the normal weight is `max(0, 1 - filter_normal_sharpness · (1 - n_0·n_j))`; 8 gives
    /// a tap weight 0 from 29 degrees between the normals. 0 turns it off. Default 8. Range 0 to 1000.
    filter_normal_sharpness: f32 = 8.0, float(0.0, 1000.0, "", true), Filter if filter_edges == Value::Choice("surface"), "normal sharpness",
        "Normal weight max(0, 1 − sharpness·(1 − n₀·nⱼ)); 8: weight 0 from 29°; 0 turns it off";
    /// `surface` edges: a tap farther than `filter_reach · r` from the centre in 3-D gets weight 0, falling
    /// linearly from 1 at the centre. The filter stays inside the estimate's own footprint: a floor seen at a
    /// grazing angle, where each pixel spans a large share of r, keeps only its nearest taps. 0 turns it
    /// off. Default 0.3. Range 0 to 100.
    filter_reach: f32 = 0.3, float(0.0, 100.0, "× r", true), Filter if filter_edges == Value::Choice("surface"), "reach (× r)",
        "Taps farther than reach × r from the centre in 3-D get weight 0; 0 turns it off";
    /// Shader LOD: evaluate fewer bands of samples on distant pixels (Alchemy only). Default off.
    lod: bool = false, Kind::Bool, Lod, "fewer sample bands far away", "Alchemy only";
    /// Samples in one LOD band. Default 4. Range 1 to 32.
    lod_samples_per_band: u32 = 4, int(1.0, 32.0, "", false), Lod if lod == Value::Bool(true), "samples per band", "";
    /// Bands a pixel nearer than `lod_band_distance` evaluates. Default 3. Range 1 to 16.
    lod_max_bands: u32 = 3, int(1.0, 16.0, "", false), Lod if lod == Value::Bool(true), "maximum bands", "";
    /// Depth, scene units, over which a pixel loses one band: bands = max_bands - floor(depth / distance).
    /// Default 10. Range 1e-6 to 1e9.
    lod_band_distance: f32 = 10.0, float(1e-6, 1e9, "m", true), Lod if lod == Value::Bool(true), "band distance (m)", "One band is dropped per this much depth";
    /// Extra pixels of G-buffer rendered on every side of the view so samples near the border find depth.
    /// Default 16. Range 0 to 512.
    guard_band_px: u32 = 16, int(0.0, 512.0, "px", false), Obscurance, "guard band (px)", "Extra G-buffer pixels on every side, for samples near the border";
    /// Samples that land outside the G-buffer (past the guard band) are left out of the average, which is
    /// then taken over the samples that landed inside; off, they count as unoccluded, as in the paper, and a
    /// strip along the border as wide as the radius in pixels beyond the band comes out too light. Default
    /// on.
    border_renormalize: bool = true, Kind::Bool, Obscurance, "average over samples inside",
        "Samples past the guard band are left out of the average; off, they count as unoccluded (the paper) and the border comes out too light";
    /// Depth mips (SAO): samples far from the pixel read a level of a depth pyramid chosen by their distance
    /// in pixels (level floor(log2 d) - 3 for d pixels along the sample's larger axis, up to 5), so that the
    /// estimate's cost stops growing with the radius; off reads every sample at full resolution, the paper's
    /// estimator exactly. Default off.
    depth_mips: bool = false, Kind::Bool, Obscurance, "depth mips (distant samples read a coarser depth)",
        "SAO's depth pyramid: the estimate's cost stops growing with the radius, at a small error";
    /// Estimate and filter at half resolution (the G-buffer point-sampled to half size), then bring the AO
    /// to full size with an upsample weighted by depth and normal. About a quarter of the pixels to
    /// estimate; detail finer than two pixels is lost. Default off.
    half_resolution: bool = false, Kind::Bool, Obscurance, "half resolution (upsampled by depth and normal)",
        "Estimate and filter a quarter of the pixels, then bring the AO to full size without bleeding across silhouettes";
    /// HBAO: screen directions marched per pixel; the steps along each are `samples / hbao_directions`
    /// (at least 1). Default 3 (4 steps each at the default 12 reads): at 12 reads and the default filter,
    /// 3 directions measured closer to classic AO than 4 on every scene and camera tried, and stay as
    /// smooth; 2 measure closer still but leave a mottle the filter does not remove (docs/comparison.md).
    /// Range 1 to 16.
    hbao_directions: u32 = 3, int(1.0, 16.0, "", false), Obscurance, "HBAO directions", "Screen directions marched; steps per direction = samples / directions";
    /// HBAO: angle bias, degrees, added to the tangent angle before a horizon counts (hides the facets of
    /// coarse meshes). Default 10. Range 0 to 60.
    hbao_angle_bias: f32 = 10.0, float(0.0, 60.0, "°", false), Obscurance, "HBAO angle bias (°)", "Added to the tangent angle before a horizon counts";
    /// GTAO: slices per pixel, each with two horizons; the steps on each side are `samples / (2·slices)`
    /// (at least 1). Default 2. Range 1 to 16.
    gtao_slices: u32 = 2, int(1.0, 16.0, "", false), Obscurance, "GTAO slices",
        "Slices through the view vector, two horizons each; steps per side = samples / (2 slices)";
    /// Clamp on the screen-space sampling radius, pixels (the slides' near-plane limitation). Default 256.
    /// Range 1 to 4096.
    max_radius_px: f32 = 256.0, float(1.0, 4096.0, "px", true), Obscurance, "radius clamp (px)", "Largest screen-space radius, for pixels near the camera";
    /// Precision of the depth the passes read. Default `f32`.
    depth_precision: DepthPrecision = DepthPrecision::F32, Kind::Choice(DepthPrecision::CHOICES), Obscurance, "depth precision",
        "Precision of the depth the passes read";
    /// Accumulation over frames: `off` (the default) or `accumulate` (see [`Temporal`]). Every method; at
    /// half resolution the half-size estimate accumulates, before its filter and upsample.
    temporal: Temporal = Temporal::Off, Kind::Choice(Temporal::CHOICES), Accumulation, "temporal", "Accumulation over frames";
    /// Accumulation: the history length, frames. A pixel's history is the running mean of its first
    /// `temporal_frames` frames, then an exponential mean with weight 1 / `temporal_frames`, so a still
    /// view converges to about that many frames' samples and a change shows within a few times that.
    /// Default 16. Range 1 to 256.
    temporal_frames: u32 = 16, int(1.0, 256.0, "frames", true), Accumulation if temporal == Value::Choice("accumulate"), "history (frames)",
        "A still pixel averages this many frames, then follows changes exponentially";
    /// Accumulation: last frame's value is kept where its surface lies within this fraction of the depth
    /// of the pixel's tangent plane (and within `temporal_normal_deg`); elsewhere the pixel starts a new
    /// history. Default 0.02. Range 0 to 1.
    temporal_tolerance: f32 = 0.02, float(0.0, 1.0, "× depth", false), Accumulation if temporal == Value::Choice("accumulate"), "surface tolerance (× depth)",
        "Last frame's value is kept where its surface lies this close to the pixel's plane; elsewhere the pixel starts again";
    /// Accumulation: the largest angle, degrees, between a pixel's normal and last frame's normal at the
    /// same surface point for the history to be kept. Default 30. Range 0 to 180.
    temporal_normal_deg: f32 = 30.0, float(0.0, 180.0, "°", false), Accumulation if temporal == Value::Choice("accumulate"), "normal tolerance (°)",
        "Largest angle between this frame's normal and last frame's for the history to be kept";
    /// Accumulation: how far the view of a surface point may turn, degrees, over the frames its history
    /// spans. Screen-space AO depends on the view, so a history taken from views far from this one is out
    /// of date: where the view turned by a degrees since the last frame, the history is at most
    /// `temporal_view_deg / a` frames long (never more than `temporal_frames`); 180 turns the cap off. Default 10.
    /// Range 0.1 to 180.
    temporal_view_deg: f32 = 10.0, float(0.1, 180.0, "°", true), Accumulation if temporal == Value::Choice("accumulate"), "view turn over a history (°)",
        "Screen-space AO depends on the view: where the view of a point turns fast, its history is shortened so it spans at most this angle";
    /// Accumulation: how much blur, texels², a history may gather from being fetched between texels frame
    /// after frame. A fetch whose place lies a fraction t of a texel from one (per axis) blurs what it reads
    /// by a variance of t (1 − t), and a history of n frames by about n times that, so the history is at
    /// most `temporal_blur / (t (1 − t) summed over both axes)` frames long; a fetch on the texel (a still
    /// camera, a pan of whole pixels) caps nothing. 64 turns the cap off. Default 2: on a 0.37-pixel pan
    /// of 64 frames it took the error to the converged estimate from 0.81x of no accumulation to 0.64x on
    /// the built-in scene and from 0.91x to 0.81x on FlightHelmet, the flicker from 0.22x to 0.27x and 0.30x
    /// to 0.32x (1 brought the error to 0.54x but the flicker to 0.42x; docs/motion.md). Range 0.01 to 64.
    temporal_blur: f32 = 2.0, float(0.01, MAX_TEMPORAL_BLUR as f64, "texel²", true), Accumulation if temporal == Value::Choice("accumulate"), "history blur (texel²)",
        "Where the history is fetched between texels, it is kept at most as many frames as keep its blur within this variance (64: no cap)";
    /// Accumulation: the history kept at a pixel is clipped to the current estimate's 3 x 3 neighbourhood,
    /// its mean ± `temporal_clip` times its standard deviation (variance clipping, Salvi 2016), so that what
    /// changed since the last frame is not carried over where it leaves the band the estimate's own noise
    /// spans. 16 turns the clip off, the default: measured (docs/motion.md), clips of 3 to 1 took the
    /// built-in still camera from 0.38x of one frame's error to 0.38x-0.58x (FlightHelmet 0.52x to
    /// 0.53x-0.57x and Sponza 0.80x to 0.81x-0.83x at 3 and 2) and gained its orbit at most 4% (0.93x to
    /// 0.90x), and a box's contact shadow sliding 2.7 pixels a frame stayed 1.9x (1 σ) to 4x (none) worse
    /// than one frame where the AO changed, had its history been kept across poses (it is not: a scene
    /// posed again starts the history again). Range 0 to 16.
    temporal_clip: f32 = MAX_TEMPORAL_CLIP, float(0.0, MAX_TEMPORAL_CLIP as f64, "σ", false), Accumulation if temporal == Value::Choice("accumulate"), "history clip (σ)",
        "The history is clipped to this many standard deviations about the current estimate's 3 x 3 mean (16: no clip)";
    /// Accumulation: the history is kept only where the surroundings the AO reads are where they were: at
    /// eight points around the pixel, `temporal_reach` times its AO radius away (in pixels), and eight at
    /// half that between them, the surface seen now is carried into the last frame and must show there too
    /// (the same surface tests as the pixel's own, each point carried back by its own motion where the
    /// renderer gives the surfaces' motion, `gpu::Moves`, and one that moved otherwise than the pixel by
    /// more than `temporal_tolerance` of r counting as changed); where one does not (something moved, or
    /// came into view, within reach of the pixel), the pixel starts again. AO at a point depends on what
    /// lies within r of it, so a shadow that moved with its object is dropped, not trailed, and a scene
    /// posed again keeps its history elsewhere (with 0, a scene posed again starts its history again
    /// everywhere). Default 0 (off), measured (docs/motion.md): at 1 with motion vectors, a box sliding
    /// under a still camera went from 1.00x of one frame's error to 0.72x (0.67x on the floor away from
    /// it, 1.07x where the AO changed), but a 0.37-pixel pan's flicker rose from 0.27x to 0.59x and the
    /// foliage's in the wind from 1.0x to 2.8x (pixels starting again next to pixels that did not). Range
    /// 0 to 2.
    temporal_reach: f32 = 0.0, float(0.0, 2.0, "× r", false), Accumulation if temporal == Value::Choice("accumulate"), "surroundings checked (× r)",
        "The history is kept only where what lies this many AO radii around the pixel did not move (0: off)";
    /// Accumulation: the filter's weight on a pixel's own value grows with its history, to 1 +
    /// `temporal_sharpen` · (n − 1) for a history of n frames, so a converged pixel keeps its detail
    /// instead of taking its neighbours' blur; 0 filters as on a still frame. Default 0: measured on the
    /// built-in scene, FlightHelmet and Sponza, 0.25 to 1 did not lower the error to the 128-sample
    /// estimate (docs/motion.md), and above 0 the filter reads the history too. Range 0 to 16.
    temporal_sharpen: f32 = 0.0, float(0.0, 16.0, "", false), Accumulation if temporal == Value::Choice("accumulate"), "centre weight / frame",
        "The filter weighs a pixel's own value by 1 + this × (history − 1); 0 filters as a still frame";
    /// Lit frame: how the material's baked occlusion map (glTF's `occlusionTexture`, with its strength)
    /// meets the screen-space AO in the ambient light: `off`, `multiply` or `min` (the default, as Bevy
    /// does; see [`BakedAo`]). Direct light is never occluded. ao-core reads none of the shading fields.
    baked_ao: BakedAo = BakedAo::Min, Kind::Choice(BakedAo::CHOICES), Shading, "baked AO", "How the file's occlusion map meets the screen-space AO";
    /// Lit frame: the specular part of the ambient light is darkened by a specular occlusion made from the
    /// AO, the roughness and n·v (Lagarde and de Rousiers 2014, section 4.10.2, as Filament and Bevy use
    /// it): glossy surfaces keep their reflections where AO is moderate and lose them in deep creases.
    /// Off, the specular ambient is not occluded at all. Default on.
    specular_occlusion: bool = true, Kind::Bool, Shading, "specular occlusion",
        "Darken the environment's reflections where AO is dark, by roughness and viewing angle (Lagarde 2014)";
    /// Lit frame: the diffuse AO is corrected for light bounced inside the occluded region (Jimenez et al.
    /// 2016, the coloured fit in AO and albedo Bevy uses): light surfaces darken less. Default off: the
    /// references count light that hits geometry as blocked, with no bounce.
    multibounce: bool = false, Kind::Bool, Shading, "multi-bounce AO", "Light surfaces darken less, as bounced light fills their creases (Jimenez 2016)";
}

impl Field {
    /// The field spelled `name`, as presets and `--set` spell it.
    pub fn from_name(name: &str) -> Option<Field> {
        Field::ALL.iter().copied().find(|f| f.name() == name)
    }

    /// The name presets, `--set`, recipes and JSON use.
    pub fn name(self) -> &'static str {
        self.spec().name
    }

    /// The valid range of a numeric field; `None` for a switch or a choice.
    pub fn range(self) -> Option<FieldRange> {
        match self.spec().kind {
            Kind::Float(r) | Kind::Int(r) => Some(r),
            Kind::Bool | Kind::Choice(_) => None,
        }
    }

    /// The control's label.
    pub fn label(self) -> &'static str {
        self.spec().label
    }

    /// The control's hover text.
    pub fn hint(self) -> &'static str {
        self.spec().hint
    }
}

impl std::fmt::Display for Field {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl AoParams {
    /// Checks every field against its documented range; the error names the first field that is out.
    pub fn validate(&self) -> Result<(), AoError> {
        for &field in Field::ALL {
            let spec = field.spec();
            field::check(spec.name, spec.kind, self.get(field))?;
        }
        Ok(())
    }

    /// The field names, in declaration order, as presets and `--set` spell them.
    pub fn field_names() -> Vec<String> {
        Field::ALL.iter().map(|f| f.name().to_string()).collect()
    }

    /// Sets one field from text, as `--set key=value` gives it, and validates the result. On error `self`
    /// is left unchanged and the message names the key and what it accepts.
    pub fn set(&mut self, key: &str, value: &str) -> Result<(), AoError> {
        let mut table = toml::Table::try_from(*self).map_err(|e| AoError::Params(e.to_string()))?;
        if Field::from_name(key).is_none() {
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

    /// The defaults with every length scaled to a radius of `radius`: σ = `SIGMA_PER_RADIUS` · r (σ carries
    /// a length: the slides' 2πu/s became 2σ/s) and ε = 4·10⁻⁵·r² (an area; 1e-5 at the slides' r = 0.5).
    /// Results are then the same at every scene scale r's range allows (σ's range reaches as far as r's).
    pub fn scaled_to(radius: f32) -> Self {
        let radius = radius.clamp(1e-5, 1e5);
        let r = decimal(radius);
        let sigma = (decimal(SIGMA_PER_RADIUS) * r).min(1e5) as f32;
        Self { radius, sigma, epsilon: (4e-5 * r * r).clamp(1e-12, 1e6) as f32, ..Self::default() }
    }

    /// The same parameters with another LOD band distance.
    pub fn with_lod_band_distance(self, distance: f32) -> Self {
        Self { lod_band_distance: distance, ..self }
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

    /// A preset reads as typed: each float is written as the shortest decimal that reads back to the same
    /// f32 (0.15, never 0.15000000596046448 or 0.14999999).
    #[test]
    fn presets_write_the_shortest_decimal() {
        let params = AoParams { radius: 0.15, sigma: 0.6 * 0.15, temporal_tolerance: 0.1, ..AoParams::default() };
        let text = params.to_toml().unwrap();
        assert!(text.contains("radius = 0.15\n"), "{text}");
        assert!(text.contains(&format!("sigma = {}\n", 0.6f32 * 0.15)), "{text}");
        assert_eq!(AoParams::from_toml(&text).unwrap(), params);
    }

    /// Values derived from typed ones read as a user would write them: the scene defaults' σ and ε at
    /// r = 0.7 are 0.42 and 1.96e-5 (f32 arithmetic gave 0.42000002 and 0.000019599998), and a preset of
    /// them written and read back is identical and says so.
    #[test]
    fn derived_values_are_the_f32_nearest_their_decimal() {
        let p = AoParams::scaled_to(0.7);
        assert_eq!((p.sigma, p.epsilon), (0.42, 1.96e-5));
        assert_eq!((p.sigma.to_string(), p.epsilon.to_string()), ("0.42".to_string(), "0.0000196".to_string()));
        let q = AoParams::scaled_to(1.5);
        assert_eq!((q.sigma.to_string(), q.epsilon.to_string()), ("0.9".to_string(), "0.00009".to_string()));
        let text = p.to_toml().unwrap();
        assert!(text.contains("sigma = 0.42\n") && text.contains("epsilon = 0.0000196\n"), "{text}");
        assert_eq!(AoParams::from_toml(&text).unwrap(), p);
        assert_eq!(decimal(0.1), 0.1);
    }

    /// A field that waits on another waits for a value that field can take: a misspelt choice
    /// (`Value::Choice("acumulate")`) would grey its control out for good, and fails here instead.
    #[test]
    fn every_condition_names_a_value_its_field_can_take() {
        let mut conditions = 0;
        for field in Field::ALL {
            if let Some((other, value)) = field.spec().when {
                let mut p = AoParams::default();
                assert!(p.put(other, value).is_ok(), "{field} waits on {other} = {value}, which {other} cannot be");
                assert_eq!(p.get(other), value, "{field}: {other} = {value} does not read back");
                conditions += 1;
            }
        }
        assert!(conditions >= 9, "only {conditions} conditions");
        assert!(AoParams::default().put(Field::temporal, Value::Choice("acumulate")).is_err(), "a misspelt choice is taken");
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
        let err = p.set("sigma", "1e6").unwrap_err().to_string();
        assert!(err.contains("sigma") && err.contains("1e5"), "{err}");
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
        let table: std::collections::BTreeSet<&str> = Field::ALL.iter().filter(|f| f.range().is_some()).map(|f| f.name()).collect();
        assert_eq!(numeric, table, "every numeric field has a range and no other field has one");
        for (field, r) in Field::ALL.iter().filter_map(|f| Some((f.name(), f.range()?))) {
            let value = |v: f64| if defaults[field].is_integer() { format!("{}", v as i64) } else { format!("{v:e}") };
            // Just inside passes; just outside fails, naming the field (the odd-width rule aside).
            let mut p = AoParams::default();
            assert!(p.set(field, &value(r.min)).is_ok() && p.set(field, &value(r.max)).is_ok(), "{field}: the ends of its range are refused");
            let below = if defaults[field].is_integer() { r.min - 1.0 } else { r.min - r.min.abs().max(1e-30) * 0.5 - 1e-30 };
            if below >= 0.0 || defaults[field].is_float() {
                let err = p.set(field, &value(below)).err().map(|e| e.to_string()).unwrap_or_default();
                assert!(err.contains(field), "{field}: {below} below its range was accepted ({err})");
            }
            let above = if defaults[field].is_integer() { r.max + 2.0 } else { r.max * 2.0 + 1.0 };
            let err = p.set(field, &value(above)).err().map(|e| e.to_string()).unwrap_or_default();
            assert!(err.contains(field), "{field}: {above} above its range was accepted");
        }
    }

    /// Each numeric field's doc comment states the range its declaration holds (the prose is checked
    /// against the declaration, since nothing writes it).
    #[test]
    fn the_field_docs_state_the_tables_ranges() {
        for (field, r) in Field::ALL.iter().filter_map(|f| Some((f.name(), f.range()?))) {
            let text = Field::from_name(field).map(|f| f.spec().doc.replace('\n', " ")).unwrap_or_default();
            let range = text.split("Range ").nth(1).unwrap_or_else(|| panic!("{field}: its doc states no range: {text}"));
            // "1e-5 to 1e5. ..." or "0 to 1000." (a sentence's full stop follows the second number).
            let mut numbers = range.split_whitespace().map(|w| w.trim_end_matches('.').parse::<f64>());
            let (min, max) = (numbers.next().and_then(Result::ok), numbers.nth(1).and_then(Result::ok));
            assert_eq!((min, max), (Some(r.min), Some(r.max)), "{field}: the doc says 'Range {range}', the table {} to {}", r.min, r.max);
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
