//! The comparison's plots: the contact profiles (one panel per object) and the viewing-angle curves (one
//! panel per point), each method in its own colour against the references in black.

use std::path::Path;

use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::measure::methods::{AngleCase, ContactCase, PROFILE_BIN};
use crate::measure::sweep::method_colour;
use crate::measure::sweep::{draw_png, plot_error};

type Curve = (String, RGBColor, bool, Vec<(f64, f64)>);

/// One panel: `curves` (label, colour, dashed, points) over x in `x` and y in 0..1.
fn panel(area: &DrawingArea<BitMapBackend, Shift>, title: &str, x: std::ops::Range<f64>, x_desc: &str, curves: &[Curve], legend: bool) -> Result<()> {
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 14))
        .margin(8)
        .x_label_area_size(30)
        .y_label_area_size(40)
        .build_cartesian_2d(x, 0.0..1.02)
        .map_err(plot_error)?;
    chart.configure_mesh().x_desc(x_desc).y_desc("AO").label_style(("sans-serif", 11)).draw().map_err(plot_error)?;
    for (label, colour, dashed, points) in curves {
        let style = colour.stroke_width(2);
        let series = if *dashed {
            chart.draw_series(DashedLineSeries::new(points.clone(), 5, 4, style)).map_err(plot_error)?
        } else {
            chart.draw_series(LineSeries::new(points.clone(), style)).map_err(plot_error)?
        };
        let colour = *colour;
        series.label(label.as_str()).legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], colour.stroke_width(2)));
    }
    if legend {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK)
            .label_font(("sans-serif", 11))
            .draw()
            .map_err(plot_error)?;
    }
    Ok(())
}

/// `contact.png`: per object, the mean AO of the floor against the distance from the contact.
pub fn contact(path: &Path, c: &ContactCase, adapter: &str) -> Result<()> {
    let bins = c.bins();
    draw_png(path, (1200, 760), |root| {
        let (title, body) = root.split_vertically(30);
        title
            .titled(
                &format!("Contact shadows: floor AO against distance from the contact, converged (r = {} m; {adapter})", c.settings.radius),
                ("sans-serif", 15),
            )
            .map_err(plot_error)?;
        for (k, area) in body.split_evenly((2, 3)).iter().enumerate() {
            let Some(object) = c.objects.get(k) else { continue };
            let line = |values: &dyn Fn(usize) -> f64| -> Vec<(f64, f64)> {
                c.profile(k, values, bins, PROFILE_BIN)
                    .into_iter()
                    .enumerate()
                    .filter_map(|(b, v)| v.map(|v| ((b as f64 + 0.5) * f64::from(PROFILE_BIN), v)))
                    .collect()
            };
            let mut curves: Vec<Curve> = vec![
                ("classic AO (traced)".into(), BLACK, false, line(&|i| c.references[1][i])),
                ("obscurance integral (traced)".into(), RGBColor(110, 110, 110), true, line(&|i| c.references[0][i])),
            ];
            for run in &c.runs {
                curves.push((run.method.title().into(), method_colour(run.method), false, line(&|i| f64::from(run.converged[i]))));
            }
            panel(area, object.name, 0.0..f64::from(2.0 * c.settings.radius), "distance from contact (m)", &curves, k == 0)?;
        }
        Ok(())
    })
}

/// `angle.png`: per point, each method's converged value against the camera's elevation, with the point's
/// reference.
pub fn angle(path: &Path, a: &AngleCase, adapter: &str) -> Result<()> {
    draw_png(path, (1200, 760), |root| {
        let (title, body) = root.split_vertically(30);
        title.titled(&format!("Converged AO at fixed points against the camera's elevation. {adapter}"), ("sans-serif", 13)).map_err(plot_error)?;
        let x = f64::from(a.elevations.first().copied().unwrap_or(0.0))..f64::from(a.elevations.last().copied().unwrap_or(90.0));
        for (k, area) in body.split_evenly((2, 2)).iter().enumerate() {
            let Some((name, _)) = a.points.get(k) else { continue };
            let reference = a.reference[k].0;
            let mut curves: Vec<Curve> = vec![("classic AO (traced)".into(), BLACK, true, vec![(x.start, reference), (x.end, reference)])];
            for (method, per_pose) in &a.values {
                let points = per_pose.iter().enumerate().filter_map(|(pose, v)| v[k].map(|v| (f64::from(a.elevations[pose]), f64::from(v)))).collect();
                curves.push((method.title().into(), method_colour(*method), false, points));
            }
            panel(area, name, x.clone(), "camera elevation (degrees)", &curves, k == 0)?;
        }
        Ok(())
    })
}
