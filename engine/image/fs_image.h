/* fs_image.h - frames (linear RGB + pixel ids) and writing them as images: PNG always written
 * atomically (temporary file, then rename), so a failed write never leaves a half-written file. */
#ifndef FS_IMAGE_H
#define FS_IMAGE_H

#include <stdint.h>
#include "fs_base.h"

/* Progress of long work, fraction in [0, 1]. */
typedef void (*fs_progress_fn)(void *user, double fraction);
/* A ready-made progress callback printing a bar with the estimated time left to stderr (user: label). */
void fs_progress_stderr(void *user, double fraction);

typedef struct fs_frame {
    int width, height;
    float *rgb;   /* width*height*3 linear RGB, row-major, top row first */
    uint32_t *id; /* width*height pixel ids (shaders/fs_shared.h) */
} fs_frame;

fs_frame *fs_frame_create(int width, int height); /* zeroed; NULL on failure */
void fs_frame_destroy(fs_frame *f);

/* Linear [0,1] -> sRGB 8-bit (clamped). Both tracers are compared through this. */
uint8_t fs_linear_to_srgb8(float v);
/* 8-bit RGB of the frame (width*height*3). Caller frees. */
uint8_t *fs_frame_to_rgb8(const fs_frame *f);
/* PNG of the frame (sRGB), or of raw 8-bit RGB, written atomically. */
fs_status fs_frame_write_png(const fs_frame *f, const char *path, fs_error *err);
fs_status fs_write_png_rgb8(const char *path, int width, int height, const uint8_t *rgb, fs_error *err);
/* A false-colour picture of the id buffer (a hash colour per id), for debugging. */
fs_status fs_frame_write_id_png(const fs_frame *f, const char *path, fs_error *err);
/* Read a PNG as 8-bit RGB (for goldens). Caller frees *rgb. */
fs_status fs_read_png_rgb8(const char *path, int *width, int *height, uint8_t **rgb, fs_error *err);

/* A texture image (PNG or JPEG, through stb_image) as linear RGB floats (*rgb, width * height * 3,
 * row 0 the top; free()): the bytes are sRGB-decoded (IEC 61966-2-1), alpha is dropped. The file goes
 * through the bounded reader (fs_io.h: a regular file of at most max_bytes, size checked before
 * reading) and its header is read before any pixel memory is allocated: more than max_side texels
 * per side or max_pixels in all is FS_ERR_LIMIT. A file that is not a PNG or JPEG stb_image can
 * decode is FS_ERR_VALUE, naming what stb_image said. */
#define FS_IMAGE_TEXTURE_MAX_BYTES (64u << 20)
fs_status fs_image_read_texture(const char *path, size_t max_bytes, int max_side, size_t max_pixels, int *width,
                                int *height, float **rgb, fs_error *err);
/* sRGB 8-bit code -> linear [0, 1] (the exact IEC 61966-2-1 curve). */
float fs_srgb8_to_linear(uint8_t c);

#endif
