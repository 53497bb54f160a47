#!/usr/bin/env python3
"""Fog seen only via a mirror or through glass. Two rooms side by side share a 0.2 m wall: room A
(x 0..4, clear air) holds the cameras, room B (x 4.2..8.2) is filled with fog (a closed, outward
box with an invisible boundary reaching 5 mm into room B's walls) and holds the only lamp. The
shared wall has a glazed window (a closed 10 mm pane, ior 1.5) and an open doorway. One camera
looks at the fog through the window; the other faces away from room B at a mirror on room A's
west wall that shows the doorway and the fog behind it."""

import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools"))
import gltfgen as g  # noqa: E402

H, D = 3.0, 4.0
A_X1, B_X0, B_X1 = 4.0, 4.2, 8.2          # room A x 0..4, shared wall 4..4.2, room B 4.2..8.2
WINDOW = ((0.9, 0.5), (2.1, 1.9))         # in the shared wall, (y0, z0), (y1, z1)
DOORWAY = ((0.0, 2.9), (2.1, 3.8))        # open, no glass
PANE_X, PANE_HALF = 4.1, 0.005
MIRROR = ((0.4, 2.0), (2.6, 3.95))        # on room A's west wall, (y0, z0), (y1, z1)
FOG_SIGMA_S = (0.25, 0.25, 0.25)          # 1/m
FOG_SIGMA_A = (0.02, 0.02, 0.02)          # 1/m
FOG_G = 0.2
MARGIN = 0.005
LAMP = (30.0, 30.0, 30.0)                 # W/(m^2 sr)
LAMP_CENTRE, LAMP_HALF = (6.6, 2.0), 0.3  # (x, z) on room B's ceiling


def build():
    s = g.Scene("stress-fog-through-mirror", "fog seen only via a mirror or through glass")
    white = s.diffuse("white", (0.7, 0.7, 0.7))
    floor = s.diffuse("floor_grey", (0.45, 0.45, 0.45))
    column = s.diffuse("column_terracotta", (0.6, 0.3, 0.2))
    frame = s.diffuse("mirror_frame", (0.2, 0.2, 0.2))
    mirror = s.mirror("mirror", (0.93, 0.93, 0.93))
    glass = s.glass("window_glass")
    lamp = s.emitter("ceiling_lamp", LAMP)
    fog = s.medium("fog", FOG_SIGMA_A, FOG_SIGMA_S, FOG_G)

    holes = [WINDOW, DOORWAY]
    mats = {"-x": white, "+x": white, "-y": floor, "+y": white, "-z": white, "+z": white}
    g.room_shell(s, (0.0, 0.0, 0.0), (A_X1, H, D), mats, holes={"+x": holes},
                 names={f: "room_a_" + g.FACE_NAMES[f] for f in mats})
    g.room_shell(s, (B_X0, 0.0, 0.0), (B_X1, H, D), mats, holes={"-x": holes},
                 names={f: "room_b_" + g.FACE_NAMES[f] for f in mats})
    reveals = s.mesh("reveals")
    for (y0, z0), (y1, z1) in holes:
        # The reveals run through the wall; a doorway has no sill (its bottom is the floor line).
        sides = ((0, y0, +1), (0, y1, -1), (1, z0, +1), (1, z1, -1))
        for k, value, facing in sides:
            if k == 0 and value == 0.0:
                continue
            if k == 0:
                reveals.axis_rect(white, 1, value, (A_X1, z0), (B_X0, z1), facing)
            else:
                reveals.axis_rect(white, 2, value, (A_X1, y0), (B_X0, y1), facing)
    (wy0, wz0), (wy1, wz1) = WINDOW
    s.mesh("window_pane").box(glass, (PANE_X - PANE_HALF, wy0 + 0.001, wz0 + 0.001),
                              (PANE_X + PANE_HALF, wy1 - 0.001, wz1 - 0.001))
    # The doorway's floor strip between the rooms.
    (dy0, dz0), (dy1, dz1) = DOORWAY
    s.mesh("threshold").axis_rect(floor, 1, 0.0, (A_X1, dz0), (B_X0, dz1), +1)

    # Mirror on room A's west wall in a frame 2 cm proud of the wall.
    (my0, mz0), (my1, mz1) = MIRROR
    s.mesh("mirror").axis_rect(mirror, 0, 0.02, (my0, mz0), (my1, mz1), +1)
    f = s.mesh("mirror_frame")
    fw = 0.03
    f.box(frame, (0.0, my0 - fw, mz0 - fw), (0.02, my1 + fw, mz0), skip=("-x",))
    f.box(frame, (0.0, my0 - fw, mz1), (0.02, my1 + fw, mz1 + fw), skip=("-x",))
    f.box(frame, (0.0, my0 - fw, mz0), (0.02, my0, mz1), skip=("-x", "-z", "+z"))
    f.box(frame, (0.0, my1, mz0), (0.02, my1 + fw, mz1), skip=("-x", "-z", "+z"))

    # Room B: a column in the fog (its silhouette shows the fog's depth) and the lamp.
    s.mesh("column").box(column, (6.0, 0.0, 3.0), (6.4, H, 3.4), skip=("-y", "+y"))
    lx, lz = LAMP_CENTRE
    s.mesh("ceiling_lamp").axis_rect(lamp, 1, H - 0.01, (lx - LAMP_HALF, lz - LAMP_HALF),
                                     (lx + LAMP_HALF, lz + LAMP_HALF), -1)
    s.mesh("fog_volume").box(fog, (B_X0 - MARGIN, -MARGIN, -MARGIN), (B_X1 + MARGIN, H + MARGIN, D + MARGIN))

    s.camera("through_glass", (2.0, 1.5, 1.2), (6.0, 1.4, 1.2), 42.0, 1.5)
    s.camera("via_mirror", (2.6, 1.55, 3.2), (0.0, 1.35, 2.95), 55.0, 1.5)
    return s


if __name__ == "__main__":
    build().write(g.output_folder(__file__), "fog-through-mirror")
