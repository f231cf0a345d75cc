/* ref_light.c - shadow rays of light-ray paths in R^n (paper Section 4.2, Fig. 7c-7f), the n-D
 * counterpart of fs_light_visible (docs/lighting.md "The shadow ray"): the unfolded light I' of a
 * path is posed into R^n through the hit polytope's pose; the shadow ray is the straight n-D segment
 * from q + 1e-4 N to it, walked back through the path's doors one polytope at a time exactly like a
 * primary ray (ref_walk): exits by eq. 4 on the facet simplices, objects by eq. 4 / spheres, and at
 * each door the crossing rotation from v1 to v2 of docs/math.md. In an exact embedding this is
 * the paper's "flatten the polytopes included in the light-ray path ... making the shadow ray
 * straight" (Fig. 7c), done by rotating the ray instead of the polytopes. The order of the tests and
 * the tolerances are those of the intrinsic walk, so verdicts can be compared path by path. */
#include <math.h>

#include "ref_local.h"

bool ref_in_patch(const fs_ref_scene *s, int d, fs_vec x, double tol)
{
    int n = s->n;
    const ref_door *rd = &s->doors[d];
    if (s->m == 2) {
        /* The patch is a segment of the facet (a line segment in R^n). */
        fs_vec e = fs_vsub(n, rd->patch[1], rd->patch[0]);
        fs_vec r = fs_vsub(n, x, rd->patch[0]);
        double el2 = fs_vdot(n, e, e), el = sqrt(el2);
        if (!(el > 0.0)) return false;
        double t = fs_vdot(n, r, e) / el2;
        if (t < -tol / el || t > 1.0 + tol / el) return false;
        return fs_vnorm(n, fs_vmad(n, r, e, -t)) <= tol;
    }
    /* Convex polygon on the facet: x is inside when its signed in-facet distances from the edge lines
     * do not take both signs (beyond tol), the test of fs_world_door_at. */
    int pos = 0, neg = 0;
    for (int i = 0; i < rd->npatch; i++) {
        double sd = fs_vdot(n, fs_vsub(n, x, rd->patch[i]), rd->edge_nrm[i]);
        if (sd > tol) pos++;
        else if (sd < -tol) neg++;
    }
    return !(pos && neg);
}

fs_light_vis ref_shadow_path(const fs_ref_scene *s, const fs_light_paths *lp, int path, int poly, fs_vec q,
                             const fs_vec *nrm, fs_vec *light_nd, double *dist, ref_counters *c)
{
    const fs_world *w = s->w;
    int n = s->n;
    if (!lp || path < 0 || path >= lp->npaths || lp->paths[path].polytope != poly) return FS_LIGHT_BUDGET;
    const fs_light_path *p = &lp->paths[path];
    /* I' (Fig. 7c) is in P's local coordinates; its image under P's pose lies on P's affine hull. */
    fs_vec I = fs_pose_point(w, poly, p->light_pos);
    fs_vec o = nrm ? fs_vmad(n, q, *nrm, FS_REF_SHADOW_OFFSET) : q;
    fs_vec ld = fs_vsub(n, I, o);
    double len = fs_vnorm(n, ld);
    if (light_nd) *light_nd = I;
    if (dist) *dist = len;
    if (nrm && fs_vdot(n, *nrm, ld) <= 0.0) return FS_LIGHT_FACING;
    if (len > lp->max_distance) return FS_LIGHT_BUDGET;
    if (!(len > 0.0)) return FS_LIGHT_LIT;
    if (c) c->shadow_rays++;

    fs_vec x = o, d = fs_vscale(n, ld, 1.0 / len);
    int cp = poly, skip = -1;
    double left = len;
    /* A surface lying in a door plane (an object face touching the door) whose normal points through
     * the door: the offset origin is already behind that facet, so the walk starts by leaving through
     * it at t <= 0 (ref_find_exit accepts only t > FS_REF_TMIN and would miss it). */
    int behind = -1;
    double behind_t = 0.0;
    if (nrm) {
        const ref_poly *rp = &s->polys[poly];
        double worst = 0.0;
        for (int f = 0; f < rp->nfacets; f++) {
            double sd = fs_vdot(n, o, rp->facets[f].out) - rp->facets[f].offset;
            double dn = fs_vdot(n, d, rp->facets[f].out);
            if (sd > worst && dn > 1e-12) {
                worst = sd;
                behind = f;
                behind_t = -sd / dn;
            }
        }
    }
    /* Walk back from P towards the light: the doors twin(d_k), ..., twin(d_1) (fs_light.h). A cut face
     * (fs_door.cut) on the way is crossed without taking a door of the path: the path names the
     * designed doors only (docs/lighting.md "Cut faces"), and a designed door is matched by its group
     * (the parts of one door of the designed room). Without cut doors this is the walk of the path's
     * doors exactly. */
    int j = p->door_count - 1;
    if (j < 0 && !w->has_cut_doors) behind = -1;         /* the light's own room: its exit is searched as usual */
    const int max_steps = p->door_count + w->ndoors + 2; /* cut crossings are bounded by the pieces */
    for (int step = 0; step < max_steps; step++) {
        double te = INFINITY;
        int f;
        bool from_behind = behind >= 0;
        if (from_behind) {
            f = behind;
            te = behind_t;
            behind = -1;
        } else {
            f = ref_find_exit(s, cp, x, d, skip, &te, c);
        }
        int door = -1; /* the door to cross here */
        if (j < 0) {
            /* In the light's room: convex with the light inside, so only objects can be in the way (the
             * exit is still checked, as the intrinsic walk does), and a cut face before the light
             * leads on to its piece. */
            if (f >= 0 && te < left && w->has_cut_doors) {
                fs_vec xe = fs_vmad(n, x, d, te);
                const fs_facet *fc = &w->polytopes[cp].facets[f];
                for (int e = fc->first_door; e < fc->first_door + fc->door_count && door < 0; e++)
                    if (w->doors[e].cut && ref_in_patch(s, e, xe, FS_REF_DOOR_TOL)) door = e;
            }
            if (door < 0 && from_behind) {
                /* behind a facet that is no cut face: the light's room is left by its own exit */
                te = INFINITY;
                f = ref_find_exit(s, cp, x, d, skip, &te, c);
            }
            if (door < 0) {
                if (f >= 0 && te < left) return FS_LIGHT_WALL;
                if (ref_any_object(s, cp, x, d, FS_REF_TMIN, left, c)) return FS_LIGHT_BLOCKED;
                return FS_LIGHT_LIT;
            }
            if (!from_behind && ref_any_object(s, cp, x, d, FS_REF_TMIN, fmin(te, left), c)) return FS_LIGHT_BLOCKED;
        } else {
            int wd = w->doors[lp->doors[p->first_door + j]].twin;
            const fs_door *W = &w->doors[wd];
            if (!from_behind) {
                if (f < 0) return FS_LIGHT_WALL;
                /* "If it intersects any object in a polytope, we judge that q is not lit" (Section 4.2). */
                if (ref_any_object(s, cp, x, d, FS_REF_TMIN, fmin(te, left), c)) return FS_LIGHT_BLOCKED;
            }
            if (left <= te) return FS_LIGHT_SHORT;
            fs_vec xe = fs_vmad(n, x, d, te);
            if (cp == W->from && f == W->facet && ref_in_patch(s, wd, xe, FS_REF_DOOR_TOL)) {
                door = wd;
                j--;
            } else {
                /* Fig. 7e: through another door, into a polytope that is not on the path (invalid);
                 * Fig. 7d: through a wall, into empty space. Unless that door is a cut face or another
                 * part of the path's designed door. */
                const fs_facet *fc = &w->polytopes[cp].facets[f];
                int e_hit = -1;
                for (int e = fc->first_door; e < fc->first_door + fc->door_count && e_hit < 0; e++)
                    if (ref_in_patch(s, e, xe, FS_REF_DOOR_TOL)) e_hit = e;
                if (e_hit < 0) return FS_LIGHT_WALL;
                if (w->doors[e_hit].cut) {
                    door = e_hit;
                } else if (w->has_cut_doors && w->doors[e_hit].group == W->group) {
                    door = e_hit;
                    j--;
                } else {
                    return FS_LIGHT_WRONG_DOOR;
                }
            }
        }
        /* Cross as the primary rays do (ref_walk): docs/math.md's rotation, then the re-projections onto the
         * next polytope (no-ops for an exact embedding). */
        const fs_door *D = &w->doors[door];
        fs_vec xe = fs_vmad(n, x, d, te);
        int next = D->to;
        fs_vec nd = fs_mvmul(n, n, &s->doors[door].rot, d);
        nd = fs_vnormalize(n, ref_project_dir(s, next, nd));
        fs_vec nx = ref_project_point(s, next, xe);
        if (c) {
            c->crossings++;
            double drift = fs_vdist(n, nx, xe);
            if (drift > c->max_drift) c->max_drift = drift;
        }
        left -= te;
        cp = next;
        skip = D->to_facet;
        x = nx;
        d = nd;
    }
    return FS_LIGHT_WALL; /* more steps than the world has doors: a walk that loops (not a path's) */
}

fs_light_vis fs_ref_shadow_path(const fs_ref_scene *s, const fs_light_paths *lp, int path, int poly, fs_vec q,
                                const fs_vec *nrm, fs_vec *light_nd, double *dist)
{
    return ref_shadow_path(s, lp, path, poly, q, nrm, light_nd, dist, NULL);
}
