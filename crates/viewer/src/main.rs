//! `ao-viewer`: see `ao-viewer --help`. With a subcommand the command line runs it; without one the window
//! opens.

use ao_viewer::cli::{self, Cli};
use ao_viewer::model::view::ViewSpec;
use ao_viewer::window::app;
use ao_viewer::window::viewer::WindowOptions;
use clap::Parser;

fn main() {
    let args = Cli::parse();
    let result = match args.command {
        Some(command) => {
            // Mesa's Vulkan device-selection layer looks for a desktop session to pick the GPU that drives
            // it and, without one, prints "XDG_RUNTIME_DIR is invalid" twice. Headless there is no display
            // to match, so the layer has nothing to choose: it is turned off unless the user set it. (Set
            // here, before any thread or GPU instance exists.)
            if std::env::var_os("NODEVICE_SELECT").is_none() {
                std::env::set_var("NODEVICE_SELECT", "1");
            }
            cli::run(command)
        }
        None => {
            let open = args.open;
            let view = match (open.split, open.split_method) {
                (Some(right), _) => ViewSpec { left: open.view, right, split: Some(0.5) },
                (None, Some(_)) => ViewSpec { left: open.view, right: open.view, split: Some(0.5) },
                (None, None) => ViewSpec::single(open.view),
            };
            let options = WindowOptions {
                scene: open.scene.spec(),
                size: open.size,
                view,
                right_method: open.split_method,
                screenshot: open.screenshot,
                frames: open.frames,
                screenshot_dir: open.screenshots,
            };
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
