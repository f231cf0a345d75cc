#!/usr/bin/env python3
"""make_gltf_example.py - writes the glTF scenes of docs/import.md directly (no Blender needed):

  content/gltf/example.glb    three rooms (two boxes and a wedge), a door between two rooms as two quads,
                              a door on the wall two rooms share as one quad, a self-door of the gallery
                              turned 90 degrees, a crate with a base-colour texture (embedded PNG), a gold
                              octahedron, two point lights (KHR_lights_punctual) and a camera
  tests/import/bad/*.gltf     one broken scene per refusal of `foldspace import` (buffers as data: URIs)

Scenes are described in level coordinates (+z up) and written in glTF's (+y up): (x, y, z) -> (x, z, -y),
the inverse of the importer's (x, y, z) -> (x, -z, y). The output is deterministic (byte-identical on
every run). Usage: python3 content/tools/make_gltf_example.py [REPO_ROOT]
"""
import base64
import json
import math
import os
import struct
import sys
import zlib

ROOT = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")


def g(p):
    """level (x, y, z), +z up -> glTF (x, y, z), +y up"""
    return (p[0], p[2], -p[1])


def png(width, height, pixel):
    """an 8-bit RGB PNG from pixel(i, j) -> (r, g, b)"""
    raw = b"".join(b"\x00" + bytes(c for i in range(width) for c in pixel(i, j)) for j in range(height))

    def chunk(tag, data):
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)

    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))


def tile_texture(i, j):
    """terracotta tiles with light grout: 16 x 16, one tile"""
    if i == 0 or j == 0:
        return (225, 215, 195)
    return (175, 85, 55) if (i + j) % 7 else (160, 75, 50)


def crate_texture(i, j):
    """planks with a dark frame: 32 x 32"""
    if i < 3 or j < 3 or i > 28 or j > 28 or abs(i - j) < 2:
        return (70, 40, 20)
    return (190, 130, 60) if (j // 8) % 2 == 0 else (160, 105, 45)


class Scene:
    def __init__(self):
        self.bin = bytearray()
        self.doc = {"asset": {"version": "2.0", "generator": "foldspace make_gltf_example.py"},
                    "scene": 0, "scenes": [{"nodes": []}], "nodes": [], "meshes": [], "materials": [],
                    "accessors": [], "bufferViews": [], "buffers": []}

    def view(self, data, target=None):
        while len(self.bin) % 4:
            self.bin.append(0)
        v = {"buffer": 0, "byteOffset": len(self.bin), "byteLength": len(data)}
        if target:
            v["target"] = target
        self.bin += data
        self.doc["bufferViews"].append(v)
        return len(self.doc["bufferViews"]) - 1

    def accessor(self, fmt, ctype, typ, rows, target):
        data = b"".join(struct.pack("<" + fmt, *r) for r in rows)
        a = {"bufferView": self.view(data, target), "componentType": ctype, "count": len(rows), "type": typ}
        if typ == "VEC3":
            a["min"] = [min(r[k] for r in rows) for k in range(3)]
            a["max"] = [max(r[k] for r in rows) for k in range(3)]
        self.doc["accessors"].append(a)
        return len(self.doc["accessors"]) - 1

    def material(self, name, color, metallic=0.0, roughness=0.8, texture=None):
        pbr = {"baseColorFactor": list(color) + [1.0], "metallicFactor": metallic, "roughnessFactor": roughness}
        if texture is not None:
            pbr["baseColorTexture"] = {"index": texture}
        self.doc["materials"].append({"name": name, "pbrMetallicRoughness": pbr})
        return len(self.doc["materials"]) - 1

    def texture(self, png_bytes, clamp=False):
        d = self.doc
        d.setdefault("images", []).append({"bufferView": self.view(png_bytes), "mimeType": "image/png"})
        d.setdefault("samplers", []).append({"wrapS": 33071 if clamp else 10497, "wrapT": 33071 if clamp else 10497})
        d.setdefault("textures", []).append({"sampler": len(d["samplers"]) - 1, "source": len(d["images"]) - 1})
        return len(d["textures"]) - 1

    def mesh(self, name, prims):
        """prims: [(level points, triangles, material or None, uvs or None)]"""
        out = []
        for pts, tris, mat, uvs in prims:
            attr = {"POSITION": self.accessor("fff", 5126, "VEC3", [g(p) for p in pts], 34962)}
            if uvs is not None:
                attr["TEXCOORD_0"] = self.accessor("ff", 5126, "VEC2", uvs, 34962)
            pr = {"attributes": attr,
                  "indices": self.accessor("H", 5123, "SCALAR", [(i,) for t in tris for i in t], 34963)}
            if mat is not None:
                pr["material"] = mat
            out.append(pr)
        self.doc["meshes"].append({"name": name, "primitives": out})
        return len(self.doc["meshes"]) - 1

    def node(self, name, parent=None, mesh=None, translation=None, rotation=None, extras=None, **kw):
        n = {"name": name}
        if mesh is not None:
            n["mesh"] = mesh
        if translation is not None:
            n["translation"] = list(g(translation))
        if rotation is not None:
            n["rotation"] = rotation
        if extras is not None:
            n["extras"] = extras
        n.update(kw)
        self.doc["nodes"].append(n)
        i = len(self.doc["nodes"]) - 1
        if parent is None:
            self.doc["scenes"][0]["nodes"].append(i)
        else:
            self.doc["nodes"][parent].setdefault("children", []).append(i)
        return i

    def light(self, node, color, intensity, kind="point"):
        ext = self.doc.setdefault("extensions", {}).setdefault("KHR_lights_punctual", {"lights": []})
        light = {"type": kind, "color": list(color), "intensity": intensity}
        if kind == "spot":
            light["spot"] = {"innerConeAngle": 0.3, "outerConeAngle": 0.6}
        ext["lights"].append(light)
        self.doc.setdefault("extensionsUsed", ["KHR_lights_punctual"])
        self.doc["nodes"][node]["extensions"] = {"KHR_lights_punctual": {"light": len(ext["lights"]) - 1}}

    def camera(self, node, yfov_deg=60.0):
        self.doc.setdefault("cameras", []).append(
            {"type": "perspective", "perspective": {"yfov": math.radians(yfov_deg), "znear": 0.05}})
        self.doc["nodes"][node]["camera"] = len(self.doc["cameras"]) - 1

    def glb(self):
        while len(self.bin) % 4:
            self.bin.append(0)
        self.doc["buffers"] = [{"byteLength": len(self.bin)}]
        js = json.dumps(self.doc, separators=(",", ":"), sort_keys=True).encode()
        js += b" " * (-len(js) % 4)
        body = struct.pack("<II", len(js), 0x4E4F534A) + js + struct.pack("<II", len(self.bin), 0x004E4942) + self.bin
        return struct.pack("<III", 0x46546C67, 2, 12 + len(body)) + body

    def gltf(self):
        self.doc["buffers"] = [{"byteLength": len(self.bin),
                                "uri": "data:application/octet-stream;base64," + base64.b64encode(bytes(self.bin)).decode()}]
        return (json.dumps(self.doc, indent=1, sort_keys=True) + "\n").encode()


def box(lo, hi):
    """24 corners (4 per face, outward winding) with per-face uvs; faces -x +x -y +y -z +z"""
    pts, tris, uvs = [], [], []
    for axis in range(3):
        for side in (0, 1):
            a, b = [k for k in range(3) if k != axis]
            quad = []
            for (s, t) in ((0, 0), (1, 0), (1, 1), (0, 1)):
                p = [0.0, 0.0, 0.0]
                p[axis] = hi[axis] if side else lo[axis]
                p[a] = hi[a] if s else lo[a]
                p[b] = hi[b] if t else lo[b]
                quad.append(tuple(p))
                uvs.append((float(s), float(1 - t)))
            base = len(pts)
            pts += quad
            # (a, b, axis) right-handed when axis = 0 or 2 (y, z, x and x, y, z); for axis 1 it is (x, z, y)
            out = (side == 1) == (axis != 1)
            tris += [(base, base + 1, base + 2), (base, base + 2, base + 3)] if out else \
                    [(base, base + 2, base + 1), (base, base + 3, base + 2)]
    return pts, tris, uvs


def box_prims(lo, hi, floor_mat, wall_mat, floor_tile=None):
    """a room box as two primitives: the floor (-z) and the other five faces; floor_tile: the floor's
    TEXCOORD_0 repeats every floor_tile metres (u along +x, v along -y: v runs down the image)"""
    pts, tris, _ = box(lo, hi)
    fp = [pts[i] for i in range(16, 20)]
    fuv = [(p[0] / floor_tile, -p[1] / floor_tile) for p in fp] if floor_tile else None
    floor = (fp, [(t[0] - 16, t[1] - 16, t[2] - 16) for t in tris[8:10]], floor_mat, fuv)
    rest_pts = pts[:16] + pts[20:]
    rest_tris = [tuple(i if i < 16 else i - 4 for i in t) for t in tris[:8] + tris[10:]]
    return [floor, (rest_pts, rest_tris, wall_mat, None)]


def quad(p0, p1, p2, p3):
    return ([p0, p1, p2, p3], [(0, 1, 2), (0, 2, 3)], None, None)


def prism(base_tri, z0, z1):
    """a vertical prism over a counter-clockwise triangle: 6 corners, 8 triangles, outward"""
    (a, b, c) = base_tri
    pts = [(a[0], a[1], z0), (b[0], b[1], z0), (c[0], c[1], z0), (a[0], a[1], z1), (b[0], b[1], z1), (c[0], c[1], z1)]
    tris = [(0, 2, 1), (3, 4, 5)]
    for i in range(3):
        j = (i + 1) % 3
        tris += [(i, j, j + 3), (i, j + 3, i + 3)]
    return pts, tris


def octahedron(r):
    pts = [(r, 0, 0), (-r, 0, 0), (0, r, 0), (0, -r, 0), (0, 0, r), (0, 0, -r)]
    tris = [(0, 2, 4), (2, 1, 4), (1, 3, 4), (3, 0, 4), (2, 0, 5), (1, 2, 5), (3, 1, 5), (0, 3, 5)]
    return pts, tris


CAMERA_PLUS_X = [0.0, -math.sqrt(0.5), 0.0, math.sqrt(0.5)]   # glTF camera (looks along -Z) turned to look along +x


def example(bad=None):
    """The example scene; bad names one defect to build in for the bad-input table."""
    s = Scene()
    plaster = s.material("plaster", (0.85, 0.82, 0.75), roughness=0.9)
    floor = s.material("floor", (0.55, 0.4, 0.3), roughness=0.6)
    tiles = s.material("tiles", (1.0, 1.0, 1.0), roughness=0.6,
                       texture=None if bad == "no_texture" else s.texture(png(16, 16, tile_texture)))
    blue = s.material("blue plaster", (0.35, 0.45, 0.8), roughness=0.9)
    green = s.material("green plaster", (0.4, 0.7, 0.4), roughness=0.9)
    crate = s.material("crate", (1.0, 1.0, 1.0), roughness=0.7,
                       texture=None if bad == "no_texture" else s.texture(png(32, 32, crate_texture)))
    gold = s.material("gold", (1.0, 0.78, 0.34), metallic=0.5, roughness=0.3)

    hall_lo, hall_hi = (0, 0, 0), (4, 4, 3)
    if bad == "flat_room":   # a room that is only its floor
        hall = s.node("room.hall", mesh=s.mesh("hall", [quad((0, 0, 0), (4, 0, 0), (4, 4, 0), (0, 4, 0))]))
    elif bad == "nonconvex":   # an L-shaped hall: a box with a notch
        pts = [(0, 0, 0), (4, 0, 0), (4, 2, 0), (2, 2, 0), (2, 4, 0), (0, 4, 0)]
        ring = [(p[0], p[1], 0.0) for p in pts] + [(p[0], p[1], 3.0) for p in pts]
        tris = [(0, 2, 1), (0, 3, 2), (0, 5, 3), (3, 5, 4), (6, 7, 8), (6, 8, 9), (6, 9, 11), (9, 10, 11)]
        for i in range(6):
            j = (i + 1) % 6
            tris += [(i, j, j + 6), (i, j + 6, i + 6)]
        hall = s.node("room.hall", mesh=s.mesh("hall", [(ring, tris, plaster, None)]))
    else:
        hall = s.node("room.hall", mesh=s.mesh("hall", box_prims(hall_lo, hall_hi, tiles, plaster, floor_tile=0.5)))
    # the gallery: a 4 x 4 x 3 box built at the origin and placed by its node
    gallery = s.node("room.gallery", mesh=s.mesh("gallery", box_prims((0, 0, 0), (4, 4, 3), floor, blue)),
                     translation=(6, 0, 0))
    # the nook: a wedge sharing the hall's -y wall (y = 0) over x in [0, 4]
    wp, wt = prism(((0, 0), (2, -2), (4, 0)), 0.0, 3.0)
    nook = s.node("room.nook", mesh=s.mesh("nook", [(wp, wt, green, None)]))

    cp, ct, cu = box((-0.5, -0.5, -0.5), (0.5, 0.5, 0.5))
    s.node("crate", parent=hall, mesh=s.mesh("crate", [(cp, ct, crate, cu)]), translation=(1.2, 3.0, 0.5))
    op, ot = octahedron(0.5)
    s.node("ornament", parent=gallery, mesh=s.mesh("ornament", [(op, ot, gold, None)]), translation=(2.0, 2.5, 1.0))

    # the arch: hall +x (x = 4) to gallery -x (x = 6), two quads of one name
    arch_a = quad((4, 1, 0), (4, 3, 0), (4, 3, 2.2 if bad not in ("needs_mirror", "mirror_named") else 1.5), (4, 1, 2.2))
    s.node("door.arch.a", mesh=s.mesh("arch.a", [arch_a]))
    arch_b = quad((6, 1, 0), (6, 3, 0), (6, 3, 2.2), (6, 1, 2.2)) if bad != "door_off_face" else \
        quad((6.3, 1, 0), (6.3, 3, 0), (6.3, 3, 2.2), (6.3, 1, 2.2))
    if bad == "noncongruent":
        arch_b = quad((6, 1, 0), (6, 3.5, 0), (6, 3.5, 2.2), (6, 1, 2.2))
    if bad in ("needs_mirror", "mirror_named"):   # a slanted top: the b quad is the mirror image of the a quad
        arch_b = quad((6, 1, 0), (6, 3, 0), (6, 3, 2.2), (6, 1, 1.5))
    if bad != "unpaired":
        s.node("door.arch.b" if bad != "mirror_named" else "door.arch.turn180.mirror.b", mesh=s.mesh("arch.b", [arch_b]))
    # the loop: the gallery's +x wall back into its own -y wall, turned 90 degrees (square 2 x 2 quads);
    # its quads are children of the gallery node (Blender parenting), in the gallery's own coordinates
    loop_name = "door.loop.turn90.a" if bad != "bad_turn" else "door.loop.turn45.a"
    if bad == "unknown_token":
        loop_name = "door.loop.trun90.a"
    if bad != "posable":
        s.node(loop_name, parent=gallery, mesh=s.mesh("loop.a", [quad((4, 1, 0.4), (4, 3, 0.4), (4, 3, 2.4), (4, 1, 2.4))]))
    if bad != "posable":
        s.node("door.loop.b", parent=gallery, mesh=s.mesh("loop.b", [quad((1, 0, 0.4), (3, 0, 0.4), (3, 0, 2.4), (1, 0, 2.4))]))
    # the nook's door: one quad on the wall the hall and the nook share
    s.node("door.nook", mesh=s.mesh("nook door", [quad((1, 0, 0), (3, 0, 0), (3, 0, 2.2), (1, 0, 2.2))]))

    lamp = s.node("lamp", parent=hall, translation=(2.0, 2.0, 2.6))
    s.light(lamp, (1.0, 0.9, 0.75), 6.0, "spot" if bad == "spot_light" else "point")
    glow = s.node("glow", parent=gallery, translation=(2.0, 1.0, 2.6))
    s.light(glow, (0.8, 0.85, 1.0), 5.0)
    cam = s.node("camera", translation=(0.6, 1.7, 1.5), rotation=CAMERA_PLUS_X)
    s.camera(cam, 60.0)
    if bad == "unknown_prefix":
        s.node("wall.extra", mesh=s.mesh("extra", [quad((0, 5, 0), (1, 5, 0), (1, 5, 1), (0, 5, 1))]))
    if bad == "camera_outside":
        s.doc["nodes"][cam]["translation"] = list(g((5.0, 2.0, 1.5)))
    return s


# The bad-input table: file -> the defect (tests/import/CMakeLists.txt lists what each error must say).
BAD = ["flat_room", "nonconvex", "door_off_face", "unpaired", "noncongruent", "needs_mirror", "bad_turn", "unknown_token", "unknown_prefix",
       "spot_light", "camera_outside"]


def write(path, data):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "wb") as f:
        f.write(data)
    print(path, len(data), "bytes")


def main():
    write(os.path.join(ROOT, "content", "gltf", "example.glb"), example().glb())
    for b in BAD:
        write(os.path.join(ROOT, "tests", "import", "bad", b + ".gltf"), example(bad=b).gltf())
    # without the self-door (which no rigid embedding allows), for the CPU reference after `foldspace concat`
    write(os.path.join(ROOT, "tests", "import", "posable.gltf"), example(bad="posable").gltf())
    # a buffer URI outside the content root (tests/import, given by --content): refused before it is read
    s = example()
    doc = json.loads(s.gltf())
    doc["buffers"][0]["uri"] = "../../../CMakeLists.txt"
    write(os.path.join(ROOT, "tests", "import", "bad", "outside_uri.gltf"),
          (json.dumps(doc, indent=1, sort_keys=True) + "\n").encode())
    # the crate's texture as an external file beside the scene (copied beside the level by the import)
    s = example()
    doc = json.loads(s.gltf())
    crate_png = png(32, 32, crate_texture)
    doc["images"][1] = {"uri": "crate.png"}
    write(os.path.join(ROOT, "tests", "import", "ext", "scene.gltf"), (json.dumps(doc, indent=1, sort_keys=True) + "\n").encode())
    write(os.path.join(ROOT, "tests", "import", "ext", "crate.png"), crate_png)
    # the needs_mirror scene with the turn and mirror its error asks for, in the door's name
    write(os.path.join(ROOT, "tests", "import", "mirror_named.gltf"), example(bad="mirror_named").gltf())


if __name__ == "__main__":
    main()
