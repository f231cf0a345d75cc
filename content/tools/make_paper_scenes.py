#!/usr/bin/env python3
"""Writes the paper's two scenes that need more than boxes glued by whole faces (issue 10):

pillared_fig18: Fig. 18 (a)-(e). Four rooms in a circular list around one pillar. Each room is a box
    8 x 5 x 3 whose -y wall has the pillar (0.8 x 0.4) in its middle; the wall left of the pillar
    (x < 3.6) is a door to the next room's wall right of its pillar (x > 4.4), glued by the half turn
    about the pillar's axis (x, y) -> (8 - x, -y). Each room spans 180 degrees around the pillar, so
    the four make a 720 degree cone: walking once round the pillar passes two rooms, twice round
    passes all four and returns. The bunny is in the first room, the Stanford dragon in the second,
    a teapot in the third, coloured balls in the fourth; from the bunny's room the pillar seems to
    stand in one flat floor with the bunny on one side and the dragon on the other (Fig. 18a), and a
    step to the right (into the dragon's room) shows the dragon with the teapot's room behind, not
    the bunny (Fig. 18b). Intrinsic only (no poses); `foldspace concat` embeds it.
seasons: Fig. 17 (written by seasons() below once skies exist in the level format).

Run from the repository root: python3 content/tools/make_paper_scenes.py
"""
import json, math, os, sys

OUT = os.path.join(os.path.dirname(__file__), "..", "levels")


def mat(diffuse, specular=(0.15, 0.15, 0.15), shininess=24, checker=None, **kw):
    m = {"diffuse": list(diffuse), "specular": list(specular), "shininess": shininess}
    if checker:
        m["checker"] = {"color": list(checker[0]), "scale": checker[1]}
    m.update(kw)
    return m


def write(name, obj):
    path = os.path.join(OUT, name)
    with open(path, "w") as f:
        json.dump(obj, f, indent=1)
        f.write("\n")
    print("wrote", path)


def pillared_fig18(dragon="../meshes/dragon_res4.glb"):
    W, D, H = 8.0, 5.0, 3.0           # room box
    px0, px1, py = 3.6, 4.4, 0.4      # pillar footprint on the -y wall
    names = ["bunny_room", "dragon_room", "third_room", "fourth_room"]
    mats = {"wall": mat((0.72, 0.68, 0.6)),
            "wall2": mat((0.6, 0.66, 0.72)),
            "floor": mat((0.55, 0.5, 0.45), checker=((0.32, 0.29, 0.25), 0.5)),
            "ceiling": mat((0.85, 0.85, 0.8), specular=(0, 0, 0)),
            "pillar": mat((0.8, 0.78, 0.74), specular=(0.3, 0.3, 0.3), shininess=32),
            "bunny": mat((0.85, 0.85, 0.9), specular=(0.3, 0.3, 0.3), shininess=32),
            "dragon": mat((0.25, 0.6, 0.3), specular=(0.5, 0.5, 0.4), shininess=48),
            "teapot": mat((0.8, 0.35, 0.15), specular=(0.6, 0.6, 0.6), shininess=64),
            "ball0": mat((0.85, 0.2, 0.2), specular=(0.5, 0.5, 0.5), shininess=64),
            "ball1": mat((0.2, 0.3, 0.85), specular=(0.5, 0.5, 0.5), shininess=64)}
    polys, doors = [], []
    for k, nm in enumerate(names):
        objs = [{"type": "box", "name": "pillar", "min": [px0, 0, 0], "max": [px1, py, H], "material": "pillar"}]
        if k == 0:
            objs.append({"type": "mesh", "name": "bunny", "file": "../meshes/bunny.glb", "scale": 1.5,
                         "rotate_z": 250, "translate": [6.2, 1.9, 0.0], "material": "bunny"})
        elif k == 1:
            objs.append({"type": "mesh", "name": "dragon", "file": dragon, "scale": 2.2,
                         "rotate_z": 110, "translate": [6.2, 1.9, 0.0], "material": "dragon"})
        elif k == 2:
            objs.append({"type": "mesh", "name": "teapot", "file": "../meshes/teapot.glb", "scale": 1.4,
                         "rotate_z": 30, "translate": [6.0, 2.0, 0.0], "material": "teapot"})
        else:
            objs += [{"type": "sphere", "name": "ball0", "center": [5.6, 1.7, 0.5], "radius": 0.5, "material": "ball0"},
                     {"type": "sphere", "name": "ball1", "center": [6.8, 2.6, 0.4], "radius": 0.4, "material": "ball1"}]
        polys.append({"name": nm, "box": [W, D, H], "material": "wall" if k % 2 == 0 else "wall2",
                      "facet_materials": {"-z": "floor", "+z": "ceiling"}, "objects": objs,
                      "lights": [{"position": [4.0, 3.0, 2.7], "color": [1, 0.96, 0.9], "intensity": 0.9, "falloff": 0.06}]})
        # room k's wall left of the pillar is room k+1's wall right of it (the half turn about the pillar)
        doors.append({"a": {"polytope": nm, "facet": "-y",
                            "patch": [[0, 0, 0], [px0, 0, 0], [px0, 0, H], [0, 0, H]]},
                      "b": {"polytope": names[(k + 1) % 4], "facet": "-y",
                            "patch": [[W, 0, 0], [px1, 0, 0], [px1, 0, H], [W, 0, H]]}})
    write("pillared_fig18.json", {
        "format": "foldspace-level/1",
        "name": "pillared rooms: bunny, dragon and two more rooms round one pillar (Fig. 18)",
        "manifold_dim": 3, "materials": mats, "polytopes": polys, "doors": doors,
        "camera": {"polytope": "bunny_room", "position": [4.0, 4.7, 1.5], "look_at": [4.0, 0.0, 0.9], "fov": 75},
        "render": {"max_crossings": 8, "max_distance": 60, "background": [0.02, 0.02, 0.05], "ambient": [0.12, 0.12, 0.12]}})
    # the guide walks twice round the pillar, through all four rooms, and back
    stop = lambda room, x, y: {"room": room, "pos": [x, y, 0.31]}
    write("pillared_fig18.game.json", {
        "format": "foldspace-game/1",
        "comment": "a guide walking round the pillar through the four rooms and back (docs/playing.md)",
        "guides": [{"name": "guide", "start": stop("bunny_room", 2.0, 1.2),
                    "via": [stop("dragon_room", 2.0, 1.2), stop("third_room", 2.0, 1.2), stop("fourth_room", 2.0, 1.2)],
                    "goal": stop("bunny_room", 5.5, 0.9), "speed": 0.8}]})


if __name__ == "__main__":
    which = sys.argv[1:] or ["pillared_fig18"]
    for w in which:
        globals()[w]()
