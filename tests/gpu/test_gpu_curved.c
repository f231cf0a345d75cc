/* test_gpu_curved.c - the four regular-polytope approximations of S^3 (content/curved/s3_*.json:
 * the tesseract, 24-cell, 120-cell and 600-cell boundaries, general convex cells glued on whole
 * facets, docs/smooth.md; and the lit 120-cell demo) against the CPU reference as the other image
 * tests do (tests/gpu/test_gpu_vs_ref.c): each level loads and validates, its poses agree with the
 * gluing, and the GPU tracer (default access path and the generic shader) and the reference (n-D
 * from the poses) render the level camera and two turned views with at least 99.5% of pixels of the
 * same id and colour within 2/255 on them. These levels live outside content/levels, so the
 * all-level image tests do not see them. Small frames: the rays of these levels go once round S^3
 * (max_distance 2 pi R), thousands of crossings per frame on the reference. */
#include <glob.h>
#include <stdio.h>

#include "fs_level.h"
#include "fs_ref.h"
#include "fs_test.h"
#include "gpu_test_util.h"

#define W 32
#define H 18
#define MIN_SAME_ID 0.995
#define COLOR_TOL 2

int main(void)
{
    fs_error err = { 0 };
    char pattern[1100];
    snprintf(pattern, sizeof pattern, "%s/curved/s3_*.json", gpu_test_content_dir());
    glob_t gl;
    CHECK(glob(pattern, 0, NULL, &gl) == 0);
    CHECK(gl.gl_pathc >= 4); /* tesseract, 24-cell, 120-cell, 600-cell (and the demo) */
    static const bool generic[2] = { false, true };
    fs_gpu *gs[2] = { NULL, NULL };
    for (int k = 0; k < 2; k++) {
        fs_gpu_desc desc = FS_GPU_DESC_DEFAULT;
        desc.generic_shader = generic[k];
        if (fs_gpu_create(&desc, &gs[k], &err) != FS_OK) {
            gpu_test_print_error("fs_gpu_create", &err);
            return 1;
        }
    }
    fs_frame *fg = fs_frame_create(W, H), *fr = fs_frame_create(W, H);
    int compared = 0;
    for (size_t li = 0; li < gl.gl_pathc; li++) {
        const char *path = gl.gl_pathv[li];
        fs_world *w = NULL;
        if (fs_level_load(path, &w, &err) != FS_OK) {
            gpu_test_print_error(path, &err);
            CHECK(!"level loads");
            continue;
        }
        CHECK(w->has_poses);
        double res = w->has_poses ? fs_world_pose_residual(w) : 1.0;
        printf("%-22s %d cells, %d doors, pose residual %.2e\n", gpu_test_basename(path), w->npolytopes, w->ndoors, res);
        CHECK(res < 1e-6);
        fs_gpu_scene *sc[2] = { NULL, NULL };
        for (int k = 0; k < 2; k++) CHECK(fs_gpu_scene_create(gs[k], w, &sc[k], &err) == FS_OK);
        static const double yaws[] = { 0.0, 50.0, -115.0 };
        for (int v = 0; v < 3 && sc[0] && sc[1]; v++) {
            fs_camera cam = gpu_test_turn(&w->camera, w->m, yaws[v]);
            if (fs_ref_render_lit(w, &cam, fr, NULL, NULL, &err) != FS_OK) {
                gpu_test_print_error("ref", &err);
                CHECK(0);
                break;
            }
            for (int k = 0; k < 2; k++) {
                fs_gpu_render_desc rd = { .camera = &cam, .light = FS_GPU_LIGHT_MODE_EXACT };
                fs_gpu_stats st = { 0 };
                if (fs_gpu_render(sc[k], &rd, fg, &st, &err) != FS_OK) {
                    gpu_test_print_error("gpu", &err);
                    CHECK(0);
                    break;
                }
                gpu_cmp c = gpu_test_compare(fg, fr, COLOR_TOL);
                double frac = (double)(c.same_id - c.color_bad) / (double)c.pixels;
                printf("%-22s %-7s view %+5.0f deg: same id %.2f%% (%ld/%ld), colour on same id: max %d/255, mean %.3f/255, "
                       "%ld over %d/255; %llu steps\n",
                       gpu_test_basename(path), generic[k] ? "generic" : "default", yaws[v], 100.0 * frac,
                       c.same_id - c.color_bad, c.pixels, c.max_diff, c.mean_diff, c.color_bad, COLOR_TOL, (unsigned long long)st.steps);
                CHECK(frac >= MIN_SAME_ID);
                CHECK(c.color_bad * 10000 <= c.pixels);
                CHECK(st.loop_limit_pixels == 0);
                compared++;
            }
        }
        for (int k = 0; k < 2; k++) fs_gpu_scene_destroy(sc[k]);
        fs_world_destroy(w);
    }
    CHECK(compared >= 4 * 3 * 2);
    fs_frame_destroy(fg);
    fs_frame_destroy(fr);
    globfree(&gl);
    for (int k = 0; k < 2; k++) fs_gpu_destroy(gs[k]);
    CHECK_EQ_INT(fs_gpu_validation_message_count(), 0);
    return TEST_RESULT();
}
