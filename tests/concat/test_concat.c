/* test_concat.c - n-D rigid-body invariants (Bosch 2020), signed distance / penetration depth, and
 * the paper's concatenation cases (links closed, nothing penetrates, dimension and joints at most
 * what the paper reports). Usage: test_concat rigid | collide | case NAME */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "concat_cases.h"
#include "concat_internal.h"
#include "fs_test.h"

/* builder calls of the hand-made problems: an error fails the test */
static int box(fs_concat_problem *p, const char *name, const double *size)
{
    int i = -1;
    fs_error err = { 0 };
    CHECK(fs_concat_add_box(p, name, size, &i, &err) == FS_OK);
    return i;
}

static int door(fs_concat_problem *p, int a, int b, int np, const double *pa, const double *pb)
{
    int i = -1;
    fs_error err = { 0 };
    CHECK(fs_concat_add_door(p, a, b, np, pa, pb, &i, &err) == FS_OK);
    return i;
}

static void test_rigid(void)
{
    unsigned long long s = 12345;
    int n = 4, m = 2;
    fs_vec r[4];
    for (int i = 0; i < 4; i++) {
        r[i] = fs_vzero();
        r[i].v[0] = (i & 1) ? 0.5 : -0.5;
        r[i].v[1] = (i & 2) ? 0.3 : -0.3;
    }
    fs_concat_body_state b;
    fs_concat_body_init(&b, n, m, 4, r, 2.0, 0.3); /* thick enough that normal-normal spins are resolved by dt */
    for (int i = 0; i < n; i++)
        for (int j = i + 1; j < n; j++) {
            double v = fs_test_rand(&s) - 0.5;
            b.L.m[i][j] = v;
            b.L.m[j][i] = -v;
        }
    for (int i = 0; i < n; i++) b.v.v[i] = fs_test_rand(&s) - 0.5;
    fs_mat L0 = b.L;
    fs_vec v0 = b.v;
    double e0 = fs_concat_body_kinetic(&b), emax = e0, emin = e0;
    fs_vec F = fs_vzero();
    fs_mat Z = fs_mzero();
    double worst_orth = 0, worst_det = 0;
    for (int step = 0; step < 100000; step++) {
        fs_concat_body_step(&b, F, &Z, 0.0, 1e-3);
        if (step % 1000 == 0) {
            worst_orth = fmax(worst_orth, fs_morth_error(n, &b.R));
            worst_det = fmax(worst_det, fabs(fs_mdet(n, &b.R) - 1));
            double e = fs_concat_body_kinetic(&b);
            emax = fmax(emax, e);
            emin = fmin(emin, e);
        }
    }
    CHECK(worst_orth < 1e-12);
    CHECK(worst_det < 1e-12);
    /* a free body keeps its momenta (L is a world-frame bivector, unchanged without torque) */
    double dl = 0;
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) dl = fmax(dl, fabs(b.L.m[i][j] - L0.m[i][j]));
    CHECK(dl < 1e-12);
    CHECK_NEAR(fs_vdist(n, b.v, v0), 0, 1e-12);
    fprintf(stderr, "free body: relative kinetic energy spread %.3g over 1e5 steps\n", (emax - emin) / e0);
    CHECK((emax - emin) / e0 < 1e-2);
    /* damping, no springs: the kinetic energy only decreases */
    double prev = fs_concat_body_kinetic(&b);
    bool mono = true;
    for (int step = 0; step < 5000; step++) {
        fs_concat_body_step(&b, F, &Z, 0.5, 1e-2);
        double e = fs_concat_body_kinetic(&b);
        if (e > prev * (1 + 1e-12)) mono = false;
        prev = e;
    }
    CHECK(mono);
    CHECK(prev < 0.01 * e0);
    /* torque convention: a force at an offset changes L by dt (f q^T - q f^T) */
    fs_vec q = fs_vbasis(n, 0), f = fs_vbasis(n, 1);
    fs_mat T = fs_concat_torque(n, q, f);
    CHECK_NEAR(T.m[1][0], 1, 0);
    CHECK_NEAR(T.m[0][1], -1, 0);
}

static void test_collide(void)
{
    int n = 3;
    fs_vec a[4], b[4], u, wa, wb;
    /* unit squares in parallel planes z = 0 and z = 0.5 */
    for (int i = 0; i < 4; i++) {
        a[i] = fs_vzero();
        a[i].v[0] = i & 1;
        a[i].v[1] = i >> 1;
        b[i] = a[i];
        b[i].v[2] = 0.5;
    }
    double phi = fs_concat_signed_dist(n, 4, a, 4, b, &u, &wa, &wb);
    CHECK_NEAR(phi, -0.5, 1e-9);
    CHECK_NEAR(fabs(u.v[2]), 1, 1e-9);
    /* crossing squares (b vertical through a's middle): overlap, depth positive and moving A by
     * -phi*u separates them */
    for (int i = 0; i < 4; i++) {
        b[i] = fs_vzero();
        b[i].v[0] = 0.5;
        b[i].v[1] = -0.5 + 2 * (i & 1);
        b[i].v[2] = -0.5 + (i >> 1);
    }
    phi = fs_concat_signed_dist(n, 4, a, 4, b, &u, &wa, &wb);
    CHECK(phi > 0.4 && phi < 0.6 + 1e-9);
    fs_vec a2[4];
    for (int i = 0; i < 4; i++) a2[i] = fs_vmad(n, a[i], u, -(phi + 1e-6));
    fs_vec u2;
    double phi2 = fs_concat_signed_dist(n, 4, a2, 4, b, &u2, &wa, &wb);
    CHECK(phi2 <= 1e-6);
    /* full-dimensional cubes overlapping by 0.3 along x: depth 0.3 */
    fs_vec ca[8], cb[8];
    for (int i = 0; i < 8; i++) {
        ca[i] = fs_vzero();
        for (int k = 0; k < 3; k++) ca[i].v[k] = (i >> k) & 1;
        cb[i] = ca[i];
        cb[i].v[0] += 0.7;
        cb[i].v[1] += 0.1;
    }
    phi = fs_concat_signed_dist(n, 8, ca, 8, cb, &u, &wa, &wb);
    CHECK_NEAR(phi, 0.3, 1e-6);
    CHECK_NEAR(u.v[0], 1, 1e-6);
    /* 2-polytopes in R^4 crossing transversally at one point: the difference is 4D, depth > 0 */
    n = 4;
    fs_vec p4[4], q4[4];
    for (int i = 0; i < 4; i++) {
        p4[i] = fs_vzero();
        p4[i].v[0] = (i & 1) - 0.5;
        p4[i].v[1] = (i >> 1) - 0.5;
        q4[i] = fs_vzero();
        q4[i].v[2] = (i & 1) - 0.5;
        q4[i].v[3] = (i >> 1) - 0.5;
    }
    phi = fs_concat_signed_dist(n, 4, p4, 4, q4, &u, &wa, &wb);
    CHECK(phi > 0.1);
}


/* Forced contacts (concat_touch.c): which bodies the gluing makes meet, and the impossibility
 * proof, on problems whose answer is known by hand. */
static int count_pairs(const fs_concat_problem *p, const cc_touch *t, bool exclude_neighbours)
{
    int nb = fs_concat_problem_nbodies(p), cnt = 0;
    for (int i = 0; i < nb; i++)
        for (int j = i + 1; j < nb; j++) {
            if (!cc_touch_pair(t, i, j)) continue;
            bool nbr = false;
            for (int d = 0; d < fs_concat_problem_ndoors(p); d++) {
                int a, b;
                fs_concat_door_info(p, d, &a, &b, NULL);
                nbr |= (a == i && b == j) || (a == j && b == i);
            }
            if (!exclude_neighbours || !nbr) cnt++;
        }
    return cnt;
}

static void test_touch(void)
{
    double sq[2] = { 1, 1 };
    /* L: B on A's +x wall, D on A's +y wall (whole walls): B and D share A's corner (1,1) */
    fs_concat_problem *p = fs_concat_problem_create(2);
    int A = box(p, "A", sq), B = box(p, "B", sq), D = box(p, "D", sq);
    double ax[4] = { 1, 0, 1, 1 }, bx[4] = { 0, 0, 0, 1 }, ay[4] = { 0, 1, 1, 1 }, dy[4] = { 0, 0, 1, 0 };
    door(p, A, B, 2, ax, bx);
    door(p, A, D, 2, ay, dy);
    cc_touch *t = cc_touch_create(p);
    CHECK(t != NULL);
    CHECK(cc_touch_pair(t, B, D));
    CHECK(cc_touch_conflict(t) == NULL);
    CHECK_EQ_INT(count_pairs(p, t, true), 1);
    double sh[8][3];
    CHECK_EQ_INT(cc_touch_shared(t, B, D, sh, 8), 1); /* B's (0,1) */
    CHECK_NEAR(sh[0][0], 0, 1e-12);
    CHECK_NEAR(sh[0][1], 1, 1e-12);
    CHECK_EQ_INT(cc_touch_shared(t, D, B, sh, 8), 1); /* D's (1,0) */
    CHECK_NEAR(sh[0][0], 1, 1e-12);
    CHECK_NEAR(sh[0][1], 0, 1e-12);
    /* B cut 2% clear of that point: the corner becomes two vertices 0.02 along the cut normal */
    double cv[16][3];
    const double(*shp)[3] = (const double(*)[3])sh;
    cc_touch_shared(t, B, D, sh, 8);
    int nc = cc_clip_shared(2, &p->b[B], 1, shp, 0.02, cv, 16);
    CHECK_EQ_INT(nc, 5);
    double gmin = INFINITY; /* g = (1,-1)/sqrt2 from (0,1) to the centre */
    for (int k = 0; k < nc; k++) gmin = fmin(gmin, (cv[k][0] - (cv[k][1] - 1)) / sqrt(2.0));
    CHECK_NEAR(gmin, 0.02, 1e-12);
    cc_touch_destroy(t);
    fs_concat_problem_destroy(p);

    /* the same with the doors as patches in the middle of the walls: the rigid gluing still puts
     * B's and D's whole walls on A's, so they still meet at A's corner */
    p = fs_concat_problem_create(2);
    A = box(p, "A", sq);
    B = box(p, "B", sq);
    D = box(p, "D", sq);
    double ax2[4] = { 1, 0.3, 1, 0.7 }, bx2[4] = { 0, 0.3, 0, 0.7 }, ay2[4] = { 0.3, 1, 0.7, 1 }, dy2[4] = { 0.3, 0, 0.7, 0 };
    door(p, A, B, 2, ax2, bx2);
    door(p, A, D, 2, ay2, dy2);
    t = cc_touch_create(p);
    CHECK(cc_touch_pair(t, B, D));
    cc_touch_destroy(t);
    /* a smaller B (its wall inside A's, clear of the corner) does not reach it */
    fs_concat_problem_destroy(p);
    p = fs_concat_problem_create(2);
    double small[2] = { 1, 0.5 };
    A = box(p, "A", sq);
    B = box(p, "B", small);
    D = box(p, "D", sq);
    double ax3[4] = { 1, 0.1, 1, 0.4 }, bx3[4] = { 0, 0, 0, 0.3 };
    door(p, A, B, 2, ax3, bx3);
    door(p, A, D, 2, ay2, dy2);
    t = cc_touch_create(p);
    CHECK(!cc_touch_pair(t, B, D));
    CHECK(cc_touch_conflict(t) == NULL);
    cc_touch_destroy(t);
    fs_concat_problem_destroy(p);

    /* tunnel: A's +x wall glued to C's -x wall on its upper half and to a tunnel T (length 3) on
     * its lower half, T's far end on C's lower half: T's ends are one rim, a proof of failure */
    p = fs_concat_problem_create(2);
    double big[2] = { 2, 2 }, tun[2] = { 3, 1 };
    A = box(p, "A", big);
    int C = box(p, "C", big), T = box(p, "T", tun);
    double up_a[4] = { 2, 1.5, 2, 2 }, up_c[4] = { 0, 1.5, 0, 2 }; /* a wall gap 1..1.5 between the doors */
    double lo_a[4] = { 2, 0, 2, 1 }, t_in[4] = { 0, 0, 0, 1 }, t_out[4] = { 3, 0, 3, 1 }, lo_c[4] = { 0, 0, 0, 1 };
    door(p, A, C, 2, up_a, up_c);
    door(p, A, T, 2, lo_a, t_in);
    door(p, T, C, 2, t_out, lo_c);
    t = cc_touch_create(p);
    const char *why = cc_touch_conflict(t);
    CHECK(why != NULL);
    if (why) {
        fprintf(stderr, "tunnel: %s\n", why);
        CHECK(strstr(why, "T's points") != NULL);
        CHECK(strstr(why, "3 apart") != NULL);
    }
    cc_touch_destroy(t);
    fs_concat_options o = { 0 };
    fs_concat_result r;
    CHECK(fs_concat_solve(p, &o, &r, NULL) == FS_OK);
    CHECK_EQ_INT(r.outcome, FS_CONCAT_IMPOSSIBLE);
    CHECK_EQ_INT(r.attempts, 0);
    fs_concat_result_free(&r);
    fs_concat_problem_destroy(p);

    /* the paper's cases: pillared rooms (Fig. 18e) share the pillar's corner with every room but
     * their two neighbours; the four seasons each meet the two next to them at the dark room's
     * corners (their near walls are wider than its walls); the band of 8 meets nothing */
    const struct {
        const char *name;
        int pairs;
    } want[] = { { "pillared", 2 }, { "pillared3", 2 }, { "seasons", 4 }, { "seasons3", 4 }, { "band8", 0 }, { "house", 0 } };
    for (size_t k = 0; k < sizeof want / sizeof want[0]; k++) {
        const concat_case *cs = concat_case_find(want[k].name);
        p = cs->build();
        t = cc_touch_create(p);
        int np = count_pairs(p, t, true);
        fprintf(stderr, "%s: %d pair(s) meeting by construction without a door\n", want[k].name, np);
        CHECK_EQ_INT(np, want[k].pairs);
        CHECK(cc_touch_conflict(t) == NULL);
        cc_touch_destroy(t);
        fs_concat_problem_destroy(p);
    }
}

static void test_case(const char *name, uint64_t seed, int restarts, int dim_start)
{
    const concat_case *cs = concat_case_find(name);
    CHECK(cs != NULL);
    if (!cs) return;
    fs_concat_problem *p = cs->build();
    CHECK(p != NULL);
    fs_concat_options o = { 0 };
    o.seed = seed;
    o.restarts = restarts;
    o.dim_max = cs->max_dim;
    if (cs->m == 1) o.dim_start = 3;
    if (dim_start) o.dim_start = dim_start; /* Fig. 21c: the chain in 3D (2D is tried by the bench) */
    fs_concat_result r;
    fs_error err = { 0 };
    CHECK(fs_concat_solve(p, &o, &r, &err) == FS_OK);
    fs_concat_outcome st = r.outcome;
    fprintf(stderr, "%s: %s n=%d joints=%d attempts=%d iterations=%d link %.3g pen %.3g %.2fs: %s\n", name,
            fs_concat_outcome_name(st), r.n, r.njoints, r.attempts, r.iterations, r.max_link, r.max_pen, r.wall_s, r.message);
    CHECK_EQ_INT(st, cs->expect);
    if (st == FS_CONCAT_OK) {
        CHECK(r.n <= cs->max_dim);
        CHECK(r.njoints <= cs->max_joints);
        CHECK(r.max_link <= 1e-6 * r.scale);
        CHECK(r.max_pen <= 0.02 * 2e-3 * r.scale);
        /* independent re-measure from the returned poses: links, thickened penetration, and no
         * door folded flat onto itself */
        double ml, mp, mh;
        CHECK(fs_concat_measure(p, r.n, r.origin, r.frame, 2e-3 * r.scale, &ml, &mp, &mh, &err) == FS_OK);
        CHECK(ml <= 1e-6 * r.scale);
        CHECK(mp <= 0.02 * 2e-3 * r.scale);
        CHECK(mh > 1.0);
        char why[256];
        int skipped = 0, over = concat_case_overlaps(p, &r, 0.001, &skipped, why, sizeof why);
        if (over) fprintf(stderr, "  overlap: %d pair(s), %s\n", over, why);
        CHECK_EQ_INT(over, 0);
        CHECK_EQ_INT(skipped, 0);
        for (int b = 0; b < r.nbodies; b++) {
            CHECK(fs_morth_error(r.n, &r.frame[b]) < 1e-9);
            CHECK_NEAR(fs_mdet(r.n, &r.frame[b]), 1, 1e-9);
        }
        for (int j = 0; j < r.njoints; j++) fprintf(stderr, "  joint %s thickness %.3g: %s\n", r.joints[j].name, r.joints[j].thickness, r.joints[j].reason);
    }
    fs_concat_result_free(&r);
    fs_concat_problem_destroy(p);
}

int main(int argc, char **argv)
{
    if (argc >= 2 && !strcmp(argv[1], "rigid")) test_rigid();
    else if (argc >= 2 && !strcmp(argv[1], "collide")) test_collide();
    else if (argc >= 2 && !strcmp(argv[1], "touch")) test_touch();
    else if (argc >= 3 && !strcmp(argv[1], "case")) {
        /* optional: seed S, restarts K (attempts per dimension), dim N (first dimension) */
        uint64_t seed = 1;
        int restarts = 0, dim = 0;
        for (int i = 3; i + 1 < argc; i += 2) {
            if (!strcmp(argv[i], "seed")) seed = strtoull(argv[i + 1], NULL, 10);
            else if (!strcmp(argv[i], "restarts")) restarts = atoi(argv[i + 1]);
            else if (!strcmp(argv[i], "dim")) dim = atoi(argv[i + 1]);
        }
        test_case(argv[2], seed, restarts, dim);
    } else {
        fprintf(stderr, "usage: test_concat rigid | collide | touch | case NAME\n");
        return 2;
    }
    return TEST_RESULT();
}
