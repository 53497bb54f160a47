#!/usr/bin/env python3
"""Dense fog: a closed 6 x 3 x 6 m room filled with fog of optical depth 15 across its width
(sigma_t 2.5 1/m, albedo 0.96), lit by one small emissive sphere; three grey pillars stand at
different distances from the camera so that the fog's fading with depth can be read."""

import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools"))
import gltfgen as g  # noqa: E402

W, H, D = 6.0, 3.0, 6.0
FOG_SIGMA_S = (2.4, 2.4, 2.4)   # 1/m
FOG_SIGMA_A = (0.1, 0.1, 0.1)   # 1/m
FOG_G = 0.3
LAMP_AT, LAMP_RADIUS = (3.0, 1.6, 3.0), 0.1
LAMP = (300.0, 285.0, 262.5)     # W/(m^2 sr)


def build():
    s = g.Scene("stress-dense-fog", "room-sized fog of optical depth 15 lit by a small lamp")
    white = s.diffuse("white", (0.7, 0.7, 0.7))
    floor = s.diffuse("floor_grey", (0.5, 0.5, 0.5))
    pillar = s.diffuse("pillar_grey", (0.6, 0.6, 0.6))
    lamp = s.emitter("lamp_sphere", LAMP)
    g.room_shell(s, (0.0, 0.0, 0.0), (W, H, D),
                 {"-x": white, "+x": white, "-y": floor, "+y": white, "-z": white, "+z": white})
    pillars = s.mesh("pillars")
    for (x, z) in ((2.0, 4.6), (3.9, 3.6), (2.2, 1.2)):   # 1.5, 2.4 and 4.7 m from the camera `room`
        pillars.box(pillar, (x - 0.15, 0.0, z - 0.15), (x + 0.15, H, z + 0.15), skip=("-y", "+y"))
    s.mesh("lamp_sphere").sphere(lamp, LAMP_AT, LAMP_RADIUS, 2)
    s.scene_medium(FOG_SIGMA_A, FOG_SIGMA_S, FOG_G)
    s.camera("room", (2.9, 1.5, 5.8), (3.0, 1.4, 0.0), 60.0, 1.5)
    s.camera("near_lamp", (4.5, 1.7, 2.1), LAMP_AT, 60.0, 1.5)
    return s


if __name__ == "__main__":
    build().write(g.output_folder(__file__), "dense-fog")
