#!/usr/bin/env python3
"""Sun patch: the thin-blinds room (scenes/stress/thin-blinds, imported, not copied) with its
blinds taken down, so sunlight falls through the bare window onto one bright patch of floor and
lights the rest of the room only by reflection from it. The case the link mixture of pass 2 is
made for: nearly all indirect light at most points comes from one small, bright region."""

import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools"))
import gltfgen as g  # noqa: E402

blinds = g.library_generator(os.path.join("stress", "thin-blinds"))


def build():
    s = blinds.build()
    s.name = "stress-sun-patch"
    s.description = "sunlight through a bare window: one sun patch lights the room"
    s.remove_mesh("blinds")
    s.remove_material("slat_white")
    s.remove_material("rail_grey")
    s.cameras = [c for c in s.cameras if c[0] == "room"]
    s.camera("from_window", (0.6, 1.5, 0.5), (3.2, 0.6, 3.0), 70.0, 1.5)
    return s


if __name__ == "__main__":
    build().write(g.output_folder(__file__), "sun-patch")
