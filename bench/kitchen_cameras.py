#!/usr/bin/env python3
"""Writes a copy of a .glb with extra cameras added (the file in ../shared is never changed).

    bench/kitchen_cameras.py IN.glb OUT.glb

The cameras are the country kitchen's test views (bench/README.md, "final's bias"): each is a
position and a point looked at, with the aspect and field of view of the file's own camera.
The binary chunk is copied unchanged; only the JSON chunk grows.
"""
import json
import math
import struct
import sys

# name: (eye, target); chosen to see what the file's own camera does not: the window wall from
# inside, the lit worktop corner and the far end of the room lit only indirectly.
EXTRA_CAMERAS = {
    "window-wall": ((1.6, 1.5, 3.0), (-0.2, 1.3, -2.8)),
    "back-room": ((0.0, 1.7, -2.3), (1.0, 0.9, 4.5)),
    "corner": ((3.3, 1.9, 1.0), (-1.5, 0.8, -2.0)),
}


def look_rotation(eye, target):
    """Unit quaternion (x, y, z, w) turning glTF's camera (looking down -Z, up +Y) towards target."""
    fx, fy, fz = (t - e for t, e in zip(target, eye))
    n = math.sqrt(fx * fx + fy * fy + fz * fz)
    back = (-fx / n, -fy / n, -fz / n)  # the camera's +Z axis
    up = (0.0, 1.0, 0.0)
    right = (up[1] * back[2] - up[2] * back[1], up[2] * back[0] - up[0] * back[2], up[0] * back[1] - up[1] * back[0])
    rn = math.sqrt(sum(c * c for c in right))
    right = tuple(c / rn for c in right)
    true_up = (back[1] * right[2] - back[2] * right[1], back[2] * right[0] - back[0] * right[2],
               back[0] * right[1] - back[1] * right[0])
    m00, m10, m20 = right
    m01, m11, m21 = true_up
    m02, m12, m22 = back
    trace = m00 + m11 + m22
    if trace > 0:
        s = 0.5 / math.sqrt(trace + 1.0)
        return ((m21 - m12) * s, (m02 - m20) * s, (m10 - m01) * s, 0.25 / s)
    if m00 > m11 and m00 > m22:
        s = 2.0 * math.sqrt(1.0 + m00 - m11 - m22)
        return (0.25 * s, (m01 + m10) / s, (m02 + m20) / s, (m21 - m12) / s)
    if m11 > m22:
        s = 2.0 * math.sqrt(1.0 + m11 - m00 - m22)
        return ((m01 + m10) / s, 0.25 * s, (m12 + m21) / s, (m02 - m20) / s)
    s = 2.0 * math.sqrt(1.0 + m22 - m00 - m11)
    return ((m02 + m20) / s, (m12 + m21) / s, 0.25 * s, (m10 - m01) / s)


def main(source, destination):
    data = open(source, "rb").read()
    magic, version, _ = struct.unpack("<III", data[:12])
    json_length, json_type = struct.unpack("<II", data[12:20])
    if magic != 0x46546C67 or json_type != 0x4E4F534A:
        sys.exit(f"{source}: not a binary glTF")
    gltf = json.loads(data[20:20 + json_length])
    rest = data[20 + json_length:]
    own = gltf["cameras"][0]
    scene_nodes = gltf["scenes"][gltf.get("scene", 0)]["nodes"]
    for name, (eye, target) in EXTRA_CAMERAS.items():
        gltf["cameras"].append({"name": name, "type": "perspective", "perspective": dict(own["perspective"])})
        gltf["nodes"].append({"name": name, "camera": len(gltf["cameras"]) - 1,
                              "translation": list(eye), "rotation": list(look_rotation(eye, target))})
        scene_nodes.append(len(gltf["nodes"]) - 1)
    chunk = json.dumps(gltf, separators=(",", ":")).encode()
    chunk += b" " * (-len(chunk) % 4)
    with open(destination, "wb") as out:
        out.write(struct.pack("<III", magic, version, 12 + 8 + len(chunk) + len(rest)))
        out.write(struct.pack("<II", len(chunk), json_type))
        out.write(chunk)
        out.write(rest)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
