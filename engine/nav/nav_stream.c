/* nav_stream.c - streaming by distance (paper Sec. 7.5, last paragraph): only polytopes whose L2
 * distance in R^n from the camera is within the ray-marching budget (Sec. 7.3) are resident (those
 * reached from the camera's polytope through doors and such polytopes: stream__l2_walk). The L2
 * distance between n-D images is a lower bound of the geodesic distance when the embedding is exact,
 * so no polytope a ray can reach within the budget is left out. We use a lower bound of the L2
 * distance itself (normal offset plus the farthest violated facet half-space in the flat), which keeps
 * that guarantee and costs O(facets) per polytope. Worlds without poses fall back to a lower bound
 * over the door graph (Dijkstra on patch bounding spheres). */
#include <stdlib.h>

#include "nav_local.h"

double fs_nav_poly_l2_lower(const fs_world *w, int poly, fs_vec c)
{
    const fs_polytope *P = &w->polytopes[poly];
    int n = w->n;
    fs_vec rel = fs_vsub(n, c, P->pose.origin);
    /* split into the flat's coordinates x0 (local) and the normal offset h */
    double x0[3] = { 0, 0, 0 }, h2 = 0;
    for (int j = 0; j < n; j++) {
        double s = 0;
        for (int i = 0; i < n; i++) s += P->pose.frame.m[i][j] * rel.v[i];
        if (j < w->m) x0[j] = s;
        else h2 += s * s;
    }
    double out = 0;
    for (int f = 0; f < P->nfacets; f++) out = fmax(out, fs_v3_dot(P->facets[f].normal, x0) - P->facets[f].offset);
    return sqrt(h2 + out * out);
}

/* Radius of a door patch's bounding sphere about its centroid. */
static void stream__patch_sphere(const fs_door *D, double c[3], double *r)
{
    fs_v3_set(c, 0, 0, 0);
    for (int i = 0; i < D->npatch; i++) fs_v3_add(c, D->patch[i], c);
    fs_v3_scale(c, 1.0 / D->npatch, c);
    *r = 0;
    for (int i = 0; i < D->npatch; i++) *r = fmax(*r, fs_v3_dist(c, D->patch[i]));
}

/* The L2 rule by a breadth-first walk over the doors from the camera's polytope, entering only
 * polytopes within the budget: the cost follows the resident set, not the world (a scan of every
 * polytope took 2-10 ms per frame at 10,000 rooms). A ray of length at most `budget` passes only
 * through polytopes within the bound (every point of it is that close in R^n when the embedding is
 * exact), one door after the other from the camera's polytope, so the walk finds each of them. Where
 * a polytope within the bound is reached only through one beyond it, rays stop at that one (it is
 * not resident) whether or not the farther one is resident, so the pictures are the same as with
 * every polytope within the bound. Returns -1 when out of memory. */
static int stream__l2_walk(const fs_world *w, int poly, const double pos[3], double budget, uint8_t *mask)
{
    int np = w->npolytopes;
    int *queue = malloc(sizeof *queue * (size_t)np), *rejected = malloc(sizeof *rejected * (size_t)np);
    if (!queue || !rejected) {
        free(queue);
        free(rejected);
        return -1;
    }
    fs_vec c = fs_pose_point(w, poly, pos);
    int head = 0, tail = 0, nrej = 0;
    mask[poly] = 1;
    queue[tail++] = poly;
    while (head < tail) {
        const fs_polytope *P = &w->polytopes[queue[head++]];
        for (int f = 0; f < P->nfacets; f++)
            for (int k = 0; k < P->facets[f].door_count; k++) {
                int q = w->doors[P->facets[f].first_door + k].to;
                if (mask[q]) continue; /* resident (1) or tested and beyond the budget (2) */
                if (fs_nav_poly_l2_lower(w, q, c) <= budget) {
                    mask[q] = 1;
                    queue[tail++] = q;
                } else {
                    mask[q] = 2;
                    rejected[nrej++] = q;
                }
            }
    }
    for (int i = 0; i < nrej; i++) mask[rejected[i]] = 0;
    free(queue);
    free(rejected);
    return tail;
}

int fs_nav_resident(const fs_world *w, int poly, const double pos[3], double budget, uint8_t *mask)
{
    int np = w->npolytopes, count = 0;
    memset(mask, 0, (size_t)np);
    if (w->has_poses && w->n > w->m) {
        if ((count = stream__l2_walk(w, poly, pos, budget, mask)) >= 0) return count;
        fs_vec c = fs_pose_point(w, poly, pos); /* out of memory: every polytope within the bound */
        memset(mask, 0, (size_t)np);
        count = 0;
        for (int p = 0; p < np; p++)
            if (p == poly || fs_nav_poly_l2_lower(w, p, c) <= budget) {
                mask[p] = 1;
                count++;
            }
        return count;
    }
    /* Door-graph lower bound: distance to a door >= |x - c| - r for the patch's bounding sphere; between
     * two doors of one polytope likewise. Dijkstra over door entries (door index = entered via). */
    double *best = malloc(sizeof *best * (size_t)(w->ndoors + 1));
    uint8_t *done = calloc((size_t)w->ndoors + 1, 1);
    if (!best || !done) {
        free(best);
        free(done);
        for (int p = 0; p < np; p++) mask[p] = 1; /* out of memory: everything resident is still correct */
        return np;
    }
    for (int d = 0; d < w->ndoors; d++) {
        best[d] = INFINITY;
        if (w->doors[d].from == poly) {
            double cc[3], r;
            stream__patch_sphere(&w->doors[d], cc, &r);
            best[d] = fmax(0.0, fs_v3_dist(pos, cc) - r);
        }
    }
    mask[poly] = 1;
    count = 1;
    for (;;) {
        int u = -1;
        for (int d = 0; d < w->ndoors; d++)
            if (!done[d] && best[d] <= budget && (u < 0 || best[d] < best[u])) u = d;
        if (u < 0) break;
        done[u] = 1;
        const fs_door *D = &w->doors[u];
        if (!mask[D->to]) {
            mask[D->to] = 1;
            count++;
        }
        /* from the entry patch (the twin, in D->to coordinates) to the other doors of D->to */
        double ce[3], re;
        stream__patch_sphere(&w->doors[D->twin], ce, &re);
        for (int e = 0; e < w->ndoors; e++) {
            if (w->doors[e].from != D->to || done[e]) continue;
            double cc[3], r;
            stream__patch_sphere(&w->doors[e], cc, &r);
            double nd = best[u] + fmax(0.0, fs_v3_dist(ce, cc) - r - re);
            if (nd < best[e]) best[e] = nd;
        }
    }
    free(best);
    free(done);
    return count;
}
