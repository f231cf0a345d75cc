/* cmd_bench.c - `foldspace bench LEVEL`: times the GPU tracer (timestamp queries around the trace
 * dispatch, after warm-up) and the CPU reference (wall clock; levels with poses only) on the same
 * view, and prints rays/s, polytope steps/s and their ratio. With --modes or --table: per-frame GPU
 * times of the three render modes in the shape of the paper's Table 1 (rows: Phong lighting, ray
 * tracing, path tracing at 1 spp and at the full spp; columns: levels). */
#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fs_commands.h"
#include "fs_gpu.h"
#include "fs_image.h"
#include "fs_level.h"
#include "fs_light.h"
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
            "  --light MODE      fast (default), exact (every light-ray path's shadow ray), tree (the light\n"
            "                    tree's cut, docs/lighting.md \"The light tree\"), or compare: time all three\n"
            "                    and print the speed-ups and the fast and tree modes' errors against exact\n"
            "                    (mean and max per pixel over the 8-bit sRGB channels, in 1/255), then the\n"
            "                    tree mode averaged over 2, 4, ... --light-accum seeds (default 16)\n"
            "  --light-scale LIST  time exact, fast and tree round-robin on GPU scenes whose paths are built at\n"
            "                    each of these crossing budgets (e.g. 2,4,5: 37, 385, 937 paths on bench_lattice),\n"
            "                    cutoff 1/256; prints ms per frame per budget and mode (the tree's stays flat)\n"
            "  --light-crossings N  build the light-ray paths with their own budget of N door crossings and\n"
            "                    the attenuation cutoff 1/256 (docs/lighting.md \"The bound\"; e.g. 4: the 385\n"
            "                    paths of bench_lattice's room) instead of the GPU scene's default\n"
            "  --modes LIST      Table-1 mode: time these render modes (comma list of phong, whitted, path,\n"
            "                    hit: the primary hit only, no shading) and print one table, rows = modes,\n"
            "                    columns = levels (GPU ms per frame)\n"
            "  --table           the same for every demo level (content/levels; LEVEL not needed), all modes\n"
            "                    but hit unless --modes is given; the paper's five scenes first, in its order (red &\n"
            "                    blue, three-room house, tunnel, four seasons, pillared rooms: a pillared level\n"
            "                    whose file mentions the dragon when there is one), then the paper's own Table 1 beside them\n"
            "  --paper           with --table: only the paper's scenes that content/levels has\n"
            "  --depth N         whitted tree depth (default 4) / path bounces (default 5)\n"
            "  --spp N           path: the full sample count of the last row (default 256); its time is the\n"
            "                    1-spp time x N (extrapolated) unless --measure-full\n"
            "  --measure-full    path: render the full spp once and report the measured time\n"
            "  --content DIR     content root: the levels' asset files must lie inside DIR (default: the\n"
            "                    nearest folder above a level holding .foldspace-root, else its folder)\n"
            "  -h, --help        this help\n");
}

static void print_error(const char *what, const fs_error *err);

/* ---- Table 1 (paper): per-frame times of the modes on several levels ---- */
typedef struct table_opts {
    int width, height, frames, warmup, device, depth, spp;
    bool modes[4], measure_full; /* phong, whitted, path, hit */
    fs_gpu_scene_access access;
    const char *content; /* --content DIR (NULL: the marker rule) */
} table_opts;

static int cmp_str(const void *a, const void *b) { return strcmp(*(char *const *)a, *(char *const *)b); }

/* Level files (foldspace-level/1 .json) of dir, sorted. */
static int list_levels(const char *dir, char ***out)
{
    DIR *d = opendir(dir);
    *out = NULL;
    if (!d) return 0;
    int n = 0, cap = 0;
    char **list = NULL;
    struct dirent *e;
    while ((e = readdir(d))) {
        size_t len = strlen(e->d_name);
        if (len < 6 || strcmp(e->d_name + len - 5, ".json") || (len > 10 && !strcmp(e->d_name + len - 10, ".game.json"))) continue;
        char path[2048];
        snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
        FILE *f = fopen(path, "rb");
        if (!f) continue;
        char buf[1024];
        size_t k = fread(buf, 1, sizeof buf - 1, f);
        fclose(f);
        buf[k] = '\0';
        if (!strstr(buf, "\"foldspace-level/1\"")) continue;
        if (n == cap) {
            cap = cap ? 2 * cap : 16;
            char **nl = realloc(list, (size_t)cap * sizeof *nl);
            if (!nl) break;
            list = nl;
        }
        list[n++] = strdup(path);
    }
    closedir(d);
    if (n) qsort(list, (size_t)n, sizeof *list, cmp_str);
    *out = list;
    return n;
}

/* The paper's five scenes (Table 1 columns, Sec. 6) and its GPU times per frame (ms: Phong, ray
 * tracing, path tracing), by level file stem. The pillared column prefers a level with the dragon. */
static const struct paper_scene {
    const char *stem, *name;
    double ms[3];
} k_paper[] = {
    { "red_blue", "Red-&-blue rooms (Fig. 13)", { 6.9, 24.7, 18416.3 } },
    { "house3_4d", "Three-room house (Fig. 14)", { 4.3, 15.9, 108719.4 } },
    { "tunnel", "Tunnel (Fig. 16)", { 3.9, 18.1, 5514.5 } },
    { "seasons", "Four seasons (Fig. 17)", { 10.8, 24.8, 7493.2 } },
    { "pillared", "Pillared rooms (Fig. 18)", { 8.1, 27.6, 301770.5 } },
};
enum { PAPER_SCENES = 5 };

static void level_stem(const char *path, char *out, size_t cap)
{
    const char *b = strrchr(path, '/');
    b = b ? b + 1 : path;
    size_t n = strlen(b);
    if (n > 5 && !strcmp(b + n - 5, ".json")) n -= 5;
    snprintf(out, cap, "%.*s", (int)n, b);
}

/* A pillared level with the dragon (Fig. 18 has the bunny and the dragon): its name starts with
 * "pillared" and its file mentions "dragon" (the first 1 MiB). */
static bool is_dragon_pillared(const char *path)
{
    char stem[256];
    level_stem(path, stem, sizeof stem);
    if (strncmp(stem, "pillared", 8)) return false;
    FILE *f = fopen(path, "rb");
    if (!f) return false;
    enum { CAP = 1 << 20 };
    char *buf = malloc(CAP + 1);
    bool found = false;
    if (buf) {
        size_t k = fread(buf, 1, CAP, f);
        buf[k] = '\0';
        found = strstr(buf, "dragon") != NULL;
        free(buf);
    }
    fclose(f);
    return found;
}

/* Paper column of a level (0..4), or -1. has_dragon_pillared: some pillared level has the dragon,
 * then plain pillared (the bunny and the teapot) is not the paper's column. */
static int paper_rank(const char *path, bool has_dragon_pillared)
{
    char stem[256];
    level_stem(path, stem, sizeof stem);
    for (int k = 0; k < PAPER_SCENES - 1; k++)
        if (!strcmp(stem, k_paper[k].stem)) return k;
    if (!strncmp(stem, "pillared", 8)) {
        if (has_dragon_pillared ? is_dragon_pillared(path) : !strcmp(stem, "pillared")) return PAPER_SCENES - 1;
    }
    return -1;
}

/* Reorders levels: the paper's scenes first in its order, the rest as they were (sorted); with
 * paper_only the rest is dropped (freed). Returns the new count. */
static int order_paper_first(char **levels, int n, bool paper_only)
{
    bool dragon = false;
    for (int i = 0; i < n; i++) dragon = dragon || is_dragon_pillared(levels[i]);
    char **tmp = malloc((size_t)(n ? n : 1) * sizeof *tmp);
    if (!tmp) return n;
    int m = 0;
    for (int k = 0; k < PAPER_SCENES; k++)
        for (int i = 0; i < n; i++)
            if (levels[i] && paper_rank(levels[i], dragon) == k) {
                tmp[m++] = levels[i];
                levels[i] = NULL;
            }
    for (int i = 0; i < n; i++) {
        if (!levels[i]) continue;
        if (paper_only) free(levels[i]);
        else tmp[m++] = levels[i];
    }
    memcpy(levels, tmp, (size_t)m * sizeof *tmp);
    free(tmp);
    return m;
}

/* Mean GPU ms per frame of one mode (after warm-up); spp applies to path. */
static bool time_mode(fs_gpu_scene *scene, fs_frame *frame, fs_gpu_mode mode, int depth, int spp, int frames, int warmup,
                      double *ms, fs_error *err)
{
    fs_gpu_render_desc rd = { .mode = mode, .depth = depth, .spp = spp, .spp_per_dispatch = spp };
    fs_gpu_stats st;
    for (int i = 0; i < warmup; i++)
        if (fs_gpu_render(scene, &rd, frame, &st, err) != FS_OK) return false;
    double sum = 0;
    for (int i = 0; i < frames; i++) {
        if (fs_gpu_render(scene, &rd, frame, &st, err) != FS_OK) return false;
        sum += st.gpu_ms;
    }
    *ms = sum / frames;
    return true;
}

static int bench_table(char **levels, int nlevels, const table_opts *o)
{
    enum { ROWS = 5 };
    double(*t)[ROWS] = calloc((size_t)nlevels, sizeof *t);
    if (!t) return 1;
    fs_error err = { 0 };
    fs_gpu *gpu = NULL;
    fs_frame *frame = fs_frame_create(o->width, o->height);
    int rc = 1;
    fs_gpu_desc desc = FS_GPU_DESC_DEFAULT;
    desc.device = o->device;
    desc.scene_access = o->access;
    if (!frame || fs_gpu_create(&desc, &gpu, &err) != FS_OK) {
        print_error("no usable Vulkan device", &err);
        goto done;
    }
    int depth_w = o->depth > 0 ? o->depth : 4, depth_p = o->depth > 0 ? o->depth : 5;
    printf("Table 1 (paper, Sec. 6): GPU ms per frame at %dx%d on %s (%s); GPU timestamps, mean of %d frames after %d "
           "warm-up\n",
           o->width, o->height, fs_gpu_device(gpu)->name, fs_gpu_device_type_name(fs_gpu_device(gpu)->type),
           o->frames, o->warmup);
    for (int li = 0; li < nlevels; li++) {
        for (int r = 0; r < ROWS; r++) t[li][r] = -1;
        fs_world *w = NULL;
        fs_gpu_scene *scene = NULL;
        if (fs_level_load_in(levels[li], o->content, &w, &err) != FS_OK || fs_gpu_scene_create(gpu, w, &scene, &err) != FS_OK) {
            print_error(levels[li], &err);
            if (w) fs_world_destroy(w);
            continue;
        }
        bool ok = true;
        if (o->modes[0]) ok = ok && time_mode(scene, frame, FS_GPU_PHONG, 0, 1, o->frames, o->warmup, &t[li][0], &err);
        if (o->modes[1]) ok = ok && time_mode(scene, frame, FS_GPU_WHITTED, depth_w, 1, o->frames, o->warmup, &t[li][1], &err);
        if (o->modes[2]) {
            ok = ok && time_mode(scene, frame, FS_GPU_PATH, depth_p, 1, o->frames, o->warmup, &t[li][2], &err);
            if (ok && o->measure_full) ok = time_mode(scene, frame, FS_GPU_PATH, depth_p, o->spp, 1, 0, &t[li][3], &err);
            else if (ok) t[li][3] = t[li][2] * o->spp;
        }
        if (o->modes[3]) ok = ok && time_mode(scene, frame, FS_GPU_HIT, 0, 1, o->frames, o->warmup, &t[li][4], &err);
        if (!ok) print_error(levels[li], &err);
        fprintf(stderr, "bench: %s done\n", levels[li]);
        fs_gpu_scene_destroy(scene);
        fs_world_destroy(w);
    }
    char head[64];
    printf("%-34s", "");
    for (int li = 0; li < nlevels; li++) {
        const char *b = strrchr(levels[li], '/');
        b = b ? b + 1 : levels[li];
        snprintf(head, sizeof head, "%.*s", (int)(strlen(b) > 5 ? strlen(b) - 5 : strlen(b)), b);
        printf(" %13s", head);
    }
    printf("\n");
    char rowname[ROWS][64];
    snprintf(rowname[0], 64, "Phong lighting (shadow rays)");
    snprintf(rowname[1], 64, "ray tracing (Whitted, depth %d)", depth_w);
    snprintf(rowname[2], 64, "path tracing, 1 spp (depth %d)", depth_p);
    snprintf(rowname[3], 64, "path tracing, %d spp (%s)", o->spp, o->measure_full ? "measured" : "x spp");
    snprintf(rowname[4], 64, "primary hits only (no shading)");
    for (int r = 0; r < ROWS; r++) {
        if (!o->modes[r < 2 ? r : r < 4 ? 2
                                        : 3]) continue;
        printf("%-34s", rowname[r]);
        for (int li = 0; li < nlevels; li++) {
            if (t[li][r] < 0) printf(" %13s", "-");
            else if (t[li][r] >= 10000) printf(" %11.1f s", t[li][r] * 1e-3);
            else printf(" %10.1f ms", t[li][r]);
        }
        printf("\n");
    }
    /* The paper's Table 1 (GPU, 2022) beside ours, for the paper's scenes that are here. */
    bool dragon = false, any = false;
    for (int li = 0; li < nlevels; li++) dragon = dragon || is_dragon_pillared(levels[li]);
    for (int li = 0; li < nlevels; li++) any = any || paper_rank(levels[li], dragon) >= 0;
    if (any) {
        printf("paper Table 1 (GPU, ms per frame; its resolution and spp are not stated) for the same columns:\n");
        static const char *prow[3] = { "  Phong lighting", "  ray tracing", "  path tracing" };
        for (int r = 0; r < 3; r++) {
            printf("%-34s", prow[r]);
            for (int li = 0; li < nlevels; li++) {
                int k = paper_rank(levels[li], dragon);
                if (k < 0) printf(" %13s", "");
                else if (k_paper[k].ms[r] >= 10000) printf(" %11.1f s", k_paper[k].ms[r] * 1e-3);
                else printf(" %10.1f ms", k_paper[k].ms[r]);
            }
            printf("\n");
        }
        for (int k = 0; k < PAPER_SCENES; k++) {
            bool found = false;
            for (int li = 0; li < nlevels; li++) found = found || paper_rank(levels[li], dragon) == k;
            if (!found) printf("(paper scene not in the levels: %s)\n", k_paper[k].name);
        }
    }
    rc = 0;
done:
    fs_gpu_destroy(gpu);
    fs_frame_destroy(frame);
    free(t);
    return rc;
}

/* Per pixel the largest 8-bit sRGB channel difference of a against b: mean, max, share over 1/255. */
static void bench__err(const fs_frame *a, const fs_frame *b, double *mean, int *mx, double *over)
{
    size_t n = (size_t)a->width * a->height, no = 0;
    double sum = 0;
    *mx = 0;
    for (size_t i = 0; i < n; i++) {
        int d = 0;
        for (int c = 0; c < 3; c++) {
            int e = abs((int)fs_linear_to_srgb8(a->rgb[3 * i + c]) - (int)fs_linear_to_srgb8(b->rgb[3 * i + c]));
            if (e > d) d = e;
        }
        sum += d;
        if (d > *mx) *mx = d;
        if (d > 1) no++;
    }
    *mean = sum / (double)n;
    *over = 100.0 * (double)no / (double)n;
}

/* --light compare: the exact, the fast and the tree light modes timed alternately on the same view
 * (so that load on the machine hits them alike), then each one's error against the exact picture
 * over the 8-bit sRGB channels (per pixel the largest channel difference); then the tree mode
 * averaged over `accum` seeds (a still camera accumulating frames: unbiased, it converges to the
 * exact sum). */
static bool bench_light_compare(fs_gpu_scene *scene, fs_frame *frame, int frames, int warmup, int accum, fs_error *err)
{
    fs_frame *ex = fs_frame_create(frame->width, frame->height), *tr = fs_frame_create(frame->width, frame->height);
    float *sum = calloc((size_t)frame->width * frame->height * 3, sizeof *sum);
    bool ok = ex && tr && sum;
    if (!ok) fs_error_set(err, FS_ERR_NOMEM, "out of memory");
    fs_gpu_render_desc rd_fast = { .light = FS_GPU_LIGHT_MODE_FAST }, rd_exact = { .light = FS_GPU_LIGHT_MODE_EXACT };
    fs_gpu_render_desc rd_tree = { .light = FS_GPU_LIGHT_MODE_TREE };
    fs_gpu_stats st;
    double ms[3] = { 0, 0, 0 };
    for (int i = 0; ok && i < warmup + frames; i++) {
        ok = fs_gpu_render(scene, &rd_exact, ex, &st, err) == FS_OK;
        if (ok && i >= warmup) ms[1] += st.gpu_ms;
        ok = ok && fs_gpu_render(scene, &rd_fast, frame, &st, err) == FS_OK;
        if (ok && i >= warmup) ms[0] += st.gpu_ms;
        ok = ok && fs_gpu_render(scene, &rd_tree, tr, &st, err) == FS_OK;
        if (ok && i >= warmup) ms[2] += st.gpu_ms;
    }
    if (ok) {
        double m;
        int mx;
        double over;
        printf("light compare: exact %.2f ms/frame, fast %.2f ms/frame, tree %.2f ms/frame (GPU timestamps, mean of %d after "
               "%d warm-up, alternating); speed-up over exact: fast %.2fx, tree %.2fx\n",
               ms[1] / frames, ms[0] / frames, ms[2] / frames, frames, warmup, ms[1] / ms[0], ms[1] / ms[2]);
        bench__err(frame, ex, &m, &mx, &over);
        printf("light compare: fast vs exact per pixel (largest 8-bit sRGB channel difference): mean %.3f/255, max %d/255, "
               "%.2f%% of pixels over 1/255\n",
               m, mx, over);
        bench__err(tr, ex, &m, &mx, &over);
        printf("light compare: tree vs exact, 1 frame: mean %.3f/255, max %d/255, %.2f%% of pixels over 1/255\n", m, mx, over);
    }
    size_t nv = (size_t)frame->width * frame->height * 3;
    for (int f = 0; ok && f < accum; f++) {
        rd_tree.seed = (uint32_t)f;
        ok = fs_gpu_render(scene, &rd_tree, tr, &st, err) == FS_OK;
        for (size_t i = 0; ok && i < nv; i++) sum[i] += tr->rgb[i];
        int nf = f + 1;
        if (ok && (nf & (nf - 1)) == 0 && nf > 1) {
            for (size_t i = 0; i < nv; i++) frame->rgb[i] = sum[i] / (float)nf;
            double m, over;
            int mx;
            bench__err(frame, ex, &m, &mx, &over);
            printf("light compare: tree vs exact, mean of %d frames (seeds 0..%d, a still camera): mean %.3f/255, max %d/255, "
                   "%.2f%% of pixels over 1/255\n",
                   nf, f, m, mx, over);
        }
    }
    free(sum);
    fs_frame_destroy(tr);
    fs_frame_destroy(ex);
    return ok;
}

/* --light-scale: the same view with the light-ray paths built at several budgets (one GPU scene each,
 * all held at once), the exact, fast and tree light modes timed round-robin over every scene and mode
 * in each round, so that the machine's load hits all of them alike; prints per budget the path count
 * and the mean GPU ms per frame of each mode, with the ratio to the first budget's. */
#define BENCH_MAX_SCALE 8
static bool bench_light_scale(fs_gpu *gpu, const fs_world *w, const int *xs, int nx, fs_frame *frame, int frames, int warmup,
                              fs_error *err)
{
    fs_gpu_scene *sc[BENCH_MAX_SCALE] = { 0 };
    int npaths[BENCH_MAX_SCALE] = { 0 };
    double ms[BENCH_MAX_SCALE][3] = { { 0 } };
    bool ok = true;
    for (int i = 0; ok && i < nx; i++) {
        fs_light_config c = fs_light_config_default();
        c.max_crossings = xs[i];
        c.min_attenuation = 1.0 / 256.0;
        fs_light_paths *lp = NULL;
        ok = fs_light_paths_build(w, &c, &lp, err) == FS_OK;
        for (int p = 0; ok && p < lp->npolytopes; p++)
            if (lp->poly_count[p] > npaths[i]) npaths[i] = lp->poly_count[p];
        fs_light_paths_destroy(lp);
        ok = ok && fs_gpu_scene_create_ex(gpu, w, &c, &sc[i], err) == FS_OK;
    }
    static const fs_gpu_light_mode modes[3] = { FS_GPU_LIGHT_MODE_EXACT, FS_GPU_LIGHT_MODE_FAST, FS_GPU_LIGHT_MODE_TREE };
    for (int r = 0; ok && r < warmup + frames; r++)
        for (int i = 0; ok && i < nx; i++)
            for (int m = 0; ok && m < 3; m++) {
                fs_gpu_render_desc rd = { .light = modes[m] };
                fs_gpu_stats st;
                ok = fs_gpu_render(sc[i], &rd, frame, &st, err) == FS_OK;
                if (ok && r >= warmup) ms[i][m] += st.gpu_ms / frames;
            }
    if (ok) {
        printf("light scale: %dx%d, GPU ms per frame (mean of %d after %d warm-up, round-robin over budgets and modes)\n",
               frame->width, frame->height, frames, warmup);
        printf("  crossings  paths   exact ms (x first)   fast ms (x first)   tree ms (x first)   exact/tree\n");
        for (int i = 0; i < nx; i++)
            printf("  %9d  %5d  %9.1f (%5.2fx)  %9.1f (%5.2fx)  %9.1f (%5.2fx)  %9.2fx\n", xs[i], npaths[i], ms[i][0],
                   ms[i][0] / ms[0][0], ms[i][1], ms[i][1] / ms[0][1], ms[i][2], ms[i][2] / ms[0][2], ms[i][0] / ms[i][2]);
    }
    for (int i = 0; i < nx; i++) fs_gpu_scene_destroy(sc[i]);
    return ok;
}

static bool parse_modes(const char *v, bool modes[4])
{
    modes[0] = modes[1] = modes[2] = modes[3] = false;
    char buf[256];
    snprintf(buf, sizeof buf, "%s", v);
    for (char *tok = strtok(buf, ","); tok; tok = strtok(NULL, ",")) {
        if (!strcmp(tok, "phong")) modes[0] = true;
        else if (!strcmp(tok, "whitted")) modes[1] = true;
        else if (!strcmp(tok, "path")) modes[2] = true;
        else if (!strcmp(tok, "hit")) modes[3] = true;
        else return false;
    }
    return modes[0] || modes[1] || modes[2] || modes[3];
}

static double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* CPU time of the whole process (every thread: lavapipe's workers included), in seconds. On a CPU
 * device under load the wall clock also counts other processes' time slices; this does not. */
static double cpu_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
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
    const char *level = NULL, *content = NULL;
    int width = 640, height = 360, frames = 10, warmup = 2, ref_frames = 1, device = -1;
    fs_gpu_scene_access access = FS_GPU_SCENE_AUTO;
    bool modes[4] = { false, false, false, false }, have_modes = false, table = false, paper = false, measure_full = false, frames_set = false;
    int depth = 0, spp = 256;
    int light = 0;                            /* 0 fast, 1 exact, 2 compare */
    int light_crossings = 0;                  /* 0: the GPU scene's default light config */
    int light_accum = 16;                     /* --light compare: frames the tree mode is averaged over */
    int scale_x[BENCH_MAX_SCALE], nscale = 0; /* --light-scale: light budgets */
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
            bench_usage(stdout);
            return 0;
        } else if (!strcmp(a, "--size")) {
            char x;
            if (!v || sscanf(v, "%d%c%d", &width, &x, &height) != 3 || (x != 'x' && x != 'X') || width <= 0 || height <= 0 ||
                width > 16384 || height > 16384) {
                fprintf(stderr, "foldspace bench: --size wants WxH (e.g. 640x360)\n");
                return 2;
            }
            i++;
        } else if (!strcmp(a, "--frames")) {
            if (!parse_count(v, 1, &frames)) {
                fprintf(stderr, "foldspace bench: --frames wants N >= 1\n");
                return 2;
            }
            i++;
            frames_set = true;
        } else if (!strcmp(a, "--modes")) {
            if (!v || !parse_modes(v, modes)) {
                fprintf(stderr, "foldspace bench: --modes wants a comma list of phong, whitted, path, hit\n");
                return 2;
            }
            have_modes = true;
            i++;
        } else if (!strcmp(a, "--table")) table = true;
        else if (!strcmp(a, "--paper")) paper = true;
        else if (!strcmp(a, "--measure-full")) measure_full = true;
        else if (!strcmp(a, "--depth")) {
            if (!parse_count(v, 1, &depth) || depth > 7) {
                fprintf(stderr, "foldspace bench: --depth wants 1..7\n");
                return 2;
            }
            i++;
        } else if (!strcmp(a, "--spp")) {
            if (!parse_count(v, 1, &spp)) {
                fprintf(stderr, "foldspace bench: --spp wants N >= 1\n");
                return 2;
            }
            i++;
        } else if (!strcmp(a, "--warmup")) {
            if (!parse_count(v, 0, &warmup)) {
                fprintf(stderr, "foldspace bench: --warmup wants N >= 0\n");
                return 2;
            }
            i++;
        } else if (!strcmp(a, "--ref-frames")) {
            if (!parse_count(v, 0, &ref_frames)) {
                fprintf(stderr, "foldspace bench: --ref-frames wants N >= 0\n");
                return 2;
            }
            i++;
        } else if (!strcmp(a, "--device")) {
            if (!parse_count(v, 0, &device)) {
                fprintf(stderr, "foldspace bench: --device wants an index\n");
                return 2;
            }
            i++;
        } else if (!strcmp(a, "--light")) {
            if (v && !strcmp(v, "fast")) light = 0;
            else if (v && !strcmp(v, "exact")) light = 1;
            else if (v && !strcmp(v, "compare")) light = 2;
            else if (v && !strcmp(v, "tree")) light = 3;
            else {
                fprintf(stderr, "foldspace bench: --light must be fast, exact, tree or compare\n");
                return 2;
            }
            i++;
        } else if (!strcmp(a, "--light-scale")) {
            char buf[256];
            snprintf(buf, sizeof buf, "%s", v ? v : "");
            nscale = 0;
            for (char *tok = strtok(buf, ","); tok; tok = strtok(NULL, ",")) {
                int x = 0;
                if (nscale == BENCH_MAX_SCALE || !parse_count(tok, 1, &x) || x > 16) {
                    nscale = 0;
                    break;
                }
                scale_x[nscale++] = x;
            }
            if (nscale == 0) {
                fprintf(stderr, "foldspace bench: --light-scale wants a comma list of 1 to %d crossings (1..16)\n", BENCH_MAX_SCALE);
                return 2;
            }
            i++;
        } else if (!strcmp(a, "--light-accum")) {
            if (!parse_count(v, 0, &light_accum) || light_accum > 4096) {
                fprintf(stderr, "foldspace bench: --light-accum wants 0..4096\n");
                return 2;
            }
            i++;
        } else if (!strcmp(a, "--light-crossings")) {
            if (!parse_count(v, 1, &light_crossings) || light_crossings > 16) {
                fprintf(stderr, "foldspace bench: --light-crossings wants 1..16\n");
                return 2;
            }
            i++;
        } else if (!strcmp(a, "--content")) {
            if (!v) {
                fprintf(stderr, "foldspace bench: --content needs a folder\n");
                return 2;
            }
            content = v;
            i++;
        } else if (!strcmp(a, "--scene-access")) {
            if (!v) {
                fprintf(stderr, "foldspace bench: --scene-access needs a value\n");
                return 2;
            }
            if (!strcmp(v, "auto")) access = FS_GPU_SCENE_AUTO;
            else if (!strcmp(v, "ubo")) access = FS_GPU_SCENE_UBO;
            else if (!strcmp(v, "texel")) access = FS_GPU_SCENE_TEXEL;
            else if (!strcmp(v, "storage")) access = FS_GPU_SCENE_STORAGE;
            else {
                fprintf(stderr, "foldspace bench: --scene-access must be auto, ubo, texel or storage\n");
                return 2;
            }
            i++;
        } else if (a[0] == '-' && a[1]) {
            fprintf(stderr, "foldspace bench: unknown option %s (see --help)\n", a);
            return 2;
        } else if (!level) level = a;
        else {
            fprintf(stderr, "foldspace bench: more than one level given\n");
            return 2;
        }
    }
    if (table || have_modes) {
        table_opts to = { .width = width, .height = height, .frames = frames_set ? frames : 3, .warmup = warmup < 1 ? 1 : warmup, .device = device, .depth = depth, .spp = spp, .measure_full = measure_full, .access = access, .content = content };
        for (int k = 0; k < 4; k++) to.modes[k] = have_modes ? modes[k] : k < 3;
        char **levels = NULL;
        int n = 0;
        if (table) {
            const char *cd = getenv("FS_CONTENT_DIR");
            char dir[1024];
            snprintf(dir, sizeof dir, "%s/levels", cd && *cd ? cd : FS_CONTENT_DIR);
            n = list_levels(dir, &levels);
            if (n == 0) {
                fprintf(stderr, "foldspace bench: no levels in %s\n", dir);
                return 1;
            }
            n = order_paper_first(levels, n, paper);
            if (n == 0) {
                fprintf(stderr, "foldspace bench: none of the paper's scenes in %s\n", dir);
                free(levels);
                return 1;
            }
        } else {
            if (!level) {
                fprintf(stderr, "foldspace bench: no level given\n\n");
                bench_usage(stderr);
                return 2;
            }
            levels = malloc(sizeof *levels);
            if (!levels) return 1;
            levels[0] = strdup(level);
            n = 1;
        }
        int trc = bench_table(levels, n, &to);
        for (int i = 0; i < n; i++) free(levels[i]);
        free(levels);
        return trc;
    }
    if (!level) {
        fprintf(stderr, "foldspace bench: no level given\n\n");
        bench_usage(stderr);
        return 2;
    }

    fs_error err = { 0 };
    fs_world *w = NULL;
    fs_frame *frame = NULL;
    fs_gpu *gpu = NULL;
    fs_gpu_scene *scene = NULL;
    int rc = 1;
    if (fs_level_load_in(level, content, &w, &err) != FS_OK) {
        print_error("cannot load the level", &err);
        goto done;
    }
    frame = fs_frame_create(width, height);
    if (!frame) {
        fprintf(stderr, "foldspace bench: out of memory\n");
        goto done;
    }
    fs_gpu_desc desc = FS_GPU_DESC_DEFAULT;
    desc.device = device;
    desc.scene_access = access;
    if (fs_gpu_create(&desc, &gpu, &err) != FS_OK) {
        print_error("no usable Vulkan device", &err);
        goto done;
    }
    if (nscale > 0) {
        if (!bench_light_scale(gpu, w, scale_x, nscale, frame, frames, warmup, &err)) {
            print_error("light scale", &err);
            goto done;
        }
        rc = 0;
        goto done;
    }
    fs_light_config lcfg = fs_light_config_default();
    lcfg.max_crossings = light_crossings;
    lcfg.min_attenuation = 1.0 / 256.0;
    if (fs_gpu_scene_create_ex(gpu, w, light_crossings > 0 ? &lcfg : NULL, &scene, &err) != FS_OK) {
        print_error("cannot upload the level", &err);
        goto done;
    }

    printf("level: %s (%s), %dx%d, max_crossings %d, max_distance %g\n", level, w->name, width, height,
           w->render.max_crossings, w->render.max_distance);
    printf("gpu device: %s (%s), scene access: %s\n", fs_gpu_device(gpu)->name,
           fs_gpu_device_type_name(fs_gpu_device(gpu)->type), fs_gpu_scene_access_name(fs_gpu_scene_access_used(scene)));
    {
        fs_gpu_bvh_stats bs = fs_gpu_scene_bvh_stats(scene);
        printf("bvh: built in %.2f ms (CPU wall clock, binned SAH), %.1f KiB (nodes + instances + stored triangles), "
               "%u nodes, max depth %d, %u meshes + %u instances, %u of %u triangles stored\n",
               bs.build_ms, bs.bytes / 1024.0, bs.nodes, bs.max_depth, bs.meshes, bs.instances, bs.tris_stored, bs.tris_world);
    }
    fs_gpu_stats st;
    fs_gpu_render_desc lrd = { .light = light == 1 ? FS_GPU_LIGHT_MODE_EXACT : light == 3 ? FS_GPU_LIGHT_MODE_TREE
                                                                                          : FS_GPU_LIGHT_MODE_FAST };
    if (light == 2 && light_crossings > 0) { /* the path count the comparison is at */
        fs_light_paths *lp = NULL;
        fs_error e2 = { 0 };
        if (fs_light_paths_build(w, &lcfg, &lp, &e2) == FS_OK) {
            int mx = 0;
            for (int p = 0; p < lp->npolytopes; p++)
                if (lp->poly_count[p] > mx) mx = lp->poly_count[p];
            printf("light paths: %d in all, at most %d in one polytope (%d crossings, cutoff 1/256)\n", lp->npaths, mx, light_crossings);
            fs_light_paths_destroy(lp);
        }
    }
    if (light == 2 && !bench_light_compare(scene, frame, frames, warmup, light_accum, &err)) {
        print_error("GPU render failed", &err);
        goto done;
    }
    printf("light: %s\n", light == 1   ? "exact (every path)"
                          : light == 3 ? "tree (docs/lighting.md \"The light tree\")"
                                       : "fast (docs/lighting.md \"Many paths\")");
    for (int i = 0; i < warmup; i++)
        if (fs_gpu_render(scene, &lrd, frame, &st, &err) != FS_OK) {
            print_error("GPU render failed", &err);
            goto done;
        }
    double sum_ms = 0, min_ms = 1e300, wall = 0, cpu0 = cpu_s();
    uint64_t steps = 0, rays = 0;
    for (int i = 0; i < frames; i++) {
        double t0 = now_s();
        if (fs_gpu_render(scene, &lrd, frame, &st, &err) != FS_OK) {
            print_error("GPU render failed", &err);
            goto done;
        }
        wall += now_s() - t0;
        sum_ms += st.gpu_ms;
        if (st.gpu_ms < min_ms) min_ms = st.gpu_ms;
        steps = st.steps;
        rays = st.rays;
    }
    double cpu_ms = 1e3 * (cpu_s() - cpu0) / frames;
    /* Distribution of polytope steps per ray (one more untimed frame with the per-pixel counts). */
    uint32_t *px_steps = malloc((size_t)width * height * sizeof *px_steps);
    uint32_t pct[3] = { 0, 0, 0 };
    /* llvmpipe's 8 lanes of 32 bits (256-bit vectors) are a row of the trace pass's 8x4 workgroup
     * (shaders/fs_gpu_types.h FS_GPU_LOCAL_X) */
    enum { LANES = 8 };
    double lane_use = 0; /* steps / (LANES x the slowest ray's) over rows of LANES pixels */
    if (px_steps) {
        fs_gpu_render_desc rd = { .steps = px_steps, .light = lrd.light };
        if (fs_gpu_render(scene, &rd, frame, &st, &err) != FS_OK) {
            free(px_steps);
            print_error("GPU render failed", &err);
            goto done;
        }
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
        /* Lanes idle after their ray ended: llvmpipe runs a row of LANES pixels as one SIMD chunk,
         * whose walk loop lasts as long as its slowest ray. */
        uint64_t busy = 0, held = 0;
        for (int y = 0; y < height; y++)
            for (int x0 = 0; x0 < width; x0 += LANES) {
                uint32_t mx = 0;
                for (int x = x0; x < x0 + LANES && x < width; x++) {
                    uint32_t v = px_steps[(size_t)y * width + x];
                    busy += v;
                    if (v > mx) mx = v;
                }
                held += (uint64_t)mx * LANES;
            }
        lane_use = held ? (double)busy / (double)held : 0;
        free(px_steps);
    }
    double gpu_ms = sum_ms / frames;
    double gpu_rays = (double)rays / (gpu_ms * 1e-3), gpu_steps = (double)steps / (gpu_ms * 1e-3);
    printf("gpu: %.2f ms/frame (GPU timestamps, mean of %d after %d warm-up; min %.2f ms; %.2f ms wall incl. readback)\n",
           gpu_ms, frames, warmup, min_ms, 1e3 * wall / frames);
    if (fs_gpu_device(gpu)->type == FS_GPU_DEVICE_CPU)
        printf("cpu: %.2f ms/frame of CPU time, all threads (less sensitive than the wall clock to other processes)\n", cpu_ms);
    printf("gpu: %.3f Mrays/s, %.3f M polytope steps/s, %.2f steps/ray (%llu steps/frame; per ray p10 %u, "
           "median %u, p90 %u)\n",
           gpu_rays * 1e-6, gpu_steps * 1e-6, (double)steps / (double)rays,
           (unsigned long long)steps, pct[0], pct[1], pct[2]);
    printf("gpu: lane use %.1f%% (walk steps / %d x the slowest ray's, over rows of %d pixels: one SIMD chunk on llvmpipe)\n",
           100.0 * lane_use, (int)LANES, (int)LANES);

    if (ref_frames == 0) {
        printf("ref: skipped (--ref-frames 0)\n");
    } else if (!w->has_poses) {
        printf("ref: skipped: the level has no poses (the CPU reference works in R^n from poses)\n");
    } else {
        fs_ref_stats rst;
        double ref_s = 0;
        uint64_t ref_steps = 0;
        for (int i = 0; i < ref_frames; i++) {
            if (fs_ref_render_ex(w, NULL, frame, NULL, &rst, NULL, NULL, &err) != FS_OK) {
                print_error("reference render failed", &err);
                goto done;
            }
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
