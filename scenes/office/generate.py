#!/usr/bin/env python3
"""An office (8 x 3 x 6 m): four desks with monitors and chairs, six ceiling area lights
(emissive panels facing down), a glass partition closing off a meeting room, a long window
(Lambertian daylight pane) behind thin tilted blind slats, and a textured carpet (carpet.png)."""

import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tools"))
import furniture  # noqa: E402
import gltfgen as g  # noqa: E402

W, H, D = 8.0, 3.0, 6.0
WINDOW = ((0.9, 1.0), (2.3, 5.0))   # west wall x = 0: (y0, z0), (y1, z1)
REVEAL = 0.2
DAYLIGHT = (7.2, 7.6, 8.0)          # W/(m^2 sr)
PANEL = (14.25, 14.7, 15.0)         # W/(m^2 sr), ceiling panels
PARTITION_X = 5.5
PARTITION_Z = 3.5
SLAT_TILT_DEG = 40.0
SLAT_PITCH = 0.045


def carpet_pixel(x, y):
    """256 x 256 loop-pile carpet: blue-grey, per-tuft noise, a faint 32 px grid of darker rows."""
    tuft = g.hash01(x // 2, y // 2, 3)
    fine = g.hash01(x, y, 9)
    row = 0.85 if (y % 32) in (0, 1) else 1.0
    k = (0.75 + 0.35 * tuft + 0.1 * (fine - 0.5)) * row
    return tuple(g.srgb8(c * k) for c in (0.16, 0.19, 0.25))


def build():
    s = g.Scene("office", "open-plan office for twopass")
    carpet_tex = s.texture_png("carpet.png", 256, 256, carpet_pixel)
    wall = s.diffuse("wall_white", (0.76, 0.76, 0.74))
    ceiling_mat = s.diffuse("ceiling_tiles", (0.82, 0.82, 0.82))
    carpet = s.diffuse("carpet", (1.0, 1.0, 1.0), texture=carpet_tex)
    desk_top = s.diffuse("desk_top_birch", (0.62, 0.52, 0.38))
    desk_leg = s.diffuse("desk_frame_grey", (0.30, 0.30, 0.32))
    monitor = s.diffuse("monitor_black", (0.03, 0.03, 0.03))
    chair_mat = s.diffuse("chair_fabric", (0.15, 0.15, 0.17))
    slat_mat = s.diffuse("blind_slat", (0.80, 0.80, 0.78))
    alu = s.diffuse("aluminium_frame", (0.55, 0.56, 0.58))
    housing = s.diffuse("light_housing", (0.70, 0.70, 0.70))
    meeting_table = s.diffuse("meeting_table_walnut", (0.28, 0.17, 0.10))
    cabinet = s.diffuse("cabinet_white", (0.72, 0.72, 0.70))
    plant_pot = s.diffuse("plant_pot", (0.55, 0.30, 0.18))
    leaves = s.diffuse("plant_leaves", (0.08, 0.28, 0.07))
    glass = s.glass("glass")
    pane = s.emitter("window_daylight", DAYLIGHT)
    panel = s.emitter("ceiling_panel", PANEL, albedo=(0.8, 0.8, 0.8))

    g.room_shell(s, (0.0, 0.0, 0.0), (W, H, D),
                 {"-x": wall, "+x": wall, "-y": carpet, "+y": ceiling_mat, "-z": wall, "+z": wall},
                 holes={"-x": [WINDOW]}, uv_scales={"-y": 0.5})
    (wy0, wz0), (wy1, wz1) = WINDOW
    g.opening_reveals(s.mesh("window_reveal"), wall, 0, 0.0, +1, (wy0, wz0), (wy1, wz1), REVEAL)
    s.mesh("window_pane").axis_rect(pane, 0, -REVEAL, (wy0, wz0), (wy1, wz1), +1)

    # Blinds: thin slats tilted about their long (z) axis, hanging just inside the window.
    blinds = s.mesh("window_blinds")
    a = math.radians(SLAT_TILT_DEG)
    width_axis = (math.cos(a), -math.sin(a), 0.0)   # room-side edge lower than the window side
    thick_axis = (math.sin(a), math.cos(a), 0.0)
    n_slats = int((wy1 - wy0) / SLAT_PITCH)
    for i in range(n_slats):
        y = wy0 + SLAT_PITCH * (i + 0.5)
        blinds.oriented_box(slat_mat, (0.07, y, 0.5 * (wz0 + wz1)),
                            (width_axis, thick_axis, (0.0, 0.0, 1.0)),
                            (0.025, 0.001, 0.5 * (wz1 - wz0) + 0.04))
    blinds.box(alu, (0.03, wy1 + 0.01, wz0 - 0.05), (0.11, wy1 + 0.06, wz1 + 0.05))

    # Ceiling panels: emitters facing down, 2 cm below the ceiling in open housings.
    lights = s.mesh("ceiling_lights")
    for cx in (2.0, 4.0, 6.5):
        for cz in (1.8, 4.2):
            x0, x1, z0, z1 = cx - 0.6, cx + 0.6, cz - 0.3, cz + 0.3
            lights.axis_rect(panel, 1, H - 0.02, (x0, z0), (x1, z1), -1)
            lights.box(housing, (x0 - 0.02, H - 0.02, z0 - 0.02), (x1 + 0.02, H, z1 + 0.02),
                       skip=("-y", "+y"))
            for (lo, hi) in (((x0 - 0.02, z0 - 0.02), (x1 + 0.02, z0)), ((x0 - 0.02, z1), (x1 + 0.02, z1 + 0.02)),
                             ((x0 - 0.02, z0), (x0, z1)), ((x1, z0), (x1 + 0.02, z1))):
                lights.axis_rect(housing, 1, H - 0.02, lo, hi, -1)

    # Desks: 1.4 x 0.7 on a grey frame, a monitor at the back (-z), a chair in front (+z).
    desks = s.mesh("desks")
    screens = s.mesh("monitors")
    chairs = s.mesh("chairs")
    for dx in (1.9, 3.7):
        for dz in (2.0, 4.2):
            x0, x1, z0, z1 = dx - 0.7, dx + 0.7, dz - 0.35, dz + 0.35
            desks.box(desk_top, (x0, 0.72, z0), (x1, 0.745, z1))
            for lx in (x0 + 0.03, x1 - 0.07):
                desks.box(desk_leg, (lx, 0.0, z0 + 0.05), (lx + 0.04, 0.72, z0 + 0.09), skip=("-y", "+y"))
                desks.box(desk_leg, (lx, 0.0, z1 - 0.09), (lx + 0.04, 0.72, z1 - 0.05), skip=("-y", "+y"))
            desks.box(desk_leg, (x0 + 0.07, 0.40, z0 + 0.06), (x1 - 0.07, 0.70, z0 + 0.08))
            screens.box(monitor, (dx - 0.28, 0.745, z0 + 0.10), (dx + 0.28, 0.755, z0 + 0.28), skip=("-y",))
            screens.box(monitor, (dx - 0.02, 0.755, z0 + 0.15), (dx + 0.02, 0.90, z0 + 0.17), skip=("-y",))
            screens.box(monitor, (dx - 0.30, 0.90, z0 + 0.14), (dx + 0.30, 1.25, z0 + 0.17))
            furniture.chair(chairs, chair_mat, dx, z1 + 0.35, "-z", seat=0.46, seat_height=0.47,
                            back_height=0.5, leg=0.03)

    # Glass partition at x = 5.5 from the north wall to z = 3.5: aluminium rails and posts,
    # 10 mm panes (closed boxes) with 1 mm clearance to the frame.
    frame = s.mesh("partition_frame")
    px0, px1 = PARTITION_X - 0.025, PARTITION_X + 0.025
    frame.box(alu, (px0, 0.0, 0.0), (px1, 0.05, PARTITION_Z), skip=("-y", "-z"))
    frame.box(alu, (px0, H - 0.05, 0.0), (px1, H, PARTITION_Z), skip=("+y", "-z"))
    frame.box(alu, (px0, 0.05, 1.725), (px1, H - 0.05, 1.775), skip=("-y", "+y"))
    frame.box(alu, (px0, 0.05, PARTITION_Z - 0.05), (px1, H - 0.05, PARTITION_Z), skip=("-y", "+y"))
    panes = s.mesh("glass_partition")
    for z0, z1 in ((0.001, 1.724), (1.776, PARTITION_Z - 0.051)):
        panes.box(glass, (PARTITION_X - 0.005, 0.051, z0), (PARTITION_X + 0.005, H - 0.051, z1))

    # Meeting room behind the glass: a table and four chairs.
    furniture.table(s.mesh("meeting_table"), meeting_table, 6.75, 1.75, 1.0, 1.8, 0.74, leg=0.06)
    mchairs = s.mesh("meeting_chairs")
    for cz in (1.2, 2.3):
        furniture.chair(mchairs, chair_mat, 6.0, cz, "+x", seat=0.46, seat_height=0.47, back_height=0.5)
        furniture.chair(mchairs, chair_mat, 7.5, cz, "-x", seat=0.46, seat_height=0.47, back_height=0.5)

    # Storage along the south wall and a plant.
    store = s.mesh("cabinets")
    for i in range(4):
        x0 = 1.0 + 0.82 * i
        store.box(cabinet, (x0 + 0.002, 0.0, D - 0.45), (x0 + 0.818, 1.1, D), skip=("-y", "+z"))
    plant = s.mesh("plant")
    plant.lathe(plant_pot, [(0.0, 0.42), (0.19, 0.42), (0.15, 0.0), (0.0, 0.0)], (5.0, 0.0, 5.4), 24)
    plant.sphere(leaves, (5.0, 0.78, 5.4), 0.34, 2)

    s.camera("open_plan", (7.6, 1.65, 5.7), (1.0, 1.05, 2.6), 64.0, 1.5)
    s.camera("meeting_room", (7.7, 1.5, 0.4), (1.0, 1.15, 3.2), 64.0, 1.5)
    return s


if __name__ == "__main__":
    build().write(g.output_folder(__file__), "office")
