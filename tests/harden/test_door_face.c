/* test_door_face.c - an object face lying in a door plane renders as a face, on both tracers (issue
 * 14): a box in room "blue" touching the plane of the red/blue door, seen from red through that door,
 * against the same box 1e-3 behind the plane. Both must give the same picture up to the visible gap
 * (a few edge pixels); before the fix the touching box's near face was skipped at t = 0 and the box
 * rendered hollow (6.8% of the GPU's pixels differed). The two tracers are also compared with each other on the touching box. */
#include "fs_level.h"
#include "fs_ref.h"
#include "fs_test.h"
#include "gpu_test_util.h"

enum { W = 160,
       H = 90 };
#define MAX_DIFF_FRACTION 0.005 /* pixels over 8/255 between touching and 1e-3 behind */

static long count_diff(const fs_frame *a, const fs_frame *b)
{
    long n = 0;
    for (long i = 0; i < (long)W * H; i++) {
        int worst = 0;
        for (int k = 0; k < 3; k++) {
            int d = abs((int)fs_linear_to_srgb8(a->rgb[3 * i + k]) - (int)fs_linear_to_srgb8(b->rgb[3 * i + k]));
            if (d > worst) worst = d;
        }
        n += worst > 8;
    }
    return n;
}

int main(void)
{
    fs_error err = { 0 };
    fs_gpu *gpu = NULL;
    fs_gpu_desc desc = FS_GPU_DESC_DEFAULT;
    if (fs_gpu_create(&desc, &gpu, &err) != FS_OK) {
        gpu_test_print_error("fs_gpu_create", &err);
        return 1;
    }
    static const char *const names[2] = { "touch", "gap" };
    fs_frame *img[2][2]; /* [level][0 gpu, 1 ref] */
    for (int l = 0; l < 2; l++) {
        char path[1024];
        snprintf(path, sizeof path, "%s/door_face_%s.json", FS_HARDEN_LEVELS, names[l]);
        fs_world *w = NULL;
        if (fs_level_load(path, &w, &err) != FS_OK) {
            gpu_test_print_error(path, &err);
            return 1;
        }
        img[l][0] = fs_frame_create(W, H);
        img[l][1] = fs_frame_create(W, H);
        fs_gpu_scene *sc = NULL;
        CHECK(fs_gpu_scene_create(gpu, w, &sc, &err) == FS_OK);
        fs_gpu_render_desc rd = { .camera = &w->camera };
        CHECK(sc && fs_gpu_render(sc, &rd, img[l][0], NULL, &err) == FS_OK);
        CHECK(fs_ref_render_lit(w, &w->camera, img[l][1], NULL, NULL, &err) == FS_OK);
        fs_gpu_scene_destroy(sc);
        fs_world_destroy(w);
    }
    for (int b = 0; b < 2; b++) {
        long n = count_diff(img[0][b], img[1][b]);
        printf("%s: touching vs 1e-3 behind: %ld of %d pixels differ by more than 8/255 (%.3f%%, bound %.1f%%)\n",
               b ? "ref" : "gpu", n, W * H, 100.0 * n / (W * H), 100.0 * MAX_DIFF_FRACTION);
        CHECK(n <= (long)(MAX_DIFF_FRACTION * W * H));
    }
    gpu_cmp c = gpu_test_compare(img[0][0], img[0][1], 8);
    printf("touching box, gpu vs ref: same id %ld of %ld, %ld of those over 8/255\n", c.same_id, c.pixels, c.color_bad);
    CHECK(c.same_id * 100 >= c.pixels * 99);
    for (int l = 0; l < 2; l++)
        for (int b = 0; b < 2; b++) fs_frame_destroy(img[l][b]);
    fs_gpu_destroy(gpu);
    return TEST_RESULT();
}
