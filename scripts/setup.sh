#!/usr/bin/env bash
# Installs whatever of twopass's Debian 12 packages is missing (idempotent), then configures
# and builds in Release into build/. Nothing is downloaded except through apt-get and, for
# the scene validator only, npm (see scripts/validate-scenes.sh).
#   scripts/setup.sh [--fuzz]
# --fuzz (what scripts/fuzz.sh passes): also clang and its libFuzzer/sanitizer runtimes.
set -euo pipefail
cd "$(dirname "$0")/.."
fuzz=0
if [ "${1:-}" = "--fuzz" ]; then fuzz=1; fi

packages=(
  build-essential cmake ninja-build pkg-config git python3
  libembree-dev libtbb-dev
  libopenimageio-dev openimageio-tools libopenexr-dev libopencolorio-dev
  libtinygltf-dev nlohmann-json3-dev libstb-dev zlib1g-dev libnanoflann-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  fonts-dejavu-core
  slurm-wlm munge
  chromium chromium-driver
)
# libnanoflann-dev: the kd-tree of the photon maps (photonmap/, header-only; k nearest
# neighbours within a radius, what Jensen's radiance estimate asks for).
# fonts-dejavu-core: the labels of the benchmark charts (OIIO's render_text).
# slurm-wlm, munge: the farm test starts a one-node Slurm cluster of its own (tests/farm/).
# zlib1g-dev: gzip for the images inside the page of `twopass report` (already there under
# OpenImageIO and OpenEXR; named because report/ links it directly).
# chromium, chromium-driver: the headless browser (driven over WebDriver) that tests the page
# `twopass report` writes: it loads without console errors, its images decode, its controls work.
# clang, libclang-rt-14-dev: libFuzzer and clang's ASan/UBSan runtimes, for tests/fuzz/ only
# (GCC has no libFuzzer).
if ((fuzz)); then packages+=(clang libclang-rt-14-dev); fi
# node and npm run the Khronos glTF validator over scenes/; a machine that already has
# them (any recent version) keeps its own.
if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
  packages+=(nodejs npm)
fi

missing=()
for package in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$package")
  fi
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}" >&2
  sudo_cmd=()
  if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
  "${sudo_cmd[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# The pinned Khronos glTF validator (package-lock.json), for the scene-validation test.
if [ ! -f node_modules/gltf-validator/package.json ]; then
  npm ci --no-audit --no-fund --silent
fi

cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build -j "$(nproc)"
