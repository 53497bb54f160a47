#!/usr/bin/env bash
# The one-way flow of the architecture (DEVELOPERS.md), checked on every #include "folder/...":
# each source folder may include only the folders listed for it. Exit 1 naming each include
# that breaks the flow. Run by ctest as architecture.include_direction.
set -euo pipefail
cd "${1:-$(dirname "$0")/..}"

# What each folder may include, from the bottom of the flow up.
base="core materials media scene"
passes="$base image pass1_solution pass1_hmcr firstpass_image pass2_gather path_tracer"
declare -A allowed=(
  [core]="core" [materials]="core materials" [media]="core materials media" [image]="core image" [report]="core image report"
  [scene]="$base" [pass1_solution]="$base pass1_solution" [pass1_hmcr]="$base pass1_solution pass1_hmcr"
  [firstpass_image]="$base image pass1_solution firstpass_image"
  [pass2_gather]="$base image pass1_solution pass2_gather" [path_tracer]="$base image path_tracer"
  [radiosity]="$base image radiosity"
  [photonmap]="$base image photonmap"
  [render]="$passes radiosity photonmap render" [cli]="$passes render report cli" [bench]="$passes radiosity photonmap render bench"
)

violations=0
for folder in "${!allowed[@]}"; do
  [[ -d $folder ]] || continue
  while IFS= read -r line; do
    file=${line%%:*}
    target=$(sed -E 's/.*#include "([a-z_0-9]+)\/.*/\1/' <<<"$line")
    [[ -d $target ]] || continue  # a system header with a slash
    if [[ " ${allowed[$folder]} " != *" $target "* ]]; then
      echo "check-layers: $file includes $target/: $folder/ may include only ${allowed[$folder]}" >&2
      violations=$((violations + 1))
    fi
  done < <(grep -rnE '^\s*#\s*include "[a-z_0-9]+/' "$folder" --include='*.h' --include='*.cpp' || true)
done
if ((violations)); then
  echo "check-layers: $violations include(s) against the flow" >&2
  exit 1
fi
echo "check-layers: every include follows the flow (${#allowed[@]} folders)"
