"""Simple furniture made of axis-aligned boxes (outward faces), shared by the room scenes."""

import gltfgen as g


def table(mesh, mat, centre_x, centre_z, width_x, depth_z, height, top=0.04, leg=0.05, inset=0.04):
    """Table standing on y = 0: a top slab and four square legs (leg bottoms are left open:
    they stand on the floor)."""
    x0, x1 = centre_x - width_x / 2, centre_x + width_x / 2
    z0, z1 = centre_z - depth_z / 2, centre_z + depth_z / 2
    mesh.box(mat, (x0, height - top, z0), (x1, height, z1))
    for lx in (x0 + inset, x1 - inset - leg):
        for lz in (z0 + inset, z1 - inset - leg):
            mesh.box(mat, (lx, 0.0, lz), (lx + leg, height - top, lz + leg), skip=("-y", "+y"))


def chair(mesh, mat, centre_x, centre_z, facing, seat=0.42, seat_height=0.45, leg=0.025,
          back_height=0.45, thickness=0.03):
    """Chair standing on y = 0 whose sitter looks along `facing` ('+x', '-x', '+z', '-z');
    thin square legs, a seat slab and a backrest panel on the side opposite `facing`."""
    h = seat / 2
    x0, x1, z0, z1 = centre_x - h, centre_x + h, centre_z - h, centre_z + h
    mesh.box(mat, (x0, seat_height - thickness, z0), (x1, seat_height, z1))
    for lx in (x0, x1 - leg):
        for lz in (z0, z1 - leg):
            mesh.box(mat, (lx, 0.0, lz), (lx + leg, seat_height - thickness, lz + leg), skip=("-y", "+y"))
    top = seat_height + back_height
    if facing == "+z":
        mesh.box(mat, (x0, seat_height, z0), (x1, top, z0 + 0.02))
    elif facing == "-z":
        mesh.box(mat, (x0, seat_height, z1 - 0.02), (x1, top, z1))
    elif facing == "+x":
        mesh.box(mat, (x0, seat_height, z0), (x0 + 0.02, top, z1))
    elif facing == "-x":
        mesh.box(mat, (x1 - 0.02, seat_height, z0), (x1, top, z1))
    else:
        raise ValueError(facing)


def books(mesh, mats, x_start, y, z_back, count, depth=0.18, seed=1):
    """A row of upright books standing on the plane y along +x from x_start, backs at z_back
    (books stick out towards +z). mats: list of materials cycled by a hash."""
    x = x_start
    for i in range(count):
        w = 0.025 + 0.02 * g.hash01(seed, i, 1)
        hgt = 0.17 + 0.08 * g.hash01(seed, i, 2)
        m = mats[int(g.hash01(seed, i, 3) * len(mats)) % len(mats)]
        mesh.box(m, (x, y, z_back), (x + w, y + hgt, z_back + depth * (0.85 + 0.15 * g.hash01(seed, i, 4))),
                 skip=("-y",))
        x += w + 0.002
    return x
