//! Comparing two images: the numbers (RMSE, largest difference, mean signed difference, PSNR, SSIM, share
//! of differing pixels) and a difference heat map. PNG values are compared as stored (0 to 1, sRGB-encoded
//! for lit views, the AO value itself for AO views); EXR values as the linear floats they hold.
//!
//! SSIM follows Wang, Bovik, Sheikh and Simoncelli 2004: luminance, an 11-tap Gaussian window with σ = 1.5,
//! C1 = (0.01 L)², C2 = (0.03 L)² with L = 1, averaged over the compared pixels.

use crate::files::output::DisplayImage;
use std::path::Path;

use anyhow::{anyhow, bail, Context, Result};
use serde::Serialize;

/// An image as floats: 1 (grey) or 3 (RGB) channels per pixel, row-major.
#[derive(Clone, Debug, PartialEq)]
pub struct FloatImage {
    pub width: u32,
    pub height: u32,
    pub channels: usize,
    pub data: Vec<f32>,
}

impl FloatImage {
    pub fn pixels(&self) -> usize {
        self.width as usize * self.height as usize
    }

    /// The same image with three channels (grey is repeated).
    pub fn to_rgb(&self) -> FloatImage {
        if self.channels == 3 {
            return self.clone();
        }
        FloatImage { width: self.width, height: self.height, channels: 3, data: self.data.iter().flat_map(|v| [*v; 3]).collect() }
    }

    /// Rec. 709 luminance of each pixel (grey stays as it is).
    pub fn luminance(&self) -> Vec<f32> {
        if self.channels == 1 {
            return self.data.clone();
        }
        self.data.chunks_exact(3).map(|p| 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2]).collect()
    }

    /// From RGBA8 bytes, keeping one channel when `grey`.
    pub fn from_rgba8(width: u32, height: u32, rgba: &[u8], grey: bool) -> Self {
        let data = if grey {
            rgba.chunks_exact(4).map(|p| f32::from(crate::files::output::grey_level(p)) / 255.0).collect()
        } else {
            rgba.chunks_exact(4).flat_map(|p| [p[0], p[1], p[2]].map(|c| f32::from(c) / 255.0)).collect()
        };
        Self { width, height, channels: if grey { 1 } else { 3 }, data }
    }
}

/// Loads a PNG (grey or colour; alpha is ignored) or an EXR (`Y`, or `R`, `G`, `B`).
pub fn load(path: &Path) -> Result<FloatImage> {
    let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    if !path.exists() {
        bail!("{}: no such file", path.display());
    }
    match ext.as_deref() {
        Some("exr") => load_exr(path),
        Some("png") => {
            let image = image::open(path).with_context(|| format!("{}: unreadable image", path.display()))?;
            let (width, height) = (image.width(), image.height());
            let grey = matches!(image.color(), image::ColorType::L8 | image::ColorType::L16 | image::ColorType::La8 | image::ColorType::La16);
            let data = if grey { image.to_luma32f().into_raw() } else { image.to_rgb32f().into_raw() };
            Ok(FloatImage { width, height, channels: if grey { 1 } else { 3 }, data })
        }
        _ => bail!("{}: compare reads .png and .exr files", path.display()),
    }
}

fn load_exr(path: &Path) -> Result<FloatImage> {
    let image = exr::prelude::read_first_flat_layer_from_file(path).map_err(|e| anyhow!("{}: unreadable EXR: {e}", path.display()))?;
    let layer = &image.layer_data;
    let (width, height) = (layer.size.0 as u32, layer.size.1 as u32);
    let channel = |name: &str| layer.channel_data.list.iter().find(|c| c.name.to_string() == name).map(|c| c.sample_data.values_as_f32().collect::<Vec<f32>>());
    if let (Some(r), Some(g), Some(b)) = (channel("R"), channel("G"), channel("B")) {
        let data = (0..r.len()).flat_map(|i| [r[i], g[i], b[i]]).collect();
        return Ok(FloatImage { width, height, channels: 3, data });
    }
    if let Some(y) = channel("Y") {
        return Ok(FloatImage { width, height, channels: 1, data: y });
    }
    bail!("{}: the EXR has neither a Y channel nor R, G and B", path.display())
}

/// The numbers for the difference `b − a`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Metrics {
    pub rmse: f64,
    pub max_abs: f64,
    pub mean_signed: f64,
    /// Peak 1; `None` for identical images (infinite).
    pub psnr: Option<f64>,
    pub ssim: f64,
    /// Share of compared pixels whose largest channel difference exceeds one 8-bit step (1/255).
    pub differing_pixel_fraction: f64,
    /// Mean LDR-FLIP error over the compared pixels (0 identical, 1 the largest perceived difference): the
    /// values taken as displayed (8-bit, sRGB-encoded, as in a PNG), at `FLIP_PIXELS_PER_DEGREE`. `None` from
    /// `compare_without_flip`.
    pub flip: Option<f64>,
    pub width: u32,
    pub height: u32,
    /// Pixels compared (all, or those the mask selects).
    pub pixels: usize,
}

/// The viewing condition FLIP is evaluated at: its authors' default, a 0.7 m wide 4K monitor seen from
/// 0.7 m (about 67 pixels per degree of visual angle).
pub const FLIP_PIXELS_PER_DEGREE: f32 = nv_flip::DEFAULT_PIXELS_PER_DEGREE;

/// The per-pixel LDR-FLIP error map of `test` against `reference` (both as displayed: values in [0, 1] are
/// 8-bit display levels; grey is repeated into red, green and blue).
pub fn flip_map(reference: &FloatImage, test: &FloatImage) -> Vec<f32> {
    let to8 = |image: &FloatImage| -> Vec<u8> {
        image.to_rgb().data.iter().map(|v| if v.is_finite() { (v.clamp(0.0, 1.0) * 255.0).round() as u8 } else { 0 }).collect()
    };
    let (w, h) = (reference.width, reference.height);
    let a = nv_flip::FlipImageRgb8::with_data(w, h, &to8(reference));
    let b = nv_flip::FlipImageRgb8::with_data(w, h, &to8(test));
    nv_flip::flip(a, b, FLIP_PIXELS_PER_DEGREE).to_vec()
}

fn gaussian_blur(values: &[f64], width: usize, height: usize) -> Vec<f64> {
    const RADIUS: i64 = 5;
    let weights: Vec<f64> = (-RADIUS..=RADIUS).map(|i| (-(i * i) as f64 / (2.0 * 1.5 * 1.5)).exp()).collect();
    let blur = |src: &[f64], horizontal: bool| {
        let mut out = vec![0.0; src.len()];
        for y in 0..height as i64 {
            for x in 0..width as i64 {
                let (mut sum, mut wsum) = (0.0, 0.0);
                for (k, w) in weights.iter().enumerate() {
                    let o = k as i64 - RADIUS;
                    let (sx, sy) = if horizontal { (x + o, y) } else { (x, y + o) };
                    if sx >= 0 && sy >= 0 && sx < width as i64 && sy < height as i64 {
                        sum += w * src[(sy as usize) * width + sx as usize];
                        wsum += w;
                    }
                }
                out[y as usize * width + x as usize] = sum / wsum;
            }
        }
        out
    };
    blur(&blur(values, true), false)
}

/// The SSIM value of every pixel, on luminance.
pub fn ssim_map(a: &FloatImage, b: &FloatImage) -> Vec<f64> {
    let (w, h) = (a.width as usize, a.height as usize);
    let x: Vec<f64> = a.luminance().into_iter().map(f64::from).collect();
    let y: Vec<f64> = b.luminance().into_iter().map(f64::from).collect();
    let mx = gaussian_blur(&x, w, h);
    let my = gaussian_blur(&y, w, h);
    let xx = gaussian_blur(&x.iter().map(|v| v * v).collect::<Vec<_>>(), w, h);
    let yy = gaussian_blur(&y.iter().map(|v| v * v).collect::<Vec<_>>(), w, h);
    let xy = gaussian_blur(&x.iter().zip(&y).map(|(p, q)| p * q).collect::<Vec<_>>(), w, h);
    let (c1, c2) = (0.01f64.powi(2), 0.03f64.powi(2));
    (0..w * h)
        .map(|i| {
            let (sx, sy, sxy) = (xx[i] - mx[i] * mx[i], yy[i] - my[i] * my[i], xy[i] - mx[i] * my[i]);
            ((2.0 * mx[i] * my[i] + c1) * (2.0 * sxy + c2)) / ((mx[i] * mx[i] + my[i] * my[i] + c1) * (sx + sy + c2))
        })
        .collect()
}

/// Compares `b` against `a` over every pixel, or over the pixels where `mask` is true.
pub fn compare(a: &FloatImage, b: &FloatImage, mask: Option<&[bool]>) -> Result<Metrics> {
    metrics(a, b, mask, true)
}

/// `compare` without FLIP, for loops that read only the error's size (the sweep's and the fit's): FLIP is
/// most of a comparison's time (about 110 of 130 ms at 640x360 on the development machine).
pub fn compare_without_flip(a: &FloatImage, b: &FloatImage, mask: Option<&[bool]>) -> Result<Metrics> {
    metrics(a, b, mask, false)
}

fn metrics(a: &FloatImage, b: &FloatImage, mask: Option<&[bool]>, with_flip: bool) -> Result<Metrics> {
    if (a.width, a.height) != (b.width, b.height) {
        bail!("the images differ in size: {}x{} and {}x{}", a.width, a.height, b.width, b.height);
    }
    let (a3, b3) = if a.channels == b.channels { (a.clone(), b.clone()) } else { (a.to_rgb(), b.to_rgb()) };
    let ch = a3.channels;
    let selected = |i: usize| mask.map(|m| m.get(i).copied().unwrap_or(false)).unwrap_or(true);
    let ssim = ssim_map(&a3, &b3);
    let flip = if with_flip && a3.pixels() > 0 { flip_map(&a3, &b3) } else { Vec::new() };
    let mut flip_sum = 0.0f64;
    let (mut sq, mut signed, mut max, mut n, mut differing, mut ssim_sum) = (0.0f64, 0.0f64, 0.0f64, 0usize, 0usize, 0.0f64);
    for (i, pixel_ssim) in ssim.iter().enumerate().take(a3.pixels()) {
        if !selected(i) {
            continue;
        }
        let mut pixel_max = 0.0f64;
        for c in 0..ch {
            let d = f64::from(b3.data[i * ch + c]) - f64::from(a3.data[i * ch + c]);
            let d = if d.is_finite() { d } else { f64::INFINITY };
            sq += d * d;
            signed += d;
            pixel_max = pixel_max.max(d.abs());
        }
        max = max.max(pixel_max);
        differing += usize::from(pixel_max > 1.0 / 255.0 + 1e-9);
        ssim_sum += pixel_ssim;
        flip_sum += f64::from(flip.get(i).copied().unwrap_or(0.0));
        n += 1;
    }
    let samples = (n * ch).max(1) as f64;
    let mse = sq / samples;
    Ok(Metrics {
        rmse: mse.sqrt(),
        max_abs: max,
        mean_signed: signed / samples,
        psnr: (mse > 0.0).then(|| 10.0 * (1.0 / mse).log10()),
        ssim: if n > 0 { ssim_sum / n as f64 } else { 1.0 },
        differing_pixel_fraction: differing as f64 / n.max(1) as f64,
        flip: with_flip.then(|| flip_sum / n.max(1) as f64),
        width: a.width,
        height: a.height,
        pixels: n,
    })
}

/// What the colours of `heat_color` mean for a difference of live − A shown at `gain`: the legend under the
/// window's difference view.
pub fn difference_legend(signed: bool, gain: f32) -> String {
    let full = 1.0 / gain;
    if signed {
        format!("live − A: blue −{full:.3} and below (live darker), black 0, orange +{full:.3} and above (live brighter)")
    } else {
        format!("|live − A|: black 0, through red and yellow, white {full:.3} and more")
    }
}

/// A colour for a difference: absolute maps 0 → black through red and yellow to white at 1; signed maps
/// −1 → blue, 0 → black, +1 → red. `value` is already multiplied by the gain.
pub fn heat_color(value: f32, signed: bool) -> [u8; 3] {
    let to8 = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
    if signed {
        let v = value.clamp(-1.0, 1.0);
        if v >= 0.0 {
            [to8(v), to8(v * 0.25), 0]
        } else {
            [0, to8(-v * 0.5), to8(-v)]
        }
    } else {
        let v = value.abs().clamp(0.0, 1.0);
        [to8(v * 3.0), to8(v * 3.0 - 1.0), to8(v * 3.0 - 2.0)]
    }
}

/// The difference heat map of `b − a` (largest channel difference per pixel, times `gain`) at the images'
/// own size: what the window shows and its screenshots save (the window names the colours in its legend).
pub fn heatmap_image(a: &FloatImage, b: &FloatImage, signed: bool, gain: f32) -> Result<DisplayImage> {
    if (a.width, a.height) != (b.width, b.height) {
        bail!("the images differ in size: {}x{} and {}x{}", a.width, a.height, b.width, b.height);
    }
    let (a3, b3) = (a.to_rgb(), b.to_rgb());
    let mut out = Vec::with_capacity((a.width * a.height * 4) as usize);
    for i in 0..a3.pixels() {
        let d: Vec<f32> = (0..3).map(|c| b3.data[i * 3 + c] - a3.data[i * 3 + c]).collect();
        let v = if signed {
            d.iter().cloned().fold(0.0f32, |acc, x| if x.abs() > acc.abs() { x } else { acc })
        } else {
            d.iter().fold(0.0f32, |acc, x| acc.max(x.abs()))
        };
        out.extend(opaque(heat_color(if v.is_finite() { v * gain } else { 1.0 }, signed)));
    }
    Ok(DisplayImage { width: a.width, height: a.height, rgba: out })
}

/// `heatmap_image` with a legend bar along the bottom (the colour scale from 0, or −1, to 1 / gain), for
/// the `compare` command's file, which has no legend beside it.
pub fn heatmap(a: &FloatImage, b: &FloatImage, signed: bool, gain: f32) -> Result<DisplayImage> {
    let map = heatmap_image(a, b, signed, gain)?;
    let (w, h) = (map.width, map.height);
    let legend = (h / 16).clamp(4, 24);
    let mut out = map.rgba;
    for _ in 0..legend {
        for x in 0..w {
            let t = x as f32 / (w.max(2) - 1) as f32;
            out.extend(opaque(heat_color(if signed { 2.0 * t - 1.0 } else { t }, signed)));
        }
    }
    Ok(DisplayImage { width: w, height: h + legend, rgba: out })
}

fn opaque([r, g, b]: [u8; 3]) -> [u8; 4] {
    [r, g, b, 255]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grey(width: u32, height: u32, f: impl Fn(u32, u32) -> f32) -> FloatImage {
        let data = (0..height).flat_map(|y| (0..width).map(move |x| (x, y))).map(|(x, y)| f(x, y)).collect();
        FloatImage { width, height, channels: 1, data }
    }

    #[test]
    fn the_difference_legend_names_the_colours_the_heat_map_uses() {
        // Signed: negative is blue, positive red-orange (red with a quarter green), never white.
        assert_eq!(heat_color(-1.0, true), [0, 128, 255]);
        assert_eq!(heat_color(1.0, true), [255, 64, 0]);
        let signed = difference_legend(true, 4.0);
        assert!(signed.contains("blue −0.250") && signed.contains("orange +0.250") && !signed.contains("white"), "{signed}");
        // Absolute: black through red and yellow to white.
        assert_eq!(heat_color(1.0, false), [255, 255, 255]);
        let absolute = difference_legend(false, 4.0);
        assert!(absolute.contains("white 0.250") && absolute.contains("black 0"), "{absolute}");
    }

    #[test]
    fn identical_images_give_zero_and_ssim_one() {
        let a = grey(32, 24, |x, y| ((x * 7 + y * 3) % 11) as f32 / 10.0);
        let m = compare(&a, &a, None).unwrap();
        assert_eq!((m.rmse, m.max_abs, m.mean_signed, m.differing_pixel_fraction), (0.0, 0.0, 0.0, 0.0));
        assert_eq!(m.psnr, None);
        assert!((m.ssim - 1.0).abs() < 1e-12);
        assert_eq!(m.flip, Some(0.0));
    }

    #[test]
    fn flip_grows_with_the_difference_and_forgives_what_the_eye_blurs() {
        let a = grey(64, 64, |_, _| 0.5);
        let flip = |b: &FloatImage| compare(&a, b, None).unwrap().flip.unwrap();
        let (small, large) = (flip(&grey(64, 64, |_, _| 0.55)), flip(&grey(64, 64, |_, _| 0.7)));
        assert!(0.0 < small && small < large && large < 1.0, "{small} {large}");
        // A pixel checkerboard of ±0.1 has the RMSE of a uniform +0.1, but at 67 pixels per degree it is
        // finer than the eye resolves well: FLIP (unlike RMSE) calls it the smaller difference.
        let checker = grey(64, 64, |x, y| if (x + y) % 2 == 0 { 0.6 } else { 0.4 });
        let uniform = grey(64, 64, |_, _| 0.6);
        let (mc, mu) = (compare(&a, &checker, None).unwrap(), compare(&a, &uniform, None).unwrap());
        assert!((mc.rmse - mu.rmse).abs() < 1e-6);
        assert!(mc.flip < mu.flip, "checker {:?} against uniform {:?}", mc.flip, mu.flip);
        // Without FLIP, the other numbers are the same.
        let without = compare_without_flip(&a, &checker, None).unwrap();
        assert_eq!((without.flip, without.rmse, without.ssim), (None, mc.rmse, mc.ssim));
    }

    #[test]
    fn a_known_offset_gives_known_numbers() {
        let a = grey(20, 10, |_, _| 0.25);
        // The right half is brighter by 0.1.
        let b = grey(20, 10, |x, _| if x >= 10 { 0.35 } else { 0.25 });
        let m = compare(&a, &b, None).unwrap();
        assert!((m.mean_signed - 0.05).abs() < 1e-6, "{m:?}");
        assert!((m.rmse - (0.5f64 * 0.01).sqrt()).abs() < 1e-6, "{m:?}");
        assert!((m.max_abs - 0.1).abs() < 1e-6);
        assert!((m.differing_pixel_fraction - 0.5).abs() < 1e-12);
        assert!((m.psnr.unwrap() - 10.0 * (1.0 / 0.005f64).log10()).abs() < 1e-3);
        assert!(m.ssim < 0.999);
        // A mask that selects only the left half sees no difference.
        let mask: Vec<bool> = (0..200).map(|i| i % 20 < 10).collect();
        let left = compare(&a, &b, Some(&mask)).unwrap();
        assert_eq!((left.rmse, left.pixels), (0.0, 100));
    }

    #[test]
    fn sizes_must_match() {
        let err = compare(&grey(4, 4, |_, _| 0.0), &grey(4, 5, |_, _| 0.0), None).unwrap_err().to_string();
        assert!(err.contains("4x4") && err.contains("4x5"), "{err}");
    }

    #[test]
    fn the_heat_map_has_a_legend_and_is_black_where_equal() {
        let a = grey(8, 8, |_, _| 0.5);
        let b = grey(8, 8, |x, _| if x == 0 { 1.0 } else { 0.5 });
        let map = heatmap(&a, &b, false, 2.0).unwrap();
        assert_eq!((map.width, map.height), (8, 12));
        assert_eq!(&map.rgba[4..8], &[0, 0, 0, 255]);
        assert_eq!(&map.rgba[0..4], &[255, 255, 255, 255]);
        // Without the legend: the images' own size, the same pixels.
        let bare = heatmap_image(&a, &b, false, 2.0).unwrap();
        assert_eq!((bare.width, bare.height), (8, 8));
        assert_eq!(bare.rgba[..], map.rgba[..bare.rgba.len()]);
    }
}
