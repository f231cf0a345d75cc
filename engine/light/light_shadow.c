/* light_shadow.c - the intrinsic shadow ray of a light-ray path (paper Section 4.2, Fig. 7c-7f) and an
 * independent visibility check that uses no path set (for tests and the agreement report). */
#include <stdlib.h>
#include <string.h>

#include "light_local.h"

const char *fs_light_vis_name(fs_light_vis v)
{
    switch (v) {
    case FS_LIGHT_LIT: return "lit";
    case FS_LIGHT_BLOCKED: return "blocked";
    case FS_LIGHT_WALL: return "wall";
    case FS_LIGHT_WRONG_DOOR: return "wrong_door";
    case FS_LIGHT_SHORT: return "short";
    case FS_LIGHT_FACING: return "facing";
    case FS_LIGHT_BUDGET: return "budget";
    }
    return "?";
}

/* Is local point x (on the door's facet plane) inside door d's patch, within tol? The same test as
 * fs_world_door_at, but for one given door: the shadow ray must leave through exactly this one. */
static bool light__in_patch(const fs_world *w, const fs_door *d, const double x[3], double tol)
{
    if (w->m == 2) {
        double e[3], r[3];
        fs_v3_sub(d->patch[1], d->patch[0], e);
        fs_v3_sub(x, d->patch[0], r);
        double el2 = fs_v3_dot(e, e), el = sqrt(el2);
        double s = fs_v3_dot(r, e) / el2;
        if (s < -tol / el || s > 1 + tol / el) return false;
        double perp[3];
        fs_v3_mad(r, e, -s, perp);
        return fs_v3_len(perp) <= tol;
    }
    const double *nrm = w->polytopes[d->from].facets[d->facet].normal;
    int pos = 0, neg = 0;
    for (int i = 0; i < d->npatch; i++) {
        double e[3], r[3], c[3];
        fs_v3_sub(d->patch[(i + 1) % d->npatch], d->patch[i], e);
        fs_v3_sub(x, d->patch[i], r);
        fs_v3_cross(e, r, c);
        double el = fs_v3_len(e);
        double s = fs_v3_dot(c, nrm) / (el > 0 ? el : 1.0);
        if (s > tol) pos++;
        else if (s < -tol) neg++;
    }
    return !(pos && neg);
}

/* The shadow ray's rule: it must leave through exactly the path's doors (twin(d_k) first), then
 * reach the light in the light's own polytope. */
typedef struct light_shadow_state {
    const fs_light_paths *lp;
    const fs_light_path *p;
    fs_light_vis vis;
    int taken; /* the path's doors crossed so far (cut faces are crossed without taking one) */
} light_shadow_state;

/* The cut face (fs_door.cut) of facet f of poly that holds xe, or -1. */
static int light__cut_at(const fs_world *w, int poly, int f, const double xe[3])
{
    const fs_facet *fc = &w->polytopes[poly].facets[f];
    for (int e = fc->first_door; e < fc->first_door + fc->door_count; e++)
        if (w->doors[e].cut && light__in_patch(w, &w->doors[e], xe, LIGHT_DOOR_TOL)) return e;
    return -1;
}

static int light__shadow_visit(void *user, const fs_world *w, const light_seg *s, int f, double te, const double xe[3])
{
    light_shadow_state *ss = user;
    const fs_light_path *p = ss->p;
    double to;
    /* A cut face on the way is crossed without taking one of the path's doors (docs/lighting.md "Cut
     * faces"); the pieces are convex, so a straight segment crosses each cut plane once at most and
     * a walk with more steps than the world has doors is not a path's. */
    if (s->crossings > p->door_count + w->ndoors + 1) {
        ss->vis = FS_LIGHT_WALL;
        return -1;
    }
    if (ss->taken == p->door_count) {
        /* In the light's own polytope: convex and the light strictly inside, so only objects can block
         * (in its room: a cut face before the light leads on to the light's piece). */
        int cd = f >= 0 && te < s->left && w->has_cut_doors ? light__cut_at(w, s->poly, f, xe) : -1;
        if (cd >= 0) {
            if (light__nearest_object(w, s->poly, s->x, s->d, LIGHT_T_MIN, te, &to) >= 0) {
                ss->vis = FS_LIGHT_BLOCKED;
                return -1;
            }
            return cd;
        }
        if (f >= 0 && te < s->left) ss->vis = FS_LIGHT_WALL;
        else if (light__nearest_object(w, s->poly, s->x, s->d, LIGHT_T_MIN, s->left, &to) >= 0) ss->vis = FS_LIGHT_BLOCKED;
        else ss->vis = FS_LIGHT_LIT;
        return -1;
    }
    int wd = w->doors[ss->lp->doors[p->first_door + p->door_count - 1 - ss->taken]].twin;
    const fs_door *W = &w->doors[wd];
    if (f < 0) {
        ss->vis = FS_LIGHT_WALL;
        return -1;
    }
    if (light__nearest_object(w, s->poly, s->x, s->d, LIGHT_T_MIN, fmin(te, s->left), &to) >= 0) {
        ss->vis = FS_LIGHT_BLOCKED;
        return -1;
    }
    if (s->left <= te) {
        ss->vis = FS_LIGHT_SHORT;
        return -1;
    } /* I' lies before the door: not this path's geometry */
    if (s->poly != W->from || f != W->facet || !light__in_patch(w, W, xe, LIGHT_DOOR_TOL)) {
        /* Fig. 7e: another door (an invalid polytope); Fig. 7d: a wall, i.e. empty space beyond; unless
         * that door is a cut face or another part of the path's designed door (fs_door.group) */
        int e = fs_world_door_at(w, s->poly, f, xe, LIGHT_DOOR_TOL);
        if (e >= 0 && w->has_cut_doors) {
            int cd = light__cut_at(w, s->poly, f, xe);
            if (cd >= 0) return cd;
            if (w->doors[e].group == W->group) {
                ss->taken++;
                return e;
            }
        }
        ss->vis = e >= 0 ? FS_LIGHT_WRONG_DOOR : FS_LIGHT_WALL;
        return -1;
    }
    ss->taken++;
    return wd;
}

fs_light_vis fs_light_visible(const fs_world *w, const fs_light_paths *lp, int path, int poly, const double q[3],
                              const double nrm[3], double light_pos[3], double *dist)
{
    if (path < 0 || path >= lp->npaths || lp->paths[path].polytope != poly) return FS_LIGHT_BUDGET;
    const fs_light_path *p = &lp->paths[path];
    double o[3], ld[3];
    if (nrm) fs_v3_mad(q, nrm, FS_LIGHT_SHADOW_OFFSET, o);
    else fs_v3_copy(o, q);
    fs_v3_sub(p->light_pos, o, ld);
    double len = fs_v3_len(ld);
    if (light_pos) fs_v3_copy(light_pos, p->light_pos);
    if (dist) *dist = len;
    if (nrm && fs_v3_dot(nrm, ld) <= 0) return FS_LIGHT_FACING;
    if (len > lp->max_distance) return FS_LIGHT_BUDGET;
    if (!(len > 0)) return FS_LIGHT_LIT;
    /* Fig. 7c: in the flattened (unfolded) polytopes the shadow ray is the straight segment o -> I'.
     * Walk it one polytope at a time, back through the path's doors in reverse order. */
    double d[3];
    fs_v3_scale(ld, 1.0 / len, d);
    light_shadow_state ss = { lp, p, FS_LIGHT_LIT, 0 };
    light__walk_segment(w, poly, o, d, len, light__shadow_visit, &ss);
    return ss.vis;
}

/* ---------------------------------------------------------------- independent check */

typedef struct light_check {
    const fs_world *w;
    double o[3];
    const double *nrm;
    int start_poly;
    int max_crossings;
    double max_distance;
    long long nodes, max_nodes;
    int *seq; /* e_1..e_k: doors taken outward from q's polytope */
    int *walked;
    int *fwd;
    fs_light_check_fn fn;
    void *user;
    int found;
    bool overflow;
} light_check;

static double light__segdist(const double p[3], const double a[3], const double b[3])
{
    double e[3], r[3], c[3];
    fs_v3_sub(b, a, e);
    fs_v3_sub(p, a, r);
    double ee = fs_v3_dot(e, e);
    double s = ee > 0 ? fmin(1.0, fmax(0.0, fs_v3_dot(r, e) / ee)) : 0.0;
    fs_v3_mad(a, e, s, c);
    return fs_v3_dist(p, c);
}

/* Lower bound of the distance from p to a convex patch given by its vertices: the patch's plane
 * distance when the foot is inside, else the nearest edge (exact for convex patches). */
static double light__patch_dist(int m, int n, const double (*v)[3], const double p[3])
{
    if (m == 2) return light__segdist(p, v[0], v[1]);
    double nrm[3] = { 0, 0, 0 };
    for (int i = 0; i < n; i++) {
        const double *a = v[i], *b = v[(i + 1) % n];
        nrm[0] += (a[1] - b[1]) * (a[2] + b[2]);
        nrm[1] += (a[2] - b[2]) * (a[0] + b[0]);
        nrm[2] += (a[0] - b[0]) * (a[1] + b[1]);
    }
    double nl = fs_v3_len(nrm);
    fs_v3_scale(nrm, 1.0 / nl, nrm);
    double r[3], f[3];
    fs_v3_sub(p, v[0], r);
    double h = fs_v3_dot(r, nrm);
    fs_v3_mad(p, nrm, -h, f);
    int pos = 0, neg = 0;
    for (int i = 0; i < n; i++) {
        double e[3], rr[3], c[3];
        fs_v3_sub(v[(i + 1) % n], v[i], e);
        fs_v3_sub(f, v[i], rr);
        fs_v3_cross(e, rr, c);
        if (fs_v3_dot(c, nrm) >= 0) pos++;
        else neg++;
    }
    if (!pos || !neg) return fabs(h);
    double best = INFINITY;
    for (int i = 0; i < n; i++) best = fmin(best, light__segdist(p, v[i], v[(i + 1) % n]));
    return best;
}

static void light__check_dfs(light_check *ck, int poly, int depth, int entry_facet, const double M[4][4])
{
    const fs_world *w = ck->w;
    if (ck->overflow) return;
    if (++ck->nodes > ck->max_nodes) {
        ck->overflow = true;
        return;
    }
    const fs_polytope *P = &w->polytopes[poly];
    /* Every light of this polytope, unfolded into q's polytope along e_1..e_k: is the straight
     * segment to that copy a valid ray that crosses exactly these doors? */
    for (int i = 0; i < P->light_count; i++) {
        int l = P->first_light + i;
        double I[3], ld[3];
        fs_m4_point(M, w->lights[l].pos, I);
        fs_v3_sub(I, ck->o, ld);
        double len = fs_v3_len(ld);
        if (len > ck->max_distance) continue;
        if (ck->nrm && fs_v3_dot(ck->nrm, ld) <= 0) continue;
        int end = -1, nw = 0;
        double d[3];
        fs_v3_scale(ld, 1.0 / len, d);
        if (!light__walk(w, ck->start_poly, ck->o, d, len, ck->max_crossings, &end, ck->walked, ck->max_crossings + 1, &nw))
            continue;
        if (end != poly || nw != depth || memcmp(ck->walked, ck->seq, sizeof(int) * (size_t)depth) != 0) continue;
        for (int j = 0; j < depth; j++) ck->fwd[j] = w->doors[ck->seq[depth - 1 - j]].twin;
        ck->found++;
        if (ck->fn) ck->fn(ck->user, l, depth, ck->fwd, I);
    }
    if (depth >= ck->max_crossings) return;
    for (int f = 0; f < P->nfacets; f++) {
        if (f == entry_facet) continue;
        for (int k = 0; k < P->facets[f].door_count; k++) {
            int e = P->facets[f].first_door + k;
            const fs_door *D = &w->doors[e];
            double pv[FS_MAX_PATCH_VERTS][3];
            for (int j = 0; j < D->npatch; j++) fs_m4_point(M, D->patch[j], pv[j]);
            if (light__patch_dist(w->m, D->npatch, (const double(*)[3])pv, ck->o) > ck->max_distance) continue;
            double M2[4][4];
            fs_m4_mul(M, (const double(*)[4])w->doors[D->twin].xform, M2);
            ck->seq[depth] = e;
            light__check_dfs(ck, D->to, depth + 1, D->to_facet, (const double(*)[4])M2);
            if (ck->overflow) return;
        }
    }
}

int fs_light_check_point(const fs_world *w, int poly, const double q[3], const double nrm[3], int max_crossings,
                         double max_distance, long long max_nodes, fs_light_check_fn fn, void *user)
{
    light_check ck;
    memset(&ck, 0, sizeof ck);
    ck.w = w;
    if (nrm) fs_v3_mad(q, nrm, FS_LIGHT_SHADOW_OFFSET, ck.o);
    else fs_v3_copy(ck.o, q);
    ck.nrm = nrm;
    ck.start_poly = poly;
    ck.max_crossings = max_crossings >= 0 ? max_crossings : w->render.max_crossings;
    ck.max_distance = max_distance > 0 ? max_distance : w->render.max_distance;
    ck.max_nodes = max_nodes > 0 ? max_nodes : 1000000;
    ck.fn = fn;
    ck.user = user;
    size_t n = (size_t)ck.max_crossings + 2;
    ck.seq = malloc(sizeof(int) * n);
    ck.walked = malloc(sizeof(int) * n);
    ck.fwd = malloc(sizeof(int) * n);
    if (!ck.seq || !ck.walked || !ck.fwd) {
        free(ck.seq);
        free(ck.walked);
        free(ck.fwd);
        return -1;
    }
    double I4[4][4] = { { 1, 0, 0, 0 }, { 0, 1, 0, 0 }, { 0, 0, 1, 0 }, { 0, 0, 0, 1 } };
    light__check_dfs(&ck, poly, 0, -1, (const double(*)[4])I4);
    free(ck.seq);
    free(ck.walked);
    free(ck.fwd);
    return ck.overflow ? -1 : ck.found;
}
