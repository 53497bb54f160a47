#!/usr/bin/env python3
"""FNV-1a (64-bit) over a .gltf file's bytes, then those of each buffer and image it names,
in the file's order: the stamp scripts/render-references.sh puts on a reference and that
tests/scenes/final_bias_test.cpp computes again."""
import json
import os
import sys

path = sys.argv[1]
h = 0xCBF29CE484222325
files = [path]
gltf = json.load(open(path))
for item in gltf.get("buffers", []) + gltf.get("images", []):
    if "uri" in item and not item["uri"].startswith("data:"):
        files.append(os.path.join(os.path.dirname(path), item["uri"]))
for name in files:
    for byte in open(name, "rb").read():
        h = ((h ^ byte) * 0x100000001B3) & 0xFFFFFFFFFFFFFFFF
print(f"{h:016x}")
