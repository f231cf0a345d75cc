/* fs_texture.c - textures of the world: the mip chain (built once, here, for both tracers), facet
 * texture frames, mesh texture coordinates and the sampling arithmetic of the CPU side. The GPU
 * tracer (shaders/trace.comp, tex_sample) does the same steps in float32 on the same texels
 * (docs/shading.md "Textures"). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fs_world.h"

static double tex__dot(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
static void tex__cross(const double a[3], const double b[3], double o[3])
{
    double x = a[1] * b[2] - a[2] * b[1], y = a[2] * b[0] - a[0] * b[2], z = a[0] * b[1] - a[1] * b[0];
    o[0] = x;
    o[1] = y;
    o[2] = z;
}

static bool tex__grow(void **arr, int *cap, int n, size_t elem)
{
    if (n < *cap) return true;
    int nc = *cap ? 2 * *cap : 4;
    void *a = realloc(*arr, (size_t)nc * elem);
    if (!a) return false;
    *arr = a;
    *cap = nc;
    return true;
}

fs_status fs_world_add_texture(fs_world *w, const char *path, fs_tex_wrap wrap, int width, int height, float *rgb,
                               int *out_index, fs_error *err)
{
    if (!rgb || width < 1 || height < 1) {
        free(rgb);
        return fs_error_set(err, FS_ERR_VALUE, "texture %dx%d without pixels", width, height);
    }
    if (width > FS_TEX_MAX_SIDE || height > FS_TEX_MAX_SIDE || (size_t)width * (size_t)height > (size_t)FS_TEX_MAX_PIXELS) {
        free(rgb);
        return fs_error_set(err, FS_ERR_LIMIT, "texture %dx%d is over the limit (%d per side, %d texels)", width, height,
                            FS_TEX_MAX_SIDE, FS_TEX_MAX_PIXELS);
    }
    if (wrap != FS_TEX_REPEAT && wrap != FS_TEX_CLAMP) {
        free(rgb);
        return fs_error_set(err, FS_ERR_VALUE, "texture wrap %d, expected repeat (0) or clamp (1)", (int)wrap);
    }
    for (size_t i = 0; i < (size_t)width * (size_t)height * 3; i++)
        if (!(rgb[i] >= 0.0f) || isinf(rgb[i])) {
            free(rgb);
            return fs_error_set(err, FS_ERR_VALUE, "texture \"%s\": texel %zu is not a finite colour >= 0", path ? path : "",
                                i / 3);
        }
    if (!tex__grow((void **)&w->textures, &w->cap_textures, w->ntextures, sizeof *w->textures)) {
        free(rgb);
        return fs_error_set(err, FS_ERR_NOMEM, "out of memory growing textures");
    }
    fs_texture t;
    memset(&t, 0, sizeof t);
    snprintf(t.path, sizeof t.path, "%s", path ? path : "");
    t.wrap = wrap;
    t.width = width;
    t.height = height;
    size_t total = 0;
    int lw = width, lh = height, nl = 0;
    for (;;) {
        t.level_w[nl] = lw;
        t.level_h[nl] = lh;
        t.level_off[nl] = total;
        total += (size_t)lw * (size_t)lh;
        nl++;
        if ((lw == 1 && lh == 1) || nl == FS_TEX_MAX_LEVELS) break;
        lw = lw > 1 ? lw / 2 : 1;
        lh = lh > 1 ? lh / 2 : 1;
    }
    t.levels = nl;
    t.ntexels = total;
    t.texels = malloc(total * 4 * sizeof *t.texels);
    if (!t.texels) {
        free(rgb);
        return fs_error_set(err, FS_ERR_NOMEM, "out of memory for a %dx%d texture's mip chain", width, height);
    }
    for (size_t i = 0; i < (size_t)width * (size_t)height; i++) {
        for (int c = 0; c < 3; c++) t.texels[4 * i + c] = rgb[3 * i + c];
        t.texels[4 * i + 3] = 1.0f;
    }
    free(rgb);
    /* Level l + 1: the mean of the 2 x 2 block (2i..2i+1, 2j..2j+1) of level l, indices clamped to the
     * level, summed in double. */
    for (int l = 0; l + 1 < nl; l++) {
        const float *src = t.texels + 4 * t.level_off[l];
        float *dst = t.texels + 4 * t.level_off[l + 1];
        int sw = t.level_w[l], sh = t.level_h[l];
        for (int j = 0; j < t.level_h[l + 1]; j++)
            for (int i = 0; i < t.level_w[l + 1]; i++) {
                int i0 = 2 * i, i1 = 2 * i + 1 < sw ? 2 * i + 1 : sw - 1;
                int j0 = 2 * j, j1 = 2 * j + 1 < sh ? 2 * j + 1 : sh - 1;
                for (int c = 0; c < 4; c++) {
                    double s = (double)src[4 * ((size_t)j0 * sw + i0) + c] + src[4 * ((size_t)j0 * sw + i1) + c] +
                               src[4 * ((size_t)j1 * sw + i0) + c] + src[4 * ((size_t)j1 * sw + i1) + c];
                    dst[4 * ((size_t)j * t.level_w[l + 1] + i) + c] = (float)(0.25 * s);
                }
            }
    }
    /* the mean of the image itself (the last level is it only for power-of-two sides) */
    double m[3] = { 0, 0, 0 };
    for (size_t i = 0; i < (size_t)width * (size_t)height; i++)
        for (int c = 0; c < 3; c++) m[c] += t.texels[4 * i + c];
    for (int c = 0; c < 3; c++) t.mean[c] = (float)(m[c] / ((double)width * height));
    w->textures[w->ntextures] = t;
    if (out_index) *out_index = w->ntextures;
    w->ntextures++;
    return FS_OK;
}

int fs_world_find_texture(const fs_world *w, const char *path, fs_tex_wrap wrap)
{
    for (int i = 0; path && i < w->ntextures; i++)
        if (w->textures[i].wrap == wrap && strcmp(w->textures[i].path, path) == 0) return i;
    return -1;
}

fs_status fs_world_copy_textures(fs_world *dst, const fs_world *src, fs_error *err)
{
    for (int i = 0; i < src->ntextures; i++) {
        const fs_texture *s = &src->textures[i];
        if (!tex__grow((void **)&dst->textures, &dst->cap_textures, dst->ntextures, sizeof *dst->textures))
            return fs_error_set(err, FS_ERR_NOMEM, "out of memory growing textures");
        fs_texture t = *s;
        t.texels = malloc(s->ntexels * 4 * sizeof *t.texels);
        if (!t.texels) return fs_error_set(err, FS_ERR_NOMEM, "out of memory copying a texture");
        memcpy(t.texels, s->texels, s->ntexels * 4 * sizeof *t.texels);
        dst->textures[dst->ntextures++] = t;
    }
    return FS_OK;
}

fs_status fs_world_set_facet_uv(fs_world *w, int poly, int facet, const double origin[3], const double u[3],
                                const double v[3], fs_error *err)
{
    if (poly < 0 || poly >= w->npolytopes) return fs_error_set(err, FS_ERR_REFERENCE, "facet_uv: polytope %d out of range", poly);
    fs_polytope *p = &w->polytopes[poly];
    if (facet < 0 || facet >= p->nfacets)
        return fs_error_set(err, FS_ERR_REFERENCE, "facet_uv: facet %d out of range (0..%d)", facet, p->nfacets - 1);
    if (w->m != 3) return fs_error_set(err, FS_ERR_VALUE, "facet texture frames need manifold_dim 3");
    for (int k = 0; k < 3; k++)
        if (!isfinite(origin[k]) || !isfinite(u[k]) || !isfinite(v[k]))
            return fs_error_set(err, FS_ERR_VALUE, "facet_uv: origin, u and v must be finite");
    double uu = tex__dot(u, u), vv = tex__dot(v, v), c[3];
    if (!(uu > 1e-18) || !(vv > 1e-18)) return fs_error_set(err, FS_ERR_VALUE, "facet_uv: u and v must not be zero");
    tex__cross(u, v, c);
    double dens = fabs(tex__dot(c, p->facets[facet].normal)) / (uu * vv);
    if (!(dens * sqrt(uu * vv) > 1e-6))
        return fs_error_set(err, FS_ERR_VALUE, "facet_uv: u and v must span the facet's plane (they are parallel, or "
                                               "one is along the facet's normal)");
    int idx = p->facets[facet].uv_frame - 1;
    if (idx < 0) {
        if (!tex__grow((void **)&w->facet_uvs, &w->cap_facet_uvs, w->nfacet_uvs, sizeof *w->facet_uvs))
            return fs_error_set(err, FS_ERR_NOMEM, "out of memory growing facet_uvs");
        idx = w->nfacet_uvs++;
        p->facets[facet].uv_frame = idx + 1;
    }
    fs_facet_uv *f = &w->facet_uvs[idx];
    f->poly = poly;
    f->facet = facet;
    memcpy(f->origin, origin, sizeof f->origin);
    memcpy(f->u, u, sizeof f->u);
    memcpy(f->v, v, sizeof f->v);
    return FS_OK;
}

void fs_facet_uv_frame(const fs_world *w, int poly, int facet, double o[3], double a[3], double b[3], double *density)
{
    const fs_polytope *p = &w->polytopes[poly];
    const fs_facet *f = &p->facets[facet];
    if (f->uv_frame > 0 && f->uv_frame <= w->nfacet_uvs) {
        const fs_facet_uv *fu = &w->facet_uvs[f->uv_frame - 1];
        double uu = tex__dot(fu->u, fu->u), vv = tex__dot(fu->v, fu->v);
        for (int k = 0; k < 3; k++) {
            o[k] = fu->origin[k];
            a[k] = fu->u[k] / uu;
            b[k] = fu->v[k] / vv;
        }
    } else {
        const double *v0 = p->verts[f->verts[0]], *v1 = p->verts[f->verts[f->nverts > 1 ? 1 : 0]];
        double e[3] = { v1[0] - v0[0], v1[1] - v0[1], v1[2] - v0[2] };
        double len = sqrt(tex__dot(e, e));
        for (int k = 0; k < 3; k++) {
            o[k] = v0[k];
            a[k] = len > 0 ? e[k] / len : 0.0;
        }
        tex__cross(f->normal, a, b);
    }
    double c[3];
    tex__cross(a, b, c);
    *density = fabs(tex__dot(c, f->normal));
}

void fs_tri_uv(const fs_tri *t, const double x[3], double uv[2], double *density)
{
    double e1[3], e2[3], d[3], c[3];
    for (int k = 0; k < 3; k++) {
        e1[k] = t->v[1][k] - t->v[0][k];
        e2[k] = t->v[2][k] - t->v[0][k];
        d[k] = x[k] - t->v[0][k];
    }
    double d00 = tex__dot(e1, e1), d01 = tex__dot(e1, e2), d11 = tex__dot(e2, e2);
    double d20 = tex__dot(d, e1), d21 = tex__dot(d, e2);
    double den = d00 * d11 - d01 * d01;
    double b1 = den != 0 ? (d11 * d20 - d01 * d21) / den : 0.0, b2 = den != 0 ? (d00 * d21 - d01 * d20) / den : 0.0;
    double du1 = t->uv[1][0] - t->uv[0][0], dv1 = t->uv[1][1] - t->uv[0][1];
    double du2 = t->uv[2][0] - t->uv[0][0], dv2 = t->uv[2][1] - t->uv[0][1];
    uv[0] = t->uv[0][0] + b1 * du1 + b2 * du2;
    uv[1] = t->uv[0][1] + b1 * dv1 + b2 * dv2;
    tex__cross(e1, e2, c);
    double area = sqrt(tex__dot(c, c));
    *density = area > 0 ? fabs(du1 * dv2 - du2 * dv1) / area : 0.0;
}

double fs_texture_level(const fs_texture *t, double cone, double density, double cos_abs)
{
    double foot = cone * sqrt((double)t->width * (double)t->height * density) / fmax(cos_abs, 1e-4);
    if (!(foot > 0.0)) return 0.0;
    double l = log2(foot);
    double top = (double)(t->levels - 1);
    return l < 0.0 ? 0.0 : (l > top ? top : l);
}

static void tex__bilinear(const fs_texture *t, int l, double u, double v, double out[3])
{
    int W = t->level_w[l], H = t->level_h[l];
    if (t->wrap == FS_TEX_REPEAT) {
        u -= floor(u);
        v -= floor(v);
    } else {
        u = u < 0 ? 0 : (u > 1 ? 1 : u);
        v = v < 0 ? 0 : (v > 1 ? 1 : v);
    }
    double x = u * W - 0.5, y = v * H - 0.5;
    double x0 = floor(x), y0 = floor(y), fx = x - x0, fy = y - y0;
    int i0 = (int)x0, j0 = (int)y0, i1 = i0 + 1, j1 = j0 + 1;
    if (t->wrap == FS_TEX_REPEAT) {
        i0 = (i0 % W + W) % W;
        i1 = (i1 % W + W) % W;
        j0 = (j0 % H + H) % H;
        j1 = (j1 % H + H) % H;
    } else {
        i0 = i0 < 0 ? 0 : (i0 >= W ? W - 1 : i0);
        i1 = i1 < 0 ? 0 : (i1 >= W ? W - 1 : i1);
        j0 = j0 < 0 ? 0 : (j0 >= H ? H - 1 : j0);
        j1 = j1 < 0 ? 0 : (j1 >= H ? H - 1 : j1);
    }
    const float *b = t->texels + 4 * t->level_off[l];
    const float *a00 = b + 4 * ((size_t)j0 * W + i0), *a10 = b + 4 * ((size_t)j0 * W + i1);
    const float *a01 = b + 4 * ((size_t)j1 * W + i0), *a11 = b + 4 * ((size_t)j1 * W + i1);
    for (int c = 0; c < 3; c++) {
        double top = a00[c] + (a10[c] - a00[c]) * fx, bot = a01[c] + (a11[c] - a01[c]) * fx;
        out[c] = top + (bot - top) * fy;
    }
}

void fs_texture_sample(const fs_texture *t, double u, double v, double level, float rgb[3])
{
    if (!isfinite(u) || !isfinite(v)) u = v = 0.0;
    if (!(level > 0.0)) level = 0.0;
    if (level > t->levels - 1) level = t->levels - 1;
    int l0 = (int)floor(level), l1 = l0 + 1 < t->levels ? l0 + 1 : l0;
    double f = level - l0, c0[3], c1[3];
    tex__bilinear(t, l0, u, v, c0);
    tex__bilinear(t, l1, u, v, c1);
    for (int c = 0; c < 3; c++) rgb[c] = (float)(c0[c] + (c1[c] - c0[c]) * f);
}
