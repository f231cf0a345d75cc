/* concat_rigid.c - n-D rigid bodies after Bosch 2020 (paper Section 5.4): orientation in SO(n),
 * angular velocity and momentum as bivectors (antisymmetric n x n matrices), the elementwise
 * inverse inertia in the eigenbasis of the body's second-moment matrix (docs/math.md). */
#include <math.h>
#include <string.h>
#include "fs_concat.h"

void fs_concat_body_init(fs_concat_body_state *b, int n, int m, int count, const fs_vec *r, double mass,
                         double thickness)
{
    memset(b, 0, sizeof *b);
    b->n = n;
    b->mass = mass;
    b->R = fs_mident(n);
    b->L = fs_mzero();
    b->x = fs_vzero();
    b->v = fs_vzero();
    /* S = sum m_i r_i r_i^T with equal point masses at the vertices; the thin extrusion along the
     * n - m normals (Section 5.4) adds mass * h^2 / 12 per normal direction, so that s_i + s_j > 0
     * for every pair and the inverse inertia is defined everywhere. */
    fs_mat S = fs_mzero();
    for (int k = 0; k < count; k++)
        for (int i = 0; i < n; i++)
            for (int j = 0; j < n; j++) S.m[i][j] += mass / count * r[k].v[i] * r[k].v[j];
    double h2 = mass * thickness * thickness / 12.0;
    for (int i = m; i < n; i++) S.m[i][i] += h2;
    for (int i = 0; i < n; i++) S.m[i][i] += 1e-12 * mass;
    fs_sym_eig(n, &S, &b->s, &b->Vb);
}

/* Omega from L: body frame L_b = R^T L R, eigenbasis L' = V^T L_b V, Omega'_ij = L'_ij / (s_i + s_j). */
fs_mat fs_concat_body_omega(const fs_concat_body_state *b)
{
    int n = b->n;
    fs_mat Rt = fs_mtranspose(n, n, &b->R);
    fs_mat t = fs_mmul(n, n, n, &Rt, &b->L);
    fs_mat Lb = fs_mmul(n, n, n, &t, &b->R);
    fs_mat Vt = fs_mtranspose(n, n, &b->Vb);
    t = fs_mmul(n, n, n, &Vt, &Lb);
    fs_mat Le = fs_mmul(n, n, n, &t, &b->Vb);
    fs_mat We = fs_mzero();
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++)
            if (i != j) We.m[i][j] = Le.m[i][j] / (b->s.v[i] + b->s.v[j]);
    t = fs_mmul(n, n, n, &b->Vb, &We);
    fs_mat Wb = fs_mmul(n, n, n, &t, &Vt);
    t = fs_mmul(n, n, n, &b->R, &Wb);
    return fs_mmul(n, n, n, &t, &Rt);
}

/* KE = 1/2 M |v|^2 + 1/4 <L, Omega>_F (with L = Omega S + S Omega, 1/2 sum m |Omega r|^2 = 1/4 <L, Omega>). */
double fs_concat_body_kinetic(const fs_concat_body_state *b)
{
    int n = b->n;
    fs_mat W = fs_concat_body_omega(b);
    double e = 0;
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) e += b->L.m[i][j] * W.m[i][j];
    return 0.5 * b->mass * fs_vdot(n, b->v, b->v) + 0.25 * e;
}

fs_mat fs_concat_torque(int n, fs_vec q, fs_vec f)
{
    fs_mat T = fs_mzero();
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) T.m[i][j] = f.v[i] * q.v[j] - q.v[i] * f.v[j];
    return T;
}

/* Symplectic Euler with a fixed step: momenta first (forces, then exponential damping so that with
 * no forces the kinetic energy can only fall), then positions; R <- exp(dt Omega) R, re-projected
 * onto SO(n) (polar factor) so that R^T R = I and det R = +1 hold over long runs. */
void fs_concat_body_step(fs_concat_body_state *b, fs_vec force, const fs_mat *torque, double damping, double dt)
{
    int n = b->n;
    double f = exp(-damping * dt);
    for (int i = 0; i < n; i++) b->v.v[i] = (b->v.v[i] + dt * force.v[i] / b->mass) * f;
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) b->L.m[i][j] = (b->L.m[i][j] + (torque ? dt * torque->m[i][j] : 0)) * f;
    /* keep L exactly antisymmetric */
    for (int i = 0; i < n; i++) {
        b->L.m[i][i] = 0;
        for (int j = i + 1; j < n; j++) {
            double a = 0.5 * (b->L.m[i][j] - b->L.m[j][i]);
            b->L.m[i][j] = a;
            b->L.m[j][i] = -a;
        }
    }
    /* midpoint rule for the orientation: Omega evaluated at the half-step orientation keeps the
     * energy of a free body from drifting at first order */
    fs_mat W = fs_concat_body_omega(b);
    fs_mat Wh = fs_mscale(n, n, &W, 0.5 * dt);
    fs_mat E = fs_mexp(n, &Wh);
    fs_concat_body_state half = *b;
    half.R = fs_mmul(n, n, n, &E, &b->R);
    W = fs_concat_body_omega(&half);
    fs_mat Wdt = fs_mscale(n, n, &W, dt);
    E = fs_mexp(n, &Wdt);
    fs_mat R = fs_mmul(n, n, n, &E, &b->R);
    b->R = fs_reorthonormalize(n, &R);
    b->x = fs_vmad(n, b->x, b->v, dt);
}
