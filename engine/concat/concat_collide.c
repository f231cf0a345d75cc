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

typedef struct sv { fs_vec w; int ia, ib; } sv;

/* Closest point to the origin of the affine hull of k points (Sum lambda = 1); false if degenerate. */
static bool affine_closest(int n, int k, const fs_vec *y, double *lam)
{
    if (k == 1) { lam[0] = 1; return true; }
    fs_mat G = fs_mzero();
    fs_vec rhs = fs_vzero();
    fs_vec d[FS_NMAX + 1];
    for (int i = 1; i < k; i++) d[i - 1] = fs_vsub(n, y[i], y[0]);
    for (int i = 0; i < k - 1; i++) {
        for (int j = 0; j < k - 1; j++) G.m[i][j] = fs_vdot(n, d[i], d[j]);
        rhs.v[i] = -fs_vdot(n, d[i], y[0]);
    }
    fs_vec mu;
    if (fs_solve(k - 1, &G, rhs, &mu) != FS_MATH_OK) return false;
    double s = 0;
    for (int i = 0; i < k - 1; i++) { lam[i + 1] = mu.v[i]; s += mu.v[i]; }
    lam[0] = 1 - s;
    return true;
}

/* Johnson's sub-algorithm by enumeration: the closest point of conv(Y) is the smallest of the
 * affine-hull closest points of the faces whose barycentrics are all positive. */
static fs_vec simplex_closest(int n, int *k, sv *Y)
{
    int kk = *k, best_mask = 1;
    double best = INFINITY;
    fs_vec bestv = Y[0].w;
    for (int mask = 1; mask < (1 << kk); mask++) {
        fs_vec pts[FS_NMAX + 1];
        int idx[FS_NMAX + 1], c = 0;
        for (int i = 0; i < kk; i++) if (mask & (1 << i)) { idx[c] = i; pts[c++] = Y[i].w; }
        double lam[FS_NMAX + 1];
        if (!affine_closest(n, c, pts, lam)) continue;
        bool ok = true;
        for (int i = 0; i < c; i++) if (lam[i] < -1e-12) ok = false;
        if (!ok) continue;
        fs_vec v = fs_vzero();
        for (int i = 0; i < c; i++) v = fs_vmad(n, v, pts[i], lam[i]);
        double d2 = fs_vdot(n, v, v);
        if (d2 < best) { best = d2; bestv = v; best_mask = mask; }
        (void)idx;
    }
    sv nY[FS_NMAX + 1];
    int c = 0;
    for (int i = 0; i < kk; i++) if (best_mask & (1 << i)) nY[c++] = Y[i];
    memcpy(Y, nY, sizeof(sv) * (size_t)c);   /* keep the supporting face only */
    *k = c;
    return bestv;
}

static sv support(int n, int na, const fs_vec *a, int nb, const fs_vec *b, fs_vec d)
{
    int ia = 0, ib = 0;
    double ba = -INFINITY, bb = INFINITY;
    for (int i = 0; i < na; i++) { double t = fs_vdot(n, a[i], d); if (t > ba) { ba = t; ia = i; } }
    for (int i = 0; i < nb; i++) { double t = fs_vdot(n, b[i], d); if (t < bb) { bb = t; ib = i; } }
    sv s = { fs_vsub(n, a[ia], b[ib]), ia, ib };
    return s;
}

/* GJK: returns the distance (0 when the hulls overlap) and witness points. */
static double gjk(int n, int na, const fs_vec *a, int nb, const fs_vec *b, fs_vec *wa, fs_vec *wb, bool *overlap)
{
    sv Y[FS_NMAX + 1];
    int k = 1;
    Y[0].w = fs_vsub(n, a[0], b[0]); Y[0].ia = 0; Y[0].ib = 0;
    fs_vec v = Y[0].w;
    double scale = 0;
    for (int i = 0; i < na; i++) scale = fmax(scale, fs_vnorm(n, a[i]));
    for (int i = 0; i < nb; i++) scale = fmax(scale, fs_vnorm(n, b[i]));
    double eps = 1e-12 * (1 + scale);
    *overlap = false;
    for (int it = 0; it < 128; it++) {
        double vv = fs_vnorm(n, v);
        if (vv <= eps || k == n + 1) { *overlap = true; break; }
        sv w = support(n, na, a, nb, b, fs_vscale(n, v, -1));
        if (vv * vv - fs_vdot(n, v, w.w) <= 1e-13 * vv * vv + eps * eps) break;
        bool dup = false;
        for (int i = 0; i < k; i++) if (Y[i].ia == w.ia && Y[i].ib == w.ib) dup = true;
        if (dup) break;
        Y[k++] = w;
        v = simplex_closest(n, &k, Y);
    }
    /* witnesses from the barycentrics of the final simplex */
    fs_vec pts[FS_NMAX + 1] = {{{0}}};
    for (int i = 0; i < k; i++) pts[i] = Y[i].w;
    double lam[FS_NMAX + 1] = {0};
    if (!affine_closest(n, k, pts, lam)) { for (int i = 0; i < k; i++) lam[i] = 1.0 / k; }
    fs_vec pa = fs_vzero(), pb = fs_vzero();
    for (int i = 0; i < k; i++) { pa = fs_vmad(n, pa, a[Y[i].ia], lam[i]); pb = fs_vmad(n, pb, b[Y[i].ib], lam[i]); }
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
    *wa = a[0]; *wb = b[0];
    if (!exitcode) {
        facetT *facet, *bf = NULL;
        FORALLfacets {
            double d = -facet->offset;
            if (d < best) { best = d; bf = facet; }
        }
        if (bf) {
            for (int k = 0; k < n; k++) u->v[k] = bf->normal[k];
            /* witnesses: barycentrics of depth*u in the facet simplex */
            fs_vec fp[FS_NMAX + 1];
            int ia[FS_NMAX + 1], ib[FS_NMAX + 1], c = 0;
            vertexT *vertex, **vertexp;
            FOREACHvertex_(bf->vertices) {
                if (c > FS_NMAX) break;
                int id = qh_pointid(qh, vertex->point);
                ia[c] = id / nb; ib[c] = id % nb;
                fp[c] = fs_vsub(n, fs_vsub(n, a[ia[c]], b[ib[c]]), fs_vscale(n, *u, best));
                c++;
            }
            double lam[FS_NMAX + 1];
            if (c == 0 || !affine_closest(n, c, fp, lam)) for (int i = 0; i < c; i++) lam[i] = 1.0 / c;
            fs_vec pa = fs_vzero(), pb = fs_vzero();
            for (int i = 0; i < c; i++) { pa = fs_vmad(n, pa, a[ia[i]], lam[i]); pb = fs_vmad(n, pb, b[ib[i]], lam[i]); }
            if (c) { *wa = pa; *wb = pb; }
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
        *wa = pa; *wb = pb;
        *u = fs_vscale(n, fs_vsub(n, pa, pb), -1.0 / d);   /* phi = u.(a - b) = -d */
        return -d;
    }
    return md_depth(n, na, a, nb, b, u, wa, wb);
}

double fs_concat_signed_dist(int n, int na, const fs_vec *a, int nb, const fs_vec *b, fs_vec *u, fs_vec *wa, fs_vec *wb)
{
    return cc_signed_dist(n, na, a, nb, b, u, wa, wb);
}
