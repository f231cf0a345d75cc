/* test_gpu_vs_ref.c - the GPU tracer (intrinsic, float32) against the CPU reference (n-D from poses,
 * double) on every demo level with poses, lit through the light-ray paths on both sides (Phong with
 * shadow rays, docs/lighting.md; the reference through fs_ref_render_lit), from the level camera and
 * two turned views: at least 99.5% of pixels must carry the same id, and on pixels with the same id
 * the 8-bit sRGB colour may differ by at most 2/255 per channel. The id's light mask holds path
 * slots 0..3 only: a same-id pixel whose colour differs by more (a grazing shadow ray of slot >= 4
 * decided differently) counts as an id mismatch, and at most 0.01% of the pixels may be such. All variants of the trace pass are checked: the three
 * scene access paths (texel, uniform, storage buffers), each specialized to the scene's features,
 * and the unspecialized (generic) shader. Prints the measured figures. */
#include "fs_level.h"
#include "fs_ref.h"
#include "fs_test.h"
#include "gpu_test_util.h"

#define W 320
#define H 180
#define MIN_SAME_ID 0.995
#define COLOR_TOL 2

int main(void)
{
    fs_error err = { 0 };
#define NV 4
    fs_gpu *gs[NV] = { NULL, NULL, NULL, NULL };
    static const fs_gpu_scene_access access[NV] = { FS_GPU_SCENE_TEXEL, FS_GPU_SCENE_UBO, FS_GPU_SCENE_STORAGE, FS_GPU_SCENE_UBO };
    static const bool generic[NV] = { false, false, false, true }; /* the unspecialized shader */
    /* (Sanitizer builds: lavapipe's own leaks with the texel and storage variants are suppressed by
     * tests/gpu/lsan_lavapipe.supp.) */
    const int first_variant = 0, last_variant = NV - 1;
    for (int k = first_variant; k <= last_variant; k++) {
        fs_gpu_desc desc = FS_GPU_DESC_DEFAULT;
        desc.scene_access = access[k];
        desc.generic_shader = generic[k];
        if (fs_gpu_create(&desc, &gs[k], &err) != FS_OK) {
            gpu_test_print_error("fs_gpu_create", &err);
            return 1;
        }
    }
    char **levels;
    int nlevels = gpu_test_levels(&levels);
    CHECK(nlevels > 0);
    fs_frame *fg = fs_frame_create(W, H), *fr = fs_frame_create(W, H);
    int compared = 0;
    for (int li = 0; li < nlevels; li++) {
        fs_world *w = NULL;
        if (fs_level_load(levels[li], &w, &err) != FS_OK) {
            gpu_test_print_error(levels[li], &err);
            CHECK(!"level loads");
            continue;
        }
        if (!w->has_poses) {
            printf("%-18s skipped: no poses (the reference needs them)\n", gpu_test_basename(levels[li]));
            fs_world_destroy(w);
            continue;
        }
        fs_gpu_scene *sc[NV] = { NULL, NULL, NULL, NULL };
        for (int k = first_variant; k <= last_variant; k++) {
            CHECK(fs_gpu_scene_create(gs[k], w, &sc[k], &err) == FS_OK);
            CHECK(sc[k] && fs_gpu_scene_access_used(sc[k]) == access[k]);
        }
        static const double yaws[] = { 0.0, 50.0, -65.0 };
        for (int v = 0; v < 3 && sc[first_variant] && sc[last_variant]; v++) {
            fs_camera cam = gpu_test_turn(&w->camera, w->m, yaws[v]);
            if (fs_ref_render_lit(w, &cam, fr, NULL, NULL, &err) != FS_OK) {
                gpu_test_print_error("ref", &err);
                CHECK(0);
                break;
            }
            for (int k = first_variant; k <= last_variant; k++) {
                fs_gpu_render_desc rd = { .camera = &cam, .light = FS_GPU_LIGHT_MODE_EXACT }; /* the reference sums every path */
                if (fs_gpu_render(sc[k], &rd, fg, NULL, &err) != FS_OK) {
                    gpu_test_print_error("gpu", &err);
                    CHECK(0);
                    break;
                }
                gpu_cmp c = gpu_test_compare(fg, fr, COLOR_TOL);
                double frac = (double)(c.same_id - c.color_bad) / (double)c.pixels;
                printf("%-18s %-7s view %+4.0f deg: same id %.3f%% (%ld/%ld), colour on same id: max %d/255, "
                       "mean %.3f/255, %ld over %d/255\n",
                       gpu_test_basename(levels[li]), generic[k] ? "generic" : fs_gpu_scene_access_name(access[k]), yaws[v], 100.0 * frac,
                       c.same_id - c.color_bad, c.pixels, c.max_diff, c.mean_diff, c.color_bad, COLOR_TOL);
                CHECK(frac >= MIN_SAME_ID);
                CHECK(c.color_bad * 10000 <= c.pixels);
                compared++;
            }
        }
        for (int k = 0; k < NV; k++) fs_gpu_scene_destroy(sc[k]);
        fs_world_destroy(w);
    }
    CHECK(compared >= 3 * (last_variant - first_variant + 1));
    fs_frame_destroy(fg);
    fs_frame_destroy(fr);
    gpu_test_free_levels(levels, nlevels);
    for (int k = 0; k < NV; k++) fs_gpu_destroy(gs[k]);
    CHECK_EQ_INT(fs_gpu_validation_message_count(), 0);
    return TEST_RESULT();
}
