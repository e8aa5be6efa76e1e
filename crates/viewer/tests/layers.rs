//! The viewer crate's layers import one way (see `src/lib.rs`): each module uses only its own layer and
//! the layers below, the window and the command line do not use each other, no two modules of a layer use
//! each other in a circle, and the libraries that belong to one layer (egui and winit to the window, clap to
//! the command line, wgpu to the GPU frame and above) appear nowhere else. Reads the sources as text: no
//! build or GPU needed.

// Helpers outside #[test] functions unwrap too (clippy.toml allows it inside them): a panic is the report.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Layers from the bottom; the two at the same rank are siblings.
const LAYERS: [(&str, u32); 6] = [("model", 0), ("files", 1), ("gpu", 2), ("measure", 3), ("window", 4), ("cli", 4)];

fn rank(layer: &str) -> Option<u32> {
    LAYERS.iter().find(|(name, _)| *name == layer).map(|(_, r)| *r)
}

fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            sources(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The code of a file without its comments (line comments, doc comments, and block comments).
fn code(text: &str) -> String {
    let mut out = String::new();
    let mut rest = text;
    while !rest.is_empty() {
        if let Some(after) = rest.strip_prefix("//") {
            rest = after.find('\n').map_or("", |i| &after[i..]);
        } else if let Some(after) = rest.strip_prefix("/*") {
            rest = after.find("*/").map_or("", |i| &after[i + 2..]);
        } else {
            let c = rest.chars().next().unwrap();
            out.push(c);
            rest = &rest[c.len_utf8()..];
        }
    }
    out
}

/// Every `crate::a::b` path in `code`, with `use crate::{a::b, c::d}` groups expanded, as (a, b).
fn crate_paths(code: &str) -> Vec<(String, String)> {
    let mut paths = Vec::new();
    let mut rest = code;
    while let Some(i) = rest.find("crate::") {
        rest = &rest[i + "crate::".len()..];
        let items: Vec<String> = if let Some(group) = rest.strip_prefix('{') {
            let end = group.find('}').unwrap_or(group.len());
            group[..end].split(',').map(|s| s.trim().to_string()).collect()
        } else {
            vec![rest.chars().take_while(|c| c.is_alphanumeric() || *c == '_' || *c == ':').collect()]
        };
        for item in items {
            let mut parts = item.split("::").map(str::trim).filter(|p| !p.is_empty());
            if let Some(layer) = parts.next() {
                paths.push((layer.to_string(), parts.next().unwrap_or("").to_string()));
            }
        }
    }
    paths
}

/// Whether `code` names the crate `name` as a path root (`name::` or `use name`).
fn uses_crate(code: &str, name: &str) -> bool {
    code.match_indices(name).any(|(i, _)| {
        let before = code[..i].chars().last();
        let after = &code[i + name.len()..];
        let starts = before.is_none_or(|c| !(c.is_alphanumeric() || c == '_' || c == ':'));
        starts && (after.starts_with("::") || after.starts_with(';'))
    })
}

struct Module {
    layer: String,
    name: String,
    code: String,
}

fn modules() -> Vec<Module> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    sources(&src, &mut files);
    files
        .into_iter()
        .filter_map(|path| {
            let rel = path.strip_prefix(&src).unwrap();
            let parts: Vec<String> = rel.iter().map(|p| p.to_string_lossy().into_owned()).collect();
            // lib.rs and main.rs sit above every layer.
            (parts.len() == 2).then(|| Module {
                layer: parts[0].clone(),
                name: parts[1].trim_end_matches(".rs").to_string(),
                code: code(&std::fs::read_to_string(&path).unwrap()),
            })
        })
        .collect()
}

/// Every violation of the layering in `modules`, one line each.
fn violations(modules: &[Module]) -> Vec<String> {
    let mut found = Vec::new();
    let mut edges: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for m in modules {
        let here = format!("{}/{}", m.layer, m.name);
        let Some(own) = rank(&m.layer) else {
            found.push(format!("{here}: folder '{}' is not a layer ({LAYERS:?})", m.layer));
            continue;
        };
        for (layer, module) in crate_paths(&m.code) {
            let Some(theirs) = rank(&layer) else {
                found.push(format!("{here} uses crate::{layer}, which is not in a layer"));
                continue;
            };
            if layer == m.layer {
                if !module.is_empty() && module != m.name && module != "*" {
                    edges.entry(m.name.clone()).or_default().insert(module);
                }
            } else if theirs >= own {
                found.push(format!("{here} uses crate::{layer}::{module}: {} may use only the layers below it", m.layer));
            }
        }
        for (library, allowed) in [
            ("egui", &["window"][..]),
            ("egui_wgpu", &["window"]),
            ("egui_winit", &["window"]),
            ("winit", &["window"]),
            ("clap", &["cli"]),
            ("wgpu", &["gpu", "measure", "window", "cli"]),
        ] {
            if uses_crate(&m.code, library) && !allowed.contains(&m.layer.as_str()) {
                found.push(format!("{here} uses {library}, which belongs to {allowed:?}"));
            }
        }
    }
    // Circles inside a layer (module a uses b and b uses a, directly or through others).
    for m in modules {
        let mut stack = vec![m.name.clone()];
        let mut seen = BTreeSet::new();
        while let Some(next) = stack.pop() {
            for to in edges.get(&next).into_iter().flatten() {
                let same_layer = modules.iter().any(|o| o.layer == m.layer && &o.name == to);
                if !same_layer {
                    continue;
                }
                if *to == m.name {
                    found.push(format!("{}/{} is part of a circle of imports inside its layer", m.layer, m.name));
                    stack.clear();
                    break;
                }
                if seen.insert(to.clone()) {
                    stack.push(to.clone());
                }
            }
        }
    }
    found
}

#[test]
fn layers_import_one_way() {
    let modules = modules();
    assert!(modules.len() > 15, "found only {} modules: is the source tree where this test looks?", modules.len());
    let found = violations(&modules);
    assert!(found.is_empty(), "the layers are crossed:\n{}", found.join("\n"));
}

/// The check itself can fail: an upward import, a sideways one, a circle and a library out of place are
/// each reported.
#[test]
fn the_check_reports_each_kind_of_crossing() {
    let module = |layer: &str, name: &str, code: &str| Module { layer: layer.into(), name: name.into(), code: code.into() };
    let bad = [
        module("model", "scene", "use crate::gpu::render::Renderer;"),
        module("window", "viewer", "use crate::{cli::run, model::scene::Scene};"),
        module("model", "camera", "use crate::model::bounds::Bounds;"),
        module("model", "bounds", "fn f() { crate::model::camera::Camera::default(); }"),
        module("files", "output", "use clap::Parser;"),
        module("model", "view", "fn f(d: &wgpu::Device) {}"),
    ];
    let found = violations(&bad);
    for expected in [
        "model/scene uses crate::gpu",
        "window/viewer uses crate::cli",
        "model/camera is part of a circle",
        "model/bounds is part of a circle",
        "files/output uses clap",
        "model/view uses wgpu",
    ] {
        assert!(found.iter().any(|f| f.contains(expected)), "not reported: {expected}\n{}", found.join("\n"));
    }
    // Comments do not count.
    assert!(violations(&[module("model", "scene", &code("// see crate::gpu::render\n/* crate::cli */ fn f() {}"))]).is_empty());
}

/// Rooms one can hold in mind: no Rust source in the workspace and no shader is over 600 lines.
#[test]
fn no_source_file_is_over_600_lines() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut files = Vec::new();
    sources(&root.join("crates"), &mut files);
    for dir in [root.join("shaders"), root.join("crates/ao-core/shaders")] {
        files.extend(std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).filter(|p| p.extension().is_some_and(|e| e == "wgsl")));
    }
    assert!(files.len() > 50, "found only {} sources", files.len());
    let long: Vec<String> = files
        .iter()
        .filter_map(|p| {
            let lines = std::fs::read_to_string(p).unwrap().lines().count();
            (lines > 600).then(|| format!("{} ({lines} lines)", p.display()))
        })
        .collect();
    assert!(long.is_empty(), "over 600 lines: {long:?}");
}
