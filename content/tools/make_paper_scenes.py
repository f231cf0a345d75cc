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
seasons: Fig. 17, see seasons() below.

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


def write(name, obj, out=OUT):
    path = os.path.join(out, name)
    with open(path, "w") as f:
        json.dump(obj, f, indent=1)
        f.write("\n")
    print("wrote", path)


def write_level(name, title, mats, polys, doors, camera, render, out=OUT):
    write(name, {"format": "foldspace-level/1", "name": title, "manifold_dim": 3, "materials": mats,
                 "polytopes": polys, "doors": doors, "camera": camera, "render": render}, out)


def stop(room, x, y):
    """A guide's stop: the body centre at walking height in room."""
    return {"room": room, "pos": [x, y, 0.31]}


def write_guides(name, comment, guide):
    write(name, {"format": "foldspace-game/1", "comment": comment, "guides": [guide]})


def pillared_fig18(meshes="../meshes", dragon="dragon_vrip.glb", out=OUT, name="pillared_fig18.json", guides=True):
    """The level with the full-resolution dragon (content/meshes/dragon_vrip.glb, fetched by
    content/tools/fetch_dragon.sh). With dragon="dragon_res4.glb" it writes the same level with the
    11K-triangle decimation for the concatenation render test (tests/concat/data): that test renders
    with the brute-force CPU reference, for which 871K triangles take far too long."""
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
            objs.append({"type": "mesh", "name": "bunny", "file": meshes + "/bunny.glb", "scale": 1.5,
                         "rotate_z": 250, "translate": [6.2, 1.9, 0.0], "material": "bunny"})
        elif k == 1:
            objs.append({"type": "mesh", "name": "dragon", "file": meshes + "/" + dragon, "scale": 2.2,
                         "rotate_z": 110, "translate": [6.2, 1.9, 0.0], "material": "dragon"})
        elif k == 2:
            objs.append({"type": "mesh", "name": "teapot", "file": meshes + "/teapot.glb", "scale": 1.4,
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
    write_level(name, "pillared rooms: bunny, dragon and two more rooms round one pillar (Fig. 18)"
                + ("" if dragon == "dragon_vrip.glb" else " [test copy: dragon %s]" % dragon),
                mats, polys, doors,
                {"polytope": "bunny_room", "position": [4.0, 4.7, 1.5], "look_at": [4.0, 0.0, 0.9], "fov": 75},
                {"max_crossings": 8, "max_distance": 60, "background": [0.02, 0.02, 0.05], "ambient": [0.12, 0.12, 0.12]},
                out)
    if not guides:
        return
    # the guide walks round the pillar through the four rooms (twice round: 720 degrees), then back
    write_guides("pillared_fig18.game.json",
                 "a guide walking round the pillar through the four rooms and back (docs/playing.md)",
                 {"name": "guide", "start": stop("bunny_room", 2.0, 1.2),
                  "via": [stop("dragon_room", 2.0, 1.2), stop("third_room", 2.0, 1.2)],
                  "goal": stop("fourth_room", 2.0, 1.2), "speed": 0.8})


def seasons():
    """Fig. 17: a dark room (8 x 8 x 3) with four French windows, two in its +x wall and two in its +y
    wall, each a door onto its own outdoor polytope (a 40 x 40 x 20 box whose -x facet is the house
    front holding the window, whose floor is the ground and whose other four sides are open onto its
    own HDR sky). Each outdoor space has its own ground, trees or snowmen, and a sun (a point light
    high in it), so each window shows a different season. Walking through a window takes you outside."""
    R, H = 8.0, 3.0
    O, OH = 40.0, 20.0
    wz = 2.6                                  # window height (from the floor: you can walk out)
    mats = {"room": mat((0.16, 0.15, 0.14), specular=(0.05, 0.05, 0.05)),
            "room_floor": mat((0.2, 0.17, 0.14), checker=((0.12, 0.1, 0.08), 0.5)),
            "facade": mat((0.62, 0.56, 0.5)),
            "trunk": mat((0.35, 0.24, 0.15), specular=(0.05, 0.05, 0.05)),
            "spring_ground": mat((0.35, 0.62, 0.25), specular=(0, 0, 0)),
            "spring_leaf": mat((0.45, 0.75, 0.3), specular=(0.1, 0.1, 0.1)),
            "blossom": mat((0.95, 0.65, 0.75), specular=(0.2, 0.2, 0.2)),
            "summer_ground": mat((0.55, 0.6, 0.25), specular=(0, 0, 0), checker=((0.5, 0.55, 0.22), 2.0)),
            "summer_leaf": mat((0.15, 0.45, 0.12), specular=(0.1, 0.1, 0.1)),
            "water": mat((0.2, 0.35, 0.6), specular=(0.8, 0.8, 0.8), shininess=96, reflectivity=0.5),
            "autumn_ground": mat((0.5, 0.35, 0.18), specular=(0, 0, 0)),
            "autumn_leaf": mat((0.85, 0.4, 0.1), specular=(0.1, 0.1, 0.1)),
            "autumn_red": mat((0.7, 0.15, 0.08), specular=(0.1, 0.1, 0.1)),
            "snow": mat((0.92, 0.94, 0.98), specular=(0.2, 0.2, 0.2), shininess=8),
            "coal": mat((0.05, 0.05, 0.05)),
            "carrot": mat((0.9, 0.45, 0.1))}

    def tree(x, y, h, r, leaf):
        return [{"type": "box", "name": "trunk", "min": [x - 0.25, y - 0.25, 0], "max": [x + 0.25, y + 0.25, h], "material": "trunk"},
                {"type": "sphere", "name": "crown", "center": [x, y, h + r * 0.6], "radius": r, "material": leaf}]

    def snowman(x, y, s):
        return [{"type": "sphere", "name": "snow_base", "center": [x, y, 0.6 * s], "radius": 0.6 * s, "material": "snow"},
                {"type": "sphere", "name": "snow_body", "center": [x, y, 1.45 * s], "radius": 0.42 * s, "material": "snow"},
                {"type": "sphere", "name": "snow_head", "center": [x, y, 2.05 * s], "radius": 0.28 * s, "material": "snow"},
                {"type": "sphere", "name": "coal_eye", "center": [x - 0.26 * s, y - 0.08 * s, 2.12 * s], "radius": 0.04 * s, "material": "coal"},
                {"type": "box", "name": "carrot", "min": [x - 0.45 * s, y - 0.03 * s, 2.02 * s], "max": [x - 0.26 * s, y + 0.03 * s, 2.08 * s], "material": "carrot"}]

    seasons_def = [
        ("spring", "forest.exr", 0, 1.0, "spring_ground",
         tree(10, 17, 2.5, 1.6, "spring_leaf") + tree(14, 24, 2.0, 1.3, "blossom") + tree(22, 15, 3.0, 2.0, "spring_leaf")
         + tree(26, 27, 2.2, 1.4, "blossom"),
         ([25, 30, 18], [1.0, 0.97, 0.9], 1.1)),
        ("summer", "courtyard.exr", 90, 1.0, "summer_ground",
         tree(12, 25, 3.0, 2.2, "summer_leaf") + tree(24, 12, 3.5, 2.6, "summer_leaf")
         + [{"type": "box", "name": "pool", "min": [9, 14, 0], "max": [17, 19, 0.15], "material": "water"}],
         ([20, 20, 19], [1.0, 0.95, 0.85], 1.4)),
        ("autumn", "sunset.exr", 200, 1.0, "autumn_ground",
         tree(9, 15, 2.5, 1.7, "autumn_leaf") + tree(15, 25, 2.8, 1.9, "autumn_red") + tree(24, 18, 3.2, 2.1, "autumn_leaf"),
         ([36, 8, 6], [1.0, 0.6, 0.3], 1.2)),
        ("winter", "night.exr", 0, 2.0, "snow",
         snowman(9, 18, 1.0) + snowman(13, 23, 0.8) + tree(20, 16, 3.0, 0.3, "trunk") + tree(24, 26, 2.6, 0.3, "trunk"),
         ([30, 12, 18], [0.6, 0.7, 1.0], 0.7)),
    ]
    # windows: (room facet, room patch) -> outdoor -x facet, y in [18.8, 21.2], z in [0, wz]
    wins = [("+x", [[R, 1.0, 0], [R, 3.4, 0], [R, 3.4, wz], [R, 1.0, wz]]),
            ("+x", [[R, 4.6, 0], [R, 7.0, 0], [R, 7.0, wz], [R, 4.6, wz]]),
            ("+y", [[7.0, R, 0], [4.6, R, 0], [4.6, R, wz], [7.0, R, wz]]),
            ("+y", [[3.4, R, 0], [1.0, R, 0], [1.0, R, wz], [3.4, R, wz]])]
    out_patch = [[0, 18.8, 0], [0, 21.2, 0], [0, 21.2, wz], [0, 18.8, wz]]
    polys = [{"name": "room", "box": [R, R, H], "material": "room", "facet_materials": {"-z": "room_floor"}}]
    doors = []
    for (name, sky, rot, inten, ground, objs, sun), (facet, patch) in zip(seasons_def, wins):
        polys.append({"name": name, "box": [O, O, OH], "material": ground, "facet_materials": {"-x": "facade"},
                      "sky": {"file": "../skies/" + sky, "rotation": rot, "intensity": inten,
                              "open": ["+x", "-y", "+y", "+z"]},
                      "objects": objs,
                      "lights": [{"position": sun[0], "color": sun[1], "intensity": sun[2], "falloff": 0}]})
        doors.append({"a": {"polytope": "room", "facet": facet, "patch": patch},
                      "b": {"polytope": name, "facet": "-x", "patch": out_patch}})
    write_level("seasons.json", "four seasons: a dark room with four windows onto four outdoor spaces (Fig. 17)",
                mats, polys, doors,
                {"polytope": "room", "position": [0.7, 0.7, 1.4], "look_at": [8.0, 8.0, 1.5], "fov": 80},
                {"max_crossings": 6, "max_distance": 200, "background": [0.0, 0.0, 0.0], "ambient": [0.06, 0.06, 0.06]})
    write_guides("seasons.game.json", "a guide walking from the dark room out into spring and back (docs/playing.md)",
                 {"name": "guide", "start": stop("room", 4.0, 4.0), "goal": stop("spring", 6.0, 20.0), "speed": 0.8})


def pillared_fig18_res4():
    """tests/concat/data/pillared_fig18_res4.json (see pillared_fig18)."""
    pillared_fig18(meshes="../../../content/meshes", dragon="dragon_res4.glb",
                   out=os.path.join(os.path.dirname(__file__), "..", "..", "tests", "concat", "data"),
                   name="pillared_fig18_res4.json", guides=False)


if __name__ == "__main__":
    which = sys.argv[1:] or ["pillared_fig18", "pillared_fig18_res4", "seasons"]
    for w in which:
        globals()[w]()
