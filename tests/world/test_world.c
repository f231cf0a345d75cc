/* test_world.c - the world model: canonical boxes, the gluing isometry derived from a vertex
 * correspondence (against closed-form maps), congruence and bijection errors, door patch lookup,
 * ray exits, poses and their residual. */
#include <math.h>
#include <string.h>

#include "fs_test.h"
#include "fs_world.h"

static int add_mat(fs_world *w, const char *name)
{
    fs_material m;
    memset(&m, 0, sizeof m);
    snprintf(m.name, sizeof m.name, "%s", name);
    m.diffuse[0] = m.diffuse[1] = m.diffuse[2] = 0.5f;
    int idx = -1;
    fs_error e;
    CHECK(fs_world_add_material(w, &m, &idx, &e) == FS_OK);
    return idx;
}

static void apply(const fs_door *d, const double x[3], double y[3]) { fs_door_map_point(d, x, y); }

static void test_box_and_translation_door(void)
{
    fs_world *w = fs_world_create(3);
    int mat = add_mat(w, "wall");
    double s[3] = { 4, 3, 2.5 };
    int a, b, d;
    fs_error e;
    CHECK(fs_world_add_box(w, "a", s, mat, &a, &e) == FS_OK);
    CHECK(fs_world_add_box(w, "b", s, mat, &b, &e) == FS_OK);
    const fs_polytope *pa = &w->polytopes[a];
    CHECK_EQ_INT(pa->nfacets, 6);
    for (int f = 0; f < 6; f++) {
        /* every facet vertex lies on the facet plane, every vertex inside */
        for (int j = 0; j < 4; j++)
            CHECK_NEAR(pa->facets[f].normal[0] * pa->verts[pa->facets[f].verts[j]][0] + pa->facets[f].normal[1] * pa->verts[pa->facets[f].verts[j]][1] +
                           pa->facets[f].normal[2] * pa->verts[pa->facets[f].verts[j]][2],
                       pa->facets[f].offset, 1e-12);
    }
    CHECK(fs_world_add_door(w, a, FS_BOX_PX, 0, NULL, b, FS_BOX_NX, 0, NULL, NULL, &d, &e) == FS_OK);
    /* +x of a glued to -x of b by the identity correspondence: x_b = x_a - 4 */
    const fs_door *door = &w->doors[d];
    double x[3] = { 4, 1.2, 0.7 }, y[3];
    apply(door, x, y);
    CHECK_NEAR(y[0], 0, 1e-12);
    CHECK_NEAR(y[1], 1.2, 1e-12);
    CHECK_NEAR(y[2], 0.7, 1e-12);
    double v[3] = { 0.6, 0.8, 0 }, vv[3];
    fs_door_map_dir(door, v, vv);
    CHECK_NEAR(vv[0], 0.6, 1e-12);
    CHECK_NEAR(vv[1], 0.8, 1e-12);
    CHECK(door->residual < 1e-12);
    /* twin is the inverse */
    const fs_door *tw = &w->doors[door->twin];
    double z[3];
    apply(tw, y, z);
    CHECK_NEAR(z[0], x[0], 1e-12);
    CHECK_NEAR(z[1], x[1], 1e-12);
    CHECK_NEAR(z[2], x[2], 1e-12);
    w->camera.polytope = a;
    w->camera.pos[0] = 1;
    w->camera.pos[1] = 1;
    w->camera.pos[2] = 1;
    CHECK(fs_world_finalize(w, &e) == FS_OK);
    /* after sorting, the door of a's +x facet is found by a point inside the patch, not outside it */
    double in[3] = { 4, 1.5, 1.0 }, out[3] = { 4, 3.5, 1.0 };
    int di = fs_world_door_at(w, a, FS_BOX_PX, in, 1e-9);
    CHECK(di >= 0 && w->doors[di].to == b);
    CHECK(fs_world_door_at(w, a, FS_BOX_PX, out, 1e-9) < 0);
    CHECK(fs_world_door_at(w, a, FS_BOX_NX, in, 1e-9) < 0);
    /* exits */
    double o[3] = { 1, 1, 1 }, dir[3] = { 1, 0, 0 }, t;
    CHECK_EQ_INT(fs_polytope_exit(&w->polytopes[a], o, dir, -1, &t), FS_BOX_PX);
    CHECK_NEAR(t, 3, 1e-12);
    double dir2[3] = { 0, 0, -1 };
    CHECK_EQ_INT(fs_polytope_exit(&w->polytopes[a], o, dir2, -1, &t), FS_BOX_NZ);
    CHECK_NEAR(t, 1, 1e-12);
    CHECK_NEAR(fs_polytope_sdist(&w->polytopes[a], o), -1, 1e-12);
    fs_world_destroy(w);
}

/* A correspondence shifted by one vertex glues with a quarter turn about the door's axis. */
static void test_rotated_door(void)
{
    fs_world *w = fs_world_create(3);
    int mat = add_mat(w, "wall");
    double s[3] = { 2, 2, 2 };
    int a, b, d;
    fs_error e;
    CHECK(fs_world_add_box(w, "a", s, mat, &a, &e) == FS_OK);
    CHECK(fs_world_add_box(w, "b", s, mat, &b, &e) == FS_OK);
    int map[4] = { 1, 2, 3, 0 };
    CHECK(fs_world_add_door(w, a, FS_BOX_PX, 0, NULL, b, FS_BOX_NX, 0, NULL, map, &d, &e) == FS_OK);
    const fs_door *door = &w->doors[d];
    /* a's +x facet vertices (2,0,0),(2,2,0),(2,2,2),(2,0,2) go to b's (0,2,0),(0,2,2),(0,0,2),(0,0,0) */
    const double src[4][3] = { { 2, 0, 0 }, { 2, 2, 0 }, { 2, 2, 2 }, { 2, 0, 2 } };
    const double dst[4][3] = { { 0, 2, 0 }, { 0, 2, 2 }, { 0, 0, 2 }, { 0, 0, 0 } };
    for (int i = 0; i < 4; i++) {
        double y[3];
        apply(door, src[i], y);
        for (int k = 0; k < 3; k++) CHECK_NEAR(y[k], dst[i][k], 1e-12);
    }
    /* outward normal of a (+x) becomes inward normal of b (+x) */
    double n[3] = { 1, 0, 0 }, nn[3];
    fs_door_map_dir(door, n, nn);
    CHECK_NEAR(nn[0], 1, 1e-12);
    /* proper rotation: det +1 */
    double det = door->xform[0][0] * (door->xform[1][1] * door->xform[2][2] - door->xform[1][2] * door->xform[2][1]) -
                 door->xform[0][1] * (door->xform[1][0] * door->xform[2][2] - door->xform[1][2] * door->xform[2][0]) +
                 door->xform[0][2] * (door->xform[1][0] * door->xform[2][1] - door->xform[1][1] * door->xform[2][0]);
    CHECK_NEAR(det, 1, 1e-12);
    /* a mirrored correspondence is an orientation-reversing gluing: allowed, det -1 */
    int mirror[4] = { 1, 0, 3, 2 };
    CHECK(fs_world_add_door(w, a, FS_BOX_NY, 0, NULL, b, FS_BOX_PY, 0, NULL, mirror, &d, &e) == FS_OK);
    fs_world_destroy(w);
}

static void test_errors(void)
{
    fs_world *w = fs_world_create(3);
    int mat = add_mat(w, "wall");
    double s1[3] = { 2, 2, 2 }, s2[3] = { 2, 3, 2 }, s0[3] = { 2, 0, 2 };
    int a, b, d;
    fs_error e;
    memset(&e, 0, sizeof e);
    CHECK(fs_world_add_box(w, "zero", s0, mat, NULL, &e) == FS_ERR_VALUE);
    CHECK(fs_world_add_box(w, "a", s1, mat, &a, &e) == FS_OK);
    CHECK(fs_world_add_box(w, "a", s1, mat, NULL, &e) == FS_ERR_VALUE); /* duplicate name */
    CHECK(fs_world_add_box(w, "b", s2, mat, &b, &e) == FS_OK);
    /* 2x2 face against a 3x2 face: not congruent, and the message says by how much */
    CHECK(fs_world_add_door(w, a, FS_BOX_PX, 0, NULL, b, FS_BOX_NX, 0, NULL, NULL, &d, &e) == FS_ERR_GEOMETRY);
    CHECK(strstr(e.msg, "not congruent") != NULL);
    int bad[4] = { 0, 0, 1, 2 };
    CHECK(fs_world_add_door(w, a, FS_BOX_PX, 0, NULL, a, FS_BOX_NX, 0, NULL, bad, &d, &e) == FS_ERR_VALUE);
    CHECK(strstr(e.msg, "bijection") != NULL);
    CHECK(fs_world_add_door(w, a, 6, 0, NULL, a, FS_BOX_NX, 0, NULL, NULL, &d, &e) == FS_ERR_VALUE);
    /* a patch off its facet and a patch outside its facet */
    const double off[4][3] = { { 1.9, 0.5, 0.5 }, { 1.9, 1.5, 0.5 }, { 1.9, 1.5, 1.5 }, { 1.9, 0.5, 1.5 } };
    const double outside[4][3] = { { 2, 0.5, 0.5 }, { 2, 2.5, 0.5 }, { 2, 2.5, 1.5 }, { 2, 0.5, 1.5 } };
    const double ok[4][3] = { { 0, 0.5, 0.5 }, { 0, 1.5, 0.5 }, { 0, 1.5, 1.5 }, { 0, 0.5, 1.5 } };
    CHECK(fs_world_add_door(w, a, FS_BOX_PX, 4, off, a, FS_BOX_NX, 4, ok, NULL, &d, &e) == FS_ERR_GEOMETRY);
    CHECK(fs_world_add_door(w, a, FS_BOX_PX, 4, outside, a, FS_BOX_NX, 4, ok, NULL, &d, &e) == FS_ERR_GEOMETRY);
    const double nonconvex[4][3] = { { 0, 0.5, 0.5 }, { 0, 1.5, 1.5 }, { 0, 1.5, 0.5 }, { 0, 0.5, 1.5 } };
    CHECK(fs_world_add_door(w, a, FS_BOX_NX, 4, nonconvex, a, FS_BOX_NX, 4, ok, NULL, &d, &e) == FS_ERR_GEOMETRY);
    /* a non-convex polytope */
    const double v[5][3] = { { 0, 0, 0 }, { 2, 0, 0 }, { 0, 2, 0 }, { 0, 0, 2 }, { 0.2, 0.2, 0.2 } };
    const int fn[4] = { 3, 3, 3, 3 };
    const int fv[12] = { 0, 1, 2, 0, 1, 3, 0, 2, 3, 1, 2, 4 };
    CHECK(fs_world_add_polytope(w, "bent", 5, v, 4, fn, fv, mat, NULL, &e) == FS_ERR_GEOMETRY);
    const int fv2[12] = { 0, 1, 2, 0, 1, 3, 0, 2, 3, 1, 2, 3 };
    int tet;
    CHECK(fs_world_add_polytope(w, "tet", 4, v, 4, fn, fv2, mat, &tet, &e) == FS_OK);
    /* the slanted facet's outward normal is (1,1,1)/sqrt3 */
    CHECK_NEAR(w->polytopes[tet].facets[3].normal[0], 1 / sqrt(3.0), 1e-12);
    /* objects outside their room are caught at finalize */
    double bmin[3] = { 1, 1, 1 }, bmax[3] = { 2.5, 1.5, 1.5 };
    CHECK(fs_world_add_box_object(w, a, bmin, bmax, mat, "crate", &e) == FS_OK);
    w->camera.polytope = a;
    w->camera.pos[0] = w->camera.pos[1] = w->camera.pos[2] = 1;
    CHECK(fs_world_finalize(w, &e) == FS_ERR_GEOMETRY);
    CHECK(strstr(e.msg, "crate") != NULL);
    fs_world_destroy(w);
}

/* The three-room house of Fig. 8 as three faces of a cube around a corner in R^3: exact poses have
 * zero residual, a wrong pose is rejected. */
static void test_poses(void)
{
    for (int wrong = 0; wrong < 2; wrong++) {
        fs_world *w = fs_world_create(2);
        int mat = add_mat(w, "wall");
        double s[3] = { 4, 4, 0 };
        int z, x, y;
        fs_error e;
        CHECK(fs_world_add_box(w, "z0", s, mat, &z, &e) == FS_OK);
        CHECK(fs_world_add_box(w, "x0", s, mat, &x, &e) == FS_OK);
        CHECK(fs_world_add_box(w, "y0", s, mat, &y, &e) == FS_OK);
        const double o[3] = { 0, 0, 0 };
        const double tz[6] = { 1, 0, 0, 0, 1, 0 }, tx[6] = { 0, 0, 1, 0, 1, 0 }, ty[6] = { 1, 0, 0, 0, 0, 1 };
        const double txw[6] = { 0, 0, 1, 0, -1, 0 };
        CHECK(fs_world_set_pose(w, z, 3, o, tz, NULL, &e) == FS_OK);
        CHECK(fs_world_set_pose(w, x, 3, o, wrong ? txw : tx, NULL, &e) == FS_OK);
        CHECK(fs_world_set_pose(w, y, 3, o, ty, NULL, &e) == FS_OK);
        CHECK(fs_world_add_door(w, z, FS_BOX_NX, 0, NULL, x, FS_BOX_NX, 0, NULL, NULL, NULL, &e) == FS_OK);
        CHECK(fs_world_add_door(w, z, FS_BOX_NY, 0, NULL, y, FS_BOX_NY, 0, NULL, NULL, NULL, &e) == FS_OK);
        CHECK(fs_world_add_door(w, x, FS_BOX_NY, 0, NULL, y, FS_BOX_NX, 0, NULL, NULL, NULL, &e) == FS_OK);
        w->camera.polytope = z;
        w->camera.pos[0] = w->camera.pos[1] = 2;
        fs_status st = fs_world_finalize(w, &e);
        if (!wrong) {
            CHECK(st == FS_OK);
            CHECK(w->has_poses);
            CHECK(fs_world_pose_residual(w) < 1e-12);
            for (int p = 0; p < 3; p++) CHECK(fs_mdet(3, &w->polytopes[p].pose.frame) > 0.999999);
            /* local -> R^n -> local round trip */
            double q[3] = { 1.25, 3.5, 0 }, r[3];
            fs_pose_local_point(w, x, fs_pose_point(w, x, q), r);
            CHECK_NEAR(r[0], q[0], 1e-12);
            CHECK_NEAR(r[1], q[1], 1e-12);
        } else {
            CHECK(st == FS_ERR_GEOMETRY);
        }
        fs_world_destroy(w);
    }
}

static void test_camera(void)
{
    fs_camera c;
    memset(&c, 0, sizeof c);
    c.view[1] = 2;
    c.up[2] = 1;
    c.up[1] = 0.3;
    c.fov_deg = 90;
    fs_camera_orthonormalize(&c, 3);
    double d[3];
    fs_camera_ray(&c, 3, 100, 50, 50, 25, d);
    CHECK_NEAR(d[1], 1, 1e-12);
    /* left = up x view = z x y = -x; the right edge of the image looks towards +x */
    fs_camera_ray(&c, 3, 100, 100, 100, 50, d);
    CHECK_NEAR(d[0], 1 / sqrt(2.0), 1e-12);
    CHECK_NEAR(d[1], 1 / sqrt(2.0), 1e-12);
    fs_camera_ray(&c, 3, 100, 100, 50, 0, d);
    CHECK_NEAR(d[2], 1 / sqrt(2.0), 1e-12);
}

int main(void)
{
    test_box_and_translation_door();
    test_rotated_door();
    test_errors();
    test_poses();
    test_camera();
    return TEST_RESULT();
}
