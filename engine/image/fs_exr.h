/* fs_exr.h - linear HDR RGB images as OpenEXR (through the C library OpenEXRCore): the path tracer's
 * output and the sky maps. Writes are atomic (temporary file, then rename): a failed write leaves
 * no file behind and never a half-written one.
 *
 * Pixels are linear RGB floats, row-major, top row first (the EXR data window's min y), 3 per pixel.
 */
#ifndef FS_EXR_H
#define FS_EXR_H

#include "fs_base.h"

typedef enum fs_exr_pixel {
    FS_EXR_FLOAT = 0, /* 32-bit channels: exact round trip */
    FS_EXR_HALF = 1   /* 16-bit channels: ~3 significant digits, max 65504, half the size */
} fs_exr_pixel;

/* Write R, G, B FLOAT channels, ZIP compressed, scanline. Errors: FS_ERR_VALUE (w or h < 1, NULL
 * pixels), FS_ERR_LIMIT (w*h too large), FS_ERR_IO (cannot create / write / rename). */
fs_status fs_exr_write_rgb(const char *path, int w, int h, const float *rgb, fs_error *err);
/* The same with the channel type chosen (HALF rounds to nearest; beyond 65504 becomes infinity). */
fs_status fs_exr_write_rgb_as(const char *path, int w, int h, const float *rgb, fs_exr_pixel type, fs_error *err);

/* Read the first part's R, G, B channels (HALF or FLOAT, scanline or tiled level 0, any
 * compression the library knows) as floats; alpha and other channels are ignored, a luminance-only
 * (Y) image is copied to R, G and B. *rgb is malloc'd (w*h*3): the caller frees it. On failure
 * *w = *h = 0 and *rgb = NULL.
 * Errors: FS_ERR_IO (cannot open / read), FS_ERR_SYNTAX (not an EXR, corrupt data), FS_ERR_SCHEMA
 * (no R, G, B or Y channel; UINT, deep or subsampled data; DWAA/DWAB compression, which
 * OpenEXRCore 3.1 cannot decode), FS_ERR_LIMIT (larger than 16384 x 16384 or FS_EXR_MAX_READ_PIXELS,
 * a file over FS_EXR_MAX_FILE_BYTES), FS_ERR_NOMEM. The file must be a regular file. */
#define FS_EXR_MAX_READ_PIXELS (1 << 22) /* 4 Mpixel (e.g. 4096 x 1024): 48 MiB of floats */
#define FS_EXR_MAX_FILE_BYTES (256u << 20)
fs_status fs_exr_read_rgb(const char *path, int *w, int *h, float **rgb, fs_error *err);

#endif
