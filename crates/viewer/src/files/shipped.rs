//! What the repository ships beside the program: presets (`assets/presets`) and cameras for the scenes
//! people commonly open (`assets/cameras`), listed by name.

use std::path::{Path, PathBuf};

/// The folder of shipped `kind` files (`presets`, `cameras`) in the source tree this program was built from.
pub fn dir(kind: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets").join(kind)
}

/// The shipped `.toml` files of `kind` as (name, path), sorted by name; empty when the folder is missing.
pub fn list(kind: &str) -> Vec<(String, PathBuf)> {
    let Ok(entries) = std::fs::read_dir(dir(kind)) else { return Vec::new() };
    let mut files: Vec<(String, PathBuf)> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .filter_map(|p| Some((p.file_stem()?.to_string_lossy().into_owned(), p)))
        .collect();
    files.sort();
    files
}

/// The name a shipped file is shown by, when `path` is one (`paper` for `assets/presets/paper.toml`).
pub fn name_of(path: &Path) -> Option<String> {
    let parent = path.parent()?.canonicalize().ok()?;
    ["presets", "cameras"]
        .iter()
        .any(|k| dir(k).canonicalize().is_ok_and(|d| d == parent))
        .then(|| path.file_stem().map(|s| s.to_string_lossy().into_owned()))?
}

/// Letters and digits only, lower case: `FlightHelmet` and `flight-helmet` both read `flighthelmet`.
fn key(name: &str) -> String {
    name.chars().filter(char::is_ascii_alphanumeric).map(|c| c.to_ascii_lowercase()).collect()
}

/// The shipped cameras made for the scene at `source` (a path, or `builtin`): those whose file name, in
/// letters and digits, starts with the scene file's (`sponza-atrium.toml` for `Sponza.gltf`).
pub fn cameras_for(source: &str) -> Vec<(String, PathBuf)> {
    let scene = key(&Path::new(source).file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default());
    if scene.is_empty() {
        return Vec::new();
    }
    list("cameras").into_iter().filter(|(name, _)| key(name).starts_with(&scene)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shipped_cameras_are_matched_to_their_scenes_by_name() {
        let names = |source: &str| cameras_for(source).into_iter().map(|(n, _)| n).collect::<Vec<_>>();
        assert_eq!(names("../shared/scenes/Sponza/glTF/Sponza.gltf"), vec!["sponza-atrium".to_string()]);
        assert_eq!(names("/x/FlightHelmet.gltf"), vec!["flight-helmet".to_string()]);
        assert!(names("builtin").is_empty() && names("/x/Suzanne.gltf").is_empty());
        assert_eq!(name_of(&dir("presets").join("paper-xbox360.toml")).as_deref(), Some("paper-xbox360"));
        assert_eq!(name_of(Path::new("/tmp/paper.toml")), None);
    }
}
