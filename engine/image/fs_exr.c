/* fs_exr.c - OpenEXR read and write of linear RGB through OpenEXRCore (C API).
 * OpenEXRCore 3.1.5 decodes HALF channels wrongly into one interleaved float buffer (they come back
 * reversed), so the reader decodes each channel into its own plane and interleaves afterwards.
 */
#include "fs_exr.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <openexr.h>

#include "fs_io.h"

enum { EXR_MAX_SIDE = 16384 };

/* The library reports through a callback: keep the last message for our own error text. */
typedef struct exr_msgbuf {
    char msg[512];
} exr_msgbuf;

static void exr__on_error(exr_const_context_t ctxt, exr_result_t code, const char *msg)
{
    void *ud = NULL;
    if (ctxt && exr_get_user_data(ctxt, &ud) == EXR_ERR_SUCCESS && ud) {
        exr_msgbuf *b = ud;
        snprintf(b->msg, sizeof b->msg, "%s", msg ? msg : exr_get_default_error_message(code));
    }
}

static const char *exr__why(const exr_msgbuf *b, exr_result_t rv)
{
    return b->msg[0] ? b->msg : exr_get_default_error_message(rv);
}

static fs_status exr__status(exr_result_t rv)
{
    switch (rv) {
    case EXR_ERR_OUT_OF_MEMORY: return FS_ERR_NOMEM;
    case EXR_ERR_FILE_ACCESS:
    case EXR_ERR_READ_IO:
    case EXR_ERR_WRITE_IO: return FS_ERR_IO;
    case EXR_ERR_FEATURE_NOT_IMPLEMENTED: return FS_ERR_SCHEMA;
    default: return FS_ERR_SYNTAX;
    }
}

static void exr__init(exr_context_initializer_t *init, exr_msgbuf *buf)
{
    exr_context_initializer_t d = EXR_DEFAULT_CONTEXT_INITIALIZER;
    *init = d;
    init->error_handler_fn = exr__on_error;
    init->user_data = buf;
    buf->msg[0] = 0;
}

static void exr__set_file(fs_error *err, const char *path)
{
    if (err) {
        memset(err, 0, sizeof *err);
        snprintf(err->file, sizeof err->file, "%s", path ? path : "");
    }
}

/* ---------------------------------------------------------------- write */

#define EXR_TRY(call, what)                                                                                \
    do {                                                                                                   \
        exr_result_t rv_ = (call);                                                                         \
        if (rv_ != EXR_ERR_SUCCESS) {                                                                      \
            st = fs_error_set(err, exr__status(rv_) == FS_ERR_SYNTAX ? FS_ERR_IO : exr__status(rv_),       \
                              "%s: %s (%s)", what, exr__why(&mb, rv_), exr_get_error_code_as_string(rv_)); \
            goto done;                                                                                     \
        }                                                                                                  \
    } while (0)

static fs_status exr__write(const char *tmp, int w, int h, const float *rgb, fs_exr_pixel type, fs_error *err)
{
    fs_status st = FS_OK;
    exr_msgbuf mb;
    exr_context_initializer_t init;
    exr__init(&init, &mb);
    exr_context_t ctx = NULL;
    exr_encode_pipeline_t enc;
    int enc_live = 0, part = 0;
    exr_pixel_type_t pt = type == FS_EXR_HALF ? EXR_PIXEL_HALF : EXR_PIXEL_FLOAT;

    EXR_TRY(exr_start_write(&ctx, tmp, EXR_WRITE_FILE_DIRECTLY, &init), "cannot create");
    EXR_TRY(exr_add_part(ctx, "rgb", EXR_STORAGE_SCANLINE, &part), "exr_add_part");
    EXR_TRY(exr_initialize_required_attr_simple(ctx, part, w, h, EXR_COMPRESSION_ZIP), "exr header");
    /* Channels are stored sorted by name; the encoder's channel list comes in that order. */
    EXR_TRY(exr_add_channel(ctx, part, "B", pt, EXR_PERCEPTUALLY_LOGARITHMIC, 1, 1), "exr_add_channel B");
    EXR_TRY(exr_add_channel(ctx, part, "G", pt, EXR_PERCEPTUALLY_LOGARITHMIC, 1, 1), "exr_add_channel G");
    EXR_TRY(exr_add_channel(ctx, part, "R", pt, EXR_PERCEPTUALLY_LOGARITHMIC, 1, 1), "exr_add_channel R");
    EXR_TRY(exr_write_header(ctx), "cannot write the header");

    int32_t spc = 1;
    EXR_TRY(exr_get_scanlines_per_chunk(ctx, part, &spc), "exr_get_scanlines_per_chunk");
    for (int y = 0; y < h; y += spc) {
        exr_chunk_info_t ci;
        EXR_TRY(exr_write_scanline_chunk_info(ctx, part, y, &ci), "exr_write_scanline_chunk_info");
        if (!enc_live) {
            EXR_TRY(exr_encoding_initialize(ctx, part, &ci, &enc), "exr_encoding_initialize");
            enc_live = 1;
        } else {
            EXR_TRY(exr_encoding_update(ctx, part, &ci, &enc), "exr_encoding_update");
        }
        for (int c = 0; c < enc.channel_count; c++) {
            exr_coding_channel_info_t *ch = &enc.channels[c];
            int k = ch->channel_name[0] == 'R' ? 0 : ch->channel_name[0] == 'G' ? 1
                                                                                : 2;
            ch->encode_from_ptr = (const uint8_t *)(rgb + ((size_t)(ci.start_y) * (size_t)w) * 3 + k);
            ch->user_pixel_stride = 3 * (int32_t)sizeof(float);
            ch->user_line_stride = 3 * (int32_t)sizeof(float) * w;
            ch->user_data_type = EXR_PIXEL_FLOAT;
            ch->user_bytes_per_element = (int16_t)sizeof(float);
        }
        if (y == 0) EXR_TRY(exr_encoding_choose_default_routines(ctx, part, &enc), "exr_encoding_choose_default_routines");
        EXR_TRY(exr_encoding_run(ctx, part, &enc), "cannot encode / write pixels");
    }
done:
    if (enc_live) exr_encoding_destroy(ctx, &enc);
    if (ctx) {
        exr_result_t rv = exr_finish(&ctx);
        if (rv != EXR_ERR_SUCCESS && st == FS_OK)
            st = fs_error_set(err, FS_ERR_IO, "cannot finish writing: %s", exr__why(&mb, rv));
    }
    return st;
}

fs_status fs_exr_write_rgb_as(const char *path, int w, int h, const float *rgb, fs_exr_pixel type, fs_error *err)
{
    exr__set_file(err, path);
    if (!path) return fs_error_set(err, FS_ERR_IO, "path is NULL");
    if (w < 1 || h < 1 || !rgb)
        return fs_error_set(err, FS_ERR_VALUE, "expected a w x h >= 1 x 1 image with pixels, found %d x %d%s", w, h,
                            rgb ? "" : " and no pixels");
    if (w > EXR_MAX_SIDE || h > EXR_MAX_SIDE)
        return fs_error_set(err, FS_ERR_LIMIT, "%d x %d, at most %d per side", w, h, EXR_MAX_SIDE);
    if (type != FS_EXR_FLOAT && type != FS_EXR_HALF)
        return fs_error_set(err, FS_ERR_VALUE, "pixel type %d, expected FS_EXR_FLOAT or FS_EXR_HALF", (int)type);

    size_t len = strlen(path);
    char *tmp = malloc(len + 32);
    if (!tmp) return fs_error_set(err, FS_ERR_NOMEM, "out of memory");
    snprintf(tmp, len + 32, "%s.%ld.tmp", path, (long)getpid());
    fs_status st = exr__write(tmp, w, h, rgb, type, err);
    if (st == FS_OK && rename(tmp, path) != 0)
        st = fs_error_set(err, FS_ERR_IO, "cannot rename %s into place: %s", tmp, strerror(errno));
    if (st != FS_OK) remove(tmp);
    free(tmp);
    return st;
}

fs_status fs_exr_write_rgb(const char *path, int w, int h, const float *rgb, fs_error *err)
{
    return fs_exr_write_rgb_as(path, w, h, rgb, FS_EXR_FLOAT, err);
}

/* ---------------------------------------------------------------- read */

#undef EXR_TRY
#define EXR_TRY(call, what)                                                                   \
    do {                                                                                      \
        exr_result_t rv_ = (call);                                                            \
        if (rv_ != EXR_ERR_SUCCESS) {                                                         \
            st = fs_error_set(err, exr__status(rv_), "%s: %s (%s)", what, exr__why(&mb, rv_), \
                              exr_get_error_code_as_string(rv_));                             \
            goto done;                                                                        \
        }                                                                                     \
    } while (0)

/* Decode one chunk. Every channel of the chunk gets a decode target of its own in `scratch` (a
 * channel left without one is what OpenEXRCore 3.1.5's 4-channel HALF fast path writes through: a
 * NULL target for a skipped alpha or Z channel crashed here), then R, G, B (or Y) are copied into
 * rgb. *scratch grows to the largest chunk seen; a chunk holds at most a tile or a few scanlines. */
static exr_result_t exr__decode_chunk(exr_context_t ctx, const exr_chunk_info_t *ci, exr_decode_pipeline_t *dec,
                                      int *dec_live, float **scratch, size_t *scratch_cap, const char *const names[4],
                                      int use_rgb, float *rgb, int cx, int cy, int w, int h)
{
    exr_result_t rv;
    if (!*dec_live) {
        rv = exr_decoding_initialize(ctx, 0, ci, dec);
        if (rv != EXR_ERR_SUCCESS) return rv;
        *dec_live = 1;
    } else {
        rv = exr_decoding_update(ctx, 0, ci, dec);
        if (rv != EXR_ERR_SUCCESS) return rv;
    }
    size_t need = 0;
    for (int c = 0; c < dec->channel_count; c++) {
        const exr_coding_channel_info_t *ch = &dec->channels[c];
        if (ch->width < 0 || ch->height < 0) return EXR_ERR_CORRUPT_CHUNK;
        need += (size_t)ch->width * (size_t)ch->height;
    }
    if (need == 0) need = 1;
    if (need > *scratch_cap) {
        float *ns = realloc(*scratch, need * sizeof(float));
        if (!ns) return EXR_ERR_OUT_OF_MEMORY;
        *scratch = ns;
        *scratch_cap = need;
    }
    int src[4] = { -1, -1, -1, -1 };
    size_t off[4] = { 0, 0, 0, 0 }, at = 0;
    for (int c = 0; c < dec->channel_count; c++) {
        exr_coding_channel_info_t *ch = &dec->channels[c];
        ch->decode_to_ptr = (uint8_t *)(*scratch + at);
        ch->user_pixel_stride = (int32_t)sizeof(float);
        ch->user_line_stride = (int32_t)sizeof(float) * ch->width;
        ch->user_data_type = EXR_PIXEL_FLOAT;
        ch->user_bytes_per_element = (int16_t)sizeof(float);
        for (int k = 0; k < 4; k++)
            if (strcmp(ch->channel_name, names[k]) == 0) {
                src[k] = c;
                off[k] = at;
            }
        at += (size_t)ch->width * (size_t)ch->height;
    }
    rv = exr_decoding_choose_default_routines(ctx, 0, dec);
    if (rv != EXR_ERR_SUCCESS) return rv;
    rv = exr_decoding_run(ctx, 0, dec);
    if (rv != EXR_ERR_SUCCESS) return rv;
    /* R, G, B (or Y) are full resolution (checked before decoding): the chunk's pixel grid. (cx, cy) is
     * the chunk's corner in the data window, from the caller: OpenEXRCore 3.1 gives a tile's
     * start_x / start_y as tile indices, not pixels. */
    int cw = ci->width, chh = ci->height;
    if (cx < 0 || cy < 0 || cw < 0 || chh < 0 || cx > w - cw || cy > h - chh) return EXR_ERR_CORRUPT_CHUNK;
    for (int k = 0; k < 4; k++) {
        if (use_rgb ? k == 3 : k != 3) continue;
        int c = src[k];
        if (c < 0 || dec->channels[c].width != cw || dec->channels[c].height != chh) return EXR_ERR_CORRUPT_CHUNK;
        const float *pl = *scratch + off[k];
        for (int y = 0; y < chh; y++)
            for (int x = 0; x < cw; x++) {
                float v = pl[(size_t)y * (size_t)cw + (size_t)x];
                float *px = rgb + (((size_t)(cy + y) * (size_t)w) + (size_t)(cx + x)) * 3;
                if (k == 3) px[0] = px[1] = px[2] = v;
                else px[k] = v;
            }
    }
    return EXR_ERR_SUCCESS;
}

fs_status fs_exr_read_rgb(const char *path, int *w_out, int *h_out, float **rgb_out, fs_error *err)
{
    exr__set_file(err, path);
    if (w_out) *w_out = 0;
    if (h_out) *h_out = 0;
    if (rgb_out) *rgb_out = NULL;
    if (!path || !w_out || !h_out || !rgb_out) return fs_error_set(err, FS_ERR_INTERNAL, "fs_exr_read_rgb: NULL argument");

    fs_status st = FS_OK;
    exr_msgbuf mb;
    exr_context_initializer_t init;
    exr__init(&init, &mb);
    init.flags |= EXR_CONTEXT_FLAG_DISABLE_CHUNK_RECONSTRUCTION; /* a damaged file is an error, not a guess */
    exr_context_t ctx = NULL;
    exr_decode_pipeline_t dec;
    int dec_live = 0;
    float *scratch = NULL; /* one chunk, every channel */
    size_t scratch_cap = 0;
    static const char *const names[4] = { "R", "G", "B", "Y" };
    float *rgb = NULL;
    int w = 0, h = 0;

    /* a clear FS_ERR_IO before the library's own wording; a regular file of bounded size only */
    if ((st = fs_io_check_input(path, FS_EXR_MAX_FILE_BYTES, "the EXR file", NULL, err))) return st;
    FILE *probe = fopen(path, "rb");
    if (!probe) return fs_error_set(err, FS_ERR_IO, "cannot open: %s", strerror(errno));
    fclose(probe);

    EXR_TRY(exr_start_read(&ctx, path, &init), "not a readable OpenEXR file");
    exr_storage_t storage;
    EXR_TRY(exr_get_storage(ctx, 0, &storage), "exr_get_storage");
    if (storage != EXR_STORAGE_SCANLINE && storage != EXR_STORAGE_TILED) {
        st = fs_error_set(err, FS_ERR_SCHEMA, "storage type %d (deep data), expected scanline or tiled", (int)storage);
        goto done;
    }
    exr_compression_t comp;
    EXR_TRY(exr_get_compression(ctx, 0, &comp), "exr_get_compression");
    if (comp == EXR_COMPRESSION_DWAA || comp == EXR_COMPRESSION_DWAB) {
        /* OpenEXRCore 3.1 has no DWA decoder (EXR_ERR_FEATURE_NOT_IMPLEMENTED at the first chunk) */
        st = fs_error_set(err, FS_ERR_SCHEMA, "%s compression, which OpenEXRCore 3.1 cannot decode; expected NONE, RLE, "
                                              "ZIP(S), PIZ, PXR24 or B44(A) (re-encode with content/tools/exr_resave_sky.c)",
                          comp == EXR_COMPRESSION_DWAA ? "DWAA" : "DWAB");
        goto done;
    }
    exr_attr_box2i_t dw;
    EXR_TRY(exr_get_data_window(ctx, 0, &dw), "exr_get_data_window");
    long long lw = (long long)dw.max.x - dw.min.x + 1, lh = (long long)dw.max.y - dw.min.y + 1;
    if (lw < 1 || lh < 1 || lw > EXR_MAX_SIDE || lh > EXR_MAX_SIDE) {
        st = fs_error_set(err, FS_ERR_LIMIT, "data window %lld x %lld, expected 1..%d per side", lw, lh, EXR_MAX_SIDE);
        goto done;
    }
    if (lw * lh > FS_EXR_MAX_READ_PIXELS) {
        /* a few bytes of compressed header can declare gigabytes of pixels: bound before allocating */
        st = fs_error_set(err, FS_ERR_LIMIT, "data window %lld x %lld = %lld pixels, over FS_EXR_MAX_READ_PIXELS (%d)",
                          lw, lh, lw * lh, FS_EXR_MAX_READ_PIXELS);
        goto done;
    }
    w = (int)lw;
    h = (int)lh;

    const exr_attr_chlist_t *chl = NULL;
    EXR_TRY(exr_get_channels(ctx, 0, &chl), "exr_get_channels");
    int have[4] = { 0, 0, 0, 0 };
    for (int c = 0; c < chl->num_channels; c++) {
        const exr_attr_chlist_entry_t *e = &chl->entries[c];
        for (int k = 0; k < 4; k++) {
            if (strcmp(e->name.str, names[k]) != 0) continue;
            if (e->pixel_type != EXR_PIXEL_HALF && e->pixel_type != EXR_PIXEL_FLOAT) {
                st = fs_error_set(err, FS_ERR_SCHEMA, "channel %s has pixel type %d, expected HALF or FLOAT", names[k],
                                  (int)e->pixel_type);
                goto done;
            }
            if (e->x_sampling != 1 || e->y_sampling != 1) {
                st = fs_error_set(err, FS_ERR_SCHEMA, "channel %s is subsampled %d x %d, expected 1 x 1", names[k],
                                  e->x_sampling, e->y_sampling);
                goto done;
            }
            have[k] = 1;
        }
    }
    int use_rgb = have[0] && have[1] && have[2];
    if (!use_rgb && !have[3]) {
        st = fs_error_set(err, FS_ERR_SCHEMA, "expected channels R, G, B (or Y), found %d channel(s) without them",
                          chl->num_channels);
        goto done;
    }
    size_t npix = (size_t)w * (size_t)h;
    rgb = calloc(npix * 3, sizeof(float));
    if (!rgb) {
        st = fs_error_set(err, FS_ERR_NOMEM, "out of memory for %d x %d pixels", w, h);
        goto done;
    }

    if (storage == EXR_STORAGE_SCANLINE) {
        int32_t spc = 1;
        EXR_TRY(exr_get_scanlines_per_chunk(ctx, 0, &spc), "exr_get_scanlines_per_chunk");
        for (long long y = dw.min.y; y <= dw.max.y; y += spc) {
            exr_chunk_info_t ci;
            EXR_TRY(exr_read_scanline_chunk_info(ctx, 0, (int)y, &ci), "corrupt scanline chunk");
            EXR_TRY(exr__decode_chunk(ctx, &ci, &dec, &dec_live, &scratch, &scratch_cap, names, use_rgb, rgb, 0,
                                      (int)(y - dw.min.y), w, h),
                    "cannot decode pixels");
        }
    } else {
        uint32_t tx = 0, ty = 0;
        exr_tile_level_mode_t lm;
        exr_tile_round_mode_t rm;
        EXR_TRY(exr_get_tile_descriptor(ctx, 0, &tx, &ty, &lm, &rm), "exr_get_tile_descriptor");
        if (tx == 0 || ty == 0) {
            st = fs_error_set(err, FS_ERR_SYNTAX, "tile size %u x %u", tx, ty);
            goto done;
        }
        int ntx = (int)((w + tx - 1) / tx), nty = (int)((h + ty - 1) / ty);
        for (int j = 0; j < nty; j++)
            for (int i = 0; i < ntx; i++) {
                exr_chunk_info_t ci;
                EXR_TRY(exr_read_tile_chunk_info(ctx, 0, i, j, 0, 0, &ci), "corrupt tile chunk");
                EXR_TRY(exr__decode_chunk(ctx, &ci, &dec, &dec_live, &scratch, &scratch_cap, names, use_rgb, rgb,
                                          i * (int)tx, j * (int)ty, w, h),
                        "cannot decode pixels");
            }
    }

done:
    if (dec_live) exr_decoding_destroy(ctx, &dec);
    if (ctx) exr_finish(&ctx);
    free(scratch);
    if (st != FS_OK) {
        free(rgb);
        return st;
    }
    *w_out = w;
    *h_out = h;
    *rgb_out = rgb;
    return FS_OK;
}
