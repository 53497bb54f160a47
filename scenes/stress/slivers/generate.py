#!/usr/bin/env python3
"""Slivers: a room mirror-symmetric about x = 2 in everything but its meshing. The west half of
the floor and of the north wall are single quads; the east half of the floor is a fan of long
thin triangles, the east half of the north wall 250 strips 1 cm high; the west cube is a plain
box, the east cube the same box with every triangle duplicated (coincident copies)."""

import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools"))
import gltfgen as g  # noqa: E402

W, H, D = 4.0, 2.5, 4.0
LAMP = ((1.8, 1.8), (2.2, 2.2))
LAMP_RADIANCE = (25.0, 25.0, 25.0)
FAN_EAST, FAN_SOUTH = 64, 32     # fan points along x = W and along z = D
STRIPS = 250


def build():
    s = g.Scene("stress-slivers", "long thin and coincident triangles")
    white = s.diffuse("white", (0.7, 0.7, 0.7))
    floor = s.diffuse("floor_grey", (0.5, 0.5, 0.5))
    cube_mat = s.diffuse("cube_orange", (0.7, 0.35, 0.1))
    lamp = s.emitter("lamp", LAMP_RADIANCE, albedo=(0.8, 0.8, 0.8))
    g.room_shell(s, (0.0, 0.0, 0.0), (W, H, D),
                 {"-x": white, "+x": white, "+y": white, "+z": white}, holes={"+y": [LAMP]})
    s.mesh("lamp").axis_rect(lamp, 1, H, LAMP[0], LAMP[1], -1)

    # Floor: west half one quad, east half a fan from (2, 0, 0) over the far edges.
    s.mesh("floor_west_quad").axis_rect(floor, 1, 0.0, (0.0, 0.0), (2.0, D), +1)
    fan = s.mesh("floor_east_fan")
    apex = (2.0, 0.0, 0.0)
    rim = [(W, 0.0, D * i / FAN_EAST) for i in range(FAN_EAST + 1)]
    rim += [(W - 2.0 * i / FAN_SOUTH, 0.0, D) for i in range(1, FAN_SOUTH + 1)]
    rim = [(W, 0.0, 0.0)] + rim[1:]
    for a, b in zip(rim[:-1], rim[1:]):
        p0, p1, p2 = apex, a, b
        if g.cross(g.sub(p1, p0), g.sub(p2, p0))[1] < 0:
            p1, p2 = p2, p1
        fan.tri(floor, p0, p1, p2)

    # North wall (z = 0): west half one quad, east half thin horizontal strips.
    s.mesh("north_west_quad").axis_rect(white, 2, 0.0, (0.0, 0.0), (2.0, H), +1)
    strips = s.mesh("north_east_strips")
    for i in range(STRIPS):
        strips.axis_rect(white, 2, 0.0, (2.0, H * i / STRIPS), (W, H * (i + 1) / STRIPS), +1)

    s.mesh("cube_west").box(cube_mat, (0.9, 0.0, 2.3), (1.5, 0.6, 2.9), skip=("-y",))
    dup = s.mesh("cube_east_duplicated")
    for _ in range(2):
        dup.box(cube_mat, (2.5, 0.0, 2.3), (3.1, 0.6, 2.9), skip=("-y",))

    s.camera("symmetric", (2.0, 1.45, 3.9), (2.0, 0.65, 0.0), 70.0, 4.0 / 3.0)
    return s


if __name__ == "__main__":
    build().write(g.output_folder(__file__), "slivers")
