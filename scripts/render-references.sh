#!/usr/bin/env bash
# Renders the path-traced references that tests/scenes/final_bias_test.cpp compares `final`
# with: the first camera of each scene at 64x36, 8192 samples per pixel (the mean's noise
# ~0.05%), into tests/scenes/references/, each stamped with the FNV-1a hash of its scene's
# files (the .gltf and the buffers and images it names), so the test notices a scene that
# changed. A few minutes per scene on 2 cores.
#   scripts/render-references.sh [SCENE.gltf ...]   (default: every scene the test uses)
set -euo pipefail
cd "$(dirname "$0")/.."
scenes=("$@")
if ((${#scenes[@]} == 0)); then
  scenes=(cornell-box/cornell-box.gltf simple-room/simple-room.gltf kitchen/kitchen.gltf office/office.gltf)
fi
[ -x build/twopass ] || scripts/setup.sh
mkdir -p tests/scenes/references
for scene in "${scenes[@]}"; do
  name=$(basename "$scene" .gltf)
  out="tests/scenes/references/$name.exr"
  echo "render-references: $scene" >&2
  build/twopass render "scenes/$scene" --method path --spp 8192 --resolution 64x36 --seed 11 --quiet -o "$out"
  hash=$(python3 scripts/scene_files_hash.py "scenes/$scene")
  oiiotool "$out" --attrib "twopass:sceneFilesHash" "$hash" -o "$out"
done
