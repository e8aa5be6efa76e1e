//! A corpus of broken glTF files, made here from the built-in scene's export, each run through
//! `ao-viewer render` as a user would: a file that cannot be shown exits non-zero with one line naming the
//! file and the problem; a file with a flaw that can be worked around (a missing texture, degenerate or
//! non-finite triangles) renders with a note. Nothing panics or hangs.

// Helpers outside #[test] functions unwrap too (clippy.toml allows it inside them): a panic is the report.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::Path;
use std::process::{Command, Output};

use ao_core::gpu::GpuContext;
use ao_viewer::files::scratch::Scratch;

fn ao_viewer(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ao-viewer")).args(args).output().unwrap()
}

fn corpus_dir(name: &str) -> Scratch {
    Scratch::new(&format!("broken-{name}"))
}

/// The built-in scene as GLB bytes, and its JSON and BIN chunks.
fn builtin_glb(dir: &Path) -> (Vec<u8>, serde_json::Value, Vec<u8>) {
    let path = dir.join("builtin.glb");
    assert!(ao_viewer(&["export-builtin", path.to_str().unwrap()]).status.success());
    let bytes = std::fs::read(&path).unwrap();
    let json_len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    let json: serde_json::Value = serde_json::from_slice(&bytes[20..20 + json_len]).unwrap();
    let bin_start = 20 + json_len + 8;
    (bytes.clone(), json, bytes[bin_start..].to_vec())
}

fn glb(json: &serde_json::Value, bin: &[u8]) -> Vec<u8> {
    ao_viewer::model::gltf_write::glb_bytes(json, bin).unwrap()
}

fn error_line(out: &Output) -> String {
    let stderr = String::from_utf8_lossy(&out.stderr);
    stderr.lines().filter(|l| l.starts_with("error: ") && !l.contains("XDG_RUNTIME_DIR")).collect::<Vec<_>>().join(" | ")
}

/// Each broken file: (name, bytes, words the one error line must contain).
fn refused(dir: &Path) -> Vec<(String, Vec<u8>, Vec<&'static str>)> {
    let (bytes, json, bin) = builtin_glb(dir);
    let mut cases = Vec::new();
    let mut edit = |name: &str, f: &dyn Fn(&mut serde_json::Value), expect: Vec<&'static str>| {
        let mut j = json.clone();
        f(&mut j);
        cases.push((name.to_string(), glb(&j, &bin), expect));
    };
    edit("index_out_of_range.glb", &|j| j["accessors"][2]["count"] = serde_json::json!(1_000_000), vec!["index_out_of_range.glb"]);
    edit("wrong_accessor_type.glb", &|j| j["accessors"][0]["type"] = serde_json::json!("SCALAR"), vec!["wrong_accessor_type.glb"]);
    edit("buffer_shorter_than_claimed.glb", &|j| j["buffers"][0]["byteLength"] = serde_json::json!(200_000_000u64), vec!["buffer_shorter_than_claimed.glb"]);
    edit("view_past_the_buffer.glb", &|j| j["bufferViews"][0]["byteOffset"] = serde_json::json!(100_000_000u64), vec!["view_past_the_buffer.glb"]);
    edit("node_cycle.glb", &|j| j["nodes"][0]["children"] = serde_json::json!([0]), vec!["node_cycle.glb"]);
    edit("unsupported_extension.glb", &|j| j["extensionsRequired"] = serde_json::json!(["EXT_made_up_compression"]), vec!["EXT_made_up_compression"]);
    edit("empty_scene.glb", &|j| j["scenes"][0]["nodes"] = serde_json::json!([]), vec!["empty_scene.glb", "no triangles"]);
    edit(
        "no_scene_at_all.glb",
        &|j| {
            j.as_object_mut().unwrap().remove("scenes");
            j.as_object_mut().unwrap().remove("scene");
        },
        vec!["no_scene_at_all.glb"],
    );
    edit("missing_bin.glb", &|j| j["buffers"][0]["uri"] = serde_json::json!("missing.bin"), vec!["missing_bin.glb"]);
    cases.push(("truncated.glb".into(), bytes[..bytes.len() / 2].to_vec(), vec!["truncated.glb"]));
    let mut wrong_chunk = bytes.clone();
    wrong_chunk[12..16].copy_from_slice(&(u32::MAX - 3).to_le_bytes());
    cases.push(("wrong_chunk_length.glb".into(), wrong_chunk, vec!["wrong_chunk_length.glb"]));
    let mut claims_200mb = bytes[..1024.min(bytes.len())].to_vec();
    claims_200mb[8..12].copy_from_slice(&200_000_000u32.to_le_bytes());
    cases.push(("claims_200_mb.glb".into(), claims_200mb, vec!["claims_200_mb.glb"]));
    cases.push(("not_gltf.glb".into(), b"this is not a glTF file at all".to_vec(), vec!["not_gltf.glb"]));
    cases
}

#[test]
fn broken_files_are_refused_with_the_file_and_problem_named() {
    let dir = corpus_dir("1");
    let out = dir.join("out.png");
    for (name, bytes, expect) in refused(&dir) {
        let path = dir.join(&name);
        std::fs::write(&path, bytes).unwrap();
        let result = ao_viewer(&["render", path.to_str().unwrap(), "-o", out.to_str().unwrap(), "--size", "32x18"]);
        let line = error_line(&result);
        assert_eq!(result.status.code(), Some(1), "{name}: exit {:?}, stderr {}", result.status.code(), String::from_utf8_lossy(&result.stderr));
        assert!(!String::from_utf8_lossy(&result.stderr).contains("panicked"), "{name} panicked");
        for word in expect {
            assert!(line.contains(word), "{name}: '{line}' does not mention '{word}'");
        }
        assert!(!out.exists(), "{name}: an output was written");
    }
}

#[test]
fn flaws_that_can_be_worked_around_render_with_a_note() {
    if GpuContext::for_tests().is_none() {
        return;
    }
    let dir = corpus_dir("2");
    let (_, json, bin) = builtin_glb(&dir);
    // Non-finite and degenerate triangles: the first mesh's first vertex at NaN, its second equal to its third.
    let mut nan_bin = bin.clone();
    let view = &json["bufferViews"][json["accessors"][0]["bufferView"].as_u64().unwrap() as usize];
    let off = view["byteOffset"].as_u64().unwrap_or(0) as usize;
    nan_bin[off..off + 4].copy_from_slice(&f32::NAN.to_le_bytes());
    nan_bin[off + 16..off + 20].copy_from_slice(&f32::INFINITY.to_le_bytes());
    std::fs::write(dir.join("nan_positions.glb"), glb(&json, &nan_bin)).unwrap();
    // A base-colour texture that is missing, and one that is corrupt.
    for (name, uri) in [("missing_texture.glb", "nowhere.png"), ("corrupt_texture.glb", "corrupt.png")] {
        let mut j = json.clone();
        j["images"] = serde_json::json!([{"uri": uri}]);
        j["textures"] = serde_json::json!([{"source": 0}]);
        j["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = serde_json::json!({"index": 0});
        std::fs::write(dir.join(name), glb(&j, &bin)).unwrap();
    }
    std::fs::write(dir.join("corrupt.png"), b"\x89PNG\r\n\x1a\nnot really").unwrap();
    // A zero-area triangle (the first triangle's corners made one vertex), and a mesh whose only triangle is
    // degenerate, so it has nothing left to draw.
    {
        let mut j = json.clone();
        let mut b = bin.clone();
        let indices = &j["accessors"][j["meshes"][0]["primitives"][0]["indices"].as_u64().unwrap() as usize];
        assert_eq!(indices["componentType"], 5125, "the export writes u32 indices");
        let view = &j["bufferViews"][indices["bufferView"].as_u64().unwrap() as usize];
        let off = (view["byteOffset"].as_u64().unwrap_or(0) + indices["byteOffset"].as_u64().unwrap_or(0)) as usize;
        let first = b[off..off + 4].to_vec();
        b[off + 4..off + 8].copy_from_slice(&first);
        b[off + 8..off + 12].copy_from_slice(&first);
        let at = b.len() as u64;
        b.extend_from_slice(&[0u8; 12]);
        j["buffers"][0]["byteLength"] = serde_json::json!(b.len());
        let views = j["bufferViews"].as_array().unwrap().len();
        j["bufferViews"].as_array_mut().unwrap().push(serde_json::json!({"buffer": 0, "byteOffset": at, "byteLength": 12}));
        let accessors = j["accessors"].as_array().unwrap().len();
        j["accessors"].as_array_mut().unwrap().push(serde_json::json!({"bufferView": views, "componentType": 5125, "count": 3, "type": "SCALAR"}));
        let position = j["meshes"][0]["primitives"][0]["attributes"]["POSITION"].clone();
        let meshes = j["meshes"].as_array().unwrap().len();
        j["meshes"].as_array_mut().unwrap().push(serde_json::json!({"primitives": [{"attributes": {"POSITION": position}, "indices": accessors}]}));
        let nodes = j["nodes"].as_array().unwrap().len();
        j["nodes"].as_array_mut().unwrap().push(serde_json::json!({"mesh": meshes}));
        j["scenes"][0]["nodes"].as_array_mut().unwrap().push(serde_json::json!(nodes));
        std::fs::write(dir.join("degenerate.glb"), glb(&j, &b)).unwrap();
    }
    for (name, note) in [
        ("nan_positions.glb", "non-finite"),
        ("missing_texture.glb", "unreadable texture"),
        ("corrupt_texture.glb", "unreadable texture"),
        ("degenerate.glb", "2 zero-area triangles"),
        ("degenerate.glb", "1 primitives with no triangles left"),
    ] {
        let out = dir.join(format!("{name}.png"));
        let result = ao_viewer(&["render", dir.join(name).to_str().unwrap(), "-o", out.to_str().unwrap(), "--size", "64x36"]);
        assert!(result.status.success(), "{name}: {}", String::from_utf8_lossy(&result.stderr));
        let line: serde_json::Value = serde_json::from_slice(&result.stdout).unwrap();
        let skipped = line["skipped"].to_string();
        assert!(skipped.contains(note), "{name}: no note '{note}' in {skipped}");
        assert!(out.exists());
    }
}

#[test]
fn ten_million_triangles_load_and_render() {
    if GpuContext::for_tests().is_none() {
        return;
    }
    // A strip of 10,000,002 indices over a 1001 x 2 grid of vertices: 10 million triangles in a 40 MB file.
    let dir = corpus_dir("3");
    let mut positions = Vec::new();
    for x in 0..1001u32 {
        for y in 0..2u32 {
            positions.extend([x as f32 * 0.01, y as f32, 0.0]);
        }
    }
    let indices: Vec<u32> = (0..10_000_002u32).map(|i| i % 2002).collect();
    let mut bin: Vec<u8> = positions.iter().flat_map(|f| f.to_le_bytes()).collect();
    let index_offset = bin.len();
    bin.extend(indices.iter().flat_map(|i| i.to_le_bytes()));
    let json = serde_json::json!({
        "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "mode": 5}]}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 2002, "type": "VEC3", "min": [0.0, 0.0, 0.0], "max": [10.0, 1.0, 0.0]},
            {"bufferView": 1, "componentType": 5125, "count": indices.len(), "type": "SCALAR"}
        ],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": index_offset}, {"buffer": 0, "byteOffset": index_offset, "byteLength": indices.len() * 4}],
        "buffers": [{"byteLength": bin.len()}]
    });
    let path = dir.join("ten_million.glb");
    std::fs::write(&path, glb(&json, &bin)).unwrap();
    let out = dir.join("ten_million.png");
    let result = ao_viewer(&["render", path.to_str().unwrap(), "-o", out.to_str().unwrap(), "--size", "64x36", "--view", "ao"]);
    assert!(result.status.success(), "{}", String::from_utf8_lossy(&result.stderr));
    let line: serde_json::Value = serde_json::from_slice(&result.stdout).unwrap();
    assert_eq!(line["triangles"], 10_000_000);
}
