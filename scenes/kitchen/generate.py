#!/usr/bin/env python3
"""A modelled kitchen (4.2 x 2.6 x 3.8 m): L-shaped cupboards and worktop with a sink along the
north (z = 0) and west (x = 0) walls, hob and polished steel hood, an upper cabinet with a glass
door, a fridge, a table with four chairs, glasses and a fruit bowl, a window (Lambertian daylight
pane) above the sink, a pendant lamp (small emissive disk inside its shade), a mirror on the east
wall and a tiled floor (tiles.png, generated here)."""

import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tools"))
import furniture  # noqa: E402
import gltfgen as g  # noqa: E402

W, H, D = 4.2, 2.6, 3.8
WINDOW = ((1.1, 1.05), (2.3, 2.15))  # north wall z = 0: (x0, y0), (x1, y1)
REVEAL = 0.25
DAYLIGHT = (11.7, 12.35, 13.0)        # W/(m^2 sr)
LAMP = (60.0, 49.2, 36.0)             # W/(m^2 sr), warm white
TILE_REPEAT = 1.2                     # metres per texture repeat (4 x 4 tiles of 0.30 m)
GAP = 0.0015                          # half the gap between cupboard doors


def tile_pixel(x, y):
    """256 x 256: 4 x 4 tiles of 64 px, cream and terracotta in a checkerboard, 3 px grout."""
    tx, ty = x // 64, y // 64
    lx, ly = x % 64, y % 64
    if lx < 2 or lx > 62 or ly < 2 or ly > 62:
        return (140, 136, 128)
    shade = 0.92 + 0.08 * g.hash01(tx, ty, 11) + 0.03 * (g.hash01(x, y, 5) - 0.5)
    base = (0.72, 0.68, 0.60) if (tx + ty) % 2 == 0 else (0.50, 0.24, 0.15)
    return tuple(g.srgb8(c * shade) for c in base)


def build():
    s = g.Scene("kitchen", "modelled kitchen for twopass")
    tiles = s.texture_png("tiles.png", 256, 256, tile_pixel)
    wall = s.diffuse("wall_warm_white", (0.80, 0.77, 0.70))
    ceiling_mat = s.diffuse("ceiling_white", (0.84, 0.84, 0.82))
    floor_mat = s.diffuse("floor_tiles", (1.0, 1.0, 1.0), texture=tiles)
    carcass = s.diffuse("carcass_white", (0.78, 0.78, 0.76))
    door_mat = s.diffuse("door_sage", (0.30, 0.42, 0.34))
    worktop = s.diffuse("worktop_oak", (0.52, 0.35, 0.19))
    plinth = s.diffuse("plinth_dark", (0.08, 0.08, 0.08))
    handle = s.diffuse("handle_grey", (0.45, 0.45, 0.47))
    steel = s.mirror("polished_steel", (0.80, 0.80, 0.82))
    mirror = s.mirror("mirror", (0.93, 0.93, 0.93))
    glass = s.glass("glass")
    sink_mat = s.diffuse("sink_steel", (0.55, 0.55, 0.57))
    hob_mat = s.diffuse("hob_black", (0.03, 0.03, 0.03))
    burner = s.diffuse("burner_grey", (0.20, 0.20, 0.20))
    oven = s.diffuse("oven_front", (0.06, 0.06, 0.07))
    fridge_mat = s.diffuse("fridge_white", (0.82, 0.82, 0.80))
    table_wood = s.diffuse("table_wood", (0.45, 0.29, 0.16))
    chair_mat = s.diffuse("chair_wood", (0.38, 0.24, 0.13))
    ceramic = s.diffuse("ceramic_white", (0.85, 0.85, 0.83))
    ceramic_blue = s.diffuse("ceramic_blue", (0.12, 0.22, 0.55))
    orange = s.diffuse("orange", (0.80, 0.33, 0.04))
    apple = s.diffuse("apple_green", (0.35, 0.60, 0.12))
    kettle_red = s.diffuse("kettle_red", (0.60, 0.06, 0.05))
    board_mat = s.diffuse("chopping_board", (0.62, 0.45, 0.26))
    frame_wood = s.diffuse("frame_wood", (0.30, 0.19, 0.10))
    door_wood = s.diffuse("room_door", (0.36, 0.23, 0.12))
    shade_mat = s.diffuse("lamp_shade", (0.10, 0.25, 0.22))
    cord = s.diffuse("lamp_cord", (0.05, 0.05, 0.05))
    pane = s.emitter("window_daylight", DAYLIGHT)
    lamp = s.emitter("lamp_bulb_disk", LAMP, albedo=(0.8, 0.8, 0.8))

    # ---- room shell, window opening, glazing bars, pane
    g.room_shell(s, (0.0, 0.0, 0.0), (W, H, D),
                 {"-x": wall, "+x": wall, "-y": floor_mat, "+y": ceiling_mat, "-z": wall, "+z": wall},
                 holes={"-z": [WINDOW]}, uv_scales={"-y": TILE_REPEAT})
    (wx0, wy0), (wx1, wy1) = WINDOW
    g.opening_reveals(s.mesh("window_reveal"), wall, 2, 0.0, +1, (wx0, wy0), (wx1, wy1), REVEAL)
    s.mesh("window_pane").axis_rect(pane, 2, -REVEAL, (wx0, wy0), (wx1, wy1), +1)
    bars = s.mesh("glazing_bars")
    mx, my = 0.5 * (wx0 + wx1), 0.5 * (wy0 + wy1)
    bars.box(frame_wood, (mx - 0.02, wy0, -0.17), (mx + 0.02, my - 0.02, -0.13), skip=("-y",))
    bars.box(frame_wood, (mx - 0.02, my + 0.02, -0.17), (mx + 0.02, wy1, -0.13), skip=("+y",))
    bars.box(frame_wood, (wx0, my - 0.02, -0.17), (mx - 0.02, my + 0.02, -0.13), skip=("-x", "+x"))
    bars.box(frame_wood, (mx + 0.02, my - 0.02, -0.17), (wx1, my + 0.02, -0.13), skip=("-x", "+x"))
    bars.box(frame_wood, (mx - 0.02, my - 0.02, -0.17), (mx + 0.02, my + 0.02, -0.13),
             skip=("-x", "+x", "-y", "+y"))
    sill = s.mesh("window_sill")
    sill.box(worktop, (wx0 - 0.05, wy0 - 0.03, 0.0), (wx1 + 0.05, wy0, 0.05), skip=("-z",))

    # ---- lower cupboards (north run x 0..3.0, west run z 0.58..2.6), plinths, doors
    low = s.mesh("lower_cupboards")
    low.box(carcass, (0.0, 0.10, 0.0), (3.0, 0.86, 0.58), skip=("-z", "+y", "+z", "-x"))
    low.axis_rect(carcass, 2, 0.58, (0.58, 0.10), (3.0, 0.86), +1)
    low.box(carcass, (0.0, 0.10, 0.58), (0.58, 0.86, 2.6), skip=("-x", "+y", "-z"))
    low.box(plinth, (0.0, 0.0, 0.0), (3.0, 0.10, 0.52), skip=("-z", "-y", "+y", "+z", "-x"))
    low.axis_rect(plinth, 2, 0.52, (0.52, 0.0), (3.0, 0.10), +1)
    low.box(plinth, (0.0, 0.0, 0.52), (0.52, 0.10, 2.6), skip=("-x", "-y", "+y", "-z"))
    doors = s.mesh("cupboard_doors")
    handles = s.mesh("handles")
    for x0 in (0.6, 1.2, 1.8, 2.4):
        doors.box(door_mat, (x0 + GAP, 0.12, 0.58), (x0 + 0.6 - GAP, 0.84, 0.60), skip=("-z",))
        handles.box(handle, (x0 + 0.24, 0.76, 0.60), (x0 + 0.36, 0.78, 0.625), skip=("-z",))
    for z0, z1 in ((0.6, 1.3), (1.9, 2.6)):
        doors.box(door_mat, (0.58, 0.12, z0 + GAP), (0.60, 0.84, z1 - GAP), skip=("-x",))
        handles.box(handle, (0.60, 0.76, 0.5 * (z0 + z1) - 0.06), (0.625, 0.78, 0.5 * (z0 + z1) + 0.06),
                    skip=("-x",))
    s.mesh("oven_front").box(oven, (0.58, 0.12, 1.3 + GAP), (0.60, 0.84, 1.9 - GAP), skip=("-x",))
    s.mesh("oven_handle").box(steel, (0.60, 0.74, 1.36), (0.625, 0.76, 1.84), skip=("-x",))

    # ---- worktop with the sink hole; the sink basin is an open box facing inwards
    top = s.mesh("worktop")
    sink = ((1.35, 0.08), (2.05, 0.50))  # (x0, z0), (x1, z1)
    top.axis_rect_with_holes(worktop, 1, 0.90, (0.0, 0.0), (3.02, 0.62), +1, [sink])
    top.axis_rect(worktop, 2, 0.62, (0.62, 0.86), (3.02, 0.90), +1)
    top.axis_rect(worktop, 0, 3.02, (0.86, 0.0), (0.90, 0.62), +1)
    top.axis_rect(worktop, 1, 0.86, (0.58, 0.58), (3.02, 0.62), -1)
    top.axis_rect(worktop, 1, 0.86, (3.0, 0.0), (3.02, 0.58), -1)
    top.axis_rect(worktop, 1, 0.90, (0.0, 0.62), (0.62, 2.62), +1)
    top.axis_rect(worktop, 0, 0.62, (0.86, 0.62), (0.90, 2.62), +1)
    top.axis_rect(worktop, 2, 2.62, (0.0, 0.86), (0.62, 0.90), +1)
    top.axis_rect(worktop, 1, 0.86, (0.58, 0.62), (0.62, 2.62), -1)
    top.axis_rect(worktop, 1, 0.86, (0.0, 2.6), (0.58, 2.62), -1)
    (sx0, sz0), (sx1, sz1) = sink
    s.mesh("sink").box(sink_mat, (sx0, 0.72, sz0), (sx1, 0.90, sz1), inward=True, skip=("+y",))
    tap = s.mesh("tap")
    tap.cylinder(steel, (1.70, 0.90, 0.04), 0.016, 0.30, segments=16)
    tap.box(steel, (1.688, 0.27 + 0.90 - 0.015, 0.04), (1.712, 0.30 + 0.90 - 0.015, 0.24), skip=())

    # ---- hob, hood (polished steel), kettle, chopping board
    s.mesh("hob").box(hob_mat, (0.05, 0.90, 1.32), (0.55, 0.906, 1.88), skip=("-y",))
    burners = s.mesh("burners")
    for bz in (1.45, 1.75):
        for bx in (0.18, 0.42):
            burners.cylinder(burner, (bx, 0.906, bz), 0.07 if bx < 0.3 else 0.055, 0.012, segments=20)
    hood = s.mesh("extractor_hood")
    hood.box(steel, (0.0, 1.62, 1.30), (0.50, 1.72, 1.90), skip=("-x",))
    hood.box(steel, (0.0, 1.72, 1.48), (0.26, H, 1.72), skip=("-x", "-y", "+y"))
    s.mesh("kettle").lathe(kettle_red, [(0.0, 0.21), (0.045, 0.21), (0.085, 0.12), (0.09, 0.05),
                                        (0.08, 0.0), (0.0, 0.0)], (0.30, 0.90, 2.30), 24)
    s.mesh("chopping_board").box(board_mat, (2.30, 0.90, 0.12), (2.75, 0.92, 0.42), skip=("-y",))

    # ---- upper cupboards: north, one beside the window; west, a glass-door cabinet and a solid one
    up = s.mesh("upper_cupboards")
    up_doors = s.mesh("upper_doors")
    for x0, x1 in ((0.35, 0.95), (2.45, 3.0)):
        up.box(carcass, (x0, 1.45, 0.0), (x1, 2.15, 0.33), skip=("-z",))
        up_doors.box(door_mat, (x0 + GAP, 1.45, 0.33), (x1 - GAP, 2.15, 0.35), skip=("-z",))
        handles.box(handle, (x1 - 0.08, 1.50, 0.35), (x1 - 0.06, 1.62, 0.37), skip=("-z",))
    up.box(carcass, (0.0, 1.45, 1.95), (0.33, 2.15, 2.6), skip=("-x",))
    up_doors.box(door_mat, (0.33, 1.45, 1.95 + GAP), (0.35, 2.15, 2.6 - GAP), skip=("-x",))
    handles.box(handle, (0.35, 1.50, 1.99), (0.37, 1.62, 2.01), skip=("-x",))

    cab = s.mesh("glass_cabinet")
    t = 0.018
    cz0, cz1, cy0, cy1 = 0.6, 1.2, 1.45, 2.15
    cab.box(carcass, (0.0, cy0, cz0), (0.33, cy1, cz0 + t), skip=("-x",))
    cab.box(carcass, (0.0, cy0, cz1 - t), (0.33, cy1, cz1), skip=("-x",))
    cab.box(carcass, (0.0, cy0, cz0 + t), (0.33, cy0 + t, cz1 - t), skip=("-x", "-z", "+z"))
    cab.box(carcass, (0.0, cy1 - t, cz0 + t), (0.33, cy1, cz1 - t), skip=("-x", "-z", "+z"))
    cab.box(carcass, (0.0, 1.79, cz0 + t), (0.30, 1.79 + t, cz1 - t), skip=("-x", "-z", "+z"))
    frame = s.mesh("glass_door_frame")
    fw = 0.05
    frame.box(door_mat, (0.33, cy0, cz0), (0.35, cy1, cz0 + fw), skip=("-x",))
    frame.box(door_mat, (0.33, cy0, cz1 - fw), (0.35, cy1, cz1), skip=("-x",))
    frame.box(door_mat, (0.33, cy0, cz0 + fw), (0.35, cy0 + fw, cz1 - fw), skip=("-x", "-z", "+z"))
    frame.box(door_mat, (0.33, cy1 - fw, cz0 + fw), (0.35, cy1, cz1 - fw), skip=("-x", "-z", "+z"))
    s.mesh("glass_door_pane").box(glass, (0.337, cy0 + fw + 0.002, cz0 + fw + 0.002),
                                  (0.343, cy1 - fw - 0.002, cz1 - fw - 0.002))
    handles.box(handle, (0.35, 1.55, cz1 - 0.035), (0.37, 1.67, cz1 - 0.015), skip=("-x",))
    dishes = s.mesh("dishes")
    for i, z in enumerate((0.72, 0.84, 0.96, 1.08)):
        dishes.lathe(ceramic if i % 2 == 0 else ceramic_blue,
                     [(0.0, 0.085), (0.038, 0.085), (0.038, 0.0), (0.0, 0.0)],
                     (0.16, 1.468, z), 16)
    for k in range(5):
        dishes.cylinder(ceramic, (0.15, 1.808 + 0.012 * k + 0.0005 * k, 0.9), 0.11 - 0.004 * (k == 4),
                        0.012, segments=24)

    # ---- fridge
    fridge = s.mesh("fridge")
    fridge.box(fridge_mat, (3.05, 0.0, 0.0), (3.70, 1.90, 0.65), skip=("-z", "-y"))
    fridge.box(fridge_mat, (3.052, 0.02, 0.65), (3.698, 1.15, 0.67), skip=("-z",))
    fridge.box(fridge_mat, (3.052, 1.17, 0.65), (3.698, 1.88, 0.67), skip=("-z",))
    handles.box(handle, (3.10, 0.85, 0.67), (3.12, 1.10, 0.69), skip=("-z",))
    handles.box(handle, (3.10, 1.22, 0.67), (3.12, 1.47, 0.69), skip=("-z",))

    # ---- table, chairs, glasses, fruit bowl
    tx, tz, th = 2.4, 2.2, 0.75
    furniture.table(s.mesh("table"), table_wood, tx, tz, 1.2, 0.8, th)
    chairs = s.mesh("chairs")
    for cx in (2.1, 2.7):
        furniture.chair(chairs, chair_mat, cx, 1.5, "+z")
        furniture.chair(chairs, chair_mat, cx, 2.9, "-z")
    s.mesh("tumbler").lathe(glass, [(0.0, 0.012), (0.032, 0.012), (0.032, 0.10), (0.035, 0.10),
                                    (0.035, 0.0), (0.0, 0.0)], (2.10, th + 0.0005, 2.02), 32)
    s.mesh("wine_glass").lathe(glass, [(0.0, 0.11), (0.025, 0.12), (0.036, 0.15), (0.036, 0.21),
                                       (0.038, 0.21), (0.038, 0.15), (0.027, 0.115), (0.005, 0.10),
                                       (0.005, 0.008), (0.035, 0.004), (0.035, 0.0), (0.0, 0.0)],
                               (2.30, th + 0.0005, 2.40), 32)
    bowl_at = (2.65, th + 0.0005, 2.12)
    s.mesh("fruit_bowl").lathe(ceramic, [(0.0, 0.010), (0.045, 0.010), (0.115, 0.07), (0.12, 0.07),
                                         (0.05, 0.0), (0.0, 0.0)], bowl_at, 32)
    fruit = s.mesh("fruit")
    fruit.sphere(orange, (bowl_at[0] - 0.035, th + 0.05, bowl_at[2] - 0.01), 0.04, 2)
    fruit.sphere(orange, (bowl_at[0] + 0.04, th + 0.052, bowl_at[2] + 0.02), 0.04, 2)
    fruit.sphere(apple, (bowl_at[0] + 0.0, th + 0.07, bowl_at[2] - 0.05), 0.038, 2)

    # ---- pendant lamp above the table: shade (thin shell), emissive disk facing down inside it
    lamp_at = (tx, 1.75, tz)
    s.mesh("lamp_shade").lathe(shade_mat, [(0.0, 0.25), (0.06, 0.25), (0.22, 0.0), (0.21, 0.0),
                                           (0.052, 0.235), (0.0, 0.235)], lamp_at, 40)
    s.mesh("lamp_disk").lathe(lamp, [(0.09, 0.15), (0.0, 0.15)], lamp_at, 40)
    s.mesh("lamp_cord").box(cord, (tx - 0.004, 2.0, tz - 0.004), (tx + 0.004, H - 0.02, tz + 0.004),
                            skip=("-y",))
    s.mesh("ceiling_rose").cylinder(ceramic, (tx, H - 0.02, tz), 0.05, 0.02, segments=24)

    # ---- mirror on the east wall (framed), room door on the south wall
    mz0, mz1, my0, my1 = 1.3, 2.1, 0.95, 1.95
    s.mesh("mirror").axis_rect(mirror, 0, W - 0.01, (my0, mz0), (my1, mz1), -1)
    mframe = s.mesh("mirror_frame")
    fw = 0.05
    mframe.box(frame_wood, (W - 0.03, my0 - fw, mz0 - fw), (W, my1 + fw, mz0), skip=("+x",))
    mframe.box(frame_wood, (W - 0.03, my0 - fw, mz1), (W, my1 + fw, mz1 + fw), skip=("+x",))
    mframe.box(frame_wood, (W - 0.03, my0 - fw, mz0), (W, my0, mz1), skip=("+x", "-z", "+z"))
    mframe.box(frame_wood, (W - 0.03, my1, mz0), (W, my1 + fw, mz1), skip=("+x", "-z", "+z"))
    s.mesh("room_door").box(door_wood, (1.2, 0.0, D - 0.03), (2.1, 2.05, D), skip=("+z", "-y"))
    handles.box(handle, (1.95, 1.0, D - 0.06), (2.05, 1.02, D - 0.03), skip=("+z",))

    s.camera("doorway", (3.75, 1.62, 3.55), (1.0, 1.05, 0.55), 62.0, 1.5)
    s.camera("by_the_sink", (0.95, 1.55, 0.95), (3.6, 0.95, 2.9), 62.0, 1.5)
    return s


def add_walk(s):
    """The camera "walk": one second (24 frames at 24 fps) of a slow walk in from the doorway,
    turning a little towards the window, for the temporal-stability bench (bench/TEMPORAL.md).
    Added to this file only (the kitchen's variants, e.g. media/dusty-kitchen, keep their
    cameras), after the still cameras, so their indices and images stay as they were."""
    s.camera_path("walk", [(0.0, (3.75, 1.62, 3.55), (1.0, 1.05, 0.55)),
                           (1.0, (3.35, 1.60, 3.05), (0.9, 1.08, 0.95))], 62.0, 1.5)


if __name__ == "__main__":
    kitchen = build()
    add_walk(kitchen)
    kitchen.write(g.output_folder(__file__), "kitchen")
