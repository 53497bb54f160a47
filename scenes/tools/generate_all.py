#!/usr/bin/env python3
"""Regenerates every scene (each scenes/**/generate.py) in place, or with --check regenerates
into a temporary folder and compares byte for byte with the committed files (exit 1 on any
difference or missing file). Python 3 standard library only."""

import filecmp
import json
import os
import subprocess
import sys
import tempfile

SCENES = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def generators():
    for root, dirs, files in os.walk(SCENES):
        dirs[:] = sorted(d for d in dirs if d not in ("tools", "__pycache__"))
        if "generate.py" in files:
            yield os.path.join(root, "generate.py")


def check_manifest():
    """Every .gltf/.glb under scenes/ is listed in manifest.json and every listed file exists."""
    with open(os.path.join(SCENES, "manifest.json"), encoding="utf-8") as f:
        listed = set(json.load(f)["scenes"])
    found = set()
    for root, dirs, files in os.walk(SCENES):
        for name in files:
            if name.endswith((".gltf", ".glb")):
                found.add(os.path.relpath(os.path.join(root, name), SCENES).replace(os.sep, "/"))
    for name in sorted(found - listed):
        print(f"NOT IN MANIFEST  {name}")
    for name in sorted(listed - found):
        print(f"MANIFEST ONLY    {name}")
    return len(found ^ listed)


def main():
    check = "--check" in sys.argv[1:]
    failures = 0
    for gen in generators():
        folder = os.path.dirname(gen)
        rel = os.path.relpath(folder, SCENES)
        if not check:
            subprocess.run([sys.executable, gen], check=True)
            continue
        with tempfile.TemporaryDirectory() as tmp:
            subprocess.run([sys.executable, gen, tmp], check=True, stdout=subprocess.DEVNULL)
            for name in sorted(os.listdir(tmp)):
                committed = os.path.join(folder, name)
                if not os.path.exists(committed):
                    print(f"MISSING  {rel}/{name} (the generator writes it, it is not committed)")
                    failures += 1
                elif not filecmp.cmp(os.path.join(tmp, name), committed, shallow=False):
                    print(f"DIFFERS  {rel}/{name}")
                    failures += 1
                else:
                    print(f"same     {rel}/{name}")
    if check:
        failures += check_manifest()
        print("all outputs reproduce" if failures == 0 else f"{failures} problem(s)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
