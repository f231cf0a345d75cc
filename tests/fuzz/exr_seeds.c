/* exr_seeds.c - writes the EXR seed corpus: the layouts that crashed the reader and their neighbours. */
#include <stdio.h>
#include "harden_exr_make.h"

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: fuzz_exr_seeds DIR\n");
        return 2;
    }
    static const struct {
        const char *name, *chans;
        bool half, tiled, zip;
    } k[] = {
        { "half_rgba_scan.exr", "RGBA", true, false, false },
        { "half_rgbz_scan_zip.exr", "RGBZ", true, false, true },
        { "half_rgba_tiled.exr", "RGBA", true, true, false },
        { "half_rgba_tiled_zip.exr", "RGBA", true, true, true },
        { "float_rgba_scan.exr", "RGBA", false, false, false },
        { "half_y_scan.exr", "Y", true, false, false },
    };
    int bad = 0;
    for (size_t i = 0; i < sizeof k / sizeof k[0]; i++) {
        char p[1024];
        snprintf(p, sizeof p, "%s/%s", argv[1], k[i].name);
        bad |= harden_exr_make(p, 11, 7, k[i].chans, k[i].half, k[i].tiled, k[i].zip);
    }
    return bad;
}
