#!/usr/bin/env python3
"""Small bright source: a narrow spotlight on an uplighter stand aimed at the ceiling of an
otherwise dark closed room. Everything else is lit only by the small bright ceiling patch."""

import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools"))
import gltfgen as g  # noqa: E402

W, H, D = 4.0, 2.5, 4.0
SPOT_AT = (1.0, 1.2, 1.0)
SPOT_CANDELA = 50000.0     # 73.2 W/sr
INNER, OUTER = 10.0, 15.0  # cone angles, degrees


def build():
    s = g.Scene("stress-small-source", "small bright spotlight aimed at the ceiling")
    white = s.diffuse("white", (0.7, 0.7, 0.7))
    floor = s.diffuse("floor_grey", (0.45, 0.45, 0.45))
    stand = s.diffuse("stand_black", (0.05, 0.05, 0.05))
    sofa = s.diffuse("block_blue", (0.15, 0.25, 0.5))
    g.room_shell(s, (0.0, 0.0, 0.0), (W, H, D),
                 {"-x": white, "+x": white, "-y": floor, "+y": white, "-z": white, "+z": white})
    lamp = s.mesh("uplighter_stand")
    lamp.cylinder(stand, (SPOT_AT[0], 0.0, SPOT_AT[2]), 0.15, 0.02, segments=24)
    lamp.cylinder(stand, (SPOT_AT[0], 0.02, SPOT_AT[2]), 0.015, SPOT_AT[1] - 0.07, segments=12)
    s.mesh("block").box(sofa, (2.2, 0.0, 0.6), (3.4, 0.7, 1.4), skip=("-y",))
    s.spot_light("uplight", SPOT_AT, (SPOT_AT[0], H, SPOT_AT[2]), SPOT_CANDELA, INNER, OUTER)
    s.camera("room", (3.7, 1.3, 3.7), (1.3, 1.75, 1.3), 65.0, 1.5)
    return s


if __name__ == "__main__":
    build().write(g.output_folder(__file__), "small-source")
