/* test_ref_render.c - render smoke tests of the reference tracer: a box room (posed by a random
 * rotation of R^4) with a sphere and lights shows the sphere at the centre pixel and walls at the
 * corners, with the light mask and checker parity of docs/shading.md; two rooms glued at a door
 * patch, the second bent out of the first's hyperplane, show the far room through the door (ids of
 * the second polytope), for m = 3 in R^4 and m = 2 in R^3. Also: no poses -> FS_ERR_VALUE, progress
 * reaches 1, and one thread and all threads give identical frames. */
#include "ref_worlds.h"

typedef struct progress_log {
    int calls;
    double last;
    bool monotone;
} progress_log;

static void on_progress(void *user, double f)
{
    progress_log *p = user;
    if (f < p->last) p->monotone = false;
    p->last = f;
    p->calls++;
}

static uint32_t id_at(const fs_frame *f, int i, int j) { return f->id[(size_t)j * f->width + i]; }

static void check_box_room(void)
{
    fs_world *w = fs_world_create(3);
    int wall = rw_material(w, "wall", 0.8f, 0.8f, 0.7f);
    w->materials[wall].checker_scale = 1.0f;
    w->materials[wall].checker_color[0] = 0.2f;
    int ball = rw_material(w, "ball", 0.9f, 0.2f, 0.2f);
    double size[3] = { 4, 4, 4 };
    fs_error e;
    fs_status st = fs_world_add_box(w, "room", size, wall, NULL, &e);
    RW_CHECK_OK(st, e);
    unsigned long long seed = 99;
    fs_mat r = rw_random_rotation(4, &seed);
    fs_vec org = fs_vzero();
    org.v[0] = 3;
    org.v[1] = -1;
    org.v[2] = 0.5;
    org.v[3] = 2;
    rw_pose_frame(w, 0, 4, &r, org);
    double c[3] = { 2, 2, 2 };
    st = fs_world_add_sphere(w, 0, c, 0.8, ball, "ball", &e);
    RW_CHECK_OK(st, e);
    float white[3] = { 1, 1, 1 };
    double l0[3] = { 2, 0.3, 3.5 }, l1[3] = { 2, 2, 3.7 };
    st = fs_world_add_light(w, 0, l0, white, 1.0f, 0.05f, &e);
    RW_CHECK_OK(st, e);
    st = fs_world_add_light(w, 0, l1, white, 1.0f, 0.05f, &e);
    RW_CHECK_OK(st, e);
    rw_default_render(w);
    rw_camera(w, 0, 2, 0.5, 2, 0, 1, 0, 60);
    st = fs_world_finalize(w, &e);
    RW_CHECK_OK(st, e);

    fs_frame *f = fs_frame_create(160, 120);
    CHECK(f != NULL);
    if (!f) {
        fs_world_destroy(w);
        return;
    }
    progress_log pl = { 0, 0.0, true };
    fs_ref_stats stats;
    st = fs_ref_render_ex(w, &w->camera, f, NULL, &stats, on_progress, &pl, &e);
    RW_CHECK_OK(st, e);
    printf("box room 160x120: %.3f s, %d threads, %llu rays, %llu steps, %llu shadow rays, %llu eq. 4 solves\n",
           stats.seconds, stats.threads, (unsigned long long)stats.primary_rays,
           (unsigned long long)stats.polytope_steps, (unsigned long long)stats.shadow_rays,
           (unsigned long long)stats.eq4_solves);
    CHECK_EQ_INT(stats.primary_rays, 160 * 120);
    CHECK_EQ_INT(stats.polytope_steps, 160 * 120); /* one room, one step per ray */
    CHECK_EQ_INT(stats.crossings, 0);
    CHECK(stats.seconds < 10.0);
    CHECK(pl.calls >= 1 && pl.monotone);
    CHECK_NEAR(pl.last, 1.0, 0.0);

    /* Centre: the sphere, lit by light 0 only (light 1 is above it, behind the visible front). */
    uint32_t idc = id_at(f, 80, 60);
    CHECK_EQ_INT(FS_ID_POLY(idc), 0);
    CHECK_EQ_INT(FS_ID_SURFACE(idc), 0);
    CHECK_EQ_INT(FS_ID_LIGHTMASK(idc), 1);
    CHECK_EQ_INT(FS_ID_PARITY(idc), 0); /* ball has no checker */
    const float *rgbc = &f->rgb[3 * (60 * 160 + 80)];
    CHECK(rgbc[0] > 0.1f * 0.9f + 0.05f); /* more than ambient: lit */
    /* Corners: the side walls (-x on the left, +x on the right; left = up x view = -x). */
    CHECK_EQ_INT(FS_ID_SURFACE(id_at(f, 0, 0)), FS_ID_FACET_BASE + FS_BOX_NX);
    CHECK_EQ_INT(FS_ID_SURFACE(id_at(f, 0, 119)), FS_ID_FACET_BASE + FS_BOX_NX);
    CHECK_EQ_INT(FS_ID_SURFACE(id_at(f, 159, 0)), FS_ID_FACET_BASE + FS_BOX_PX);
    CHECK_EQ_INT(FS_ID_SURFACE(id_at(f, 159, 119)), FS_ID_FACET_BASE + FS_BOX_PX);
    int background = 0;
    for (int i = 0; i < 160 * 120; i++) background += f->id[i] == FS_ID_BACKGROUND;
    CHECK_EQ_INT(background, 0);

    /* The corner pixel's checker parity from its local hit point (walls: the two coordinates other
     * than the facet normal's, here y and z). */
    fs_ref_scene *s = NULL;
    st = fs_ref_scene_create(w, &s, &e);
    RW_CHECK_OK(st, e);
    if (s) {
        fs_ref_camera cam;
        st = fs_ref_camera_setup(s, &w->camera, &cam, &e);
        RW_CHECK_OK(st, e);
        fs_ref_hit h;
        st = fs_ref_scene_trace(s, 0, cam.origin, fs_ref_camera_ray(&cam, 160, 120, 0.5, 0.5), 16, 1000, &h, &e);
        RW_CHECK_OK(st, e);
        double x[3];
        fs_pose_local_point(w, 0, h.point, x);
        int parity = ((int)floor(x[1]) + (int)floor(x[2])) & 1;
        CHECK_EQ_INT(FS_ID_PARITY(id_at(f, 0, 0)), parity);
        CHECK_NEAR(x[0], 0.0, 1e-9);

        /* The floor under the sphere: lit by light 0, in the sphere's shadow for light 1. */
        fs_vec target = rw_pt(w, 0, 2, 2, 0);
        st = fs_ref_scene_trace(s, 0, cam.origin, fs_vsub(4, target, cam.origin), 16, 1000, &h, &e);
        RW_CHECK_OK(st, e);
        CHECK_EQ_INT(h.end, FS_REF_END_WALL);
        CHECK_EQ_INT(h.facet, FS_BOX_NZ);
        CHECK_NEAR(fs_vdist(4, h.point, target), 0.0, 1e-9);
        float rgb[3];
        uint32_t id;
        fs_ref_shade(s, &h, rgb, &id, NULL);
        CHECK_EQ_INT(FS_ID_LIGHTMASK(id), 1);
        fs_ref_scene_destroy(s);
    }

    /* One thread and all threads give the same frame, bit for bit. */
    fs_frame *g = fs_frame_create(160, 120);
    fs_ref_options one = { .threads = 1 };
    st = fs_ref_render_ex(w, &w->camera, g, &one, NULL, NULL, NULL, &e);
    RW_CHECK_OK(st, e);
    CHECK(memcmp(f->rgb, g->rgb, sizeof(float) * 3 * 160 * 120) == 0);
    CHECK(memcmp(f->id, g->id, sizeof(uint32_t) * 160 * 120) == 0);
    fs_frame_destroy(g);
    fs_frame_destroy(f);
    fs_world_destroy(w);
}

/* Two rooms, m = 3 in R^4 or m = 2 in R^3: A's +y facet carries a door patch to B's -y facet; B is
 * bent 90 degrees out of A's hyperplane (its local y runs along the extra axis). */
static void check_two_rooms(int m)
{
    fs_world *w = fs_world_create(m);
    int n = m + 1, F = m;
    int wall = rw_material(w, "wall", 0.7f, 0.7f, 0.7f);
    int ball = rw_material(w, "ball", 0.2f, 0.9f, 0.2f);
    double size[3] = { 4, 4, 4 };
    fs_error e;
    int a, b;
    fs_status st = fs_world_add_box(w, "A", size, wall, &a, &e);
    RW_CHECK_OK(st, e);
    st = fs_world_add_box(w, "B", size, wall, &b, &e);
    RW_CHECK_OK(st, e);
    int axa[3] = { 0, 1, 2 }, axb[3] = { 0, F, 2 };
    rw_pose_axes(w, a, n, axa, NULL);
    double ob[FS_NMAX] = { 0, 4, 0, 0 };
    rw_pose_axes(w, b, n, axb, ob);
    if (m == 3) {
        double pa[4][3] = { { 1.5, 4, 0 }, { 2.5, 4, 0 }, { 2.5, 4, 2.5 }, { 1.5, 4, 2.5 } };
        double pb[4][3] = { { 1.5, 0, 0 }, { 2.5, 0, 0 }, { 2.5, 0, 2.5 }, { 1.5, 0, 2.5 } };
        st = fs_world_add_door(w, a, FS_BOX_PY, 4, (const double(*)[3])pa, b, FS_BOX_NY, 4,
                               (const double(*)[3])pb, NULL, NULL, &e);
    } else {
        double pa[2][3] = { { 1.5, 4, 0 }, { 2.5, 4, 0 } };
        double pb[2][3] = { { 1.5, 0, 0 }, { 2.5, 0, 0 } };
        st = fs_world_add_door(w, a, FS_BOX_PY, 2, (const double(*)[3])pa, b, FS_BOX_NY, 2,
                               (const double(*)[3])pb, NULL, NULL, &e);
    }
    RW_CHECK_OK(st, e);
    double c[3] = { 2, 2, m == 3 ? 1.2 : 0 };
    st = fs_world_add_sphere(w, b, c, 0.5, ball, "ball", &e);
    RW_CHECK_OK(st, e);
    float white[3] = { 1, 1, 1 };
    double la[3] = { 2, 2, m == 3 ? 3.5 : 0 }, lb[3] = { 2, 0.5, m == 3 ? 3.5 : 0 };
    if (m == 2) {
        la[0] = 3.5;
        lb[0] = 3.5;
    }
    st = fs_world_add_light(w, a, la, white, 1.0f, 0.05f, &e);
    RW_CHECK_OK(st, e);
    st = fs_world_add_light(w, b, lb, white, 1.0f, 0.05f, &e);
    RW_CHECK_OK(st, e);
    rw_default_render(w);
    rw_camera(w, a, 2, 0.5, m == 3 ? 1.2 : 0, 0, 1, 0, m == 3 ? 40 : 60);
    st = fs_world_finalize(w, &e);
    RW_CHECK_OK(st, e);

    fs_frame *f = fs_frame_create(160, 120);
    fs_ref_stats stats;
    st = fs_ref_render_ex(w, &w->camera, f, NULL, &stats, NULL, NULL, &e);
    RW_CHECK_OK(st, e);
    /* Centre: through the door onto the sphere in the far room. */
    uint32_t idc = id_at(f, 80, 60);
    CHECK_EQ_INT(FS_ID_POLY(idc), b);
    CHECK_EQ_INT(FS_ID_SURFACE(idc), 0);
    if (m == 3) {
        /* Below the sphere, still through the door: the far room's far wall. */
        CHECK_EQ_INT(FS_ID_POLY(id_at(f, 80, 80)), b);
        CHECK_EQ_INT(FS_ID_SURFACE(id_at(f, 80, 80)), FS_ID_FACET_BASE + FS_BOX_PY);
    }
    /* Corners: the near room's walls. */
    CHECK_EQ_INT(FS_ID_POLY(id_at(f, 0, 0)), a);
    CHECK(FS_ID_SURFACE(id_at(f, 0, 0)) >= FS_ID_FACET_BASE);
    CHECK_EQ_INT(FS_ID_POLY(id_at(f, 159, 119)), a);
    int in_b = 0, background = 0;
    for (int i = 0; i < 160 * 120; i++) {
        in_b += FS_ID_POLY(f->id[i]) == b;
        background += f->id[i] == FS_ID_BACKGROUND;
    }
    CHECK(in_b > 0);
    CHECK_EQ_INT(background, 0);
    CHECK(stats.crossings == (uint64_t)in_b); /* every pixel of B crossed exactly once */
    CHECK_EQ_INT(stats.plane_fallbacks, 0);
    printf("two rooms m=%d: %d of %d pixels see room B, %.3f s\n", m, in_b, 160 * 120, stats.seconds);
    fs_frame_destroy(f);
    fs_world_destroy(w);
}

static void check_no_poses(void)
{
    fs_world *w = fs_world_create(3);
    int wall = rw_material(w, "wall", 0.7f, 0.7f, 0.7f);
    double size[3] = { 2, 2, 2 };
    fs_error e;
    fs_status st = fs_world_add_box(w, "A", size, wall, NULL, &e);
    RW_CHECK_OK(st, e);
    rw_default_render(w);
    rw_camera(w, 0, 1, 1, 1, 0, 1, 0, 60);
    st = fs_world_finalize(w, &e);
    RW_CHECK_OK(st, e);
    CHECK(!w->has_poses);
    fs_frame *f = fs_frame_create(8, 8);
    memset(&e, 0, sizeof e);
    st = fs_ref_render(w, &w->camera, f, NULL, NULL, &e);
    CHECK_EQ_INT(st, FS_ERR_VALUE);
    CHECK_EQ_INT(e.status, FS_ERR_VALUE);
    fs_frame_destroy(f);
    fs_world_destroy(w);
}

/* The furnished house in R^(m+1) and carried into R^8 by a random rotation renders the same ids
 * (pixels on an edge may round either way) and colours within float rounding. */
static void check_embedding_invariance(int m)
{
    fs_world *w1 = rw_build_house(m, 4.0, m + 1, 0, true), *w8 = rw_build_house(m, 4.0, 8, 31337, true);
    fs_frame *f1 = fs_frame_create(160, 120), *f8 = fs_frame_create(160, 120);
    fs_error e;
    fs_status st = fs_ref_render(w1, NULL, f1, NULL, NULL, &e);
    RW_CHECK_OK(st, e);
    st = fs_ref_render(w8, NULL, f8, NULL, NULL, &e);
    RW_CHECK_OK(st, e);
    int same = 0, polys[3] = { 0, 0, 0 };
    float worst = 0;
    for (int i = 0; i < 160 * 120; i++) {
        if (f1->id[i] != f8->id[i]) continue;
        same++;
        int p = FS_ID_POLY(f1->id[i]);
        if (p >= 0 && p < 3) polys[p]++;
        for (int c = 0; c < 3; c++) worst = fmaxf(worst, fabsf(f1->rgb[3 * i + c] - f8->rgb[3 * i + c]));
    }
    CHECK(same >= 160 * 120 - 10);
    CHECK(worst < 1e-5f);
    CHECK(polys[0] > 0 && polys[1] > 0 && polys[2] > 0); /* all three rooms in view */
    printf("house m=%d in R^%d vs R^8: %d/%d same ids (rooms %d/%d/%d), colour diff %.2g\n", m, m + 1, same,
           160 * 120, polys[0], polys[1], polys[2], worst);
    fs_frame_destroy(f1);
    fs_frame_destroy(f8);
    fs_world_destroy(w1);
    fs_world_destroy(w8);
}

int main(void)
{
    check_embedding_invariance(2);
    check_embedding_invariance(3);
    check_box_room();
    check_two_rooms(3);
    check_two_rooms(2);
    check_no_poses();
    return TEST_RESULT();
}
