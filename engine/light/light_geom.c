/* light_geom.c - ray-object hits, the one segment walk through doors (light__walk_segment) and the
 * generic walker of docs/shading.md ("Walking") on it, used by the independent visibility check. The
 * shadow ray (light_shadow.c) uses the same walk and hit test, so the two agree on what an object
 * is; they differ in how they choose doors. */
#include "light_local.h"

static bool light__hit_box(int m, const fs_object *o, const double x[3], const double d[3], double tmin, double tmax,
                           double *t)
{
    /* Slab test over the m axes of the manifold (m = 2 boxes are rectangles). */
    double t0 = tmin, t1 = tmax;
    for (int k = 0; k < m; k++) {
        if (fabs(d[k]) < 1e-300) {
            if (x[k] < o->bmin[k] || x[k] > o->bmax[k]) return false;
            continue;
        }
        double inv = 1.0 / d[k];
        double a = (o->bmin[k] - x[k]) * inv, b = (o->bmax[k] - x[k]) * inv;
        if (a > b) {
            double s = a;
            a = b;
            b = s;
        }
        if (a > t0) t0 = a;
        if (b < t1) t1 = b;
        if (t0 > t1) return false;
    }
    /* Entering at t0; a ray starting inside the box (t0 == tmin) is blocked at once. */
    *t = t0;
    return true;
}

static bool light__hit_sphere(const fs_object *o, const double x[3], const double d[3], double tmin, double tmax,
                              double *t)
{
    double oc[3];
    fs_v3_sub(x, o->center, oc);
    double a = fs_v3_dot(d, d), b = fs_v3_dot(oc, d), c = fs_v3_dot(oc, oc) - o->radius * o->radius;
    double disc = b * b - a * c;
    if (disc < 0 || a <= 0) return false;
    double s = sqrt(disc);
    double r0 = (-b - s) / a, r1 = (-b + s) / a;
    if (r0 > tmin && r0 < tmax) {
        *t = r0;
        return true;
    }
    if (r0 <= tmin && r1 > tmin) {
        *t = tmin;
        return true;
    } /* starts inside */
    return false;
}

static bool light__hit_tri(const fs_tri *tr, const double x[3], const double d[3], double tmin, double tmax, double *t)
{
    /* Moller-Trumbore. */
    double e1[3], e2[3], p[3], s[3], q[3];
    fs_v3_sub(tr->v[1], tr->v[0], e1);
    fs_v3_sub(tr->v[2], tr->v[0], e2);
    fs_v3_cross(d, e2, p);
    double det = fs_v3_dot(e1, p);
    if (fabs(det) < 1e-300) return false;
    double inv = 1.0 / det;
    fs_v3_sub(x, tr->v[0], s);
    double u = fs_v3_dot(s, p) * inv;
    if (u < 0 || u > 1) return false;
    fs_v3_cross(s, e1, q);
    double v = fs_v3_dot(d, q) * inv;
    if (v < 0 || u + v > 1) return false;
    double tt = fs_v3_dot(e2, q) * inv;
    if (tt <= tmin || tt >= tmax) return false;
    *t = tt;
    return true;
}

/* Can x + t d, tmin < t < tmax, meet the bounds of mesh o (padded by 1e-9 of their size)? Only a
 * cull that spares the triangle loop for rays that pass the mesh by; every triangle of a mesh whose
 * bounds the ray meets is still tested (pillared_fig18's dragon has 871K). */
static bool light__may_hit_bounds(const fs_object *o, const double x[3], const double d[3], double tmin, double tmax)
{
    double t0 = tmin, t1 = tmax;
    for (int i = 0; i < 3; i++) {
        double pad = 1e-9 * (1.0 + fabs(o->bmin[i]) + fabs(o->bmax[i]));
        double lo = o->bmin[i] - pad, hi = o->bmax[i] + pad;
        if (d[i] == 0.0) {
            if (x[i] < lo || x[i] > hi) return false;
            continue;
        }
        double a = (lo - x[i]) / d[i], b = (hi - x[i]) / d[i];
        t0 = fmax(t0, fmin(a, b));
        t1 = fmin(t1, fmax(a, b));
        if (t0 > t1) return false;
    }
    return true;
}

int light__nearest_object(const fs_world *w, int poly, const double x[3], const double d[3], double tmin, double tmax,
                          double *t)
{
    const fs_polytope *P = &w->polytopes[poly];
    int best = -1;
    double bt = tmax;
    for (int i = 0; i < P->object_count; i++) {
        const fs_object *o = &w->objects[P->first_object + i];
        double tt;
        bool hit = false;
        switch (o->kind) {
        case FS_OBJ_BOX: hit = light__hit_box(w->m, o, x, d, tmin, bt, &tt); break;
        case FS_OBJ_SPHERE: hit = light__hit_sphere(o, x, d, tmin, bt, &tt); break;
        case FS_OBJ_MESH:
            if (w->m == 3 && !light__may_hit_bounds(o, x, d, tmin, bt)) break;
            for (int k = 0; k < o->tri_count; k++) {
                double tk;
                if (light__hit_tri(&w->tris[o->first_tri + k], x, d, tmin, hit ? tt : bt, &tk)) {
                    tt = tk;
                    hit = true;
                }
            }
            break;
        }
        if (hit && tt < bt) {
            bt = tt;
            best = P->first_object + i;
        }
    }
    *t = bt;
    return best;
}

void light__walk_segment(const fs_world *w, int poly, const double x[3], const double d[3], double len,
                         light_seg_visit visit, void *user)
{
    light_seg s = { .poly = poly, .skip = -1, .left = len };
    fs_v3_copy(s.x, x);
    fs_v3_copy(s.d, d);
    for (;;) {
        double te = INFINITY, xe[3] = { 0, 0, 0 };
        int f = fs_polytope_exit(&w->polytopes[s.poly], s.x, s.d, s.skip, &te);
        if (f >= 0) fs_v3_mad(s.x, s.d, te, xe);
        int door = visit(user, w, &s, f, te, xe);
        if (door < 0) return;
        const fs_door *D = &w->doors[door];
        fs_door_map_point(D, xe, s.x);
        fs_door_map_dir(D, s.d, s.d);
        s.left -= te;
        s.travelled += te;
        s.crossings++;
        s.cut_crossings += D->cut;
        s.poly = D->to;
        s.skip = D->to_facet;
    }
}

/* The generic walker's rule: objects and walls stop the segment, any door at the exit point maps
 * it, at most max_crossings doors. */
typedef struct light_walk_state {
    int max_crossings, *doors, max_doors, end_poly, n;
    bool ok;
} light_walk_state;

static int light__walk_visit(void *user, const fs_world *w, const light_seg *s, int f, double te, const double xe[3])
{
    light_walk_state *ws = user;
    double lim = f < 0 ? s->left : fmin(te, s->left);
    double to;
    if (light__nearest_object(w, s->poly, s->x, s->d, LIGHT_T_MIN, lim, &to) >= 0) return -1;
    if (f < 0 || s->left <= te) {
        ws->ok = true;
        ws->end_poly = s->poly;
        ws->n = s->crossings;
        return -1;
    } /* ends here */
    int door = fs_world_door_at(w, s->poly, f, xe, LIGHT_DOOR_TOL);
    if (door < 0) return -1; /* a wall, or empty space beyond it (Fig. 7d) */
    if (s->crossings + 1 > ws->max_crossings) return -1;
    if (s->crossings < ws->max_doors) ws->doors[s->crossings] = door;
    return door;
}

bool light__walk(const fs_world *w, int poly, const double x0[3], const double d0[3], double len, int max_crossings,
                 int *end_poly, int *doors, int max_doors, int *ndoors)
{
    light_walk_state ws = { .max_crossings = max_crossings, .doors = doors, .max_doors = max_doors };
    light__walk_segment(w, poly, x0, d0, len, light__walk_visit, &ws);
    if (!ws.ok) return false;
    *end_poly = ws.end_poly;
    *ndoors = ws.n;
    return true;
}
