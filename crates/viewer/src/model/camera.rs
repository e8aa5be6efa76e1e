//! A look-at camera, read from TOML or framed from a scene's bounds, and the matrices and pixel projection
//! it gives for an image with a guard band.

use std::path::Path;

use anyhow::{bail, Context, Result};
use glam::{Mat4, Vec3};
use serde::{Deserialize, Serialize};

use crate::model::bounds::Bounds;

fn default_up() -> [f32; 3] {
    [0.0, 1.0, 0.0]
}
fn default_fov() -> f32 {
    Camera::DEFAULT_FOV_Y_DEG
}

/// The share of the image's half-width and half-height that frame-all leaves between the scene's bounding
/// box and the image's edge.
pub const FRAME_MARGIN: f32 = 0.06;
/// The direction frame all looks from by default (from the target towards the eye): from the front right,
/// above.
const FRAME_DIRECTION: Vec3 = Vec3::new(0.55, 0.5, 1.0);

/// How a camera projects the scene.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ProjectionKind {
    /// A pinhole: rays from the eye, `fov_y_deg` wide.
    #[default]
    Perspective,
    /// Parallel rays along the view direction, `ortho_height` scene units tall.
    Orthographic,
}

impl ProjectionKind {
    pub fn is_perspective(&self) -> bool {
        *self == ProjectionKind::Perspective
    }

    pub fn name(self) -> &'static str {
        match self {
            ProjectionKind::Perspective => "perspective",
            ProjectionKind::Orthographic => "orthographic",
        }
    }
}

/// A camera. In TOML: `eye`, `target`, optional `up` (default +y), `fov_y_deg` (default 50), optional `near`
/// and `far` (default: from the scene's bounds), optional `projection` ("perspective", the default, or
/// "orthographic") and, for orthographic, `ortho_height` (the view's height in scene units; default: the
/// height the perspective view shows at the target, 2 |target - eye| tan(fov_y / 2)).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Camera {
    pub eye: [f32; 3],
    pub target: [f32; 3],
    #[serde(default = "default_up")]
    pub up: [f32; 3],
    #[serde(default = "default_fov")]
    pub fov_y_deg: f32,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub near: Option<f32>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub far: Option<f32>,
    #[serde(default, skip_serializing_if = "ProjectionKind::is_perspective")]
    pub projection: ProjectionKind,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ortho_height: Option<f32>,
}

impl Camera {
    /// The field of view of a camera file that gives none, degrees.
    pub const DEFAULT_FOV_Y_DEG: f32 = 50.0;

    /// A perspective camera from `eye` to `target`, +y up, with the planes taken from the scene.
    pub fn look_at(eye: [f32; 3], target: [f32; 3], fov_y_deg: f32) -> Self {
        Self { eye, target, up: default_up(), fov_y_deg, near: None, far: None, projection: ProjectionKind::Perspective, ortho_height: None }
    }

    /// The same view, orthographic, `height` scene units tall.
    pub fn orthographic(self, height: f32) -> Self {
        Self { projection: ProjectionKind::Orthographic, ortho_height: Some(height), ..self }
    }

    pub fn is_orthographic(&self) -> bool {
        self.projection == ProjectionKind::Orthographic
    }

    /// The view's height in scene units at the target: `ortho_height` (or its default) for an orthographic
    /// camera, 2 |target - eye| tan(fov_y / 2) for a perspective one.
    pub fn view_height_at_target(&self) -> f32 {
        let perspective = 2.0 * (Vec3::from(self.target) - Vec3::from(self.eye)).length() * (0.5 * self.fov_y_deg.to_radians()).tan();
        match self.projection {
            ProjectionKind::Orthographic => self.ortho_height.unwrap_or(perspective),
            ProjectionKind::Perspective => perspective,
        }
    }

    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).with_context(|| format!("{}: cannot read camera file", path.display()))?;
        let camera: Camera = toml::from_str(&text).map_err(|e| anyhow::anyhow!("{}: {}", path.display(), e.message()))?;
        camera.validate().with_context(|| path.display().to_string())?;
        Ok(camera)
    }

    pub fn validate(&self) -> Result<()> {
        let (eye, target, up) = (Vec3::from(self.eye), Vec3::from(self.target), Vec3::from(self.up));
        if !(eye.is_finite() && target.is_finite() && up.is_finite()) {
            bail!("camera eye, target and up must be finite");
        }
        if (target - eye).length() <= 0.0 {
            bail!("camera eye and target are the same point");
        }
        if (target - eye).normalize().cross(up.normalize_or_zero()).length() < 1e-6 {
            bail!("camera up is parallel to the view direction");
        }
        if !(1.0..=170.0).contains(&self.fov_y_deg) {
            bail!("fov_y_deg = {} is out of range (allowed: 1 to 170)", self.fov_y_deg);
        }
        if let Some(n) = self.near {
            if !(n.is_finite() && n > 0.0) {
                bail!("near = {n} must be positive");
            }
        }
        if let (Some(n), Some(f)) = (self.near, self.far) {
            if !(f.is_finite() && f > n) {
                bail!("far = {f} must be greater than near = {n}");
            }
        }
        if let Some(h) = self.ortho_height {
            if !(h.is_finite() && h > 0.0) {
                bail!("ortho_height = {h} must be positive");
            }
        }
        if self.is_orthographic() && !(self.view_height_at_target().is_finite() && self.view_height_at_target() > 0.0) {
            bail!("an orthographic camera needs a positive ortho_height");
        }
        Ok(())
    }

    /// A view of the whole of `bounds` from the front, right and above, for an image `aspect` (width over
    /// height) wide, at the default field of view.
    pub fn frame(bounds: &Bounds, aspect: f32) -> Self {
        Self::frame_with(bounds, aspect, default_fov())
    }

    /// A view of the whole of `bounds` from the front, right and above at `fov_y_deg`: the camera is as
    /// close as it can be with all eight corners of the box inside the image, each side keeping
    /// `FRAME_MARGIN` of the half-width (or half-height) spare, whatever the aspect (portrait too).
    pub fn frame_with(bounds: &Bounds, aspect: f32, fov_y_deg: f32) -> Self {
        Self::frame_from(bounds, aspect, fov_y_deg, FRAME_DIRECTION)
    }

    /// `frame_with` looking along `-dir` (`dir`: from the target towards the eye); the default direction
    /// where `dir` is not a direction or points (nearly) straight up or down.
    pub fn frame_from(bounds: &Bounds, aspect: f32, fov_y_deg: f32, dir: Vec3) -> Self {
        let boxed = if bounds.is_valid() { *bounds } else { Bounds { min: Vec3::splat(-1.0), max: Vec3::splat(1.0) } };
        let center = boxed.center();
        // From the target towards the eye, and the camera's right and up (look_at_rh's).
        let dir = dir.try_normalize().filter(|d| d.dot(Vec3::from(default_up())).abs() < 0.999).unwrap_or(FRAME_DIRECTION.normalize());
        let right = Vec3::from(default_up()).cross(dir).normalize();
        let up = dir.cross(right);
        let tan_y = (0.5 * fov_y_deg.clamp(1.0, 170.0).to_radians()).tan() * (1.0 - FRAME_MARGIN);
        let tan_x = tan_y * if aspect.is_finite() { aspect.clamp(0.05, 20.0) } else { 1.0 };
        // A corner at offset o from the centre is inside the image when |o.right| <= tan_x (d - o.dir), and
        // the same for up: the distance d is the largest any corner needs.
        let mut distance = 0.0f32;
        for corner in boxed.corners() {
            let o = corner - center;
            distance = distance.max(o.dot(right).abs() / tan_x + o.dot(dir)).max(o.dot(up).abs() / tan_y + o.dot(dir));
        }
        let distance = distance.max(1e-6);
        Self::look_at((center + dir * distance).to_array(), center.to_array(), fov_y_deg)
    }

    /// Frame all for this camera's projection, seen from where this camera looks from (the orbit the user
    /// chose is kept; only the target and distance change): perspective as `frame_from` at its field of
    /// view; an orthographic camera from the same direction and distance, its height just fitting the box's
    /// corners with the same margin.
    pub fn framed_like(&self, bounds: &Bounds, aspect: f32) -> Self {
        let framed = Self::frame_from(bounds, aspect, self.fov_y_deg, Vec3::from(self.eye) - Vec3::from(self.target));
        if !self.is_orthographic() {
            return framed;
        }
        let boxed = if bounds.is_valid() { *bounds } else { Bounds { min: Vec3::splat(-1.0), max: Vec3::splat(1.0) } };
        let center = boxed.center();
        let dir = (Vec3::from(framed.eye) - center).normalize();
        let right = Vec3::from(default_up()).cross(dir).normalize();
        let up = dir.cross(right);
        let aspect = if aspect.is_finite() { aspect.clamp(0.05, 20.0) } else { 1.0 };
        let mut half = 0.0f32;
        for corner in boxed.corners() {
            let o = corner - center;
            half = half.max(o.dot(up).abs()).max(o.dot(right).abs() / aspect);
        }
        framed.orthographic((2.0 * half / (1.0 - FRAME_MARGIN)).max(1e-6))
    }

    /// Near and far planes: as given, or just enclosing `bounds`.
    pub fn near_far(&self, bounds: &Bounds) -> (f32, f32) {
        let eye = Vec3::from(self.eye);
        let (auto_near, auto_far) = if bounds.is_valid() {
            let radius = 0.5 * bounds.diagonal();
            let distance = (bounds.center() - eye).length();
            let far = (distance + radius) * 1.01;
            ((distance - radius).max(far * 1e-4), far)
        } else {
            (0.01, 1000.0)
        };
        let near = self.near.unwrap_or(auto_near);
        (near, self.far.unwrap_or(auto_far).max(near * 1.001))
    }

    /// The depth the depth view shows as white: the far plane, or the farthest corner of `bounds` along
    /// the view where that is nearer (a file's far plane far behind its scene left the view near black).
    pub fn depth_white(&self, bounds: &Bounds) -> f32 {
        let (near, far) = self.near_far(bounds);
        if !bounds.is_valid() {
            return far;
        }
        let view = self.view_from_world();
        let deepest = bounds.corners().iter().map(|c| -view.transform_point3(*c).z).fold(f32::NEG_INFINITY, f32::max);
        if deepest.is_finite() && deepest > near {
            deepest.min(far)
        } else {
            far
        }
    }

    pub fn view_from_world(&self) -> Mat4 {
        Mat4::look_at_rh(Vec3::from(self.eye), Vec3::from(self.target), Vec3::from(self.up))
    }

    /// Clip from view for an image of `width` x `height` plus `guard` pixels on every side, with reversed
    /// depth (1 at the near plane, 0 at the far plane).
    pub fn clip_from_view(&self, width: u32, height: u32, guard: u32, near: f32, far: f32) -> Mat4 {
        if self.is_orthographic() {
            let half_h = 0.5 * self.view_height_at_target() * (height + 2 * guard) as f32 / height as f32;
            let half_w = 0.5 * self.view_height_at_target() * (width + 2 * guard) as f32 / height as f32;
            // Depth is affine in z here, so swapping the planes maps the near one to 1 and the far one to 0.
            return Mat4::orthographic_rh(-half_w, half_w, -half_h, half_h, far, near);
        }
        let tan_half = (0.5 * self.fov_y_deg.to_radians()).tan();
        let half_h = near * tan_half * (height + 2 * guard) as f32 / height as f32;
        let half_w = near * tan_half * (width + 2 * guard) as f32 / height as f32;
        // Swapping the planes in perspective_rh maps the near plane to depth 1 and the far plane to 0.
        Mat4::perspective_rh(2.0 * (half_h / near).atan(), half_w / half_h, far, near)
    }

    /// The pixel projection of the guard-banded G-buffer.
    pub fn projection(&self, width: u32, height: u32, guard: u32) -> ao_core::Projection {
        let p = match self.projection {
            ProjectionKind::Perspective => ao_core::Projection::symmetric(width, height, self.fov_y_deg.to_radians()),
            ProjectionKind::Orthographic => ao_core::Projection::orthographic(width, height, self.view_height_at_target()),
        };
        p.with_guard_band(guard)
    }
}

/// Interactive camera: orbit around a target, pan, zoom, and fly (look around the eye and move).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrbitController {
    pub target: Vec3,
    /// Radians around +y; 0 looks down -z.
    pub yaw: f32,
    /// Radians above the horizon the eye sits at, seen from the target.
    pub pitch: f32,
    pub distance: f32,
    pub fov_y_deg: f32,
    pub near: Option<f32>,
    pub far: Option<f32>,
    pub projection: ProjectionKind,
    /// The orthographic view's height in scene units (kept while in perspective, for the way back).
    pub ortho_height: f32,
    /// Scene size, for movement speeds.
    pub scale: f32,
}

impl OrbitController {
    pub fn from_camera(camera: &Camera, scale: f32) -> Self {
        let (eye, target) = (Vec3::from(camera.eye), Vec3::from(camera.target));
        let offset = eye - target;
        let distance = offset.length().max(1e-6);
        let dir = offset / distance;
        Self {
            target,
            yaw: dir.x.atan2(dir.z),
            pitch: dir.y.clamp(-1.0, 1.0).asin(),
            distance,
            fov_y_deg: camera.fov_y_deg,
            near: camera.near,
            far: camera.far,
            projection: camera.projection,
            ortho_height: camera.view_height_at_target(),
            scale: scale.max(1e-6),
        }
    }

    /// Perspective to orthographic and back (numpad 5). The view at the target keeps its height: going
    /// orthographic takes the height the perspective view shows there; going back moves the eye to where
    /// the perspective view shows the orthographic height.
    pub fn toggle_projection(&mut self) {
        let tan = (0.5 * self.fov_y_deg.to_radians()).tan();
        match self.projection {
            ProjectionKind::Perspective => {
                self.ortho_height = 2.0 * self.distance * tan;
                self.projection = ProjectionKind::Orthographic;
            }
            ProjectionKind::Orthographic => {
                self.distance = (self.ortho_height / (2.0 * tan)).clamp(self.scale * 1e-4, self.scale * 100.0);
                self.projection = ProjectionKind::Perspective;
            }
        }
    }

    /// Scene units per pixel at the target, for a viewport `viewport_height_px` tall.
    pub fn units_per_px_at_target(&self, viewport_height_px: f32) -> f32 {
        let height = match self.projection {
            ProjectionKind::Orthographic => self.ortho_height,
            ProjectionKind::Perspective => 2.0 * self.distance * (0.5 * self.fov_y_deg.to_radians()).tan(),
        };
        height / viewport_height_px.max(1.0)
    }

    fn offset_dir(&self) -> Vec3 {
        Vec3::new(self.pitch.cos() * self.yaw.sin(), self.pitch.sin(), self.pitch.cos() * self.yaw.cos())
    }

    pub fn eye(&self) -> Vec3 {
        self.target + self.offset_dir() * self.distance
    }

    pub fn camera(&self) -> Camera {
        Camera {
            near: self.near,
            far: self.far,
            projection: self.projection,
            ortho_height: (self.projection == ProjectionKind::Orthographic).then_some(self.ortho_height),
            ..Camera::look_at(self.eye().to_array(), self.target.to_array(), self.fov_y_deg)
        }
    }

    const LIMIT: f32 = 1.55;

    /// Radians an orbit turns per pixel of drag: a quarter turn takes about 300 px, so a hand can place
    /// the view within a degree (at 0.008 a quarter turn took 200 px, and read as too fast).
    pub const ORBIT_PER_PX: f32 = 0.005;

    /// Turns around the target by a drag of (dx, dy) pixels.
    pub fn orbit(&mut self, dx: f32, dy: f32) {
        self.yaw -= dx * Self::ORBIT_PER_PX;
        self.pitch = (self.pitch + dy * Self::ORBIT_PER_PX).clamp(-Self::LIMIT, Self::LIMIT);
    }

    /// Moves eye and target in the view plane, so the point under the cursor follows it.
    pub fn pan(&mut self, dx: f32, dy: f32, viewport_height_px: f32) {
        let world_per_px = self.units_per_px_at_target(viewport_height_px);
        let forward = -self.offset_dir();
        let right = forward.cross(Vec3::Y).normalize_or_zero();
        let up = right.cross(forward);
        self.target += (-right * dx + up * dy) * world_per_px;
    }

    /// Wheel zoom: each step changes the distance by 10%; in an orthographic view the view's height (moving
    /// the eye would change nothing but the clipping).
    pub fn zoom(&mut self, steps: f32) {
        let factor = 0.9f32.powf(steps);
        match self.projection {
            ProjectionKind::Perspective => self.distance = (self.distance * factor).clamp(self.scale * 1e-4, self.scale * 100.0),
            ProjectionKind::Orthographic => self.ortho_height = (self.ortho_height * factor).clamp(self.scale * 1e-4, self.scale * 100.0),
        }
    }

    /// Fly mode: turns the view direction around the eye.
    pub fn look(&mut self, dx: f32, dy: f32) {
        let eye = self.eye();
        self.yaw -= dx * 0.005;
        self.pitch = (self.pitch + dy * 0.005).clamp(-Self::LIMIT, Self::LIMIT);
        self.target = eye - self.offset_dir() * self.distance;
    }

    /// Fly mode: moves eye and target along the view (forward, right, up) for `seconds`.
    pub fn fly(&mut self, forward: f32, right: f32, up: f32, seconds: f32) {
        let f = -self.offset_dir();
        let r = f.cross(Vec3::Y).normalize_or_zero();
        let speed = 0.25 * self.scale;
        self.target += (f * forward + r * right + Vec3::Y * up) * speed * seconds;
    }
}
