/* fuzz_script.c - the replay script reader on arbitrary bytes; a loaded script saves and loads back
 * to the same ticks. */
#include "fs_nav.h"
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *p = fuzz_file(data, size, "s.txt");
    fs_nav_script s, s2;
    fs_error err;
    if (fs_nav_script_load(p, &s, &err) == FS_OK) {
        char out[600];
        snprintf(out, sizeof out, "%s.saved", p);
        if (fs_nav_script_save(out, &s, &err) != FS_OK) abort();
        if (fs_nav_script_load(out, &s2, &err) != FS_OK) {
            fprintf(stderr, "saved script does not load: %s\n", err.msg);
            abort();
        }
        if (s2.count != s.count || (s.count > 0 && memcmp(s2.ticks, s.ticks, sizeof *s.ticks * (size_t)s.count) != 0)) abort();
        fs_nav_script_free(&s2);
        fs_nav_script_free(&s);
    }
    return 0;
}
