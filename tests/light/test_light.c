/* test_light.c - light-ray paths (paper Section 4.2, Fig. 7) on small worlds with closed-form
 * answers, the shadow-ray cases of Fig. 7d/7e/7f, the GPU packing, the agreement of the shadow rays
 * with the path-free check, and the completeness of sampled light rays (printed). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fs_light.h"
#include "fs_test.h"
#ifdef FS_TEST_CONTENT_DIR
#include "fs_concat.h"
#include "fs_level.h"
#endif

/* ---------------------------------------------------------------- world helpers */

static fs_world *mk(int m)
{
    fs_world *w = fs_world_create(m);
    fs_material mat;
    memset(&mat, 0, sizeof mat);
    strcpy(mat.name, "wall");
    mat.diffuse[0] = mat.diffuse[1] = mat.diffuse[2] = 0.8f;
    fs_error err;
    CHECK(fs_world_add_material(w, &mat, NULL, &err) == FS_OK);
    return w;
}

static int box(fs_world *w, const char *name, double x, double y, double z)
{
    double s[3] = { x, y, z };
    int idx = -1;
    fs_error err;
    fs_status st = fs_world_add_box(w, name, s, 0, &idx, &err);
    if (st) fprintf(stderr, "add_box %s: %s\n", name, err.msg);
    CHECK(st == FS_OK);
    return idx;
}

/* Door between facets with rectangular patches given by the ranges of the two tangential axes
 * (NULL ranges: the whole facet); the same ranges in both polytopes unless shifted by db. */
static void door(fs_world *w, int a, int fa, int b, int fb, const double *ra /* u0 u1 v0 v1 */, const double *rb)
{
    fs_error err;
    fs_status st;
    if (!ra) {
        st = fs_world_add_door(w, a, fa, 0, NULL, b, fb, 0, NULL, NULL, NULL, &err);
    } else {
        double pa[4][3], pb[4][3];
        int np = w->m == 3 ? 4 : 2;
        const int ab[2] = { a, b }, fab[2] = { fa, fb };
        const double *rr[2] = { ra, rb ? rb : ra };
        double(*pp[2])[3] = { pa, pb };
        for (int s = 0; s < 2; s++) {
            const fs_polytope *P = &w->polytopes[ab[s]];
            int axis = fab[s] / 2;
            double c = (fab[s] & 1) ? P->box_size[axis] : 0.0;
            int u = axis == 0 ? 1 : 0, v = axis == 2 ? 1 : 2;
            const double *r = rr[s];
            /* order: (u0,v0) (u1,v0) (u1,v1) (u0,v1): the same pattern on both sides, so the identity
             * correspondence is the translation when the facets are opposite (+x to -x) */
            double uv[4][2] = { { r[0], r[2] }, { r[1], r[2] }, { r[1], r[3] }, { r[0], r[3] } };
            for (int i = 0; i < np; i++) {
                pp[s][i][axis] = c;
                pp[s][i][u] = uv[i][0];
                pp[s][i][v] = w->m == 3 ? uv[i][1] : 0.0;
                if (w->m == 2) pp[s][i][2] = 0;
            }
        }
        st = fs_world_add_door(w, a, fa, np, (const double(*)[3])pa, b, fb, np, (const double(*)[3])pb, NULL, NULL, &err);
    }
    if (st) fprintf(stderr, "add_door: %s\n", err.msg);
    CHECK(st == FS_OK);
}

static void light(fs_world *w, int p, double x, double y, double z)
{
    double pos[3] = { x, y, w->m == 3 ? z : 0.0 };
    float col[3] = { 1, 1, 1 };
    fs_error err;
    CHECK(fs_world_add_light(w, p, pos, col, 1.0f, 0.0f, &err) == FS_OK);
}

static void finish(fs_world *w, int cam_poly, int maxc, double maxd)
{
    const fs_polytope *P = &w->polytopes[cam_poly];
    for (int k = 0; k < 3; k++) w->camera.pos[k] = P->centroid[k];
    w->camera.polytope = cam_poly;
    w->render.max_crossings = maxc;
    w->render.max_distance = maxd;
    fs_error err;
    fs_status st = fs_world_finalize(w, &err);
    if (st) fprintf(stderr, "finalize: %s\n", err.msg);
    CHECK(st == FS_OK);
}

/* The directed door leaving `from` through `facet` (after finalize), the first one. */
static int door_of(const fs_world *w, int from, int facet)
{
    const fs_facet *f = &w->polytopes[from].facets[facet];
    return f->door_count ? f->first_door : -1;
}

static fs_light_paths *build(const fs_world *w, fs_light_method method, int rays)
{
    fs_light_config c = fs_light_config_default();
    c.method = method;
    c.rays = rays;
    fs_light_paths *lp = NULL;
    fs_error err;
    fs_status st = fs_light_paths_build(w, &c, &lp, &err);
    if (st) fprintf(stderr, "build: %s\n", err.msg);
    CHECK(st == FS_OK);
    return lp;
}

/* Invariants every path set satisfies: door chains connect, unfolding is the composition of the
 * door maps, groups are contiguous (the GPU packing is checked in tests/gpu/test_gpu_pack.c). */
static void check_invariants(const fs_world *w, const fs_light_paths *lp)
{
    int acc = 0;
    for (int p = 0; p < w->npolytopes; p++) {
        CHECK_EQ_INT(lp->poly_first[p], acc);
        acc += lp->poly_count[p];
    }
    CHECK_EQ_INT(acc, lp->npaths);
    for (int i = 0; i < lp->npaths; i++) {
        const fs_light_path *p = &lp->paths[i];
        const fs_light *L = &w->lights[p->light];
        int poly = L->polytope;
        double x[3] = { L->pos[0], L->pos[1], L->pos[2] };
        for (int j = 0; j < p->door_count; j++) {
            const fs_door *D = &w->doors[lp->doors[p->first_door + j]];
            CHECK_EQ_INT(D->from, poly);
            fs_door_map_point(D, x, x);
            poly = D->to;
        }
        CHECK_EQ_INT(poly, p->polytope);
        for (int k = 0; k < 3; k++) CHECK_NEAR(x[k], p->light_pos[k], 1e-9);
        CHECK(p->door_count <= lp->max_crossings);
        CHECK(p->reach <= lp->max_distance);
        CHECK(fs_light_paths_find(lp, p->polytope, p->light, p->door_count, lp->doors + p->first_door) == i);
    }
}

static void print_completeness(const char *name, const fs_world *w, int rays)
{
    fs_light_completeness c;
    fs_error err;
    CHECK(fs_light_measure_completeness(w, NULL, rays, &c, &err) == FS_OK);
    printf("completeness %-22s rays %6d: exact %4d sampled %4d sampled(2N) %4d doubling adds %d, missed vs exact %d / %d, not-in-exact %d\n",
           name, c.rays, c.exact, c.sampled, c.sampled2, c.added_by_doubling, c.missed, c.missed2, c.spurious);
    CHECK_EQ_INT(c.spurious, 0);         /* sampling never finds what the beam tracer excludes */
    CHECK_EQ_INT(c.lost_by_doubling, 0); /* nested direction sets */
}

static void check_agreement(const char *name, const fs_world *w, const fs_light_paths *lp, int points)
{
    fs_light_agreement a;
    fs_light_measure_agreement(w, lp, points, 99, 400000, &a);
    printf("agreement %-22s %d/%d points agree, skipped %d; lit pairs both %lld, paths-only %lld, check-only %lld (%lld path tests)\n",
           name, a.points_agree, a.points, a.skipped, a.pairs_both, a.pairs_paths_only, a.pairs_check_only, a.paths_tested);
    for (int i = 0; i < a.nkept; i++)
        printf("  disagreement poly %d light %d k=%d q=(%.5f %.5f %.5f) %s (%s), edge margin %.3g\n", a.kept[i].poly,
               a.kept[i].light, a.kept[i].ndoors, a.kept[i].q[0], a.kept[i].q[1], a.kept[i].q[2],
               a.kept[i].lit_by_paths ? "paths lit, check not" : "check lit, paths not", fs_light_vis_name(a.kept[i].vis),
               a.kept[i].margin);
    CHECK(a.points >= points * 9 / 10);
    CHECK_EQ_INT(a.points_agree, a.points);
}

/* ---------------------------------------------------------------- two-room chain */

static void test_two_rooms(void)
{
    fs_world *w = mk(3);
    int A = box(w, "A", 4, 4, 3), B = box(w, "B", 4, 4, 3);
    door(w, A, FS_BOX_PX, B, FS_BOX_NX, NULL, NULL);
    light(w, A, 1, 2, 1.5);
    finish(w, A, 8, 50);
    int dAB = door_of(w, A, FS_BOX_PX);
    for (int method = 0; method < 2; method++) {
        fs_light_paths *lp = build(w, (fs_light_method)method, 1024);
        check_invariants(w, lp);
        /* closed form: the light reaches A directly and B through the one door; B has no other door
         * and a straight ray cannot go back through the facet it came in by. */
        CHECK_EQ_INT(lp->npaths, 2);
        CHECK_EQ_INT(lp->poly_count[A], 1);
        CHECK_EQ_INT(lp->poly_count[B], 1);
        int pb = fs_light_paths_find(lp, B, 0, 1, &dAB);
        CHECK(pb >= 0);
        if (pb >= 0) {
            CHECK_NEAR(lp->paths[pb].light_pos[0], -3.0, 1e-12);
            CHECK_NEAR(lp->paths[pb].light_pos[1], 2.0, 1e-12);
            CHECK_NEAR(lp->paths[pb].reach, 3.0, method == 0 ? 1e-9 : 0.05);
        }
        CHECK(fs_light_paths_find(lp, A, 0, 0, NULL) >= 0);
        fs_light_paths_destroy(lp);
    }
    fs_world_destroy(w);

    /* A narrow door (0.2 x 0.2) seen at a grazing angle: the beam tracer finds it for sure; a few
     * sampled light rays miss it (the concern of Section 4.2's sampling). */
    w = mk(3);
    A = box(w, "A", 4, 4, 3);
    B = box(w, "B", 4, 4, 3);
    const double r[4] = { 1.9, 2.1, 1.4, 1.6 };
    door(w, A, FS_BOX_PX, B, FS_BOX_NX, r, NULL);
    light(w, A, 0.5, 0.5, 0.5);
    finish(w, A, 8, 50);
    fs_light_paths *ex = build(w, FS_LIGHT_EXACT, 0);
    CHECK_EQ_INT(ex->npaths, 2);
    check_invariants(w, ex);
    fs_light_paths *s64 = build(w, FS_LIGHT_SAMPLED, 64);
    printf("narrow door: exact %d paths, 64 sampled rays %d paths\n", ex->npaths, s64->npaths);
    CHECK(s64->npaths <= 2);
    print_completeness("two rooms, narrow door", w, 64);
    print_completeness("two rooms, narrow door", w, 16384);
    check_agreement("two rooms, narrow door", w, ex, 600);
    fs_light_paths_destroy(ex);
    fs_light_paths_destroy(s64);
    fs_world_destroy(w);
}

/* ---------------------------------------------------------------- three-room house */

static fs_world *make_house(int m)
{
    /* The house of Fig. 8/14 as in content/levels/house3_4d.json: red -x ~ blue -x, red -y ~ gray -y,
     * blue -y ~ gray -x. Around the vertical edge where all three meet the rooms form a cone of total
     * angle 3 pi / 2. */
    fs_world *w = mk(m);
    int R = box(w, "red", 4, 4, 4), Bl = box(w, "blue", 4, 4, 4), G = box(w, "gray", 4, 4, 4);
    door(w, R, FS_BOX_NX, Bl, FS_BOX_NX, NULL, NULL);
    door(w, R, FS_BOX_NY, G, FS_BOX_NY, NULL, NULL);
    door(w, Bl, FS_BOX_NY, G, FS_BOX_NX, NULL, NULL);
    light(w, R, 2.0, 2.0, 3.5);
    finish(w, R, 12, 60);
    return w;
}

static void test_house(void)
{
    for (int m = 2; m <= 3; m++) {
        fs_world *w = make_house(m);
        int R = 0, Bl = 1, G = 2;
        int rb = door_of(w, R, FS_BOX_NX), rg = door_of(w, R, FS_BOX_NY);
        int bg = door_of(w, Bl, FS_BOX_NY), gb = door_of(w, G, FS_BOX_NX);
        /* Closed form: a straight line seen from the cone's apex sweeps an angle of pi, so from red it
         * passes at most red (part), one whole room and part of the third: it can never re-enter red.
         * The light reaches blue directly and around through gray, and gray both ways: 5 paths. */
        for (int method = 0; method < 2; method++) {
            fs_light_paths *lp = build(w, (fs_light_method)method, 4096);
            check_invariants(w, lp);
            CHECK_EQ_INT(lp->npaths, 5);
            CHECK_EQ_INT(lp->poly_count[R], 1);
            int s1[1] = { rb }, s2[2] = { rg, gb }, s3[1] = { rg }, s4[2] = { rb, bg };
            CHECK(fs_light_paths_find(lp, Bl, 0, 1, s1) >= 0);
            CHECK(fs_light_paths_find(lp, Bl, 0, 2, s2) >= 0);
            CHECK(fs_light_paths_find(lp, G, 0, 1, s3) >= 0);
            CHECK(fs_light_paths_find(lp, G, 0, 2, s4) >= 0);
            fs_light_paths_destroy(lp);
        }
        fs_light_paths *lp = build(w, FS_LIGHT_EXACT, 0);
        check_agreement(m == 2 ? "house m=2" : "house m=3", w, lp, 1000);
        print_completeness(m == 2 ? "house m=2" : "house m=3", w, 64);
        fs_light_paths_destroy(lp);
        fs_world_destroy(w);
    }
}

/* ---------------------------------------------------------------- periodic room */

/* A room [0,L] x [0,W] (x [0,H]) whose +x facet is glued to its own -x facet by the translation,
 * through the patch y in [y0, y1] (full height). The light at (lx, ly, lz) with ly < y0 sees the copy
 * k steps along +x (door sequence (+x)^k, unfolded light I - k L e_x) iff a line y = ly + s (x - lx)
 * passes the patch copies at x = L, 2L, ..., kL: s >= (y0 - ly) / (L - lx) and s <= (y1 - ly) / (kL - lx),
 * which has an open set of solutions iff k < (lx + (L - lx)(y1 - ly)/(y0 - ly)) / L. Along -x (copies
 * at x = 0, -L, ..., -(k-1)L): k < 1 + lx ((y1 - ly)/(y0 - ly) - 1) / L. The distance bound: the k-th
 * window's nearest point is at (kL - lx) sqrt(1 + smin^2) along +x, smin = (y0 - ly)/(L - lx), and
 * (lx + (k-1)L) sqrt(1 + smin'^2) along -x, smin' = (y0 - ly)/lx. */
static int periodic_expected(double L, double lx, double ly, double y0, double y1, int maxc, double maxd, bool plus)
{
    double ratio = (y1 - ly) / (y0 - ly);
    double kmax = plus ? (lx + (L - lx) * ratio) / L : 1.0 + lx * (ratio - 1.0) / L;
    double smin = plus ? (y0 - ly) / (L - lx) : (y0 - ly) / lx;
    int n = 0;
    for (int k = 1; k <= maxc; k++) {
        if (!(k < kmax)) break;
        double reach = (plus ? k * L - lx : lx + (k - 1) * L) * sqrt(1 + smin * smin);
        if (reach > maxd) break;
        n++;
    }
    return n;
}

static void test_periodic(void)
{
    const double L = 4, lx = 1, ly = 1.4, lz = 1.5, y0 = 1.5, y1 = 2.5;
    const struct {
        int maxc;
        double maxd;
    } budgets[] = { { 32, 100 }, { 5, 100 }, { 32, 20 }, { 2, 8 } };
    for (int m = 2; m <= 3; m++) {
        for (size_t bi = 0; bi < sizeof budgets / sizeof budgets[0]; bi++) {
            fs_world *w = mk(m);
            int P = box(w, "corridor", L, 4, 3);
            const double r[4] = { y0, y1, 0, 3 };
            door(w, P, FS_BOX_PX, P, FS_BOX_NX, r, NULL);
            light(w, P, lx, ly, lz);
            finish(w, P, budgets[bi].maxc, budgets[bi].maxd);
            int plus = periodic_expected(L, lx, ly, y0, y1, budgets[bi].maxc, budgets[bi].maxd, true);
            int minus = periodic_expected(L, lx, ly, y0, y1, budgets[bi].maxc, budgets[bi].maxd, false);
            fs_light_paths *lp = build(w, FS_LIGHT_EXACT, 0);
            check_invariants(w, lp);
            printf("periodic m=%d max_crossings %d max_distance %g: expected 1 + %d (+x) + %d (-x), found %d\n", m,
                   budgets[bi].maxc, budgets[bi].maxd, plus, minus, lp->npaths);
            CHECK_EQ_INT(lp->npaths, 1 + plus + minus);
            int dp = door_of(w, P, FS_BOX_PX), dm = door_of(w, P, FS_BOX_NX);
            int seq[64];
            for (int k = 1; k <= plus; k++) {
                for (int j = 0; j < k; j++) seq[j] = dp;
                int i = fs_light_paths_find(lp, P, 0, k, seq);
                CHECK(i >= 0);
                if (i >= 0) CHECK_NEAR(lp->paths[i].light_pos[0], lx - k * L, 1e-9);
            }
            for (int k = 1; k <= minus; k++) {
                for (int j = 0; j < k; j++) seq[j] = dm;
                int i = fs_light_paths_find(lp, P, 0, k, seq);
                CHECK(i >= 0);
                if (i >= 0) CHECK_NEAR(lp->paths[i].light_pos[0], lx + k * L, 1e-9);
            }
            if (bi == 0) {
                check_agreement(m == 2 ? "periodic patch m=2" : "periodic patch m=3", w, lp, 800);
                print_completeness(m == 2 ? "periodic patch m=2" : "periodic patch m=3", w, m == 2 ? 1024 : 16384);
            }
            fs_light_paths_destroy(lp);
            fs_world_destroy(w);
        }
    }
    /* The whole facet as the door: every copy is visible, so only the budget binds:
     * +x: k <= (D - (L - lx)) / L + 1, -x: k <= (D - lx) / L + 1, each at most max_crossings. */
    fs_world *w = mk(3);
    int P = box(w, "corridor", L, 4, 3);
    door(w, P, FS_BOX_PX, P, FS_BOX_NX, NULL, NULL);
    light(w, P, lx, 2, lz);
    finish(w, P, 32, 30);
    fs_light_paths *lp = build(w, FS_LIGHT_EXACT, 0);
    int plus = (int)floor((30 - (L - lx)) / L) + 1, minus = (int)floor((30 - lx) / L) + 1;
    CHECK_EQ_INT(lp->npaths, 1 + plus + minus);
    check_invariants(w, lp);
    fs_light_paths_destroy(lp);
    fs_world_destroy(w);
}

/* A flat 2-torus (m = 2, both pairs glued): no closed form here, but exact, sampled and the
 * path-free check must agree, and every path found by sampling is exact. */
static void test_torus(void)
{
    fs_world *w = mk(2);
    int P = box(w, "torus", 3, 2, 0);
    door(w, P, FS_BOX_PX, P, FS_BOX_NX, NULL, NULL);
    door(w, P, FS_BOX_PY, P, FS_BOX_NY, NULL, NULL);
    light(w, P, 1.1, 0.7, 0);
    finish(w, P, 5, 9);
    fs_light_paths *lp = build(w, FS_LIGHT_EXACT, 0);
    check_invariants(w, lp);
    printf("2-torus 3x2, max_crossings 5, max_distance 9: %d exact paths\n", lp->npaths);
    check_agreement("2-torus", w, lp, 400);
    print_completeness("2-torus", w, 4096);
    fs_light_paths_destroy(lp);
    fs_world_destroy(w);
}

/* ---------------------------------------------------------------- shadow rays, Fig. 7d / 7e / 7f */

static void test_shadow_cases(void)
{
    fs_error err;
    /* Fig. 7d: B is lightable through a doorway, but from q the segment to I' meets the wall. */
    fs_world *w = mk(3);
    int A = box(w, "A", 4, 4, 3), B = box(w, "B", 4, 4, 3);
    const double r[4] = { 1.5, 2.5, 0, 3 };
    door(w, A, FS_BOX_PX, B, FS_BOX_NX, r, NULL);
    light(w, A, 1, 2, 1.5);
    double c[3] = { 1.5, 2.0, 1.5 };
    CHECK(fs_world_add_sphere(w, B, c, 0.3, 0, "ball", &err) == FS_OK);
    finish(w, A, 8, 50);
    fs_light_paths *lp = build(w, FS_LIGHT_EXACT, 0);
    int dAB = door_of(w, A, FS_BOX_PX);
    int pb = fs_light_paths_find(lp, B, 0, 1, &dAB);
    CHECK(pb >= 0);
    double I[3], d;
    double q1[3] = { 3, 0.2, 1.5 }, q2[3] = { 3, 3.0, 1.5 }, q3[3] = { 3, 2.0, 1.5 }, q4[3] = { 1.0, 2.0, 2.9 };
    CHECK_EQ_INT(fs_light_visible(w, lp, pb, B, q1, NULL, I, &d), FS_LIGHT_WALL);
    CHECK_NEAR(I[0], -3, 1e-12);
    CHECK_NEAR(d, sqrt(36 + 1.8 * 1.8), 1e-12);
    CHECK_EQ_INT(fs_light_visible(w, lp, pb, B, q2, NULL, NULL, NULL), FS_LIGHT_LIT);
    CHECK_EQ_INT(fs_light_visible(w, lp, pb, B, q3, NULL, NULL, NULL), FS_LIGHT_BLOCKED); /* the ball */
    CHECK_EQ_INT(fs_light_visible(w, lp, pb, B, q4, NULL, NULL, NULL), FS_LIGHT_LIT);
    double up[3] = { 0, 0, 1 }, down[3] = { 0, 0, -1 }, floorq[3] = { 3.0, 3.0, 0.0 };
    CHECK_EQ_INT(fs_light_visible(w, lp, pb, B, floorq, up, NULL, NULL), FS_LIGHT_LIT);
    CHECK_EQ_INT(fs_light_visible(w, lp, pb, B, floorq, down, NULL, NULL), FS_LIGHT_FACING);
    CHECK_EQ_INT(fs_light_visible(w, lp, pb, A, floorq, up, NULL, NULL), FS_LIGHT_BUDGET); /* wrong polytope */
    check_agreement("Fig. 7d + ball", w, lp, 800);
    fs_light_paths_destroy(lp);
    fs_world_destroy(w);

    /* Fig. 7e: B's -x facet has two doors, to A1 (y in [0,2]) and A2 (y in [2,4]); the light is in A1.
     * From q near +y the segment to I' (through A1's door) leaves through A2's door: invalid. */
    w = mk(3);
    int A1 = box(w, "A1", 4, 2, 3), A2 = box(w, "A2", 4, 2, 3);
    B = box(w, "B", 4, 4, 3);
    const double rb1[4] = { 0, 2, 0, 3 }, rb2[4] = { 2, 4, 0, 3 }, ra[4] = { 0, 2, 0, 3 };
    door(w, A1, FS_BOX_PX, B, FS_BOX_NX, ra, rb1);
    door(w, A2, FS_BOX_PX, B, FS_BOX_NX, ra, rb2);
    light(w, A1, 2, 1, 1.5);
    finish(w, B, 8, 50);
    lp = build(w, FS_LIGHT_EXACT, 0);
    check_invariants(w, lp);
    int d1 = door_of(w, A1, FS_BOX_PX);
    pb = fs_light_paths_find(lp, B, 0, 1, &d1);
    CHECK(pb >= 0);
    double qe[3] = { 2, 3.9, 1.5 }, ql[3] = { 1, 1, 1.5 };
    CHECK_EQ_INT(fs_light_visible(w, lp, pb, B, qe, NULL, NULL, NULL), FS_LIGHT_WRONG_DOOR);
    CHECK_EQ_INT(fs_light_visible(w, lp, pb, B, ql, NULL, NULL, NULL), FS_LIGHT_LIT);
    /* and the A2 room: reached from A1 through B? Only by leaving B through its -x facet again,
     * which a straight ray cannot do: no path to A2. */
    CHECK_EQ_INT(lp->poly_count[A2], 0);
    check_agreement("Fig. 7e two doors", w, lp, 800);
    fs_light_paths_destroy(lp);
    fs_world_destroy(w);
}

static fs_world *make_two_shadows(void)
{
    /* The same world as content/levels/two_shadows.json: A -> B -> C along +x and A -> D -> C along +y,
     * doorways 1.5 wide and 2.2 high, a pillar in C. The two routes unfold the light to two places. */
    fs_world *w = mk(3);
    int A = box(w, "A", 4, 4, 3), B = box(w, "B", 4, 4, 3), C = box(w, "C", 4, 4, 3), D = box(w, "D", 4, 4, 3);
    const double rx[4] = { 1.25, 2.75, 0, 2.2 }, ry[4] = { 1.25, 2.75, 0, 2.2 };
    door(w, A, FS_BOX_PX, B, FS_BOX_NX, rx, NULL);
    door(w, B, FS_BOX_PX, C, FS_BOX_NX, rx, NULL);
    door(w, A, FS_BOX_PY, D, FS_BOX_NY, ry, NULL);
    door(w, D, FS_BOX_PY, C, FS_BOX_NY, ry, NULL);
    light(w, A, 2, 2, 1.6);
    double bmin[3] = { 1.7, 1.7, 0 }, bmax[3] = { 2.3, 2.3, 2.5 };
    fs_error err;
    CHECK(fs_world_add_box_object(w, C, bmin, bmax, 0, "pillar", &err) == FS_OK);
    finish(w, C, 8, 40);
    return w;
}

static void test_two_shadows(void)
{
    fs_world *w = make_two_shadows();
    int A = 0, B = 1, C = 2, D = 3;
    fs_light_paths *lp = build(w, FS_LIGHT_EXACT, 0);
    check_invariants(w, lp);
    int viaB[2] = { door_of(w, A, FS_BOX_PX), door_of(w, B, FS_BOX_PX) };
    int viaD[2] = { door_of(w, A, FS_BOX_PY), door_of(w, D, FS_BOX_PY) };
    int pB = fs_light_paths_find(lp, C, 0, 2, viaB), pD = fs_light_paths_find(lp, C, 0, 2, viaD);
    CHECK(pB >= 0 && pD >= 0);
    CHECK_EQ_INT(lp->poly_count[C], 2);
    if (pB >= 0 && pD >= 0) {
        /* the two copies of the light: west of C through B, south of C through D */
        CHECK_NEAR(lp->paths[pB].light_pos[0], -6, 1e-9);
        CHECK_NEAR(lp->paths[pB].light_pos[1], 2, 1e-9);
        CHECK_NEAR(lp->paths[pD].light_pos[0], 2, 1e-9);
        CHECK_NEAR(lp->paths[pD].light_pos[1], -6, 1e-9);
        double up[3] = { 0, 0, 1 };
        double both[3] = { 3, 3, 0 }, eastshadow[3] = { 2.8, 2, 0 }, northshadow[3] = { 2, 2.8, 0 };
        /* Fig. 7f: two independent shadow rays from one light */
        CHECK_EQ_INT(fs_light_visible(w, lp, pB, C, both, up, NULL, NULL), FS_LIGHT_LIT);
        CHECK_EQ_INT(fs_light_visible(w, lp, pD, C, both, up, NULL, NULL), FS_LIGHT_LIT);
        /* the pillar's shadow from the west copy falls east of it, from the south copy north of it */
        CHECK_EQ_INT(fs_light_visible(w, lp, pB, C, eastshadow, up, NULL, NULL), FS_LIGHT_BLOCKED);
        CHECK_EQ_INT(fs_light_visible(w, lp, pD, C, eastshadow, up, NULL, NULL), FS_LIGHT_LIT);
        CHECK_EQ_INT(fs_light_visible(w, lp, pB, C, northshadow, up, NULL, NULL), FS_LIGHT_LIT);
        CHECK_EQ_INT(fs_light_visible(w, lp, pD, C, northshadow, up, NULL, NULL), FS_LIGHT_BLOCKED);
        /* Fig. 7d in C: from a corner the segment toward the west copy meets C's -x wall */
        double corner[3] = { 0.2, 0.2, 0 };
        CHECK_EQ_INT(fs_light_visible(w, lp, pB, C, corner, up, NULL, NULL), FS_LIGHT_WALL);
        /* Toward the west copy (y = 2) a segment from y < 2 rises in y, so it can never leave through
         * C's -y door: here Fig. 7e cannot occur, only Fig. 7d (the wall beside the doorway). */
        double se[3] = { 3.9, 0.3, 0.1 };
        CHECK_EQ_INT(fs_light_visible(w, lp, pB, C, se, up, NULL, NULL), FS_LIGHT_WALL);
        /* count the lit floor cells of each shadow: both shadows exist and are distinct */
        int onlyB = 0, onlyD = 0, lit2 = 0, none = 0;
        for (int i = 0; i < 40; i++)
            for (int j = 0; j < 40; j++) {
                double q[3] = { 0.05 + 0.1 * i, 0.05 + 0.1 * j, 0 };
                if (q[0] > 1.7 && q[0] < 2.3 && q[1] > 1.7 && q[1] < 2.3) continue;
                bool b = fs_light_visible(w, lp, pB, C, q, up, NULL, NULL) == FS_LIGHT_LIT;
                bool dd = fs_light_visible(w, lp, pD, C, q, up, NULL, NULL) == FS_LIGHT_LIT;
                onlyB += b && !dd;
                onlyD += dd && !b;
                lit2 += b && dd;
                none += !b && !dd;
            }
        printf("two shadows: floor of C, 0.1 cells: lit by both %d, only via B %d, only via D %d, by neither %d\n", lit2,
               onlyB, onlyD, none);
        CHECK(lit2 > 0 && onlyB > 0 && onlyD > 0);
    }
    check_agreement("two shadows", w, lp, 2000);
    print_completeness("two shadows", w, 256);
    fs_light_paths_destroy(lp);
    fs_world_destroy(w);
}

/* Sampled paths with too few rays: the shadow rays of the missed paths are missing, and the check
 * says so (the disagreement the report analyses). */
static void test_sampled_agreement(void)
{
    fs_world *w = make_two_shadows();
    fs_light_paths *lp = build(w, FS_LIGHT_SAMPLED, 16);
    fs_light_paths *ex = build(w, FS_LIGHT_EXACT, 0);
    int miss, extra;
    fs_light_paths_diff(ex, lp, &miss, &extra);
    CHECK_EQ_INT(extra, 0);
    fs_light_agreement a;
    fs_light_measure_agreement(w, lp, 600, 7, 400000, &a);
    printf("two shadows with 16 sampled rays: %d paths (exact %d, missed %d): %d/%d points agree, check-only pairs %lld, paths-only %lld\n",
           lp->npaths, ex->npaths, miss, a.points_agree, a.points, a.pairs_check_only, a.pairs_paths_only);
    CHECK_EQ_INT(a.pairs_paths_only, 0); /* a sampled path never lights what the check cannot see */
    if (miss > 0) CHECK(a.pairs_check_only > 0);
    fs_light_paths_destroy(lp);
    fs_light_paths_destroy(ex);
    fs_world_destroy(w);
}


/* Dense brute force for m = 2, independent of everything in engine/light: shoot many rays from q
 * over the circle, walk them through doors with fs_polytope_exit / fs_world_door_at only, and record
 * (light, door sequence) whenever a ray passes within `r` of a light of the polytope it is in.
 * Compared with the LIT paths of the exact set at random points (worlds without objects). */
typedef struct bf_hit {
    int light, n, doors[16];
} bf_hit;

static int bf_point(const fs_world *w, int poly0, const double q[3], int rays, double r, int maxc, double maxd,
                    bf_hit *hits, int max_hits)
{
    int nh = 0;
    for (int i = 0; i < rays; i++) {
        double th = 2 * 3.14159265358979323846 * (i + 0.5) / rays;
        double x[3] = { q[0], q[1], 0 }, d[3] = { cos(th), sin(th), 0 };
        int poly = poly0, skip = -1, n = 0, seq[16];
        double travelled = 0;
        for (;;) {
            double te;
            int f = fs_polytope_exit(&w->polytopes[poly], x, d, skip, &te);
            if (f < 0) break;
            const fs_polytope *P = &w->polytopes[poly];
            int hit = -1;
            for (int l = 0; l < P->light_count; l++) {
                const double *L = w->lights[P->first_light + l].pos;
                double t = (L[0] - x[0]) * d[0] + (L[1] - x[1]) * d[1];
                if (t < 0 || t > te || travelled + t > maxd) continue;
                double px = x[0] + t * d[0] - L[0], py = x[1] + t * d[1] - L[1];
                if (px * px + py * py < r * r) hit = P->first_light + l;
            }
            if (hit >= 0) {
                bf_hit h = { hit, n, { 0 } };
                for (int j = 0; j < n; j++) h.doors[j] = w->doors[seq[n - 1 - j]].twin;
                bool dup = false;
                for (int k = 0; k < nh && !dup; k++)
                    dup = hits[k].light == h.light && hits[k].n == h.n && !memcmp(hits[k].doors, h.doors, sizeof(int) * (size_t)n);
                if (!dup && nh < max_hits) hits[nh++] = h;
                break;
            }
            double xe[3] = { x[0] + te * d[0], x[1] + te * d[1], 0 };
            int door = fs_world_door_at(w, poly, f, xe, 1e-6);
            if (door < 0 || n + 1 > maxc || n >= 16 || travelled + te > maxd) break;
            seq[n++] = door;
            travelled += te;
            fs_door_map_point(&w->doors[door], xe, x);
            fs_door_map_dir(&w->doors[door], d, d);
            poly = w->doors[door].to;
            skip = w->doors[door].to_facet;
        }
    }
    return nh;
}

static void dense_run(const char *name, const fs_world *w, const fs_light_paths *lp, int rays, double r, long long *out_bf_only,
                      long long *out_lit_only)
{
    unsigned long long seed = 77;
    long long both = 0, bf_only = 0, lit_only = 0;
    int points = 0, agree = 0;
    static bf_hit hits[4096];
    for (int pt = 0; pt < 60; pt++) {
        int poly = (int)(fs_test_rand(&seed) * w->npolytopes) % w->npolytopes;
        const fs_polytope *P = &w->polytopes[poly];
        double q[3] = { 0.05 + (P->box_size[0] - 0.1) * fs_test_rand(&seed), 0.05 + (P->box_size[1] - 0.1) * fs_test_rand(&seed), 0 };
        int nh = bf_point(w, poly, q, rays, r, lp->max_crossings, lp->max_distance, hits, 4096);
        int lit = 0, matched = 0;
        for (int i = 0; i < lp->poly_count[poly]; i++)
            lit += fs_light_visible(w, lp, lp->poly_first[poly] + i, poly, q, NULL, NULL, NULL) == FS_LIGHT_LIT;
        for (int k = 0; k < nh; k++) {
            int pi = fs_light_paths_find(lp, poly, hits[k].light, hits[k].n, hits[k].doors);
            if (pi >= 0 && fs_light_visible(w, lp, pi, poly, q, NULL, NULL, NULL) == FS_LIGHT_LIT) matched++;
            else bf_only++;
        }
        both += matched;
        lit_only += lit - matched;
        points++;
        agree += matched == nh && matched == lit;
    }
    printf("dense brute force %-14s (%6d rays, r = %.3f): %d/%d points agree; pairs both %lld, brute-force only %lld, paths only %lld\n",
           name, rays, r, agree, points, both, bf_only, lit_only);
    CHECK(both > 0);
    *out_bf_only = bf_only;
    *out_lit_only = lit_only;
}

/* A ray that passes within r of the light copy while the exact segment to the copy just misses a
 * door edge (by less than r at the door) is a grazing false positive of the brute force: its count
 * must shrink with r. Every lit path must be found by the rays (no paths-only pairs). */
static void test_dense_2d(const char *name, fs_world *w)
{
    fs_light_paths *lp = build(w, FS_LIGHT_EXACT, 0);
    long long bf1, lit1, bf2, lit2;
    dense_run(name, w, lp, 40000, 0.01, &bf1, &lit1);
    dense_run(name, w, lp, 200000, 0.001, &bf2, &lit2);
    CHECK_EQ_INT(lit1, 0);
    CHECK_EQ_INT(lit2, 0);
    CHECK(bf2 <= bf1);
    CHECK(bf2 <= 3);
    fs_light_paths_destroy(lp);
}

static void test_directions(void)
{
    for (int m = 2; m <= 3; m++) {
        double mean[3] = { 0, 0, 0 };
        const int n = 4096;
        for (int i = 0; i < n; i++) {
            double d[3];
            fs_light_direction(m, 5, (uint32_t)i, d);
            CHECK_NEAR(sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]), 1.0, 1e-12);
            if (m == 2) CHECK(d[2] == 0);
            for (int k = 0; k < 3; k++) mean[k] += d[k] / n;
        }
        CHECK(sqrt(mean[0] * mean[0] + mean[1] * mean[1] + mean[2] * mean[2]) < 0.01);
    }
}

static void test_limits(void)
{
    /* A 3-torus with a large budget has more paths than the cap: a clear error, not a hang. */
    fs_world *w = mk(3);
    int P = box(w, "cell", 1, 1, 1);
    door(w, P, FS_BOX_PX, P, FS_BOX_NX, NULL, NULL);
    door(w, P, FS_BOX_PY, P, FS_BOX_NY, NULL, NULL);
    door(w, P, FS_BOX_PZ, P, FS_BOX_NZ, NULL, NULL);
    light(w, P, 0.3, 0.4, 0.45);
    finish(w, P, 32, 200);
    fs_light_config c = fs_light_config_default();
    c.max_paths = 5000;
    fs_light_paths *lp = NULL;
    fs_error err;
    CHECK_EQ_INT(fs_light_paths_build(w, &c, &lp, &err), FS_ERR_LIMIT);
    CHECK(lp == NULL);
    c.max_crossings = 3;
    c.max_distance = 3;
    CHECK_EQ_INT(fs_light_paths_build(w, &c, &lp, &err), FS_OK);
    if (lp) {
        printf("3-torus, max_crossings 3, max_distance 3: %d exact paths\n", lp->npaths);
        check_invariants(w, lp);
        fs_light_paths_destroy(lp);
    }
    fs_world_destroy(w);
    /* The 3-torus of content/levels/bench_torus3.json (light at the centre, full-facet doors): the
     * symmetric windows make clip planes pass exactly through window vertices. A zero-length edge
     * once killed whole beams here (48 of 385 paths lost); sampling and the check both catch it. */
    w = mk(3);
    P = box(w, "cell", 4, 4, 4);
    door(w, P, FS_BOX_PX, P, FS_BOX_NX, NULL, NULL);
    door(w, P, FS_BOX_PY, P, FS_BOX_NY, NULL, NULL);
    door(w, P, FS_BOX_PZ, P, FS_BOX_NZ, NULL, NULL);
    light(w, P, 2, 2, 2);
    finish(w, P, 4, 1000);
    lp = build(w, FS_LIGHT_EXACT, 0);
    CHECK_EQ_INT(lp->npaths, 385);
    check_invariants(w, lp);
    check_agreement("3-torus centre, 4 doors", w, lp, 200);
    print_completeness("3-torus centre, 4 doors", w, 4096);
    fs_light_paths_destroy(lp);
    fs_world_destroy(w);
}

/* ---------------------------------------------------------------- windows (the GPU's culling cone) */

/* The bounding box of P's vertices; true when P is the box [0, box_size] (a box room as made). */
static bool poly_bounds(const fs_world *w, const fs_polytope *P, double lo[3], double hi[3])
{
    for (int k = 0; k < 3; k++) lo[k] = hi[k] = P->nverts > 0 ? P->verts[0][k] : 0.0;
    for (int i = 1; i < P->nverts; i++)
        for (int k = 0; k < 3; k++) {
            lo[k] = fmin(lo[k], P->verts[i][k]);
            hi[k] = fmax(hi[k], P->verts[i][k]);
        }
    bool at_origin = P->nverts > 0;
    for (int k = 0; k < w->m; k++) at_origin = at_origin && lo[k] == 0.0 && hi[k] == P->box_size[k] && hi[k] > 0;
    return at_origin;
}

/* fs_light_path_window against the shadow ray: at random points q of box polytopes, for every path
 * of q's polytope, the smallest signed angle of q inside the cone from the unfolded light over the
 * window (sin of the angle to the nearest cone plane; > 0 inside) against fs_light_visible without a
 * normal. A path that the shadow ray finds open (LIT: it crosses exactly the path's doors; BLOCKED,
 * an object first, is left out) lies inside the cone (the GPU culls at -1e-3: never a lit path), and one it finds
 * closed (WALL, WRONG_DOOR, SHORT) does not lie strictly inside (the cone is the whole test). */
static void check_windows(const char *name, const fs_world *w, const fs_light_paths *lp, int points, uint64_t seed)
{
    double(*win)[3] = malloc(sizeof(double[3]) * FS_LIGHT_MAX_WINDOW_VERTS);
    CHECK(win != NULL);
    if (!win) return;
    long long open = 0, closed = 0, culled = 0, bad_open = 0, bad_closed = 0, blocked = 0;
    double worst_open = 1;
    uint64_t st = seed;
    for (int i = 0; i < points; i++) {
        int poly = (int)((st = st * 6364136223846793005ull + 1442695040888963407ull) >> 33) % w->npolytopes;
        const fs_polytope *P = &w->polytopes[poly];
        double q[3] = { 0, 0, 0 }, lo[3], hi[3];
        bool at_origin = poly_bounds(w, P, lo, hi);
        for (int tries = 0; tries < 64; tries++) {
            for (int k = 0; k < w->m; k++) {
                st = st * 6364136223846793005ull + 1442695040888963407ull;
                double u = 0.001 + 0.998 * (double)(st >> 11) / 9007199254740992.0;
                q[k] = at_origin ? P->box_size[k] * u : lo[k] + (hi[k] - lo[k]) * u;
            }
            /* a box at the origin: the whole box (as before); any other polytope (a cut piece): a
             * point of its bounding box strictly inside it */
            if (at_origin || fs_polytope_sdist(P, q) < -1e-3) break;
        }
        if (!at_origin && !(fs_polytope_sdist(P, q) < -1e-3)) continue;
        for (int pi = lp->poly_first[poly]; pi < lp->poly_first[poly] + lp->poly_count[poly]; pi++) {
            const fs_light_path *pa = &lp->paths[pi];
            if (pa->door_count == 0) continue;
            int n = fs_light_path_window(w, lp, pi, win, FS_LIGHT_MAX_WINDOW_VERTS, NULL);
            fs_light_vis v = fs_light_visible(w, lp, pi, poly, q, NULL, NULL, NULL);
            if (v == FS_LIGHT_BUDGET) continue;
            /* BLOCKED says nothing about the doors: the shadow ray stops at the first object, before
             * it reaches the exit that would tell a wrong door (the lattice's beams, red_blue's balls) */
            if (v == FS_LIGHT_BLOCKED) {
                blocked++;
                continue;
            }
            bool is_open = v == FS_LIGHT_LIT;
            CHECK(n >= (w->m == 2 ? 2 : 3) && n <= FS_LIGHT_MAX_WINDOW_VERTS);
            if (n < (w->m == 2 ? 2 : 3)) continue;
            double c[3] = { 0, 0, 0 }, d[3], dl = 0;
            for (int j = 0; j < n; j++)
                for (int k = 0; k < 3; k++) c[k] += win[j][k] / n;
            for (int k = 0; k < 3; k++) {
                d[k] = q[k] - pa->light_pos[k];
                dl += d[k] * d[k];
            }
            dl = sqrt(dl);
            double s = 1;
            for (int j = 0; j < (w->m == 2 ? 2 : n); j++) {
                double a[3], b[3], nrm[3];
                for (int k = 0; k < 3; k++) {
                    a[k] = win[j][k] - pa->light_pos[k];
                    b[k] = win[(j + 1) % n][k] - pa->light_pos[k];
                }
                if (w->m == 2) {
                    nrm[0] = -a[1];
                    nrm[1] = a[0];
                    nrm[2] = 0;
                } else {
                    nrm[0] = a[1] * b[2] - a[2] * b[1];
                    nrm[1] = a[2] * b[0] - a[0] * b[2];
                    nrm[2] = a[0] * b[1] - a[1] * b[0];
                }
                double nl = sqrt(nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2]);
                if (!(nl > 1e-12 * (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]))) continue;
                double sc = 0, sd = 0;
                for (int k = 0; k < 3; k++) {
                    sc += nrm[k] * (c[k] - pa->light_pos[k]);
                    sd += nrm[k] * d[k];
                }
                double sj = (sc < 0 ? -sd : sd) / (nl * dl);
                if (sj < s) s = sj;
            }
            if (is_open) {
                open++;
                if (s < worst_open) worst_open = s;
                if (s < -1e-6) bad_open++;
            } else {
                closed++;
                if (s < -1e-3) culled++;
                if (s > 1e-6) bad_closed++;
            }
        }
    }
    printf("%-28s windows: %lld open (worst angle inside the cone %+.2e), %lld closed, %lld of them culled at "
           "-1e-3, %lld blocked by an object first; disagreements: %lld open outside, %lld closed inside\n",
           name, open, worst_open, closed, culled, blocked, bad_open, bad_closed);
    CHECK(open > 0 && closed > 0 && culled > 0);
    CHECK_EQ_INT((int)bad_open, 0);
    CHECK_EQ_INT((int)bad_closed, 0);
    free(win);
}

static void test_windows(void)
{
    for (int m = 2; m <= 3; m++) {
        fs_world *w = make_house(m);
        fs_light_paths *lp = build(w, FS_LIGHT_EXACT, 0);
        check_windows(m == 2 ? "house m=2" : "house m=3", w, lp, 400, 1);
        fs_light_paths_destroy(lp);
        fs_world_destroy(w);
    }
    /* a patch door (the periodic corridor), and the 3-torus of the bench levels at 3 doors */
    for (int m = 2; m <= 3; m++) {
        fs_world *w = mk(m);
        int P = box(w, "corridor", 4, 4, m == 3 ? 3 : 0);
        const double r[4] = { 1.5, 2.5, 0, 3 };
        door(w, P, FS_BOX_PX, P, FS_BOX_NX, r, NULL);
        light(w, P, 1, 1.4, m == 3 ? 1.5 : 0);
        finish(w, P, 12, 60);
        fs_light_paths *lp = build(w, FS_LIGHT_EXACT, 0);
        check_windows(m == 2 ? "periodic m=2" : "periodic m=3", w, lp, 400, 2);
        fs_light_paths_destroy(lp);
        fs_world_destroy(w);
    }
    fs_world *w = mk(3);
    int P = box(w, "cell", 4, 4, 4);
    door(w, P, FS_BOX_PX, P, FS_BOX_NX, NULL, NULL);
    door(w, P, FS_BOX_PY, P, FS_BOX_NY, NULL, NULL);
    door(w, P, FS_BOX_PZ, P, FS_BOX_NZ, NULL, NULL);
    light(w, P, 2, 2, 2);
    finish(w, P, 3, 1000);
    fs_light_paths *lp = build(w, FS_LIGHT_EXACT, 0);
    check_windows("3-torus centre, 3 doors", w, lp, 100, 3);
    fs_light_paths_destroy(lp);
    fs_world_destroy(w);
}

#ifdef FS_TEST_CONTENT_DIR
/* Cut worlds (fs_door.cut, made as foldspace concat makes them): a path's light comes through any
 * part of each designed door it takes, and its window is taken through the whole designed door
 * (every part of the door's group). The same check as above, at random points of the pieces: the
 * bench 3-torus cell and the beam lattice cut into 27 boxes (torus_cut, lattice_cut), and red_blue
 * with red cut into 2 slabs and blue into 3. */
static fs_world *load_level(const char *name)
{
    char path[1200];
    snprintf(path, sizeof path, "%s/levels/%s.json", FS_TEST_CONTENT_DIR, name);
    fs_world *w = NULL;
    fs_error err = { 0 };
    fs_status st = fs_level_load(path, &w, &err);
    if (st) fprintf(stderr, "%s: %s\n", path, err.msg);
    CHECK(st == FS_OK);
    return w;
}

static void test_windows_cut(void)
{
    const char *cells[2] = { "bench_torus3", "bench_lattice" };
    for (int i = 0; i < 2; i++) {
        fs_world *w0 = load_level(cells[i]), *wc = NULL;
        if (!w0) continue;
        int ns = 0;
        char why[2400];
        fs_error err = { 0 };
        CHECK(fs_concat_split_self_meeting(w0, 16, &wc, &ns, why, sizeof why, &err) == FS_OK);
        CHECK_EQ_INT(ns, 13);
        if (wc) {
            CHECK(wc->has_cut_doors && wc->npolytopes == 27);
            /* the budget the GPU scene gives these periodic levels, one crossing more */
            fs_light_config c = fs_light_config_default();
            c.max_crossings = 3;
            c.min_attenuation = 1.0 / 256.0;
            fs_light_paths *lp = NULL;
            CHECK(fs_light_paths_build(wc, &c, &lp, &err) == FS_OK);
            if (lp) check_windows(i == 0 ? "torus_cut, 3 doors" : "lattice_cut, 3 doors", wc, lp, 150, 5 + i);
            fs_light_paths_destroy(lp);
        }
        fs_world_destroy(wc);
        fs_world_destroy(w0);
    }
    fs_world *w0 = load_level("red_blue");
    if (!w0) return;
    fs_world *w1 = NULL, *w2 = NULL;
    fs_error err = { 0 };
    int red = fs_world_find_polytope(w0, "red");
    CHECK(red >= 0 && fs_concat_split_box(w0, red, 0, 2, &w1, &err) == FS_OK);
    int blue = w1 ? fs_world_find_polytope(w1, "blue") : -1;
    CHECK(blue >= 0 && fs_concat_split_box(w1, blue, 0, 3, &w2, &err) == FS_OK);
    if (!w2) fprintf(stderr, "red_blue cut: %s\n", err.msg);
    if (w2) {
        CHECK(w2->has_cut_doors && w2->npolytopes == w0->npolytopes + 3);
        fs_light_paths *lp = build(w2, FS_LIGHT_EXACT, 0);
        if (lp) check_windows("red_blue cut 2 + 3", w2, lp, 400, 8);
        fs_light_paths_destroy(lp);
    }
    fs_world_destroy(w2);
    fs_world_destroy(w1);
    fs_world_destroy(w0);
}
#endif

int main(void)
{
    test_directions();
    test_two_rooms();
    test_house();
    test_periodic();
    test_torus();
    test_shadow_cases();
    test_two_shadows();
    test_sampled_agreement();
    test_limits();
    test_windows();
#ifdef FS_TEST_CONTENT_DIR
    test_windows_cut();
#endif
    {
        fs_world *w = make_house(2);
        test_dense_2d("house m=2", w);
        fs_world_destroy(w);
        w = mk(2);
        int P = box(w, "corridor", 4, 4, 0);
        const double r[4] = { 1.5, 2.5, 0, 0 };
        door(w, P, FS_BOX_PX, P, FS_BOX_NX, r, NULL);
        light(w, P, 1, 1.4, 0);
        finish(w, P, 12, 60);
        test_dense_2d("periodic m=2", w);
        fs_world_destroy(w);
    }
    return TEST_RESULT();
}
