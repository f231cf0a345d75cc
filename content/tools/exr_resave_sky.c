/* exr_resave_sky.c - re-encode an OpenEXR sky so that OpenEXRCore 3.1.5 (engine/image/fs_exr.c) can read
 * it, optionally box-downscaled by an integer factor. Blender's studio-light HDRIs are DWAB compressed,
 * which OpenEXRCore 3.1 cannot decode (EXR_ERR_FEATURE_NOT_IMPLEMENTED); the full OpenEXR library
 * can, through its C API (ImfCRgbaFile.h, which catches its C++ exceptions itself). Output: HALF R, G, B,
 * scanline, ZIP or PIZ (both lossless): what changes is the resolution (box filter) and the clamp below.
 *
 * A one-off content tool, not part of the engine build:
 *   cc -std=c17 -O2 -Wall -Wextra -Werror content/tools/exr_resave_sky.c $(pkg-config --cflags --libs OpenEXR) -o /tmp/exr_resave_sky
 *   /tmp/exr_resave_sky IN.exr OUT.exr FACTOR [zip|piz]
 */
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <ImfCRgbaFile.h>

static int fail(const char *what, const char *path)
{
    fprintf(stderr, "%s %s: %s\n", what, path, ImfErrorMessage());
    return 1;
}

int main(int argc, char **argv)
{
    if (argc < 4 || argc > 5) {
        fprintf(stderr, "usage: %s IN.exr OUT.exr FACTOR [zip|piz]\n", argv[0]);
        return 2;
    }
    const char *in = argv[1], *outp = argv[2];
    int f = atoi(argv[3]);
    int comp = argc == 5 && strcmp(argv[4], "piz") == 0 ? IMF_PIZ_COMPRESSION : IMF_ZIP_COMPRESSION;
    if (f < 1 || f > 16) {
        fprintf(stderr, "FACTOR %d, expected 1..16\n", f);
        return 2;
    }

    ImfInputFile *fi = ImfOpenInputFile(in);
    if (!fi) return fail("cannot open", in);
    int x0, y0, x1, y1;
    ImfHeaderDataWindow(ImfInputHeader(fi), &x0, &y0, &x1, &y1);
    int w = x1 - x0 + 1, h = y1 - y0 + 1;
    ImfRgba *src = malloc(sizeof(ImfRgba) * (size_t)w * (size_t)h);
    if (!src) return 1;
    /* The frame buffer is addressed with data-window coordinates: base - x0 - y0*w. */
    if (!ImfInputSetFrameBuffer(fi, src - x0 - (ptrdiff_t)y0 * w, 1, (size_t)w) || !ImfInputReadPixels(fi, y0, y1))
        return fail("cannot read", in);
    ImfCloseInputFile(fi);

    int ow = w / f, oh = h / f;
    ImfRgba *dst = malloc(sizeof(ImfRgba) * (size_t)ow * (size_t)oh);
    if (!dst) return 1;
    /* Box filter in float (radiance averages linearly), then back to half. DWAB's loss leaves a few
     * small negative values (down to about -0.003) in the sources: radiance is not negative, clamp to 0. */
    for (int y = 0; y < oh; y++)
        for (int x = 0; x < ow; x++) {
            float acc[3] = { 0, 0, 0 };
            for (int j = 0; j < f; j++)
                for (int i = 0; i < f; i++) {
                    const ImfRgba *p = &src[(size_t)(y * f + j) * w + (x * f + i)];
                    acc[0] += ImfHalfToFloat(p->r);
                    acc[1] += ImfHalfToFloat(p->g);
                    acc[2] += ImfHalfToFloat(p->b);
                }
            ImfRgba *q = &dst[(size_t)y * ow + x];
            for (int k = 0; k < 3; k++) acc[k] = acc[k] > 0 ? acc[k] / (float)(f * f) : 0.0f;
            ImfFloatToHalf(acc[0], &q->r);
            ImfFloatToHalf(acc[1], &q->g);
            ImfFloatToHalf(acc[2], &q->b);
            ImfFloatToHalf(1.0f, &q->a);
        }
    free(src);

    ImfHeader *hdr = ImfNewHeader();
    ImfHeaderSetDataWindow(hdr, 0, 0, ow - 1, oh - 1);
    ImfHeaderSetDisplayWindow(hdr, 0, 0, ow - 1, oh - 1);
    ImfHeaderSetCompression(hdr, comp);
    ImfHeaderSetStringAttribute(hdr, "comments", "CC0, Greg Zaal (HDRI Haven), from Blender 3.4.1 studiolights; "
                                                 "re-encoded by foldspace content/tools/exr_resave_sky.c");
    ImfOutputFile *fo = ImfOpenOutputFile(outp, hdr, IMF_WRITE_RGB);
    ImfDeleteHeader(hdr);
    if (!fo) return fail("cannot create", outp);
    if (!ImfOutputSetFrameBuffer(fo, dst, 1, (size_t)ow) || !ImfOutputWritePixels(fo, oh)) return fail("cannot write", outp);
    if (!ImfCloseOutputFile(fo)) return fail("cannot close", outp);
    free(dst);
    printf("%s: %d x %d -> %s: %d x %d (%s)\n", in, w, h, outp, ow, oh, comp == IMF_PIZ_COMPRESSION ? "PIZ" : "ZIP");
    return 0;
}
