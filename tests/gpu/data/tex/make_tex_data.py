#!/usr/bin/env python3
"""Writes the texture test data of tests/gpu/test_gpu_texture.c and tests/level/test_level_texture.c
(PNG by hand: zlib + struct, no imaging library). Run from anywhere; writes beside this file.

checker4.png   4x4 texels, a two-colour checker: texel (i, j) is A when i + j is even, else B
               (A = sRGB (200, 40, 40), B = sRGB (40, 40, 200)).
checker16.png  16x16 black / white checker (mean 0.5 in linear light: the mip test).
ramp8x4.png    8x4, texel (i, j) = sRGB (32 i, 64 j, 128): asymmetric, for orientation.
not_image.png  text with a .png name.
huge.png       a valid PNG signature and IHDR declaring 9000 x 9000 (over 8192 per side), no pixel data.
quad_uv.gltf   one quad (two triangles) in the x = 0 plane, 1 x 1, with TEXCOORD_0 (data URI buffer).
"""
import base64, os, struct, zlib

HERE = os.path.dirname(os.path.abspath(__file__))

def png(path, w, h, pixel):
    raw = b"".join(b"\x00" + b"".join(bytes(pixel(i, j)) for i in range(w)) for j in range(h))
    def chunk(t, d):
        c = struct.pack(">I", len(d)) + t + d
        return c + struct.pack(">I", zlib.crc32(t + d) & 0xffffffff)
    data = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
    data += chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")
    open(os.path.join(HERE, path), "wb").write(data)

A, B = (200, 40, 40), (40, 40, 200)
png("checker4.png", 4, 4, lambda i, j: A if (i + j) % 2 == 0 else B)
png("checker16.png", 16, 16, lambda i, j: (255, 255, 255) if (i + j) % 2 == 0 else (0, 0, 0))
png("ramp8x4.png", 8, 4, lambda i, j: (32 * i, 64 * j, 128))
open(os.path.join(HERE, "not_image.png"), "w").write("this is not an image\n")
def chunk(t, d):
    c = struct.pack(">I", len(d)) + t + d
    return c + struct.pack(">I", zlib.crc32(t + d) & 0xffffffff)
open(os.path.join(HERE, "huge.png"), "wb").write(
    b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 9000, 9000, 8, 2, 0, 0, 0)) + chunk(b"IEND", b""))

# quad: vertices (0, y, z) for y, z in {0, 1}; uv (u, v) = (1 - y, 1 - z) (seen from +x: u to the
# right, v down the image)
pos = [(0, 0, 0), (0, 1, 0), (0, 1, 1), (0, 0, 1)]
uv = [(1 - p[1], 1 - p[2]) for p in pos]
idx = [0, 1, 2, 0, 2, 3]
buf = b"".join(struct.pack("<3f", *p) for p in pos) + b"".join(struct.pack("<2f", *t) for t in uv) + \
      b"".join(struct.pack("<H", k) for k in idx)
gltf = {
    "asset": {"version": "2.0"},
    "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "indices": 2}]}],
    "buffers": [{"byteLength": len(buf), "uri": "data:application/octet-stream;base64," + base64.b64encode(buf).decode()}],
    "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 48}, {"buffer": 0, "byteOffset": 48, "byteLength": 32},
                    {"buffer": 0, "byteOffset": 80, "byteLength": 12}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [0, 0, 0], "max": [0, 1, 1]},
                  {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC2"},
                  {"bufferView": 2, "componentType": 5123, "count": 6, "type": "SCALAR"}],
}
import json
open(os.path.join(HERE, "quad_uv.gltf"), "w").write(json.dumps(gltf, indent=1) + "\n")
print("wrote test textures into", HERE)
