/* test_import_gpu.c LEVEL - an imported level (posed by `foldspace concat`) on the GPU tracer against the
 * CPU reference, as tests/gpu/test_gpu_vs_ref.c does for the demo levels: from the level camera and two
 * turned views, at least 99.5% of the pixels carry the same id and on those the 8-bit sRGB colour is
 * within 2/255 (at most 0.01% of the pixels over). */
#include "fs_level.h"
#include "fs_ref.h"
#include "fs_test.h"
#include "gpu_test_util.h"

#define W 240
#define H 136

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: test_import_gpu LEVEL.json\n");
        return 2;
    }
    fs_error err = { 0 };
    fs_world *w = NULL;
    if (fs_level_load(argv[1], &w, &err) != FS_OK) {
        gpu_test_print_error(argv[1], &err);
        return 1;
    }
    CHECK(w->has_poses);
    fs_gpu_desc desc = FS_GPU_DESC_DEFAULT;
    fs_gpu *g = NULL;
    fs_gpu_scene *sc = NULL;
    if (fs_gpu_create(&desc, &g, &err) != FS_OK) {
        gpu_test_print_error("fs_gpu_create", &err);
        return 1;
    }
    CHECK(fs_gpu_scene_create(g, w, &sc, &err) == FS_OK);
    fs_frame *fg = fs_frame_create(W, H), *fr = fs_frame_create(W, H);
    static const double yaws[] = { 0.0, 35.0, -40.0 };
    for (int v = 0; v < 3 && sc && w->has_poses; v++) {
        fs_camera cam = gpu_test_turn(&w->camera, w->m, yaws[v]);
        if (fs_ref_render_lit(w, &cam, fr, NULL, NULL, &err) != FS_OK) {
            gpu_test_print_error("ref", &err);
            CHECK(0);
            break;
        }
        fs_gpu_render_desc rd = { .camera = &cam, .light = FS_GPU_LIGHT_MODE_EXACT };
        if (fs_gpu_render(sc, &rd, fg, NULL, &err) != FS_OK) {
            gpu_test_print_error("gpu", &err);
            CHECK(0);
            break;
        }
        gpu_cmp c = gpu_test_compare(fg, fr, 2);
        double frac = (double)(c.same_id - c.color_bad) / (double)c.pixels;
        printf("view %+4.0f deg: same id %.3f%% (%ld/%ld), colour on same id: max %d/255, mean %.3f/255, %ld over 2/255\n",
               yaws[v], 100.0 * frac, c.same_id - c.color_bad, c.pixels, c.max_diff, c.mean_diff, c.color_bad);
        CHECK(frac >= 0.995);
        CHECK(c.color_bad * 10000 <= c.pixels);
        if (v == 0 && argc > 2) CHECK(fs_frame_write_png(fg, argv[2], &err) == FS_OK);
    }
    fs_frame_destroy(fg);
    fs_frame_destroy(fr);
    fs_gpu_scene_destroy(sc);
    fs_gpu_destroy(g);
    fs_world_destroy(w);
    CHECK_EQ_INT(fs_gpu_validation_message_count(), 0);
    return TEST_RESULT();
}
