#!/usr/bin/env python3
"""Curved spaces and their polytope approximations (issue 12), with exact poses from the construction.

S^3 of radius R in R^4 and the boundaries of the four regular 4-polytopes inscribed in it: the
tesseract (8 cubes), the 24-cell (24 octahedra), the 120-cell (120 dodecahedra) and the 600-cell
(600 tetrahedra). Each cell is a room (a general convex polytope in local 3-D coordinates of its
hyperplane), every facet is a door to the cell across it (the whole facet, the vertex map from the
shared vertices), so the glued rooms are exactly the polytope's boundary and the poses agree with
the gluing. The cells come from the vertices: the 600-cell's are the 4-cliques of its edge graph, the
120-cell's vertices are the 600-cell's cell centres and its cells are the 600-cell's vertices; a
cell is the set of vertices of largest dot product with its direction.

The cylinder S^1(R) x [0, Y] x [0, Z] in R^4 (paper Fig. 19 one dimension up) and its k-polytope
approximations: k boxes on the chords of the inscribed k-gon, glued in a ring.

For every approximation the objects of the smooth scene are carried over by the central projection
from the origin onto the room's hyperplane (radial in the x0 x1 plane for the cylinder), and the
camera likewise (its view by the differential), so the smooth tracer and the polytope tracers render
corresponding views. Writes content/curved/{s3_*,cyl_k*}.json, the smooth scenes
content/smooth/{s3,cylinder,clifford,s2}.json and the demo content/curved/s3_120cell_fly.json.
Run from the repository root: python3 content/tools/make_curved_levels.py
"""
import itertools, json, math, os, sys

ROOT = os.path.join(os.path.dirname(__file__), "..")
PHI = (1 + 5 ** 0.5) / 2

def dot(a, b): return sum(x * y for x, y in zip(a, b))
def add(a, b): return [x + y for x, y in zip(a, b)]
def sub(a, b): return [x - y for x, y in zip(a, b)]
def scale(a, s): return [x * s for x in a]
def norm(a): return math.sqrt(dot(a, a))
def unit(a): return scale(a, 1 / norm(a))
def cross3(a, b): return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
def r(v): return [round(x, 12) + 0.0 for x in v]

def write(path, obj):
    path = os.path.join(ROOT, path)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        json.dump(obj, f, indent=None, separators=(",", ":"))
        f.write("\n")
    print("wrote", os.path.relpath(path, ROOT))

def gram_schmidt(vs):
    out = []
    for v in vs:
        w = list(v)
        for _ in range(2):
            for u in out:
                w = sub(w, scale(u, dot(w, u)))
        if norm(w) > 1e-9:
            out.append(unit(w))
    return out

def det4(m):
    def det(m):
        if len(m) == 1: return m[0][0]
        return sum((-1) ** j * m[0][j] * det([row[:j] + row[j + 1:] for row in m[1:]]) for j in range(len(m)))
    return det(m)

# ---------------------------------------------------------------- regular 4-polytopes

def even_perms(n):
    out = []
    for p in itertools.permutations(range(n)):
        inv = sum(1 for i in range(n) for j in range(i + 1, n) if p[i] > p[j])
        if inv % 2 == 0: out.append(p)
    return out

def uniq(points):
    out = []
    for p in points:
        if not any(norm(sub(p, q)) < 1e-9 for q in out): out.append(p)
    return out

def v600():
    pts = []
    for i in range(4):
        for s in (1, -1):
            v = [0.0] * 4; v[i] = s; pts.append(v)
    for signs in itertools.product((0.5, -0.5), repeat=4): pts.append(list(signs))
    base = [PHI / 2, 0.5, 1 / (2 * PHI), 0.0]
    for p in even_perms(4):
        for signs in itertools.product((1, -1), repeat=3):
            v = [0.0] * 4
            vals = [base[0] * signs[0], base[1] * signs[1], base[2] * signs[2], 0.0]
            for k in range(4): v[p[k]] = vals[k]
            pts.append(v)
    return uniq(pts)

def cliques600(V):
    e = 1 / PHI
    nb = [set(j for j in range(len(V)) if j != i and abs(norm(sub(V[i], V[j])) - e) < 1e-6) for i in range(len(V))]
    cells = set()
    for a in range(len(V)):
        for b in nb[a]:
            if b < a: continue
            for c in nb[a] & nb[b]:
                if c < b: continue
                for d in nb[a] & nb[b] & nb[c]:
                    if d < c: continue
                    cells.add((a, b, c, d))
    return sorted(cells)

def polytope(name):
    """(vertices on the unit sphere, cell directions): cell c = vertices of max dot with dir c."""
    if name == "tesseract":
        V = [scale(list(s), 0.5) for s in itertools.product((1, -1), repeat=4)]
        U = []
        for i in range(4):
            for s in (1, -1):
                u = [0.0] * 4; u[i] = s; U.append(u)
        return V, U
    if name == "24cell":
        V = []
        for i, j in itertools.combinations(range(4), 2):
            for si, sj in itertools.product((1, -1), repeat=2):
                v = [0.0] * 4; v[i] = si; v[j] = sj; V.append(scale(v, 2 ** -0.5))
        U = []
        for i in range(4):
            for s in (1, -1):
                u = [0.0] * 4; u[i] = s; U.append(u)
        for s in itertools.product((0.5, -0.5), repeat=4): U.append(list(s))
        return V, U
    V6 = v600()
    cells = cliques600(V6)
    centres = [unit([sum(V6[i][k] for i in c) for k in range(4)]) for c in cells]
    if name == "600cell":
        return V6, centres
    if name == "120cell":
        return centres, V6
    raise ValueError(name)

def cells_of(V, U):
    cells = []
    for u in U:
        best = max(dot(v, u) for v in V)
        cells.append([i for i, v in enumerate(V) if dot(v, u) > best - 1e-7])
    return cells

def room_frame(pts4, u):
    """Origin and tangents of the cell's hyperplane with det [tangents; u] = +1 (normal = outward u)."""
    c = scale([sum(p[k] for p in pts4) for k in range(4)], 1 / len(pts4))
    cand = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]
    T = gram_schmidt([u] + cand)[1:4]
    if det4([T[0], T[1], T[2], unit(u)]) < 0: T[0] = scale(T[0], -1)
    # local origin at the cell's minimum corner so that local coordinates are small and positive-ish
    loc = [[dot(sub(p, c), t) for t in T] for p in pts4]
    lo = [min(q[k] for q in loc) for k in range(3)]
    origin = add(c, [sum(lo[k] * T[k][i] for k in range(3)) for i in range(4)])
    return origin, T

def to_local(p4, origin, T): return [dot(sub(p4, origin), t) for t in T]
def to_world(x, origin, T): return [origin[i] + sum(x[k] * T[k][i] for k in range(3)) for i in range(4)]

def order_polygon(ids, loc, outward):
    c = scale([sum(loc[i][k] for i in ids) for k in range(3)], 1 / len(ids))
    a = unit(sub(loc[ids[0]], c))
    b = cross3(outward, a)
    return sorted(ids, key=lambda i: math.atan2(dot(sub(loc[i], c), b), dot(sub(loc[i], c), a)))

def s3_level(name, R, objects4, camera4, title):
    V, U = polytope(name)
    V = [scale(v, R) for v in V]
    cells = cells_of(V, U)
    rooms, frames = [], []
    for ci, cv in enumerate(cells):
        u = unit(U[ci])
        origin, T = room_frame([V[i] for i in cv], u)
        frames.append((origin, T, u, dot(V[cv[0]], u)))
    # facets: shared vertex sets of adjacent cells
    vid_cells = {}
    for ci, cv in enumerate(cells):
        for v in cv: vid_cells.setdefault(v, []).append(ci)
    facets = [[] for _ in cells]    # per cell: (neighbour, global vertex ids ordered)
    for ci, cv in enumerate(cells):
        origin, T, u, h = frames[ci]
        loc = {v: to_local(V[v], origin, T) for v in cv}
        cen = scale([sum(loc[v][k] for v in cv) for k in range(3)], 1 / len(cv))
        neigh = set(cj for v in cv for cj in vid_cells[v] if cj != ci)
        for cj in sorted(neigh):
            shared = sorted(set(cv) & set(cells[cj]))
            if len(shared) < 3: continue
            fc = scale([sum(loc[v][k] for v in shared) for k in range(3)], 1 / len(shared))
            outward = unit(sub(fc, cen))
            facets[ci].append((cj, order_polygon(shared, loc, outward)))
    mats = {"cell": {"diffuse": [0.6, 0.6, 0.6]}}
    for oi, ob in enumerate(objects4):
        mats["o%d" % oi] = {"diffuse": ob["color"], "specular": [0, 0, 0], "shininess": 1}
    room_objs = [[] for _ in cells]
    for oi, ob in enumerate(objects4):
        c4 = ob["centre"]
        ci = max(range(len(cells)), key=lambda c: dot(c4, unit(U[c])))
        origin, T, u, h = frames[ci]
        verts = []
        for p in ob["verts"]:
            q = scale(p, h / dot(p, u))   # central projection onto the cell's hyperplane
            verts.append(r(to_local(q, origin, T)))
        room_objs[ci].append({"type": "mesh", "name": "o%d" % oi, "material": "o%d" % oi,
                              "vertices": verts, "triangles": ob["tris"]})
    for ci, cv in enumerate(cells):
        origin, T, u, h = frames[ci]
        room = {"name": "c%d" % ci, "material": "cell",
                "vertices": [r(to_local(V[v], origin, T)) for v in cv],
                "facets": [[cv.index(v) for v in f[1]] for f in facets[ci]],
                "pose": {"origin": r(origin), "tangents": [r(t) for t in T]}}
        if room_objs[ci]: room["objects"] = room_objs[ci]
        rooms.append(room)
    doors = []
    for ci in range(len(cells)):
        for fi, (cj, fv) in enumerate(facets[ci]):
            if cj < ci: continue
            fj = [k for k, (ck, _) in enumerate(facets[cj]) if ck == ci][0]
            gv = facets[cj][fj][1]
            doors.append({"a": {"polytope": "c%d" % ci, "facet": fi}, "b": {"polytope": "c%d" % cj, "facet": fj},
                          "map": [gv.index(v) for v in fv]})
    # camera: the cell containing its point, central projection; view and up by the differential
    p, view, up = camera4
    ci = max(range(len(cells)), key=lambda c: dot(p, unit(U[c])))
    origin, T, u, h = frames[ci]
    proj = lambda x: scale(x, h / dot(x, u))
    eps = 1e-6
    q = proj(p)
    dv = unit(sub(proj(add(p, scale(view, eps))), q))
    du = unit(sub(proj(add(p, scale(up, eps))), q))
    cam = {"polytope": "c%d" % ci, "position": r(to_local(q, origin, T)),
           "view": r([dot(dv, t) for t in T]), "up": r([dot(du, t) for t in T]), "fov": 70}
    level = {"format": "foldspace-level/1", "name": title, "manifold_dim": 3, "embedding_dim": 4,
             "materials": mats, "polytopes": rooms, "doors": doors, "camera": cam,
             "render": {"max_crossings": 4096, "max_distance": round(2 * math.pi * R * 1.02, 6),
                        "background": [0.02, 0.02, 0.05], "ambient": [1, 1, 1]}}
    return level, (ci, frames[ci])

# ---------------------------------------------------------------- objects on S^3

def sphere_point(R, a, b, c):
    """Hopf-like coordinates: (cos a cos b, cos a sin b, sin a cos c, sin a sin c) R."""
    return [R * math.cos(a) * math.cos(b), R * math.cos(a) * math.sin(b), R * math.sin(a) * math.cos(c), R * math.sin(a) * math.sin(c)]

def tangent_basis(p):
    return gram_schmidt([unit(p), [1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])[1:4]

def tetra_on_s3(R, centre, size, color):
    T = tangent_basis(centre)
    offs = [(1, 1, 1), (1, -1, -1), (-1, 1, -1), (-1, -1, 1)]
    verts = []
    for o in offs:
        q = add(centre, scale(add(add(scale(T[0], o[0]), scale(T[1], o[1])), scale(T[2], o[2])), size / math.sqrt(3)))
        verts.append(scale(unit(q), R))
    tris = [[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]]
    return {"centre": centre, "verts": verts, "tris": tris, "color": color}

def smooth_scene(kind, radius, prims, mats, camera, render, title, lights=None):
    man = {"type": kind}
    if kind == "clifford": man["radii"] = radius
    else: man["radius"] = radius
    sc = {"format": "foldspace-smooth/1", "name": title, "manifold": man, "materials": mats,
          "primitives": prims, "camera": camera, "render": render}
    if lights: sc["lights"] = lights
    return sc

COLORS = [[0.9, 0.2, 0.2], [0.2, 0.8, 0.3], [0.25, 0.35, 0.95], [0.95, 0.85, 0.2], [0.8, 0.3, 0.9], [0.2, 0.85, 0.85],
          [0.95, 0.55, 0.15], [0.6, 0.6, 0.6]]

def s3_all():
    R = 4.0
    # objects spread over S^3: pseudo-random spots whose tetrahedron lies well inside one cell of every
    # approximation (each vertex's central projection lands in the same cell, with a margin)
    dirs = {name: [unit(u) for u in polytope(name)[1]] for name in ("tesseract", "24cell", "120cell", "600cell")}
    def inside_all(points, margin):
        for name, U in dirs.items():
            owner = None
            for q in points:
                qu = unit(q)
                b1, b2, bi = -2.0, -2.0, -1
                for ci, u in enumerate(U):
                    d = qu[0] * u[0] + qu[1] * u[1] + qu[2] * u[2] + qu[3] * u[3]
                    if d > b1: b1, b2, bi = d, b1, ci
                    elif d > b2: b2 = d
                if b1 - b2 < margin: return False
                if owner is None: owner = bi
                elif owner != bi: return False
        return True
    objs = []
    seed = 12345
    def rnd():
        nonlocal seed
        seed = (seed * 1103515245 + 12345) % (1 << 31)
        return seed / float(1 << 31)
    cam_p = None
    while cam_p is None:
        c = sphere_point(R, math.asin(math.sqrt(rnd())), 2 * math.pi * rnd(), 2 * math.pi * rnd())
        if inside_all([c], 0.006): cam_p = c
    Tb = tangent_basis(cam_p)
    tries = 0
    while len(objs) < 10 and tries < 4000:
        tries += 1
        # half of them near the camera's view, the rest anywhere
        if len(objs) < 5:
            ang = 0.35 + 0.9 * rnd()
            d = unit(add(add(scale(Tb[0], 1.0), scale(Tb[1], 0.6 * (rnd() - 0.5))), scale(Tb[2], 0.5 * (rnd() - 0.5))))
            c = add(scale(cam_p, math.cos(ang)), scale(d, R * math.sin(ang)))
        else:
            c = sphere_point(R, math.asin(math.sqrt(rnd())), 2 * math.pi * rnd(), 2 * math.pi * rnd())
        ob = tetra_on_s3(R, c, 0.3, COLORS[len(objs) % len(COLORS)])
        if inside_all(ob["verts"], 0.0015) and all(norm(sub(c, o["centre"])) > 1.0 for o in objs) and norm(sub(c, cam_p)) > 0.8:
            objs.append(ob)
    tgt = objs[0]["centre"]
    view = unit(sub(tgt, scale(unit(cam_p), dot(tgt, unit(cam_p)))))
    up = unit(sub(Tb[2], scale(view, dot(Tb[2], view))))
    made = {}
    for name, title in (("tesseract", "S^3 as the tesseract boundary (8 cubes)"), ("24cell", "S^3 as the 24-cell boundary (24 octahedra)"),
                        ("120cell", "S^3 as the 120-cell boundary (120 dodecahedra)"), ("600cell", "S^3 as the 600-cell boundary (600 tetrahedra)")):
        lvl, camf = s3_level(name, R, objs, (cam_p, view, up), title)
        check_objects_inside(lvl)
        write("curved/s3_%s.json" % name, lvl)
        made[name] = (lvl, camf)
    # the smooth scene with the same objects and camera
    mats = {"o%d" % i: {"diffuse": o["color"], "specular": [0, 0, 0], "shininess": 1} for i, o in enumerate(objs)}
    prims = []
    for i, o in enumerate(objs):
        for t in o["tris"]:
            prims.append({"material": "o%d" % i, "vertices": [r(o["verts"][k]) for k in t]})
    # left of the polytope camera (local up x view) carried to R^4, to fix the orientation
    lvl, (ci, (origin, T, u, h)) = made["600cell"]
    cam = lvl["camera"]
    left_loc = cross3(cam["up"], cam["view"])
    left4 = [sum(left_loc[k] * T[k][i] for k in range(3)) for i in range(4)]
    camera = {"position": r(cam_p), "view": r(view), "up": r(up), "left": r(left4), "fov": 70}
    render = {"step": 0.04, "max_distance": round(2 * math.pi * R * 1.02, 6), "ambient": [1, 1, 1], "shadows": False,
              "background": [0.02, 0.02, 0.05]}
    write("smooth/s3.json", smooth_scene("sphere3", R, prims, mats, camera, render, "S^3 of radius 4 with eight tetrahedra"))
    # the lit version for pictures: two lights
    lights = [{"position": r(sphere_point(R, 0.4, 0.9, 1.5)), "intensity": 1.2, "falloff": 0.02},
              {"position": r(sphere_point(R, 1.1, 3.5, 2.2)), "intensity": 0.8, "falloff": 0.02}]
    render_lit = dict(render, ambient=[0.15, 0.15, 0.15], shadows=True)
    write("smooth/s3_lit.json", smooth_scene("sphere3", R, prims, mats, camera, render_lit, "S^3 of radius 4, lit, with shadows", lights))
    # demo: the 120-cell, lit, to fly through
    demo = json.loads(json.dumps(made["120cell"][0]))
    demo["name"] = "S^3 as 120 dodecahedra: fly straight and come back from behind"
    demo["materials"]["cell"] = {"diffuse": [0.55, 0.55, 0.6], "checker": {"color": [0.35, 0.35, 0.42], "scale": 0.5}}
    demo["render"] = {"max_crossings": 48, "max_distance": 30, "background": [0.02, 0.02, 0.05], "ambient": [0.35, 0.35, 0.35]}
    # the start for `play --fly`: the centre of the camera's cell, looking at the centre of the facet
    # nearest the camera's view. Opposite facets of a dodecahedron are parallel, so flying straight
    # ahead runs through facet centres along a ring of 10 cells (a great circle of the 120-cell) and
    # comes back to the start from behind after 10 x 2 x inradius (docs/playing.md, test_nav_fly)
    cam = demo["camera"]
    room = [p for p in demo["polytopes"] if p["name"] == cam["polytope"]][0]
    V = room["vertices"]
    centre = scale([sum(v[k] for v in V) for k in range(3)], 1.0 / len(V))
    fcs = [scale([sum(V[i][k] for i in f) for k in range(3)], 1.0 / len(f)) for f in room["facets"]]
    view = max((unit(sub(q, centre)) for q in fcs), key=lambda u: dot(u, cam["view"]))
    up = unit(sub(cam["up"], scale(view, dot(cam["up"], view))))
    demo["camera"] = {"polytope": cam["polytope"], "position": r(centre), "view": r(view), "up": r(up), "fov": 70}
    write("curved/s3_120cell_fly.json", demo)

def s3_dense(nobj=64):
    """The convergence study's S^3 (docs/smooth.md): nobj small tetrahedra spread uniformly, each inside
    one cell of every approximation, so that the image difference averages over many cell seams
    instead of hanging on where a few objects happen to lie. curved/converge/s3d_*.json and
    smooth/s3_dense.json; camera at the same kind of random point."""
    R = 4.0
    dirs = {name: [unit(u) for u in polytope(name)[1]] for name in ("tesseract", "24cell", "120cell", "600cell")}
    def owner(q, U):
        qu = unit(q)
        ds = sorted(((dot(qu, u), ci) for ci, u in enumerate(U)), reverse=True)
        return ds[0][1], ds[0][0] - ds[1][0]
    def inside_all(points, margin):
        for U in dirs.values():
            own = set()
            for q in points:
                ci, gap = owner(q, U)
                if gap < margin: return False
                own.add(ci)
            if len(own) > 1: return False
        return True
    seed = 2024
    def rnd():
        nonlocal seed
        seed = (seed * 1103515245 + 12345) % (1 << 31)
        return seed / float(1 << 31)
    def uniform():
        return sphere_point(R, math.asin(math.sqrt(rnd())), 2 * math.pi * rnd(), 2 * math.pi * rnd())
    cam_p = None
    while cam_p is None:
        c = uniform()
        if inside_all([c], 0.006): cam_p = c
    objs, tries = [], 0
    while len(objs) < nobj and tries < 20000:
        tries += 1
        c = uniform()
        ob = tetra_on_s3(R, c, 0.3, COLORS[len(objs) % len(COLORS)])
        if inside_all(ob["verts"], 0.0015) and all(norm(sub(c, o["centre"])) > 0.7 for o in objs) and norm(sub(c, cam_p)) > 0.8:
            objs.append(ob)
    Tb = tangent_basis(cam_p)
    view, up = Tb[0], Tb[2]
    made = {}
    for name in ("tesseract", "24cell", "120cell", "600cell"):
        lvl, camf = s3_level(name, R, objs, (cam_p, view, up), "S^3 with %d tetrahedra as the %s boundary" % (len(objs), name))
        check_objects_inside(lvl)
        write("curved/converge/s3d_%s.json" % name, lvl)
        made[name] = (lvl, camf)
    mats = {"o%d" % i: {"diffuse": o["color"], "specular": [0, 0, 0], "shininess": 1} for i, o in enumerate(objs)}
    prims = [{"material": "o%d" % i, "vertices": [r(o["verts"][k]) for k in t]} for i, o in enumerate(objs) for t in o["tris"]]
    lvl, (ci, (origin, T, u, h)) = made["600cell"]
    cam = lvl["camera"]
    left_loc = cross3(cam["up"], cam["view"])
    left4 = [sum(left_loc[k] * T[k][i] for k in range(3)) for i in range(4)]
    camera = {"position": r(cam_p), "view": r(view), "up": r(up), "left": r(left4), "fov": 70}
    render = {"step": 0.04, "max_distance": round(2 * math.pi * R * 1.02, 6), "ambient": [1, 1, 1], "shadows": False,
              "background": [0.02, 0.02, 0.05]}
    write("smooth/s3_dense.json", smooth_scene("sphere3", R, prims, mats, camera, render, "S^3 of radius 4 with %d tetrahedra" % len(objs)))

def check_objects_inside(lvl):
    for room in lvl["polytopes"]:
        V = room["vertices"]
        c = [sum(v[k] for v in V) / len(V) for k in range(3)]
        for ob in room.get("objects", []):
            for f in room["facets"]:
                a, b, d = V[f[0]], V[f[1]], V[f[2]]
                nrm = cross3(sub(b, a), sub(d, a))
                if dot(nrm, sub(c, a)) > 0: nrm = scale(nrm, -1)
                nrm = unit(nrm)
                for p in ob["vertices"]:
                    if dot(nrm, sub(p, a)) > -1e-3:
                        raise SystemExit("%s: object %s leaves room %s" % (lvl["name"], ob["name"], room["name"]))

# ---------------------------------------------------------------- the cylinder

def cyl_all():
    R, Y, Z = 4.0, 6.0, 3.0
    # posts at fixed (theta, y): inside one room of the k = 80 ring (hence of every coarser one)
    K = 80
    posts = []
    for i, (cell, y, hgt) in enumerate(((3, 2.0, 1.2), (9, 4.2, 2.0), (15, 1.4, 1.6), (24, 3.5, 2.4), (33, 2.6, 1.0),
                                         (47, 4.8, 1.8), (58, 1.9, 2.2), (70, 3.1, 1.4))):
        posts.append({"theta": 2 * math.pi * (cell + 0.5) / K, "y": y, "h": hgt, "hw": 0.1, "color": COLORS[i % len(COLORS)]})
    wallc = {"floor": [0.55, 0.5, 0.45], "ceiling": [0.85, 0.85, 0.8], "south": [0.45, 0.55, 0.75], "north": [0.75, 0.5, 0.45]}
    def post_box(p):
        # a box in (arc, y, z) around its theta: half width hw along the arc and in y, height h
        a0 = p["theta"] * R
        return [(a0 - p["hw"], a0 + p["hw"]), (p["y"] - p["hw"], p["y"] + p["hw"]), (0.0, p["h"])]
    box_tris = [[0, 2, 1], [1, 2, 3], [4, 5, 6], [5, 7, 6], [0, 1, 4], [1, 5, 4], [2, 6, 3], [3, 6, 7], [0, 4, 2], [2, 4, 6], [1, 3, 5], [3, 7, 5]]
    def corners(b): return [(b[0][i & 1], b[1][(i >> 1) & 1], b[2][(i >> 2) & 1]) for i in range(8)]
    def on_cyl(a, y, z): return [R * math.cos(a / R), R * math.sin(a / R), y, z]
    # smooth scene: walls as sector triangles (their radial extrusion is exactly the flat wall), posts
    mats = {k: {"diffuse": v, "specular": [0, 0, 0], "shininess": 1} for k, v in wallc.items()}
    for i, p in enumerate(posts): mats["p%d" % i] = {"diffuse": p["color"], "specular": [0, 0, 0], "shininess": 1}
    prims = []
    S = 64
    for s in range(S):
        a0, a1 = 2 * math.pi * R * s / S, 2 * math.pi * R * (s + 1) / S
        for name, fix in (("floor", ("z", 0.0)), ("ceiling", ("z", Z)), ("south", ("y", 0.0)), ("north", ("y", Y))):
            other = Y if fix[0] == "z" else Z
            def P(a, t):
                return on_cyl(a, t, fix[1]) if fix[0] == "z" else on_cyl(a, fix[1], t)
            prims.append({"material": name, "vertices": [r(P(a0, 0)), r(P(a1, 0)), r(P(a1, other))]})
            prims.append({"material": name, "vertices": [r(P(a0, 0)), r(P(a1, other)), r(P(a0, other))]})
    for i, p in enumerate(posts):
        cs = corners(post_box(p))
        for t in box_tris:
            prims.append({"material": "p%d" % i, "vertices": [r(on_cyl(*cs[k])) for k in t]})
    cam_a, cam_y, cam_z = 0.3, 2.9, 1.5
    cam_p = on_cyl(cam_a, cam_y, cam_z)
    th = cam_a / R
    e_th = [-math.sin(th), math.cos(th), 0, 0]
    view = unit(add(e_th, [0, 0, 0.25, -0.05]))
    up = [0, 0, 0, 1]
    camera = {"position": r(cam_p), "view": r(view), "up": up, "fov": 70}
    render = {"step": 0.04, "max_distance": 40, "ambient": [1, 1, 1], "shadows": False, "background": [0.02, 0.02, 0.05]}
    # orientation: the polytope camera's left (local up x view) carried by room 0's pose, see below
    for k in (10, 20, 40, 80):
        lvl, left4 = cyl_level(k, R, Y, Z, posts, post_box, corners, box_tris, wallc, (cam_a, cam_y, cam_z, view))
        write("curved/cyl_k%d.json" % k, lvl)
    camera["left"] = r(left4)
    write("smooth/cylinder.json", smooth_scene("cylinder", R, prims, mats, camera, render, "cylinder S^1 x R^2 (radius 4) between four walls"))

def cyl_level(k, R, Y, Z, posts, post_box, corners, box_tris, wallc, cam):
    w = 2 * R * math.sin(math.pi / k)
    P = [[R * math.cos(2 * math.pi * i / k), R * math.sin(2 * math.pi * i / k), 0.0, 0.0] for i in range(k + 1)]
    mats = {k2: {"diffuse": v, "specular": [0, 0, 0], "shininess": 1} for k2, v in wallc.items()}
    for i, p in enumerate(posts): mats["p%d" % i] = {"diffuse": p["color"], "specular": [0, 0, 0], "shininess": 1}
    def chord_local(a, i):
        # central projection (in the x0 x1 plane) of the point at arc a onto room i's chord: local x
        th = a / R
        ti, tm = 2 * math.pi * i / k, 2 * math.pi * (i + 0.5) / k
        d = [math.cos(th), math.sin(th)]
        s = R * math.cos(math.pi / k) / math.cos(th - tm)
        q = [d[0] * s, d[1] * s]
        t0 = unit(sub(P[i + 1][:2], P[i][:2]))
        return dot(sub(q, P[i][:2]), t0)
    rooms = []
    for i in range(k):
        t0 = unit(sub(P[i + 1], P[i]))
        room = {"name": "r%d" % i, "box": [round(w, 12), Y, Z], "material": "south",
                "facet_materials": {"-z": "floor", "+z": "ceiling", "-y": "south", "+y": "north"},
                "pose": {"origin": r(P[i]), "tangents": [r(t0), [0, 0, 1, 0], [0, 0, 0, 1]]}}
        objs = []
        for pi_, p in enumerate(posts):
            if int(p["theta"] / (2 * math.pi) * k) != i: continue
            cs = corners(post_box(p))
            objs.append({"type": "mesh", "name": "p%d" % pi_, "material": "p%d" % pi_,
                         "vertices": [r([chord_local(c[0], i), c[1], c[2]]) for c in cs], "triangles": box_tris})
        if objs: room["objects"] = objs
        rooms.append(room)
    doors = [{"a": {"polytope": "r%d" % i, "facet": "+x"}, "b": {"polytope": "r%d" % ((i + 1) % k), "facet": "-x"}} for i in range(k)]
    a, y, z, view = cam
    i = int(a / (2 * math.pi * R) * k)
    x = chord_local(a, i)
    t0 = unit(sub(P[i + 1], P[i]))
    eps = 1e-6
    dx = (chord_local(a + eps * math.sqrt(view[0] ** 2 + view[1] ** 2), i) - x) / eps
    v_loc = unit([dx, view[2], view[3]])
    up = [0, 0, 1]
    lvl = {"format": "foldspace-level/1", "name": "cylinder S^1 x [0,6] x [0,3] of radius 4 as %d boxes" % k,
           "manifold_dim": 3, "embedding_dim": 4, "materials": mats, "polytopes": rooms, "doors": doors,
           "camera": {"polytope": "r%d" % i, "position": r([x, y, z]), "view": r(v_loc), "up": up, "fov": 70},
           "render": {"max_crossings": 4096, "max_distance": 40, "background": [0.02, 0.02, 0.05], "ambient": [1, 1, 1]}}
    left_loc = cross3(up, v_loc)
    left4 = add(scale(t0, left_loc[0]), [0, 0, left_loc[1], left_loc[2]])
    return lvl, left4

# ---------------------------------------------------------------- the 2-manifolds

def two_manifolds():
    # Clifford torus S^1(2) x S^1(1.5) in R^4, segments (1-simplices) as the primitives
    a, b = 2.0, 1.5
    def T(u, v): return [a * math.cos(u), a * math.sin(u), b * math.cos(v), b * math.sin(v)]
    prims, mats = [], {}
    for i in range(6):
        mats["s%d" % i] = {"diffuse": COLORS[i], "specular": [0, 0, 0], "shininess": 1}
        u0, v0 = 0.9 * i + 0.4, 0.7 * i + 0.3
        prims.append({"material": "s%d" % i, "vertices": [r(T(u0, v0 - 0.25)), r(T(u0, v0 + 0.25))]})
    p = T(0.0, 0.0)
    view = unit([-a * math.sin(0.0) * 1, a * math.cos(0.0), -b * math.sin(0.0) * 0.6, b * math.cos(0.0) * 0.6])
    write("smooth/clifford.json", smooth_scene("clifford", [a, b], prims, mats, {"position": r(p), "view": r(view), "fov": 90},
                                               {"step": 0.04, "max_distance": 60, "ambient": [1, 1, 1], "shadows": False},
                                               "Clifford torus S^1(2) x S^1(1.5) in R^4 with six segments"))
    # S^2 of radius 2 in R^3 with arcs (chords) of a spherical triangle and a few more
    R = 2.0
    def S(t, p): return [R * math.sin(t) * math.cos(p), R * math.sin(t) * math.sin(p), R * math.cos(t)]
    prims, mats = [], {}
    for i in range(6):
        mats["s%d" % i] = {"diffuse": COLORS[i], "specular": [0, 0, 0], "shininess": 1}
        t0, p0 = 0.6 + 0.35 * i, 0.8 * i + 0.5
        prims.append({"material": "s%d" % i, "vertices": [r(S(t0, p0 - 0.3)), r(S(t0, p0 + 0.3))]})
    p = S(math.pi / 2, 0.0)
    view = [0.0, 0.8, 0.6]
    write("smooth/s2.json", smooth_scene("sphere2", R, prims, mats, {"position": r(p), "view": view, "fov": 120},
                                         {"step": 0.04, "max_distance": 2 * math.pi * R, "ambient": [1, 1, 1], "shadows": False},
                                         "S^2 of radius 2 with six arcs"))

def table2():
    """Section 7.1: the cylinder 3-manifold with 1K triangles spread uniformly, and ten boxes approximating
    it with the same triangles (100 each), for bench/table2."""
    R, Y, Z, k = 4.0, 6.0, 3.0, 10
    w = 2 * R * math.sin(math.pi / k)
    P = [[R * math.cos(2 * math.pi * i / k), R * math.sin(2 * math.pi * i / k), 0.0, 0.0] for i in range(k + 1)]
    seed = [7]
    def rnd():
        seed[0] = (seed[0] * 1103515245 + 12345) % (1 << 31)
        return seed[0] / float(1 << 31)
    rooms, prims = [], []
    for i in range(k):
        t0 = unit(sub(P[i + 1], P[i]))
        verts, tris = [], []
        for t in range(100):
            c = [0.15 * w + 0.7 * w * rnd(), 0.3 + (Y - 0.6) * rnd(), 0.3 + (Z - 0.6) * rnd()]
            tri = [[c[0] + 0.1 * (rnd() - 0.5), c[1] + 0.2 * (rnd() - 0.5), c[2] + 0.2 * (rnd() - 0.5)] for _ in range(3)]
            tris.append([len(verts), len(verts) + 1, len(verts) + 2])
            verts += [r(v) for v in tri]
            # the smooth triangle: the room point radially projected onto the cylinder
            sv = []
            for v in tri:
                q = add(add(P[i], scale(t0, v[0])), [0, 0, v[1], v[2]])
                rr = math.hypot(q[0], q[1])
                sv.append(r([q[0] * R / rr, q[1] * R / rr, q[2], q[3]]))
            prims.append({"material": "t", "vertices": sv})
        rooms.append({"name": "r%d" % i, "box": [round(w, 12), Y, Z], "material": "wall",
                      "pose": {"origin": r(P[i]), "tangents": [r(t0), [0, 0, 1, 0], [0, 0, 0, 1]]},
                      "objects": [{"type": "mesh", "name": "tris", "material": "t", "vertices": verts, "triangles": tris}]})
    doors = [{"a": {"polytope": "r%d" % i, "facet": "+x"}, "b": {"polytope": "r%d" % ((i + 1) % k), "facet": "-x"}} for i in range(k)]
    mats = {"wall": {"diffuse": [0.6, 0.6, 0.6]}, "t": {"diffuse": [0.9, 0.3, 0.2]}}
    write("curved/table2_ring10.json", {"format": "foldspace-level/1", "name": "Table 2: ten boxes around the cylinder, 100 triangles each",
          "manifold_dim": 3, "embedding_dim": 4, "materials": mats, "polytopes": rooms, "doors": doors,
          "camera": {"polytope": "r0", "position": [0.01, 3.05, 1.55], "view": [1, 0, 0], "up": [0, 0, 1]}})
    th = 0.001
    write("smooth/table2_cylinder.json", smooth_scene("cylinder", R, prims, mats,
          {"position": r([R * math.cos(th), R * math.sin(th), 3.05, 1.55]), "view": r([-math.sin(th), math.cos(th), 0, 0]), "up": [0, 0, 0, 1]},
          {"step": 0.01, "max_distance": 1000}, "Table 2: the cylinder with 1000 triangles"))

# ---------------------------------------------------------------- refinement series (docs/smooth.md)

def v16():
    V = []
    for i in range(4):
        for s in (1, -1):
            v = [0.0] * 4; v[i] = float(s); V.append(v)
    # a cell: one of +-e_i for every i (16 tetrahedra)
    cells = [tuple(2 * i + (0 if s[i] > 0 else 1) for i in range(4)) for s in itertools.product((1, -1), repeat=4)]
    return V, cells

def subdivide(V, cells):
    """Each tetrahedron into 8 by its edge midpoints, the new vertices projected onto the unit sphere:
    4 corner tetrahedra and the middle octahedron cut along its shortest diagonal. A face of the old
    tetrahedron becomes the same 4 triangles from both sides, so neighbours share whole triangles."""
    V = [list(v) for v in V]
    mid = {}
    def m(a, b):
        key = (min(a, b), max(a, b))
        if key not in mid:
            mid[key] = len(V); V.append(unit(add(V[a], V[b])))
        return mid[key]
    out = []
    for a, b, c, d in cells:
        ab, ac, ad, bc, bd, cd = m(a, b), m(a, c), m(a, d), m(b, c), m(b, d), m(c, d)
        out += [(a, ab, ac, ad), (b, ab, bc, bd), (c, ac, bc, cd), (d, ad, bd, cd)]
        # opposite vertex pairs of the octahedron and its equator (consecutive ones share an old vertex)
        diags = [(ab, cd, [ac, ad, bd, bc]), (ac, bd, [ab, ad, cd, bc]), (ad, bc, [ab, ac, cd, bd])]
        p, q, eq = min(diags, key=lambda t: norm(sub(V[t[0]], V[t[1]])))
        out += [(p, q, eq[i], eq[(i + 1) % 4]) for i in range(4)]
    return V, out

def normal4(pts):
    """Unit normal of the hyperplane through 4 points of R^4 (generalised cross product), pointing away
    from the origin."""
    e = [sub(p, pts[0]) for p in pts[1:]]
    n = []
    for i in range(4):
        minor = [[row[j] for j in range(4) if j != i] for row in e]
        d = (minor[0][0] * (minor[1][1] * minor[2][2] - minor[1][2] * minor[2][1])
             - minor[0][1] * (minor[1][0] * minor[2][2] - minor[1][2] * minor[2][0])
             + minor[0][2] * (minor[1][0] * minor[2][1] - minor[1][1] * minor[2][0]))
        n.append((-1) ** i * d)
    n = unit(n)
    return n if dot(n, pts[0]) > 0 else scale(n, -1)

def fineness(V, cells, U, R):
    """(longest edge, shortest edge, max distance of the cells from the sphere), in units of R. The
    distance is R minus the smallest distance of a cell from the origin: its hyperplane's when the foot
    of the perpendicular lies in the cell (the centre for the regular cells; checked by barycentric
    coordinates for tetrahedra), else the nearest of a barycentric sample of the cell."""
    el, dev = [], 0.0
    for cv, u in zip(cells, U):
        pts = [V[i] for i in cv]
        dmin = min(norm(sub(p, q)) for p, q in itertools.combinations(pts, 2))
        for p, q in itertools.combinations(pts, 2):
            if len(cv) == 4 or norm(sub(p, q)) < dmin * (1 + 1e-6): el.append(norm(sub(p, q)))
        h = dot(pts[0], u)
        near = h
        if len(cv) == 4:
            f = scale(u, h)
            M = [[pts[j][i] for j in range(4)] for i in range(4)]
            D = det4(M)
            lam = [det4([[f[i] if j == k else M[i][j] for j in range(4)] for i in range(4)]) / D for k in range(4)]
            if min(lam) < 0:
                n = 8
                near = min(norm(add(add(scale(pts[0], a / n), scale(pts[1], b / n)), add(scale(pts[2], c / n), scale(pts[3], (n - a - b - c) / n))))
                           for a in range(n + 1) for b in range(n + 1 - a) for c in range(n + 1 - a - b))
        dev = max(dev, R - near)
    return max(el) / R, min(el) / R, dev / R

def clip_poly(poly, planes):
    """Sutherland-Hodgman: the convex polygon (local 3-D points) cut to {x: n.x <= d} for every plane."""
    for n, d in planes:
        out = []
        for i in range(len(poly)):
            a, b = poly[i], poly[(i + 1) % len(poly)]
            da, db = dot(n, a) - d, dot(n, b) - d
            if da <= 0: out.append(a)
            if (da < 0 < db) or (db < 0 < da):
                t = da / (da - db)
                out.append(add(a, scale(sub(b, a), t)))
        poly = out
        if len(poly) < 3: return []
    return poly

def s3_general_level(R, V, cells, U, objects4, title):
    """A level of S^3 from any cell complex whose cells are flat in R^4 with vertices on the sphere (V
    scaled by R, cells as vertex-id lists, U the unit outward cell normals). Every object triangle is
    carried by the central projection into every cell it crosses and cut to the cell there (so objects
    may span many rooms: the same map places the scene in every approximation)."""
    rooms, frames = [], []
    for ci, cv in enumerate(cells):
        u = U[ci]
        origin, T = room_frame([V[i] for i in cv], u)
        frames.append((origin, T, u, dot(V[cv[0]], u)))
    vid_cells = {}
    for ci, cv in enumerate(cells):
        for v in cv: vid_cells.setdefault(v, []).append(ci)
    facets, planes = [[] for _ in cells], [[] for _ in cells]
    for ci, cv in enumerate(cells):
        origin, T, u, h = frames[ci]
        loc = {v: to_local(V[v], origin, T) for v in cv}
        cen = scale([sum(loc[v][k] for v in cv) for k in range(3)], 1 / len(cv))
        neigh = set(cj for v in cv for cj in vid_cells[v] if cj != ci)
        for cj in sorted(neigh):
            shared = sorted(set(cv) & set(cells[cj]))
            if len(shared) < 3: continue
            fc = scale([sum(loc[v][k] for v in shared) for k in range(3)], 1 / len(shared))
            outward = unit(sub(fc, cen))
            ordered = order_polygon(shared, loc, outward)
            facets[ci].append((cj, ordered))
            a, b, c = (loc[v] for v in ordered[:3])
            n = unit(cross3(sub(b, a), sub(c, a)))
            if dot(n, sub(cen, a)) > 0: n = scale(n, -1)
            planes[ci].append((n, dot(n, a) - 1e-9))
        if len(facets[ci]) != (len(cv) if len(cv) == 4 else len(facets[ci])):
            raise SystemExit("%s: cell %d has %d facets" % (title, ci, len(facets[ci])))
    mats = {"cell": {"diffuse": [0.6, 0.6, 0.6]}}
    for oi, ob in enumerate(objects4):
        mats["o%d" % oi] = {"diffuse": ob["color"], "specular": [0, 0, 0], "shininess": 1}
    cell_dir = [unit(scale([sum(V[i][k] for i in cv) for k in range(4)], 1.0)) for cv in cells]
    cell_rad = [max(math.acos(max(-1.0, min(1.0, dot(unit(V[i]), cell_dir[ci])))) for i in cv) for ci, cv in enumerate(cells)]
    room_objs = [[] for _ in cells]
    for oi, ob in enumerate(objects4):
        oc = unit(ob["centre"])
        orad = max(math.acos(max(-1.0, min(1.0, dot(unit(p), oc)))) for p in ob["verts"])
        for ci in range(len(cells)):
            if math.acos(max(-1.0, min(1.0, dot(oc, cell_dir[ci])))) > cell_rad[ci] + orad + 1e-6: continue
            origin, T, u, h = frames[ci]
            if min(dot(unit(p), u) for p in ob["verts"]) < 0.02:
                # far from the cell's normal: outside the cell (the angular test above is loose), or an
                # object too large to project
                vmax = max(math.acos(min(1.0, dot(unit(V[i]), u))) for i in cells[ci])
                if math.acos(max(-1.0, min(1.0, dot(oc, u)))) - orad > vmax + 1e-6: continue
                raise SystemExit("%s: object %d too large for the central projection onto cell %d" % (title, oi, ci))
            loc = [to_local(scale(p, h / dot(p, u)), origin, T) for p in ob["verts"]]
            verts, tris = [], []
            for t in ob["tris"]:
                poly = clip_poly([loc[k] for k in t], planes[ci])
                if len(poly) < 3: continue
                area = norm(cross3(sub(poly[1], poly[0]), sub(poly[2], poly[0])))
                if area < 1e-10 and len(poly) == 3: continue
                base = len(verts)
                verts += [r(p) for p in poly]
                tris += [[base, base + i, base + i + 1] for i in range(1, len(poly) - 1)]
            if tris:
                room_objs[ci].append({"type": "mesh", "name": "o%d" % oi, "material": "o%d" % oi, "vertices": verts, "triangles": tris})
    for ci, cv in enumerate(cells):
        origin, T, u, h = frames[ci]
        room = {"name": "c%d" % ci, "material": "cell",
                "vertices": [r(to_local(V[v], origin, T)) for v in cv],
                "facets": [[cv.index(v) for v in f[1]] for f in facets[ci]],
                "pose": {"origin": r(origin), "tangents": [r(t) for t in T]}}
        if room_objs[ci]: room["objects"] = room_objs[ci]
        rooms.append(room)
    doors = []
    for ci in range(len(cells)):
        for fi, (cj, fv) in enumerate(facets[ci]):
            if cj < ci: continue
            fj = [k for k, (ck, _) in enumerate(facets[cj]) if ck == ci][0]
            gv = facets[cj][fj][1]
            doors.append({"a": {"polytope": "c%d" % ci, "facet": fi}, "b": {"polytope": "c%d" % cj, "facet": fj},
                          "map": [gv.index(v) for v in fv]})
    # a camera at the centre of cell 0 (fs_smooth_converge places its own views)
    c0 = scale([sum(to_local(V[v], frames[0][0], frames[0][1])[k] for v in cells[0]) for k in range(3)], 1 / len(cells[0]))
    cam = {"polytope": "c0", "position": r(c0), "view": [1, 0, 0], "up": [0, 0, 1], "fov": 70}
    return {"format": "foldspace-level/1", "name": title, "manifold_dim": 3, "embedding_dim": 4,
            "materials": mats, "polytopes": rooms, "doors": doors, "camera": cam,
            "render": {"max_crossings": 4096, "max_distance": round(2 * math.pi * R * 1.02, 6),
                       "background": [0.02, 0.02, 0.05], "ambient": [1, 1, 1]}}

def s3_refine(big_dir=None):
    """The refinement study (docs/smooth.md): one scene of tetrahedra spread uniformly over S^3, placed
    by the central projection in every approximation (cut to the rooms they cross), for the four
    regular polytopes and two true refinements of S^3 by edge-midpoint subdivision: the 16-cell
    (16 -> 128 -> 1024 tetrahedra) and the 600-cell (600 -> 4800). Writes curved/converge/s3r_*.json,
    smooth/s3_refine.json and prints the fineness table; big_dir: also the next level of each series
    (8192 and 38400 rooms, tens of MB) there."""
    R = 4.0
    seed = 777
    def rnd():
        nonlocal seed
        seed = (seed * 1103515245 + 12345) % (1 << 31)
        return seed / float(1 << 31)
    objs, tries = [], 0
    while len(objs) < 160 and tries < 40000:
        tries += 1
        c = sphere_point(R, math.asin(math.sqrt(rnd())), 2 * math.pi * rnd(), 2 * math.pi * rnd())
        size = 0.35 + 0.4 * rnd()
        if all(norm(sub(c, o["centre"])) > size + o["size"] + 0.3 for o in objs):
            ob = tetra_on_s3(R, c, size, COLORS[len(objs) % len(COLORS)])
            ob["size"] = size
            objs.append(ob)
    series = []
    for name in ("tesseract", "24cell", "120cell", "600cell"):
        Vu, Uu = polytope(name)
        cells = cells_of(Vu, Uu)
        series.append((name, [scale(v, R) for v in Vu], cells, [unit(u) for u in Uu], name))
    V16, C16 = v16()
    chains = [("16cell", V16, C16, 3), ("600cell", v600(), None, 2)]
    for base, Vb, Cb, nlev in chains:
        if Cb is None: Cb = cliques600(Vb)
        V, C = Vb, Cb
        for lev in range(nlev + (1 if big_dir else 0)):
            if lev > 0: V, C = subdivide(V, C)
            VR = [scale(v, R) for v in V]
            U = [normal4([VR[i] for i in cv]) for cv in C]
            tag = base if lev == 0 else "%s_x%d" % (base, 8 ** lev)
            if base == "600cell" and lev == 0: continue   # the regular one is already in the series
            series.append((tag, VR, [list(c) for c in C], U, tag if lev < nlev else None))
    print("%-14s %7s %12s %12s %14s" % ("approximation", "cells", "edge max/R", "edge min/R", "max dev/R"))
    for tag, VR, C, U, out in series:
        emax, emin, dev = fineness(VR, C, U, R)
        print("%-14s %7d %12.4f %12.4f %14.5f" % (tag, len(C), emax, emin, dev))
        lvl = s3_general_level(R, VR, C, U, objs, "S^3 with %d tetrahedra as %d cells (%s)" % (len(objs), len(C), tag))
        if out is not None: write("curved/converge/s3r_%s.json" % out, lvl)
        elif big_dir:
            p = os.path.join(big_dir, "s3r_%s.json" % tag)
            with open(p, "w") as f: json.dump(lvl, f, separators=(",", ":")); f.write("\n")
            print("wrote", p)
    mats = {"o%d" % i: {"diffuse": o["color"], "specular": [0, 0, 0], "shininess": 1} for i, o in enumerate(objs)}
    prims = [{"material": "o%d" % i, "vertices": [r(o["verts"][k]) for k in t]} for i, o in enumerate(objs) for t in o["tris"]]
    p = sphere_point(R, 0.3, 0.2, 0.1)
    Tb = tangent_basis(p)
    camera = {"position": r(p), "view": r(Tb[0]), "up": r(Tb[2]), "fov": 70}
    render = {"step": 0.1, "max_distance": round(2 * math.pi * R * 1.02, 6), "ambient": [1, 1, 1], "shadows": False,
              "background": [0.02, 0.02, 0.05]}
    write("smooth/s3_refine.json", smooth_scene("sphere3", R, prims, mats, camera, render, "S^3 of radius 4 with %d tetrahedra" % len(objs)))

if __name__ == "__main__":
    table2()
    s3_all()
    s3_dense()
    cyl_all()
    two_manifolds()
    s3_refine(sys.argv[sys.argv.index("--big") + 1] if "--big" in sys.argv else None)
