/* test_gpu_path.c - the path tracer converges to the closed form on a furnace (tests/gpu/data/
 * furnace.json): a closed box, no doors, no lights, every wall of albedo a = 0.5 and emission E = 0.25.
 * What the estimator computes (docs/lighting.md "Path tracing"): emission at path vertices 0..D
 * (D = depth bounces), continuation by Russian roulette with probability q = max(kd) = a and weight
 * kd / q = 1. So one sample is E (K + 1), K the bounces survived, P(K >= k) = a^k for k <= D, and
 *     mean   L_D = E (1 - a^(D+1)) / (1 - a)          (the truncated series; D -> inf: E / (1 - a))
 *     sigma^2 = E^2 (E[(K+1)^2] - E[K+1]^2)            (computed below exactly).
 * Asserted at 32x32 for spp = 16, 64, 256 (seeds differ): the image mean within 5 standard errors of
 * L_D; the per-pixel RMS error within [0.75, 1.33] of sigma / sqrt(spp) (so it falls as
 * 1/sqrt(spp)); the RMS ratio spp 16 / spp 256 in [3, 5.3] (ideal 4). Also: ids are the walls, the
 * progress callback reaches 1, depth 1 gives E (1 + a). Prints the figures. */
#include <math.h>

#include "fs_level.h"
#include "fs_test.h"
#include "gpu_test_util.h"

#define W 32
#define H 32

static double g_last_progress = -1;
static int g_progress_calls = 0;
static void progress(void *user, double f)
{
    (void)user;
    g_last_progress = f;
    g_progress_calls++;
}

/* Mean and standard deviation of one sample for depth D. */
static void furnace_moments(double a, double E, int D, double *mean, double *sd)
{
    double m1 = 0, m2 = 0;
    for (int k = 0; k <= D; k++) {
        double p = k < D ? pow(a, k) * (1 - a) : pow(a, D);
        m1 += p * (k + 1);
        m2 += p * (k + 1) * (k + 1);
    }
    *mean = E * m1;
    *sd = E * sqrt(m2 - m1 * m1);
}

int main(void)
{
    const double a = 0.5, E = 0.25;
    fs_error err = { 0 };
    fs_gpu *g = NULL;
    if (fs_gpu_create(NULL, &g, &err) != FS_OK) {
        gpu_test_print_error("fs_gpu_create", &err);
        return 1;
    }
    fs_world *w = NULL;
    if (fs_level_load(FS_GPU_TEST_DATA "/furnace.json", &w, &err) != FS_OK) {
        gpu_test_print_error("furnace", &err);
        return 1;
    }
    fs_gpu_scene *s = NULL;
    CHECK(fs_gpu_scene_create(g, w, &s, &err) == FS_OK);
    fs_frame *f = fs_frame_create(W, H);
    const int D = 5;
    double LD, sd;
    furnace_moments(a, E, D, &LD, &sd);
    CHECK(fabs(LD - E * (1 - pow(a, D + 1)) / (1 - a)) < 1e-12);
    printf("furnace a = %.2f, E = %.2f, depth %d: L_D = E (1 - a^%d) / (1 - a) = %.6f (infinite depth %.6f), "
           "sigma per sample %.5f\n",
           a, E, D, D + 1, LD, E / (1 - a), sd);
    static const int spps[] = { 16, 64, 256 };
    double rms_at[3] = { 0 };
    for (int k = 0; k < 3 && s; k++) {
        g_last_progress = -1;
        g_progress_calls = 0;
        fs_gpu_render_desc rd = { .mode = FS_GPU_PATH, .depth = D, .spp = spps[k], .seed = (uint32_t)(1000 + k), .progress = progress };
        fs_gpu_stats st;
        if (fs_gpu_render(s, &rd, f, &st, &err) != FS_OK) {
            gpu_test_print_error("path", &err);
            CHECK(0);
            break;
        }
        double sum = 0, se2 = 0;
        int walls = 0;
        for (int i = 0; i < W * H; i++) {
            double v = f->rgb[3 * i + 1]; /* grey: every channel the same */
            CHECK(f->rgb[3 * i] == f->rgb[3 * i + 1] && f->rgb[3 * i + 2] == f->rgb[3 * i + 1]);
            sum += v;
            se2 += (v - LD) * (v - LD);
            if (FS_ID_POLY(f->id[i]) == 0 && FS_ID_SURFACE(f->id[i]) >= FS_ID_FACET_BASE) walls++;
        }
        double mean = sum / (W * H), rms = sqrt(se2 / (W * H));
        double se_mean = sd / sqrt((double)spps[k] * W * H), expect_rms = sd / sqrt((double)spps[k]);
        rms_at[k] = rms;
        printf("spp %4d: mean %.6f (error %+.6f = %+.2f standard errors), per-pixel RMS error %.5f (sigma/sqrt(spp) "
               "%.5f, ratio %.3f), %d dispatches, %.1f ms\n",
               spps[k], mean, mean - LD, (mean - LD) / se_mean, rms,
               expect_rms, rms / expect_rms, st.dispatches, st.gpu_ms);
        CHECK(fabs(mean - LD) < 5 * se_mean);
        CHECK(rms > 0.75 * expect_rms && rms < 1.33 * expect_rms);
        CHECK_EQ_INT(walls, W * H);
        CHECK(g_progress_calls >= 2 && fabs(g_last_progress - 1.0) < 1e-12);
    }
    double ratio = rms_at[0] / rms_at[2];
    printf("RMS error spp 16 / spp 256 = %.3f (1/sqrt(spp) predicts 4)\n", ratio);
    CHECK(ratio > 3.0 && ratio < 5.3);

    /* depth 1: E (1 + a) */
    fs_gpu_render_desc r1 = { .mode = FS_GPU_PATH, .depth = 1, .spp = 64, .seed = 7 };
    if (s && fs_gpu_render(s, &r1, f, NULL, &err) == FS_OK) {
        double sum = 0;
        for (int i = 0; i < W * H; i++) sum += f->rgb[3 * i];
        double m1, s1;
        furnace_moments(a, E, 1, &m1, &s1);
        printf("depth 1: mean %.6f, closed form E (1 + a) = %.6f\n", sum / (W * H), m1);
        CHECK(fabs(m1 - E * (1 + a)) < 1e-12);
        CHECK(fabs(sum / (W * H) - m1) < 5 * s1 / sqrt(64.0 * W * H));
    } else CHECK(0);

    fs_frame_destroy(f);
    fs_gpu_scene_destroy(s);
    fs_world_destroy(w);
    fs_gpu_destroy(g);
    CHECK_EQ_INT(fs_gpu_validation_message_count(), 0);
    return TEST_RESULT();
}
