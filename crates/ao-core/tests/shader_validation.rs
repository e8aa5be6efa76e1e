//! Every WGSL file is parsed and validated by naga (no GPU needed), and the uniform's layout is checked
//! against the Rust struct.

// Helpers outside #[test] functions unwrap too (clippy.toml allows it inside them): a panic is the report.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use ao_core::gpu::{shaders, uniform_layout};

/// The crate's own passes, and the viewer's G-buffer and shading in the workspace's `shaders/`.
fn shader_dirs() -> [std::path::PathBuf; 2] {
    let crate_dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    [crate_dir.join("shaders"), crate_dir.join("../../shaders")]
}

fn validate(name: &str, source: &str) -> naga::Module {
    let module = naga::front::wgsl::parse_str(source).unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(source)));
    naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::default())
        .validate(&module)
        .unwrap_or_else(|e| panic!("{name}: {e:?}"));
    module
}

/// The WGSL file `name` beside `path`.
fn sibling(path: &std::path::Path, name: &str) -> String {
    std::fs::read_to_string(path.with_file_name(name)).unwrap()
}

#[test]
fn every_wgsl_file_validates() {
    let mut count = 0;
    for entry in shader_dirs().iter().flat_map(|d| std::fs::read_dir(d).unwrap()) {
        let path = entry.unwrap().path();
        if path.extension().and_then(|e| e.to_str()) != Some("wgsl") {
            continue;
        }
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        let source = std::fs::read_to_string(&path).unwrap();
        // Pass shaders are compiled after the uniform and common.wgsl, which declares no bindings; validate
        // them the same way.
        // Estimators follow the estimate frame, which calls their `obscurance_sums` and `shape`; the frame alone is checked
        // with each of them.
        let composed = match name.as_str() {
            "common.wgsl" => shaders::compose(""),
            "temporal.wgsl" => shaders::compose_temporal(),
            "estimate.wgsl" => shaders::compose_estimate(ao_core::Method::Alchemy),
            n if n.starts_with("estimate_") => shaders::compose_estimator(&source),
            // `Ao`'s input and output passes stand alone; the normals pass follows the input's uniform.
            "input.wgsl" | "output.wgsl" | "probe.wgsl" => source.clone(),
            "normals.wgsl" => ao_core::gpu::ao::normals_source(),
            // The viewer's: the shading follows the lighting it shares with the see-through layer, which
            // follows the G-buffer's vertex stage and materials.
            "lighting.wgsl" => source.clone(),
            // The shading follows the views' constants, which the viewer generates from its declaration
            // of the views: its own test (`uniform_layout.rs`) validates it composed so.
            "shade.wgsl" => continue,
            "blend.wgsl" => format!("{}\n{}\n{source}", sibling(&path, "gbuffer.wgsl"), sibling(&path, "lighting.wgsl")),
            _ => shaders::compose(&source),
        };
        validate(&name, &composed);
        count += 1;
    }
    assert!(count >= 3, "found only {count} shaders in {:?}", shader_dirs());
}

/// The WGSL struct `name` of `module` against the Rust layout (field offsets, size).
fn assert_layout(module: &naga::Module, name: &str, (rust_fields, rust_size): (Vec<(&'static str, usize)>, usize)) {
    let (ty, size) = module
        .types
        .iter()
        .find_map(|(_, t)| match (&t.name, &t.inner) {
            (Some(n), naga::TypeInner::Struct { members, span }) if n == name => Some((members.clone(), *span)),
            _ => None,
        })
        .unwrap_or_else(|| panic!("{name} in WGSL"));
    assert_eq!(size as usize, rust_size, "{name} size: WGSL {size}, Rust {rust_size}");
    for (field, offset) in &rust_fields {
        let member = ty.iter().find(|m| m.name.as_deref() == Some(field)).unwrap_or_else(|| panic!("WGSL {name} lacks {field}"));
        assert_eq!(member.offset as usize, *offset, "offset of {name}.{field}");
    }
    let named_in_wgsl = ty.iter().filter(|m| !m.name.as_deref().unwrap_or("_").starts_with('_')).count();
    assert_eq!(named_in_wgsl, rust_fields.len(), "WGSL and Rust name different sets of {name} fields");
}

#[test]
fn uniform_layout_matches_wgsl() {
    let module = validate("estimate_alchemy.wgsl", &shaders::compose_estimate(ao_core::Method::Alchemy));
    assert_layout(&module, "AoUniform", uniform_layout());
    let temporal = validate("temporal.wgsl", &shaders::compose_temporal());
    assert_layout(&temporal, "AoUniform", uniform_layout());
    assert_layout(&temporal, "TemporalUniform", ao_core::gpu::temporal_uniform_layout());
}

/// The value of the WGSL `const` called `name` (a u32 literal).
fn wgsl_const_u32(module: &naga::Module, name: &str) -> u32 {
    let (_, constant) = module.constants.iter().find(|(_, c)| c.name.as_deref() == Some(name)).unwrap_or_else(|| panic!("no const {name}"));
    match module.global_expressions[constant.init] {
        naga::Expression::Literal(naga::Literal::U32(v)) => v,
        ref other => panic!("{name} is not a u32 literal: {other:?}"),
    }
}

/// The value of the WGSL `const` called `name` (an f32 literal).
fn wgsl_const_f32(module: &naga::Module, name: &str) -> f32 {
    let (_, constant) = module.constants.iter().find(|(_, c)| c.name.as_deref() == Some(name)).unwrap_or_else(|| panic!("no const {name}"));
    match module.global_expressions[constant.init] {
        naga::Expression::Literal(naga::Literal::F32(v)) => v,
        ref other => panic!("{name} is not an f32 literal: {other:?}"),
    }
}

/// What Rust and WGSL must agree on besides the uniform: the sample pattern's constants, the workgroup
/// size the dispatches divide by, and room for the widest filter's weights.
#[test]
fn constants_shared_with_rust_agree() {
    let estimate = validate("estimate_alchemy.wgsl", &shaders::compose_estimate(ao_core::Method::Alchemy));
    assert_eq!(wgsl_const_u32(&estimate, "ROTATION_STEPS"), ao_core::pattern::ROTATION_STEPS);
    assert_eq!(wgsl_const_u32(&estimate, "MAX_SAMPLES"), ao_core::MAX_SAMPLES, "the direction tables start after the last disk pattern");
    assert_eq!(wgsl_const_u32(&estimate, "TURNS_PER_RADIAN_FIXED"), ao_core::pattern::TURNS_PER_RADIAN_FIXED);
    assert_eq!(wgsl_const_f32(&estimate, "MIN_STEP_PX"), ao_core::pattern::MIN_STEP_PX, "where the horizon methods' marches start");
    let temporal = validate("temporal.wgsl", &shaders::compose_temporal());
    assert_eq!(wgsl_const_f32(&temporal, "MAX_TEMPORAL_BLUR"), ao_core::params::MAX_TEMPORAL_BLUR, "where temporal_blur turns its cap off");
    assert_eq!(wgsl_const_f32(&temporal, "MIN_WEIGHT"), ao_core::cpu::temporal::MIN_WEIGHT as f32, "the least weight a kept history has");
    let filter = validate("ao_filter.wgsl", &shaders::compose(shaders::AO_FILTER));
    let size = ao_core::gpu::WORKGROUP_SIZE;
    let methods: Vec<naga::Module> = ao_core::Method::ALL.iter().map(|m| validate(m.as_str(), &shaders::compose_estimate(*m))).collect();
    for module in methods.iter().chain([&estimate, &filter]) {
        for entry in &module.entry_points {
            assert_eq!(entry.workgroup_size, [size, size, 1], "{}: workgroup size", entry.name);
        }
    }
    assert_eq!(filter.entry_points.len(), 2, "the filter's two passes");
    let weights = estimate
        .types
        .iter()
        .find_map(|(_, t)| match &t.inner {
            naga::TypeInner::Struct { members, .. } if t.name.as_deref() == Some("AoUniform") => {
                members.iter().find(|m| m.name.as_deref() == Some("filter_weights")).map(|m| m.ty)
            }
            _ => None,
        })
        .expect("filter_weights in AoUniform");
    let naga::TypeInner::Array { size: naga::ArraySize::Constant(n), .. } = estimate.types[weights].inner else {
        panic!("filter_weights is not a sized array")
    };
    assert!(4 * n.get() > ao_core::MAX_FILTER_WIDTH / 2, "{} weights for a widest filter of {} taps", 4 * n.get(), ao_core::MAX_FILTER_WIDTH);
}

/// `source` without `//` comments.
fn without_comments(source: &str) -> String {
    source.lines().map(|l| l.split("//").next().unwrap_or("")).collect::<Vec<_>>().join("\n")
}

/// The identifiers in `code` that do not follow a `.` (so `u.radius` gives `u`), and those that do follow
/// `u.`.
fn identifiers(code: &str) -> (std::collections::BTreeSet<String>, std::collections::BTreeSet<String>) {
    let (mut bare, mut of_u) = (std::collections::BTreeSet::new(), std::collections::BTreeSet::new());
    let bytes = code.as_bytes();
    let mut i = 0;
    while i < bytes.len() {
        let c = bytes[i] as char;
        if c.is_ascii_alphabetic() || c == '_' {
            let start = i;
            while i < bytes.len() && ((bytes[i] as char).is_ascii_alphanumeric() || bytes[i] == b'_') {
                i += 1;
            }
            let word = &code[start..i];
            let before = code[..start].trim_end();
            if before.ends_with("u.") && !before[..before.len() - 2].ends_with(|c: char| c.is_ascii_alphanumeric() || c == '_' || c == '.') {
                of_u.insert(word.to_string());
            } else if !before.ends_with('.') {
                bare.insert(word.to_string());
            }
        } else if c.is_ascii_digit() {
            while i < bytes.len() && ((bytes[i] as char).is_ascii_alphanumeric() || bytes[i] == b'.') {
                i += 1;
            }
        } else {
            i += 1;
        }
    }
    (bare, of_u)
}

/// The names declared at the top level of `code`: functions, variables (bindings), overrides, constants,
/// structs.
fn top_level_names(code: &str) -> std::collections::BTreeSet<String> {
    let mut names = std::collections::BTreeSet::new();
    for line in code.lines().filter(|l| !l.starts_with(char::is_whitespace)) {
        let mut words = line
            .split(|c: char| c.is_whitespace() || c == '(' || c == ':' || c == '<' || c == '>' || c == '{')
            .filter(|w| !w.is_empty() && !w.starts_with('@'));
        while let Some(w) = words.next() {
            if matches!(w, "fn" | "var" | "override" | "const" | "struct") {
                // `var<uniform> u`: skip the address space the split left as a word.
                let name =
                    words.map(|w| w.trim_end_matches(',')).find(|w| !matches!(*w, "uniform" | "storage" | "read" | "read_write" | "private" | "workgroup"));
                names.extend(name.map(str::to_string));
                break;
            }
        }
    }
    names
}

/// Each estimator names in its `// uses:` header what it takes from the estimate frame and `common.wgsl`,
/// and in `// uses u:` the uniform fields it reads; the headers say exactly what the code uses.
#[test]
fn estimators_declare_what_they_use_from_the_frame() {
    let frame = without_comments(&format!("{}\n{}", shaders::COMMON, shaders::ESTIMATE));
    let offered = top_level_names(&frame);
    assert!(offered.contains("march_sample") && offered.contains("u") && offered.contains("SAMPLES"), "{offered:?}");
    for method in ao_core::Method::ALL {
        let source = method.spec().wgsl;
        let header = |prefix: &str| -> std::collections::BTreeSet<String> {
            let line = source.lines().find(|l| l.starts_with(prefix)).unwrap_or_else(|| panic!("{method}: no '{prefix}' line"));
            line[prefix.len()..].split(',').map(|w| w.trim().to_string()).filter(|w| !w.is_empty()).collect()
        };
        let code = without_comments(source);
        let own = top_level_names(&code);
        let (bare, of_u) = identifiers(&code);
        let used: std::collections::BTreeSet<String> = bare.into_iter().filter(|w| offered.contains(w) && !own.contains(w)).collect();
        assert_eq!(header("// uses: "), used, "{method}: its '// uses:' header against what its code takes from the frame");
        assert_eq!(header("// uses u: "), of_u, "{method}: its '// uses u:' header against the uniform fields it reads");
    }
}

/// A pipeline of a fixed sample count answers `spiral_point` from literals: the source validates at the
/// smallest, default and largest counts that take them, and its literals are the pattern table's f32 values to the bit.
#[test]
fn the_spiral_as_literals_validates_and_matches_the_table() {
    let table = ao_core::pattern::pattern_table();
    for s in [1, 12, shaders::SPIRAL_LITERALS_MAX] {
        validate(&format!("estimate_alchemy.wgsl with {s} literal points"), &shaders::compose_estimate_with_spiral(ao_core::Method::Alchemy, s));
        let source = shaders::spiral_point(Some(s));
        let base = ao_core::pattern::pattern_base(s) as usize;
        let mut cases = 0;
        for line in source.lines().filter(|l| l.trim_start().starts_with("case ")) {
            let i: usize = line.trim_start()["case ".len()..].split('u').next().unwrap().parse().unwrap();
            let inner = &line[line.find("vec2<f32>(").unwrap() + "vec2<f32>(".len()..line.find(')').unwrap()];
            let xy: Vec<f32> = inner.split(',').map(|v| v.trim().parse().unwrap()).collect();
            assert_eq!([xy[0].to_bits(), xy[1].to_bits()], [table[base + i][0].to_bits(), table[base + i][1].to_bits()], "s = {s}, point {i}");
            cases += 1;
        }
        assert_eq!(cases, s as usize, "s = {s}: one case per point");
    }
    assert!(!shaders::spiral_point(None).contains("case "), "without a count every point comes from the buffer");
    let over = shaders::spiral_point(Some(shaders::SPIRAL_LITERALS_MAX + 1));
    assert!(!over.contains("case "), "past SPIRAL_LITERALS_MAX every point comes from the buffer");
}
