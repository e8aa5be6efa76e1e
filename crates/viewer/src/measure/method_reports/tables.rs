//! The comparison's numbers: `contact.csv`, `angle.csv`, and `comparison.md` with the tables.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::Result;
use ao_core::Method;
use serde_json::json;

use crate::files::output::write_atomic;
use crate::measure::methods::{rmse_over, AngleCase, ContactCase, CONVERGED_READS, PROFILE_BIN, VIEW_ELEVATION};

/// A mean per distance bin (`None`: no pixel in it).
type Profile = Vec<Option<f64>>;

/// Writes the CSV files and `comparison.md` into `dir` and returns the figures as JSON.
pub fn write(dir: &Path, contact: &ContactCase, angle: &AngleCase, adapter: &str) -> Result<serde_json::Value> {
    write_atomic(&dir.join("contact.csv"), contact_csv(contact).as_bytes())?;
    write_atomic(&dir.join("angle.csv"), angle_csv(angle).as_bytes())?;
    let (md, summary) = report(contact, angle, adapter);
    write_atomic(&dir.join("comparison.md"), md.as_bytes())?;
    Ok(summary)
}

fn contact_csv(c: &ContactCase) -> String {
    let bins = c.bins();
    let mut text = String::from("object,distance_m,reference_obscurance,reference_ao");
    for run in &c.runs {
        let _ = write!(text, ",{}_converged,{}_default", run.method, run.method);
    }
    text.push('\n');
    for (k, o) in c.objects.iter().enumerate() {
        let refs: Vec<Vec<Option<f64>>> = (0..2).map(|r| c.profile(k, &|i| c.references[r][i], bins, PROFILE_BIN)).collect();
        let runs: Vec<(Profile, Profile)> = c
            .runs
            .iter()
            .map(|run| (c.profile(k, &|i| f64::from(run.converged[i]), bins, PROFILE_BIN), c.profile(k, &|i| f64::from(run.default[i]), bins, PROFILE_BIN)))
            .collect();
        for b in 0..bins {
            let cell = |v: Option<f64>| v.map(|v| format!("{v:.4}")).unwrap_or_default();
            let _ = write!(text, "{},{:.3},{},{}", o.name, (b as f32 + 0.5) * PROFILE_BIN, cell(refs[0][b]), cell(refs[1][b]));
            for (conv, def) in &runs {
                let _ = write!(text, ",{},{}", cell(conv[b]), cell(def[b]));
            }
            text.push('\n');
        }
    }
    text
}

fn angle_csv(a: &AngleCase) -> String {
    let mut text = String::from("point,method,elevation_deg,value,reference_at_pixel,reference_at_point,reference_std_error\n");
    for (method, per_pose) in &a.values {
        for (pose, values) in per_pose.iter().enumerate() {
            for (k, (name, _)) in a.points.iter().enumerate() {
                let value = values[k].map(|v| format!("{v:.4}")).unwrap_or_default();
                let at_pixel = a.at_pixel[pose][k].map(|v| format!("{v:.4}")).unwrap_or_default();
                let _ = writeln!(text, "{name},{method},{},{value},{at_pixel},{:.4},{:.4}", a.elevations[pose], a.reference[k].0, a.reference[k].1);
            }
        }
    }
    text
}

fn report(c: &ContactCase, a: &AngleCase, adapter: &str) -> (String, serde_json::Value) {
    let methods: Vec<Method> = c.runs.iter().map(|r| r.method).collect();
    let header = |first: &str| {
        let mut h = format!("| {first} |");
        let mut rule = String::from("|---|");
        for m in &methods {
            let _ = write!(h, " {} |", m.title());
            rule.push_str("---|");
        }
        format!("{h}\n{rule}\n")
    };
    let (w, h) = c.settings.size;
    let mut md = format!(
        "# Methods compared\n\nAdapter: {adapter}. Views {w}x{h}; radius {} m and contrast 1 for every method. Converged: {} depth reads (HBAO 16 directions, GTAO 8 slices: 32 steps a direction), unfiltered. Default: 12 reads with the default filter. References: {} rays per pixel (noise RMSE {:.4} obscurance, {:.4} classic AO).\n\n",
        c.settings.radius,
        CONVERGED_READS,
        c.settings.spp,
        c.reference_noise[0],
        c.reference_noise[1]
    );
    // Contact region.
    md.push_str(&format!("## Contact shadows: RMSE against classic AO within r of the contact (converged / default)\n\n{}", header("object")));
    let mut contact_json = Vec::new();
    for (k, o) in c.objects.iter().enumerate() {
        let _ = write!(md, "| {} ({} px) |", o.name, c.contact_region(k).count());
        for run in &c.runs {
            let conv = rmse_over(&run.converged, &c.references[1], c.contact_region(k));
            let def = rmse_over(&run.default, &c.references[1], c.contact_region(k));
            let _ = write!(md, " {conv:.3} / {def:.3} |");
            contact_json.push(json!({"object": o.name, "method": run.method.as_str(), "rmse_ao_converged": conv, "rmse_ao_default": def}));
        }
        md.push('\n');
    }
    // Whole view.
    md.push_str(&format!("\n## The whole contact view (geometry pixels)\n\n{}", header("")));
    let all = || c.mask.iter().enumerate().filter(|(_, m)| **m).map(|(i, _)| i);
    let mut view_json = Vec::new();
    for (label, reference, pick) in [
        ("RMSE vs classic AO, converged", 1usize, true),
        ("RMSE vs classic AO, default", 1, false),
        ("RMSE vs obscurance integral, converged", 0, true),
        ("RMSE vs obscurance integral, default", 0, false),
    ] {
        let _ = write!(md, "| {label} |");
        for run in &c.runs {
            let image = if pick { &run.converged } else { &run.default };
            let e = rmse_over(image, &c.references[reference], all());
            let _ = write!(md, " {e:.3} |");
            view_json.push(json!({"what": label, "method": run.method.as_str(), "rmse": e}));
        }
        md.push('\n');
    }
    let _ = write!(md, "| AO ms at the default, {w}x{h} |");
    for run in &c.runs {
        let _ = write!(md, " {:.1} |", run.ms);
    }
    md.push('\n');
    let angle_json = angle_tables(&mut md, a, &methods, &header);
    let corner_view: Vec<serde_json::Value> = a.view_rmse.iter().map(|(m, e)| json!({"method": m.as_str(), "rmse_ao_converged": e})).collect();
    let summary = json!({"contact_region": contact_json, "contact_view": view_json, "viewing_angle": angle_json, "corner_view": corner_view,
        "ms": c.runs.iter().map(|r| json!({"method": r.method.as_str(), "ms": r.ms})).collect::<Vec<_>>()});
    (md, summary)
}

/// The viewing-angle tables, appended to `md`; returns their figures as JSON.
fn angle_tables(md: &mut String, a: &AngleCase, methods: &[Method], header: &dyn Fn(&str) -> String) -> Vec<serde_json::Value> {
    let _ = write!(
        *md,
        "\n## Viewing angle: converged value across {} poses from {}° to {}° (mean; spread = max - min; RMSE against classic AO traced at each pose's pixel)\n\nThe first column gives classic AO at the point itself and, in brackets, the spread of the reference at the pixels standing for it (their footprints differ by pose): a method's spread beyond that is view dependence.\n\n",
        a.elevations.len(),
        a.elevations.first().copied().unwrap_or_default(),
        a.elevations.last().copied().unwrap_or_default()
    );
    md.push_str(&header("point (classic AO)"));
    let mut angle_json = Vec::new();
    for (k, (name, _)) in a.points.iter().enumerate() {
        let (r, se) = a.reference[k];
        let _ = write!(*md, "| {name}: {r:.3} ± {se:.3} (spread {:.3}) |", a.reference_spread(k));
        for m in methods {
            match a.stats(*m, k) {
                Some(s) => {
                    let _ = write!(*md, " {:.3}; {:.3}; {:.3} |", s.mean, s.spread, s.rmse);
                    angle_json.push(json!({"point": name, "method": m.as_str(), "reference": r, "stats": s}));
                }
                None => md.push_str(" - |"),
            }
        }
        md.push('\n');
    }
    let _ = write!(
        *md,
        "\nThe whole view of this scene from {}° (RMSE of the converged AO against classic AO; reference noise {:.4}):\n\n{}| RMSE |",
        VIEW_ELEVATION,
        a.view_noise,
        header("")
    );
    for (_, e) in &a.view_rmse {
        let _ = write!(*md, " {e:.3} |");
    }
    let _ = write!(*md, "\n\nHow converged the converged values are: the change of the points' values from {} to {} reads over the points and poses, RMS and largest:\n\n{}| RMS; largest change |", CONVERGED_READS / 2, CONVERGED_READS, header(""));
    for (_, rms, largest) in &a.convergence {
        let _ = write!(*md, " {rms:.4}; {largest:.4} |");
    }
    md.push('\n');
    angle_json
}
