//! Every WGSL file is parsed and validated by naga (no GPU needed), and the uniform's layout is checked
//! against the Rust struct.

// Helpers outside #[test] functions unwrap too (clippy.toml allows it inside them): a panic is the report.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use ao_core::gpu::{shaders, uniform_layout};

fn shader_dir() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shaders")
}

fn validate(name: &str, source: &str) -> naga::Module {
    let module = naga::front::wgsl::parse_str(source).unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(source)));
    naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::default())
        .validate(&module)
        .unwrap_or_else(|e| panic!("{name}: {e:?}"));
    module
}

#[test]
fn every_wgsl_file_validates() {
    let mut count = 0;
    for entry in std::fs::read_dir(shader_dir()).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().and_then(|e| e.to_str()) != Some("wgsl") {
            continue;
        }
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        let source = std::fs::read_to_string(&path).unwrap();
        // Pass shaders are compiled after common.wgsl, which declares no bindings; validate them the same way.
        let composed = if name == "common.wgsl" { source } else { shaders::compose(&source) };
        validate(&name, &composed);
        count += 1;
    }
    assert!(count >= 3, "found only {count} shaders in {:?}", shader_dir());
}

#[test]
fn uniform_layout_matches_wgsl() {
    let module = validate("ao_estimate.wgsl", &shaders::compose(shaders::AO_ESTIMATE));
    let (ty, size) = module
        .types
        .iter()
        .find_map(|(_, t)| match (&t.name, &t.inner) {
            (Some(n), naga::TypeInner::Struct { members, span }) if n == "AoUniform" => Some((members.clone(), *span)),
            _ => None,
        })
        .expect("AoUniform in WGSL");
    let (rust_fields, rust_size) = uniform_layout();
    assert_eq!(size as usize, rust_size, "AoUniform size: WGSL {size}, Rust {rust_size}");
    for (name, offset) in &rust_fields {
        let member = ty.iter().find(|m| m.name.as_deref() == Some(name)).unwrap_or_else(|| panic!("WGSL lacks {name}"));
        assert_eq!(member.offset as usize, *offset, "offset of {name}");
    }
    let named_in_wgsl = ty.iter().filter(|m| !m.name.as_deref().unwrap_or("_").starts_with('_')).count();
    assert_eq!(named_in_wgsl, rust_fields.len(), "WGSL and Rust name different sets of fields");
}
