/* fs_sky.c - HDR skies of outdoor polytopes: the maps (owned by the world), which polytope sees
 * which map through which facets, and the radiance lookup of the CPU side (the reference tracer and
 * tests; shaders/trace.comp reads the same map the same way on the GPU). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fs_world.h"

#define SKY__PI 3.14159265358979323846

static bool sky__reserve(fs_world *w)
{
    if (w->nskies < w->cap_skies) return true;
    int nc = w->cap_skies ? 2 * w->cap_skies : 4;
    fs_sky *a = realloc(w->skies, (size_t)nc * sizeof *a);
    if (!a) return false;
    w->skies = a;
    w->cap_skies = nc;
    return true;
}

fs_status fs_world_add_sky(fs_world *w, const char *path, int width, int height, float *rgb, int *out_index,
                           fs_error *err)
{
    if (!rgb || width < 1 || height < 1) {
        free(rgb);
        return fs_error_set(err, FS_ERR_VALUE, "sky map %dx%d without pixels", width, height);
    }
    if ((size_t)width * (size_t)height > (size_t)1 << 26) {
        free(rgb);
        return fs_error_set(err, FS_ERR_LIMIT, "sky map %dx%d is over 2^26 texels", width, height);
    }
    for (size_t i = 0; i < (size_t)width * (size_t)height * 3; i++)
        if (!(rgb[i] >= 0.0f) || isinf(rgb[i])) {
            double bad = rgb[i];
            free(rgb);
            return fs_error_set(err, FS_ERR_VALUE, "sky map \"%s\": texel %zu channel %zu is %g, expected a finite radiance >= 0",
                                path ? path : "", i / 3, i % 3, bad);
        }
    if (!sky__reserve(w)) {
        free(rgb);
        return fs_error_set(err, FS_ERR_NOMEM, "out of memory growing skies");
    }
    fs_sky *k = &w->skies[w->nskies];
    memset(k, 0, sizeof *k);
    snprintf(k->path, sizeof k->path, "%s", path ? path : "");
    k->width = width;
    k->height = height;
    k->rgb = rgb;
    if (out_index) *out_index = w->nskies;
    w->nskies++;
    return FS_OK;
}

int fs_world_find_sky(const fs_world *w, const char *path)
{
    for (int i = 0; path && i < w->nskies; i++)
        if (strcmp(w->skies[i].path, path) == 0) return i;
    return -1;
}

fs_status fs_world_set_sky(fs_world *w, int poly, int sky, double rotation_deg, float intensity, uint32_t open_mask,
                           fs_error *err)
{
    if (poly < 0 || poly >= w->npolytopes) return fs_error_set(err, FS_ERR_REFERENCE, "polytope %d out of range", poly);
    if (sky < 0 || sky >= w->nskies) return fs_error_set(err, FS_ERR_REFERENCE, "sky %d out of range", sky);
    if (!isfinite(rotation_deg) || !(intensity >= 0.0f) || isinf(intensity))
        return fs_error_set(err, FS_ERR_VALUE, "sky rotation %g / intensity %g: expected finite numbers, intensity >= 0",
                            rotation_deg, (double)intensity);
    fs_polytope *p = &w->polytopes[poly];
    if (p->nfacets < 32 && (open_mask >> p->nfacets) != 0)
        return fs_error_set(err, FS_ERR_VALUE, "open facets 0x%x name a facet beyond the %d of \"%s\"", open_mask,
                            p->nfacets, p->name);
    p->sky = sky;
    p->sky_open = open_mask;
    p->sky_rotation_deg = rotation_deg;
    p->sky_intensity = intensity;
    return FS_OK;
}

fs_status fs_world_copy_sky(fs_world *dst, int dst_poly, const fs_world *src, int src_poly, fs_error *err)
{
    const fs_polytope *sp = &src->polytopes[src_poly];
    if (sp->sky < 0) return FS_OK;
    const fs_sky *k = &src->skies[sp->sky];
    int idx = fs_world_find_sky(dst, k->path);
    if (idx < 0) {
        size_t n = (size_t)k->width * (size_t)k->height * 3;
        float *rgb = malloc(n * sizeof *rgb);
        if (!rgb) return fs_error_set(err, FS_ERR_NOMEM, "out of memory copying a sky");
        memcpy(rgb, k->rgb, n * sizeof *rgb);
        fs_status st = fs_world_add_sky(dst, k->path, k->width, k->height, rgb, &idx, err);
        if (st) return st;
    }
    return fs_world_set_sky(dst, dst_poly, idx, sp->sky_rotation_deg, sp->sky_intensity, sp->sky_open, err);
}

static void sky__texel(const fs_sky *k, int i, int j, double out[3])
{
    const float *t = k->rgb + ((size_t)j * (size_t)k->width + (size_t)i) * 3;
    for (int c = 0; c < 3; c++) out[c] = t[c];
}

void fs_sky_radiance(const fs_world *w, int poly, const double d[3], float rgb[3])
{
    rgb[0] = rgb[1] = rgb[2] = 0.0f;
    if (poly < 0 || poly >= w->npolytopes) return;
    const fs_polytope *p = &w->polytopes[poly];
    if (p->sky < 0) return;
    double len = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (!(len > 0.0)) return;
    const fs_sky *k = &w->skies[p->sky];
    double phi = atan2(d[1], d[0]) - p->sky_rotation_deg * SKY__PI / 180.0;
    double theta = asin(fmax(-1.0, fmin(1.0, d[2] / len)));
    double u = 0.5 - phi / (2.0 * SKY__PI), v = 0.5 - theta / SKY__PI;
    u -= floor(u);
    double x = u * k->width - 0.5, y = v * k->height - 0.5;
    double x0 = floor(x), y0 = floor(y);
    double fx = x - x0, fy = y - y0;
    int i0 = (int)x0 % k->width;
    if (i0 < 0) i0 += k->width;
    int i1 = (i0 + 1) % k->width;
    int j0 = (int)fmax(0.0, fmin((double)(k->height - 1), y0));
    int j1 = (int)fmax(0.0, fmin((double)(k->height - 1), y0 + 1.0));
    double a[3], b[3], c[3], e[3];
    sky__texel(k, i0, j0, a);
    sky__texel(k, i1, j0, b);
    sky__texel(k, i0, j1, c);
    sky__texel(k, i1, j1, e);
    for (int q = 0; q < 3; q++) {
        double top = a[q] + (b[q] - a[q]) * fx, bot = c[q] + (e[q] - c[q]) * fx;
        rgb[q] = (float)((top + (bot - top) * fy) * p->sky_intensity);
    }
}
