"""Small glTF 2.0 writer shared by the scene generators (Python 3 standard library only).

Conventions (the renderer's loader reads them this way):
- metres, +Y up, world-space vertices (every mesh node has the identity transform);
- every triangle is CCW seen from its front; quads are two triangles (p0 p1 p2) (p0 p2 p3)
  sharing the diagonal p0-p2, so a planar parallelogram stays mergeable into one patch;
- Lambertian albedo = baseColorFactor (x texture), metallicFactor 0 written explicitly;
  mirror = metallic 1 roughness 0; glass = KHR_materials_transmission 1 + KHR_materials_ior 1.5;
  emitter radiance W/(m^2 sr) = emissiveFactor (max 1) x KHR_materials_emissive_strength;
- punctual lights in glTF units: point/spot candela, directional lux; cameras and lights
  look down -Z of their node.
Output: <name>.gltf plus <name>.bin, byte-for-byte reproducible.
"""

import json
import math
import os
import struct
import sys
import zlib

# ----------------------------------------------------------------------------- vectors


def library_generator(name):
    """The generator of library scene `name` (scenes/<name>/generate.py) as a module, for
    variants that change a library scene rather than copy it."""
    import importlib.util
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", name, "generate.py")
    spec = importlib.util.spec_from_file_location(name + "_generate", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def scale(a, s):
    return (a[0] * s, a[1] * s, a[2] * s)


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def length(a):
    return math.sqrt(dot(a, a))


def normalize(a):
    n = length(a)
    if n == 0:
        raise ValueError("cannot normalize a zero vector")
    return scale(a, 1.0 / n)


def mm(p):
    """Millimetres to metres."""
    return (p[0] / 1000.0, p[1] / 1000.0, p[2] / 1000.0)


def f32(x):
    return struct.unpack("<f", struct.pack("<f", x))[0]


# ----------------------------------------------------------------------------- meshes


class Mesh:
    """One named object: triangles grouped by material into primitives."""

    def __init__(self, name):
        self.name = name
        self.prims = {}  # material index -> {"p": [], "n": [], "uv": [] or None}
        self.order = []

    def _prim(self, mat, with_uv):
        if mat not in self.prims:
            self.prims[mat] = {"p": [], "n": [], "uv": [] if with_uv else None}
            self.order.append(mat)
        prim = self.prims[mat]
        if (prim["uv"] is not None) != with_uv:
            raise ValueError(f"{self.name}: material {mat} mixes triangles with and without UVs")
        return prim

    def triangle_count(self):
        return sum(len(p["p"]) // 3 for p in self.prims.values())

    def tri(self, mat, p0, p1, p2, normals=None, uvs=None):
        """A triangle, CCW from its front. normals: three per-vertex normals or None (flat)."""
        n = cross(sub(p1, p0), sub(p2, p0))
        if length(n) < 1e-14:
            raise ValueError(f"{self.name}: degenerate triangle {p0} {p1} {p2}")
        flat = normalize(n)
        prim = self._prim(mat, uvs is not None)
        prim["p"].extend([p0, p1, p2])
        prim["n"].extend(normals if normals is not None else [flat, flat, flat])
        if uvs is not None:
            prim["uv"].extend(uvs)

    def quad(self, mat, p0, p1, p2, p3, facing=None, uvs=None):
        """Quad p0 p1 p2 p3 (a planar loop). With `facing` (a direction) the winding is flipped if
        needed so that the front normal points along it."""
        n = cross(sub(p1, p0), sub(p2, p0))
        if facing is not None and dot(n, facing) < 0:
            p1, p3 = p3, p1
            if uvs is not None:
                uvs = [uvs[0], uvs[3], uvs[2], uvs[1]]
        if uvs is None:
            self.tri(mat, p0, p1, p2)
            self.tri(mat, p0, p2, p3)
        else:
            self.tri(mat, p0, p1, p2, uvs=[uvs[0], uvs[1], uvs[2]])
            self.tri(mat, p0, p2, p3, uvs=[uvs[0], uvs[2], uvs[3]])

    def rect(self, mat, corner, edge_u, edge_v, facing=None, uv_scale=None):
        """Parallelogram corner, corner+edge_u, corner+edge_u+edge_v, corner+edge_v.
        uv_scale (metres per texture repeat) gives UVs from the edge lengths."""
        p0 = corner
        p1 = add(corner, edge_u)
        p2 = add(p1, edge_v)
        p3 = add(corner, edge_v)
        uvs = None
        if uv_scale is not None:
            lu, lv = length(edge_u) / uv_scale, length(edge_v) / uv_scale
            uvs = [(0.0, 0.0), (lu, 0.0), (lu, lv), (0.0, lv)]
        self.quad(mat, p0, p1, p2, p3, facing=facing, uvs=uvs)

    def axis_rect(self, mat, axis, coord, lo, hi, facing_sign, uv_scale=None, uv_origin=(0.0, 0.0)):
        """Axis-aligned rectangle in the plane x_axis = coord, spanning lo..hi in the other two
        axes (lo, hi are 2-tuples in the order of the remaining axes), front facing +/- axis.
        With uv_scale the UVs are world coordinates / uv_scale (tiles line up across pieces)."""
        others = [a for a in range(3) if a != axis]

        def point(u, v):
            p = [0.0, 0.0, 0.0]
            p[axis] = coord
            p[others[0]] = u
            p[others[1]] = v
            return tuple(p)

        (u0, v0), (u1, v1) = lo, hi
        pts = [point(u0, v0), point(u1, v0), point(u1, v1), point(u0, v1)]
        uvs = None
        if uv_scale is not None:
            uvs = [((u - uv_origin[0]) / uv_scale, (v - uv_origin[1]) / uv_scale)
                   for (u, v) in [(u0, v0), (u1, v0), (u1, v1), (u0, v1)]]
        facing = [0.0, 0.0, 0.0]
        facing[axis] = float(facing_sign)
        self.quad(mat, *pts, facing=tuple(facing), uvs=uvs)

    def axis_rect_with_holes(self, mat, axis, coord, lo, hi, facing_sign, holes, uv_scale=None):
        """Axis-aligned rectangle minus rectangular holes, cut into a grid of rectangles along every
        hole edge (no T-junctions inside the piece). holes: list of ((u0, v0), (u1, v1))."""
        us = sorted({lo[0], hi[0]} | {h[0][0] for h in holes} | {h[1][0] for h in holes})
        vs = sorted({lo[1], hi[1]} | {h[0][1] for h in holes} | {h[1][1] for h in holes})
        for i in range(len(us) - 1):
            for j in range(len(vs) - 1):
                cu, cv = 0.5 * (us[i] + us[i + 1]), 0.5 * (vs[j] + vs[j + 1])
                if any(h[0][0] < cu < h[1][0] and h[0][1] < cv < h[1][1] for h in holes):
                    continue
                self.axis_rect(mat, axis, coord, (us[i], vs[j]), (us[i + 1], vs[j + 1]),
                               facing_sign, uv_scale=uv_scale)

    def box(self, mat, lo, hi, inward=False, skip=(), face_mats=None):
        """Axis-aligned box lo..hi. Faces named '-x' '+x' '-y' '+y' '-z' '+z'; skip lists faces to
        leave out (e.g. '-y' for a box standing on the floor). face_mats overrides materials."""
        for axis, name in enumerate("xyz"):
            others = [a for a in range(3) if a != axis]
            for sign, coord in ((-1, lo[axis]), (+1, hi[axis])):
                face = ("-" if sign < 0 else "+") + name
                if face in skip:
                    continue
                m = (face_mats or {}).get(face, mat)
                self.axis_rect(m, axis, coord, (lo[others[0]], lo[others[1]]),
                               (hi[others[0]], hi[others[1]]), -sign if inward else sign)

    def oriented_box(self, mat, center, axes, half, face_mats=None):
        """Box with orthonormal axes (3 unit vectors) and half extents, outward faces.
        face_mats: {(axis index, sign): material} overrides single faces."""
        for i in range(3):
            j, k = (i + 1) % 3, (i + 2) % 3
            for sign in (-1, 1):
                m = (face_mats or {}).get((i, sign), mat)
                c = add(center, scale(axes[i], sign * half[i]))
                eu = scale(axes[j], 2 * half[j])
                ev = scale(axes[k], 2 * half[k])
                corner = sub(sub(c, scale(eu, 0.5)), scale(ev, 0.5))
                self.rect(m, corner, eu, ev, facing=scale(axes[i], sign))

    def lathe(self, mat, profile, center, segments, smooth=True):
        """Surface of revolution about the vertical axis through center. profile: list of
        (radius, height) points; the surface's front is on the left of the profile walked in
        order, seen with the radius axis pointing right and height up (so a profile walked
        downwards on the outside faces outward). Points with radius 0 close the surface."""
        cx, cy, cz = center
        for a in range(len(profile) - 1):
            (r0, y0), (r1, y1) = profile[a], profile[a + 1]
            # Profile-plane normal of this segment (left of the walking direction).
            dr, dy = r1 - r0, y1 - y0
            nr, ny = -dy, dr
            nl = math.hypot(nr, ny)
            nr, ny = nr / nl, ny / nl
            for s in range(segments):
                t0 = 2 * math.pi * s / segments
                t1 = 2 * math.pi * (s + 1) / segments

                def pt(r, y, t):
                    return (cx + r * math.cos(t), cy + y, cz - r * math.sin(t))

                def nrm(t):
                    return normalize((nr * math.cos(t), ny, -nr * math.sin(t)))

                q = [pt(r0, y0, t0), pt(r0, y0, t1), pt(r1, y1, t1), pt(r1, y1, t0)]
                ns = [nrm(t0), nrm(t1), nrm(t1), nrm(t0)] if smooth else None
                # Winding: (q0 q1 q2) must face the profile normal; check with the mid normal.
                mid = nrm(0.5 * (t0 + t1))
                tris = []
                if r0 > 0 and r1 > 0:
                    tris = [(0, 1, 2), (0, 2, 3)]
                elif r0 > 0:
                    tris = [(0, 1, 2)]
                elif r1 > 0:
                    tris = [(0, 2, 3)]
                for (i, j, k) in tris:
                    p0, p1, p2 = q[i], q[j], q[k]
                    nn = [ns[i], ns[j], ns[k]] if ns else None
                    if dot(cross(sub(p1, p0), sub(p2, p0)), mid) < 0:
                        p1, p2 = p2, p1
                        if nn:
                            nn = [nn[0], nn[2], nn[1]]
                    self.tri(mat, p0, p1, p2, normals=nn)

    def sphere(self, mat, center, radius, subdivisions=3):
        """Icosphere with smooth normals, outward facing."""
        t = (1 + math.sqrt(5)) / 2
        verts = [normalize(v) for v in [
            (-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t),
            (0, -1, -t), (0, 1, -t), (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]]
        faces = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4),
                 (11, 10, 2), (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8),
                 (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
        for _ in range(subdivisions):
            cache = {}

            def midpoint(i, j):
                key = (min(i, j), max(i, j))
                if key not in cache:
                    verts.append(normalize(scale(add(verts[i], verts[j]), 0.5)))
                    cache[key] = len(verts) - 1
                return cache[key]

            new_faces = []
            for (a, b, c) in faces:
                ab, bc, ca = midpoint(a, b), midpoint(b, c), midpoint(c, a)
                new_faces += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
            faces = new_faces
        for (a, b, c) in faces:
            pa, pb, pc = (add(center, scale(verts[i], radius)) for i in (a, b, c))
            na, nb, nc = verts[a], verts[b], verts[c]
            if dot(cross(sub(pb, pa), sub(pc, pa)), na) < 0:
                pb, pc, nb, nc = pc, pb, nc, nb
            self.tri(mat, pa, pb, pc, normals=[na, nb, nc])

    def cylinder(self, mat, center, radius, height, segments=16, smooth=True):
        """Closed vertical cylinder standing on center (bottom centre)."""
        self.lathe(mat, [(0.0, height), (radius, height), (radius, 0.0), (0.0, 0.0)], center,
                   segments, smooth=smooth)


FACE_NAMES = {"-x": "west", "+x": "east", "-y": "floor", "+y": "ceiling", "-z": "north", "+z": "south"}


def room_shell(scene, lo, hi, mats, holes=None, uv_scales=None, names=None):
    """The six inward-facing sides of the room box lo..hi, one mesh each. mats: face -> material
    ('-x' is the wall at x = lo.x, facing +x into the room). holes: face -> list of ((u0, v0),
    (u1, v1)) rectangles in that face's remaining two axes (x, y, z order). Returns face -> Mesh."""
    holes = holes or {}
    uv_scales = uv_scales or {}
    names = names or {}
    meshes = {}
    for axis, letter in enumerate("xyz"):
        others = [a for a in range(3) if a != axis]
        for sign, coord in ((-1, lo[axis]), (+1, hi[axis])):
            face = ("-" if sign < 0 else "+") + letter
            if face not in mats:
                continue
            mesh = scene.mesh(names.get(face, FACE_NAMES[face]))
            mesh.axis_rect_with_holes(mats[face], axis, coord, (lo[others[0]], lo[others[1]]),
                                      (hi[others[0]], hi[others[1]]), -sign, holes.get(face, []),
                                      uv_scale=uv_scales.get(face))
            meshes[face] = mesh
    return meshes


def opening_reveals(mesh, mat, axis, coord, inward_sign, lo, hi, depth):
    """The four sides of a rectangular opening (hole lo..hi in the plane x_axis = coord) reaching
    `depth` outwards (against inward_sign), each facing into the opening."""
    others = [a for a in range(3) if a != axis]
    outer = coord - inward_sign * depth
    for k in range(2):
        a, b = others[k], others[1 - k]
        for value, facing in ((lo[k], +1), (hi[k], -1)):
            def p(t_axis, t_b):
                v = [0.0, 0.0, 0.0]
                v[axis] = t_axis
                v[a] = value
                v[b] = t_b
                return tuple(v)
            f = [0.0, 0.0, 0.0]
            f[a] = float(facing)
            mesh.quad(mat, p(outer, lo[1 - k]), p(coord, lo[1 - k]), p(coord, hi[1 - k]),
                      p(outer, hi[1 - k]), facing=tuple(f))


def point_on_plane(axis, coord, u, v):
    p = [0.0, 0.0, 0.0]
    others = [a for a in range(3) if a != axis]
    p[axis], p[others[0]], p[others[1]] = coord, u, v
    return tuple(p)


# ----------------------------------------------------------------------------- PNG


def png_bytes(width, height, pixel):
    """8-bit RGB PNG; pixel(x, y) -> (r, g, b) in 0..255, y = 0 is the top row."""
    raw = bytearray()
    for y in range(height):
        raw.append(0)  # filter: none
        for x in range(width):
            raw.extend(bytes(pixel(x, y)))

    def chunk(kind, data):
        body = kind + data
        return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body) & 0xFFFFFFFF)

    header = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) +
            chunk(b"IDAT", zlib.compress(bytes(raw), 9)) + chunk(b"IEND", b""))


def hash01(*ints):
    """Deterministic hash of integers to [0, 1) (for procedural textures)."""
    h = 2166136261
    for v in ints:
        h ^= v & 0xFFFFFFFF
        h = (h * 16777619) & 0xFFFFFFFF
        h ^= h >> 15
        h = (h * 2246822519) & 0xFFFFFFFF
        h ^= h >> 13
    return h / 4294967296.0


def srgb8(linear):
    """Linear value in 0..1 to an 8-bit sRGB code."""
    c = min(max(linear, 0.0), 1.0)
    s = 12.92 * c if c <= 0.0031308 else 1.055 * c ** (1 / 2.4) - 0.055
    return int(round(s * 255))


# ----------------------------------------------------------------------------- scene


def look_at_quaternion(eye, target, up=(0.0, 1.0, 0.0)):
    """Rotation (x, y, z, w) turning the node's -Z towards target with +Y as close to up as possible."""
    f = normalize(sub(target, eye))
    r = normalize(cross(f, up))
    u = cross(r, f)
    b = scale(f, -1)  # node +Z
    m = [[r[0], u[0], b[0]], [r[1], u[1], b[1]], [r[2], u[2], b[2]]]
    tr = m[0][0] + m[1][1] + m[2][2]
    if tr > 0:
        s = math.sqrt(tr + 1.0) * 2
        w, x = 0.25 * s, (m[2][1] - m[1][2]) / s
        y, z = (m[0][2] - m[2][0]) / s, (m[1][0] - m[0][1]) / s
    elif m[0][0] > m[1][1] and m[0][0] > m[2][2]:
        s = math.sqrt(1.0 + m[0][0] - m[1][1] - m[2][2]) * 2
        w, x = (m[2][1] - m[1][2]) / s, 0.25 * s
        y, z = (m[0][1] + m[1][0]) / s, (m[0][2] + m[2][0]) / s
    elif m[1][1] > m[2][2]:
        s = math.sqrt(1.0 + m[1][1] - m[0][0] - m[2][2]) * 2
        w, x = (m[0][2] - m[2][0]) / s, (m[0][1] + m[1][0]) / s
        y, z = 0.25 * s, (m[1][2] + m[2][1]) / s
    else:
        s = math.sqrt(1.0 + m[2][2] - m[0][0] - m[1][1]) * 2
        w, x = (m[1][0] - m[0][1]) / s, (m[0][2] + m[2][0]) / s
        y, z = (m[1][2] + m[2][1]) / s, 0.25 * s
    q = (x, y, z, w)
    n = math.sqrt(sum(c * c for c in q))
    return [round(c / n, 9) for c in q]


def _r(x, digits=6):
    v = round(float(x), digits)
    return 0.0 if v == 0 else v


def medium_json(sigma_a, sigma_s, g):
    """TWOPASS_materials_medium / TWOPASS_scene_medium object: coefficients in 1/m, RGB."""
    if not -1 < g < 1 or min(sigma_a) < 0 or min(sigma_s) < 0:
        raise ValueError("medium: coefficients must be >= 0 and g in (-1, 1)")
    return {"sigmaA": [_r(c, 9) for c in sigma_a], "sigmaS": [_r(c, 9) for c in sigma_s], "g": _r(g)}


class Scene:
    def __init__(self, name, description=""):
        self.name = name
        self.description = description
        self.materials = []
        self.material_names = {}
        self.meshes = []
        self.cameras = []  # (name, eye, target, yfov_rad, aspect, up)
        self.camera_paths = []  # (camera index, [(seconds, eye, target)], up): LINEAR keyframes
        self.lights = []   # (json, eye, target or None)
        self.images = []   # (uri, data)
        self.textures = []
        self.extensions = set()
        self.scene_extensions = {}  # the glTF scene object's extensions (TWOPASS_scene_medium)

    # --- materials
    def _material(self, name, mat):
        if name in self.material_names:
            raise ValueError(f"duplicate material {name}")
        mat["name"] = name
        self.materials.append(mat)
        self.material_names[name] = len(self.materials) - 1
        return len(self.materials) - 1

    def diffuse(self, name, rgb, texture=None, double_sided=False):
        pbr = {"baseColorFactor": [_r(c) for c in rgb] + [1.0], "metallicFactor": 0.0,
               "roughnessFactor": 1.0}
        if texture is not None:
            pbr["baseColorTexture"] = {"index": texture}
        mat = {"pbrMetallicRoughness": pbr}
        if double_sided:
            mat["doubleSided"] = True
        return self._material(name, mat)

    def mirror(self, name, rgb=(0.95, 0.95, 0.95)):
        return self._material(name, {"pbrMetallicRoughness": {
            "baseColorFactor": [_r(c) for c in rgb] + [1.0], "metallicFactor": 1.0,
            "roughnessFactor": 0.0}})

    def glass(self, name, ior=1.5):
        self.extensions |= {"KHR_materials_transmission", "KHR_materials_ior"}
        return self._material(name, {
            "pbrMetallicRoughness": {"baseColorFactor": [1.0, 1.0, 1.0, 1.0], "metallicFactor": 0.0,
                                     "roughnessFactor": 0.0},
            "extensions": {"KHR_materials_transmission": {"transmissionFactor": 1.0},
                           "KHR_materials_ior": {"ior": ior}}})

    def absorbing_glass(self, name, attenuation_color, attenuation_distance, ior=1.5, thickness=0.01):
        """Glass holding an absorbing medium (KHR_materials_volume on a closed, outward mesh):
        sigma_a = ln(1 / attenuation_color) / attenuation_distance per channel (1/m).
        thickness: thicknessFactor (> 0 marks a closed volume; its value is not used by twopass)."""
        return self._volume_glass(name, ior, {"thicknessFactor": _r(thickness),
                                              "attenuationDistance": _r(attenuation_distance),
                                              "attenuationColor": [_r(c) for c in attenuation_color]})

    def clear_glass_volume(self, name, ior=1.5, thickness=0.01):
        """Glass whose closed, outward mesh is a volume of clear glass (KHR_materials_volume without
        attenuation): a medium of zeros, so that media nested inside it stack correctly."""
        return self._volume_glass(name, ior, {"thicknessFactor": _r(thickness)})

    def _volume_glass(self, name, ior, volume):
        self.extensions |= {"KHR_materials_transmission", "KHR_materials_ior", "KHR_materials_volume"}
        return self._material(name, {
            "pbrMetallicRoughness": {"baseColorFactor": [1.0, 1.0, 1.0, 1.0], "metallicFactor": 0.0,
                                     "roughnessFactor": 0.0},
            "extensions": {"KHR_materials_transmission": {"transmissionFactor": 1.0},
                           "KHR_materials_ior": {"ior": ior},
                           "KHR_materials_volume": volume}})

    def medium(self, name, sigma_a, sigma_s, g=0.0):
        """Invisible boundary (transmission 1, ior 1.0) of a homogeneous medium given exactly by the
        project's TWOPASS_materials_medium (1/m, RGB, Henyey-Greenstein g) inside closed, outward
        meshes of this material."""
        self.extensions |= {"KHR_materials_transmission", "KHR_materials_ior", "TWOPASS_materials_medium"}
        return self._material(name, {
            "pbrMetallicRoughness": {"baseColorFactor": [1.0, 1.0, 1.0, 1.0], "metallicFactor": 0.0,
                                     "roughnessFactor": 0.0},
            "extensions": {"KHR_materials_transmission": {"transmissionFactor": 1.0},
                           "KHR_materials_ior": {"ior": 1.0},
                           "TWOPASS_materials_medium": medium_json(sigma_a, sigma_s, g)}})

    def scene_medium(self, sigma_a, sigma_s, g=0.0):
        """The medium filling the whole scene outside every volume (TWOPASS_scene_medium); only for
        closed scenes (a medium reaching infinity would swallow a directional light)."""
        self.extensions.add("TWOPASS_scene_medium")
        self.scene_extensions["TWOPASS_scene_medium"] = medium_json(sigma_a, sigma_s, g)

    def remove_mesh(self, name):
        """Drops the mesh of that name (a variant of a library scene leaving something out)."""
        matches = [m for m in self.meshes if m.name == name]
        if len(matches) != 1:
            raise ValueError(f"remove_mesh: {len(matches)} meshes named {name}")
        self.meshes.remove(matches[0])

    def remove_material(self, name):
        """Drops a material no mesh uses any more, renumbering the ones after it."""
        index = self.material_names[name]
        for m in self.meshes:
            if index in m.prims:
                raise ValueError(f"remove_material: mesh {m.name} still uses {name}")
        del self.materials[index]
        self.material_names = {mat["name"]: i for i, mat in enumerate(self.materials)}
        for m in self.meshes:
            m.prims = {(k - 1 if k > index else k): v for k, v in m.prims.items()}
            m.order = [k - 1 if k > index else k for k in m.order]

    def emitter(self, name, radiance, albedo=(0.0, 0.0, 0.0), double_sided=False):
        """Lambertian emitter of the given radiance W/(m^2 sr) (front face only unless double_sided)."""
        strength = max(radiance)
        if strength <= 0:
            raise ValueError("emitter needs a positive radiance")
        mat = {"pbrMetallicRoughness": {"baseColorFactor": [_r(c) for c in albedo] + [1.0],
                                        "metallicFactor": 0.0, "roughnessFactor": 1.0},
               "emissiveFactor": [_r(c / strength, 9) for c in radiance]}
        if strength != 1.0:
            self.extensions.add("KHR_materials_emissive_strength")
            mat["extensions"] = {"KHR_materials_emissive_strength": {"emissiveStrength": _r(strength)}}
        if double_sided:
            mat["doubleSided"] = True
        return self._material(name, mat)

    def texture_png(self, uri, width, height, pixel, nearest=False):
        self.images.append((uri, png_bytes(width, height, pixel)))
        sampler = {"magFilter": 9728 if nearest else 9729, "minFilter": 9987,
                   "wrapS": 10497, "wrapT": 10497}
        self.textures.append((len(self.images) - 1, sampler))
        return len(self.textures) - 1

    # --- objects
    def mesh(self, name):
        m = Mesh(name)
        self.meshes.append(m)
        return m

    def camera(self, name, eye, target, yfov_deg, aspect, up=(0.0, 1.0, 0.0)):
        self.cameras.append((name, eye, target, math.radians(yfov_deg), aspect, up))

    def camera_path(self, name, keys, yfov_deg, aspect, up=(0.0, 1.0, 0.0)):
        """A camera moving through keys [(seconds, eye, target), ...] (times increasing): a glTF
        animation of its node's translation and rotation, LINEAR (slerp for the rotation), at
        rest at the first key. Its data goes after everything else in the buffer, so adding a
        path leaves the bytes of a scene's meshes where they were."""
        if len(keys) < 2 or any(b[0] <= a[0] for a, b in zip(keys, keys[1:])):
            raise ValueError("camera_path: two or more keys with increasing times")
        self.camera(name, keys[0][1], keys[0][2], yfov_deg, aspect, up)
        self.camera_paths.append((len(self.cameras) - 1, keys, up))

    def point_light(self, name, position, candela, color=(1.0, 1.0, 1.0)):
        self.extensions.add("KHR_lights_punctual")
        self.lights.append(({"name": name, "type": "point", "color": [_r(c) for c in color],
                             "intensity": _r(candela)}, position, None))

    def spot_light(self, name, position, target, candela, inner_deg, outer_deg, color=(1.0, 1.0, 1.0)):
        self.extensions.add("KHR_lights_punctual")
        self.lights.append(({"name": name, "type": "spot", "color": [_r(c) for c in color],
                             "intensity": _r(candela),
                             "spot": {"innerConeAngle": _r(math.radians(inner_deg)),
                                      "outerConeAngle": _r(math.radians(outer_deg))}},
                            position, target))

    def directional_light(self, name, direction, lux, color=(1.0, 1.0, 1.0)):
        """direction: the way the light travels."""
        self.extensions.add("KHR_lights_punctual")
        self.lights.append(({"name": name, "type": "directional", "color": [_r(c) for c in color],
                             "intensity": _r(lux)}, (0.0, 0.0, 0.0), tuple(direction)))

    def triangle_count(self):
        return sum(m.triangle_count() for m in self.meshes)

    # --- output
    def write(self, folder, basename):
        os.makedirs(folder, exist_ok=True)
        binary = bytearray()
        buffer_views, accessors = [], []

        def blob(data, target):
            while len(binary) % 4:
                binary.append(0)
            view = {"buffer": 0, "byteOffset": len(binary), "byteLength": len(data)}
            if target is not None:  # vertex and index data; animation data has none
                view["target"] = target
            buffer_views.append(view)
            binary.extend(data)
            return len(buffer_views) - 1

        def key_accessor(values, kind):
            """Animation keys: times (SCALAR, with the min and max glTF requires) or values."""
            rows = [v if isinstance(v, (tuple, list)) else (v,) for v in values]
            data = b"".join(struct.pack("<" + "f" * len(r), *(f32(c) for c in r)) for r in rows)
            acc = {"bufferView": blob(data, None), "componentType": 5126, "count": len(rows), "type": kind}
            if kind == "SCALAR":
                acc["min"], acc["max"] = [f32(min(values))], [f32(max(values))]
            accessors.append(acc)
            return len(accessors) - 1

        def vec_accessor(values, kind):
            comps = len(values[0])
            rounded = [tuple(f32(c) for c in v) for v in values]
            data = b"".join(struct.pack("<" + "f" * comps, *v) for v in rounded)
            acc = {"bufferView": blob(data, 34962), "componentType": 5126, "count": len(values),
                   "type": kind}
            if kind == "VEC3" and comps == 3:
                acc["min"] = [min(v[i] for v in rounded) for i in range(3)]
                acc["max"] = [max(v[i] for v in rounded) for i in range(3)]
            accessors.append(acc)
            return len(accessors) - 1

        gltf_meshes, nodes = [], []
        for m in self.meshes:
            if m.triangle_count() == 0:
                continue
            prims = []
            for mat in m.order:
                pr = m.prims[mat]
                # Share identical (position, normal, uv) vertices within a primitive.
                index_of, uniq, indices = {}, [], []
                for i in range(len(pr["p"])):
                    key = (tuple(f32(c) for c in pr["p"][i]), tuple(f32(c) for c in pr["n"][i]),
                           tuple(f32(c) for c in pr["uv"][i]) if pr["uv"] is not None else None)
                    if key not in index_of:
                        index_of[key] = len(uniq)
                        uniq.append(key)
                    indices.append(index_of[key])
                attrs = {"POSITION": vec_accessor([k[0] for k in uniq], "VEC3"),
                         "NORMAL": vec_accessor([k[1] for k in uniq], "VEC3")}
                if pr["uv"] is not None:
                    attrs["TEXCOORD_0"] = vec_accessor([k[2] for k in uniq], "VEC2")
                if len(uniq) < 65536:
                    data, ctype = struct.pack("<%dH" % len(indices), *indices), 5123
                else:
                    data, ctype = struct.pack("<%dI" % len(indices), *indices), 5125
                accessors.append({"bufferView": blob(data, 34963), "componentType": ctype,
                                  "count": len(indices), "type": "SCALAR"})
                prims.append({"attributes": attrs, "indices": len(accessors) - 1, "material": mat,
                              "mode": 4})
            gltf_meshes.append({"name": m.name, "primitives": prims})
            nodes.append({"name": m.name, "mesh": len(gltf_meshes) - 1})

        cameras, camera_nodes = [], []
        for (name, eye, target, yfov, aspect, up) in self.cameras:
            camera_nodes.append(len(nodes))
            cameras.append({"name": name, "type": "perspective",
                            "perspective": {"yfov": _r(yfov, 7), "aspectRatio": _r(aspect),
                                            "znear": 0.01, "zfar": 100.0}})
            nodes.append({"name": name, "camera": len(cameras) - 1,
                          "translation": [_r(c) for c in eye],
                          "rotation": look_at_quaternion(eye, target, up)})

        lights = []
        for (light, position, target) in self.lights:
            lights.append(light)
            node = {"name": light["name"], "extensions": {"KHR_lights_punctual": {"light": len(lights) - 1}}}
            if light["type"] != "directional":
                node["translation"] = [_r(c) for c in position]
            if target is not None:
                direction = target if light["type"] == "directional" else sub(target, position)
                up = (0.0, 1.0, 0.0) if abs(normalize(direction)[1]) < 0.99 else (0.0, 0.0, -1.0)
                node["rotation"] = look_at_quaternion((0, 0, 0), direction, up)
            nodes.append(node)

        animations = []
        for (camera, keys, up) in self.camera_paths:
            times = key_accessor([t for (t, _, _) in keys], "SCALAR")
            moves = key_accessor([tuple(eye) for (_, eye, _) in keys], "VEC3")
            turns = key_accessor([tuple(look_at_quaternion(eye, target, up)) for (_, eye, target) in keys], "VEC4")
            node = camera_nodes[camera]
            animations.append({"name": self.cameras[camera][0] + "_path",
                               "samplers": [{"input": times, "output": moves, "interpolation": "LINEAR"},
                                            {"input": times, "output": turns, "interpolation": "LINEAR"}],
                               "channels": [{"sampler": 0, "target": {"node": node, "path": "translation"}},
                                            {"sampler": 1, "target": {"node": node, "path": "rotation"}}]})

        doc = {"asset": {"version": "2.0", "generator": "twopass scenes/tools/gltfgen.py"}}
        if self.description:
            doc["asset"]["extras"] = {"description": self.description}
        if self.extensions:
            doc["extensionsUsed"] = sorted(self.extensions)
        doc["scene"] = 0
        doc["scenes"] = [{"name": self.name, "nodes": list(range(len(nodes)))}]
        if self.scene_extensions:
            doc["scenes"][0]["extensions"] = self.scene_extensions
        doc["nodes"] = nodes
        doc["meshes"] = gltf_meshes
        doc["materials"] = self.materials
        if self.textures:
            doc["images"] = [{"uri": uri} for (uri, _) in self.images]
            doc["samplers"] = [s for (_, s) in self.textures]
            doc["textures"] = [{"source": img, "sampler": i} for i, (img, _) in enumerate(self.textures)]
        if cameras:
            doc["cameras"] = cameras
        if lights:
            doc["extensions"] = {"KHR_lights_punctual": {"lights": lights}}
        if animations:
            doc["animations"] = animations
        doc["accessors"] = accessors
        doc["bufferViews"] = buffer_views
        doc["buffers"] = [{"uri": basename + ".bin", "byteLength": len(binary)}]

        with open(os.path.join(folder, basename + ".bin"), "wb") as f:
            f.write(bytes(binary))
        with open(os.path.join(folder, basename + ".gltf"), "w", encoding="utf-8") as f:
            json.dump(doc, f, indent=1)
            f.write("\n")
        for (uri, data) in self.images:
            with open(os.path.join(folder, uri), "wb") as f:
                f.write(data)
        print(f"{os.path.join(folder, basename)}.gltf: {self.triangle_count()} triangles, "
              f"{len(self.materials)} materials, {len(cameras)} cameras, {len(lights)} punctual lights, "
              f"{len(binary)} bytes of buffer")


def here(file):
    return os.path.dirname(os.path.abspath(file))


def output_folder(generator_file):
    """Where a generator writes: its own folder, or the folder given as the first argument
    (used by generate_all.py --check to compare fresh output with the committed files)."""
    if len(sys.argv) > 1:
        return sys.argv[1]
    return here(generator_file)
