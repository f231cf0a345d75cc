/* fs_math.c - n-D linear algebra for foldspace (see fs_math.h for the rules of the module).
 * Everything works on inline fixed-size storage; nothing allocates. Private helpers are math__*. */
#include "fs_math.h"

#include <float.h>
#include <math.h>
#include <string.h>

#define MATH__JACOBI_SWEEPS 60 /* one-sided / cyclic Jacobi converge quadratically; n <= 8 needs < 15 */

static bool math__dim_ok(int n) { return n >= 1 && n <= FS_NMAX; }

/* ---- vectors ---- */
fs_vec fs_vzero(void)
{
    fs_vec r;
    memset(&r, 0, sizeof r);
    return r;
}

fs_vec fs_vbasis(int n, int i)
{
    fs_vec r = fs_vzero();
    if (math__dim_ok(n) && i >= 0 && i < n) r.v[i] = 1.0;
    return r;
}

fs_vec fs_vmake(int n, const double *src)
{
    fs_vec r = fs_vzero();
    if (!math__dim_ok(n) || !src) return r;
    for (int i = 0; i < n; i++) r.v[i] = src[i];
    return r;
}

fs_vec fs_vadd(int n, fs_vec a, fs_vec b)
{
    fs_vec r = fs_vzero();
    if (!math__dim_ok(n)) return r;
    for (int i = 0; i < n; i++) r.v[i] = a.v[i] + b.v[i];
    return r;
}

fs_vec fs_vsub(int n, fs_vec a, fs_vec b)
{
    fs_vec r = fs_vzero();
    if (!math__dim_ok(n)) return r;
    for (int i = 0; i < n; i++) r.v[i] = a.v[i] - b.v[i];
    return r;
}

fs_vec fs_vscale(int n, fs_vec a, double s)
{
    fs_vec r = fs_vzero();
    if (!math__dim_ok(n)) return r;
    for (int i = 0; i < n; i++) r.v[i] = a.v[i] * s;
    return r;
}

fs_vec fs_vmad(int n, fs_vec a, fs_vec b, double s)
{
    fs_vec r = fs_vzero();
    if (!math__dim_ok(n)) return r;
    for (int i = 0; i < n; i++) r.v[i] = a.v[i] + s * b.v[i];
    return r;
}

double fs_vdot(int n, fs_vec a, fs_vec b)
{
    double d = 0.0;
    if (!math__dim_ok(n)) return 0.0;
    for (int i = 0; i < n; i++) d += a.v[i] * b.v[i];
    return d;
}

/* Scaled so that vectors with huge or tiny entries neither overflow nor underflow to zero. */
double fs_vnorm(int n, fs_vec a)
{
    if (!math__dim_ok(n)) return 0.0;
    double m = 0.0;
    for (int i = 0; i < n; i++) m = fmax(m, fabs(a.v[i]));
    if (m == 0.0 || !isfinite(m)) return m;
    double s = 0.0;
    for (int i = 0; i < n; i++) {
        double t = a.v[i] / m;
        s += t * t;
    }
    return m * sqrt(s);
}

double fs_vdist(int n, fs_vec a, fs_vec b) { return fs_vnorm(n, fs_vsub(n, a, b)); }

fs_vec fs_vnormalize(int n, fs_vec a)
{
    double len = fs_vnorm(n, a);
    if (len == 0.0) return fs_vscale(n, a, 0.0);
    return fs_vscale(n, a, 1.0 / len);
}

/* ---- LU with partial pivoting (shared by det, solve, mexp, cross) ---- */
/* Factors a in place (PA = LU). Stops and returns false at the first pivot with |p| <= tol_abs
 * (tol_abs = 0 only stops at an exact zero). *sign receives the permutation parity. */
static bool math__lu(int n, double a[FS_NMAX][FS_NMAX], int piv[FS_NMAX], double tol_abs, int *sign)
{
    int sg = 1;
    for (int k = 0; k < n; k++) {
        int p = k;
        for (int i = k + 1; i < n; i++)
            if (fabs(a[i][k]) > fabs(a[p][k])) p = i;
        piv[k] = p;
        if (p != k) {
            sg = -sg;
            for (int j = 0; j < n; j++) {
                double t = a[k][j];
                a[k][j] = a[p][j];
                a[p][j] = t;
            }
        }
        if (!(fabs(a[k][k]) > tol_abs)) {
            if (sign) *sign = sg;
            return false;
        }
        for (int i = k + 1; i < n; i++) {
            double f = a[i][k] / a[k][k];
            a[i][k] = f;
            for (int j = k + 1; j < n; j++) a[i][j] -= f * a[k][j];
        }
    }
    if (sign) *sign = sg;
    return true;
}

static void math__lu_solve(int n, double lu[FS_NMAX][FS_NMAX], const int piv[FS_NMAX], double *b)
{
    for (int k = 0; k < n; k++)
        if (piv[k] != k) {
            double t = b[k];
            b[k] = b[piv[k]];
            b[piv[k]] = t;
        }
    for (int i = 1; i < n; i++)
        for (int j = 0; j < i; j++) b[i] -= lu[i][j] * b[j];
    for (int i = n - 1; i >= 0; i--) {
        for (int j = i + 1; j < n; j++) b[i] -= lu[i][j] * b[j];
        b[i] /= lu[i][i];
    }
}

static double math__det_raw(int n, double a[FS_NMAX][FS_NMAX])
{
    int piv[FS_NMAX], sg = 1;
    if (n == 0) return 1.0;
    if (!math__lu(n, a, piv, 0.0, &sg)) return 0.0;
    double d = sg;
    for (int i = 0; i < n; i++) d *= a[i][i];
    return d;
}

/* Eq. 7: d = *(v_1 ^ ... ^ v_{n-1}). Expanding det[x; v_1; ...; v_{n-1}] along its first row gives
 * d_k = (-1)^k det(M without column k), M the (n-1) x n matrix of the inputs. The printed eq. 2 uses
 * cyclic column orders instead, which drops the (-1)^k on d_y and d_w and loses orthogonality. */
fs_vec fs_vcross(int n, const fs_vec *v)
{
    fs_vec d = fs_vzero();
    if (!math__dim_ok(n) || (n > 1 && !v)) return d;
    for (int k = 0; k < n; k++) {
        double minor[FS_NMAX][FS_NMAX];
        for (int i = 0; i < n - 1; i++)
            for (int j = 0, jj = 0; j < n; j++)
                if (j != k) minor[i][jj++] = v[i].v[j];
        double m = math__det_raw(n - 1, minor);
        d.v[k] = (k & 1) ? -m : m;
    }
    return d;
}

/* ---- matrices ---- */
fs_mat fs_mzero(void)
{
    fs_mat r;
    memset(&r, 0, sizeof r);
    return r;
}

fs_mat fs_mident(int n)
{
    fs_mat r = fs_mzero();
    if (!math__dim_ok(n)) return r;
    for (int i = 0; i < n; i++) r.m[i][i] = 1.0;
    return r;
}

fs_mat fs_mmul(int r, int k, int c, const fs_mat *a, const fs_mat *b)
{
    fs_mat o = fs_mzero();
    if (!math__dim_ok(r) || !math__dim_ok(k) || !math__dim_ok(c)) return o;
    for (int i = 0; i < r; i++)
        for (int j = 0; j < c; j++) {
            double s = 0.0;
            for (int l = 0; l < k; l++) s += a->m[i][l] * b->m[l][j];
            o.m[i][j] = s;
        }
    return o;
}

fs_mat fs_mtranspose(int r, int c, const fs_mat *a)
{
    fs_mat o = fs_mzero();
    if (!math__dim_ok(r) || !math__dim_ok(c)) return o;
    for (int i = 0; i < r; i++)
        for (int j = 0; j < c; j++) o.m[j][i] = a->m[i][j];
    return o;
}

fs_vec fs_mvmul(int r, int c, const fs_mat *a, fs_vec x)
{
    fs_vec o = fs_vzero();
    if (!math__dim_ok(r) || !math__dim_ok(c)) return o;
    for (int i = 0; i < r; i++) {
        double s = 0.0;
        for (int j = 0; j < c; j++) s += a->m[i][j] * x.v[j];
        o.v[i] = s;
    }
    return o;
}

fs_vec fs_mtvmul(int r, int c, const fs_mat *a, fs_vec x)
{
    fs_vec o = fs_vzero();
    if (!math__dim_ok(r) || !math__dim_ok(c)) return o;
    for (int j = 0; j < c; j++) {
        double s = 0.0;
        for (int i = 0; i < r; i++) s += a->m[i][j] * x.v[i];
        o.v[j] = s;
    }
    return o;
}

fs_mat fs_madd(int r, int c, const fs_mat *a, const fs_mat *b)
{
    fs_mat o = fs_mzero();
    if (!math__dim_ok(r) || !math__dim_ok(c)) return o;
    for (int i = 0; i < r; i++)
        for (int j = 0; j < c; j++) o.m[i][j] = a->m[i][j] + b->m[i][j];
    return o;
}

fs_mat fs_msub(int r, int c, const fs_mat *a, const fs_mat *b)
{
    fs_mat o = fs_mzero();
    if (!math__dim_ok(r) || !math__dim_ok(c)) return o;
    for (int i = 0; i < r; i++)
        for (int j = 0; j < c; j++) o.m[i][j] = a->m[i][j] - b->m[i][j];
    return o;
}

fs_mat fs_mscale(int r, int c, const fs_mat *a, double s)
{
    fs_mat o = fs_mzero();
    if (!math__dim_ok(r) || !math__dim_ok(c)) return o;
    for (int i = 0; i < r; i++)
        for (int j = 0; j < c; j++) o.m[i][j] = a->m[i][j] * s;
    return o;
}

fs_mat fs_mouter(int r, int c, fs_vec a, fs_vec b)
{
    fs_mat o = fs_mzero();
    if (!math__dim_ok(r) || !math__dim_ok(c)) return o;
    for (int i = 0; i < r; i++)
        for (int j = 0; j < c; j++) o.m[i][j] = a.v[i] * b.v[j];
    return o;
}

fs_vec fs_mcol(int r, const fs_mat *a, int col)
{
    fs_vec o = fs_vzero();
    if (!math__dim_ok(r) || col < 0 || col >= FS_NMAX) return o;
    for (int i = 0; i < r; i++) o.v[i] = a->m[i][col];
    return o;
}

fs_vec fs_mrow(int c, const fs_mat *a, int row)
{
    fs_vec o = fs_vzero();
    if (!math__dim_ok(c) || row < 0 || row >= FS_NMAX) return o;
    for (int j = 0; j < c; j++) o.v[j] = a->m[row][j];
    return o;
}

void fs_mset_col(int r, fs_mat *a, int col, fs_vec v)
{
    if (!math__dim_ok(r) || col < 0 || col >= FS_NMAX) return;
    for (int i = 0; i < r; i++) a->m[i][col] = v.v[i];
}

double fs_mdet(int n, const fs_mat *a)
{
    if (!math__dim_ok(n)) return 0.0;
    fs_mat t = *a;
    return math__det_raw(n, t.m);
}

double fs_mfrobenius(int r, int c, const fs_mat *a)
{
    if (!math__dim_ok(r) || !math__dim_ok(c)) return 0.0;
    double s = 0.0;
    for (int i = 0; i < r; i++)
        for (int j = 0; j < c; j++) s += a->m[i][j] * a->m[i][j];
    return sqrt(s);
}

double fs_morth_error(int n, const fs_mat *a)
{
    if (!math__dim_ok(n)) return INFINITY;
    double e = 0.0;
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) {
            double s = 0.0;
            for (int k = 0; k < n; k++) s += a->m[k][i] * a->m[k][j];
            e = fmax(e, fabs(s - (i == j ? 1.0 : 0.0)));
        }
    return e;
}

/* ---- factorizations and solves ---- */
int fs_gram_schmidt(int n, int k, fs_vec *v, double tol)
{
    if (!math__dim_ok(n) || k <= 0 || !v) return 0;
    int rank = 0;
    for (int i = 0; i < k; i++) {
        /* Two passes of MGS: one pass leaves errors proportional to the condition number. */
        for (int pass = 0; pass < 2; pass++)
            for (int j = 0; j < i; j++) {
                double p = fs_vdot(n, v[i], v[j]); /* zeroed vectors contribute nothing */
                v[i] = fs_vmad(n, v[i], v[j], -p);
            }
        double len = fs_vnorm(n, v[i]);
        if (len <= tol || len == 0.0) v[i] = fs_vzero();
        else {
            v[i] = fs_vscale(n, v[i], 1.0 / len);
            rank++;
        }
    }
    return rank;
}

fs_math_status fs_qr(int r, int c, const fs_mat *a, fs_mat *q, fs_mat *rr)
{
    if (!math__dim_ok(r) || !math__dim_ok(c) || r < c || !a) return FS_MATH_BAD_DIM;
    fs_mat R = fs_mzero(), Q = fs_mident(r);
    for (int i = 0; i < r; i++)
        for (int j = 0; j < c; j++) R.m[i][j] = a->m[i][j];
    int steps = (r == c) ? c - 1 : c; /* the last column of a square matrix needs no reflector */
    for (int k = 0; k < steps; k++) {
        double hv[FS_NMAX] = { 0 };
        double alpha = 0.0;
        for (int i = k; i < r; i++) alpha += R.m[i][k] * R.m[i][k];
        alpha = sqrt(alpha);
        if (alpha == 0.0) continue;
        /* Reflect onto -sign(x0)|x| e_k so the subtraction forming v never cancels. */
        if (R.m[k][k] > 0) alpha = -alpha;
        double vn = 0.0;
        for (int i = k; i < r; i++) hv[i] = R.m[i][k];
        hv[k] -= alpha;
        for (int i = k; i < r; i++) vn += hv[i] * hv[i];
        if (vn == 0.0) continue;
        for (int j = k; j < c; j++) {
            double s = 0.0;
            for (int i = k; i < r; i++) s += hv[i] * R.m[i][j];
            s *= 2.0 / vn;
            for (int i = k; i < r; i++) R.m[i][j] -= s * hv[i];
        }
        /* Q = H_0 H_1 ... : apply each new reflector from the right. */
        for (int i = 0; i < r; i++) {
            double s = 0.0;
            for (int l = k; l < r; l++) s += Q.m[i][l] * hv[l];
            s *= 2.0 / vn;
            for (int l = k; l < r; l++) Q.m[i][l] -= s * hv[l];
        }
        R.m[k][k] = alpha;
        for (int i = k + 1; i < r; i++) R.m[i][k] = 0.0;
    }
    if (q) *q = Q;
    if (rr) *rr = R;
    return FS_MATH_OK;
}

fs_math_status fs_solve(int n, const fs_mat *a, fs_vec b, fs_vec *x)
{
    if (!math__dim_ok(n) || !a) return FS_MATH_BAD_DIM;
    fs_mat lu = *a;
    double amax = 0.0;
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) amax = fmax(amax, fabs(a->m[i][j]));
    int piv[FS_NMAX];
    if (amax == 0.0 || !math__lu(n, lu.m, piv, FS_MATH_PIVOT_RTOL * amax, NULL)) return FS_MATH_SINGULAR;
    fs_vec y = fs_vzero();
    for (int i = 0; i < n; i++) y.v[i] = b.v[i];
    math__lu_solve(n, lu.m, piv, y.v);
    if (x) *x = y;
    return FS_MATH_OK;
}

/* Completes columns [k, r) of u (r x r) to an orthonormal basis, given orthonormal columns [0, k).
 * Each new column is the standard basis vector with the largest part outside the current span,
 * which is at least sqrt((r-k)/r) in norm, so the projection is always well conditioned. */
static void math__complete_basis(int r, int k, fs_mat *u)
{
    for (int col = k; col < r; col++) {
        fs_vec best = fs_vzero();
        double best_len = -1.0;
        for (int e = 0; e < r; e++) {
            fs_vec w = fs_vbasis(r, e);
            for (int pass = 0; pass < 2; pass++)
                for (int j = 0; j < col; j++) w = fs_vmad(r, w, fs_mcol(r, u, j), -fs_vdot(r, w, fs_mcol(r, u, j)));
            double len = fs_vnorm(r, w);
            if (len > best_len) {
                best_len = len;
                best = w;
            }
        }
        fs_mset_col(r, u, col, fs_vscale(r, best, 1.0 / best_len));
    }
}

/* One-sided Jacobi (Hestenes; Demmel-Veselic) for r >= c: rotate column pairs of W = A V until all
 * columns are mutually orthogonal; then s_j = |w_j| and u_j = w_j / s_j. Accurate singular values
 * for small matrices without the bidiagonalization machinery. */
static fs_math_status math__svd_tall(int r, int c, const fs_mat *a, fs_mat *u, fs_vec *s, fs_mat *v)
{
    fs_mat W = fs_mzero(), V = fs_mident(c);
    for (int i = 0; i < r; i++)
        for (int j = 0; j < c; j++) W.m[i][j] = a->m[i][j];
    fs_math_status st = FS_MATH_NO_CONVERGE;
    for (int sweep = 0; sweep < MATH__JACOBI_SWEEPS; sweep++) {
        bool rotated = false;
        for (int p = 0; p < c - 1; p++)
            for (int qq = p + 1; qq < c; qq++) {
                double al = 0.0, be = 0.0, ga = 0.0;
                for (int i = 0; i < r; i++) {
                    al += W.m[i][p] * W.m[i][p];
                    be += W.m[i][qq] * W.m[i][qq];
                    ga += W.m[i][p] * W.m[i][qq];
                }
                if (ga == 0.0 || fabs(ga) <= 4.0 * DBL_EPSILON * sqrt(al * be)) continue;
                rotated = true;
                double zeta = (be - al) / (2.0 * ga);
                double t = (zeta >= 0 ? 1.0 : -1.0) / (fabs(zeta) + sqrt(1.0 + zeta * zeta));
                double cs = 1.0 / sqrt(1.0 + t * t), sn = cs * t;
                for (int i = 0; i < r; i++) {
                    double x = W.m[i][p], y = W.m[i][qq];
                    W.m[i][p] = cs * x - sn * y;
                    W.m[i][qq] = sn * x + cs * y;
                }
                for (int i = 0; i < c; i++) {
                    double x = V.m[i][p], y = V.m[i][qq];
                    V.m[i][p] = cs * x - sn * y;
                    V.m[i][qq] = sn * x + cs * y;
                }
            }
        if (!rotated) {
            st = FS_MATH_OK;
            break;
        }
    }
    double sv[FS_NMAX];
    for (int j = 0; j < c; j++) sv[j] = fs_vnorm(r, fs_mcol(r, &W, j));
    /* Selection sort, descending, permuting W and V columns along (c <= 8). */
    for (int j = 0; j < c; j++) {
        int m = j;
        for (int l = j + 1; l < c; l++)
            if (sv[l] > sv[m]) m = l;
        if (m != j) {
            double t = sv[j];
            sv[j] = sv[m];
            sv[m] = t;
            for (int i = 0; i < r; i++) {
                t = W.m[i][j];
                W.m[i][j] = W.m[i][m];
                W.m[i][m] = t;
            }
            for (int i = 0; i < c; i++) {
                t = V.m[i][j];
                V.m[i][j] = V.m[i][m];
                V.m[i][m] = t;
            }
        }
    }
    /* Columns whose singular value is at rounding level carry no direction worth keeping; they are
     * replaced by a completion of the basis (changing A by at most that singular value). */
    fs_mat U = fs_mzero();
    double tiny = sv[0] * DBL_EPSILON * (double)r;
    int k = 0;
    while (k < c && sv[k] > tiny && sv[k] > 0.0) {
        fs_mset_col(r, &U, k, fs_vscale(r, fs_mcol(r, &W, k), 1.0 / sv[k]));
        k++;
    }
    math__complete_basis(r, k, &U);
    if (u) *u = U;
    if (v) *v = V;
    if (s) {
        *s = fs_vzero();
        for (int j = 0; j < c; j++) s->v[j] = sv[j];
    }
    return st;
}

fs_math_status fs_svd(int r, int c, const fs_mat *a, fs_mat *u, fs_vec *s, fs_mat *v)
{
    if (!math__dim_ok(r) || !math__dim_ok(c) || !a) return FS_MATH_BAD_DIM;
    if (r >= c) return math__svd_tall(r, c, a, u, s, v);
    /* Wide: A^T = U' S V'^T, so A = V' S U'^T. */
    fs_mat at = fs_mtranspose(r, c, a), u2, v2;
    fs_math_status st = math__svd_tall(c, r, &at, &u2, s, &v2);
    if (u) *u = v2;
    if (v) *v = u2;
    return st;
}

fs_math_status fs_lstsq(int r, int c, const fs_mat *a, fs_vec b, double rcond, fs_vec *x, double *residual)
{
    if (!math__dim_ok(r) || !math__dim_ok(c) || !a) return FS_MATH_BAD_DIM;
    fs_mat U, V;
    fs_vec s;
    fs_math_status st = fs_svd(r, c, a, &U, &s, &V);
    int kmin = r < c ? r : c;
    if (rcond <= 0.0) rcond = FS_MATH_LSTSQ_RCOND;
    double cut = rcond * s.v[0];
    fs_vec y = fs_vzero();
    int rank = 0;
    for (int i = 0; i < kmin; i++) {
        if (!(s.v[i] > cut) || s.v[i] == 0.0) continue;
        rank++;
        double coef = fs_vdot(r, fs_mcol(r, &U, i), b) / s.v[i];
        y = fs_vmad(c, y, fs_mcol(c, &V, i), coef);
    }
    if (x) *x = y;
    if (residual) *residual = fs_vnorm(r, fs_vsub(r, fs_mvmul(r, c, a, y), b));
    if (st != FS_MATH_OK) return st;
    return rank < c ? FS_MATH_RANK_DEFICIENT : FS_MATH_OK;
}

fs_math_status fs_sym_eig(int n, const fs_mat *a, fs_vec *w, fs_mat *v)
{
    if (!math__dim_ok(n) || !a) return FS_MATH_BAD_DIM;
    fs_mat A = fs_mzero(), V = fs_mident(n);
    /* Symmetrize so a slightly asymmetric input (rounding) still gives an orthogonal V. */
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) A.m[i][j] = 0.5 * (a->m[i][j] + a->m[j][i]);
    fs_math_status st = FS_MATH_NO_CONVERGE;
    double scale = fs_mfrobenius(n, n, &A);
    for (int sweep = 0; sweep < MATH__JACOBI_SWEEPS; sweep++) {
        double off = 0.0;
        for (int p = 0; p < n; p++)
            for (int q = p + 1; q < n; q++) off += A.m[p][q] * A.m[p][q];
        if (sqrt(off) <= DBL_EPSILON * 0.25 * scale || off == 0.0) {
            st = FS_MATH_OK;
            break;
        }
        for (int p = 0; p < n - 1; p++)
            for (int q = p + 1; q < n; q++) {
                double apq = A.m[p][q];
                if (apq == 0.0) continue;
                /* Golub-Van Loan sym.schur2: the smaller of the two rotation angles. */
                double tau = (A.m[q][q] - A.m[p][p]) / (2.0 * apq);
                double t = (tau >= 0 ? 1.0 : -1.0) / (fabs(tau) + sqrt(1.0 + tau * tau));
                double cs = 1.0 / sqrt(1.0 + t * t), sn = t * cs;
                for (int k = 0; k < n; k++) { /* A <- A J */
                    double x = A.m[k][p], y = A.m[k][q];
                    A.m[k][p] = cs * x - sn * y;
                    A.m[k][q] = sn * x + cs * y;
                }
                for (int k = 0; k < n; k++) { /* A <- J^T A */
                    double x = A.m[p][k], y = A.m[q][k];
                    A.m[p][k] = cs * x - sn * y;
                    A.m[q][k] = sn * x + cs * y;
                }
                A.m[p][q] = A.m[q][p] = 0.0;
                for (int k = 0; k < n; k++) {
                    double x = V.m[k][p], y = V.m[k][q];
                    V.m[k][p] = cs * x - sn * y;
                    V.m[k][q] = sn * x + cs * y;
                }
            }
    }
    double ev[FS_NMAX];
    for (int i = 0; i < n; i++) ev[i] = A.m[i][i];
    for (int j = 0; j < n; j++) {
        int m = j;
        for (int l = j + 1; l < n; l++)
            if (ev[l] < ev[m]) m = l;
        if (m != j) {
            double t = ev[j];
            ev[j] = ev[m];
            ev[m] = t;
            for (int i = 0; i < n; i++) {
                t = V.m[i][j];
                V.m[i][j] = V.m[i][m];
                V.m[i][m] = t;
            }
        }
    }
    if (w) {
        *w = fs_vzero();
        for (int i = 0; i < n; i++) w->v[i] = ev[i];
    }
    if (v) *v = V;
    return st;
}

/* ---- rotations ---- */
/* R = I + (c-1)(w1 w1^T + w2 w2^T) + s(w2 w1^T - w1 w2^T) for orthonormal w1, w2: the general
 * facet-crossing map (math notes; eq. 5-6 are the special case of a right angle). */
static fs_mat math__rot_frame(int n, fs_vec w1, fs_vec w2, double c, double s)
{
    fs_mat R = fs_mident(n);
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++)
            R.m[i][j] += (c - 1.0) * (w1.v[i] * w1.v[j] + w2.v[i] * w2.v[j]) + s * (w2.v[i] * w1.v[j] - w1.v[i] * w2.v[j]);
    return R;
}

fs_mat fs_rot_plane(int n, fs_vec a, fs_vec b, double angle)
{
    if (!math__dim_ok(n)) return fs_mzero();
    double la = fs_vnorm(n, a), lb = fs_vnorm(n, b);
    if (la == 0.0 || lb == 0.0) return fs_mident(n);
    fs_vec w1 = fs_vscale(n, a, 1.0 / la);
    fs_vec p = fs_vmad(n, b, w1, -fs_vdot(n, b, w1));
    p = fs_vmad(n, p, w1, -fs_vdot(n, p, w1)); /* second pass: p is small when a, b are close */
    double lp = fs_vnorm(n, p);
    if (lp <= FS_MATH_PARALLEL_TOL * lb) return fs_mident(n);
    return math__rot_frame(n, w1, fs_vscale(n, p, 1.0 / lp), cos(angle), sin(angle));
}

fs_mat fs_rot_between(int n, fs_vec v1, fs_vec v2, bool *ok)
{
    if (ok) *ok = math__dim_ok(n);
    if (!math__dim_ok(n)) return fs_mzero();
    fs_vec w1 = fs_vnormalize(n, v1), u2 = fs_vnormalize(n, v2);
    double c = fs_vdot(n, w1, u2);
    fs_vec p = fs_vmad(n, u2, w1, -c);
    p = fs_vmad(n, p, w1, -fs_vdot(n, p, w1));
    double lp = fs_vnorm(n, p);
    /* cos and sin come straight from the decomposition u2 = c w1 + lp w2, so R w1 = u2 exactly
     * up to rounding even for tiny angles, where an angle round trip would lose digits. */
    if (lp == 0.0 || (c < 0.0 && lp <= FS_MATH_PARALLEL_TOL)) {
        if (ok && c < 0.0) *ok = false;
        return fs_mident(n);
    }
    double h = hypot(c, lp);
    return math__rot_frame(n, w1, fs_vscale(n, p, 1.0 / lp), c / h, lp / h);
}

fs_mat fs_reorthonormalize(int n, const fs_mat *a)
{
    if (!math__dim_ok(n) || !a) return fs_mzero();
    fs_mat U, V;
    fs_vec s;
    fs_svd(n, n, a, &U, &s, &V);
    /* Polar factor U V^T is the nearest orthogonal matrix; if it is a reflection, flipping the
     * direction of the smallest singular value gives the nearest rotation (Kabsch's argument). */
    fs_mat vt = fs_mtranspose(n, n, &V);
    fs_mat R = fs_mmul(n, n, n, &U, &vt);
    if (fs_mdet(n, &R) < 0.0) {
        for (int i = 0; i < n; i++) U.m[i][n - 1] = -U.m[i][n - 1];
        R = fs_mmul(n, n, n, &U, &vt);
    }
    return R;
}

fs_mat fs_mexp(int n, const fs_mat *a)
{
    if (!math__dim_ok(n) || !a) return fs_mzero();
    /* Scale so |A/2^k|_1 <= 1/2, where the (6,6) Pade error is below double rounding (Higham). */
    double norm1 = 0.0;
    for (int j = 0; j < n; j++) {
        double col = 0.0;
        for (int i = 0; i < n; i++) col += fabs(a->m[i][j]);
        norm1 = fmax(norm1, col);
    }
    if (!isfinite(norm1)) return fs_mscale(n, n, a, NAN);
    int k = 0;
    if (norm1 > 0.5) k = (int)ceil(log2(norm1 / 0.5));
    fs_mat X = fs_mscale(n, n, a, ldexp(1.0, -k));
    fs_mat N = fs_mident(n), D = fs_mident(n), P = fs_mident(n);
    double coef = 1.0;
    const int q = 6;
    for (int j = 1; j <= q; j++) {
        coef *= (double)(q - j + 1) / (double)(j * (2 * q - j + 1));
        P = fs_mmul(n, n, n, &P, &X);
        fs_mat t = fs_mscale(n, n, &P, coef);
        N = fs_madd(n, n, &N, &t);
        if (j & 1) D = fs_msub(n, n, &D, &t);
        else D = fs_madd(n, n, &D, &t);
    }
    /* D = N(-X) is well conditioned after scaling, so LU with partial pivoting is safe. */
    int piv[FS_NMAX];
    fs_mat lu = D;
    math__lu(n, lu.m, piv, 0.0, NULL);
    fs_mat F = fs_mzero();
    for (int j = 0; j < n; j++) {
        double col[FS_NMAX];
        for (int i = 0; i < n; i++) col[i] = N.m[i][j];
        math__lu_solve(n, lu.m, piv, col);
        for (int i = 0; i < n; i++) F.m[i][j] = col[i];
    }
    for (int i = 0; i < k; i++) F = fs_mmul(n, n, n, &F, &F);
    return F;
}

/* ---- fitting ---- */
double fs_procrustes(int d, int count, const fs_vec *src, const fs_vec *dst, bool allow_reflection,
                     fs_mat *q, fs_vec *t)
{
    if (!math__dim_ok(d) || count < 0 || (count > 0 && (!src || !dst))) {
        if (q) *q = fs_mzero();
        if (t) *t = fs_vzero();
        return INFINITY;
    }
    fs_vec cs = fs_vzero(), cd = fs_vzero();
    for (int i = 0; i < count; i++) {
        cs = fs_vadd(d, cs, src[i]);
        cd = fs_vadd(d, cd, dst[i]);
    }
    if (count > 0) {
        cs = fs_vscale(d, cs, 1.0 / count);
        cd = fs_vscale(d, cd, 1.0 / count);
    }
    /* H = sum (src_i - cs)(dst_i - cd)^T; with H = U S V^T the best Q is V U^T (Kabsch). */
    fs_mat H = fs_mzero();
    for (int i = 0; i < count; i++) {
        fs_vec a = fs_vsub(d, src[i], cs), b = fs_vsub(d, dst[i], cd);
        for (int r = 0; r < d; r++)
            for (int c = 0; c < d; c++) H.m[r][c] += a.v[r] * b.v[c];
    }
    fs_mat U, V;
    fs_vec s;
    fs_svd(d, d, &H, &U, &s, &V);
    fs_mat ut = fs_mtranspose(d, d, &U);
    fs_mat Q = fs_mmul(d, d, d, &V, &ut);
    if (!allow_reflection && fs_mdet(d, &Q) < 0.0) {
        /* The constrained optimum flips the axis of the smallest singular value of H. */
        for (int i = 0; i < d; i++) V.m[i][d - 1] = -V.m[i][d - 1];
        Q = fs_mmul(d, d, d, &V, &ut);
    }
    fs_vec tt = fs_vsub(d, cd, fs_mvmul(d, d, &Q, cs));
    double worst = 0.0;
    for (int i = 0; i < count; i++) {
        fs_vec e = fs_vsub(d, fs_vadd(d, fs_mvmul(d, d, &Q, src[i]), tt), dst[i]);
        worst = fmax(worst, fs_vnorm(d, e));
    }
    if (q) *q = Q;
    if (t) *t = tt;
    return worst;
}
