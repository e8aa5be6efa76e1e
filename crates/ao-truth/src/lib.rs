//! Ray-traced references for the pixels of a view: the integral the Alchemy estimator approximates, with
//! exact visibility in 3-D instead of the depth buffer, and classic ambient occlusion. Both are computed for
//! exactly the G-buffer pixels the screen-space passes see (their world position and normal).
//!
//! Definitions (docs/accuracy.md has them with the derivation):
//! - `Obscurance`: O = (σ/π) ∫_Ω H(r − t) · max(0, t·(ω·n) − β·|z_C|) / (t² + ε) dω over the hemisphere
//!   around n, with t the distance to the first surface along ω, and A = max(0, 1 − O)^k. With uniform
//!   hemisphere directions the Monte Carlo form is (2σ/N) Σ max(0, v·n − β|z_C|)/(v·v + ε) with v = t·ω: the
//!   slides' estimator, with the samples taken along rays instead of from the depth buffer.
//! - `Ao`: A = (1/π) ∫_Ω V_r(ω) (ω·n) dω, binary visibility within r, estimated with cosine-weighted
//!   directions as the share of rays that travel r without a hit.
//!
//! Cut-out (alpha-masked) triangles are traced as the G-buffer draws them: a ray passes through wherever the
//! material's alpha (base-colour texture alpha, bilinear at full resolution with wrapping, times the factor)
//! is below its cut-off. Every triangle occludes from both sides, single-sided or not: a back face culled by
//! the rasteriser still blocks light.
//!
//! `integrate_seen` restricts the scene to what a depth buffer holds: a ray's hit counts only where that
//! point is visible from the camera (its depth within a tolerance of the depth buffer's at its pixel); rays
//! go on through hidden surfaces. The gap between it and `integrate` is the obscurance by geometry the
//! camera cannot see.
//!
//! `integrate_light` gathers light through lobes the caller draws (a BRDF's), blocked the same way within
//! the radius: the lit reference, with and without visibility from the same rays.
//!
//! Sampling is progressive and deterministic for a seed: pass p of pixel i uses a generator seeded by
//! (seed, i, p), whatever the thread layout. Rayon spreads pixels across cores. Embree (the system's
//! libembree3) answers the rays by default; obvhs (a compressed wide BVH, CWBVH, in Rust) is the other
//! choice (`Bvh`), about half as fast on these short rays (docs/performance.md).

mod integrate;
mod light;
mod mask;
mod seen;
mod tracer;

use std::time::Duration;

pub use integrate::{integrate, integrate_seen};
pub use light::{integrate_light, Light, Lobes};
pub use mask::{AlphaMask, CutOut, Wrap};
pub use seen::DepthView;
pub use tracer::{Bvh, Tracer};

/// Which reference to compute.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// The Alchemy obscurance integral with exact visibility.
    Obscurance,
    /// Classic ambient occlusion: cosine-weighted, binary visibility within r.
    Ao,
}

impl Kind {
    pub const ALL: [Kind; 2] = [Kind::Obscurance, Kind::Ao];

    /// The name the command line and JSON use: `obscurance` or `ao`.
    pub fn name(self) -> &'static str {
        match self {
            Kind::Obscurance => "obscurance",
            Kind::Ao => "ao",
        }
    }

    pub fn from_name(name: &str) -> Option<Kind> {
        Kind::ALL.into_iter().find(|k| k.name() == name)
    }

    /// How a person reads it.
    pub fn label(self) -> &'static str {
        match self {
            Kind::Obscurance => "Obscurance integral",
            Kind::Ao => "Classic AO",
        }
    }
}

/// The fewest rays per pixel a reference is traced with: the spread of a single ray's term says nothing of
/// the mean's standard error, which one ray would report as 0 (a noiseless reference).
pub const MIN_SPP: u32 = 2;

/// The parameters the references share with the estimator (same units and conventions as `AoParams`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TruthParams {
    pub kind: Kind,
    pub radius: f32,
    pub sigma: f32,
    pub contrast: f32,
    pub bias: f32,
    pub epsilon: f32,
    /// Rays per pixel to stop at; at least `MIN_SPP` are traced.
    pub spp: u32,
    /// Rays per pixel per pass (progress is reported after each pass); at least `MIN_SPP`, so that a time
    /// budget never stops a reference before it can tell its own noise.
    pub spp_per_pass: u32,
    /// Stop after the pass that exceeds this, if given.
    pub time_budget: Option<Duration>,
    pub seed: u64,
}

/// One pixel to integrate: its world-space position and unit normal, and its linear depth (for the bias).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    pub position: [f32; 3],
    pub normal: [f32; 3],
    pub depth: f32,
}

/// The result of integrating a view.
#[derive(Clone, Debug, PartialEq)]
pub struct Reference {
    /// A per pixel, row-major; 1 where there is no geometry.
    pub values: Vec<f64>,
    /// The standard error of each value (its Monte Carlo noise: the spread of the per-ray terms over the
    /// square root of their number, carried through A = max(0, 1 − O)^k); 0 where there is no geometry.
    pub std_error: Vec<f64>,
    /// Rays per pixel actually traced.
    pub spp: u32,
    pub rays: u64,
    /// Tracing time (after the BVH was built).
    pub seconds: f64,
    /// Time to build the BVH inside `integrate` (Embree's; obvhs's is built by `Tracer::new`).
    pub bvh_seconds: f64,
}

impl Reference {
    pub fn rays_per_second(&self) -> f64 {
        self.rays as f64 / self.seconds.max(1e-9)
    }

    /// The reference's own noise over the pixels `mask` selects (all when `None`): the root mean square of
    /// the per-pixel standard errors, which is the RMSE the reference would show against its own converged
    /// value. An error figure near it cannot be told from zero, and two that differ by less are one.
    pub fn noise_rmse(&self, mask: Option<&[bool]>) -> f64 {
        let (mut sum, mut n) = (0.0, 0usize);
        for (i, e) in self.std_error.iter().enumerate() {
            if mask.is_none_or(|m| m.get(i).copied().unwrap_or(false)) {
                sum += e * e;
                n += 1;
            }
        }
        (sum / n.max(1) as f64).sqrt()
    }
}
