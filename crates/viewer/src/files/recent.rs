//! The files opened recently, remembered between runs in the user's configuration folder
//! (`$AO_VIEWER_CONFIG_DIR`, else `$XDG_CONFIG_HOME/ao-viewer`, else `~/.config/ao-viewer`), as
//! `recent.toml`. It is written whole and atomically after every change; a file that cannot be read is
//! set aside with a note and a new list started, so a bad file never stops the viewer.

use std::path::{Path, PathBuf};

use anyhow::Result;
use serde::{Deserialize, Serialize};

/// How many paths the list keeps.
pub const KEPT: usize = 12;

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Stored {
    files: Vec<PathBuf>,
}

/// The list, newest first, and where it lives.
#[derive(Clone, Debug, PartialEq)]
pub struct Recent {
    pub files: Vec<PathBuf>,
    /// `None`: no configuration folder could be found; the list lasts for this run only.
    path: Option<PathBuf>,
}

/// The configuration folder, if the environment names one.
pub fn config_dir() -> Option<PathBuf> {
    let var = |name: &str| std::env::var_os(name).filter(|v| !v.is_empty()).map(PathBuf::from);
    var("AO_VIEWER_CONFIG_DIR").or_else(|| var("XDG_CONFIG_HOME").map(|d| d.join("ao-viewer"))).or_else(|| var("HOME").map(|h| h.join(".config/ao-viewer")))
}

/// Where the window's screenshots go unless `--screenshots` or the Files section names a folder: the
/// user's pictures folder (`XDG_PICTURES_DIR`, else `~/Pictures` where it exists) under `ao-viewer`, else
/// `screenshots` in the configuration folder, else `screenshots` in the working folder.
pub fn default_screenshot_dir() -> PathBuf {
    let var = |name: &str| std::env::var_os(name).filter(|v| !v.is_empty()).map(PathBuf::from);
    let pictures = var("XDG_PICTURES_DIR").or_else(|| var("HOME").map(|h| h.join("Pictures")).filter(|p| p.is_dir()));
    match (pictures, config_dir()) {
        (Some(p), _) => p.join("ao-viewer"),
        (None, Some(c)) => c.join("screenshots"),
        (None, None) => PathBuf::from("screenshots"),
    }
}

impl Recent {
    /// The list in the configuration folder; a note when the file was there but unreadable.
    pub fn load() -> (Self, Option<String>) {
        Self::load_from(config_dir().map(|d| d.join("recent.toml")))
    }

    /// The list stored at `path` (`None`: a list that is never saved).
    pub fn load_from(path: Option<PathBuf>) -> (Self, Option<String>) {
        let Some(path) = path else { return (Self { files: Vec::new(), path: None }, None) };
        let text = match std::fs::read_to_string(&path) {
            Ok(text) => text,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return (Self { files: Vec::new(), path: Some(path) }, None),
            Err(e) => {
                return (Self { files: Vec::new(), path: Some(path.clone()) }, Some(format!("recent files: {}: {e}; starting a new list", path.display())))
            }
        };
        match toml::from_str::<Stored>(&text) {
            Ok(stored) => {
                let mut files = stored.files;
                files.truncate(KEPT);
                (Self { files, path: Some(path) }, None)
            }
            Err(e) => {
                let note = format!("recent files: {} is not a list of files ({}); it is ignored and a new list started", path.display(), e.message());
                (Self { files: Vec::new(), path: Some(path) }, Some(note))
            }
        }
    }

    /// Puts `file` first (once), keeps `KEPT`, and saves the list.
    pub fn add(&mut self, file: &Path) -> Result<()> {
        let file = std::path::absolute(file).unwrap_or_else(|_| file.to_path_buf());
        self.files.retain(|f| f != &file);
        self.files.insert(0, file);
        self.files.truncate(KEPT);
        self.save()
    }

    /// Drops files that no longer exist.
    pub fn existing(&self) -> Vec<PathBuf> {
        self.files.iter().filter(|f| f.exists()).cloned().collect()
    }

    fn save(&self) -> Result<()> {
        let Some(path) = &self.path else { return Ok(()) };
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir).map_err(|e| anyhow::anyhow!("recent files: cannot create {}: {e}", dir.display()))?;
        }
        let text = toml::to_string(&Stored { files: self.files.clone() })?;
        crate::model::io::write_atomic(path, text.as_bytes())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::files::scratch::Scratch;

    fn dir(name: &str) -> Scratch {
        Scratch::new(&format!("recent-{name}"))
    }

    #[test]
    fn the_list_survives_a_restart_newest_first_without_repeats() {
        let d = dir("round");
        let path = d.join("cfg/recent.toml");
        let (mut recent, note) = Recent::load_from(Some(path.clone()));
        assert_eq!((recent.files.len(), note), (0, None));
        for name in ["a.glb", "b.toml", "a.glb"] {
            recent.add(&d.join(name)).unwrap();
        }
        let (again, note) = Recent::load_from(Some(path));
        assert_eq!(note, None);
        assert_eq!(again.files, vec![d.join("a.glb"), d.join("b.toml")]);
        for i in 0..20 {
            recent.add(&d.join(format!("{i}.glb"))).unwrap();
        }
        assert_eq!(recent.files.len(), KEPT);
        assert_eq!(recent.files[0], d.join("19.glb"));
    }

    #[test]
    fn a_corrupt_list_is_ignored_with_a_note_and_replaced() {
        let d = dir("corrupt");
        let path = d.join("recent.toml");
        std::fs::write(&path, "files = 3\n[[garbage").unwrap();
        let (mut recent, note) = Recent::load_from(Some(path.clone()));
        let note = note.unwrap();
        assert!(recent.files.is_empty() && note.contains("recent.toml") && note.contains("ignored"), "{note}");
        recent.add(&d.join("x.glb")).unwrap();
        let (again, note) = Recent::load_from(Some(path));
        assert_eq!((again.files, note), (vec![d.join("x.glb")], None));
    }

    #[test]
    fn without_a_folder_the_list_lives_for_the_run() {
        let (mut recent, note) = Recent::load_from(None);
        assert_eq!(note, None);
        recent.add(Path::new("/tmp/y.glb")).unwrap();
        assert_eq!(recent.files, vec![PathBuf::from("/tmp/y.glb")]);
    }
}
