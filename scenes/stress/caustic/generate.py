#!/usr/bin/env python3
"""Caustic: a glass sphere (IOR 1.5) resting on the floor under a small bright area light
placed off to one side, so the focused light lands on the floor next to the sphere."""

import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools"))
import gltfgen as g  # noqa: E402

W, H, D = 3.0, 2.5, 3.0
R = 0.15
SPHERE = (1.5, R + 0.001, 1.5)   # 1 mm above the floor: no coincident contact point
LIGHT_CENTRE = (0.7, 1.2, 1.5)   # 0.1 x 0.1 m, facing down
LIGHT = (1000.0, 1000.0, 1000.0)  # W/(m^2 sr)


def build():
    s = g.Scene("stress-caustic", "glass sphere on a floor under a small light")
    white = s.diffuse("white", (0.6, 0.6, 0.6))
    floor = s.diffuse("floor_light_grey", (0.6, 0.6, 0.6))
    glass = s.glass("glass")
    light = s.emitter("small_light", LIGHT)
    g.room_shell(s, (0.0, 0.0, 0.0), (W, H, D),
                 {"-x": white, "+x": white, "-y": floor, "+y": white, "-z": white, "+z": white})
    s.mesh("glass_sphere").sphere(glass, SPHERE, R, subdivisions=4)
    lx, ly, lz = LIGHT_CENTRE
    s.mesh("small_light").axis_rect(light, 1, ly, (lx - 0.05, lz - 0.05), (lx + 0.05, lz + 0.05), -1)
    s.camera("side", (2.6, 0.8, 0.4), (1.58, 0.05, 1.5), 50.0, 1.5)
    s.camera("above", (1.9, 1.6, 2.6), (1.6, 0.0, 1.5), 50.0, 1.5)
    return s


if __name__ == "__main__":
    build().write(g.output_folder(__file__), "caustic")
