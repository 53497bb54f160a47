#!/usr/bin/env python3
"""Thin blinds: sunlight (a directional light) enters a closed room only through one window
opening with thin horizontal slats in front of it, casting a striped sun patch on the floor.
The room has an exterior shell 0.15 m outside the interior walls (so sun hitting the outside
never touches an interior surface) joined at the window by reveal faces."""

import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools"))
import gltfgen as g  # noqa: E402

W, H, D = 4.0, 2.6, 4.0
T = 0.15                             # wall thickness
WINDOW = ((0.8, 1.2), (2.2, 2.8))    # west wall: (y0, z0), (y1, z1)
SUN_ELEVATION, SUN_AZIMUTH = 35.0, 20.0
SUN_LUX = 100000.0                   # 146.4 W/m^2
SLAT_PITCH, SLAT_WIDTH, SLAT_THICKNESS, SLAT_TILT = 0.05, 0.05, 0.002, 10.0


def sun_direction():
    e, a = math.radians(SUN_ELEVATION), math.radians(SUN_AZIMUTH)
    return (math.cos(e) * math.cos(a), -math.sin(e), math.cos(e) * math.sin(a))


def build():
    s = g.Scene("stress-thin-blinds", "sunlight through slatted blinds")
    white = s.diffuse("white", (0.7, 0.7, 0.7))
    floor = s.diffuse("floor_wood", (0.45, 0.33, 0.22))
    outside = s.diffuse("exterior_render", (0.5, 0.5, 0.5))
    slat_mat = s.diffuse("slat_white", (0.8, 0.8, 0.8))
    rail = s.diffuse("rail_grey", (0.5, 0.5, 0.5))
    g.room_shell(s, (0.0, 0.0, 0.0), (W, H, D),
                 {"-x": white, "+x": white, "-y": floor, "+y": white, "-z": white, "+z": white},
                 holes={"-x": [WINDOW]})
    # Exterior shell: a box T outside the interior, outward faces, with the same window hole.
    ext = s.mesh("exterior_shell")
    lo, hi = (-T, -T, -T), (W + T, H + T, D + T)
    ext.box(outside, lo, hi, skip=("-x",))
    ext.axis_rect_with_holes(outside, 0, -T, (lo[1], lo[2]), (hi[1], hi[2]), -1, [WINDOW])
    (y0, z0), (y1, z1) = WINDOW
    g.opening_reveals(s.mesh("window_reveal"), white, 0, 0.0, +1, (y0, z0), (y1, z1), T)

    blinds = s.mesh("blinds")
    a = math.radians(SLAT_TILT)
    width_axis = (math.cos(a), -math.sin(a), 0.0)  # room-side edge 10 degrees lower
    thick_axis = (math.sin(a), math.cos(a), 0.0)
    n = int(round((y1 - y0) / SLAT_PITCH))
    for i in range(n):
        y = y0 + SLAT_PITCH * (i + 0.5)
        blinds.oriented_box(slat_mat, (0.05, y, 0.5 * (z0 + z1)), (width_axis, thick_axis, (0.0, 0.0, 1.0)),
                            (0.5 * SLAT_WIDTH, 0.5 * SLAT_THICKNESS, 0.5 * (z1 - z0) + 0.03))
    blinds.box(rail, (0.01, y1 + 0.01, z0 - 0.05), (0.09, y1 + 0.05, z1 + 0.05))

    s.directional_light("sun", sun_direction(), SUN_LUX)
    s.camera("room", (3.7, 1.6, 3.7), (1.3, 0.45, 1.9), 65.0, 1.5)
    s.camera("blinds_close", (2.4, 1.3, 0.6), (0.05, 1.45, 2.0), 55.0, 1.5)
    return s


if __name__ == "__main__":
    build().write(g.output_folder(__file__), "thin-blinds")
