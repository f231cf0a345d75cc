/* bench_ref.c - timing of the reference renderer on a small level: the three-room house of Fig. 14
 * (three 4x4x4 cells of the tesseract, whole walls glued), each room with a sphere, a box and a light,
 * seen from room 1 towards the corner where doors A and C are. Not a test: prints the time.
 *   fs_ref_bench [width height [threads [png]]] */
#include "ref_worlds.h"

int main(int argc, char **argv)
{
    int W = argc > 2 ? atoi(argv[1]) : 160, H = argc > 2 ? atoi(argv[2]) : 120;
    fs_ref_options opt = {argc > 3 ? atoi(argv[3]) : 0};
    const char *png = argc > 4 ? argv[4] : NULL;
    const double L = 4.0;
    fs_world *w = fs_world_create(3);
    int wall = rw_material(w, "wall", 0.8f, 0.8f, 0.75f);
    w->materials[wall].checker_scale = 1.0f;
    w->materials[wall].checker_color[0] = 0.3f;
    w->materials[wall].checker_color[1] = 0.3f;
    w->materials[wall].checker_color[2] = 0.35f;
    int cols[3] = {rw_material(w, "red", 0.9f, 0.2f, 0.2f), rw_material(w, "green", 0.2f, 0.9f, 0.2f),
                   rw_material(w, "blue", 0.2f, 0.3f, 0.9f)};
    double size[3] = {L, L, L};
    int axes[3][3] = {{0, 1, 2}, {3, 1, 2}, {0, 3, 2}};
    fs_error e;
    fs_status st;
    for (int r = 0; r < 3; r++) {
        char name[8];
        snprintf(name, sizeof name, "R%d", r);
        st = fs_world_add_box(w, name, size, wall, NULL, &e);
        RW_CHECK_OK(st, e);
        rw_pose_axes(w, r, 4, axes[r], NULL);
        double c[3] = {2.8, 2.8, 1.0}, bmin[3] = {1.0, 2.6, 0.0}, bmax[3] = {1.8, 3.4, 0.8}, lp[3] = {2, 2, 3.6};
        st = fs_world_add_sphere(w, r, c, 0.7, cols[r], "ball", &e);
        RW_CHECK_OK(st, e);
        st = fs_world_add_box_object(w, r, bmin, bmax, cols[(r + 1) % 3], "crate", &e);
        RW_CHECK_OK(st, e);
        float white[3] = {1, 1, 1};
        st = fs_world_add_light(w, r, lp, white, 1.2f, 0.05f, &e);
        RW_CHECK_OK(st, e);
    }
    int pairs[3][4] = {{0, FS_BOX_NX, 1, FS_BOX_NX}, {1, FS_BOX_NY, 2, FS_BOX_NX}, {2, FS_BOX_NY, 0, FS_BOX_NY}};
    for (int d = 0; d < 3; d++) {
        st = fs_world_add_door(w, pairs[d][0], pairs[d][1], 0, NULL, pairs[d][2], pairs[d][3], 0, NULL, NULL, NULL, &e);
        RW_CHECK_OK(st, e);
    }
    rw_default_render(w);
    rw_camera(w, 0, 3.5, 3.5, 1.7, -1, -1, -0.1, 70);
    st = fs_world_finalize(w, &e);
    RW_CHECK_OK(st, e);
    fs_frame *f = fs_frame_create(W, H);
    if (!f) return 1;
    fs_ref_stats stats;
    st = fs_ref_render_ex(w, &w->camera, f, &opt, &stats, NULL, NULL, &e);
    RW_CHECK_OK(st, e);
    printf("%dx%d: %.3f s on %d threads; %llu primary rays, %llu polytope steps (%.2f per ray), %llu crossings, "
           "%llu shadow rays, %llu eq. 4 solves (%llu by least squares), %llu plane fallbacks, max drift %.2g\n",
           W, H, stats.seconds, stats.threads, (unsigned long long)stats.primary_rays,
           (unsigned long long)stats.polytope_steps, (double)stats.polytope_steps / (double)stats.primary_rays,
           (unsigned long long)stats.crossings, (unsigned long long)stats.shadow_rays,
           (unsigned long long)stats.eq4_solves, (unsigned long long)stats.lstsq_solves,
           (unsigned long long)stats.plane_fallbacks, stats.max_drift);
    if (png) {
        st = fs_frame_write_png(f, png, &e);
        RW_CHECK_OK(st, e);
    }
    fs_frame_destroy(f);
    fs_world_destroy(w);
    return TEST_RESULT();
}
