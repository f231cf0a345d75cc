/* harden_exr_make.c - see harden_exr_make.h. */
#include "harden_exr_make.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <openexr.h>

float harden_exr_expect(char chan, int x, int y)
{
    switch (chan) {
    case 'R': return (float)(x + 1) / 8.0f;
    case 'G': return (float)(y + 1) / 8.0f;
    case 'B': return 0.25f;
    case 'A': return 1.0f;
    case 'Z': return 7.0f;
    default: return 0.5f;
    }
}

static int cmp_char(const void *a, const void *b) { return *(const char *)a - *(const char *)b; }

int harden_exr_make(const char *path, int w, int h, const char *chans, bool half, bool tiled, bool zip)
{
    char sorted[8];
    int nc = (int)strlen(chans);
    if (nc < 1 || nc > 6) return 1;
    memcpy(sorted, chans, (size_t)nc);
    sorted[nc] = 0;
    qsort(sorted, (size_t)nc, 1, cmp_char); /* EXR channel lists are sorted by name */
    float *planes = malloc(sizeof(float) * (size_t)w * (size_t)h * (size_t)nc);
    if (!planes) return 1;
    for (int c = 0; c < nc; c++)
        for (int y = 0; y < h; y++)
            for (int x = 0; x < w; x++) planes[((size_t)c * h + y) * w + x] = harden_exr_expect(sorted[c], x, y);
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    exr_context_t ctx = NULL;
    int part = 0, rc = 1;
    exr_encode_pipeline_t enc;
    int live = 0;
    if (exr_start_write(&ctx, path, EXR_WRITE_FILE_DIRECTLY, &init)) goto done;
    if (exr_add_part(ctx, "img", tiled ? EXR_STORAGE_TILED : EXR_STORAGE_SCANLINE, &part)) goto done;
    if (exr_initialize_required_attr_simple(ctx, part, w, h, zip ? EXR_COMPRESSION_ZIP : EXR_COMPRESSION_NONE)) goto done;
    if (tiled && exr_set_tile_descriptor(ctx, part, 4, 4, EXR_TILE_ONE_LEVEL, EXR_TILE_ROUND_DOWN)) goto done;
    for (int c = 0; c < nc; c++) {
        char nm[2] = { sorted[c], 0 };
        if (exr_add_channel(ctx, part, nm, half ? EXR_PIXEL_HALF : EXR_PIXEL_FLOAT, EXR_PERCEPTUALLY_LOGARITHMIC, 1, 1))
            goto done;
    }
    if (exr_write_header(ctx)) goto done;
    int ntx = tiled ? (w + 3) / 4 : 1, nty = 1;
    int32_t spc = 1;
    if (tiled) nty = (h + 3) / 4;
    else if (exr_get_scanlines_per_chunk(ctx, part, &spc)) goto done;
    int nchunks = tiled ? ntx * nty : (h + spc - 1) / spc;
    for (int k = 0; k < nchunks; k++) {
        exr_chunk_info_t ci;
        if (tiled ? exr_write_tile_chunk_info(ctx, part, k % ntx, k / ntx, 0, 0, &ci)
                  : exr_write_scanline_chunk_info(ctx, part, k * spc, &ci))
            goto done;
        if (!live) {
            if (exr_encoding_initialize(ctx, part, &ci, &enc)) goto done;
            live = 1;
        } else if (exr_encoding_update(ctx, part, &ci, &enc)) goto done;
        for (int c = 0; c < enc.channel_count; c++) {
            exr_coding_channel_info_t *ch = &enc.channels[c];
            int pc = (int)(strchr(sorted, ch->channel_name[0]) - sorted);
            /* tiles: OpenEXRCore 3.1's start_x / start_y are tile indices */
            int x0 = tiled ? (k % ntx) * 4 : 0, y0 = tiled ? (k / ntx) * 4 : ci.start_y;
            ch->encode_from_ptr = (const uint8_t *)(planes + ((size_t)pc * h + y0) * w + x0);
            ch->user_pixel_stride = (int32_t)sizeof(float);
            ch->user_line_stride = (int32_t)sizeof(float) * w;
            ch->user_data_type = EXR_PIXEL_FLOAT;
            ch->user_bytes_per_element = (int16_t)sizeof(float);
        }
        if (k == 0 && exr_encoding_choose_default_routines(ctx, part, &enc)) goto done;
        if (exr_encoding_run(ctx, part, &enc)) goto done;
    }
    rc = 0;
done:
    if (live) exr_encoding_destroy(ctx, &enc);
    if (ctx && exr_finish(&ctx) && rc == 0) rc = 1;
    free(planes);
    return rc;
}
