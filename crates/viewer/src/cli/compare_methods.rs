//! `compare-methods`: the talk's two comparison cases (contact shadows, viewing angle) for every method on
//! scenes the tool generates, written as plots, images, CSV files and `comparison.md` (`measure::methods`).

use std::path::PathBuf;

use anyhow::Result;
use ao_core::gpu::GpuContext;
use ao_core::Method;

use super::args::spp_range;
use crate::gpu::render::Renderer;
use crate::measure::methods::{self, CaseSettings};

#[derive(clap::Args, Debug)]
pub struct CompareMethodsArgs {
    /// Folder for contact.png, angle.png, contact-<method>.png, contact.csv, angle.csv and comparison.md.
    #[arg(long, default_value = "compare-methods")]
    pub out: PathBuf,
    /// Size of every view.
    #[arg(long, default_value = "640x360", value_parser = super::args::parse_size)]
    pub size: (u32, u32),
    /// Rays per pixel of the contact case's references, at least 2 (the viewing-angle points take 64 times
    /// as many).
    #[arg(long, default_value_t = 256, value_parser = spp_range())]
    pub spp: u32,
    /// The AO radius every method uses, metres.
    #[arg(long, default_value_t = 0.5)]
    pub radius: f32,
    /// The methods compared (comma-separated).
    #[arg(long, value_delimiter = ',', default_values_t = Method::ALL, value_parser = super::args::method_parser())]
    pub methods: Vec<Method>,
}

pub fn run(args: &CompareMethodsArgs) -> Result<()> {
    let settings = CaseSettings { size: args.size, spp: args.spp, radius: args.radius };
    ao_core::AoParams::scaled_to(args.radius).validate()?;
    let ctx = GpuContext::new_headless()?;
    crate::measure::session::check_size(&ctx, args.size, &ao_core::AoParams::default())?;
    let adapter = ctx.adapter_description();
    let mut renderer = Renderer::new(ctx)?;
    let progress = super::args::show_progress();
    let contact = methods::contact_case(&mut renderer, settings, &args.methods, progress)?;
    let angle = methods::angle_case(&mut renderer, settings, &args.methods, &methods::ELEVATIONS, progress)?;
    let summary = crate::measure::method_reports::write_reports(&args.out, &contact, &angle, &adapter)?;
    println!(
        "{}",
        serde_json::json!({"out": args.out.display().to_string(), "adapter": adapter, "size": [args.size.0, args.size.1], "spp": settings.spp, "radius": settings.radius, "results": summary})
    );
    Ok(())
}
