//! Camera paths: keys in time, each a camera, read from TOML, and the frames a path gives at its frame
//! rate. Between two keys the eye and the target move linearly by default (a two-key path is an exact
//! constant-speed move); `interpolation = "spline"` passes them through a cubic spline instead, whose
//! velocity at each key is the chord through its neighbours over the time between them (a Catmull-Rom
//! spline in the keys' times, one-sided at the end keys), so that keys met at a steady speed are passed at
//! that speed. The field of view, the orthographic height
//! and the planes move linearly in both cases; the projection and `up` are the earlier key's.
//!
//! ```toml
//! fps = 30                      # frames per second of path time
//! interpolation = "linear"      # or "spline"; optional
//! [[key]]
//! t = 0.0                       # seconds, strictly increasing
//! eye = [0.0, 1.0, 5.0]
//! target = [0.0, 0.0, 0.0]
//! # optional: up, fov_y_deg, near, far, projection = "perspective" | "orthographic", ortho_height
//! [[key]]
//! t = 2.0
//! eye = [5.0, 1.0, 0.0]
//! target = [0.0, 0.0, 0.0]
//! ```

use std::path::Path;

use anyhow::{bail, Context, Result};
use glam::Vec3;
use serde::{Deserialize, Serialize};

use crate::model::camera::Camera;

/// How the eye and the target move between keys.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Interpolation {
    /// Straight lines at constant speed between consecutive keys (the default).
    #[default]
    Linear,
    /// A Catmull-Rom spline through the keys: smooth turns, the same positions at the keys.
    Spline,
}

impl Interpolation {
    pub fn name(self) -> &'static str {
        match self {
            Interpolation::Linear => "linear",
            Interpolation::Spline => "spline",
        }
    }
}

/// One key: its time and its camera, with a camera file's fields beside `t`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Key {
    pub t: f64,
    pub camera: Camera,
}

/// A key as written: `t` and a camera file's fields.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct KeyFile {
    t: f64,
    eye: [f32; 3],
    target: [f32; 3],
    #[serde(default, skip_serializing_if = "Option::is_none")]
    up: Option<[f32; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    fov_y_deg: Option<f32>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    near: Option<f32>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    far: Option<f32>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    projection: Option<crate::model::camera::ProjectionKind>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    ortho_height: Option<f32>,
}

impl Serialize for Key {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let c = &self.camera;
        KeyFile {
            t: self.t,
            eye: c.eye,
            target: c.target,
            up: Some(c.up),
            fov_y_deg: Some(c.fov_y_deg),
            near: c.near,
            far: c.far,
            projection: Some(c.projection),
            ortho_height: c.ortho_height,
        }
        .serialize(serializer)
    }
}

impl<'de> Deserialize<'de> for Key {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let k = KeyFile::deserialize(deserializer)?;
        let base = Camera::look_at(k.eye, k.target, k.fov_y_deg.unwrap_or(Camera::DEFAULT_FOV_Y_DEG));
        let camera = Camera {
            up: k.up.unwrap_or(base.up),
            near: k.near,
            far: k.far,
            projection: k.projection.unwrap_or_default(),
            ortho_height: k.ortho_height,
            ..base
        };
        Ok(Key { t: k.t, camera })
    }
}

/// A camera path.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraPath {
    /// Frames per second of path time (default 30).
    #[serde(default = "default_fps")]
    pub fps: f64,
    #[serde(default)]
    pub interpolation: Interpolation,
    /// A glTF animation of the scene (its name, or its index) played on the path's clock: frame k is
    /// posed at its path time t_k. Absent: the scene stays as loaded.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub animation: Option<PathAnimation>,
    #[serde(rename = "key", default)]
    pub keys: Vec<Key>,
}

/// A path's animation, as a file writes it: `animation = "Walk"` or `animation = 0`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum PathAnimation {
    Index(usize),
    Name(String),
}

impl PathAnimation {
    /// As `Scene::pose` takes it.
    pub fn which(&self) -> String {
        match self {
            Self::Index(i) => i.to_string(),
            Self::Name(name) => name.clone(),
        }
    }
}

fn default_fps() -> f64 {
    30.0
}

/// Most frames a path may give (a day at 30 fps would be 2.6 million).
pub const MAX_FRAMES: u32 = 1_000_000;

impl CameraPath {
    /// A path through `cameras`, one key a second apart, at `fps`.
    pub fn through(cameras: &[Camera], fps: f64) -> Self {
        Self {
            fps,
            interpolation: Interpolation::Linear,
            animation: None,
            keys: cameras.iter().enumerate().map(|(i, c)| Key { t: i as f64, camera: *c }).collect(),
        }
    }

    /// Reads and checks a path file; errors name the file, the key and the field.
    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).with_context(|| format!("{}: cannot read camera path", path.display()))?;
        Self::parse(&text).with_context(|| path.display().to_string())
    }

    /// Parses and checks a path from TOML text.
    pub fn parse(text: &str) -> Result<Self> {
        let path: CameraPath = toml::from_str(text).map_err(|e| anyhow::anyhow!("{}", e.message()))?;
        path.validate()?;
        Ok(path)
    }

    /// The path as TOML, as `parse` reads it.
    pub fn to_toml(&self) -> Result<String> {
        Ok(toml::to_string(self)?)
    }

    /// Refuses a path with fewer than two keys, times that do not increase, a non-finite value or a key
    /// whose camera is not valid, naming the key (counted from 1) and the field.
    pub fn validate(&self) -> Result<()> {
        if !(self.fps.is_finite() && self.fps > 0.0 && self.fps <= 10_000.0) {
            bail!("fps = {} must be a positive number of frames per second (at most 10000)", self.fps);
        }
        if self.keys.len() < 2 {
            bail!("a camera path needs at least two [[key]] entries, this one has {}", self.keys.len());
        }
        for (i, key) in self.keys.iter().enumerate() {
            let n = i + 1;
            if !key.t.is_finite() {
                bail!("key {n}: t = {} is not a finite time", key.t);
            }
            for (field, v) in [("eye", key.camera.eye), ("target", key.camera.target), ("up", key.camera.up)] {
                if let Some(c) = v.iter().find(|c| !c.is_finite()) {
                    bail!("key {n}: {field} has a non-finite value ({c})");
                }
            }
            for (field, v) in
                [("fov_y_deg", Some(key.camera.fov_y_deg)), ("near", key.camera.near), ("far", key.camera.far), ("ortho_height", key.camera.ortho_height)]
            {
                if let Some(v) = v.filter(|v| !v.is_finite()) {
                    bail!("key {n}: {field} = {v} is not finite");
                }
            }
            key.camera.validate().with_context(|| format!("key {n}"))?;
            if i > 0 && key.t <= self.keys[i - 1].t {
                bail!("key {n}: t = {} is not after key {}'s t = {} (times must increase)", key.t, i, self.keys[i - 1].t);
            }
        }
        let (t0, t1) = self.span();
        if (t1 - t0) * self.fps > f64::from(MAX_FRAMES) {
            bail!("{} s at {} fps is more than {MAX_FRAMES} frames", t1 - t0, self.fps);
        }
        Ok(())
    }

    /// The first and the last key's times.
    pub fn span(&self) -> (f64, f64) {
        (self.keys.first().map_or(0.0, |k| k.t), self.keys.last().map_or(0.0, |k| k.t))
    }

    /// How many frames the path gives: t = t0 + k / fps for k = 0, 1, ... while t <= t_last (a time within
    /// a millionth of a frame of t_last counts as on it).
    pub fn frame_count(&self) -> usize {
        let (t0, t1) = self.span();
        ((t1 - t0) * self.fps + 1e-6).floor() as usize + 1
    }

    /// The time of frame `k`.
    pub fn frame_time(&self, k: usize) -> f64 {
        self.span().0 + k as f64 / self.fps
    }

    /// The camera at time `t` (clamped to the keys' span).
    pub fn camera_at(&self, t: f64) -> Camera {
        let (t0, t1) = self.span();
        let t = t.clamp(t0, t1);
        // The segment [i, i + 1] that holds t.
        let i = self.keys.windows(2).position(|w| t <= w[1].t).unwrap_or(self.keys.len() - 2);
        let (a, b) = (&self.keys[i], &self.keys[i + 1]);
        let s = ((t - a.t) / (b.t - a.t)).clamp(0.0, 1.0);
        let lerp = |x: f32, y: f32| x + (y - x) * s as f32;
        let point = |pick: fn(&Camera) -> [f32; 3]| -> [f32; 3] {
            let (pa, pb) = (Vec3::from(pick(&a.camera)), Vec3::from(pick(&b.camera)));
            match self.interpolation {
                Interpolation::Linear => pa.lerp(pb, s as f32).to_array(),
                Interpolation::Spline => {
                    // The velocity at key j: the chord through its neighbours over the time between them
                    // (one-sided at the ends), so that keys met at a steady speed are passed at it.
                    let velocity = |j: usize| {
                        let (lo, hi) = (j.saturating_sub(1), (j + 1).min(self.keys.len() - 1));
                        let (p, q) = (Vec3::from(pick(&self.keys[lo].camera)), Vec3::from(pick(&self.keys[hi].camera)));
                        (q - p) / (self.keys[hi].t - self.keys[lo].t) as f32
                    };
                    let h = (b.t - a.t) as f32;
                    hermite(pa, velocity(i) * h, pb, velocity(i + 1) * h, s as f32).to_array()
                }
            }
        };
        let optional = |x: Option<f32>, y: Option<f32>| match (x, y) {
            (Some(x), Some(y)) => Some(lerp(x, y)),
            (x, y) => x.or(y),
        };
        Camera {
            eye: point(|c| c.eye),
            target: point(|c| c.target),
            up: a.camera.up,
            fov_y_deg: lerp(a.camera.fov_y_deg, b.camera.fov_y_deg),
            near: optional(a.camera.near, b.camera.near),
            far: optional(a.camera.far, b.camera.far),
            projection: a.camera.projection,
            ortho_height: optional(a.camera.ortho_height, b.camera.ortho_height),
        }
    }

    /// The camera of frame `k`.
    pub fn frame_camera(&self, k: usize) -> Camera {
        self.camera_at(self.frame_time(k))
    }
}

impl Default for CameraPath {
    fn default() -> Self {
        Self { fps: default_fps(), interpolation: Interpolation::Linear, animation: None, keys: Vec::new() }
    }
}

/// The cubic through p0 (s = 0) and p1 (s = 1) leaving p0 with velocity v0 and reaching p1 with v1, both
/// per unit of s (cubic Hermite).
fn hermite(p0: Vec3, v0: Vec3, p1: Vec3, v1: Vec3, s: f32) -> Vec3 {
    let (s2, s3) = (s * s, s * s * s);
    (2.0 * s3 - 3.0 * s2 + 1.0) * p0 + (s3 - 2.0 * s2 + s) * v0 + (-2.0 * s3 + 3.0 * s2) * p1 + (s3 - s2) * v1
}

#[cfg(test)]
mod tests {
    use super::*;

    const TWO_KEYS: &str =
        "fps = 1\n[[key]]\nt = 0.0\neye = [0.0, 1.0, 5.0]\ntarget = [0.0, 0.0, 0.0]\n[[key]]\nt = 15.0\neye = [15.0, 1.0, 5.0]\ntarget = [15.0, 0.0, 0.0]\n";

    #[test]
    fn frames_fall_on_whole_steps_of_one_over_fps_up_to_the_last_key() {
        let path = CameraPath::parse(TWO_KEYS).unwrap();
        assert_eq!(path.frame_count(), 16);
        // A two-key path is an exact constant-speed move: frame k is k along x.
        for k in 0..16 {
            let c = path.frame_camera(k);
            assert!((c.eye[0] - k as f32).abs() < 1e-5 && (c.target[0] - k as f32).abs() < 1e-5, "frame {k}: {c:?}");
        }
        let thirty = CameraPath { fps: 30.0, ..path.clone() };
        assert_eq!(thirty.frame_count(), 451);
    }

    #[test]
    fn the_spline_passes_through_every_key_and_the_line_through_two() {
        let text = format!("interpolation = \"spline\"\n{TWO_KEYS}[[key]]\nt = 20.0\neye = [15.0, 1.0, 10.0]\ntarget = [15.0, 0.0, 5.0]\n");
        let path = CameraPath::parse(&text).unwrap();
        for key in &path.keys {
            let c = path.camera_at(key.t);
            assert!((Vec3::from(c.eye) - Vec3::from(key.camera.eye)).length() < 1e-4);
        }
        // Between keys it leaves the straight line (it turns smoothly into the third key).
        let mid = path.camera_at(10.0);
        assert!(mid.eye[2] < 5.0 - 1e-3 || mid.eye[2] > 5.0 + 1e-3, "{mid:?}");
        let linear = CameraPath { interpolation: Interpolation::Linear, ..path };
        assert!((linear.camera_at(10.0).eye[2] - 5.0).abs() < 1e-6);
    }

    #[test]
    fn the_spline_keeps_the_speed_that_the_keys_and_their_times_give() {
        // Three keys in a line met at one unit a second, the second after 1 s and the third after 9 more:
        // the spline runs through them at that speed all the way (a spline over the keys' order rather
        // than their times sped up and slowed between 0.65 and 1.23 units a second).
        let key = |t: f64| format!("[[key]]\nt = {t}\neye = [{t}, 1.0, 5.0]\ntarget = [{t}, 0.0, 0.0]\n");
        let path = CameraPath::parse(&format!("interpolation = \"spline\"\n{}{}{}", key(0.0), key(1.0), key(10.0))).unwrap();
        let dt = 0.01;
        for step in 0..999 {
            let t = step as f64 * dt;
            let speed = (path.camera_at(t + dt).eye[0] - path.camera_at(t).eye[0]) / dt as f32;
            assert!((speed - 1.0).abs() < 1e-3, "speed {speed} at t = {t}");
        }
    }

    #[test]
    fn bad_paths_are_refused_naming_the_key_and_the_field() {
        let cases = [
            ("fps = 30\n[[key]]\nt = 0.0\neye = [0.0, 1.0, 5.0]\ntarget = [0.0, 0.0, 0.0]\n", "at least two"),
            (&TWO_KEYS.replace("t = 15.0", "t = 0.0"), "key 2: t = 0"),
            (&TWO_KEYS.replace("t = 15.0", "t = nan"), "key 2: t"),
            (&TWO_KEYS.replace("eye = [15.0, 1.0, 5.0]", "eye = [15.0, inf, 5.0]"), "key 2: eye"),
            (&TWO_KEYS.replace("eye = [0.0, 1.0, 5.0]", "eye = [0.0, 0.0, 0.0]"), "key 1"),
            (&TWO_KEYS.replace("fps = 1", "fps = 0"), "fps"),
            (&TWO_KEYS.replace("fps = 1", "fps = 1\nspeed = 2"), "speed"),
            (&format!("{TWO_KEYS}fov_y_deg = 400\n"), "key 2"),
        ];
        for (text, expect) in cases {
            let err = format!("{:#}", CameraPath::parse(text).unwrap_err());
            assert!(err.contains(expect), "{text:?}: {err}");
        }
    }

    #[test]
    fn fps_defaults_to_30_and_a_path_of_too_many_frames_is_refused() {
        let without = CameraPath::parse(&TWO_KEYS.replace("fps = 1\n", "")).unwrap();
        assert_eq!((without.fps, without.frame_count()), (30.0, 451));
        let err = format!("{:#}", CameraPath::parse(&TWO_KEYS.replace("t = 15.0", "t = 1e20")).unwrap_err());
        assert!(err.contains("frames"), "{err}");
    }

    #[test]
    fn a_path_round_trips_through_toml() {
        let path = CameraPath::parse(TWO_KEYS).unwrap();
        assert_eq!(CameraPath::parse(&path.to_toml().unwrap()).unwrap(), path);
    }
}
