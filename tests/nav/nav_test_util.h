/* nav_test_util.h - shared by the nav tests: the demo levels (every .json under content/levels), tiny
 * worlds built in code, and a few numbers. */
#ifndef NAV_TEST_UTIL_H
#define NAV_TEST_UTIL_H

#include <dirent.h>
#include <unistd.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fs_level.h"
#include "fs_nav.h"
#include "nav_local.h"
#include "fs_test.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

static inline const char *nav_test_content(void)
{
    const char *c = getenv("FS_CONTENT_DIR");
    return c ? c : "content";
}

/* Names of the demo levels (sorted), NULL-terminated; caller frees each and the array. */
static int nav_test_cmp(const void *a, const void *b) { return strcmp(*(char *const *)a, *(char *const *)b); }
static inline char **nav_test_levels(void)
{
    char dir[1024];
    snprintf(dir, sizeof dir, "%s/levels", nav_test_content());
    DIR *d = opendir(dir);
    char **out = calloc(256, sizeof *out);
    int n = 0;
    if (d && out) {
        struct dirent *e;
        while ((e = readdir(d)) && n < 255) {
            size_t l = strlen(e->d_name);
            if (l > 5 && strcmp(e->d_name + l - 5, ".json") == 0 && !strstr(e->d_name, ".game.json")) {
                out[n] = malloc(l + 1);
                memcpy(out[n++], e->d_name, l + 1);
            }
        }
        closedir(d);
        qsort(out, (size_t)n, sizeof *out, nav_test_cmp);
    }
    return out;
}
static inline void nav_test_levels_free(char **l)
{
    for (int i = 0; l && l[i]; i++) free(l[i]);
    free(l);
}

static inline fs_world *nav_test_load(const char *name)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/levels/%s", nav_test_content(), name);
    fs_world *w = NULL;
    fs_error err = { 0 };
    if (fs_level_load(path, &w, &err) != FS_OK) {
        char msg[1400];
        fs_error_format(&err, msg, sizeof msg);
        fprintf(stderr, "cannot load %s: %s\n", path, msg);
        return NULL;
    }
    return w;
}

/* Two boxes glued +x -> -x through a door patch, optional objects; no poses unless asked. */
static inline fs_world *nav_test_two_rooms(bool poses, double door_w)
{
    fs_world *w = fs_world_create(3);
    fs_error err = { 0 };
    fs_material mat = { .name = "m", .diffuse = { 0.5f, 0.5f, 0.5f } };
    int mi = 0, a = 0, b = 0;
    double size[3] = { 4, 4, 3 };
    fs_world_add_material(w, &mat, &mi, &err);
    fs_world_add_box(w, "A", size, mi, &a, &err);
    fs_world_add_box(w, "B", size, mi, &b, &err);
    double y0 = 2 - door_w / 2, y1 = 2 + door_w / 2;
    double pa[4][3] = { { 4, y0, 0 }, { 4, y1, 0 }, { 4, y1, 2.2 }, { 4, y0, 2.2 } };
    double pb[4][3] = { { 0, y0, 0 }, { 0, y1, 0 }, { 0, y1, 2.2 }, { 0, y0, 2.2 } };
    if (fs_world_add_door(w, a, FS_BOX_PX, 4, (const double(*)[3])pa, b, FS_BOX_NX, 4, (const double(*)[3])pb, NULL, NULL, &err))
        fprintf(stderr, "door: %s\n", err.msg);
    if (poses) {
        double o0[4] = { 0, 0, 0, 0 }, o1[4] = { 4, 0, 0, 0 };
        double t[12] = { 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0 };
        fs_world_set_pose(w, a, 4, o0, t, NULL, &err);
        fs_world_set_pose(w, b, 4, o1, t, NULL, &err);
    }
    w->camera.polytope = a;
    w->camera.pos[0] = 1;
    w->camera.pos[1] = 2;
    w->camera.pos[2] = 1.5;
    w->camera.view[0] = 1;
    w->camera.up[2] = 1;
    w->camera.fov_deg = 70;
    return w;
}

static inline double nav_test_angle_z(const double a[3], const double b[3])
{
    /* signed angle from a to b about +z (xy components) */
    return atan2(a[0] * b[1] - a[1] * b[0], a[0] * b[0] + a[1] * b[1]);
}
#endif
