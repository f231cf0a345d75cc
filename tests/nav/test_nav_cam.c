/* test_nav_cam.c - the free camera (paper Sec. 3.2, 4.1, App. A): a 10^5-step random walk with random
 * looks in every demo level keeps the basis orthonormal and tangent, the position inside a polytope,
 * and the intrinsic and n-D states in agreement; a straight walk around the three-room house comes
 * back turned by 90 degrees (the 270 degree angle sum of Fig. 8), as the door isometries predict. */
#include "nav_test_util.h"

#define STEPS 100000

static double intrinsic_orth(const fs_nav_cam *c, int m)
{
    const double *b[3] = { c->view, c->up, c->left };
    int k = 3;
    double e = 0;
    for (int i = 0; i < k; i++)
        for (int j = 0; j < k; j++) {
            double d = b[i][0] * b[j][0] + b[i][1] * b[j][1] + b[i][2] * b[j][2];
            e = fmax(e, fabs(d - (i == j)));
        }
    if (m == 2) e = fmax(e, fabs(c->view[2]) + fabs(c->left[2]));
    return e;
}

static void random_walk(const char *name)
{
    fs_world *w = nav_test_load(name);
    CHECK(w != NULL);
    if (!w) return;
    fs_nav_cam c;
    fs_nav_cam_from_world(&c, w);
    fs_nav_cam_nd nd;
    bool has_nd = fs_nav_cam_nd_init(&nd, w, &c);
    double residual = has_nd ? fs_world_pose_residual(w) : 0;
    unsigned long long seed = 0x9E3779B97F4A7C15ull ^ (unsigned long long)strlen(name);
    double max_orth = 0, max_in = -INFINITY, max_nd_orth = 0, max_nd_tan = 0, max_diff = 0;
    int mismatch = 0;
    for (int s = 0; s < STEPS; s++) {
        double a = (fs_test_rand(&seed) - 0.5) * 0.2, b = (fs_test_rand(&seed) - 0.5) * 0.2;
        double fwd = 0.2 + 0.8 * fs_test_rand(&seed), right = fs_test_rand(&seed) - 0.5, up = fs_test_rand(&seed) - 0.5;
        double dt = 0.05, speed = 3.0;
        fs_nav_cam_look(&c, w->m, a, b);
        double d[3];
        fs_nav_cam_velocity(&c, speed * fwd, speed * right, speed * up, dt, d);
        fs_nav_cam_move(&c, w, d);
        max_orth = fmax(max_orth, intrinsic_orth(&c, w->m));
        max_in = fmax(max_in, fs_polytope_sdist(&w->polytopes[c.poly], c.pos));
        if (has_nd) {
            fs_nav_cam_nd_look(&nd, w, a, b);
            fs_vec dv = fs_nav_cam_nd_velocity(&nd, speed * fwd, speed * right, speed * up, dt);
            fs_nav_cam_nd_move(&nd, w, dv);
            double oe, te;
            fs_nav_cam_nd_errors(&nd, w, &oe, &te);
            max_nd_orth = fmax(max_nd_orth, oe);
            max_nd_tan = fmax(max_nd_tan, te);
            double diff = fs_nav_cam_compare(w, &c, &nd);
            if (!(diff < INFINITY)) {
                if (mismatch++ < 3) fprintf(stderr, "%s step %d: intrinsic in %d, n-D in %d\n", name, s, c.poly, nd.poly);
                fs_nav_cam_nd_init(&nd, w, &c); /* resync to keep checking the rest */
            } else {
                max_diff = fmax(max_diff, diff);
            }
        }
    }
    printf("%-20s m=%d n=%d crossings %7d | orth %.2e inside %.2e | n-D orth %.2e tangent %.2e | agree %.2e (residual %.1e)\n",
           name, w->m, w->n, c.crossings, max_orth, max_in, max_nd_orth, max_nd_tan, max_diff, residual);
    CHECK(max_orth < 1e-9);
    CHECK(max_in < 1e-9);
    CHECK(c.crossings > 10);
    if (has_nd) {
        CHECK(max_nd_orth < 1e-9);
        CHECK(max_nd_tan < 1e-9);
        CHECK_EQ_INT(mismatch, 0);
        /* exact poses agree to rounding; with residual gaps the n-D picture drifts by up to the
         * residual at each crossing and is projected back, so bound it loosely */
        CHECK(max_diff < 1e-7 + 10 * residual * (nd.crossings + 1));
    }
    fs_world_destroy(w);
}

static int door_between(const fs_world *w, int a, int b)
{
    for (int d = 0; d < w->ndoors; d++)
        if (w->doors[d].from == a && w->doors[d].to == b) return d;
    return -1;
}

static void patch_centre(const fs_door *D, double c[3])
{
    c[0] = c[1] = c[2] = 0;
    for (int i = 0; i < D->npatch; i++)
        for (int k = 0; k < 3; k++) c[k] += D->patch[i][k] / D->npatch;
}

/* Walk red -> blue -> gray -> red through the centres of rooms and doors without ever turning the
 * camera (its basis is carried along unchanged, i.e. parallel transported). Back in red it faces a
 * direction turned by the holonomy of the loop: 360 - 270 = 90 degrees. */
static void house_loop(const char *name)
{
    fs_world *w = nav_test_load(name);
    CHECK(w != NULL);
    if (!w) return;
    int R = fs_world_find_polytope(w, "red"), B = fs_world_find_polytope(w, "blue"), G = fs_world_find_polytope(w, "gray");
    CHECK(R >= 0 && B >= 0 && G >= 0);
    int loop[4] = { R, B, G, R };
    double h = w->m == 3 ? 1.5 : 0.0;
    double start[3] = { 2, 2, h }, view0[3] = { 1, 0, 0 }, up0[3] = { 0, 0, 1 };
    fs_nav_cam c;
    fs_nav_cam_init(&c, w, R, start, view0, up0);
    fs_nav_cam_nd nd;
    bool has_nd = fs_nav_cam_nd_init(&nd, w, &c);
    double pred[4][4];
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) pred[i][j] = i == j;
    for (int leg = 0; leg < 3; leg++) {
        int d = door_between(w, loop[leg], loop[leg + 1]);
        CHECK(d >= 0);
        if (d < 0) break;
        CHECK_EQ_INT(c.poly, loop[leg]);
        double target[3], delta[3];
        patch_centre(&w->doors[d], target);
        target[2] = h;
        for (int k = 0; k < 3; k++) delta[k] = (target[k] - c.pos[k]) * 1.1; /* 10% past the door */
        fs_nav_cam_move(&c, w, delta);
        if (has_nd) fs_nav_cam_nd_move(&nd, w, fs_pose_dir(w, loop[leg], delta));
        CHECK_EQ_INT(c.poly, loop[leg + 1]);
        double cen[3] = { 2, 2, h };
        for (int k = 0; k < 3; k++) delta[k] = cen[k] - c.pos[k];
        fs_nav_cam_move(&c, w, delta);
        if (has_nd) fs_nav_cam_nd_move(&nd, w, fs_pose_dir(w, c.poly, delta));
        /* the geometry's prediction: compose the door isometries' linear parts */
        double t[4][4];
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < 4; j++) {
                t[i][j] = 0;
                for (int k = 0; k < 4; k++) t[i][j] += w->doors[d].xform[i][k] * pred[k][j];
            }
        memcpy(pred, t, sizeof t);
    }
    CHECK_EQ_INT(c.poly, R);
    CHECK_NEAR(c.pos[0], 2, 1e-9);
    CHECK_NEAR(c.pos[1], 2, 1e-9);
    double pv[3];
    for (int i = 0; i < 3; i++) pv[i] = pred[i][0] * view0[0] + pred[i][1] * view0[1] + pred[i][2] * view0[2];
    double turned = nav_test_angle_z(view0, c.view) * 180 / M_PI;
    double predicted = nav_test_angle_z(view0, pv) * 180 / M_PI;
    printf("%s: walked red->blue->gray->red, view turned by %.9f degrees (door isometries predict %.9f; "
           "angle sum at the shared edge 270, so 360 - 270 = 90)\n",
           name, turned, predicted);
    CHECK_NEAR(fabs(turned), 90.0, 1e-7);
    CHECK_NEAR(turned, predicted, 1e-7);
    CHECK_NEAR(c.view[2], 0, 1e-12);
    if (has_nd) {
        double diff = fs_nav_cam_compare(w, &c, &nd);
        printf("%s: n-D camera agrees to %.2e\n", name, diff);
        CHECK(diff < 1e-9);
    }
    fs_world_destroy(w);
}

/* A polytope folded back onto its neighbour's flat (dihedral angle 0: v2 = -v1, where the rotation
 * between v1 and v2 is ambiguous): the n-D camera must still agree with the intrinsic one. */
static void fold_back(void)
{
    fs_world *w = fs_world_create(3);
    fs_error err = { 0 };
    fs_material mat = { .name = "m", .diffuse = { 0.5f, 0.5f, 0.5f } };
    int mi, a, b;
    double size[3] = { 4, 4, 3 };
    fs_world_add_material(w, &mat, &mi, &err);
    fs_world_add_box(w, "A", size, mi, &a, &err);
    fs_world_add_box(w, "B", size, mi, &b, &err);
    CHECK(fs_world_add_door(w, a, FS_BOX_PX, 0, NULL, b, FS_BOX_NX, 0, NULL, NULL, NULL, &err) == FS_OK);
    double oa[4] = { 0, 0, 0, 0 }, ob[4] = { 4, 0, 0, 0 };
    double ta[12] = { 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0 }, tb[12] = { -1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0 };
    double nb[4] = { 0, 0, 0, -1 };
    CHECK(fs_world_set_pose(w, a, 4, oa, ta, NULL, &err) == FS_OK);
    CHECK(fs_world_set_pose(w, b, 4, ob, tb, nb, &err) == FS_OK);
    w->camera.polytope = a;
    w->camera.pos[0] = 1;
    w->camera.pos[1] = 2;
    w->camera.pos[2] = 1.5;
    w->camera.view[0] = 1;
    w->camera.up[2] = 1;
    w->camera.fov_deg = 70;
    fs_status st = fs_world_finalize(w, &err);
    if (st) fprintf(stderr, "fold: %s\n", err.msg);
    CHECK(st == FS_OK);
    fs_nav_cam c;
    fs_nav_cam_from_world(&c, w);
    fs_nav_cam_nd nd;
    CHECK(fs_nav_cam_nd_init(&nd, w, &c));
    fs_nav_cam_look(&c, 3, 0.3, 0.1);
    fs_nav_cam_nd_look(&nd, w, 0.3, 0.1);
    double d[3];
    fs_nav_cam_velocity(&c, 1, 0, 0, 4.0, d);
    fs_vec dv = fs_nav_cam_nd_velocity(&nd, 1, 0, 0, 4.0);
    fs_nav_cam_move(&c, w, d);
    fs_nav_cam_nd_move(&nd, w, dv);
    CHECK_EQ_INT(c.poly, b);
    double diff = fs_nav_cam_compare(w, &c, &nd);
    printf("folded neighbour (v2 = -v1): intrinsic and n-D cameras agree to %.2e\n", diff);
    CHECK(diff < 1e-9);
    fs_world_destroy(w);
}

int main(void)
{
    fold_back();
    char **levels = nav_test_levels();
    int n = 0;
    for (int i = 0; levels[i]; i++, n++) random_walk(levels[i]);
    CHECK(n >= 4);
    nav_test_levels_free(levels);
    house_loop("house3_4d.json");
    house_loop("house3_2d.json");
    return TEST_RESULT();
}
