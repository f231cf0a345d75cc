/* test_concat_cut.c - cutting a polytope by any plane (fs_concat_cut_plane) and the planner of
 * oblique cuts (fs_concat_plan_loop_cuts), on the CPU, checked by independent means: the pieces'
 * volumes add up to the room's (divergence theorem over their facets), the door patches' areas are
 * kept, the cut face is glued by the identity, everything the room held is still held by a piece;
 * bad planes give errors; the planner cuts two_shadows' oblique loop and its fold passes, and it
 * leaves red_blue's loop (along the rooms' axes) to the box cuts.
 * Usage: test_concat_cut (content directory compiled in) */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "fs_concat.h"
#include "fs_level.h"
#include "fs_test.h"

/* Volume of a convex polytope: sum over facets of area x (distance of the plane from an inner point) / 3. */
static double volume(const fs_polytope *P)
{
    double v = 0;
    for (int f = 0; f < P->nfacets; f++) {
        const fs_facet *F = &P->facets[f];
        double s[3] = { 0, 0, 0 };
        const double *a = P->verts[F->verts[0]];
        for (int k = 1; k + 1 < F->nverts; k++) {
            const double *b = P->verts[F->verts[k]], *c = P->verts[F->verts[k + 1]];
            double e1[3] = { b[0] - a[0], b[1] - a[1], b[2] - a[2] }, e2[3] = { c[0] - a[0], c[1] - a[1], c[2] - a[2] };
            s[0] += e1[1] * e2[2] - e1[2] * e2[1];
            s[1] += e1[2] * e2[0] - e1[0] * e2[2];
            s[2] += e1[0] * e2[1] - e1[1] * e2[0];
        }
        double area = 0.5 * sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
        double h = F->offset - (F->normal[0] * P->centroid[0] + F->normal[1] * P->centroid[1] + F->normal[2] * P->centroid[2]);
        v += area * h / 3;
    }
    return v;
}

static double patch_area(const fs_door *d)
{
    double s[3] = { 0, 0, 0 };
    for (int k = 1; k + 1 < d->npatch; k++) {
        const double *a = d->patch[0], *b = d->patch[k], *c = d->patch[k + 1];
        double e1[3] = { b[0] - a[0], b[1] - a[1], b[2] - a[2] }, e2[3] = { c[0] - a[0], c[1] - a[1], c[2] - a[2] };
        s[0] += e1[1] * e2[2] - e1[2] * e2[1];
        s[1] += e1[2] * e2[0] - e1[0] * e2[2];
        s[2] += e1[0] * e2[1] - e1[1] * e2[0];
    }
    return 0.5 * sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
}

/* Area of the door patches leaving polytopes [p0, p1) for polytope `to`. */
static double door_area(const fs_world *w, int p0, int p1, int to)
{
    double a = 0;
    for (int i = 0; i < w->ndoors; i++)
        if (w->doors[i].from >= p0 && w->doors[i].from < p1 && w->doors[i].to == to) a += patch_area(&w->doors[i]);
    return a;
}

int main(void)
{
    fs_error err = { 0 };
    fs_world *w = NULL, *c = NULL;
    char path[1200];
    snprintf(path, sizeof path, "%s/levels/two_shadows.json", FS_TEST_CONTENT_DIR);
    CHECK(fs_level_load(path, &w, &err) == FS_OK);
    if (!w) return TEST_RESULT();
    int A = fs_world_find_polytope(w, "A"), B = fs_world_find_polytope(w, "B"), D = fs_world_find_polytope(w, "D");
    CHECK(A >= 0 && B >= 0 && D >= 0);
    /* x + y = 6 crosses A's doors to B (x = 4, y 1.25..2.75) and to D, not its lamp (x + y 3.2..4.8) */
    const double nrm[3] = { 1, 1, 0 };
    CHECK(fs_concat_cut_plane(w, A, nrm, 6, &c, &err) == FS_OK);
    if (c) {
        CHECK_EQ_INT(c->npolytopes, w->npolytopes + 1);
        CHECK_EQ_INT(c->nobjects, w->nobjects);
        CHECK_EQ_INT(c->nlights, w->nlights);
        double v0 = volume(&w->polytopes[A]), v1 = volume(&c->polytopes[A]), v2 = volume(&c->polytopes[A + 1]);
        printf("A: volume %.12g, pieces %.12g + %.12g = %.12g\n", v0, v1, v2, v1 + v2);
        CHECK_NEAR(v0, 48.0, 1e-9);
        CHECK_NEAR(v1 + v2, v0, 1e-9);
        /* the piece x + y <= 6 holds a corner triangle's complement: its volume in closed form */
        CHECK_NEAR(v2, 0.5 * 2 * 2 * 3, 1e-9);
        int Bc = fs_world_find_polytope(c, "B"), Dc = fs_world_find_polytope(c, "D");
        double ab0 = door_area(w, A, A + 1, B), ab1 = door_area(c, A, A + 2, Bc);
        double ad0 = door_area(w, A, A + 1, D), ad1 = door_area(c, A, A + 2, Dc);
        printf("door A-B: area %.12g, after the cut %.12g; A-D %.12g, %.12g\n", ab0, ab1, ad0, ad1);
        CHECK_NEAR(ab0, 1.5 * 2.2, 1e-12);
        CHECK_NEAR(ab1, ab0, 1e-9);
        CHECK_NEAR(ad1, ad0, 1e-9);
        CHECK(door_area(c, A, A + 1, Bc) > 0 && door_area(c, A + 1, A + 2, Bc) > 0); /* the patch was cut in two */
        /* the cut face: one door each way between the pieces, the identity */
        int glued = 0;
        for (int i = 0; i < c->ndoors; i++) {
            const fs_door *d = &c->doors[i];
            if (!((d->from == A && d->to == A + 1) || (d->from == A + 1 && d->to == A))) continue;
            glued++;
            double e = 0;
            for (int r = 0; r < 3; r++)
                for (int k = 0; k < 4; k++) e = fmax(e, fabs(d->xform[r][k] - (r == k)));
            CHECK(e < 1e-12);
            CHECK_NEAR(patch_area(d), 2 * sqrt(2.0) * 3, 1e-9); /* the cut face: the diagonal 2 sqrt 2 x 3 */
        }
        CHECK_EQ_INT(glued, 2);
        /* the lamp and the light stay in the piece that holds them */
        for (int i = 0; i < c->nobjects; i++)
            if (!strcmp(c->objects[i].name, "lamp_panel")) CHECK_EQ_INT(c->objects[i].polytope, A);
        CHECK_EQ_INT(c->lights[0].polytope, A);
    }
    fs_world_destroy(c);
    c = NULL;
    /* bad planes: one that misses A, one through the lamp panel, a zero normal */
    const double zx[3] = { 1, 0, 0 }, z0[3] = { 0, 0, 0 };
    memset(&err, 0, sizeof err);
    CHECK(fs_concat_cut_plane(w, A, zx, 10, &c, &err) == FS_ERR_GEOMETRY && !c);
    printf("plane x = 10: %s\n", err.msg);
    CHECK(strstr(err.msg, "does not cut") != NULL);
    memset(&err, 0, sizeof err);
    CHECK(fs_concat_cut_plane(w, A, nrm, 4, &c, &err) == FS_ERR_GEOMETRY && !c);
    printf("plane x + y = 4: %s\n", err.msg);
    CHECK(strstr(err.msg, "lamp_panel") != NULL);
    memset(&err, 0, sizeof err);
    CHECK(fs_concat_cut_plane(w, A, z0, 1, &c, &err) == FS_ERR_VALUE && !c);
    printf("zero normal: %s\n", err.msg);

    /* the planner: two_shadows' loop is a translation by (8, -8, 0), oblique to every room */
    int ncuts = 0;
    char log[800];
    fs_concat_result fold;
    CHECK(fs_concat_plan_loop_cuts(w, NULL, &c, &ncuts, &fold, log, sizeof log, &err) == FS_OK);
    printf("two_shadows: %d cut(s): %s\n%s\n", ncuts, log, fold.message);
    CHECK(c != NULL);
    CHECK(strstr(log, "(8, -8, 0)") != NULL);
    CHECK_EQ_INT(fold.outcome, FS_CONCAT_OK);
    CHECK_EQ_INT(fold.n, 4);
    if (c) {
        CHECK_EQ_INT(c->npolytopes, w->npolytopes + ncuts);
        CHECK_EQ_INT(c->nobjects, w->nobjects);
        double vw = 0, vc = 0;
        for (int i = 0; i < w->npolytopes; i++) vw += volume(&w->polytopes[i]);
        for (int i = 0; i < c->npolytopes; i++) vc += volume(&c->polytopes[i]);
        CHECK_NEAR(vc, vw, 1e-9);
    }
    fs_concat_result_free(&fold);
    fs_world_destroy(c);
    c = NULL;
    fs_world_destroy(w);
    w = NULL;
    /* red_blue: its loop runs along the rooms' x axes, the box cuts' case: nothing planned */
    snprintf(path, sizeof path, "%s/levels/red_blue.json", FS_TEST_CONTENT_DIR);
    CHECK(fs_level_load(path, &w, &err) == FS_OK);
    if (w) {
        CHECK(fs_concat_plan_loop_cuts(w, NULL, &c, &ncuts, &fold, log, sizeof log, &err) == FS_OK);
        CHECK(c == NULL);
        CHECK_EQ_INT(ncuts, 0);
        fs_concat_result_free(&fold);
    }
    fs_world_destroy(w);
    w = NULL;
    /* guides' walks (fs_concat_options.keepout): red/blue's red room is cut at x = 2.1 by default,
     * between the mirror ball and the red cube; a walk along y at x = 2.1 moves the cut off it (red
     * is then cut in 3 where the ball and the cube leave room), and it still closes with no joint */
    snprintf(path, sizeof path, "%s/levels/red_blue.json", FS_TEST_CONTENT_DIR);
    CHECK(fs_level_load(path, &w, &err) == FS_OK);
    for (int with = 0; with < 2 && w; with++) {
        fs_concat_keepout walk = { .room = "red", .a = { 2.1, 0.5, 0.32 }, .b = { 2.1, 2.2, 0.32 }, .radius = 0.32, .what = "a test walk" };
        fs_concat_options o = { .seed = 1, .restarts = 4 };
        if (with) {
            o.keepout = &walk;
            o.nkeepout = 1;
        }
        fs_world *cw = NULL;
        fs_concat_problem *cp = NULL;
        fs_concat_result cr;
        CHECK(fs_concat_solve_by_cuts(w, &o, 0, &cw, &cp, &cr, log, sizeof log, &err) == FS_OK);
        CHECK_EQ_INT(cr.outcome, FS_CONCAT_OK);
        CHECK_EQ_INT(cr.njoints, 0);
        CHECK(cw != NULL);
        double nearest = INFINITY; /* the red pieces' inner faces against the walk's x */
        int pieces = 0;
        for (int i = 0; cw && i < cw->npolytopes; i++) {
            if (strncmp(cw->polytopes[i].name, "red_", 4)) continue;
            pieces++;
            double lo = INFINITY, hi = -INFINITY;
            for (int v = 0; v < cw->polytopes[i].nverts; v++) {
                lo = fmin(lo, cw->polytopes[i].verts[v][0]);
                hi = fmax(hi, cw->polytopes[i].verts[v][0]);
            }
            if (lo > 1e-9) nearest = fmin(nearest, fabs(lo - 2.1));
            if (hi < 4 - 1e-9) nearest = fmin(nearest, fabs(hi - 2.1));
        }
        printf("red/blue %s the walk: red in %d piece(s), nearest cut %.3g from x = 2.1: %s\n", with ? "with" : "without", pieces,
               nearest, log);
        if (with) CHECK(pieces >= 2 && nearest >= walk.radius);
        else CHECK(pieces >= 2 && nearest < walk.radius); /* the control: without it a cut does cross the walk */
        fs_concat_result_free(&cr);
        fs_concat_problem_destroy(cp);
        fs_world_destroy(cw);
    }
    fs_world_destroy(w);
    w = NULL;
    /* a cone: two 90-degree rooms round one edge (tests/concat/data/cone180.json); the planner cuts
     * them by planes through the edge and folds the wedges into a pyramid in R^4 */
    snprintf(path, sizeof path, "%s/data/cone180.json", FS_TEST_SOURCE_DIR);
    CHECK(fs_level_load(path, &w, &err) == FS_OK);
    if (w) {
        fs_concat_loop L[2];
        CHECK_EQ_INT(fs_concat_loops(w, L, 2), 1);
        CHECK(fabs(L[0].angle_deg - 180) < 1e-9 && L[0].axis_meets_rooms && fabs(L[0].t_along) < 1e-12);
        CHECK(fs_concat_plan_loop_cuts(w, NULL, &c, &ncuts, &fold, log, sizeof log, &err) == FS_OK);
        printf("cone180: %d cut(s): %s\n%s\n", ncuts, log, fold.message);
        CHECK(c != NULL);
        CHECK(strstr(log, "a cone of 180 deg") != NULL);
        CHECK_EQ_INT(fold.outcome, FS_CONCAT_OK);
        CHECK_EQ_INT(fold.n, 4);
        if (c) { /* the same rooms: the pieces' volumes add up */
            double vw = 0, vc = 0;
            for (int i = 0; i < w->npolytopes; i++) vw += volume(&w->polytopes[i]);
            for (int i = 0; i < c->npolytopes; i++) vc += volume(&c->polytopes[i]);
            CHECK_NEAR(vc, vw, 1e-9);
            CHECK_EQ_INT(c->nobjects, w->nobjects);
        }
        fs_concat_result_free(&fold);
        fs_world_destroy(c);
        c = NULL;
    }
    fs_world_destroy(w);
    w = NULL;
    /* the loops of every demo level and their holonomies (docs/concat.md, "Loops whose holonomy is
     * a rotation"): printed, and the kinds the planner's choices rest on checked */
    static const char *const levels[] = { "house3_4d", "pillared", "pillared_fig18", "red_blue", "ring8_4d",
                                          "seasons", "tunnel", "two_shadows" };
    for (size_t li = 0; li < sizeof levels / sizeof levels[0]; li++) {
        snprintf(path, sizeof path, "%s/levels/%s.json", FS_TEST_CONTENT_DIR, levels[li]);
        CHECK(fs_level_load(path, &w, &err) == FS_OK);
        if (!w) continue;
        fs_concat_loop L[16];
        int nl = fs_concat_loops(w, L, 16);
        CHECK(nl >= 0 && nl <= 16);
        printf("%s: %d loop(s)\n", levels[li], nl);
        int rot = 0, cone = 0, trans = 0;
        for (int k = 0; k < nl && k < 16; k++) {
            const fs_door *d = &w->doors[L[k].door];
            printf("  through %s-%s, %d rooms: det %+.0f, rotation %.4g deg about (%.3g, %.3g, %.3g)%s, t = (%.4g, %.4g, %.4g), "
                   "along the axis %.3g\n",
                   w->polytopes[d->from].name, w->polytopes[d->to].name, L[k].nrooms, L[k].det, L[k].angle_deg, L[k].axis[0],
                   L[k].axis[1], L[k].axis[2], L[k].axis_meets_rooms ? ", the axis through its rooms" : "", L[k].t[0], L[k].t[1],
                   L[k].t[2], L[k].t_along);
            CHECK(fabs(fabs(L[k].det) - 1) < 1e-9);
            if (L[k].angle_deg > 1e-6) rot++, cone += L[k].axis_meets_rooms;
            else trans++;
        }
        if (!strcmp(levels[li], "seasons")) CHECK_EQ_INT(nl, 0); /* a star of rooms: no loop at all */
        if (!strcmp(levels[li], "two_shadows") || !strcmp(levels[li], "red_blue")) CHECK(nl == 1 && trans == 1);
        /* house3_4d: three rooms round one edge, 270 degrees: a cone whose holonomy is a quarter turn;
         * pillared: eight quarter-rooms round the pillar, 360 degrees: no holonomy */
        if (!strcmp(levels[li], "house3_4d")) CHECK(nl == 1 && rot == 1 && cone == 1 && fabs(L[0].angle_deg - 90) < 1e-9);
        if (!strcmp(levels[li], "pillared")) CHECK(nl == 1 && rot == 0 && fabs(L[0].t[0]) + fabs(L[0].t[1]) + fabs(L[0].t[2]) < 1e-9);
        fs_world_destroy(w);
        w = NULL;
    }
    return TEST_RESULT();
}
