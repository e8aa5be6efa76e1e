//! The speed/accuracy trade, per method. Alchemy: samples {0, 4, 8, 12, 16, 24, 32}, filter widths
//! {1, 5, 7, 9, 13}, shader LOD off and on, and three resolutions (the whole frame at scales 1 and 0.5, and
//! the AO alone at half resolution on the full G-buffer, `half_resolution`). VO, HBAO and GTAO: their own
//! sample budgets {4, 8, 12, 16, 24, 32} (depth reads: VO's line pairs, HBAO's directions times steps,
//! GTAO's slices times two sides times steps), filter widths {1, 7, 13}, full and half AO resolution. For
//! each setting, the median time of the AO passes, the RMSE of the filtered AO against both ray-traced
//! references and the filter gain against the view's converged estimate (of the same method), at the
//! display resolution (a half-resolution AO image is compared pixel for pixel after nearest upsampling).
//! Writes `trade.csv`, `trade.md` (each method's Pareto-optimal rows marked) and `trade.png` (time against
//! RMSE with one Pareto front per method and reference). `measure` is the per-setting step the viewer's
//! Measure panel runs too.

use std::path::Path;

use anyhow::Result;
use ao_core::{AoParams, Method};
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::files::compare::{compare_without_flip, FloatImage};
use crate::files::output;
use crate::gpu::render::{FrameTargets, GpuScene, Present, Renderer, View, ViewSpec};
use crate::measure::truth as t;

/// One point of the sweep: what it changes from the view's parameters.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Setting {
    pub method: Method,
    /// Render scale of the whole frame (1 or 0.5).
    pub scale: f32,
    pub samples: u32,
    pub filter_width: u32,
    pub lod: bool,
    /// The AO passes at half resolution on the full-size G-buffer (`AoParams::half_resolution`).
    pub half: bool,
    /// How a horizon method splits its reads: HBAO's directions, GTAO's slices; 0 for the others.
    pub split: u32,
}

impl Setting {
    /// `base` with this setting's samples, filter width, LOD, AO resolution and split.
    pub fn params(&self, base: &AoParams) -> AoParams {
        let p = AoParams { method: self.method, samples: self.samples, filter_width: self.filter_width, lod: self.lod, half_resolution: self.half, ..*base };
        if self.split > 0 {
            p.with_split(self.split)
        } else {
            p
        }
    }

    /// The live setting of `params` at render scale `scale`.
    pub fn of(params: &AoParams, scale: f32) -> Self {
        Setting {
            method: params.method,
            scale,
            samples: params.samples,
            filter_width: params.filter_width,
            lod: params.lod,
            half: params.half_resolution,
            split: params.split(),
        }
    }

    /// The split as tables show it: "4 × 3" (directions × steps) for HBAO and GTAO (whose slices each
    /// march two directions), "-" for the methods without one.
    pub fn split_text(&self) -> String {
        if self.split == 0 {
            return "-".to_string();
        }
        let (directions, steps) = self.params(&AoParams { method: self.method, samples: self.samples, ..AoParams::default() }).directions_and_steps();
        format!("{directions} × {steps}")
    }

    /// How the resolution reads in tables: "1", "0.5" (the frame's scale), or "1, AO ½".
    pub fn resolution_text(&self) -> String {
        if self.half {
            format!("{}, AO ½", self.scale)
        } else {
            self.scale.to_string()
        }
    }

    /// The filter gain as a table shows it: "-" where the filter does not run (one tap, or no samples) or the
    /// gain is undefined.
    pub fn gain_text(&self, gain: f64) -> String {
        if self.filter_width > 1 && self.samples > 0 && gain.is_finite() {
            format!("{gain:.3}")
        } else {
            "-".to_string()
        }
    }

    /// Whether `params` at `scale` is this setting.
    pub fn is(&self, params: &AoParams, scale: f32) -> bool {
        *self == Setting::of(params, scale)
    }
}

/// What each setting is measured against, at the display size: the references, the view's converged
/// estimate (for the filter gain) and the pixels with geometry.
pub struct Truths<'a> {
    pub width: u32,
    pub height: u32,
    pub references: &'a [FloatImage],
    pub converged: &'a [f32],
    pub mask: &'a [bool],
}

/// One setting measured: the median AO time, the filtered AO's error against each reference, and the
/// filter gain.
pub struct Measured {
    pub ms: f64,
    pub errors: Vec<crate::files::compare::Metrics>,
    pub filter: t::FilterGain,
}

/// Renders `setting` (a few frames into targets of its own size), times its AO passes and measures its
/// filtered AO, upsampled to the display size, against `truths`. Written once for the `sweep` command and
/// the viewer's Measure panel.
pub fn measure(shot: &mut Shot<'_>, base: &AoParams, setting: Setting, truths: &Truths<'_>, frames: Frames) -> Result<Measured> {
    let params = setting.params(base);
    let (w, h) = (truths.width, truths.height);
    let (sw, sh) = (((w as f32 * setting.scale).round() as u32).max(1), ((h as f32 * setting.scale).round() as u32).max(1));
    let targets = FrameTargets::new(&shot.renderer.ctx.device, sw, sh, params.guard_band_px);
    let ms = median_ao_ms(shot, &params, &targets, frames)?;
    let filtered = upsample(&t::read_ao(shot.renderer, &targets, &params, true)?, sw, sh, w, h);
    let raw = upsample(&t::read_raw(shot.renderer, &targets, &params)?, sw, sh, w, h);
    let image = FloatImage { width: w, height: h, channels: 1, data: filtered };
    let errors = truths.references.iter().map(|r| compare_without_flip(r, &image, Some(truths.mask))).collect::<Result<Vec<_>>>()?;
    let filter = t::filter_gain(&raw, &image.data, truths.converged, truths.mask);
    Ok(Measured { ms, errors, filter })
}

/// One configuration's cost and error.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Row {
    pub method: Method,
    pub scale: f32,
    pub samples: u32,
    pub filter_width: u32,
    pub lod: bool,
    pub half_resolution: bool,
    /// HBAO's directions, GTAO's slices; 0 for the others (`Setting::split`).
    pub split: u32,
    pub ms: f64,
    /// RMSE(filtered, converged) / RMSE(raw, converged): below 1 where the filter helps.
    pub filter_gain: f64,
    pub rmse_obscurance: f64,
    pub rmse_ao: f64,
    pub mean_signed_obscurance: f64,
    pub mean_signed_ao: f64,
    pub pareto_obscurance: bool,
    pub pareto_ao: bool,
    /// On the front, but closer than the faster front point before it by less than that reference's own
    /// noise: the accuracy it buys is not measurable against this reference.
    pub within_noise_obscurance: bool,
    pub within_noise_ao: bool,
    /// In motion (`sweep --motion`): the flicker over `motion::standard_pan`; `None` where not measured.
    pub flicker: Option<f64>,
}

impl Row {
    /// The setting this row measured.
    pub fn setting(&self) -> Setting {
        Setting {
            method: self.method,
            scale: self.scale,
            samples: self.samples,
            filter_width: self.filter_width,
            lod: self.lod,
            half: self.half_resolution,
            split: self.split,
        }
    }

    /// A row for `setting` with `ms` and the errors against the obscurance and the classic-AO reference;
    /// its front marks are set by `mark_pareto`.
    pub fn new(setting: Setting, ms: f64, filter_gain: f64, errors: [&crate::files::compare::Metrics; 2]) -> Self {
        Row {
            method: setting.method,
            scale: setting.scale,
            samples: setting.samples,
            filter_width: setting.filter_width,
            lod: setting.lod,
            half_resolution: setting.half,
            split: setting.split,
            ms,
            filter_gain,
            rmse_obscurance: errors[0].rmse,
            rmse_ao: errors[1].rmse,
            mean_signed_obscurance: errors[0].mean_signed,
            mean_signed_ao: errors[1].mean_signed,
            pareto_obscurance: false,
            pareto_ao: false,
            within_noise_obscurance: false,
            within_noise_ao: false,
            flicker: None,
        }
    }
}

/// Marks, within each method, the rows no other row of that method beats in both time and error, and among
/// them those whose gain over the last faster front row that was a real step is within the reference's noise
/// (`noise`: the obscurance and the classic-AO reference's `noise_rmse`).
pub fn mark_pareto(rows: &mut [Row], noise: [f64; 2]) {
    let front = |rows: &[Row], err: fn(&Row) -> f64| -> Vec<bool> {
        rows.iter().map(|r| !rows.iter().any(|o| o.method == r.method && ((o.ms <= r.ms && err(o) < err(r)) || (o.ms < r.ms && err(o) <= err(r))))).collect()
    };
    let obs = front(rows, |r| r.rmse_obscurance);
    let ao = front(rows, |r| r.rmse_ao);
    for (i, r) in rows.iter_mut().enumerate() {
        r.pareto_obscurance = obs[i];
        r.pareto_ao = ao[i];
    }
    // Along the front from the fastest row, a row counts as a real step when it is closer than the last
    // real step by more than the noise; the rows between are marked.
    let within = |rows: &[Row], on: &[bool], err: fn(&Row) -> f64, noise: f64| -> Vec<bool> {
        let mut out = vec![false; rows.len()];
        for method in Method::ALL {
            let mut front: Vec<usize> = (0..rows.len()).filter(|i| on[*i] && rows[*i].method == method).collect();
            front.sort_by(|a, b| rows[*a].ms.total_cmp(&rows[*b].ms));
            let mut anchor = f64::INFINITY;
            for i in front {
                if anchor.is_finite() && !crate::measure::truth::distinct(anchor, err(&rows[i]), noise) {
                    out[i] = true;
                } else {
                    anchor = err(&rows[i]);
                }
            }
        }
        out
    };
    let obs_noise = within(rows, &obs, |r| r.rmse_obscurance, noise[0]);
    let ao_noise = within(rows, &ao, |r| r.rmse_ao, noise[1]);
    for (i, r) in rows.iter_mut().enumerate() {
        r.within_noise_obscurance = obs_noise[i];
        r.within_noise_ao = ao_noise[i];
    }
}

/// The sweep's settings for `method`: every combination of its descriptor's resolutions, sample budgets,
/// splits, filter widths and LOD switches (`ao_core::method::SweepSpec`), leaving out splits into more
/// directions than reads. Alchemy: full, half render scale and half AO resolution, samples {0, 4, 8, 12,
/// 16, 24, 32}, filter widths {1, 5, 7, 9, 13}, shader LOD off and on (210 in all). VO (which has no
/// shader LOD): full and half AO resolution, samples {4, 8, 12, 16, 24, 32}, filter widths {1, 7, 13} (36).
/// HBAO and GTAO as VO, and each budget split between directions and steps: HBAO over 2, 3, 4 or 8
/// directions (138), GTAO over 1, 2 or 4 slices (2, 4 or 8 directions; 102).
pub fn configurations(method: Method) -> Vec<Setting> {
    let sweep = &method.spec().sweep;
    let per_unit = match method.spec().reads {
        ao_core::method::Reads::Marches { per_unit, .. } => per_unit,
        _ => 1,
    };
    let mut out = Vec::new();
    for &(scale, half) in sweep.resolutions {
        for &samples in sweep.samples {
            for &directions in sweep.directions {
                if directions > samples {
                    continue;
                }
                for &filter_width in sweep.filter_widths {
                    for &lod in sweep.lod {
                        out.push(Setting { method, scale, samples, filter_width, lod, half, split: directions / per_unit });
                    }
                }
            }
        }
    }
    out
}

/// The one rule for the AO time of a setting the window reports (the Measure panel's points and the fit's
/// table): the median of the AO passes' time (estimate, accumulation and filter; a kept pass counts 0) over
/// `TIMED_FRAMES` frames after `WARM_UP_FRAMES`, rendered on a renderer of its own at the view's size.
/// The overlay shows the live view's last frame instead, and says so: on a CPU adapter the three can differ
/// by the other work the machine does meanwhile (the window's own frames beside a background measurement).
pub const WARM_UP_FRAMES: usize = 2;
/// See `WARM_UP_FRAMES`.
pub const TIMED_FRAMES: usize = 3;

/// What a timing renders: a renderer, the scene uploaded to it and the camera it looks through.
pub struct Shot<'a> {
    pub renderer: &'a mut Renderer,
    pub scene: &'a GpuScene,
    pub camera: &'a crate::model::camera::Camera,
}

/// How many frames a timing renders before it counts, and how many it counts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Frames {
    pub warm_up: usize,
    pub timed: usize,
}

impl Frames {
    /// What the window's Measure panel and fit time a setting over (`WARM_UP_FRAMES`, `TIMED_FRAMES`).
    pub const WINDOW: Frames = Frames { warm_up: WARM_UP_FRAMES, timed: TIMED_FRAMES };
}

/// Renders the AO view `frames.warm_up + frames.timed` times and returns the median time of the AO passes
/// over the timed frames, ms.
pub fn median_ao_ms(shot: &mut Shot<'_>, params: &AoParams, targets: &FrameTargets, frames: Frames) -> Result<f64> {
    let mut times = Vec::with_capacity(frames.timed);
    for frame in 0..frames.warm_up + frames.timed {
        let passes = shot.renderer.render(shot.scene, shot.camera, params, &ViewSpec::single(View::Ao), targets, Present::None)?;
        if frame >= frames.warm_up {
            times.push(ao_ms(&passes));
        }
    }
    Ok(median(times))
}

/// The AO passes' share of a frame's pass times, ms (a kept pass counts 0).
pub fn ao_ms(passes: &crate::gpu::render::PassTimes) -> f64 {
    passes.iter().filter(|t| t.pass.is_ao()).map(|t| t.ms).sum()
}

pub fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
}

/// Nearest upsampling of a `w` x `h` image to `full_w` x `full_h`.
pub fn upsample(values: &[f32], w: u32, h: u32, full_w: u32, full_h: u32) -> Vec<f32> {
    (0..full_h).flat_map(|y| (0..full_w).map(move |x| (x, y))).map(|(x, y)| values[((y * h / full_h) * w + x * w / full_w) as usize]).collect()
}

/// Writes `trade.csv`, `trade.md` and `trade.png` for `rows` into `dir`; `conditions` (size, frames,
/// reference rays) head the table.
pub fn write_reports(dir: &Path, rows: &[Row], adapter: &str, scene: &str, conditions: &Conditions) -> Result<()> {
    write_csv(&dir.join("trade.csv"), rows)?;
    write_md(&dir.join("trade.md"), rows, adapter, scene, conditions)?;
    plot(&dir.join("trade.png"), rows, adapter, scene)
}

/// What a sweep was measured under, for its table's heading.
pub struct Conditions {
    pub size: (u32, u32),
    pub frames: usize,
    pub spp: u32,
    /// Each reference's own noise (obscurance, classic AO): `Reference::noise_rmse`.
    pub noise: [f64; 2],
}

fn write_csv(path: &Path, rows: &[Row]) -> Result<()> {
    let mut text = String::from(
        "method,scale,half_resolution,samples,split,filter_width,lod,ms,filter_gain,rmse_obscurance,rmse_ao,mean_signed_obscurance,mean_signed_ao,pareto_obscurance,pareto_ao,within_noise_obscurance,within_noise_ao,flicker_in_motion\n",
    );
    for r in rows {
        text.push_str(&format!(
            "{},{},{},{},{},{},{},{:.3},{:.4},{:.5},{:.5},{:.5},{:.5},{},{},{},{},{}\n",
            r.method,
            r.scale,
            r.half_resolution,
            r.samples,
            r.split,
            r.filter_width,
            r.lod,
            r.ms,
            r.filter_gain,
            r.rmse_obscurance,
            r.rmse_ao,
            r.mean_signed_obscurance,
            r.mean_signed_ao,
            r.pareto_obscurance,
            r.pareto_ao,
            r.within_noise_obscurance,
            r.within_noise_ao,
            r.flicker.map(|f| format!("{f:.5}")).unwrap_or_default()
        ));
    }
    output::write_atomic(path, text.as_bytes())
}

fn write_md(path: &Path, rows: &[Row], adapter: &str, scene: &str, args: &Conditions) -> Result<()> {
    let in_motion = rows.iter().any(|r| r.flicker.is_some());
    let mut text = format!(
        "# Speed against accuracy: {scene}\n\nAdapter: {adapter}. Display size {}x{}; AO time is the median of {} frames; errors are RMSE of the filtered AO over pixels with geometry, against references of {} rays per pixel, whose own noise (the RMSE each would show against its converged value) is {:.4} (obscurance) and {:.4} (classic AO): error differences smaller than that are not real. ◆ marks a Pareto-optimal row (no other row of the same method is both faster and closer) for that reference; ◇ one that is on the front but closer than the last faster ◆ row by less than the reference's noise, so against this reference its extra time buys nothing measurable (a conservative bar: the noise inflates every row's RMSE alike, in quadrature, so differences between rows are steadier than the noise itself). Filter gain: RMSE of the filtered against the view's converged estimate (128 samples; HBAO and GTAO 16 directions of 32 steps) over that of the raw (below 1: the filter helps; - where the filter does not run). Samples are depth reads per pixel (see `ao_core::Method`); HBAO and GTAO split them into directions × steps (GTAO's slices each march two directions).\n\n| method | resolution | samples | directions × steps | filter | LOD | AO ms | filter gain | RMSE obscurance | RMSE AO | mean signed (obsc.) | mean signed (AO) |{}\n|---|---|---|---|---|---|---|---|---|---|---|---|{}\n",
        args.size.0, args.size.1, args.frames, args.spp, args.noise[0], args.noise[1],
        if in_motion { " flicker in motion |" } else { "" },
        if in_motion { "---|" } else { "" }
    );
    let mut sorted = rows.to_vec();
    sorted.sort_by(|a, b| a.ms.total_cmp(&b.ms));
    for r in &sorted {
        let mark = |front: bool, within: bool| match (front, within) {
            (true, true) => " ◇",
            (true, false) => " ◆",
            _ => "",
        };
        let setting = r.setting();
        let gain = setting.gain_text(r.filter_gain);
        text.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {:.1} | {gain} | {:.4}{} | {:.4}{} | {:+.4} | {:+.4} |\n",
            r.method.title(),
            setting.resolution_text(),
            r.samples,
            setting.split_text(),
            r.filter_width,
            if r.lod { "on" } else { "off" },
            r.ms,
            r.rmse_obscurance,
            mark(r.pareto_obscurance, r.within_noise_obscurance),
            r.rmse_ao,
            mark(r.pareto_ao, r.within_noise_ao),
            r.mean_signed_obscurance,
            r.mean_signed_ao
        ));
        if in_motion {
            text.pop();
            text.push_str(&format!(" {} |\n", r.flicker.map(|f| format!("{f:.4}")).unwrap_or_else(|| "-".into())));
        }
    }
    if in_motion {
        text.push_str(&format!("\nFlicker in motion: the RMS change of the filtered AO at the same surface points between consecutive frames of an orthographic pan of one pixel a frame ({} frames, from this camera; docs/motion.md), with each row's settings.\n", crate::measure::motion::PAN_FRAMES));
    }
    output::write_atomic(path, text.as_bytes())
}

/// The colour a method is drawn in, in every plot (its descriptor's).
pub fn method_colour(method: Method) -> RGBColor {
    let [r, g, b] = method.spec().colour;
    RGBColor(r, g, b)
}

/// Once per process: plotters draws text with the UI's own font.
pub fn register_plot_font() {
    static FONT: std::sync::Once = std::sync::Once::new();
    FONT.call_once(|| {
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, epaint_default_fonts::HACK_REGULAR);
    });
}

/// A plotting error as the project's error.
pub fn plot_error(e: impl std::fmt::Display) -> anyhow::Error {
    anyhow::anyhow!("plot: {e}")
}

/// Draws `body` on a white RGB canvas of `w` x `h` with the plot font registered, and writes it to `path` as
/// a PNG. Every plot the tool writes goes through it.
pub fn draw_png(path: &Path, (w, h): (u32, u32), body: impl FnOnce(&DrawingArea<BitMapBackend, Shift>) -> Result<()>) -> Result<()> {
    register_plot_font();
    let mut buffer = vec![255u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buffer, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(plot_error)?;
        body(&root)?;
        root.present().map_err(plot_error)?;
    }
    let image = output::DisplayImage { width: w, height: h, rgba: buffer.chunks_exact(3).flat_map(|p| [p[0], p[1], p[2], 255]).collect() };
    output::write_atomic(path, &output::png_bytes(&image, false, &[])?)
}

fn plot(path: &Path, rows: &[Row], adapter: &str, scene: &str) -> Result<()> {
    draw_png(path, (1000, 650), |root| {
        let max_ms = rows.iter().map(|r| r.ms).fold(1.0f64, f64::max) * 1.05;
        let max_err = rows.iter().map(|r| r.rmse_obscurance.max(r.rmse_ao)).fold(0.01f64, f64::max) * 1.05;
        let mut chart = ChartBuilder::on(root)
            .caption(format!("{scene}: AO time against error ({adapter})"), ("sans-serif", 16))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..max_ms, 0.0..max_err)
            .map_err(plot_error)?;
        chart
            .configure_mesh()
            .x_desc("AO passes, ms (median)")
            .y_desc("RMSE against the reference (geometry pixels)")
            .label_style(("sans-serif", 13))
            .draw()
            .map_err(plot_error)?;
        let methods: Vec<Method> = Method::ALL.into_iter().filter(|m| rows.iter().any(|r| r.method == *m)).collect();
        for method in methods {
            let colour = method_colour(method);
            let of_method: Vec<&Row> = rows.iter().filter(|r| r.method == method).collect();
            // Classic AO: filled dots and a solid front; obscurance: rings and a dashed front.
            for (reference, err, on_front) in [
                ("classic AO", (|r: &Row| r.rmse_ao) as fn(&Row) -> f64, (|r: &Row| r.pareto_ao) as fn(&Row) -> bool),
                ("obscurance", |r: &Row| r.rmse_obscurance, |r: &Row| r.pareto_obscurance),
            ] {
                let filled = reference == "classic AO";
                let style = if filled { colour.mix(0.55).filled() } else { colour.mix(0.8).stroke_width(1) };
                chart
                    .draw_series(of_method.iter().map(|r| Circle::new((r.ms, err(r)), 3, style)))
                    .map_err(plot_error)?
                    .label(format!("{} vs {reference}", method.title()))
                    .legend(move |(x, y)| Circle::new((x, y), 4, if filled { colour.filled() } else { colour.stroke_width(2) }));
                let mut front: Vec<(f64, f64)> = of_method.iter().filter(|r| on_front(r)).map(|r| (r.ms, err(r))).collect();
                front.sort_by(|a, b| a.0.total_cmp(&b.0));
                if filled {
                    chart.draw_series(LineSeries::new(front, colour.stroke_width(2))).map_err(plot_error)?;
                } else {
                    chart.draw_series(DashedLineSeries::new(front, 6, 4, colour.stroke_width(2))).map_err(plot_error)?;
                }
            }
        }
        chart.configure_series_labels().background_style(WHITE.mix(0.9)).border_style(BLACK).label_font(("sans-serif", 13)).draw().map_err(plot_error)?;
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(ms: f64, obs: f64, ao: f64) -> Row {
        Row {
            method: Method::Alchemy,
            scale: 1.0,
            samples: 4,
            filter_width: 1,
            lod: false,
            split: 0,
            ms,
            filter_gain: 1.0,
            rmse_obscurance: obs,
            rmse_ao: ao,
            mean_signed_obscurance: 0.0,
            mean_signed_ao: 0.0,
            half_resolution: false,
            pareto_obscurance: false,
            pareto_ao: false,
            within_noise_obscurance: false,
            within_noise_ao: false,
            flicker: None,
        }
    }

    #[test]
    fn the_pareto_front_keeps_only_unbeaten_rows() {
        let mut rows = vec![row(1.0, 0.5, 0.5), row(2.0, 0.3, 0.6), row(3.0, 0.4, 0.2), row(4.0, 0.1, 0.3)];
        mark_pareto(&mut rows, [0.0, 0.0]);
        assert_eq!(rows.iter().map(|r| r.pareto_obscurance).collect::<Vec<_>>(), vec![true, true, false, true]);
        assert_eq!(rows.iter().map(|r| r.pareto_ao).collect::<Vec<_>>(), vec![true, false, true, false]);
        assert!(rows.iter().all(|r| !r.within_noise_obscurance && !r.within_noise_ao));
    }

    #[test]
    fn a_front_step_inside_the_reference_noise_is_marked() {
        // Obscurance front: 0.5 → 0.3 (a real step at noise 0.05) → 0.28 (inside it) → 0.26 (inside it from
        // 0.3, the last real step, though each small step alone is too) → 0.2 (real again).
        let mut rows = vec![row(1.0, 0.5, 0.5), row(2.0, 0.3, 0.4), row(3.0, 0.28, 0.1), row(4.0, 0.26, 0.09), row(5.0, 0.2, 0.08)];
        mark_pareto(&mut rows, [0.05, 0.05]);
        assert!(rows.iter().all(|r| r.pareto_obscurance && r.pareto_ao));
        assert_eq!(rows.iter().map(|r| r.within_noise_obscurance).collect::<Vec<_>>(), vec![false, false, true, true, false]);
        assert_eq!(rows.iter().map(|r| r.within_noise_ao).collect::<Vec<_>>(), vec![false, false, false, true, true]);
    }

    #[test]
    fn the_horizon_methods_split_each_budget_without_more_directions_than_reads() {
        let counts: Vec<usize> = Method::ALL.map(|m| configurations(m).len()).to_vec();
        assert_eq!(counts, vec![210, 36, 138, 102]);
        for method in [Method::Hbao, Method::Gtao] {
            for s in configurations(method) {
                let params = s.params(&AoParams::default());
                let (directions, steps) = params.directions_and_steps();
                assert!(directions <= s.samples && directions * steps <= s.samples, "{s:?}: {directions} x {steps}");
                assert!(s.samples - directions * steps < directions, "{s:?}: {directions} x {steps} leaves a whole direction's reads unused");
                assert_eq!((Setting::of(&params, s.scale), s.split_text()), (s, format!("{directions} × {steps}")));
            }
        }
        assert!(configurations(Method::Vo).iter().all(|s| s.split == 0 && s.split_text() == "-"));
    }

    #[test]
    fn nearest_upsampling_repeats_pixels() {
        assert_eq!(upsample(&[1.0, 2.0, 3.0, 4.0], 2, 2, 4, 2), vec![1.0, 1.0, 2.0, 2.0, 3.0, 3.0, 4.0, 4.0]);
    }
}
