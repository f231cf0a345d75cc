/* concat_attempt.c - one attempt from given poses: Levenberg-Marquardt on the link energy plus the
 * contact penalty (our default), or the paper's alternation of n-D rigid-body spring forces and
 * collision resolution (5.1); and the seeded random initial poses of the restarts. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "concat_solver.h"

uint64_t cc_rng_next(uint64_t *s)
{
    uint64_t z = (*s += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}
static double rng_uni(uint64_t *s) { return (double)(cc_rng_next(s) >> 11) * (1.0 / 9007199254740992.0); }
static double rng_gauss(uint64_t *s)
{
    double u1 = rng_uni(s), u2 = rng_uni(s);
    if (u1 < 1e-300) u1 = 1e-300;
    return sqrt(-2 * log(u1)) * cos(6.283185307179586 * u2);
}

/* dw/dparams for the point at world offset q of a body: translation, then the body-frame
 * rotation generators E_ab (a tangent, b > a): R (e_a r_b - e_b r_a), r = R^T q. */
static void point_jac(const cc_solver *c, const cc_pose *ps, int i, fs_vec q, double J[FS_NMAX][FS_NMAX * FS_NMAX])
{
    int n = c->n;
    fs_vec r = fs_mtvmul(n, n, &ps[i].R, q);
    for (int row = 0; row < n; row++) {
        for (int k = 0; k < n; k++) J[row][k] = row == k;
        for (int t = 0; t < c->nrot; t++) {
            int a = c->rot_a[t], b = c->rot_b[t];
            J[row][n + t] = ps[i].R.m[row][a] * r.v[b] - ps[i].R.m[row][b] * r.v[a];
        }
    }
}

static void hist_push(cc_solver *c, double d, double pen)
{
    if (!c->record) return;
    if (c->nhist == c->cap_hist) {
        int cap = c->cap_hist ? 2 * c->cap_hist : 256;
        double *a = realloc(c->hist_dist, sizeof(double) * (size_t)cap);
        if (!a) {
            c->out_of_memory = true;
            return;
        }
        c->hist_dist = a;
        double *b = realloc(c->hist_pen, sizeof(double) * (size_t)cap);
        if (!b) {
            c->out_of_memory = true;
            return;
        }
        c->hist_pen = b;
        c->cap_hist = cap;
    }
    c->hist_dist[c->nhist] = d;
    c->hist_pen[c->nhist] = pen;
    c->nhist++;
}

/* Fig. 15: average minimum distance between mating facets, average penetration per polytope. */
static void record(cc_solver *c, const cc_pose *ps)
{
    if (!c->record) return;
    int n = c->n;
    const fs_concat_problem *p = c->problem;
    double sd = 0;
    int nd = 0;
    for (int d = 0; d < p->nd; d++) {
        const cc_door *dd = &p->d[d];
        if (dd->replaced) continue;
        fs_vec A[FS_CONCAT_MAX_PATCH], B[FS_CONCAT_MAX_PATCH];
        for (int k = 0; k < dd->np; k++) {
            A[k] = fs_vadd(n, ps[dd->a].p, fs_mvmul(n, n, &ps[dd->a].R, cc_pad(c->m, dd->pa[k], p->b[dd->a].c)));
            B[k] = fs_vadd(n, ps[dd->b].p, fs_mvmul(n, n, &ps[dd->b].R, cc_pad(c->m, dd->pb[k], p->b[dd->b].c)));
        }
        sd += cc_gjk_dist(n, dd->np, A, dd->np, B);
        nd++;
    }
    double sp = 0;
    cc_find_contacts(c, ps, NULL, &sp);
    hist_push(c, nd ? sd / nd : 0, sp / c->nbodies);
}

/* Accumulate a residual block r (rows) with Jacobians Ja (body i) and -Jb (body j). */
static void accum(cc_solver *c, int rows, const double *r, int i, double Ja[FS_NMAX][FS_NMAX * FS_NMAX], int j,
                  double Jb[FS_NMAX][FS_NMAX * FS_NMAX])
{
    int P = c->nparams, N = c->nbodies * P;
    for (int x = 0; x < P; x++) {
        for (int y = 0; y < P; y++) {
            double aa = 0, bb = 0, ab = 0;
            for (int k = 0; k < rows; k++) {
                aa += Ja[k][x] * Ja[k][y];
                bb += Jb[k][x] * Jb[k][y];
                ab += Ja[k][x] * Jb[k][y];
            }
            c->normal[(i * P + x) * N + i * P + y] += aa;
            c->normal[(j * P + x) * N + j * P + y] += bb;
            c->normal[(i * P + x) * N + j * P + y] -= ab;
            c->normal[(j * P + y) * N + i * P + x] -= ab;
        }
        double ga = 0, gb = 0;
        for (int k = 0; k < rows; k++) {
            ga += Ja[k][x] * r[k];
            gb += Jb[k][x] * r[k];
        }
        c->gradient[i * P + x] += ga;
        c->gradient[j * P + x] -= gb;
    }
}

static void build_normal_eq(cc_solver *c, const cc_pose *ps)
{
    int n = c->n, N = c->nbodies * c->nparams, P = c->nparams, nb = c->nbodies;
    /* clear only the blocks the last build wrote */
    for (int i = 0; i < nb; i++)
        for (int j = 0; j < nb; j++)
            if (c->written[i * nb + j])
                for (int x = 0; x < P; x++) memset(&c->normal[(size_t)(i * P + x) * N + j * P], 0, sizeof(double) * (size_t)P);
    memset(c->gradient, 0, sizeof(double) * (size_t)N);
    memcpy(c->written, c->neighbours, (size_t)(nb * nb));
    for (int i = 0; i < nb; i++) c->written[i * nb + i] = 1;
    double(*Ja)[FS_NMAX * FS_NMAX] = c->jac_a, (*Jb)[FS_NMAX * FS_NMAX] = c->jac_b, (*Z)[FS_NMAX * FS_NMAX] = c->jac_tmp;
    for (int k = 0; k < c->nlinks; k++) {
        const cc_link *l = &c->links[k];
        fs_vec r = cc_link_residual(c, ps, l);
        point_jac(c, ps, l->a, fs_mvmul(n, n, &ps[l->a].R, l->ra), Ja);
        point_jac(c, ps, l->b, fs_mvmul(n, n, &ps[l->b].R, l->rb), Jb);
        if (l->a == l->b) {
            /* a self-door: the difference of two points of one body */
            for (int row = 0; row < n; row++)
                for (int x = 0; x < c->nparams; x++) Ja[row][x] -= Jb[row][x];
            memset(Z, 0, sizeof(double) * FS_NMAX * FS_NMAX * FS_NMAX);
            accum(c, n, r.v, l->a, Ja, l->b, Z);
            continue;
        }
        accum(c, n, r.v, l->a, Ja, l->b, Jb);
    }
    if (c->contacts_on) {
        cc_find_contacts(c, ps, NULL, NULL);
        double sw = sqrt(c->par.contact_weight);
        for (int k = 0; k < c->ncontacts; k++) {
            const cc_contact *ct = &c->contacts[k];
            point_jac(c, ps, ct->body_i, ct->offset_i, Ja);
            point_jac(c, ps, ct->body_j, ct->offset_j, Jb);
            /* the one-row Jacobian of phi along u, in row 0 of each */
            for (int x = 0; x < c->nparams; x++) {
                double sa = 0, sb = 0;
                for (int row = 0; row < n; row++) {
                    sa += ct->dir.v[row] * Ja[row][x];
                    sb += ct->dir.v[row] * Jb[row][x];
                }
                Z[0][x] = sw * sa;
                Z[1][x] = sw * sb;
            }
            memcpy(Ja[0], Z[0], sizeof Ja[0]);
            memcpy(Jb[0], Z[1], sizeof Jb[0]);
            double r = sw * ct->depth;
            accum(c, 1, &r, ct->body_i, Ja, ct->body_j, Jb);
            c->written[ct->body_i * nb + ct->body_j] = c->written[ct->body_j * nb + ct->body_i] = 1;
        }
    }
    cc_env_order(&c->envelope, c->written);
}

/* The retraction of a step: translation added, rotation R <- R exp(G) for the generator G
 * (antisymmetric), then one modified Gram-Schmidt pass against drift instead of the SVD polar
 * factor (R exp(G) is orthogonal to rounding, so the two agree to 1e-15; the SVD per body and trial
 * was 5% of the chain100 profile). The Cayley map, cheaper still, was tried and rejected: it
 * shortens large rotation steps and seasons needed 2.5x the iterations. */
static void small_mmul(int n, const double (*a)[FS_NMAX], const double (*b)[FS_NMAX], double (*out)[FS_NMAX])
{
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) {
            double t = 0;
            for (int k = 0; k < n; k++) t += a[i][k] * b[k][j];
            out[i][j] = t;
        }
}

/* exp(G) by scaling and squaring with a degree-14 Taylor polynomial (Horner) on |G/2^k|_1 <= 1/2,
 * where the remainder is below 1e-16; in place on small arrays (fs_mexp's general Pade with LU
 * on full-size matrices was most of a step's cost for 100 bodies). */
static void small_mexp(int n, const fs_mat *G, double (*E)[FS_NMAX])
{
    double norm1 = 0;
    for (int j = 0; j < n; j++) {
        double col = 0;
        for (int i = 0; i < n; i++) col += fabs(G->m[i][j]);
        norm1 = fmax(norm1, col);
    }
    int k = norm1 > 0.5 ? (int)ceil(log2(norm1 / 0.5)) : 0;
    double X[FS_NMAX][FS_NMAX], T[FS_NMAX][FS_NMAX];
    double sc = ldexp(1.0, -k);
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) {
            X[i][j] = G->m[i][j] * sc;
            E[i][j] = i == j;
        }
    for (int d = 14; d >= 1; d--) { /* E <- I + X E / d */
        small_mmul(n, (const double(*)[FS_NMAX])X, (const double(*)[FS_NMAX])E, T);
        for (int i = 0; i < n; i++)
            for (int j = 0; j < n; j++) E[i][j] = (i == j) + T[i][j] / d;
    }
    for (int q = 0; q < k; q++) {
        small_mmul(n, (const double(*)[FS_NMAX])E, (const double(*)[FS_NMAX])E, T);
        memcpy(E, T, sizeof T);
    }
}

static fs_mat rotate_by(int n, const fs_mat *R, const fs_mat *G)
{
    double E[FS_NMAX][FS_NMAX];
    small_mexp(n, G, E);
    fs_mat out = fs_mzero();
    small_mmul(n, (const double(*)[FS_NMAX])R->m, (const double(*)[FS_NMAX])E, out.m);
    for (int j = 0; j < n; j++) { /* modified Gram-Schmidt on the columns: keeps det = +1 */
        for (int q = 0; q < j; q++) {
            double d = 0;
            for (int i = 0; i < n; i++) d += out.m[i][j] * out.m[i][q];
            for (int i = 0; i < n; i++) out.m[i][j] -= d * out.m[i][q];
        }
        double l = 0;
        for (int i = 0; i < n; i++) l += out.m[i][j] * out.m[i][j];
        l = 1.0 / sqrt(l);
        for (int i = 0; i < n; i++) out.m[i][j] *= l;
    }
    return out;
}

static void apply_step(const cc_solver *c, const cc_pose *ps, const double *dx, cc_pose *out)
{
    int n = c->n, P = c->nparams;
    for (int i = 0; i < c->nbodies; i++) {
        out[i].p = ps[i].p;
        for (int k = 0; k < n; k++) out[i].p.v[k] += dx[i * P + k];
        fs_mat G = fs_mzero();
        for (int t = 0; t < c->nrot; t++) {
            double th = dx[i * P + n + t];
            G.m[c->rot_a[t]][c->rot_b[t]] += th;
            G.m[c->rot_b[t]][c->rot_a[t]] -= th;
        }
        out[i].R = rotate_by(n, &ps[i].R, &G);
    }
}

static bool converged(const cc_solver *c, double ml, double mp) { return ml <= c->par.link_tol && mp <= c->par.pen_tol; }

/* Levenberg-Marquardt on E = 1/2 sum |link|^2 + weight/2 sum max(0, phi)^2. The contact set is
 * recomputed at every trial point, so E is an honest (piecewise smooth, C^1) objective and only
 * decreasing steps are taken. Out of memory (a contact or history entry that could not be stored)
 * ends the attempt with CC_ATTEMPT_NOMEM. */
cc_attempt_end cc_attempt_lm(cc_solver *c, cc_pose *ps, int max_iters, double *cost_out, int *iters)
{
    int N = c->nbodies * c->nparams;
    cc_pose *trial = malloc(sizeof(cc_pose) * (size_t)c->nbodies);
    if (!trial) return CC_ATTEMPT_NOMEM;
    double ml, mp;
    double cost = cc_eval_cost(c, ps, &ml, &mp);
    double lambda = CC_LM_LAMBDA0;
    bool ok = converged(c, ml, mp);
    int it = 0, stall = 0;
    double ml_ring[CC_LM_ABANDON_WINDOW] = { 0 }; /* largest link of the last iterations */
    record(c, ps);
    for (; it < max_iters && !ok && !c->out_of_memory; it++) {
        build_normal_eq(c, ps);
        double dmax = 0;
        for (int i = 0; i < N; i++) dmax = fmax(dmax, c->normal[i * N + i]);
        bool accepted = false;
        for (int tries = 0; tries < CC_LM_MAX_TRIES && !accepted && !c->out_of_memory; tries++) {
            if (!cc_env_solve(&c->envelope, c->normal, c->gradient, lambda, dmax, c->step)) {
                lambda *= CC_LM_LAMBDA_SINGULAR;
                continue;
            }
            apply_step(c, ps, c->step, trial);
            double tml, tmp;
            double tc = cc_eval_cost(c, trial, &tml, &tmp);
            if (c->out_of_memory) break;
            if (tc < cost) {
                accepted = true;
                stall = (cost - tc) < CC_LM_STALL_DECREASE * cost + 1e-30 ? stall + 1 : 0;
                memcpy(ps, trial, sizeof(cc_pose) * (size_t)c->nbodies);
                cost = tc;
                ml = tml;
                mp = tmp;
                lambda = fmax(lambda / CC_LM_LAMBDA_DOWN, CC_LM_LAMBDA_MIN);
            } else lambda *= CC_LM_LAMBDA_UP;
        }
        if (c->out_of_memory) break;
        record(c, ps);
        if (converged(c, ml, mp)) {
            ok = true;
            it++;
            break;
        }
        if (!accepted || stall > CC_LM_STALL_ITERS) {
            it++;
            break;
        }
        /* a jammed attempt (links and contacts in balance) still decreases E a little at every
         * step: ended when its largest link has not halved in the last window of iterations */
        double ml_then = ml_ring[it % CC_LM_ABANDON_WINDOW];
        ml_ring[it % CC_LM_ABANDON_WINDOW] = ml;
        if (c->contacts_on && it >= CC_LM_ABANDON_AFTER && ml > CC_LM_ABANDON_ABOVE * c->par.link_tol &&
            ml > CC_LM_ABANDON_FACTOR * ml_then) {
            it++;
            break;
        }
    }
    free(trial);
    *cost_out = cost;
    *iters = it;
    if (c->out_of_memory) return CC_ATTEMPT_NOMEM;
    return ok ? CC_ATTEMPT_CONVERGED : CC_ATTEMPT_FAILED;
}

/* The paper's procedure (5.1): spring forces on the n-D rigid bodies (Hooke, Bosch 2020 dynamics,
 * damping, fixed step) until they settle, then collision resolution, alternated. */
cc_attempt_end cc_attempt_sim(cc_solver *c, cc_pose *ps, int rounds, double *cost_out, int *iters)
{
    int n = c->n, nb = c->nbodies;
    fs_concat_body_state *bs = malloc(sizeof *bs * (size_t)nb);
    fs_vec *F = malloc(sizeof(fs_vec) * (size_t)nb);
    fs_mat *T = malloc(sizeof(fs_mat) * (size_t)nb);
    if (!bs || !F || !T) {
        free(bs);
        free(F);
        free(T);
        return CC_ATTEMPT_NOMEM;
    }
    for (int i = 0; i < nb; i++) {
        fs_concat_body_init(&bs[i], n, c->m, c->problem->b[i].nv, c->local_verts + i * FS_CONCAT_MAX_VERTS, 1.0, c->par.thickness);
        bs[i].x = ps[i].p;
        bs[i].R = ps[i].R;
    }
    double ml = INFINITY, mp = INFINITY;
    bool ok = false;
    int steps = 0, r = 0;
    for (; r < rounds && !ok && !c->out_of_memory; r++) {
        for (int s = 0; s < CC_SIM_MAX_STEPS; s++, steps++) {
            for (int i = 0; i < nb; i++) {
                F[i] = fs_vzero();
                T[i] = fs_mzero();
            }
            double mlk = 0;
            for (int q = 0; q < c->nlinks; q++) {
                const cc_link *l = &c->links[q];
                fs_vec qa = fs_mvmul(n, n, &bs[l->a].R, l->ra), qb = fs_mvmul(n, n, &bs[l->b].R, l->rb);
                fs_vec d = fs_vsub(n, fs_vadd(n, bs[l->b].x, qb), fs_vadd(n, bs[l->a].x, qa));
                mlk = fmax(mlk, fs_vnorm(n, d));
                fs_vec f = fs_vscale(n, d, CC_SIM_SPRING);
                F[l->a] = fs_vadd(n, F[l->a], f);
                F[l->b] = fs_vsub(n, F[l->b], f);
                fs_mat ta = fs_concat_torque(n, qa, f), tb = fs_concat_torque(n, qb, fs_vscale(n, f, -1));
                T[l->a] = fs_madd(n, n, &T[l->a], &ta);
                T[l->b] = fs_madd(n, n, &T[l->b], &tb);
            }
            for (int i = 0; i < nb; i++) fs_concat_body_step(&bs[i], F[i], &T[i], CC_SIM_DAMPING, CC_SIM_DT);
            if (s % CC_SIM_CHECK_EVERY == 0) {
                for (int i = 0; i < nb; i++) {
                    ps[i].p = bs[i].x;
                    ps[i].R = bs[i].R;
                }
                record(c, ps);
                double ke = 0;
                for (int i = 0; i < nb; i++) ke += fs_concat_body_kinetic(&bs[i]);
                if (mlk <= c->par.link_tol && ke < CC_SIM_REST_KINETIC * c->par.scale * c->par.scale) break;
            }
        }
        for (int i = 0; i < nb; i++) {
            ps[i].p = bs[i].x;
            ps[i].R = bs[i].R;
        }
        /* collision resolution: push penetrating pairs apart along the depth direction */
        for (int sweep = 0; sweep < CC_SIM_MAX_SWEEPS; sweep++) {
            if (!cc_find_contacts(c, ps, NULL, NULL) || !c->ncontacts) break;
            for (int q = 0; q < c->ncontacts; q++) {
                const cc_contact *ct = &c->contacts[q];
                double push = 0.5 * (ct->depth + CC_SIM_PUSH_EXTRA * c->par.thickness);
                bs[ct->body_i].x = fs_vmad(n, bs[ct->body_i].x, ct->dir, -push);
                bs[ct->body_j].x = fs_vmad(n, bs[ct->body_j].x, ct->dir, push);
                bs[ct->body_i].v = bs[ct->body_j].v = fs_vzero();
                ps[ct->body_i].p = bs[ct->body_i].x;
                ps[ct->body_j].p = bs[ct->body_j].x;
            }
            record(c, ps);
        }
        cc_eval_cost(c, ps, &ml, &mp);
        ok = converged(c, ml, mp);
    }
    *cost_out = cc_eval_cost(c, ps, NULL, NULL);
    *iters = r;
    (void)steps;
    free(bs);
    free(F);
    free(T);
    if (c->out_of_memory) return CC_ATTEMPT_NOMEM;
    return ok ? CC_ATTEMPT_CONVERGED : CC_ATTEMPT_FAILED;
}

void cc_random_poses(const cc_solver *c, uint64_t *rs, cc_pose *ps)
{
    int n = c->n;
    double box = c->par.scale * (1.0 + pow((double)c->nbodies, 1.0 / c->m));
    for (int i = 0; i < c->nbodies; i++) {
        for (int k = 0; k < n; k++) ps[i].p.v[k] = 0;
        for (int k = 0; k < n; k++) ps[i].p.v[k] = (rng_uni(rs) - 0.5) * box;
        fs_mat G = fs_mzero(), Q, Rr;
        for (int a = 0; a < n; a++)
            for (int b = 0; b < n; b++) G.m[a][b] = rng_gauss(rs);
        fs_qr(n, n, &G, &Q, &Rr);
        if (fs_mdet(n, &Q) < 0)
            for (int a = 0; a < n; a++) Q.m[a][0] = -Q.m[a][0];
        ps[i].R = Q;
    }
}

/* Cyclic Jacobi on the symmetric N x N matrix A (row-major, destroyed): eigenvalues in w,
 * eigenvectors in the columns of V. */
static void layout_jacobi(int N, double *A, double *V, double *w)
{
    for (int i = 0; i < N; i++)
        for (int j = 0; j < N; j++) V[i * N + j] = i == j;
    for (int sweep = 0; sweep < 60; sweep++) {
        double off = 0, diag = 0;
        for (int i = 0; i < N; i++) {
            diag += A[i * N + i] * A[i * N + i];
            for (int j = i + 1; j < N; j++) off += A[i * N + j] * A[i * N + j];
        }
        if (off <= 1e-26 * (diag + 1e-300)) break;
        for (int p = 0; p < N; p++)
            for (int q = p + 1; q < N; q++) {
                double apq = A[p * N + q];
                if (fabs(apq) < 1e-300) continue;
                double theta = (A[q * N + q] - A[p * N + p]) / (2 * apq);
                double t = (theta >= 0 ? 1 : -1) / (fabs(theta) + sqrt(theta * theta + 1));
                double cs = 1 / sqrt(t * t + 1), sn = t * cs;
                for (int k = 0; k < N; k++) { /* columns p, q */
                    double akp = A[k * N + p], akq = A[k * N + q];
                    A[k * N + p] = cs * akp - sn * akq;
                    A[k * N + q] = sn * akp + cs * akq;
                }
                for (int k = 0; k < N; k++) { /* rows p, q */
                    double apk = A[p * N + k], aqk = A[q * N + k];
                    A[p * N + k] = cs * apk - sn * aqk;
                    A[q * N + k] = sn * apk + cs * aqk;
                }
                for (int k = 0; k < N; k++) {
                    double vkp = V[k * N + p], vkq = V[k * N + q];
                    V[k * N + p] = cs * vkp - sn * vkq;
                    V[k * N + q] = sn * vkp + cs * vkq;
                }
            }
    }
    for (int i = 0; i < N; i++) w[i] = A[i * N + i];
}

static fs_vec patch_centroid(int m, int np, const double (*pts)[3], const double *c)
{
    fs_vec s = fs_vzero();
    for (int k = 0; k < np; k++)
        for (int a = 0; a < m; a++) s.v[a] += (pts[k][a] - c[a]) / np;
    return s;
}

/* Poses from the door graph instead of at random: centroids at the spectral layout of the graph
 * (the eigenvectors of its Laplacian after the constant one, one per axis, scaled so that
 * neighbours are as far apart as their door patches' centroids are from their own), and each
 * body turned (orthogonal Procrustes) so that the directions to its door patches point at the
 * neighbours behind them. A closed chain lies on a circle, a band on a ring, the cut 3-torus on
 * the product of three triangles: a loop starts closed instead of knotted, where random poses
 * jam (chain100 in 2D never closed from random poses in 20 seeds). A small seeded jitter breaks
 * the layout's symmetry. false: too many bodies for the dense eigensolver, or out of memory (the
 * caller falls back to random poses). */
bool cc_layout_poses(const cc_solver *c, uint64_t *rs, cc_pose *ps)
{
    const fs_concat_problem *p = c->problem;
    int N = c->nbodies, n = c->n, m = c->m;
    if (N < 2 || N > CC_LAYOUT_MAX_BODIES) return false;
    double *L = calloc((size_t)N * (size_t)N, sizeof(double)), *V = malloc(sizeof(double) * (size_t)N * (size_t)N);
    double *w = malloc(sizeof(double) * (size_t)N);
    int *order = malloc(sizeof(int) * (size_t)N);
    fs_mat *M = calloc((size_t)N, sizeof(fs_mat));
    bool ok = L && V && w && order && M;
    if (!ok) goto out;
    for (int d = 0; d < p->nd; d++) {
        const cc_door *dd = &p->d[d];
        if (dd->replaced || dd->a == dd->b) continue;
        L[dd->a * N + dd->b] -= 1;
        L[dd->b * N + dd->a] -= 1;
        L[dd->a * N + dd->a] += 1;
        L[dd->b * N + dd->b] += 1;
    }
    layout_jacobi(N, L, V, w);
    for (int i = 0; i < N; i++) order[i] = i;
    for (int i = 1; i < N; i++) /* ascending eigenvalues (insertion sort: stable, N is small) */
        for (int j = i; j > 0 && w[order[j]] < w[order[j - 1]]; j--) {
            int t = order[j];
            order[j] = order[j - 1];
            order[j - 1] = t;
        }
    for (int i = 0; i < N; i++) {
        ps[i].p = fs_vzero();
        for (int k = 0; k < n && k + 1 < N; k++) ps[i].p.v[k] = V[i * N + order[k + 1]];
    }
    double want = 0, have = 0;
    for (int d = 0; d < p->nd; d++) {
        const cc_door *dd = &p->d[d];
        if (dd->replaced || dd->a == dd->b) continue;
        fs_vec ua = patch_centroid(m, dd->np, (const double(*)[3])dd->pa, p->b[dd->a].c);
        fs_vec ub = patch_centroid(m, dd->np, (const double(*)[3])dd->pb, p->b[dd->b].c);
        want += fs_vnorm(n, ua) + fs_vnorm(n, ub);
        have += fs_vnorm(n, fs_vsub(n, ps[dd->a].p, ps[dd->b].p));
    }
    double s = have > 1e-12 * want && want > 0 ? want / have : c->par.scale;
    for (int i = 0; i < N; i++) ps[i].p = fs_vscale(n, ps[i].p, s);
    /* rotations: the body's door directions (local, padded) onto the directions to its neighbours */
    for (int d = 0; d < p->nd; d++) {
        const cc_door *dd = &p->d[d];
        if (dd->replaced || dd->a == dd->b) continue;
        for (int side = 0; side < 2; side++) {
            int i = side ? dd->b : dd->a, j = side ? dd->a : dd->b;
            fs_vec u = patch_centroid(m, dd->np, side ? (const double(*)[3])dd->pb : (const double(*)[3])dd->pa, p->b[i].c);
            fs_vec t = fs_vsub(n, ps[j].p, ps[i].p);
            double tl = fs_vnorm(n, t);
            if (tl <= 0) continue;
            t = fs_vscale(n, t, fs_vnorm(n, u) / tl);
            for (int a = 0; a < n; a++)
                for (int b = 0; b < m; b++) M[i].m[a][b] += t.v[a] * u.v[b];
        }
    }
    for (int i = 0; i < N; i++) {
        fs_mat U, W, R;
        fs_vec sv;
        if (fs_svd(n, n, &M[i], &U, &sv, &W) != FS_MATH_OK) {
            U = fs_mident(n);
            W = fs_mident(n);
        }
        fs_mat Wt = fs_mtranspose(n, n, &W);
        R = fs_mmul(n, n, n, &U, &Wt);
        if (fs_mdet(n, &R) < 0) { /* a proper rotation: flip the direction of the smallest singular value */
            for (int a = 0; a < n; a++) U.m[a][n - 1] = -U.m[a][n - 1];
            R = fs_mmul(n, n, n, &U, &Wt);
        }
        fs_mat G = fs_mzero();
        for (int a = 0; a < n; a++)
            for (int b = a + 1; b < n; b++) {
                double th = CC_LAYOUT_JITTER_ANGLE * rng_gauss(rs);
                G.m[a][b] = th;
                G.m[b][a] = -th;
            }
        ps[i].R = rotate_by(n, &R, &G);
        for (int k = 0; k < n; k++) ps[i].p.v[k] += CC_LAYOUT_JITTER * c->par.scale * rng_gauss(rs);
    }
out:
    free(M);
    free(L);
    free(V);
    free(w);
    free(order);
    return ok;
}

/* The rigid map of a door from its side `from` to its side `to` (local m-D coordinates): the
 * patch points onto their partners, from's outward normal onto to's inward one. L is orthogonal
 * for an isometric gluing (det -1 for one that reverses orientation). */
static bool hinge__door_map(int m, const cc_door *d, int from, fs_mat *L, fs_vec *t)
{
    const double(*ps)[3] = from ? d->pb : d->pa, (*pt)[3] = from ? d->pa : d->pb;
    const double *ns = from ? d->nb : d->na, *nt = from ? d->na : d->nb;
    fs_mat E = fs_mzero(), F = fs_mzero(); /* orthonormal frames, columns: patch directions, normal */
    int col = 0;
    for (int q = 1; q < d->np && col < m - 1; q++) {
        fs_vec e = fs_vzero(), f = fs_vzero();
        for (int k = 0; k < m; k++) {
            e.v[k] = ps[q][k] - ps[0][k];
            f.v[k] = pt[q][k] - pt[0][k];
        }
        for (int c2 = 0; c2 < col; c2++) { /* the same Gram-Schmidt on both sides keeps them paired */
            double de = 0, df = 0;
            for (int k = 0; k < m; k++) {
                de += e.v[k] * E.m[k][c2];
                df += f.v[k] * F.m[k][c2];
            }
            for (int k = 0; k < m; k++) {
                e.v[k] -= de * E.m[k][c2];
                f.v[k] -= df * F.m[k][c2];
            }
        }
        double le = fs_vnorm(m, e), lf = fs_vnorm(m, f);
        if (le < 1e-12 || lf < 1e-12) continue;
        for (int k = 0; k < m; k++) {
            E.m[k][col] = e.v[k] / le;
            F.m[k][col] = f.v[k] / lf;
        }
        col++;
    }
    if (col != m - 1) return false;
    for (int k = 0; k < m; k++) {
        E.m[k][col] = ns[k];
        F.m[k][col] = -nt[k];
    }
    fs_mat Et = fs_mtranspose(m, m, &E);
    *L = fs_mmul(m, m, m, &F, &Et);
    *t = fs_vzero();
    for (int k = 0; k < m; k++) {
        t->v[k] = pt[0][k];
        for (int c2 = 0; c2 < m; c2++) t->v[k] -= L->m[k][c2] * ps[0][c2];
    }
    return true;
}

/* Poses of the hinged development: the rooms laid out along a breadth-first spanning tree of the
 * door graph as the gluing develops them, each child then turned about its door's facet plane out
 * into the normal directions. The children on one facet of a room are turned into one half-space
 * (angles spread over (0, pi) from the facet's outward normal, so that they share only that facet's
 * plane), those on its next door-bearing facet into the opposite half-space, and so on, two facets
 * per normal axis. A star of rooms glued to a common room (content/levels/seasons.json: four 40 m
 * yards on two walls of an 8 m room) is then already an embedding, where random poses and the
 * spectral layout jam among the deep overlaps of the yards; doors off the tree are left for the
 * solver to close. false when there is no normal direction or a door map is degenerate. */
bool cc_hinge_poses(const cc_solver *c, cc_pose *ps)
{
    const fs_concat_problem *p = c->problem;
    int N = c->nbodies, n = c->n, m = c->m, extra = n - m;
    if (N < 2 || extra < 1) return false;
    int *deg = calloc((size_t)N, sizeof(int)), *queue = malloc(sizeof(int) * (size_t)N);
    bool *seen = calloc((size_t)N, sizeof(bool));
    fs_vec *origin = malloc(sizeof(fs_vec) * (size_t)N);
    fs_mat *frame = malloc(sizeof(fs_mat) * (size_t)N);
    bool ok = deg && queue && seen && origin && frame;
    for (int d = 0; ok && d < p->nd; d++)
        if (!p->d[d].replaced && p->d[d].a != p->d[d].b) {
            deg[p->d[d].a]++;
            deg[p->d[d].b]++;
        }
    int placed = 0;
    while (ok && placed < N) {
        int root = -1; /* the unplaced body with the most doors roots the next component */
        for (int i = 0; i < N; i++)
            if (!seen[i] && (root < 0 || deg[i] > deg[root])) root = i;
        seen[root] = true;
        origin[root] = fs_vzero();
        origin[root].v[0] = 4.0 * c->par.scale * placed; /* components apart */
        frame[root] = fs_mident(n);
        int head = 0, tail = 0;
        queue[tail++] = root;
        placed++;
        while (ok && head < tail) {
            int P = queue[head++];
            double groups[2 * 3 * FS_CONCAT_MAX_VERTS][3]; /* P's facet normals with children, in order */
            int ngroups = 0;
            /* two passes: count the children per facet, then place them */
            int count[2 * 3 * FS_CONCAT_MAX_VERTS] = { 0 }, done[2 * 3 * FS_CONCAT_MAX_VERTS] = { 0 };
            for (int pass = 0; pass < 2 && ok; pass++)
                for (int d = 0; d < p->nd && ok; d++) {
                    const cc_door *dd = &p->d[d];
                    if (dd->replaced || dd->a == dd->b || (dd->a != P && dd->b != P)) continue;
                    int side = dd->a == P ? 0 : 1, C = side ? dd->a : dd->b;
                    if (seen[C]) continue;
                    const double *np = side ? dd->nb : dd->na;
                    int g = 0;
                    while (g < ngroups && groups[g][0] * np[0] + groups[g][1] * np[1] + groups[g][2] * np[2] < 1 - 1e-9) g++;
                    if (g == ngroups) {
                        if (ngroups == (int)(sizeof count / sizeof count[0])) continue;
                        memcpy(groups[ngroups++], np, sizeof groups[0]);
                    }
                    if (pass == 0) {
                        count[g]++;
                        continue;
                    }
                    /* place C: develop it through the door, then turn it about the facet plane */
                    fs_mat L;
                    fs_vec t;
                    if (!hinge__door_map(m, dd, 1 - side, &L, &t)) {
                        ok = false;
                        break;
                    }
                    int axis = m + (g / 2) % extra;
                    double sign = g % 2 ? -1.0 : 1.0, th = M_PI * (double)(done[g] + 1) / (double)(count[g] + 1);
                    done[g]++;
                    fs_mat Lx = fs_mident(n);
                    for (int r = 0; r < m; r++)
                        for (int q = 0; q < m; q++) Lx.m[r][q] = L.m[r][q];
                    if (fs_mdet(m, &L) < 0) Lx.m[n - 1][n - 1] = -1; /* a proper rotation of R^n */
                    fs_mat G = fs_mident(n);
                    fs_vec u = fs_vzero();
                    for (int k = 0; k < m; k++) u.v[k] = np[k];
                    for (int r = 0; r < n; r++)
                        for (int q = 0; q < n; q++) {
                            double er = r == axis ? 1 : 0, eq = q == axis ? 1 : 0;
                            G.m[r][q] += (cos(th) - 1) * (u.v[r] * u.v[q] + er * eq) + sign * sin(th) * (er * u.v[q] - u.v[r] * eq);
                        }
                    const double *p0 = side ? dd->pb[0] : dd->pa[0];
                    fs_vec a0 = fs_vzero(), off = fs_vzero();
                    for (int k = 0; k < m; k++) {
                        a0.v[k] = p0[k];
                        off.v[k] = t.v[k] - p0[k];
                    }
                    fs_vec in_p = fs_vadd(n, a0, fs_mvmul(n, n, &G, off)); /* C's local origin, P-local */
                    fs_mat RG = fs_mmul(n, n, n, &frame[P], &G);
                    frame[C] = fs_mmul(n, n, n, &RG, &Lx);
                    origin[C] = fs_vadd(n, origin[P], fs_mvmul(n, n, &frame[P], in_p));
                    seen[C] = true;
                    queue[tail++] = C;
                    placed++;
                }
        }
    }
    if (ok)
        for (int i = 0; i < N; i++) {
            ps[i].R = frame[i];
            ps[i].p = fs_vadd(n, origin[i], fs_mvmul(n, n, &frame[i], cc_pad(m, p->b[i].c, NULL)));
        }
    free(deg);
    free(queue);
    free(seen);
    free(origin);
    free(frame);
    return ok;
}
