/* light_agree.c - agreement between the path-based shadow rays (fs_light_visible) and the
 * path-free check (fs_light_check_point) at random points: the measurement behind the report. */
#include <stdlib.h>
#include <string.h>

#include "light_local.h"

static double light__rand(uint64_t *s)
{
    *s ^= *s >> 12;
    *s ^= *s << 25;
    *s ^= *s >> 27;
    return (double)((*s * 2685821657736338717ULL) >> 11) * (1.0 / 9007199254740992.0);
}

typedef struct light_seen {
    int light, n;
    int doors[64];
    double pos[3];
} light_seen;
typedef struct light_seen_list {
    light_seen *v;
    int n, cap;
    bool nomem;
} light_seen_list;

static void light__collect(void *user, int light, int ndoors, const int *doors, const double pos[3])
{
    light_seen_list *L = user;
    if (L->n == L->cap) {
        int nc = L->cap ? 2 * L->cap : 16;
        light_seen *nv = realloc(L->v, sizeof *nv * (size_t)nc);
        if (!nv) {
            L->nomem = true;
            return;
        }
        L->v = nv;
        L->cap = nc;
    }
    light_seen *s = &L->v[L->n++];
    s->light = light;
    s->n = ndoors < 64 ? ndoors : 64;
    memcpy(s->doors, doors, sizeof(int) * (size_t)s->n);
    fs_v3_copy(s->pos, pos);
}

/* How close the straight segment o -> target grazes an edge: the smallest distance, over the facets it
 * leaves through, from the exit point to that facet's door-patch edges (or the facet's edges). Walks
 * with the generic rule, so it measures the geometry the two methods might round differently. */
static int light__margin_visit(void *user, const fs_world *w, const light_seg *s, int f, double te, const double xe[3])
{
    double *best = user;
    if (s->crossings >= 256 || f < 0 || te >= s->left) return -1;
    const fs_facet *fa = &w->polytopes[s->poly].facets[f];
    for (int k = 0; k < fa->door_count; k++) {
        const fs_door *D = &w->doors[fa->first_door + k];
        int n = w->m == 2 ? 2 : D->npatch;
        for (int i = 0; i < n; i++) {
            const double *a = D->patch[i], *b = D->patch[(i + 1) % n];
            if (w->m == 2) {
                *best = fmin(*best, fs_v3_dist(xe, a));
                continue;
            }
            double e[3], r[3], c[3];
            fs_v3_sub(b, a, e);
            fs_v3_sub(xe, a, r);
            double ee = fs_v3_dot(e, e), sc = ee > 0 ? fmin(1, fmax(0, fs_v3_dot(r, e) / ee)) : 0;
            fs_v3_mad(a, e, sc, c);
            *best = fmin(*best, fs_v3_dist(xe, c));
        }
    }
    return fs_world_door_at(w, s->poly, f, xe, LIGHT_DOOR_TOL);
}

static double light__margin(const fs_world *w, int poly, const double o[3], const double target[3])
{
    double d[3];
    fs_v3_sub(target, o, d);
    double left = fs_v3_len(d);
    if (!(left > 0)) return INFINITY;
    fs_v3_scale(d, 1.0 / left, d);
    double best = INFINITY;
    light__walk_segment(w, poly, o, d, left, light__margin_visit, &best);
    return best;
}

static bool light__random_point(const fs_world *w, int poly, uint64_t *s, bool on_wall, double q[3], double nrm[3])
{
    const fs_polytope *P = &w->polytopes[poly];
    double lo[3] = { INFINITY, INFINITY, INFINITY }, hi[3] = { -INFINITY, -INFINITY, -INFINITY };
    for (int i = 0; i < P->nverts; i++)
        for (int k = 0; k < 3; k++) {
            lo[k] = fmin(lo[k], P->verts[i][k]);
            hi[k] = fmax(hi[k], P->verts[i][k]);
        }
    for (int tries = 0; tries < 1000; tries++) {
        double x[3] = { 0, 0, 0 };
        for (int k = 0; k < w->m; k++) x[k] = lo[k] + (hi[k] - lo[k]) * light__rand(s);
        if (fs_polytope_sdist(P, x) > -1e-3) continue;
        if (!on_wall) {
            fs_v3_copy(q, x);
            return true;
        }
        int f = (int)(light__rand(s) * P->nfacets) % P->nfacets;
        const fs_facet *fa = &P->facets[f];
        fs_v3_mad(x, fa->normal, -(fs_v3_dot(fa->normal, x) - fa->offset), q);
        if (fs_polytope_sdist(P, q) > 1e-9) continue;
        fs_v3_scale(fa->normal, -1.0, nrm);
        return true;
    }
    return false;
}

/* Pairs whose light gives less than the set's attenuation cutoff are outside the comparison: the
 * set drops them by design (fs_light_config.min_attenuation). */
static bool light__below_cutoff(const fs_world *w, const fs_light_paths *lp, int light, const double o[3], const double I[3])
{
    if (!(lp->min_attenuation > 0)) return false;
    double d = fs_v3_dist(o, I);
    const fs_light *L = &w->lights[light];
    return L->intensity / (1.0 + L->falloff * d * d) < lp->min_attenuation;
}

void fs_light_measure_agreement(const fs_world *w, const fs_light_paths *lp, int points, uint64_t seed,
                                long long max_nodes, fs_light_agreement *out)
{
    memset(out, 0, sizeof *out);
    uint64_t s = seed * 0x9E3779B97F4A7C15ull + 0x2545F4914F6CDD1Dull;
    light_seen_list L = { 0 };
    for (int pt = 0; pt < points; pt++) {
        int poly = (int)(light__rand(&s) * w->npolytopes) % w->npolytopes;
        bool wall = pt & 1;
        double q[3], nrm[3];
        if (!light__random_point(w, poly, &s, wall, q, nrm)) continue;
        const double *np = wall ? nrm : NULL;
        L.n = 0;
        int found = fs_light_check_point(w, poly, q, np, lp->max_crossings, lp->max_distance, max_nodes, light__collect, &L);
        if (found < 0 || L.nomem) {
            out->skipped++;
            continue;
        }
        out->points++;
        bool agree = true;
        double o[3];
        if (np) fs_v3_mad(q, np, FS_LIGHT_SHADOW_OFFSET, o);
        else fs_v3_copy(o, q);
        /* check -> paths */
        for (int i = 0; i < L.n; i++) {
            if (light__below_cutoff(w, lp, L.v[i].light, o, L.v[i].pos)) continue;
            int pi = fs_light_paths_find(lp, poly, L.v[i].light, L.v[i].n, L.v[i].doors);
            fs_light_vis v = pi >= 0 ? fs_light_visible(w, lp, pi, poly, q, np, NULL, NULL) : FS_LIGHT_BUDGET;
            if (v == FS_LIGHT_LIT) {
                out->pairs_both++;
                continue;
            }
            out->pairs_check_only++;
            agree = false;
            if (out->nkept < 16) {
                fs_light_disagreement *dg = &out->kept[out->nkept++];
                dg->poly = poly;
                dg->light = L.v[i].light;
                dg->ndoors = L.v[i].n;
                fs_v3_copy(dg->q, q);
                dg->lit_by_paths = false;
                dg->vis = v;
                dg->margin = light__margin(w, poly, o, L.v[i].pos);
            }
        }
        /* paths -> check */
        for (int i = 0; i < lp->poly_count[poly]; i++) {
            int pi = lp->poly_first[poly] + i;
            out->paths_tested++;
            double I[3];
            if (fs_light_visible(w, lp, pi, poly, q, np, I, NULL) != FS_LIGHT_LIT) continue;
            const fs_light_path *p = &lp->paths[pi];
            if (light__below_cutoff(w, lp, p->light, o, I)) continue;
            bool seen = false;
            for (int j = 0; j < L.n && !seen; j++)
                seen = L.v[j].light == p->light && L.v[j].n == p->door_count &&
                       memcmp(L.v[j].doors, lp->doors + p->first_door, sizeof(int) * (size_t)p->door_count) == 0;
            if (seen) continue;
            out->pairs_paths_only++;
            agree = false;
            if (out->nkept < 16) {
                fs_light_disagreement *dg = &out->kept[out->nkept++];
                dg->poly = poly;
                dg->light = p->light;
                dg->ndoors = p->door_count;
                fs_v3_copy(dg->q, q);
                dg->lit_by_paths = true;
                dg->vis = FS_LIGHT_LIT;
                dg->margin = light__margin(w, poly, o, I);
            }
        }
        out->points_agree += agree;
    }
    free(L.v);
}
