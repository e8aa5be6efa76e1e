//! Culling instances against the view frustum.

use crate::model::bounds::Bounds;

/// The six planes of a view frustum, for culling instances by their bounds (Gribb and Hartmann's plane
/// extraction from the clip matrix; depth is [0, 1], reversed, so near and far are w ± z rows alike).
pub(crate) struct Frustum {
    planes: [glam::Vec4; 6],
}

impl Frustum {
    pub(crate) fn from_clip(m: glam::Mat4) -> Self {
        let (r0, r1, r2, r3) = (m.row(0), m.row(1), m.row(2), m.row(3));
        Self { planes: [r3 + r0, r3 - r0, r3 + r1, r3 - r1, r2, r3 - r2] }
    }

    /// False only when the box is entirely outside one plane.
    pub(crate) fn may_see(&self, b: &Bounds) -> bool {
        if !b.is_valid() {
            return true;
        }
        self.planes.iter().all(|p| {
            let corner = glam::Vec3::new(
                if p.x >= 0.0 { b.max.x } else { b.min.x },
                if p.y >= 0.0 { b.max.y } else { b.min.y },
                if p.z >= 0.0 { b.max.z } else { b.min.z },
            );
            p.truncate().dot(corner) + p.w >= 0.0
        })
    }
}
