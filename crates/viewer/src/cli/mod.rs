//! The command line: its arguments, and one file per command. Without a subcommand `main` opens the
//! viewer window; every command works headless.

pub mod args;
pub mod bench;
pub mod compare;
pub mod compare_methods;
pub mod export_builtin;
pub mod fit;
pub mod lit_truth;
pub mod render;
pub mod sweep;
pub mod truth;
pub mod video;

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};

use crate::gpu::render::View;
use args::{method_parser, view_parser};
pub use args::{parse_size, SceneArgs};

#[derive(Parser, Debug)]
#[command(name = "ao-viewer", version, about = "Alchemy screen-space ambient obscurance: view, tune, render, measure")]
#[command(args_conflicts_with_subcommands = true)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
    /// Without a subcommand: open the viewer window.
    #[command(flatten)]
    pub open: OpenArgs,
}

/// Options of the viewer window.
#[derive(clap::Args, Debug, Clone)]
pub struct OpenArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Window size (the 3-D view gets what the side panel leaves).
    #[arg(long, default_value = "1280x720", value_parser = parse_size)]
    pub size: (u32, u32),
    #[arg(long, default_value = "lit", value_parser = view_parser())]
    pub view: View,
    /// Open with the view split: `--view` left of the divider, this view right of it.
    #[arg(long, value_name = "VIEW", value_parser = view_parser())]
    pub split: Option<View>,
    /// With the view split, render the right of the divider with this method and the parameters it shares
    /// with the live one. Without `--split`, splits `--view` with itself.
    #[arg(long, value_name = "METHOD", value_parser = method_parser())]
    pub split_method: Option<ao_core::Method>,
    /// Save a screenshot of the 3-D view after `--frames` frames, then exit.
    #[arg(long, value_name = "OUT.png")]
    pub screenshot: Option<PathBuf>,
    /// Frames to render before `--screenshot` is taken.
    #[arg(long, default_value_t = 3)]
    pub frames: u32,
    /// Folder the window's screenshots (F12) go to [default: the pictures folder's `ao-viewer`
    /// (XDG_PICTURES_DIR or ~/Pictures), else `screenshots` in the configuration folder].
    #[arg(long, value_name = "DIR")]
    pub screenshots: Option<PathBuf>,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Render one view of a scene to a PNG or EXR file and print a JSON line describing it.
    Render(render::RenderArgs),
    /// Write a generated scene (the built-in one, or the animated sliding box) as a binary glTF file.
    ExportBuiltin {
        /// Output path, ending in .glb.
        out: PathBuf,
        /// Which generated scene to write.
        #[arg(long, value_enum, default_value_t)]
        scene: export_builtin::Generated,
    },
    /// Time each AO pass at 1280x720 on the built-in scene over a range of settings.
    Bench(bench::BenchArgs),
    /// Ray-trace a reference for a view (the Alchemy obscurance integral with exact visibility, or classic
    /// AO) and measure the screen-space estimate against it.
    Truth(truth::TruthArgs),
    /// Ray-trace the lit frame (the environment's light on each pixel's material with true visibility
    /// within the radius, no sun) and measure every method's lit frame against it, with the error split
    /// into the shading's own approximations and what no scalar AO can fix.
    LitTruth(lit_truth::LitTruthArgs),
    /// The speed/accuracy trade over samples, filter width, shader LOD and resolution scale, against both
    /// ray-traced references: trade.csv, trade.md and trade.png in --out.
    Sweep(sweep::SweepArgs),
    /// Under a time budget, fit samples, filter width, sigma, contrast and radius to a ray-traced reference of
    /// the view; print the best parameters and optionally save them as a preset.
    Fit(fit::FitArgs),
    /// Compare two images (PNG or EXR): print the numbers as one JSON line, optionally write a difference
    /// heat map. Exit 0 when the RMSE is within the threshold, 1 when it is not, 2 on bad input.
    Compare(compare::CompareArgs),
    /// The talk's comparison of methods on scenes the tool generates: contact shadows (AO profiles beside
    /// resting and hovering objects) and viewing angle (fixed points from grazing to overhead), for Alchemy,
    /// VO, HBAO and GTAO against ray-traced references; plots, images, CSV and comparison.md in --out.
    CompareMethods(compare_methods::CompareMethodsArgs),
    /// Render every frame of a camera path (frame files in --out, a JSON line per frame, a summary with the
    /// flicker between frames), with or without accumulation over frames.
    Video(video::VideoArgs),
}

/// Runs a command; returns the process exit code (errors are returned, and exit 1 in `main`). Without a
/// command `main` opens the window.
pub fn run(command: Command) -> Result<i32> {
    match command {
        Command::Render(args) if args.from.is_none() && args.scene.presets.len() > 1 => render::contact_sheet(&args).context("render").map(|_| 0),
        Command::Render(args) => render::run(&args).context("render").map(|_| 0),
        Command::ExportBuiltin { out, scene } => export_builtin::run(&out, scene).map(|_| 0),
        Command::Bench(args) => bench::run(&args).context("bench").map(|_| 0),
        Command::Compare(args) => Ok(compare::run(&args)),
        Command::Truth(args) => truth::run(&args).context("truth").map(|_| 0),
        Command::LitTruth(args) => lit_truth::run(&args).context("lit-truth").map(|_| 0),
        Command::Sweep(args) => sweep::run(&args).context("sweep").map(|_| 0),
        Command::Fit(args) => fit::run(&args).context("fit").map(|_| 0),
        Command::CompareMethods(args) => compare_methods::run(&args).context("compare-methods").map(|_| 0),
        Command::Video(args) => video::run(&args).context("video").map(|_| 0),
    }
}
