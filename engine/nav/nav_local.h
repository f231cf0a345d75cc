/* nav_local.h - private to the nav module's files: the shared 3-vector and 4x4 affine helpers
 * (engine/base/fs_vec3.h) and the public header. Not part of the public API. */
#ifndef NAV_LOCAL_H
#define NAV_LOCAL_H

#include <math.h>
#include <string.h>

#include "fs_nav.h"
#include "fs_vec3.h"

/* Smallest in-plane distance from x to the edges of the convex polygon v[0..n) (plane normal nrm),
 * positive inside: the walls' holes and the graph's door nodes test door patches with it. */
static inline double nav__convex_margin(int n, const double (*v)[3], const double nrm[3], const double x[3])
{
    double cen[3] = { 0, 0, 0 }, best = INFINITY;
    for (int i = 0; i < n; i++) fs_v3_add(cen, v[i], cen);
    fs_v3_scale(cen, 1.0 / n, cen);
    for (int i = 0; i < n; i++) {
        const double *a = v[i], *b = v[(i + 1) % n];
        double e[3], in[3], ra[3], rc[3];
        fs_v3_sub(b, a, e);
        fs_v3_cross(nrm, e, in);
        fs_v3_normalize(in);
        fs_v3_sub(cen, a, rc);
        if (fs_v3_dot(in, rc) < 0) fs_v3_scale(in, -1.0, in);
        fs_v3_sub(x, a, ra);
        best = fmin(best, fs_v3_dot(in, ra));
    }
    return best;
}

#endif
