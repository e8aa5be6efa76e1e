//! The path player behind the Camera path section (`window::ui`). The current camera becomes a key (a second after the last);
//! the path plays in a loop, pauses, scrubs, and is saved and opened as a path file (`model::path`,
//! the file `ao-viewer video --path` reads). While it plays, the view follows the path's camera, so
//! accumulation over frames can be watched in motion.

use std::path::Path;

use anyhow::Result;

use crate::model::path::{CameraPath, Key};

/// The player's state.
pub struct PathPlayer {
    pub path: CameraPath,
    /// Path time shown, seconds.
    pub t: f64,
    /// When playing: the wall-clock instant path time `t` was shown at.
    playing_since: Option<(std::time::Instant, f64)>,
    /// The path file typed in the section, saved to and opened from.
    pub file: String,
}

impl Default for PathPlayer {
    fn default() -> Self {
        Self { path: CameraPath::default(), t: 0.0, playing_since: None, file: "path.toml".into() }
    }
}

impl PathPlayer {
    pub fn is_playing(&self) -> bool {
        self.playing_since.is_some()
    }

    /// Appends `camera` as a key a second after the last (at 0 for the first).
    pub fn add_key(&mut self, camera: crate::model::camera::Camera) {
        let t = self.path.keys.last().map_or(0.0, |k| k.t + 1.0);
        self.path.keys.push(Key { t, camera });
        self.t = t;
    }

    pub fn play(&mut self) {
        if self.path.validate().is_ok() {
            self.playing_since = Some((std::time::Instant::now(), self.t));
        }
    }

    pub fn pause(&mut self) {
        self.playing_since = None;
    }

    /// Advances a playing path to now (looping); the camera to show, if the path has one.
    pub fn advance(&mut self) -> Option<crate::model::camera::Camera> {
        let (since, from) = self.playing_since?;
        let (t0, t1) = self.path.span();
        let span = (t1 - t0).max(1e-6);
        self.t = t0 + (from - t0 + since.elapsed().as_secs_f64()).rem_euclid(span);
        Some(self.path.camera_at(self.t))
    }

    pub fn save(&self, file: &Path) -> Result<String> {
        self.path.validate()?;
        crate::model::io::write_atomic(file, self.path.to_toml()?.as_bytes())?;
        Ok(format!("camera path saved to {} ({} keys)", file.display(), self.path.keys.len()))
    }

    /// Opens a path file; on failure the current path stays.
    pub fn open(&mut self, file: &Path) -> Result<String> {
        let path = CameraPath::load(file)?;
        self.t = path.span().0;
        self.playing_since = None;
        self.path = path;
        self.file = file.display().to_string();
        Ok(format!("camera path {} ({} keys, {} frames at {} fps)", file.display(), self.path.keys.len(), self.path.frame_count(), self.path.fps))
    }
}

/// Whether a TOML file is a camera path (it has `[[key]]` entries).
pub fn is_path_file(text: &str) -> bool {
    toml::from_str::<toml::Table>(text).is_ok_and(|t| t.get("key").is_some_and(toml::Value::is_array))
}
