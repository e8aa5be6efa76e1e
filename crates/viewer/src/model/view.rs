//! Which image a frame shows: the views, and one view or two side by side.

/// What a view needs of the frame and how it is written, from its declaration.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Needs {
    /// The raw estimate's texels (so the estimate must run).
    pub ao: bool,
    /// The filtered AO.
    pub filter: bool,
    /// It is the lit frame's radiance (shaded with the material and the environment).
    pub lit: bool,
    /// The G-buffer's material target beyond its factors: the frame then draws the material's textures and
    /// the optional targets the shading uses.
    pub material: bool,
    /// Its display is one grey value per pixel (saved as a one-channel PNG).
    pub grey: bool,
}

/// Declares the views once: each one's variant (in key order), the name the command line and recipes
/// spell it by, its shader constant (generated into `shaders/shade.wgsl`), its label, its key in the
/// window and what it needs. A new view is one entry here and its case in the shader's `evaluate`.
macro_rules! declare_views {
    ($( $(#[doc = $doc:literal])* $variant:ident = $name:literal, $constant:literal, $label:literal, key $key:literal, needs [$($need:ident),*]; )*) => {
        /// What a frame shows.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
        #[serde(rename_all = "kebab-case")]
        pub enum View {
            $( $(#[doc = $doc])* $variant, )*
        }

        impl View {
            pub const ALL: [View; [$($name),*].len()] = [$(View::$variant),*];

            /// The view's name (`lit`, `ao-raw`, ...), as the command line and recipes spell it.
            pub fn name(self) -> &'static str {
                match self { $(View::$variant => $name,)* }
            }
            pub fn label(self) -> &'static str {
                match self { $(View::$variant => $label,)* }
            }
            /// The key that shows the view in the window.
            pub fn key(self) -> &'static str {
                match self { $(View::$variant => $key,)* }
            }
            /// The name of the view's constant in the shading shader.
            pub fn shader_constant(self) -> &'static str {
                match self { $(View::$variant => $constant,)* }
            }
            /// What the view needs of the frame, and how it is written.
            pub fn needs(self) -> Needs {
                match self { $(View::$variant => Needs { $($need: true,)* ..Needs::default() },)* }
            }
        }
    };
}

declare_views! {
    /// The lit frame: the environment's diffuse and specular light on the metal/roughness material, the
    /// filtered AO met with the file's baked occlusion (`baked_ao`), multi-bounce and specular occlusion
    /// as set, plus the directional light (never occluded) and emitted light.
    Lit = "lit", "VIEW_LIT", "Lit (modulated by AO)", key "1", needs [ao, filter, lit, material];
    /// The environment's light alone, diffuse and specular, with no AO of any kind and no directional
    /// light ("Environment Only"): the view for checking the shading itself.
    Env = "env", "VIEW_ENV_ONLY", "Environment only", key "2", needs [lit, material];
    /// Filtered AO.
    Ao = "ao", "VIEW_AO", "AO filtered", key "3", needs [ao, filter, grey];
    /// The raw estimate, before reconstruction.
    AoRaw = "ao-raw", "VIEW_AO_RAW", "AO raw", key "4", needs [ao, grey];
    /// View-space normals.
    Normals = "normals", "VIEW_NORMALS", "Normals", key "5", needs [];
    /// Linear view-space depth.
    Depth = "depth", "VIEW_DEPTH", "Depth", key "6", needs [grey];
    /// Shader LOD: the share of the maximum sample count each pixel evaluates.
    Lod = "lod", "VIEW_LOD", "Shader LOD map", key "7", needs [grey];
    /// Numerical health, the first condition that holds: bad G-buffer values caught (magenta), radius
    /// clamped (red), epsilon dominates (blue), 16-bit depth steps exceed the bias (yellow), LOD dropped
    /// samples (green), the filter keeps no neighbour (orange), healthy (grey).
    Health = "health", "VIEW_HEALTH", "Numerical health", key "8", needs [ao];
    /// Accumulation over frames: each pixel's history length, from red (one frame: just seen, or started
    /// again) to green (`temporal_frames`); dark blue where nothing accumulates; each lighter where the
    /// surface faces the camera, so objects stand apart.
    History = "history", "VIEW_HISTORY", "Accumulation history", key "9", needs [ao];
    /// The file's baked occlusion (glTF's `occlusionTexture` with its strength), white where a material
    /// has none.
    BakedAo = "baked-ao", "VIEW_BAKED_AO", "Baked AO (the file's occlusion map)", key "0", needs [material, grey];
    /// The lit frame with the baked occlusion alone, no screen-space AO: beside `Lit` it shows what the
    /// screen-space AO adds to the file's own.
    LitBaked = "lit-baked", "VIEW_LIT_BAKED", "Lit, baked AO only", key "-", needs [lit, material];
}

impl View {
    /// The view by its name, as the command line and recipes spell it.
    pub fn from_name(name: &str) -> Option<View> {
        View::ALL.into_iter().find(|v| v.name() == name)
    }
    /// The view's number in the shading shader (`wgsl_constants`).
    pub fn code(self) -> u32 {
        self as u32
    }
    /// The views' constants as WGSL, composed in front of `shaders/shade.wgsl`.
    pub fn wgsl_constants() -> String {
        View::ALL.iter().map(|v| format!("const {}: u32 = {}u;\n", v.shader_constant(), v.code())).collect()
    }
    /// Whether the view reads the raw estimate's texels (so the estimate must run): the AO views, and the
    /// health view, which reads the filter's inputs from them.
    pub fn needs_ao(self) -> bool {
        self.needs().ao
    }
    /// Whether the view is the lit frame's radiance (shaded with the material and the environment).
    pub fn is_lit(self) -> bool {
        self.needs().lit
    }
    /// Whether the view reads the G-buffer's material target beyond its factors (the lit views, the baked
    /// AO): the frame then draws the material's textures and the optional targets the shading uses.
    pub fn reads_material(self) -> bool {
        self.needs().material
    }
    /// Whether the view shows the filtered AO.
    pub fn needs_filter(self) -> bool {
        self.needs().filter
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The declaration's names are the ones serde reads and writes, every view has a key and a constant
    /// of its own, and the lit views read the material.
    #[test]
    fn each_view_is_declared_once_with_its_own_name_key_and_constant() {
        for (i, v) in View::ALL.iter().enumerate() {
            assert_eq!(v.code() as usize, i);
            let serde_name = serde_json::to_string(v).unwrap();
            assert_eq!(serde_name, format!("\"{}\"", v.name()));
            assert_eq!(View::from_name(v.name()), Some(*v));
            for other in &View::ALL[..i] {
                assert!(other.key() != v.key() && other.shader_constant() != v.shader_constant() && other.name() != v.name(), "{v:?} and {other:?}");
            }
            assert!(!v.is_lit() || v.reads_material(), "{v:?}");
        }
        assert!(View::wgsl_constants().contains("const VIEW_LIT_BAKED: u32 = 10u;"));
    }
}
