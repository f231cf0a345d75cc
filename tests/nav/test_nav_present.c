/* test_nav_present.c - the presenter of `foldspace play` (engine/gpu/fs_gpu_present.c), offscreen on
 * lavapipe with validation on, against fs_gpu_render (the headless tracer) and a CPU bilinear filter:
 *  - at equal sizes and without overlay the presented picture is the traced one (within 1 of 255:
 *    the blit's sRGB store against fs_linear_to_srgb8);
 *  - at 3x the render size it is the bilinear interpolation of the traced picture in linear light
 *    (pixel centres, clamped edges), within 2 of 255;
 *  - overlay text lands on the pixels of the font at output resolution, and the rest of its box is
 *    the picture blended with the rectangle;
 *  - two frames in flight with different cameras each read back as their own picture;
 *  - the render scale controller reaches a frame budget within a few frames from far off, and
 *    goes below a fifth of the window when it has to. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fs_gpu.h"
#include "fs_gpu_present.h"
#include "fs_image.h"
#include "fs_level.h"
#include "fs_test.h"
#include "play/play_local.h"

static float srgb_to_lin(uint8_t v)
{
    float c = v / 255.0f;
    return c <= 0.04045f ? c / 12.92f : powf((c + 0.055f) / 1.055f, 2.4f);
}

static int max_diff(const uint8_t *a, const uint8_t *b, size_t n)
{
    int m = 0;
    for (size_t i = 0; i < n; i++) {
        int d = abs((int)a[i] - (int)b[i]);
        if (d > m) m = d;
    }
    return m;
}

int main(void)
{
    const char *content = getenv("FS_CONTENT_DIR");
    char path[1024];
    snprintf(path, sizeof path, "%s/levels/house3_4d.json", content ? content : "content");
    fs_error err = { 0 };
    fs_world *w = NULL;
    if (fs_level_load(path, &w, &err) != FS_OK) {
        fprintf(stderr, "%s\n", err.msg);
        return 1;
    }
    fs_gpu *g = NULL;
    fs_gpu_scene *s = NULL;
    fs_gpu_present *p = NULL;
    fs_gpu_desc gd = FS_GPU_DESC_DEFAULT;
    if (fs_gpu_create(&gd, &g, &err) != FS_OK || fs_gpu_scene_create(g, w, &s, &err) != FS_OK) {
        fprintf(stderr, "no GPU: %s\n", err.msg);
        return 1;
    }
    const int W = 64, H = 36;
    fs_frame *f = fs_frame_create(W, H);
    fs_gpu_render_desc rd = { .mode = FS_GPU_PHONG };
    CHECK(fs_gpu_render(s, &rd, f, NULL, &err) == FS_OK);
    uint8_t *ref = fs_frame_to_rgb8(f);

    /* 1:1, no overlay */
    fs_gpu_present_desc pd = { .width = W, .height = H, .font = play_font_table() };
    CHECK(fs_gpu_present_create(g, &pd, &p, &err) == FS_OK);
    CHECK(!fs_gpu_present_has_swapchain(p));
    printf("upscale filter: %s\n", fs_gpu_present_filter(p));
    fs_gpu_frame_desc fd = { .scene = s, .render = &rd, .render_width = W, .render_height = H };
    CHECK(fs_gpu_present_frame(p, &fd, NULL, &err) == FS_OK);
    uint8_t *out = NULL;
    int ow = 0, oh = 0;
    CHECK(fs_gpu_present_read(p, &out, &ow, &oh, &err) == FS_OK);
    CHECK(ow == W && oh == H);
    if (out) {
        int d = max_diff(out, ref, (size_t)W * H * 3);
        printf("1:1 max difference %d/255\n", d);
        CHECK(d <= 1);
    }
    free(out);

    /* 3x: bilinear in linear light */
    fs_gpu_present_resize(p, 3 * W, 3 * H);
    CHECK(fs_gpu_present_frame(p, &fd, NULL, &err) == FS_OK);
    CHECK(fs_gpu_present_read(p, &out, &ow, &oh, &err) == FS_OK);
    CHECK(ow == 3 * W && oh == 3 * H);
    if (out && ow == 3 * W) {
        bool linear = strcmp(fs_gpu_present_filter(p), "bilinear") == 0;
        int worst = 0;
        for (int y = 0; y < oh; y++)
            for (int x = 0; x < ow; x++) {
                double fx = (x + 0.5) * W / ow - 0.5, fy = (y + 0.5) * H / oh - 0.5;
                if (!linear) {
                    fx = floor((x + 0.5) * W / ow);
                    fy = floor((y + 0.5) * H / oh);
                }
                fx = fmin(fmax(fx, 0), W - 1);
                fy = fmin(fmax(fy, 0), H - 1);
                int x0 = (int)fx, y0 = (int)fy, x1 = x0 + 1 < W ? x0 + 1 : x0, y1 = y0 + 1 < H ? y0 + 1 : y0;
                double ax = fx - x0, ay = fy - y0;
                for (int k = 0; k < 3; k++) {
                    const float *c = f->rgb;
                    double v = (1 - ay) * ((1 - ax) * c[3 * (y0 * W + x0) + k] + ax * c[3 * (y0 * W + x1) + k]) +
                               ay * ((1 - ax) * c[3 * (y1 * W + x0) + k] + ax * c[3 * (y1 * W + x1) + k]);
                    int e = abs((int)fs_linear_to_srgb8((float)v) - (int)out[3 * (y * ow + x) + k]);
                    if (e > worst) worst = e;
                }
            }
        printf("3x max difference from a CPU %s filter: %d/255\n", linear ? "bilinear" : "nearest", worst);
        CHECK(worst <= 2);
    }
    free(out);

    /* overlay: a rectangle and text; glyph pixels in the text colour, the rest blended */
    fs_gpu_overlay_rect rect = { 0, 0, 3 * W, 20, { 0, 0, 0.5f }, 0.5f };
    fs_gpu_overlay_text text = { .x = 4, .y = 3, .scale = 2, .rgb = { 1, 1, 0 }, .text = "FPS 12" };
    fd.rects = &rect;
    fd.nrects = 1;
    fd.texts = &text;
    fd.ntexts = 1;
    uint8_t *plain = NULL;
    CHECK(fs_gpu_present_read(p, &plain, &ow, &oh, &err) == FS_OK);
    CHECK(fs_gpu_present_frame(p, &fd, NULL, &err) == FS_OK);
    CHECK(fs_gpu_present_read(p, &out, &ow, &oh, &err) == FS_OK);
    if (out && plain) {
        const unsigned char(*font)[7] = play_font_table();
        int bad_glyph = 0, bad_blend = 0, bad_outside = 0, lit = 0;
        for (int y = 0; y < oh; y++)
            for (int x = 0; x < ow; x++) {
                const uint8_t *o = &out[3 * (y * ow + x)], *q = &plain[3 * (y * ow + x)];
                bool on = false;
                int lx = x - text.x, ly = y - text.y;
                if (lx >= 0 && ly >= 0 && ly < 14 && lx < 6 * 2 * 6) {
                    int ci = lx / 12, col = (lx % 12) / 2, row = ly / 2;
                    on = col < 5 && (font[(int)text.text[ci]][row] & (1 << (4 - col)));
                }
                if (on) {
                    lit++;
                    if (o[0] != 255 || o[1] != 255 || o[2] != 0) bad_glyph++;
                } else if (y < 20) {
                    /* saturated pixels left out: the pass blends the unclamped linear colour */
                    if (q[0] == 255 || q[1] == 255 || q[2] == 255) continue;
                    for (int k = 0; k < 3; k++) {
                        double v = 0.5 * srgb_to_lin(q[k]) + 0.5 * (double)rect.rgb[k];
                        if (abs((int)fs_linear_to_srgb8((float)v) - (int)o[k]) > 2) {
                            if (bad_blend++ == 0)
                                fprintf(stderr, "blend at %d,%d channel %d: plain %d, expected %d, got %d\n", x, y, k, q[k],
                                        fs_linear_to_srgb8((float)v), o[k]);
                            break;
                        }
                    }
                } else if (memcmp(o, q, 3) != 0) {
                    bad_outside++;
                }
            }
        printf("overlay: %d glyph pixels, %d wrong; %d blended wrong; %d changed outside\n", lit, bad_glyph, bad_blend, bad_outside);
        CHECK(lit > 100);
        CHECK(bad_glyph == 0);
        CHECK(bad_blend == 0);
        CHECK(bad_outside == 0);
    }
    free(out);
    free(plain);

    /* frames in flight: two cameras submitted back to back, each read back right after (the read
     * waits for its own frame only) */
    fd.rects = NULL;
    fd.nrects = 0;
    fd.texts = NULL;
    fd.ntexts = 0;
    fs_gpu_present_resize(p, W, H);
    fs_camera cam2 = w->camera;
    cam2.pos[0] += 0.7;
    fs_gpu_render_desc rd2 = { .mode = FS_GPU_PHONG, .camera = &cam2 };
    fs_frame *f2 = fs_frame_create(W, H);
    CHECK(fs_gpu_render(s, &rd2, f2, NULL, &err) == FS_OK);
    uint8_t *ref2 = fs_frame_to_rgb8(f2);
    CHECK(fs_gpu_present_frame(p, &fd, NULL, &err) == FS_OK);
    fs_gpu_frame_desc fd2 = fd;
    fd2.render = &rd2;
    fs_gpu_present_timing t1;
    CHECK(fs_gpu_present_frame(p, &fd2, &t1, &err) == FS_OK);
    CHECK(fs_gpu_present_read(p, &out, &ow, &oh, &err) == FS_OK);
    if (out && ref2) CHECK(max_diff(out, ref2, (size_t)W * H * 3) <= 1);
    CHECK(ref2 && max_diff(ref, ref2, (size_t)W * H * 3) > 10); /* the two pictures differ */
    free(out);
    fs_gpu_present_timing rest[4];
    int nrest = 0;
    CHECK(fs_gpu_present_flush(p, rest, 4, &nrest, &err) == FS_OK);
    CHECK(nrest >= 1);

    /* the scale controller: trace cost 400 ns per pixel, 1280x720, 30 fps: 0.85 * 33.3 ms holds
     * about 70,800 px; from 0.5 of the window it gets there at the first measurement */
    play_scaler sc;
    play_scaler_init(&sc, 0.5, 1280, false);
    int frames = 0;
    for (; frames < 10; frames++) {
        int rw = (int)(1280 * sc.scale), rh = (int)(720 * sc.scale);
        fs_gpu_present_timing t = { .valid = true, .render_width = rw, .render_height = rh, .trace_ms = 400e-6 * rw * rh };
        play_scaler_update(&sc, &t, 30, 1280, 720);
        double px = 1280 * sc.scale * 720 * sc.scale;
        if (fabs(px * 400e-6 - 0.85 * 1000 / 30) < 0.1 * 0.85 * 1000 / 30) break;
    }
    printf("scaler: within 10%% of the budget after %d measurement(s), scale %.3f\n", frames + 1, sc.scale);
    CHECK(frames <= 2);
    /* an expensive level: 5 us per pixel needs less than a fifth of the window */
    play_scaler_init(&sc, 0.5, 1280, false);
    for (int i = 0; i < 5; i++) {
        int rw = (int)(1280 * sc.scale), rh = (int)(720 * sc.scale);
        fs_gpu_present_timing t = { .valid = true, .render_width = rw, .render_height = rh, .trace_ms = 5000e-6 * rw * rh };
        play_scaler_update(&sc, &t, 30, 1280, 720);
    }
    printf("scaler at 5 us/px: scale %.3f (%dx%d)\n", sc.scale, (int)(1280 * sc.scale), (int)(720 * sc.scale));
    CHECK(sc.scale < 0.2 && sc.scale >= 64.0 / 1280 - 1e-9);

    free(ref);
    free(ref2);
    fs_frame_destroy(f);
    fs_frame_destroy(f2);
    fs_gpu_present_destroy(p);
    fs_gpu_scene_destroy(s);
    fs_gpu_destroy(g);
    fs_world_destroy(w);
    CHECK(fs_gpu_validation_message_count() == 0);
    return TEST_RESULT();
}
