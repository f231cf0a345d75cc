/* fuzz_common.h - helpers shared by the libFuzzer harnesses (docs/hardening.md). Readers that take a
 * path get the input through a per-process scratch file. */
#ifndef FUZZ_COMMON_H
#define FUZZ_COMMON_H
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* A file in a private folder holding the input; the folder is its own content root. */
static inline const char *fuzz_file(const uint8_t *data, size_t size, const char *name)
{
    static char dir[256], path[512];
    if (!dir[0]) {
        snprintf(dir, sizeof dir, "/tmp/fs_fuzz_%ld", (long)getpid());
        char cmd[300];
        snprintf(cmd, sizeof cmd, "mkdir -p %s && echo fuzz > %s/.foldspace-root", dir, dir);
        if (system(cmd) != 0) abort();
    }
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *f = fopen(path, "wb");
    if (!f) abort();
    if (size && fwrite(data, 1, size, f) != size) abort();
    fclose(f);
    return path;
}

static inline char *fuzz_string(const uint8_t *data, size_t size)
{
    char *t = malloc(size + 1);
    if (!t) abort();
    memcpy(t, data, size);
    t[size] = 0;
    return t;
}
#endif
