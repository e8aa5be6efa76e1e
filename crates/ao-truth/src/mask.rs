//! Cut-out (alpha-masked) triangles: the material's alpha as the rays test it.

/// A material's alpha as the cut-out test reads it: alpha = `factor` × the texture's alpha (8 bits, linear,
/// row-major, sampled bilinearly with wrapping), cut where alpha < `cutoff`.
#[derive(Clone, Debug, PartialEq)]
pub struct AlphaMask {
    pub width: u32,
    pub height: u32,
    pub alpha: Vec<u8>,
    pub factor: f32,
    pub cutoff: f32,
}

impl AlphaMask {
    /// A mask without a texture: the factor alone decides.
    pub fn constant(factor: f32, cutoff: f32) -> Self {
        Self { width: 1, height: 1, alpha: vec![255], factor, cutoff }
    }

    /// Alpha at `uv` (bilinear between texel centres, wrapping like a repeat sampler).
    pub fn alpha_at(&self, uv: [f32; 2]) -> f32 {
        let (w, h) = (self.width.max(1) as i64, self.height.max(1) as i64);
        if self.alpha.len() < (w * h) as usize || !(uv[0].is_finite() && uv[1].is_finite()) {
            return self.factor;
        }
        let x = f64::from(uv[0]) * w as f64 - 0.5;
        let y = f64::from(uv[1]) * h as f64 - 0.5;
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = ((x - x0) as f32, (y - y0) as f32);
        let texel = |dx: i64, dy: i64| {
            let tx = (x0 as i64 + dx).rem_euclid(w);
            let ty = (y0 as i64 + dy).rem_euclid(h);
            f32::from(self.alpha[(ty * w + tx) as usize]) / 255.0
        };
        let top = texel(0, 0) * (1.0 - fx) + texel(1, 0) * fx;
        let bottom = texel(0, 1) * (1.0 - fx) + texel(1, 1) * fx;
        self.factor * (top * (1.0 - fy) + bottom * fy)
    }

    /// Whether the surface is there (not cut out) at `uv`.
    pub fn solid_at(&self, uv: [f32; 2]) -> bool {
        self.alpha_at(uv) >= self.cutoff
    }
}

/// A triangle of a cut-out material: its corners' texture coordinates and its mask (an index into the
/// masks given to `Tracer::with_cut_outs`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CutOut {
    pub uvs: [[f32; 2]; 3],
    pub mask: u32,
}
