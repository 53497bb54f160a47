#!/usr/bin/env bash
# Quick start 1: set up what is missing, build, render the default scene to out/default.exr and out/default.png.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
mkdir -p out
build/twopass render -o out/default.exr -o out/default.png "$@"
echo "wrote out/default.exr and out/default.png"
