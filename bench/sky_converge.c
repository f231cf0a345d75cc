/* sky_converge.c - the path tracer's sky importance sampling against BSDF sampling alone on one view
 * of a level (docs/shading.md "Sky light"): RMS error against a high-sample reference at a series of
 * sample counts, with the GPU time of each render, and the error at equal time; writes the
 * convergence plot (error vs samples, both estimators) as a PNG.
 *
 *   fs_sky_converge [LEVEL] [--size WxH] [--ref-spp N] [--max-spp N] [--camera P:X,Y,Z:LX,LY,LZ] [--plot OUT.png]
 *
 * The reference is rendered with sky sampling, as two independent halves A and B; the error of a
 * picture x is sqrt(mean |x - (A + B) / 2|^2 - mean |A - B|^2 / 4), the RMS error against the true
 * mean with the reference's own noise taken out (both over every pixel and channel, linear RGB).
 * Its mean is checked against a BSDF-only render of ref-spp / 2 samples: both estimators must
 * converge to the same picture. Not a test: it prints what it measured. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fs_gpu_local.h"
#include "fs_image.h"
#include "fs_level.h"
#include "fs_plot.h"

static void print_error(const char *what, const fs_error *err)
{
    char msg[1400];
    fs_error_format(err, msg, sizeof msg);
    fprintf(stderr, "fs_sky_converge: %s: %s\n", what, msg);
}

/* A scene with sky sampling on or off (fs_gpu_sky.sampled of every polytope). */
static fs_gpu_scene *make_scene(fs_gpu *g, const fs_world *w, bool sampled, int *nsampled)
{
    fs_gpu_host_scene hs;
    fs_error err = { 0 };
    if (fs_gpu_host_scene_build(w, &hs, &err) != FS_OK) {
        print_error("host scene", &err);
        return NULL;
    }
    *nsampled = 0;
    for (uint32_t i = 0; i < hs.nskies; i++) {
        if (!sampled) hs.skies[i].sampled = hs.skies[i].nsources = 0;
        *nsampled += hs.skies[i].sampled != 0 || hs.skies[i].nsources != 0;
    }
    fs_gpu_scene *s = NULL;
    if (fs_gpu_scene_create_host(g, w, &hs, NULL, FS_GPU_SCENE_AUTO, &s, &err) != FS_OK) print_error("scene", &err);
    fs_gpu_host_scene_free(&hs);
    return s;
}

static bool render(fs_gpu_scene *s, const fs_camera *cam, int spp, uint32_t seed, fs_frame *f, double *ms)
{
    fs_error err = { 0 };
    fs_gpu_stats st = { 0 };
    fs_gpu_render_desc rd = { .camera = cam, .mode = FS_GPU_PATH, .spp = spp, .seed = seed };
    if (fs_gpu_render(s, &rd, f, &st, &err) != FS_OK) {
        print_error("render", &err);
        return false;
    }
    *ms = st.gpu_ms;
    return true;
}

/* Over the pixels whose centre ray hits a surface in the reference (mask): a pixel that sees the sky
 * itself is the same for both estimators (only its jitter over the map is noise), so it is left out. */
static const uint32_t *mask_id;
static double mse(const fs_frame *x, const fs_frame *y, int n)
{
    double s = 0;
    long m = 0;
    for (int p = 0; p < n; p++) {
        if (mask_id[p] == FS_ID_BACKGROUND) continue;
        for (int c = 0; c < 3; c++) s += ((double)x->rgb[3 * p + c] - y->rgb[3 * p + c]) * ((double)x->rgb[3 * p + c] - y->rgb[3 * p + c]);
        m += 3;
    }
    return m ? s / (double)m : 0.0;
}

static bool parse_camera(const fs_world *w, const char *arg, fs_camera *cam)
{
    char buf[512];
    snprintf(buf, sizeof buf, "%s", arg);
    char *c1 = strchr(buf, ':'), *c2 = c1 ? strchr(c1 + 1, ':') : NULL;
    double p[3], l[3];
    if (!c1 || !c2) return false;
    *c1 = *c2 = '\0';
    int poly = fs_world_find_polytope(w, buf);
    if (poly < 0 || sscanf(c1 + 1, "%lf,%lf,%lf", &p[0], &p[1], &p[2]) != 3 || sscanf(c2 + 1, "%lf,%lf,%lf", &l[0], &l[1], &l[2]) != 3)
        return false;
    double v[3] = { l[0] - p[0], l[1] - p[1], l[2] - p[2] }, len = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (!(len > 1e-9) || !(fs_polytope_sdist(&w->polytopes[poly], p) < 0)) return false;
    cam->polytope = poly;
    for (int i = 0; i < 3; i++) {
        cam->pos[i] = p[i];
        cam->view[i] = v[i] / len;
        cam->up[i] = i == 2;
    }
    fs_camera_orthonormalize(cam, w->m);
    return true;
}

int main(int argc, char **argv)
{
    const char *level = FS_BENCH_CONTENT_DIR "/levels/seasons.json", *camera = NULL, *plot = NULL;
    int W = 128, H = 72, ref_spp = 1024, max_spp = 64;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--size") && i + 1 < argc && sscanf(argv[i + 1], "%dx%d", &W, &H) == 2) i++;
        else if (!strcmp(argv[i], "--ref-spp") && i + 1 < argc) ref_spp = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--max-spp") && i + 1 < argc) max_spp = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--camera") && i + 1 < argc) camera = argv[++i];
        else if (!strcmp(argv[i], "--plot") && i + 1 < argc) plot = argv[++i];
        else if (argv[i][0] != '-') level = argv[i];
        else {
            fprintf(stderr, "usage: fs_sky_converge [LEVEL] [--size WxH] [--ref-spp N] [--max-spp N] "
                            "[--camera P:X,Y,Z:LX,LY,LZ] [--plot OUT.png]\n");
            return 2;
        }
    }
    if (W < 1 || H < 1 || W * H > 1 << 22 || ref_spp < 2 || max_spp < 1 || max_spp > 1 << 16) {
        fprintf(stderr, "fs_sky_converge: bad size or sample counts\n");
        return 2;
    }
    fs_error err = { 0 };
    fs_world *w = NULL;
    if (fs_level_load(level, &w, &err) != FS_OK) {
        print_error(level, &err);
        return 1;
    }
    fs_camera cam = w->camera;
    if (camera && !parse_camera(w, camera, &cam)) {
        fprintf(stderr, "fs_sky_converge: --camera wants POLYTOPE:X,Y,Z:LX,LY,LZ inside the polytope\n");
        fs_world_destroy(w);
        return 2;
    }
    fs_gpu *g = NULL;
    if (fs_gpu_create(NULL, &g, &err) != FS_OK) {
        print_error("fs_gpu_create", &err);
        fs_world_destroy(w);
        return 1;
    }
    int n_on = 0, n_off = 0, rc = 1;
    fs_gpu_scene *on = make_scene(g, w, true, &n_on), *off = make_scene(g, w, false, &n_off);
    fs_frame *a = fs_frame_create(W, H), *b = fs_frame_create(W, H), *ref = fs_frame_create(W, H), *x = fs_frame_create(W, H);
    enum { MAXK = 20 };
    double spp_x[MAXK], err_on[MAXK], err_off[MAXK], ms_on[MAXK], ms_off[MAXK], ms;
    int nk = 0;
    if (!on || !off || !a || !b || !ref || !x) goto done;
    printf("%s, %dx%d, camera in polytope %d; %d polytope(s) sample a sky (their own or a neighbour's)\n", level, W, H, cam.polytope, n_on);
    /* warm-up: lavapipe compiles each pipeline on first use */
    if (!render(on, &cam, 1, 99, x, &ms) || !render(off, &cam, 1, 99, x, &ms)) goto done;
    double ms_ref = 0;
    if (!render(on, &cam, ref_spp / 2, 1000, a, &ms) || (ms_ref += ms, !render(on, &cam, ref_spp / 2, 2000, b, &ms))) goto done;
    ms_ref += ms;
    int n = W * H;
    for (int i = 0; i < 3 * n; i++) ref->rgb[i] = 0.5f * (a->rgb[i] + b->rgb[i]);
    mask_id = a->id;
    long surf = 0;
    for (int p = 0; p < n; p++) surf += a->id[p] != FS_ID_BACKGROUND;
    printf("errors over the %ld of %d pixels whose centre ray hits a surface\n", surf, n);
    double var_ref = mse(a, b, n) / 4;
    printf("reference: %d spp with sky sampling (two halves), %.0f ms; its own RMS noise %.5f\n", ref_spp, ms_ref, sqrt(var_ref));
    /* both estimators converge to the same picture: the BSDF-only render's mean against the reference's */
    if (!render(off, &cam, ref_spp / 2, 3000, x, &ms)) goto done;
    double d = 0, d2 = 0, mref = 0, cnt = 0;
    for (int i = 0; i < 3 * n; i++) {
        if (mask_id[i / 3] == FS_ID_BACKGROUND) continue;
        double e = (double)x->rgb[i] - ref->rgb[i];
        d += e;
        d2 += e * e;
        mref += ref->rgb[i];
        cnt++;
    }
    cnt = fmax(cnt, 2);
    d /= cnt;
    mref /= cnt;
    double se = sqrt(fmax(d2 / cnt - d * d, 0.0) / (cnt - 1));
    printf("same mean: BSDF only at %d spp minus the reference, over all pixels and channels: %+.5f (%+.2f standard "
           "errors; the reference's mean %.5f, %+.3f%%)\n",
           ref_spp / 2, d, d / fmax(se, 1e-30), mref, 100 * d / fmax(mref, 1e-30));
    printf("%6s %12s %12s %12s %12s %10s\n", "spp", "BSDF ms", "BSDF RMSE", "sky-IS ms", "sky-IS RMSE", "MSE ratio");
    for (int spp = 1; spp <= max_spp && nk < MAXK; spp *= 2, nk++) {
        double e_on, e_off;
        if (!render(off, &cam, spp, 7 + 13u * (uint32_t)spp, x, &ms_off[nk])) goto done;
        e_off = fmax(mse(x, ref, n) - var_ref, 0.0);
        if (!render(on, &cam, spp, 7 + 13u * (uint32_t)spp, x, &ms_on[nk])) goto done;
        e_on = fmax(mse(x, ref, n) - var_ref, 0.0);
        spp_x[nk] = log2((double)spp);
        err_off[nk] = sqrt(e_off);
        err_on[nk] = sqrt(e_on);
        printf("%6d %12.1f %12.5f %12.1f %12.5f %10.2f\n", spp, ms_off[nk], err_off[nk], ms_on[nk], err_on[nk], e_off / fmax(e_on, 1e-30));
    }
    /* equal time: the BSDF-only error at the time the sampled estimator took, from the log-log line
     * through the BSDF-only points (error ~ time^-1/2) */
    double sl = 0, sx = 0, sy = 0, sxx = 0;
    for (int k = 0; k < nk; k++) {
        double lx = log(ms_off[k]), ly = log(err_off[k]);
        sx += lx, sy += ly, sxx += lx * lx, sl += lx * ly;
    }
    double slope = (nk * sl - sx * sy) / (nk * sxx - sx * sx), icpt = (sy - slope * sx) / nk;
    int k = nk - 1;
    double e_eq = exp(icpt + slope * log(ms_on[k]));
    printf("equal time: with sky sampling %d spp took %.1f ms for RMSE %.5f; BSDF only at %.1f ms: RMSE %.5f (fit "
           "error ~ time^%.2f), %.2fx the error, %.2fx the MSE\n",
           1 << k, ms_on[k], err_on[k], ms_on[k], e_eq, slope, e_eq / err_on[k], (e_eq * e_eq) / (err_on[k] * err_on[k]));
    /* the same from the last BSDF-only point alone, with error ~ time^-1/2 */
    double e_half = err_off[k] * sqrt(ms_off[k] / ms_on[k]);
    printf("equal time, from the last BSDF-only point with error ~ time^-1/2: %.5f, %.2fx the error, %.2fx the MSE; "
           "time per sample with / without sky sampling %.2fx\n",
           e_half, e_half / err_on[k], (e_half * e_half) / (err_on[k] * err_on[k]), ms_on[k] / ms_off[k]);
    if (plot) {
        fs_canvas *c = fs_canvas_create(720, 440, 0xffffff);
        fs_plot_series se2[2] = { { "BSDF sampling only", 0xc03030, nk, spp_x, err_off },
                                  { "sky importance sampling + MIS", 0x2060c0, nk, spp_x, err_on } };
        char title[300];
        snprintf(title, sizeof title, "%s, camera in %.40s, %dx%d: RMS error vs %d spp",
                 strrchr(level, '/') ? strrchr(level, '/') + 1 : level, w->polytopes[cam.polytope].name, W, H, ref_spp);
        fs_plot_desc pd = { .title = title, .xlabel = "log2 samples per pixel", .ylabel = "RMS error (linear RGB)", .log_y = true, .nseries = 2, .series = se2 };
        if (c) {
            fs_plot_lines(c, &pd);
            if (fs_write_png_rgb8(plot, c->w, c->h, c->rgb, &err) != FS_OK) print_error(plot, &err);
            else printf("wrote %s\n", plot);
            fs_canvas_destroy(c);
        }
    }
    rc = 0;
done:
    fs_frame_destroy(a);
    fs_frame_destroy(b);
    fs_frame_destroy(ref);
    fs_frame_destroy(x);
    if (on) fs_gpu_scene_destroy(on);
    if (off) fs_gpu_scene_destroy(off);
    fs_gpu_destroy(g);
    fs_world_destroy(w);
    return rc;
}
