/* harden_exr_make.h - test EXR files of the layouts real tools write (HALF RGBA, RGBZ, tiled), made
 * with OpenEXRCore directly so the reader is tested on files it did not write itself. */
#ifndef HARDEN_EXR_MAKE_H
#define HARDEN_EXR_MAKE_H
#include <stdbool.h>

/* Channels are named by the letters of `chans` (any of R G B A Z Y); pixel (x, y) holds
 * R = (x + 1) / 8, G = (y + 1) / 8, B = 0.25, A = 1, Z = 7, Y = 0.5. half: HALF channels, else FLOAT.
 * tiled: 4 x 4 tiles (one level), else scanlines. Returns 0 on success. */
int harden_exr_make(const char *path, int w, int h, const char *chans, bool half, bool tiled, bool zip);
float harden_exr_expect(char chan, int x, int y);
#endif
