/* fs_math.h - n-D linear algebra in double precision for foldspace.
 *
 * Rules of this module (after raymath):
 *  - Dimensions are runtime values n <= FS_NMAX; storage is inline, nothing allocates.
 *  - Vectors are passed and returned by value (fs_vec is 64 bytes); matrices by const pointer in,
 *    returned by value out. Entries past the stated dimension are unspecified unless said otherwise
 *    (functions that build a vector or matrix zero the unused entries).
 *  - Matrices are row-major: A.m[row][col]. A rectangular r x c matrix uses rows 0..r-1, cols 0..c-1.
 *  - Functions that can fail return an fs_math_status and write results through the last arguments.
 */
#ifndef FS_MATH_H
#define FS_MATH_H

#include <stdbool.h>

#define FS_NMAX 8

/* Tolerances (relative). fs_solve reports FS_MATH_SINGULAR when a pivot is below
 * FS_MATH_PIVOT_RTOL * max|A|. fs_lstsq with rcond <= 0 uses FS_MATH_LSTSQ_RCOND. fs_rot_plane treats
 * b as parallel to a when its part orthogonal to a is below FS_MATH_PARALLEL_TOL * |b|. */
#define FS_MATH_PIVOT_RTOL 1e-12
#define FS_MATH_LSTSQ_RCOND 1e-12
#define FS_MATH_PARALLEL_TOL 1e-12

typedef struct fs_vec {
    double v[FS_NMAX];
} fs_vec;
typedef struct fs_mat {
    double m[FS_NMAX][FS_NMAX];
} fs_mat;

typedef enum fs_math_status {
    FS_MATH_OK = 0,
    FS_MATH_SINGULAR,       /* square solve met a pivot below tolerance */
    FS_MATH_RANK_DEFICIENT, /* least squares: rank < columns; the minimum-norm solution was returned */
    FS_MATH_BAD_DIM,        /* a dimension out of [1, FS_NMAX] or inconsistent */
    FS_MATH_NO_CONVERGE     /* an iterative method stopped at its iteration cap */
} fs_math_status;

/* ---- vectors ---- */
fs_vec fs_vzero(void);
fs_vec fs_vbasis(int n, int i);            /* e_i */
fs_vec fs_vmake(int n, const double *src); /* copy n doubles */
fs_vec fs_vadd(int n, fs_vec a, fs_vec b);
fs_vec fs_vsub(int n, fs_vec a, fs_vec b);
fs_vec fs_vscale(int n, fs_vec a, double s);
fs_vec fs_vmad(int n, fs_vec a, fs_vec b, double s); /* a + s*b */
double fs_vdot(int n, fs_vec a, fs_vec b);
double fs_vnorm(int n, fs_vec a);
double fs_vdist(int n, fs_vec a, fs_vec b);
fs_vec fs_vnormalize(int n, fs_vec a); /* zero vector stays zero */

/* Generalized cross product of n-1 vectors in R^n (paper eq. 7, the Hodge star of v1^...^v_{n-1};
 * eq. 2 is misprinted). Convention: the result d satisfies d.x = det[x; v_1; ...; v_{n-1}] for all x
 * (rows), so for n = 3 it is the ordinary v1 x v2. Its norm is the (n-1)-volume of the inputs, and
 * det[d; v_1; ...; v_{n-1}] = |d|^2 >= 0 fixes the handedness. Components: d_k = (-1)^k det(M without
 * column k), M = [v_1; ...; v_{n-1}]. n = 1 gives e_0 (the empty determinant), and v may be NULL. */
fs_vec fs_vcross(int n, const fs_vec *v /* n-1 of them */);

/* ---- matrices ---- */
fs_mat fs_mzero(void);
fs_mat fs_mident(int n);
fs_mat fs_mmul(int r, int k, int c, const fs_mat *a, const fs_mat *b); /* (r x k)(k x c) */
fs_mat fs_mtranspose(int r, int c, const fs_mat *a);                   /* -> c x r */
fs_vec fs_mvmul(int r, int c, const fs_mat *a, fs_vec x);              /* (r x c) x */
fs_vec fs_mtvmul(int r, int c, const fs_mat *a, fs_vec x);             /* A^T x, A is r x c */
fs_mat fs_madd(int r, int c, const fs_mat *a, const fs_mat *b);
fs_mat fs_msub(int r, int c, const fs_mat *a, const fs_mat *b);
fs_mat fs_mscale(int r, int c, const fs_mat *a, double s);
fs_mat fs_mouter(int r, int c, fs_vec a, fs_vec b); /* a b^T, r x c */
fs_vec fs_mrow(int c, const fs_mat *a, int row);
fs_vec fs_mcol(int r, const fs_mat *a, int col);
void fs_mset_col(int r, fs_mat *a, int col, fs_vec v);
double fs_mdet(int n, const fs_mat *a);
double fs_mfrobenius(int r, int c, const fs_mat *a);
/* max |A^T A - I| over entries: how far an n x n matrix is from orthogonal */
double fs_morth_error(int n, const fs_mat *a);

/* ---- factorizations and solves ---- */
/* Modified Gram-Schmidt (twice, for stability) on k vectors in R^n, in place. Vectors that are
 * dependent on earlier ones (norm below tol after projection) are set to zero. Returns the rank. */
int fs_gram_schmidt(int n, int k, fs_vec *v, double tol);

/* Householder QR of an r x c matrix, r >= c: A = Q R with Q r x r orthogonal, R r x c upper triangular. */
fs_math_status fs_qr(int r, int c, const fs_mat *a, fs_mat *q, fs_mat *rr);

/* Square solve A x = b with partial pivoting. FS_MATH_SINGULAR when a pivot is below
 * tol * max|A| (x is then unspecified). */
fs_math_status fs_solve(int n, const fs_mat *a, fs_vec b, fs_vec *x);

/* SVD of an r x c matrix (r, c <= FS_NMAX) by one-sided Jacobi: A = U diag(s) V^T with U r x r
 * (columns past min(r,c) completed to an orthonormal basis), s holding min(r,c) values sorted
 * descending, V c x c. */
fs_math_status fs_svd(int r, int c, const fs_mat *a, fs_mat *u, fs_vec *s, fs_mat *v);

/* Least squares min |A x - b| for an r x c matrix (any shape). In the rank-deficient case
 * (singular values below rcond * s_max) returns the minimum-norm solution and
 * FS_MATH_RANK_DEFICIENT; rcond <= 0 means FS_MATH_LSTSQ_RCOND. "Rank-deficient" is rank < c, so a
 * wide (underdetermined, r < c) system always reports it, with the minimum-norm solution.
 * residual (may be NULL) receives |A x - b|. */
fs_math_status fs_lstsq(int r, int c, const fs_mat *a, fs_vec b, double rcond, fs_vec *x, double *residual);

/* Symmetric eigen-decomposition by cyclic Jacobi: A = V diag(w) V^T, w ascending. */
fs_math_status fs_sym_eig(int n, const fs_mat *a, fs_vec *w, fs_mat *v);

/* ---- rotations ---- */
/* Rotation by `angle` in the plane span(a, b), turning a towards b, identity on the orthogonal
 * complement (general form of eq. 5-6). a and b need not be unit or orthogonal but must be
 * independent; if they are (nearly) parallel the identity is returned. */
fs_mat fs_rot_plane(int n, fs_vec a, fs_vec b, double angle);
/* The rotation that maps unit v1 to unit v2 in their plane (angle = angle(v1, v2)), identity on the
 * complement. v2 = -v1 is ambiguous; the identity is returned and *ok (may be NULL) is false. This is
 * the case when the part of v2 orthogonal to v1 is below FS_MATH_PARALLEL_TOL and v1.v2 < 0. Inputs
 * are normalized first, so non-unit vectors give the rotation between their directions. */
fs_mat fs_rot_between(int n, fs_vec v1, fs_vec v2, bool *ok);
/* Nearest rotation in SO(n) to an almost-orthogonal matrix (polar factor via SVD, det forced +1).
 * If det A < 0 (e.g. a reflection) there is no nearby rotation: the result is the nearest one, which
 * reverses the direction of A's smallest singular vector (so it is far from A). Always orthogonal to
 * rounding with det +1. */
fs_mat fs_reorthonormalize(int n, const fs_mat *a);
/* Matrix exponential (scaling and squaring with a Pade(6) approximant). For antisymmetric input the
 * result is a rotation. */
fs_mat fs_mexp(int n, const fs_mat *a);

/* ---- fitting ---- */
/* Best rigid map dst ~ Q src + t in R^d (d <= FS_NMAX) for `count` point pairs (Kabsch). With
 * allow_reflection false, det Q = +1. Returns the largest |Q src_i + t - dst_i|. If the points span
 * fewer than d-1 dimensions (after centering), Q is not unique on the unspanned directions: add more
 * pairs (e.g. a facet normal as an extra point) to pin it down. */
double fs_procrustes(int d, int count, const fs_vec *src, const fs_vec *dst, bool allow_reflection,
                     fs_mat *q, fs_vec *t);

#endif
