/* test_gpu_vs_ref.c - the GPU tracer (intrinsic, float32) against the CPU reference (n-D from poses,
 * double) on every demo level with poses, from the level camera and two turned views: at least
 * 99.5% of pixels must carry the same id, and on every pixel with the same id the 8-bit sRGB colour
 * may differ by at most 2/255 per channel. Both variants of the trace pass are checked (scene in
 * uniform buffers, the default here, and in storage buffers). Prints the measured figures. */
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
    fs_gpu *gs[2] = { NULL, NULL };
    static const char *variant[2] = { "ubo", "ssbo" };
    for (int k = 0; k < 2; k++) {
        fs_gpu_desc desc = FS_GPU_DESC_DEFAULT;
        desc.storage_scene = k == 1;
        if (fs_gpu_create(&desc, &gs[k], &err) != FS_OK) { gpu_test_print_error("fs_gpu_create", &err); return 1; }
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
        fs_gpu_scene *sc[2] = { NULL, NULL };
        for (int k = 0; k < 2; k++) CHECK(fs_gpu_scene_create(gs[k], w, &sc[k], &err) == FS_OK);
        static const double yaws[] = { 0.0, 50.0, -65.0 };
        for (int v = 0; v < 3 && sc[0] && sc[1]; v++) {
            fs_camera cam = gpu_test_turn(&w->camera, w->m, yaws[v]);
            if (fs_ref_render(w, &cam, fr, NULL, NULL, &err) != FS_OK) { gpu_test_print_error("ref", &err); CHECK(0); break; }
            for (int k = 0; k < 2; k++) {
                fs_gpu_render_desc rd = { .camera = &cam };
                if (fs_gpu_render(sc[k], &rd, fg, NULL, &err) != FS_OK) { gpu_test_print_error("gpu", &err); CHECK(0); break; }
                gpu_cmp c = gpu_test_compare(fg, fr, COLOR_TOL);
                double frac = (double)c.same_id / (double)c.pixels;
                printf("%-18s %-4s view %+4.0f deg: same id %.3f%% (%ld/%ld), colour on same id: max %d/255, "
                       "mean %.3f/255, %ld over %d/255\n", gpu_test_basename(levels[li]), variant[k], yaws[v], 100.0 * frac,
                       c.same_id, c.pixels, c.max_diff, c.mean_diff, c.color_bad, COLOR_TOL);
                CHECK(frac >= MIN_SAME_ID);
                CHECK_EQ_INT(c.color_bad, 0);
                compared++;
            }
        }
        for (int k = 0; k < 2; k++) fs_gpu_scene_destroy(sc[k]);
        fs_world_destroy(w);
    }
    CHECK(compared >= 6);
    fs_frame_destroy(fg);
    fs_frame_destroy(fr);
    gpu_test_free_levels(levels, nlevels);
    for (int k = 0; k < 2; k++) fs_gpu_destroy(gs[k]);
    CHECK_EQ_INT(fs_gpu_validation_message_count(), 0);
    return TEST_RESULT();
}
