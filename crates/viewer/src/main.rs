//! `ao-viewer`: see `ao-viewer --help`.

use clap::Parser;

fn main() {
    let args = ao_viewer::cli::Cli::parse();
    match ao_viewer::cli::run(args) {
        Ok(code) => std::process::exit(code),
        Err(e) => {
            // One line, every context joined: "render: scene.glb: mesh 0 primitive 0: index 99 is out of range".
            let message = format!("{e:#}").replace('\n', " ");
            eprintln!("error: {message}");
            std::process::exit(1);
        }
    }
}
