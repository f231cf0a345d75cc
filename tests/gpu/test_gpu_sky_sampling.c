/* test_gpu_sky_sampling.c - importance sampling of skies in the path tracer (docs/shading.md
 * "Sky light"; engine/gpu/fs_gpu_sky.c, shaders/trace.comp sky_sample / sky_light).
 *  1. The distribution on the CPU (fs_gpu_sky_sample / fs_gpu_sky_pdf, the C twins of the shader on
 *     the packed tables), for a 64 x 32 sky with a gradient and a small bright sun, turned by 30
 *     degrees: the histogram of 400k sampled directions over the texel cells matches the sky's
 *     luminance integrated over each cell's solid angle (computed independently by quadrature of
 *     fs_sky_radiance) within a chi-square bound, while the same histogram against the luminance
 *     without the sin(theta) factor fails it; the pdf integrates to 1 over the sphere; the pdf
 *     returned with each sample equals fs_gpu_sky_pdf of that direction; a black sky is not sampled.
 *  2. Furnace-style GPU checks, a horizontal diffuse floor of albedo a in a box open on every other
 *     side: under a constant sky L every floor pixel converges to a L; under the sun sky to a E / pi,
 *     E the floor's irradiance by quadrature of fs_sky_radiance over the upper hemisphere. Both with
 *     sky sampling (default) and with BSDF sampling only (fs_gpu_sky.sampled cleared); at equal
 *     samples the sampled estimator's RMS pixel error under the sun is asserted well below the
 *     BSDF-only one's. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "fs_exr.h"
#include "fs_gpu_local.h"
#include "fs_level.h"
#include "fs_test.h"
#include "gpu_test_util.h"

#define PI 3.14159265358979323846
enum { SW = 64,
       SH = 32 };

/* kind 0: constant (0.5, 1, 2); 1: a gradient with a 2 x 2 texel sun of 2000 at row 10 (about 31
 * degrees up); 2: black. */
static float sky_val(int kind, int i, int j, int c)
{
    if (kind == 0) return c == 0 ? 0.5f : c == 1 ? 1.0f
                                                 : 2.0f;
    if (kind == 2) return 0.0f;
    if (kind == 3) return 1.0f + 0.9f * (float)cos(2 * PI * (i + 0.5) / SW + c * 2 * PI / 3) * (1.0f - 0.5f * (float)j / SH);
    if ((i == 20 || i == 21) && (j == 10 || j == 11)) return c == 2 ? 1500.0f : 2000.0f;
    return 0.1f + 0.3f * (float)j / SH + 0.05f * (float)c + 0.02f * (float)(i % 7);
}

static bool write_sky(const char *path, int kind)
{
    float *rgb = malloc(sizeof(float) * 3 * SW * SH);
    for (int j = 0; j < SH; j++)
        for (int i = 0; i < SW; i++)
            for (int c = 0; c < 3; c++) rgb[3 * (j * SW + i) + c] = sky_val(kind, i, j, c);
    fs_error err = { 0 };
    fs_status st = fs_exr_write_rgb(path, SW, SH, rgb, &err);
    free(rgb);
    if (st) gpu_test_print_error(path, &err);
    return st == FS_OK;
}

static fs_world *floor_level(const char *sky, double rot, double inten, double albedo)
{
    char t[4096];
    snprintf(t, sizeof t,
             "{\"format\": \"foldspace-level/1\", \"manifold_dim\": 3,"
             " \"materials\": {\"f\": {\"diffuse\": [%g, %g, %g], \"specular\": [0, 0, 0]}},"
             " \"polytopes\": [{\"name\": \"out\", \"box\": [20, 20, 20], \"material\": \"f\","
             "   \"sky\": {\"file\": \"%s\", \"rotation\": %g, \"intensity\": %g,"
             "             \"open\": [\"-x\", \"+x\", \"-y\", \"+y\", \"+z\"]}}],"
             " \"camera\": {\"polytope\": \"out\", \"position\": [10, 2, 8], \"look_at\": [10, 10, 0], \"fov\": 40},"
             " \"render\": {\"max_distance\": 500, \"background\": [0, 0, 0], \"ambient\": [0, 0, 0]}}",
             albedo, albedo, albedo, sky, rot, inten);
    fs_world *w = NULL;
    fs_error err = { 0 };
    if (fs_level_load_string(t, FS_TEST_OUT_DIR "/sky_floor.json", &w, &err) != FS_OK) gpu_test_print_error("level", &err);
    return w;
}

static double lum3(const float c[3]) { return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]; }

/* Direction of map coordinates (u, v) of polytope 0's sky (turned by rot degrees). */
static void dir_of(double u, double v, double rot, double d[3])
{
    double phi = (0.5 - u) * 2 * PI + rot * PI / 180, th = (0.5 - v) * PI;
    d[0] = cos(th) * cos(phi);
    d[1] = cos(th) * sin(phi);
    d[2] = sin(th);
}

/* 1. the distribution on the CPU */
static void test_distribution(const char *sun_rel, const char *black_rel)
{
    const double rot = 30.0;
    fs_world *w = floor_level(sun_rel, rot, 1.5, 0.5);
    CHECK(w != NULL);
    if (!w) return;
    fs_gpu_host_scene hs;
    fs_error err = { 0 };
    CHECK(fs_gpu_host_scene_build(w, &hs, &err) == FS_OK);
    CHECK_EQ_INT(hs.skies[0].sampled, 1);
    CHECK_EQ_INT(hs.nsky_dist, SW * SH + SH);

    /* expected cell probabilities: luminance x solid angle, 8 x 8 midpoint sub-cells per cell
     * (the bilinear lookup's kinks lie on sub-cell edges) */
    static double expect[SW * SH], nosin[SW * SH];
    double tot = 0, tot_nosin = 0;
    for (int j = 0; j < SH; j++)
        for (int i = 0; i < SW; i++) {
            double s = 0, s2 = 0;
            for (int b = 0; b < 8; b++)
                for (int a = 0; a < 8; a++) {
                    double u = (i + (a + 0.5) / 8) / SW, v = (j + (b + 0.5) / 8) / SH, d[3];
                    dir_of(u, v, rot, d);
                    float rgb[3];
                    fs_sky_radiance(w, 0, d, rgb);
                    double v0 = (j + b / 8.0) / SH, v1 = (j + (b + 1) / 8.0) / SH;
                    double dom = (2 * PI / SW / 8) * (cos(PI * v0) - cos(PI * v1)); /* exact sub-cell solid angle */
                    s += lum3(rgb) * dom;
                    s2 += lum3(rgb);
                }
            expect[j * SW + i] = s;
            nosin[j * SW + i] = s2;
            tot += s;
            tot_nosin += s2;
        }
    const int N = 400000;
    static long hist[SW * SH];
    memset(hist, 0, sizeof hist);
    unsigned long long rs = 12345;
    long bad_pdf = 0, fails = 0;
    double worst_rel = 0;
    for (int n = 0; n < N; n++) {
        double d[3], pdf;
        if (!fs_gpu_sky_sample(&hs, 0, fs_test_rand(&rs), fs_test_rand(&rs), d, &pdf)) {
            fails++;
            continue;
        }
        double e = fs_gpu_sky_pdf(&hs, 0, d), rel = fabs(e - pdf) / pdf;
        if (rel > 1e-6) bad_pdf++;
        else worst_rel = fmax(worst_rel, rel);
        /* the cell of d in the map, as fs_sky_radiance finds it */
        double phi = atan2(d[1], d[0]) - rot * PI / 180, th = asin(fmax(-1.0, fmin(1.0, d[2])));
        double u = 0.5 - phi / (2 * PI), v = 0.5 - th / PI;
        u -= floor(u);
        int i = (int)fmin(u * SW, SW - 1), j = (int)fmin(v * SH, SH - 1);
        hist[j * SW + i]++;
    }
    /* chi-square over the cells with an expected count >= 5 (the rest pooled) */
    double chi = 0, chi_nosin = 0, e_rest = 0, e2_rest = 0;
    long o_rest = 0, o2_rest = 0;
    int df = 0, df2 = 0;
    for (int c = 0; c < SW * SH; c++) {
        double e = expect[c] / tot * (N - fails), e2 = nosin[c] / tot_nosin * (N - fails);
        if (e >= 5) {
            chi += (hist[c] - e) * (hist[c] - e) / e;
            df++;
        } else {
            e_rest += e;
            o_rest += hist[c];
        }
        if (e2 >= 5) {
            chi_nosin += (hist[c] - e2) * (hist[c] - e2) / e2;
            df2++;
        } else {
            e2_rest += e2;
            o2_rest += hist[c];
        }
    }
    if (e_rest > 0) chi += (o_rest - e_rest) * (o_rest - e_rest) / e_rest, df++;
    if (e2_rest > 0) chi_nosin += (o2_rest - e2_rest) * (o2_rest - e2_rest) / e2_rest, df2++;
    df--, df2--;
    double bound = df + 6 * sqrt(2.0 * df), bound2 = df2 + 6 * sqrt(2.0 * df2);
    long sun = hist[10 * SW + 20] + hist[10 * SW + 21] + hist[11 * SW + 20] + hist[11 * SW + 21];
    printf("distribution: %d samples (%ld rejected), chi-square %.1f for %d degrees of freedom (bound %.1f); "
           "against luminance without sin(theta) %.1f (bound %.1f, must fail); %.1f%% of samples in the 4 sun cells; "
           "pdf(sample) vs pdf(direction): %ld over 1e-6 relative, worst of the rest %.2g\n",
           N, fails, chi, df, bound, chi_nosin, bound2, 100.0 * sun / N, bad_pdf, worst_rel);
    CHECK(fails <= N / 100000);
    CHECK(chi < bound);
    CHECK(chi_nosin > bound2);
    CHECK(bad_pdf <= N / 100000);

    /* the pdf integrates to 1: midpoint rule in (theta, phi) on a grid whose lines include every
     * cell edge (16 rows per cell row; 1/192 turns, a divisor of both the cells' 1/64 and the 30
     * degree turn), each sub-cell weighed by its exact solid angle */
    const int NT = SH * 16, NP = 192 * 8;
    double integral = 0;
    for (int a = 0; a < NT; a++) {
        double t0 = a * PI / NT, t1 = (a + 1) * PI / NT, tm = 0.5 * (t0 + t1), dom = (cos(t0) - cos(t1)) * 2 * PI / NP;
        for (int b = 0; b < NP; b++) {
            double ph = (b + 0.5) * 2 * PI / NP, d[3] = { sin(tm) * cos(ph), sin(tm) * sin(ph), cos(tm) };
            integral += fs_gpu_sky_pdf(&hs, 0, d) * dom;
        }
    }
    printf("distribution: integral of the pdf over the sphere %.5f\n", integral);
    CHECK(fabs(integral - 1.0) < 1e-3);
    fs_gpu_host_scene_free(&hs);
    fs_world_destroy(w);

    /* a black sky is not sampled (its tables are zero; escaping paths still read it) */
    w = floor_level(black_rel, 0, 1, 0.5);
    CHECK(w != NULL);
    if (w && fs_gpu_host_scene_build(w, &hs, &err) == FS_OK) {
        double d[3], pdf = 1;
        CHECK_EQ_INT(hs.skies[0].sampled, 0);
        CHECK(!fs_gpu_sky_sample(&hs, 0, 0.3, 0.6, d, &pdf) && pdf == 0.0);
        double up[3] = { 0, 0, 1 };
        CHECK(fs_gpu_sky_pdf(&hs, 0, up) == 0.0);
        fs_gpu_host_scene_free(&hs);
    }
    fs_world_destroy(w);
}

typedef struct floor_stats {
    double mean[3], se[3], rms, rel; /* rms, rel: over the pixels, of the green channel's error */
    int pixels;
} floor_stats;

/* Renders the floor level (spp samples) with or without sky sampling and measures the pixels
 * against the closed form exact[3]. */
static bool floor_render(fs_gpu *g, const fs_world *w, bool sampled, int spp, const double exact[3], floor_stats *out)
{
    const int W = 32, H = 32;
    fs_error err = { 0 };
    fs_gpu_host_scene hs;
    if (fs_gpu_host_scene_build(w, &hs, &err) != FS_OK) {
        gpu_test_print_error("host scene", &err);
        return false;
    }
    for (uint32_t i = 0; !sampled && i < hs.nskies; i++) hs.skies[i].sampled = hs.skies[i].nsources = 0;
    fs_gpu_scene *sc = NULL;
    fs_status st = fs_gpu_scene_create_host(g, w, &hs, NULL, FS_GPU_SCENE_AUTO, &sc, &err);
    fs_gpu_host_scene_free(&hs);
    if (st != FS_OK) {
        gpu_test_print_error("scene", &err);
        return false;
    }
    fs_frame *f = fs_frame_create(W, H);
    fs_gpu_render_desc rd = { .mode = FS_GPU_PATH, .depth = 2, .spp = spp, .seed = 11 };
    st = fs_gpu_render(sc, &rd, f, NULL, &err);
    if (st != FS_OK) gpu_test_print_error("render", &err);
    memset(out, 0, sizeof *out);
    double s1[3] = { 0 }, s2[3] = { 0 }, e2 = 0;
    int n = 0, bg = 0;
    for (int i = 0; st == FS_OK && i < W * H; i++) {
        if (f->id[i] == FS_ID_BACKGROUND) {
            bg++;
            continue;
        }
        for (int c = 0; c < 3; c++) {
            s1[c] += f->rgb[3 * i + c];
            s2[c] += (double)f->rgb[3 * i + c] * f->rgb[3 * i + c];
        }
        e2 += (f->rgb[3 * i + 1] - exact[1]) * (f->rgb[3 * i + 1] - exact[1]);
        n++;
    }
    for (int c = 0; n > 1 && c < 3; c++) {
        out->mean[c] = s1[c] / n;
        out->se[c] = sqrt(fmax(s2[c] / n - out->mean[c] * out->mean[c], 0.0) / (n - 1));
    }
    out->pixels = n;
    out->rms = n ? sqrt(e2 / n) : INFINITY;
    out->rel = n ? fabs(out->mean[1] - exact[1]) / exact[1] : INFINITY;
    CHECK_EQ_INT(bg, 0); /* every pixel sees the floor */
    fs_frame_destroy(f);
    fs_gpu_scene_destroy(sc);
    return st == FS_OK && n > 0;
}

static void print_stats(const char *what, int spp, const floor_stats *s, const double exact[3])
{
    printf("%-34s %4d spp: mean (%.5f %.5f %.5f), closed form (%.5f %.5f %.5f), error %+.2f %+.2f %+.2f standard "
           "errors, %.3f%% (green); RMS pixel error %.5f\n",
           what, spp, s->mean[0], s->mean[1], s->mean[2], exact[0], exact[1], exact[2],
           (s->mean[0] - exact[0]) / fmax(s->se[0], 1e-12), (s->mean[1] - exact[1]) / fmax(s->se[1], 1e-12),
           (s->mean[2] - exact[2]) / fmax(s->se[2], 1e-12), 100 * s->rel, s->rms);
}

/* |mean - exact| within 5 standard errors plus float rounding, per channel */
static bool converged(const floor_stats *s, const double exact[3])
{
    bool ok = true;
    for (int c = 0; c < 3; c++) ok &= fabs(s->mean[c] - exact[c]) <= 5 * s->se[c] + 2e-5 * exact[c];
    return ok;
}

static void test_furnace(fs_gpu *g, const char *const_rel, const char *sun_rel)
{
    const double a = 0.6;
    /* constant sky (0.5, 1, 2) at intensity 1.25: a floor pixel is a L */
    fs_world *w = floor_level(const_rel, 0, 1.25, a);
    CHECK(w != NULL);
    if (w) {
        double exact[3] = { a * 0.5 * 1.25, a * 1.0 * 1.25, a * 2.0 * 1.25 };
        floor_stats is, bs;
        CHECK(floor_render(g, w, true, 64, exact, &is));
        CHECK(floor_render(g, w, false, 64, exact, &bs));
        print_stats("constant sky, sky sampling + MIS", 64, &is, exact);
        print_stats("constant sky, BSDF sampling only", 64, &bs, exact);
        /* (BSDF only is not exact either: Russian roulette keeps a path with probability a) */
        CHECK(converged(&is, exact) && is.rel < 0.01);
        CHECK(converged(&bs, exact) && bs.rel < 0.01);
        fs_world_destroy(w);
    }
    /* the sun sky, turned by 30 degrees (a horizontal floor's irradiance does not depend on it, but
     * a sampler that turned its directions wrongly would weigh them by the wrong cells) */
    w = floor_level(sun_rel, 30, 1.0, a);
    CHECK(w != NULL);
    if (w) {
        /* E = integral over the upper hemisphere of L cos(theta), by quadrature of the lookup in
         * (u, v): 16 x 16 midpoint sub-cells per texel */
        double E[3] = { 0 };
        for (int j = 0; j < SH / 2; j++)
            for (int i = 0; i < SW; i++)
                for (int b = 0; b < 16; b++)
                    for (int q = 0; q < 16; q++) {
                        double u = (i + (q + 0.5) / 16) / SW, v = (j + (b + 0.5) / 16) / SH, d[3];
                        dir_of(u, v, 30, d);
                        float rgb[3];
                        fs_sky_radiance(w, 0, d, rgb);
                        double v0 = (j + b / 16.0) / SH, v1 = (j + (b + 1) / 16.0) / SH;
                        /* integral of cos(theta) over the sub-cell: dphi * (sin^2 th1 - sin^2 th0) / 2, theta from the zenith */
                        double dom_cos = (2 * PI / SW / 16) * 0.5 * (pow(sin(PI * v1), 2) - pow(sin(PI * v0), 2));
                        for (int c = 0; c < 3; c++) E[c] += rgb[c] * dom_cos;
                    }
        double exact[3] = { a * E[0] / PI, a * E[1] / PI, a * E[2] / PI };
        const int spp = 64;
        floor_stats is, bs;
        CHECK(floor_render(g, w, true, spp, exact, &is));
        CHECK(floor_render(g, w, false, spp, exact, &bs));
        print_stats("sun sky, sky sampling + MIS", spp, &is, exact);
        print_stats("sun sky, BSDF sampling only", spp, &bs, exact);
        double ratio = bs.rms / is.rms;
        printf("sun sky at %d spp: RMS pixel error BSDF only / with sky sampling = %.5f / %.5f = %.1fx "
               "(variance %.0fx)\n",
               spp, bs.rms, is.rms, ratio, ratio * ratio);
        CHECK(converged(&is, exact) && is.rel < 0.01);
        CHECK(converged(&bs, exact));
        CHECK(ratio > 5.0);
        fs_world_destroy(w);
    }
}

/* 3. through doors: a closed room (black walls, floor of albedo a) whose ceiling is a door, turned
 * 90 degrees, onto an outdoor box under a sky that varies with azimuth, and whose +x wall is a door
 * onto a second outdoor box under the constant sky. The room has no sky of its own: its floor
 * samples both neighbours' skies (a mixture of two, each through its door). A floor pixel converges
 * to a E(q) / pi, E(q) the irradiance through the two openings at the floor point q of the pixel's
 * centre ray, by quadrature over the openings of L(direction mapped through the door) cos cos' / r^2. */
static void window_irradiance(const fs_world *w, const double q[3], int out, int out2, const double R[3][3], double E[3])
{
    const int G = 96;
    E[0] = E[1] = E[2] = 0;
    for (int pass = 0; pass < 2; pass++)
        for (int a = 0; a < G; a++)
            for (int b = 0; b < G; b++) {
                /* pass 0: the ceiling z = 2 over [0,4]^2; pass 1: the wall x = 4, y in [0,4], z in [0,2] */
                double p[3], dA, n[3];
                if (pass == 0) {
                    p[0] = (a + 0.5) * 4.0 / G, p[1] = (b + 0.5) * 4.0 / G, p[2] = 2.0, dA = 16.0 / G / G;
                    n[0] = 0, n[1] = 0, n[2] = 1;
                } else {
                    p[0] = 4.0, p[1] = (a + 0.5) * 4.0 / G, p[2] = (b + 0.5) * 2.0 / G, dA = 8.0 / G / G;
                    n[0] = 1, n[1] = 0, n[2] = 0;
                }
                double r[3] = { p[0] - q[0], p[1] - q[1], p[2] - q[2] }, r2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
                double len = sqrt(r2), d[3] = { r[0] / len, r[1] / len, r[2] / len };
                double cf = d[2], cw = d[0] * n[0] + d[1] * n[1] + d[2] * n[2];
                if (!(cf > 0) || !(cw > 0)) continue;
                float rgb[3];
                if (pass == 0) {
                    double dd[3];
                    for (int i = 0; i < 3; i++) dd[i] = R[i][0] * d[0] + R[i][1] * d[1] + R[i][2] * d[2];
                    fs_sky_radiance(w, out, dd, rgb);
                } else {
                    fs_sky_radiance(w, out2, d, rgb);
                }
                for (int c = 0; c < 3; c++) E[c] += rgb[c] * cf * cw / r2 * dA;
            }
}

static void test_windows(fs_gpu *g, const char *az_rel, const char *const_rel)
{
    const double a = 0.7;
    char t[4096];
    snprintf(t, sizeof t,
             "{\"format\": \"foldspace-level/1\", \"manifold_dim\": 3,"
             " \"materials\": {\"k\": {\"diffuse\": [0, 0, 0], \"specular\": [0, 0, 0]},"
             "                 \"f\": {\"diffuse\": [%g, %g, %g], \"specular\": [0, 0, 0]}},"
             " \"polytopes\": [{\"name\": \"room\", \"box\": [4, 4, 2], \"material\": \"k\", \"facet_materials\": {\"-z\": \"f\"}},"
             "   {\"name\": \"out\", \"box\": [4, 4, 4], \"material\": \"k\","
             "    \"sky\": {\"file\": \"%s\", \"rotation\": 20, \"open\": [\"-x\", \"+x\", \"-y\", \"+y\", \"+z\"]}},"
             "   {\"name\": \"out2\", \"box\": [4, 4, 2], \"material\": \"k\","
             "    \"sky\": {\"file\": \"%s\", \"intensity\": 1.25, \"open\": [\"+x\", \"-y\", \"+y\", \"+z\"]}}],"
             " \"doors\": [{\"a\": {\"polytope\": \"room\", \"facet\": \"+z\"}, \"b\": {\"polytope\": \"out\", \"facet\": \"-z\"}, \"turn\": 90},"
             "           {\"a\": {\"polytope\": \"room\", \"facet\": \"+x\"}, \"b\": {\"polytope\": \"out2\", \"facet\": \"-x\"}}],"
             " \"camera\": {\"polytope\": \"room\", \"position\": [1.5, 0.4, 1.7], \"look_at\": [2.2, 2.4, 0], \"fov\": 60},"
             " \"render\": {\"max_distance\": 500, \"background\": [0, 0, 0], \"ambient\": [0, 0, 0]}}",
             a, a, a, az_rel, const_rel);
    fs_world *w = NULL;
    fs_error err = { 0 };
    if (fs_level_load_string(t, FS_TEST_OUT_DIR "/sky_windows.json", &w, &err) != FS_OK) gpu_test_print_error("windows level", &err);
    CHECK(w != NULL);
    if (!w) return;
    int room = fs_world_find_polytope(w, "room"), out = fs_world_find_polytope(w, "out"), out2 = fs_world_find_polytope(w, "out2");
    double R[3][3] = { { 0 } };
    for (int i = 0; i < w->ndoors; i++)
        if (w->doors[i].from == room && w->doors[i].to == out)
            for (int r = 0; r < 3; r++)
                for (int c = 0; c < 3; c++) R[r][c] = w->doors[i].xform[r][c];
    fs_gpu_host_scene hs;
    if (fs_gpu_host_scene_build(w, &hs, &err) == FS_OK) {
        CHECK_EQ_INT(hs.skies[room].sampled, 0);
        CHECK_EQ_INT(hs.skies[room].nsources, 2);
        CHECK_EQ_INT(hs.skies[out].nsources, 0); /* its neighbour, the room, has no sky */
        fs_gpu_host_scene_free(&hs);
    }
    const int W = 24, H = 24, spp = 256;
    static double exact[24 * 24][3];
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            double d[3];
            fs_camera_ray(&w->camera, 3, W, H, x + 0.5, y + 0.5, d);
            const double *o = w->camera.pos;
            double tt = -o[2] / d[2], q[3] = { o[0] + tt * d[0], o[1] + tt * d[1], 0 };
            if (d[2] < 0 && q[0] > 0 && q[0] < 4 && q[1] > 0 && q[1] < 4) window_irradiance(w, q, out, out2, R, exact[y * W + x]);
        }
    for (int sampled = 1; sampled >= 0; sampled--) {
        if (fs_gpu_host_scene_build(w, &hs, &err) != FS_OK) break;
        for (uint32_t i = 0; !sampled && i < hs.nskies; i++) hs.skies[i].sampled = hs.skies[i].nsources = 0;
        fs_gpu_scene *sc = NULL;
        fs_status st = fs_gpu_scene_create_host(g, w, &hs, NULL, FS_GPU_SCENE_AUTO, &sc, &err);
        fs_gpu_host_scene_free(&hs);
        fs_frame *f = fs_frame_create(W, H);
        fs_gpu_render_desc rd = { .mode = FS_GPU_PATH, .depth = 2, .spp = spp, .seed = 5 };
        if (st == FS_OK) st = fs_gpu_render(sc, &rd, f, NULL, &err);
        if (st != FS_OK) gpu_test_print_error("windows", &err);
        CHECK(st == FS_OK);
        double se[3] = { 0 }, sv[3] = { 0 }, e2 = 0, sexact = 0;
        int n = 0;
        uint32_t floor_id = FS_ID_MAKE((uint32_t)room, FS_ID_FACET_BASE + 4u, 0u, 0u);
        for (int y = 1; st == FS_OK && y < H - 1; y++)
            for (int x = 1; x < W - 1; x++) {
                int i = y * W + x;
                if (f->id[i] != floor_id || f->id[i - 1] != floor_id || f->id[i + 1] != floor_id || f->id[i - W] != floor_id ||
                    f->id[i + W] != floor_id)
                    continue;
                for (int c = 0; c < 3; c++) {
                    double ex = a / PI * exact[i][c], e = f->rgb[3 * i + c] - ex;
                    se[c] += e;
                    sv[c] += e * e;
                    if (c == 1) {
                        e2 += e * e;
                        sexact += ex;
                    }
                }
                n++;
            }
        double rms = n ? sqrt(e2 / n) : 0, mean_ex = n ? sexact / n : 0;
        bool ok = n > 100;
        printf("windows (room lit through a turned ceiling door and a wall door, %s) %d spp, %d floor pixels "
               "(closed form mean %.4f): mean error",
               sampled ? "sky sampling + MIS" : "BSDF sampling only", spp, n, mean_ex);
        for (int c = 0; c < 3 && n > 1; c++) {
            double m = se[c] / n, sd = sqrt(fmax(sv[c] / n - m * m, 0) / (n - 1));
            printf(" %+.5f (%+.2f se)", m, m / fmax(sd, 1e-12));
            ok &= fabs(m) <= 5 * sd + 1e-3 * mean_ex;
        }
        printf("; RMS pixel error %.5f\n", rms);
        CHECK(ok);
        fs_frame_destroy(f);
        if (sc) fs_gpu_scene_destroy(sc);
    }
    fs_world_destroy(w);
}

int main(void)
{
    char const_rel[64], sun_rel[64], black_rel[64], az_rel[64], path[4][600];
    snprintf(const_rel, sizeof const_rel, "sky_const_%d.exr", (int)getpid());
    snprintf(sun_rel, sizeof sun_rel, "sky_sun_%d.exr", (int)getpid());
    snprintf(black_rel, sizeof black_rel, "sky_black_%d.exr", (int)getpid());
    snprintf(az_rel, sizeof az_rel, "sky_azimuth_%d.exr", (int)getpid());
    const char *rel[4] = { const_rel, sun_rel, black_rel, az_rel };
    for (int k = 0; k < 4; k++) {
        snprintf(path[k], sizeof path[k], "%s/%s", FS_TEST_OUT_DIR, rel[k]);
        CHECK(write_sky(path[k], k));
    }
    test_distribution(sun_rel, black_rel);

    fs_error err = { 0 };
    fs_gpu *g = NULL;
    if (fs_gpu_create(NULL, &g, &err) != FS_OK) {
        gpu_test_print_error("fs_gpu_create", &err);
        return 1;
    }
    test_furnace(g, const_rel, sun_rel);
    test_windows(g, az_rel, const_rel);
    for (int k = 0; k < 4; k++) remove(path[k]);
    fs_gpu_destroy(g);
    CHECK_EQ_INT(fs_gpu_validation_message_count(), 0);
    return TEST_RESULT();
}
