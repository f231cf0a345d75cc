/* nav_collide.c - the fs_world side of the narrow movement interface: sphere sweeps against a room's
 * walls (facets minus their door patches), its objects and, near each door, the neighbour's walls and
 * objects mapped through the door isometry into the room's frame. A body straddling a doorway thus
 * touches the geometry of both rooms. Neighbour geometry only counts where the contact lies beyond
 * the door plane, inside the patch's prism: elsewhere the mapped neighbour may overlap the room
 * itself (non-Euclidean gluing, e.g. the tunnel of paper Fig. 16), and must not be felt there. */
#include <stdlib.h>

#include "nav_local.h"

enum { PK_FACE,
       PK_EDGE,
       PK_POINT,
       PK_SPHERE,
       PK_GROUP }; /* the box of the next `poly` prims (a mesh, or a chunk of one): a sweep that misses it skips them */

typedef struct coll__poly {
    int first, count;       /* vertices in pool */
    int first_hole, nholes; /* holes (door patches) in holes[] */
    double n[3], d;
} coll__poly;

typedef struct coll__hole {
    int first, count;
} coll__hole;

typedef struct coll__prim {
    int kind;
    int filter; /* -1: own geometry; else filters[] index (neighbour through a door) */
    double bmin[3], bmax[3];
    double a[3], b[3]; /* edge a-b; point a; sphere centre a, radius r */
    double r;
    int poly; /* faces: polys[] index */
} coll__prim;

typedef struct coll__filter {
    double n[3], d;   /* the door's facet plane in the room (outward normal) */
    int first, count; /* patch vertices in pool (m = 3: polygon; m = 2: 2 endpoints) */
    double depth;     /* how far beyond the plane neighbour contacts count */
} coll__filter;

typedef struct coll__room {
    int first_prim, nprims;
} coll__room;

struct fs_nav_collision {
    const fs_world *w;
    double max_r, hyst;
    coll__room *rooms;
    coll__prim *prims;
    int nprims, cap_prims;
    coll__poly *polys;
    int npolys, cap_polys;
    coll__hole *holes;
    int nholes, cap_holes;
    coll__filter *filters;
    int nfilters, cap_filters;
    double (*pool)[3];
    int npool, cap_pool;
};

static bool coll__grow(void **p, int *cap, int need, size_t elem)
{
    if (need <= *cap) return true;
    int nc = *cap ? *cap * 2 : 64;
    while (nc < need) nc *= 2;
    void *q = realloc(*p, (size_t)nc * elem);
    if (!q) return false;
    *p = q;
    *cap = nc;
    return true;
}
#define COLL_PUSH(c, arr, n, cap) (coll__grow((void **)&(c)->arr, &(c)->cap, (c)->n + 1, sizeof *(c)->arr) ? &(c)->arr[(c)->n++] : NULL)

static int coll__pool_add(fs_nav_collision *c, const double x[3])
{
    if (!coll__grow((void **)&c->pool, &c->cap_pool, c->npool + 1, sizeof *c->pool)) return -1;
    fs_v3_copy(c->pool[c->npool], x);
    return c->npool++;
}

static void coll__bbox_pts(coll__prim *p, const double (*pts)[3], int k)
{
    for (int i = 0; i < 3; i++) {
        p->bmin[i] = INFINITY;
        p->bmax[i] = -INFINITY;
    }
    for (int j = 0; j < k; j++)
        for (int i = 0; i < 3; i++) {
            p->bmin[i] = fmin(p->bmin[i], pts[j][i]);
            p->bmax[i] = fmax(p->bmax[i], pts[j][i]);
        }
}

/* Culling box of a neighbour's geometry: the patch's box grown by the filter depth. */
typedef struct coll__cull {
    bool on;
    double bmin[3], bmax[3];
} coll__cull;

static bool coll__keep(const coll__cull *cu, const coll__prim *p)
{
    if (!cu->on) return true;
    for (int i = 0; i < 3; i++)
        if (p->bmax[i] < cu->bmin[i] || p->bmin[i] > cu->bmax[i]) return false;
    return true;
}

static bool coll__add_edge(fs_nav_collision *c, const coll__cull *cu, int filter, const double a[3], const double b[3])
{
    coll__prim e = { .kind = PK_EDGE, .filter = filter, .poly = -1 };
    fs_v3_copy(e.a, a);
    fs_v3_copy(e.b, b);
    double pts[2][3];
    fs_v3_copy(pts[0], a);
    fs_v3_copy(pts[1], b);
    coll__bbox_pts(&e, (const double(*)[3])pts, 2);
    if (fs_v3_dist(a, b) < 1e-12 || !coll__keep(cu, &e)) return true;
    coll__prim *p = COLL_PUSH(c, prims, nprims, cap_prims);
    if (!p) return false;
    *p = e;
    return true;
}

static bool coll__add_point(fs_nav_collision *c, const coll__cull *cu, int filter, const double a[3])
{
    coll__prim e = { .kind = PK_POINT, .filter = filter, .poly = -1 };
    fs_v3_copy(e.a, a);
    fs_v3_copy(e.bmin, a);
    fs_v3_copy(e.bmax, a);
    if (!coll__keep(cu, &e)) return true;
    coll__prim *p = COLL_PUSH(c, prims, nprims, cap_prims);
    if (!p) return false;
    *p = e;
    return true;
}

/* A convex polygon (pts, k) with holes (each a convex polygon) as a face, its edges and vertices. */
static bool coll__add_polygon(fs_nav_collision *c, const coll__cull *cu, int filter, const double (*pts)[3], int k,
                              int nh, const double (*const *hp)[3], const int *hk)
{
    coll__prim f = { .kind = PK_FACE, .filter = filter };
    coll__bbox_pts(&f, pts, k);
    if (!coll__keep(cu, &f)) return true;
    coll__poly *pl = COLL_PUSH(c, polys, npolys, cap_polys);
    if (!pl) return false;
    pl->first = c->npool;
    pl->count = k;
    for (int i = 0; i < k; i++)
        if (coll__pool_add(c, pts[i]) < 0) return false;
    /* Newell normal: robust for any convex polygon. */
    double nn[3] = { 0, 0, 0 };
    for (int i = 0; i < k; i++) {
        const double *p0 = pts[i], *p1 = pts[(i + 1) % k];
        nn[0] += (p0[1] - p1[1]) * (p0[2] + p1[2]);
        nn[1] += (p0[2] - p1[2]) * (p0[0] + p1[0]);
        nn[2] += (p0[0] - p1[0]) * (p0[1] + p1[1]);
    }
    fs_v3_normalize(nn);
    fs_v3_copy(pl->n, nn);
    pl->d = fs_v3_dot(nn, pts[0]);
    pl->first_hole = c->nholes;
    pl->nholes = nh;
    for (int h = 0; h < nh; h++) {
        coll__hole *ho = COLL_PUSH(c, holes, nholes, cap_holes);
        if (!ho) return false;
        ho->first = c->npool;
        ho->count = hk[h];
        for (int i = 0; i < hk[h]; i++)
            if (coll__pool_add(c, hp[h][i]) < 0) return false;
    }
    f.poly = c->npolys - 1;
    coll__prim *p = COLL_PUSH(c, prims, nprims, cap_prims);
    if (!p) return false;
    *p = f;
    for (int i = 0; i < k; i++) {
        if (!coll__add_edge(c, cu, filter, pts[i], pts[(i + 1) % k])) return false;
        if (!coll__add_point(c, cu, filter, pts[i])) return false;
    }
    for (int h = 0; h < nh; h++)
        for (int i = 0; i < hk[h]; i++) {
            if (!coll__add_edge(c, cu, filter, hp[h][i], hp[h][(i + 1) % hk[h]])) return false;
            if (!coll__add_point(c, cu, filter, hp[h][i])) return false;
        }
    return true;
}

/* Geometry of polytope X, mapped by xf (X-local -> room-local), tagged with filter. */
/* Ends the group whose header is prims[head]: it covers every prim pushed since, its box is theirs;
 * a group left empty is dropped. */
static void coll__close_group(fs_nav_collision *c, int head)
{
    coll__prim *g = &c->prims[head];
    g->poly = c->nprims - head - 1;
    if (g->poly == 0) {
        c->nprims = head;
        return;
    }
    for (int i = 0; i < 3; i++) {
        g->bmin[i] = INFINITY;
        g->bmax[i] = -INFINITY;
    }
    for (int k = head + 1; k < c->nprims; k++)
        for (int i = 0; i < 3; i++) {
            g->bmin[i] = fmin(g->bmin[i], c->prims[k].bmin[i]);
            g->bmax[i] = fmax(g->bmax[i], c->prims[k].bmax[i]);
        }
}

static bool coll__add_geometry(fs_nav_collision *c, int X, const double xf[4][4], int filter, const coll__cull *cu)
{
    const fs_world *w = c->w;
    const fs_polytope *P = &w->polytopes[X];
    for (int f = 0; f < P->nfacets; f++) {
        const fs_facet *fa = &P->facets[f];
        double pts[FS_MAX_FACET_VERTS][3];
        for (int i = 0; i < fa->nverts; i++) fs_m4_point(xf, P->verts[fa->verts[i]], pts[i]);
        if (w->m == 2) {
            /* A wall segment minus its door intervals, as edges plus end points. */
            double ab[3];
            fs_v3_sub(pts[1], pts[0], ab);
            double L2 = fs_v3_dot(ab, ab);
            double iv[2 * FS_MAX_DOORS_PER_FACET + 2];
            int ni = 0;
            for (int k = 0; k < fa->door_count && ni + 2 <= 2 * FS_MAX_DOORS_PER_FACET; k++) {
                const fs_door *D = &w->doors[fa->first_door + k];
                double q0[3], q1[3], r0[3], r1[3];
                fs_m4_point(xf, D->patch[0], q0);
                fs_m4_point(xf, D->patch[1], q1);
                fs_v3_sub(q0, pts[0], r0);
                fs_v3_sub(q1, pts[0], r1);
                double s0 = fs_v3_dot(r0, ab) / L2, s1 = fs_v3_dot(r1, ab) / L2;
                iv[ni++] = fmin(s0, s1);
                iv[ni++] = fmax(s0, s1);
            }
            /* sort intervals by start (pairs) */
            for (int i = 0; i < ni; i += 2)
                for (int j = i + 2; j < ni; j += 2)
                    if (iv[j] < iv[i]) {
                        double t0 = iv[i], t1 = iv[i + 1];
                        iv[i] = iv[j];
                        iv[i + 1] = iv[j + 1];
                        iv[j] = t0;
                        iv[j + 1] = t1;
                    }
            double s = 0;
            for (int i = 0; i <= ni; i += 2) {
                double e = i < ni ? iv[i] : 1.0;
                if (e > s + 1e-12) {
                    double a[3], b[3];
                    fs_v3_mad(pts[0], ab, s, a);
                    fs_v3_mad(pts[0], ab, e, b);
                    if (!coll__add_edge(c, cu, filter, a, b) || !coll__add_point(c, cu, filter, a) ||
                        !coll__add_point(c, cu, filter, b))
                        return false;
                }
                if (i < ni) s = fmax(s, iv[i + 1]);
            }
        } else {
            double hpts[FS_MAX_DOORS_PER_FACET][FS_MAX_PATCH_VERTS][3];
            const double(*hp[FS_MAX_DOORS_PER_FACET])[3];
            int hk[FS_MAX_DOORS_PER_FACET];
            int nh = 0;
            for (int k = 0; k < fa->door_count && nh < FS_MAX_DOORS_PER_FACET; k++) {
                const fs_door *D = &w->doors[fa->first_door + k];
                for (int i = 0; i < D->npatch; i++) fs_m4_point(xf, D->patch[i], hpts[nh][i]);
                hp[nh] = (const double(*)[3])hpts[nh];
                hk[nh] = D->npatch;
                nh++;
            }
            if (!coll__add_polygon(c, cu, filter, (const double(*)[3])pts, fa->nverts, nh, hp, hk)) return false;
        }
    }
    for (int o = P->first_object; o < P->first_object + P->object_count; o++) {
        const fs_object *ob = &w->objects[o];
        if (ob->kind == FS_OBJ_SPHERE) {
            coll__prim s = { .kind = PK_SPHERE, .filter = filter, .poly = -1, .r = ob->radius };
            fs_m4_point(xf, ob->center, s.a);
            for (int i = 0; i < 3; i++) {
                s.bmin[i] = s.a[i] - s.r;
                s.bmax[i] = s.a[i] + s.r;
            }
            if (w->m == 2) { s.bmin[2] = s.bmax[2] = 0; }
            if (!coll__keep(cu, &s)) continue;
            coll__prim *p = COLL_PUSH(c, prims, nprims, cap_prims);
            if (!p) return false;
            *p = s;
        } else if (ob->kind == FS_OBJ_BOX) {
            double v[8][3];
            for (int i = 0; i < 8; i++) {
                double x[3] = { (i & 1) ? ob->bmax[0] : ob->bmin[0], (i & 2) ? ob->bmax[1] : ob->bmin[1],
                                (i & 4) ? ob->bmax[2] : ob->bmin[2] };
                if (w->m == 2) x[2] = 0;
                fs_m4_point(xf, x, v[i]);
            }
            if (w->m == 2) {
                static const int q[4] = { 0, 1, 3, 2 };
                for (int i = 0; i < 4; i++)
                    if (!coll__add_edge(c, cu, filter, v[q[i]], v[q[(i + 1) % 4]]) || !coll__add_point(c, cu, filter, v[q[i]]))
                        return false;
            } else {
                static const int F[6][4] = { { 0, 2, 6, 4 }, { 1, 5, 7, 3 }, { 0, 4, 5, 1 }, { 2, 3, 7, 6 }, { 0, 1, 3, 2 }, { 4, 6, 7, 5 } };
                for (int i = 0; i < 6; i++) {
                    double pts[4][3];
                    for (int j = 0; j < 4; j++) fs_v3_copy(pts[j], v[F[i][j]]);
                    if (!coll__add_polygon(c, cu, filter, (const double(*)[3])pts, 4, 0, NULL, NULL)) return false;
                }
            }
        } else if (ob->kind == FS_OBJ_MESH && w->m == 3) {
            /* Group headers (PK_GROUP): one for the whole mesh and one per COLL_CHUNK consecutive
             * triangles inside it, so that a sweep skips a mesh it is far from in one box test and,
             * near it, all but the chunks it meets (the full-resolution dragon of pillared_fig18
             * makes about 6M prims; the scan's triangle order keeps a chunk's triangles close). */
            enum { COLL_CHUNK = 64 };
            int head = c->nprims, chunk = -1, in_chunk = 0;
            coll__prim *g = COLL_PUSH(c, prims, nprims, cap_prims);
            if (!g) return false;
            *g = (coll__prim){ .kind = PK_GROUP, .filter = filter, .poly = 0 };
            for (int t = ob->first_tri; t < ob->first_tri + ob->tri_count; t++) {
                double pts[3][3];
                for (int j = 0; j < 3; j++) fs_m4_point(xf, w->tris[t].v[j], pts[j]);
                double e1[3], e2[3], cr[3];
                fs_v3_sub(pts[1], pts[0], e1);
                fs_v3_sub(pts[2], pts[0], e2);
                fs_v3_cross(e1, e2, cr);
                if (fs_v3_len(cr) < 1e-14) continue; /* degenerate triangle */
                if (chunk < 0 || in_chunk == COLL_CHUNK) {
                    if (chunk >= 0) coll__close_group(c, chunk);
                    chunk = c->nprims;
                    in_chunk = 0;
                    if (!(g = COLL_PUSH(c, prims, nprims, cap_prims))) return false;
                    *g = (coll__prim){ .kind = PK_GROUP, .filter = filter, .poly = 0 };
                }
                in_chunk++;
                if (!coll__add_polygon(c, cu, filter, (const double(*)[3])pts, 3, 0, NULL, NULL)) return false;
            }
            if (chunk >= 0) coll__close_group(c, chunk);
            coll__close_group(c, head);
        }
    }
    return true;
}

void fs_nav_collision_destroy(fs_nav_collision *c)
{
    if (!c) return;
    free(c->rooms);
    free(c->prims);
    free(c->polys);
    free(c->holes);
    free(c->filters);
    free(c->pool);
    free(c);
}

fs_status fs_nav_collision_create(const fs_world *w, double max_radius, fs_nav_collision **out, fs_error *err)
{
    *out = NULL;
    if (!w || !w->finalized) return fs_error_set(err, FS_ERR_VALUE, "collision: world not finalized");
    if (!(max_radius > 0)) return fs_error_set(err, FS_ERR_VALUE, "collision: body radius must be > 0");
    fs_nav_collision *c = calloc(1, sizeof *c);
    if (!c) return fs_error_set(err, FS_ERR_NOMEM, "collision: out of memory");
    c->w = w;
    c->max_r = max_radius;
    c->hyst = 1e-3;
    c->rooms = calloc((size_t)w->npolytopes, sizeof *c->rooms);
    if (!c->rooms) goto nomem;
    double id[4][4];
    fs_m4_identity(id);
    /* Neighbour geometry is needed up to about two radii beyond the door plane: the centre may be up
     * to a substep plus the hysteresis band beyond it before the room changes. */
    double depth = 3.0 * max_radius + 0.25;
    for (int r = 0; r < w->npolytopes; r++) {
        c->rooms[r].first_prim = c->nprims;
        coll__cull none = { .on = false };
        if (!coll__add_geometry(c, r, (const double(*)[4])id, -1, &none)) goto nomem;
        const fs_polytope *P = &w->polytopes[r];
        for (int f = 0; f < P->nfacets; f++)
            for (int k = 0; k < P->facets[f].door_count; k++) {
                int di = P->facets[f].first_door + k;
                const fs_door *D = &w->doors[di];
                coll__filter *fl = COLL_PUSH(c, filters, nfilters, cap_filters);
                if (!fl) goto nomem;
                fs_v3_copy(fl->n, P->facets[f].normal);
                fl->d = P->facets[f].offset;
                fl->depth = depth;
                fl->first = c->npool;
                fl->count = D->npatch;
                coll__cull cu = { .on = true };
                for (int i = 0; i < 3; i++) {
                    cu.bmin[i] = INFINITY;
                    cu.bmax[i] = -INFINITY;
                }
                for (int i = 0; i < D->npatch; i++) {
                    if (coll__pool_add(c, D->patch[i]) < 0) goto nomem;
                    for (int j = 0; j < 3; j++) {
                        cu.bmin[j] = fmin(cu.bmin[j], D->patch[i][j] - depth);
                        cu.bmax[j] = fmax(cu.bmax[j], D->patch[i][j] + depth);
                    }
                }
                int fi = c->nfilters - 1;
                const fs_door *T = &w->doors[D->twin]; /* to -> from: maps the neighbour into this room */
                if (!coll__add_geometry(c, D->to, (const double(*)[4])T->xform, fi, &cu)) goto nomem;
            }
        c->rooms[r].nprims = c->nprims - c->rooms[r].first_prim;
    }
    *out = c;
    return FS_OK;
nomem:
    fs_nav_collision_destroy(c);
    return fs_error_set(err, FS_ERR_NOMEM, "collision: out of memory");
}

void fs_nav_collision_set_hysteresis(fs_nav_collision *c, double h) { c->hyst = h; }

/* ------------------------------------------------------------------ sweeps */

/* Is x inside the convex polygon (pool[first..first+count), plane normal n), within tol? */
static bool coll__in_convex(const fs_nav_collision *c, int first, int count, const double n[3], const double x[3], double tol)
{
    if (count < 3) return false;
    return nav__convex_margin(count, (const double(*)[3])(c->pool + first), n, x) >= -tol;
}

static bool coll__face_contains(const fs_nav_collision *c, const coll__poly *pl, const double x[3])
{
    if (!coll__in_convex(c, pl->first, pl->count, pl->n, x, 1e-9)) return false;
    for (int h = 0; h < pl->nholes; h++) {
        const coll__hole *ho = &c->holes[pl->first_hole + h];
        if (coll__in_convex(c, ho->first, ho->count, pl->n, x, -1e-9)) return false; /* strictly inside a hole */
    }
    return true;
}

static bool coll__filter_ok(const fs_nav_collision *c, const coll__filter *fl, const double x[3])
{
    double s = fs_v3_dot(fl->n, x) - fl->d;
    if (s < -1e-7 || s > fl->depth) return false;
    if (c->w->m == 2) {
        const double *a = c->pool[fl->first], *b = c->pool[fl->first + 1];
        double ab[3], ax[3];
        fs_v3_sub(b, a, ab);
        fs_v3_sub(x, a, ax);
        double L = fs_v3_len(ab), u = fs_v3_dot(ax, ab) / (L * L);
        return u * L >= -fl->depth && (u - 1.0) * L <= fl->depth;
    }
    double proj[3];
    fs_v3_mad(x, fl->n, -s, proj);
    return coll__in_convex(c, fl->first, fl->count, fl->n, proj, fl->depth);
}

/* Sphere (radius r) at p moving by D against a point v (radius rv): first t in [0, 1]. */
static bool coll__sweep_point(const double p[3], const double D[3], const double v[3], double r, double *t, double nrm[3])
{
    double w[3];
    fs_v3_sub(p, v, w);
    double A = fs_v3_dot(D, D), B = 2 * fs_v3_dot(w, D), C = fs_v3_dot(w, w) - r * r;
    if (C < 0) {
        if (B >= 0) return false; /* overlapping but separating: let it go */
        *t = 0;
        fs_v3_copy(nrm, w);
        fs_v3_normalize(nrm);
        return true;
    }
    if (A < 1e-30) return false;
    double disc = B * B - 4 * A * C;
    if (disc < 0) return false;
    double tt = (-B - sqrt(disc)) / (2 * A);
    if (tt < 0 || tt > 1) return false;
    *t = tt;
    fs_v3_mad(w, D, tt, nrm);
    fs_v3_normalize(nrm);
    return true;
}

static bool coll__sweep_edge(const double p[3], const double D[3], const double a[3], const double b[3], double r,
                             double *t, double nrm[3], double contact[3])
{
    double u[3], w[3];
    fs_v3_sub(b, a, u);
    double L = fs_v3_normalize(u);
    fs_v3_sub(p, a, w);
    double wp[3], Dp[3];
    fs_v3_mad(w, u, -fs_v3_dot(w, u), wp);
    fs_v3_mad(D, u, -fs_v3_dot(D, u), Dp);
    double A = fs_v3_dot(Dp, Dp), B = 2 * fs_v3_dot(wp, Dp), C = fs_v3_dot(wp, wp) - r * r;
    double tt;
    if (C < 0) {
        if (B >= 0) return false;
        tt = 0;
    } else {
        if (A < 1e-30) return false;
        double disc = B * B - 4 * A * C;
        if (disc < 0) return false;
        tt = (-B - sqrt(disc)) / (2 * A);
        if (tt < 0 || tt > 1) return false;
    }
    double x[3];
    fs_v3_mad(w, D, tt, x);
    double s = fs_v3_dot(x, u);
    if (s < 0 || s > L) return false;
    *t = tt;
    fs_v3_mad(x, u, -s, nrm);
    fs_v3_normalize(nrm);
    fs_v3_mad(a, u, s, contact);
    return true;
}

static bool coll__sweep_face(const fs_nav_collision *c, const coll__poly *pl, const double p[3], const double D[3], double r,
                             double *t, double nrm[3], double contact[3])
{
    double n[3];
    fs_v3_copy(n, pl->n);
    double s0 = fs_v3_dot(n, p) - pl->d;
    if (s0 < 0) {
        fs_v3_scale(n, -1.0, n);
        s0 = -s0;
    } /* double-sided */
    double dn = fs_v3_dot(n, D);
    if (dn >= 0) return false;
    double tt = s0 >= r ? (s0 - r) / -dn : 0.0;
    if (tt > 1) return false;
    double x[3];
    fs_v3_mad(p, D, tt, x);
    fs_v3_mad(x, pl->n, -(fs_v3_dot(pl->n, x) - pl->d), contact); /* project onto the plane */
    if (!coll__face_contains(c, pl, contact)) return false;
    *t = tt;
    fs_v3_copy(nrm, n);
    return true;
}

static void coll__trace(void *user, int room, const double start[3], const double end[3], double radius, fs_nav_trace *out)
{
    const fs_nav_collision *c = user;
    double D[3];
    fs_v3_sub(end, start, D);
    out->fraction = 1.0;
    out->hit = false;
    fs_v3_set(out->normal, 0, 0, 0);
    double bmin[3], bmax[3];
    for (int i = 0; i < 3; i++) {
        bmin[i] = fmin(start[i], end[i]) - radius - 1e-9;
        bmax[i] = fmax(start[i], end[i]) + radius + 1e-9;
    }
    const coll__room *R = &c->rooms[room];
    for (int k = R->first_prim; k < R->first_prim + R->nprims; k++) {
        const coll__prim *pr = &c->prims[k];
        bool out_box = false;
        for (int i = 0; i < 3; i++) {
            if (pr->bmax[i] < bmin[i] || pr->bmin[i] > bmax[i]) {
                out_box = true;
                break;
            }
        }
        if (pr->kind == PK_GROUP) {
            if (out_box) k += pr->poly;
            continue;
        }
        if (out_box) continue;
        double t, nrm[3], contact[3];
        bool hit = false;
        switch (pr->kind) {
        case PK_FACE: hit = coll__sweep_face(c, &c->polys[pr->poly], start, D, radius, &t, nrm, contact); break;
        case PK_EDGE: hit = coll__sweep_edge(start, D, pr->a, pr->b, radius, &t, nrm, contact); break;
        case PK_POINT:
            hit = coll__sweep_point(start, D, pr->a, radius, &t, nrm);
            fs_v3_copy(contact, pr->a);
            break;
        case PK_SPHERE:
            hit = coll__sweep_point(start, D, pr->a, radius + pr->r, &t, nrm);
            if (hit) fs_v3_mad(pr->a, nrm, pr->r, contact);
            break;
        }
        if (!hit || t >= out->fraction) continue;
        if (pr->filter >= 0 && !coll__filter_ok(c, &c->filters[pr->filter], contact)) continue;
        out->fraction = t;
        out->hit = true;
        fs_v3_copy(out->normal, nrm);
    }
    if (c->w->m == 2) out->normal[2] = 0;
}

static int coll__contents(void *user, int room, const double p[3], int *to_room, double xform[4][4])
{
    const fs_nav_collision *c = user;
    const fs_world *w = c->w;
    const fs_polytope *P = &w->polytopes[room];
    int bf = -1;
    double bs = c->hyst;
    for (int f = 0; f < P->nfacets; f++) {
        double s = fs_v3_dot(P->facets[f].normal, p) - P->facets[f].offset;
        if (s > bs) {
            bs = s;
            bf = f;
        }
    }
    if (bf < 0) return FS_NAV_IN_ROOM;
    double q[3];
    fs_v3_mad(p, P->facets[bf].normal, -bs, q);
    int d = fs_world_door_at(w, room, bf, q, 1e-6);
    if (d < 0) return FS_NAV_OUTSIDE;
    *to_room = w->doors[d].to;
    memcpy(xform, w->doors[d].xform, sizeof(double) * 16);
    return FS_NAV_CROSSED;
}

fs_nav_world_if fs_nav_collision_iface(fs_nav_collision *c)
{
    fs_nav_world_if wi = { .user = c, .m = c->w->m, .trace = coll__trace, .contents = coll__contents };
    return wi;
}
