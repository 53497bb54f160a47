#!/usr/bin/env python3
"""Mirror room: the only light is an emitter at the closed end of a black tube on the west wall;
the tube's opening faces a 45-degree mirror that throws the light down onto the floor. The
emitter sees only the black tube interior and the mirror: every diffuse surface is lit only via
the mirror (light -> specular -> diffuse)."""

import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools"))
import gltfgen as g  # noqa: E402

W, H, D = 5.0, 2.6, 4.0
AXIS_Y, AXIS_Z = 2.25, 2.0        # tube axis along +x
TUBE_LEN, INNER, OUTER = 1.0, 0.1, 0.11  # half sizes of the square section
EMITTER = (20000.0, 20000.0, 20000.0)  # W/(m^2 sr)
MIRROR_CENTRE = (1.35, AXIS_Y, AXIS_Z)
MIRROR_HALF = (0.35, 0.30)         # along the slope, along z


def build():
    s = g.Scene("stress-mirror-room", "room lit only through a mirror")
    white = s.diffuse("white", (0.7, 0.7, 0.7))
    floor = s.diffuse("floor_grey", (0.55, 0.55, 0.55))
    black = s.diffuse("tube_inside_black", (0.0, 0.0, 0.0))
    grey = s.diffuse("tube_outside_grey", (0.4, 0.4, 0.4))
    mirror = s.mirror("mirror", (0.95, 0.95, 0.95))
    emitter = s.emitter("hidden_emitter", EMITTER)
    hole = ((AXIS_Y - INNER, AXIS_Z - INNER), (AXIS_Y + INNER, AXIS_Z + INNER))
    g.room_shell(s, (0.0, 0.0, 0.0), (W, H, D),
                 {"-x": white, "+x": white, "-y": floor, "+y": white, "-z": white, "+z": white},
                 holes={"-x": [hole]})
    # The emitter fills the wall hole, facing +x along the tube.
    s.mesh("hidden_emitter").axis_rect(emitter, 0, 0.0, hole[0], hole[1], +1)
    # Square tube from the wall to x = TUBE_LEN: black inner faces looking at the axis, grey outer
    # faces looking away from it (1 cm wall thickness).
    tube = s.mesh("light_tube")
    for sign in (-1, 1):
        for half, mat, facing in ((INNER, black, -sign), (OUTER, grey, sign)):
            # plane y = const spans (x, z); plane z = const spans (x, y)
            tube.axis_rect(mat, 1, AXIS_Y + sign * half, (0.0, AXIS_Z - half), (TUBE_LEN, AXIS_Z + half), facing)
            tube.axis_rect(mat, 2, AXIS_Z + sign * half, (0.0, AXIS_Y - half), (TUBE_LEN, AXIS_Y + half), facing)
    # The rim at the mouth: a square ring facing +x.
    tube.axis_rect_with_holes(grey, 0, TUBE_LEN, (AXIS_Y - OUTER, AXIS_Z - OUTER),
                              (AXIS_Y + OUTER, AXIS_Z + OUTER), +1, [hole])

    # Mirror: a 1 cm slab tilted 45 degrees, its mirror face looking back at the tube and down.
    n = g.normalize((-1.0, -1.0, 0.0))
    u = g.normalize((1.0, -1.0, 0.0))
    v = (0.0, 0.0, 1.0)
    t = 0.005
    centre = g.sub(MIRROR_CENTRE, g.scale(n, t))  # the mirror face passes through MIRROR_CENTRE
    s.mesh("mirror").oriented_box(grey, centre, (n, u, v), (t, MIRROR_HALF[0], MIRROR_HALF[1]),
                                  face_mats={(0, 1): mirror})
    s.camera("room", (4.6, 1.7, 3.7), (1.4, 0.6, 2.0), 65.0, 1.5)
    # Standing in the reflected beam: the emitter is seen in the mirror (the path light takes).
    s.camera("under_mirror", (1.42, 1.45, 2.08), (1.2, 2.4, 1.9), 55.0, 1.5)
    return s


if __name__ == "__main__":
    build().write(g.output_folder(__file__), "mirror-room")
