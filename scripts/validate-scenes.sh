#!/usr/bin/env bash
# Validates every glTF scene under scenes/ with the Khronos glTF validator (npm package
# gltf-validator, exact version pinned in package.json / package-lock.json).
# Needs node and npm (Debian 12: apt packages nodejs and npm). Installs the validator with
# `npm ci` into node_modules/ (git-ignored) when it is missing.
# Exit code: 0 all files free of errors (warnings allowed), 1 a file has errors, 2 setup problem.
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$repo"

for tool in node npm; do
  if ! command -v "$tool" >/dev/null 2>&1; then
    echo "validate-scenes: '$tool' not found; on Debian install the apt packages nodejs and npm" >&2
    exit 2
  fi
done

if [ ! -f node_modules/gltf-validator/package.json ]; then
  echo "validate-scenes: installing the pinned gltf-validator with npm ci" >&2
  if ! npm ci --no-audit --no-fund >&2; then
    echo "validate-scenes: npm ci failed (network or registry problem?)" >&2
    exit 2
  fi
fi

exec node scripts/validate-scenes.mjs "${1:-scenes}"
