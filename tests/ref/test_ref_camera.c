/* test_ref_camera.c - the camera's left from the n-D generalized cross product (Section 3.2 / eq. 7,
 * Appendix A) equals the pose image of the local left = up x view, for m = 2 and 3 and every n up to
 * 8 with random poses; the n-D primary rays equal the pose images of the local ones (fs_camera_ray). */
#include "ref_worlds.h"

static void check_pose(int m, int n, unsigned long long *seed)
{
    fs_world *w = fs_world_create(m);
    int mat = rw_material(w, "wall", 0.5f, 0.5f, 0.5f);
    double size[3] = { 2, 3, 4 };
    int b;
    fs_error e;
    fs_status st = fs_world_add_box(w, "room", size, mat, &b, &e);
    RW_CHECK_OK(st, e);
    fs_mat r = rw_random_rotation(n, seed);
    fs_vec org = fs_vzero();
    for (int i = 0; i < n; i++) org.v[i] = 10.0 * fs_test_rand(seed) - 5.0;
    rw_pose_frame(w, b, n, &r, org);
    rw_default_render(w);
    w->camera.polytope = b;
    w->camera.pos[0] = 1;
    w->camera.pos[1] = 1.5;
    w->camera.pos[2] = m == 3 ? 2 : 0;
    for (int i = 0; i < 3; i++) {
        w->camera.view[i] = 2.0 * fs_test_rand(seed) - 1.0;
        w->camera.up[i] = 2.0 * fs_test_rand(seed) - 1.0;
    }
    w->camera.fov_deg = 20 + 100 * fs_test_rand(seed);
    st = fs_world_finalize(w, &e);
    RW_CHECK_OK(st, e);
    fs_ref_scene *s = NULL;
    st = fs_ref_scene_create(w, &s, &e);
    RW_CHECK_OK(st, e);
    if (!s) {
        fs_world_destroy(w);
        return;
    }
    fs_ref_camera c;
    st = fs_ref_camera_setup(s, &w->camera, &c, &e);
    RW_CHECK_OK(st, e);

    double ll[3];
    fs_camera_left(&w->camera, ll);
    fs_vec lp = fs_pose_dir(w, b, ll);
    CHECK_NEAR(fs_vdist(n, c.left, lp), 0.0, 1e-12);
    CHECK_NEAR(fs_vnorm(n, c.left), 1.0, 1e-12);
    CHECK_NEAR(fs_vdot(n, c.left, c.view), 0.0, 1e-12);
    if (m == 3) CHECK_NEAR(fs_vdot(n, c.left, c.up), 0.0, 1e-12);
    for (int j = m; j < n; j++) CHECK_NEAR(fs_vdot(n, c.left, fs_mcol(n, &w->polytopes[b].pose.frame, j)), 0.0, 1e-12);
    CHECK_NEAR(fs_vdist(n, c.origin, fs_pose_point(w, b, w->camera.pos)), 0.0, 1e-12);

    const int W = 160, H = 120;
    for (int k = 0; k < 20; k++) {
        double px = W * fs_test_rand(seed), py = H * fs_test_rand(seed);
        double dl[3];
        fs_camera_ray(&w->camera, m, W, H, px, py, dl);
        fs_vec d = fs_ref_camera_ray(&c, W, H, px, py);
        CHECK_NEAR(fs_vdist(n, d, fs_pose_dir(w, b, dl)), 0.0, 1e-12);
    }
    fs_ref_scene_destroy(s);
    fs_world_destroy(w);
}

int main(void)
{
    unsigned long long seed = 777;
    for (int m = 2; m <= 3; m++)
        for (int n = m + 1; n <= FS_NMAX; n++)
            for (int rep = 0; rep < 5; rep++) check_pose(m, n, &seed);

    /* A hand example: identity pose in R^4, view +y, up +z: left = up x view = z x y = -x. */
    fs_world *w = fs_world_create(3);
    int mat = rw_material(w, "wall", 0.5f, 0.5f, 0.5f);
    double size[3] = { 2, 2, 2 };
    fs_error e;
    fs_status st = fs_world_add_box(w, "room", size, mat, NULL, &e);
    RW_CHECK_OK(st, e);
    int axes[3] = { 0, 1, 2 };
    rw_pose_axes(w, 0, 4, axes, NULL);
    rw_default_render(w);
    rw_camera(w, 0, 1, 1, 1, 0, 1, 0, 60);
    st = fs_world_finalize(w, &e);
    RW_CHECK_OK(st, e);
    fs_ref_scene *s = NULL;
    st = fs_ref_scene_create(w, &s, &e);
    RW_CHECK_OK(st, e);
    if (s) {
        fs_ref_camera c;
        st = fs_ref_camera_setup(s, &w->camera, &c, &e);
        RW_CHECK_OK(st, e);
        CHECK_NEAR(c.left.v[0], -1.0, 1e-15);
        CHECK_NEAR(fs_vnorm(4, c.left), 1.0, 1e-15);
        CHECK_NEAR(c.left_sign, 1.0, 0.0);
        fs_ref_scene_destroy(s);
    }
    fs_world_destroy(w);
    return TEST_RESULT();
}
