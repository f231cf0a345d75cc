/* fuzz_exr.c - the OpenEXR reader (OpenEXRCore underneath) on arbitrary bytes. */
#include "fs_exr.h"
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *p = fuzz_file(data, size, "i.exr");
    int w, h;
    float *rgb = NULL;
    fs_error err;
    if (fs_exr_read_rgb(p, &w, &h, &rgb, &err) == FS_OK) {
        volatile float sink = 0; /* touch every pixel: a short buffer shows up under ASan */
        for (size_t i = 0; i < (size_t)w * (size_t)h * 3; i++) sink += rgb[i];
        (void)sink;
    }
    free(rgb);
    return 0;
}
