#!/usr/bin/env python3
"""Thin beam: a large dark hall (16 x 8 x 24 m) filled with a thin medium, lit only by one narrow
spot light (1 deg half-angle) high on the south wall aimed down across the hall at a light target
square on the floor: a bright thin beam in a dark medium."""

import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools"))
import gltfgen as g  # noqa: E402

W, H, D = 16.0, 8.0, 24.0
MEDIUM_SIGMA_S = (0.02, 0.02, 0.02)    # 1/m
MEDIUM_SIGMA_A = (0.001, 0.001, 0.001)  # 1/m
MEDIUM_G = 0.0
SPOT_AT = (12.0, 7.0, 23.6)
SPOT_TARGET = (5.0, 0.0, 4.0)           # the centre of the target square on the floor
SPOT_CANDELA = 2.0e6                    # 2928 W/sr
SPOT_INNER, SPOT_OUTER = 0.8, 1.0       # degrees (half-angles)
TARGET_HALF = 1.5


def build():
    s = g.Scene("stress-thin-beam", "a thin bright spot beam in a large dark medium-filled hall")
    dark = s.diffuse("dark_walls", (0.05, 0.05, 0.05))
    floor = s.diffuse("dark_floor", (0.08, 0.08, 0.08))
    target = s.diffuse("target_light_grey", (0.6, 0.6, 0.6))
    housing = s.diffuse("spot_housing", (0.02, 0.02, 0.02))
    g.room_shell(s, (0.0, 0.0, 0.0), (W, H, D),
                 {"-x": dark, "+x": dark, "-y": floor, "+y": dark, "-z": dark, "+z": dark})
    tx, _, tz = SPOT_TARGET
    s.mesh("target").axis_rect(target, 1, 0.002, (tx - TARGET_HALF, tz - TARGET_HALF),
                               (tx + TARGET_HALF, tz + TARGET_HALF), +1)
    # A small dark bracket on the wall behind the spot (the spot is a point: nothing to see).
    sx, sy, sz = SPOT_AT
    s.mesh("spot_bracket").box(housing, (sx - 0.1, sy - 0.1, sz + 0.1), (sx + 0.1, sy + 0.1, D), skip=("+z",))
    s.spot_light("spot", SPOT_AT, SPOT_TARGET, SPOT_CANDELA, SPOT_INNER, SPOT_OUTER)
    s.scene_medium(MEDIUM_SIGMA_A, MEDIUM_SIGMA_S, MEDIUM_G)
    s.camera("from_target_corner", (1.5, 1.6, 1.5), (7.0, 2.0, 12.0), 62.0, 1.5)
    s.camera("along_beam", (14.5, 6.0, 23.5), (5.0, 0.5, 4.0), 50.0, 1.5)
    return s


if __name__ == "__main__":
    build().write(g.output_folder(__file__), "thin-beam")
