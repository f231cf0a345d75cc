/* fs_gpu_sky.c - the world's HDR skies as GPU arrays: one fs_gpu_sky per polytope (rotation,
 * intensity, open facets, where its map starts) and every map once, as vec4 texels in one buffer
 * (lavapipe has no descriptor indexing, so no array of images). shaders/trace.comp sky_radiance reads
 * them as fs_sky_radiance does on the CPU. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fs_gpu_local.h"

fs_status fs_gpu_sky_build(const fs_world *w, fs_gpu_host_scene *s, fs_error *err)
{
    size_t total = 0;
    for (int i = 0; i < w->nskies; i++) total += (size_t)w->skies[i].width * (size_t)w->skies[i].height;
    if (total > (size_t)1 << 28) return fs_error_set(err, FS_ERR_LIMIT, "sky maps of %zu texels in all (at most 2^28)", total);
    uint32_t *first = calloc((size_t)w->nskies + 1, sizeof *first);
    s->skies = calloc((size_t)w->npolytopes + 1, sizeof *s->skies);
    s->sky_texels = calloc(total + 1, sizeof *s->sky_texels); /* + 1: never an empty buffer */
    if (!first || !s->skies || !s->sky_texels) {
        free(first);
        return fs_error_set(err, FS_ERR_NOMEM, "out of memory (sky maps)");
    }
    size_t at = 0;
    for (int i = 0; i < w->nskies; i++) {
        const fs_sky *k = &w->skies[i];
        first[i] = (uint32_t)at;
        for (size_t t = 0; t < (size_t)k->width * (size_t)k->height; t++, at++)
            s->sky_texels[at] = (fs_gpu_vec4){ k->rgb[3 * t], k->rgb[3 * t + 1], k->rgb[3 * t + 2], 0.0f };
    }
    s->nsky_texels = (uint32_t)total;
    for (int i = 0; i < w->npolytopes; i++) {
        const fs_polytope *p = &w->polytopes[i];
        if (p->sky < 0 || p->sky >= w->nskies) continue;
        const fs_sky *k = &w->skies[p->sky];
        double a = p->sky_rotation_deg * 3.14159265358979323846 / 180.0;
        s->skies[i] = (fs_gpu_sky){ .frame = { (float)cos(a), (float)sin(a), p->sky_intensity, 0.0f },
                                    .first_texel = first[p->sky],
                                    .width = (uint32_t)k->width,
                                    .height = (uint32_t)k->height,
                                    .open_mask = p->sky_open };
        s->features |= FS_GPU_FEAT_SKY;
    }
    s->nskies = (uint32_t)w->npolytopes;
    free(first);
    return FS_OK;
}
