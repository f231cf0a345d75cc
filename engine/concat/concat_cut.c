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
            TRY(cc_world_add_polytope_like(o, Q, NULL, NULL, &idx, err));
            TRY(fs_world_copy_sky(o, idx, w, i, err));
            for (int f = 0; f < Q->nfacets; f++) {
                int fi = Q->facets[f].uv_frame - 1;
                if (fi >= 0) TRY(fs_world_set_facet_uv(o, idx, f, w->facet_uvs[fi].origin, w->facet_uvs[fi].u, w->facet_uvs[fi].v, err));
            }
            continue;
        }
        for (int sd = 0; sd < 2; sd++) {
            char name[64];
            snprintf(name, sizeof name, "%.56s_%c", Q->name, (char)('1' + sd));
            if (fs_world_find_polytope(w, name) >= 0) snprintf(name, sizeof name, "%.52s_cut%c", Q->name, (char)('1' + sd));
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
    o->render = w->render;
#undef NEWIDX
    TRY(fs_world_finalize(o, err));
#undef TRY
    *out = o;
    return FS_OK;
fail:
    fs_world_destroy(o);
    return st;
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

/* Cut w by the planes uh . X = cut[j] (chart) in every loop room they cross, and build the fold of
 * the result in R^4. *out, *ncuts, fold (origin, frame, n, nbodies); per-room piece counts into log. */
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
    const fs_world *cw = w;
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
                int q = -1; /* the piece of r that the plane crosses */
                for (int i = 0; i < ncur && q < 0; i++) {
                    if (orig[i] != r) continue;
                    double a = INFINITY, b = -INFINITY;
                    for (int v = 0; v < cw->polytopes[i].nverts; v++) {
                        double y = fs_v3_dot(P->ln[k], cw->polytopes[i].verts[v]);
                        a = fmin(a, y);
                        b = fmax(b, y);
                    }
                    if (a < xl - 1e-6 * T && b > xl + 1e-6 * T) q = i;
                }
                if (q < 0) continue;
                fs_world *next = NULL;
                st = fs_concat_cut_plane(cw, q, P->ln[k], xl, &next, err);
                if (st != FS_OK) goto fail;
                fs_world_destroy(cur);
                cur = next;
                cw = cur;
                memmove(orig + q + 2, orig + q + 1, sizeof(int) * (size_t)(ncur - q - 1));
                orig[q + 1] = r;
                ncur++;
                pieces++;
                (*ncuts)++;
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
    fold->origin = calloc((size_t)nb, sizeof(fs_vec));
    fold->frame = calloc((size_t)nb, sizeof(fs_mat));
    if (!fold->origin || !fold->frame) {
        st = fs_error_set(err, FS_ERR_NOMEM, "out of memory");
        goto fail;
    }
    fold->n = n;
    fold->nbodies = nb;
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
        if (fs_mdet(n, &F) < 0)
            for (int k = 0; k < 4; k++) F.m[k][3] = -F.m[k][3];
        fold->origin[i] = org;
        fold->frame[i] = F;
    }
    free(orig);
    *out = cur;
    return FS_OK;
fail:
    free(orig);
    fs_world_destroy(cur);
    fs_concat_result_free(fold);
    *ncuts = 0;
    return st;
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
    unsigned char *hard = calloc(PLAN_SAMPLES, 1), *soft = calloc(PLAN_SAMPLES, 1);
    plan__cand *cand = malloc(sizeof(plan__cand) * PLAN_MAX_CANDS);
    fs_concat_problem *up = NULL;
    cc_touch *touch = NULL;
    fs_status st = FS_OK;
    if (!P.G || !parent || !pdoor || !queue || !depth || !left || !right || !P.cyc || !P.lo || !P.hi || !P.lt || !P.ln || !hard ||
        !soft || !cand) {
        st = fs_error_set(err, FS_ERR_NOMEM, "out of memory");
        goto done;
    }
    for (int i = 0; i < np; i++) parent[i] = -2;
    /* development along a breadth-first spanning tree: G[r] takes r's local coordinates into the
     * chart of its tree's root (a door from a to b gives G[b] = G[a] * (b -> a gluing)) */
    for (int root = 0; root < np; root++) {
        if (parent[root] != -2) continue;
        int qh = 0, qt = 0;
        parent[root] = -1;
        pdoor[root] = -1;
        fs_m4_identity(P.G[root]);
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
                cut__mul((const double(*)[4])P.G[a], (const double(*)[4])w->doors[d->twin].xform, P.G[b]);
                queue[qt++] = b;
            }
        }
    }
    /* the loops: each door pair outside the tree; the first whose holonomy is a translation
     * oblique to some room of the loop (a loop along a room axis is the box cuts' case) */
    for (int i = 0; i < w->ndoors && P.loop_door < 0; i++) {
        const fs_door *d = &w->doors[i];
        int a = d->from, b = d->to;
        if (d->twin < i || a == b || pdoor[b] == i || pdoor[a] == d->twin) continue;
        double Gb2[4][4], Gbi[4][4], H[4][4];
        cut__mul((const double(*)[4])P.G[a], (const double(*)[4])w->doors[d->twin].xform, Gb2);
        cut__inv((const double(*)[4])P.G[b], Gbi);
        cut__mul((const double(*)[4])Gb2, (const double(*)[4])Gbi, H);
        double lin = 0;
        for (int r = 0; r < 3; r++)
            for (int c = 0; c < 3; c++) lin = fmax(lin, fabs(H[r][c] - (r == c)));
        double t[3] = { H[0][3], H[1][3], H[2][3] }, tl = sqrt(fs_v3_dot(t, t));
        if (lin > 1e-6 || tl < 1e-6) continue; /* a rotation (or no) holonomy: not a cylinder */
        /* the loop's rooms: a up to the common ancestor, then b up to it */
        int x = a, y = b, nl = 0, nr = 0;
        while (x != y) {
            if (depth[x] >= depth[y]) {
                left[nl++] = x;
                x = parent[x];
            } else {
                right[nr++] = y;
                y = parent[y];
            }
        }
        P.nc = 0;
        for (int k = 0; k < nl; k++) P.cyc[P.nc++] = left[k];
        P.cyc[P.nc++] = x;
        for (int k = nr - 1; k >= 0; k--) P.cyc[P.nc++] = right[k];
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
    if (P.loop_door < 0) goto done;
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
    /* candidates: N = 3..PLAN_MAX_CUTS cuts near the equal division, each moved up to a whole arc
     * to a clear place, every arc under 45% of the circumference (a closed polygon needs each side
     * shorter than the rest together), first clear of door patches too; tried fewest cuts and most
     * even first, each checked by measuring its fold as the solver would */
    int ncand = 0;
    for (int pass = 0; pass < 2; pass++) {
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
                                if (!hard[q] && (pass || !soft[q])) found = q;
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
    size_t len = 0;
    if (log && log_size)
        len += (size_t)snprintf(log, log_size, "loop through %s-%s: holonomy a translation by (%.3g, %.3g, %.3g) in %s's frame, %.3g round",
                                w->polytopes[w->doors[P.loop_door].from].name, w->polytopes[w->doors[P.loop_door].to].name,
                                P.tv[0], P.tv[1], P.tv[2], w->polytopes[0].name, T);
    if (!ncand) {
        if (log && len + 1 < log_size) snprintf(log + len, log_size - len, "; no 3 to %d planes across it clear of objects, lights and the camera", PLAN_MAX_CUTS);
        goto done;
    }
    int tried = 0;
    for (int ci = 0; ci < ncand && tried < PLAN_MAX_TRIES; ci++, tried++) {
        double cut[PLAN_MAX_CUTS];
        for (int j = 0; j < cand[ci].N; j++) cut[j] = (cand[ci].pos[j] + 0.5) * T / PLAN_SAMPLES;
        char plog[400];
        snprintf(plog, sizeof plog, "; %d planes across it:", cand[ci].N);
        fs_world *cw = NULL;
        int nk = 0;
        fs_concat_result f2;
        fs_error e2 = { 0 };
        fs_status s2 = plan__apply(&P, cand[ci].N, cut, &cw, &nk, &f2, plog, sizeof plog, &e2);
        if (s2 == FS_ERR_NOMEM) {
            st = fs_error_set(err, s2, "%s", e2.msg);
            goto done;
        }
        if (s2 != FS_OK) continue; /* this set of planes cannot cut (an object on one): the next */
        fs_concat_problem *cp = NULL;
        s2 = cc_fold_check(cw, opt, &f2, &cp, err);
        fs_concat_problem_destroy(cp);
        if (s2 != FS_OK) {
            fs_world_destroy(cw);
            fs_concat_result_free(&f2);
            st = s2;
            goto done;
        }
        bool better = !*out || (fold->outcome != FS_CONCAT_OK && f2.outcome == FS_CONCAT_OK);
        if (better) {
            fs_world_destroy(*out);
            fs_concat_result_free(fold);
            *out = cw;
            *fold = f2;
            *ncuts = nk;
            if (log && len + 1 < log_size) snprintf(log + len, log_size - len, "%s (oblique planes: no box cut puts a fold across this loop)", plog);
        } else {
            fs_world_destroy(cw);
            fs_concat_result_free(&f2);
        }
        if (fold->outcome == FS_CONCAT_OK) break;
    }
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
    free(cand);
    if (st != FS_OK) {
        fs_world_destroy(*out);
        *out = NULL;
        fs_concat_result_free(fold);
        *ncuts = 0;
    }
    return st;
}
