#!/usr/bin/env python3
"""Albedo 0.99: a closed 5 x 3 x 5 m room filled with a medium of single-scattering albedo 0.99
(sigma_s 0.99, sigma_a 0.01 1/m, isotropic), lit by a ceiling lamp quad; a white box on the
floor."""

import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools"))
import gltfgen as g  # noqa: E402

W, H, D = 5.0, 3.0, 5.0
SIGMA_S = (0.99, 0.99, 0.99)   # 1/m
SIGMA_A = (0.01, 0.01, 0.01)   # 1/m
LAMP = (40.0, 40.0, 40.0)      # W/(m^2 sr)
LAMP_HALF = 0.25


def build():
    s = g.Scene("stress-albedo-099", "a medium of single-scattering albedo 0.99 in a closed room")
    grey = s.diffuse("walls_grey", (0.6, 0.6, 0.6))
    box = s.diffuse("box_white", (0.8, 0.8, 0.8))
    lamp = s.emitter("ceiling_lamp", LAMP)
    g.room_shell(s, (0.0, 0.0, 0.0), (W, H, D),
                 {"-x": grey, "+x": grey, "-y": grey, "+y": grey, "-z": grey, "+z": grey})
    cx, cz = 0.5 * W, 0.5 * D
    s.mesh("ceiling_lamp").axis_rect(lamp, 1, H - 0.01, (cx - LAMP_HALF, cz - LAMP_HALF),
                                     (cx + LAMP_HALF, cz + LAMP_HALF), -1)
    s.mesh("box").box(box, (1.5, 0.0, 1.6), (2.3, 0.8, 2.4), skip=("-y",))
    s.scene_medium(SIGMA_A, SIGMA_S, 0.0)
    s.camera("room", (4.6, 1.6, 4.6), (1.6, 0.9, 1.6), 62.0, 1.5)
    return s


if __name__ == "__main__":
    build().write(g.output_folder(__file__), "albedo-099")
