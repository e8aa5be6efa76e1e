//! Everything needed to reproduce an image exactly: scene, view, AO parameters, camera, lighting, size and
//! the adapter it came from. Written as a sidecar `.toml` beside screenshots and as PNG text chunks, read back
//! from either. Unknown keys and out-of-range values are refused with the key named.

use std::path::Path;

use anyhow::{anyhow, bail, Context, Result};
use ao_core::AoParams;
use serde::{Deserialize, Serialize};

use crate::model::camera::Camera;
use crate::model::environment::Lighting;
use crate::model::view::ViewSpec;

/// The PNG text keyword that holds the whole recipe as TOML.
pub const PNG_KEY: &str = "ao-viewer-recipe";

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Recipe {
    /// `builtin` or the scene file's path.
    pub scene: String,
    /// The environment map's path; absent for the procedural sky.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub environment: Option<String>,
    pub width: u32,
    pub height: u32,
    pub view: ViewSpec,
    pub adapter: String,
    pub camera: Camera,
    pub lighting: Lighting,
    pub params: AoParams,
    /// What the image shows when it is not the live render of `view` (the reference, its error, the pin
    /// against the live view); the settings above are the live view's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shows: Option<String>,
    /// Back faces of single-sided materials drawn too (`Renderer::back_faces`); absent: culled, as glTF asks.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub back_faces: bool,
    /// The AO read the normal maps (`Renderer::ao_normal_maps`); absent: the geometric normal.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub ao_normal_maps: bool,
    /// Frames accumulated into the image with the camera still (`temporal = accumulate`); absent: 1, a
    /// single frame. `render --from` renders as many.
    #[serde(default = "one", skip_serializing_if = "is_one")]
    pub frames: u32,
    /// The animation the scene was posed in and the time in seconds (`--animation`, `--time`); absent:
    /// as the file loads, at the start of its first animation.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub animation: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time: Option<f64>,
}

fn one() -> u32 {
    1
}

fn is_one(n: &u32) -> bool {
    *n == 1
}

impl Recipe {
    pub fn to_toml(&self) -> Result<String> {
        toml::to_string(self).map_err(|e| anyhow!("cannot write the recipe as TOML: {e}"))
    }

    /// Every setting (parameters, view, lighting, environment) whose value differs between this recipe and
    /// `live`, as (key, this value, live value); the frames accumulated into the image are its state, not
    /// a setting, and are left out. Numbers read as the sliders show them: the shortest
    /// decimal that is the same f32 (0.035, not 0.03500000014901161).
    pub fn differences(&self, live: &Recipe) -> Vec<(String, String, String)> {
        fn flatten(prefix: &str, value: &toml::Value, out: &mut Vec<(String, String)>) {
            match value {
                toml::Value::Table(t) => {
                    for (k, v) in t {
                        let key = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
                        flatten(&key, v, out);
                    }
                }
                toml::Value::Float(x) => out.push((prefix.to_string(), (*x as f32).to_string())),
                other => out.push((prefix.to_string(), other.to_string())),
            }
        }
        let table = |r: &Recipe| {
            let mut out = Vec::new();
            if let Ok(v) = toml::Value::try_from(r) {
                flatten("", &v, &mut out);
            }
            out.retain(|(k, _)| k != "adapter" && k != "frames" && !k.starts_with("camera."));
            out
        };
        let (a, b) = (table(self), table(live));
        let mut keys: Vec<&String> = a.iter().map(|(k, _)| k).chain(b.iter().map(|(k, _)| k)).collect();
        keys.sort();
        keys.dedup();
        let get = |list: &Vec<(String, String)>, key: &str| list.iter().find(|(k, _)| k == key).map(|(_, v)| v.clone()).unwrap_or_else(|| "-".into());
        keys.into_iter()
            .filter_map(|k| {
                let (x, y) = (get(&a, k), get(&b, k));
                (x != y).then(|| (k.strip_prefix("params.").unwrap_or(k).to_string(), x, y))
            })
            .collect()
    }

    /// Whether `text` is a recipe rather than a preset: a recipe's parameters are a `params` table beside the
    /// scene and camera, a preset's are keys at the top level. Text that is not TOML is neither (the preset
    /// loader then names the error).
    pub fn is_recipe(text: &str) -> bool {
        toml::from_str::<toml::Table>(text).is_ok_and(|table| table.get("params").is_some_and(toml::Value::is_table) && table.contains_key("camera"))
    }

    pub fn from_toml(text: &str) -> Result<Self> {
        let recipe: Recipe = toml::from_str(text).map_err(|e| anyhow!("{}", e.message()))?;
        recipe.params.validate()?;
        recipe.camera.validate()?;
        if recipe.width == 0 || recipe.height == 0 {
            bail!("width and height must be at least 1");
        }
        Ok(recipe)
    }

    /// Reads a sidecar `.toml` or the text chunk of a screenshot `.png`.
    pub fn load(path: &Path) -> Result<Self> {
        let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        let text = match ext.as_deref() {
            Some("png") => crate::files::output::png_text(path)?
                .into_iter()
                .find(|(k, _)| k == PNG_KEY)
                .map(|(_, v)| v)
                .ok_or_else(|| anyhow!("{}: this PNG carries no ao-viewer recipe", path.display()))?,
            _ => std::fs::read_to_string(path).with_context(|| format!("{}: cannot read", path.display()))?,
        };
        Self::from_toml(&text).with_context(|| path.display().to_string())
    }

    /// Text chunks for a PNG: the whole recipe, and its parts for people reading the file's metadata.
    pub fn png_chunks(&self) -> Result<Vec<(String, String)>> {
        Ok(vec![
            (PNG_KEY.to_string(), self.to_toml()?),
            ("Software".into(), format!("ao-viewer {}", env!("CARGO_PKG_VERSION"))),
            ("ao-params".into(), self.params.to_toml()?),
            ("camera".into(), toml::to_string(&self.camera).map_err(|e| anyhow!("cannot write the camera as TOML: {e}"))?),
            ("scene".into(), self.scene.clone()),
            ("adapter".into(), self.adapter.clone()),
        ])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn recipe() -> Recipe {
        Recipe {
            scene: crate::model::scene::SceneSource::BUILTIN.into(),
            environment: None,
            width: 64,
            height: 36,
            view: ViewSpec::single(crate::model::view::View::Ao),
            adapter: "test".into(),
            camera: Camera::frame(&crate::model::builtin::scene().bounds(), 64.0 / 36.0),
            lighting: Lighting::default(),
            params: AoParams::default(),
            shows: None,
            back_faces: false,
            ao_normal_maps: false,
            frames: 1,
            animation: None,
            time: None,
        }
    }

    #[test]
    fn recipes_and_presets_are_told_apart_by_their_structure() {
        let text = recipe().to_toml().unwrap();
        assert!(Recipe::is_recipe(&text));
        assert_eq!(Recipe::from_toml(&text).unwrap(), recipe());
        // A preset is keys at the top level, even one whose comment names a params table.
        assert!(!Recipe::is_recipe("# copied from a recipe's [params]\nradius = 0.3\nsamples = 8\n"));
        assert!(!Recipe::is_recipe(&AoParams::default().to_toml().unwrap()));
        // A params table alone, without a camera, is not a recipe either; nor is text that is not TOML.
        assert!(!Recipe::is_recipe("[params]\nradius = 0.3\n"));
        assert!(!Recipe::is_recipe("[params\n"));
    }

    #[test]
    fn differences_name_the_keys_and_print_floats_as_set() {
        let pinned = recipe();
        let live = Recipe { params: AoParams { radius: 0.035, samples: 8, ..pinned.params }, ..recipe() };
        let d = pinned.differences(&live);
        assert_eq!(d, vec![("radius".to_string(), "0.5".to_string(), "0.035".to_string()), ("samples".to_string(), "12".to_string(), "8".to_string())]);
        assert!(pinned.differences(&recipe()).is_empty());
        // The frames an image accumulated are its state, not a setting.
        assert!(pinned.differences(&Recipe { frames: 17, ..recipe() }).is_empty());
    }
}
