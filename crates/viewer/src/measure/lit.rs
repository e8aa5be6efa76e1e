//! The lit reference (docs/lit-frame.md): per pixel the environment's light reflected by the pixel's
//! material, integrated with the scene's true visibility within the AO's radius (`ao_truth::
//! integrate_light`), diffuse through cosine-weighted rays and specular through GGX-sampled ones, no sun;
//! and what separates the screen-space lit frame from it:
//! - `shading`: the lit frame's own light without any AO (the environment-only view: spherical harmonics
//!   and the split sum) against the traced light without visibility, from the same rays;
//! - `model`: the traced classic AO applied as the shading applies an AO (diffuse x AO met with the baked
//!   occlusion, specular x specular occlusion) to the traced light without visibility, against the traced
//!   lit frame: what no scalar AO can fix, since it ignores where in the hemisphere the occluders are
//!   against where the light comes from;
//! - `total`: each method's lit frame against the traced one.

use anyhow::Result;
use ao_core::{AoParams, BakedAo, Method};
use ao_truth::{Lobes, Sample, Tracer};
use glam::{DVec3, Vec3};

use crate::gpu::render::{FrameTargets, GpuScene, Present, Renderer, View, ViewSpec};
use crate::model::camera::{Camera, ProjectionKind};
use crate::model::environment::Environment;
use crate::model::ibl;

/// What the reference knows of one pixel: its material, shading normal and the direction to the camera
/// (world space), and the share of the environment's light its diffuse lobe reflects.
#[derive(Clone, Copy, Debug)]
pub struct LitPixel {
    pub base_color: DVec3,
    pub metallic: f64,
    pub roughness: f64,
    pub f0_dielectric: f64,
    pub normal: DVec3,
    pub to_camera: DVec3,
    /// The baked occlusion (1 without a map).
    pub baked: f64,
    /// The emitted radiance, added unoccluded.
    pub emitted: DVec3,
}

impl LitPixel {
    fn f0(&self) -> DVec3 {
        DVec3::splat(self.f0_dielectric).lerp(self.base_color, self.metallic)
    }

    fn n_dot_v(&self) -> f64 {
        self.normal.dot(self.to_camera).clamp(1e-4, 1.0)
    }

    /// The diffuse lobe's weight per channel: the diffuse colour's share of what the specular lobe leaves,
    /// and the energy multiple scattering returns (Fdez-Agüera 2019), with the single-scattering albedo
    /// `F0 A + B` the specular rays gather (the table's (A, B); the shading's roughness-dependent Fresnel
    /// is its own approximation, measured by the split's `shading` term).
    fn diffuse_weight(&self) -> DVec3 {
        let [a, b] = ibl::brdf_at(self.n_dot_v(), self.roughness);
        let f0 = self.f0();
        let fss_ess = f0 * a + DVec3::splat(b);
        let e_ms = 1.0 - (a + b);
        let f_avg = f0 + (DVec3::ONE - f0) / 21.0;
        let fms_ems = e_ms * fss_ess * f_avg / (DVec3::ONE - f_avg * e_ms);
        fms_ems + self.base_color * (1.0 - self.metallic) * (DVec3::ONE - fss_ess - fms_ems)
    }
}

/// The two lobes of every pixel, and the environment they gather.
struct MaterialLobes<'a> {
    pixels: &'a [Option<LitPixel>],
    diffuse: Vec<DVec3>,
    environment: &'a ibl::Level,
}

impl Lobes for MaterialLobes<'_> {
    fn count(&self) -> usize {
        2
    }

    fn draw(&self, pixel: usize, lobe: usize, u1: f32, u2: f32) -> Option<([f32; 3], [f32; 3])> {
        let p = self.pixels[pixel].as_ref()?;
        let (t, b) = ibl::basis(p.normal);
        let (u1, u2) = (f64::from(u1), f64::from(u2));
        if lobe == 0 {
            // Cosine-weighted: f cos / pdf = the diffuse weight itself.
            let (sin_t, phi) = (u1.sqrt(), 2.0 * std::f64::consts::PI * u2);
            let d = t * (sin_t * phi.cos()) + b * (sin_t * phi.sin()) + p.normal * (1.0 - u1).max(0.0).sqrt();
            let w = self.diffuse[pixel];
            return Some((d.as_vec3().to_array(), w.as_vec3().to_array()));
        }
        // GGX: a half vector from D(h) cos θ_h, the light reflected about it; f cos / pdf = F V 4 (n·l)(v·h) / (n·h).
        let alpha = p.roughness.max(ibl::MIN_ROUGHNESS).powi(2);
        let hl = ibl::sample_ggx(u2, u1, alpha);
        let h = t * hl.x + b * hl.y + p.normal * hl.z;
        let v = p.to_camera;
        let l = 2.0 * v.dot(h) * h - v;
        let (n_dot_l, n_dot_h, v_dot_h) = (p.normal.dot(l), hl.z, v.dot(h));
        if n_dot_l <= 0.0 || v_dot_h <= 0.0 {
            return None;
        }
        let f = p.f0() + (DVec3::ONE - p.f0()) * (1.0 - v_dot_h).powi(5);
        let w = f * ibl::smith_visibility(p.n_dot_v(), n_dot_l, alpha) * 4.0 * n_dot_l * v_dot_h / n_dot_h;
        Some((l.as_vec3().to_array(), w.as_vec3().to_array()))
    }

    fn radiance(&self, dir: [f32; 3]) -> [f32; 3] {
        let (u, v) = ibl::coordinates_of(Vec3::from(dir).as_dvec3().normalize());
        self.environment.sample(u, v).as_vec3().to_array()
    }
}

/// Per pixel of a view, its AO sample and what the lit reference knows of it (`None` for both where it
/// traces nothing).
pub type LitPixels = (Vec<Option<Sample>>, Vec<Option<LitPixel>>);

/// The pixels of the last G-buffer rendered into `targets` as the lit reference reads them (`None`: no
/// geometry, an unlit material, or a see-through surface in front, which the reference does not trace),
/// beside their AO samples.
pub fn lit_pixels(renderer: &Renderer, targets: &FrameTargets, camera: &Camera, scene: &GpuScene) -> Result<LitPixels> {
    let (device, queue) = (&renderer.ctx.device, &renderer.ctx.queue);
    let view = super::truth::gbuffer_view(renderer, targets, camera)?;
    let albedo = ao_core::gpu::read_texture_rgba(device, queue, &targets.albedo)?;
    let material = ao_core::gpu::read_texture_u32(device, queue, &targets.material)?;
    let extras = scene.extras;
    let shading = if extras.normal_map { Some(ao_core::gpu::read_texture_rgba(device, queue, targets.shading_normal())?) } else { None };
    let emission = if extras.emission { Some(ao_core::gpu::read_texture_rgba(device, queue, targets.emission())?) } else { None };
    let layer = if scene.layer.is_some() { Some(ao_core::gpu::read_texture_rgba(device, queue, targets.layer())?) } else { None };
    let (w, g) = (targets.width, targets.guard_band_px);
    let full_w = w + 2 * g;
    let world_from_view = camera.view_from_world().inverse();
    let srgb = |c: f32| f64::from(if c <= 0.04045 { c / 12.92 } else { ((c + 0.055) / 1.055).powf(2.4) });
    let mut pixels = Vec::with_capacity(view.samples.len());
    for (k, sample) in view.samples.iter().enumerate() {
        let (x, y) = (k as u32 % w, k as u32 / w);
        let i = ((y + g) * full_w + x + g) as usize;
        let Some(s) = sample else {
            pixels.push(None);
            continue;
        };
        let a = albedo[i];
        let covered = layer.as_ref().is_some_and(|l| l[i][3] < 0.999);
        if a[3] < 0.5 || covered {
            pixels.push(None);
            continue;
        }
        let mapped = shading.as_ref().map(|t| Vec3::new(t[i][0], t[i][1], t[i][2])).filter(|n| n.length_squared() > 0.25);
        let normal = match mapped {
            Some(n) => world_from_view.transform_vector3(n).normalize().as_dvec3(),
            None => Vec3::from(s.normal).as_dvec3(),
        };
        let position = Vec3::from(s.position);
        let to_camera = match camera.projection {
            ProjectionKind::Orthographic => world_from_view.transform_vector3(Vec3::Z).normalize(),
            ProjectionKind::Perspective => (Vec3::from(camera.eye) - position).normalize(),
        }
        .as_dvec3();
        let m = unpack(material[i]);
        let e = emission.as_ref().map_or(DVec3::ZERO, |t| DVec3::new(f64::from(t[i][0]), f64::from(t[i][1]), f64::from(t[i][2])));
        pixels.push(Some(LitPixel {
            base_color: DVec3::new(srgb(a[0]), srgb(a[1]), srgb(a[2])),
            metallic: m[0],
            roughness: m[1],
            f0_dielectric: m[3] * m[3],
            normal,
            to_camera,
            baked: m[2],
            emitted: e,
        }));
    }
    let samples = view.samples.iter().zip(&pixels).map(|(s, p)| s.filter(|_| p.is_some())).collect();
    Ok((samples, pixels))
}

/// `unpack4x8unorm`.
fn unpack(v: u32) -> [f64; 4] {
    [0, 1, 2, 3].map(|k| f64::from((v >> (8 * k)) & 0xff) / 255.0)
}

/// The lit reference of a view and the light without visibility from the same rays, RGB per pixel (0
/// where the reference has no pixel), with the emission added to both.
#[derive(Clone)]
pub struct LitReference {
    pub traced: Vec<DVec3>,
    pub open_diffuse: Vec<DVec3>,
    pub open_specular: Vec<DVec3>,
    pub emitted: Vec<DVec3>,
    pub mask: Vec<bool>,
    pub std_error: Vec<f64>,
    pub spp: u32,
    pub rays: u64,
    pub seconds: f64,
}

/// Traces the lit reference of `pixels` under `environment` with visibility within `radius`, `spp` rays a
/// lobe.
pub fn trace_lit(
    tracer: &Tracer,
    samples: &[Option<Sample>],
    pixels: &[Option<LitPixel>],
    environment: &Environment,
    radius: f32,
    spp: u32,
    seed: u64,
) -> LitReference {
    let diffuse = pixels.iter().map(|p| p.map_or(DVec3::ZERO, |p| p.diffuse_weight())).collect();
    let lobes = MaterialLobes { pixels, diffuse, environment: &environment.prefiltered[0] };
    let light = ao_truth::integrate_light(tracer, samples, &lobes, radius, spp, seed);
    let rgb = |c: &[f64; 3]| DVec3::from_array(*c);
    let emitted: Vec<DVec3> = pixels.iter().map(|p| p.map_or(DVec3::ZERO, |p| p.emitted)).collect();
    LitReference {
        traced: light.seen.iter().zip(&emitted).map(|(s, e)| rgb(&s[0]) + rgb(&s[1]) + *e).collect(),
        open_diffuse: light.open.iter().map(|o| rgb(&o[0])).collect(),
        open_specular: light.open.iter().map(|o| rgb(&o[1])).collect(),
        emitted,
        mask: pixels.iter().map(Option::is_some).collect(),
        std_error: light.std_error,
        spp: light.spp,
        rays: light.rays,
        seconds: light.seconds,
    }
}

/// The shading's rule for the ambient light's visibility (shaders/lighting.wgsl) with the AO `ao`:
/// the diffuse and the specular factors.
pub fn applied(params: &AoParams, p: &LitPixel, ao: f64) -> (DVec3, f64) {
    let ao = match params.baked_ao {
        BakedAo::Off => ao,
        BakedAo::Multiply => ao * p.baked,
        BakedAo::Min => ao.min(p.baked),
    };
    let diffuse = if params.multibounce {
        let albedo = p.base_color * (1.0 - p.metallic);
        let (a, b, c) = (2.0404 * albedo - 0.3324, -4.7951 * albedo + 0.6417, 2.7552 * albedo + 0.6903);
        DVec3::splat(ao).max(((ao * a + b) * ao + c) * ao)
    } else {
        DVec3::splat(ao)
    };
    let specular =
        if params.specular_occlusion { ((p.n_dot_v() + ao).powf((-16.0 * p.roughness * p.roughness - 1.0).exp2()) - 1.0 + ao).clamp(0.0, 1.0) } else { 1.0 };
    (diffuse, specular)
}

/// RMSE over the channels and the masked pixels, and that RMSE over the mean of `reference`.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct LitError {
    pub rmse: f64,
    pub relative: f64,
    pub mean_signed: f64,
}

pub fn lit_error(reference: &[DVec3], image: &[DVec3], mask: &[bool]) -> LitError {
    let (mut sq, mut signed, mut mean, mut n) = (0.0, 0.0, 0.0, 0usize);
    for i in (0..mask.len()).filter(|&i| mask[i]) {
        let d = image[i] - reference[i];
        sq += d.length_squared() / 3.0;
        signed += (d.x + d.y + d.z) / 3.0;
        mean += (reference[i].x + reference[i].y + reference[i].z) / 3.0;
        n += 1;
    }
    let n = n.max(1) as f64;
    let rmse = (sq / n).sqrt();
    LitError { rmse, relative: rmse / (mean / n).max(1e-12), mean_signed: signed / n }
}

/// A view to measure: the scene on the GPU, the camera, and the targets its frames are rendered into.
#[derive(Clone, Copy)]
pub struct Shot<'a> {
    pub scene: &'a GpuScene,
    pub camera: &'a Camera,
    pub targets: &'a FrameTargets,
}

/// The linear RGB image of `view` for `params`, rendered into the shot's targets (sun off: the reference
/// has none).
pub fn render_rgb(renderer: &mut Renderer, shot: Shot, params: &AoParams, view: View) -> Result<Vec<DVec3>> {
    let (scene, camera, targets) = (shot.scene, shot.camera, shot.targets);
    let sun = renderer.lighting.sun_enabled;
    renderer.lighting.sun_enabled = false;
    let result = renderer.render(scene, camera, params, &ViewSpec::single(view), targets, Present::Linear);
    renderer.lighting.sun_enabled = sun;
    result?;
    let image = crate::gpu::readback::read_linear(renderer, targets, view)?;
    Ok(image.data.chunks_exact(image.channels).map(|c| DVec3::new(f64::from(c[0]), f64::from(c[1 % c.len()]), f64::from(c[2 % c.len()]))).collect())
}

/// The error split of the lit frame against the lit reference, per method.
#[derive(Clone, Debug, serde::Serialize)]
pub struct LitSplit {
    /// The environment-only view against the traced light without visibility.
    pub shading: LitError,
    /// The traced classic AO applied by the shading's rule against the traced lit frame.
    pub model: LitError,
    /// Each method's lit frame against the traced one.
    pub methods: Vec<(String, LitError)>,
    /// The lit reference's own noise (root mean square of its per-pixel standard errors).
    pub noise: f64,
}

/// Measures the split for `params` and each method of `which`: `traced_ao` is the classic AO reference
/// (`ao_truth::Kind::Ao` within the radius) of the same pixels.
pub fn measure(
    renderer: &mut Renderer,
    shot: Shot,
    params: &AoParams,
    (pixels, reference): (&[Option<LitPixel>], &LitReference),
    traced_ao: &[f64],
    which: &[Method],
) -> Result<LitSplit> {
    let env = render_rgb(renderer, shot, params, View::Env)?;
    let open: Vec<DVec3> = (0..pixels.len()).map(|i| reference.open_diffuse[i] + reference.open_specular[i] + reference.emitted[i]).collect();
    let model: Vec<DVec3> = (0..pixels.len())
        .map(|i| match &pixels[i] {
            Some(p) => {
                let (d, s) = applied(params, p, traced_ao[i]);
                reference.open_diffuse[i] * d + reference.open_specular[i] * s + reference.emitted[i]
            }
            None => DVec3::ZERO,
        })
        .collect();
    let mut methods = Vec::new();
    for &method in which {
        let lit = render_rgb(renderer, shot, &AoParams { method, ..*params }, View::Lit)?;
        methods.push((method.as_str().to_string(), lit_error(&reference.traced, &lit, &reference.mask)));
    }
    let noise = {
        let (sum, n) = reference.std_error.iter().zip(&reference.mask).filter(|(_, m)| **m).fold((0.0, 0usize), |(s, n), (e, _)| (s + e * e, n + 1));
        (sum / n.max(1) as f64).sqrt()
    };
    Ok(LitSplit { shading: lit_error(&open, &env, &reference.mask), model: lit_error(&reference.traced, &model, &reference.mask), methods, noise })
}
