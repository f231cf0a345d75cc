/* ref_trace.c - the walk of one ray through concatenated polytopes in R^n (Section 4, Fig. 5b): one
 * straight step per polytope, exit by eq. 4 on the facet simplices, and at a door the n-D rotation
 * from the current polytope's outward facet normal to the next one's inward normal. */
#include <math.h>
#include <string.h>

#include "ref_local.h"

/* The exit of org + t dir from polytope pi, skipping the entry facet. Facets are tried in order of
 * their hyperplane distance so that usually one eq. 4 solve decides (from inside a convex polytope the
 * exit is the nearest plane the ray leaves through); eq. 4 on the facet's simplices is what accepts
 * it, with FS_REF_FACET_TOL slack so that a ray through a fan diagonal or a facet edge is not lost.
 * If no simplex accepts (a start on an edge, drift), the nearest plane is taken and counted. */
int ref_find_exit(const fs_ref_scene *s, int pi, fs_vec org, fs_vec dir, int skip, double *t_exit,
                  ref_counters *c)
{
    const ref_poly *p = &s->polys[pi];
    int n = s->n;
    int order[FS_MAX_FACETS];
    double tplane[FS_MAX_FACETS];
    int cnt = 0;
    for (int f = 0; f < p->nfacets; f++) {
        if (f == skip) continue;
        double dn = fs_vdot(n, dir, p->facets[f].out);
        if (!(dn > 1e-12)) continue; /* the ray does not leave through this facet's hyperplane */
        double t = (p->facets[f].offset - fs_vdot(n, org, p->facets[f].out)) / dn;
        int j = cnt++;
        while (j > 0 && tplane[j - 1] > t) {
            tplane[j] = tplane[j - 1];
            order[j] = order[j - 1];
            j--;
        }
        tplane[j] = t;
        order[j] = f;
    }
    for (int i = 0; i < cnt; i++) {
        const ref_facet *rf = &p->facets[order[i]];
        for (int si = rf->first_simplex; si < rf->first_simplex + rf->nsimplex; si++) {
            double g;
            if (ref_simplex_hit(s, p, &s->simplices[si], org, dir, FS_REF_FACET_TOL, FS_REF_TMIN, &g, c)) {
                *t_exit = g;
                return order[i];
            }
        }
    }
    /* No simplex accepted the ray: it starts on (or a rounding error outside) the boundary, e.g. it
     * entered at an edge of the polytope. Take the nearest plane ahead; if every plane it leaves
     * through is at or behind the start, it leaves through the nearest one at once (t = 0), as the
     * intrinsic tracer does (fs_polytope_exit, trace.comp). */
    if (cnt > 0) {
        int i = 0;
        while (i < cnt && !(tplane[i] > FS_REF_TMIN)) i++;
        if (i == cnt) i = cnt - 1;
        if (c) c->plane_fallbacks++;
        *t_exit = fmax(tplane[i], 0.0);
        return order[i];
    }
    return -1;
}

static void record(fs_ref_hit *hit, int poly, int door, fs_vec entry, fs_vec dir)
{
    if (hit->npath >= FS_REF_MAX_PATH) {
        hit->path_truncated = true;
        return;
    }
    hit->path_poly[hit->npath] = poly;
    hit->path_door[hit->npath] = door;
    hit->path_entry[hit->npath] = entry;
    hit->path_dir[hit->npath] = dir;
    hit->npath++;
}

void ref_walk(const fs_ref_scene *s, int poly, fs_vec org, fs_vec dir, int entry_facet, int max_crossings,
              double max_distance, bool rec, fs_ref_hit *hit, ref_counters *c)
{
    const fs_world *w = s->w;
    int n = s->n;
    hit->end = FS_REF_END_LOST;
    hit->poly = poly;
    hit->object = hit->facet = hit->door = hit->tri = -1;
    hit->surface = 0;
    hit->normal = fs_vzero();
    hit->distance = 0.0;
    hit->crossings = 0;
    hit->steps = 0;
    hit->max_drift = 0.0;
    hit->npath = 0;
    hit->path_truncated = false;
    if (rec) record(hit, poly, -1, org, dir);

    double travelled = 0.0;
    int entry = entry_facet;
    for (;;) {
        hit->steps++;
        if (c) c->steps++;
        hit->poly = poly;
        hit->point = org;
        hit->dir = dir;
        hit->distance = travelled;

        double t_exit = INFINITY;
        int f = ref_find_exit(s, poly, org, dir, entry, &t_exit, c);
        double t_obj = INFINITY;
        fs_vec nrm = fs_vzero();
        /* After a door, an object face in the door plane is at t = 0: accept it (tmin below 0; nothing of
         * this polytope lies behind its own facet), or a box touching the door renders hollow. */
        double tmin_obj = hit->crossings > 0 ? -FS_REF_TMIN : FS_REF_TMIN;
        int obj_tri = -1;
        int obj = ref_nearest_object(s, poly, org, dir, tmin_obj, f >= 0 ? t_exit : INFINITY, &t_obj, &nrm, &obj_tri, c);

        double t_event = obj >= 0 ? t_obj : t_exit;
        if (obj < 0 && f < 0) return; /* lost: no exit and nothing hit */
        if (travelled + t_event > max_distance) {
            /* Budget (docs/shading.md): the next event lies beyond max_distance. */
            double rest = fmax(0.0, max_distance - travelled);
            hit->end = FS_REF_END_DISTANCE;
            hit->point = fs_vmad(n, org, dir, rest);
            hit->distance = max_distance;
            return;
        }
        if (obj >= 0) {
            hit->end = FS_REF_END_OBJECT;
            hit->object = obj;
            hit->tri = obj_tri;
            hit->surface = (uint32_t)(obj - w->polytopes[poly].first_object);
            hit->point = fs_vmad(n, org, dir, t_obj);
            hit->normal = nrm;
            hit->distance = travelled + t_obj;
            return;
        }

        fs_vec q = fs_vmad(n, org, dir, t_exit);
        hit->point = q;
        hit->distance = travelled + t_exit;
        hit->facet = f;
        /* Which door patch holds the exit point is a question about the facet in the polytope's own
         * coordinates: convert and ask the world (the patches are defined there). */
        double xl[3];
        fs_pose_local_point(w, poly, q, xl);
        int door = fs_world_door_at(w, poly, f, xl, FS_REF_DOOR_TOL);
        if (door < 0) {
            hit->end = FS_REF_END_WALL;
            hit->surface = FS_ID_FACET_BASE + (uint32_t)f;
            hit->normal = s->polys[poly].facets[f].out;
            return;
        }
        /* A cut face (fs_door.cut) joins two pieces of one designed room: not a crossing. */
        const bool cut = w->doors[door].cut;
        if (!cut && hit->crossings + 1 > max_crossings) {
            hit->end = FS_REF_END_CROSSINGS;
            hit->door = door;
            return;
        }

        /* Cross (Section 4.1, with docs/math.md's general rotation instead of eq. 5-6): r' = Rot r with Rot
         * the rotation in span(v1, v2) taking v1 to v2. Then two re-projections that the paper does not
         * need because its embedding is exact: the point onto the next polytope's affine hull and the
         * direction onto its tangent space (renormalized). With an exact concatenation they move
         * nothing; with residual gaps after the simulation they keep the ray on the next polytope
         * instead of letting the error accumulate crossing after crossing. The size of the move is
         * the drift, reported in max_drift. */
        const fs_door *dr = &w->doors[door];
        int next = dr->to;
        fs_vec nd = fs_mvmul(n, n, &s->doors[door].rot, dir);
        nd = fs_vnormalize(n, ref_project_dir(s, next, nd));
        fs_vec nq = ref_project_point(s, next, q);
        double drift = fs_vdist(n, nq, q);
        if (drift > hit->max_drift) hit->max_drift = drift;
        if (c) {
            c->crossings++;
            if (drift > c->max_drift) c->max_drift = drift;
        }
        if (!cut) hit->crossings++;
        travelled += t_exit;
        poly = next;
        org = nq;
        dir = nd;
        entry = dr->to_facet;
        hit->facet = -1;
        if (rec) record(hit, poly, door, org, dir);
    }
}

fs_status fs_ref_scene_trace(const fs_ref_scene *s, int poly, fs_vec origin, fs_vec dir, int max_crossings,
                             double max_distance, fs_ref_hit *hit, fs_error *err)
{
    memset(hit, 0, sizeof *hit);
    if (!s || poly < 0 || poly >= s->w->npolytopes)
        return fs_error_set(err, FS_ERR_VALUE, "reference trace: polytope %d out of range", poly);
    fs_vec d = ref_project_dir(s, poly, dir);
    double len = fs_vnorm(s->n, d);
    if (!(len > 1e-300) || !isfinite(len))
        return fs_error_set(err, FS_ERR_VALUE, "reference trace: direction has no tangent component in polytope %d", poly);
    d = fs_vscale(s->n, d, 1.0 / len);
    fs_vec o = ref_project_point(s, poly, origin);
    ref_walk(s, poly, o, d, -1, max_crossings, max_distance, true, hit, NULL);
    return FS_OK;
}

fs_status fs_ref_trace(const fs_world *w, int poly, fs_vec origin, fs_vec dir, int max_crossings,
                       double max_distance, fs_ref_hit *hit, fs_error *err)
{
    fs_ref_scene *s = NULL;
    memset(hit, 0, sizeof *hit);
    fs_status st = fs_ref_scene_create(w, &s, err);
    if (st != FS_OK) return st;
    st = fs_ref_scene_trace(s, poly, origin, dir, max_crossings, max_distance, hit, err);
    fs_ref_scene_destroy(s);
    return st;
}
