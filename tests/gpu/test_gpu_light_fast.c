/* test_gpu_light_fast.c - the fast light mode (docs/lighting.md "Many paths") against the exact sum
 * over the light-ray paths (--light exact, the reference), Phong, on every demo level:
 *  - a level whose polytopes all have at most FS_GPU_LIGHT_EXACT_MAX paths (every level but the
 *    bench levels) renders bit for bit the same picture and ids in both modes (the rule that keeps
 *    the goldens and the GPU-vs-reference tests unchanged);
 *  - a level with more (bench_lattice, bench_torus3: 37 paths in their one room) has a mean error
 *    under 1/255 (per pixel the largest 8-bit sRGB channel difference), printed with the max;
 *  - where fast differs from exact, the image mean of the difference is near 0 (no bias), also with
 *    the light budget raised to 4 crossings (385 paths in the room; each shading point still gets at
 *    most HEAD + TAIL = 12 shadow rays; there the mean error is 5.0/255 since the paths are culled
 *    by their windows' cones (8.7/255 with the first window alone), bounded by 5.5/255: not the
 *    issue's 1/255);
 *  - the fast mode is deterministic (same seed, same picture) and the seed changes only tail picks;
 *  - the tree mode (docs/lighting.md "The light tree") is the exact sum on the levels of few paths,
 *    has a mean error under 1/255 at 37 paths and under 9.5/255 at 385, no bias over the image, and
 *    at 385 paths the mean of 4 seeds is at most 0.75 of one frame's error (it converges).
 * Figures printed per level; the many-path levels at 320x180 (the pooling tile is 4x2 pixels, so
 * the error grows as the image shrinks: this is half the bench size). */
#include "fs_level.h"
#include "fs_light.h"
#include "fs_test.h"
#include "gpu_test_util.h"
#include "fs_gpu_types.h" /* FS_GPU_LIGHT_EXACT_MAX */
#include <stdlib.h>
#include <string.h>

/* The tree mode's bounds on the mean error: at 37 paths, 320x180, measured 0.969/255 (the issue's
 * 1/255); at 385 paths, 160x90, measured 8.75/255 one frame and 4.46/255 over 4 seeds */
#define TREE_MEAN_37 1.0
#define TREE_MEAN_385 9.5


typedef struct err_stats {
    double mean, signed_lin;
    int max;
    double over1;
    bool ids_same;
} err_stats;

static err_stats compare(const fs_frame *fast, const fs_frame *exact)
{
    err_stats e = { 0, 0, 0, 0, true };
    long n = (long)fast->width * fast->height, over = 0;
    double sum = 0, sgn = 0;
    for (long i = 0; i < n; i++) {
        int d = 0;
        for (int k = 0; k < 3; k++) {
            int x = abs((int)fs_linear_to_srgb8(fast->rgb[3 * i + k]) - (int)fs_linear_to_srgb8(exact->rgb[3 * i + k]));
            if (x > d) d = x;
            sgn += (double)fast->rgb[3 * i + k] - (double)exact->rgb[3 * i + k];
        }
        sum += d;
        if (d > e.max) e.max = d;
        if (d > 1) over++;
        if (fast->id[i] != exact->id[i]) e.ids_same = false;
    }
    e.mean = sum / (double)n;
    e.over1 = (double)over / (double)n;
    e.signed_lin = 255.0 * sgn / (3.0 * (double)n);
    return e;
}

static bool same_frames(const fs_frame *a, const fs_frame *b)
{
    size_t n = (size_t)a->width * a->height;
    return memcmp(a->rgb, b->rgb, n * 3 * sizeof a->rgb[0]) == 0 && memcmp(a->id, b->id, n * sizeof a->id[0]) == 0;
}

/* The most paths any polytope of w has under the GPU scene's light config (cfg NULL: the default,
 * with the fallback fs_gpu_scene_create applies when the world budget gives too many). */
static int max_paths_per_polytope(const fs_world *w, const fs_light_config *cfg)
{
    fs_light_paths *lp = NULL;
    fs_error err = { 0 };
    fs_status st = fs_light_paths_build(w, cfg, &lp, &err);
    if (st == FS_ERR_LIMIT && !cfg) {
        fs_light_config c = fs_light_config_default();
        c.max_crossings = 2;
        c.min_attenuation = 1.0 / 256.0;
        st = fs_light_paths_build(w, &c, &lp, &err);
    }
    if (st != FS_OK) return -1;
    int mx = 0;
    for (int p = 0; p < lp->npolytopes; p++)
        if (lp->poly_count[p] > mx) mx = lp->poly_count[p];
    fs_light_paths_destroy(lp);
    return mx;
}

/* want_mean: the bound asserted on the mean error (0: none, figures only). Levels summed exactly
 * either way are compared at 160x90 (the same code runs), the others at w x h. */
static void check_level(fs_gpu *g, const char *path, const fs_light_config *cfg, const char *label, double want_mean,
                        double want_tree, int accum, int W, int H)
{
    fs_error err = { 0 };
    fs_world *w = NULL;
    if (fs_level_load(path, &w, &err) != FS_OK) {
        gpu_test_print_error(path, &err);
        CHECK(!"level loads");
        return;
    }
    int npaths = max_paths_per_polytope(w, cfg);
    CHECK(npaths >= 0);
    if (npaths <= FS_GPU_LIGHT_EXACT_MAX) {
        W = 160;
        H = 90;
    }
    fs_gpu_scene *s = NULL;
    fs_frame *fa = fs_frame_create(W, H), *fb = fs_frame_create(W, H), *ex = fs_frame_create(W, H);
    fs_gpu_render_desc rfast = { .light = FS_GPU_LIGHT_MODE_FAST }, rexact = { .light = FS_GPU_LIGHT_MODE_EXACT };
    fs_gpu_render_desc rseed = { .light = FS_GPU_LIGHT_MODE_FAST, .seed = 7 };
    bool ok = fa && fb && ex && fs_gpu_scene_create_ex(g, w, cfg, &s, &err) == FS_OK &&
              fs_gpu_render(s, &rexact, ex, NULL, &err) == FS_OK && fs_gpu_render(s, &rfast, fa, NULL, &err) == FS_OK &&
              fs_gpu_render(s, &rfast, fb, NULL, &err) == FS_OK;
    if (!ok) {
        gpu_test_print_error(label, &err);
        CHECK(ok);
        goto done;
    }
    CHECK(same_frames(fa, fb)); /* deterministic per pixel and seed */
    err_stats e = compare(fa, ex);
    printf("%-30s %3d paths/polytope: fast vs exact mean %.3f/255, max %d/255, %.2f%% of pixels over 1/255, ids %s; "
           "image mean of fast - exact (linear) %+.3f/255\n",
           label, npaths, e.mean, e.max, 100.0 * e.over1,
           e.ids_same ? "same" : "differ", e.signed_lin);
    /* The tree mode (docs/lighting.md "The light tree"): the same exact sum on polytopes of at most
     * FS_GPU_LIGHT_EXACT_MAX paths; with more, a bounded error, no bias over the image, and a still
     * view averaged over seeds closer to exact than one frame (it converges). */
    fs_gpu_render_desc rtree = { .light = FS_GPU_LIGHT_MODE_TREE };
    ok = fs_gpu_render(s, &rtree, fb, NULL, &err) == FS_OK;
    CHECK(ok);
    if (ok && npaths <= FS_GPU_LIGHT_EXACT_MAX) {
        CHECK(same_frames(fb, ex));
    } else if (ok) {
        err_stats et = compare(fb, ex);
        printf("%-30s tree vs exact mean %.3f/255, max %d/255, %.2f%% of pixels over 1/255; image mean of tree - exact "
               "%+.3f/255\n",
               label, et.mean, et.max, 100.0 * et.over1, et.signed_lin);
        if (want_tree > 0) CHECK(et.mean < want_tree);
        CHECK(fabs(et.signed_lin) < 0.25);
        if (accum > 1) {
            size_t nv = (size_t)W * H * 3;
            float *sum = calloc(nv, sizeof *sum);
            CHECK(sum != NULL);
            for (int f = 0; sum && ok && f < accum; f++) {
                rtree.seed = (uint32_t)f;
                ok = fs_gpu_render(s, &rtree, fb, NULL, &err) == FS_OK;
                for (size_t i = 0; ok && i < nv; i++) sum[i] += fb->rgb[i] / (float)accum;
            }
            CHECK(ok);
            if (sum && ok) {
                memcpy(fb->rgb, sum, nv * sizeof *sum);
                err_stats ea = compare(fb, ex);
                printf("%-30s tree, mean of %d seeds: mean %.3f/255, max %d/255 (one frame: %.3f/255)\n", label, accum,
                       ea.mean, ea.max, et.mean);
                CHECK(ea.mean < 0.75 * et.mean);
            }
            free(sum);
        }
    }
    if (npaths <= FS_GPU_LIGHT_EXACT_MAX) {
        CHECK(same_frames(fa, ex)); /* summed exactly: the very same picture */
    } else {
        if (want_mean > 0) CHECK(e.mean < want_mean);
        /* The tail estimate is unbiased before pooling and the pooling mixes neighbours' tails, so
         * over the image fast and exact agree on average (a biased estimator, e.g. taking the tail
         * to be lit like the head, is off by +0.9/255 on the lattice). */
        CHECK(fabs(e.signed_lin) < 0.25);
        /* another seed moves the tail picks: another picture, the same error scale */
        ok = fs_gpu_render(s, &rseed, fb, NULL, &err) == FS_OK;
        CHECK(ok);
        if (ok) {
            err_stats e2 = compare(fb, ex);
            printf("%-30s seed 7: mean %.3f/255, max %d/255, image mean of fast - exact %+.3f/255\n", label, e2.mean,
                   e2.max, e2.signed_lin);
            if (e.max > 0) CHECK(!same_frames(fb, fa));
            if (want_mean > 0) CHECK(e2.mean < want_mean);
            CHECK(fabs(e2.signed_lin) < 0.25);
        }
    }
done:
    fs_gpu_scene_destroy(s);
    fs_frame_destroy(fa);
    fs_frame_destroy(fb);
    fs_frame_destroy(ex);
    fs_world_destroy(w);
}

int main(void)
{
    fs_error err = { 0 };
    fs_gpu *g = NULL;
    if (fs_gpu_create(NULL, &g, &err) != FS_OK) {
        gpu_test_print_error("fs_gpu_create", &err);
        return 1;
    }
    char **levels;
    int nlevels = gpu_test_levels(&levels);
    CHECK(nlevels > 0);
    for (int li = 0; li < nlevels; li++) check_level(g, levels[li], NULL, gpu_test_basename(levels[li]), 1.0, TREE_MEAN_37, 0, 320, 180);
    /* Many more paths: the lattice's light through up to 4 doors. */
    char path[2048];
    snprintf(path, sizeof path, "%s/levels/bench_lattice.json", gpu_test_content_dir());
    fs_light_config c = fs_light_config_default();
    c.max_crossings = 4;
    c.min_attenuation = 1.0 / 256.0;
    /* 385 paths: after the culling by the windows' cones at most one path per facing copy of the
     * light can reach a point, and the 12 shadow rays leave a tail of dozens of lit-or-not paths
     * whose pooled estimate is noisy (mean error 5.0/255, docs/lighting.md; the 1/255 is not
     * met here): the unbiasedness check and the bound 5.5/255 on the mean. */
    check_level(g, path, &c, "bench_lattice (4 crossings)", 5.5, TREE_MEAN_385, 4, 160, 90);
    gpu_test_free_levels(levels, nlevels);
    fs_gpu_destroy(g);
    CHECK_EQ_INT(fs_gpu_validation_message_count(), 0);
    return TEST_RESULT();
}
