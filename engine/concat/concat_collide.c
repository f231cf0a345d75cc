/* concat_collide.c - distance and penetration depth of convex hulls of point sets in R^n: GJK with
 * an exact subset solver for the distance, and the hull of the Minkowski difference (qhull, any
 * dimension) for the depth when they overlap (docs/math.md, "n-D rigid bodies"). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <threads.h>
#include <libqhull_r/qhull_ra.h>
#include "concat_internal.h"

typedef struct sv {
    fs_vec w;
    int ia, ib;
} sv;

/* Small dense helpers on the first n entries (inlined here: GJK is most of a solve's time, and the
 * fs_math calls pass 8-wide vectors by value across translation units). */
static inline double cd_dot(int n, const fs_vec *a, const fs_vec *b)
{
    double d = 0.0;
    for (int i = 0; i < n; i++) d += a->v[i] * b->v[i];
    return d;
}

/* Closest point to the origin of the affine hull of k points (Sum lambda = 1); false if degenerate.
 * The (k-1) x (k-1) Gram system of the edge vectors by LU with partial pivoting (pivots below
 * 1e-12 x its largest entry count as singular, as fs_solve). */
/* Solve the q x q Gram system G x = r (destroyed) by LU with partial pivoting (pivots below 1e-12
 * x amax, its largest entry, count as singular, as fs_solve): x in lam[1..q], lam[0] = 1 - sum. */
static bool gram_solve(int q, double (*G)[FS_NMAX + 1], double *r, double amax, double *lam)
{
    if (amax == 0.0) return false;
    double tol = 1e-12 * amax;
    for (int c = 0; c < q; c++) {
        int p = c;
        for (int i = c + 1; i < q; i++)
            if (fabs(G[i][c]) > fabs(G[p][c])) p = i;
        if (p != c) {
            for (int j = 0; j < q; j++) {
                double t = G[c][j];
                G[c][j] = G[p][j];
                G[p][j] = t;
            }
            double t = r[c];
            r[c] = r[p];
            r[p] = t;
        }
        if (!(fabs(G[c][c]) > tol)) return false;
        for (int i = c + 1; i < q; i++) {
            double f = G[i][c] / G[c][c];
            for (int j = c + 1; j < q; j++) G[i][j] -= f * G[c][j];
            r[i] -= f * r[c];
        }
    }
    double s = 0;
    for (int i = q - 1; i >= 0; i--) {
        double t = r[i];
        for (int j = i + 1; j < q; j++) t -= G[i][j] * lam[j + 1];
        lam[i + 1] = t / G[i][i];
        s += lam[i + 1];
    }
    lam[0] = 1 - s;
    return true;
}

/* Closest point to the origin of the affine hull of k points (Sum lambda = 1); false if degenerate:
 * the (k-1) x (k-1) Gram system of the edge vectors from y[0]. */
static bool affine_closest(int n, int k, const fs_vec *y, double *lam)
{
    if (k == 1) {
        lam[0] = 1;
        return true;
    }
    int q = k - 1;
    double d[FS_NMAX + 1][FS_NMAX], G[FS_NMAX + 1][FS_NMAX + 1], r[FS_NMAX + 1];
    for (int i = 0; i < q; i++)
        for (int c = 0; c < n; c++) d[i][c] = y[i + 1].v[c] - y[0].v[c];
    double amax = 0.0;
    for (int i = 0; i < q; i++) {
        for (int j = i; j < q; j++) {
            double t = 0.0;
            for (int c = 0; c < n; c++) t += d[i][c] * d[j][c];
            G[i][j] = G[j][i] = t;
            amax = fmax(amax, fabs(t));
        }
        double t = 0.0;
        for (int c = 0; c < n; c++) t += d[i][c] * y[0].v[c];
        r[i] = -t;
    }
    return gram_solve(q, G, r, amax, lam);
}

/* Johnson's sub-algorithm by enumeration: the closest point of conv(Y) is the smallest of the
 * affine-hull closest points of the faces whose barycentrics are all positive. Y[k-1] is the
 * newest support point, and while GJK makes progress the closest face contains it, so only those
 * faces are enumerated (half the faces; the older ones were the last step's candidates). */
static fs_vec simplex_closest(int n, int *k, sv *Y)
{
    int kk = *k, q0 = kk - 1, newest = 1 << q0, best_mask = newest;
    fs_vec bestv = Y[q0].w;
    double best = cd_dot(n, &bestv, &bestv); /* the newest point alone */
    /* every face enumerated contains the newest point: the edge vectors from it and their Gram
     * matrix once, each face's system is a sub-matrix of it */
    double d[FS_NMAX + 1][FS_NMAX], E[FS_NMAX + 1][FS_NMAX + 1], e[FS_NMAX + 1];
    const fs_vec *y0 = &Y[q0].w;
    for (int i = 0; i < q0; i++)
        for (int c = 0; c < n; c++) d[i][c] = Y[i].w.v[c] - y0->v[c];
    for (int i = 0; i < q0; i++) {
        for (int j = i; j < q0; j++) {
            double t = 0.0;
            for (int c = 0; c < n; c++) t += d[i][c] * d[j][c];
            E[i][j] = E[j][i] = t;
        }
        double t = 0.0;
        for (int c = 0; c < n; c++) t += d[i][c] * y0->v[c];
        e[i] = -t;
    }
    for (int mask = newest + 1; mask < (1 << kk); mask++) { /* the newest point alone is bestv */
        int ix[FS_NMAX + 1], q = 0;
        for (int i = 0; i < q0; i++)
            if (mask & (1 << i)) ix[q++] = i;
        double G[FS_NMAX + 1][FS_NMAX + 1], r[FS_NMAX + 1], amax = 0.0;
        for (int a = 0; a < q; a++) {
            for (int b = 0; b < q; b++) {
                G[a][b] = E[ix[a]][ix[b]];
                if (b >= a) amax = fmax(amax, fabs(G[a][b]));
            }
            r[a] = e[ix[a]];
        }
        double lam[FS_NMAX + 2];
        if (!gram_solve(q, G, r, amax, lam)) continue;
        bool ok = true;
        for (int i = 0; i <= q; i++)
            if (lam[i] < -1e-12) ok = false;
        if (!ok) continue;
        fs_vec v;
        for (int j = 0; j < n; j++) {
            double t = lam[0] * y0->v[j];
            for (int i = 0; i < q; i++) t += lam[i + 1] * Y[ix[i]].w.v[j];
            v.v[j] = t;
        }
        double d2 = cd_dot(n, &v, &v);
        if (d2 < best) {
            best = d2;
            bestv = v;
            best_mask = mask;
        }
    }
    sv nY[FS_NMAX + 1];
    int c = 0;
    for (int i = 0; i < kk; i++)
        if (best_mask & (1 << i)) nY[c++] = Y[i];
    memcpy(Y, nY, sizeof(sv) * (size_t)c); /* keep the supporting face only */
    *k = c;
    return bestv;
}

static sv support(int n, int na, const fs_vec *a, int nb, const fs_vec *b, const fs_vec *d)
{
    int ia = 0, ib = 0;
    double ba = -INFINITY, bb = INFINITY;
    for (int i = 0; i < na; i++) {
        double t = cd_dot(n, &a[i], d);
        if (t > ba) {
            ba = t;
            ia = i;
        }
    }
    for (int i = 0; i < nb; i++) {
        double t = cd_dot(n, &b[i], d);
        if (t < bb) {
            bb = t;
            ib = i;
        }
    }
    sv s;
    s.ia = ia;
    s.ib = ib;
    for (int j = 0; j < n; j++) s.w.v[j] = a[ia].v[j] - b[ib].v[j];
    for (int j = n; j < FS_NMAX; j++) s.w.v[j] = 0;
    return s;
}

/* GJK: returns the distance (0 when the hulls overlap) and witness points. Each step must bring v
 * closer to the origin; a step that does not (rounding near convergence, where the subset solve
 * of a nearly flat simplex is noise) ends the iteration with the previous simplex, which would
 * otherwise cycle to the iteration limit: on large bodies in 4D and 5D that was most of a solve. */
static double gjk(int n, int na, const fs_vec *a, int nb, const fs_vec *b, fs_vec *wa, fs_vec *wb, bool *overlap)
{
    sv Y[FS_NMAX + 1], prevY[FS_NMAX + 1];
    int k = 1;
    Y[0].w = fs_vsub(n, a[0], b[0]);
    Y[0].ia = 0;
    Y[0].ib = 0;
    fs_vec v = Y[0].w;
    double scale2 = 0;
    for (int i = 0; i < na; i++) scale2 = fmax(scale2, cd_dot(n, &a[i], &a[i]));
    for (int i = 0; i < nb; i++) scale2 = fmax(scale2, cd_dot(n, &b[i], &b[i]));
    double eps = 1e-12 * (1 + sqrt(scale2));
    *overlap = false;
    for (int it = 0; it < 128; it++) {
        double vv2 = cd_dot(n, &v, &v);
        if (vv2 <= eps * eps || k == n + 1) {
            *overlap = true;
            break;
        }
        fs_vec nv;
        for (int j = 0; j < FS_NMAX; j++) nv.v[j] = -v.v[j];
        sv w = support(n, na, a, nb, b, &nv);
        if (vv2 - cd_dot(n, &v, &w.w) <= 1e-13 * vv2 + eps * eps) break;
        bool dup = false;
        for (int i = 0; i < k; i++)
            if (Y[i].ia == w.ia && Y[i].ib == w.ib) dup = true;
        if (dup) break;
        int prevk = k;
        memcpy(prevY, Y, sizeof(sv) * (size_t)k);
        Y[k++] = w;
        fs_vec v2 = simplex_closest(n, &k, Y);
        if (cd_dot(n, &v2, &v2) >= vv2) { /* no progress: keep the previous simplex */
            memcpy(Y, prevY, sizeof(sv) * (size_t)prevk);
            k = prevk;
            break;
        }
        v = v2;
    }
    /* witnesses from the barycentrics of the final simplex */
    fs_vec pts[FS_NMAX + 1] = { { { 0 } } };
    for (int i = 0; i < k; i++) pts[i] = Y[i].w;
    double lam[FS_NMAX + 1] = { 0 };
    if (!affine_closest(n, k, pts, lam)) {
        for (int i = 0; i < k; i++) lam[i] = 1.0 / k;
    }
    fs_vec pa = fs_vzero(), pb = fs_vzero();
    for (int i = 0; i < k; i++) {
        pa = fs_vmad(n, pa, a[Y[i].ia], lam[i]);
        pb = fs_vmad(n, pb, b[Y[i].ib], lam[i]);
    }
    if (wa) *wa = pa;
    if (wb) *wb = pb;
    if (*overlap) return 0;
    return fs_vnorm(n, v);
}

double cc_gjk_dist(int n, int na, const fs_vec *a, int nb, const fs_vec *b)
{
    bool ov;
    return gjk(n, na, a, nb, b, NULL, NULL, &ov);
}

/* Depth of the origin inside conv(A - B): the nearest facet of the hull of the Minkowski difference.
 * "QJ" joggles the input so that flat differences (coplanar overlap, 2m < n) still give a hull
 * whose nearest facet is the flat direction at depth ~0. */
/* qhull's message sink, opened once for the process (call_once: solves may run in several threads) */
static FILE *collide__devnull;
static once_flag collide__devnull_once = ONCE_FLAG_INIT;
static void collide__open_devnull(void) { collide__devnull = fopen("/dev/null", "w"); }

static double md_depth(int n, int na, const fs_vec *a, int nb, const fs_vec *b, fs_vec *u, fs_vec *wa, fs_vec *wb)
{
    call_once(&collide__devnull_once, collide__open_devnull);
    FILE *devnull = collide__devnull;
    int np = na * nb;
    coordT *pts = malloc(sizeof(coordT) * (size_t)(np * n));
    if (!pts) return 0;
    for (int i = 0; i < na; i++)
        for (int j = 0; j < nb; j++)
            for (int k = 0; k < n; k++) pts[(i * nb + j) * n + k] = a[i].v[k] - b[j].v[k];
    qhT qh_qh;
    qhT *qh = &qh_qh;
    qh_zero(qh, devnull ? devnull : stderr);
    char flags[] = "qhull QJ";
    int exitcode = qh_new_qhull(qh, n, np, pts, False, flags, NULL, devnull ? devnull : stderr);
    double best = INFINITY;
    *u = fs_vbasis(n, n - 1);
    *wa = a[0];
    *wb = b[0];
    if (!exitcode) {
        facetT *facet, *bf = NULL;
        FORALLfacets
        {
            double d = -facet->offset;
            if (d < best) {
                best = d;
                bf = facet;
            }
        }
        if (bf) {
            for (int k = 0; k < n; k++) u->v[k] = bf->normal[k];
            /* witnesses: barycentrics of depth*u in the facet simplex */
            fs_vec fp[FS_NMAX + 1];
            int ia[FS_NMAX + 1], ib[FS_NMAX + 1], c = 0;
            vertexT *vertex, **vertexp;
            FOREACHvertex_(bf->vertices)
            {
                if (c > FS_NMAX) break;
                int id = qh_pointid(qh, vertex->point);
                ia[c] = id / nb;
                ib[c] = id % nb;
                fp[c] = fs_vsub(n, fs_vsub(n, a[ia[c]], b[ib[c]]), fs_vscale(n, *u, best));
                c++;
            }
            double lam[FS_NMAX + 1];
            if (c == 0 || !affine_closest(n, c, fp, lam))
                for (int i = 0; i < c; i++) lam[i] = 1.0 / c;
            fs_vec pa = fs_vzero(), pb = fs_vzero();
            for (int i = 0; i < c; i++) {
                pa = fs_vmad(n, pa, a[ia[i]], lam[i]);
                pb = fs_vmad(n, pb, b[ib[i]], lam[i]);
            }
            if (c) {
                *wa = pa;
                *wb = pb;
            }
        }
    }
    qh_freeqhull(qh, !qh_ALL);
    int curlong, totlong;
    qh_memfreeshort(qh, &curlong, &totlong);
    free(pts);
    if (!isfinite(best)) best = 0;
    return fmax(best, 0);
}

double cc_signed_dist(int n, int na, const fs_vec *a, int nb, const fs_vec *b, fs_vec *u, fs_vec *wa, fs_vec *wb)
{
    bool ov;
    fs_vec pa, pb;
    double d = gjk(n, na, a, nb, b, &pa, &pb, &ov);
    if (!ov && d > 0) {
        *wa = pa;
        *wb = pb;
        *u = fs_vscale(n, fs_vsub(n, pa, pb), -1.0 / d); /* phi = u.(a - b) = -d */
        return -d;
    }
    return md_depth(n, na, a, nb, b, u, wa, wb);
}

/* The solver's signed distance: exact (GJK) while the hulls are apart; when they overlap, the
 * smallest overlap width over the candidate directions dirs (and their opposites) instead of the
 * exact depth. That is an upper bound of the depth (the exact depth is the smallest width over
 * every direction), continuous in the poses (a minimum of continuous widths), zero when the hulls
 * touch, and positive while they overlap along every candidate, so it steers the descent the same
 * way; an accepted pose has no overlapping hulls at all (its thick penetration is at most
 * pen_tol < thickness, i.e. GJK distance > 0), so acceptance never rests on it. The exact depth
 * (qhull on the Minkowski difference) was 75-85% of the time of red_blue3 and of the 6-D torus. */
double cc_contact_dist(int n, int na, const fs_vec *a, int nb, const fs_vec *b, int ndirs, const fs_vec *dirs, fs_vec *u, fs_vec *wa,
                       fs_vec *wb)
{
    bool ov;
    fs_vec pa, pb;
    double d = gjk(n, na, a, nb, b, &pa, &pb, &ov);
    if (!ov && d > 0) {
        *wa = pa;
        *wb = pb;
        *u = fs_vscale(n, fs_vsub(n, pa, pb), -1.0 / d); /* phi = u.(a - b) = -d */
        return -d;
    }
    double best = INFINITY, scale2 = 0;
    int bk = -1;
    for (int k = 0; k < 2 * ndirs; k++) {
        const fs_vec *e = &dirs[k / 2];
        double sg = k & 1 ? -1 : 1, el = cd_dot(n, e, e);
        if (el < 1e-24) continue;
        double amax = -INFINITY, bmin = INFINITY;
        for (int i = 0; i < na; i++) amax = fmax(amax, sg * cd_dot(n, &a[i], e));
        for (int i = 0; i < nb; i++) bmin = fmin(bmin, sg * cd_dot(n, &b[i], e));
        double w = (amax - bmin) / sqrt(el);
        if (w < best) {
            best = w;
            bk = k;
        }
    }
    if (bk < 0) return md_depth(n, na, a, nb, b, u, wa, wb);
    for (int i = 0; i < na; i++) scale2 = fmax(scale2, cd_dot(n, &a[i], &a[i]));
    for (int i = 0; i < nb; i++) scale2 = fmax(scale2, cd_dot(n, &b[i], &b[i]));
    double el = sqrt(cd_dot(n, &dirs[bk / 2], &dirs[bk / 2]));
    *u = fs_vscale(n, dirs[bk / 2], (bk & 1 ? -1 : 1) / el);
    /* witnesses: the mean of each body's vertices on its supporting plane (a face's centre for
     * a face contact, so the push does not twist the bodies) */
    double tol = 1e-9 * (1 + sqrt(scale2)), amax = -INFINITY, bmin = INFINITY;
    for (int i = 0; i < na; i++) amax = fmax(amax, cd_dot(n, &a[i], u));
    for (int i = 0; i < nb; i++) bmin = fmin(bmin, cd_dot(n, &b[i], u));
    fs_vec sa = fs_vzero(), sb = fs_vzero();
    int ca = 0, cb = 0;
    for (int i = 0; i < na; i++)
        if (cd_dot(n, &a[i], u) >= amax - tol) {
            sa = fs_vadd(n, sa, a[i]);
            ca++;
        }
    for (int i = 0; i < nb; i++)
        if (cd_dot(n, &b[i], u) <= bmin + tol) {
            sb = fs_vadd(n, sb, b[i]);
            cb++;
        }
    *wa = fs_vscale(n, sa, 1.0 / ca);
    *wb = fs_vscale(n, sb, 1.0 / cb);
    return fmax(best, 0);
}

double fs_concat_signed_dist(int n, int na, const fs_vec *a, int nb, const fs_vec *b, fs_vec *u, fs_vec *wa, fs_vec *wb)
{
    return cc_signed_dist(n, na, a, nb, b, u, wa, wb);
}
