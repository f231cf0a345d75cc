/* test_gpu_golden.c - every demo level (the .json files of content/levels) rendered by the GPU tracer at 160x90
 * from its camera is compared with tests/gpu/golden/NAME.png. Tolerance: drivers round float32
 * differently, so a pixel passes when every 8-bit channel is within PIXEL_TOL; at most BAD_FRACTION
 * of the pixels may fail (edges, checker boundaries). Missing goldens fail.
 * Regenerate only on purpose, then look at the pictures before committing:
 *     cmake --build BUILD --target update-goldens     (runs this program with --update) */
#include "fs_level.h"
#include "fs_test.h"
#include "gpu_test_util.h"

#define W 160
#define H 90
#define PIXEL_TOL 8
#define BAD_FRACTION 0.005

int main(int argc, char **argv)
{
    bool update = argc > 1 && strcmp(argv[1], "--update") == 0;
    fs_error err = { 0 };
    fs_gpu *g = NULL;
    if (fs_gpu_create(NULL, &g, &err) != FS_OK) {
        gpu_test_print_error("fs_gpu_create", &err);
        return 1;
    }
    char **levels;
    int nlevels = gpu_test_levels(&levels);
    CHECK(nlevels > 0);
    fs_frame *f = fs_frame_create(W, H);
    for (int li = 0; li < nlevels; li++) {
        const char *base = gpu_test_basename(levels[li]);
        char golden[2048];
        snprintf(golden, sizeof golden, "%s/%.*s.png", FS_GOLDEN_DIR, (int)(strlen(base) - 5), base);
        fs_world *w = NULL;
        if (fs_level_load(levels[li], &w, &err) != FS_OK) {
            gpu_test_print_error(levels[li], &err);
            CHECK(!"level loads");
            continue;
        }
        fs_gpu_scene *s = NULL;
        bool ok = fs_gpu_scene_create(g, w, &s, &err) == FS_OK && fs_gpu_render(s, NULL, f, NULL, &err) == FS_OK;
        if (!ok) {
            gpu_test_print_error(base, &err);
            CHECK(ok);
        }
        fs_gpu_scene_destroy(s);
        fs_world_destroy(w);
        if (!ok) continue;
        if (update) {
            if (fs_frame_write_png(f, golden, &err) != FS_OK) {
                gpu_test_print_error(golden, &err);
                CHECK(0);
            } else printf("wrote %s\n", golden);
            continue;
        }
        int gw = 0, gh = 0;
        uint8_t *ref = NULL;
        if (fs_read_png_rgb8(golden, &gw, &gh, &ref, &err) != FS_OK) {
            printf("%-22s MISSING golden %s (run the update-goldens target, then look at it)\n", base, golden);
            CHECK(!"golden exists");
            continue;
        }
        CHECK(gw == W && gh == H);
        uint8_t *mine = fs_frame_to_rgb8(f);
        long bad = 0;
        int worst = 0;
        double sum = 0;
        for (long i = 0; gw == W && gh == H && i < (long)W * H; i++) {
            int d = 0;
            for (int k = 0; k < 3; k++) {
                int e = abs((int)mine[3 * i + k] - (int)ref[3 * i + k]);
                if (e > d) d = e;
            }
            if (d > PIXEL_TOL) bad++;
            if (d > worst) worst = d;
            sum += d;
        }
        printf("%-22s vs golden: %ld of %d pixels over %d/255 (allowed %.1f%%), max diff %d/255, mean %.3f/255\n", base,
               bad, W * H, PIXEL_TOL, 100.0 * BAD_FRACTION, worst, sum / (W * H));
        CHECK(bad <= (long)(BAD_FRACTION * W * H));
        free(mine);
        free(ref);
    }
    fs_frame_destroy(f);
    gpu_test_free_levels(levels, nlevels);
    fs_gpu_destroy(g);
    CHECK_EQ_INT(fs_gpu_validation_message_count(), 0);
    return TEST_RESULT();
}
