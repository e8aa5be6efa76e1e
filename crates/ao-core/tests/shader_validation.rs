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
        // Estimators follow the estimate frame, which calls their `obscurance`; the frame alone is checked
        // with each of them.
        let composed = match name.as_str() {
            "common.wgsl" => source,
            "estimate.wgsl" => shaders::compose_estimate(ao_core::Method::Alchemy),
            n if n.starts_with("estimate_") => shaders::compose_estimator(&source),
            _ => shaders::compose(&source),
        };
        validate(&name, &composed);
        count += 1;
    }
    assert!(count >= 3, "found only {count} shaders in {:?}", shader_dir());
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
    let temporal = validate("temporal.wgsl", &shaders::compose(shaders::TEMPORAL));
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
