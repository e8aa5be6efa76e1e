//! glTF animations: every channel of any of a file's animations read into tracks (translation, rotation,
//! scale, morph weights), a pose at any time (`pose_at`: what each animated node's local transform and
//! morph weights are then), and animated cameras as camera paths. Channel interpolation: LINEAR
//! (rotations by spherical interpolation of the quaternions, the nearer of q and -q), STEP, and
//! CUBICSPLINE (the cubic Hermite through the key values with the file's in- and out-tangents, rotations
//! normalised after). Before its first key a channel holds its first value, after its last its last. A
//! channel whose times are not finite or do not increase, or whose values are not finite, is left out
//! with a note naming it.
//!
//! Camera paths: for each camera node that the first animation moves (its own translation or rotation,
//! or an ancestor's translation, rotation and scale), the node's world transform is evaluated at every
//! key time of the channels that move it, and each time becomes a path key with the camera the node has
//! then (eye at the node's origin, looking down its -z, its +y up), and at the default frame rate between
//! them, so a turn between sparse keys is followed frame by frame.
//!
//! Unless told another animation and time, a file is drawn at the start of its first animation, as a
//! player paused at its first frame shows it (`model::gltf_rig`).

use std::collections::BTreeMap;

use glam::{Mat4, Quat, Vec3};

use crate::model::camera::Camera;
use crate::model::gltf_data::{read_f32, Views};
use crate::model::path::{CameraPath, Interpolation, Key};

/// Most keys one camera path takes from an animation; denser ones are thinned evenly.
const MAX_KEYS: usize = 2048;

/// The frame rate a path read from a file is played at unless told otherwise.
pub const DEFAULT_FPS: f64 = 30.0;

/// One animated property of one node: key times and values (translations as [x, y, z, 0], rotations as
/// quaternions [x, y, z, w]).
struct Track {
    times: Vec<f32>,
    values: Vec<[f32; 4]>,
    step: bool,
    /// CUBICSPLINE: each key's (in-tangent, out-tangent), per second of key time; empty otherwise.
    tangents: Vec<([f32; 4], [f32; 4])>,
    /// Rotations: q and -q are the same turn, so the nearer of the two is interpolated towards.
    quaternion: bool,
}

impl Track {
    fn at(&self, t: f32) -> [f32; 4] {
        let n = self.times.len();
        if n == 0 {
            return [0.0; 4];
        }
        if t <= self.times[0] {
            return self.values[0];
        }
        if t >= self.times[n - 1] {
            return self.values[n - 1];
        }
        let i = self.times.partition_point(|x| *x <= t) - 1;
        if self.step {
            return self.values[i];
        }
        let dt = (self.times[i + 1] - self.times[i]).max(f32::MIN_POSITIVE);
        let s = (t - self.times[i]) / dt;
        if let (Some((_, out)), Some((into, _))) = (self.tangents.get(i), self.tangents.get(i + 1)) {
            // glTF's CUBICSPLINE: the cubic Hermite between the keys, tangents scaled by the keys' spacing.
            let (s2, s3) = (s * s, s * s * s);
            let (a, b) = (self.values[i], self.values[i + 1]);
            let v: [f32; 4] = std::array::from_fn(|k| {
                (2.0 * s3 - 3.0 * s2 + 1.0) * a[k] + (s3 - 2.0 * s2 + s) * dt * out[k] + (-2.0 * s3 + 3.0 * s2) * b[k] + (s3 - s2) * dt * into[k]
            });
            return if self.quaternion { Quat::from_array(v).normalize().to_array() } else { v };
        }
        let (a, mut b) = (self.values[i], self.values[i + 1]);
        if self.quaternion {
            if a.iter().zip(&b).map(|(x, y)| x * y).sum::<f32>() < 0.0 {
                b = b.map(|c| -c);
            }
            // glTF's LINEAR rotations are spherical: at constant angular speed between the keys.
            return Quat::from_array(a).normalize().slerp(Quat::from_array(b).normalize(), s).to_array();
        }
        std::array::from_fn(|k| a[k] + (b[k] - a[k]) * s)
    }
}

/// A node's translation, rotation and scale tracks, and its morph weights (one track per four targets).
#[derive(Default)]
struct NodeTracks {
    translation: Option<Track>,
    rotation: Option<Track>,
    scale: Option<Track>,
    /// The weights' tracks, four targets each, and how many targets there are.
    weights: Option<(Vec<Track>, usize)>,
}

/// One animation's channels by node, with its name and the span of its key times.
pub struct Tracks {
    nodes: BTreeMap<usize, NodeTracks>,
    /// The file's name for it, or "animation N".
    pub name: String,
    /// Its first and last key time, in seconds (0 and 0 without a readable channel).
    pub start: f32,
    pub end: f32,
}

impl Tracks {
    /// Whether any channel was read.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// Whether the animation sets `node`'s morph weights.
    pub fn moves_weights(&self, node: usize) -> bool {
        self.nodes.get(&node).is_some_and(|k| k.weights.is_some())
    }

    /// `node`'s local transform at `t` seconds, from its rest translation, rotation and scale with each
    /// animated one replaced; `None` where the animation does not move it (or the result is not finite).
    pub fn local_at(&self, node: usize, (t0, r0, s0): (Vec3, Quat, Vec3), t: f32) -> Option<Mat4> {
        let k = self.nodes.get(&node)?;
        if k.translation.is_none() && k.rotation.is_none() && k.scale.is_none() {
            return None;
        }
        let v3 = |track: &Option<Track>, rest: Vec3| track.as_ref().map_or(rest, |tr| Vec3::from_slice(&tr.at(t)[..3]));
        let rotation = k.rotation.as_ref().map_or(r0, |tr| Quat::from_array(tr.at(t)).normalize());
        let local = Mat4::from_scale_rotation_translation(v3(&k.scale, s0), rotation, v3(&k.translation, t0));
        local.is_finite().then_some(local)
    }

    /// `node`'s morph weights at `t` seconds, where the animation sets them.
    pub fn weights_at(&self, node: usize, t: f32) -> Option<Vec<f32>> {
        let (tracks, count) = self.nodes.get(&node)?.weights.as_ref()?;
        Some(tracks.iter().flat_map(|tr| tr.at(t)).take(*count).collect())
    }
}

/// Animation `index`'s channels by node, read through the decoded buffer views (meshopt-compressed and
/// quantized ones included), and one note per channel left out: one that cannot be read, whose key times
/// are not finite or do not increase, whose values are not finite or do not match its times in number.
pub fn read_animation(doc: &gltf::Document, views: &Views, index: usize) -> (Tracks, Vec<String>) {
    let mut tracks = Tracks { nodes: BTreeMap::new(), name: String::new(), start: 0.0, end: 0.0 };
    let mut notes = Vec::new();
    let Some(animation) = doc.animations().nth(index) else { return (tracks, notes) };
    tracks.name = animation.name().map(str::to_string).unwrap_or_else(|| format!("animation {index}"));
    let (mut start, mut end) = (f32::INFINITY, f32::NEG_INFINITY);
    for (c, channel) in animation.channels().enumerate() {
        let property = channel.target().property();
        let node = channel.target().node().index();
        let what = format!("animation '{}' channel {c} (node {node} {property:?})", tracks.name);
        match read_channel(&channel, views) {
            Ok(Channel::Transform(track)) => {
                (start, end) = (start.min(track.times[0]), end.max(track.times[track.times.len() - 1]));
                let entry = tracks.nodes.entry(node).or_default();
                match property {
                    gltf::animation::Property::Translation => entry.translation = Some(track),
                    gltf::animation::Property::Rotation => entry.rotation = Some(track),
                    _ => entry.scale = Some(track),
                }
            }
            Ok(Channel::Weights(weights, count)) => {
                (start, end) = (start.min(weights[0].times[0]), end.max(*weights[0].times.last().unwrap_or(&0.0)));
                tracks.nodes.entry(node).or_default().weights = Some((weights, count));
            }
            Err(why) => notes.push(format!("{what} skipped: {why}")),
        }
    }
    if start <= end {
        (tracks.start, tracks.end) = (start, end);
    }
    (tracks, notes)
}

enum Channel {
    Transform(Track),
    Weights(Vec<Track>, usize),
}

fn read_channel(channel: &gltf::animation::Channel, views: &Views) -> Result<Channel, String> {
    let sampler = channel.sampler();
    let times = read_f32(&sampler.input(), views, "input").map_err(|e| e.to_string())?;
    let raw = read_f32(&sampler.output(), views, "output").map_err(|e| e.to_string())?;
    if times.is_empty() {
        return Err("no key times".into());
    }
    if let Some(k) = times.iter().position(|t| !t.is_finite()) {
        return Err(format!("key time {k} is not finite"));
    }
    if let Some(k) = times.windows(2).position(|w| w[1] <= w[0]) {
        return Err(format!("key times do not increase ({} then {} at key {})", times[k], times[k + 1], k + 1));
    }
    if raw.iter().any(|v| !v.is_finite()) {
        return Err("a value is not finite".into());
    }
    let interpolation = sampler.interpolation();
    let cubic = interpolation == gltf::animation::Interpolation::CubicSpline;
    let step = interpolation == gltf::animation::Interpolation::Step;
    // A cubic spline stores (in-tangent, value, out-tangent) per key: the values are the middle ones.
    let per_key = if cubic { 3 } else { 1 };
    let property = channel.target().property();
    let n = match property {
        gltf::animation::Property::Rotation => 4,
        gltf::animation::Property::MorphTargetWeights => {
            let count = raw.len() / (times.len() * per_key);
            if count == 0 || raw.len() != count * times.len() * per_key {
                return Err(format!("{} weights for {} keys", raw.len(), times.len()));
            }
            count
        }
        _ => 3,
    };
    if raw.len() != n * times.len() * per_key {
        return Err(format!("{} values for {} keys of {n}", raw.len(), times.len()));
    }
    // The values in groups of four (a weights channel of many targets as several groups).
    let groups = n.div_ceil(4);
    let track = |g: usize| {
        let elements: Vec<[f32; 4]> =
            raw.chunks_exact(n).map(|c| std::array::from_fn(|k| c.get(4 * g + k).copied().filter(|_| 4 * g + k < n).unwrap_or(0.0))).collect();
        let tangents: Vec<([f32; 4], [f32; 4])> = if cubic { elements.chunks_exact(3).map(|c| (c[0], c[2])).collect() } else { Vec::new() };
        let values: Vec<[f32; 4]> = if cubic { elements.chunks_exact(3).map(|c| c[1]).collect() } else { elements };
        Track { times: times.clone(), values, step, tangents, quaternion: n == 4 && property == gltf::animation::Property::Rotation }
    };
    Ok(match property {
        gltf::animation::Property::MorphTargetWeights => Channel::Weights((0..groups).map(track).collect(), n),
        _ => Channel::Transform(track(0)),
    })
}

/// What an animation sets at one time: per node (by index) the local transform of each node it moves,
/// and the morph weights of each node whose weights it animates.
#[derive(Default)]
pub struct Pose {
    pub local: Vec<Option<Mat4>>,
    pub weights: BTreeMap<usize, Vec<f32>>,
}

/// The scene at `t` seconds of `tracks` (channels that start later at their first value, those that end
/// sooner at their last); `rest`: every node's translation, rotation and scale in the file.
pub fn pose_at(tracks: &Tracks, rest: &[(Vec3, Quat, Vec3)], t: f32) -> Pose {
    let mut pose = Pose { local: vec![None; rest.len()], ..Default::default() };
    for &n in tracks.nodes.keys() {
        let Some(r) = rest.get(n) else { continue };
        pose.local[n] = tracks.local_at(n, *r, t);
        if let Some(w) = tracks.weights_at(n, t) {
            pose.weights.insert(n, w);
        }
    }
    pose
}

/// Every camera node's animated path, named by the camera (or "camera N"), in the document's node order.
pub fn camera_paths(doc: &gltf::Document, Tracks { nodes: tracks, .. }: &Tracks) -> Vec<(String, CameraPath)> {
    if tracks.is_empty() {
        return Vec::new();
    }
    let mut parent = vec![None; doc.nodes().count()];
    for node in doc.nodes() {
        for child in node.children() {
            parent[child.index()] = Some(node.index());
        }
    }
    let nodes: Vec<gltf::Node> = doc.nodes().collect();
    let mut out = Vec::new();
    for node in doc.nodes() {
        let Some(cam) = node.camera() else { continue };
        // The chain from the root to the camera node.
        let mut chain = vec![node.index()];
        while let Some(p) = parent[*chain.last().unwrap_or(&0)] {
            if chain.len() > 64 || chain.contains(&p) {
                break;
            }
            chain.push(p);
        }
        chain.reverse();
        let mut times: Vec<f32> = chain
            .iter()
            .filter_map(|n| tracks.get(n))
            .flat_map(|t| t.translation.iter().chain(t.rotation.iter()).chain(t.scale.iter()))
            .flat_map(|t| t.times.iter().copied())
            .collect();
        times.sort_by(f32::total_cmp);
        times.dedup_by(|a, b| (*a - *b).abs() < 1e-6);
        if times.len() < 2 {
            continue;
        }
        // Between sparse keys a path moves eye and target in straight lines, which a turn does not:
        // sample the animation at the frame rate too, so every frame's camera is the file's.
        let (first, last) = (times[0], times[times.len() - 1]);
        let steps = (((last - first) * DEFAULT_FPS as f32).ceil() as usize).min(MAX_KEYS);
        times.extend((1..steps).map(|k| first + (last - first) * k as f32 / steps as f32));
        times.sort_by(f32::total_cmp);
        times.dedup_by(|a, b| (*a - *b).abs() < 1e-6);
        if times.len() > MAX_KEYS {
            let stride = times.len().div_ceil(MAX_KEYS);
            let last = times[times.len() - 1];
            times = times.iter().copied().step_by(stride).collect();
            if times.last() != Some(&last) {
                times.push(last);
            }
        }
        let world_at = |t: f32| {
            chain.iter().fold(Mat4::IDENTITY, |m, n| {
                let (tr, r, s) = nodes[*n].transform().decomposed();
                let (mut tr, mut r, mut s) = (Vec3::from(tr), Quat::from_array(r), Vec3::from(s));
                if let Some(k) = tracks.get(n) {
                    if let Some(st) = &k.scale {
                        let v = st.at(t);
                        s = Vec3::new(v[0], v[1], v[2]);
                    }
                    if let Some(tt) = &k.translation {
                        let v = tt.at(t);
                        tr = Vec3::new(v[0], v[1], v[2]);
                    }
                    if let Some(rt) = &k.rotation {
                        r = Quat::from_array(rt.at(t)).normalize();
                    }
                }
                m * Mat4::from_scale_rotation_translation(s, r, tr)
            })
        };
        let keys: Vec<Key> = times
            .iter()
            .filter_map(|t| {
                let world = world_at(*t);
                let eye = world.transform_point3(Vec3::ZERO);
                let forward = world.transform_vector3(Vec3::NEG_Z).normalize_or_zero();
                let up = world.transform_vector3(Vec3::Y).normalize_or_zero();
                let base = Camera { up: up.to_array(), ..Camera::look_at(eye.to_array(), (eye + forward).to_array(), Camera::DEFAULT_FOV_Y_DEG) };
                let camera = match cam.projection() {
                    gltf::camera::Projection::Perspective(p) => {
                        Camera { fov_y_deg: p.yfov().to_degrees().clamp(1.0, 170.0), near: Some(p.znear()), far: p.zfar(), ..base }
                    }
                    gltf::camera::Projection::Orthographic(o) => base.orthographic(2.0 * o.ymag().abs()),
                };
                camera.validate().is_ok().then_some(Key { t: f64::from(*t), camera })
            })
            .collect();
        let path = CameraPath { fps: DEFAULT_FPS, interpolation: Interpolation::Linear, animation: None, keys };
        if path.validate().is_ok() {
            let name = cam.name().map(str::to_string).unwrap_or_else(|| format!("camera {}", cam.index()));
            out.push((name, path));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_linear_rotation_turns_at_a_constant_angular_speed() {
        // Two keys 120 degrees apart about y: a quarter of the way the node has turned 30 degrees (a
        // normalised lerp of the quaternions gives 27.8), and the nearer of q and -q is taken.
        let turn = |deg: f32| Quat::from_rotation_y(deg.to_radians()).to_array();
        let far = turn(120.0).map(|c| -c);
        for end in [turn(120.0), far] {
            let track = Track { times: vec![0.0, 1.0], values: vec![turn(0.0), end], step: false, tangents: Vec::new(), quaternion: true };
            for (s, deg) in [(0.25f32, 30.0f32), (0.5, 60.0), (0.75, 90.0)] {
                let q = Quat::from_array(track.at(s));
                let angle = q.angle_between(Quat::IDENTITY).to_degrees();
                assert!((angle - deg).abs() < 1e-2, "at {s}: {angle} degrees, not {deg}");
                assert!((q * Vec3::Z).x > 0.0, "at {s}: turned the long way");
            }
        }
    }

    #[test]
    fn a_cubic_spline_track_follows_its_tangents() {
        // Keys at 0 and 2 s with x = 0 and 1; leaving at 3 units a second and arriving at 0. The Hermite at
        // a quarter (s = 0.25, dt = 2): h00 0 + h10 2·3 + h01 1 + h11 0 = 0.140625·6 + 0.15625 = 1.0; at the
        // middle 0.5 + 0.125·6 = 1.25; the keys themselves where they are.
        let key = |x: f32| [x, 0.0, 0.0, 0.0];
        let track = Track {
            times: vec![0.0, 2.0],
            values: vec![key(0.0), key(1.0)],
            step: false,
            tangents: vec![(key(0.0), key(3.0)), (key(0.0), key(0.0))],
            quaternion: false,
        };
        for (t, x) in [(0.0, 0.0f32), (0.5, 1.0), (1.0, 1.25), (2.0, 1.0)] {
            assert!((track.at(t)[0] - x).abs() < 1e-5, "at {t} s: {} not {x}", track.at(t)[0]);
        }
    }
}
