//! The viewer crate's layers import one way (see `src/lib.rs`): each module uses only its own layer and
//! the layers below, the window and the command line do not use each other, no modules name each other in
//! a circle (every file at any depth, read for `crate::`, `super::` and `self::` paths with their groups
//! and for a child module named by its bare name), and the libraries that belong to one layer (egui and
//! winit to the window, clap to the command line, wgpu to the GPU frame and above) appear nowhere else.
//! Reads the sources as text: no build or GPU needed.

// Helpers outside #[test] functions unwrap too (clippy.toml allows it inside them): a panic is the report.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::collections::BTreeSet;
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

/// The code a module is built from, without its `#[cfg(test)]` part (tests sit at the end of a file, and
/// their `super::` is the file's own module).
fn without_tests(code: &str) -> &str {
    code.find("#[cfg(test)]").map_or(code, |i| &code[..i])
}

/// Whether `c` can be part of an identifier or a path.
fn path_char(c: char) -> bool {
    c.is_alphanumeric() || c == '_' || c == ':'
}

/// The paths of a `use` tree or path that starts at `text` (after its root's `::`): `a::b`,
/// `a::{b, c::{d}}`, as lists of segments.
fn tree(text: &str) -> Vec<Vec<String>> {
    fn skip(b: &[u8], i: &mut usize) {
        while *i < b.len() && (b[*i] as char).is_whitespace() {
            *i += 1;
        }
    }
    fn parse(s: &str, i: &mut usize) -> Vec<Vec<String>> {
        let b = s.as_bytes();
        let mut segments: Vec<String> = Vec::new();
        loop {
            skip(b, i);
            if *i < b.len() && b[*i] == b'{' {
                *i += 1;
                let mut out = Vec::new();
                loop {
                    for inner in parse(s, i) {
                        out.push(segments.iter().cloned().chain(inner).collect());
                    }
                    skip(b, i);
                    if *i < b.len() && b[*i] == b',' {
                        *i += 1;
                        skip(b, i);
                    }
                    if *i >= b.len() || b[*i] == b'}' {
                        *i += 1;
                        return out;
                    }
                }
            }
            let start = *i;
            while *i < b.len() && ((b[*i] as char).is_alphanumeric() || b[*i] == b'_' || b[*i] == b'*') {
                *i += 1;
            }
            if *i == start {
                return vec![segments];
            }
            segments.push(s[start..*i].to_string());
            if s[*i..].starts_with("::") {
                *i += 2;
            } else {
                return vec![segments];
            }
        }
    }
    parse(text, &mut 0)
}

/// Every path `code` of the module at `here` names from a root: `crate::`, `super::` (any number of them,
/// `self::super::` too) and `self::`, with `use` groups expanded, as full paths from the crate's root.
fn named_paths(code: &str, here: &[String]) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    for (i, _) in code.match_indices("::") {
        let before = &code[..i];
        let root = &before[before.rfind(|c: char| !path_char(c)).map_or(0, |j| j + 1)..];
        // Only the `::` right after the path's root words counts, not those later in the path.
        let words: Vec<&str> = root.split("::").collect();
        let mut base = match words[0] {
            "crate" => Vec::new(),
            "self" | "super" => here.to_vec(),
            _ => continue,
        };
        if !words.iter().enumerate().all(|(n, w)| *w == "super" || (n == 0 && (*w == "self" || *w == "crate"))) {
            continue;
        }
        if code[i + 2..].starts_with("super") {
            continue;
        }
        for _ in words.iter().filter(|w| **w == "super") {
            base.pop();
        }
        for segments in tree(&code[i + 2..]) {
            out.push(base.iter().cloned().chain(segments).collect());
        }
    }
    out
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

/// One source file: its module path from the crate's root (`["window", "viewer", "pin"]`; a `mod.rs` is
/// its folder's module), and its code without comments and tests.
struct Module {
    path: Vec<String>,
    code: String,
}

impl Module {
    fn new(path: &str, code: &str) -> Self {
        Self { path: path.split('/').filter(|p| !p.is_empty()).map(String::from).collect(), code: code.into() }
    }
    fn name(&self) -> String {
        self.path.join("/")
    }
    fn layer(&self) -> &str {
        self.path.first().map_or("", |l| l)
    }
}

/// Every source file of the crate whose sources are at `src`, `lib.rs` as the root module (path `[]`); a
/// binary's `main.rs` is a crate of its own and is left out.
fn modules_at(src: &Path) -> Vec<Module> {
    let mut files = Vec::new();
    sources(src, &mut files);
    files
        .into_iter()
        .filter_map(|path| {
            let rel = path.strip_prefix(src).unwrap();
            let mut parts: Vec<String> = rel.iter().map(|p| p.to_string_lossy().trim_end_matches(".rs").to_string()).collect();
            if parts.last().is_some_and(|p| p == "mod" || p == "lib") {
                parts.pop();
            }
            let code = code(&std::fs::read_to_string(&path).unwrap());
            (parts != ["main"]).then(|| Module { path: parts, code: without_tests(&code).to_string() })
        })
        .collect()
}

fn modules() -> Vec<Module> {
    modules_at(&Path::new(env!("CARGO_MANIFEST_DIR")).join("src"))
}

/// The module of `modules` that `path` names: the one of its prefixes that is a module, the longest; an
/// item of the crate's root (`crate::Item`, a re-export) is the root's.
fn resolve(modules: &[Module], path: &[String]) -> Option<usize> {
    (0..=path.len()).rev().find_map(|n| modules.iter().position(|m| m.path[..] == path[..n]))
}

/// The modules each module names, by index: through `crate::`, `super::` and `self::` paths, and a child
/// module by its bare name (`child::f()` in its parent).
fn edges(modules: &[Module]) -> Vec<BTreeSet<usize>> {
    modules
        .iter()
        .enumerate()
        .map(|(here, m)| {
            let mut to: BTreeSet<usize> = named_paths(&m.code, &m.path).iter().filter_map(|p| resolve(modules, p)).collect();
            for (i, child) in modules.iter().enumerate() {
                if child.path.len() != m.path.len() + 1 || !child.path.starts_with(&m.path) {
                    continue;
                }
                let name = format!("{}::", child.path[m.path.len()]);
                if m.code.match_indices(&name).any(|(at, _)| m.code[..at].chars().last().is_none_or(|c| !path_char(c))) {
                    to.insert(i);
                }
            }
            to.remove(&here);
            to
        })
        .collect()
}

/// Every violation of the layering in `modules`, one line each.
fn violations(modules: &[Module]) -> Vec<String> {
    let mut found = Vec::new();
    // lib.rs sits above every layer.
    for m in modules.iter().filter(|m| !m.path.is_empty()) {
        let here = m.name();
        let Some(own) = rank(m.layer()) else {
            found.push(format!("{here}: folder '{}' is not a layer ({LAYERS:?})", m.layer()));
            continue;
        };
        for path in named_paths(&m.code, &m.path) {
            let Some(layer) = path.first() else { continue };
            match rank(layer) {
                None => found.push(format!("{here} uses crate::{}, which is not in a layer", path.join("::"))),
                Some(theirs) if layer != m.layer() && theirs >= own => {
                    found.push(format!("{here} uses crate::{}: {} may use only the layers below it", path.join("::"), m.layer()));
                }
                Some(_) => {}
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
            if uses_crate(&m.code, library) && !allowed.contains(&m.layer()) {
                found.push(format!("{here} uses {library}, which belongs to {allowed:?}"));
            }
        }
    }
    found.extend(circles(modules));
    found
}

/// Every module of `modules` that reaches itself through the modules it names, at any depth (a parent that
/// names its child and a child that names its parent make a circle too, and so does an item used through
/// the root's re-export, since the root names the module that holds it).
fn circles(modules: &[Module]) -> Vec<String> {
    let mut found = Vec::new();
    let to = edges(modules);
    for (start, m) in modules.iter().enumerate() {
        let mut stack: Vec<usize> = to[start].iter().copied().collect();
        let mut seen = BTreeSet::new();
        while let Some(next) = stack.pop() {
            if next == start {
                let name = if m.path.is_empty() { "lib".to_string() } else { m.name() };
                found.push(format!("{name} is part of a circle of imports"));
                break;
            }
            if seen.insert(next) {
                stack.extend(to[next].iter().copied());
            }
        }
    }
    found
}

#[test]
fn layers_import_one_way() {
    let modules = modules();
    assert!(modules.len() > 15, "found only {} modules: is the source tree where this test looks?", modules.len());
    assert!(modules.iter().any(|m| m.path.len() == 3), "the files three levels deep are not read");
    let found = violations(&modules);
    assert!(found.is_empty(), "the layers are crossed:\n{}", found.join("\n"));
}

/// The check itself can fail: an upward import, a sideways one, a circle through `crate::` paths, through
/// `super::` ones, between a parent and its child named by its bare name, three levels deep, and a
/// library out of place are each reported; comments and tests are not read.
#[test]
fn the_check_reports_each_kind_of_crossing() {
    let bad = [
        Module::new("model/scene", "use crate::gpu::render::Renderer;"),
        Module::new("window/viewer", "use crate::{cli::run, model::{scene::Scene, camera::Camera}};"),
        Module::new("model/camera", "use crate::model::bounds::Bounds;"),
        Module::new("model/bounds", "fn f() { crate::model::camera::Camera::default(); }"),
        Module::new("model/gltf_io", "use super::gltf_data::Views;"),
        Module::new("model/gltf_data", "use super::{io, gltf_io::read_uri};"),
        Module::new("model/io", ""),
        Module::new("window/panel", "fn f() { part::g(); }"),
        Module::new("window/panel/part", "use super::super::panel::Thing;"),
        Module::new("window/deep", ""),
        Module::new("window/deep/inner", ""),
        Module::new("window/deep/inner/a", "use self::super::b::B;"),
        Module::new("window/deep/inner/b", "use crate::window::deep::inner::a::A;"),
        Module::new("files/output", "use clap::Parser;"),
        Module::new("model/view", "fn f(d: &wgpu::Device) {}"),
    ];
    let found = violations(&bad);
    for expected in [
        "model/scene uses crate::gpu",
        "window/viewer uses crate::cli",
        "model/camera is part of a circle",
        "model/bounds is part of a circle",
        "model/gltf_io is part of a circle",
        "model/gltf_data is part of a circle",
        "window/panel is part of a circle",
        "window/panel/part is part of a circle",
        "window/deep/inner/a is part of a circle",
        "window/deep/inner/b is part of a circle",
        "files/output uses clap",
        "model/view uses wgpu",
    ] {
        assert!(found.iter().any(|f| f.contains(expected)), "not reported: {expected}\n{}", found.join("\n"));
    }
    for innocent in ["model/scene is part", "model/io is part", "window/viewer is part", "window/deep is part"] {
        assert!(!found.iter().any(|f| f.contains(innocent)), "reported: {innocent}\n{}", found.join("\n"));
    }
    let quiet = [
        Module::new("model/scene", &code("// see crate::gpu::render\n/* crate::cli */ fn f() {}")),
        Module::new("model/camera", without_tests("fn f() {}\n#[cfg(test)]\nmod tests { use crate::gpu::render; use super::*; }")),
    ];
    assert!(violations(&quiet).is_empty(), "{:?}", violations(&quiet));
}

/// ao-core has no layers, but no circles either: its modules, the crate's root among them, name each other
/// one way, and the root only re-exports (a module that used `crate::AoError` through it would close one).
#[test]
fn ao_core_has_no_circles() {
    let modules = modules_at(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../ao-core/src"));
    assert!(modules.len() > 30 && modules.iter().any(|m| m.path.is_empty()), "found only {} modules of ao-core", modules.len());
    let found = circles(&modules);
    assert!(found.is_empty(), "ao-core's modules import in a circle:\n{}", found.join("\n"));
}

/// The root counts: a module that uses an item through the root, which re-exports that module, is in a
/// circle; one that names the item by its own path is not.
#[test]
fn a_re_export_used_inside_the_crate_is_a_circle() {
    let root = "pub mod a; pub mod b; pub use a::Error; pub use b::Thing;";
    let bad = [Module::new("", root), Module::new("a", ""), Module::new("b", "use crate::{a, Error};")];
    let found = circles(&bad);
    assert!(found.iter().any(|f| f.starts_with("lib is part")) && found.iter().any(|f| f.starts_with("b is part")), "{found:?}");
    assert!(!found.iter().any(|f| f.starts_with("a is part")), "{found:?}");
    let good = [Module::new("", root), Module::new("a", ""), Module::new("b", "use crate::a::Error;")];
    assert!(circles(&good).is_empty(), "{:?}", circles(&good));
}

/// The window's state is in named parts (`window/viewer/parts.rs`): `Viewer` itself holds at most 20 fields,
/// each a part or a value of its own.
#[test]
fn the_viewer_holds_at_most_20_fields() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("src/window/viewer/mod.rs");
    let text = code(&std::fs::read_to_string(path).unwrap());
    let body = text.split("pub struct Viewer {").nth(1).and_then(|rest| rest.split("\n}").next()).expect("window/viewer/mod.rs declares no Viewer");
    let fields: Vec<&str> = body
        .lines()
        .filter_map(|l| l.strip_prefix("    "))
        .filter(|l| !l.starts_with(' '))
        .filter_map(|l| l.trim_start_matches("pub(crate) ").trim_start_matches("pub(super) ").trim_start_matches("pub ").split(':').next())
        .filter(|name| !name.is_empty() && name.chars().all(|c| c.is_ascii_lowercase() || c == '_'))
        .collect();
    assert!(fields.len() >= 5, "read only {fields:?} from Viewer");
    assert!(fields.len() <= 20, "Viewer holds {} fields: {fields:?}", fields.len());
}

/// No function takes so many arguments that clippy has to be told to allow it: a group of arguments that
/// travel together is a type (`measure::sweep::Shot`, `Renderer`'s `AoRequest`).
#[test]
fn no_function_is_allowed_too_many_arguments() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut files = Vec::new();
    sources(&root.join("crates"), &mut files);
    let allowed: Vec<String> = files
        .iter()
        .filter(|p| std::fs::read_to_string(p).unwrap().contains(concat!("clippy::", "too_many_arguments")))
        .map(|p| p.display().to_string())
        .collect();
    assert!(files.len() > 50 && allowed.is_empty(), "too_many_arguments allowed in {allowed:?}");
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
