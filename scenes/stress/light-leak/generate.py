#!/usr/bin/env python3
"""Light leaks: two rooms share one floor polygon, one ceiling polygon and the long walls; a
0.2 m wall stands on the floor polygon between them. The west room is lit by a ceiling lamp,
the east room has no light and no opening: it must stay exactly black."""

import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools"))
import gltfgen as g  # noqa: E402

W, H, D = 8.0, 2.5, 4.0
WALL = (3.9, 4.1)          # the dividing wall's x range
LAMP = (20.0, 20.0, 20.0)  # W/(m^2 sr)


def build():
    s = g.Scene("stress-light-leak", "two rooms sharing one floor polygon under one wall")
    white = s.diffuse("white", (0.7, 0.7, 0.7))
    floor = s.diffuse("floor_grey", (0.5, 0.5, 0.5))
    lamp = s.emitter("lamp", LAMP, albedo=(0.8, 0.8, 0.8))
    # Every room face is ONE quad spanning both rooms (the point of the scene).
    g.room_shell(s, (0.0, 0.0, 0.0), (W, H, D),
                 {"-x": white, "+x": white, "-y": floor, "+y": white, "-z": white, "+z": white})
    # The dividing wall touches floor, ceiling and the long walls: those faces are left out.
    s.mesh("dividing_wall").box(white, (WALL[0], 0.0, 0.0), (WALL[1], H, D),
                                skip=("-y", "+y", "-z", "+z"))
    # Lamp: 0.5 x 0.5 m, 1 cm under the ceiling, centred in the west room, facing down.
    cx, cz = 0.5 * WALL[0], 0.5 * D
    s.mesh("lamp").axis_rect(lamp, 1, H - 0.01, (cx - 0.25, cz - 0.25), (cx + 0.25, cz + 0.25), -1)
    s.camera("lit_room", (0.4, 1.6, 3.7), (3.9, 0.35, 1.2), 60.0, 1.5)
    s.camera("dark_room", (7.6, 1.6, 3.7), (4.1, 0.35, 1.2), 60.0, 1.5)
    return s


if __name__ == "__main__":
    build().write(g.output_folder(__file__), "light-leak")
