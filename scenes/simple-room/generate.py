#!/usr/bin/env python3
"""A simple room: one window whose pane is a Lambertian daylight emitter facing in, a table,
a chair with thin legs, a wall shelf with books, one coloured wall (east) for colour bleeding."""

import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tools"))
import furniture  # noqa: E402
import gltfgen as g  # noqa: E402

W, H, D = 4.0, 2.7, 5.0
WINDOW = ((0.9, 1.5), (2.1, 3.0))  # on the west wall x = 0: (y0, z0), (y1, z1)
REVEAL = 0.2
DAYLIGHT = (9.0, 9.5, 10.0)  # W/(m^2 sr)


def build():
    s = g.Scene("simple-room", "simple room lit by one window")
    wall = s.diffuse("wall_white", (0.78, 0.78, 0.76))
    ceiling = s.diffuse("ceiling_white", (0.82, 0.82, 0.82))
    coloured = s.diffuse("wall_red", (0.62, 0.16, 0.10))
    floor = s.diffuse("floor_oak", (0.42, 0.30, 0.19))
    wood = s.diffuse("table_wood", (0.50, 0.34, 0.20))
    chair_mat = s.diffuse("chair_blue", (0.12, 0.22, 0.45))
    shelf_mat = s.diffuse("shelf_white", (0.75, 0.75, 0.72))
    book_mats = [s.diffuse("book_green", (0.10, 0.35, 0.15)), s.diffuse("book_yellow", (0.70, 0.55, 0.10)),
                 s.diffuse("book_grey", (0.35, 0.35, 0.38)), s.diffuse("book_cream", (0.70, 0.65, 0.50))]
    pane = s.emitter("window_daylight", DAYLIGHT)

    g.room_shell(s, (0.0, 0.0, 0.0), (W, H, D),
                 {"-x": wall, "+x": coloured, "-y": floor, "+y": ceiling, "-z": wall, "+z": wall},
                 holes={"-x": [WINDOW]})
    (y0, z0), (y1, z1) = WINDOW
    g.opening_reveals(s.mesh("window_reveal"), wall, 0, 0.0, +1, (y0, z0), (y1, z1), REVEAL)
    s.mesh("window_pane").axis_rect(pane, 0, -REVEAL, (y0, z0), (y1, z1), +1)

    furniture.table(s.mesh("table"), wood, 2.0, 2.2, 1.2, 0.8, 0.74)
    furniture.chair(s.mesh("chair"), chair_mat, 2.0, 2.95, "-z", leg=0.02)

    shelf = s.mesh("shelf")
    shelf.box(shelf_mat, (2.2, 1.40, 0.0), (3.4, 1.425, 0.25), skip=("-z",))
    for bx in (2.35, 3.23):  # brackets under the board
        shelf.box(shelf_mat, (bx, 1.25, 0.0), (bx + 0.02, 1.40, 0.18), skip=("-z", "+y"))
    furniture.books(s.mesh("books"), book_mats, 2.3, 1.425, 0.03, 22, seed=7)

    s.camera("view", (3.3, 1.55, 4.7), (1.2, 0.95, 1.0), 62.0, 1.5)
    s.camera("window_side", (0.6, 1.5, 4.6), (3.2, 0.8, 1.2), 62.0, 1.5)
    return s


if __name__ == "__main__":
    build().write(g.output_folder(__file__), "simple-room")
