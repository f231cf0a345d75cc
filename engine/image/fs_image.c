/* fs_image.c - frames and image files. PNGs go through stb_image_write (Debian's libstb holds the
 * implementation, so no STB_*_IMPLEMENTATION here) into a temporary file that is renamed into place:
 * a crash or a full disk never leaves a half-written image under the final name. */
#include "fs_image.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include <stb_image.h>
#include <stdbool.h>
#include <stdint.h>

#include "fs_io.h"
#include <stb_image_write.h>

fs_frame *fs_frame_create(int width, int height)
{
    if (width <= 0 || height <= 0 || (long long)width * height > (1LL << 28)) return NULL;
    fs_frame *f = calloc(1, sizeof *f);
    if (!f) return NULL;
    f->width = width;
    f->height = height;
    f->rgb = calloc((size_t)width * height * 3, sizeof *f->rgb);
    f->id = calloc((size_t)width * height, sizeof *f->id);
    if (!f->rgb || !f->id) {
        fs_frame_destroy(f);
        return NULL;
    }
    return f;
}

void fs_frame_destroy(fs_frame *f)
{
    if (!f) return;
    free(f->rgb);
    free(f->id);
    free(f);
}

uint8_t fs_linear_to_srgb8(float v)
{
    if (!(v > 0.0f)) return 0; /* also maps NaN to black */
    if (v >= 1.0f) return 255;
    float s = v <= 0.0031308f ? 12.92f * v : 1.055f * powf(v, 1.0f / 2.4f) - 0.055f;
    return (uint8_t)lrintf(s * 255.0f);
}

uint8_t *fs_frame_to_rgb8(const fs_frame *f)
{
    size_t n = (size_t)f->width * f->height * 3;
    uint8_t *out = malloc(n);
    if (!out) return NULL;
    for (size_t i = 0; i < n; i++) out[i] = fs_linear_to_srgb8(f->rgb[i]);
    return out;
}

fs_status fs_write_png_rgb8(const char *path, int width, int height, const uint8_t *rgb, fs_error *err)
{
    size_t len = strlen(path);
    char *tmp = malloc(len + 32);
    if (!tmp) return fs_error_set(err, FS_ERR_NOMEM, "out of memory");
    snprintf(tmp, len + 32, "%s.%ld.tmp", path, (long)getpid());
    if (!stbi_write_png(tmp, width, height, 3, rgb, width * 3)) {
        int e = errno;
        remove(tmp);
        free(tmp);
        if (err) snprintf(err->file, sizeof err->file, "%s", path);
        return fs_error_set(err, FS_ERR_IO, "cannot write PNG: %s", e ? strerror(e) : "stb_image_write failed");
    }
    if (rename(tmp, path) != 0) {
        int e = errno;
        remove(tmp);
        free(tmp);
        if (err) snprintf(err->file, sizeof err->file, "%s", path);
        return fs_error_set(err, FS_ERR_IO, "cannot move the finished PNG into place: %s", strerror(e));
    }
    free(tmp);
    return FS_OK;
}

fs_status fs_frame_write_png(const fs_frame *f, const char *path, fs_error *err)
{
    uint8_t *rgb = fs_frame_to_rgb8(f);
    if (!rgb) return fs_error_set(err, FS_ERR_NOMEM, "out of memory");
    fs_status s = fs_write_png_rgb8(path, f->width, f->height, rgb, err);
    free(rgb);
    return s;
}

fs_status fs_frame_write_id_png(const fs_frame *f, const char *path, fs_error *err)
{
    size_t n = (size_t)f->width * f->height;
    uint8_t *rgb = malloc(n * 3);
    if (!rgb) return fs_error_set(err, FS_ERR_NOMEM, "out of memory");
    for (size_t i = 0; i < n; i++) {
        uint32_t h = f->id[i];
        if (h == 0) {
            rgb[3 * i] = rgb[3 * i + 1] = rgb[3 * i + 2] = 0;
            continue;
        }
        h ^= h >> 16;
        h *= 0x7feb352dU;
        h ^= h >> 15;
        h *= 0x846ca68bU;
        h ^= h >> 16;
        rgb[3 * i] = (uint8_t)(64 + (h & 0xBF));
        rgb[3 * i + 1] = (uint8_t)(64 + ((h >> 8) & 0xBF));
        rgb[3 * i + 2] = (uint8_t)(64 + ((h >> 16) & 0xBF));
    }
    fs_status s = fs_write_png_rgb8(path, f->width, f->height, rgb, err);
    free(rgb);
    return s;
}

fs_status fs_read_png_rgb8(const char *path, int *width, int *height, uint8_t **rgb, fs_error *err)
{
    int comp;
    *rgb = stbi_load(path, width, height, &comp, 3);
    if (!*rgb) {
        if (err) snprintf(err->file, sizeof err->file, "%s", path);
        return fs_error_set(err, FS_ERR_IO, "cannot read PNG: %s", stbi_failure_reason());
    }
    return FS_OK;
}

/* Progress bar with an estimate of the time left, redrawn at most ~10 times a second. */
void fs_progress_stderr(void *user, double fraction)
{
    static struct timespec start, last;
    static int active;
    struct timespec now;
    clock_gettime(CLOCK_MONOTONIC, &now);
    if (!active || fraction <= 0.0) {
        start = last = now;
        active = 1;
    }
    double el = (double)(now.tv_sec - start.tv_sec) + 1e-9 * (double)(now.tv_nsec - start.tv_nsec);
    double since = (double)(now.tv_sec - last.tv_sec) + 1e-9 * (double)(now.tv_nsec - last.tv_nsec);
    if (fraction < 1.0 && since < 0.1 && fraction > 0.0) return;
    last = now;
    int bar = (int)(fraction * 30.0 + 0.5);
    double left = fraction > 1e-6 ? el * (1.0 - fraction) / fraction : 0.0;
    fprintf(stderr, "\r%s [%.*s%.*s] %5.1f%%  %.1fs elapsed, ~%.1fs left ", user ? (const char *)user : "",
            bar, "==============================", 30 - bar, "                              ",
            100.0 * fraction, el, left);
    if (fraction >= 1.0) {
        fputc('\n', stderr);
        active = 0;
    }
    fflush(stderr);
}

float fs_srgb8_to_linear(uint8_t c)
{
    double v = c / 255.0;
    return (float)(v <= 0.04045 ? v / 12.92 : pow((v + 0.055) / 1.055, 2.4));
}

fs_status fs_image_read_texture(const char *path, size_t max_bytes, int max_side, size_t max_pixels, int *width,
                                int *height, float **rgb, fs_error *err)
{
    *rgb = NULL;
    *width = *height = 0;
    char *data = NULL;
    size_t len = 0;
    fs_status st = fs_io_read_file(path, max_bytes, "the texture", &data, &len, err);
    if (st != FS_OK) return st;
    if (len > (size_t)INT32_MAX) {
        free(data);
        return fs_error_set(err, FS_ERR_LIMIT, "texture \"%s\": %zu bytes", path, len);
    }
    int w = 0, h = 0, comp = 0;
    const stbi_uc *bytes = (const stbi_uc *)data;
    /* PNG or JPEG only (stb_image also reads BMP, GIF, ...: the level format promises these two) */
    bool png = len >= 8 && memcmp(bytes, "\x89PNG\r\n\x1a\n", 8) == 0;
    bool jpg = len >= 3 && bytes[0] == 0xFF && bytes[1] == 0xD8 && bytes[2] == 0xFF;
    if (!png && !jpg) {
        free(data);
        return fs_error_set(err, FS_ERR_VALUE, "texture \"%s\" is not a PNG or JPEG file (no PNG or JPEG signature)", path);
    }
    if (!stbi_info_from_memory(bytes, (int)len, &w, &h, &comp)) {
        const char *why = stbi_failure_reason();
        free(data);
        return fs_error_set(err, FS_ERR_VALUE, "texture \"%s\" cannot be decoded: %s", path, why ? why : "unknown");
    }
    if (w < 1 || h < 1 || w > max_side || h > max_side || (size_t)w * (size_t)h > max_pixels) {
        free(data);
        return fs_error_set(err, FS_ERR_LIMIT, "texture \"%s\" is %dx%d, over the limit (%d texels per side, %zu in all)",
                            path, w, h, max_side, max_pixels);
    }
    int w2, h2, c2;
    stbi_uc *px = stbi_load_from_memory(bytes, (int)len, &w2, &h2, &c2, 3);
    free(data);
    if (!px || w2 != w || h2 != h) {
        const char *why = stbi_failure_reason();
        stbi_image_free(px);
        return fs_error_set(err, FS_ERR_VALUE, "texture \"%s\" cannot be decoded: %s", path, why ? why : "unknown");
    }
    float lut[256];
    for (int i = 0; i < 256; i++) lut[i] = fs_srgb8_to_linear((uint8_t)i);
    size_t n = (size_t)w * (size_t)h * 3;
    float *out = malloc(n * sizeof *out);
    if (!out) {
        stbi_image_free(px);
        return fs_error_set(err, FS_ERR_NOMEM, "out of memory for a %dx%d texture", w, h);
    }
    for (size_t i = 0; i < n; i++) out[i] = lut[px[i]];
    stbi_image_free(px);
    *rgb = out;
    *width = w;
    *height = h;
    return FS_OK;
}
