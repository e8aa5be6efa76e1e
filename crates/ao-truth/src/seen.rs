//! A view's depth buffer, which restricts `integrate_seen` to the surfaces a depth buffer holds.

/// A view's depth buffer, for `integrate_seen`: linear depth per pixel (row-major, `width` × `height`, the
/// guard band included; non-finite or non-positive where there is no geometry) and the projection of a
/// world point to (pixel x, pixel y, linear depth) in that buffer's coordinates (pixel centres at .5).
pub struct DepthView<'a> {
    pub width: u32,
    pub height: u32,
    pub depth: &'a [f32],
    pub project: &'a (dyn Fn([f32; 3]) -> Option<[f32; 3]> + Sync),
    /// A hit at linear depth z counts as seen when z ≤ (1 + tolerance) × the largest depth of the 3 × 3
    /// pixels around it (the neighbourhood covers the depth's slope across a pixel).
    pub tolerance: f32,
}

impl DepthView<'_> {
    /// The relative depth tolerance `integrate_seen` is documented with.
    pub const TOLERANCE: f32 = 2e-3;

    /// Whether the world point `p` is in the depth buffer: on screen (guard band included) and not behind
    /// what the buffer holds there.
    pub fn sees(&self, p: [f32; 3]) -> bool {
        let Some([x, y, z]) = (self.project)(p) else { return false };
        if !(x.is_finite() && y.is_finite() && z.is_finite()) || x < 0.0 || y < 0.0 || x >= self.width as f32 || y >= self.height as f32 {
            return false;
        }
        let (cx, cy) = (x as i64, y as i64);
        let mut deepest = f32::NEG_INFINITY;
        for dy in -1..=1 {
            for dx in -1..=1 {
                let (px, py) = (cx + dx, cy + dy);
                if px < 0 || py < 0 || px >= i64::from(self.width) || py >= i64::from(self.height) {
                    continue;
                }
                let d = self.depth[(py * i64::from(self.width) + px) as usize];
                if d > 0.0 && d < 3.0e38 {
                    deepest = deepest.max(d);
                }
            }
        }
        z <= deepest * (1.0 + self.tolerance)
    }
}
