//! Environment lighting: an equirectangular radiance map (a loaded `.hdr`, or a procedural sky) and its
//! diffuse irradiance as order-2 spherical harmonics (Ramamoorthi and Hanrahan 2001: nine coefficients,
//! convolved with the clamped cosine by Â = π, 2π/3, π/4).
//!
//! For the specular light the map is also prefiltered by GGX lobes of rising roughness
//! (`model::ibl`).
//!
//! Direction of texel (u, v): φ = (u − ½)·2π, θ = v·π, d = (sin θ sin φ, cos θ, −sin θ cos φ), so the map's
//! centre looks down −z and its top row is straight up; `shade.wgsl` uses the same mapping.

use std::path::Path;

use anyhow::{anyhow, Context, Result};
use glam::Vec3;

/// The widest map kept on the GPU; larger files are box-filtered down.
const MAX_WIDTH: u32 = 1024;

#[derive(Clone, Debug)]
pub struct Environment {
    pub name: String,
    pub width: u32,
    pub height: u32,
    /// Linear RGB radiance, row-major, top row = up.
    pub texels: Vec<[f32; 3]>,
    /// Irradiance coefficients: E(n) = Σ sh[i] · Y_i(n), RGB in xyz.
    pub sh: [[f32; 4]; 9],
    /// The map prefiltered by the GGX lobe (`model::ibl::prefilter`): level 0 the map itself, level k
    /// of L the roughness k / (L − 1), each half the size of the one before.
    pub prefiltered: Vec<crate::model::ibl::Level>,
}

/// Procedural sky colours, linear RGB.
pub const SKY_ZENITH: Vec3 = Vec3::new(0.50, 0.68, 1.00);
pub const SKY_HORIZON: Vec3 = Vec3::new(0.95, 0.95, 0.92);
pub const GROUND: Vec3 = Vec3::new(0.30, 0.27, 0.24);

fn direction(width: u32, height: u32, x: u32, y: u32) -> Vec3 {
    let u = (x as f32 + 0.5) / width as f32;
    let v = (y as f32 + 0.5) / height as f32;
    let phi = (u - 0.5) * std::f32::consts::TAU;
    let theta = v * std::f32::consts::PI;
    Vec3::new(theta.sin() * phi.sin(), theta.cos(), -theta.sin() * phi.cos())
}

fn sh_basis(d: Vec3) -> [f32; 9] {
    [
        0.282_095,
        0.488_603 * d.y,
        0.488_603 * d.z,
        0.488_603 * d.x,
        1.092_548 * d.x * d.y,
        1.092_548 * d.y * d.z,
        0.315_392 * (3.0 * d.z * d.z - 1.0),
        1.092_548 * d.x * d.z,
        0.546_274 * (d.x * d.x - d.y * d.y),
    ]
}

impl Environment {
    /// A gradient sky over a darker ground: the default when no map is given.
    pub fn procedural() -> Self {
        let (width, height) = (256, 128);
        let mut texels = Vec::with_capacity((width * height) as usize);
        for y in 0..height {
            for x in 0..width {
                let up = direction(width, height, x, y).y;
                let c = if up >= 0.0 { SKY_HORIZON.lerp(SKY_ZENITH, up.sqrt()) } else { SKY_HORIZON.lerp(GROUND, (-up).sqrt()) };
                texels.push(c.to_array());
            }
        }
        Self::from_texels("procedural sky".into(), width, height, texels)
    }

    /// The same radiance `radiance` from every direction (a white furnace at 1).
    pub fn uniform(radiance: [f32; 3]) -> Self {
        let (width, height) = (64, 32);
        Self::from_texels(format!("uniform {radiance:?}"), width, height, vec![radiance; (width * height) as usize])
    }

    /// A map made of `radiance(direction)` at `width` x `height` texels (test environments).
    pub fn from_fn(name: &str, width: u32, height: u32, radiance: impl Fn(Vec3) -> [f32; 3]) -> Self {
        let texels = (0..height).flat_map(|y| (0..width).map(move |x| (x, y))).map(|(x, y)| radiance(direction(width, height, x, y))).collect();
        Self::from_texels(name.into(), width, height, texels)
    }

    /// Loads an equirectangular Radiance `.hdr` (or any format `image` reads, taken as linear).
    pub fn load(path: &Path) -> Result<Self> {
        let image = image::open(path).with_context(|| format!("{}: cannot read environment map", path.display()))?.to_rgb32f();
        let (width, height) = image.dimensions();
        if width < 2 || height < 1 {
            return Err(anyhow!("{}: environment map of {width}x{height} is too small", path.display()));
        }
        let texels: Vec<[f32; 3]> = image.pixels().map(|p| p.0.map(|c| if c.is_finite() { c.max(0.0) } else { 0.0 })).collect();
        let mut level = crate::model::ibl::Level { width, height, texels };
        while level.width > MAX_WIDTH && level.height >= 2 {
            level = level.halved();
        }
        let crate::model::ibl::Level { width, height, texels } = level;
        let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        Ok(Self::from_texels(name, width, height, texels))
    }

    fn from_texels(name: String, width: u32, height: u32, texels: Vec<[f32; 3]>) -> Self {
        let mut coeffs = [[0.0f64; 3]; 9];
        let d_phi = std::f64::consts::TAU / f64::from(width);
        let d_theta = std::f64::consts::PI / f64::from(height);
        for y in 0..height {
            let theta = (f64::from(y) + 0.5) * d_theta;
            let solid_angle = d_phi * d_theta * theta.sin();
            for x in 0..width {
                let basis = sh_basis(direction(width, height, x, y));
                let radiance = texels[(y * width + x) as usize];
                for (i, b) in basis.iter().enumerate() {
                    for k in 0..3 {
                        coeffs[i][k] += f64::from(radiance[k]) * f64::from(*b) * solid_angle;
                    }
                }
            }
        }
        let band_scale = |i: usize| match i {
            0 => std::f64::consts::PI,
            1..=3 => std::f64::consts::TAU / 3.0,
            _ => std::f64::consts::PI / 4.0,
        };
        let mut sh = [[0.0f32; 4]; 9];
        for i in 0..9 {
            for k in 0..3 {
                sh[i][k] = (coeffs[i][k] * band_scale(i)) as f32;
            }
        }
        let prefiltered = crate::model::ibl::prefilter(&crate::model::ibl::Level { width, height, texels: texels.clone() });
        Self { name, width, height, texels, sh, prefiltered }
    }

    /// Diffuse irradiance for a unit normal, from the harmonics.
    pub fn irradiance(&self, n: Vec3) -> Vec3 {
        let basis = sh_basis(n);
        (0..9).fold(Vec3::ZERO, |acc, i| acc + Vec3::new(self.sh[i][0], self.sh[i][1], self.sh[i][2]) * basis[i])
    }

    /// Each prefiltered level as `Rgba16Float` texels for upload (level 0 is the map itself).
    pub fn rgba16_levels(&self) -> Vec<Vec<u16>> {
        self.prefiltered
            .iter()
            .map(|l| l.texels.iter().flat_map(|t| [t[0], t[1], t[2], 1.0].map(|c| half::f16::from_f32(c.min(65000.0)).to_bits())).collect())
            .collect()
    }
}

/// The directional light (never modulated by AO) and the exposure of the lit views.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Lighting {
    pub sun_enabled: bool,
    /// Direction towards the light, world space.
    pub sun_direction: [f32; 3],
    /// Linear RGB irradiance of the light at normal incidence.
    pub sun_color: [f32; 3],
    /// Multiplies the radiance before tone mapping.
    pub exposure: f32,
}

impl Default for Lighting {
    fn default() -> Self {
        Self { sun_enabled: false, sun_direction: [0.45, 0.8, 0.35], sun_color: [2.0, 1.9, 1.75], exposure: 1.0 }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_constant_environment_gives_pi_irradiance_everywhere() {
        let texels = vec![[1.0, 1.0, 1.0]; 128 * 64];
        let env = Environment::from_texels("white".into(), 128, 64, texels);
        for n in [Vec3::Y, Vec3::NEG_Y, Vec3::X, Vec3::new(0.3, -0.5, 0.8).normalize()] {
            let e = env.irradiance(n);
            assert!((e.x - std::f32::consts::PI).abs() < 0.01, "{n}: {e}");
        }
    }

    /// A map wider than `MAX_WIDTH` is halved until it fits, each texel the mean of the four it covers.
    #[test]
    fn a_wide_map_is_box_filtered_down_to_the_widest_kept() {
        let (w, h) = (2 * MAX_WIDTH, 8);
        let image = image::Rgb32FImage::from_fn(w, h, |x, y| image::Rgb([(x % 2) as f32, (y % 2) as f32 * 2.0, (x / 2) as f32]));
        let dir = std::env::temp_dir().join(format!("ao-env-wide-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("wide.exr");
        image.save(&path).unwrap();
        let env = Environment::load(&path).unwrap();
        std::fs::remove_dir_all(&dir).ok();
        assert_eq!((env.width, env.height), (MAX_WIDTH, h / 2));
        for (i, t) in env.texels.iter().enumerate() {
            let x = i as u32 % env.width;
            assert_eq!(*t, [0.5, 1.0, x as f32], "texel {i}");
        }
    }

    #[test]
    fn the_procedural_sky_lights_floors_more_than_ceilings() {
        let env = Environment::procedural();
        assert!(env.irradiance(Vec3::Y).length() > env.irradiance(Vec3::NEG_Y).length() * 1.5);
    }
}
