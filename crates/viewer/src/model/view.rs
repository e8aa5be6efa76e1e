//! Which image a frame shows: the views, and one view or two side by side.

/// What a frame shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum View {
    /// The lit frame: the environment's diffuse and specular light on the metal/roughness material, the
    /// filtered AO met with the file's baked occlusion (`baked_ao`), multi-bounce and specular occlusion
    /// as set, plus the directional light (never occluded) and emitted light.
    Lit,
    /// The environment's light alone, diffuse and specular, with no AO of any kind and no directional
    /// light ("Environment Only"): the view for checking the shading itself.
    Env,
    /// Filtered AO.
    Ao,
    /// The raw estimate, before reconstruction.
    AoRaw,
    /// View-space normals.
    Normals,
    /// Linear view-space depth.
    Depth,
    /// Shader LOD: the share of the maximum sample count each pixel evaluates.
    Lod,
    /// Numerical health, the first condition that holds: bad G-buffer values caught (magenta), radius
    /// clamped (red), epsilon dominates (blue), 16-bit depth steps exceed the bias (yellow), LOD dropped
    /// samples (green), the filter keeps no neighbour (orange), healthy (grey).
    Health,
    /// Accumulation over frames: each pixel's history length, from red (one frame: just seen, or started
    /// again) to green (`temporal_frames`); dark blue where nothing accumulates; each lighter where the
    /// surface faces the camera, so objects stand apart.
    History,
    /// The file's baked occlusion (glTF's `occlusionTexture` with its strength), white where a material
    /// has none.
    BakedAo,
    /// The lit frame with the baked occlusion alone, no screen-space AO: beside `Lit` it shows what the
    /// screen-space AO adds to the file's own.
    LitBaked,
}

impl View {
    pub const ALL: [View; 11] =
        [View::Lit, View::Env, View::Ao, View::AoRaw, View::Normals, View::Depth, View::Lod, View::Health, View::History, View::BakedAo, View::LitBaked];

    /// The view by its name (`lit`, `ao-raw`, ...), as the command line and recipes spell it.
    pub fn from_name(name: &str) -> Option<View> {
        View::ALL.into_iter().find(|v| v.name() == name)
    }

    pub fn name(self) -> &'static str {
        match self {
            View::Lit => "lit",
            View::Env => "env",
            View::Ao => "ao",
            View::AoRaw => "ao-raw",
            View::Normals => "normals",
            View::Depth => "depth",
            View::Lod => "lod",
            View::Health => "health",
            View::History => "history",
            View::BakedAo => "baked-ao",
            View::LitBaked => "lit-baked",
        }
    }
    pub fn label(self) -> &'static str {
        match self {
            View::Lit => "Lit (modulated by AO)",
            View::Env => "Environment only",
            View::Ao => "AO filtered",
            View::AoRaw => "AO raw",
            View::Normals => "Normals",
            View::Depth => "Depth",
            View::Lod => "Shader LOD map",
            View::Health => "Numerical health",
            View::History => "Accumulation history",
            View::BakedAo => "Baked AO (the file's occlusion map)",
            View::LitBaked => "Lit, baked AO only",
        }
    }
    /// The key that shows the view in the window: 1 to 9, 0 and -, in the order of `ALL`.
    pub fn key(self) -> &'static str {
        ["1", "2", "3", "4", "5", "6", "7", "8", "9", "0", "-"][self as usize]
    }
    /// The view's number in `shaders/shade.wgsl`.
    pub fn code(self) -> u32 {
        self as u32
    }
    /// Whether the view reads the raw estimate's texels (so the estimate must run): the AO views, and the
    /// health view, which reads the filter's inputs from them.
    pub fn needs_ao(self) -> bool {
        matches!(self, View::Lit | View::Ao | View::AoRaw | View::Health | View::History)
    }
    /// Whether the view is the lit frame's radiance (shaded with the material and the environment).
    pub fn is_lit(self) -> bool {
        matches!(self, View::Lit | View::Env | View::LitBaked)
    }
    /// Whether the view reads the G-buffer's material target beyond its factors (the lit views, the baked
    /// AO): the frame then draws the material's textures and the optional targets the shading uses.
    pub fn reads_material(self) -> bool {
        self.is_lit() || self == View::BakedAo
    }
    /// Whether the view shows the filtered AO.
    pub fn needs_filter(self) -> bool {
        matches!(self, View::Lit | View::Ao)
    }
}

/// One view, or two side by side with the divider at `split` (a fraction of the width).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ViewSpec {
    pub left: View,
    pub right: View,
    pub split: Option<f32>,
}

impl ViewSpec {
    pub fn single(view: View) -> Self {
        Self { left: view, right: view, split: None }
    }
    /// The views shown: one, or both sides of the split.
    pub fn views(&self) -> impl Iterator<Item = View> {
        let right = self.split.map(|_| self.right);
        std::iter::once(self.left).chain(right)
    }
}
