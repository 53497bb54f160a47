#!/usr/bin/env python3
"""Packs glTF scene folders into fuzz inputs for fuzz_gltf (the format: tests/fuzz/fuzz_input.h).

    tests/fuzz/pack_corpus.py OUT_DIR FOLDER_OR_SCENE...

A scene file (.gltf or .glb) is packed with every file of its folder that it names as a
"uri" (buffers, images); a folder is packed as each scene file in it. Inputs larger than
--max-bytes (default 65536) are skipped: libFuzzer mutates small inputs far faster.
Output names are content hashes, as libFuzzer names its own corpus files.
"""
import argparse
import hashlib
import json
import pathlib
import struct
import sys

MARKER = b"\n#twopass-fuzz-file "


def uris(scene: pathlib.Path) -> list[str]:
    data = scene.read_bytes()
    try:
        if data[:4] == b"glTF":
            length = struct.unpack_from("<I", data, 12)[0]
            doc = json.loads(data[20 : 20 + length])
        else:
            doc = json.loads(data)
    except (ValueError, struct.error, UnicodeDecodeError, RecursionError):
        return []
    found = []
    if isinstance(doc, dict):
        for key in ("buffers", "images"):
            for item in doc.get(key, []) if isinstance(doc.get(key), list) else []:
                uri = item.get("uri") if isinstance(item, dict) else None
                if isinstance(uri, str) and not uri.startswith("data:") and "/" not in uri:
                    found.append(uri)
    return found


def pack(scene: pathlib.Path) -> bytes:
    out = scene.read_bytes()
    for uri in uris(scene):
        path = scene.parent / uri
        if path.is_file():
            out += MARKER + uri.encode() + b"\n" + path.read_bytes()
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("out")
    parser.add_argument("inputs", nargs="+")
    parser.add_argument("--max-bytes", type=int, default=65536)
    args = parser.parse_args()
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    written = skipped = 0
    for name in args.inputs:
        path = pathlib.Path(name)
        scenes = sorted(p for p in path.rglob("*") if p.suffix in (".gltf", ".glb")) if path.is_dir() else [path]
        for scene in scenes:
            data = pack(scene)
            if len(data) > args.max_bytes:
                skipped += 1
                continue
            (out / hashlib.sha1(data).hexdigest()).write_bytes(data)
            written += 1
    print(f"pack_corpus: {written} inputs written to {out}, {skipped} larger than {args.max_bytes} bytes skipped")
    return 0


if __name__ == "__main__":
    sys.exit(main())
