//! The method comparison's files (`ao-viewer compare-methods`): each method's AO images, the profiles and
//! angle plots, and the tables, from the cases `measure::methods` measured.

mod plots;
mod tables;

use anyhow::{Context, Result};

use crate::measure::methods::{AngleCase, ContactCase};

/// Writes the comparison's files into `dir`: `contact.png` (profiles), `contact.csv`, `contact-<method>.png`
/// (each method's default AO), `contact-reference.png`, `contact-strips.png` (the objects' rows of the
/// classic-AO reference, then of each method's converged AO, stacked), `angle.png`, `angle.csv` and
/// `comparison.md` (the tables), and returns the tables' figures as JSON.
pub fn write_reports(dir: &std::path::Path, contact: &ContactCase, angle: &AngleCase, adapter: &str) -> Result<serde_json::Value> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let (w, h) = contact.settings.size;
    for run in &contact.runs {
        write_grey(&dir.join(format!("contact-{}.png", run.method)), w, h, &run.default)?;
    }
    let reference: Vec<f32> = contact.references[1].iter().map(|v| *v as f32).collect();
    write_grey(&dir.join("contact-reference.png"), w, h, &reference)?;
    let (top, bottom) = contact.band;
    let rows = |image: &[f32]| image[(top * w) as usize..((bottom + 1) * w) as usize].to_vec();
    let mut strips = rows(&reference);
    for run in &contact.runs {
        strips.extend(std::iter::repeat_n(1.0, 4 * w as usize));
        strips.extend(rows(&run.converged));
    }
    write_grey(&dir.join("contact-strips.png"), w, strips.len() as u32 / w, &strips)?;
    plots::contact(&dir.join("contact.png"), contact, adapter)?;
    plots::angle(&dir.join("angle.png"), angle, adapter)?;
    let summary = tables::write(dir, contact, angle, adapter)?;
    Ok(summary)
}

fn write_grey(path: &std::path::Path, w: u32, h: u32, values: &[f32]) -> Result<()> {
    let image = crate::files::output::DisplayImage::grey(w, h, values);
    crate::files::output::write_atomic(path, &crate::files::output::png_bytes(&image, false, &[])?)
}
