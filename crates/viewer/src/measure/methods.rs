//! The talk's comparison of methods, reproduced on scenes the tool generates (`model::builtin`):
//! - contact shadows: the AO on the floor against the distance from each object's contact (a box, a sphere
//!   and a thin slab, resting and hovering), for every method and the ray-traced references, and each
//!   method's error in the contact region;
//! - viewing angle: fixed floor points (a crease, a corner, a contact, open floor) seen from camera poses
//!   orbiting from grazing to overhead; the reference at a point does not depend on the view, so any spread of
//!   a method's value across the poses is view dependence.
//!
//! Every method runs with the same radius and contrast. "Converged" is each method with 512 depth reads
//! (HBAO 16 directions of 32 steps, GTAO 8 slices of 32 steps a side), unfiltered: what the method estimates,
//! without its sampling noise; the viewing-angle case also renders half that and reports how far the values
//! moved.
//! "Default" is each method's default budget (12 reads) with the default reconstruction filter: what an artist
//! ships.

use anyhow::Result;
use ao_core::{AoParams, Method};
use ao_truth::{Kind, Sample};

use crate::gpu::render::{FrameTargets, GpuScene, Present, Renderer, View, ViewSpec};
use crate::measure::sweep::{median_ao_ms, Frames, Shot};
use crate::measure::truth as t;
use crate::model::builtin::{self, ContactObject};
use crate::model::camera::Camera;

/// What both cases share.
#[derive(Clone, Copy, Debug)]
pub struct CaseSettings {
    /// Render size of each view.
    pub size: (u32, u32),
    /// Rays per pixel of the references in the contact case (the viewing-angle points take 64 times more).
    pub spp: u32,
    /// The AO radius every method uses, metres.
    pub radius: f32,
}

impl Default for CaseSettings {
    fn default() -> Self {
        Self { size: (640, 360), spp: 256, radius: 0.5 }
    }
}

/// Depth reads of a converged run: 16 directions of 32 steps for the horizon methods (HBAO 16 directions,
/// GTAO 8 slices), as many disk or line samples for the others.
pub const CONVERGED_READS: u32 = 512;

/// Width of the contact profiles' distance bins, metres.
pub const PROFILE_BIN: f32 = 0.05;

/// `method` with `reads` depth reads (a marching method's split into `CONVERGED_DIRECTIONS` directions:
/// HBAO 16 directions, GTAO 8 slices) and no filter, at radius `radius` (the scene-scaled defaults
/// otherwise).
pub fn params_with_reads(method: Method, radius: f32, reads: u32) -> AoParams {
    let p = AoParams { method, samples: reads, filter_width: 1, ..AoParams::scaled_to(radius) };
    match method.spec().reads {
        ao_core::method::Reads::Marches { per_unit, .. } => p.with_split(ao_core::method::CONVERGED_DIRECTIONS / per_unit),
        _ => p,
    }
}

/// `method` converged: `CONVERGED_READS` depth reads and no filter, at radius `radius`.
pub fn converged_params(method: Method, radius: f32) -> AoParams {
    params_with_reads(method, radius, CONVERGED_READS)
}

/// `method` at its defaults (12 reads, the default filter), at radius `radius`.
pub fn default_params(method: Method, radius: f32) -> AoParams {
    AoParams { method, ..AoParams::scaled_to(radius) }
}

/// Renders `params`' AO (filtered where the filter runs) for `camera` and returns it, one value per pixel.
fn ao_image(renderer: &mut Renderer, scene: &GpuScene, camera: &Camera, params: &AoParams, targets: &FrameTargets) -> Result<Vec<f32>> {
    renderer.render(scene, camera, params, &ViewSpec::single(View::Ao), targets, Present::None)?;
    t::read_ao(renderer, targets, params, true)
}

/// One floor pixel of the contact case's profiles: which object it belongs to and how far it is from that
/// object's contact (from the footprint's edge; from the contact point for the sphere), metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProfilePixel {
    pub object: usize,
    pub distance: f32,
    pub pixel: usize,
}

/// Floor pixels in front of each object (towards the camera, +z), within `reach` of its contact.
pub fn profile_pixels(samples: &[Option<Sample>], objects: &[ContactObject], reach: f32) -> Vec<ProfilePixel> {
    let mut out = Vec::new();
    for (pixel, s) in samples.iter().enumerate() {
        let Some(s) = s else { continue };
        let [x, y, z] = s.position;
        if s.normal[1] < 0.99 || y.abs() > 1e-3 {
            continue;
        }
        for (object, o) in objects.iter().enumerate() {
            let (dx, dz) = (x - o.centre[0], z - o.centre[1]);
            let distance = if o.half_extent > 0.0 {
                // A strip in front of the face, narrower than the face so its ends' corners stay out.
                if dx.abs() > 0.8 * o.half_extent || dz < o.half_extent {
                    continue;
                }
                dz - o.half_extent
            } else {
                // A wedge of ±45° in front of the contact point.
                if dz <= 0.0 || dx.abs() > dz {
                    continue;
                }
                dx.hypot(dz)
            };
            if distance < reach {
                out.push(ProfilePixel { object, distance, pixel });
            }
        }
    }
    out
}

/// The contact case measured.
pub struct ContactCase {
    pub settings: CaseSettings,
    pub objects: Vec<ContactObject>,
    pub camera: Camera,
    pub pixels: Vec<ProfilePixel>,
    /// Per pixel of the view: the obscurance-integral and the classic-AO references (1 off geometry).
    pub references: [Vec<f64>; 2],
    pub reference_noise: [f64; 2],
    pub mask: Vec<bool>,
    /// The rows the objects take in the view (first, last), with a margin: what `contact-strips.png` crops.
    pub band: (u32, u32),
    /// Per method: the converged and the default AO of every pixel, and the default settings' AO time, ms.
    pub runs: Vec<MethodRun>,
}

/// One method's images in a case.
pub struct MethodRun {
    pub method: Method,
    pub converged: Vec<f32>,
    pub default: Vec<f32>,
    pub ms: f64,
}

/// The camera of the contact case: from the front, 30 degrees above the floor, the row of objects across
/// the view.
pub fn contact_camera() -> Camera {
    Camera::look_at([0.0, 3.0, 5.2], [0.0, 0.0, 0.4], 50.0)
}

/// Renders the contact scene with every method in `methods` and traces both references.
pub fn contact_case(renderer: &mut Renderer, settings: CaseSettings, methods: &[Method], progress: bool) -> Result<ContactCase> {
    let scene = builtin::contact_scene();
    let gpu_scene = GpuScene::new(renderer, &scene);
    let camera = contact_camera();
    let (w, h) = settings.size;
    let base = AoParams::scaled_to(settings.radius);
    let targets = FrameTargets::new(&renderer.ctx.device, w, h, base.guard_band_px);
    renderer.render(&gpu_scene, &camera, &base, &ViewSpec::single(View::Depth), &targets, Present::None)?;
    let samples = t::gbuffer_samples(renderer, &targets, &camera)?;
    let mask: Vec<bool> = samples.iter().map(Option::is_some).collect();
    let objects = builtin::contact_objects();
    let pixels = profile_pixels(&samples, &objects, 2.0 * settings.radius);
    let above_floor = |row: u32| (0..w).any(|x| samples[(row * w + x) as usize].is_some_and(|s| s.position[1] > 1e-3));
    let (first, last) = ((0..h).find(|r| above_floor(*r)).unwrap_or(0), (0..h).rev().find(|r| above_floor(*r)).unwrap_or(h - 1));
    let margin = h / 12;
    let band = (first.saturating_sub(margin), (last + margin).min(h - 1));
    let tracer = t::tracer(&scene);
    if progress {
        eprintln!("compare-methods: contact case, tracing both references ({} rays per pixel)", settings.spp);
    }
    let traced: Vec<ao_truth::Reference> =
        Kind::ALL.into_iter().map(|kind| t::trace(&tracer, &samples, &t::truth_params(&base, kind, settings.spp, 1, None), progress)).collect();
    let reference_noise = [traced[0].noise_rmse(Some(&mask)), traced[1].noise_rmse(Some(&mask))];
    let mut runs = Vec::new();
    for &method in methods {
        let converged = ao_image(renderer, &gpu_scene, &camera, &converged_params(method, settings.radius), &targets)?;
        let default = default_params(method, settings.radius);
        let shipped = ao_image(renderer, &gpu_scene, &camera, &default, &targets)?;
        let ms = median_ao_ms(&mut Shot { renderer, scene: &gpu_scene, camera: &camera }, &default, &targets, Frames { warm_up: 2, timed: 5 })?;
        runs.push(MethodRun { method, converged, default: shipped, ms });
    }
    let [obscurance, ao]: [ao_truth::Reference; 2] = traced.try_into().map_err(|_| anyhow::anyhow!("two references"))?;
    Ok(ContactCase { settings, objects, camera, pixels, references: [obscurance.values, ao.values], reference_noise, mask, band, runs })
}

/// Root mean square of `a - b` over `indices`; NaN when there are none.
pub fn rmse_over(a: &[f32], b: &[f64], indices: impl Iterator<Item = usize>) -> f64 {
    let (mut sum, mut n) = (0.0, 0usize);
    for i in indices {
        let d = f64::from(a[i]) - b[i];
        sum += d * d;
        n += 1;
    }
    if n == 0 {
        f64::NAN
    } else {
        (sum / n as f64).sqrt()
    }
}

impl ContactCase {
    /// How many `PROFILE_BIN`-wide distance bins the profiles have: out to twice the radius, as far as
    /// `profile_pixels` reaches.
    pub fn bins(&self) -> usize {
        (2.0 * self.settings.radius / PROFILE_BIN).ceil() as usize
    }

    /// The profile pixels of object `object` nearer its contact than the AO radius: the contact region.
    pub fn contact_region(&self, object: usize) -> impl Iterator<Item = usize> + '_ {
        let radius = self.settings.radius;
        self.pixels.iter().filter(move |p| p.object == object && p.distance < radius).map(|p| p.pixel)
    }

    /// The mean of `values` over the profile pixels of `object` in each of `bins` bins of `width` metres.
    pub fn profile(&self, object: usize, values: &dyn Fn(usize) -> f64, bins: usize, width: f32) -> Vec<Option<f64>> {
        let mut sums = vec![(0.0, 0usize); bins];
        for p in self.pixels.iter().filter(|p| p.object == object) {
            let bin = (p.distance / width) as usize;
            if bin < bins {
                sums[bin].0 += values(p.pixel);
                sums[bin].1 += 1;
            }
        }
        sums.into_iter().map(|(s, n)| (n > 0).then(|| s / n as f64)).collect()
    }
}

/// The viewing-angle case measured.
pub struct AngleCase {
    pub settings: CaseSettings,
    pub points: Vec<(&'static str, [f32; 3])>,
    pub elevations: Vec<f32>,
    /// Classic AO at each point, traced at the point itself (64 × `spp` rays), and its standard error.
    pub reference: Vec<(f64, f64)>,
    /// Per method, per pose, per point: the converged value at the pixel that shows the point, or `None`
    /// where no pixel within `NEAR` of the point does (hidden, or out of view).
    pub values: Vec<(Method, Vec<Vec<Option<f32>>>)>,
    /// Each method's converged RMSE against classic AO over the whole view from `VIEW_ELEVATION`, and that
    /// reference's noise.
    pub view_rmse: Vec<(Method, f64)>,
    pub view_noise: f64,
    /// Per pose, per point: classic AO traced at that pixel's own surface point (what the pixel estimates;
    /// it differs from the point's by the pixel's footprint), or `None` as above.
    pub at_pixel: Vec<Vec<Option<f64>>>,
    /// Per method: the RMS and the largest change of a point's value from half the converged reads to all
    /// of them, over the points and poses (how far from converged the converged values still are).
    pub convergence: Vec<(Method, f64, f64)>,
}

/// How far from a point of the viewing-angle case the surface a pixel shows may lie for the pixel to stand
/// for it, metres (a pixel's footprint on the floor at 10 degrees is several centimetres long).
pub const NEAR: f32 = 0.05;

/// The orbit's camera `elevation_deg` above the floor, looking at the points from the open side.
pub fn angle_camera(elevation_deg: f32) -> Camera {
    let (el, az) = (elevation_deg.to_radians(), 35f32.to_radians());
    let target = glam::Vec3::new(-0.45, 0.0, -0.25);
    let eye = target + 5.5 * glam::Vec3::new(el.cos() * az.sin(), el.sin(), el.cos() * az.cos());
    Camera::look_at(eye.to_array(), target.to_array(), 45.0)
}

/// The pose from which the viewing-angle scene is also compared over its whole view.
pub const VIEW_ELEVATION: f32 = 30.0;

/// Each method's converged RMSE against classic AO (traced at `spp`) over the pixels with geometry of
/// `camera`'s view, and the reference's noise.
pub fn view_rmse(
    renderer: &mut Renderer,
    scene: &crate::model::scene::Scene,
    camera: &Camera,
    settings: CaseSettings,
    methods: &[Method],
) -> Result<(Vec<(Method, f64)>, f64)> {
    let gpu_scene = GpuScene::new(renderer, scene);
    let base = AoParams::scaled_to(settings.radius);
    let targets = FrameTargets::new(&renderer.ctx.device, settings.size.0, settings.size.1, base.guard_band_px);
    renderer.render(&gpu_scene, camera, &base, &ViewSpec::single(View::Depth), &targets, Present::None)?;
    let samples = t::gbuffer_samples(renderer, &targets, camera)?;
    let mask: Vec<bool> = samples.iter().map(Option::is_some).collect();
    let reference = t::trace(&t::tracer(scene), &samples, &t::truth_params(&base, Kind::Ao, settings.spp, 3, None), false);
    let mut out = Vec::new();
    for &method in methods {
        let image = ao_image(renderer, &gpu_scene, camera, &converged_params(method, settings.radius), &targets)?;
        out.push((method, rmse_over(&image, &reference.values, mask.iter().enumerate().filter(|(_, m)| **m).map(|(i, _)| i))));
    }
    Ok((out, reference.noise_rmse(Some(&mask))))
}

/// The poses of the orbit: from grazing (10 degrees) to nearly overhead.
pub const ELEVATIONS: [f32; 7] = [10.0, 20.0, 30.0, 45.0, 60.0, 75.0, 89.0];

/// Renders the viewing-angle scene from every pose with every method in `methods`, and traces the points.
pub fn angle_case(renderer: &mut Renderer, settings: CaseSettings, methods: &[Method], elevations: &[f32], progress: bool) -> Result<AngleCase> {
    let scene = builtin::angle_scene();
    let gpu_scene = GpuScene::new(renderer, &scene);
    let points = builtin::angle_points();
    let (w, h) = settings.size;
    let base = AoParams::scaled_to(settings.radius);
    let tracer = t::tracer(&scene);
    let at_points: Vec<Option<Sample>> = points.iter().map(|(_, p)| Some(Sample { position: *p, normal: [0.0, 1.0, 0.0], depth: 1.0 })).collect();
    if progress {
        eprintln!("compare-methods: viewing-angle case, tracing {} points", points.len());
    }
    let traced = t::trace(&tracer, &at_points, &t::truth_params(&base, Kind::Ao, 64 * settings.spp, 1, None), false);
    let reference = traced.values.iter().zip(&traced.std_error).map(|(v, e)| (*v, *e)).collect();
    let targets = FrameTargets::new(&renderer.ctx.device, w, h, base.guard_band_px);
    let mut values: Vec<(Method, Vec<Vec<Option<f32>>>)> = methods.iter().map(|m| (*m, Vec::new())).collect();
    let mut at_pixel = Vec::new();
    let mut moved: Vec<(f64, f64, usize)> = vec![(0.0, 0.0, 0); methods.len()];
    for &elevation in elevations {
        let camera = angle_camera(elevation);
        renderer.render(&gpu_scene, &camera, &base, &ViewSpec::single(View::Depth), &targets, Present::None)?;
        let view = t::gbuffer_view(renderer, &targets, &camera)?;
        let g = base.guard_band_px as f32;
        // The pixel that shows each point, if one within `NEAR` of it does.
        let shown: Vec<Option<usize>> = points
            .iter()
            .map(|(_, p)| {
                let [x, y, _] = view.project(*p)?;
                let (px, py) = ((x - g).floor(), (y - g).floor());
                if px < 0.0 || py < 0.0 || px >= w as f32 || py >= h as f32 {
                    return None;
                }
                let i = py as usize * w as usize + px as usize;
                let s = view.samples[i]?;
                let d = glam::Vec3::from(s.position).distance(glam::Vec3::from(*p));
                (d < NEAR).then_some(i)
            })
            .collect();
        let pixel_samples: Vec<Option<Sample>> = shown.iter().map(|i| i.and_then(|i| view.samples[i])).collect();
        let traced = t::trace(&tracer, &pixel_samples, &t::truth_params(&base, Kind::Ao, 16 * settings.spp, 2, None), false);
        at_pixel.push(shown.iter().zip(&traced.values).map(|(i, v)| i.map(|_| *v)).collect());
        for ((method, per_pose), moved) in values.iter_mut().zip(moved.iter_mut()) {
            let image = ao_image(renderer, &gpu_scene, &camera, &converged_params(*method, settings.radius), &targets)?;
            let half = ao_image(renderer, &gpu_scene, &camera, &params_with_reads(*method, settings.radius, CONVERGED_READS / 2), &targets)?;
            for i in shown.iter().flatten() {
                let change = f64::from((image[*i] - half[*i]).abs());
                *moved = (moved.0 + change * change, moved.1.max(change), moved.2 + 1);
            }
            per_pose.push(shown.iter().map(|i| i.map(|i| image[i])).collect());
        }
    }
    let (view_rmse, view_noise) = self::view_rmse(renderer, &scene, &angle_camera(VIEW_ELEVATION), settings, methods)?;
    let convergence = methods.iter().zip(&moved).map(|(m, (sq, largest, n))| (*m, (sq / (*n).max(1) as f64).sqrt(), *largest)).collect();
    Ok(AngleCase { settings, points, elevations: elevations.to_vec(), reference, values, view_rmse, view_noise, at_pixel, convergence })
}

/// One method's figures at one point of the viewing-angle case.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct AngleStats {
    /// Poses where the point was resolved.
    pub poses: usize,
    pub mean: f64,
    /// Largest minus smallest value across the poses.
    pub spread: f64,
    /// RMS of (value - reference at the pixel) across the poses.
    pub rmse: f64,
}

impl AngleCase {
    /// `method`'s figures at point `point`; `None` when no pose resolved it.
    pub fn stats(&self, method: Method, point: usize) -> Option<AngleStats> {
        let (_, per_pose) = self.values.iter().find(|(m, _)| *m == method)?;
        let seen: Vec<(f64, f64)> = per_pose.iter().zip(&self.at_pixel).filter_map(|(v, r)| Some((f64::from(v[point]?), r[point]?))).collect();
        if seen.is_empty() {
            return None;
        }
        let n = seen.len() as f64;
        let mean = seen.iter().map(|s| s.0).sum::<f64>() / n;
        let rmse = (seen.iter().map(|(v, r)| (v - r).powi(2)).sum::<f64>() / n).sqrt();
        Some(AngleStats { poses: seen.len(), mean, spread: spread(seen.iter().map(|s| s.0)), rmse })
    }

    /// The spread (max - min) of the reference at the pixels standing for `point` across the poses: how much
    /// of a method's spread the pixels' footprints alone account for.
    pub fn reference_spread(&self, point: usize) -> f64 {
        spread(self.at_pixel.iter().filter_map(|r| r[point]))
    }
}

fn spread(values: impl Iterator<Item = f64>) -> f64 {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
    if hi >= lo {
        hi - lo
    } else {
        f64::NAN
    }
}
