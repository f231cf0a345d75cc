/* ref_hit.c - the paper's n-D hit tests: eq. 4 (simplices extruded along the n-m normals) and
 * spheres intersected analytically in the polytope's tangent space. */
#include <math.h>
#include <string.h>

#include "ref_local.h"

bool fs_ref_eq4_solve(int n, int l, fs_vec p0, const fs_vec *edges, int k, const fs_vec *normals,
                      fs_vec s, fs_vec r, fs_ref_eq4 *out)
{
    /* Eq. 4 as A x = b: the columns of A are e_1..e_l, n_1..n_k and -r; x = (alpha, beta, gamma);
     * b = s - p0. */
    fs_ref_eq4 res;
    memset(&res, 0, sizeof res);
    int c = l + k + 1;
    if (n < 1 || n > FS_NMAX || l < 0 || k < 0 || c > FS_NMAX) {
        res.gamma = 0.0;
        *out = res;
        return false;
    }
    fs_mat a = fs_mzero();
    for (int i = 0; i < n; i++) {
        for (int j = 0; j < l; j++) a.m[i][j] = edges[j].v[i];
        for (int j = 0; j < k; j++) a.m[i][l + j] = normals[j].v[i];
        a.m[i][l + k] = -r.v[i];
    }
    fs_vec b = fs_vsub(n, s, p0);
    fs_vec x = fs_vzero();
    bool solved = false;
    if (c == n && fs_solve(n, &a, b, &x) == FS_MATH_OK) {
        solved = true;
        res.residual = 0.0;
        res.gamma_unique = true;
    }
    if (!solved) {
        /* Singular (Section 3.1: "if r and n are parallel, the equations become singular. Then, the
         * least squares method is used"), or not square (l < m-1 primitives, not used by this tracer):
         * the minimum-norm least-squares solution is finite whatever the rank. */
        double resid = 0.0;
        (void)fs_lstsq(n, c, &a, b, 1e-12, &x, &resid);
        res.least_squares = true;
        res.residual = resid;
        /* gamma is determined only if r has a component outside span(edges, normals); otherwise the
         * ray runs parallel to the extruded simplex and any gamma (or none) fits. */
        fs_vec basis[FS_NMAX];
        int nb = 0;
        for (int j = 0; j < l; j++) basis[nb++] = edges[j];
        for (int j = 0; j < k; j++) basis[nb++] = normals[j];
        double scale = 0.0;
        for (int j = 0; j < nb; j++) scale = fmax(scale, fs_vnorm(n, basis[j]));
        (void)fs_gram_schmidt(n, nb, basis, 1e-12 * (scale > 0 ? scale : 1.0));
        fs_vec rp = r;
        for (int j = 0; j < nb; j++) rp = fs_vmad(n, rp, basis[j], -fs_vdot(n, rp, basis[j]));
        res.gamma_unique = fs_vnorm(n, rp) > 1e-9 * fs_vnorm(n, r);
    }
    for (int j = 0; j < l; j++) res.alpha[j] = x.v[j];
    for (int j = 0; j < k; j++) res.beta[j] = x.v[l + j];
    res.gamma = x.v[l + k];
    /* Never hand out a NaN, whatever the math module did with a degenerate matrix. */
    bool finite = isfinite(res.gamma) && isfinite(res.residual);
    for (int j = 0; j < l; j++) finite = finite && isfinite(res.alpha[j]);
    for (int j = 0; j < k; j++) finite = finite && isfinite(res.beta[j]);
    if (!finite) {
        memset(&res, 0, sizeof res);
        res.least_squares = true;
        res.residual = INFINITY;
    }
    *out = res;
    return res.gamma_unique && finite;
}

/* The paper's acceptance test on a solution: alphas in the simplex, gamma ahead of the origin. */
static bool eq4_accept(int l, const fs_ref_eq4 *q, double tol, double tmin, double scale)
{
    if (!q->gamma_unique || !(q->gamma > tmin)) return false;
    if (q->least_squares && !(q->residual <= 1e-9 * scale)) return false;
    double sum = 0.0;
    for (int j = 0; j < l; j++) {
        if (!(q->alpha[j] >= -tol)) return false;
        sum += q->alpha[j];
    }
    return sum <= 1.0 + tol;
}

bool fs_ref_simplex_hit(int n, int l, const fs_vec *verts, int k, const fs_vec *normals, fs_vec s,
                        fs_vec r, double tol, double tmin, double *gamma, fs_ref_eq4 *sol)
{
    fs_vec e[FS_NMAX];
    if (l < 0 || l >= FS_NMAX) return false;
    for (int j = 0; j < l; j++) e[j] = fs_vsub(n, verts[j + 1], verts[0]);
    fs_ref_eq4 q;
    fs_ref_eq4_solve(n, l, verts[0], e, k, normals, s, r, &q);
    if (sol) *sol = q;
    double scale = 1.0 + fs_vnorm(n, fs_vsub(n, s, verts[0])) + fabs(q.gamma) * fs_vnorm(n, r);
    bool hit = eq4_accept(l, &q, tol, tmin, scale);
    if (hit && gamma) *gamma = q.gamma;
    return hit;
}

bool ref_simplex_hit(const fs_ref_scene *s, const ref_poly *p, const ref_simplex *sx, fs_vec org, fs_vec dir,
                     double tol, double tmin, double *gamma, ref_counters *c)
{
    fs_ref_eq4 q;
    fs_ref_eq4_solve(s->n, s->m - 1, sx->p0, sx->e, s->k, p->nrm, org, dir, &q);
    if (c) {
        c->eq4++;
        if (q.least_squares) c->lstsq++;
    }
    double scale = 1.0 + fs_vnorm(s->n, fs_vsub(s->n, org, sx->p0)) + fabs(q.gamma);
    if (!eq4_accept(s->m - 1, &q, tol, tmin, scale)) return false;
    *gamma = q.gamma;
    return true;
}

/* Sphere in the tangent space: |w + t r| = R with w the tangent part of (org - centre) (the normal
 * part is drift only: both points lie on the polytope's affine hull). r is unit. Nearest root above
 * tmin: the near one, or the far one from inside. */
static bool sphere_hit(const fs_ref_scene *s, const ref_poly *p, const ref_object *o, fs_vec org, fs_vec dir,
                       double tmin, double *t)
{
    int n = s->n;
    fs_vec d = fs_vsub(n, org, o->center);
    fs_vec w = fs_vzero();
    for (int i = 0; i < s->m; i++) w = fs_vmad(n, w, p->tan[i], fs_vdot(n, d, p->tan[i]));
    double b = fs_vdot(n, dir, w);
    double cc = fs_vdot(n, w, w) - o->radius * o->radius;
    double disc = b * b - cc;
    if (disc < 0.0) return false;
    double sq = sqrt(disc);
    double t0 = -b - sq, t1 = -b + sq;
    if (t0 > tmin) {
        *t = t0;
        return true;
    }
    if (t1 > tmin) {
        *t = t1;
        return true;
    }
    return false;
}

/* Hyperplane cull of one simplex: dotting eq. 4 with the simplex's surface normal nrm (orthogonal to
 * its edges and to every polytope normal) leaves nrm.(p0 - s) = gamma nrm.r, so gamma is known before
 * the system is solved. A simplex whose gamma cannot beat (tmin, tmax) is skipped; the margins keep
 * the cull conservative, and eq. 4 still decides every candidate. Rays parallel to the simplex are
 * skipped too: eq. 4 is singular there and least squares would reject them (gamma not unique). */
static bool plane_may_hit(int n, const ref_simplex *sx, fs_vec org, fs_vec dir, double tmin, double tmax)
{
    double dn = fs_vdot(n, sx->nrm, dir);
    if (fabs(dn) < 1e-15) return false;
    double t = fs_vdot(n, sx->nrm, fs_vsub(n, sx->p0, org)) / dn;
    double slack = 1e-9 * (1.0 + fabs(t));
    return t > tmin - slack && t < tmax + slack;
}

/* Bounding-sphere cull for boxes and meshes: can the ray come within radius of the centre at some
 * t in (tmin, tmax)? Only a speed-up; every candidate is decided by eq. 4. */
static bool bound_may_hit(int n, const ref_object *o, fs_vec org, fs_vec dir, double tmax)
{
    fs_vec w = fs_vsub(n, o->center, org);
    double tc = fs_vdot(n, w, dir);
    double r = o->radius;
    if (tc < -r || tc - r > tmax) return false;
    double d2 = fs_vdot(n, w, w) - tc * tc;
    return d2 <= r * r;
}

int ref_nearest_object(const fs_ref_scene *s, int pi, fs_vec org, fs_vec dir, double tmin, double tmax,
                       double *t, fs_vec *normal, int *tri, ref_counters *c)
{
    int best_tri = -1;
    const fs_world *w = s->w;
    const fs_polytope *wp = &w->polytopes[pi];
    const ref_poly *p = &s->polys[pi];
    int best = -1;
    double best_t = tmax;
    fs_vec best_n = fs_vzero();
    for (int oi = wp->first_object; oi < wp->first_object + wp->object_count; oi++) {
        const ref_object *o = &s->objects[oi];
        double th;
        if (o->kind == FS_OBJ_SPHERE) {
            if (sphere_hit(s, p, o, org, dir, tmin, &th) && th < best_t) {
                best_t = th;
                best = oi;
                best_tri = -1;
                fs_vec q = fs_vmad(s->n, org, dir, th);
                best_n = fs_vnormalize(s->n, ref_project_dir(s, pi, fs_vsub(s->n, q, o->center)));
            }
            continue;
        }
        if (!bound_may_hit(s->n, o, org, dir, best_t)) continue;
        for (int si = o->first_simplex; si < o->first_simplex + o->nsimplex; si++) {
            const ref_simplex *sx = &s->simplices[si];
            if (!plane_may_hit(s->n, sx, org, dir, tmin, best_t)) continue;
            if (ref_simplex_hit(s, p, sx, org, dir, FS_REF_OBJECT_TOL, tmin, &th, c) && th < best_t) {
                best_t = th;
                best = oi;
                best_n = sx->nrm;
                best_tri = o->kind == FS_OBJ_MESH ? si - o->first_simplex : -1;
            }
        }
    }
    if (best >= 0) {
        *t = best_t;
        *normal = best_n;
        if (tri) *tri = best_tri;
    }
    return best;
}

bool ref_any_object(const fs_ref_scene *s, int pi, fs_vec org, fs_vec dir, double tmin, double tmax,
                    ref_counters *c)
{
    const fs_polytope *wp = &s->w->polytopes[pi];
    const ref_poly *p = &s->polys[pi];
    for (int oi = wp->first_object; oi < wp->first_object + wp->object_count; oi++) {
        const ref_object *o = &s->objects[oi];
        double th;
        if (o->kind == FS_OBJ_SPHERE) {
            if (sphere_hit(s, p, o, org, dir, tmin, &th) && th < tmax) return true;
            continue;
        }
        if (!bound_may_hit(s->n, o, org, dir, tmax)) continue;
        for (int si = o->first_simplex; si < o->first_simplex + o->nsimplex; si++) {
            const ref_simplex *sx = &s->simplices[si];
            if (!plane_may_hit(s->n, sx, org, dir, tmin, tmax)) continue;
            if (ref_simplex_hit(s, p, sx, org, dir, FS_REF_OBJECT_TOL, tmin, &th, c) && th < tmax) return true;
        }
    }
    return false;
}
