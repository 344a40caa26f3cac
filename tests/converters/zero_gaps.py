#!/usr/bin/env python3
# Zeroes the bytes of a glTF file's binary buffers that no bufferView covers, in place. assimp 5.2.5's glTF
# exporter leaves the gaps between its bufferViews uninitialized (the same export differs from run to run there,
# 12 bytes of BCN_Epileptic.X's, 4312 of animation_with_skeleton.fbx's), and no reader looks at them; zeroed,
# the corpus is the same bytes every run and its hashes can be checked. Only the GLB's BIN chunk (buffer 0) and
# .bin files beside a .gltf (buffers with a relative uri) are touched.
# Usage: zero_gaps.py FILE.glb|FILE.gltf...
import json
import os
import struct
import sys


def zero(data, views, buffer_index):
    # the views' ranges in order, merged; everything between them (and after the last) is a gap
    ranges = sorted((v.get("byteOffset", 0), v.get("byteOffset", 0) + v["byteLength"]) for v in views if v.get("buffer", 0) == buffer_index)
    changed, at = 0, 0
    for start, end in ranges + [(len(data), len(data))]:
        start = min(start, len(data))
        if start > at and any(data[at:start]):
            data[at:start] = bytes(start - at)
            changed += 1
        at = max(at, end)
    return changed


for path in sys.argv[1:]:
    with open(path, "rb") as f:
        raw = bytearray(f.read())
    if raw[:4] == b"glTF":
        json_length = struct.unpack_from("<I", raw, 12)[0]
        doc = json.loads(raw[20 : 20 + json_length])
        at = 20 + json_length
        if at + 8 <= len(raw) and struct.unpack_from("<I", raw, at + 4)[0] == 0x004E4942:
            length = struct.unpack_from("<I", raw, at)[0]
            chunk = raw[at + 8 : at + 8 + length]
            if zero(chunk, doc.get("bufferViews", []), 0):
                raw[at + 8 : at + 8 + length] = chunk
                with open(path, "wb") as f:
                    f.write(raw)
    else:
        doc = json.loads(raw)
        for index, buffer in enumerate(doc.get("buffers", [])):
            uri = buffer.get("uri", "")
            if not uri or uri.startswith("data:") or "://" in uri:
                continue
            bin_path = os.path.join(os.path.dirname(path), uri)
            with open(bin_path, "rb") as f:
                data = bytearray(f.read())
            if zero(data, doc.get("bufferViews", []), index):
                with open(bin_path, "wb") as f:
                    f.write(data)
