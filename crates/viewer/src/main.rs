//! `ao-viewer`: see `ao-viewer --help`. With a subcommand the command line runs it; without one the window
//! opens.

use ao_viewer::cli::{self, Cli};
use ao_viewer::window::app;
use ao_viewer::window::viewer::WindowOptions;
use clap::Parser;

fn main() {
    let args = Cli::parse();
    let result = match args.command {
        Some(command) => cli::run(command),
        None => {
            let open = args.open;
            let options = WindowOptions { scene: open.scene.spec(), size: open.size, view: open.view, screenshot: open.screenshot, frames: open.frames };
            app::run(options).map(|_| 0)
        }
    };
    match result {
        Ok(code) => std::process::exit(code),
        Err(e) => {
            // One line, every context joined: "render: scene.glb: mesh 0 primitive 0: index 99 is out of range".
            let message = format!("{e:#}").replace('\n', " ");
            eprintln!("error: {message}");
            std::process::exit(1);
        }
    }
}
