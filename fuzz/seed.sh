#!/usr/bin/env bash
# Seeds the loader's fuzz corpus with the built-in scene's export and small shared scenes.
# Run from the repository root after `cargo build --release`.
set -euo pipefail
corpus=fuzz/corpus/load_gltf
mkdir -p "$corpus"
./target/release/ao-viewer export-builtin "$corpus/builtin.glb" > /dev/null
for f in ../shared/scenes/suzanne/Suzanne.glb ../shared/scenes/cornell_box_mcguire/CornellBox-Original.gltf; do
    [ -f "$f" ] && cp "$f" "$corpus/"
done
# A few hand-made broken ones: truncated, a bad chunk length, an empty JSON object.
head -c 2000 "$corpus/builtin.glb" > "$corpus/truncated.glb"
printf 'glTF\002\000\000\000\377\377\377\377' > "$corpus/bad_length.glb"
printf '{}' > "$corpus/empty.gltf"
printf '{"asset":{"version":"2.0"},"scenes":[{"nodes":[0]}],"nodes":[{"children":[0]}]}' > "$corpus/cycle.gltf"
ls "$corpus"
