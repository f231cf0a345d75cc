/* test_gpu_tesseract_lit.c - the closed boundary of the tesseract (8 cubes, every facet a door) with a
 * light in each cell, lit through its light-ray paths (max_crossings 10, max_distance 14: 185k paths,
 * 22-24k per cell, ~100 of them lit at a typical point): the GPU against the CPU reference, both with
 * the same path list, in the exact light mode (the fast mode is by design not the exact sum).
 * lavapipe ends every shader loop once 65535 loop iterations have run in one invocation (gallivm's
 * LP_MAX_TGSI_LOOP_ITERATIONS, counted over all loops together), so a single dispatch summed only the
 * first ~11k paths of a cell and the GPU image was about half as bright as the reference (65% of
 * pixels within 2/255 at 96x54). fs_gpu_render splits the exact sum over dispatches where its
 * estimate of loop iterations says so. Checked for the default access path and the generic shader:
 * every pixel the same id, colour within 2/255 (sRGB 8-bit), the split used on lavapipe (more than
 * one light pass) and no pixel reported by the shader's loop-limit probe. And the probe itself: the
 * fast light mode, which loops over all 22k paths of a cell to pick its shadow rays and cannot be
 * split, must be reported on lavapipe (loop_limit_pixels > 0). Small frame: the reference costs
 * ~80 ms per pixel here. */
#include <math.h>
#include <stdio.h>

#include "fs_level.h"
#include "fs_light.h"
#include "fs_ref.h"
#include "fs_test.h"
#include "gpu_test_util.h"

#define W 12
#define H 7
#define COLOR_TOL 2

int main(int argc, char **argv)
{
    const char *path = argc > 1 ? argv[1] : FS_TEST_DATA_DIR "/tesseract_lit.json";
    fs_error err = { 0 };
    fs_world *w = NULL;
    if (fs_level_load(path, &w, &err) != FS_OK) {
        gpu_test_print_error(path, &err);
        return 1;
    }
    fs_light_paths *lp = NULL;
    CHECK(fs_light_paths_build(w, NULL, &lp, &err) == FS_OK);
    if (!lp) {
        fs_world_destroy(w);
        return 1;
    }
    int most = 0;
    for (int p = 0; p < w->npolytopes; p++)
        if (lp->poly_count[p] > most) most = lp->poly_count[p];
    printf("tesseract_lit: %d light-ray paths, up to %d per cell\n", lp->npaths, most);
    CHECK(most > 20000); /* the point of the level: far more than one dispatch's loop budget */

    fs_frame *fr = fs_frame_create(W, H), *fg = fs_frame_create(W, H);
    fs_ref_options opt = { .threads = 0, .paths = lp };
    CHECK(fs_ref_render_ex(w, NULL, fr, &opt, NULL, NULL, NULL, &err) == FS_OK);

    static const bool generic[2] = { false, true };
    for (int v = 0; v < 2; v++) {
        fs_gpu *g = NULL;
        fs_gpu_desc desc = FS_GPU_DESC_DEFAULT;
        desc.generic_shader = generic[v];
        if (fs_gpu_create(&desc, &g, &err) != FS_OK) {
            gpu_test_print_error("fs_gpu_create", &err);
            CHECK(0);
            break;
        }
        fs_gpu_scene *sc = NULL;
        CHECK(fs_gpu_scene_create(g, w, &sc, &err) == FS_OK);
        fs_gpu_stats st = { 0 };
        fs_gpu_render_desc rd = { .camera = &w->camera, .light = FS_GPU_LIGHT_MODE_EXACT };
        bool cpu = fs_gpu_device(g)->type == FS_GPU_DEVICE_CPU;
        if (sc && fs_gpu_render(sc, &rd, fg, &st, &err) == FS_OK) {
            gpu_cmp c = gpu_test_compare(fg, fr, COLOR_TOL);
            printf("%-8s %s: %d dispatch(es), %d light pass(es), %llu pixel(s) at the loop limit; same id %ld/%ld, "
                   "colour on same id max %d/255 mean %.3f/255, %ld over %d/255\n",
                   generic[v] ? "generic" : fs_gpu_scene_access_name(fs_gpu_scene_access_used(sc)), fs_gpu_device(g)->name,
                   st.dispatches, st.light_passes, (unsigned long long)st.loop_limit_pixels, c.same_id, c.pixels, c.max_diff,
                   c.mean_diff, c.color_bad, COLOR_TOL);
            CHECK(c.same_id == c.pixels);
            CHECK(c.color_bad == 0);
            CHECK(st.loop_limit_pixels == 0);
            if (cpu) CHECK(st.light_passes > 1);
            /* the probe: the fast light mode's selection loops run past the limit on lavapipe */
            fs_gpu_render_desc rf = { .camera = &w->camera, .light = FS_GPU_LIGHT_MODE_FAST };
            fs_gpu_stats sf = { 0 };
            CHECK(fs_gpu_render(sc, &rf, fg, &sf, &err) == FS_OK);
            printf("%-8s fast light mode: %llu pixel(s) reported at the loop limit\n", generic[v] ? "generic" : "default",
                   (unsigned long long)sf.loop_limit_pixels);
            if (cpu) CHECK(sf.loop_limit_pixels > 0);
        } else {
            gpu_test_print_error("render", &err);
            CHECK(0);
        }
        fs_gpu_scene_destroy(sc);
        fs_gpu_destroy(g);
    }
    fs_frame_destroy(fr);
    fs_frame_destroy(fg);
    fs_light_paths_destroy(lp);
    fs_world_destroy(w);
    return fs_test_failures ? 1 : 0;
}
