/* fuzz_level.c - the level loader on arbitrary text: any result but a crash, a leak or a hang. */
#include "fs_level.h"
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *t = fuzz_string(data, size);
    fs_world *w = NULL;
    fs_error err;
    /* the name puts mesh files in the scratch folder, a content root of its own */
    fs_level_load_string(t, "/tmp/fs_fuzz_level/level.json", &w, &err);
    fs_world_destroy(w);
    free(t);
    return 0;
}
