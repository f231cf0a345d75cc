/* test_math.c - unit tests of engine/math against closed forms and invariants, n = 2..8, with
 * deterministic random inputs. Covers eq. 7 (and the misprint of eq. 2), the general facet-crossing
 * rotation (math notes; eq. 5-6), eq. 1 as a singular least-squares system, and the fitting tools. */
#include "fs_math.h"
#include "fs_test.h"

#include <stdbool.h>

#define FS_PI 3.14159265358979323846

static unsigned long long seed = 0x9e3779b97f4a7c15ULL;

static double rnd(void) { return 2.0 * fs_test_rand(&seed) - 1.0; }

static fs_vec rand_vec(int n)
{
    fs_vec v = fs_vzero();
    for (int i = 0; i < n; i++) v.v[i] = rnd();
    return v;
}

static fs_mat rand_mat(int r, int c)
{
    fs_mat a = fs_mzero();
    for (int i = 0; i < r; i++)
        for (int j = 0; j < c; j++) a.m[i][j] = rnd();
    return a;
}

static double max_diff(int r, int c, const fs_mat *a, const fs_mat *b)
{
    double e = 0.0;
    for (int i = 0; i < r; i++)
        for (int j = 0; j < c; j++) e = fmax(e, fabs(a->m[i][j] - b->m[i][j]));
    return e;
}

static double vmax_diff(int n, fs_vec a, fs_vec b)
{
    double e = 0.0;
    for (int i = 0; i < n; i++) e = fmax(e, fabs(a.v[i] - b.v[i]));
    return e;
}

/* A random rotation in SO(n): Q of a random QR with the sign of one column fixed. */
static fs_mat rand_rotation(int n)
{
    fs_mat a = rand_mat(n, n), q, r;
    fs_qr(n, n, &a, &q, &r);
    if (fs_mdet(n, &q) < 0)
        for (int i = 0; i < n; i++) q.m[i][0] = -q.m[i][0];
    return q;
}

/* det[x; v_1; ...; v_{n-1}] built explicitly: the defining property of the header's convention. */
static double det_rows(int n, fs_vec x, const fs_vec *v)
{
    fs_mat m = fs_mzero();
    for (int j = 0; j < n; j++) m.m[0][j] = x.v[j];
    for (int i = 0; i < n - 1; i++)
        for (int j = 0; j < n; j++) m.m[i + 1][j] = v[i].v[j];
    return fs_mdet(n, &m);
}

static void test_vectors(void)
{
    fs_vec a = fs_vmake(3, (const double[]){ 3, 4, 0 });
    CHECK_NEAR(fs_vnorm(3, a), 5.0, 1e-15);
    CHECK_NEAR(fs_vnorm(3, fs_vnormalize(3, a)), 1.0, 1e-15);
    CHECK_NEAR(fs_vnorm(3, fs_vnormalize(3, fs_vzero())), 0.0, 0.0);
    CHECK_NEAR(fs_vdist(3, a, fs_vbasis(3, 0)), sqrt(4 + 16), 1e-15);
    CHECK_NEAR(fs_vdot(3, a, fs_vmad(3, a, fs_vbasis(3, 1), 2.0)), 9 + 4 * 6, 1e-15);
    CHECK(fs_vmake(3, (const double[]){ 1, 2, 3 }).v[5] == 0.0); /* unused entries are zeroed */
    fs_vec big = fs_vscale(2, fs_vmake(2, (const double[]){ 3, 4 }), 1e200);
    CHECK_NEAR(fs_vnorm(2, big) / 1e200, 5.0, 1e-14); /* no overflow */
    fs_mat m = rand_mat(3, 5);
    fs_vec x = rand_vec(5), y = rand_vec(3);
    fs_mat mt = fs_mtranspose(3, 5, &m);
    CHECK(vmax_diff(5, fs_mtvmul(3, 5, &m, y), fs_mvmul(5, 3, &mt, y)) < 1e-15);
    CHECK_NEAR(fs_vdot(3, fs_mvmul(3, 5, &m, x), y), fs_vdot(5, x, fs_mtvmul(3, 5, &m, y)), 1e-14);
    fs_mat o = fs_mouter(3, 5, y, x);
    CHECK_NEAR(o.m[2][4], y.v[2] * x.v[4], 0.0);
    CHECK_NEAR(fs_mdet(3, &(fs_mat){ { { 2, 0, 0 }, { 0, 3, 0 }, { 0, 0, 4 } } }), 24.0, 1e-14);
    CHECK_NEAR(fs_mdet(2, &(fs_mat){ { { 0, 1 }, { 1, 0 } } }), -1.0, 0.0);
}

/* Eq. 7 against its definition and invariants for every n. */
static void test_cross(void)
{
    for (int n = 2; n <= FS_NMAX; n++) {
        /* cross(e_1, ..., e_{n-1}) = e_0: the convention pinned on the standard basis. */
        fs_vec e[FS_NMAX];
        for (int i = 0; i < n - 1; i++) e[i] = fs_vbasis(n, i + 1);
        CHECK(vmax_diff(n, fs_vcross(n, e), fs_vbasis(n, 0)) == 0.0);
        for (int trial = 0; trial < 20; trial++) {
            fs_vec v[FS_NMAX];
            for (int i = 0; i < n - 1; i++) v[i] = rand_vec(n);
            fs_vec d = fs_vcross(n, v);
            for (int i = 0; i < n - 1; i++) CHECK(fabs(fs_vdot(n, d, v[i])) < 1e-13);
            /* |d| = (n-1)-volume = sqrt(det Gram). */
            fs_mat g = fs_mzero();
            for (int i = 0; i < n - 1; i++)
                for (int j = 0; j < n - 1; j++) g.m[i][j] = fs_vdot(n, v[i], v[j]);
            double vol = n == 1 ? 1.0 : sqrt(fs_mdet(n - 1, &g));
            CHECK_NEAR(fs_vnorm(n, d), vol, 1e-12 * fmax(1.0, vol));
            /* Handedness: det[d; v_1..v_{n-1}] = |d|^2 > 0. */
            double h = det_rows(n, d, v);
            CHECK(h > 0.0);
            CHECK_NEAR(h, fs_vdot(n, d, d), 1e-12 * fmax(1.0, h));
            fs_vec x = rand_vec(n);
            CHECK_NEAR(fs_vdot(n, d, x), det_rows(n, x, v), 1e-12);
        }
        /* Dependent inputs span no (n-1)-volume. */
        if (n >= 3) {
            fs_vec v[FS_NMAX];
            for (int i = 0; i < n - 1; i++) v[i] = rand_vec(n);
            v[n - 2] = n == 3 ? fs_vscale(n, v[0], 2.0) : fs_vadd(n, v[0], fs_vscale(n, v[1], 2.0));
            CHECK(fs_vnorm(n, fs_vcross(n, v)) < 1e-13);
        }
    }
    /* n = 2: the single input rotated by -90 degrees. */
    fs_vec v2 = fs_vmake(2, (const double[]){ 3, 5 });
    fs_vec d2 = fs_vcross(2, &v2);
    CHECK_NEAR(d2.v[0], 5.0, 0.0);
    CHECK_NEAR(d2.v[1], -3.0, 0.0);
    /* n = 3: the ordinary cross product. */
    for (int trial = 0; trial < 20; trial++) {
        fs_vec v[2] = { rand_vec(3), rand_vec(3) };
        fs_vec d = fs_vcross(3, v);
        const double *a = v[0].v, *b = v[1].v;
        fs_vec ref = fs_vmake(3, (const double[]){ a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                                                   a[0] * b[1] - a[1] * b[0] });
        CHECK(vmax_diff(3, d, ref) < 1e-15);
    }
    fs_vec xy[2] = { fs_vbasis(3, 0), fs_vbasis(3, 1) };
    CHECK(vmax_diff(3, fs_vcross(3, xy), fs_vbasis(3, 2)) == 0.0);
}

static double det3(double a0, double a1, double a2, double b0, double b1, double b2,
                   double c0, double c1, double c2)
{
    return a0 * (b1 * c2 - b2 * c1) - a1 * (b0 * c2 - b2 * c0) + a2 * (b0 * c1 - b1 * c0);
}

/* Eq. 2 exactly as printed: cyclic column orders (y z w), (z w x), (w x y), (x y z). */
static fs_vec cross4_printed(fs_vec a, fs_vec b, fs_vec c)
{
    const double *A = a.v, *B = b.v, *C = c.v;
    fs_vec d = fs_vzero();
    d.v[0] = det3(A[1], A[2], A[3], B[1], B[2], B[3], C[1], C[2], C[3]);
    d.v[1] = det3(A[2], A[3], A[0], B[2], B[3], B[0], C[2], C[3], C[0]);
    d.v[2] = det3(A[3], A[0], A[1], B[3], B[0], B[1], C[3], C[0], C[1]);
    d.v[3] = det3(A[0], A[1], A[2], B[0], B[1], B[2], C[0], C[1], C[2]);
    return d;
}

static void test_cross_eq2_misprint(void)
{
    double worst_printed = 0.0;
    for (int trial = 0; trial < 20; trial++) {
        fs_vec v[3] = { rand_vec(4), rand_vec(4), rand_vec(4) };
        fs_vec p = cross4_printed(v[0], v[1], v[2]);
        fs_vec d = fs_vcross(4, v);
        for (int i = 0; i < 3; i++) {
            worst_printed = fmax(worst_printed, fabs(fs_vdot(4, p, v[i])));
            CHECK(fabs(fs_vdot(4, d, v[i])) < 1e-13);
        }
        /* The two differ exactly in the signs of d_y and d_w. */
        CHECK_NEAR(d.v[0], p.v[0], 1e-14);
        CHECK_NEAR(d.v[1], -p.v[1], 1e-14);
        CHECK_NEAR(d.v[2], p.v[2], 1e-14);
        CHECK_NEAR(d.v[3], -p.v[3], 1e-14);
    }
    CHECK(worst_printed > 0.1); /* the printed formula is far from orthogonal */
}

static void test_gram_schmidt(void)
{
    for (int n = 2; n <= FS_NMAX; n++) {
        fs_vec v[FS_NMAX];
        int k = n;
        for (int i = 0; i < k; i++) v[i] = rand_vec(n);
        v[1] = fs_vscale(n, v[0], -3.0); /* dependent on v[0] */
        int rank = fs_gram_schmidt(n, k, v, 1e-10);
        CHECK_EQ_INT(rank, n - 1);
        CHECK(fs_vnorm(n, v[1]) == 0.0);
        for (int i = 0; i < k; i++) {
            if (i == 1) continue;
            CHECK_NEAR(fs_vnorm(n, v[i]), 1.0, 1e-14);
            for (int j = 0; j < i; j++) CHECK(fabs(fs_vdot(n, v[i], v[j])) < 1e-14);
        }
    }
    /* Nearly parallel inputs: the second pass keeps orthogonality at rounding level. */
    fs_vec w[2] = { fs_vmake(3, (const double[]){ 1, 0, 0 }), fs_vmake(3, (const double[]){ 1, 1e-9, 1e-9 }) };
    CHECK_EQ_INT(fs_gram_schmidt(3, 2, w, 1e-14), 2);
    CHECK(fabs(fs_vdot(3, w[0], w[1])) < 1e-15);
}

static void test_qr(void)
{
    const int shapes[][2] = { { 1, 1 }, { 2, 2 }, { 3, 2 }, { 4, 4 }, { 5, 3 }, { 8, 8 }, { 8, 1 }, { 7, 5 } };
    for (unsigned s = 0; s < sizeof shapes / sizeof shapes[0]; s++) {
        int r = shapes[s][0], c = shapes[s][1];
        fs_mat a = rand_mat(r, c), q, rr;
        CHECK_EQ_INT(fs_qr(r, c, &a, &q, &rr), FS_MATH_OK);
        CHECK(fs_morth_error(r, &q) < 1e-14);
        for (int i = 0; i < r; i++)
            for (int j = 0; j < c && j < i; j++) CHECK(rr.m[i][j] == 0.0);
        fs_mat qr = fs_mmul(r, r, c, &q, &rr);
        CHECK(max_diff(r, c, &qr, &a) < 1e-14);
    }
    /* Rank-deficient input still factors. */
    fs_mat z = fs_mzero();
    z.m[0][0] = 1;
    z.m[1][0] = 1;
    z.m[0][1] = 2;
    z.m[1][1] = 2;
    z.m[2][2] = 1;
    fs_mat q, rr;
    CHECK_EQ_INT(fs_qr(3, 3, &z, &q, &rr), FS_MATH_OK);
    fs_mat qr = fs_mmul(3, 3, 3, &q, &rr);
    CHECK(max_diff(3, 3, &qr, &z) < 1e-15);
    CHECK(fs_morth_error(3, &q) < 1e-15);
    fs_mat wide = rand_mat(2, 3);
    CHECK_EQ_INT(fs_qr(2, 3, &wide, &q, &rr), FS_MATH_BAD_DIM);
}

static void test_solve(void)
{
    for (int n = 1; n <= FS_NMAX; n++)
        for (int trial = 0; trial < 10; trial++) {
            fs_mat a = rand_mat(n, n);
            fs_vec x = rand_vec(n), got;
            fs_vec b = fs_mvmul(n, n, &a, x);
            CHECK_EQ_INT(fs_solve(n, &a, b, &got), FS_MATH_OK);
            CHECK(vmax_diff(n, got, x) < 1e-10);
        }
    /* Needs pivoting: a zero leading entry. */
    fs_mat p = { { { 0, 1 }, { 1, 0 } } };
    fs_vec x;
    CHECK_EQ_INT(fs_solve(2, &p, fs_vmake(2, (const double[]){ 2, 3 }), &x), FS_MATH_OK);
    CHECK_NEAR(x.v[0], 3.0, 0.0);
    CHECK_NEAR(x.v[1], 2.0, 0.0);
    fs_mat sing = { { { 1, 2, 3 }, { 2, 4, 6 }, { 1, 0, 1 } } };
    CHECK_EQ_INT(fs_solve(3, &sing, fs_vbasis(3, 0), &x), FS_MATH_SINGULAR);
    fs_mat zero = fs_mzero();
    CHECK_EQ_INT(fs_solve(3, &zero, fs_vbasis(3, 0), &x), FS_MATH_SINGULAR);
    CHECK_EQ_INT(fs_solve(9, &zero, fs_vbasis(3, 0), &x), FS_MATH_BAD_DIM);
    CHECK_EQ_INT(fs_solve(0, &zero, fs_vbasis(3, 0), &x), FS_MATH_BAD_DIM);
}

static void check_svd(int r, int c, const fs_mat *a, double tol)
{
    fs_mat u, v;
    fs_vec s;
    CHECK_EQ_INT(fs_svd(r, c, a, &u, &s, &v), FS_MATH_OK);
    CHECK(fs_morth_error(r, &u) < 1e-14);
    CHECK(fs_morth_error(c, &v) < 1e-14);
    int k = r < c ? r : c;
    for (int i = 0; i < k; i++) {
        CHECK(s.v[i] >= 0.0);
        if (i > 0) CHECK(s.v[i] <= s.v[i - 1]);
    }
    fs_mat us = fs_mzero();
    for (int i = 0; i < r; i++)
        for (int j = 0; j < k; j++) us.m[i][j] = u.m[i][j] * s.v[j];
    fs_mat vt = fs_mtranspose(c, c, &v);
    fs_mat rec = fs_mmul(r, k, c, &us, &vt);
    CHECK(max_diff(r, c, &rec, a) <= tol);
}

static void test_svd(void)
{
    const int shapes[][2] = { { 1, 1 }, { 2, 2 }, { 3, 3 }, { 4, 4 }, { 8, 8 }, { 5, 3 }, { 3, 5 }, { 8, 2 }, { 1, 6 }, { 6, 1 } };
    for (unsigned sh = 0; sh < sizeof shapes / sizeof shapes[0]; sh++) {
        int r = shapes[sh][0], c = shapes[sh][1];
        for (int trial = 0; trial < 5; trial++) {
            fs_mat a = rand_mat(r, c);
            check_svd(r, c, &a, 1e-14);
        }
    }
    /* Rank 2 in 6 x 5: the product of 6 x 2 and 2 x 5. */
    fs_mat l = rand_mat(6, 2), rt = rand_mat(2, 5);
    fs_mat lr = fs_mmul(6, 2, 5, &l, &rt);
    check_svd(6, 5, &lr, 1e-14);
    fs_mat u, v;
    fs_vec s;
    fs_svd(6, 5, &lr, &u, &s, &v);
    CHECK(s.v[1] > 1e-3);
    CHECK(s.v[2] < 1e-14);
    /* Known singular values: a permuted, sign-flipped diagonal. */
    fs_mat d = fs_mzero();
    d.m[0][2] = -2.0;
    d.m[1][0] = 5.0;
    d.m[2][1] = 0.5;
    fs_svd(3, 3, &d, &u, &s, &v);
    CHECK_NEAR(s.v[0], 5.0, 1e-15);
    CHECK_NEAR(s.v[1], 2.0, 1e-15);
    CHECK_NEAR(s.v[2], 0.5, 1e-15);
    /* Zero matrix: s = 0 and U, V are still complete orthonormal bases. */
    fs_mat z = fs_mzero();
    check_svd(4, 3, &z, 0.0);
    /* Singular values equal those of a random orthogonal times a known diagonal. */
    fs_mat q1 = rand_rotation(5), q2 = rand_rotation(5), dg = fs_mzero();
    const double sv[5] = { 9, 4, 4, 1e-3, 0 };
    for (int i = 0; i < 5; i++) dg.m[i][i] = sv[i];
    fs_mat t = fs_mmul(5, 5, 5, &q1, &dg);
    fs_mat q2t = fs_mtranspose(5, 5, &q2);
    fs_mat a = fs_mmul(5, 5, 5, &t, &q2t);
    check_svd(5, 5, &a, 1e-14);
    fs_svd(5, 5, &a, &u, &s, &v);
    for (int i = 0; i < 5; i++) CHECK_NEAR(s.v[i], sv[i], 1e-14);
    CHECK_EQ_INT(fs_svd(0, 3, &a, &u, &s, &v), FS_MATH_BAD_DIM);
    CHECK_EQ_INT(fs_svd(3, 9, &a, &u, &s, &v), FS_MATH_BAD_DIM);
}

/* Min-norm least squares is characterized by A^T (A x - b) = 0 and x orthogonal to null(A). */
static void test_lstsq(void)
{
    /* Full-rank overdetermined: matches the normal equations. */
    for (int trial = 0; trial < 10; trial++) {
        int r = 7, c = 4;
        fs_mat a = rand_mat(r, c);
        fs_vec b = rand_vec(r), x, xn;
        double res;
        CHECK_EQ_INT(fs_lstsq(r, c, &a, b, 0.0, &x, &res), FS_MATH_OK);
        fs_mat at = fs_mtranspose(r, c, &a);
        fs_mat ata = fs_mmul(c, r, c, &at, &a);
        fs_solve(c, &ata, fs_mvmul(c, r, &at, b), &xn);
        CHECK(vmax_diff(c, x, xn) < 1e-12);
        CHECK_NEAR(res, fs_vnorm(r, fs_vsub(r, fs_mvmul(r, c, &a, x), b)), 1e-15);
    }
    /* Consistent square system: exact solve. */
    fs_mat a = rand_mat(5, 5);
    fs_vec xt = rand_vec(5), x;
    double res;
    CHECK_EQ_INT(fs_lstsq(5, 5, &a, fs_mvmul(5, 5, &a, xt), -1.0, &x, &res), FS_MATH_OK);
    CHECK(vmax_diff(5, x, xt) < 1e-12);
    CHECK(res < 1e-13);
    /* Closed form: diag(2, 0) x = (4, 3) -> x = (2, 0), residual 3. */
    fs_mat dg = { { { 2, 0 }, { 0, 0 } } };
    CHECK_EQ_INT(fs_lstsq(2, 2, &dg, fs_vmake(2, (const double[]){ 4, 3 }), 0.0, &x, &res),
                 FS_MATH_RANK_DEFICIENT);
    CHECK_NEAR(x.v[0], 2.0, 1e-15);
    CHECK_NEAR(x.v[1], 0.0, 1e-15);
    CHECK_NEAR(res, 3.0, 1e-15);

    /* Eq. 1 with r parallel to n: p0 + alpha (p1 - p0) + beta n = s + gamma r, unknowns
     * (alpha, beta, gamma), columns (p1 - p0, n, -r). With r = n the null space is (0, 1, 1). */
    fs_vec p0 = fs_vmake(3, (const double[]){ 0, 0, 0 }), p1 = fs_vmake(3, (const double[]){ 2, 0, 0 });
    fs_vec nrm = fs_vmake(3, (const double[]){ 0, 0, 1 });
    fs_vec sp = fs_vmake(3, (const double[]){ 0.5, 0.3, 2.0 });
    fs_mat m = fs_mzero();
    fs_mset_col(3, &m, 0, fs_vsub(3, p1, p0));
    fs_mset_col(3, &m, 1, nrm);
    fs_mset_col(3, &m, 2, fs_vscale(3, nrm, -1.0));
    fs_vec rhs = fs_vsub(3, sp, p0);
    CHECK_EQ_INT(fs_lstsq(3, 3, &m, rhs, 0.0, &x, &res), FS_MATH_RANK_DEFICIENT);
    /* Closed form: alpha = 0.25, beta - gamma = 2 with beta = -gamma (min norm) -> (0.25, 1, -1);
     * the y offset 0.3 is unreachable, so the residual is 0.3. */
    CHECK_NEAR(x.v[0], 0.25, 1e-14);
    CHECK_NEAR(x.v[1], 1.0, 1e-14);
    CHECK_NEAR(x.v[2], -1.0, 1e-14);
    CHECK_NEAR(res, 0.3, 1e-14);
    /* Same in 4D with random geometry: check the characterization instead of the numbers. */
    for (int trial = 0; trial < 10; trial++) {
        fs_vec e = rand_vec(4), nn = fs_vnormalize(4, rand_vec(4)), b = rand_vec(4);
        fs_mat m4 = fs_mzero();
        fs_mset_col(4, &m4, 0, e);
        fs_mset_col(4, &m4, 1, nn);
        fs_mset_col(4, &m4, 2, fs_vscale(4, nn, -1.0));
        CHECK_EQ_INT(fs_lstsq(4, 3, &m4, b, 0.0, &x, &res), FS_MATH_RANK_DEFICIENT);
        fs_vec g = fs_mtvmul(4, 3, &m4, fs_vsub(4, fs_mvmul(4, 3, &m4, x), b));
        CHECK(fs_vnorm(3, g) < 1e-13);
        CHECK(fabs(x.v[1] + x.v[2]) < 1e-13); /* x . (0, 1, 1) = 0 */
    }
    /* Wide system: always RANK_DEFICIENT (rank < columns); min-norm x = A^T (A A^T)^-1 b. */
    fs_mat w = rand_mat(3, 6);
    fs_vec bw = rand_vec(3), yw;
    CHECK_EQ_INT(fs_lstsq(3, 6, &w, bw, 0.0, &x, &res), FS_MATH_RANK_DEFICIENT);
    fs_mat wt = fs_mtranspose(3, 6, &w);
    fs_mat wwt = fs_mmul(3, 6, 3, &w, &wt);
    fs_solve(3, &wwt, bw, &yw);
    CHECK(vmax_diff(6, x, fs_mvmul(6, 3, &wt, yw)) < 1e-12);
    CHECK(res < 1e-13);
    /* All-zero matrix: x = 0. */
    fs_mat z = fs_mzero();
    CHECK_EQ_INT(fs_lstsq(3, 2, &z, bw, 0.0, &x, &res), FS_MATH_RANK_DEFICIENT);
    CHECK(fs_vnorm(2, x) == 0.0);
    CHECK_NEAR(res, fs_vnorm(3, bw), 1e-15);
}

static void test_sym_eig(void)
{
    fs_mat a = { { { 2, 1 }, { 1, 2 } } }, v;
    fs_vec w;
    CHECK_EQ_INT(fs_sym_eig(2, &a, &w, &v), FS_MATH_OK);
    CHECK_NEAR(w.v[0], 1.0, 1e-15);
    CHECK_NEAR(w.v[1], 3.0, 1e-15);
    CHECK_NEAR(fabs(v.m[0][1]), sqrt(0.5), 1e-15);
    /* Tridiagonal (1-D Laplacian) of size n: eigenvalues 2 - 2 cos(k pi / (n + 1)). */
    for (int n = 2; n <= FS_NMAX; n++) {
        fs_mat t = fs_mzero();
        for (int i = 0; i < n; i++) {
            t.m[i][i] = 2.0;
            if (i + 1 < n) t.m[i][i + 1] = t.m[i + 1][i] = -1.0;
        }
        CHECK_EQ_INT(fs_sym_eig(n, &t, &w, &v), FS_MATH_OK);
        for (int k = 1; k <= n; k++) CHECK_NEAR(w.v[k - 1], 2.0 - 2.0 * cos(k * FS_PI / (n + 1)), 1e-14);
        CHECK(fs_morth_error(n, &v) < 1e-14);
    }
    /* Q diag(w) Q^T with a repeated and a negative eigenvalue. */
    for (int n = 3; n <= FS_NMAX; n++) {
        fs_mat q = rand_rotation(n), d = fs_mzero();
        double ev[FS_NMAX];
        for (int i = 0; i < n; i++) ev[i] = (double)i - 1.0;
        ev[2] = ev[1];
        for (int i = 0; i < n; i++) d.m[i][i] = ev[i];
        fs_mat qd = fs_mmul(n, n, n, &q, &d), qt = fs_mtranspose(n, n, &q);
        fs_mat s = fs_mmul(n, n, n, &qd, &qt);
        CHECK_EQ_INT(fs_sym_eig(n, &s, &w, &v), FS_MATH_OK);
        for (int i = 0; i < n; i++) CHECK_NEAR(w.v[i], ev[i], 1e-13);
        CHECK(fs_morth_error(n, &v) < 1e-14);
        fs_mat av = fs_mmul(n, n, n, &s, &v);
        for (int j = 0; j < n; j++)
            for (int i = 0; i < n; i++) CHECK_NEAR(av.m[i][j], v.m[i][j] * w.v[j], 1e-13);
    }
}

static bool is_rotation(int n, const fs_mat *r, double tol)
{
    return fs_morth_error(n, r) < tol && fabs(fs_mdet(n, r) - 1.0) < tol;
}

static void test_rotations(void)
{
    const double angles_deg[3] = { 90.0, 45.0, 135.0 };
    for (int n = 2; n <= FS_NMAX; n++)
        for (int ai = 0; ai < 3; ai++)
            for (int trial = 0; trial < 5; trial++) {
                double th = angles_deg[ai] * FS_PI / 180.0;
                fs_vec basis[FS_NMAX];
                for (int i = 0; i < n; i++) basis[i] = rand_vec(n);
                CHECK_EQ_INT(fs_gram_schmidt(n, n, basis, 1e-12), n);
                fs_vec v1 = basis[0], w = basis[1];
                fs_vec v2 = fs_vadd(n, fs_vscale(n, v1, cos(th)), fs_vscale(n, w, sin(th)));
                bool ok = false;
                fs_mat r = fs_rot_between(n, v1, v2, &ok);
                CHECK(ok);
                CHECK(is_rotation(n, &r, 1e-14));
                CHECK(vmax_diff(n, fs_mvmul(n, n, &r, v1), v2) < 1e-15 * 4);
                for (int i = 2; i < n; i++) /* the orthogonal complement is fixed */
                    CHECK(vmax_diff(n, fs_mvmul(n, n, &r, basis[i]), basis[i]) < 1e-15 * 4);
                /* rot_plane by the same angle is the same map; a then -a is the identity. */
                fs_mat rp = fs_rot_plane(n, fs_vscale(n, v1, 3.0), fs_vadd(n, v2, fs_vscale(n, v1, 0.7)), th);
                CHECK(max_diff(n, n, &rp, &r) < 1e-14);
                fs_mat rm = fs_rot_plane(n, v1, v2, -th);
                fs_mat id = fs_mmul(n, n, n, &rp, &rm), eye = fs_mident(n);
                CHECK(max_diff(n, n, &id, &eye) < 1e-14);
                /* Angles add in one plane. */
                fs_mat ra = fs_rot_plane(n, v1, w, 0.3), rb = fs_rot_plane(n, v1, w, th);
                fs_mat rab = fs_mmul(n, n, n, &ra, &rb), rs = fs_rot_plane(n, v1, w, th + 0.3);
                CHECK(max_diff(n, n, &rab, &rs) < 1e-14);
            }
    /* The math notes' 45-degree door, where the printed eq. 5-6 go wrong: v1 must go to v2. */
    fs_vec v1 = fs_vbasis(3, 0), v2 = fs_vmake(3, (const double[]){ sqrt(0.5), sqrt(0.5), 0 });
    fs_mat r = fs_rot_between(3, v1, v2, NULL);
    CHECK(vmax_diff(3, fs_mvmul(3, 3, &r, v1), v2) < 1e-15);
    CHECK(vmax_diff(3, fs_mvmul(3, 3, &r, fs_vbasis(3, 2)), fs_vbasis(3, 2)) == 0.0);
    /* Degenerate cases. */
    bool ok = true;
    fs_mat eye4 = fs_mident(4);
    r = fs_rot_between(4, fs_vbasis(4, 1), fs_vscale(4, fs_vbasis(4, 1), -1.0), &ok);
    CHECK(!ok);
    CHECK(max_diff(4, 4, &r, &eye4) == 0.0);
    r = fs_rot_between(4, fs_vbasis(4, 1), fs_vbasis(4, 1), &ok);
    CHECK(ok);
    CHECK(max_diff(4, 4, &r, &eye4) == 0.0);
    r = fs_rot_plane(4, fs_vbasis(4, 1), fs_vscale(4, fs_vbasis(4, 1), 2.0), 1.0);
    CHECK(max_diff(4, 4, &r, &eye4) == 0.0);
    /* A tiny angle is still exact: v1 -> v2 with no angle round trip. */
    fs_vec t2 = fs_vnormalize(5, fs_vadd(5, fs_vbasis(5, 0), fs_vscale(5, fs_vbasis(5, 3), 1e-9)));
    r = fs_rot_between(5, fs_vbasis(5, 0), t2, &ok);
    CHECK(ok);
    CHECK(vmax_diff(5, fs_mvmul(5, 5, &r, fs_vbasis(5, 0)), t2) < 1e-16);
}

static void test_mexp(void)
{
    fs_mat eye = fs_mident(4), z = fs_mzero();
    fs_mat e0 = fs_mexp(4, &z);
    CHECK(max_diff(4, 4, &e0, &eye) == 0.0);
    /* Diagonal: entrywise exp; nilpotent: I + N. */
    fs_mat d = fs_mzero();
    d.m[0][0] = 1.0;
    d.m[1][1] = -2.0;
    d.m[2][2] = 3.5;
    fs_mat ed = fs_mexp(3, &d);
    CHECK_NEAR(ed.m[0][0], exp(1.0), 1e-15 * exp(1.0) * 4);
    CHECK_NEAR(ed.m[1][1], exp(-2.0), 1e-15);
    CHECK_NEAR(ed.m[2][2], exp(3.5), 1e-15 * exp(3.5) * 8);
    CHECK(fabs(ed.m[0][1]) == 0.0);
    fs_mat nil = { { { 0, 1 }, { 0, 0 } } };
    fs_mat en = fs_mexp(2, &nil);
    CHECK_NEAR(en.m[0][0], 1.0, 1e-15);
    CHECK_NEAR(en.m[0][1], 1.0, 1e-15);
    CHECK_NEAR(en.m[1][0], 0.0, 1e-15);
    /* A skew matrix exponentiates into SO(n); a plane generator gives the closed-form rotation. */
    for (int n = 2; n <= FS_NMAX; n++) {
        for (int trial = 0; trial < 5; trial++) {
            fs_mat s = fs_mzero();
            double scale = trial == 4 ? 6.0 : 1.0; /* one large norm to exercise the squaring */
            for (int i = 0; i < n; i++)
                for (int j = i + 1; j < n; j++) {
                    s.m[i][j] = scale * rnd();
                    s.m[j][i] = -s.m[i][j];
                }
            fs_mat r = fs_mexp(n, &s);
            CHECK(is_rotation(n, &r, 1e-13));
            /* exp(S) exp(-S) = I */
            fs_mat ms = fs_mscale(n, n, &s, -1.0);
            fs_mat ri = fs_mexp(n, &ms);
            fs_mat p = fs_mmul(n, n, n, &r, &ri), id = fs_mident(n);
            CHECK(max_diff(n, n, &p, &id) < 1e-13);
        }
        fs_vec b[2] = { rand_vec(n), rand_vec(n) };
        fs_gram_schmidt(n, 2, b, 1e-12);
        for (int k = 0; k < 3; k++) {
            double th = (k == 0) ? 0.7 : (k == 1 ? FS_PI / 2 : 3.0);
            fs_mat g1 = fs_mouter(n, n, b[1], b[0]), g2 = fs_mouter(n, n, b[0], b[1]);
            fs_mat g = fs_msub(n, n, &g1, &g2); /* g b0 = b1 */
            fs_mat gs = fs_mscale(n, n, &g, th);
            fs_mat e = fs_mexp(n, &gs), r = fs_rot_plane(n, b[0], b[1], th);
            CHECK(max_diff(n, n, &e, &r) < 1e-14);
        }
    }
}

static void test_reorthonormalize(void)
{
    for (int n = 2; n <= FS_NMAX; n++)
        for (int trial = 0; trial < 5; trial++) {
            fs_mat r = rand_rotation(n), noise = rand_mat(n, n);
            fs_mat nz = fs_mscale(n, n, &noise, 1e-6);
            fs_mat p = fs_madd(n, n, &r, &nz);
            fs_mat o = fs_reorthonormalize(n, &p);
            CHECK(fs_morth_error(n, &o) < 1e-14);
            CHECK_NEAR(fs_mdet(n, &o), 1.0, 1e-14);
            CHECK(max_diff(n, n, &o, &r) < 1e-5);
            /* An exact rotation is a fixed point. */
            fs_mat o2 = fs_reorthonormalize(n, &r);
            CHECK(max_diff(n, n, &o2, &r) < 1e-14);
        }
    /* det < 0: no rotation is near; the nearest one reverses the weakest singular direction.
     * diag(-1, 2, 3) has polar factor diag(-1, 1, 1) (a reflection); the flip along e_0, its
     * smallest singular value, gives the identity. */
    fs_mat a = fs_mzero();
    a.m[0][0] = -1;
    a.m[1][1] = 2;
    a.m[2][2] = 3;
    fs_mat o = fs_reorthonormalize(3, &a), eye = fs_mident(3);
    CHECK(max_diff(3, 3, &o, &eye) < 1e-15);
    /* A perturbed reflection in 5D: still lands in SO(n). */
    fs_mat r = rand_rotation(5), noise = rand_mat(5, 5);
    for (int i = 0; i < 5; i++) r.m[i][2] = -r.m[i][2];
    fs_mat nz = fs_mscale(5, 5, &noise, 1e-3);
    fs_mat p = fs_madd(5, 5, &r, &nz);
    o = fs_reorthonormalize(5, &p);
    CHECK(fs_morth_error(5, &o) < 1e-14);
    CHECK_NEAR(fs_mdet(5, &o), 1.0, 1e-14);
    /* Rank-deficient input: still a rotation. */
    fs_mat sing = { { { 1, 0, 0 }, { 0, 1, 0 }, { 0, 0, 0 } } };
    o = fs_reorthonormalize(3, &sing);
    CHECK(is_rotation(3, &o, 1e-14));
    CHECK(max_diff(3, 3, &o, &eye) < 1e-15);
}

static void test_procrustes(void)
{
    for (int d = 2; d <= FS_NMAX; d++)
        for (int trial = 0; trial < 5; trial++) {
            int count = d + 3;
            fs_mat q = rand_rotation(d), qg;
            fs_vec t = rand_vec(d), tg, src[FS_NMAX + 3], dst[FS_NMAX + 3];
            for (int i = 0; i < count; i++) {
                src[i] = rand_vec(d);
                dst[i] = fs_vadd(d, fs_mvmul(d, d, &q, src[i]), t);
            }
            double res = fs_procrustes(d, count, src, dst, false, &qg, &tg);
            CHECK(res < 1e-12);
            CHECK(max_diff(d, d, &qg, &q) < 1e-12);
            CHECK(vmax_diff(d, tg, t) < 1e-12);
            /* A reflection: found only when allowed. */
            fs_mat f = q;
            for (int i = 0; i < d; i++) f.m[i][0] = -f.m[i][0];
            for (int i = 0; i < count; i++) dst[i] = fs_vadd(d, fs_mvmul(d, d, &f, src[i]), t);
            res = fs_procrustes(d, count, src, dst, true, &qg, &tg);
            CHECK(res < 1e-12);
            CHECK(max_diff(d, d, &qg, &f) < 1e-12);
            res = fs_procrustes(d, count, src, dst, false, &qg, &tg);
            CHECK(res > 0.05);
            CHECK_NEAR(fs_mdet(d, &qg), 1.0, 1e-13);
            /* Non-congruent sets (scaled by 1.5): a large residual. */
            for (int i = 0; i < count; i++)
                dst[i] = fs_vadd(d, fs_mvmul(d, d, &q, fs_vscale(d, src[i], 1.5)), t);
            res = fs_procrustes(d, count, src, dst, false, &qg, &tg);
            CHECK(res > 0.05);
        }
    /* A square facet lying in a hyperplane of R^4 (spans d - 1 dimensions): det = +1 pins Q. */
    fs_mat q = rand_rotation(4), qg;
    fs_vec t = rand_vec(4), tg, src[4], dst[4];
    const double sq[4][2] = { { 0, 0 }, { 1, 0 }, { 1, 1 }, { 0, 1 } };
    for (int i = 0; i < 4; i++) {
        src[i] = fs_vmake(4, (const double[]){ sq[i][0], sq[i][1], 0.3 * sq[i][0] * sq[i][1], 0 });
        dst[i] = fs_vadd(4, fs_mvmul(4, 4, &q, src[i]), t);
    }
    double res = fs_procrustes(4, 4, src, dst, false, &qg, &tg);
    CHECK(res < 1e-12);
    CHECK(max_diff(4, 4, &qg, &q) < 1e-12);
    CHECK(vmax_diff(4, tg, t) < 1e-12);
}

int main(void)
{
    test_vectors();
    test_cross();
    test_cross_eq2_misprint();
    test_gram_schmidt();
    test_qr();
    test_solve();
    test_svd();
    test_lstsq();
    test_sym_eig();
    test_rotations();
    test_mexp();
    test_reorthonormalize();
    test_procrustes();
    return TEST_RESULT();
}
