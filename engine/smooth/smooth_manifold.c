/* smooth_manifold.c - the four implicit manifolds (constraints and gradients), Newton projection,
 * normals and tangent spaces, the closed-form shortest geodesics, one marching step, and camera
 * navigation with the n-D cross product (paper Section 3, Appendix A). */
#include <math.h>
#include <string.h>

#include "fs_smooth.h"

#define PI 3.14159265358979323846

bool fs_smooth_manifold_init(fs_smooth_manifold *M, fs_smooth_kind kind, double r0, double r1)
{
    memset(M, 0, sizeof *M);
    M->kind = kind;
    M->r[0] = r0;
    M->r[1] = kind == FS_SMOOTH_CLIFFORD ? r1 : r0;
    switch (kind) {
    case FS_SMOOTH_CYLINDER:
        M->n = 4;
        M->m = 3;
        break;
    case FS_SMOOTH_SPHERE3:
        M->n = 4;
        M->m = 3;
        break;
    case FS_SMOOTH_CLIFFORD:
        M->n = 4;
        M->m = 2;
        break;
    case FS_SMOOTH_SPHERE2:
        M->n = 3;
        M->m = 2;
        break;
    default: return false;
    }
    return r0 > 0 && M->r[1] > 0 && isfinite(r0) && isfinite(M->r[1]);
}

const char *fs_smooth_kind_name(fs_smooth_kind kind)
{
    static const char *names[] = { "cylinder", "sphere3", "clifford", "sphere2" };
    return (unsigned)kind < 4 ? names[kind] : "?";
}

double fs_smooth_scale(const fs_smooth_manifold *M) { return fmin(M->r[0], M->r[1]); }

/* g = (|x_S|^2 - r^2) / (2 r) over the coordinates S of one round factor: |grad g| = |x_S| / r = 1 on
 * the manifold, so g is the signed distance to first order. */
static double round_g(const fs_vec *x, int first, int count, double r, fs_vec *grad)
{
    double s = 0;
    *grad = fs_vzero();
    for (int i = first; i < first + count; i++) {
        s += x->v[i] * x->v[i];
        grad->v[i] = x->v[i] / r;
    }
    return (s - r * r) / (2 * r);
}

int fs_smooth_constraints(const fs_smooth_manifold *M, fs_vec x, double g[2], fs_vec grad[2])
{
    switch (M->kind) {
    case FS_SMOOTH_CYLINDER: g[0] = round_g(&x, 0, 2, M->r[0], &grad[0]); return 1;
    case FS_SMOOTH_SPHERE3: g[0] = round_g(&x, 0, 4, M->r[0], &grad[0]); return 1;
    case FS_SMOOTH_SPHERE2: g[0] = round_g(&x, 0, 3, M->r[0], &grad[0]); return 1;
    case FS_SMOOTH_CLIFFORD:
        g[0] = round_g(&x, 0, 2, M->r[0], &grad[0]);
        g[1] = round_g(&x, 2, 2, M->r[1], &grad[1]);
        return 2;
    }
    return 0;
}

double fs_smooth_offset(const fs_smooth_manifold *M, fs_vec x)
{
    double g[2];
    fs_vec gr[2];
    int k = fs_smooth_constraints(M, x, g, gr);
    double w = 0;
    for (int j = 0; j < k; j++) w = fmax(w, fabs(g[j]));
    return w / fs_smooth_scale(M);
}

fs_math_status fs_smooth_project(const fs_smooth_manifold *M, fs_vec x, fs_vec *out, int *iters)
{
    double tol = FS_SMOOTH_PROJ_TOL * fs_smooth_scale(M);
    int n = M->n;
    for (int it = 0; it < FS_SMOOTH_PROJ_ITERS; it++) {
        double g[2];
        fs_vec J[2];
        int k = fs_smooth_constraints(M, x, g, J);
        double worst = 0;
        for (int j = 0; j < k; j++) worst = fmax(worst, fabs(g[j]));
        if (worst <= tol) {
            *out = x;
            if (iters) *iters = it;
            return FS_MATH_OK;
        }
        /* minimum-norm Newton step: x -= J^T (J J^T)^{-1} g */
        fs_mat A = fs_mzero();
        fs_vec b = fs_vzero(), y;
        for (int a = 0; a < k; a++) {
            b.v[a] = g[a];
            for (int c = 0; c < k; c++) A.m[a][c] = fs_vdot(n, J[a], J[c]);
        }
        if (fs_solve(k, &A, b, &y) != FS_MATH_OK) {
            *out = x;
            return FS_MATH_SINGULAR;
        }
        for (int a = 0; a < k; a++) x = fs_vmad(n, x, J[a], -y.v[a]);
    }
    *out = x;
    if (iters) *iters = FS_SMOOTH_PROJ_ITERS;
    return FS_MATH_NO_CONVERGE;
}

int fs_smooth_normals(const fs_smooth_manifold *M, fs_vec x, fs_vec nrm[2])
{
    double g[2];
    int k = fs_smooth_constraints(M, x, g, nrm);
    return fs_gram_schmidt(M->n, k, nrm, 1e-12) == k ? k : 0;
}

fs_vec fs_smooth_tangent(const fs_smooth_manifold *M, fs_vec x, fs_vec v)
{
    fs_vec nrm[2];
    int k = fs_smooth_normals(M, x, nrm);
    for (int j = 0; j < k; j++) v = fs_vmad(M->n, v, nrm[j], -fs_vdot(M->n, v, nrm[j]));
    return v;
}

static double wrap_angle(double a)
{
    a = fmod(a, 2 * PI);
    if (a > PI) a -= 2 * PI;
    if (a <= -PI) a += 2 * PI;
    return a;
}

bool fs_smooth_log(const fs_smooth_manifold *M, fs_vec p, fs_vec q, fs_vec *dir, double *dist)
{
    int n = M->n;
    fs_vec v = fs_vzero();
    if (M->kind == FS_SMOOTH_SPHERE3 || M->kind == FS_SMOOTH_SPHERE2) {
        double R = M->r[0];
        fs_vec ph = fs_vnormalize(n, p), qh = fs_vnormalize(n, q);
        double c = fmax(-1.0, fmin(1.0, fs_vdot(n, ph, qh)));
        v = fs_vmad(n, qh, ph, -c); /* the great circle's direction at p */
        double sn = fs_vnorm(n, v);
        *dist = R * atan2(sn, c);
        if (!(sn > 1e-14)) return false;
        *dir = fs_vscale(n, v, 1.0 / sn);
        return true;
    }
    /* flat: cylinder (one angle, two straight coordinates) and torus (two angles) */
    int nang = M->kind == FS_SMOOTH_CLIFFORD ? 2 : 1;
    for (int a = 0; a < nang; a++) {
        int i = 2 * a;
        double tp = atan2(p.v[i + 1], p.v[i]), tq = atan2(q.v[i + 1], q.v[i]);
        double dt = wrap_angle(tq - tp);
        if (fabs(fabs(dt) - PI) < 1e-12) return false;
        v.v[i] = -sin(tp) * M->r[a] * dt;
        v.v[i + 1] = cos(tp) * M->r[a] * dt;
    }
    if (M->kind == FS_SMOOTH_CYLINDER) {
        v.v[2] = q.v[2] - p.v[2];
        v.v[3] = q.v[3] - p.v[3];
    }
    *dist = fs_vnorm(n, v);
    if (!(*dist > 0)) return false;
    *dir = fs_vscale(n, v, 1.0 / *dist);
    return true;
}

double fs_smooth_step(const fs_smooth_manifold *M, fs_vec *x, fs_vec *d, double h)
{
    int n = M->n;
    fs_vec y;
    if (fs_smooth_project(M, fs_vmad(n, *x, *d, h), &y, NULL) != FS_MATH_OK) return -1.0;
    fs_vec mid = fs_vscale(n, fs_vadd(n, *x, y), 0.5), nm[2];
    int k = fs_smooth_normals(M, mid, nm);
    fs_vec nd = *d;
    for (int j = 0; j < k; j++) nd = fs_vmad(n, nd, nm[j], -2.0 * fs_vdot(n, nd, nm[j]));
    nd = fs_vnormalize(n, fs_smooth_tangent(M, y, nd));
    double c = fs_vdist(n, *x, y);
    *x = y;
    *d = nd;
    return c;
}

/* ---- camera ---- */

bool fs_smooth_camera_basis(const fs_smooth_manifold *M, fs_smooth_camera *c, const fs_vec *sign_hint)
{
    int n = M->n;
    fs_vec nrm[2];
    int k = fs_smooth_normals(M, c->pos, nrm);
    if (k != n - M->m) return false;
    c->view = fs_vnormalize(n, fs_smooth_tangent(M, c->pos, c->view));
    if (!(fs_vnorm(n, c->view) > 0.5)) return false;
    fs_vec in[FS_NMAX];
    int ni = 0;
    if (M->m == 3) {
        fs_vec up = fs_smooth_tangent(M, c->pos, c->up);
        up = fs_vmad(n, up, c->view, -fs_vdot(n, up, c->view));
        if (!(fs_vnorm(n, up) > 1e-9)) return false;
        c->up = fs_vnormalize(n, up);
        /* Section 3.2: left' = cross(up, view', normal) (eq. 7 for n - 1 vectors) */
        in[ni++] = c->up;
        in[ni++] = c->view;
        for (int j = 0; j < k; j++) in[ni++] = nrm[j];
    } else {
        /* Section 3.1: left = normal x view */
        for (int j = 0; j < k; j++) in[ni++] = nrm[j];
        in[ni++] = c->view;
        c->up = fs_vzero();
    }
    fs_vec left = fs_vnormalize(n, fs_vcross(n, in));
    if (!(fs_vnorm(n, left) > 0.5)) return false;
    if (sign_hint && fs_vdot(n, left, *sign_hint) < 0) left = fs_vscale(n, left, -1.0);
    c->left = left;
    return true;
}

void fs_smooth_camera_turn(const fs_smooth_manifold *M, fs_smooth_camera *c, double yaw, double pitch)
{
    int n = M->n;
    fs_vec old_left = c->left;
    c->view = fs_vnormalize(n, fs_vadd(n, fs_vmad(n, c->view, c->left, yaw), fs_vscale(n, c->up, pitch)));
    fs_smooth_camera_basis(M, c, &old_left);
    if (M->m == 3) {
        /* Fig. 3d: up' = cross(view', normal, left') up to orientation: keep it on the side of up */
        fs_vec nrm[2], in[FS_NMAX];
        int k = fs_smooth_normals(M, c->pos, nrm), ni = 0;
        in[ni++] = c->view;
        for (int j = 0; j < k; j++) in[ni++] = nrm[j];
        in[ni++] = c->left;
        fs_vec up = fs_vnormalize(n, fs_vcross(n, in));
        if (fs_vdot(n, up, c->up) < 0) up = fs_vscale(n, up, -1.0);
        c->up = up;
    }
}

bool fs_smooth_camera_move(const fs_smooth_manifold *M, fs_smooth_camera *c, fs_vec velocity)
{
    int n = M->n;
    fs_vec v = fs_smooth_tangent(M, c->pos, velocity);
    double len = fs_vnorm(n, v);
    if (!(len > 0)) return true;
    /* advance, project (Fig. 2c), and carry the basis with the same reflection as a marching ray */
    fs_vec x = c->pos, d = fs_vscale(n, v, 1.0 / len);
    fs_vec y;
    if (fs_smooth_project(M, fs_vmad(n, x, d, len), &y, NULL) != FS_MATH_OK) return false;
    fs_vec mid = fs_vscale(n, fs_vadd(n, x, y), 0.5), nm[2];
    int k = fs_smooth_normals(M, mid, nm);
    fs_vec *basis[3] = { &c->view, &c->up, &c->left };
    for (int b = 0; b < 3; b++)
        for (int j = 0; j < k; j++) *basis[b] = fs_vmad(n, *basis[b], nm[j], -2.0 * fs_vdot(n, *basis[b], nm[j]));
    /* the reflection flips the tangent component along the chord's plane consistently for all three:
     * orientation is preserved because it is applied twice (once per normal) or is a reflection in a
     * normal, which the tangent space does not see; re-orthonormalize on the new tangent space */
    fs_vec hint = c->left;
    c->pos = y;
    return fs_smooth_camera_basis(M, c, &hint);
}

fs_vec fs_smooth_camera_ray(const fs_smooth_manifold *M, const fs_smooth_camera *c, int width, int height,
                            double px, double py)
{
    int n = M->n;
    double ty = tan(c->fov_deg * 0.5 * PI / 180.0);
    double tx = M->m == 3 ? ty * width / height : ty;
    if (M->m == 2) ty = 0.0;
    double u = 2.0 * px / width - 1.0, v = 1.0 - 2.0 * py / height;
    fs_vec d = fs_vmad(n, c->view, c->left, -u * tx);
    if (M->m == 3) d = fs_vmad(n, d, c->up, v * ty);
    return fs_vnormalize(n, d);
}
