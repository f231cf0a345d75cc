/* bench_ref.c - timing of the reference renderer on a small level: the three-room house of Fig. 14
 * (three 4x4x4 cells of the tesseract, whole walls glued), each room with a sphere, a box and a light,
 * seen from room 1 towards the corner where doors A and C are. Not a test: prints the time.
 * With n > 4 the house is carried into R^n by a random rotation (same picture, longer vectors).
 *   fs_ref_bench [width height [threads [png|- [n]]]] */
#include "ref_worlds.h"

int main(int argc, char **argv)
{
    int W = argc > 2 ? atoi(argv[1]) : 160, H = argc > 2 ? atoi(argv[2]) : 120;
    fs_ref_options opt = { .threads = argc > 3 ? atoi(argv[3]) : 0 };
    const char *png = argc > 4 && strcmp(argv[4], "-") != 0 ? argv[4] : NULL;
    int n = argc > 5 ? atoi(argv[5]) : 4;
    fs_world *w = rw_build_house(3, 4.0, n, n > 4 ? 7 : 0, true);
    fs_error e;
    fs_status st;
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
