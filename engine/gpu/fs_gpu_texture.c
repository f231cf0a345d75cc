/* fs_gpu_texture.c - the world's textures as GPU arrays (docs/shading.md "Textures"): every mip
 * chain the world built (engine/world/fs_texture.c) copied texel for texel into one buffer, a level
 * table, the texture frame of every facet and the texture coordinates of every stored triangle (in
 * the BVH's order, so after fs_gpu_bvh_scene_build). shaders/trace.comp tex_color reads them as
 * fs_texture_sample / fs_facet_uv_frame / fs_tri_uv do on the CPU. Without a textured material
 * the arrays are one zero element each and FS_GPU_FEAT_TEXTURE stays off. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fs_gpu_local.h"

fs_status fs_gpu_texture_build(const fs_world *w, fs_gpu_host_scene *s, fs_error *err)
{
    bool used = false;
    for (int i = 0; i < w->nmaterials; i++) used = used || (w->materials[i].texture > 0 && w->materials[i].texture <= w->ntextures);
    size_t texels = 0, levels = 0;
    for (int i = 0; used && i < w->ntextures; i++) {
        texels += w->textures[i].ntexels;
        levels += (size_t)w->textures[i].levels;
    }
    if (texels > (size_t)1 << 27) return fs_error_set(err, FS_ERR_LIMIT, "textures of %zu texels in all (at most 2^27)", texels);
    uint32_t nf = used ? s->nfacets : 0, nt = used ? s->ntris : 0;
    s->tex_levels = calloc(levels + 1, sizeof *s->tex_levels);
    s->tex_texels = calloc(texels + 1, sizeof *s->tex_texels); /* + 1: never an empty buffer */
    s->facet_uvs = calloc((size_t)nf + 1, sizeof *s->facet_uvs);
    s->tri_uvs = calloc((size_t)nt + 1, sizeof *s->tri_uvs);
    uint32_t *first_level = calloc((size_t)w->ntextures + 1, sizeof *first_level);
    if (!s->tex_levels || !s->tex_texels || !s->facet_uvs || !s->tri_uvs || !first_level) {
        free(first_level);
        return fs_error_set(err, FS_ERR_NOMEM, "out of memory (textures)");
    }
    s->ntex_levels = (uint32_t)levels + 1;
    s->ntex_texels = (uint32_t)texels + 1;
    s->nfacet_uvs = nf + 1;
    s->ntri_uvs = nt + 1;
    if (!used) {
        free(first_level);
        return FS_OK;
    }

    size_t at = 0, lv = 0;
    for (int i = 0; i < w->ntextures; i++) {
        const fs_texture *t = &w->textures[i];
        first_level[i] = (uint32_t)lv;
        for (int l = 0; l < t->levels; l++) {
            s->tex_levels[lv + (size_t)l] = (fs_gpu_tex_level){
                .first_texel = (uint32_t)(at + t->level_off[l]), .width = (uint32_t)t->level_w[l], .height = (uint32_t)t->level_h[l], .info = l == 0 ? (uint32_t)t->levels | (t->wrap == FS_TEX_CLAMP ? FS_GPU_TEX_WRAP_CLAMP : FS_GPU_TEX_WRAP_REPEAT) << 8 : 0
            };
        }
        memcpy(s->tex_texels + at, t->texels, t->ntexels * sizeof *s->tex_texels);
        at += t->ntexels;
        lv += (size_t)t->levels;
    }
    for (int i = 0; i < w->nmaterials; i++) {
        int k = w->materials[i].texture;
        if (k > 0 && k <= w->ntextures) s->materials[i].optics.z = (float)(first_level[k - 1] + 1);
    }
    free(first_level);
    /* facets in the order fs_gpu_host_scene_build lays them out: polytope by polytope */
    uint32_t fi = 0;
    for (int p = 0; p < w->npolytopes; p++)
        for (int f = 0; f < w->polytopes[p].nfacets; f++, fi++) {
            double o[3], a[3], b[3], dens;
            fs_facet_uv_frame(w, p, f, o, a, b, &dens);
            s->facet_uvs[fi] = (fs_gpu_facet_uv){ .origin = { (float)o[0], (float)o[1], (float)o[2], (float)dens },
                                                  .a = { (float)a[0], (float)a[1], (float)a[2], 0 },
                                                  .b = { (float)b[0], (float)b[1], (float)b[2], 0 } };
        }
    /* stored triangle j is world triangle tri_src[j] (of the mesh's first use; instances share its
     * texture coordinates, fs_gpu_bvh.c only instances meshes whose coordinates agree) */
    for (uint32_t j = 0; j < s->ntris; j++) {
        const fs_tri *t = &w->tris[s->tri_src ? s->tri_src[j] : j];
        double e1[3], e2[3], c[3];
        for (int k = 0; k < 3; k++) {
            e1[k] = t->v[1][k] - t->v[0][k];
            e2[k] = t->v[2][k] - t->v[0][k];
        }
        c[0] = e1[1] * e2[2] - e1[2] * e2[1];
        c[1] = e1[2] * e2[0] - e1[0] * e2[2];
        c[2] = e1[0] * e2[1] - e1[1] * e2[0];
        double area = sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
        double du1 = t->uv[1][0] - t->uv[0][0], dv1 = t->uv[1][1] - t->uv[0][1];
        double du2 = t->uv[2][0] - t->uv[0][0], dv2 = t->uv[2][1] - t->uv[0][1];
        double dens = area > 0 ? fabs(du1 * dv2 - du2 * dv1) / area : 0.0;
        s->tri_uvs[j] = (fs_gpu_tri_uv){ .uv01 = { (float)t->uv[0][0], (float)t->uv[0][1], (float)t->uv[1][0], (float)t->uv[1][1] },
                                         .uv2 = { (float)t->uv[2][0], (float)t->uv[2][1], (float)dens, 0 } };
    }
    s->features |= FS_GPU_FEAT_TEXTURE;
    return FS_OK;
}
