#!/usr/bin/env python3
"""High albedo: a closed empty room, every surface (the lamp included) of albedo 0.95, lit by a
ceiling lamp filling a hole in the ceiling. Slow convergence for every method (~134 bounces
for 1e-3)."""

import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools"))
import gltfgen as g  # noqa: E402

W, H, D = 4.0, 2.5, 4.0
RHO = 0.95
LAMP = ((1.8, 1.8), (2.2, 2.2))   # (x0, z0), (x1, z1) on the ceiling
LAMP_RADIANCE = (20.0, 20.0, 20.0)


def build():
    s = g.Scene("stress-high-albedo", "closed room, albedo 0.95, one lamp")
    white = s.diffuse("white_095", (RHO, RHO, RHO))
    lamp = s.emitter("lamp", LAMP_RADIANCE, albedo=(RHO, RHO, RHO))
    g.room_shell(s, (0.0, 0.0, 0.0), (W, H, D),
                 {"-x": white, "+x": white, "-y": white, "+y": white, "-z": white, "+z": white},
                 holes={"+y": [LAMP]})
    s.mesh("lamp").axis_rect(lamp, 1, H, LAMP[0], LAMP[1], -1)
    s.camera("corner", (3.7, 1.5, 3.7), (0.8, 0.9, 0.8), 70.0, 1.5)
    return s


if __name__ == "__main__":
    build().write(g.output_folder(__file__), "high-albedo")
