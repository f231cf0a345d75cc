/* test_exr.c - OpenEXR through fs_exr: FLOAT round trips bit-exact, HALF round trips to half precision
 * with the channels in the right order (the planar decode that works around OpenEXRCore 3.1.5), the
 * committed skies read, and failed writes leave no file behind. */
#include <dirent.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "fs_exr.h"
#include "fs_test.h"

static const char *out_path(const char *name)
{
    static char p[2][1024];
    static int k = 0;
    k ^= 1;
    snprintf(p[k], sizeof p[k], "%s/%s", FS_TEST_OUT_DIR, name);
    return p[k];
}

static int exists(const char *path)
{
    struct stat sb;
    return stat(path, &sb) == 0;
}

static float *make_image(int w, int h, unsigned long long seed)
{
    float *rgb = malloc((size_t)w * h * 3 * sizeof(float));
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            float *p = rgb + ((size_t)y * w + x) * 3;
            p[0] = (float)(x + 1) / (float)w;             /* R ramps in x */
            p[1] = (float)(y + 1) / (float)h * 4.0f;      /* G ramps in y, above 1 (HDR) */
            p[2] = (float)(fs_test_rand(&seed) * 1000.0); /* B noisy and large */
        }
    return rgb;
}

static void test_float_round_trip(void)
{
    const int w = 37, h = 53; /* not multiples of the 16-line ZIP chunk */
    float *img = make_image(w, h, 7);
    img[0] = 1e-30f; /* extremes survive FLOAT */
    img[1] = 3e38f;
    img[2] = -2.5f;
    const char *path = out_path("round_float.exr");
    fs_error err;
    fs_status st = fs_exr_write_rgb(path, w, h, img, &err);
    if (st) fprintf(stderr, "write: %s\n", err.msg);
    CHECK_EQ_INT(st, FS_OK);
    int rw = 0, rh = 0;
    float *back = NULL;
    st = fs_exr_read_rgb(path, &rw, &rh, &back, &err);
    if (st) fprintf(stderr, "read: %s\n", err.msg);
    CHECK_EQ_INT(st, FS_OK);
    CHECK_EQ_INT(rw, w);
    CHECK_EQ_INT(rh, h);
    if (back && rw == w && rh == h) CHECK(memcmp(back, img, (size_t)w * h * 3 * sizeof(float)) == 0);
    free(back);

    /* overwrite in place, atomically: the new size is what is read */
    CHECK_EQ_INT(fs_exr_write_rgb(path, 5, 3, img, &err), FS_OK);
    CHECK_EQ_INT(fs_exr_read_rgb(path, &rw, &rh, &back, &err), FS_OK);
    CHECK_EQ_INT(rw, 5);
    CHECK_EQ_INT(rh, 3);
    if (back && rw == 5 && rh == 3) CHECK(memcmp(back, img, 5 * 3 * 3 * sizeof(float)) == 0);
    free(back);
    free(img);
}

static void test_half_round_trip(void)
{
    const int w = 64, h = 19;
    float *img = make_image(w, h, 11);
    for (size_t i = 0; i < (size_t)w * h * 3; i++) img[i] = fminf(img[i], 60000.0f);
    const char *path = out_path("round_half.exr");
    fs_error err;
    CHECK_EQ_INT(fs_exr_write_rgb_as(path, w, h, img, FS_EXR_HALF, &err), FS_OK);
    int rw = 0, rh = 0;
    float *back = NULL;
    CHECK_EQ_INT(fs_exr_read_rgb(path, &rw, &rh, &back, &err), FS_OK);
    CHECK_EQ_INT(rw, w);
    CHECK_EQ_INT(rh, h);
    double worst = 0;
    if (back && rw == w && rh == h)
        for (size_t i = 0; i < (size_t)w * h * 3; i++) {
            double rel = fabs(back[i] - img[i]) / fmax(fabs(img[i]), 6.1e-5); /* half: 2^-11 relative */
            if (rel > worst) worst = rel;
        }
    CHECK(worst <= 1.0 / 2048.0 + 1e-9);
    /* channel order: R ramps in x, G in y (a reversed decode would swap R and B) */
    if (back) {
        CHECK_NEAR(back[0], 1.0 / w, 1e-3);
        CHECK_NEAR(back[((size_t)(h - 1) * w) * 3 + 1], 4.0, 4e-3);
    }
    free(back);
    free(img);
}

static void test_skies(void)
{
    static const char *skies[] = { "forest", "courtyard", "sunset", "night" };
    const char *dir = getenv("FS_CONTENT_DIR");
    for (int s = 0; s < 4; s++) {
        char path[1024];
        snprintf(path, sizeof path, "%s/skies/%s.exr", dir ? dir : FS_CONTENT_DIR_DEFAULT, skies[s]);
        int w = 0, h = 0;
        float *rgb = NULL;
        fs_error err;
        fs_status st = fs_exr_read_rgb(path, &w, &h, &rgb, &err);
        if (st) fprintf(stderr, "%s: %s\n", path, err.msg);
        CHECK_EQ_INT(st, FS_OK);
        CHECK(w > 0 && h > 0);
        CHECK_EQ_INT(w, 2 * h); /* equirectangular */
        if (!rgb) continue;
        size_t n = (size_t)w * h;
        int bad = 0;
        double sum[3] = { 0, 0, 0 }, mx = 0;
        for (size_t i = 0; i < n * 3; i++) {
            bad += !isfinite(rgb[i]) || rgb[i] < 0;
            sum[i % 3] += rgb[i];
            if (rgb[i] > mx) mx = rgb[i];
        }
        CHECK_EQ_INT(bad, 0);
        printf("  sky %-9s %4d x %4d  mean rgb %.4f %.4f %.4f  max %.1f\n", skies[s], w, h, sum[0] / n, sum[1] / n,
               sum[2] / n, mx);
        CHECK(sum[0] > 0 && sum[1] > 0 && sum[2] > 0);
        /* skies are HALF: writing them as HALF and reading back is exact (half -> float -> half) */
        const char *again = out_path("sky_again.exr");
        CHECK_EQ_INT(fs_exr_write_rgb_as(again, w, h, rgb, FS_EXR_HALF, &err), FS_OK);
        int w2 = 0, h2 = 0;
        float *rgb2 = NULL;
        CHECK_EQ_INT(fs_exr_read_rgb(again, &w2, &h2, &rgb2, &err), FS_OK);
        CHECK(w2 == w && h2 == h && rgb2 && memcmp(rgb, rgb2, n * 3 * sizeof(float)) == 0);
        free(rgb2);
        free(rgb);
    }
}

static void test_errors(void)
{
    float px[3 * 4] = { 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12 };
    fs_error err;

    /* a directory that does not exist */
    CHECK_EQ_INT(fs_exr_write_rgb(FS_TEST_OUT_DIR "/no-such-dir/x.exr", 2, 2, px, &err), FS_ERR_IO);
    printf("  unwritable: %s\n", err.msg);
    CHECK(!exists(FS_TEST_OUT_DIR "/no-such-dir"));

    /* the temporary file gets written but cannot be renamed onto a directory: nothing stays behind */
    const char *box = out_path("exr_box");
    char blocked[1100], inner[1200];
    snprintf(blocked, sizeof blocked, "%s/blocked.exr", box);
    snprintf(inner, sizeof inner, "%s/keep", blocked);
    mkdir(box, 0755);
    mkdir(blocked, 0755);
    FILE *f = fopen(inner, "w");
    if (f) fclose(f);
    CHECK_EQ_INT(fs_exr_write_rgb(blocked, 2, 2, px, &err), FS_ERR_IO);
    printf("  rename onto a directory: %s\n", err.msg);
    DIR *d = opendir(box);
    int others = 0;
    for (struct dirent *e; d && (e = readdir(d));)
        others += strcmp(e->d_name, ".") && strcmp(e->d_name, "..") && strcmp(e->d_name, "blocked.exr");
    if (d) closedir(d);
    CHECK_EQ_INT(others, 0);

    /* bad arguments */
    CHECK_EQ_INT(fs_exr_write_rgb(out_path("bad.exr"), 0, 2, px, &err), FS_ERR_VALUE);
    CHECK_EQ_INT(fs_exr_write_rgb(out_path("bad.exr"), 2, 2, NULL, &err), FS_ERR_VALUE);
    CHECK(!exists(out_path("bad.exr")));

    /* reading: missing, not an EXR, truncated */
    int w = 7, h = 7;
    float *rgb = (float *)px;
    CHECK_EQ_INT(fs_exr_read_rgb(out_path("missing.exr"), &w, &h, &rgb, &err), FS_ERR_IO);
    CHECK(w == 0 && h == 0 && rgb == NULL);
    const char *txt = out_path("text.exr");
    f = fopen(txt, "w");
    fputs("not an exr file at all\n", f);
    fclose(f);
    CHECK_EQ_INT(fs_exr_read_rgb(txt, &w, &h, &rgb, &err), FS_ERR_SYNTAX);
    printf("  text file: %s\n", err.msg);
    CHECK(rgb == NULL);

    const char *src = out_path("round_float.exr");
    f = fopen(src, "rb");
    unsigned char buf[1 << 16];
    size_t n = f ? fread(buf, 1, sizeof buf, f) : 0;
    if (f) fclose(f);
    CHECK(n > 200);
    int wrong = 0;
    for (size_t cut = 0; cut < n; cut += cut < 400 ? 13 : 501) {
        const char *tr = out_path("truncated.exr");
        f = fopen(tr, "wb");
        fwrite(buf, 1, cut, f);
        fclose(f);
        fs_status st = fs_exr_read_rgb(tr, &w, &h, &rgb, &err);
        if (st == FS_OK || rgb != NULL) {
            if (!wrong) fprintf(stderr, "truncated at %zu: %s\n", cut, fs_status_name(st));
            wrong++;
        }
        free(rgb);
        rgb = NULL;
    }
    CHECK_EQ_INT(wrong, 0);
}

int main(void)
{
    test_float_round_trip();
    test_half_round_trip();
    test_skies();
    test_errors();
    return TEST_RESULT();
}
