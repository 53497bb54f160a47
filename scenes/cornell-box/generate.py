#!/usr/bin/env python3
"""Cornell box from the measured Cornell data (REFERENCES.md), mm -> m.
Writes cornell-box.gltf (with the two blocks) and empty.gltf (without them)."""

import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tools"))
import gltfgen as g  # noqa: E402

WHITE = (0.738, 0.736, 0.735)
GREEN = (0.088, 0.398, 0.085)
RED = (0.472, 0.047, 0.049)
LAMP_RADIANCE = (17.2, 11.5, 3.0)
# The data gives no lamp reflectance; 0.78 grey is the usual choice for the diffuser.
LAMP_ALBEDO = (0.78, 0.78, 0.78)

ROOM_CENTRE = (278.0, 274.4, 279.6)
UP, DOWN = (0.0, 1.0, 0.0), (0.0, -1.0, 0.0)


def inward(points):
    """Direction from the quad's centre towards the room centre (walls face into the box)."""
    c = tuple(sum(p[i] for p in points) / 4 for i in range(3))
    return g.sub(ROOM_CENTRE, c)


def quad_mm(mesh, mat, pts, facing):
    mesh.quad(mat, *[g.mm(p) for p in pts], facing=facing)


def block(mesh, mat, top, sides):
    """A block: the top quad faces up, each side faces away from the block's axis."""
    quad_mm(mesh, mat, top, UP)
    cx = sum(p[0] for p in top) / 4
    cz = sum(p[2] for p in top) / 4
    for side in sides:
        sx = sum(p[0] for p in side) / 4
        sz = sum(p[2] for p in side) / 4
        quad_mm(mesh, mat, side, (sx - cx, 0.0, sz - cz))


def build(with_blocks):
    s = g.Scene("cornell-box" if with_blocks else "cornell-box-empty",
                "Cornell Box Data (Cornell University Program of Computer Graphics, 2005), mm -> m")
    white = s.diffuse("white", WHITE)
    green = s.diffuse("green", GREEN)
    red = s.diffuse("red", RED)
    lamp = s.emitter("lamp", LAMP_RADIANCE, albedo=LAMP_ALBEDO)

    floor = [(552.8, 0, 0), (0, 0, 0), (0, 0, 559.2), (549.6, 0, 559.2)]
    back = [(549.6, 0, 559.2), (0, 0, 559.2), (0, 548.8, 559.2), (556.0, 548.8, 559.2)]
    right = [(0, 0, 559.2), (0, 0, 0), (0, 548.8, 0), (0, 548.8, 559.2)]
    left = [(552.8, 0, 0), (549.6, 0, 559.2), (556.0, 548.8, 559.2), (556.0, 548.8, 0)]
    for name, pts, mat in (("floor", floor, white), ("back_wall", back, white),
                           ("right_wall_green", right, green), ("left_wall_red", left, red)):
        quad_mm(s.mesh(name), mat, pts, inward(pts))

    # Ceiling 0..556 x 0..559.2 at y = 548.8 with the lamp's hole (x 213..343, z 227..332):
    # a 3 x 3 grid of rectangles without the centre, so the lamp fills the hole exactly.
    ceiling = s.mesh("ceiling")
    xs, zs = (0.0, 213.0, 343.0, 556.0), (0.0, 227.0, 332.0, 559.2)
    for i in range(3):
        for j in range(3):
            if i == 1 and j == 1:
                continue
            quad_mm(ceiling, white, [(xs[i], 548.8, zs[j]), (xs[i + 1], 548.8, zs[j]),
                                     (xs[i + 1], 548.8, zs[j + 1]), (xs[i], 548.8, zs[j + 1])], DOWN)
    light = [(343.0, 548.8, 227.0), (343.0, 548.8, 332.0), (213.0, 548.8, 332.0), (213.0, 548.8, 227.0)]
    quad_mm(s.mesh("light"), lamp, light, DOWN)

    if with_blocks:
        block(s.mesh("short_block"), white,
              [(130, 165, 65), (82, 165, 225), (240, 165, 272), (290, 165, 114)],
              [[(290, 0, 114), (290, 165, 114), (240, 165, 272), (240, 0, 272)],
               [(130, 0, 65), (130, 165, 65), (290, 165, 114), (290, 0, 114)],
               [(82, 0, 225), (82, 165, 225), (130, 165, 65), (130, 0, 65)],
               [(240, 0, 272), (240, 165, 272), (82, 165, 225), (82, 0, 225)]])
        block(s.mesh("tall_block"), white,
              [(423, 330, 247), (265, 330, 296), (314, 330, 456), (472, 330, 406)],
              [[(423, 0, 247), (423, 330, 247), (472, 330, 406), (472, 0, 406)],
               [(472, 0, 406), (472, 330, 406), (314, 330, 456), (314, 0, 456)],
               [(314, 0, 456), (314, 330, 456), (265, 330, 296), (265, 0, 296)],
               [(265, 0, 296), (265, 330, 296), (423, 330, 247), (423, 0, 247)]])

    # 35 mm lens on 25 mm film: yfov = 2 atan(12.5 / 35) = 39.3076 deg.
    s.camera("camera", (0.278, 0.273, -0.800), (0.278, 0.273, 0.0), 39.3076, 1.0)
    return s


if __name__ == "__main__":
    folder = g.output_folder(__file__)
    build(True).write(folder, "cornell-box")
    build(False).write(folder, "empty")
