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
    /// How u and v read past the texture's edges, as the material's sampler does.
    pub wrap: [Wrap; 2],
}

/// A texture sampler's wrap mode along one axis (glTF's REPEAT, CLAMP_TO_EDGE and MIRRORED_REPEAT).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Wrap {
    #[default]
    Repeat,
    Clamp,
    Mirror,
}

impl Wrap {
    /// Texel `i` of `n` under this mode.
    fn texel(self, i: i64, n: i64) -> i64 {
        match self {
            Wrap::Repeat => i.rem_euclid(n),
            Wrap::Clamp => i.clamp(0, n - 1),
            Wrap::Mirror => {
                let k = i.rem_euclid(2 * n);
                if k < n {
                    k
                } else {
                    2 * n - 1 - k
                }
            }
        }
    }
}

impl AlphaMask {
    /// A mask without a texture: the factor alone decides.
    pub fn constant(factor: f32, cutoff: f32) -> Self {
        Self { width: 1, height: 1, alpha: vec![255], factor, cutoff, wrap: [Wrap::Repeat; 2] }
    }

    /// Alpha at `uv` (bilinear between texel centres, past the edges as `wrap` says).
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
            let tx = self.wrap[0].texel(x0 as i64 + dx, w);
            let ty = self.wrap[1].texel(y0 as i64 + dy, h);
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
