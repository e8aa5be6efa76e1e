//! The glTF loader on arbitrary bytes: it must return a scene or an error, never panic, hang or allocate
//! without bound. Seed corpus: `fuzz/seed.sh` writes the built-in scene's export and the broken-file
//! corpus of `crates/viewer/tests/broken_files.rs`.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = ao_viewer::model::gltf_io::load_slice(data, std::path::Path::new("/nonexistent-fuzz-base"), "fuzz.glb".into());
});
