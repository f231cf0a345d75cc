/* concat_cut.c - cutting any convex 3-polytope of a world by any plane, and the planner that cuts the
 * rooms of a loop whose gluing holonomy is a translation across that translation.
 *
 * The cut is concat_split.c's box cut made general: the polytope is clipped by the plane into two
 * convex pieces (each keeps the parent's facets that reach its side, clipped, plus a new facet on
 * the cut), door patches crossing the plane are clipped with it (Sutherland-Hodgman), objects,
 * lights and the camera go to the piece that holds them, and the two pieces are glued back by the
 * identity on the whole cut facet. The pieces keep the parent's local coordinates and every facet
 * keeps the texture frame the parent's facet had (set explicitly: a clipped facet's first vertex,
 * which the default frame starts from, may have moved), so the cut world is the same manifold and
 * renders the same (docs/concat.md, "Cuts across a loop").
 *
 * Why oblique cuts: developing the rooms of a loop along a spanning tree of the door graph gives
 * each room an affine map into one flat chart; going round the loop through the one door outside
 * the tree gives the holonomy H. Where H is a translation by t, the loop is a flat cylinder,
 * circular along t (circumference |t|), straight across it. A flat cylinder embeds in R^4 as
 * (closed polygon in the (t, e4) plane) x (the rest), folded along planes normal to t. Box cuts are
 * normal to the rooms' axes; when t is oblique to them no such cut puts a fold where one is needed
 * (two_shadows.json: t = (8, -8, 0)). So the planner cuts every room of the loop by planes
 * t.x = c_j, >= 3 of them round the cylinder with every arc shorter than half of it (so the
 * polygon can close), clear of objects, lights, the camera and (where possible) door patches. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "concat_internal.h"
#include "fs_vec3.h"

#define CUT_EPS 1e-9        /* relative to the polytope's extent: a vertex this close to the plane is on it */
#define PLAN_SAMPLES 2048   /* places along the loop where a cut may go */
#define PLAN_MAX_CUTS 6     /* planes round one loop */
#define PLAN_MAX_CANDS 4096 /* sets of planes considered */
#define PLAN_MAX_TRIES 64   /* sets of planes cut and their folds measured */
#define FOLD_SHRINK 1e-3    /* the fold's overlap check: bodies shrunk by this about their centroids */

typedef struct cut__pt {
    double x[3];
} cut__pt;

/* Index of point q in the table (within tol), appended when new; -1 when full. */
static int cut__point(cut__pt *pts, int *n, int cap, const double q[3], double tol)
{
    for (int i = 0; i < *n; i++)
        if (fabs(pts[i].x[0] - q[0]) < tol && fabs(pts[i].x[1] - q[1]) < tol && fabs(pts[i].x[2] - q[2]) < tol) return i;
    if (*n >= cap) return -1;
    memcpy(pts[*n].x, q, sizeof pts[0].x);
    return (*n)++;
}

/* One side of P cut by the plane nrm.x = off: sg = +1 keeps nrm.x <= off, -1 keeps >= off.
 * verts/facets as fs_world_add_polytope takes them; fmap[f] = the piece facet of P's facet f (-1:
 * none on this side); the cut facet is the last one, *cut_facet. */
static fs_status cut__side(const fs_polytope *P, const double nrm[3], double off, int sg, double (*verts)[3], int *nverts,
                           int *nfacets, int *fnv, int *fv, int *fmap, int *cut_facet, fs_error *err)
{
    double ext = 0;
    for (int i = 0; i < P->nverts; i++)
        for (int j = 0; j < P->nverts; j++)
            ext = fmax(ext, fabs(P->verts[i][0] - P->verts[j][0]) + fabs(P->verts[i][1] - P->verts[j][1]) +
                                fabs(P->verts[i][2] - P->verts[j][2]));
    double eps = CUT_EPS * (ext + 1), s[FS_MAX_POLY_VERTS];
    for (int i = 0; i < P->nverts; i++) {
        s[i] = sg * (fs_v3_dot(nrm, P->verts[i]) - off);
        if (fabs(s[i]) < eps) s[i] = 0;
    }
    cut__pt pts[FS_MAX_POLY_VERTS];
    int np = 0, nf = 0, c = 0;
    bool on[FS_MAX_POLY_VERTS] = { false };
    for (int f = 0; f < P->nfacets; f++) {
        const fs_facet *F = &P->facets[f];
        int poly[2 * FS_MAX_FACET_VERTS], k = 0;
        bool inside = false;
        for (int q = 0; q < F->nverts; q++) {
            int i = F->verts[q], j = F->verts[(q + 1) % F->nverts];
            if (s[i] <= 0) {
                int id = cut__point(pts, &np, FS_MAX_POLY_VERTS, P->verts[i], eps);
                if (id < 0) goto full;
                on[id] |= s[i] == 0;
                inside |= s[i] < 0;
                if (!k || poly[k - 1] != id) poly[k++] = id;
            }
            if ((s[i] < 0 && s[j] > 0) || (s[i] > 0 && s[j] < 0)) {
                double t = s[i] / (s[i] - s[j]), x[3];
                for (int d = 0; d < 3; d++) x[d] = P->verts[i][d] + t * (P->verts[j][d] - P->verts[i][d]);
                int id = cut__point(pts, &np, FS_MAX_POLY_VERTS, x, eps);
                if (id < 0) goto full;
                on[id] = true;
                if (!k || poly[k - 1] != id) poly[k++] = id;
            }
        }
        while (k > 1 && poly[k - 1] == poly[0]) k--;
        fmap[f] = -1;
        if (k < 3 || !inside) continue; /* nothing of the facet on this side, or only a part of the cut plane */
        if (k > FS_MAX_FACET_VERTS)
            return fs_error_set(err, FS_ERR_LIMIT, "cut: a facet of \"%s\" would have %d > %d vertices", P->name, k, FS_MAX_FACET_VERTS);
        fmap[f] = nf;
        fnv[nf++] = k;
        for (int q = 0; q < k; q++) fv[c++] = poly[q];
    }
    /* the cut facet: the points on the plane, in order round their centroid */
    int ring[FS_MAX_POLY_VERTS], nr = 0;
    double cen[3] = { 0, 0, 0 };
    for (int i = 0; i < np; i++)
        if (on[i]) {
            ring[nr++] = i;
            for (int d = 0; d < 3; d++) cen[d] += pts[i].x[d];
        }
    if (nr < 3) return fs_error_set(err, FS_ERR_GEOMETRY, "cut: the plane does not cut \"%s\"", P->name);
    if (nr > FS_MAX_FACET_VERTS)
        return fs_error_set(err, FS_ERR_LIMIT, "cut: the cut face of \"%s\" would have %d > %d vertices", P->name, nr, FS_MAX_FACET_VERTS);
    for (int d = 0; d < 3; d++) cen[d] /= nr;
    double e1[3], e2[3], a[3] = { 1, 0, 0 };
    if (fabs(nrm[0]) > 0.8) a[0] = 0, a[1] = 1;
    fs_v3_cross(nrm, a, e1);
    fs_v3_normalize(e1);
    fs_v3_cross(nrm, e1, e2);
    double ang[FS_MAX_POLY_VERTS];
    for (int q = 0; q < nr; q++) {
        double r[3];
        fs_v3_sub(pts[ring[q]].x, cen, r);
        ang[q] = atan2(fs_v3_dot(r, e2), fs_v3_dot(r, e1));
    }
    for (int q = 1; q < nr; q++) /* insertion sort by angle */
        for (int z = q; z > 0 && ang[z] < ang[z - 1]; z--) {
            double t = ang[z];
            ang[z] = ang[z - 1];
            ang[z - 1] = t;
            int u = ring[z];
            ring[z] = ring[z - 1];
            ring[z - 1] = u;
        }
    if (nf >= FS_MAX_FACETS) return fs_error_set(err, FS_ERR_LIMIT, "cut: a piece of \"%s\" would have more than %d facets", P->name, FS_MAX_FACETS);
    *cut_facet = nf;
    fnv[nf++] = nr;
    for (int q = 0; q < nr; q++) fv[c++] = ring[q];
    *nfacets = nf;
    *nverts = np;
    for (int i = 0; i < np; i++) memcpy(verts[i], pts[i].x, sizeof verts[i]);
    return FS_OK;
full:
    return fs_error_set(err, FS_ERR_LIMIT, "cut: a piece of \"%s\" would have more than %d vertices", P->name, FS_MAX_POLY_VERTS);
}

/* Extent of an object along the unit direction nrm (local coordinates). */
static void cut__object_extent(const fs_world *w, const fs_object *o, const double nrm[3], double *lo, double *hi)
{
    if (o->kind == FS_OBJ_SPHERE) {
        double c = fs_v3_dot(nrm, o->center);
        *lo = c - o->radius;
        *hi = c + o->radius;
        return;
    }
    *lo = INFINITY;
    *hi = -INFINITY;
    if (o->kind == FS_OBJ_MESH) {
        for (int t = 0; t < o->tri_count; t++)
            for (int k = 0; k < 3; k++) {
                double v = fs_v3_dot(nrm, w->tris[o->first_tri + t].v[k]);
                *lo = fmin(*lo, v);
                *hi = fmax(*hi, v);
            }
        return;
    }
    for (int k = 0; k < 8; k++) {
        double q[3] = { k & 1 ? o->bmax[0] : o->bmin[0], k & 2 ? o->bmax[1] : o->bmin[1], k & 4 ? o->bmax[2] : o->bmin[2] };
        double v = fs_v3_dot(nrm, q);
        *lo = fmin(*lo, v);
        *hi = fmax(*hi, v);
    }
}

/* Area of a planar polygon (3-D points in order). */
static double cut__area(int n, const double (*p)[3])
{
    double s[3] = { 0, 0, 0 };
    for (int i = 1; i + 1 < n; i++) {
        double a[3], b[3], c[3];
        fs_v3_sub(p[i], p[0], a);
        fs_v3_sub(p[i + 1], p[0], b);
        fs_v3_cross(a, b, c);
        for (int k = 0; k < 3; k++) s[k] += c[k];
    }
    return 0.5 * sqrt(fs_v3_dot(s, s));
}

/* Piece side of an interval [lo, hi] along the normal: 0 (<= off), 1 (>= off), -1 straddling. */
static int cut__side_of(double lo, double hi, double off, double tol)
{
    if (hi <= off + tol) return 0;
    if (lo >= off - tol) return 1;
    return -1;
}

fs_status fs_concat_cut_plane(const fs_world *w, int poly, const double normal[3], double offset, fs_world **out, fs_error *err)
{
    *out = NULL;
    if (w->m != 3) return fs_error_set(err, FS_ERR_LIMIT, "cut: only 3-manifolds are cut by planes (m = %d)", w->m);
    if (poly < 0 || poly >= w->npolytopes) return fs_error_set(err, FS_ERR_VALUE, "cut: bad polytope %d", poly);
    if (w->npolytopes + 1 > FS_MAX_POLYTOPES) return fs_error_set(err, FS_ERR_LIMIT, "cut: more than %d polytopes", FS_MAX_POLYTOPES);
    double nrm[3] = { normal[0], normal[1], normal[2] }, len = sqrt(fs_v3_dot(nrm, nrm));
    if (!(len > 0) || !isfinite(offset)) return fs_error_set(err, FS_ERR_VALUE, "cut: the plane's normal is zero or not finite");
    for (int k = 0; k < 3; k++) nrm[k] /= len;
    offset /= len;
    const fs_polytope *P = &w->polytopes[poly];
    double pv[2][FS_MAX_POLY_VERTS][3];
    int pnv[2], pnf[2], pfnv[2][FS_MAX_FACETS], pfv[2][FS_MAX_FACETS * FS_MAX_FACET_VERTS], fmap[2][FS_MAX_FACETS], cutf[2];
    for (int sd = 0; sd < 2; sd++) {
        fs_status st = cut__side(P, nrm, offset, sd ? -1 : 1, pv[sd], &pnv[sd], &pnf[sd], pfnv[sd], pfv[sd], fmap[sd], &cutf[sd], err);
        if (st != FS_OK) return st;
    }
    double ext = 0;
    for (int k = 0; k < 3; k++) {
        double lo = INFINITY, hi = -INFINITY;
        for (int i = 0; i < P->nverts; i++) {
            lo = fmin(lo, P->verts[i][k]);
            hi = fmax(hi, P->verts[i][k]);
        }
        ext = fmax(ext, hi - lo);
    }
    double tol = 1e-9 * (ext + 1);
    /* what sits on the plane must not straddle it */
    for (int i = 0; i < w->nobjects; i++) {
        const fs_object *ob = &w->objects[i];
        double lo, hi;
        if (ob->polytope != poly) continue;
        cut__object_extent(w, ob, nrm, &lo, &hi);
        if (cut__side_of(lo, hi, offset, tol) < 0)
            return fs_error_set(err, FS_ERR_GEOMETRY, "cut: the plane crosses object \"%s\" of \"%s\"", ob->name, P->name);
    }
    fs_world *o;
    fs_status st = cc_world_start_like(w, &o, err);
    if (st != FS_OK) return st;
#define TRY(x)                              \
    do {                                    \
        if ((st = (x)) != FS_OK) goto fail; \
    } while (0)
#define NEWIDX(i) ((i) <= poly ? (i) : (i) + 1)
    for (int i = 0; i < w->npolytopes; i++) {
        const fs_polytope *Q = &w->polytopes[i];
        int idx;
        if (i != poly) {
            TRY(cc_world_copy_polytope(o, w, i, NULL, NULL, &idx, err));
            continue;
        }
        for (int sd = 0; sd < 2; sd++) {
            char name[64];
            cc_piece_name(w, Q->name, sd, name);
            TRY(fs_world_add_polytope(o, name, pnv[sd], (const double(*)[3])pv[sd], pnf[sd], pfnv[sd], pfv[sd], Q->facets[0].material,
                                      &idx, err));
            fs_polytope *R = &o->polytopes[idx];
            TRY(fs_world_copy_sky(o, idx, w, i, err));
            uint32_t open = 0;
            for (int f = 0; f < Q->nfacets; f++) {
                int g = fmap[sd][f];
                if (g < 0) continue;
                R->facets[g].material = Q->facets[f].material;
                if (Q->sky_open >> f & 1u) open |= 1u << g;
                /* the parent facet's texture frame, explicitly: the default one starts at the facet's
                 * first vertex, which the clip may have moved */
                double fo[3], fa[3], fb[3], dens, u[3], v[3];
                fs_facet_uv_frame(w, i, f, fo, fa, fb, &dens);
                double la = fs_v3_dot(fa, fa), lb = fs_v3_dot(fb, fb);
                for (int k = 0; k < 3; k++) {
                    u[k] = fa[k] / la;
                    v[k] = fb[k] / lb;
                }
                TRY(fs_world_set_facet_uv(o, idx, g, fo, u, v, err));
            }
            R->sky_open = open;
        }
    }
    /* doors: a side on poly goes to the piece holding its patch; a patch the plane crosses is cut
     * (on the far side of its gluing, by the plane's image), each part a door with the same gluing */
    for (int i = 0; i < w->ndoors; i++) {
        const fs_door *d = &w->doors[i];
        if (d->twin < i) continue;
        int nfrom = d->from == poly ? 2 : 1, nto = d->to == poly ? 2 : 1, made = 0;
        for (int ra = 0; ra < nfrom; ra++)
            for (int rb = 0; rb < nto; rb++) {
                double f[FS_MAX_PATCH_VERTS], sub[FS_MAX_PATCH_VERTS][3], sub2[FS_MAX_PATCH_VERTS][3];
                int ns = d->npatch;
                memcpy(sub, d->patch, sizeof(double) * 3 * (size_t)ns);
                if (d->from == poly) {
                    for (int k = 0; k < ns; k++) f[k] = fs_v3_dot(nrm, sub[k]);
                    ns = cc_clip_patch(ns, (const double(*)[3])sub, f, ra ? offset : -INFINITY, ra ? INFINITY : offset, sub2);
                    memcpy(sub, sub2, sizeof(double) * 3 * (size_t)ns);
                }
                if (ns && d->to == poly) {
                    for (int k = 0; k < ns; k++) {
                        double q[3];
                        fs_door_map_point(d, sub[k], q);
                        f[k] = fs_v3_dot(nrm, q);
                    }
                    ns = cc_clip_patch(ns, (const double(*)[3])sub, f, rb ? offset : -INFINITY, rb ? INFINITY : offset, sub2);
                    memcpy(sub, sub2, sizeof(double) * 3 * (size_t)ns);
                }
                if (ns < 3 || cut__area(ns, (const double(*)[3])sub) < 1e-8 * ext * ext) continue; /* a sliver on the plane */
                int fa = d->facet, fb = d->to_facet;
                if (d->from == poly) fa = fmap[ra][fa];
                if (d->to == poly) fb = fmap[rb][fb];
                if (fa < 0 || fb < 0) continue;
                double mb[FS_MAX_PATCH_VERTS][3];
                for (int k = 0; k < ns; k++) fs_door_map_point(d, sub[k], mb[k]);
                int a = d->from == poly ? poly + ra : NEWIDX(d->from), b = d->to == poly ? poly + rb : NEWIDX(d->to);
                int nd;
                TRY(fs_world_add_door(o, a, fa, ns, (const double(*)[3])sub, b, fb, ns, (const double(*)[3])mb, NULL, &nd, err));
                if (d->cut) TRY(fs_world_set_door_cut(o, nd, err)); /* an earlier cut stays a cut */
                made++;
            }
        if (!made) {
            st = fs_error_set(err, FS_ERR_GEOMETRY, "cut: a door patch of \"%s\" was lost in the cut", P->name);
            goto fail;
        }
    }
    { /* the cut: the two pieces glued by the identity on the whole cut face */
        const fs_polytope *A = &o->polytopes[poly];
        const fs_facet *F = &A->facets[cutf[0]];
        double face[FS_MAX_FACET_VERTS][3];
        for (int k = 0; k < F->nverts; k++) memcpy(face[k], A->verts[F->verts[k]], sizeof face[k]);
        int nd;
        TRY(fs_world_add_door(o, poly, cutf[0], F->nverts, (const double(*)[3])face, poly + 1, cutf[1], F->nverts,
                              (const double(*)[3])face, NULL, &nd, err));
        TRY(fs_world_set_door_cut(o, nd, err)); /* a cut face: tracers do not count it (fs_door.cut) */
    }
    for (int i = 0; i < w->nobjects; i++) {
        const fs_object *ob = &w->objects[i];
        int q = NEWIDX(ob->polytope);
        if (ob->polytope == poly) {
            double lo, hi;
            cut__object_extent(w, ob, nrm, &lo, &hi);
            q = poly + cut__side_of(lo, hi, offset, tol);
        }
        TRY(cc_world_add_object_like(o, w, ob, q, err));
    }
    for (int i = 0; i < w->nlights; i++) {
        const fs_light *Lt = &w->lights[i];
        int q = NEWIDX(Lt->polytope);
        if (Lt->polytope == poly) {
            double x = fs_v3_dot(nrm, Lt->pos);
            q = poly + (x > offset);
        }
        TRY(fs_world_add_light(o, q, Lt->pos, Lt->color, Lt->intensity, Lt->falloff, err));
    }
    o->camera = w->camera;
    o->camera.polytope = NEWIDX(w->camera.polytope);
    if (w->camera.polytope == poly) o->camera.polytope = poly + (fs_v3_dot(nrm, w->camera.pos) > offset);
#undef NEWIDX
#undef TRY
fail:
    return cc_world_finish(o, w, st, out, err);
}

/* ---- the planner ---- */

/* 4x4 affine products (row-major, last row 0 0 0 1). */
static void cut__mul(const double a[4][4], const double b[4][4], double c[4][4])
{
    double t[4][4];
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            t[i][j] = 0;
            for (int k = 0; k < 4; k++) t[i][j] += a[i][k] * b[k][j];
        }
    memcpy(c, t, sizeof t);
}

/* Inverse of a rigid map [R | t]: [R^T | -R^T t]. */
static void cut__inv(const double a[4][4], double c[4][4])
{
    memset(c, 0, sizeof(double) * 16);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) c[i][j] = a[j][i];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) c[i][3] -= a[j][i] * a[j][3];
    c[3][3] = 1;
}

/* The fold of the cylinder: the chart's u axis bent into a convex polygon with sides L_j (each
 * < half the sum) in the plane (u, e4), inscribed in a circle: R with the central angles 2 asin(L_j
 * / 2R) summing to 2 pi, the largest taking the rest (its chord then fits at one R by bisection:
 * too short at R = max L / 2, too long as R grows). Vertices q[j] (2-D: along u, along e4). */
static void cut__polygon(int N, const double *L, double (*q)[2])
{
    int jm = 0;
    for (int j = 1; j < N; j++)
        if (L[j] > L[jm]) jm = j;
    double lo = L[jm] / 2, hi = 0;
    for (int j = 0; j < N; j++) hi += L[j];
    double th[PLAN_MAX_CUTS] = { 0 };
    for (int it = 0; it < 200; it++) {
        double R = 0.5 * (lo + hi), S = 0;
        for (int j = 0; j < N; j++)
            if (j != jm) S += 2 * asin(fmin(1, L[j] / (2 * R)));
        double chord = 2 * R * sin((2 * M_PI - S) / 2);
        if (chord < L[jm]) lo = R;
        else hi = R;
    }
    double R = 0.5 * (lo + hi), S = 0;
    for (int j = 0; j < N; j++)
        if (j != jm) S += th[j] = 2 * asin(fmin(1, L[j] / (2 * R)));
    th[jm] = 2 * M_PI - S;
    double phi = 0;
    for (int j = 0; j < N; j++) {
        q[j][0] = R * cos(phi);
        q[j][1] = R * sin(phi);
        phi += th[j];
    }
}

/* The developed loop: chart maps of its rooms, the translation, and each room's extent along it. */
typedef struct plan {
    const fs_world *w;
    double (*G)[4][4]; /* per polytope of w: local -> chart */
    int nc, *cyc;      /* the loop's rooms */
    double T, uh[3], tv[3];
    int loop_door;
    double *lo, *hi, (*ln)[3], *lt; /* per loop room: extent of w = uh . G x, uh in local axes, offset */
} plan;

/* Cut the piece of room r (orig[i] == r; *cur, or the original world w while *cur is NULL) that
 * the plane ln.x = xl crosses by more than tol, if any: *cur becomes the cut world, orig and
 * *ncur follow the new piece, *cut says whether one was cut. */
static fs_status plan__cut_room_in(const fs_world *w, fs_world **cur, int *orig, int *ncur, int r, const double ln[3], double xl,
                                   double tol, bool *cut, fs_error *err)
{
    const fs_world *cw = *cur ? *cur : w;
    *cut = false;
    int q = -1;
    for (int i = 0; i < *ncur && q < 0; i++) {
        if (orig[i] != r) continue;
        double a = INFINITY, b = -INFINITY;
        for (int v = 0; v < cw->polytopes[i].nverts; v++) {
            double y = fs_v3_dot(ln, cw->polytopes[i].verts[v]) - xl;
            a = fmin(a, y);
            b = fmax(b, y);
        }
        if (a < -tol && b > tol) q = i;
    }
    if (q < 0) return FS_OK;
    fs_world *next = NULL;
    fs_status st = fs_concat_cut_plane(cw, q, ln, xl, &next, err);
    if (st != FS_OK) return st;
    fs_world_destroy(*cur);
    *cur = next;
    memmove(orig + q + 2, orig + q + 1, sizeof(int) * (size_t)(*ncur - q - 1));
    orig[q + 1] = r;
    (*ncur)++;
    *cut = true;
    return FS_OK;
}

/* Cut w by the planes uh . X = cut[j] (chart) in every loop room they cross, and build the fold of
 * the result in R^4. *out, *ncuts, fold (origin, frame, n, nbodies); per-room piece counts into log. */
/* A fold of nb pieces into R^n: its pose arrays, zeroed. */
static fs_status plan__fold_start(fs_concat_result *fold, int nb, int n, fs_error *err)
{
    fold->origin = calloc((size_t)nb, sizeof(fs_vec));
    fold->frame = calloc((size_t)nb, sizeof(fs_mat));
    if (!fold->origin || !fold->frame) return fs_error_set(err, FS_ERR_NOMEM, "out of memory");
    fold->n = n;
    fold->nbodies = nb;
    return FS_OK;
}

/* Piece i of a fold into R^4 gets the pose (org, F); F's last column, the normal, is turned so that
 * det F = +1 (a proper rotation: the gluing's orientation is kept). */
static void plan__fold_pose(fs_concat_result *fold, int i, int n, fs_vec org, fs_mat F)
{
    if (fs_mdet(n, &F) < 0)
        for (int k = 0; k < n; k++) F.m[k][n - 1] = -F.m[k][n - 1];
    fold->origin[i] = org;
    fold->frame[i] = F;
}

/* The end of a fold (plan__apply, cone__apply): with st FS_OK and a cut world, that world goes out;
 * otherwise what was made is freed, the fold emptied and st returned. */
static fs_status plan__fold_end(fs_status st, int *orig, fs_world *cur, fs_world **out, fs_concat_result *fold, int *ncuts)
{
    free(orig);
    if (st == FS_OK && cur) {
        *out = cur;
        return FS_OK;
    }
    fs_world_destroy(cur);
    fs_concat_result_free(fold);
    *ncuts = 0;
    return st;
}

static fs_status plan__apply(const plan *P, int N, const double *cut, fs_world **out, int *ncuts, fs_concat_result *fold,
                             char *log, size_t log_size, fs_error *err)
{
    const fs_world *w = P->w;
    int np = w->npolytopes;
    *out = NULL;
    *ncuts = 0;
    memset(fold, 0, sizeof *fold);
    int *orig = malloc(sizeof(int) * (size_t)(np + PLAN_MAX_CUTS * P->nc + 1));
    if (!orig) return fs_error_set(err, FS_ERR_NOMEM, "out of memory");
    for (int i = 0; i < np; i++) orig[i] = i;
    int ncur = np;
    fs_world *cur = NULL;
    fs_status st = FS_OK;
    size_t len = log && log_size ? strlen(log) : 0;
    for (int k = 0; k < P->nc; k++) {
        int r = P->cyc[k], pieces = 1;
        for (int j = 0; j < N; j++) {
            double c = cut[j], T = P->T;
            for (int z = (int)floor((P->lo[k] - c) / T) - 1; z <= (int)ceil((P->hi[k] - c) / T) + 1; z++) {
                double x = c + z * T;
                if (x <= P->lo[k] || x >= P->hi[k]) continue;
                double xl = x - P->lt[k];
                bool cut_one = false;
                if ((st = plan__cut_room_in(w, &cur, orig, &ncur, r, P->ln[k], xl, 1e-6 * T, &cut_one, err)) != FS_OK) goto fail;

                pieces += cut_one;
                *ncuts += cut_one;
            }
        }
        if (pieces > 1 && log && len + 1 < log_size)
            len += (size_t)snprintf(log + len, log_size - len, "%s %s cut in %d", *ncuts > pieces - 1 ? "," : "", w->polytopes[r].name, pieces);
    }
    if (!cur) goto fail;
    {
        int most = 0; /* the most planes cut into one room */
        for (int k = 0; k < P->nc; k++) {
            int c = -1;
            for (int i = 0; i < ncur; i++) c += orig[i] == P->cyc[k];
            most = c > most ? c : most;
        }
        cc_cut_budget(cur, w->render.max_crossings, most);
    }
    /* the fold in R^4: chart point X goes to X - u uh + Q_j + (u - s_j) d_j on arc j (u = uh.X, s_j
     * its start), Q_j and d_j in the plane of uh and e4; each piece lies in one arc: a rigid pose */
    double L[PLAN_MAX_CUTS] = { 0 }, q[PLAN_MAX_CUTS][2] = { { 0 } }, T = P->T;
    for (int j = 0; j < N; j++) L[j] = j + 1 < N ? cut[j + 1] - cut[j] : cut[0] + T - cut[j];
    cut__polygon(N, L, q);
    int nb = cur->npolytopes, n = 4;
    if ((st = plan__fold_start(fold, nb, n, err)) != FS_OK) goto fail;
    const double *uh = P->uh;
    for (int i = 0; i < nb; i++) {
        const fs_polytope *Q = &cur->polytopes[i];
        int r = orig[i];
        double c3[3];
        fs_m4_point((const double(*)[4])P->G[r], Q->centroid, c3);
        double uc = fs_v3_dot(uh, c3), vv = uc - T * floor(uc / T);
        int j = N - 1; /* the arc of the piece: the last cut at or below its centroid */
        for (int k = 0; k < N; k++)
            if (cut[k] <= vv) j = k;
        double sj = cut[j] + T * floor((uc - cut[j]) / T);
        double dj[2] = { (q[(j + 1) % N][0] - q[j][0]) / L[j], (q[(j + 1) % N][1] - q[j][1]) / L[j] };
        double U[4] = { uh[0], uh[1], uh[2], 0 }, D[4], Qj[4];
        for (int k = 0; k < 4; k++) {
            D[k] = dj[0] * U[k] + (k == 3) * dj[1];
            Qj[k] = q[j][0] * U[k] + (k == 3) * q[j][1];
        }
        double X[3] = { P->G[r][0][3], P->G[r][1][3], P->G[r][2][3] }, ux = fs_v3_dot(uh, X);
        fs_vec org = fs_vzero();
        for (int k = 0; k < 4; k++) org.v[k] = (k < 3 ? X[k] : 0) - ux * U[k] + Qj[k] + (ux - sj) * D[k];
        fs_mat F = fs_mzero();
        for (int c = 0; c < 3; c++) {
            double v[3] = { P->G[r][0][c], P->G[r][1][c], P->G[r][2][c] }, uv = fs_v3_dot(uh, v);
            for (int k = 0; k < 4; k++) F.m[k][c] = (k < 3 ? v[k] : 0) - uv * U[k] + uv * D[k];
        }
        for (int k = 0; k < 4; k++) F.m[k][3] = -dj[1] * U[k] + (k == 3) * dj[0]; /* the normal */
        plan__fold_pose(fold, i, n, org, F);
    }
fail:
    return plan__fold_end(st, orig, cur, out, fold, ncuts);
}

fs_status cc_fold_check(const fs_world *w, const fs_concat_options *opt, fs_concat_result *fold, fs_concat_problem **pp,
                        fs_error *err)
{
    *pp = NULL;
    fold->outcome = FS_CONCAT_FAILED;
    fs_status st = fs_concat_problem_from_world(w, pp, err);
    if (st != FS_OK) return st;
    const fs_concat_problem *p = *pp;
    if (!fold->origin || fold->nbodies != p->nb) {
        snprintf(fold->message, sizeof fold->message, "no fold poses");
        return FS_OK;
    }
    double *d = malloc(sizeof(double) * (size_t)p->nb);
    if (!d) return fs_error_set(err, FS_ERR_NOMEM, "out of memory");
    for (int i = 0; i < p->nb; i++) d[i] = 2 * p->b[i].radius;
    for (int i = 1; i < p->nb; i++) /* the median body diameter: the solver's scale */
        for (int k = i; k > 0 && d[k] < d[k - 1]; k--) {
            double t = d[k];
            d[k] = d[k - 1];
            d[k - 1] = t;
        }
    double scale = d[p->nb / 2];
    free(d);
    double h = (opt && opt->thickness > 0 ? opt->thickness : 2e-3) * scale;
    double link_tol = (opt && opt->link_tol > 0 ? opt->link_tol : 1e-6) * scale;
    double ml, mp, mh;
    st = fs_concat_measure(p, fold->n, fold->origin, fold->frame, h, &ml, &mp, &mh, err);
    if (st != FS_OK) return st;
    fold->max_link = ml;
    fold->max_pen = mp;
    fold->scale = scale;
    /* Overlap: not the solver's thick-body model. Pieces of two rooms glued by a door lie back to
     * back along that wall beyond the door's patch (as the uncut rooms do), and once cut, the pieces
     * beside the patch share no door: the thick model counts their contact as penetration. So each
     * body is shrunk by FOLD_SHRINK about its centroid and every pair must then be apart (GJK):
     * faces, edges and corners that only touch pass, any crossing deeper than that fails. */
    int n = fold->n, bad_i = -1, bad_j = -1;
    double bad_phi = 0;
    fs_vec *sv = malloc(sizeof(fs_vec) * (size_t)p->nb * FS_CONCAT_MAX_VERTS);
    if (!sv) return fs_error_set(err, FS_ERR_NOMEM, "out of memory");
    for (int i = 0; i < p->nb; i++)
        for (int k = 0; k < p->b[i].nv; k++) {
            fs_vec x = fs_vzero();
            for (int c = 0; c < 3; c++) x.v[c] = p->b[i].c[c] + (1 - FOLD_SHRINK) * (p->b[i].v[k][c] - p->b[i].c[c]);
            sv[i * FS_CONCAT_MAX_VERTS + k] = fs_vadd(n, fold->origin[i], fs_mvmul(n, n, &fold->frame[i], x));
        }
    for (int i = 0; i < p->nb && bad_i < 0; i++)
        for (int j = i + 1; j < p->nb && bad_i < 0; j++) {
            fs_vec ci = fs_vzero(), cj = fs_vzero();
            for (int c = 0; c < 3; c++) {
                ci.v[c] = p->b[i].c[c];
                cj.v[c] = p->b[j].c[c];
            }
            ci = fs_vadd(n, fold->origin[i], fs_mvmul(n, n, &fold->frame[i], ci));
            cj = fs_vadd(n, fold->origin[j], fs_mvmul(n, n, &fold->frame[j], cj));
            if (fs_vdist(n, ci, cj) > p->b[i].radius + p->b[j].radius + 1e-9 * scale) continue;
            fs_vec u, wa, wb;
            double phi = fs_concat_signed_dist(n, p->b[i].nv, sv + i * FS_CONCAT_MAX_VERTS, p->b[j].nv, sv + j * FS_CONCAT_MAX_VERTS, &u,
                                               &wa, &wb);
            if (phi >= 0) {
                bad_i = i;
                bad_j = j;
                bad_phi = phi;
            }
        }
    free(sv);
    if (ml > link_tol || bad_i >= 0 || mh < 1) {
        if (bad_i >= 0)
            snprintf(fold->message, sizeof fold->message, "largest link %.3g (tolerance %.3g), %s and %s overlap by %.3g when shrunk by %g, smallest hinge %.3g deg",
                     ml, link_tol, p->b[bad_i].name, p->b[bad_j].name, bad_phi, FOLD_SHRINK, mh);
        else
            snprintf(fold->message, sizeof fold->message, "largest link %.3g (tolerance %.3g), smallest hinge %.3g deg", ml, link_tol, mh);
        return FS_OK;
    }
    fold->outcome = FS_CONCAT_OK;
    fold->dims_tried = 1;
    snprintf(fold->message, sizeof fold->message,
             "concatenated in %dD with 0 joint(s) by folding the cut loop (largest link %.3g; no overlap of the bodies shrunk by %g; "
             "smallest hinge %.3g deg; thick-model contact %.3g, walls back to back)",
             fold->n, ml, FOLD_SHRINK, mh, mp);
    return FS_OK;
}

/* Development along a breadth-first spanning tree of the door graph: G[r] takes r's local
 * coordinates into the chart of its tree's root (a door from a to b gives G[b] = G[a] * (b -> a
 * gluing)); parent (-1 for a root), the tree door into each room, its depth. queue: np ints. */
static void plan__develop(const fs_world *w, double (*G)[4][4], int *parent, int *pdoor, int *depth, int *queue)
{
    int np = w->npolytopes;
    for (int i = 0; i < np; i++) {
        parent[i] = -2;
        depth[i] = 0;
    }
    for (int root = 0; root < np; root++) {
        if (parent[root] != -2) continue;
        int qh = 0, qt = 0;
        parent[root] = -1;
        pdoor[root] = -1;
        fs_m4_identity(G[root]);
        queue[qt++] = root;
        while (qh < qt) {
            int a = queue[qh++];
            for (int i = 0; i < w->ndoors; i++) {
                const fs_door *d = &w->doors[i];
                if (d->from != a || d->to == a || parent[d->to] != -2) continue;
                int b = d->to;
                parent[b] = a;
                pdoor[b] = i;
                depth[b] = depth[a] + 1;
                cut__mul((const double(*)[4])G[a], (const double(*)[4])w->doors[d->twin].xform, G[b]);
                queue[qt++] = b;
            }
        }
    }
}

/* Does door i (one of each twin pair, not a room's door to itself) close a loop of the tree? */
static bool plan__closes_loop(const fs_world *w, const int *pdoor, int i)
{
    const fs_door *d = &w->doors[i];
    return d->twin >= i && d->from != d->to && pdoor[d->to] != i && pdoor[d->from] != d->twin;
}

/* The holonomy of the loop that door i closes: room b developed through the door from a, against
 * its tree chart, H = G_a T_{b->a} G_b^-1 (chart coordinates). */
static void plan__holonomy(const fs_world *w, const double (*G)[4][4], int i, double H[4][4])
{
    const fs_door *d = &w->doors[i];
    double Gb2[4][4], Gbi[4][4];
    cut__mul(G[d->from], (const double(*)[4])w->doors[d->twin].xform, Gb2);
    cut__inv(G[d->to], Gbi);
    cut__mul((const double(*)[4])Gb2, (const double(*)[4])Gbi, H);
}

/* The rooms of the loop closed by a door from a to b: a up to the common ancestor, then b up to
 * it, in order round the loop; returns the count. left, right: scratch of np ints. */
static int plan__loop_rooms(int a, int b, const int *parent, const int *depth, int *left, int *right, int *cyc)
{
    int x = a, y = b, nl = 0, nr = 0, nc = 0;
    while (x != y) {
        if (depth[x] >= depth[y]) {
            left[nl++] = x;
            x = parent[x];
        } else {
            right[nr++] = y;
            y = parent[y];
        }
    }
    for (int k = 0; k < nl; k++) cyc[nc++] = left[k];
    cyc[nc++] = x;
    for (int k = nr - 1; k >= 0; k--) cyc[nc++] = right[k];
    return nc;
}

/* The holonomy H as a rigid motion: det, rotation angle and axis, a point of the axis line, the
 * translation and its part along the axis (fs_concat_loop's fields but door, nrooms, axis_meets_rooms). */
static void plan__rotation(const double H[4][4], fs_concat_loop *L)
{
    double R[3][3];
    for (int r = 0; r < 3; r++) {
        L->t[r] = H[r][3];
        for (int c = 0; c < 3; c++) R[r][c] = H[r][c];
    }
    L->det = R[0][0] * (R[1][1] * R[2][2] - R[1][2] * R[2][1]) - R[0][1] * (R[1][0] * R[2][2] - R[1][2] * R[2][0]) +
             R[0][2] * (R[1][0] * R[2][1] - R[1][1] * R[2][0]);
    double tr = R[0][0] + R[1][1] + R[2][2], sgn = L->det < 0 ? -1 : 1;
    /* a reflection's rotation part is -R's: classify by R' = sgn R */
    double Rp[3][3];
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) Rp[r][c] = sgn * R[r][c];
    tr *= sgn;
    L->angle_deg = acos(fmax(-1, fmin(1, (tr - 1) / 2))) * 180 / M_PI;
    if (L->angle_deg > 1e-6) {
        /* the axis: the largest column of R' + R'^T + (1 - tr) I = 2 (1 - cos a) u u^T, signed so that
         * the angle is in [0, 180] */
        double best = -1;
        for (int c = 0; c < 3; c++) {
            double v[3], l;
            for (int r = 0; r < 3; r++) v[r] = Rp[r][c] + Rp[c][r] + (r == c) * (1 - tr);
            l = fs_v3_dot(v, v);
            if (l > best) {
                best = l;
                for (int r = 0; r < 3; r++) L->axis[r] = v[r] / sqrt(l);
            }
        }
        double s[3] = { Rp[2][1] - Rp[1][2], Rp[0][2] - Rp[2][0], Rp[1][0] - Rp[0][1] };
        if (fs_v3_dot(s, L->axis) < 0)
            for (int r = 0; r < 3; r++) L->axis[r] = -L->axis[r];
        L->t_along = fs_v3_dot(L->t, L->axis);
        /* a point of the axis line (a pure rotation's fixed line): (I - R') p = t - t_along u on
         * the plane across u, solved in an orthonormal basis e1, e2 of it */
        double e1[3], e2[3], a[3] = { 1, 0, 0 };
        if (fabs(L->axis[0]) > 0.8) a[0] = 0, a[1] = 1;
        fs_v3_cross(L->axis, a, e1);
        fs_v3_normalize(e1);
        fs_v3_cross(L->axis, e1, e2);
        double M[2][2], rhs[2], tp[3];
        for (int r = 0; r < 3; r++) tp[r] = L->t[r] - L->t_along * L->axis[r];
        const double *E[2] = { e1, e2 };
        for (int r = 0; r < 2; r++) {
            rhs[r] = fs_v3_dot(E[r], tp);
            for (int c = 0; c < 2; c++) {
                double Re[3];
                for (int k = 0; k < 3; k++) Re[k] = E[c][k] - (Rp[k][0] * E[c][0] + Rp[k][1] * E[c][1] + Rp[k][2] * E[c][2]);
                M[r][c] = fs_v3_dot(E[r], Re);
            }
        }
        double det = M[0][0] * M[1][1] - M[0][1] * M[1][0];
        if (fabs(det) > 1e-12) {
            double x0 = (rhs[0] * M[1][1] - rhs[1] * M[0][1]) / det, x1 = (M[0][0] * rhs[1] - M[1][0] * rhs[0]) / det;
            for (int k = 0; k < 3; k++) L->axis_point[k] = x0 * e1[k] + x1 * e2[k];
        }
    }
}

int fs_concat_loops(const fs_world *w, fs_concat_loop *out, int max)
{
    int np = w->npolytopes, cnt = 0;
    if (w->m != 3 || np < 1) return 0;
    double(*G)[4][4] = malloc(sizeof *G * (size_t)np);
    int *ints = malloc(sizeof(int) * (size_t)np * 7);
    if (!G || !ints) {
        free(G);
        free(ints);
        return -1;
    }
    int *parent = ints, *pdoor = ints + np, *depth = ints + 2 * np, *queue = ints + 3 * np, *left = ints + 4 * np,
        *right = ints + 5 * np, *cyc = ints + 6 * np;
    plan__develop(w, G, parent, pdoor, depth, queue);
    for (int i = 0; i < w->ndoors; i++) {
        if (!plan__closes_loop(w, pdoor, i)) continue;
        if (cnt == max) {
            cnt++;
            continue;
        }
        fs_concat_loop *L = &out[cnt++];
        memset(L, 0, sizeof *L);
        L->door = i;
        double H[4][4];
        plan__holonomy(w, (const double(*)[4][4])G, i, H);
        plan__rotation((const double(*)[4])H, L);
        int nc = plan__loop_rooms(w->doors[i].from, w->doors[i].to, parent, depth, left, right, cyc);
        L->nrooms = nc;
        /* does the axis line meet a room of the loop (a cone singularity along it)? Clip the line
         * by every room's facet planes, taken into the chart */
        for (int k = 0; k < nc && L->angle_deg > 1e-6 && !L->axis_meets_rooms; k++) {
            const fs_polytope *Q = &w->polytopes[cyc[k]];
            double Gi[4][4], t0 = -INFINITY, t1 = INFINITY, q[3], u[3];
            cut__inv((const double(*)[4])G[cyc[k]], Gi);
            fs_m4_point((const double(*)[4])Gi, L->axis_point, q);
            for (int r = 0; r < 3; r++) u[r] = Gi[r][0] * L->axis[0] + Gi[r][1] * L->axis[1] + Gi[r][2] * L->axis[2];
            double ext = 0;
            for (int v = 0; v < Q->nverts; v++) ext = fmax(ext, fabs(Q->verts[v][0]) + fabs(Q->verts[v][1]) + fabs(Q->verts[v][2]));
            ext = 1e-9 * (1 + ext);
            bool empty = false;
            for (int f = 0; f < Q->nfacets && !empty; f++) {
                const fs_facet *F = &Q->facets[f];
                double nu = fs_v3_dot(F->normal, u), rest = F->offset + ext - fs_v3_dot(F->normal, q);
                if (fabs(nu) < 1e-12) empty = rest < 0;
                else if (nu > 0) t1 = fmin(t1, rest / nu);
                else t0 = fmax(t0, rest / nu);
            }
            L->axis_meets_rooms = !empty && t0 <= t1;
        }
    }
    free(G);
    free(ints);
    return cnt;
}

typedef struct plan__cand {
    int N, spread;
    int pos[PLAN_MAX_CUTS];
} plan__cand;

static int plan__cand_cmp(const void *a, const void *b)
{
    const plan__cand *x = a, *y = b;
    if (x->N != y->N) return x->N - y->N;
    return x->spread - y->spread;
}

/* Sets of cut places round a loop of PLAN_SAMPLES samples (hard: never; soft: door patches;
 * walk: the guides' walks), best first; returns the count. */
static int plan__candidates(const unsigned char *hard, const unsigned char *soft, const unsigned char *walk, plan__cand *cand)
{
    /* candidates: N = 3..PLAN_MAX_CUTS cuts near the equal division, each moved up to a whole arc
     * to a clear place, every arc under 45% of the circumference (a closed polygon needs each side
     * shorter than the rest together), first clear of door patches too; tried fewest cuts and most
     * even first, each checked by measuring its fold as the solver would */
    int ncand = 0;
    /* pass 0 clear of door patches and the guides' walks, pass 1 of the walks, pass 2 neither */
    for (int pass = 0; pass < 3; pass++) {
        int first = ncand;
        for (int N = 3; N <= PLAN_MAX_CUTS; N++)
            for (int s0 = 0; s0 < PLAN_SAMPLES / N; s0 += PLAN_SAMPLES / 256)
                for (int mv = 0; mv < 3; mv++) { /* move to the nearest, the nearest below, the nearest above */
                    plan__cand c = { .N = N };
                    bool ok = true;
                    for (int j = 0; j < N && ok; j++) {
                        int target = s0 + j * PLAN_SAMPLES / N, found = -1;
                        for (int off = 0; off <= PLAN_SAMPLES / N && found < 0; off++)
                            for (int sg = -1; sg <= 1 && found < 0; sg += 2) {
                                if ((mv == 1 && sg > 0 && off) || (mv == 2 && sg < 0 && off)) continue;
                                int q = ((target + sg * off) % PLAN_SAMPLES + PLAN_SAMPLES) % PLAN_SAMPLES;
                                if (!hard[q] && (pass >= 1 || !soft[q]) && (pass >= 2 || !walk[q])) found = q;
                            }
                        ok = found >= 0;
                        c.pos[j] = found;
                    }
                    if (!ok) continue;
                    for (int j = 1; j < N; j++)
                        for (int z = j; z > 0 && c.pos[z] < c.pos[z - 1]; z--) {
                            int t = c.pos[z];
                            c.pos[z] = c.pos[z - 1];
                            c.pos[z - 1] = t;
                        }
                    int gmax = 0, gmin = PLAN_SAMPLES;
                    for (int j = 0; j < N; j++) {
                        int g = j + 1 < N ? c.pos[j + 1] - c.pos[j] : c.pos[0] + PLAN_SAMPLES - c.pos[j];
                        gmax = g > gmax ? g : gmax;
                        gmin = g < gmin ? g : gmin;
                    }
                    if (gmin < PLAN_SAMPLES / 50 || gmax > 0.45 * PLAN_SAMPLES) continue;
                    c.spread = gmax - gmin;
                    bool dup = false;
                    for (int i = 0; i < ncand && !dup; i++) dup = cand[i].N == N && !memcmp(cand[i].pos, c.pos, sizeof(int) * (size_t)N);
                    if (!dup && ncand < PLAN_MAX_CANDS) cand[ncand++] = c;
                }
        qsort(cand + first, (size_t)(ncand - first), sizeof *cand, plan__cand_cmp);
    }
    return ncand;
}

/* Cuts a world for one set of planes (cut: their coordinates round the loop) and builds its fold. */
typedef fs_status (*plan__apply_fn)(void *ctx, int N, const double *cut, fs_world **out, int *ncuts, fs_concat_result *fold,
                                    char *log, size_t log_size, fs_error *err);

/* Each set of planes in turn (cand, best first, at most PLAN_MAX_TRIES): cut, fold, measured as the
 * solver accepts (cc_fold_check); the first whose fold passes is the result, else the first that
 * could be cut. Sample s of the loop is at start + (s + 0.5) span / PLAN_SAMPLES. log: len
 * characters written so far; what/why name the planes in it. */
static fs_status plan__try_sets(const fs_concat_options *opt, const plan__cand *cand, int ncand, const unsigned char *walk,
                                double start, double span, const char *what, const char *why, plan__apply_fn apply, void *ctx,
                                fs_world **out, int *ncuts, fs_concat_result *fold, char *log, size_t len, size_t log_size,
                                fs_error *err)
{
    for (int ci = 0, tried = 0; ci < ncand && tried < PLAN_MAX_TRIES; ci++, tried++) {
        double cut[PLAN_MAX_CUTS];
        for (int j = 0; j < cand[ci].N; j++) cut[j] = start + (cand[ci].pos[j] + 0.5) * span / PLAN_SAMPLES;
        char plog[400];
        snprintf(plog, sizeof plog, "; %d planes %s:", cand[ci].N, what);
        fs_world *cw = NULL;
        int nk = 0;
        fs_concat_result f2;
        fs_error e2 = { 0 };
        fs_status s2 = apply(ctx, cand[ci].N, cut, &cw, &nk, &f2, plog, sizeof plog, &e2);
        if (s2 == FS_ERR_NOMEM) return fs_error_set(err, s2, "%s", e2.msg);
        if (s2 != FS_OK) continue; /* this set of planes cannot cut (an object on one): the next */
        fs_concat_problem *cp = NULL;
        s2 = cc_fold_check(cw, opt, &f2, &cp, err);
        fs_concat_problem_destroy(cp);
        if (s2 != FS_OK) {
            fs_world_destroy(cw);
            fs_concat_result_free(&f2);
            return s2;
        }
        bool better = !*out || (fold->outcome != FS_CONCAT_OK && f2.outcome == FS_CONCAT_OK);
        if (better) {
            fs_world_destroy(*out);
            fs_concat_result_free(fold);
            *out = cw;
            *fold = f2;
            *ncuts = nk;
            bool crosses = false;
            for (int j = 0; j < cand[ci].N; j++) crosses |= walk[cand[ci].pos[j]] != 0;
            if (log && len + 1 < log_size)
                snprintf(log + len, log_size - len, "%s (%s)%s", plog, why,
                         crosses ? "; no set of planes clear of the guides' walks: these cross them" : "");
        } else {
            fs_world_destroy(cw);
            fs_concat_result_free(&f2);
        }
        if (fold->outcome == FS_CONCAT_OK) break;
    }
    return FS_OK;
}

static fs_status plan__apply_cylinder(void *ctx, int N, const double *cut, fs_world **out, int *ncuts, fs_concat_result *fold,
                                      char *log, size_t log_size, fs_error *err)
{
    return plan__apply(ctx, N, cut, out, ncuts, fold, log, log_size, err);
}

/* ---- loops round an edge: a cone ---- */

/* A loop whose holonomy is a rotation by 2 pi - alpha about a line along an edge of its rooms
 * (no translation along it) closes a cone of angle alpha round that edge: the rooms are wedges
 * of it. A cone of angle alpha < 2 pi embeds in R^3 as a pyramid over a convex spherical polygon
 * whose sides are the wedges' angles, when every wedge is less than the rest together; two
 * 90-degree rooms round one edge (180 degrees) are not, and no rigid placement in any dimension
 * separates them (each must fill the same quarter of the other's space). Cut by planes through
 * the axis, the wedges are smaller and the pyramid, times the axis line, is an explicit embedding
 * in R^4, as the cylinder's polygon is for a translation. */
typedef struct cone {
    double a[3], p0[3], e1[3], e2[3]; /* axis, a point of it, a basis across it (chart) */
    double phi0, alpha;               /* the loop's angles: [phi0, phi0 + alpha] */
    int nc, cyc[FS_MAX_POLYTOPES];
    double lo[FS_MAX_POLYTOPES], hi[FS_MAX_POLYTOPES], shift[FS_MAX_POLYTOPES]; /* per loop room: its angles, and the turn added to atan2's */
} cone;

/* The angle round the axis of chart point X (unwrapped near `near`); false on the axis. */
static bool cone__angle(const cone *C, const double X[3], double near, double tol, double *phi)
{
    double d[3] = { X[0] - C->p0[0], X[1] - C->p0[1], X[2] - C->p0[2] };
    double x1 = fs_v3_dot(d, C->e1), x2 = fs_v3_dot(d, C->e2);
    if (x1 * x1 + x2 * x2 < tol * tol) return false;
    double f = atan2(x2, x1);
    *phi = f + 2 * M_PI * round((near - f) / (2 * M_PI));
    return true;
}

/* The cone of the loop that door i closes, when it is one (see above). */
static bool cone__of(const fs_world *w, const double (*G)[4][4], const int *parent, const int *depth, int *left, int *right,
                     int i, cone *C)
{
    double H[4][4];
    fs_concat_loop L;
    memset(&L, 0, sizeof L);
    plan__holonomy(w, G, i, H);
    plan__rotation((const double(*)[4])H, &L);
    double ext = 0;
    for (int r = 0; r < w->npolytopes; r++)
        for (int v = 0; v < w->polytopes[r].nverts; v++)
            for (int k = 0; k < 3; k++) ext = fmax(ext, fabs(w->polytopes[r].verts[v][k]));
    double tol = 1e-9 * (1 + ext);
    if (L.det < 0 || L.angle_deg < 1e-6 || fabs(L.t_along) > 1e-6 * (1 + ext)) return false; /* no turn, or a screw */
    memcpy(C->a, L.axis, sizeof C->a);
    memcpy(C->p0, L.axis_point, sizeof C->p0);
    double ref[3] = { 1, 0, 0 };
    if (fabs(C->a[0]) > 0.8) ref[0] = 0, ref[1] = 1;
    fs_v3_cross(C->a, ref, C->e1);
    fs_v3_normalize(C->e1);
    fs_v3_cross(C->a, C->e1, C->e2);
    C->nc = plan__loop_rooms(w->doors[i].from, w->doors[i].to, parent, depth, left, right, C->cyc);
    double prev = 0;
    for (int k = 0; k < C->nc; k++) {
        const fs_polytope *Q = &w->polytopes[C->cyc[k]];
        double X[3], mid;
        fs_m4_point(G[C->cyc[k]], Q->centroid, X);
        if (!cone__angle(C, X, k ? prev : 0, tol, &mid)) return false; /* the axis through a room */
        C->lo[k] = INFINITY;
        C->hi[k] = -INFINITY;
        for (int v = 0; v < Q->nverts; v++) {
            double phi;
            fs_m4_point(G[C->cyc[k]], Q->verts[v], X);
            if (!cone__angle(C, X, mid, 1e-6 * (1 + ext), &phi)) continue;
            C->lo[k] = fmin(C->lo[k], phi);
            C->hi[k] = fmax(C->hi[k], phi);
        }
        if (!(C->hi[k] - C->lo[k] < M_PI - 1e-9)) return false; /* a room round the axis, not a wedge of it */
        C->shift[k] = mid;
        prev = mid;
    }
    double lo = INFINITY, hi = -INFINITY;
    for (int k = 0; k < C->nc; k++) {
        lo = fmin(lo, C->lo[k]);
        hi = fmax(hi, C->hi[k]);
    }
    C->phi0 = lo;
    C->alpha = hi - lo;
    /* the wedges fill the cone once round: its angle and the holonomy's turn add up to 2 pi */
    return C->alpha < 2 * M_PI - 1e-6 && fabs(2 * M_PI - C->alpha - L.angle_deg * M_PI / 180) < 1e-6;
}

/* The plane through the axis at chart angle c, in the local coordinates of loop room r. */
static void cone__plane(const cone *C, const double (*G)[4][4], int r, double c, double ln[3], double *xl)
{
    double n[3], t[3] = { G[r][0][3], G[r][1][3], G[r][2][3] };
    for (int k = 0; k < 3; k++) n[k] = -sin(c) * C->e1[k] + cos(c) * C->e2[k];
    for (int k = 0; k < 3; k++) ln[k] = G[r][0][k] * n[0] + G[r][1][k] * n[1] + G[r][2][k] * n[2];
    *xl = fs_v3_dot(n, C->p0) - fs_v3_dot(n, t);
}

/* Cut the loop rooms by the planes through the axis at angles cut[0..N-1] (ascending in
 * [phi0, phi0 + alpha)) and fold the result: wedge j (between cut j and j + 1, the last one across
 * the loop's own door) onto the face of a pyramid in R^3 between rays r_j and r_j+1, the axis onto
 * e4. */
static fs_status cone__apply(const fs_world *w, const double (*G)[4][4], const cone *C, int N, const double *cut,
                             fs_world **out, int *ncuts, fs_concat_result *fold, char *log, size_t log_size, fs_error *err)
{
    int np = w->npolytopes;
    *out = NULL;
    *ncuts = 0;
    memset(fold, 0, sizeof *fold);
    int *orig = malloc(sizeof(int) * (size_t)(np + PLAN_MAX_CUTS * C->nc + 1));
    if (!orig) return fs_error_set(err, FS_ERR_NOMEM, "out of memory");
    for (int i = 0; i < np; i++) orig[i] = i;
    int ncur = np, most = 0;
    fs_world *cur = NULL;
    fs_status st = FS_OK;
    size_t len = log && log_size ? strlen(log) : 0;
    for (int k = 0; k < C->nc; k++) {
        int r = C->cyc[k], pieces = 1;
        for (int j = 0; j < N; j++) {
            if (cut[j] <= C->lo[k] || cut[j] >= C->hi[k]) continue;
            double ln[3], xl;
            cone__plane(C, G, r, cut[j], ln, &xl);
            bool cut_one = false; /* the piece whose wedge holds the angle */
            if ((st = plan__cut_room_in(w, &cur, orig, &ncur, r, ln, xl, 1e-6 * (1 + fabs(xl)), &cut_one, err)) != FS_OK) goto fail;
            pieces += cut_one;
            *ncuts += cut_one;
        }
        most = pieces - 1 > most ? pieces - 1 : most;
        if (pieces > 1 && log && len + 1 < log_size)
            len += (size_t)snprintf(log + len, log_size - len, "%s %s cut in %d", *ncuts > pieces - 1 ? "," : "", w->polytopes[r].name, pieces);
    }
    if (!cur) goto fail;
    cc_cut_budget(cur, w->render.max_crossings, most);
    /* the pyramid: rays on a circular cone at the corners of the polygon whose chords are the
     * wedges' 2 sin(theta / 2), inscribed in a circle of radius sin(half-angle) */
    double th[PLAN_MAX_CUTS], L[PLAN_MAX_CUTS], q[PLAN_MAX_CUTS][2], ray[PLAN_MAX_CUTS][3], side[PLAN_MAX_CUTS][3];
    for (int j = 0; j < N; j++) {
        th[j] = j + 1 < N ? cut[j + 1] - cut[j] : cut[0] + C->alpha - cut[j];
        L[j] = 2 * sin(th[j] / 2);
    }
    cut__polygon(N, L, q);
    double rho = sqrt(q[0][0] * q[0][0] + q[0][1] * q[0][1]);
    if (!(rho < 1)) {
        st = fs_error_set(err, FS_ERR_GEOMETRY, "cone: no pyramid with these wedges");
        goto fail;
    }
    for (int j = 0; j < N; j++) {
        ray[j][0] = q[j][0];
        ray[j][1] = q[j][1];
        ray[j][2] = sqrt(1 - rho * rho);
    }
    for (int j = 0; j < N; j++) {
        const double *r0 = ray[j], *r1 = ray[(j + 1) % N];
        double c = fs_v3_dot(r0, r1);
        for (int k = 0; k < 3; k++) side[j][k] = r1[k] - c * r0[k];
        fs_v3_normalize(side[j]);
    }
    int nb = cur->npolytopes, n = 4;
    if ((st = plan__fold_start(fold, nb, n, err)) != FS_OK) goto fail;
    for (int i = 0; i < nb; i++) {
        int r = orig[i], k = 0;
        while (k < C->nc && C->cyc[k] != r) k++;
        double K[4][3]; /* chart vectors -> R^4 */
        int j = -1;
        double base = 0;
        if (k < C->nc) {
            double X[3], phi = 0;
            fs_m4_point(G[r], cur->polytopes[i].centroid, X);
            cone__angle(C, X, C->shift[k], 0, &phi);
            for (int z = 0; z < N; z++)
                if (cut[z] <= phi) j = z;
            base = j >= 0 ? cut[j] : cut[N - 1] - C->alpha; /* below the first cut: the last wedge, across the loop's door */
            if (j < 0) j = N - 1;
        }
        for (int c = 0; c < 3; c++) {
            double e[3] = { c == 0, c == 1, c == 2 }, y1, y2, s;
            if (j < 0) { /* a room off the loop stays where the chart has it, out in e4 = 0: not expected */
                for (int d = 0; d < 4; d++) K[d][c] = d < 3 ? e[d] : 0;
                continue;
            }
            double x1 = fs_v3_dot(e, C->e1), x2 = fs_v3_dot(e, C->e2);
            s = fs_v3_dot(e, C->a);
            y1 = cos(base) * x1 + sin(base) * x2;
            y2 = -sin(base) * x1 + cos(base) * x2;
            for (int d = 0; d < 3; d++) K[d][c] = y1 * ray[j][d] + y2 * side[j][d];
            K[3][c] = s;
        }
        double t[3] = { G[r][0][3] - C->p0[0], G[r][1][3] - C->p0[1], G[r][2][3] - C->p0[2] };
        fs_vec org = fs_vzero();
        fs_mat F = fs_mzero();
        for (int d = 0; d < 4; d++) {
            org.v[d] = K[d][0] * t[0] + K[d][1] * t[1] + K[d][2] * t[2];
            for (int c = 0; c < 3; c++) F.m[d][c] = K[d][0] * G[r][0][c] + K[d][1] * G[r][1][c] + K[d][2] * G[r][2][c];
        }
        if (j >= 0) { /* the normal: across the pyramid's face */
            double nrm[3];
            fs_v3_cross(ray[j], side[j], nrm);
            for (int d = 0; d < 3; d++) F.m[d][3] = nrm[d];
        } else F.m[3][3] = 1;
        plan__fold_pose(fold, i, n, org, F);
    }
fail:
    return plan__fold_end(st, orig, cur, out, fold, ncuts);
}

typedef struct cone__ctx {
    const fs_world *w;
    const double (*G)[4][4];
    const cone *C;
} cone__ctx;

static fs_status cone__apply_fn(void *ctx, int N, const double *cut, fs_world **out, int *ncuts, fs_concat_result *fold,
                                char *log, size_t log_size, fs_error *err)
{
    const cone__ctx *x = ctx;
    return cone__apply(x->w, x->G, x->C, N, cut, out, ncuts, fold, log, log_size, err);
}

/* The planner's case of a cone (fs_concat_plan_loop_cuts, when no loop is a translation): the first
 * loop that closes one round an edge; its wedges cut by 3 to 6 planes through the axis, every wedge
 * under 45% of the cone's angle, clear of objects, lights, the camera and slivers, where possible
 * of door patches and the guides' walks; the first set whose fold passes is the result. */
static fs_status cone__plan(const fs_world *w, const fs_concat_options *opt, const double (*G)[4][4], const int *parent,
                            const int *pdoor, const int *depth, int *left, int *right, unsigned char *hard, unsigned char *soft,
                            unsigned char *walk, plan__cand *cand, fs_world **out, int *ncuts, fs_concat_result *fold, char *log,
                            size_t log_size, fs_error *err)
{
    cone *C = malloc(sizeof *C);
    if (!C) return fs_error_set(err, FS_ERR_NOMEM, "out of memory");
    int door = -1;
    for (int i = 0; i < w->ndoors && door < 0; i++)
        if (plan__closes_loop(w, pdoor, i) && cone__of(w, G, parent, depth, left, right, i, C)) door = i;
    fs_status st = FS_OK;
    if (door < 0) goto done;
    double ext = 0;
    for (int k = 0; k < C->nc; k++)
        for (int v = 0; v < w->polytopes[C->cyc[k]].nverts; v++)
            for (int c = 0; c < 3; c++) ext = fmax(ext, fabs(w->polytopes[C->cyc[k]].verts[v][c]));
    const double clear = 0.01 * ext; /* clearance of objects, lights and the camera */
    memset(hard, 0, PLAN_SAMPLES);
    memset(soft, 0, PLAN_SAMPLES);
    memset(walk, 0, PLAN_SAMPLES);
    for (int s = 0; s < PLAN_SAMPLES; s++) {
        double c = C->phi0 + (s + 0.5) * C->alpha / PLAN_SAMPLES;
        for (int k = 0; k < C->nc; k++) {
            int r = C->cyc[k];
            if (c <= C->lo[k] || c >= C->hi[k]) continue;
            double span = C->hi[k] - C->lo[k], ln[3], xl;
            if (c < C->lo[k] + 0.08 * span || c > C->hi[k] - 0.08 * span) hard[s] = 1; /* a sliver wedge */
            cone__plane(C, G, r, c, ln, &xl);
            for (int i = 0; i < w->nobjects; i++) {
                const fs_object *ob = &w->objects[i];
                if (ob->polytope != r) continue;
                double a, b;
                cut__object_extent(w, ob, ln, &a, &b);
                if (xl > a - clear && xl < b + clear) hard[s] = 1;
            }
            for (int i = 0; i < w->nlights; i++)
                if (w->lights[i].polytope == r && fabs(fs_v3_dot(ln, w->lights[i].pos) - xl) < clear) hard[s] = 1;
            if (w->camera.polytope == r && fabs(fs_v3_dot(ln, w->camera.pos) - xl) < clear) hard[s] = 1;
            for (int i = 0; i < w->ndoors; i++) {
                const fs_door *d = &w->doors[i];
                if (d->from != r) continue;
                double a = INFINITY, b = -INFINITY;
                for (int q = 0; q < d->npatch; q++) {
                    double v = fs_v3_dot(ln, d->patch[q]);
                    a = fmin(a, v);
                    b = fmax(b, v);
                }
                if (xl > a - clear && xl < b + clear) soft[s] = 1;
            }
            if (cc_keepout_near(w, r, opt, ln, xl, NULL)) walk[s] = 1;
        }
    }
    int ncand = plan__candidates(hard, soft, walk, cand);
    size_t len = 0;
    const fs_door *dd = &w->doors[door];
    if (log && log_size)
        len += (size_t)snprintf(log, log_size,
                                "loop through %s-%s: holonomy a rotation by %.4g deg about an edge of its rooms, a cone of %.4g deg round it",
                                w->polytopes[dd->from].name, w->polytopes[dd->to].name, 360 - C->alpha * 180 / M_PI, C->alpha * 180 / M_PI);
    if (!ncand && log && len + 1 < log_size)
        snprintf(log + len, log_size - len, "; no 3 to %d planes through its axis clear of objects, lights and the camera", PLAN_MAX_CUTS);
    cone__ctx cx = { w, G, C };
    st = plan__try_sets(opt, cand, ncand, walk, C->phi0, C->alpha, "through its axis", "radial planes: the wedges fold into a pyramid",
                        cone__apply_fn, &cx, out, ncuts, fold, log, len, log_size, err);
done:
    free(C);
    return st;
}

fs_status fs_concat_plan_loop_cuts(const fs_world *w, const fs_concat_options *opt, fs_world **out, int *ncuts,
                                   fs_concat_result *fold, char *log, size_t log_size, fs_error *err)
{
    *out = NULL;
    *ncuts = 0;
    memset(fold, 0, sizeof *fold);
    fold->outcome = FS_CONCAT_FAILED;
    if (log && log_size) log[0] = 0;
    int np = w->npolytopes;
    if (w->m != 3 || np < 2) return FS_OK;
    plan P = { .w = w, .loop_door = -1 };
    P.G = calloc((size_t)np, sizeof *P.G);
    int *parent = malloc(sizeof(int) * (size_t)np), *pdoor = malloc(sizeof(int) * (size_t)np);
    int *queue = malloc(sizeof(int) * (size_t)np), *depth = calloc((size_t)np, sizeof(int));
    int *left = malloc(sizeof(int) * (size_t)np), *right = malloc(sizeof(int) * (size_t)np);
    P.cyc = malloc(sizeof(int) * (size_t)np);
    P.lo = malloc(sizeof(double) * (size_t)np);
    P.hi = malloc(sizeof(double) * (size_t)np);
    P.lt = malloc(sizeof(double) * (size_t)np);
    P.ln = malloc(sizeof(double[3]) * (size_t)np);
    unsigned char *hard = calloc(PLAN_SAMPLES, 1), *soft = calloc(PLAN_SAMPLES, 1), *walk = calloc(PLAN_SAMPLES, 1);
    plan__cand *cand = malloc(sizeof(plan__cand) * PLAN_MAX_CANDS);
    fs_concat_problem *up = NULL;
    cc_touch *touch = NULL;
    fs_status st = FS_OK;
    if (!P.G || !parent || !pdoor || !queue || !depth || !left || !right || !P.cyc || !P.lo || !P.hi || !P.lt || !P.ln || !hard ||
        !soft || !walk || !cand) {
        st = fs_error_set(err, FS_ERR_NOMEM, "out of memory");
        goto done;
    }
    plan__develop(w, P.G, parent, pdoor, depth, queue);
    /* the loops: each door pair outside the tree; the first whose holonomy is a translation
     * oblique to some room of the loop (a loop along a room axis is the box cuts' case) */
    for (int i = 0; i < w->ndoors && P.loop_door < 0; i++) {
        const fs_door *d = &w->doors[i];
        int a = d->from, b = d->to;
        if (!plan__closes_loop(w, pdoor, i)) continue;
        double H[4][4];
        plan__holonomy(w, (const double(*)[4][4])P.G, i, H);
        double lin = 0;
        for (int r = 0; r < 3; r++)
            for (int c = 0; c < 3; c++) lin = fmax(lin, fabs(H[r][c] - (r == c)));
        double t[3] = { H[0][3], H[1][3], H[2][3] }, tl = sqrt(fs_v3_dot(t, t));
        if (lin > 1e-6 || tl < 1e-6) continue; /* a rotation (or no) holonomy: not a cylinder */
        P.nc = plan__loop_rooms(a, b, parent, depth, left, right, P.cyc);
        bool oblique = false;
        for (int k = 0; k < P.nc; k++) {
            int r = P.cyc[k];
            double big = 0;
            for (int c = 0; c < 3; c++) /* the direction in r's local axes */
                big = fmax(big, fabs((P.G[r][0][c] * t[0] + P.G[r][1][c] * t[1] + P.G[r][2][c] * t[2]) / tl));
            oblique |= big < 1 - 1e-6;
        }
        if (!oblique) continue;
        P.loop_door = i;
        P.T = tl;
        for (int k = 0; k < 3; k++) {
            P.uh[k] = t[k] / tl;
            P.tv[k] = t[k];
        }
    }
    if (P.loop_door < 0) { /* no cylinder: a cone round an edge? */
        st = cone__plan(w, opt, (const double(*)[4][4])P.G, parent, pdoor, depth, left, right, hard, soft, walk, cand, out, ncuts,
                        fold, log, log_size, err);
        goto done;
    }
    /* the points where the gluing makes a third room meet a door's facet (two rooms on adjacent
     * walls of a third share its corner edge): a cut between such a point and the door's patch
     * leaves it on a piece that no longer touches by construction, and the fold would press it
     * onto the third room, so those stretches are not cut */
    if ((st = fs_concat_problem_from_world(w, &up, err)) != FS_OK) goto done;
    touch = cc_touch_create(up);
    double T = P.T;
    for (int k = 0; k < P.nc; k++) {
        int r = P.cyc[k];
        for (int c = 0; c < 3; c++) P.ln[k][c] = P.G[r][0][c] * P.uh[0] + P.G[r][1][c] * P.uh[1] + P.G[r][2][c] * P.uh[2];
        P.lt[k] = P.G[r][0][3] * P.uh[0] + P.G[r][1][3] * P.uh[1] + P.G[r][2][3] * P.uh[2];
        P.lo[k] = INFINITY;
        P.hi[k] = -INFINITY;
        for (int v = 0; v < w->polytopes[r].nverts; v++) {
            double x = fs_v3_dot(P.ln[k], w->polytopes[r].verts[v]) + P.lt[k];
            P.lo[k] = fmin(P.lo[k], x);
            P.hi[k] = fmax(P.hi[k], x);
        }
    }
    const double clear = 0.01 * T; /* clearance of objects, lights and the camera */
    for (int s = 0; s < PLAN_SAMPLES; s++) {
        double c = (s + 0.5) * T / PLAN_SAMPLES;
        for (int k = 0; k < P.nc; k++) {
            int r = P.cyc[k];
            double sliver = 0.08 * (P.hi[k] - P.lo[k]);
            for (int z = (int)floor((P.lo[k] - c) / T) - 1; z <= (int)ceil((P.hi[k] - c) / T) + 1; z++) {
                double x = c + z * T;
                if (x <= P.lo[k] || x >= P.hi[k]) continue;
                if (x < P.lo[k] + sliver || x > P.hi[k] - sliver) hard[s] = 1; /* a sliver piece */
                double xl = x - P.lt[k];                                       /* the offset in r's local coordinates */
                for (int i = 0; i < w->nobjects; i++) {
                    const fs_object *ob = &w->objects[i];
                    if (ob->polytope != r) continue;
                    double a, b;
                    cut__object_extent(w, ob, P.ln[k], &a, &b);
                    if (xl > a - clear && xl < b + clear) hard[s] = 1;
                }
                for (int i = 0; i < w->nlights; i++)
                    if (w->lights[i].polytope == r && fabs(fs_v3_dot(P.ln[k], w->lights[i].pos) - xl) < clear) hard[s] = 1;
                if (w->camera.polytope == r && fabs(fs_v3_dot(P.ln[k], w->camera.pos) - xl) < clear) hard[s] = 1;
                if (cc_keepout_near(w, r, opt, P.ln[k], xl, NULL)) walk[s] = 1; /* a guide walks through here */
                for (int i = 0; i < w->ndoors; i++) {
                    const fs_door *d = &w->doors[i];
                    if (d->from != r) continue;
                    double a = INFINITY, b = -INFINITY;
                    for (int q = 0; q < d->npatch; q++) {
                        double v = fs_v3_dot(P.ln[k], d->patch[q]);
                        a = fmin(a, v);
                        b = fmax(b, v);
                    }
                    if (xl > a - clear && xl < b + clear) soft[s] = 1;
                    /* the patch and the facet's points shared with a third room stay together */
                    const fs_facet *F = &w->polytopes[r].facets[d->facet];
                    double sh[64][3];
                    for (int o = 0; touch && o < np; o++) {
                        if (o == r || o == d->to) continue;
                        int ns = cc_touch_shared(touch, r, o, sh, 64);
                        for (int q = 0; q < ns; q++) {
                            if (fabs(fs_v3_dot(F->normal, sh[q]) - F->offset) > 1e-6 * T) continue;
                            double v = fs_v3_dot(P.ln[k], sh[q]), aa = fmin(a, v), bb = fmax(b, v);
                            if (xl > aa - clear && xl < bb + clear) hard[s] = 1;
                        }
                    }
                }
            }
        }
    }
    int ncand = plan__candidates(hard, soft, walk, cand);
    size_t len = 0;
    if (log && log_size)
        len += (size_t)snprintf(log, log_size, "loop through %s-%s: holonomy a translation by (%.3g, %.3g, %.3g) in %s's frame, %.3g round",
                                w->polytopes[w->doors[P.loop_door].from].name, w->polytopes[w->doors[P.loop_door].to].name,
                                P.tv[0], P.tv[1], P.tv[2], w->polytopes[0].name, T);
    if (!ncand) {
        if (log && len + 1 < log_size) snprintf(log + len, log_size - len, "; no 3 to %d planes across it clear of objects, lights and the camera", PLAN_MAX_CUTS);
        goto done;
    }
    st = plan__try_sets(opt, cand, ncand, walk, 0, T, "across it", "oblique planes: no box cut puts a fold across this loop",
                        plan__apply_cylinder, &P, out, ncuts, fold, log, len, log_size, err);
done:
    cc_touch_destroy(touch);
    fs_concat_problem_destroy(up);
    free(P.G);
    free(parent);
    free(pdoor);
    free(queue);
    free(depth);
    free(left);
    free(right);
    free(P.cyc);
    free(P.lo);
    free(P.hi);
    free(P.lt);
    free(P.ln);
    free(hard);
    free(soft);
    free(walk);
    free(cand);
    if (st != FS_OK) {
        fs_world_destroy(*out);
        *out = NULL;
        fs_concat_result_free(fold);
        *ncuts = 0;
    }
    return st;
}
