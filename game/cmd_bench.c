/* cmd_bench.c - `foldspace bench LEVEL`: times the GPU tracer (timestamp queries around the trace
 * dispatch, after warm-up) and the CPU reference (wall clock; levels with poses only) on the same
 * view, and prints rays/s, polytope steps/s and their ratio. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fs_commands.h"
#include "fs_gpu.h"
#include "fs_image.h"
#include "fs_level.h"
#include "fs_ref.h"
#include "fs_world.h"

static void bench_usage(FILE *f)
{
    fprintf(f,
        "usage: foldspace bench LEVEL [options]\n"
        "Times the GPU tracer and the CPU reference on LEVEL's camera view and prints, per backend, the\n"
        "time per frame, primary rays/s and polytope steps/s (one step = one polytope visited by a\n"
        "primary ray, Section 4), and the GPU/reference ratio. The reference needs poses; without them it\n"
        "is skipped with a note.\n\n"
        "options:\n"
        "  --size WxH        image size (default 640x360)\n"
        "  --frames N        timed GPU frames after warm-up (default 10)\n"
        "  --warmup N        untimed GPU frames first (default 2; lavapipe compiles on first use)\n"
        "  --ref-frames N    timed reference frames (default 1; 0 skips the reference)\n"
        "  --device N        Vulkan device index (see foldspace render --device list)\n"
        "  --scene-access A  how the trace pass reads the scene: auto (default), ubo, texel or storage\n"
        "  -h, --help        this help\n");
}

static double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static bool parse_count(const char *s, int lo, int *out)
{
    char *end;
    errno = 0;
    long v = s ? strtol(s, &end, 10) : 0;
    if (!s || errno || end == s || *end || v < lo || v > 100000) return false;
    *out = (int)v;
    return true;
}

static void print_error(const char *what, const fs_error *err)
{
    char msg[1400];
    fs_error_format(err, msg, sizeof msg);
    fprintf(stderr, "foldspace bench: %s: %s\n", what, msg);
}

int fs_cmd_bench(int argc, char **argv)
{
    const char *level = NULL;
    int width = 640, height = 360, frames = 10, warmup = 2, ref_frames = 1, device = -1;
    fs_gpu_scene_access access = FS_GPU_SCENE_AUTO;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "-h") || !strcmp(a, "--help")) { bench_usage(stdout); return 0; }
        else if (!strcmp(a, "--size")) {
            char x;
            if (!v || sscanf(v, "%d%c%d", &width, &x, &height) != 3 || (x != 'x' && x != 'X') || width <= 0 || height <= 0 ||
                width > 16384 || height > 16384) {
                fprintf(stderr, "foldspace bench: --size wants WxH (e.g. 640x360)\n");
                return 2;
            }
            i++;
        } else if (!strcmp(a, "--frames")) { if (!parse_count(v, 1, &frames)) { fprintf(stderr, "foldspace bench: --frames wants N >= 1\n"); return 2; } i++; }
        else if (!strcmp(a, "--warmup")) { if (!parse_count(v, 0, &warmup)) { fprintf(stderr, "foldspace bench: --warmup wants N >= 0\n"); return 2; } i++; }
        else if (!strcmp(a, "--ref-frames")) { if (!parse_count(v, 0, &ref_frames)) { fprintf(stderr, "foldspace bench: --ref-frames wants N >= 0\n"); return 2; } i++; }
        else if (!strcmp(a, "--device")) { if (!parse_count(v, 0, &device)) { fprintf(stderr, "foldspace bench: --device wants an index\n"); return 2; } i++; }
        else if (!strcmp(a, "--scene-access")) {
            if (!v) { fprintf(stderr, "foldspace bench: --scene-access needs a value\n"); return 2; }
            if (!strcmp(v, "auto")) access = FS_GPU_SCENE_AUTO;
            else if (!strcmp(v, "ubo")) access = FS_GPU_SCENE_UBO;
            else if (!strcmp(v, "texel")) access = FS_GPU_SCENE_TEXEL;
            else if (!strcmp(v, "storage")) access = FS_GPU_SCENE_STORAGE;
            else { fprintf(stderr, "foldspace bench: --scene-access must be auto, ubo, texel or storage\n"); return 2; }
            i++;
        }
        else if (a[0] == '-' && a[1]) { fprintf(stderr, "foldspace bench: unknown option %s (see --help)\n", a); return 2; }
        else if (!level) level = a;
        else { fprintf(stderr, "foldspace bench: more than one level given\n"); return 2; }
    }
    if (!level) { fprintf(stderr, "foldspace bench: no level given\n\n"); bench_usage(stderr); return 2; }

    fs_error err = { 0 };
    fs_world *w = NULL;
    fs_frame *frame = NULL;
    fs_gpu *gpu = NULL;
    fs_gpu_scene *scene = NULL;
    int rc = 1;
    if (fs_level_load(level, &w, &err) != FS_OK) { print_error("cannot load the level", &err); goto done; }
    frame = fs_frame_create(width, height);
    if (!frame) { fprintf(stderr, "foldspace bench: out of memory\n"); goto done; }
    fs_gpu_desc desc = FS_GPU_DESC_DEFAULT;
    desc.device = device;
    desc.scene_access = access;
    if (fs_gpu_create(&desc, &gpu, &err) != FS_OK) { print_error("no usable Vulkan device", &err); goto done; }
    if (fs_gpu_scene_create(gpu, w, &scene, &err) != FS_OK) { print_error("cannot upload the level", &err); goto done; }

    printf("level: %s (%s), %dx%d, max_crossings %d, max_distance %g\n", level, w->name, width, height,
           w->render.max_crossings, w->render.max_distance);
    printf("gpu device: %s (%s), scene access: %s\n", fs_gpu_device(gpu)->name,
           fs_gpu_device_type_name(fs_gpu_device(gpu)->type), fs_gpu_scene_access_name(fs_gpu_scene_access_used(scene)));
    fs_gpu_stats st;
    for (int i = 0; i < warmup; i++)
        if (fs_gpu_render(scene, NULL, frame, &st, &err) != FS_OK) { print_error("GPU render failed", &err); goto done; }
    double sum_ms = 0, min_ms = 1e300, wall = 0;
    uint64_t steps = 0, rays = 0;
    for (int i = 0; i < frames; i++) {
        double t0 = now_s();
        if (fs_gpu_render(scene, NULL, frame, &st, &err) != FS_OK) { print_error("GPU render failed", &err); goto done; }
        wall += now_s() - t0;
        sum_ms += st.gpu_ms;
        if (st.gpu_ms < min_ms) min_ms = st.gpu_ms;
        steps = st.steps;
        rays = st.rays;
    }
    /* Distribution of polytope steps per ray (one more untimed frame with the per-pixel counts). */
    uint32_t *px_steps = malloc((size_t)width * height * sizeof *px_steps);
    uint32_t pct[3] = { 0, 0, 0 };
    if (px_steps) {
        fs_gpu_render_desc rd = { .steps = px_steps };
        if (fs_gpu_render(scene, &rd, frame, &st, &err) != FS_OK) { free(px_steps); print_error("GPU render failed", &err); goto done; }
        size_t n = (size_t)width * height;
        uint32_t hist[4097] = { 0 };
        for (size_t i = 0; i < n; i++) hist[px_steps[i] > 4096 ? 4096 : px_steps[i]]++;
        const double q[3] = { 0.1, 0.5, 0.9 };
        for (int k = 0; k < 3; k++) {
            size_t acc = 0, want = (size_t)(q[k] * (double)n);
            uint32_t v = 0;
            while (v < 4096 && acc + hist[v] <= want) acc += hist[v++];
            pct[k] = v;
        }
        free(px_steps);
    }
    double gpu_ms = sum_ms / frames;
    double gpu_rays = (double)rays / (gpu_ms * 1e-3), gpu_steps = (double)steps / (gpu_ms * 1e-3);
    printf("gpu: %.2f ms/frame (GPU timestamps, mean of %d after %d warm-up; min %.2f ms; %.2f ms wall incl. readback)\n",
           gpu_ms, frames, warmup, min_ms, 1e3 * wall / frames);
    printf("gpu: %.3f Mrays/s, %.3f M polytope steps/s, %.2f steps/ray (%llu steps/frame; per ray p10 %u, "
           "median %u, p90 %u)\n", gpu_rays * 1e-6, gpu_steps * 1e-6, (double)steps / (double)rays,
           (unsigned long long)steps, pct[0], pct[1], pct[2]);

    if (ref_frames == 0) {
        printf("ref: skipped (--ref-frames 0)\n");
    } else if (!w->has_poses) {
        printf("ref: skipped: the level has no poses (the CPU reference works in R^n from poses)\n");
    } else {
        fs_ref_stats rst;
        double ref_s = 0;
        uint64_t ref_steps = 0;
        for (int i = 0; i < ref_frames; i++) {
            if (fs_ref_render_ex(w, NULL, frame, NULL, &rst, NULL, NULL, &err) != FS_OK) { print_error("reference render failed", &err); goto done; }
            ref_s += rst.seconds;
            ref_steps = rst.polytope_steps;
        }
        double ref_ms = 1e3 * ref_s / ref_frames;
        double ref_rays = (double)rays / (ref_ms * 1e-3), ref_stepr = (double)ref_steps / (ref_ms * 1e-3);
        printf("ref: %.1f ms/frame (wall clock, mean of %d, %d threads)\n", ref_ms, ref_frames, rst.threads);
        printf("ref: %.3f Mrays/s, %.3f M polytope steps/s, %.2f steps/ray\n", ref_rays * 1e-6, ref_stepr * 1e-6,
               (double)ref_steps / (double)rays);
        printf("ratio gpu/ref: %.1fx rays/s, %.1fx steps/s\n", gpu_rays / ref_rays, gpu_steps / ref_stepr);
    }
    rc = 0;
done:
    fs_gpu_scene_destroy(scene);
    fs_gpu_destroy(gpu);
    fs_frame_destroy(frame);
    if (w) fs_world_destroy(w);
    return rc;
}
