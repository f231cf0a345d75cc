/* scale_bench.c - how frame time, load time and GPU memory grow with the size of the world.
 *
 *   build/bench/scale/fs_scale_bench [--sizes 10,100,1000,10000] [--size WxH] [--frames K] [--shape corridor|grid|both]
 *                                    [--steps S]
 *
 * Generates furnished worlds (no files): a corridor of N cubic rooms along x, and a 3-D grid of N
 * rooms with doors to the six neighbours (floors and ceilings too); every room has a ball and a
 * crate, every 40th room a light. Each world gets exact poses (in R^4, flat), so streaming by L2 distance applies. Per world:
 * the load time (world build + finalize + GPU scene upload with the light-ray paths), the GPU scene
 * memory, the resident count of the camera (fs_nav_resident, budget = max_distance), and the median
 * frame time of K frames (fs_gpu_render, Phong with shadows, residency mask on, as `play` renders),
 * wall and device (timestamps). Then the least-squares exponent b of frame time ~ N^b per shape.
 * Then the same world streamed (fs_gpu_resident.h: the device holds the resident set and its shadow
 * support only): the camera walks S steps of 1.5 m along +x, and each step prints the resident
 * count, the slots held, what entered and left, the upload time and bytes, the device memory and the
 * frame time; each streamed frame is compared with the whole world's under the mask (pixels that
 * differ, which must be 0). The load is split into world build + finalize and GPU scene. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fs_gpu.h"
#include "fs_gpu_resident.h"
#include "fs_image.h"
#include "fs_light.h"
#include "fs_nav.h"
#include "fs_plot.h"
#include "fs_world.h"

static double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + (double)t.tv_nsec * 1e-9;
}

#define TRY(x)                                                     \
    do {                                                           \
        if ((x) != FS_OK) {                                        \
            fprintf(stderr, "scale_bench: %s: %s\n", #x, err.msg); \
            goto fail;                                             \
        }                                                          \
    } while (0)

/* dims: rooms along x, y, z (corridor: N x 1 x 1). */
static fs_world *make_world(int nx, int ny, int nz)
{
    fs_world *w = fs_world_create(3);
    fs_error err = { 0 };
    fs_material walls = { .name = "wall", .diffuse = { 0.6f, 0.6f, 0.62f }, .shininess = 16 };
    fs_material floor = { .name = "floor", .diffuse = { 0.55f, 0.5f, 0.45f }, .checker_color = { 0.3f, 0.27f, 0.24f }, .checker_scale = 0.5f, .shininess = 16 };
    fs_material ball = { .name = "ball", .diffuse = { 0.8f, 0.3f, 0.2f }, .specular = { 0.5f, 0.5f, 0.5f }, .shininess = 40 };
    int mw, mf, mb;
    TRY(fs_world_add_material(w, &walls, &mw, &err));
    TRY(fs_world_add_material(w, &floor, &mf, &err));
    TRY(fs_world_add_material(w, &ball, &mb, &err));
    const double L = 3;
    double size[3] = { L, L, L };
    for (int k = 0; k < nz; k++)
        for (int j = 0; j < ny; j++)
            for (int i = 0; i < nx; i++) {
                char nm[48];
                snprintf(nm, sizeof nm, "r%d_%d_%d", i, j, k);
                int p;
                TRY(fs_world_add_box(w, nm, size, mw, &p, &err));
                w->polytopes[p].facets[FS_BOX_NZ].material = mf;
                /* poses in R^4 (the engine's smallest embedding), all in the flat w = 0 */
                double o[4] = { L * i, L * j, L * k, 0 }, t[12] = { 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0 };
                TRY(fs_world_set_pose(w, p, 4, o, t, NULL, &err));
                int q = i + j + k;
                double c[3] = { 1.5, 0.6 + 1.8 * (q % 2), 0.4 }, bmin[3] = { 0.4, 1.2, 0 }, bmax[3] = { 0.8, 1.8, 0.5 };
                TRY(fs_world_add_sphere(w, p, c, 0.35, mb, "ball", &err));
                TRY(fs_world_add_box_object(w, p, bmin, bmax, mw, "crate", &err));
                /* a light in every 40th room: the same density at every size, and 10,000 rooms stay
                 * within FS_MAX_LIGHTS (256) */
                if (p % 40 == 0) {
                    double lp[3] = { 1.5, 1.5, 2.6 };
                    float col[3] = { 1, 0.95, 0.9 };
                    TRY(fs_world_add_light(w, p, lp, col, 0.8f, 0.1f, &err));
                }
            }
#define IDX(i, j, k) ((i) + nx * ((j) + ny * (k)))
    /* doorways 1.4 wide in the middle of each shared wall */
    const double a = 0.8, b = 2.2;
    for (int k = 0; k < nz; k++)
        for (int j = 0; j < ny; j++)
            for (int i = 0; i < nx; i++) {
                if (i + 1 < nx) {
                    const double pa[4][3] = { { L, a, 0 }, { L, b, 0 }, { L, b, b }, { L, a, b } };
                    const double pb[4][3] = { { 0, a, 0 }, { 0, b, 0 }, { 0, b, b }, { 0, a, b } };
                    TRY(fs_world_add_door(w, IDX(i, j, k), FS_BOX_PX, 4, pa, IDX(i + 1, j, k), FS_BOX_NX, 4, pb, NULL, NULL, &err));
                }
                if (j + 1 < ny) {
                    const double pa[4][3] = { { a, L, 0 }, { b, L, 0 }, { b, L, b }, { a, L, b } };
                    const double pb[4][3] = { { a, 0, 0 }, { b, 0, 0 }, { b, 0, b }, { a, 0, b } };
                    TRY(fs_world_add_door(w, IDX(i, j, k), FS_BOX_PY, 4, pa, IDX(i, j + 1, k), FS_BOX_NY, 4, pb, NULL, NULL, &err));
                }
                if (k + 1 < nz) {
                    const double pa[4][3] = { { a, a, L }, { b, a, L }, { b, b, L }, { a, b, L } };
                    const double pb[4][3] = { { a, a, 0 }, { b, a, 0 }, { b, b, 0 }, { a, b, 0 } };
                    TRY(fs_world_add_door(w, IDX(i, j, k), FS_BOX_PZ, 4, pa, IDX(i, j, k + 1), FS_BOX_NZ, 4, pb, NULL, NULL, &err));
                }
            }
#undef IDX
    w->camera.polytope = 0;
    w->camera.pos[0] = 0.3;
    w->camera.pos[1] = 1.5;
    w->camera.pos[2] = 1.4;
    /* down the corridor; in a grid, diagonally into it */
    double v[3] = { 1, ny > 1 ? 0.35 : 0, nz > 1 ? 0.12 : 0 }, vl = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    for (int i = 0; i < 3; i++) w->camera.view[i] = v[i] / vl;
    w->camera.up[2] = 1;
    w->camera.fov_deg = 70;
    w->render.max_distance = 20;
    w->render.max_crossings = 16;
    TRY(fs_world_finalize(w, &err));
    return w;
fail:
    fs_world_destroy(w);
    return NULL;
}

static int cmp_d(const void *x, const void *y)
{
    double a = *(const double *)x, b = *(const double *)y;
    return a < b ? -1 : a > b;
}

typedef struct row {
    int rooms;
    double load_s, frame_ms, gpu_ms, res_frame_ms, steps_per_ray;
    uint64_t bytes, res_bytes;
    int resident, held;
    uint32_t paths;
} row;

/* Least-squares slope of log(frame ms) against log(rooms) over rows [from, n): whole world, or
 * streamed (the resident scene, as play renders). */
static double fit_exponent(const row *r, int from, int n, bool streamed)
{
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    r += from;
    n -= from;
    for (int i = 0; i < n; i++) {
        double x = log((double)r[i].rooms), y = log(streamed ? r[i].res_frame_ms : r[i].frame_ms);
        sx += x;
        sy += y;
        sxx += x * x;
        sxy += x * y;
    }
    double d = n * sxx - sx * sx;
    return d != 0 ? (n * sxy - sx * sy) / d : 0;
}

static void grid_dims(int n, int *nx, int *ny, int *nz)
{
    /* the most cube-like a x b x c = n */
    int best = 1 << 30;
    for (int a = 1; a <= n; a++) {
        if (n % a) continue;
        for (int b = 1; b <= n / a; b++) {
            if ((n / a) % b) continue;
            int c = n / a / b, spread = (a > b ? a : b) > c ? (a > b ? a : b) : c;
            int lo = a < b ? a : b;
            lo = lo < c ? lo : c;
            if (a >= b && b >= c && spread - lo < best) {
                best = spread - lo;
                *nx = a;
                *ny = b;
                *nz = c;
            }
        }
    }
}

int main(int argc, char **argv)
{
    int sizes[16] = { 10, 100, 1000, 10000 }, nsizes = 4, W = 320, H = 180, K = 5, S = 8;
    const char *shape = "both", *plot = NULL;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--sizes") && i + 1 < argc) {
            nsizes = 0;
            for (char *s = argv[++i]; *s && nsizes < 16;) {
                char *e;
                long v = strtol(s, &e, 10);
                if (e == s || v < 1 || v > 100000) {
                    fprintf(stderr, "scale_bench: --sizes needs counts 1..100000\n");
                    return 2;
                }
                sizes[nsizes++] = (int)v;
                s = *e == ',' ? e + 1 : e;
            }
        } else if (!strcmp(argv[i], "--size") && i + 1 < argc) {
            if (sscanf(argv[++i], "%dx%d", &W, &H) != 2 || W < 8 || H < 8) {
                fprintf(stderr, "scale_bench: --size WxH\n");
                return 2;
            }
        } else if (!strcmp(argv[i], "--frames") && i + 1 < argc) {
            K = atoi(argv[++i]);
            if (K < 1 || K > 1000) {
                fprintf(stderr, "scale_bench: --frames 1..1000\n");
                return 2;
            }
        } else if (!strcmp(argv[i], "--steps") && i + 1 < argc) {
            S = atoi(argv[++i]);
            if (S < 1 || S > 1000) {
                fprintf(stderr, "scale_bench: --steps 1..1000\n");
                return 2;
            }
        } else if (!strcmp(argv[i], "--plot") && i + 1 < argc) {
            plot = argv[++i];
        } else if (!strcmp(argv[i], "--shape") && i + 1 < argc) {
            shape = argv[++i];
        } else {
            fprintf(stderr, "usage: fs_scale_bench [--sizes 10,100,1000,10000] [--size WxH] [--frames K] [--shape corridor|grid|both] [--steps S] [--plot FILE.png]\n");
            return 2;
        }
    }
    fs_error err = { 0 };
    fs_gpu *g = NULL;
    fs_gpu_desc gd = FS_GPU_DESC_DEFAULT;
    if (fs_gpu_create(&gd, &g, &err) != FS_OK) {
        fprintf(stderr, "scale_bench: %s\n", err.msg);
        return 1;
    }
    printf("device: %s; render %dx%d, Phong with shadows, residency mask on, median of %d frames\n", fs_gpu_device(g)->name, W, H, K);
    int rc = 0;
    row all[2][16];
    int nall[2] = { 0, 0 };
    for (int sh = 0; sh < 2; sh++) {
        const char *name = sh == 0 ? "corridor" : "grid";
        if (strcmp(shape, "both") && strcmp(shape, name)) continue;
        row rows[16];
        int nr = 0;
        printf("\n%s\n| rooms | dims | load s | GPU scene arrays MiB | light paths | resident | polytopes per ray | frame ms (wall) | trace ms (device) |\n"
               "|---:|---|---:|---:|---:|---:|---:|---:|---:|\n",
               name);
        for (int si = 0; si < nsizes; si++) {
            int n = sizes[si], nx = n, ny = 1, nz = 1;
            if (sh == 1) grid_dims(n, &nx, &ny, &nz);
            double t0 = now_s();
            fs_world *w = make_world(nx, ny, nz);
            double t_world = now_s() - t0;
            fs_gpu_scene *s = NULL;
            if (!w || fs_gpu_scene_create(g, w, &s, &err) != FS_OK) {
                fprintf(stderr, "scale_bench: %s %d: %s\n", name, n, w ? err.msg : "world");
                fs_world_destroy(w);
                rc = 1;
                continue;
            }
            double load = now_s() - t0;
            uint8_t *mask = calloc((size_t)w->npolytopes, 1);
            int resident = fs_nav_resident(w, w->camera.polytope, w->camera.pos, w->render.max_distance, mask);
            fs_frame *f = fs_frame_create(W, H);
            fs_gpu_render_desc rd = { .mode = FS_GPU_PHONG, .resident = mask };
            double wall[1000], dev[1000];
            fs_gpu_stats st;
            bool ok = fs_gpu_render(s, &rd, f, &st, &err) == FS_OK; /* warm-up: pipeline compile */
            for (int k = 0; k < K && ok; k++) {
                double a = now_s();
                ok = fs_gpu_render(s, &rd, f, &st, &err) == FS_OK;
                wall[k] = (now_s() - a) * 1000;
                dev[k] = st.gpu_ms;
            }
            if (!ok) {
                fprintf(stderr, "scale_bench: render: %s\n", err.msg);
                rc = 1;
            }
            qsort(wall, (size_t)K, sizeof wall[0], cmp_d);
            qsort(dev, (size_t)K, sizeof dev[0], cmp_d);
            row r = { .rooms = n, .load_s = load, .frame_ms = wall[K / 2], .gpu_ms = dev[K / 2], .bytes = fs_gpu_scene_array_memory(s), .resident = resident, .paths = fs_gpu_scene_light_paths(s), .steps_per_ray = st.rays ? (double)st.steps / (double)st.rays : 0 };
            char dims[32];
            snprintf(dims, sizeof dims, "%dx%dx%d", nx, ny, nz);
            printf("| %d | %s | %.3f (world + finalize %.3f) | %.2f | %u | %d | %.2f | %.1f | %.1f |\n", n, dims, r.load_s, t_world, r.bytes / 1048576.0,
                   r.paths, r.resident, r.steps_per_ray, r.frame_ms, r.gpu_ms);
            fflush(stdout);
            /* streamed: the camera walks along +x through the first row of rooms */
            double t1 = now_s();
            fs_gpu_resident *rs = NULL;
            if (ok && fs_gpu_resident_create(g, w, NULL, &rs, &err) != FS_OK) {
                fprintf(stderr, "scale_bench: resident: %s\n", err.msg);
                ok = false;
                rc = 1;
            }
            double pack = now_s() - t1;
            double rwall[1000];
            int nrw = 0;
            uint64_t dev_max = 0;
            long long differ = 0;
            fs_frame *rf = fs_frame_create(W, H);
            for (int k = 0; k < S && ok; k++) {
                fs_camera cam = w->camera;
                double x = 0.3 + 1.5 * k;
                int room = (int)(x / 3.0);
                if (room >= nx) break;
                cam.polytope = room; /* IDX(room, 0, 0) */
                cam.pos[0] = x - 3.0 * room;
                double ts = now_s();
                int nres = fs_nav_resident(w, cam.polytope, cam.pos, w->render.max_distance, mask);
                double set_ms = (now_s() - ts) * 1000;
                fs_gpu_resident_stats us;
                if (fs_gpu_resident_update(rs, mask, &us, &err) != FS_OK) {
                    fprintf(stderr, "scale_bench: update: %s\n", err.msg);
                    ok = false;
                    rc = 1;
                    break;
                }
                fs_gpu_render_desc wr = { .camera = &cam, .mode = FS_GPU_PHONG, .resident = mask };
                ok = fs_gpu_render(s, &wr, f, &st, &err) == FS_OK; /* the whole world, for the comparison */
                double a = now_s();
                ok = ok && fs_gpu_resident_render(rs, &wr, rf, &st, &err) == FS_OK;
                double ms = (now_s() - a) * 1000;
                if (!ok) {
                    fprintf(stderr, "scale_bench: streamed render: %s\n", err.msg);
                    rc = 1;
                    break;
                }
                if (k > 0) rwall[nrw++] = ms; /* step 0 compiles nothing new but lays out */
                long long dk = 0;
                for (int i = 0; i < W * H; i++) dk += f->id[i] != rf->id[i] || memcmp(&f->rgb[3 * i], &rf->rgb[3 * i], 3 * sizeof(float)) != 0;
                differ += dk;
                if (us.device_bytes > dev_max) dev_max = us.device_bytes;
                if (us.held > r.held) r.held = us.held;
                printf("    step %d: room %d, resident %d (set %.2f ms), held %d, +%d -%d%s, update %.2f ms (wait %.2f, %.1f KiB), device %.2f MiB, frame %.1f ms, %lld px differ\n",
                       k, room, nres, set_ms, us.held, us.entered, us.left, us.relayout ? " (layout)" : "", us.upload_ms, us.wait_ms, us.bytes_uploaded / 1024.0,
                       us.device_bytes / 1048576.0, ms, dk);
            }
            if (rs) {
                qsort(rwall, (size_t)nrw, sizeof rwall[0], cmp_d);
                r.res_frame_ms = nrw ? rwall[nrw / 2] : 0;
                r.res_bytes = dev_max;
                printf("    streamed: host packing %.3f s, device at most %.2f MiB (whole world %.2f MiB, %.1fx less), frame %.1f ms "
                       "(whole world %.1f ms, ratio %.2f), %lld pixels differ from the whole world\n",
                       pack, dev_max / 1048576.0, r.bytes / 1048576.0, dev_max ? (double)r.bytes / dev_max : 0, r.res_frame_ms, r.frame_ms,
                       r.frame_ms > 0 ? r.res_frame_ms / r.frame_ms : 0, differ);
                if (differ) rc = 1;
            }
            fs_gpu_resident_destroy(rs);
            fs_frame_destroy(rf);
            if (ok) rows[nr++] = r;
            fflush(stdout);
            free(mask);
            fs_frame_destroy(f);
            fs_gpu_scene_destroy(s);
            fs_world_destroy(w);
        }
        if (nr >= 2) {
            bool streamed = true;
            for (int i = 0; i < nr; i++) streamed = streamed && rows[i].res_frame_ms > 0;
            printf("%s: frame time ~ rooms^%.3f whole world", name, fit_exponent(rows, 0, nr, false));
            if (streamed) printf(", rooms^%.3f streamed (the resident scene, as play renders)", fit_exponent(rows, 0, nr, true));
            printf(" (least squares over %d sizes, wall time)\n", nr);
            /* the worlds that are larger than the camera's budget: the same view at every size */
            int from = 0;
            while (from < nr && rows[from].resident >= rows[from].rooms) from++;
            if (nr - from >= 2 && from > 0)
                printf("%s: over the %d sizes from %d rooms (larger than the resident set): rooms^%.3f whole world, rooms^%.3f streamed\n", name,
                       nr - from, rows[from].rooms, fit_exponent(rows, from, nr, false), streamed ? fit_exponent(rows, from, nr, true) : 0.0);
        }
        memcpy(all[sh], rows, (size_t)nr * sizeof *rows);
        nall[sh] = nr;
    }
    fs_gpu_destroy(g);
    if (plot) {
        /* frame time against log10(rooms), log y: whole world and streamed per shape */
        double xs[2][16], yw[2][16], ys[2][16];
        fs_plot_series ser[4];
        int ns = 0;
        static const char *names[4] = { "corridor, whole world", "corridor, streamed", "grid, whole world", "grid, streamed" };
        static const uint32_t colors[4] = { 0x9aa7c7, 0x1f4fbf, 0xe3a27a, 0xc2410c };
        for (int sh = 0; sh < 2; sh++) {
            if (nall[sh] < 1) continue;
            for (int i = 0; i < nall[sh]; i++) {
                xs[sh][i] = log10((double)all[sh][i].rooms);
                yw[sh][i] = all[sh][i].frame_ms;
                ys[sh][i] = all[sh][i].res_frame_ms;
            }
            ser[ns++] = (fs_plot_series){ names[2 * sh], colors[2 * sh], nall[sh], xs[sh], yw[sh] };
            ser[ns++] = (fs_plot_series){ names[2 * sh + 1], colors[2 * sh + 1], nall[sh], xs[sh], ys[sh] };
        }
        fs_canvas *c = fs_canvas_create(720, 440, 0xffffff);
        if (!c) return 1;
        char title[160];
        snprintf(title, sizeof title, "frame time against world size (%dx%d, %s)", W, H, "lavapipe");
        fs_plot_desc pd = { .title = title, .xlabel = "log10 rooms", .ylabel = "frame ms", .log_y = true, .nseries = ns, .series = ser };
        fs_plot_lines(c, &pd);
        if (fs_write_png_rgb8(plot, c->w, c->h, c->rgb, &err) != FS_OK) {
            fprintf(stderr, "scale_bench: %s: %s\n", plot, err.msg);
            rc = 1;
        } else printf("plot: %s\n", plot);
        fs_canvas_destroy(c);
    }
    return rc;
}
