/* smooth_converge.c - curved spaces from polytopes, converging (docs/smooth.md): the same view of the
 * smooth manifold (engine/smooth) and of its polytope approximations on the GPU tracer, with the
 * image difference per refinement and the time of each. S^3 (content/smooth/s3.json) against the
 * tesseract, 24-cell, 120-cell and 600-cell boundaries; the cylinder (content/smooth/cylinder.json)
 * against k = 10, 20, 40, 80 boxes. Prints a table; with --png DIR writes the pictures.
 * Not a test (minutes of CPU). usage: fs_smooth_converge [--size WxH] [--png DIR] [CONTENT_DIR] */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fs_gpu.h"
#include "fs_level.h"
#include "fs_smooth.h"

static double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static void diff(const fs_frame *a, const fs_frame *b, double *mean, double *frac_off)
{
    long n = (long)a->width * a->height, off = 0;
    double sum = 0;
    for (long i = 0; i < n; i++) {
        int worst = 0;
        for (int k = 0; k < 3; k++) {
            int d = abs((int)fs_linear_to_srgb8(a->rgb[3 * i + k]) - (int)fs_linear_to_srgb8(b->rgb[3 * i + k]));
            if (d > worst) worst = d;
        }
        sum += worst;
        off += worst > 8;
    }
    *mean = sum / n;
    *frac_off = (double)off / n;
}

int main(int argc, char **argv)
{
    const char *content = FS_TEST_CONTENT_DIR, *png = NULL;
    int W = 96, H = 54;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--png") && i + 1 < argc) png = argv[++i];
        else if (!strcmp(argv[i], "--size") && i + 1 < argc) { if (sscanf(argv[++i], "%dx%d", &W, &H) != 2) return 2; }
        else content = argv[i];
    }
    fs_error e;
    fs_gpu *g = NULL;
    fs_gpu_desc desc = FS_GPU_DESC_DEFAULT;
    if (fs_gpu_create(&desc, &g, &e) != FS_OK) { fprintf(stderr, "no GPU: %s\n", e.msg); return 1; }
    static const struct { const char *smooth, *png; const char *levels[4]; const char *names[4]; } sets[2] = {
        { "s3", "converge_s3", { "s3_tesseract", "s3_24cell", "s3_120cell", "s3_600cell" }, { "tesseract (8)", "24-cell (24)", "120-cell (120)", "600-cell (600)" } },
        { "cylinder", "converge_cyl", { "cyl_k10", "cyl_k20", "cyl_k40", "cyl_k80" }, { "k = 10", "k = 20", "k = 40", "k = 80" } },
    };
    printf("%-10s %-16s %14s %18s %12s\n", "manifold", "approximation", "mean |diff|", "pixels off >8/255", "time (s)");
    for (int si = 0; si < 2; si++) {
        char path[1024];
        snprintf(path, sizeof path, "%s/smooth/%s.json", content, sets[si].smooth);
        fs_smooth_scene *s = NULL;
        if (fs_smooth_load(path, &s, &e) != FS_OK) { fprintf(stderr, "%s: %s\n", path, e.msg); return 1; }
        fs_frame *fs_ = fs_frame_create(W, H), *fg = fs_frame_create(W, H);
        fs_smooth_stats st;
        double t0 = now_s();
        if (fs_smooth_render(s, NULL, fs_, 2, &st, NULL, NULL, &e) != FS_OK) { fprintf(stderr, "%s\n", e.msg); return 1; }
        printf("%-10s %-16s %14s %18s %12.2f   (smooth tracer, %.0f steps per ray, CPU %.2f s wall)\n", sets[si].smooth, "smooth", "-", "-",
               now_s() - t0, (double)st.steps / (double)st.rays, st.seconds);
        if (png) {
            snprintf(path, sizeof path, "%s/%s_smooth.png", png, sets[si].png);
            fs_frame_write_png(fs_, path, &e);
        }
        for (int li = 0; li < 4; li++) {
            snprintf(path, sizeof path, "%s/curved/%s.json", content, sets[si].levels[li]);
            fs_world *w = NULL;
            if (fs_level_load(path, &w, &e) != FS_OK) { fprintf(stderr, "%s: %s\n", path, e.msg); return 1; }
            fs_gpu_scene *sc = NULL;
            if (fs_gpu_scene_create(g, w, &sc, &e) != FS_OK) { fprintf(stderr, "%s: %s\n", path, e.msg); return 1; }
            fs_gpu_render_desc rd = { 0 };
            fs_gpu_stats gs;
            fs_gpu_render(sc, &rd, fg, &gs, &e);   /* warm-up: shader compilation */
            t0 = now_s();
            if (fs_gpu_render(sc, &rd, fg, &gs, &e) != FS_OK) { fprintf(stderr, "%s\n", e.msg); return 1; }
            double t = now_s() - t0, mean, off;
            diff(fs_, fg, &mean, &off);
            printf("%-10s %-16s %14.2f %17.1f%% %12.3f   (GPU %s, %.1f ms on the device)\n", sets[si].smooth, sets[si].names[li], mean,
                   100 * off, t, fs_gpu_device(g)->name, gs.gpu_ms);
            if (png) {
                snprintf(path, sizeof path, "%s/%s_%s.png", png, sets[si].png, sets[si].levels[li]);
                fs_frame_write_png(fg, path, &e);
            }
            fs_gpu_scene_destroy(sc);
            fs_world_destroy(w);
        }
        fs_frame_destroy(fs_);
        fs_frame_destroy(fg);
        fs_smooth_destroy(s);
    }
    fs_gpu_destroy(g);
    return 0;
}
