#!/usr/bin/env python3
"""The error of images against a reference inside one pixel window (Python 3 and oiiotool).

usage: bench/region_error.py REFERENCE --window X0,Y0,X1,Y1 IMAGE...

For each IMAGE: the window's mean (of R, G, B) against the reference's, the relative MSE over the
window's pixels (as speed_accuracy's, |a - r| / (r + 0.01) squared) and the peak. SPEED_ACCURACY.md
uses it on the caustic stress scene's focused spot (the window holds it, inclusive bounds).
"""
import re
import subprocess
import sys


def load(path):
    """Pixel (x, y) -> mean of R, G, B."""
    subprocess.run(["oiiotool", path, "--ch", "R,G,B", "-o", "/tmp/region_error_rgb.exr"], check=True)
    text = subprocess.run(["oiiotool", "--dumpdata", "/tmp/region_error_rgb.exr"], capture_output=True, text=True,
                          check=True).stdout
    pixels = {}
    for m in re.finditer(r"Pixel \((\d+), (\d+)\): (\S+) (\S+) (\S+)", text):
        pixels[(int(m.group(1)), int(m.group(2)))] = sum(float(m.group(k)) for k in (3, 4, 5)) / 3
    return pixels


def main():
    args = sys.argv[1:]
    if len(args) < 4 or args[1] != "--window":
        sys.exit(__doc__)
    try:
        x0, y0, x1, y1 = (int(v) for v in args[2].split(","))
    except ValueError:
        sys.exit("region_error: --window wants X0,Y0,X1,Y1")
    reference = load(args[0])
    window = [(x, y) for x in range(x0, x1 + 1) for y in range(y0, y1 + 1)]
    if any(p not in reference for p in window):
        sys.exit("region_error: the window leaves the reference")
    ref_mean = sum(reference[p] for p in window) / len(window)
    print(f"reference: mean {ref_mean:.4f}, peak {max(reference[p] for p in window):.3f} ({len(window)} pixels)")
    for path in args[3:]:
        image = load(path)
        mean = sum(image[p] for p in window) / len(window)
        rel = sum(((image[p] - reference[p]) / (reference[p] + 0.01)) ** 2 for p in window) / len(window)
        print(f"{path}: mean {mean:.4f} ({100 * (mean / ref_mean - 1):+.1f}%), relative MSE {rel:.3g}, "
              f"peak {max(image[p] for p in window):.3f}")


if __name__ == "__main__":
    main()
