#!/usr/bin/env bash
# Quick start 1: set up what is missing, build, and render the default scene (the modelled
# kitchen) as the rough first pass and the final image, side by side:
#   out/default.tp1                 the view-independent pass-1 solution, computed once
#   out/default-firstpass.{exr,png} pass 1 shown directly
#   out/default.{exr,png}           the final gather from the same solution
#   out/default-side-by-side.png    first pass | final
# Extra arguments go to the final render (e.g. --time 120 or --camera by_the_sink).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
mkdir -p out
scene=scenes/kitchen/kitchen.gltf
build/twopass pass1 "$scene" -o out/default.tp1 --time 10
build/twopass render "$scene" --method firstpass --pass1 out/default.tp1 \
  -o out/default-firstpass.exr -o out/default-firstpass.png
build/twopass render "$scene" --method final --pass1 out/default.tp1 --time 30 \
  -o out/default.exr -o out/default.png "$@"
oiiotool out/default-firstpass.png out/default.png --mosaic 2x1 -o out/default-side-by-side.png
echo "wrote out/default.exr, out/default.png and out/default-side-by-side.png (first pass | final)"
