/* gpu_test_util.h - helpers shared by the GPU image tests: a validated context, listing the demo
 * levels, rendering a view with either tracer and comparing two frames by id and 8-bit sRGB. */
#ifndef GPU_TEST_UTIL_H
#define GPU_TEST_UTIL_H

#include <dirent.h>
#include <stdbool.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fs_gpu.h"
#include "fs_image.h"
#include "fs_world.h"

static inline void gpu_test_print_error(const char *what, const fs_error *err)
{
    char msg[1400];
    fs_error_format(err, msg, sizeof msg);
    fprintf(stderr, "%s: %s\n", what, msg);
}

static inline const char *gpu_test_content_dir(void)
{
    const char *d = getenv("FS_CONTENT_DIR");
#ifdef FS_TEST_CONTENT_DIR
    if (!d || !*d) d = FS_TEST_CONTENT_DIR;
#endif
    return d;
}

/* Is this a level file (format foldspace-level/1)? content/levels also holds other formats. */
static inline bool gpu_test_is_level(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f) return false;
    char buf[1024];
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    fclose(f);
    buf[n] = '\0';
    return strstr(buf, "\"foldspace-level/1\"") != NULL;
}

/* Sorted list of the level files (.json, foldspace-level/1) in content/levels (caller frees each and the array). */
static inline int gpu_test_cmp(const void *a, const void *b) { return strcmp(*(char *const *)a, *(char *const *)b); }
static inline int gpu_test_levels(char ***out)
{
    char dir[1024];
    snprintf(dir, sizeof dir, "%s/levels", gpu_test_content_dir());
    DIR *d = opendir(dir);
    *out = NULL;
    if (!d) return 0;
    int n = 0, cap = 0;
    char **list = NULL;
    struct dirent *e;
    while ((e = readdir(d))) {
        size_t len = strlen(e->d_name);
        if (len < 6 || strcmp(e->d_name + len - 5, ".json")) continue;
        if (n == cap) {
            cap = cap ? 2 * cap : 16;
            list = realloc(list, (size_t)cap * sizeof *list);
        }
        list[n] = malloc(strlen(dir) + len + 2);
        sprintf(list[n], "%s/%s", dir, e->d_name);
        if (gpu_test_is_level(list[n])) n++;
        else free(list[n]);
    }
    closedir(d);
    if (n) qsort(list, (size_t)n, sizeof *list, gpu_test_cmp);
    *out = list;
    return n;
}

static inline void gpu_test_free_levels(char **list, int n)
{
    for (int i = 0; i < n; i++) free(list[i]);
    free(list);
}

static inline const char *gpu_test_basename(const char *p)
{
    const char *b = strrchr(p, '/');
    return b ? b + 1 : p;
}

typedef struct gpu_cmp {
    long pixels, same_id, color_bad; /* color_bad: same-id pixels over the colour tolerance */
    int max_diff;                    /* largest 8-bit channel difference on same-id pixels */
    double mean_diff;
} gpu_cmp;

static inline gpu_cmp gpu_test_compare(const fs_frame *a, const fs_frame *b, int tol)
{
    gpu_cmp c = { 0 };
    c.pixels = (long)a->width * a->height;
    double sum = 0;
    for (long i = 0; i < c.pixels; i++) {
        if (a->id[i] != b->id[i]) continue;
        c.same_id++;
        int worst = 0;
        for (int k = 0; k < 3; k++) {
            int d = abs((int)fs_linear_to_srgb8(a->rgb[3 * i + k]) - (int)fs_linear_to_srgb8(b->rgb[3 * i + k]));
            if (d > worst) worst = d;
        }
        sum += worst;
        if (worst > c.max_diff) c.max_diff = worst;
        if (worst > tol) c.color_bad++;
    }
    c.mean_diff = c.same_id ? sum / (double)c.same_id : 0;
    return c;
}

/* The level camera turned by yaw degrees about its up vector (same position). */
static inline fs_camera gpu_test_turn(const fs_camera *c0, int m, double yaw_deg)
{
    fs_camera c = *c0;
    double a = yaw_deg * 3.14159265358979323846 / 180.0;
    double left[3];
    fs_camera_left(c0, left);
    for (int i = 0; i < 3; i++) c.view[i] = cos(a) * c0->view[i] + sin(a) * left[i];
    fs_camera_orthonormalize(&c, m);
    return c;
}

#endif
