/* fs_gpu_sky.c - the world's HDR skies as GPU arrays: one fs_gpu_sky per polytope (rotation,
 * intensity, open facets, where its map starts) and every map once, as vec4 texels in one buffer
 * (lavapipe has no descriptor indexing, so no array of images). shaders/trace.comp sky_radiance reads
 * them as fs_sky_radiance does on the CPU.
 *
 * Importance sampling (docs/shading.md "Sky light"): each map also gets the tables of a
 * piecewise-constant density on its unit square (fs_gpu_sky_dist), one cell per texel, which the path
 * tracer samples at its diffuse vertices (trace.comp sky_sample, sky_pdf; the C twins are
 * fs_gpu_sky_sample and fs_gpu_sky_pdf below, which the unit test checks). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fs_gpu_local.h"

#define SKY__PI 3.14159265358979323846

/* Cell weight of every texel of map k, row-major into wt: the mean over the texel's cell of the
 * luminance of the bilinear lookup (between texel centres, u wrapping, v clamped: fs_sky_radiance),
 * which is the separable filter (1/8, 3/4, 1/8) of the texels' luminance, times sin(theta) at the
 * row's centre (the solid angle of a lat-long cell). Positive wherever the lookup is. */
static void sky__weights(const fs_sky *k, double *lum, double *tmp, double *wt)
{
    int W = k->width, H = k->height;
    for (size_t t = 0; t < (size_t)W * (size_t)H; t++) {
        const float *c = &k->rgb[3 * t];
        double l = 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
        lum[t] = l > 0.0 && isfinite(l) ? l : 0.0; /* negative or NaN texels cannot be sampled */
    }
    for (int j = 0; j < H; j++)
        for (int i = 0; i < W; i++) {
            const double *r = &lum[(size_t)j * W];
            tmp[(size_t)j * W + i] = 0.125 * r[(i + W - 1) % W] + 0.75 * r[i] + 0.125 * r[(i + 1) % W];
        }
    for (int j = 0; j < H; j++) {
        int ja = j > 0 ? j - 1 : 0, jb = j < H - 1 ? j + 1 : H - 1;
        double s = sin(SKY__PI * (j + 0.5) / H);
        for (int i = 0; i < W; i++)
            wt[(size_t)j * W + i] =
                s * (0.125 * tmp[(size_t)ja * W + i] + 0.75 * tmp[(size_t)j * W + i] + 0.125 * tmp[(size_t)jb * W + i]);
    }
}

/* The tables of map k at out (height + width * height entries); false when the map is black. */
static bool sky__tables(const fs_sky *k, const double *wt, fs_gpu_sky_dist *out)
{
    int W = k->width, H = k->height;
    double total = 0.0;
    for (int j = 0; j < H; j++)
        for (int i = 0; i < W; i++) total += wt[(size_t)j * W + i];
    if (!(total > 0.0) || !isfinite(total)) {
        memset(out, 0, ((size_t)H + (size_t)W * H) * sizeof *out);
        return false;
    }
    double cum = 0.0;
    int last = 0;
    for (int j = 0; j < H; j++) {
        const double *r = &wt[(size_t)j * W];
        double row = 0.0;
        for (int i = 0; i < W; i++) row += r[i];
        if (row > 0.0) last = j;
        cum += row;
        out[j].c = (fs_gpu_vec4){ (float)(cum / total), (float)(row / total), 0.0f, 0.0f };
        fs_gpu_sky_dist *cell = &out[H + (size_t)j * W];
        double rc = 0.0;
        for (int i = 0; i < W; i++) {
            rc += r[i];
            /* density on the unit square: P(cell) / (1 / (W H)) */
            cell[i].c = (fs_gpu_vec4){ row > 0.0 ? (float)(rc / row) : (float)(i + 1) / (float)W,
                                       (float)(r[i] / total * (double)W * (double)H), 0.0f, 0.0f };
        }
        cell[W - 1].c.x = 1.0f;
    }
    /* the CDFs end at exactly 1 from the last row with weight on: a uniform number below 1 never
     * selects a row of probability 0 (the search takes the first CDF above it) */
    for (int j = last; j < H; j++) out[j].c.x = 1.0f;
    return true;
}

fs_status fs_gpu_sky_build(const fs_world *w, fs_gpu_host_scene *s, fs_error *err)
{
    size_t total = 0, dist = 0, most = 1;
    for (int i = 0; i < w->nskies; i++) {
        size_t n = (size_t)w->skies[i].width * (size_t)w->skies[i].height;
        total += n;
        dist += n + (size_t)w->skies[i].height;
        if (n > most) most = n;
    }
    if (total > (size_t)1 << 28) return fs_error_set(err, FS_ERR_LIMIT, "sky maps of %zu texels in all (at most 2^28)", total);
    uint32_t *first = calloc((size_t)w->nskies + 1, sizeof *first), *first_dist = calloc((size_t)w->nskies + 1, sizeof *first_dist);
    uint8_t *ok = calloc((size_t)w->nskies + 1, 1);
    double *scratch = malloc(3 * most * sizeof *scratch);
    s->skies = calloc((size_t)w->npolytopes + 1, sizeof *s->skies);
    s->sky_texels = calloc(total + 1, sizeof *s->sky_texels); /* + 1: never an empty buffer */
    s->sky_dist = calloc(dist + 1, sizeof *s->sky_dist);      /* a texel buffer: at least one element */
    if (!first || !first_dist || !ok || !scratch || !s->skies || !s->sky_texels || !s->sky_dist) {
        free(first);
        free(first_dist);
        free(ok);
        free(scratch);
        return fs_error_set(err, FS_ERR_NOMEM, "out of memory (sky maps)");
    }
    size_t at = 0, dat = 0;
    for (int i = 0; i < w->nskies; i++) {
        const fs_sky *k = &w->skies[i];
        size_t n = (size_t)k->width * (size_t)k->height;
        first[i] = (uint32_t)at;
        for (size_t t = 0; t < n; t++, at++)
            s->sky_texels[at] = (fs_gpu_vec4){ k->rgb[3 * t], k->rgb[3 * t + 1], k->rgb[3 * t + 2], 0.0f };
        first_dist[i] = (uint32_t)dat;
        sky__weights(k, scratch, scratch + most, scratch + 2 * most);
        ok[i] = sky__tables(k, scratch + 2 * most, &s->sky_dist[dat]);
        dat += n + (size_t)k->height;
    }
    s->nsky_texels = (uint32_t)total;
    s->nsky_dist = (uint32_t)(dist > 0 ? dist : 1);
    for (int i = 0; i < w->npolytopes; i++) {
        const fs_polytope *p = &w->polytopes[i];
        if (p->sky < 0 || p->sky >= w->nskies) continue;
        const fs_sky *k = &w->skies[p->sky];
        double a = p->sky_rotation_deg * SKY__PI / 180.0;
        s->skies[i] = (fs_gpu_sky){ .frame = { (float)cos(a), (float)sin(a), p->sky_intensity, 0.0f },
                                    .first_texel = first[p->sky],
                                    .width = (uint32_t)k->width,
                                    .height = (uint32_t)k->height,
                                    .open_mask = p->sky_open,
                                    .first_dist = first_dist[p->sky],
                                    .sampled = ok[p->sky] && p->sky_intensity > 0.0f && p->sky_open != 0 };
        s->features |= FS_GPU_FEAT_SKY;
    }
    s->nskies = (uint32_t)w->npolytopes;
    /* neighbour skies: for each polytope, the doors into a polytope with a sampled sky (another one) */
    size_t nsrc = 0;
    for (int i = 0; i < w->ndoors; i++)
        if (w->doors[i].to != w->doors[i].from && s->skies[w->doors[i].to].sampled) nsrc++;
    s->sky_src = calloc(nsrc + 1, sizeof *s->sky_src); /* a texel buffer: at least one element */
    if (!s->sky_src) {
        free(first);
        free(first_dist);
        free(ok);
        free(scratch);
        return fs_error_set(err, FS_ERR_NOMEM, "out of memory (sky sources)");
    }
    /* per polytope its first FS_GPU_SKY_MAX_SOURCES such doors in door order, the polytopes one after
     * the other: counted first, then filled in one pass over the doors (a scan of every door per
     * polytope was O(polytopes x doors): most of the load time of a 10,000-room world) */
    uint32_t ns = 0;
    for (int i = 0; i < w->ndoors; i++) {
        const fs_door *d = &w->doors[i];
        if (d->to != d->from && s->skies[d->to].sampled && s->skies[d->from].nsources < FS_GPU_SKY_MAX_SOURCES) s->skies[d->from].nsources++;
    }
    for (int p = 0; p < w->npolytopes; p++) {
        s->skies[p].first_source = ns;
        ns += s->skies[p].nsources;
        s->skies[p].nsources = 0;
    }
    for (int i = 0; i < w->ndoors; i++) {
        const fs_door *d = &w->doors[i];
        fs_gpu_sky *k = &s->skies[d->from];
        if (d->to == d->from || !s->skies[d->to].sampled || k->nsources >= FS_GPU_SKY_MAX_SOURCES) continue;
        s->sky_src[k->first_source + k->nsources++] = (fs_gpu_sky_source){ .poly = (uint32_t)d->to, .door = (uint32_t)i };
    }
    s->nsky_src = ns > 0 ? ns : 1;
    free(first);
    free(first_dist);
    free(ok);
    free(scratch);
    return FS_OK;
}

/* ---- the C twins of trace.comp sky_sample / sky_pdf (double, same tables) ---- */

/* The first entry j in [0, n) of CDF c (stride 1 from e) with c[j] > x; n - 1 when none is. */
static uint32_t sky__search(const fs_gpu_sky_dist *e, uint32_t n, double x)
{
    uint32_t lo = 0, hi = n - 1;
    while (lo < hi) {
        uint32_t mid = (lo + hi) / 2;
        if (e[mid].c.x > x) hi = mid;
        else lo = mid + 1;
    }
    return lo;
}

bool fs_gpu_sky_sample(const fs_gpu_host_scene *s, uint32_t poly, double x1, double x2, double d[3], double *pdf)
{
    *pdf = 0.0;
    if (poly >= s->nskies || !s->skies[poly].sampled) return false;
    const fs_gpu_sky *k = &s->skies[poly];
    const fs_gpu_sky_dist *rows = &s->sky_dist[k->first_dist];
    uint32_t W = k->width, H = k->height;
    uint32_t j = sky__search(rows, H, x1);
    double c0 = j > 0 ? rows[j - 1].c.x : 0.0, pr = rows[j].c.y;
    double fv = pr > 0.0 ? fmin(fmax((x1 - c0) / pr, 0.0), 1.0) : 0.5;
    const fs_gpu_sky_dist *cells = &rows[H + (size_t)j * W];
    uint32_t i = sky__search(cells, W, x2);
    double a0 = i > 0 ? cells[i - 1].c.x : 0.0, pc = cells[i].c.x - a0;
    double fu = pc > 0.0 ? fmin(fmax((x2 - a0) / pc, 0.0), 1.0) : 0.5;
    double u = (i + fu) / W, v = (j + fv) / H;
    double st = sin(SKY__PI * v), dens = cells[i].c.y;
    if (!(st > 1e-6) || !(dens > 0.0)) return false;
    double phi = (0.5 - u) * 2.0 * SKY__PI, el = (0.5 - v) * SKY__PI;
    double rx = cos(el) * cos(phi), ry = cos(el) * sin(phi);
    double co = k->frame.x, si = k->frame.y; /* turned back by +rotation */
    d[0] = co * rx - si * ry;
    d[1] = si * rx + co * ry;
    d[2] = sin(el);
    *pdf = dens / (2.0 * SKY__PI * SKY__PI * st);
    return true;
}

double fs_gpu_sky_pdf(const fs_gpu_host_scene *s, uint32_t poly, const double d[3])
{
    if (poly >= s->nskies || !s->skies[poly].sampled) return 0.0;
    const fs_gpu_sky *k = &s->skies[poly];
    double len = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (!(len > 0.0)) return 0.0;
    double rx = k->frame.x * d[0] + k->frame.y * d[1], ry = k->frame.x * d[1] - k->frame.y * d[0];
    double st = sqrt(rx * rx + ry * ry) / len;
    if (!(st > 1e-6)) return 0.0;
    double phi = atan2(ry, rx), el = asin(fmax(-1.0, fmin(1.0, d[2] / len)));
    double u = 0.5 - phi / (2.0 * SKY__PI), v = 0.5 - el / SKY__PI;
    u -= floor(u);
    uint32_t W = k->width, H = k->height;
    uint32_t i = (uint32_t)fmin(u * W, W - 1.0), j = (uint32_t)fmin(fmax(v * H, 0.0), H - 1.0);
    double dens = s->sky_dist[k->first_dist + H + (size_t)j * W + i].c.y;
    return dens / (2.0 * SKY__PI * SKY__PI * st);
}
