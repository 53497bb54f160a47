#!/usr/bin/env python3
"""Absorbing glass: a glass of red wine and a tinted glass block on a table under a pendant lamp,
in a small closed room. The wine glass is one closed, outward solid of clear glass (bowl walls,
stem and foot; KHR_materials_volume without attenuation, ior 1.5); the wine is a closed, outward
mesh (KHR_materials_volume, deep red attenuation, ior 1.33) whose side and bottom lie 0.3 mm
inside the glass wall, so that it overlaps the glass instead of leaving an air gap or sharing a
surface with it (the stack of media crossed decides the overlap: the last entered wins)."""

import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools"))
import furniture  # noqa: E402
import gltfgen as g  # noqa: E402

W, H, D = 3.5, 2.6, 3.5
TABLE = (1.75, 0.75, 0.75)              # centre x, centre z, top height (near the north wall)
GLASS_AT = (1.70, 0.85)                 # x, z of the wine glass axis
BLOCK = ((1.80, 0.93), (1.92, 0.99))    # (x0, z0), (x1, z1) of the tinted block, 0.12 x 0.06 m
BLOCK_HEIGHT = 0.04
LAMP = (180.0, 160.0, 130.0)            # W/(m^2 sr), warm white disk
LAMP_RADIUS = 0.06
LAMP_HEIGHT = 0.60                      # disk above the table top

# Bowl: the inner wall is the half-ellipse (BOWL_A, BOWL_B) about height BOWL_C above the foot,
# from its bottom up to RIM_DEG; the outer wall is the same ellipse grown by WALL.
BOWL_A, BOWL_B, BOWL_C = 0.042, 0.050, 0.140
WALL = 0.0018
RIM_DEG = 40.0
STEM_R = 0.0045
WINE_TOP = 0.128                         # above the foot
WINE_OVERLAP = 0.0003                    # the wine reaches this far into the glass wall
WINE_COLOUR, WINE_DISTANCE = (0.75, 0.12, 0.16), 0.02      # attenuationColor at attenuationDistance (m)
BLOCK_COLOUR, BLOCK_DISTANCE = (0.30, 0.70, 0.72), 0.05


def ellipse(a, b, deg):
    t = math.radians(deg)
    return (a * math.cos(t), BOWL_C + b * math.sin(t))


def glass_profile():
    """Cavity bottom centre, up the inner wall, across the rim, down the outer wall, stem, foot,
    base centre (the lathe's front is on the left of the walk: the cavity side going up, the
    outside coming down)."""
    pts = [(0.0, BOWL_C - BOWL_B)]
    pts += [ellipse(BOWL_A, BOWL_B, d) for d in range(-80, int(RIM_DEG) + 1, 10)]
    a, b = BOWL_A + WALL, BOWL_B + WALL
    pts += [ellipse(a, b, d) for d in range(int(RIM_DEG), -71, -10)]
    pts += [(STEM_R, BOWL_C - b - 0.010), (STEM_R, 0.010), (0.012, 0.006), (0.036, 0.003), (0.036, 0.0),
            (0.0, 0.0)]
    return pts


def wine_profile():
    """Top disk from the axis out into the glass wall, then down the wall (0.3 mm outside the inner
    surface) to the bottom centre."""
    a, b = BOWL_A + WINE_OVERLAP, BOWL_B + WINE_OVERLAP
    top_deg = math.degrees(math.asin((WINE_TOP - BOWL_C) / b))
    pts = [(0.0, WINE_TOP), ellipse(a, b, top_deg)]
    pts += [ellipse(a, b, d) for d in range(-10, -81, -10) if d < top_deg]
    pts.append((0.0, BOWL_C - b))
    return pts


def build():
    s = g.Scene("wine-glass", "a glass of red wine and a tinted glass block under a lamp")
    wall = s.diffuse("wall_warm_grey", (0.62, 0.60, 0.56))
    ceiling = s.diffuse("ceiling_white", (0.80, 0.80, 0.78))
    floor = s.diffuse("floor_oak", (0.40, 0.28, 0.18))
    cloth = s.diffuse("tablecloth_linen", (0.78, 0.76, 0.70))
    table_wood = s.diffuse("table_wood", (0.35, 0.22, 0.12))
    shade_mat = s.diffuse("lamp_shade", (0.75, 0.72, 0.65))
    cord = s.diffuse("lamp_cord", (0.05, 0.05, 0.05))
    lamp = s.emitter("lamp_disk", LAMP, albedo=(0.8, 0.8, 0.8))
    glass = s.clear_glass_volume("glass_clear", ior=1.5, thickness=0.002)
    wine = s.absorbing_glass("red_wine", WINE_COLOUR, WINE_DISTANCE, ior=1.33, thickness=0.08)
    tinted = s.absorbing_glass("tinted_glass", BLOCK_COLOUR, BLOCK_DISTANCE, ior=1.5, thickness=0.04)

    g.room_shell(s, (0.0, 0.0, 0.0), (W, H, D),
                 {"-x": wall, "+x": wall, "-y": floor, "+y": ceiling, "-z": wall, "+z": wall})
    tx, tz, th = TABLE
    furniture.table(s.mesh("table"), table_wood, tx, tz, 1.0, 0.8, th - 0.002)
    # A linen cloth on the top (2 mm), light enough to show the coloured shadows and caustics.
    s.mesh("tablecloth").box(cloth, (tx - 0.5, th - 0.002, tz - 0.4), (tx + 0.5, th, tz + 0.4), skip=("-y",))

    foot = (GLASS_AT[0], th + 0.0005, GLASS_AT[1])
    s.mesh("wine_glass").lathe(glass, glass_profile(), foot, 36)
    s.mesh("wine").lathe(wine, wine_profile(), foot, 36)
    (bx0, bz0), (bx1, bz1) = BLOCK
    s.mesh("tinted_block").box(tinted, (bx0, th + 0.0005, bz0), (bx1, th + 0.0005 + BLOCK_HEIGHT, bz1))

    # Pendant lamp: a shallow shade (thin shell) with the emitter disk facing down inside it.
    lamp_at = (tx, th + LAMP_HEIGHT - 0.10, tz)
    s.mesh("lamp_shade").lathe(shade_mat, [(0.0, 0.16), (0.04, 0.16), (0.16, 0.0), (0.15, 0.0),
                                           (0.034, 0.148), (0.0, 0.148)], lamp_at, 40)
    s.mesh("lamp_disk").lathe(lamp, [(LAMP_RADIUS, 0.10), (0.0, 0.10)], lamp_at, 40)
    s.mesh("lamp_cord").box(cord, (tx - 0.004, lamp_at[1] + 0.16, tz - 0.004), (tx + 0.004, H, tz + 0.004),
                            skip=("-y", "+y"))

    s.camera("close", (1.86, th + 0.17, 1.36), (1.775, th + 0.075, 0.89), 34.0, 1.5)
    s.camera("table", (tx + 0.75, th + 0.62, tz + 0.95), (tx, th + 0.04, tz - 0.05), 40.0, 1.5)
    return s


if __name__ == "__main__":
    build().write(g.output_folder(__file__), "wine-glass")
