#!/usr/bin/env python3
"""White furnace: a closed room plus a floating cube, every surface a Lambertian emitter of
radiance 1 W/(m^2 sr) with albedo rho. Expected radiance everywhere: 1 / (1 - rho).
Writes furnace-0.5.gltf, furnace-0.8.gltf, furnace-0.9.gltf."""

import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tools"))
import gltfgen as g  # noqa: E402

ROOM = ((0.0, 0.0, 0.0), (4.0, 2.5, 3.0))
CUBE = ((1.6, 0.8, 1.1), (2.4, 1.6, 1.9))  # floats in the middle, touches nothing


def build(rho):
    s = g.Scene(f"furnace-{rho}", f"white furnace, emitted radiance 1, albedo {rho}")
    mat = s.emitter(f"furnace_rho_{rho}", (1.0, 1.0, 1.0), albedo=(rho, rho, rho))
    s.mesh("room").box(mat, *ROOM, inward=True)
    s.mesh("cube").box(mat, *CUBE)
    s.camera("inside", (3.6, 1.8, 2.7), (2.0, 1.1, 1.4), 60.0, 1.5)
    return s


if __name__ == "__main__":
    folder = g.output_folder(__file__)
    for rho in (0.5, 0.8, 0.9):
        build(rho).write(folder, f"furnace-{rho}")
