/* test_ref_hit.c - eq. 4 (the n-D hit test of an (m-1)-simplex extruded along the n-m normals) against
 * closed forms: random rays vs a triangle in R^4 and R^5 (m = 3), a segment in R^3 (m = 2, eq. 1), and
 * the singular cases (ray parallel to a normal, ray parallel to the simplex) solved by least squares
 * without NaN. */
#include "ref_worlds.h"

typedef struct frame {
    int n, m, k;
    fs_vec o, t[3], nrm[FS_NMAX];
} frame;

static frame random_frame(int n, int m, unsigned long long *seed)
{
    frame f;
    memset(&f, 0, sizeof f);
    f.n = n;
    f.m = m;
    f.k = n - m;
    fs_mat r = rw_random_rotation(n, seed);
    for (int j = 0; j < m; j++) f.t[j] = fs_mcol(n, &r, j);
    for (int j = 0; j < f.k; j++) f.nrm[j] = fs_mcol(n, &r, m + j);
    for (int i = 0; i < n; i++) f.o.v[i] = 4.0 * fs_test_rand(seed) - 2.0;
    return f;
}

static fs_vec at(const frame *f, const double *x)
{
    fs_vec p = f->o;
    for (int j = 0; j < f->m; j++) p = fs_vmad(f->n, p, f->t[j], x[j]);
    return p;
}

static fs_vec dir_at(const frame *f, const double *x)
{
    fs_vec p = fs_vzero();
    for (int j = 0; j < f->m; j++) p = fs_vmad(f->n, p, f->t[j], x[j]);
    return p;
}

/* (a) Construct a point of the extruded simplex with known alpha, beta and a ray through it at a known
 * gamma (any direction in R^n, not only tangent ones): eq. 4 must give them back. */
static void check_construction(int n, int m, unsigned long long *seed)
{
    int l = m - 1;
    int bad = 0, solved = 0;
    for (int trial = 0; trial < 2000; trial++) {
        frame f = random_frame(n, m, seed);
        fs_vec v[3];
        for (int i = 0; i <= l; i++) {
            double x[3];
            for (int j = 0; j < m; j++) x[j] = 2.0 * fs_test_rand(seed) - 1.0;
            v[i] = at(&f, x);
        }
        fs_vec e[2];
        for (int i = 0; i < l; i++) e[i] = fs_vsub(n, v[i + 1], v[0]);
        double alpha[2], beta[FS_NMAX], gamma = 0.1 + 5.0 * fs_test_rand(seed);
        fs_vec q = v[0];
        for (int i = 0; i < l; i++) {
            alpha[i] = 2.0 * fs_test_rand(seed) - 0.5;
            q = fs_vmad(n, q, e[i], alpha[i]);
        }
        for (int j = 0; j < f.k; j++) {
            beta[j] = 2.0 * fs_test_rand(seed) - 1.0;
            q = fs_vmad(n, q, f.nrm[j], beta[j]);
        }
        fs_vec r = fs_vzero();
        for (int i = 0; i < n; i++) r.v[i] = 2.0 * fs_test_rand(seed) - 1.0;
        r = fs_vnormalize(n, r);
        fs_vec s = fs_vmad(n, q, r, -gamma);
        /* Skip ill-conditioned draws (nearly degenerate simplex or r nearly inside its span). */
        fs_mat a = fs_mzero();
        for (int i = 0; i < n; i++) {
            for (int j = 0; j < l; j++) a.m[i][j] = e[j].v[i];
            for (int j = 0; j < f.k; j++) a.m[i][l + j] = f.nrm[j].v[i];
            a.m[i][n - 1] = -r.v[i];
        }
        if (fabs(fs_mdet(n, &a)) < 1e-3) continue;
        fs_ref_eq4 sol;
        bool ok = fs_ref_eq4_solve(n, l, v[0], e, f.k, f.nrm, s, r, &sol);
        CHECK(ok);
        CHECK(!sol.least_squares);
        solved++;
        double dev = fabs(sol.gamma - gamma);
        for (int i = 0; i < l; i++) dev = fmax(dev, fabs(sol.alpha[i] - alpha[i]));
        for (int j = 0; j < f.k; j++) dev = fmax(dev, fabs(sol.beta[j] - beta[j]));
        if (dev > 1e-8) bad++;
        /* The paper's criterion (alphas in the simplex, gamma > 0) decides the hit. */
        double sum = 0, margin = 1.0;
        for (int i = 0; i < l; i++) {
            sum += alpha[i];
            margin = fmin(margin, fabs(alpha[i]));
        }
        margin = fmin(margin, fabs(1.0 - sum));
        if (margin < 1e-6) continue;
        bool inside = sum <= 1.0;
        for (int i = 0; i < l; i++) inside = inside && alpha[i] >= 0;
        double g = -1;
        CHECK(fs_ref_simplex_hit(n, l, v, f.k, f.nrm, s, r, 0.0, 1e-9, &g, NULL) == inside);
        if (inside) CHECK_NEAR(g, gamma, 1e-8);
    }
    CHECK_EQ_INT(bad, 0);
    CHECK(solved > 1000);
    printf("construction n=%d m=%d: %d systems, %d off\n", n, m, solved, bad);
}

/* Closed form in local coordinates: Moller-Trumbore for a triangle in R^3, the 2-D line intersection
 * for a segment. Returns t or -1. */
static double local_triangle(const double *o, const double *d, const double (*p)[3])
{
    double e1[3], e2[3], pv[3], tv[3], qv[3];
    for (int i = 0; i < 3; i++) {
        e1[i] = p[1][i] - p[0][i];
        e2[i] = p[2][i] - p[0][i];
        tv[i] = o[i] - p[0][i];
    }
    pv[0] = d[1] * e2[2] - d[2] * e2[1];
    pv[1] = d[2] * e2[0] - d[0] * e2[2];
    pv[2] = d[0] * e2[1] - d[1] * e2[0];
    double det = e1[0] * pv[0] + e1[1] * pv[1] + e1[2] * pv[2];
    if (fabs(det) < 1e-12) return -1;
    double u = (tv[0] * pv[0] + tv[1] * pv[1] + tv[2] * pv[2]) / det;
    qv[0] = tv[1] * e1[2] - tv[2] * e1[1];
    qv[1] = tv[2] * e1[0] - tv[0] * e1[2];
    qv[2] = tv[0] * e1[1] - tv[1] * e1[0];
    double v = (d[0] * qv[0] + d[1] * qv[1] + d[2] * qv[2]) / det;
    double t = (e2[0] * qv[0] + e2[1] * qv[1] + e2[2] * qv[2]) / det;
    if (u < 0 || v < 0 || u + v > 1 || t <= 0) return -1;
    return t;
}

static double local_segment(const double *o, const double *d, const double (*p)[3])
{
    double e[2] = { p[1][0] - p[0][0], p[1][1] - p[0][1] }, w[2] = { o[0] - p[0][0], o[1] - p[0][1] };
    /* p0 + a e = o + t d  ->  a e - t d = w */
    double det = e[0] * (-d[1]) - e[1] * (-d[0]);
    if (fabs(det) < 1e-12) return -1;
    double a = (w[0] * (-d[1]) - w[1] * (-d[0])) / det;
    double t = (e[0] * w[1] - e[1] * w[0]) / det;
    if (a < 0 || a > 1 || t <= 0) return -1;
    return t;
}

/* (b) Rays in the tangent space, as the tracer fires them, against the closed forms. */
static void check_tangent_rays(int n, int m, unsigned long long *seed)
{
    int l = m - 1, hits = 0, agree = 0, total = 0;
    for (int trial = 0; trial < 3000; trial++) {
        frame f = random_frame(n, m, seed);
        double p[3][3] = { { 0 } };
        fs_vec v[3];
        for (int i = 0; i <= l; i++) {
            for (int j = 0; j < m; j++) p[i][j] = 2.0 * fs_test_rand(seed) - 1.0;
            v[i] = at(&f, p[i]);
        }
        double o[3] = { 0 }, aim[3] = { 0 }, d[3] = { 0 };
        for (int j = 0; j < m; j++) o[j] = 6.0 * fs_test_rand(seed) - 3.0;
        /* Aim at a random point near the simplex, so that about half the rays hit. */
        double w0 = 1.4 * fs_test_rand(seed) - 0.2, w1 = (m == 3 ? 1.4 * fs_test_rand(seed) - 0.2 : 0.0);
        for (int j = 0; j < m; j++) aim[j] = p[0][j] + w0 * (p[1][j] - p[0][j]) + (m == 3 ? w1 * (p[2][j] - p[0][j]) : 0);
        double len = 0;
        for (int j = 0; j < m; j++) {
            d[j] = aim[j] - o[j];
            len += d[j] * d[j];
        }
        len = sqrt(len);
        for (int j = 0; j < m; j++) d[j] /= len;
        double tc = m == 3 ? local_triangle(o, d, (const double(*)[3])p) : local_segment(o, d, (const double(*)[3])p);
        /* Stay off the boundary where either test may round either way. */
        if (fabs(w0) < 1e-6 || (m == 3 && (fabs(w1) < 1e-6 || fabs(1 - w0 - w1) < 1e-6)) || (m == 2 && fabs(1 - w0) < 1e-6)) continue;
        double g = -1;
        bool hit = fs_ref_simplex_hit(n, l, v, f.k, f.nrm, at(&f, o), dir_at(&f, d), 0.0, 1e-9, &g, NULL);
        total++;
        if (hit == (tc > 0)) agree++;
        if (hit && tc > 0) {
            hits++;
            CHECK_NEAR(g, tc, 1e-9 * (1 + tc));
        }
    }
    CHECK_EQ_INT(agree, total);
    CHECK(hits > total / 5);
    printf("tangent rays n=%d m=%d: %d rays, %d hits, %d agree with the closed form\n", n, m, total, hits, agree);
}

/* (c) Singular systems: least squares, finite, no hit. */
static void check_singular(int n, int m, unsigned long long *seed)
{
    int l = m - 1;
    frame f = random_frame(n, m, seed);
    double p[3][3] = { { 0, 0, 0 }, { 1, 0, 0 }, { 0, 1, 0 } };
    fs_vec v[3];
    for (int i = 0; i <= l; i++) v[i] = at(&f, p[i]);
    fs_vec e[2];
    for (int i = 0; i < l; i++) e[i] = fs_vsub(n, v[i + 1], v[0]);
    double inside[3] = { 0.2, 0.2, 0.0 };
    if (m == 2) inside[1] = 0.0;

    /* Ray parallel to a normal, through the simplex's prism: r and n_1 are dependent columns. */
    fs_vec s = fs_vmad(n, at(&f, inside), f.nrm[0], -1.0);
    fs_ref_eq4 sol;
    bool ok = fs_ref_eq4_solve(n, l, v[0], e, f.k, f.nrm, s, f.nrm[0], &sol);
    CHECK(!ok);
    CHECK(sol.least_squares);
    CHECK(!sol.gamma_unique);
    CHECK(isfinite(sol.gamma) && isfinite(sol.residual));
    for (int i = 0; i < l; i++) CHECK(isfinite(sol.alpha[i]));
    for (int j = 0; j < f.k; j++) CHECK(isfinite(sol.beta[j]));
    /* The least-squares alphas still locate the simplex point under the ray. */
    for (int i = 0; i < l; i++) CHECK_NEAR(sol.alpha[i], inside[i], 1e-9);
    CHECK(sol.residual < 1e-9);
    double g;
    CHECK(!fs_ref_simplex_hit(n, l, v, f.k, f.nrm, s, f.nrm[0], 0.0, 1e-9, &g, NULL));

    /* Ray parallel to the simplex (in its plane for m = 3, along the segment for m = 2), offset
     * from it inside the tangent space: inconsistent, no hit. */
    double off[3] = { 0.2, 0.2, 0.5 };
    if (m == 2) {
        off[0] = -1.0;
        off[1] = 0.5;
    }
    double dl[3] = { 1, 0, 0 };
    ok = fs_ref_eq4_solve(n, l, v[0], e, f.k, f.nrm, at(&f, off), dir_at(&f, dl), &sol);
    CHECK(sol.least_squares);
    CHECK(!ok);
    CHECK(isfinite(sol.gamma) && isfinite(sol.residual));
    CHECK(!fs_ref_simplex_hit(n, l, v, f.k, f.nrm, at(&f, off), dir_at(&f, dl), 0.0, 1e-9, &g, NULL));

    /* A degenerate simplex (collinear triangle) hit edge-on: alpha is not unique but gamma is. */
    if (m == 3) {
        double pd[3][3] = { { 0, 0, 0 }, { 1, 0, 0 }, { 2, 0, 0 } };
        fs_vec vd[3];
        for (int i = 0; i < 3; i++) vd[i] = at(&f, pd[i]);
        double od[3] = { 0.5, -1.0, 0.0 }, dd[3] = { 0, 1, 0 };
        CHECK(fs_ref_simplex_hit(n, 2, vd, f.k, f.nrm, at(&f, od), dir_at(&f, dd), 1e-9, 1e-9, &g, &sol));
        CHECK(sol.least_squares);
        CHECK_NEAR(g, 1.0, 1e-9);
    }
}

int main(void)
{
    unsigned long long seed = 12345;
    check_construction(4, 3, &seed);
    check_construction(5, 3, &seed);
    check_construction(3, 2, &seed);
    check_construction(8, 3, &seed);
    check_tangent_rays(4, 3, &seed);
    check_tangent_rays(5, 3, &seed);
    check_tangent_rays(3, 2, &seed);
    check_tangent_rays(7, 2, &seed);
    for (int n = 3; n <= 8; n++) check_singular(n, 2, &seed);
    for (int n = 4; n <= 8; n++) check_singular(n, 3, &seed);
    return TEST_RESULT();
}
