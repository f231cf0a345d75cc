#!/usr/bin/env python3
"""Writes the demo levels whose n-D poses are derived by hand (issue: foundation, item 6).

house3_4d: three cubic rooms = the cells w=0, x=0, y=0 of the tesseract [0,4]^4, which share the
           edge along z; each pair shares a whole wall (paper Fig. 14 / Fig. 8 one dimension up).
house3_2d: three square rooms = the faces z=0, x=0, y=0 of the cube [0,4]^3 around one corner
           (paper Fig. 8).
ring8_4d:  eight corridor rooms around a regular octagon in the x-w plane of R^4; consecutive rooms
           meet at a 135 degree dihedral angle, so crossing a door is the general rotation of
           docs/math.md, not a quarter turn. The ring is intrinsically flat and closed:
           looking down the corridor shows the room behind the camera.
pillared: eight quarter-rooms around one pillar glued in a cycle, so that walking once around the
           pillar covers only half of the space (a 720 degree cone, paper Fig. 18 a-c): the bunny and
           the teapot stand on either side and cannot both be where a Euclidean room puts them.
           Intrinsic only (no poses); `foldspace concat` embeds it.
Run from the repository root: python3 content/tools/make_demo_levels.py
"""
import json, math, os

OUT = os.path.join(os.path.dirname(__file__), "..", "levels")

def mat(diffuse, specular=(0.15, 0.15, 0.15), shininess=24, checker=None):
    m = {"diffuse": list(diffuse), "specular": list(specular), "shininess": shininess}
    if checker:
        m["checker"] = {"color": list(checker[0]), "scale": checker[1]}
    return m

def r(v):
    return [round(x, 12) + 0.0 for x in v]

def write(name, level):
    path = os.path.join(OUT, name)
    with open(path, "w") as f:
        json.dump(level, f, indent=1)
        f.write("\n")
    print("wrote", path)

def house3_4d():
    L = 4.0
    e = lambda i: [1.0 if k == i else 0.0 for k in range(4)]
    X, Y, Z, W = 0, 1, 2, 3
    mats = {
        "red_wall": mat((0.75, 0.22, 0.18)),
        "blue_wall": mat((0.2, 0.35, 0.8)),
        "gray_wall": mat((0.55, 0.55, 0.55)),
        "floor": mat((0.7, 0.65, 0.55), checker=((0.35, 0.3, 0.25), 1.0)),
        "ceiling": mat((0.9, 0.9, 0.85), specular=(0, 0, 0)),
        "white": mat((0.9, 0.9, 0.9), specular=(0.6, 0.6, 0.6), shininess=64),
        "gold": mat((0.85, 0.65, 0.15), specular=(0.7, 0.6, 0.3), shininess=48),
        "green": mat((0.2, 0.7, 0.25)),
        "frame": mat((0.25, 0.15, 0.07), specular=(0.3, 0.25, 0.2), shininess=48),
        # the painting of Fig. 14 as a real picture (third_party_notes/textures.md); clamp: one copy
        "picture": dict(mat((1.0, 1.0, 1.0), specular=(0.08, 0.08, 0.08), shininess=32),
                        texture={"file": "../textures/grace_hopper.jpg", "wrap": "clamp"}),
    }
    fm = {"4": "floor", "5": "ceiling"}
    def room(name, wall, tangents, objects, lights):
        return {"name": name, "box": [L, L, L], "material": wall, "facet_materials": fm,
                "pose": {"origin": [0, 0, 0, 0], "tangents": tangents},
                "objects": objects, "lights": lights}
    light = lambda p: [{"position": p, "color": [1, 0.95, 0.85], "intensity": 1.2, "falloff": 0.04}]
    polys = [
        # red = cell w=0: local (x, y, z) -> (x, y, z, 0)
        room("red", "red_wall", [e(X), e(Y), e(Z)],
             [{"type": "sphere", "center": [1.1, 2.9, 0.6], "radius": 0.6, "material": "white", "name": "ball"}],
             light([2.0, 2.0, 3.5])),
        # blue = cell x=0: local (a, b, h) -> (0, b, h, a)
        room("blue", "blue_wall", [e(W), e(Y), e(Z)],
             [{"type": "box", "min": [3.9, 1.3, 1.4], "max": [3.98, 2.7, 3.0], "material": "frame", "name": "frame"},
              # the picture (512 x 600) 1 cm in front of its frame: v down, u along +y. (Along +y, not
              # -y: the blue room's local frame has the other handedness than the red room's, in
              # which everyone sees it, so +y is to the viewer's right on this wall.)
              {"type": "mesh", "name": "painting", "material": "picture",
               "vertices": [[3.89, 2.6, 2.9], [3.89, 1.4, 2.9], [3.89, 1.4, 1.5], [3.89, 2.6, 1.5]],
               "uvs": [[1, 0], [0, 0], [0, 1], [1, 1]], "triangles": [[0, 1, 2], [0, 2, 3]]},
              {"type": "box", "min": [1.0, 2.6, 0.0], "max": [2.0, 3.6, 1.0], "material": "gold", "name": "crate"}],
             light([2.0, 2.0, 3.5])),
        # gray = cell y=0: local (a, b, h) -> (a, 0, h, b)
        room("gray", "gray_wall", [e(X), e(W), e(Z)],
             [{"type": "sphere", "center": [2.8, 2.8, 0.5], "radius": 0.5, "material": "green", "name": "small ball"},
              {"type": "box", "min": [1.0, 3.0, 0.0], "max": [1.6, 3.6, 2.2], "material": "gold", "name": "pillar"}],
             light([2.0, 2.0, 3.5])),
    ]
    doors = [
        # -x onto -x (and -y onto -y) with the identity correspondence is a reflection in the rooms'
        # local coordinates (their frames in R^n differ in handedness): "mirror" says so
        {"a": {"polytope": "red", "facet": "-x"}, "b": {"polytope": "blue", "facet": "-x"}, "mirror": True},
        {"a": {"polytope": "red", "facet": "-y"}, "b": {"polytope": "gray", "facet": "-y"}, "mirror": True},
        {"a": {"polytope": "blue", "facet": "-y"}, "b": {"polytope": "gray", "facet": "-x"}},
    ]
    write("house3_4d.json", {
        "format": "foldspace-level/1", "name": "three-room house (3-manifold in R^4, tesseract cells)",
        "manifold_dim": 3, "embedding_dim": 4, "materials": mats, "polytopes": polys, "doors": doors,
        "camera": {"polytope": "red", "position": [3.4, 3.4, 1.7], "look_at": [0.0, 0.0, 1.5], "fov": 80},
        "render": {"max_crossings": 12, "max_distance": 60, "background": [0.02, 0.02, 0.05], "ambient": [0.1, 0.1, 0.1]}})

def house3_2d():
    L = 4.0
    e = lambda i: [1.0 if k == i else 0.0 for k in range(3)]
    X, Y, Z = 0, 1, 2
    mats = {"red_wall": mat((0.8, 0.2, 0.15), checker=((0.5, 0.1, 0.08), 0.5)),
            "blue_wall": mat((0.2, 0.35, 0.85), checker=((0.1, 0.2, 0.5), 0.5)),
            "gray_wall": mat((0.6, 0.6, 0.6), checker=((0.35, 0.35, 0.35), 0.5)),
            "white": mat((0.9, 0.9, 0.9), specular=(0.5, 0.5, 0.5), shininess=48),
            "gold": mat((0.85, 0.65, 0.15))}
    light = lambda p: [{"position": p, "color": [1, 1, 1], "intensity": 1.0, "falloff": 0.05}]
    polys = [
        {"name": "red", "box": [L, L], "material": "red_wall", "pose": {"origin": [0, 0, 0], "tangents": [e(X), e(Y)]},
         "objects": [{"type": "sphere", "center": [3.0, 1.0], "radius": 0.35, "material": "white"}], "lights": light([2.5, 2.5])},
        {"name": "blue", "box": [L, L], "material": "blue_wall", "pose": {"origin": [0, 0, 0], "tangents": [e(Z), e(Y)]},
         "objects": [{"type": "box", "min": [2.6, 2.6], "max": [3.2, 3.2], "material": "gold"}], "lights": light([2.0, 1.5])},
        {"name": "gray", "box": [L, L], "material": "gray_wall", "pose": {"origin": [0, 0, 0], "tangents": [e(X), e(Z)]},
         "objects": [{"type": "sphere", "center": [1.2, 3.0], "radius": 0.4, "material": "gold"}], "lights": light([2.5, 2.0])},
    ]
    doors = [
        # -x onto -x (and -y onto -y) with the identity correspondence is a reflection in the rooms'
        # local coordinates (their frames in R^n differ in handedness): "mirror" says so
        {"a": {"polytope": "red", "facet": "-x"}, "b": {"polytope": "blue", "facet": "-x"}, "mirror": True},
        {"a": {"polytope": "red", "facet": "-y"}, "b": {"polytope": "gray", "facet": "-y"}, "mirror": True},
        {"a": {"polytope": "blue", "facet": "-y"}, "b": {"polytope": "gray", "facet": "-x"}},
    ]
    write("house3_2d.json", {
        "format": "foldspace-level/1", "name": "three-room house (2-manifold in R^3, cube faces, Fig. 8)",
        "manifold_dim": 2, "embedding_dim": 3, "materials": mats, "polytopes": polys, "doors": doors,
        "camera": {"polytope": "red", "position": [3.3, 3.3], "look_at": [0.0, 0.0], "fov": 120},
        "render": {"max_crossings": 12, "max_distance": 60, "background": [0.02, 0.02, 0.05], "ambient": [0.1, 0.1, 0.1]}})

def ring8_4d():
    L, Wd, H = 4.0, 3.0, 3.0
    mats = {"wall": mat((0.7, 0.7, 0.72)),
            "floor": mat((0.55, 0.5, 0.45), checker=((0.3, 0.27, 0.24), 0.5)),
            "ceiling": mat((0.85, 0.85, 0.8), specular=(0, 0, 0))}
    polys, doors = [], []
    v = [0.0, 0.0]   # octagon vertex in the (x, w) plane
    for k in range(8):
        th = math.radians(45.0 * k)
        hue = k / 8.0
        col = [0.5 + 0.45 * math.cos(2 * math.pi * (hue + s / 3.0)) for s in range(3)]
        mats["ball%d" % k] = mat(col, specular=(0.5, 0.5, 0.5), shininess=40)
        t0 = [math.cos(th), 0.0, 0.0, math.sin(th)]
        polys.append({
            "name": "room%d" % k, "box": [L, Wd, H], "material": "wall", "facet_materials": {"4": "floor", "5": "ceiling"},
            "pose": {"origin": r([v[0], 0.0, 0.0, v[1]]), "tangents": [r(t0), [0, 1, 0, 0], [0, 0, 1, 0]]},
            "objects": [{"type": "sphere", "center": [2.0, 0.7 + 1.6 * (k % 2), 0.45], "radius": 0.45, "material": "ball%d" % k}],
            "lights": [{"position": [2.0, 1.5, 2.7], "color": [1, 0.97, 0.9], "intensity": 0.9, "falloff": 0.08}]})
        v = [v[0] + L * math.cos(th), v[1] + L * math.sin(th)]
        nxt = (k + 1) % 8
        doors.append({"a": {"polytope": "room%d" % k, "facet": "+x",
                            "patch": [[L, 0.75, 0], [L, 2.25, 0], [L, 2.25, 2.2], [L, 0.75, 2.2]]},
                      "b": {"polytope": "room%d" % nxt, "facet": "-x",
                            "patch": [[0, 0.75, 0], [0, 2.25, 0], [0, 2.25, 2.2], [0, 0.75, 2.2]]}})
    write("ring8_4d.json", {
        "format": "foldspace-level/1", "name": "ring of eight rooms meeting at 135 degrees (R^4)",
        "manifold_dim": 3, "embedding_dim": 4, "materials": mats, "polytopes": polys, "doors": doors,
        "camera": {"polytope": "room0", "position": [0.6, 1.5, 1.4], "look_at": [4.0, 1.5, 1.1], "fov": 70},
        "render": {"max_crossings": 12, "max_distance": 60, "background": [0.02, 0.02, 0.05], "ambient": [0.1, 0.1, 0.1]}})

def pillared():
    L, H = 4.0, 3.0
    mats = {"wall": mat((0.72, 0.68, 0.6)),
            "floor": mat((0.55, 0.5, 0.45), checker=((0.32, 0.29, 0.25), 0.5)),
            "ceiling": mat((0.85, 0.85, 0.8), specular=(0, 0, 0)),
            "pillar": mat((0.8, 0.78, 0.74), specular=(0.3, 0.3, 0.3), shininess=32),
            "bunny": mat((0.85, 0.85, 0.9), specular=(0.3, 0.3, 0.3), shininess=32),
            "teapot": mat((0.8, 0.35, 0.15), specular=(0.6, 0.6, 0.6), shininess=64)}
    polys, doors = [], []
    for k in range(8):
        objs = [{"type": "box", "min": [0, 0, 0], "max": [0.6, 0.6, H], "material": "pillar", "name": "pillar"}]
        if k == 1:
            objs.append({"type": "mesh", "file": "../meshes/bunny.glb", "scale": 1.4, "rotate_z": 200,
                         "translate": [2.3, 2.2, 0.0], "material": "bunny", "name": "bunny"})
        if k == 7:
            objs.append({"type": "mesh", "file": "../meshes/teapot.glb", "scale": 1.3, "rotate_z": 30,
                         "translate": [2.3, 2.3, 0.0], "material": "teapot", "name": "teapot"})
        polys.append({"name": "q%d" % k, "box": [L, L, H], "material": "wall",
                      "facet_materials": {"4": "floor", "5": "ceiling"}, "objects": objs,
                      "lights": [{"position": [2.6, 2.6, 2.7], "color": [1, 0.96, 0.9], "intensity": 0.8, "falloff": 0.08}]})
        # q_k's -x wall is q_{k+1}'s -y wall: a quarter turn about the pillar's axis
        doors.append({"a": {"polytope": "q%d" % k, "facet": "-x"}, "b": {"polytope": "q%d" % ((k + 1) % 8), "facet": "-y"}})
    write("pillared.json", {
        "format": "foldspace-level/1", "name": "pillared rooms: eight quarters around one pillar (Fig. 18)",
        "manifold_dim": 3, "materials": mats, "polytopes": polys, "doors": doors,
        "camera": {"polytope": "q0", "position": [3.6, 3.6, 1.6], "look_at": [0.3, 0.3, 1.0], "fov": 95},
        "render": {"max_crossings": 12, "max_distance": 60, "background": [0.02, 0.02, 0.05], "ambient": [0.1, 0.1, 0.1]}})

if __name__ == "__main__":
    house3_4d()
    house3_2d()
    ring8_4d()
    pillared()
