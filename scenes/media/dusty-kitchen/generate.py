#!/usr/bin/env python3
"""The library's kitchen (scenes/kitchen/generate.py, imported, not copied) with dusty air and
sunbeams: the daylight pane is taken out of the window so the opening is clear, a low sun
(directional light) shines in through it, the walls get an exterior shell (the reveal depth
outside the interior, joined by the window reveals, so sun on the outside never lands on an
interior surface), and the dust is a homogeneous medium inside a closed, outward box just
larger than the room interior (invisible boundary: transmission 1, ior 1.0)."""

import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "tools"))
import gltfgen as g  # noqa: E402

kitchen = g.library_generator("kitchen")

SUN_ELEVATION, SUN_AZIMUTH = 24.0, 22.0   # degrees; azimuth from the window normal (+z) towards +x
SUN_LUX = 100000.0                        # 146.4 W/m^2 perpendicular to the beam
SUN_COLOUR = (1.0, 0.93, 0.82)            # warm, low sun
DUST_SIGMA_S = (0.12, 0.12, 0.12)         # 1/m
DUST_SIGMA_A = (0.01, 0.01, 0.01)         # 1/m
DUST_G = 0.5
MARGIN = 0.005                            # the dust box reaches 5 mm into the walls


def sun_direction():
    """The way the sunlight travels: into the room (+z), down, and towards +x."""
    e, a = math.radians(SUN_ELEVATION), math.radians(SUN_AZIMUTH)
    return (math.cos(e) * math.sin(a), -math.sin(e), math.cos(e) * math.cos(a))


def build():
    s = kitchen.build()
    s.name = "dusty-kitchen"
    s.description = "the kitchen with dusty air and sunbeams through its window"
    W, H, D, T = kitchen.W, kitchen.H, kitchen.D, kitchen.REVEAL
    # The daylight pane closed the window opening: out, so the sun shines in.
    s.remove_mesh("window_pane")
    s.remove_material("window_daylight")

    # Exterior shell T outside the interior (outward faces), the window hole in its north side;
    # the kitchen's reveals (0..-T) join it to the interior wall.
    outside = s.diffuse("exterior_render", (0.5, 0.5, 0.5))
    ext = s.mesh("exterior_shell")
    lo, hi = (-T, -T, -T), (W + T, H + T, D + T)
    ext.box(outside, lo, hi, skip=("-z",))
    ext.axis_rect_with_holes(outside, 2, -T, (lo[0], lo[1]), (hi[0], hi[1]), -1, [kitchen.WINDOW])

    dust = s.medium("dust", DUST_SIGMA_A, DUST_SIGMA_S, DUST_G)
    s.mesh("dust_volume").box(dust, (-MARGIN, -MARGIN, -MARGIN), (W + MARGIN, H + MARGIN, D + MARGIN))

    s.directional_light("sun", sun_direction(), SUN_LUX, SUN_COLOUR)
    return s


if __name__ == "__main__":
    build().write(g.output_folder(__file__), "dusty-kitchen")
