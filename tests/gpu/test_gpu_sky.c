/* test_gpu_sky.c - HDR skies of outdoor polytopes (docs/level-format.md "sky", docs/scenes.md).
 *  1. The lookup convention of fs_sky_radiance (CPU): a direction through a texel centre reads that
 *     texel exactly, half-way between two texels their mean (also across the u seam), the rotation
 *     turns the map about +z, the intensity scales it, a direction straight up or down reads the
 *     first / last row.
 *  2. GPU vs the n-D reference (Phong; sky pixels are the background id): a one-room posed level
 *     whose sky varies in u and v, turned by 30 degrees, three views; and the four seasons level
 *     as `foldspace concat` posed it in R^5 (tests/gpu/data/seasons_posed.json), two views.
 *  3. The path tracer against a closed form: a diffuse sphere of albedo a in a room open on every
 *     side under a sky of radiance 1 above the horizon and 0 below, no lights. A path from the sphere
 *     survives Russian roulette with probability a (weight 1), leaves the convex sphere and reads the
 *     sky, so one sample is 1 with probability p = a (1 + n_z) / 2 (the cosine-weighted fraction of
 *     the hemisphere about the normal n that lies above the horizon) and 0 otherwise. Asserted over
 *     the interior sphere pixels: the mean of (pixel - p at the pixel centre's normal) within 5
 *     standard errors (sqrt(sum p (1 - p) / spp) / N) of 0, and the sky pixels' value exactly the sky. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

#include "fs_exr.h"
#include "fs_level.h"
#include "fs_ref.h"
#include "fs_test.h"
#include "gpu_test_util.h"

#define PI 3.14159265358979323846

/* The direction of map coordinates (u, v) for a sky turned by rot degrees. */
static void dir_of(double u, double v, double rot, double d[3])
{
    double phi = (0.5 - u) * 2 * PI + rot * PI / 180, th = (0.5 - v) * PI;
    d[0] = cos(th) * cos(phi);
    d[1] = cos(th) * sin(phi);
    d[2] = sin(th);
}

static float tex_val(int i, int j, int c) { return c == 0 ? (float)i : c == 1 ? (float)j * 0.5f
                                                                              : 1.0f + 0.25f * (float)((i * 7 + j) % 5); }

static bool write_sky(const char *path, int W, int H, int half)
{
    float *rgb = malloc(sizeof(float) * 3 * (size_t)W * (size_t)H);
    for (int j = 0; j < H; j++)
        for (int i = 0; i < W; i++)
            for (int c = 0; c < 3; c++)
                rgb[3 * (j * W + i) + c] = half ? (j < H / 2 ? 1.0f : 0.0f) : tex_val(i, j, c);
    fs_error err = { 0 };
    fs_status st = fs_exr_write_rgb(path, W, H, rgb, &err);
    free(rgb);
    if (st) gpu_test_print_error(path, &err);
    return st == FS_OK;
}

static char *level_text(const char *sky, double rot, double inten, const char *open, bool posed, bool lit)
{
    char *t = malloc(4096);
    snprintf(t, 4096,
             "{\"format\": \"foldspace-level/1\", \"manifold_dim\": 3%s,"
             " \"materials\": {\"m\": {\"diffuse\": [0.5, 0.5, 0.5], \"specular\": [0, 0, 0]},"
             "                 \"g\": {\"diffuse\": [0.3, 0.6, 0.2], \"checker\": {\"color\": [0.2, 0.4, 0.1], \"scale\": 2}}},"
             " \"polytopes\": [{\"name\": \"out\", \"box\": [20, 20, 20], \"material\": \"g\",%s"
             "   \"sky\": {\"file\": \"%s\", \"rotation\": %g, \"intensity\": %g%s%s},"
             "   \"objects\": [{\"type\": \"sphere\", \"center\": [10, 10, 10], \"radius\": 3, \"material\": \"m\"}]%s}],"
             " \"camera\": {\"polytope\": \"out\", \"position\": [10, 1, 10], \"look_at\": [10, 10, %s], \"fov\": %s},"
             " \"render\": {\"max_distance\": 500, \"background\": [0.9, 0, 0.9], \"ambient\": [%s]}}",
             posed ? ", \"embedding_dim\": 4" : "",
             posed ? " \"pose\": {\"origin\": [1, 2, 3, 4], \"tangents\": [[0, 1, 0, 0], [0, 0, 0, 1], [1, 0, 0, 0]]}," : "",
             sky, rot, inten, open ? ", \"open\": " : "", open ? open : "",
             lit ? ", \"lights\": [{\"position\": [14, 6, 16], \"intensity\": 1.2, \"falloff\": 0.001}]" : "",
             lit ? "8" : "10", lit ? "100" : "40", lit ? "0.1, 0.1, 0.1" : "0, 0, 0");
    return t;
}

static int compare_views(fs_gpu *g, const fs_world *w, const char *what, int W, int H, const double *yaws, int nv)
{
    fs_error err = { 0 };
    fs_gpu_scene *sc = NULL;
    CHECK(fs_gpu_scene_create(g, w, &sc, &err) == FS_OK);
    if (!sc) {
        gpu_test_print_error(what, &err);
        return 0;
    }
    fs_frame *fg = fs_frame_create(W, H), *fr = fs_frame_create(W, H);
    int done = 0;
    for (int v = 0; v < nv; v++) {
        fs_camera cam = gpu_test_turn(&w->camera, w->m, yaws[v]);
        if (fs_ref_render_lit(w, &cam, fr, NULL, NULL, &err) != FS_OK) {
            gpu_test_print_error("ref", &err);
            CHECK(0);
            break;
        }
        fs_gpu_render_desc rd = { .camera = &cam };
        if (fs_gpu_render(sc, &rd, fg, NULL, &err) != FS_OK) {
            gpu_test_print_error("gpu", &err);
            CHECK(0);
            break;
        }
        gpu_cmp c = gpu_test_compare(fg, fr, 1);
        long sky = 0, sky_lit = 0;
        for (long i = 0; i < c.pixels; i++)
            if (fr->id[i] == FS_ID_BACKGROUND) {
                sky++;
                sky_lit += fr->rgb[3 * i] + fr->rgb[3 * i + 1] + fr->rgb[3 * i + 2] > 0.0f;
            }
        double frac = (double)(c.same_id - c.color_bad) / (double)c.pixels;
        printf("%-16s view %+4.0f: same id %.3f%% (%ld/%ld), colour on same id max %d/255 mean %.3f/255, %ld over 1/255; "
               "%ld sky pixels (%ld not black)\n",
               what, yaws[v], 100.0 * (double)c.same_id / (double)c.pixels,
               c.same_id, c.pixels, c.max_diff, c.mean_diff, c.color_bad, sky, sky_lit);
        CHECK(frac >= 0.999);
        CHECK(sky > 0 && sky_lit > sky / 2); /* the sky is seen, and it is not the black background */
        done++;
    }
    fs_frame_destroy(fg);
    fs_frame_destroy(fr);
    fs_gpu_scene_destroy(sc);
    return done;
}

int main(void)
{
    fs_error err = { 0 };
    /* The maps are written next to where the levels stand (FS_TEST_OUT_DIR) and named relative to
     * that folder: asset paths are relative and resolve inside the content root (docs/hardening.md). */
    char tex_path[512], half_path[512], tex_rel[64], half_rel[64];
    snprintf(tex_rel, sizeof tex_rel, "sky_tex_%d.exr", (int)getpid());
    snprintf(half_rel, sizeof half_rel, "sky_half_%d.exr", (int)getpid());
    snprintf(tex_path, sizeof tex_path, "%s/%s", FS_TEST_OUT_DIR, tex_rel);
    snprintf(half_path, sizeof half_path, "%s/%s", FS_TEST_OUT_DIR, half_rel);
    const int TW = 16, TH = 8;
    CHECK(write_sky(tex_path, TW, TH, 0));
    CHECK(write_sky(half_path, 4, 512, 1));

    /* 1. lookup convention */
    char *t = level_text(tex_rel, 30, 0.5, NULL, false, false);
    fs_world *w = NULL;
    CHECK(fs_level_load_string(t, FS_TEST_OUT_DIR "/sky_tex.json", &w, &err) == FS_OK);
    free(t);
    if (!w) {
        gpu_test_print_error("sky level", &err);
        return 1;
    }
    CHECK_EQ_INT(w->polytopes[0].sky_open, 0x2f); /* default: every facet but the floor (-z, facet 4) */
    double worst = 0;
    for (int j = 0; j < TH; j++)
        for (int i = 0; i < TW; i++) {
            double d[3];
            float rgb[3];
            dir_of((i + 0.5) / TW, (j + 0.5) / TH, 30, d);
            fs_sky_radiance(w, 0, d, rgb);
            for (int c = 0; c < 3; c++) worst = fmax(worst, fabs(rgb[c] - 0.5 * tex_val(i, j, c)));
            /* half-way to the next texel in u (wrapping at the seam) */
            dir_of((i + 1.0) / TW, (j + 0.5) / TH, 30, d);
            fs_sky_radiance(w, 0, d, rgb);
            for (int c = 0; c < 3; c++)
                worst = fmax(worst, fabs(rgb[c] - 0.25 * (tex_val(i, j, c) + tex_val((i + 1) % TW, j, c))));
        }
    double up[3] = { 0, 0, 1 }, down[3] = { 0, 0, -2 };
    float ru[3], rd_[3];
    fs_sky_radiance(w, 0, up, ru);
    fs_sky_radiance(w, 0, down, rd_);
    printf("lookup: worst error at texel centres and u midpoints %.3g; up reads row 0 (G %.3f), down the last row (G %.3f)\n",
           worst, ru[1], rd_[1]);
    CHECK(worst < 1e-5);
    CHECK(fabs(ru[1] - 0.5 * 0.5 * 0) < 1e-6 && fabs(rd_[1] - 0.5 * 0.5 * (TH - 1)) < 1e-5);
    fs_world_destroy(w);

    fs_gpu *g = NULL;
    if (fs_gpu_create(NULL, &g, &err) != FS_OK) {
        gpu_test_print_error("fs_gpu_create", &err);
        return 1;
    }

    /* 2. GPU vs reference */
    t = level_text(tex_rel, 30, 0.7, "[\"+x\", \"-y\", \"+y\", \"+z\", \"-x\"]", true, true);
    w = NULL;
    CHECK(fs_level_load_string(t, FS_TEST_OUT_DIR "/sky_posed.json", &w, &err) == FS_OK);
    free(t);
    static const double yaws3[] = { 0.0, 70.0, 180.0 }, yaws2[] = { 0.0, 35.0 };
    if (w) {
        CHECK_EQ_INT(compare_views(g, w, "sky room (R^4)", 64, 48, yaws3, 3), 3);
        fs_world_destroy(w);
    }
    w = NULL;
    if (fs_level_load(FS_GPU_TEST_DATA "/seasons_posed.json", &w, &err) != FS_OK) {
        gpu_test_print_error("seasons", &err);
        CHECK(0);
    }
    if (w) {
        CHECK_EQ_INT(compare_views(g, w, "seasons (R^5)", 96, 54, yaws2, 2), 2);
        fs_world_destroy(w);
    }

    /* 3. path tracer under the half sky */
    const double a = 0.5;
    t = level_text(half_rel, 0, 1.0, "[\"-x\", \"+x\", \"-y\", \"+y\", \"-z\", \"+z\"]", false, false);
    w = NULL;
    CHECK(fs_level_load_string(t, FS_TEST_OUT_DIR "/sky_half.json", &w, &err) == FS_OK);
    free(t);
    if (w) {
        const int W = 48, H = 48, spp = 64;
        fs_gpu_scene *sc = NULL;
        CHECK(fs_gpu_scene_create(g, w, &sc, &err) == FS_OK);
        fs_frame *f = fs_frame_create(W, H);
        fs_gpu_render_desc rd = { .mode = FS_GPU_PATH, .depth = 3, .spp = spp, .seed = 7 };
        if (sc && fs_gpu_render(sc, &rd, f, NULL, &err) == FS_OK) {
            double sum_e = 0, sum_var = 0, top = 0, bottom = 0;
            int n = 0, ntop = 0, nbot = 0, sky_px = 0, sky_bad = 0;
            for (int y = 1; y < H - 1; y++)
                for (int x = 1; x < W - 1; x++) {
                    int i = y * W + x;
                    double d[3];
                    fs_camera_ray(&w->camera, 3, W, H, x + 0.5, y + 0.5, d);
                    if (f->id[i] == FS_ID_BACKGROUND) {
                        if (fabs(d[2]) > 0.02 && f->id[i - 1] == FS_ID_BACKGROUND && f->id[i + 1] == FS_ID_BACKGROUND &&
                            f->id[i - W] == FS_ID_BACKGROUND && f->id[i + W] == FS_ID_BACKGROUND) {
                            sky_px++; /* the jittered samples of this pixel all see the sky */
                            sky_bad += fabs(f->rgb[3 * i + 1] - (d[2] > 0 ? 1.0 : 0.0)) > 1e-6;
                        }
                        continue;
                    }
                    if (f->id[i - 1] != f->id[i] || f->id[i + 1] != f->id[i] || f->id[i - W] != f->id[i] || f->id[i + W] != f->id[i])
                        continue;
                    /* the sphere hit of the pixel centre's ray */
                    const double *o = w->camera.pos, c[3] = { 10, 10, 10 };
                    double oc[3] = { o[0] - c[0], o[1] - c[1], o[2] - c[2] };
                    double b = oc[0] * d[0] + oc[1] * d[1] + oc[2] * d[2], cc = oc[0] * oc[0] + oc[1] * oc[1] + oc[2] * oc[2] - 9;
                    double h = b * b - cc;
                    if (h < 0) continue;
                    double tt = -b - sqrt(h), nz = (o[2] + tt * d[2] - c[2]) / 3.0;
                    double p = a * (1 + nz) / 2;
                    sum_e += f->rgb[3 * i + 1] - p;
                    sum_var += p * (1 - p) / spp;
                    n++;
                    if (nz > 0.5) {
                        top += f->rgb[3 * i + 1];
                        ntop++;
                    }
                    if (nz < -0.5) {
                        bottom += f->rgb[3 * i + 1];
                        nbot++;
                    }
                }
            double mean_e = n ? sum_e / n : 1, se = n ? sqrt(sum_var) / n : 1;
            printf("path, half sky over a sphere of albedo %.2f, %d spp: %d interior sphere pixels, mean error against "
                   "a (1 + n_z) / 2 %+.5f = %+.2f standard errors; mean top (n_z > 0.5) %.4f, bottom (n_z < -0.5) %.4f; "
                   "%d sky pixels, %d off the sky\n",
                   a, spp, n, mean_e, mean_e / se, ntop ? top / ntop : 0, nbot ? bottom / nbot : 0,
                   sky_px, sky_bad);
            CHECK(n > 300);
            CHECK(fabs(mean_e) < 5 * se);
            CHECK(ntop > 20 && nbot > 20 && top / ntop > 0.35 && bottom / nbot < 0.15); /* closed form: 0.375..0.5 and 0..0.125 */
            CHECK(sky_px > 100 && sky_bad == 0);
        } else {
            gpu_test_print_error("path", &err);
            CHECK(0);
        }
        fs_frame_destroy(f);
        fs_gpu_scene_destroy(sc);
        fs_world_destroy(w);
    }
    remove(tex_path);
    remove(half_path);
    fs_gpu_destroy(g);
    CHECK_EQ_INT(fs_gpu_validation_message_count(), 0);
    return TEST_RESULT();
}
