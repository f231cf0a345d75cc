/* fs_gpu_present.c - frames on the tracer's device (fs_gpu_present.h). Per frame, one command buffer:
 * trace (fs_gpu_trace_record) -> copy of its colour buffer into an RGBA32F image -> vkCmdBlitImage
 * with VK_FILTER_LINEAR into the target (sRGB format: the filter works in linear light and the store
 * encodes sRGB) -> present.comp computes the overlay's boxes (HUD band, text) at output resolution
 * into a buffer -> copied into the target. The target is the acquired swapchain image, or for a kept
 * frame (offscreen, or fs_gpu_present_keep) the slot's output image, then copied into the swapchain
 * image. Per frame slot: command buffer, fence, acquire semaphore, output image, box and class
 * buffers, five timestamps and the host buffer they are copied into; one "rendered" semaphore per
 * swapchain image (a present may still wait on it when the slot comes round again). A window frame
 * is presented at the next fs_gpu_present_frame, after that frame's host work (present__pending). */
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fs_gpu_local.h"
#include "fs_gpu_present.h"
#include "fs_present_comp.h"

#define PRESENT_MAX_SLOTS 4
#define PRESENT_MAX_IMAGES 8
#define PRESENT_MAX_RECTS 64
#define PRESENT_MAX_TEXTS 64
#define PRESENT_MAX_BOXES 128
#define PRESENT_MAX_CHARS 4096
#define PRESENT_MAX_PALETTE 1024 /* present.comp's PAL_MAX */
#define PRESENT_HDR 12
#define PRESENT_TS 5 /* timestamps per frame: start, traced, scaled, overlay drawn, copied */
#define PRESENT_OV_WORDS (PRESENT_HDR + 8 * PRESENT_MAX_BOXES + 4 * PRESENT_MAX_PALETTE)

typedef struct present_image {
    VkImage image;
    VkDeviceMemory memory;
    int width, height;
} present_image;

typedef struct present_slot {
    VkCommandBuffer cmd;
    VkFence fence;
    VkSemaphore acquired;
    present_image out;  /* the output picture (sRGB format, output size) */
    fs_vk_buffer boxes; /* overlay box pixels, packed 8-bit */
    fs_vk_buffer overlay;
    fs_vk_buffer cls;      /* host-visible: per box pixel its palette index (uint16) */
    fs_vk_buffer stamps;   /* host-visible: the frame's timestamps, copied there by the frame itself */
    VkBufferView cls_view; /* R16_UINT over cls */
    fs_vk_bindings bind;
    VkBufferView src_view; /* RGBA32F view of the scene's colour buffer for this slot's frame */
    bool busy;             /* submitted, timing not read yet */
    fs_gpu_present_timing timing;
} present_slot;

typedef struct present_box {
    int x, y, w, h;
} present_box;

struct fs_gpu_present {
    fs_gpu *g;
    bool swap; /* a swapchain (else offscreen) */
    int slots;
    int next; /* the slot of the next frame */
    int last; /* the slot of the last submitted frame, -1 none */
    uint64_t frames;
    int width, height; /* output size */
    int want_w, want_h;
    bool rebuild;
    bool bgra;
    VkFormat fmt;    /* of the output images (the swapchain's when there is one) */
    VkFilter filter; /* of the upscale: linear where the device filters RGBA32F, else nearest */
    VkSwapchainKHR sc;
    uint32_t nimages;
    VkImage images[PRESENT_MAX_IMAGES];
    VkSemaphore rendered[PRESENT_MAX_IMAGES];
    VkCommandPool pool;
    VkQueryPool queries; /* PRESENT_TS per slot, VK_NULL_HANDLE when unsupported */
    fs_vk_program prog;
    unsigned char font[128][7]; /* the glyphs' rows (5 bits, bit 4 leftmost), all 0 without a font */
    bool keep_next;             /* the next window frame also lands in its slot's output image */
    bool pending;               /* a submitted window frame not presented yet (present__pending) */
    int pending_slot;
    uint32_t pending_image;
    bool last_kept;     /* the last frame is in its slot's output image (fs_gpu_present_read) */
    fs_vk_buffer dummy; /* the source binding without a scene */
    present_image src;  /* the traced picture as RGBA32F (shared by the slots: queue order) */
    present_slot slot[PRESENT_MAX_SLOTS];
    present_box box[PRESENT_MAX_BOXES];
    int nbox;
    uint32_t ov[PRESENT_OV_WORDS];
    int npal;
    int16_t pal_next[PRESENT_MAX_PALETTE][PRESENT_MAX_RECTS]; /* palette entry after one more rectangle, -1 not made yet */
};

static double present__now_ms(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec * 1e3 + (double)t.tv_nsec * 1e-6;
}

static void present__image_destroy(fs_gpu *g, present_image *im)
{
    if (im->image) vkDestroyImage(g->device, im->image, NULL);
    if (im->memory) vkFreeMemory(g->device, im->memory, NULL);
    memset(im, 0, sizeof *im);
}

static fs_status present__image(fs_gpu *g, int w, int h, VkFormat fmt, VkImageUsageFlags usage, present_image *im, fs_error *err)
{
    memset(im, 0, sizeof *im);
    VkImageCreateInfo ci = {
        .sType = VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO,
        .imageType = VK_IMAGE_TYPE_2D,
        .format = fmt,
        .extent = { (uint32_t)w, (uint32_t)h, 1 },
        .mipLevels = 1,
        .arrayLayers = 1,
        .samples = VK_SAMPLE_COUNT_1_BIT,
        .tiling = VK_IMAGE_TILING_OPTIMAL,
        .usage = usage,
        .sharingMode = VK_SHARING_MODE_EXCLUSIVE,
        .initialLayout = VK_IMAGE_LAYOUT_UNDEFINED,
    };
    FS_VK_TRY(vkCreateImage(g->device, &ci, NULL, &im->image));
    VkMemoryRequirements req;
    vkGetImageMemoryRequirements(g->device, im->image, &req);
    int type = -1;
    for (int pass = 0; pass < 2 && type < 0; pass++)
        for (uint32_t i = 0; i < g->mem_props.memoryTypeCount; i++)
            if ((req.memoryTypeBits & (1u << i)) &&
                (pass == 1 || (g->mem_props.memoryTypes[i].propertyFlags & VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT))) {
                type = (int)i;
                break;
            }
    if (type < 0) {
        fs_error_set(err, FS_ERR_DEVICE, "no memory type for a %dx%d image", w, h);
        goto fail;
    }
    VkMemoryAllocateInfo mai = { .sType = VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO, .allocationSize = req.size, .memoryTypeIndex = (uint32_t)type };
    FS_VK_TRY(vkAllocateMemory(g->device, &mai, NULL, &im->memory));
    FS_VK_TRY(vkBindImageMemory(g->device, im->image, im->memory, 0));
    im->width = w;
    im->height = h;
    return FS_OK;
fail:
    present__image_destroy(g, im);
    return err->status;
}

static void present__destroy_swapchain(fs_gpu_present *p, bool keep_handle)
{
    fs_gpu *g = p->g;
    for (uint32_t i = 0; i < p->nimages; i++)
        if (p->rendered[i]) {
            vkDestroySemaphore(g->device, p->rendered[i], NULL);
            p->rendered[i] = VK_NULL_HANDLE;
        }
    p->nimages = 0;
    if (!keep_handle && p->sc) {
        vkDestroySwapchainKHR(g->device, p->sc, NULL);
        p->sc = VK_NULL_HANDLE;
    }
}

/* (Re)creates the swapchain for the surface's current extent. A zero extent (minimised) leaves
 * width = height = 0 and no swapchain until the next resize. */
static fs_status present__swapchain(fs_gpu_present *p, fs_error *err)
{
    fs_gpu *g = p->g;
    VkSwapchainKHR old = p->sc;
    present__destroy_swapchain(p, true);
    VkSurfaceCapabilitiesKHR caps;
    FS_VK_TRY(vkGetPhysicalDeviceSurfaceCapabilitiesKHR(g->physical, g->surface, &caps));
    uint32_t nf = 0;
    FS_VK_TRY(vkGetPhysicalDeviceSurfaceFormatsKHR(g->physical, g->surface, &nf, NULL));
    VkSurfaceFormatKHR fm[64];
    if (nf > 64) nf = 64;
    FS_VK_TRY(vkGetPhysicalDeviceSurfaceFormatsKHR(g->physical, g->surface, &nf, fm));
    if (nf == 0) {
        fs_error_set(err, FS_ERR_DEVICE, "the window surface offers no formats (Xvfb needs depth 24)");
        goto fail;
    }
    /* sRGB: the blit filters in linear light and its store encodes sRGB, as the PNG writer does */
    int pick = -1;
    for (uint32_t i = 0; i < nf; i++)
        if (fm[i].format == VK_FORMAT_B8G8R8A8_SRGB && fm[i].colorSpace == VK_COLOR_SPACE_SRGB_NONLINEAR_KHR) {
            pick = (int)i;
            break;
        }
    if (pick < 0)
        for (uint32_t i = 0; i < nf; i++)
            if (fm[i].format == VK_FORMAT_R8G8B8A8_SRGB && fm[i].colorSpace == VK_COLOR_SPACE_SRGB_NONLINEAR_KHR) {
                pick = (int)i;
                break;
            }
    if (pick < 0) {
        fs_error_set(err, FS_ERR_DEVICE, "the window surface offers neither B8G8R8A8_SRGB nor R8G8B8A8_SRGB (%u formats)", nf);
        goto fail;
    }
    p->fmt = fm[pick].format;
    p->bgra = p->fmt == VK_FORMAT_B8G8R8A8_SRGB;
    VkExtent2D ext = caps.currentExtent;
    if (ext.width == 0xFFFFFFFFu) {
        ext.width = (uint32_t)p->want_w;
        ext.height = (uint32_t)p->want_h;
    }
    if (ext.width < caps.minImageExtent.width) ext.width = caps.minImageExtent.width;
    if (ext.height < caps.minImageExtent.height) ext.height = caps.minImageExtent.height;
    if (ext.width > caps.maxImageExtent.width) ext.width = caps.maxImageExtent.width;
    if (ext.height > caps.maxImageExtent.height) ext.height = caps.maxImageExtent.height;
    if (ext.width == 0 || ext.height == 0) {
        if (old) vkDestroySwapchainKHR(g->device, old, NULL);
        p->sc = VK_NULL_HANDLE;
        p->width = p->height = 0;
        return FS_OK;
    }
    if (!(caps.supportedUsageFlags & VK_IMAGE_USAGE_TRANSFER_DST_BIT)) {
        fs_error_set(err, FS_ERR_DEVICE, "the swapchain images cannot be written by a copy (no TRANSFER_DST usage)");
        goto fail;
    }
    uint32_t npm = 0;
    FS_VK_TRY(vkGetPhysicalDeviceSurfacePresentModesKHR(g->physical, g->surface, &npm, NULL));
    VkPresentModeKHR pm[16];
    if (npm > 16) npm = 16;
    FS_VK_TRY(vkGetPhysicalDeviceSurfacePresentModesKHR(g->physical, g->surface, &npm, pm));
    /* no vsync wait: the trace is the bottleneck on a CPU device, and a blocked acquire would stall
     * the host's work on the next frame */
    VkPresentModeKHR mode = VK_PRESENT_MODE_FIFO_KHR;
    for (uint32_t i = 0; i < npm; i++)
        if (pm[i] == VK_PRESENT_MODE_IMMEDIATE_KHR) mode = pm[i];
    for (uint32_t i = 0; i < npm; i++)
        if (pm[i] == VK_PRESENT_MODE_MAILBOX_KHR) mode = pm[i];
    VkCompositeAlphaFlagBitsKHR alpha = VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR;
    if (!(caps.supportedCompositeAlpha & alpha))
        for (uint32_t b = 1; b; b <<= 1)
            if (caps.supportedCompositeAlpha & b) {
                alpha = (VkCompositeAlphaFlagBitsKHR)b;
                break;
            }
    uint32_t count = caps.minImageCount + 1;
    if (caps.maxImageCount && count > caps.maxImageCount) count = caps.maxImageCount;
    VkSwapchainCreateInfoKHR ci = {
        .sType = VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR,
        .surface = g->surface,
        .minImageCount = count,
        .imageFormat = p->fmt,
        .imageColorSpace = fm[pick].colorSpace,
        .imageExtent = ext,
        .imageArrayLayers = 1,
        .imageUsage = VK_IMAGE_USAGE_TRANSFER_DST_BIT,
        .imageSharingMode = VK_SHARING_MODE_EXCLUSIVE,
        .preTransform = caps.currentTransform,
        .compositeAlpha = alpha,
        .presentMode = mode,
        .clipped = VK_TRUE,
        .oldSwapchain = old,
    };
    VkSwapchainKHR sc = VK_NULL_HANDLE;
    VkResult r = vkCreateSwapchainKHR(g->device, &ci, NULL, &sc);
    if (old) vkDestroySwapchainKHR(g->device, old, NULL);
    p->sc = VK_NULL_HANDLE;
    if (r < 0) {
        fs_vk_error(err, r, "vkCreateSwapchainKHR", __FILE__, __LINE__);
        goto fail;
    }
    p->sc = sc;
    uint32_t n = 0;
    FS_VK_TRY(vkGetSwapchainImagesKHR(g->device, p->sc, &n, NULL));
    if (n > PRESENT_MAX_IMAGES) {
        fs_error_set(err, FS_ERR_DEVICE, "the swapchain has %u images (at most %d handled)", n, PRESENT_MAX_IMAGES);
        goto fail;
    }
    FS_VK_TRY(vkGetSwapchainImagesKHR(g->device, p->sc, &n, p->images));
    VkSemaphoreCreateInfo sci = { .sType = VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO };
    for (uint32_t i = 0; i < n; i++) {
        FS_VK_TRY(vkCreateSemaphore(g->device, &sci, NULL, &p->rendered[i]));
        p->nimages = i + 1;
    }
    p->width = (int)ext.width;
    p->height = (int)ext.height;
    return FS_OK;
fail:
    return err->status;
}

/* Output images of every slot at the output size; the RGBA32F source at least the render size. */
static fs_status present__outputs(fs_gpu_present *p, int rw, int rh, fs_error *err)
{
    int w = p->width > 0 ? p->width : 1, h = p->height > 0 ? p->height : 1;
    for (int i = 0; i < p->slots; i++) {
        present_slot *s = &p->slot[i];
        if (s->out.image && s->out.width == w && s->out.height == h) continue;
        present__image_destroy(p->g, &s->out);
        FS_TRY(present__image(p->g, w, h, p->fmt, VK_IMAGE_USAGE_TRANSFER_SRC_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT, &s->out, err));
    }
    if (!p->src.image || p->src.width < rw || p->src.height < rh) {
        int sw = rw > w ? rw : w, sh = rh > h ? rh : h;
        if (p->src.image) vkDeviceWaitIdle(p->g->device); /* frames in flight read it */
        present__image_destroy(p->g, &p->src);
        FS_TRY(present__image(p->g, sw, sh, VK_FORMAT_R32G32B32A32_SFLOAT, VK_IMAGE_USAGE_TRANSFER_SRC_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT,
                              &p->src, err));
    }
    return FS_OK;
fail:
    return err->status;
}

/* Before the slot is recorded again: its last frame has finished; read that frame's timestamps. */
static fs_status present__wait_slot(fs_gpu_present *p, int i, fs_gpu_present_timing *done, fs_error *err)
{
    present_slot *s = &p->slot[i];
    if (done) memset(done, 0, sizeof *done);
    if (!s->busy) return FS_OK;
    double t0 = present__now_ms();
    FS_VK_TRY(vkWaitForFences(p->g->device, 1, &s->fence, VK_TRUE, UINT64_MAX));
    s->timing.wait_ms += present__now_ms() - t0;
    if (p->queries) {
        /* not vkGetQueryPoolResults: on lavapipe it waits for the device's context, i.e. for the frame
         * being traced now, which serialised the host behind the device (the frames in flight were
         * one in practice) */
        uint64_t ts[PRESENT_TS];
        memcpy(ts, s->stamps.map, sizeof ts);
        double k = p->g->timestamp_ns * 1e-6;
        uint64_t m = p->g->timestamp_mask;
        s->timing.trace_ms = (double)((ts[1] - ts[0]) & m) * k;
        s->timing.blit_ms = (double)((ts[2] - ts[1]) & m) * k;
        s->timing.hud_ms = (double)((ts[3] - ts[2]) & m) * k;
        s->timing.copy_ms = (double)((ts[4] - ts[3]) & m) * k;
        s->timing.scale_ms = (double)((ts[4] - ts[1]) & m) * k;
    }
    s->timing.valid = true;
    s->busy = false;
    if (done) *done = s->timing;
    return FS_OK;
fail:
    return err->status;
}

void fs_gpu_present_destroy(fs_gpu_present *p)
{
    if (!p) return;
    fs_gpu *g = p->g;
    vkDeviceWaitIdle(g->device);
    for (int i = 0; i < p->slots; i++) {
        present_slot *s = &p->slot[i];
        fs_vk_bindings_destroy(g, &s->bind);
        if (s->src_view) vkDestroyBufferView(g->device, s->src_view, NULL);
        present__image_destroy(g, &s->out);
        fs_vk_buffer_destroy(g, &s->boxes);
        fs_vk_buffer_destroy(g, &s->overlay);
        if (s->cls_view) vkDestroyBufferView(g->device, s->cls_view, NULL);
        fs_vk_buffer_destroy(g, &s->cls);
        fs_vk_buffer_destroy(g, &s->stamps);
        if (s->fence) vkDestroyFence(g->device, s->fence, NULL);
        if (s->acquired) vkDestroySemaphore(g->device, s->acquired, NULL);
    }
    present__destroy_swapchain(p, false);
    present__image_destroy(g, &p->src);
    if (p->queries) vkDestroyQueryPool(g->device, p->queries, NULL);
    if (p->pool) vkDestroyCommandPool(g->device, p->pool, NULL); /* frees the command buffers */
    fs_vk_program_destroy(g, &p->prog);
    fs_vk_buffer_destroy(g, &p->dummy);
    free(p);
}

fs_status fs_gpu_present_create(fs_gpu *g, const fs_gpu_present_desc *desc, fs_gpu_present **out, fs_error *err)
{
    fs_error local;
    if (!err) err = &local;
    *out = NULL;
    if (!desc || desc->width <= 0 || desc->height <= 0 || desc->width > 16384 || desc->height > 16384)
        return fs_error_set(err, FS_ERR_VALUE, "present: size %dx%d (1..16384 each)", desc ? desc->width : 0, desc ? desc->height : 0);
    if (desc->frames_in_flight < 0 || desc->frames_in_flight > PRESENT_MAX_SLOTS)
        return fs_error_set(err, FS_ERR_VALUE, "present: %d frames in flight (1..%d)", desc->frames_in_flight, PRESENT_MAX_SLOTS);
    fs_gpu_present *p = calloc(1, sizeof *p);
    if (!p) return fs_error_set(err, FS_ERR_NOMEM, "out of memory");
    p->g = g;
    p->swap = g->surface && !desc->offscreen;
    p->slots = desc->frames_in_flight > 0 ? desc->frames_in_flight : 2;
    p->last = -1;
    p->want_w = p->width = desc->width;
    p->want_h = p->height = desc->height;
    p->fmt = VK_FORMAT_R8G8B8A8_SRGB;

    VkFormatProperties fp;
    vkGetPhysicalDeviceFormatProperties(g->physical, VK_FORMAT_R32G32B32A32_SFLOAT, &fp);
    if (!(fp.optimalTilingFeatures & VK_FORMAT_FEATURE_BLIT_SRC_BIT)) {
        fs_error_set(err, FS_ERR_DEVICE, "present: the device cannot blit from R32G32B32A32_SFLOAT images");
        goto fail;
    }
    p->filter = (fp.optimalTilingFeatures & VK_FORMAT_FEATURE_SAMPLED_IMAGE_FILTER_LINEAR_BIT) ? VK_FILTER_LINEAR : VK_FILTER_NEAREST;

    static const VkDescriptorType types[4] = { VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
                                               VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER };
    FS_TRY(fs_vk_program_create(g, fs_present_comp, sizeof fs_present_comp, 4, types, &p->prog, err));
    if (desc->font)
        for (int c = 0; c < 128; c++)
            for (int r = 0; r < 7; r++) p->font[c][r] = desc->font[c][r] & 0x1f;
    FS_TRY(fs_vk_buffer_create(g, 16, 0, FS_MEM_DEVICE, &p->dummy, err));
    {
        VkBufferViewCreateInfo vci = { .sType = VK_STRUCTURE_TYPE_BUFFER_VIEW_CREATE_INFO, .buffer = p->dummy.buffer, .format = VK_FORMAT_R32G32B32A32_SFLOAT, .range = VK_WHOLE_SIZE };
        FS_VK_TRY(vkCreateBufferView(g->device, &vci, NULL, &p->dummy.view));
    }
    VkCommandPoolCreateInfo pci = {
        .sType = VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO,
        .flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT,
        .queueFamilyIndex = g->queue_family,
    };
    FS_VK_TRY(vkCreateCommandPool(g->device, &pci, NULL, &p->pool));
    if (g->timestamps) {
        VkQueryPoolCreateInfo qpi = {
            .sType = VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO,
            .queryType = VK_QUERY_TYPE_TIMESTAMP,
            .queryCount = (uint32_t)(PRESENT_TS * p->slots),
        };
        FS_VK_TRY(vkCreateQueryPool(g->device, &qpi, NULL, &p->queries));
    }
    if (p->swap) FS_TRY(present__swapchain(p, err));
    vkGetPhysicalDeviceFormatProperties(g->physical, p->fmt, &fp);
    if (!(fp.optimalTilingFeatures & VK_FORMAT_FEATURE_BLIT_DST_BIT)) {
        fs_error_set(err, FS_ERR_DEVICE, "present: the device cannot blit into format %d images", (int)p->fmt);
        goto fail;
    }
    FS_TRY(present__outputs(p, 1, 1, err));
    for (int i = 0; i < p->slots; i++) {
        present_slot *s = &p->slot[i];
        VkCommandBufferAllocateInfo cai = {
            .sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO,
            .commandPool = p->pool,
            .level = VK_COMMAND_BUFFER_LEVEL_PRIMARY,
            .commandBufferCount = 1,
        };
        FS_VK_TRY(vkAllocateCommandBuffers(g->device, &cai, &s->cmd));
        VkFenceCreateInfo fci = { .sType = VK_STRUCTURE_TYPE_FENCE_CREATE_INFO, .flags = VK_FENCE_CREATE_SIGNALED_BIT };
        FS_VK_TRY(vkCreateFence(g->device, &fci, NULL, &s->fence));
        VkSemaphoreCreateInfo sci = { .sType = VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO };
        FS_VK_TRY(vkCreateSemaphore(g->device, &sci, NULL, &s->acquired));
        FS_TRY(fs_vk_buffer_create(g, sizeof p->ov, 0, FS_MEM_DEVICE, &s->overlay, err));
        FS_TRY(fs_vk_buffer_create(g, 4096 * 4, 0, FS_MEM_DEVICE, &s->boxes, err));
        if (p->queries) {
            FS_TRY(fs_vk_buffer_create(g, PRESENT_TS * 8, 0, FS_MEM_HOST, &s->stamps, err));
            if (!s->stamps.map) {
                fs_error_set(err, FS_ERR_DEVICE, "present: no host-visible memory for the timestamps");
                goto fail;
            }
        }
        /* the texel bindings (source, classes) are pointed at this frame's views before each use */
        const fs_vk_buffer *bufs[4] = { &p->dummy, &s->boxes, &s->overlay, &p->dummy };
        FS_TRY(fs_vk_bindings_create(g, &p->prog, bufs, &s->bind, err));
    }
    *out = p;
    return FS_OK;
fail:
    fs_gpu_present_destroy(p);
    return err->status;
}

uint64_t fs_gpu_present_count(const fs_gpu_present *p) { return p->frames; }

void fs_gpu_present_keep(fs_gpu_present *p) { p->keep_next = true; }

bool fs_gpu_present_has_swapchain(const fs_gpu_present *p) { return p->swap; }

const char *fs_gpu_present_filter(const fs_gpu_present *p) { return p->filter == VK_FILTER_LINEAR ? "bilinear" : "nearest"; }

void fs_gpu_present_size(const fs_gpu_present *p, int *width, int *height)
{
    *width = p->width;
    *height = p->height;
}

void fs_gpu_present_resize(fs_gpu_present *p, int width, int height)
{
    p->want_w = width;
    p->want_h = height;
    p->rebuild = true;
}

static void present__float(uint32_t *w, float f) { memcpy(w, &f, 4); }

static bool present__clip(present_box *b, int w, int h)
{
    int x1 = b->x + b->w, y1 = b->y + b->h;
    if (b->x < 0) b->x = 0;
    if (b->y < 0) b->y = 0;
    if (x1 > w) x1 = w;
    if (y1 > h) y1 = h;
    b->w = x1 - b->x;
    b->h = y1 - b->y;
    return b->w > 0 && b->h > 0;
}

static bool present__meet(const present_box *a, const present_box *b)
{
    return a->x < b->x + b->w && b->x < a->x + a->w && a->y < b->y + b->h && b->y < a->y + a->h;
}

static int present__box_of(const fs_gpu_present *p, int x, int y)
{
    for (int i = 0; i < p->nbox; i++)
        if (x >= p->box[i].x && y >= p->box[i].y && x < p->box[i].x + p->box[i].w && y < p->box[i].y + p->box[i].h) return i;
    return -1;
}

static int present__pal_add(fs_gpu_present *p, float keep, const float add[3])
{
    if (p->npal >= PRESENT_MAX_PALETTE) return -1;
    float *e = (float *)&p->ov[PRESENT_HDR + 8 * PRESENT_MAX_BOXES + 4 * p->npal];
    e[0] = keep;
    e[1] = add[0];
    e[2] = add[1];
    e[3] = add[2];
    for (int r = 0; r < PRESENT_MAX_RECTS; r++) p->pal_next[p->npal][r] = -1;
    return p->npal++;
}

/* The palette entry of `from` with rectangle r blended over it (made on first use): the pass's
 * c * keep + add is then the rectangles blended in order, c * (1 - a) + rgb * a each. Past the
 * palette's size a pixel gets r alone over the picture (entry 2 + nt + r, made up front). */
static int present__pal_rect(fs_gpu_present *p, int from, int r, const fs_gpu_overlay_rect *rect, int single)
{
    int16_t *next = &p->pal_next[from][r];
    if (*next >= 0) return *next;
    const float *e = (const float *)&p->ov[PRESENT_HDR + 8 * PRESENT_MAX_BOXES + 4 * from];
    float a = rect->alpha, add[3];
    for (int k = 0; k < 3; k++) add[k] = e[1 + k] * (1.0f - a) + rect->rgb[k] * a;
    int n = present__pal_add(p, e[0] * (1.0f - a), add);
    *next = (int16_t)(n >= 0 ? n : single);
    return *next;
}

/* The overlay words (present.comp's layout: header, boxes, palette) and the boxes it covers, merged
 * until none overlap (the copies into the output image must not overlap); then, into the slot's
 * class buffer, what covers each box pixel: the rectangles in order, then per text its shadow and its
 * glyphs from the font's bits (later texts over earlier ones). *words: how many words to upload. */
static fs_status present__overlay(fs_gpu_present *p, present_slot *s, const fs_gpu_frame_desc *f, int rw, int rh, bool traced,
                                  uint32_t *pixels, uint32_t *words, fs_error *err)
{
    fs_gpu *g = p->g;
    uint32_t *ov = p->ov;
    int nr = f->nrects < PRESENT_MAX_RECTS ? f->nrects : PRESENT_MAX_RECTS;
    int nt = f->ntexts < PRESENT_MAX_TEXTS ? f->ntexts : PRESENT_MAX_TEXTS;
    if (nr < 0 || !f->rects) nr = 0;
    if (nt < 0 || !f->texts) nt = 0;
    p->nbox = 0;
    memset(ov, 0, PRESENT_HDR * 4);
    ov[0] = (uint32_t)rw;
    ov[1] = (uint32_t)rh;
    ov[2] = (uint32_t)p->width;
    ov[3] = (uint32_t)p->height;
    ov[4] = (p->bgra ? 1u : 0u) | (traced ? 2u : 0u);
    for (int k = 0; k < 3; k++) present__float(&ov[8 + k], f->background[k]);
    int tlen[PRESENT_MAX_TEXTS];
    for (int i = 0; i < nr; i++) {
        const fs_gpu_overlay_rect *r = &f->rects[i];
        present_box b = { r->x0, r->y0, r->x1 - r->x0, r->y1 - r->y0 };
        if (present__clip(&b, p->width, p->height)) p->box[p->nbox++] = b;
    }
    for (int i = 0, chars = 0; i < nt; i++) {
        const fs_gpu_overlay_text *t = &f->texts[i];
        int sc = t->scale < 1 ? 1 : t->scale > 255 ? 255
                                                   : t->scale;
        int n = t->text ? (int)strlen(t->text) : 0;
        if (n > PRESENT_MAX_CHARS - chars) n = PRESENT_MAX_CHARS - chars;
        chars += n;
        tlen[i] = n;
        present_box b = { t->x, t->y, n * 6 * sc + (t->shadow ? sc : 0), 7 * sc + (t->shadow ? sc : 0) };
        if (n > 0 && present__clip(&b, p->width, p->height)) p->box[p->nbox++] = b;
    }
    for (bool merged = true; merged;) {
        merged = false;
        for (int i = 0; i < p->nbox && !merged; i++)
            for (int j = i + 1; j < p->nbox && !merged; j++)
                if (present__meet(&p->box[i], &p->box[j])) {
                    present_box *a = &p->box[i], *b = &p->box[j];
                    int x0 = a->x < b->x ? a->x : b->x, y0 = a->y < b->y ? a->y : b->y;
                    int x1 = a->x + a->w > b->x + b->w ? a->x + a->w : b->x + b->w;
                    int y1 = a->y + a->h > b->y + b->h ? a->y + a->h : b->y + b->h;
                    *a = (present_box){ x0, y0, x1 - x0, y1 - y0 };
                    p->box[j] = p->box[--p->nbox];
                    merged = true;
                }
    }
    uint32_t total = 0, first[PRESENT_MAX_BOXES];
    for (int i = 0; i < p->nbox; i++) {
        uint32_t *bw = &ov[PRESENT_HDR + 8 * i];
        bw[0] = (uint32_t)p->box[i].x;
        bw[1] = (uint32_t)p->box[i].y;
        bw[2] = (uint32_t)p->box[i].w;
        bw[3] = (uint32_t)p->box[i].h;
        bw[4] = first[i] = total;
        present__float(&bw[5], 1.0f / (float)p->box[i].w);
        bw[6] = bw[7] = 0;
        total += (uint32_t)(p->box[i].w * p->box[i].h);
    }
    ov[5] = (uint32_t)p->nbox;
    ov[6] = total;
    *pixels = total;
    /* palette: 0 the picture, 1 black (shadows), 2 + i text i's colour, 2 + nt + r rectangle r alone */
    p->npal = 0;
    static const float zero[3] = { 0, 0, 0 };
    present__pal_add(p, 1.0f, zero);
    present__pal_add(p, 0.0f, zero);
    for (int i = 0; i < nt; i++) present__pal_add(p, 0.0f, f->texts[i].rgb);
    for (int r = 0; r < nr; r++) present__pal_rect(p, 0, r, &f->rects[r], 0);
    *words = PRESENT_HDR + 8 * PRESENT_MAX_BOXES + 4 * (uint32_t)p->npal;
    if (total == 0) return FS_OK;
    if ((VkDeviceSize)total * 2 > s->cls.size) {
        /* this slot's last frame has finished */
        if (s->cls_view) vkDestroyBufferView(g->device, s->cls_view, NULL);
        s->cls_view = VK_NULL_HANDLE;
        fs_vk_buffer_destroy(g, &s->cls);
        FS_TRY(fs_vk_buffer_create(g, (VkDeviceSize)total * 2 * 2, 0, FS_MEM_HOST, &s->cls, err));
        if (!s->cls.map) {
            fs_error_set(err, FS_ERR_DEVICE, "present: no host-visible memory for the overlay classes");
            goto fail;
        }
        VkBufferViewCreateInfo vci = { .sType = VK_STRUCTURE_TYPE_BUFFER_VIEW_CREATE_INFO, .buffer = s->cls.buffer, .format = VK_FORMAT_R16_UINT, .range = VK_WHOLE_SIZE };
        FS_VK_TRY(vkCreateBufferView(g->device, &vci, NULL, &s->cls_view));
    }
    uint16_t *cls = s->cls.map;
    memset(cls, 0, (size_t)total * 2);
    for (int r = 0; r < nr; r++) {
        const fs_gpu_overlay_rect *rect = &f->rects[r];
        present_box b = { rect->x0, rect->y0, rect->x1 - rect->x0, rect->y1 - rect->y0 };
        if (!present__clip(&b, p->width, p->height)) continue;
        int bi = present__box_of(p, b.x, b.y);
        if (bi < 0) continue;
        const present_box *m = &p->box[bi];
        for (int y = b.y; y < b.y + b.h; y++) {
            uint16_t *row = &cls[first[bi] + (size_t)(y - m->y) * (size_t)m->w + (size_t)(b.x - m->x)];
            for (int x = 0; x < b.w; x++) row[x] = (uint16_t)present__pal_rect(p, row[x], r, rect, 2 + nt + r);
        }
    }
    for (int i = 0; i < nt; i++) {
        const fs_gpu_overlay_text *t = &f->texts[i];
        int sc = t->scale < 1 ? 1 : t->scale > 255 ? 255
                                                   : t->scale;
        present_box tb = { t->x, t->y, tlen[i] * 6 * sc + (t->shadow ? sc : 0), 7 * sc + (t->shadow ? sc : 0) };
        if (tlen[i] == 0 || !present__clip(&tb, p->width, p->height)) continue;
        int bi = present__box_of(p, tb.x, tb.y);
        if (bi < 0) continue;
        const present_box *m = &p->box[bi];
        for (int pass = t->shadow ? 0 : 1; pass < 2; pass++) {
            int ox = t->x + (pass == 0 ? sc : 0), oy = t->y + (pass == 0 ? sc : 0);
            uint16_t code = (uint16_t)(pass == 0 ? 1 : 2 + i);
            for (int ci = 0; ci < tlen[i]; ci++) {
                const unsigned char *rows = p->font[(unsigned char)t->text[ci] & 127u];
                for (int row = 0; row < 7; row++)
                    for (int col = 0; col < 5; col++) {
                        if (!(rows[row] & (1u << (4 - col)))) continue;
                        int x0 = ox + (6 * ci + col) * sc, y0 = oy + row * sc;
                        present_box cell = { x0, y0, sc, sc };
                        if (!present__clip(&cell, p->width, p->height)) continue;
                        for (int y = cell.y; y < cell.y + cell.h; y++) {
                            uint16_t *line = &cls[first[bi] + (size_t)(y - m->y) * (size_t)m->w + (size_t)(cell.x - m->x)];
                            for (int x = 0; x < cell.w; x++) line[x] = code;
                        }
                    }
            }
        }
    }
    return FS_OK;
fail:
    return err->status;
}

static void present__barrier(VkCommandBuffer cb, VkImage im, VkImageLayout from, VkImageLayout to, VkAccessFlags src_access,
                             VkAccessFlags dst_access, VkPipelineStageFlags src_stage, VkPipelineStageFlags dst_stage)
{
    VkImageMemoryBarrier b = {
        .sType = VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER,
        .srcAccessMask = src_access,
        .dstAccessMask = dst_access,
        .oldLayout = from,
        .newLayout = to,
        .srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED,
        .dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED,
        .image = im,
        .subresourceRange = { VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1 },
    };
    vkCmdPipelineBarrier(cb, src_stage, dst_stage, 0, 0, NULL, 0, NULL, 1, &b);
}

/* Presents the frame submitted last, if not yet. On lavapipe (a software WSI) vkQueuePresentKHR
 * waits until the frame is rendered before it hands the picture to the window system, so a frame
 * is presented only once the host has prepared the next one (fs_gpu_present_frame): the host's work
 * on frame k+1 then runs while the device renders frame k, not after it. */
static fs_status present__pending(fs_gpu_present *p, fs_error *err)
{
    if (!p->pending) return FS_OK;
    p->pending = false;
    present_slot *ps = &p->slot[p->pending_slot];
    double t0 = present__now_ms();
    VkPresentInfoKHR pi = {
        .sType = VK_STRUCTURE_TYPE_PRESENT_INFO_KHR,
        .waitSemaphoreCount = 1,
        .pWaitSemaphores = &p->rendered[p->pending_image],
        .swapchainCount = 1,
        .pSwapchains = &p->sc,
        .pImageIndices = &p->pending_image,
    };
    VkResult r = vkQueuePresentKHR(p->g->queue, &pi);
    ps->timing.present_ms = present__now_ms() - t0;
    if (r == VK_ERROR_OUT_OF_DATE_KHR || r == VK_SUBOPTIMAL_KHR) p->rebuild = true;
    else if (r < 0) return fs_vk_error(err, r, "vkQueuePresentKHR", __FILE__, __LINE__);
    return FS_OK;
}

fs_status fs_gpu_present_frame(fs_gpu_present *p, const fs_gpu_frame_desc *f, fs_gpu_present_timing *done, fs_error *err)
{
    fs_error local;
    if (!err) err = &local;
    fs_gpu *g = p->g;
    fs_gpu_trace_job *job = NULL;
    if (done) memset(done, 0, sizeof *done);
    int si = p->next;
    present_slot *s = &p->slot[si];
    FS_TRY(present__wait_slot(p, si, done, err));
    int rw = f->render_width, rh = f->render_height;
    bool traced = f->scene != NULL;
    if (!traced) rw = rh = 1;
    if (traced && (rw <= 0 || rh <= 0 || rw > 16384 || rh > 16384)) {
        fs_error_set(err, FS_ERR_VALUE, "present: render size %dx%d", rw, rh);
        goto fail;
    }
    if (p->rebuild) FS_TRY(present__pending(p, err)); /* before the swapchain goes */
    if (p->rebuild) {
        p->rebuild = false;
        FS_VK_TRY(vkDeviceWaitIdle(g->device));
        if (p->swap) FS_TRY(present__swapchain(p, err));
        else if (p->want_w > 0 && p->want_h > 0) {
            p->width = p->want_w;
            p->height = p->want_h;
        }
    }
    if (p->width <= 0 || p->height <= 0 || (p->swap && !p->sc)) return FS_OK; /* minimised */
    FS_TRY(present__outputs(p, rw, rh, err));
    if (traced) {
        job = malloc(sizeof *job);
        if (!job) {
            fs_error_set(err, FS_ERR_NOMEM, "out of memory");
            goto fail;
        }
        /* may wait for the device and move the scene's outputs: before this slot's set points at them */
        if (fs_gpu_trace_prepare(f->scene, f->render, rw, rh, job, err) != FS_OK) goto fail;
    }
    uint32_t box_px = 0, nov = 0;
    FS_TRY(present__overlay(p, s, f, rw, rh, traced, &box_px, &nov, err));
    if ((VkDeviceSize)box_px * 4 > s->boxes.size) {
        fs_vk_buffer_destroy(g, &s->boxes); /* this slot's last frame has finished */
        FS_TRY(fs_vk_buffer_create(g, (VkDeviceSize)box_px * 4 * 2, 0, FS_MEM_DEVICE, &s->boxes, err));
    }
    VkDeviceSize src_bytes = 16;
    VkBuffer src = traced ? fs_gpu_scene_color_buffer(f->scene, &src_bytes) : p->dummy.buffer;
    if (s->src_view) {
        vkDestroyBufferView(g->device, s->src_view, NULL);
        s->src_view = VK_NULL_HANDLE;
    } /* its frame is done */
    if (traced) {
        VkDeviceSize used = (VkDeviceSize)rw * (VkDeviceSize)rh * 16;
        if (used / 16 > g->limits.maxTexelBufferElements) {
            fs_error_set(err, FS_ERR_VALUE, "present: a %dx%d render exceeds the device's %u texel buffer elements", rw, rh,
                         g->limits.maxTexelBufferElements);
            goto fail;
        }
        VkBufferViewCreateInfo vci = { .sType = VK_STRUCTURE_TYPE_BUFFER_VIEW_CREATE_INFO, .buffer = src, .format = VK_FORMAT_R32G32B32A32_SFLOAT, .range = used };
        FS_VK_TRY(vkCreateBufferView(g->device, &vci, NULL, &s->src_view));
    }
    VkBufferView view = traced ? s->src_view : p->dummy.view;
    VkDescriptorBufferInfo dst_info = { .buffer = s->boxes.buffer, .range = VK_WHOLE_SIZE };
    VkBufferView cls_view = s->cls_view ? s->cls_view : p->dummy.view;
    VkWriteDescriptorSet writes[3] = {
        { .sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET, .dstSet = s->bind.set, .dstBinding = 0, .descriptorCount = 1, .descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, .pTexelBufferView = &view },
        { .sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET, .dstSet = s->bind.set, .dstBinding = 1, .descriptorCount = 1, .descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, .pBufferInfo = &dst_info },
        { .sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET, .dstSet = s->bind.set, .dstBinding = 3, .descriptorCount = 1, .descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, .pTexelBufferView = &cls_view },
    };
    vkUpdateDescriptorSets(g->device, 3, writes, 0, NULL);

    /* frame k-1 is presented now that frame k's host work is done (present__pending) */
    FS_TRY(present__pending(p, err));
    uint32_t image = 0;
    s->timing = (fs_gpu_present_timing){ .frame = p->frames, .render_width = traced ? rw : 0, .render_height = traced ? rh : 0, .out_width = p->width, .out_height = p->height };
    if (p->swap) {
        double t0 = present__now_ms();
        VkResult r = vkAcquireNextImageKHR(g->device, p->sc, UINT64_MAX, s->acquired, VK_NULL_HANDLE, &image);
        if (r == VK_ERROR_OUT_OF_DATE_KHR) {
            /* the window changed under us: rebuild at the next frame, skip this one */
            p->rebuild = true;
            if (job) {
                fs_gpu_trace_job_free(job);
                free(job);
            }
            return FS_OK;
        }
        if (r < 0) {
            fs_vk_error(err, r, "vkAcquireNextImageKHR", __FILE__, __LINE__);
            goto fail;
        }
        if (r == VK_SUBOPTIMAL_KHR) p->rebuild = true;
        s->timing.acquire_ms = present__now_ms() - t0;
    }

    VkCommandBuffer cb = s->cmd;
    FS_VK_TRY(vkResetFences(g->device, 1, &s->fence));
    FS_VK_TRY(vkResetCommandBuffer(cb, 0));
    VkCommandBufferBeginInfo bi = { .sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO, .flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT };
    FS_VK_TRY(vkBeginCommandBuffer(cb, &bi));
    if (p->queries) {
        vkCmdResetQueryPool(cb, p->queries, (uint32_t)(PRESENT_TS * si), PRESENT_TS);
        vkCmdWriteTimestamp(cb, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, p->queries, (uint32_t)(PRESENT_TS * si));
    }
    const VkPipelineStageFlags XFER = VK_PIPELINE_STAGE_TRANSFER_BIT, COMP = VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT;
    if (traced)
        for (int done_spp = 0; done_spp < job->spp; done_spp += job->batch) {
            uint32_t n = (uint32_t)(done_spp + job->batch > job->spp ? job->spp - done_spp : job->batch);
            fs_gpu_trace_record(f->scene, cb, job, (uint32_t)done_spp, n, done_spp == 0);
        }
    /* the trace's colour -> the copy into the RGBA32F image and the overlay pass; the overlay words
     * go in through the command buffer */
    VkMemoryBarrier mb = {
        .sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER,
        .srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_SHADER_READ_BIT,
        .dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_TRANSFER_READ_BIT | VK_ACCESS_TRANSFER_WRITE_BIT,
    };
    vkCmdPipelineBarrier(cb, COMP, COMP | XFER, 0, 1, &mb, 0, NULL, 0, NULL);
    if (p->queries) vkCmdWriteTimestamp(cb, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, p->queries, (uint32_t)(PRESENT_TS * si + 1));
    /* A window frame goes straight into the acquired swapchain image (the swapchain's format is the
     * output format); only a frame that is to be read back (fs_gpu_present_keep) is made in the
     * slot's output image and copied over: on lavapipe that copy of the whole window was 1-4 ms. */
    bool direct = p->swap && !p->keep_next;
    VkImage target = direct ? p->images[image] : s->out.image;
    p->keep_next = false;
    present__barrier(cb, target, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 0, VK_ACCESS_TRANSFER_WRITE_BIT, XFER, XFER);
    if (traced) {
        present__barrier(cb, p->src.image, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 0, VK_ACCESS_TRANSFER_WRITE_BIT, XFER, XFER);
        VkBufferImageCopy cp = {
            .bufferRowLength = (uint32_t)rw,
            .imageSubresource = { VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1 },
            .imageExtent = { (uint32_t)rw, (uint32_t)rh, 1 },
        };
        vkCmdCopyBufferToImage(cb, src, p->src.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &cp);
        present__barrier(cb, p->src.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_ACCESS_TRANSFER_WRITE_BIT,
                         VK_ACCESS_TRANSFER_READ_BIT, XFER, XFER);
        VkImageBlit blit = {
            .srcSubresource = { VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1 },
            .srcOffsets = { { 0, 0, 0 }, { rw, rh, 1 } },
            .dstSubresource = { VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1 },
            .dstOffsets = { { 0, 0, 0 }, { p->width, p->height, 1 } },
        };
        vkCmdBlitImage(cb, p->src.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, target, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &blit, p->filter);
    } else {
        VkClearColorValue cc = { .float32 = { f->background[0], f->background[1], f->background[2], 1.0f } };
        VkImageSubresourceRange range = { VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1 };
        vkCmdClearColorImage(cb, target, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, &cc, 1, &range);
    }
    if (p->queries) vkCmdWriteTimestamp(cb, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, p->queries, (uint32_t)(PRESENT_TS * si + 2));
    if (box_px > 0) {
        for (uint32_t off = 0; off < nov; off += 16384) {
            uint32_t n = nov - off < 16384 ? nov - off : 16384;
            vkCmdUpdateBuffer(cb, s->overlay.buffer, (VkDeviceSize)off * 4, (VkDeviceSize)n * 4, &p->ov[off]);
        }
        /* the overlay words (transfer) and the class buffer, written by the host before the submit
         * (which makes host writes visible) */
        VkMemoryBarrier ob = {
            .sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER,
            .srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT,
            .dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_UNIFORM_READ_BIT,
        };
        vkCmdPipelineBarrier(cb, XFER, COMP, 0, 1, &ob, 0, NULL, 0, NULL);
        vkCmdBindPipeline(cb, VK_PIPELINE_BIND_POINT_COMPUTE, p->prog.pipeline);
        vkCmdBindDescriptorSets(cb, VK_PIPELINE_BIND_POINT_COMPUTE, p->prog.layout, 0, 1, &s->bind.set, 0, NULL);
        vkCmdDispatch(cb, (box_px + 63) / 64, 1, 1);
        VkMemoryBarrier bb = {
            .sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER,
            .srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT,
            .dstAccessMask = VK_ACCESS_TRANSFER_READ_BIT,
        };
        vkCmdPipelineBarrier(cb, COMP, XFER, 0, 1, &bb, 0, NULL, 0, NULL);
        /* the boxes over the blitted picture (write after write on the output image: ordered) */
        VkMemoryBarrier ww = {
            .sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER,
            .srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT,
            .dstAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT,
        };
        vkCmdPipelineBarrier(cb, XFER, XFER, 0, 1, &ww, 0, NULL, 0, NULL);
        VkBufferImageCopy regions[PRESENT_MAX_BOXES];
        for (int i = 0; i < p->nbox; i++)
            regions[i] = (VkBufferImageCopy){
                .bufferOffset = (VkDeviceSize)p->ov[PRESENT_HDR + 8 * i + 4] * 4,
                .bufferRowLength = (uint32_t)p->box[i].w,
                .imageSubresource = { VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1 },
                .imageOffset = { p->box[i].x, p->box[i].y, 0 },
                .imageExtent = { (uint32_t)p->box[i].w, (uint32_t)p->box[i].h, 1 },
            };
        vkCmdCopyBufferToImage(cb, s->boxes.buffer, target, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, (uint32_t)p->nbox, regions);
    }
    if (p->queries) vkCmdWriteTimestamp(cb, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, p->queries, (uint32_t)(PRESENT_TS * si + 3));
    if (direct) {
        present__barrier(cb, target, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR, VK_ACCESS_TRANSFER_WRITE_BIT, 0, XFER,
                         VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT);
    } else {
        present__barrier(cb, s->out.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_ACCESS_TRANSFER_WRITE_BIT,
                         VK_ACCESS_TRANSFER_READ_BIT, XFER, XFER);
    }
    p->last_kept = !direct;
    if (p->swap && !direct) {
        VkImage sw = p->images[image];
        present__barrier(cb, sw, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 0, VK_ACCESS_TRANSFER_WRITE_BIT, XFER, XFER);
        VkImageCopy ic = {
            .srcSubresource = { VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1 },
            .dstSubresource = { VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1 },
            .extent = { (uint32_t)p->width, (uint32_t)p->height, 1 },
        };
        vkCmdCopyImage(cb, s->out.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, sw, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &ic);
        present__barrier(cb, sw, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR, VK_ACCESS_TRANSFER_WRITE_BIT, 0, XFER,
                         VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT);
    }
    if (p->queries) {
        vkCmdWriteTimestamp(cb, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, p->queries, (uint32_t)(PRESENT_TS * si + 4));
        vkCmdCopyQueryPoolResults(cb, p->queries, (uint32_t)(PRESENT_TS * si), PRESENT_TS, s->stamps.buffer, 0, 8,
                                  VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT);
        VkMemoryBarrier hb = { .sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER, .srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT, .dstAccessMask = VK_ACCESS_HOST_READ_BIT };
        vkCmdPipelineBarrier(cb, XFER, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &hb, 0, NULL, 0, NULL);
    }
    FS_VK_TRY(vkEndCommandBuffer(cb));
    VkPipelineStageFlags wait_stage = XFER;
    VkSubmitInfo sub = {
        .sType = VK_STRUCTURE_TYPE_SUBMIT_INFO,
        .commandBufferCount = 1,
        .pCommandBuffers = &cb,
        .waitSemaphoreCount = p->swap ? 1 : 0,
        .pWaitSemaphores = &s->acquired,
        .pWaitDstStageMask = &wait_stage,
        .signalSemaphoreCount = p->swap ? 1 : 0,
        .pSignalSemaphores = &p->rendered[image],
    };
    FS_VK_TRY(vkQueueSubmit(g->queue, 1, &sub, s->fence));
    s->busy = true;
    p->last = si;
    p->next = (si + 1) % p->slots;
    p->frames++;
    if (p->swap) {
        p->pending = true;
        p->pending_slot = si;
        p->pending_image = image;
        /* a loading screen is shown at once: the host's next work is loading, not a frame */
        if (!traced && present__pending(p, err) != FS_OK) goto fail;
    }
    if (job) {
        fs_gpu_trace_job_free(job);
        free(job);
    }
    return FS_OK;
fail:
    if (job) {
        fs_gpu_trace_job_free(job);
        free(job);
    }
    return err->status;
}

fs_status fs_gpu_present_flush(fs_gpu_present *p, fs_gpu_present_timing *out, int cap, int *n, fs_error *err)
{
    fs_error local;
    if (!err) err = &local;
    if (n) *n = 0;
    if (present__pending(p, err) != FS_OK) return err->status;
    /* oldest first: the slots after the next one, in submission order */
    for (int k = 0; k < p->slots; k++) {
        int i = (p->next + k) % p->slots;
        fs_gpu_present_timing t;
        fs_status st = present__wait_slot(p, i, &t, err);
        if (st != FS_OK) return st;
        if (t.valid && out && n && *n < cap) out[(*n)++] = t;
    }
    return FS_OK;
}

fs_status fs_gpu_present_read(fs_gpu_present *p, uint8_t **rgb, int *width, int *height, fs_error *err)
{
    fs_error local;
    if (!err) err = &local;
    *rgb = NULL;
    if (p->last < 0) return fs_error_set(err, FS_ERR_VALUE, "present: no frame to read yet");
    if (!p->last_kept) return fs_error_set(err, FS_ERR_VALUE, "present: the last frame went straight to the window (fs_gpu_present_keep before it)");
    present_slot *s = &p->slot[p->last];
    fs_gpu *g = p->g;
    if (s->busy) FS_VK_TRY(vkWaitForFences(g->device, 1, &s->fence, VK_TRUE, UINT64_MAX));
    {
        int w = s->out.width, h = s->out.height;
        size_t n = (size_t)w * (size_t)h;
        fs_vk_buffer staging;
        fs_status st = fs_vk_buffer_create(g, (VkDeviceSize)n * 4, 0, FS_MEM_HOST, &staging, err);
        if (st != FS_OK) return st;
        /* the output image stays in TRANSFER_SRC layout after its frame */
        if ((st = fs_vk_cmd_begin(g, err)) == FS_OK) {
            VkBufferImageCopy cp = { .imageSubresource = { VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1 }, .imageExtent = { (uint32_t)w, (uint32_t)h, 1 } };
            vkCmdCopyImageToBuffer(g->cmd, s->out.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, staging.buffer, 1, &cp);
            VkMemoryBarrier mb = { .sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER, .srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT, .dstAccessMask = VK_ACCESS_HOST_READ_BIT };
            vkCmdPipelineBarrier(g->cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &mb, 0, NULL, 0, NULL);
            st = fs_vk_cmd_submit_wait(g, err);
        }
        uint8_t *out = st == FS_OK ? malloc(n * 3 + 1) : NULL;
        if (st == FS_OK && !out) st = fs_error_set(err, FS_ERR_NOMEM, "out of memory");
        if (st == FS_OK) {
            const uint8_t *px = staging.map;
            for (size_t i = 0; i < n; i++) {
                out[3 * i + 0] = px[4 * i + (p->bgra ? 2 : 0)];
                out[3 * i + 1] = px[4 * i + 1];
                out[3 * i + 2] = px[4 * i + (p->bgra ? 0 : 2)];
            }
        }
        fs_vk_buffer_destroy(g, &staging);
        if (st != FS_OK) {
            free(out);
            return st;
        }
        *rgb = out;
        *width = w;
        *height = h;
    }
    return FS_OK;
fail:
    return err->status;
}
