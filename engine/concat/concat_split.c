/* concat_split.c - cutting a box that the gluing makes meet itself into slabs, so that the same
 * manifold can be concatenated.
 *
 * When two distinct points of one polytope are glued to one point of the manifold (concat_touch.c:
 * the tunnel whose two mouths are one rim), no rigid placement exists, but the manifold itself is
 * fine: cut the polytope across the direction between the two points and glue the pieces back by
 * whole faces, and the pieces can bend in R^n where the whole could not (three slabs close a
 * triangle). The cut world is the same manifold: the pieces keep the parent's local coordinates
 * (objects, lights, door patches and checker textures do not move), so its intrinsic render is the
 * parent's. Only boxes cut across one of their axes are handled. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "concat_internal.h"

static double cuts__cpu_seconds(void)
{
    struct timespec t;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* Is P an axis-aligned box in its local coordinates (a level box, or a piece of one, which keeps
 * the box's facet order: facet 2k at lo[k], 2k+1 at hi[k])? Its extent then. */
bool cc_box_extent(int m, const fs_polytope *P, double *lo, double *hi)
{
    double l[3], h[3];
    if (P->nverts != (1 << m) || P->nfacets != 2 * m) return false;
    for (int k = 0; k < m; k++) {
        l[k] = INFINITY;
        h[k] = -INFINITY;
        for (int v = 0; v < P->nverts; v++) {
            l[k] = fmin(l[k], P->verts[v][k]);
            h[k] = fmax(h[k], P->verts[v][k]);
        }
    }
    for (int v = 0; v < P->nverts; v++)
        for (int k = 0; k < m; k++) {
            double x = P->verts[v][k], e = 1e-9 * (h[k] - l[k]);
            if (fabs(x - l[k]) > e && fabs(x - h[k]) > e) return false;
        }
    for (int k = 0; k < m; k++) /* facet order as a level box's */
        for (int f = 2 * k; f <= 2 * k + 1; f++) {
            const fs_facet *F = &P->facets[f];
            double want = f & 1 ? h[k] : l[k];
            for (int q = 0; q < F->nverts; q++)
                if (fabs(P->verts[F->verts[q]][k] - want) > 1e-9 * (h[k] - l[k])) return false;
        }
    if (lo) memcpy(lo, l, sizeof(double) * (size_t)m);
    if (hi) memcpy(hi, h, sizeof(double) * (size_t)m);
    return true;
}

/* Extent [lo, hi] of an object along axis k, local coordinates. */
static void object_extent(const fs_object *o, int k, double *lo, double *hi)
{
    if (o->kind == FS_OBJ_SPHERE) {
        *lo = o->center[k] - o->radius;
        *hi = o->center[k] + o->radius;
    } else {
        *lo = o->bmin[k];
        *hi = o->bmax[k];
    } /* boxes, and meshes by their bounds */
}

/* A cut at x (on axis k of polytope poly) is allowed when nothing of the polytope straddles it:
 * objects, lights, the camera, door patches on the facets along the axis. */
static bool cut_ok(const fs_world *w, int poly, int k, double x, double tol, bool cut_patches, bool cut_boxes)
{
    for (int i = 0; i < w->nobjects; i++) {
        const fs_object *o = &w->objects[i];
        if (o->polytope != poly || (cut_boxes && o->kind == FS_OBJ_BOX)) continue;
        double lo, hi;
        object_extent(o, k, &lo, &hi);
        if (lo < x + tol && hi > x - tol) return false;
    }
    for (int i = 0; i < w->nlights; i++)
        if (w->lights[i].polytope == poly && fabs(w->lights[i].pos[k] - x) < tol) return false;
    if (w->camera.polytope == poly && fabs(w->camera.pos[k] - x) < tol) return false;
    for (int i = 0; i < w->ndoors && !cut_patches; i++) {
        const fs_door *d = &w->doors[i];
        if (d->from != poly || d->facet / 2 == k) continue;
        double lo = INFINITY, hi = -INFINITY;
        for (int q = 0; q < d->npatch; q++) {
            lo = fmin(lo, d->patch[q][k]);
            hi = fmax(hi, d->patch[q][k]);
        }
        if (lo < x - tol && hi > x + tol) return false;
    }
    return true;
}

/* Is piece the name of room or of a piece cut from it (NAME_k, NAME_cutk, repeated)? */
static bool keepout__room_of(const char *piece, const char *room)
{
    size_t l = strlen(room);
    if (strncmp(piece, room, l)) return false;
    for (const char *s = piece + l; *s;) {
        if (s[0] != '_') return false;
        s++;
        if (!strncmp(s, "cut", 3)) s += 3;
        if (*s < '0' || *s > '9') return false;
        while (*s >= '0' && *s <= '9') s++;
    }
    return true;
}

bool cc_keepout_near(const fs_world *w, int poly, const fs_concat_options *opt, const double n[3], double off,
                     const fs_concat_keepout **which)
{
    if (!opt || !opt->keepout || poly < 0 || poly >= w->npolytopes) return false;
    const char *name = w->polytopes[poly].name;
    for (int i = 0; i < opt->nkeepout; i++) {
        const fs_concat_keepout *k = &opt->keepout[i];
        if (!keepout__room_of(name, k->room)) continue;
        double fa = n[0] * k->a[0] + n[1] * k->a[1] + n[2] * k->a[2] - off;
        double fb = n[0] * k->b[0] + n[1] * k->b[1] + n[2] * k->b[2] - off;
        double d = (fa < 0) != (fb < 0) ? 0 : fmin(fabs(fa), fabs(fb)); /* the segment's distance from the plane */
        if (d < k->radius) {
            if (which) *which = k;
            return true;
        }
    }
    return false;
}

/* The part of a convex patch (np points in order; a segment when np = 2) where the affine function
 * with vertex values f lies in [lo, hi] (Sutherland-Hodgman against the two planes; f is affine on
 * the patch, so it interpolates along edges). Writes the clipped points and their f values;
 * returns the count. */
int cc_clip_patch(int np, const double (*pts)[3], const double *f, double lo, double hi, double (*out)[3])
{
    double a[2 * FS_MAX_PATCH_VERTS + 4][3], fa[2 * FS_MAX_PATCH_VERTS + 4];
    double b[2 * FS_MAX_PATCH_VERTS + 4][3], fb[2 * FS_MAX_PATCH_VERTS + 4];
    int na = np;
    for (int i = 0; i < np; i++) {
        memcpy(a[i], pts[i], sizeof a[i]);
        fa[i] = f[i];
    }
    if (np == 2) { /* a segment: clip its parameter range */
        double t0 = 0, t1 = 1, d = fa[1] - fa[0];
        if (fabs(d) < 1e-300) {
            if (fa[0] < lo || fa[0] > hi) return 0;
        } else {
            double u = (lo - fa[0]) / d, v = (hi - fa[0]) / d;
            if (u > v) {
                double t = u;
                u = v;
                v = t;
            }
            t0 = fmax(t0, u);
            t1 = fmin(t1, v);
            if (t1 <= t0) return 0;
        }
        for (int k = 0; k < 3; k++) {
            out[0][k] = a[0][k] + t0 * (a[1][k] - a[0][k]);
            out[1][k] = a[0][k] + t1 * (a[1][k] - a[0][k]);
        }
        return 2;
    }
    for (int side = 0; side < 2; side++) {
        int nb = 0;
        for (int i = 0; i < na; i++) {
            int j = (i + 1) % na;
            double gi = side ? hi - fa[i] : fa[i] - lo, gj = side ? hi - fa[j] : fa[j] - lo;
            if (gi >= 0) {
                memcpy(b[nb], a[i], sizeof b[nb]);
                fb[nb++] = fa[i];
            }
            if ((gi >= 0) != (gj >= 0)) {
                double t = gi / (gi - gj);
                for (int k = 0; k < 3; k++) b[nb][k] = a[i][k] + t * (a[j][k] - a[i][k]);
                fb[nb++] = fa[i] + t * (fa[j] - fa[i]);
            }
        }
        na = nb;
        memcpy(a, b, sizeof(double) * 3 * (size_t)nb);
        memcpy(fa, fb, sizeof(double) * (size_t)nb);
    }
    /* drop repeated points (a vertex on a cut plane) */
    int n = 0;
    for (int i = 0; i < na; i++) {
        const double *q = a[i], *r = a[(i + na - 1) % na];
        if (na > 1 && fabs(q[0] - r[0]) + fabs(q[1] - r[1]) + fabs(q[2] - r[2]) < 1e-12) continue;
        if (n < FS_MAX_PATCH_VERTS) memcpy(out[n++], q, sizeof out[0]);
    }
    return n >= 3 ? n : 0;
}

/* The piece (0..np-1) that holds the interval [lo, hi] on the axis, -1 when it straddles a cut. */
static int piece_of(const double *edges, int np, double lo, double hi, double tol)
{
    for (int i = 0; i < np; i++)
        if (lo >= edges[i] - tol && hi <= edges[i + 1] + tol) return i;
    return -1;
}

/* cut_boxes: where no place clear of objects exists, box objects may be cut with the room (only for
 * a room that meets itself, which must be cut somewhere; a designed loop's cuts stay clear of the
 * designer's objects) */
static fs_status split__box(const fs_world *w, int poly, int axis, int npieces, bool cut_boxes, const fs_concat_options *opt,
                            bool may_cross, const fs_concat_keepout **crossed, fs_world **out, fs_error *err)
{
    *out = NULL;
    if (crossed) *crossed = NULL;
    int m = w->m;
    if (poly < 0 || poly >= w->npolytopes || axis < 0 || axis >= m || npieces < 2 || npieces > 8)
        return fs_error_set(err, FS_ERR_VALUE, "split: bad polytope %d, axis %d or piece count %d", poly, axis, npieces);
    const fs_polytope *P = &w->polytopes[poly];
    double blo[3], bhi[3];
    if (!cc_box_extent(w->m, P, blo, bhi))
        return fs_error_set(err, FS_ERR_LIMIT, "split: polytope \"%s\" is not a box (only boxes are cut)", P->name);
    if (w->npolytopes + npieces - 1 > FS_MAX_POLYTOPES)
        return fs_error_set(err, FS_ERR_LIMIT, "split: more than %d polytopes", FS_MAX_POLYTOPES);
    /* a piece of an earlier cut is a box that keeps its room's coordinates: [blo, bhi] */
    double L0 = blo[axis], L = bhi[axis] - blo[axis], tol = 1e-9 * L;
    /* cuts near the equal division, moved (at most a third of a piece) off anything they would cut */
    double edges[9];
    edges[0] = L0;
    edges[npieces] = bhi[axis];
    /* first clear of door patches and the guides' walks too; where none is, a cut may cross
     * patches, which are then cut with it (a room glued to itself by whole faces: every cut
     * crosses them) */
    double axn[3] = { 0, 0, 0 };
    axn[axis] = 1;
    for (int c = 1; c < npieces; c++) {
        double target = L0 + L * c / npieces, best = NAN;
        /* then across door patches; then across the guides' walks (said in the log); last
         * (cut_boxes) across box objects, cut with the room into one box per piece (a beam of a
         * lattice cell that runs the cell's whole length: every cut across it crosses it; the
         * pieces together are the same solid) */
        const fs_concat_keepout *near = NULL;
        for (int pass = 0; pass < (cut_boxes ? 4 : 3) && isnan(best); pass++)
            for (int s = 0; s <= 400 && isnan(best) && (pass != 2 || may_cross); s++)
                for (int sg = -1; sg <= 1 && isnan(best); sg += 2) {
                    double x = target + sg * s * (L / npieces / 3) / 400;
                    if (x > edges[c - 1] + 0.1 * L / npieces && x < L0 + L - 0.1 * L / npieces &&
                        cut_ok(w, poly, axis, x, tol, pass >= 1, pass >= 3) && (pass >= 2 || !cc_keepout_near(w, poly, opt, axn, x, NULL)))
                        best = x;
                }
        if (!isnan(best) && crossed && !*crossed && cc_keepout_near(w, poly, opt, axn, best, &near)) *crossed = near;
        if (isnan(best))
            return fs_error_set(err, FS_ERR_GEOMETRY, "split: no place to cut \"%s\" near %.4g along axis %d clear of its objects, lights and doors",
                                P->name, target, axis);
        edges[c] = best;
    }
    fs_world *o;
    fs_status st = cc_world_start_like(w, &o, err);
    if (st != FS_OK) return st;
#define TRY(x)                              \
    do {                                    \
        if ((st = (x)) != FS_OK) goto fail; \
    } while (0)
    /* polytopes: poly's place is taken by its pieces; new index of old polytope i */
    int shift = npieces - 1;
#define NEWIDX(i) ((i) < poly ? (i) : (i) + shift)
    for (int i = 0; i < w->npolytopes; i++) {
        const fs_polytope *Q = &w->polytopes[i];
        int idx;
        if (i != poly) {
            TRY(cc_world_copy_polytope(o, w, i, NULL, NULL, &idx, err));
            continue;
        }
        for (int r = 0; r < npieces; r++) {
            /* the box's own vertices and facet lists, its extent along the axis narrowed */
            double v[FS_MAX_POLY_VERTS][3];
            for (int k = 0; k < Q->nverts; k++) {
                memcpy(v[k], Q->verts[k], sizeof v[k]);
                v[k][axis] = Q->verts[k][axis] < L0 + 0.5 * L ? edges[r] : edges[r + 1];
            }
            char name[64];
            cc_piece_name(w, Q->name, r, name);
            /* the pieces keep the box's facet lists and its local frame: the same sky and texture frames */
            TRY(cc_world_copy_polytope(o, w, i, name, (const double(*)[3])v, &idx, err));
        }
    }
    /* doors: one per twin pair; a side on poly goes to the piece holding its patch, and a patch
     * that a cut crosses is cut with it: the part in each piece (and, on the far side, the part
     * whose image lies in each piece) becomes a door of its own, with the same gluing */
    for (int i = 0; i < w->ndoors; i++) {
        const fs_door *d = &w->doors[i];
        if (d->twin < i) continue;
        double pb[FS_MAX_PATCH_VERTS][3];
        for (int k = 0; k < d->npatch; k++) fs_door_map_point(d, d->patch[k], pb[k]);
        int nfrom = d->from == poly ? npieces : 1, nto = d->to == poly ? npieces : 1;
        int made = 0;
        for (int ra = 0; ra < nfrom; ra++)
            for (int rb = 0; rb < nto; rb++) {
                double fa[FS_MAX_PATCH_VERTS], fbv[FS_MAX_PATCH_VERTS], sub[FS_MAX_PATCH_VERTS][3], sub2[FS_MAX_PATCH_VERTS][3];
                int ns = d->npatch;
                memcpy(sub, d->patch, sizeof(double) * 3 * (size_t)ns);
                if (d->from == poly) {
                    for (int k = 0; k < ns; k++) fa[k] = sub[k][axis];
                    ns = cc_clip_patch(ns, (const double(*)[3])sub, fa, edges[ra] - (ra ? 0 : tol), edges[ra + 1] + (ra + 1 < npieces ? 0 : tol), sub2);
                    memcpy(sub, sub2, sizeof(double) * 3 * (size_t)ns);
                }
                if (ns && d->to == poly) {
                    for (int k = 0; k < ns; k++) {
                        double q[3];
                        fs_door_map_point(d, sub[k], q);
                        fbv[k] = q[axis];
                    }
                    ns = cc_clip_patch(ns, (const double(*)[3])sub, fbv, edges[rb] - (rb ? 0 : tol), edges[rb + 1] + (rb + 1 < npieces ? 0 : tol), sub2);
                    memcpy(sub, sub2, sizeof(double) * 3 * (size_t)ns);
                }
                if (!ns) continue;
                /* a sliver where the patch only touches a cut plane is not a door */
                bool thin = false;
                for (int q = 0; q < m; q++) {
                    if (q == d->facet / 2) continue;
                    double qlo = INFINITY, qhi = -INFINITY;
                    for (int k = 0; k < ns; k++) {
                        qlo = fmin(qlo, sub[k][q]);
                        qhi = fmax(qhi, sub[k][q]);
                    }
                    if (qhi - qlo < 1e-6 * L) thin = true;
                }
                if (thin) continue;
                double mb[FS_MAX_PATCH_VERTS][3];
                for (int k = 0; k < ns; k++) fs_door_map_point(d, sub[k], mb[k]);
                int a = d->from == poly ? poly + ra : NEWIDX(d->from), b = d->to == poly ? poly + rb : NEWIDX(d->to);
                int nd;
                TRY(fs_world_add_door(o, a, d->facet, ns, (const double(*)[3])sub, b, d->to_facet, ns,
                                      (const double(*)[3])mb, NULL, &nd, err));
                if (d->cut) TRY(fs_world_set_door_cut(o, nd, err)); /* an earlier cut stays a cut */
                made++;
            }
        if (!made) {
            st = fs_error_set(err, FS_ERR_GEOMETRY, "split: a door patch of \"%s\" was lost in the cut", P->name);
            goto fail;
        }
    }
    /* the cuts: piece r's +axis facet glued to piece r+1's -axis facet, whole faces, same coordinates */
    for (int r = 0; r + 1 < npieces; r++) {
        const fs_facet *F = &P->facets[2 * axis + 1];
        double face[FS_MAX_PATCH_VERTS][3];
        for (int k = 0; k < F->nverts; k++) {
            memcpy(face[k], P->verts[F->verts[k]], sizeof face[k]);
            face[k][axis] = edges[r + 1];
        }
        int nd;
        TRY(fs_world_add_door(o, poly + r, 2 * axis + 1, F->nverts, (const double(*)[3])face, poly + r + 1, 2 * axis,
                              F->nverts, (const double(*)[3])face, NULL, &nd, err));
        TRY(fs_world_set_door_cut(o, nd, err)); /* a cut face: tracers do not count it (fs_door.cut) */
    }
    for (int i = 0; i < w->nobjects; i++) {
        const fs_object *ob = &w->objects[i];
        int q = NEWIDX(ob->polytope);
        if (ob->polytope == poly) {
            double lo, hi;
            object_extent(ob, axis, &lo, &hi);
            q = poly + piece_of(edges, npieces, lo, hi, tol);
            if (q < poly && ob->kind == FS_OBJ_BOX) {
                /* a box the cuts cross (allowed by cut_ok's last pass): its part in each piece */
                for (int r = 0; r < npieces; r++) {
                    double bmin[3], bmax[3];
                    memcpy(bmin, ob->bmin, sizeof bmin);
                    memcpy(bmax, ob->bmax, sizeof bmax);
                    bmin[axis] = fmax(bmin[axis], edges[r]);
                    bmax[axis] = fmin(bmax[axis], edges[r + 1]);
                    if (bmax[axis] - bmin[axis] <= tol) continue;
                    TRY(fs_world_add_box_object(o, poly + r, bmin, bmax, ob->material, ob->name, err));
                }
                continue;
            }
        }
        TRY(cc_world_add_object_like(o, w, ob, q, err));
    }
    for (int i = 0; i < w->nlights; i++) {
        const fs_light *Lt = &w->lights[i];
        int q = Lt->polytope == poly ? poly + piece_of(edges, npieces, Lt->pos[axis], Lt->pos[axis], tol) : NEWIDX(Lt->polytope);
        TRY(fs_world_add_light(o, q, Lt->pos, Lt->color, Lt->intensity, Lt->falloff, err));
    }
    o->camera = w->camera;
    if (w->camera.polytope == poly) o->camera.polytope = poly + piece_of(edges, npieces, w->camera.pos[axis], w->camera.pos[axis], tol);
    else o->camera.polytope = NEWIDX(w->camera.polytope);
#undef NEWIDX
#undef TRY
fail:
    return cc_world_finish(o, w, st, out, err);
}

fs_status fs_concat_split_box(const fs_world *w, int poly, int axis, int npieces, fs_world **out, fs_error *err)
{
    return split__box(w, poly, axis, npieces, false, NULL, true, NULL, out, err);
}

int fs_concat_self_glued_axes(const fs_world *w)
{
    bool axis[3] = { false, false, false }; /* rooms are 3-polytopes (m <= 3) */
    for (int i = 0; i < w->ndoors; i++) {
        const fs_door *d = &w->doors[i];
        if (d->from == d->to && d->facet / 2 < w->m && d->facet / 2 < 3 && cc_box_extent(w->m, &w->polytopes[d->from], NULL, NULL))
            axis[d->facet / 2] = true;
    }
    int n = 0;
    for (int k = 0; k < w->m; k++) n += axis[k];
    return n;
}

fs_status fs_concat_split_self_meeting(const fs_world *w, int max_splits, fs_world **out, int *nsplits,
                                       char *log, size_t log_size, fs_error *err)
{
    *out = NULL;
    *nsplits = 0;
    if (log && log_size) log[0] = 0;
    size_t len = 0;
    const fs_world *cur = w;
    fs_world *owned = NULL;
    for (;;) {
        fs_concat_problem *p = NULL;
        fs_status st = fs_concat_problem_from_world(cur, &p, err);
        if (st != FS_OK) {
            fs_world_destroy(owned);
            return st;
        }
        cc_touch *t = cc_touch_create(p);
        int body = -1;
        double a[3], b[3];
        bool conflict = t && cc_touch_conflict_points(t, &body, a, b);
        cc_touch_destroy(t);
        int poly = conflict ? p->b[body].world_poly : -1;
        fs_concat_problem_destroy(p);
        if (!conflict) break;
        if (*nsplits >= max_splits || poly < 0) {
            fs_world_destroy(owned);
            return fs_error_set(err, FS_ERR_LIMIT, "split: \"%s\" still meets itself after %d cut(s)",
                                poly >= 0 ? cur->polytopes[poly].name : "?", *nsplits);
        }
        /* across the box axis closest to the direction between the two glued points */
        int axis = 0;
        double dv[3] = { b[0] - a[0], b[1] - a[1], b[2] - a[2] }, dl = 0;
        for (int k = 0; k < cur->m; k++) {
            dl += dv[k] * dv[k];
            if (fabs(dv[k]) > fabs(dv[axis])) axis = k;
        }
        if (fabs(dv[axis]) < 0.99 * sqrt(dl)) {
            fs_world_destroy(owned);
            return fs_error_set(err, FS_ERR_LIMIT, "split: \"%s\" meets itself along a direction that is not one of its axes",
                                cur->polytopes[poly].name);
        }
        /* the box, and with it every box glued to itself across the same axis (the slabs of a
         * 3-torus room): cut together, so no facet faces more than 3 pieces at any stage */
        char names[FS_MAX_POLYTOPES][64];
        int nn = 0;
        snprintf(names[nn++], sizeof names[0], "%s", cur->polytopes[poly].name);
        for (int i = 0; i < cur->ndoors && nn < FS_MAX_POLYTOPES; i++) {
            const fs_door *d = &cur->doors[i];
            if (d->from != d->to || d->from == poly || d->facet / 2 != axis || !cc_box_extent(cur->m, &cur->polytopes[d->from], NULL, NULL)) continue;
            bool dup = false;
            for (int k = 0; k < nn; k++) dup |= !strcmp(names[k], cur->polytopes[d->from].name);
            if (!dup) snprintf(names[nn++], sizeof names[0], "%s", cur->polytopes[d->from].name);
        }
        for (int k = 0; k < nn; k++) {
            int q = fs_world_find_polytope(cur, names[k]);
            if (q < 0) continue;
            if (*nsplits >= max_splits) {
                fs_world_destroy(owned);
                return fs_error_set(err, FS_ERR_LIMIT, "split: more than %d cuts needed", max_splits);
            }
            fs_world *next = NULL;
            st = split__box(cur, q, axis, 3, true, NULL, true, NULL, &next, err);
            fs_world_destroy(owned);
            if (st != FS_OK) return st;
            owned = next;
            cur = next;
            (*nsplits)++;
            if (log && len + 1 < log_size)
                len += (size_t)snprintf(log + len, log_size - len, "%s%s cut in 3 across its %c axis%s", len ? "; " : "", names[k],
                                        "xyz"[axis], k ? " (glued to itself across it too)" : "");
            if (!k && log && len + 1 < log_size)
                len += (size_t)snprintf(log + len, log_size - len, " (its points %.4g apart were glued together)", sqrt(dl));
        }
    }
    /* nothing cut: *out stays NULL and the caller keeps its world */
    *out = owned;
    return FS_OK;
}

/* ---- cut, do not add: the search that keeps the designed loops ---- */

void cc_cut_budget(fs_world *cut, int base, int planes)
{
    /* Cut faces are marked (fs_door.cut) and the tracers and the light-path builder do not count
     * them, so the cut world keeps the designed budget exactly (it was B + (B + 1) planes, an upper
     * bound, before the mark existed). */
    (void)planes;
    cut->render.max_crossings = base;
}

/* A solve of world w with no joints; *pp receives its problem. */
static fs_status cuts__solve(const fs_world *w, const fs_concat_options *opt, fs_concat_problem **pp,
                             fs_concat_result *res, fs_error *err)
{
    *pp = NULL;
    fs_status st = fs_concat_problem_from_world(w, pp, err);
    if (st != FS_OK) return st;
    fs_concat_options o = *opt;
    o.max_joints = -1;
    return fs_concat_solve(*pp, &o, res, err);
}

/* Does a designed loop pass through box poly along axis k? Then doors leave it through both of
 * its facets across k, and cutting it there adds a piece to that loop without touching any door. */
static bool cuts__through(const fs_world *w, int poly, int k)
{
    bool lo = false, hi = false;
    for (int i = 0; i < w->ndoors; i++) {
        if (w->doors[i].from != poly) continue;
        if (w->doors[i].facet == 2 * k) lo = true;
        if (w->doors[i].facet == 2 * k + 1) hi = true;
    }
    return lo && hi;
}

/* What the tries of one fs_concat_solve_by_cuts spent, summed over its solves. */
typedef struct cuts__spent {
    int attempts, iterations;
    double wall, cpu;
} cuts__spent;

static void cuts__add(cuts__spent *s, const fs_concat_result *r)
{
    s->attempts += r->attempts;
    s->iterations += r->iterations;
    s->wall += r->wall_s;
    s->cpu += r->cpu_s;
}

/* res becomes r (taken over; r is not freed by the caller), with the totals of every try. */
static void cuts__take(fs_concat_result *res, fs_concat_result *r, const cuts__spent *s)
{
    fs_concat_result_free(res);
    *res = *r;
    memset(r, 0, sizeof *r);
    res->attempts = s->attempts;
    res->iterations = s->iterations;
    res->wall_s = s->wall;
    res->cpu_s = s->cpu;
}

/* An error during the tries: everything made so far freed (any may be NULL); returns st. */
static fs_status cuts__abort(fs_status st, fs_world *cw, fs_concat_problem *q, fs_concat_result *r2, fs_concat_problem *p,
                             fs_concat_result *res)
{
    if (r2) fs_concat_result_free(r2);
    fs_concat_problem_destroy(q);
    fs_world_destroy(cw);
    fs_concat_problem_destroy(p);
    fs_concat_result_free(res);
    return st;
}

/* The cuts, after the level as designed (its problem p, its result res) did not concatenate. */
static fs_status cuts__try(const fs_world *w, fs_concat_options o, int max_cuts, fs_concat_problem *p, fs_world **cut_out,
                           fs_concat_problem **p_out, fs_concat_result *res, char *log, size_t log_size, fs_error *err)
{
    fs_status st = FS_OK;
    cuts__spent spent = { 0 };
    cuts__add(&spent, res);
    int tried = 0;
    char first_fail[512];
    snprintf(first_fail, sizeof first_fail, "%s", res->message);
    /* a loop whose holonomy is a translation oblique to its rooms is a flat cylinder that no box
     * cut can fold: cut its rooms by planes across the translation (concat_cut.c) */
    {
        fs_world *pw = NULL;
        int nplanes = 0;
        char plog[700];
        fs_concat_result fold;
        double t0 = cuts__cpu_seconds();
        st = fs_concat_plan_loop_cuts(w, &o, &pw, &nplanes, &fold, plog, sizeof plog, err);
        if (st != FS_OK) return cuts__abort(st, NULL, NULL, NULL, p, res);
        if (o.log && plog[0]) o.log(o.log_user, plog);
        if (pw) {
            fs_concat_problem *q = NULL;
            fs_concat_result r2 = { 0 };
            if (fold.outcome == FS_CONCAT_OK) {
                /* the construction's own embedding, which passed the solver's criteria */
                st = fs_concat_problem_from_world(pw, &q, err);
                r2 = fold;
                r2.cpu_s = cuts__cpu_seconds() - t0;
                r2.wall_s = r2.cpu_s;
            } else {
                if (o.log) {
                    char line[700];
                    snprintf(line, sizeof line, "the fold of the cut loop did not pass (%.600s): solving", fold.message);
                    o.log(o.log_user, line);
                }
                fs_concat_result_free(&fold);
                st = cuts__solve(pw, &o, &q, &r2, err);
            }
            if (st != FS_OK) return cuts__abort(st, pw, q, &r2, p, res);
            cuts__add(&spent, &r2);
            if (o.log) {
                char line[600];
                snprintf(line, sizeof line, "cuts across the loop: %.500s", r2.message);
                o.log(o.log_user, line);
            }
            if (r2.outcome == FS_CONCAT_OK) {
                fs_concat_problem_destroy(p);
                cuts__take(res, &r2, &spent);
                if (log && log_size) snprintf(log, log_size, "%s", plog);
                *cut_out = pw;
                *p_out = q;
                return FS_OK;
            }
            fs_concat_result_free(&r2);
            fs_concat_problem_destroy(q);
            fs_world_destroy(pw);
        }
    }
    /* Every box that a designed loop passes through is cut across that axis, in 2 pieces where a
     * clear place exists near the middle, else in 3. One box is not enough in general: red/blue
     * is a loop of two 4 m rooms, and pieces of one room (2.1 + 1.9) against the other (4) still
     * make a flat triangle; a loop closes only when every piece is shorter than the rest of it. */
    {
        char names[FS_MAX_POLYTOPES][64];
        int axes[FS_MAX_POLYTOPES], nc = 0;
        for (int poly = 0; poly < w->npolytopes && nc < FS_MAX_POLYTOPES; poly++)
            for (int k = 0; k < w->m; k++)
                if (cc_box_extent(w->m, &w->polytopes[poly], NULL, NULL) && cuts__through(w, poly, k)) {
                    snprintf(names[nc], sizeof names[nc], "%s", w->polytopes[poly].name);
                    axes[nc++] = k;
                    break; /* one axis per box: the first loop through it */
                }
        fs_world *cw = NULL;
        size_t len = 0;
        int max_planes = 0;
        for (int i = 0; i < nc && (max_cuts <= 0 || tried < max_cuts); i++) {
            const fs_world *cur = cw ? cw : w;
            int poly = fs_world_find_polytope(cur, names[i]);
            if (poly < 0) continue;
            fs_world *next = NULL;
            int pieces = 0;
            const fs_concat_keepout *crossed = NULL;
            /* 2 pieces, else 3, clear of the guides' walks; only where neither is, across them */
            for (int k = 0; k < 4 && !pieces; k++) {
                fs_error e2 = { 0 };
                if (split__box(cur, poly, axes[i], 2 + k % 2, false, &o, k >= 2, &crossed, &next, &e2) == FS_OK) pieces = 2 + k % 2;
            }
            if (!pieces) continue; /* no clear place */
            if (crossed && o.log) {
                char line[300];
                snprintf(line, sizeof line, "%s: no place to cut clear of the walk of %s; the cut crosses it", names[i], crossed->what);
                o.log(o.log_user, line);
            }
            fs_world_destroy(cw);
            cw = next;
            tried++;
            if (pieces - 1 > max_planes) max_planes = pieces - 1;
            if (log && len + 1 < log_size)
                len += (size_t)snprintf(log + len, log_size - len, "%s%s cut in %d across its %c axis", len ? ", " : "",
                                        names[i], pieces, "xyz"[axes[i]]);
        }
        if (cw) {
            cc_cut_budget(cw, w->render.max_crossings, max_planes);
            fs_concat_problem *q = NULL;
            fs_concat_result r2 = { 0 };
            st = cuts__solve(cw, &o, &q, &r2, err);
            if (st != FS_OK) return cuts__abort(st, cw, q, &r2, p, res);
            cuts__add(&spent, &r2);
            if (o.log) {
                char line[600];
                snprintf(line, sizeof line, "%.300s: %.280s", log ? log : "cut", r2.message);
                o.log(o.log_user, line);
            }
            if (r2.outcome == FS_CONCAT_OK) {
                fs_concat_problem_destroy(p);
                cuts__take(res, &r2, &spent);
                if (log && len + 1 < log_size)
                    snprintf(log + len, log_size - len, " (the designed loops through them could not close with fewer pieces: "
                                                        "%.200s)",
                             first_fail);
                *cut_out = cw;
                *p_out = q;
                return FS_OK;
            }
            fs_concat_result_free(&r2);
            fs_concat_problem_destroy(q);
            fs_world_destroy(cw);
        }
    }

    res->attempts = spent.attempts;
    res->iterations = spent.iterations;
    res->wall_s = spent.wall;
    res->cpu_s = spent.cpu;
    if (tried)
        snprintf(res->message, sizeof res->message, "%.300s; cutting the %d box(es) that designed loops pass through did not help",
                 first_fail, tried);
    else
        snprintf(res->message, sizeof res->message, "%.300s; no box that a designed loop passes through can be cut clear of its "
                                                    "objects, lights, camera and doors",
                 first_fail);
    if (log) log[0] = 0;
    *p_out = p;
    return FS_OK;
}

fs_status fs_concat_solve_by_cuts(const fs_world *w, const fs_concat_options *opt, int max_cuts, fs_world **cut_out,
                                  fs_concat_problem **p_out, fs_concat_result *res, char *log, size_t log_size,
                                  fs_error *err)
{
    *cut_out = NULL;
    *p_out = NULL;
    memset(res, 0, sizeof *res);
    if (log && log_size) log[0] = 0;
    fs_concat_options o = opt ? *opt : (fs_concat_options){ 0 };
    fs_concat_problem *p = NULL;
    fs_status st = cuts__solve(w, &o, &p, res, err);
    if (st != FS_OK || res->outcome != FS_CONCAT_FAILED) {
        *p_out = p;
        return st;
    }
    /* the links can close (the solve above ruled out an inconsistent metric before it failed), so
     * the cut worlds, the same manifold, need not repeat that check */
    o.skip_consistency_check = true;
    /* the places cuts keep away from, made now that a cut is needed */
    fs_concat_keepout *owned = NULL;
    if (!o.keepout && o.keepout_fn) {
        int n = 0;
        if ((st = o.keepout_fn(o.keepout_user, &owned, &n, err)) != FS_OK) return cuts__abort(st, NULL, NULL, NULL, p, res);
        o.keepout = owned;
        o.nkeepout = n;
    }
    if (o.log && o.nkeepout > 0) {
        char line[200];
        snprintf(line, sizeof line, "cuts keep %.3g m clear of %d segment(s) of the guides' walks", o.keepout[0].radius, o.nkeepout);
        o.log(o.log_user, line);
    }
    st = cuts__try(w, o, max_cuts, p, cut_out, p_out, res, log, log_size, err);
    free(owned);
    return st;
}
