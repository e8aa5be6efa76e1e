//! A G-buffer's projection in pixels, and what counts as geometry in its depth.

/// Whether a linear depth marks a pixel with geometry: positive and finite (the shaders' `is_geometry`:
/// NaN, zero, negative and infinite depths are sky).
pub fn is_geometry(depth: f32) -> bool {
    depth > 0.0 && depth < 3.0e38
}

/// A projection in pixels, for the full (guard-banded) G-buffer. Perspective (a pinhole): a view-space
/// point (x, y, z) with z < 0 lands at pixel `(center_px.x + focal_px.x · x / -z, center_px.y - focal_px.y ·
/// y / -z)`. Orthographic (parallel rays along -z): at `(center_px.x + focal_px.x · x, center_px.y -
/// focal_px.y · y)` whatever z. Pixel rows grow downwards.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Projection {
    /// Perspective: pixels per scene unit at depth 1 (the slides' "projection scale"); orthographic: pixels
    /// per scene unit at every depth.
    pub focal_px: [f32; 2],
    /// Principal point in pixels.
    pub center_px: [f32; 2],
    /// Parallel camera rays.
    #[serde(default)]
    pub orthographic: bool,
}

impl Projection {
    /// A symmetric perspective with square pixels for an image of `width` x `height` and vertical field of
    /// view `fov_y_rad`.
    pub fn symmetric(width: u32, height: u32, fov_y_rad: f32) -> Self {
        let focal = 0.5 * height as f32 / (0.5 * fov_y_rad).tan();
        Self { focal_px: [focal, focal], center_px: [0.5 * width as f32, 0.5 * height as f32], orthographic: false }
    }

    /// An orthographic projection with square pixels for an image of `width` x `height` that shows
    /// `view_height` scene units from top to bottom.
    pub fn orthographic(width: u32, height: u32, view_height: f32) -> Self {
        let scale = height as f32 / view_height;
        Self { focal_px: [scale, scale], center_px: [0.5 * width as f32, 0.5 * height as f32], orthographic: true }
    }

    /// Where the view-space point `p` (z < 0) lands, in pixels: the mapping above.
    pub fn project(&self, p: [f64; 3]) -> [f64; 2] {
        let [fx, fy] = self.focal_px.map(f64::from);
        let [cx, cy] = self.center_px.map(f64::from);
        let w = if self.orthographic { 1.0 } else { -p[2] };
        [cx + fx * p[0] / w, cy - fy * p[1] / w]
    }

    /// The view-space point at linear depth `depth` on the ray through the pixel position `pixel` (a pixel's
    /// centre is its integer coordinates plus 0.5): the inverse of `project`. The shaders' `view_position`
    /// is the same in f32.
    pub fn unproject(&self, pixel: [f64; 2], depth: f64) -> [f64; 3] {
        let [fx, fy] = self.focal_px.map(f64::from);
        let [cx, cy] = self.center_px.map(f64::from);
        let w = if self.orthographic { 1.0 } else { depth };
        [(pixel[0] - cx) / fx * w, -(pixel[1] - cy) / fy * w, -depth]
    }

    /// Pixels per scene unit (vertically) at linear depth `depth`: `focal_px.y / depth` in perspective, the
    /// same everywhere in an orthographic view.
    pub fn pixels_per_unit(&self, depth: f32) -> f32 {
        if self.orthographic {
            self.focal_px[1]
        } else {
            self.focal_px[1] * (1.0 / depth)
        }
    }

    /// The projection of a G-buffer that adds `guard_px` on every side of a view with this projection.
    pub fn with_guard_band(&self, guard_px: u32) -> Self {
        let g = guard_px as f32;
        Self { focal_px: self.focal_px, center_px: [self.center_px[0] + g, self.center_px[1] + g], orthographic: self.orthographic }
    }
}
