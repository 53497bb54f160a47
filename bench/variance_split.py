#!/usr/bin/env python3
"""Where an image's noise is: the variance part of relative MSE, per EXR layer.

usage: bench/variance_split.py REFERENCE.exr A.exr B.exr [LAYER ...]

A and B are two renders with the same settings and different --seed. Per pixel channel,
(a - b)^2 / 2 estimates the variance of one render; divided by (ref^2 + 0.01) and averaged
over the image it is the share of relative MSE (twopass compare's metric, epsilon 0.01) that
noise accounts for, for the beauty and for each layer (default: direct, indirect). The
reference only sets the scale. Reads the EXRs with oiiotool (package openimageio-tools).
"""
import re
import subprocess
import sys
import tempfile
from pathlib import Path


def read_rgb(path, layer, scratch):
    """Pixels of one layer ('' = beauty) as a list of (r, g, b)."""
    names = "R,G,B" if not layer else ",".join(f"{layer}.{c}" for c in "RGB")
    out = Path(scratch) / "layer.exr"
    subprocess.run(["oiiotool", str(path), "--ch", names, "-o", str(out)], check=True)
    dump = subprocess.run(["oiiotool", "--dumpdata", str(out)], check=True, capture_output=True, text=True)
    pixels = []
    for line in dump.stdout.splitlines():
        if "Pixel (" in line:
            values = [float(v) for v in line.split(":", 1)[1].split()]
            pixels.append(values[:3])
    if not pixels:
        sys.exit(f"variance_split: no pixels read from {path} layer '{layer or 'beauty'}'")
    return pixels


def main():
    if len(sys.argv) < 4:
        sys.exit(__doc__)
    reference, a, b = sys.argv[1:4]
    layers = sys.argv[4:] or ["direct", "indirect"]
    with tempfile.TemporaryDirectory() as scratch:
        ref = read_rgb(reference, "", scratch)
        for layer in [""] + layers:
            pa, pb = read_rgb(a, layer, scratch), read_rgb(b, layer, scratch)
            if not (len(pa) == len(pb) == len(ref)):
                sys.exit("variance_split: the images differ in size")
            total = 0.0
            for x, y, r in zip(pa, pb, ref):
                total += sum((x[c] - y[c]) ** 2 / 2 / (r[c] ** 2 + 0.01) for c in range(3)) / 3
            print(f"{layer or 'beauty':>10}: variance part of relative MSE {total / len(ref):.4g}")


if __name__ == "__main__":
    main()
