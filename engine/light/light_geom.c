/* light_geom.c - ray-object hits and the generic walker of docs/shading.md ("Walking"), used by
 * the independent visibility check. The shadow ray (light_shadow.c) uses the same hit test, so the
 * two agree on what an object is; they differ in how they choose doors. */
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
        if (a > b) { double s = a; a = b; b = s; }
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
    if (r0 > tmin && r0 < tmax) { *t = r0; return true; }
    if (r0 <= tmin && r1 > tmin) { *t = tmin; return true; } /* starts inside */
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
            for (int k = 0; k < o->tri_count; k++) {
                double tk;
                if (light__hit_tri(&w->tris[o->first_tri + k], x, d, tmin, hit ? tt : bt, &tk)) { tt = tk; hit = true; }
            }
            break;
        }
        if (hit && tt < bt) { bt = tt; best = P->first_object + i; }
    }
    *t = bt;
    return best;
}

bool light__walk(const fs_world *w, int poly, const double x0[3], const double d0[3], double len, int max_crossings,
                 int *end_poly, int *doors, int max_doors, int *ndoors)
{
    double x[3], d[3];
    fs_v3_copy(x, x0);
    fs_v3_copy(d, d0);
    int skip = -1, n = 0;
    double left = len;
    for (;;) {
        double te;
        int f = fs_polytope_exit(&w->polytopes[poly], x, d, skip, &te);
        double lim = f < 0 ? left : fmin(te, left);
        double to;
        if (light__nearest_object(w, poly, x, d, LIGHT_T_MIN, lim, &to) >= 0) return false;
        if (f < 0 || left <= te) break; /* the segment ends inside this polytope */
        double xe[3];
        fs_v3_mad(x, d, te, xe);
        int door = fs_world_door_at(w, poly, f, xe, LIGHT_DOOR_TOL);
        if (door < 0) return false;      /* a wall, or empty space beyond it (Fig. 7d) */
        if (n + 1 > max_crossings) return false;
        if (n < max_doors) doors[n] = door;
        n++;
        const fs_door *D = &w->doors[door];
        fs_door_map_point(D, xe, x);
        fs_door_map_dir(D, d, d);
        left -= te;
        poly = D->to;
        skip = D->to_facet;
    }
    *end_poly = poly;
    *ndoors = n;
    return true;
}
