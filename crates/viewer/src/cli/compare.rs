//! `compare`: two images' differences as one JSON line, and a heat map.

use std::path::PathBuf;

use anyhow::{Context, Result};
use serde_json::json;

use crate::files::output;

#[derive(clap::Args, Debug)]
pub struct CompareArgs {
    pub a: PathBuf,
    pub b: PathBuf,
    /// Write the difference heat map (PNG) here.
    #[arg(short, long, value_name = "DIFF.png")]
    pub out: Option<PathBuf>,
    /// Largest RMSE that still counts as the same image.
    #[arg(long, default_value_t = 0.0)]
    pub threshold: f64,
    /// Signed heat map (blue: B darker than A, red: B brighter) instead of absolute.
    #[arg(long)]
    pub signed: bool,
    /// Multiplies the differences in the heat map.
    #[arg(long, default_value_t = 1.0)]
    pub gain: f32,
}

/// `compare`: bad input is reported here and exits 2, so scripts can tell it from "the images differ".
pub(super) fn run(args: &CompareArgs) -> i32 {
    let result = (|| -> Result<(crate::files::compare::Metrics, bool)> {
        let a = crate::files::compare::load(&args.a)?;
        let b = crate::files::compare::load(&args.b)?;
        let metrics = crate::files::compare::compare(&a, &b, None).with_context(|| format!("{} and {}", args.a.display(), args.b.display()))?;
        if let Some(out) = &args.out {
            let image = crate::files::compare::heatmap(&a, &b, args.signed, args.gain)?;
            output::write_atomic(out, &output::png_bytes(&image, false, &[])?)?;
        }
        Ok((metrics, metrics.rmse > args.threshold))
    })();
    match result {
        Ok((m, differ)) => {
            let mut line = serde_json::to_value(m).unwrap_or_default();
            if let Some(map) = line.as_object_mut() {
                map.insert("size".into(), json!([m.width, m.height]));
                map.insert("threshold".into(), json!(args.threshold));
                map.insert("differ".into(), json!(differ));
                map.insert("a".into(), json!(args.a.display().to_string()));
                map.insert("b".into(), json!(args.b.display().to_string()));
            }
            println!("{line}");
            i32::from(differ)
        }
        Err(e) => {
            eprintln!("error: compare: {}", format!("{e:#}").replace('\n', " "));
            2
        }
    }
}
