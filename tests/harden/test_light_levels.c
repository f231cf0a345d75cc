/* test_light_levels.c - the light paths' byte budget (FS_LIGHT_DEFAULT_MAX_BYTES, docs/hardening.md)
 * changes no shipped level: for every level of content/levels, under the world's budget, the GPU
 * renderer's fallback budget (max_crossings 2, min_attenuation 1/256) and fs_light_report's
 * (max_crossings 4), the paths built with the default byte budget are the same (status, count, door
 * sequences, light positions) as with no byte budget, and use under 1 MiB of it. */
#include <dirent.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fs_io.h"
#include "fs_level.h"
#include "fs_light.h"
#include "fs_test.h"

#if defined(__SANITIZE_ADDRESS__)
#define LL_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define LL_ASAN 1
#endif
#endif
#ifndef LL_ASAN
#define LL_ASAN 0
#endif

static bool same_paths(const fs_light_paths *a, const fs_light_paths *b)
{
    if (a->npaths != b->npaths || a->ndoors != b->ndoors) return false;
    if (memcmp(a->doors, b->doors, sizeof *a->doors * (size_t)a->ndoors) != 0) return false;
    for (int i = 0; i < a->npaths; i++) {
        const fs_light_path *p = &a->paths[i], *q = &b->paths[i];
        if (p->polytope != q->polytope || p->light != q->light || p->first_door != q->first_door ||
            p->door_count != q->door_count || memcmp(p->light_pos, q->light_pos, sizeof p->light_pos) != 0 || p->reach != q->reach)
            return false;
    }
    return true;
}

static void check(const char *name, const fs_world *w, const char *what, fs_light_config cfg)
{
    fs_light_paths *lp = NULL, *un = NULL;
    fs_error e1 = { 0 }, e2 = { 0 };
    cfg.max_bytes = 0;
    fs_status s1 = fs_light_paths_build(w, &cfg, &lp, &e1);
    if (s1 == FS_ERR_LIMIT && LL_ASAN) { /* the unbounded run is 2^20 paths: slow under ASan */
        printf("%-22s %-9s over the limit (the unbounded run is skipped under ASan)\n", name, what);
        return;
    }
    cfg.max_bytes = SIZE_MAX >> 2;
    fs_status s2 = fs_light_paths_build(w, &cfg, &un, &e2);
    CHECK_EQ_INT(s1, s2);
    if (s1 == FS_OK && s2 == FS_OK) {
        bool same = same_paths(lp, un);
        CHECK(same);
        CHECK(lp->bytes_peak < (1u << 20));
        printf("%-22s %-9s %6d paths %6d doors, same without the byte budget: %s; budget used %.2f MiB\n", name, what,
               lp->npaths, lp->ndoors, same ? "yes" : "NO", (double)lp->bytes_peak / 1048576.0);
    } else {
        printf("%-22s %-9s %s with the default budget, %s without it\n", name, what, fs_status_name(s1), fs_status_name(s2));
    }
    fs_light_paths_destroy(lp);
    fs_light_paths_destroy(un);
}

int main(void)
{
    char dir[1200];
    snprintf(dir, sizeof dir, "%s/levels", FS_CONTENT_DIR_DEFAULT);
    DIR *d = opendir(dir);
    CHECK(d != NULL);
    if (!d) return TEST_RESULT();
    char *names[256];
    int n = 0;
    for (struct dirent *de; (de = readdir(d)) && n < 256;) {
        size_t l = strlen(de->d_name);
        if (l > 5 && !strcmp(de->d_name + l - 5, ".json") && !strstr(de->d_name, ".game.")) names[n++] = strdup(de->d_name);
    }
    closedir(d);
    int levels = 0;
    for (int i = 0; i < n; i++) {
        char path[1500];
        snprintf(path, sizeof path, "%s/%s", dir, names[i]);
        char *text = NULL;
        size_t len = 0;
        fs_error err = { 0 };
        bool is_level = fs_io_read_file(path, FS_LEVEL_MAX_FILE_BYTES, "level", &text, &len, &err) == FS_OK &&
                        strstr(text, "\"" FS_LEVEL_FORMAT "\"");
        free(text);
        if (!is_level) {
            free(names[i]);
            continue;
        }
        fs_world *w = NULL;
        CHECK_EQ_INT(fs_level_load(path, &w, &err), FS_OK);
        if (w) {
            levels++;
            fs_light_config c = fs_light_config_default();
            check(names[i], w, "world", c);
            c.max_crossings = 2;
            c.min_attenuation = 1.0 / 256.0;
            check(names[i], w, "fallback", c);
            c.max_crossings = 4;
            check(names[i], w, "report", c);
            fs_world_destroy(w);
        }
        free(names[i]);
    }
    CHECK(levels >= 10);
    return TEST_RESULT();
}
