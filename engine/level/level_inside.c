/* level_inside.c - point in closed mesh by ray parity (level_inside.h). */
#define _GNU_SOURCE /* qsort_r */
#include "level_inside.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Probe directions: not along axes or diagonals, so axis-aligned meshes (boxes, grids) are not
 * grazed; the next one is tried when a hit falls within a relative 1e-9 of an edge. */
static const double k_dirs[][3] = {
    { 0.5773, 0.6143, 0.5380 },
    { -0.3718, 0.8211, -0.4330 },
    { 0.7071, -0.2182, 0.6727 },
    { -0.6030, -0.5523, 0.5757 },
    { 0.1365, -0.9101, -0.3911 },
    { -0.8433, 0.1910, -0.5023 },
    { 0.2990, 0.3320, -0.8946 },
};

int level_point_in_tris(const fs_tri *tris, int n, const double p[3])
{
    for (size_t di = 0; di < sizeof k_dirs / sizeof k_dirs[0]; di++) {
        const double *d = k_dirs[di];
        int crossings = 0;
        bool grazed = false;
        for (int t = 0; t < n && !grazed; t++) {
            const double *a = tris[t].v[0], *b = tris[t].v[1], *c = tris[t].v[2];
            double e1[3], e2[3], s[3], h[3], q[3];
            for (int k = 0; k < 3; k++) {
                e1[k] = b[k] - a[k];
                e2[k] = c[k] - a[k];
                s[k] = p[k] - a[k];
            }
            h[0] = d[1] * e2[2] - d[2] * e2[1];
            h[1] = d[2] * e2[0] - d[0] * e2[2];
            h[2] = d[0] * e2[1] - d[1] * e2[0];
            double det = e1[0] * h[0] + e1[1] * h[1] + e1[2] * h[2];
            double scale = sqrt(e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2]) *
                           sqrt(e2[0] * e2[0] + e2[1] * e2[1] + e2[2] * e2[2]);
            if (fabs(det) <= 1e-12 * scale) {
                /* the ray runs parallel to the triangle's plane: a hit only if it lies in that plane */
                double nn[3] = { e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0] };
                double nl = sqrt(nn[0] * nn[0] + nn[1] * nn[1] + nn[2] * nn[2]);
                double dist = nl > 0 ? fabs(s[0] * nn[0] + s[1] * nn[1] + s[2] * nn[2]) / nl : 0.0;
                if (dist <= 1e-9 * sqrt(scale)) grazed = true; /* in the plane: undecided with this ray */
                continue;
            }
            double inv = 1.0 / det;
            double u = (s[0] * h[0] + s[1] * h[1] + s[2] * h[2]) * inv;
            q[0] = s[1] * e1[2] - s[2] * e1[1];
            q[1] = s[2] * e1[0] - s[0] * e1[2];
            q[2] = s[0] * e1[1] - s[1] * e1[0];
            double v = (d[0] * q[0] + d[1] * q[1] + d[2] * q[2]) * inv;
            double tt = (e2[0] * q[0] + e2[1] * q[1] + e2[2] * q[2]) * inv;
            const double eps = 1e-9;
            if (u < -eps || v < -eps || u + v > 1 + eps) continue; /* clearly misses */
            double len = sqrt(scale);
            if (fabs(tt) <= 1e-12 * (len > 0 ? len : 1)) {
                if (u > eps && v > eps && u + v < 1 - eps) return 0; /* on the surface: not strictly inside */
                grazed = true;
                continue;
            }
            if (tt < 0) continue;
            if (u <= eps || v <= eps || u + v >= 1 - eps) {
                grazed = true;
                continue;
            } /* through an edge */
            crossings++;
        }
        if (!grazed) return crossings & 1;
    }
    return -1;
}

static int inside__cmp_pt(const double *a, const double *b)
{
    for (int k = 0; k < 3; k++)
        if (a[k] != b[k]) return a[k] < b[k] ? -1 : 1;
    return 0;
}

/* An edge as two corner indices (3 * triangle + corner), lo at the smaller position. */
typedef struct inside_edge {
    int lo, hi;
} inside_edge;

static const double *inside__corner(const fs_tri *tris, int c) { return tris[c / 3].v[c % 3]; }

static int inside__cmp_edge(const void *pa, const void *pb, void *ctx)
{
    const fs_tri *tris = ctx;
    const inside_edge *a = pa, *b = pb;
    int r = inside__cmp_pt(inside__corner(tris, a->lo), inside__corner(tris, b->lo));
    return r ? r : inside__cmp_pt(inside__corner(tris, a->hi), inside__corner(tris, b->hi));
}

bool level_tris_closed(const fs_tri *tris, int n, bool *nomem)
{
    *nomem = false;
    if (n <= 0) return false;
    inside_edge *e = malloc(sizeof *e * 3 * (size_t)n); /* 24 bytes per triangle */
    if (!e) {
        *nomem = true;
        return false;
    }
    for (int t = 0; t < n; t++)
        for (int j = 0; j < 3; j++) {
            int a = 3 * t + j, b = 3 * t + (j + 1) % 3;
            bool swap = inside__cmp_pt(inside__corner(tris, a), inside__corner(tris, b)) > 0;
            e[3 * t + j] = (inside_edge){ swap ? b : a, swap ? a : b };
        }
    size_t ne = 3 * (size_t)n;
    qsort_r(e, ne, sizeof *e, inside__cmp_edge, (void *)tris);
    bool closed = true;
    for (size_t i = 0; i < ne && closed;) {
        size_t j = i + 1;
        while (j < ne && inside__cmp_edge(&e[i], &e[j], (void *)tris) == 0) j++;
        if ((j - i) & 1) closed = false;
        i = j;
    }
    free(e);
    return closed;
}
