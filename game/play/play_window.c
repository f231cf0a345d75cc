/* play_window.c - the window of `foldspace play`: GLFW for the window and input, its own small Vulkan
 * instance and device for presentation only. Each frame the GPU tracer (engine/gpu, a separate
 * context) renders into a host fs_frame at a render resolution that adapts to hold the target frame
 * rate (lavapipe is slow); the frame is converted to 8-bit, scaled to the window and copied into a
 * B8G8R8A8_UNORM swapchain image with vkCmdCopyBufferToImage. Simple and robust: no graphics
 * pipeline, no shaders, one frame in flight. The simulation runs in fixed ticks from an accumulator
 * (fs_nav_clock); the window only paces it. */
#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>
#include <stdlib.h>

#include "play_local.h"

#define PV_CHECK(call, what)                                                                      \
    do {                                                                                          \
        VkResult r_ = (call);                                                                     \
        if (r_ != VK_SUCCESS) {                                                                   \
            fprintf(stderr, "play: %s failed (VkResult %d) at %s:%d\n", what, (int)r_, __FILE__, __LINE__); \
            return false;                                                                         \
        }                                                                                         \
    } while (0)

typedef struct pv {
    GLFWwindow *win;
    VkInstance inst;
    VkSurfaceKHR surf;
    VkPhysicalDevice pd;
    VkDevice dev;
    uint32_t qf;
    VkQueue q;
    VkSwapchainKHR sc;
    VkFormat fmt;
    bool rgba;                 /* R8G8B8A8 instead of B8G8R8A8 */
    VkExtent2D ext;
    uint32_t nimg;
    VkImage img[16];
    VkCommandPool pool;
    VkCommandBuffer cb;
    VkFence fence;
    VkSemaphore acq, done;
    VkBuffer buf;
    VkDeviceMemory mem;
    void *map;
    VkDeviceSize bufsize;
    bool resized;
    VkDebugUtilsMessengerEXT messenger;
} pv;

/* With FS_VALIDATION=1 (the tests) validation messages are printed and counted; any fails the run. */
static unsigned pv__messages;
static VKAPI_ATTR VkBool32 VKAPI_CALL pv__on_message(VkDebugUtilsMessageSeverityFlagBitsEXT sev, VkDebugUtilsMessageTypeFlagsEXT type,
                                                     const VkDebugUtilsMessengerCallbackDataEXT *data, void *user)
{
    (void)type; (void)user;
    if (sev >= VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT) {
        fprintf(stderr, "play: vulkan validation: %s\n", data && data->pMessage ? data->pMessage : "?");
        pv__messages++;
    }
    return VK_FALSE;
}

static void pv__on_resize(GLFWwindow *w, int width, int height)
{
    (void)width; (void)height;
    pv *p = glfwGetWindowUserPointer(w);
    if (p) p->resized = true;
}

static bool pv__instance(pv *p)
{
    uint32_t next = 0;
    const char **gext = glfwGetRequiredInstanceExtensions(&next);
    if (!gext) { fprintf(stderr, "play: GLFW has no Vulkan surface support here\n"); return false; }
    const char *ext[16];
    if (next > 15) next = 15;
    for (uint32_t i = 0; i < next; i++) ext[i] = gext[i];
    const char *val = getenv("FS_VALIDATION");
    bool want_debug = val && val[0] == '1';
    if (want_debug) {
        uint32_t ne = 0;
        vkEnumerateInstanceExtensionProperties(NULL, &ne, NULL);
        VkExtensionProperties props[256];
        if (ne > 256) ne = 256;
        vkEnumerateInstanceExtensionProperties(NULL, &ne, props);
        want_debug = false;
        for (uint32_t i = 0; i < ne; i++) if (!strcmp(props[i].extensionName, VK_EXT_DEBUG_UTILS_EXTENSION_NAME)) want_debug = true;
        if (want_debug) ext[next++] = VK_EXT_DEBUG_UTILS_EXTENSION_NAME;
    }
    VkApplicationInfo app = { .sType = VK_STRUCTURE_TYPE_APPLICATION_INFO, .pApplicationName = "foldspace play",
                              .apiVersion = VK_API_VERSION_1_1 };
    VkInstanceCreateInfo ci = { .sType = VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO, .pApplicationInfo = &app,
                                .enabledExtensionCount = next, .ppEnabledExtensionNames = ext };
    PV_CHECK(vkCreateInstance(&ci, NULL, &p->inst), "vkCreateInstance");
    if (want_debug) {
        PFN_vkCreateDebugUtilsMessengerEXT create =
            (PFN_vkCreateDebugUtilsMessengerEXT)vkGetInstanceProcAddr(p->inst, "vkCreateDebugUtilsMessengerEXT");
        VkDebugUtilsMessengerCreateInfoEXT mi = {
            .sType = VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT,
            .messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT,
            .messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                           VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT,
            .pfnUserCallback = pv__on_message };
        if (create) create(p->inst, &mi, NULL, &p->messenger);
    }
    PV_CHECK(glfwCreateWindowSurface(p->inst, p->win, NULL, &p->surf), "glfwCreateWindowSurface");
    return true;
}

static bool pv__device(pv *p)
{
    uint32_t n = 0;
    vkEnumeratePhysicalDevices(p->inst, &n, NULL);
    VkPhysicalDevice pds[16];
    if (n > 16) n = 16;
    vkEnumeratePhysicalDevices(p->inst, &n, pds);
    int best = -1, best_score = -1;
    uint32_t best_qf = 0;
    for (uint32_t i = 0; i < n; i++) {
        uint32_t nq = 0;
        vkGetPhysicalDeviceQueueFamilyProperties(pds[i], &nq, NULL);
        VkQueueFamilyProperties qp[16];
        if (nq > 16) nq = 16;
        vkGetPhysicalDeviceQueueFamilyProperties(pds[i], &nq, qp);
        for (uint32_t k = 0; k < nq; k++) {
            VkBool32 present = VK_FALSE;
            vkGetPhysicalDeviceSurfaceSupportKHR(pds[i], k, p->surf, &present);
            if (!present || !(qp[k].queueFlags & (VK_QUEUE_GRAPHICS_BIT | VK_QUEUE_COMPUTE_BIT | VK_QUEUE_TRANSFER_BIT))) continue;
            VkPhysicalDeviceProperties pr;
            vkGetPhysicalDeviceProperties(pds[i], &pr);
            int score = pr.deviceType == VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU ? 3 : pr.deviceType == VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU ? 2 : 1;
            if (score > best_score) { best = (int)i; best_score = score; best_qf = k; }
            break;
        }
    }
    if (best < 0) { fprintf(stderr, "play: no Vulkan device can present to this window\n"); return false; }
    p->pd = pds[best];
    p->qf = best_qf;
    float prio = 1.0f;
    VkDeviceQueueCreateInfo qci = { .sType = VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO, .queueFamilyIndex = p->qf,
                                    .queueCount = 1, .pQueuePriorities = &prio };
    const char *dext[] = { VK_KHR_SWAPCHAIN_EXTENSION_NAME };
    VkDeviceCreateInfo dci = { .sType = VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO, .queueCreateInfoCount = 1, .pQueueCreateInfos = &qci,
                               .enabledExtensionCount = 1, .ppEnabledExtensionNames = dext };
    PV_CHECK(vkCreateDevice(p->pd, &dci, NULL, &p->dev), "vkCreateDevice");
    vkGetDeviceQueue(p->dev, p->qf, 0, &p->q);
    VkCommandPoolCreateInfo pci = { .sType = VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO,
                                    .flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT, .queueFamilyIndex = p->qf };
    PV_CHECK(vkCreateCommandPool(p->dev, &pci, NULL, &p->pool), "vkCreateCommandPool");
    VkCommandBufferAllocateInfo ai = { .sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO, .commandPool = p->pool,
                                       .level = VK_COMMAND_BUFFER_LEVEL_PRIMARY, .commandBufferCount = 1 };
    PV_CHECK(vkAllocateCommandBuffers(p->dev, &ai, &p->cb), "vkAllocateCommandBuffers");
    VkFenceCreateInfo fci = { .sType = VK_STRUCTURE_TYPE_FENCE_CREATE_INFO, .flags = VK_FENCE_CREATE_SIGNALED_BIT };
    PV_CHECK(vkCreateFence(p->dev, &fci, NULL, &p->fence), "vkCreateFence");
    VkSemaphoreCreateInfo sci = { .sType = VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO };
    PV_CHECK(vkCreateSemaphore(p->dev, &sci, NULL, &p->acq), "vkCreateSemaphore");
    PV_CHECK(vkCreateSemaphore(p->dev, &sci, NULL, &p->done), "vkCreateSemaphore");
    return true;
}

static void pv__destroy_swapchain(pv *p)
{
    if (p->buf) vkDestroyBuffer(p->dev, p->buf, NULL);
    if (p->mem) { vkUnmapMemory(p->dev, p->mem); vkFreeMemory(p->dev, p->mem, NULL); }
    p->buf = VK_NULL_HANDLE;
    p->mem = VK_NULL_HANDLE;
    p->map = NULL;
}

static bool pv__swapchain(pv *p)
{
    vkDeviceWaitIdle(p->dev);
    pv__destroy_swapchain(p);
    VkSurfaceCapabilitiesKHR caps;
    PV_CHECK(vkGetPhysicalDeviceSurfaceCapabilitiesKHR(p->pd, p->surf, &caps), "vkGetPhysicalDeviceSurfaceCapabilitiesKHR");
    uint32_t nf = 0;
    vkGetPhysicalDeviceSurfaceFormatsKHR(p->pd, p->surf, &nf, NULL);
    VkSurfaceFormatKHR fm[64];
    if (nf > 64) nf = 64;
    vkGetPhysicalDeviceSurfaceFormatsKHR(p->pd, p->surf, &nf, fm);
    if (nf == 0) { fprintf(stderr, "play: the surface has no formats (Xvfb needs depth 24)\n"); return false; }
    /* UNORM: we write sRGB-encoded bytes ourselves (fs_linear_to_srgb8), as the tracers' PNGs do */
    int pick = -1;
    for (uint32_t i = 0; i < nf; i++) if (fm[i].format == VK_FORMAT_B8G8R8A8_UNORM) pick = (int)i;
    if (pick < 0) for (uint32_t i = 0; i < nf; i++) if (fm[i].format == VK_FORMAT_R8G8B8A8_UNORM) pick = (int)i;
    if (pick < 0) pick = 0;
    p->fmt = fm[pick].format;
    p->rgba = p->fmt == VK_FORMAT_R8G8B8A8_UNORM || p->fmt == VK_FORMAT_R8G8B8A8_SRGB;
    int fw, fh;
    glfwGetFramebufferSize(p->win, &fw, &fh);
    VkExtent2D ext = caps.currentExtent;
    if (ext.width == 0xFFFFFFFFu) { ext.width = (uint32_t)fw; ext.height = (uint32_t)fh; }
    if (ext.width < caps.minImageExtent.width) ext.width = caps.minImageExtent.width;
    if (ext.height < caps.minImageExtent.height) ext.height = caps.minImageExtent.height;
    if (ext.width > caps.maxImageExtent.width) ext.width = caps.maxImageExtent.width;
    if (ext.height > caps.maxImageExtent.height) ext.height = caps.maxImageExtent.height;
    if (ext.width == 0 || ext.height == 0) return true; /* minimized: try again later */
    p->ext = ext;
    if (!(caps.supportedUsageFlags & VK_IMAGE_USAGE_TRANSFER_DST_BIT)) { fprintf(stderr, "play: swapchain images cannot be copied to\n"); return false; }
    uint32_t npm = 0;
    vkGetPhysicalDeviceSurfacePresentModesKHR(p->pd, p->surf, &npm, NULL);
    VkPresentModeKHR pm[16];
    if (npm > 16) npm = 16;
    vkGetPhysicalDeviceSurfacePresentModesKHR(p->pd, p->surf, &npm, pm);
    VkPresentModeKHR mode = VK_PRESENT_MODE_FIFO_KHR;
    for (uint32_t i = 0; i < npm; i++) if (pm[i] == VK_PRESENT_MODE_IMMEDIATE_KHR) mode = pm[i];
    for (uint32_t i = 0; i < npm; i++) if (pm[i] == VK_PRESENT_MODE_MAILBOX_KHR) mode = pm[i];
    VkCompositeAlphaFlagBitsKHR alpha = VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR;
    if (!(caps.supportedCompositeAlpha & alpha))
        for (uint32_t b = 1; b; b <<= 1) if (caps.supportedCompositeAlpha & b) { alpha = (VkCompositeAlphaFlagBitsKHR)b; break; }
    uint32_t count = caps.minImageCount + 1;
    if (caps.maxImageCount && count > caps.maxImageCount) count = caps.maxImageCount;
    VkSwapchainKHR old = p->sc;
    VkSwapchainCreateInfoKHR ci = { .sType = VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR, .surface = p->surf, .minImageCount = count,
                                    .imageFormat = p->fmt, .imageColorSpace = fm[pick].colorSpace, .imageExtent = ext,
                                    .imageArrayLayers = 1, .imageUsage = VK_IMAGE_USAGE_TRANSFER_DST_BIT,
                                    .imageSharingMode = VK_SHARING_MODE_EXCLUSIVE, .preTransform = caps.currentTransform,
                                    .compositeAlpha = alpha, .presentMode = mode, .clipped = VK_TRUE, .oldSwapchain = old };
    PV_CHECK(vkCreateSwapchainKHR(p->dev, &ci, NULL, &p->sc), "vkCreateSwapchainKHR");
    if (old) vkDestroySwapchainKHR(p->dev, old, NULL);
    p->nimg = 16;
    PV_CHECK(vkGetSwapchainImagesKHR(p->dev, p->sc, &p->nimg, p->img), "vkGetSwapchainImagesKHR");
    /* staging buffer */
    p->bufsize = (VkDeviceSize)ext.width * ext.height * 4;
    VkBufferCreateInfo bci = { .sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO, .size = p->bufsize,
                               .usage = VK_BUFFER_USAGE_TRANSFER_SRC_BIT, .sharingMode = VK_SHARING_MODE_EXCLUSIVE };
    PV_CHECK(vkCreateBuffer(p->dev, &bci, NULL, &p->buf), "vkCreateBuffer");
    VkMemoryRequirements req;
    vkGetBufferMemoryRequirements(p->dev, p->buf, &req);
    VkPhysicalDeviceMemoryProperties mp;
    vkGetPhysicalDeviceMemoryProperties(p->pd, &mp);
    uint32_t type = UINT32_MAX;
    VkMemoryPropertyFlags want = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
    for (uint32_t i = 0; i < mp.memoryTypeCount; i++)
        if ((req.memoryTypeBits & (1u << i)) && (mp.memoryTypes[i].propertyFlags & want) == want) { type = i; break; }
    if (type == UINT32_MAX) { fprintf(stderr, "play: no host-visible memory\n"); return false; }
    VkMemoryAllocateInfo mai = { .sType = VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO, .allocationSize = req.size, .memoryTypeIndex = type };
    PV_CHECK(vkAllocateMemory(p->dev, &mai, NULL, &p->mem), "vkAllocateMemory");
    PV_CHECK(vkBindBufferMemory(p->dev, p->buf, p->mem, 0), "vkBindBufferMemory");
    PV_CHECK(vkMapMemory(p->dev, p->mem, 0, p->bufsize, 0, &p->map), "vkMapMemory");
    p->resized = false;
    return true;
}

static void pv__destroy(pv *p)
{
    if (p->dev) {
        vkDeviceWaitIdle(p->dev);
        pv__destroy_swapchain(p);
        if (p->sc) vkDestroySwapchainKHR(p->dev, p->sc, NULL);
        if (p->acq) vkDestroySemaphore(p->dev, p->acq, NULL);
        if (p->done) vkDestroySemaphore(p->dev, p->done, NULL);
        if (p->fence) vkDestroyFence(p->dev, p->fence, NULL);
        if (p->pool) vkDestroyCommandPool(p->dev, p->pool, NULL);
        vkDestroyDevice(p->dev, NULL);
    }
    if (p->surf) vkDestroySurfaceKHR(p->inst, p->surf, NULL);
    if (p->messenger) {
        PFN_vkDestroyDebugUtilsMessengerEXT destroy =
            (PFN_vkDestroyDebugUtilsMessengerEXT)vkGetInstanceProcAddr(p->inst, "vkDestroyDebugUtilsMessengerEXT");
        if (destroy) destroy(p->inst, p->messenger, NULL);
    }
    if (p->inst) vkDestroyInstance(p->inst, NULL);
    if (p->win) glfwDestroyWindow(p->win);
}

/* Scale the frame (nearest) into the staging buffer as 8-bit sRGB in the swapchain's byte order. */
static void pv__fill(pv *p, const fs_frame *f)
{
    uint8_t lut[4096];
    for (int i = 0; i < 4096; i++) lut[i] = fs_linear_to_srgb8((float)i / 4095.0f);
    uint8_t *dst = p->map;
    uint32_t W = p->ext.width, H = p->ext.height;
    for (uint32_t y = 0; y < H; y++) {
        int sy = (int)((uint64_t)y * (uint64_t)f->height / H);
        const float *row = &f->rgb[3 * (size_t)sy * (size_t)f->width];
        uint8_t *out = dst + (size_t)y * W * 4;
        for (uint32_t x = 0; x < W; x++) {
            int sx = (int)((uint64_t)x * (uint64_t)f->width / W);
            const float *c = &row[3 * sx];
            uint8_t rgb[3];
            for (int k = 0; k < 3; k++) {
                float v = c[k] < 0 ? 0 : c[k] > 1 ? 1 : c[k];
                rgb[k] = lut[(int)(v * 4095.0f + 0.5f)];
            }
            out[4 * x + 0] = p->rgba ? rgb[0] : rgb[2];
            out[4 * x + 1] = rgb[1];
            out[4 * x + 2] = p->rgba ? rgb[2] : rgb[0];
            out[4 * x + 3] = 255;
        }
    }
}

static bool pv__present(pv *p, const fs_frame *f)
{
    if (p->resized || !p->map) { if (!pv__swapchain(p)) return false; if (!p->map) return true; }
    PV_CHECK(vkWaitForFences(p->dev, 1, &p->fence, VK_TRUE, UINT64_MAX), "vkWaitForFences");
    uint32_t idx;
    VkResult r = vkAcquireNextImageKHR(p->dev, p->sc, UINT64_MAX, p->acq, VK_NULL_HANDLE, &idx);
    if (r == VK_ERROR_OUT_OF_DATE_KHR) { p->resized = true; return true; }
    if (r != VK_SUCCESS && r != VK_SUBOPTIMAL_KHR) { fprintf(stderr, "play: vkAcquireNextImageKHR %d\n", (int)r); return false; }
    PV_CHECK(vkResetFences(p->dev, 1, &p->fence), "vkResetFences");
    pv__fill(p, f);
    vkResetCommandBuffer(p->cb, 0);
    VkCommandBufferBeginInfo bi = { .sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO, .flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT };
    PV_CHECK(vkBeginCommandBuffer(p->cb, &bi), "vkBeginCommandBuffer");
    VkImageSubresourceRange range = { VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1 };
    VkImageMemoryBarrier b1 = { .sType = VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER, .srcAccessMask = 0,
                                .dstAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT, .oldLayout = VK_IMAGE_LAYOUT_UNDEFINED,
                                .newLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, .srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED,
                                .dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED, .image = p->img[idx], .subresourceRange = range };
    vkCmdPipelineBarrier(p->cb, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 0, NULL, 0, NULL, 1, &b1);
    VkBufferImageCopy cp = { .bufferOffset = 0, .imageSubresource = { VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1 },
                             .imageExtent = { p->ext.width, p->ext.height, 1 } };
    vkCmdCopyBufferToImage(p->cb, p->buf, p->img[idx], VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &cp);
    VkImageMemoryBarrier b2 = b1;
    b2.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    b2.dstAccessMask = 0;
    b2.oldLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
    b2.newLayout = VK_IMAGE_LAYOUT_PRESENT_SRC_KHR;
    vkCmdPipelineBarrier(p->cb, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, 0, 0, NULL, 0, NULL, 1, &b2);
    PV_CHECK(vkEndCommandBuffer(p->cb), "vkEndCommandBuffer");
    VkPipelineStageFlags ws = VK_PIPELINE_STAGE_TRANSFER_BIT;
    VkSubmitInfo si = { .sType = VK_STRUCTURE_TYPE_SUBMIT_INFO, .waitSemaphoreCount = 1, .pWaitSemaphores = &p->acq,
                        .pWaitDstStageMask = &ws, .commandBufferCount = 1, .pCommandBuffers = &p->cb,
                        .signalSemaphoreCount = 1, .pSignalSemaphores = &p->done };
    PV_CHECK(vkQueueSubmit(p->q, 1, &si, p->fence), "vkQueueSubmit");
    VkPresentInfoKHR pi = { .sType = VK_STRUCTURE_TYPE_PRESENT_INFO_KHR, .waitSemaphoreCount = 1, .pWaitSemaphores = &p->done,
                            .swapchainCount = 1, .pSwapchains = &p->sc, .pImageIndices = &idx };
    r = vkQueuePresentKHR(p->q, &pi);
    if (r == VK_ERROR_OUT_OF_DATE_KHR || r == VK_SUBOPTIMAL_KHR) p->resized = true;
    else if (r != VK_SUCCESS) { fprintf(stderr, "play: vkQueuePresentKHR %d\n", (int)r); return false; }
    return true;
}

int play_window_run(play_game *g, const play_opts *o)
{
    if (!glfwInit()) { fprintf(stderr, "play: cannot open a window (no display?); use --headless\n"); return 2; }
    int rc = 0;
    pv p = { 0 };
    fs_frame *frame = NULL;
    glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
    glfwWindowHint(GLFW_RESIZABLE, GLFW_TRUE);
    p.win = glfwCreateWindow(o->width, o->height, "foldspace", NULL, NULL);
    if (!p.win) { fprintf(stderr, "play: glfwCreateWindow failed\n"); glfwTerminate(); return 2; }
    glfwSetWindowUserPointer(p.win, &p);
    glfwSetFramebufferSizeCallback(p.win, pv__on_resize);
    if (!glfwVulkanSupported() || !pv__instance(&p) || !pv__device(&p) || !pv__swapchain(&p)) { rc = 2; goto out; }
    if (!g->replaying) glfwSetInputMode(p.win, GLFW_CURSOR, GLFW_CURSOR_DISABLED);
    double mx = 0, my = 0;
    glfwGetCursorPos(p.win, &mx, &my);
    double prev = glfwGetTime(), last_title = -1, ema = 1.0 / 30.0, scale = 0.5;
    double target = o->target_fps > 0 ? o->target_fps : 30;
    bool pending_shot = false, f12_down = false;
    int frames = 0;
    for (;;) {
        glfwPollEvents();
        if (glfwWindowShouldClose(p.win) || glfwGetKey(p.win, GLFW_KEY_ESCAPE) == GLFW_PRESS) break;
        if (o->max_frames > 0 && frames >= o->max_frames) break;
        double now = glfwGetTime(), dt = now - prev;
        prev = now;
        /* live input, sampled once per frame; look deltas go to the first tick of the frame */
        fs_nav_input live = { 0 };
        live.fwd = (float)((glfwGetKey(p.win, GLFW_KEY_W) == GLFW_PRESS) - (glfwGetKey(p.win, GLFW_KEY_S) == GLFW_PRESS));
        live.side = (float)((glfwGetKey(p.win, GLFW_KEY_D) == GLFW_PRESS) - (glfwGetKey(p.win, GLFW_KEY_A) == GLFW_PRESS));
        if (glfwGetKey(p.win, GLFW_KEY_SPACE) == GLFW_PRESS) live.buttons |= FS_NAV_BTN_JUMP;
        bool f12 = glfwGetKey(p.win, GLFW_KEY_F12) == GLFW_PRESS;
        if (f12 && !f12_down) live.buttons |= FS_NAV_BTN_SHOT;
        f12_down = f12;
        double cx, cy;
        glfwGetCursorPos(p.win, &cx, &cy);
        const double sens = 0.0025;
        live.yaw = (float)(-(cx - mx) * sens);
        live.pitch = (float)(-(cy - my) * sens);
        mx = cx;
        my = cy;
        int n = fs_nav_clock_advance(&g->clock, dt);
        for (int k = 0; k < n; k++) {
            bool shot = false;
            play_game_tick(g, &live, &shot);
            pending_shot |= shot;
            live.yaw = live.pitch = 0;
            live.buttons &= ~FS_NAV_BTN_SHOT;
        }
        /* render at an adaptive fraction of the window size (lavapipe cannot do 1280x720 at 30 fps) */
        int fw, fh;
        glfwGetFramebufferSize(p.win, &fw, &fh);
        if (fw <= 0 || fh <= 0) { glfwWaitEventsTimeout(0.1); continue; }
        int rw = (int)(fw * scale), rh = (int)(fh * scale);
        if (rw < 64) rw = 64;
        if (rh < 36) rh = 36;
        if (!frame || frame->width != rw || frame->height != rh) {
            fs_frame_destroy(frame);
            frame = fs_frame_create(rw, rh);
            if (!frame) { rc = 2; break; }
        }
        play_game_render(g, frame, 1.0 / ema, true);
        if (pending_shot) {
            fs_error err = { 0 };
            if (play_game_screenshot(g, o->shots ? o->shots : "play_shot", frame, &err) != FS_OK) fprintf(stderr, "play: %s\n", err.msg);
            pending_shot = false;
        }
        if (!pv__present(&p, frame)) { rc = 2; break; }
        frames++;
        double ft = glfwGetTime() - now;
        ema = 0.9 * ema + 0.1 * ft;
        if (ema > 1.15 / target && scale > 0.2) scale *= 0.9;
        else if (ema < 0.7 / target && scale < 1.0) scale = fmin(1.0, scale * 1.05);
        if (now - last_title > 0.25) {
            char line[256];
            play_game_hud(g, 1.0 / ema, rw, rh, line, sizeof line);
            char title[300];
            snprintf(title, sizeof title, "foldspace - %s", line);
            glfwSetWindowTitle(p.win, title);
            last_title = now;
        }
        if (g->replaying && play_game_replay_done(g)) break;
    }
    if (!o->quiet) printf("window: %d frames, last render %dx%d\n", frames, frame ? frame->width : 0, frame ? frame->height : 0);
out:
    fs_frame_destroy(frame);
    pv__destroy(&p);
    glfwTerminate();
    if (pv__messages) {
        fprintf(stderr, "play: %u Vulkan validation message(s) from the presenter\n", pv__messages);
        if (rc == 0) rc = 3;
    }
    return rc;
}
