/* level_door.c - doors a person can write (docs/level-format.md, "Doors"): a door given by `turn`
 * and `mirror` instead of a vertex map, and the orientation check of every door.
 *
 * Any isometry that takes one convex patch onto another takes vertices to vertices in cyclic order,
 * so the gluings of two patches are among the 2 k correspondences "b vertex (s + i) or (s - i) for a
 * vertex i" (k vertices; m = 2: the two endpoint orders). Each one that is congruent is described by
 * two numbers a designer can see: whether it reverses orientation (det of its linear part < 0:
 * the world is mirrored through the door) and its turn, the angle about the direction of travel
 * (b's inward normal, right-hand rule) from b's reference direction (its first edge, vertex 0 to
 * vertex 1) to the image of a's first edge. Turn 0 without mirror is the identity correspondence
 * whenever that one is congruent and orientation-preserving, so levels written before turns existed
 * keep their gluings. Resolving a door is choosing the candidate that matches what was asked for;
 * the world builder then checks and builds it as before. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "level_door.h"

#define DOOR__MAX_CAND (2 * FS_MAX_PATCH_VERTS)
#define DOOR__TURN_TOL_DEG 1e-4

static double door__extent(const fs_polytope *p)
{ /* as fs_world's tolerance */
    double e = 0;
    for (int i = 0; i < p->nverts; i++)
        for (int k = 0; k < 3; k++) e = fmax(e, fabs(p->verts[i][k] - p->centroid[k]));
    return e > 0 ? e : 1.0;
}

static void door__unit(double v[3])
{
    double l = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (l > 0)
        for (int k = 0; k < 3; k++) v[k] /= l;
}

/* The isometry of the correspondence map (as fs_world_add_door derives it): residual, det and turn. */
static void door__fit(const level_door_spec *s, const int *map, level_door_gluing *g)
{
    const int m = s->m, np = s->np;
    const fs_facet *FA = &s->A->facets[s->fa], *FB = &s->B->facets[s->fb];
    fs_vec src[FS_MAX_PATCH_VERTS + 1], dst[FS_MAX_PATCH_VERTS + 1];
    double ca[3] = { 0, 0, 0 }, cb[3] = { 0, 0, 0 };
    for (int i = 0; i < np; i++) {
        src[i] = fs_vmake(m, s->pa[i]);
        dst[i] = fs_vmake(m, s->pb[map[i]]);
        for (int k = 0; k < 3; k++) {
            ca[k] += s->pa[i][k] / np;
            cb[k] += s->pb[i][k] / np;
        }
    }
    double outa[3], inb[3];
    for (int k = 0; k < 3; k++) {
        outa[k] = ca[k] + FA->normal[k];
        inb[k] = cb[k] - FB->normal[k];
    }
    src[np] = fs_vmake(m, outa);
    dst[np] = fs_vmake(m, inb);
    fs_mat q;
    fs_vec t;
    g->residual = fs_procrustes(m, np + 1, src, dst, true, &q, &t);
    g->mirror = fs_mdet(m, &q) < 0;
    memcpy(g->map, map, sizeof(int) * (size_t)np);
    double ua[3], ub[3], qa[3] = { 0, 0, 0 };
    for (int k = 0; k < 3; k++) {
        ua[k] = s->pa[1][k] - s->pa[0][k];
        ub[k] = s->pb[1][k] - s->pb[0][k];
    }
    door__unit(ua);
    door__unit(ub);
    for (int r = 0; r < m; r++)
        for (int k = 0; k < m; k++) qa[r] += q.m[r][k] * ua[k];
    double c = qa[0] * ub[0] + qa[1] * ub[1] + qa[2] * ub[2];
    if (m == 2) {
        g->turn = c > 0 ? 0.0 : 180.0;
        return;
    }
    double x[3] = { ub[1] * qa[2] - ub[2] * qa[1], ub[2] * qa[0] - ub[0] * qa[2], ub[0] * qa[1] - ub[1] * qa[0] };
    /* about b's inward normal = -FB->normal */
    double sn = -(x[0] * FB->normal[0] + x[1] * FB->normal[1] + x[2] * FB->normal[2]);
    double deg = atan2(sn, c) * 180.0 / M_PI;
    if (deg < 0) deg += 360.0;
    if (fabs(deg - 360.0) < DOOR__TURN_TOL_DEG || fabs(deg) < DOOR__TURN_TOL_DEG) deg = 0.0;
    double r = round(deg);
    if (fabs(deg - r) < DOOR__TURN_TOL_DEG) deg = r; /* 90, not 89.99999999999 */
    g->turn = deg;
}

int level_door_gluings(const level_door_spec *s, level_door_gluing *out, int cap)
{
    int n = 0, np = s->np;
    double tol = 1e-6 * fmax(door__extent(s->A), door__extent(s->B));
    int ndir = s->m == 2 ? 1 : 2;
    for (int dir = 0; dir < ndir; dir++)
        for (int sh = 0; sh < np; sh++) {
            int map[FS_MAX_PATCH_VERTS];
            for (int i = 0; i < np; i++) map[i] = dir == 0 ? (sh + i) % np : ((sh - i) % np + np) % np;
            level_door_gluing g;
            door__fit(s, map, &g);
            if (!(g.residual <= tol)) continue;
            bool dup = false; /* a degenerate patch could repeat a gluing; list each once */
            for (int k = 0; k < n && !dup; k++) dup = out[k].mirror == g.mirror && out[k].turn == g.turn;
            if (!dup && n < cap) out[n++] = g;
        }
    return n;
}

static int door__by_turn(const void *x, const void *y)
{
    const level_door_gluing *a = x, *b = y;
    return (a->turn > b->turn) - (a->turn < b->turn);
}

void level_door_describe(const level_door_gluing *g_in, int n, int which, char *out, size_t size)
{
    level_door_gluing g[DOOR__MAX_CAND];
    if (n > DOOR__MAX_CAND) n = DOOR__MAX_CAND;
    memcpy(g, g_in, sizeof *g * (size_t)n);
    qsort(g, (size_t)n, sizeof *g, door__by_turn);
    size_t len = 0;
    out[0] = 0;
    for (int pass = 0; pass < 2; pass++) {
        if (which >= 0 && pass != which) continue;
        bool first = true;
        for (int i = 0; i < n; i++) {
            if (g[i].mirror != (pass == 1)) continue;
            if (len + 1 >= size) return;
            len += (size_t)snprintf(out + len, size - len, "%s%s%.10g",
                                    first ? (pass == 0 ? "turn " : len ? "; \"mirror\": true with turn "
                                                                       : "\"mirror\": true with turn ")
                                          : ", ",
                                    "",
                                    g[i].turn);
            first = false;
        }
    }
}

static bool door__same_turn(double a, double b)
{
    double d = fmod(fabs(a - b), 360.0);
    return fmin(d, 360.0 - d) < DOOR__TURN_TOL_DEG;
}

fs_status level_door_resolve(const level_door_spec *s, int map_out[FS_MAX_PATCH_VERTS], char *msg, size_t size)
{
    level_door_gluing cand[DOOR__MAX_CAND];
    int nc = level_door_gluings(s, cand, DOOR__MAX_CAND);
    char opts[512], proper[512];
    level_door_describe(cand, nc, -1, opts, sizeof opts);
    level_door_describe(cand, nc, 0, proper, sizeof proper);
    const double tol = 1e-6 * fmax(door__extent(s->A), door__extent(s->B));
    if (s->has_map || !s->has_turn) {
        int id[FS_MAX_PATCH_VERTS];
        for (int i = 0; i < s->np; i++) id[i] = i;
        const int *map = s->has_map ? s->map : id;
        memcpy(map_out, map, sizeof(int) * (size_t)s->np);
        level_door_gluing g;
        door__fit(s, map, &g);
        if (g.residual <= tol) {
            if (g.mirror && !s->mirror) {
                snprintf(msg, size, "this gluing reverses orientation (a reflection: the world seen through the "
                                    "door is mirrored; %s): write \"mirror\": true if that is meant; without a mirror the "
                                    "patches are congruent with %s",
                         s->has_map ? "the map pairs the patches' vertices in opposite windings"
                                    : "the two patches are listed with opposite windings",
                         proper[0] ? proper : "no turn (every congruent gluing is a mirror)");
                return FS_ERR_GEOMETRY;
            }
            if (!g.mirror && s->mirror) {
                snprintf(msg, size, "\"mirror\": true, but this gluing preserves orientation (it is turn %.10g); "
                                    "congruent gluings: %s",
                         g.turn, opts);
                return FS_ERR_GEOMETRY;
            }
            return FS_OK;
        }
        if (nc == 0) return FS_OK; /* congruent under no correspondence: the world says how far apart */
        if (s->has_map) {
            snprintf(msg, size, "door patches are not congruent under the vertex map: after the best isometry "
                                "corresponding vertices are %.6g apart (tolerance %.3g); the patches are congruent with %s "
                                "(write \"turn\" instead of \"map\")",
                     g.residual, tol, opts);
            return FS_ERR_GEOMETRY;
        }
        /* no map and no turn: turn 0, which is the identity only when that one is congruent */
    }
    double want = s->has_turn ? s->turn : 0.0;
    for (int i = 0; i < nc; i++)
        if (cand[i].mirror == s->mirror && door__same_turn(cand[i].turn, want)) {
            memcpy(map_out, cand[i].map, sizeof(int) * (size_t)s->np);
            return FS_OK;
        }
    if (nc == 0)
        snprintf(msg, size, "no turn makes these patches congruent: they differ in shape or size");
    else
        snprintf(msg, size, "no gluing of these patches has turn %.10g%s: they are congruent with %s", want,
                 s->mirror ? " and \"mirror\": true" : "", opts);
    return FS_ERR_GEOMETRY;
}

bool fs_level_door_gluing(const fs_world *w, const fs_door *d, bool *mirror, double *turn)
{
    if (!w || !d) return false;
    level_door_spec s = { .m = w->m, .A = &w->polytopes[d->from], .B = &w->polytopes[d->to], .fa = d->facet, .fb = d->to_facet, .np = d->npatch, .pa = (const double(*)[3])d->patch, .pb = (const double(*)[3])w->doors[d->twin].patch };
    /* the twin's patch lists b's vertices in the order they were given; find which one each a vertex
     * lands on under the stored isometry */
    int map[FS_MAX_PATCH_VERTS];
    double scale = fmax(door__extent(s.A), door__extent(s.B));
    for (int i = 0; i < s.np; i++) {
        double x[3];
        fs_door_map_point(d, d->patch[i], x);
        map[i] = -1;
        for (int j = 0; j < s.np; j++) {
            double e = 0;
            for (int k = 0; k < 3; k++) e = fmax(e, fabs(x[k] - s.pb[j][k]));
            if (e <= 1e-5 * scale) {
                map[i] = j;
                break;
            }
        }
        if (map[i] < 0) return false;
    }
    level_door_gluing g;
    door__fit(&s, map, &g);
    if (mirror) *mirror = g.mirror;
    if (turn) *turn = g.turn;
    return true;
}
