/* cmd_render.c - `foldspace render LEVEL`: one frame of a level to a PNG, with the GPU tracer (Vulkan
 * compute, intrinsic, default) or the CPU reference (n-D from poses, --backend ref), in one of three
 * modes: Phong with shadow rays (real time), Whitted ray tracing, path tracing (progressive, with a
 * progress bar, OpenEXR linear output and a tone-mapped PNG). Also lists the Vulkan devices. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fs_commands.h"
#include "fs_exr.h"
#include "fs_gpu.h"
#include "fs_image.h"
#include "fs_io.h"
#include "fs_level.h"
#include "fs_ref.h"
#include "fs_smooth.h"
#include "fs_world.h"

typedef enum render_backend { BACKEND_GPU = 0,
                              BACKEND_REF,
                              BACKEND_SMOOTH } render_backend;

static const struct {
    const char *name;
    fs_gpu_mode mode;
} k_modes[] = {
    { "phong", FS_GPU_PHONG },
    { "whitted", FS_GPU_WHITTED },
    { "path", FS_GPU_PATH },
};

typedef struct render_opts {
    const char *level;
    render_backend backend;
    int width, height;
    const char *out, *ids;
    int device; /* -1 auto */
    bool list_devices;
    fs_gpu_mode mode;
    const char *camera;  /* POLYTOPE:X,Y,Z:LX,LY,LZ */
    double fov;          /* <= 0: the level's */
    int max_crossings;   /* < 0: the level's */
    double max_distance; /* <= 0: the level's */
    int depth;           /* 0: the mode's default (whitted 4, path 5) */
    int spp;             /* path: samples per pixel (256) */
    uint32_t seed;
    fs_gpu_light_mode light;
    const char *exr; /* path: linear OpenEXR output */
    bool quiet;
    bool force;          /* replace read-only outputs */
    const char *content; /* content root for asset paths (NULL: the marker rule) */
} render_opts;

static void render_usage(FILE *f)
{
    fprintf(f,
            "usage: foldspace render LEVEL [options]\n"
            "Renders one frame of LEVEL (a foldspace-level/1 JSON file) to a PNG and prints the PNG's path.\n\n"
            "options:\n"
            "  --backend gpu|ref|smooth\n"
            "                        gpu: Vulkan compute tracer, intrinsic (default); ref: CPU reference,\n"
            "                        n-D from the level's poses (needs poses); smooth: LEVEL is a smooth\n"
            "                        scene (foldspace-smooth/1, docs/smooth.md) marched on the manifold\n"
            "                        (Section 3; honours --size, -o, --ids, --fov, --max-distance, -q)\n"
            "  --size WxH            image size in pixels (default 640x360)\n"
            "  -o, --output PATH     output PNG, written atomically (default: LEVELNAME_BACKEND.png)\n"
            "  --ids PATH            also write a false-colour PNG of the pixel ids\n"
            "  --device N|list       Vulkan device index, or list the devices and exit (default: automatic,\n"
            "                        a discrete or integrated GPU if any, else lavapipe on the CPU)\n"
            "  --mode MODE           phong (default: Phong with shadow rays along the light-ray paths, real\n"
            "                        time), whitted (mirror reflection and refraction, ray tree), path\n"
            "                        (Lambertian path tracing, progressive, with a progress bar)\n"
            "  --depth N             whitted: tree depth (default 4); path: bounces (default 5); at most 7\n"
            "  --spp N               path: samples per pixel (default 256)\n"
            "  --seed N              path: random seed (default 0; also the fast light mode's)\n"
            "  --light MODE          fast (default: polytopes with more than 8 light-ray paths get a bounded\n"
            "                        number of shadow rays per point, docs/lighting.md), exact (every path)\n"
            "                        or tree (a cut of the polytope's light tree, unbiased over seeds)\n"
            "  --exr PATH            path: also write the linear HDR image as OpenEXR (-o X.exr does the same\n"
            "                        and writes the tone-mapped PNG next to it as X.png)\n"
            "  --camera P:X,Y,Z:LX,LY,LZ\n"
            "                        camera in polytope P (name or index) at local X,Y,Z looking at LX,LY,LZ\n"
            "                        (up and field of view from the level)\n"
            "  --fov DEG             field of view (vertical for m = 3, horizontal for m = 2)\n"
            "  --max-crossings N     override the level's ray budget: door crossings\n"
            "  --max-distance D      override the level's ray budget: path length\n"
            "  --force               replace read-only output files (never devices, FIFOs or folders)\n"
            "  --content DIR         content root: the level's mesh files and sky maps must lie inside DIR (default: the\n"
            "                        nearest folder above the level holding .foldspace-root, else its folder)\n"
            "  -q, --quiet           no progress or timing on stderr\n"
            "  -h, --help            this help\n\n"
            "exit status: 0 written, 1 failure (level, device, write), 2 bad usage\n");
}

/* WxH, whole string; 0 ok, 1 bad format, 2 beyond the limit (1..16384 per side). */
static int parse_size(const char *s, int *w, int *h)
{
    char *end;
    errno = 0;
    long a = strtol(s, &end, 10);
    if (end == s || (*end != 'x' && *end != 'X') || s[0] == '-' || s[0] == '+' || s[0] == ' ') return 1;
    const char *t = end + 1;
    if (*t == '-' || *t == '+' || *t == ' ') return 1;
    long b = strtol(t, &end, 10);
    if (end == t || *end) return 1;
    if (errno == ERANGE || a < 1 || b < 1 || a > 16384 || b > 16384) return 2;
    *w = (int)a;
    *h = (int)b;
    return 0;
}

static bool parse_int(const char *s, int *out)
{
    char *end;
    errno = 0;
    long v = strtol(s, &end, 10);
    if (errno || end == s || *end || v < -1000000000L || v > 1000000000L) return false;
    *out = (int)v;
    return true;
}

static bool parse_double(const char *s, double *out)
{
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    if (errno || end == s || *end || !isfinite(v)) return false;
    *out = v;
    return true;
}

static bool parse_vec3(const char *s, double v[3])
{
    int n = 0;
    return sscanf(s, "%lf,%lf,%lf%n", &v[0], &v[1], &v[2], &n) == 3 && s[n] == '\0' &&
           isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]);
}

/* Returns 0 to go on, 1 for --help printed, 2 for a usage error (message printed). */
static int parse_render_args(int argc, char **argv, render_opts *o)
{
    *o = (render_opts){ .backend = BACKEND_GPU, .width = 640, .height = 360, .device = -1, .mode = FS_GPU_PHONG, .max_crossings = -1 };
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
#define NEED_VALUE()                                                    \
    do {                                                                \
        if (!v) {                                                       \
            fprintf(stderr, "foldspace render: %s needs a value\n", a); \
            return 2;                                                   \
        }                                                               \
        i++;                                                            \
    } while (0)
        if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
            render_usage(stdout);
            return 1;
        } else if (!strcmp(a, "-q") || !strcmp(a, "--quiet")) o->quiet = true;
        else if (!strcmp(a, "--backend")) {
            NEED_VALUE();
            if (!strcmp(v, "gpu")) o->backend = BACKEND_GPU;
            else if (!strcmp(v, "ref")) o->backend = BACKEND_REF;
            else if (!strcmp(v, "smooth")) o->backend = BACKEND_SMOOTH;
            else {
                fprintf(stderr, "foldspace render: --backend must be gpu, ref or smooth, not \"%s\"\n", v);
                return 2;
            }
        } else if (!strcmp(a, "--size")) {
            NEED_VALUE();
            int ps = parse_size(v, &o->width, &o->height);
            if (ps == 1) {
                fprintf(stderr, "foldspace render: --size wants WxH (e.g. 640x360), not \"%s\"\n", v);
                return 2;
            }
            if (ps == 2) {
                fprintf(stderr, "foldspace render: --size %s: each side must be 1..16384 (the image limit)\n", v);
                return 2;
            }
        } else if (!strcmp(a, "-o") || !strcmp(a, "--output")) {
            NEED_VALUE();
            o->out = v;
        } else if (!strcmp(a, "--ids")) {
            NEED_VALUE();
            o->ids = v;
        } else if (!strcmp(a, "--device")) {
            NEED_VALUE();
            if (!strcmp(v, "list")) o->list_devices = true;
            else if (!parse_int(v, &o->device) || o->device < 0) {
                fprintf(stderr, "foldspace render: --device wants an index or \"list\", not \"%s\"\n", v);
                return 2;
            }
        } else if (!strcmp(a, "--mode")) {
            NEED_VALUE();
            int found = -1;
            for (size_t k = 0; k < sizeof k_modes / sizeof k_modes[0]; k++)
                if (!strcmp(v, k_modes[k].name)) found = (int)k;
            if (found < 0) {
                fprintf(stderr, "foldspace render: --mode must be phong, whitted or path, not \"%s\"\n", v);
                return 2;
            }
            o->mode = k_modes[found].mode;
        } else if (!strcmp(a, "--depth")) {
            NEED_VALUE();
            if (!parse_int(v, &o->depth) || o->depth < 1 || o->depth > 7) {
                fprintf(stderr, "foldspace render: --depth wants 1..7, not \"%s\"\n", v);
                return 2;
            }
        } else if (!strcmp(a, "--spp")) {
            NEED_VALUE();
            if (!parse_int(v, &o->spp) || o->spp < 1 || o->spp > 1000000) {
                fprintf(stderr, "foldspace render: --spp wants 1..1000000, not \"%s\"\n", v);
                return 2;
            }
        } else if (!strcmp(a, "--seed")) {
            NEED_VALUE();
            int sd;
            if (!parse_int(v, &sd) || sd < 0) {
                fprintf(stderr, "foldspace render: --seed wants an integer >= 0, not \"%s\"\n", v);
                return 2;
            }
            o->seed = (uint32_t)sd;
        } else if (!strcmp(a, "--light")) {
            NEED_VALUE();
            if (!strcmp(v, "fast")) o->light = FS_GPU_LIGHT_MODE_FAST;
            else if (!strcmp(v, "exact")) o->light = FS_GPU_LIGHT_MODE_EXACT;
            else if (!strcmp(v, "tree")) o->light = FS_GPU_LIGHT_MODE_TREE;
            else {
                fprintf(stderr, "foldspace render: --light must be fast, exact or tree, not \"%s\"\n", v);
                return 2;
            }
        } else if (!strcmp(a, "--exr")) {
            NEED_VALUE();
            o->exr = v;
        } else if (!strcmp(a, "--force")) o->force = true;
        else if (!strcmp(a, "--content")) {
            NEED_VALUE();
            o->content = v;
        } else if (!strcmp(a, "--camera")) {
            NEED_VALUE();
            o->camera = v;
        } else if (!strcmp(a, "--fov")) {
            NEED_VALUE();
            if (!parse_double(v, &o->fov) || o->fov <= 0 || o->fov >= 180) {
                fprintf(stderr, "foldspace render: --fov wants degrees in (0, 180), not \"%s\"\n", v);
                return 2;
            }
        } else if (!strcmp(a, "--max-crossings")) {
            NEED_VALUE();
            if (!parse_int(v, &o->max_crossings) || o->max_crossings < 0) {
                fprintf(stderr, "foldspace render: --max-crossings wants an integer >= 0, not \"%s\"\n", v);
                return 2;
            }
            if (o->max_crossings > FS_LEVEL_MAX_CROSSINGS) {
                fprintf(stderr, "foldspace render: --max-crossings %d is over the limit FS_LEVEL_MAX_CROSSINGS (%d), the level format's\n", o->max_crossings, FS_LEVEL_MAX_CROSSINGS);
                return 2;
            }
        } else if (!strcmp(a, "--max-distance")) {
            NEED_VALUE();
            if (!parse_double(v, &o->max_distance) || o->max_distance <= 0) {
                fprintf(stderr, "foldspace render: --max-distance wants a number > 0, not \"%s\"\n", v);
                return 2;
            }
            if (o->max_distance > 1e9) {
                fprintf(stderr, "foldspace render: --max-distance %g is over the limit 1e9, the level format's\n", o->max_distance);
                return 2;
            }
        } else if (a[0] == '-' && a[1]) {
            fprintf(stderr, "foldspace render: unknown option %s (see --help)\n", a);
            return 2;
        } else if (!o->level) o->level = a;
        else {
            fprintf(stderr, "foldspace render: more than one level given (\"%s\", \"%s\")\n", o->level, a);
            return 2;
        }
#undef NEED_VALUE
    }
    if (!o->level && !o->list_devices) {
        fprintf(stderr, "foldspace render: no level given\n\n");
        render_usage(stderr);
        return 2;
    }
    if ((o->exr || (o->out && strlen(o->out) > 4 && !strcmp(o->out + strlen(o->out) - 4, ".exr"))) && o->mode != FS_GPU_PATH) {
        fprintf(stderr, "foldspace render: OpenEXR output is for --mode path\n");
        return 2;
    }
    return 0;
}

static int list_devices(void)
{
    fs_gpu_device_info devs[16];
    int n = 0;
    fs_error err = { 0 };
    if (fs_gpu_list_devices(devs, 16, &n, &err) != FS_OK || n == 0) {
        fprintf(stderr, "foldspace: %s\n", n == 0 && err.status == FS_OK ? "no Vulkan device found; install a GPU driver "
                                                                           "or lavapipe (Debian: mesa-vulkan-drivers)"
                                                                         : err.msg);
        return 1;
    }
    int best = fs_gpu_pick_device(devs, n < 16 ? n : 16);
    for (int i = 0; i < n && i < 16; i++) {
        uint32_t v = devs[i].api_version;
        printf("%d: %s (%s, Vulkan %u.%u.%u)%s%s\n", i, devs[i].name, fs_gpu_device_type_name(devs[i].type),
               (v >> 22) & 0x7Fu, (v >> 12) & 0x3FFu, v & 0xFFFu,
               devs[i].usable ? "" : " [unusable: needs Vulkan 1.2 and a compute queue]", i == best ? "  <- automatic choice" : "");
    }
    return 0;
}

/* Applies --camera/--fov/budget overrides to a copy of the level's camera and settings. */
static bool apply_overrides(const fs_world *w, const render_opts *o, fs_camera *cam, fs_render_settings *rs)
{
    *cam = w->camera;
    *rs = w->render;
    if (o->fov > 0) cam->fov_deg = o->fov;
    if (o->max_crossings >= 0) rs->max_crossings = o->max_crossings;
    if (o->max_distance > 0) rs->max_distance = o->max_distance;
    if (!o->camera) return true;
    char buf[512];
    snprintf(buf, sizeof buf, "%s", o->camera);
    char *c1 = strchr(buf, ':'), *c2 = c1 ? strchr(c1 + 1, ':') : NULL;
    if (!c1 || !c2) {
        fprintf(stderr, "foldspace render: --camera wants POLYTOPE:X,Y,Z:LX,LY,LZ\n");
        return false;
    }
    *c1 = *c2 = '\0';
    int poly = fs_world_find_polytope(w, buf);
    if (poly < 0 && !(parse_int(buf, &poly) && poly >= 0 && poly < w->npolytopes)) {
        fprintf(stderr, "foldspace render: --camera: no polytope \"%s\" in the level\n", buf);
        return false;
    }
    double pos[3], look[3];
    if (!parse_vec3(c1 + 1, pos) || !parse_vec3(c2 + 1, look)) {
        fprintf(stderr, "foldspace render: --camera wants POLYTOPE:X,Y,Z:LX,LY,LZ with numbers\n");
        return false;
    }
    double v[3] = { look[0] - pos[0], look[1] - pos[1], look[2] - pos[2] }, len = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (!(len > 1e-9)) {
        fprintf(stderr, "foldspace render: --camera: the look-at point is the position\n");
        return false;
    }
    /* the same rule as the level's camera: inside its polytope */
    if (!(fs_polytope_sdist(&w->polytopes[poly], pos) < 0)) {
        fprintf(stderr, "foldspace render: --camera: position (%g, %g, %g) is not inside polytope \"%s\"\n", pos[0], pos[1],
                pos[2], w->polytopes[poly].name);
        return false;
    }
    cam->polytope = poly;
    for (int i = 0; i < 3; i++) {
        cam->pos[i] = pos[i];
        cam->view[i] = v[i] / len;
    }
    fs_camera_orthonormalize(cam, w->m);
    return true;
}

static void print_error(const char *what, const fs_error *err)
{
    char msg[1400];
    fs_error_format(err, msg, sizeof msg);
    fprintf(stderr, "foldspace render: %s: %s\n", what, msg);
}

static double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* Tone map for the PNG of an HDR (path-traced) frame: extended Reinhard on luminance with the white
 * point at max(1, the 99th percentile luminance), so an image already within [0, 1] is unchanged. */
static void tone_map(fs_frame *f)
{
    size_t n = (size_t)f->width * (size_t)f->height;
    float *lum = malloc(n * sizeof *lum);
    if (!lum) return;
    for (size_t i = 0; i < n; i++) lum[i] = 0.2126f * f->rgb[3 * i] + 0.7152f * f->rgb[3 * i + 1] + 0.0722f * f->rgb[3 * i + 2];
    /* 99th percentile by a histogram over [0, 64) */
    int hist[4096] = { 0 };
    for (size_t i = 0; i < n; i++) {
        int b = (int)(lum[i] / 64.0f * 4096);
        hist[b < 0 ? 0 : b > 4095 ? 4095
                                  : b]++;
    }
    size_t acc = 0;
    int b = 0;
    while (b < 4095 && (acc += (size_t)hist[b]) < (size_t)(0.99 * (double)n)) b++;
    double white = (b + 1) * 64.0 / 4096.0;
    if (white < 1) white = 1;
    for (size_t i = 0; i < n; i++) {
        double L = lum[i];
        if (L <= 0) continue;
        double Lo = L * (1 + L / (white * white)) / (1 + L);
        for (int k = 0; k < 3; k++) f->rgb[3 * i + k] = (float)(f->rgb[3 * i + k] * Lo / L);
    }
    free(lum);
}

static void default_output(const render_opts *o, char *out, size_t n)
{
    const char *base = strrchr(o->level, '/');
    base = base ? base + 1 : o->level;
    size_t len = strlen(base);
    if (len > 5 && !strcmp(base + len - 5, ".json")) len -= 5;
    snprintf(out, n, "%.*s_%s.png", (int)len, base, o->backend == BACKEND_GPU ? "gpu" : o->backend == BACKEND_REF ? "ref"
                                                                                                                  : "smooth");
}

/* --backend smooth: the scene file is a smooth manifold (engine/smooth), not a level. */
static int render_smooth(const render_opts *o, const char *out)
{
    fs_error err = { 0 };
    fs_smooth_scene *sc = NULL;
    if (fs_smooth_load(o->level, &sc, &err) != FS_OK) {
        print_error("cannot load the smooth scene", &err);
        return 1;
    }
    if (o->mode != FS_GPU_PHONG || o->camera || o->max_crossings >= 0) {
        fprintf(stderr, "foldspace render: --backend smooth renders phong from the scene's camera, without door crossings\n");
        fs_smooth_destroy(sc);
        return 2;
    }
    if (o->fov > 0) sc->camera.fov_deg = o->fov;
    if (o->max_distance > 0) sc->max_distance = o->max_distance;
    fs_frame *frame = fs_frame_create(o->width, o->height);
    int rc = 1;
    fs_smooth_stats st;
    if (!frame) fprintf(stderr, "foldspace render: out of memory for a %dx%d frame\n", o->width, o->height);
    else if (fs_smooth_render(sc, NULL, frame, 2, &st, o->quiet ? NULL : fs_progress_stderr, (void *)"smooth", &err) != FS_OK)
        print_error("smooth render failed", &err);
    else {
        if (!o->quiet)
            fprintf(stderr, "smooth (%s, n = %d, m = %d, %d primitives): %dx%d in %.2f s on %d threads, %.1f marching steps "
                            "per ray, %llu primitive tests, %llu shadow rays\n",
                    fs_smooth_kind_name(sc->M.kind), sc->M.n, sc->M.m,
                    sc->nprims, o->width, o->height, st.seconds, st.threads, (double)st.steps / (double)(st.rays ? st.rays : 1),
                    (unsigned long long)st.prim_tests, (unsigned long long)st.shadow_rays);
        if (fs_frame_write_png(frame, out, &err) != FS_OK) print_error("cannot write the image", &err);
        else if (o->ids && fs_frame_write_id_png(frame, o->ids, &err) != FS_OK) print_error("cannot write the id image", &err);
        else {
            printf("%s\n", out);
            if (o->ids) printf("%s\n", o->ids);
            rc = 0;
        }
    }
    fs_frame_destroy(frame);
    fs_smooth_destroy(sc);
    return rc;
}

int fs_cmd_render(int argc, char **argv)
{
    render_opts o;
    int pr = parse_render_args(argc, argv, &o);
    if (pr == 1) return 0;
    if (pr) return 2;
    if (o.list_devices) return list_devices();

    fs_error err = { 0 };
    fs_world *w = NULL;
    fs_frame *frame = NULL;
    fs_gpu *gpu = NULL;
    fs_gpu_scene *scene = NULL;
    int rc = 1;
    char outbuf[1024];
    const char *out = o.out;
    if (!out) {
        default_output(&o, outbuf, sizeof outbuf);
        out = outbuf;
    }
    char pngbuf[1024];
    const char *exr = o.exr;
    size_t olen = strlen(out);
    if (olen > 4 && !strcmp(out + olen - 4, ".exr")) { /* -o X.exr: the EXR, and X.png beside it */
        exr = out;
        snprintf(pngbuf, sizeof pngbuf, "%.*s.png", (int)(olen - 4), out);
        out = pngbuf;
    }
    if (o.backend == BACKEND_SMOOTH) return render_smooth(&o, out);

    /* every output checked before the render starts, not after a long path trace */
    const char *outs[3] = { out, o.ids, exr };
    for (int k = 0; k < 3; k++)
        if (outs[k] && fs_io_check_output(outs[k], o.force, &err) != FS_OK) {
            print_error("refusing the output", &err);
            rc = 1;
            goto done;
        }
    if (fs_level_load_in(o.level, o.content, &w, &err) != FS_OK) {
        print_error("cannot load the level", &err);
        goto done;
    }
    fs_camera cam;
    fs_render_settings rs;
    if (!apply_overrides(w, &o, &cam, &rs)) {
        rc = 2;
        goto done;
    }
    w->render = rs; /* the reference reads the budget from the world */
    frame = fs_frame_create(o.width, o.height);
    if (!frame) {
        fprintf(stderr, "foldspace render: out of memory for a %dx%d frame\n", o.width, o.height);
        goto done;
    }

    double t0 = now_s();
    if (o.backend == BACKEND_GPU) {
        fs_gpu_desc desc = FS_GPU_DESC_DEFAULT;
        desc.device = o.device;
        if (fs_gpu_create(&desc, &gpu, &err) != FS_OK) {
            print_error("no usable Vulkan device", &err);
            goto done;
        }
        if (!o.quiet) fprintf(stderr, "device: %s (%s)\n", fs_gpu_device(gpu)->name, fs_gpu_device_type_name(fs_gpu_device(gpu)->type));
        if (fs_gpu_scene_create(gpu, w, &scene, &err) != FS_OK) {
            print_error("cannot upload the level", &err);
            goto done;
        }
        fs_gpu_render_desc rd = { .camera = &cam, .render = &rs, .mode = o.mode, .depth = o.depth, .spp = o.spp, .seed = o.seed, .light = o.light };
        if (o.mode == FS_GPU_PATH && !o.quiet) {
            rd.progress = fs_progress_stderr;
            rd.progress_user = (void *)"path";
        }
        fs_gpu_stats stats;
        if (fs_gpu_render(scene, &rd, frame, &stats, &err) != FS_OK) {
            print_error("GPU render failed", &err);
            goto done;
        }
        if (!o.quiet)
            fprintf(stderr, "gpu (%s): %dx%d in %.1f ms on the GPU (%d dispatch%s; the first includes shader compilation on "
                            "lavapipe), %.2f polytope steps per primary ray, %.2f s wall\n",
                    k_modes[o.mode].name, o.width, o.height,
                    stats.gpu_ms, stats.dispatches, stats.dispatches == 1 ? "" : "es",
                    (double)stats.steps / (double)stats.rays, now_s() - t0);
        if (exr) {
            if (fs_exr_write_rgb(exr, frame->width, frame->height, frame->rgb, &err) != FS_OK) {
                print_error("cannot write the EXR", &err);
                goto done;
            }
            printf("%s\n", exr);
        }
        if (o.mode == FS_GPU_PATH) tone_map(frame);
    } else {
        if (!w->has_poses) {
            fprintf(stderr, "foldspace render: --backend ref needs a level with poses (\"pose\" on every polytope); "
                            "%s has none: use --backend gpu\n",
                    o.level);
            goto done;
        }
        if (o.mode != FS_GPU_PHONG) {
            fprintf(stderr, "foldspace render: the reference renders phong only\n");
            goto done;
        }
        if (fs_ref_render_lit(w, &cam, frame, o.quiet ? NULL : fs_progress_stderr, (void *)"ref", &err) != FS_OK) {
            print_error("reference render failed", &err);
            goto done;
        }
        if (!o.quiet) fprintf(stderr, "ref: %dx%d in %.2f s\n", o.width, o.height, now_s() - t0);
    }

    if (fs_frame_write_png(frame, out, &err) != FS_OK) {
        print_error("cannot write the image", &err);
        goto done;
    }
    if (o.ids && fs_frame_write_id_png(frame, o.ids, &err) != FS_OK) {
        print_error("cannot write the id image", &err);
        goto done;
    }
    printf("%s\n", out);
    if (o.ids) printf("%s\n", o.ids);
    rc = 0;
done:
    fs_gpu_scene_destroy(scene);
    fs_gpu_destroy(gpu);
    fs_frame_destroy(frame);
    if (w) fs_world_destroy(w);
    return rc;
}
