/* fs_gpu_present.h - frames for a window (or offscreen) on the tracer's own Vulkan device: each frame
 * records the trace pass (the same code as fs_gpu_render), scales the traced picture to the output
 * size with vkCmdBlitImage and a linear filter (bilinear, in linear light, into an sRGB image), draws
 * the overlay (HUD rectangles and 5x7 bitmap text at output resolution, shaders/present.comp over
 * the overlay's boxes only) into the swapchain image. Nothing of the picture goes through the host.
 * Frames in flight (2 by default): fs_gpu_present_frame returns once frame k is submitted, so the
 * host simulates and prepares frame k+1 while the device traces k; frame k is presented during the
 * next call, once frame k+1's host work is done (a software WSI such as lavapipe's waits inside
 * vkQueuePresentKHR until the frame is rendered), or by fs_gpu_present_flush. Frames without a
 * scene (loading screens) are presented at once.
 *
 * With a context made with fs_gpu_desc.make_surface the output goes to that surface's swapchain;
 * otherwise (or with desc.offscreen) to an offscreen picture of desc.width x desc.height (the headless
 * replay and benchmarks), read back with fs_gpu_present_read (screenshots at output size; a window
 * frame only when asked for with fs_gpu_present_keep). Ownership: fs_gpu_present_create / _destroy, before the context's fs_gpu_destroy. */
#ifndef FS_GPU_PRESENT_H
#define FS_GPU_PRESENT_H

#include "fs_gpu.h"

typedef struct fs_gpu_present fs_gpu_present;

typedef struct fs_gpu_present_desc {
    int width, height;              /* offscreen size, or the window's framebuffer size */
    bool offscreen;                 /* never a swapchain, even when the context has a surface */
    const unsigned char (*font)[7]; /* 128 glyphs (ASCII): 7 rows of 5 bits, bit 4 leftmost; NULL: no text */
    int frames_in_flight;           /* 0: 2; at most 4 */
} fs_gpu_present_desc;

typedef struct fs_gpu_overlay_rect {
    int x0, y0, x1, y1;  /* output pixels, x1/y1 exclusive */
    float rgb[3], alpha; /* linear RGB, blended over the picture */
} fs_gpu_overlay_rect;

typedef struct fs_gpu_overlay_text {
    int x, y, scale; /* top-left, output pixels; glyph cells are 6x7 * scale (1..255) */
    bool shadow;     /* a black copy one scale step down and right */
    float rgb[3];
    const char *text;
} fs_gpu_overlay_text;

typedef struct fs_gpu_frame_desc {
    fs_gpu_scene *scene;              /* NULL: no trace (loading screen), the background colour */
    const fs_gpu_render_desc *render; /* camera, mode, spheres, residency; its steps/progress are not used */
    int render_width, render_height;  /* the traced size, scaled to the output size */
    float background[3];              /* linear RGB, without a scene */
    const fs_gpu_overlay_rect *rects;
    int nrects; /* at most 64 */
    const fs_gpu_overlay_text *texts;
    int ntexts; /* at most 64, 4096 characters in all */
} fs_gpu_frame_desc;

/* Where the time of one finished frame went. */
typedef struct fs_gpu_present_timing {
    bool valid;
    uint64_t frame; /* its number (0-based count of fs_gpu_present_frame calls) */
    int render_width, render_height, out_width, out_height;
    double trace_ms;                 /* device: the trace pass (timestamp queries; 0 if unsupported) */
    double scale_ms;                 /* device: scaling + overlay pass + copy into the swapchain image */
    double blit_ms, hud_ms, copy_ms; /* device: the parts of scale_ms (upscale; overlay pass; final copy) */
    double wait_ms;                  /* host: waiting for the frame slot (the device behind the host) */
    double acquire_ms, present_ms;   /* host: in vkAcquireNextImageKHR, vkQueuePresentKHR */
} fs_gpu_present_timing;

fs_status fs_gpu_present_create(fs_gpu *g, const fs_gpu_present_desc *desc, fs_gpu_present **out, fs_error *err);
void fs_gpu_present_destroy(fs_gpu_present *p); /* waits for the frames in flight; NULL is fine */
bool fs_gpu_present_has_swapchain(const fs_gpu_present *p);
/* The output size now (the swapchain's extent, or the offscreen size). */
void fs_gpu_present_size(const fs_gpu_present *p, int *width, int *height);
/* The upscale's filter: "bilinear" (vkCmdBlitImage with VK_FILTER_LINEAR, in linear light), or
 * "nearest" where the device cannot filter RGBA32F images. */
const char *fs_gpu_present_filter(const fs_gpu_present *p);
/* Frames submitted so far: the number the next frame's timing will carry. */
uint64_t fs_gpu_present_count(const fs_gpu_present *p);
/* The window's framebuffer (or the offscreen picture) has a new size: rebuilt before the next frame. */
void fs_gpu_present_resize(fs_gpu_present *p, int width, int height);
/* Records and submits one frame (with a swapchain: presents the previous one, see above). *done (may be NULL) gets the
 * timing of the frame that last used this frame slot, now finished (valid false if none). A window of
 * size 0 (minimised) skips the frame. */
fs_status fs_gpu_present_frame(fs_gpu_present *p, const fs_gpu_frame_desc *f, fs_gpu_present_timing *done, fs_error *err);
/* Presents the pending window frame and waits for every frame in flight; their timings into out (up to cap; *n gets how many; out may be NULL). */
fs_status fs_gpu_present_flush(fs_gpu_present *p, fs_gpu_present_timing *out, int cap, int *n, fs_error *err);
/* The next frame is also kept for fs_gpu_present_read. A window frame otherwise goes straight into
 * the swapchain image (no copy of the whole window); offscreen frames are always kept. */
void fs_gpu_present_keep(fs_gpu_present *p);
/* The last submitted frame as 8-bit sRGB RGB at output size (waits for it); an error when it was a
 * window frame not asked for with fs_gpu_present_keep. Caller frees *rgb. */
fs_status fs_gpu_present_read(fs_gpu_present *p, uint8_t **rgb, int *width, int *height, fs_error *err);

#endif
