/* fs_vk.c - the Vulkan side of the GPU module: instance (validation layer and a counting debug
 * messenger when asked), device choice, queue, command buffer, buffers, compute programs and one
 * timed dispatch. Every failure returns an fs_error naming the call and its VkResult. */
#if defined(__SANITIZE_ADDRESS__)
#include <dlfcn.h>
#endif
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fs_gpu_local.h"

/* The generated SPIR-V headers (shaders/CMakeLists.txt). */
#include "fs_trace_comp.h"
#include "fs_trace_ubo_comp.h"
#include "fs_trace_texel_comp.h"

static atomic_uint g_validation_messages;

uint32_t fs_gpu_validation_message_count(void) { return atomic_load(&g_validation_messages); }

const char *fs_vk_result_name(VkResult r)
{
    switch (r) {
#define R(x) \
    case x: return #x;
        R(VK_SUCCESS)
        R(VK_NOT_READY)
        R(VK_TIMEOUT)
        R(VK_EVENT_SET)
        R(VK_EVENT_RESET)
        R(VK_INCOMPLETE)
        R(VK_ERROR_OUT_OF_HOST_MEMORY)
        R(VK_ERROR_OUT_OF_DEVICE_MEMORY)
        R(VK_ERROR_INITIALIZATION_FAILED)
        R(VK_ERROR_DEVICE_LOST)
        R(VK_ERROR_MEMORY_MAP_FAILED)
        R(VK_ERROR_LAYER_NOT_PRESENT)
        R(VK_ERROR_EXTENSION_NOT_PRESENT)
        R(VK_ERROR_FEATURE_NOT_PRESENT)
        R(VK_ERROR_INCOMPATIBLE_DRIVER)
        R(VK_ERROR_TOO_MANY_OBJECTS)
        R(VK_ERROR_FORMAT_NOT_SUPPORTED)
        R(VK_ERROR_FRAGMENTED_POOL)
        R(VK_ERROR_UNKNOWN)
        R(VK_ERROR_OUT_OF_POOL_MEMORY)
        R(VK_ERROR_INVALID_EXTERNAL_HANDLE)
        R(VK_ERROR_FRAGMENTATION)
        R(VK_ERROR_INVALID_OPAQUE_CAPTURE_ADDRESS)
#undef R
    default: return "VK_RESULT_UNKNOWN";
    }
}

fs_status fs_vk_error(fs_error *err, VkResult r, const char *call, const char *file, int line)
{
    const char *base = strrchr(file, '/');
    return fs_error_set(err, FS_ERR_DEVICE, "%s:%d: %s failed: %s (%d)", base ? base + 1 : file, line,
                        call, fs_vk_result_name(r), (int)r);
}

const char *fs_gpu_scene_access_name(fs_gpu_scene_access a)
{
    switch (a) {
    case FS_GPU_SCENE_TEXEL: return "texel";
    case FS_GPU_SCENE_UBO: return "ubo";
    case FS_GPU_SCENE_STORAGE: return "storage";
    default: return "auto";
    }
}

const char *fs_gpu_device_type_name(fs_gpu_device_type t)
{
    switch (t) {
    case FS_GPU_DEVICE_INTEGRATED: return "integrated GPU";
    case FS_GPU_DEVICE_DISCRETE: return "discrete GPU";
    case FS_GPU_DEVICE_VIRTUAL: return "virtual GPU";
    case FS_GPU_DEVICE_CPU: return "CPU";
    default: return "other";
    }
}

static VKAPI_ATTR VkBool32 VKAPI_CALL debug_callback(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                     VkDebugUtilsMessageTypeFlagsEXT types,
                                                     const VkDebugUtilsMessengerCallbackDataEXT *data,
                                                     void *user)
{
    (void)user;
    if (!(severity & (VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT)))
        return VK_FALSE;
    /* The loader's own general warnings (e.g. "env var VK_INSTANCE_LAYERS defined and adding layers",
     * which the test environment causes on purpose) are shown but not counted: they are not
     * validation messages. Loader errors and everything from the layers count. */
    bool loader_note = types == VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT &&
                       !(severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT) && data && data->pMessageIdName &&
                       strcmp(data->pMessageIdName, "Loader Message") == 0;
    if (!loader_note) atomic_fetch_add(&g_validation_messages, 1);
    fprintf(stderr, "vulkan %s%s: %s\n", (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT) ? "error" : "warning",
            loader_note ? " (loader, not counted)" : "", data && data->pMessage ? data->pMessage : "(no message)");
    return VK_FALSE;
}

static const VkDebugUtilsMessengerCreateInfoEXT k_messenger_info = {
    .sType = VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT,
    .messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT,
    .messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                   VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT,
    .pfnUserCallback = debug_callback,
};

static bool has_instance_layer(const char *name)
{
    uint32_t n = 0;
    if (vkEnumerateInstanceLayerProperties(&n, NULL) != VK_SUCCESS || n == 0) return false;
    VkLayerProperties *props = calloc(n, sizeof *props);
    if (!props) return false;
    bool found = false;
    if (vkEnumerateInstanceLayerProperties(&n, props) >= 0)
        for (uint32_t i = 0; i < n; i++)
            if (strcmp(props[i].layerName, name) == 0) found = true;
    free(props);
    return found;
}

/* AddressSanitizer builds only: lavapipe keeps a small allocation reachable from its own globals
 * after vkEnumeratePhysicalDevices; the loader dlclose()s the driver at vkDestroyInstance, so at exit
 * LeakSanitizer no longer sees the globals and reports a 128-byte "leak" in an unknown module.
 * Keeping the driver mapped (RTLD_NODELETE) removes the false positive without a suppression that
 * could hide real leaks. Nothing happens if lavapipe is not installed. */
static void pin_driver_for_leak_checks(void)
{
#if defined(__SANITIZE_ADDRESS__)
    static bool pinned;
    if (!pinned) {
        pinned = true;
        (void)dlopen("libvulkan_lvp.so", RTLD_NOW | RTLD_NODELETE);
    }
#endif
}

static fs_status instance_create(bool validation, const char *const *extra, int nextra, VkInstance *out, fs_error *err)
{
    pin_driver_for_leak_checks();
    static const char *layer = "VK_LAYER_KHRONOS_validation";
    if (validation && !has_instance_layer(layer))
        return fs_error_set(err, FS_ERR_DEVICE, "validation was asked for (FS_VALIDATION=1) but %s is not "
                                                "installed (Debian: vulkan-validationlayers)",
                            layer);
    /* the debug messenger's extension, then those the window system needs for its surface */
    const char *ext[24];
    uint32_t next = 0;
    if (validation) ext[next++] = VK_EXT_DEBUG_UTILS_EXTENSION_NAME;
    if (nextra > 23) return fs_error_set(err, FS_ERR_VALUE, "%d instance extensions asked for (at most 23)", nextra);
    for (int i = 0; i < nextra; i++) ext[next++] = extra[i];
    VkApplicationInfo app = {
        .sType = VK_STRUCTURE_TYPE_APPLICATION_INFO,
        .pApplicationName = "foldspace",
        .pEngineName = "foldspace",
        .apiVersion = VK_API_VERSION_1_2,
    };
    VkInstanceCreateInfo ci = {
        .sType = VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO,
        .pApplicationInfo = &app,
        .pNext = validation ? &k_messenger_info : NULL,
        .enabledLayerCount = validation ? 1 : 0,
        .ppEnabledLayerNames = &layer,
        .enabledExtensionCount = next,
        .ppEnabledExtensionNames = ext,
    };
    VkResult r = vkCreateInstance(&ci, NULL, out);
    if (r == VK_ERROR_INCOMPATIBLE_DRIVER)
        return fs_error_set(err, FS_ERR_DEVICE, "no Vulkan driver found (vkCreateInstance: %s); install a GPU "
                                                "driver or lavapipe (Debian: mesa-vulkan-drivers)",
                            fs_vk_result_name(r));
    if (r == VK_ERROR_EXTENSION_NOT_PRESENT && nextra > 0)
        return fs_error_set(err, FS_ERR_DEVICE, "vkCreateInstance: the window system's surface extensions (%s...) "
                                                "are not supported by this Vulkan loader",
                            extra[0]);
    if (r < 0) return fs_vk_error(err, r, "vkCreateInstance", __FILE__, __LINE__);
    return FS_OK;
}

static fs_gpu_device_type device_type(VkPhysicalDeviceType t)
{
    switch (t) {
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return FS_GPU_DEVICE_INTEGRATED;
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return FS_GPU_DEVICE_DISCRETE;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return FS_GPU_DEVICE_VIRTUAL;
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return FS_GPU_DEVICE_CPU;
    default: return FS_GPU_DEVICE_OTHER;
    }
}

/* The first queue family with compute (and, given a surface, able to present to it): the tracer and
 * the presenter share one queue, so a frame never leaves the device between trace and swapchain. */
static int compute_queue_family(VkPhysicalDevice pd, VkSurfaceKHR surface)
{
    uint32_t n = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(pd, &n, NULL);
    VkQueueFamilyProperties props[32];
    if (n > 32) n = 32;
    vkGetPhysicalDeviceQueueFamilyProperties(pd, &n, props);
    for (uint32_t i = 0; i < n; i++) {
        if (!(props[i].queueFlags & VK_QUEUE_COMPUTE_BIT)) continue;
        if (surface) {
            VkBool32 present = VK_FALSE;
            if (vkGetPhysicalDeviceSurfaceSupportKHR(pd, i, surface, &present) != VK_SUCCESS || !present) continue;
        }
        return (int)i;
    }
    return -1;
}

static bool has_device_extension(VkPhysicalDevice pd, const char *name)
{
    uint32_t n = 0;
    if (vkEnumerateDeviceExtensionProperties(pd, NULL, &n, NULL) != VK_SUCCESS || n == 0) return false;
    VkExtensionProperties *props = calloc(n, sizeof *props);
    if (!props) return false;
    bool found = false;
    if (vkEnumerateDeviceExtensionProperties(pd, NULL, &n, props) >= 0)
        for (uint32_t i = 0; i < n; i++)
            if (strcmp(props[i].extensionName, name) == 0) found = true;
    free(props);
    return found;
}

static void device_info(VkPhysicalDevice pd, int index, VkSurfaceKHR surface, fs_gpu_device_info *out)
{
    VkPhysicalDeviceProperties p;
    vkGetPhysicalDeviceProperties(pd, &p);
    memset(out, 0, sizeof *out);
    out->index = index;
    snprintf(out->name, sizeof out->name, "%s", p.deviceName);
    out->type = device_type(p.deviceType);
    out->api_version = p.apiVersion;
    out->usable = p.apiVersion >= VK_API_VERSION_1_2 && compute_queue_family(pd, surface) >= 0 &&
                  (!surface || has_device_extension(pd, VK_KHR_SWAPCHAIN_EXTENSION_NAME));
}

static fs_status enumerate(VkInstance inst, VkPhysicalDevice **pds, uint32_t *n, fs_error *err)
{
    *pds = NULL;
    *n = 0;
    VkResult r = vkEnumeratePhysicalDevices(inst, n, NULL);
    if (r < 0) return fs_vk_error(err, r, "vkEnumeratePhysicalDevices", __FILE__, __LINE__);
    if (*n == 0) return FS_OK;
    *pds = calloc(*n, sizeof **pds);
    if (!*pds) return fs_error_set(err, FS_ERR_NOMEM, "out of memory");
    r = vkEnumeratePhysicalDevices(inst, n, *pds);
    if (r < 0) {
        free(*pds);
        *pds = NULL;
        return fs_vk_error(err, r, "vkEnumeratePhysicalDevices", __FILE__, __LINE__);
    }
    return FS_OK;
}

fs_status fs_gpu_list_devices(fs_gpu_device_info *out, int cap, int *count, fs_error *err)
{
    fs_error local;
    if (!err) err = &local;
    VkInstance inst = VK_NULL_HANDLE;
    VkPhysicalDevice *pds = NULL;
    uint32_t n = 0;
    *count = 0;
    fs_status st = instance_create(false, NULL, 0, &inst, err);
    if (st != FS_OK) return st;
    st = enumerate(inst, &pds, &n, err);
    if (st == FS_OK) {
        for (uint32_t i = 0; i < n; i++)
            if ((int)i < cap) device_info(pds[i], (int)i, VK_NULL_HANDLE, &out[i]);
        *count = (int)n;
    }
    free(pds);
    vkDestroyInstance(inst, NULL);
    return st;
}

static int device_score(fs_gpu_device_type t)
{
    switch (t) {
    case FS_GPU_DEVICE_DISCRETE: return 4;
    case FS_GPU_DEVICE_INTEGRATED: return 3;
    case FS_GPU_DEVICE_VIRTUAL: return 2;
    case FS_GPU_DEVICE_CPU: return 1;
    default: return 0;
    }
}

int fs_gpu_pick_device(const fs_gpu_device_info *devs, int n)
{
    int best = -1, best_score = -1;
    for (int i = 0; i < n; i++)
        if (devs[i].usable && device_score(devs[i].type) > best_score) {
            best = i;
            best_score = device_score(devs[i].type);
        }
    return best;
}

static fs_status pick_device(fs_gpu *g, int wanted, fs_error *err)
{
    VkPhysicalDevice *pds = NULL;
    uint32_t n = 0;
    fs_status st = enumerate(g->instance, &pds, &n, err);
    if (st != FS_OK) return st;
    if (n == 0) {
        free(pds);
        return fs_error_set(err, FS_ERR_DEVICE, "no Vulkan device found; install a GPU driver or lavapipe "
                                                "(Debian: mesa-vulkan-drivers)");
    }
    int best = -1;
    fs_gpu_device_info info;
    if (wanted >= 0) {
        if ((uint32_t)wanted >= n) {
            free(pds);
            return fs_error_set(err, FS_ERR_VALUE, "--device %d: there are %u Vulkan devices (0..%u); see --device list",
                                wanted, n, n - 1);
        }
        device_info(pds[wanted], wanted, g->surface, &info);
        if (!info.usable) {
            free(pds);
            return fs_error_set(err, FS_ERR_DEVICE, "device %d (%s) lacks Vulkan 1.2 or a compute queue%s", wanted, info.name,
                                g->surface ? " that can present to the window" : "");
        }
        best = wanted;
    } else {
        fs_gpu_device_info *all = calloc(n, sizeof *all);
        if (!all) {
            free(pds);
            return fs_error_set(err, FS_ERR_NOMEM, "out of memory");
        }
        for (uint32_t i = 0; i < n; i++) device_info(pds[i], (int)i, g->surface, &all[i]);
        best = fs_gpu_pick_device(all, (int)n);
        free(all);
        if (best < 0) {
            free(pds);
            return fs_error_set(err, FS_ERR_DEVICE, "no Vulkan device with Vulkan 1.2 and a compute queue%s",
                                g->surface ? " that can present to the window" : "");
        }
    }
    g->physical = pds[best];
    device_info(g->physical, best, g->surface, &g->info);
    g->queue_family = (uint32_t)compute_queue_family(g->physical, g->surface);
    free(pds);
    return FS_OK;
}

static fs_status program_create(fs_gpu *g, const uint32_t *spirv, size_t spirv_bytes, uint32_t nbindings,
                                const VkDescriptorType *types, bool compile, fs_vk_program *p, fs_error *err);

static bool env_flag(const char *name)
{
    const char *v = getenv(name);
    return v && *v && strcmp(v, "0") != 0;
}

fs_status fs_gpu_create(const fs_gpu_desc *desc_in, fs_gpu **out, fs_error *err)
{
    fs_error local;
    if (!err) err = &local;
    fs_gpu_desc desc = desc_in ? *desc_in : FS_GPU_DESC_DEFAULT;
    *out = NULL;
    fs_gpu *g = calloc(1, sizeof *g);
    if (!g) return fs_error_set(err, FS_ERR_NOMEM, "out of memory");
    g->validation = desc.validation || env_flag("FS_VALIDATION");
    g->scene_access = desc.scene_access;
    g->generic_shader = desc.generic_shader || env_flag("FS_GPU_GENERIC");
    const char *sa = getenv("FS_GPU_SCENE");
    if (g->scene_access == FS_GPU_SCENE_AUTO && sa) {
        if (!strcmp(sa, "texel")) g->scene_access = FS_GPU_SCENE_TEXEL;
        else if (!strcmp(sa, "ubo")) g->scene_access = FS_GPU_SCENE_UBO;
        else if (!strcmp(sa, "storage")) g->scene_access = FS_GPU_SCENE_STORAGE;
    }

    FS_TRY(instance_create(g->validation, desc.instance_extensions, desc.ninstance_extensions, &g->instance, err));
    if (g->validation) {
        PFN_vkCreateDebugUtilsMessengerEXT create = (PFN_vkCreateDebugUtilsMessengerEXT)
            vkGetInstanceProcAddr(g->instance, "vkCreateDebugUtilsMessengerEXT");
        if (!create) {
            fs_error_set(err, FS_ERR_DEVICE, "vkCreateDebugUtilsMessengerEXT not available");
            goto fail;
        }
        FS_VK_TRY(create(g->instance, &k_messenger_info, NULL, &g->messenger));
    }
    if (desc.make_surface) {
        /* the window's surface, made on this instance, so that the device chosen can present to it */
        VkSurfaceKHR surface = VK_NULL_HANDLE;
        if (desc.make_surface(desc.surface_user, (void *)g->instance, &surface) != 0 || !surface) {
            fs_error_set(err, FS_ERR_DEVICE, "the window system could not make a Vulkan surface for the window");
            goto fail;
        }
        g->surface = surface;
    }
    FS_TRY(pick_device(g, desc.device, err));
    vkGetPhysicalDeviceMemoryProperties(g->physical, &g->mem_props);
    {
        VkPhysicalDeviceProperties p;
        vkGetPhysicalDeviceProperties(g->physical, &p);
        g->limits = p.limits;
    }

    float prio = 1.0f;
    VkDeviceQueueCreateInfo qci = {
        .sType = VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO,
        .queueFamilyIndex = g->queue_family,
        .queueCount = 1,
        .pQueuePriorities = &prio,
    };
    const char *swapchain_ext = VK_KHR_SWAPCHAIN_EXTENSION_NAME;
    VkDeviceCreateInfo dci = {
        .sType = VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO,
        .queueCreateInfoCount = 1,
        .pQueueCreateInfos = &qci,
        .enabledExtensionCount = g->surface ? 1 : 0,
        .ppEnabledExtensionNames = &swapchain_ext,
    };
    FS_VK_TRY(vkCreateDevice(g->physical, &dci, NULL, &g->device));
    vkGetDeviceQueue(g->device, g->queue_family, 0, &g->queue);

    VkCommandPoolCreateInfo pci = {
        .sType = VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO,
        .flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT,
        .queueFamilyIndex = g->queue_family,
    };
    FS_VK_TRY(vkCreateCommandPool(g->device, &pci, NULL, &g->cmd_pool));
    VkCommandBufferAllocateInfo cai = {
        .sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO,
        .commandPool = g->cmd_pool,
        .level = VK_COMMAND_BUFFER_LEVEL_PRIMARY,
        .commandBufferCount = 1,
    };
    FS_VK_TRY(vkAllocateCommandBuffers(g->device, &cai, &g->cmd));
    VkFenceCreateInfo fci = { .sType = VK_STRUCTURE_TYPE_FENCE_CREATE_INFO };
    FS_VK_TRY(vkCreateFence(g->device, &fci, NULL, &g->fence));

    /* Timestamps, where the queue family has valid bits. */
    {
        VkPhysicalDeviceProperties p;
        vkGetPhysicalDeviceProperties(g->physical, &p);
        uint32_t nq = 0;
        vkGetPhysicalDeviceQueueFamilyProperties(g->physical, &nq, NULL);
        VkQueueFamilyProperties qp[32];
        if (nq > 32) nq = 32;
        vkGetPhysicalDeviceQueueFamilyProperties(g->physical, &nq, qp);
        uint32_t bits = qp[g->queue_family].timestampValidBits;
        if (bits > 0 && p.limits.timestampPeriod > 0) {
            VkQueryPoolCreateInfo qpi = {
                .sType = VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO,
                .queryType = VK_QUERY_TYPE_TIMESTAMP,
                .queryCount = 2,
            };
            FS_VK_TRY(vkCreateQueryPool(g->device, &qpi, NULL, &g->timestamps));
            g->timestamp_ns = p.limits.timestampPeriod;
            g->timestamp_mask = bits >= 64 ? ~0ull : ((1ull << bits) - 1);
        }
    }

    /* descriptor kind per binding (shaders/fs_gpu_types.h FS_GPU_TRACE_BINDINGS): the uniform
     * params, the variant's scene type, texel buffers, and storage buffers for the rest */
#define FS_BIND_TYPE(NAME, index, KIND, T, name) [index] = FS_BIND_KIND_##KIND,
    enum { FS_BIND_KIND_PARAMS,
           FS_BIND_KIND_SCENE,
           FS_BIND_KIND_TEXEL,
           FS_BIND_KIND_STORAGE,
           FS_BIND_KIND_OUT = FS_BIND_KIND_STORAGE,
           FS_BIND_KIND_ACCUM = FS_BIND_KIND_STORAGE,
           FS_BIND_KIND_FRAME = FS_BIND_KIND_STORAGE };
    static const int kinds[FS_BIND_COUNT] = { FS_GPU_TRACE_BINDINGS(FS_BIND_TYPE) };
#undef FS_BIND_TYPE
    /* Shader modules and layouts now; the generic pipelines only when used (a scene normally takes
     * one specialized to its features), since lavapipe spends about half a second compiling each. */
#define FS_CREATE_PROGRAM(name, spirv, nbind, scene_type)                                                                                                             \
    {                                                                                                                                                                 \
        VkDescriptorType types[FS_BIND_COUNT];                                                                                                                        \
        for (int b = 0; b < FS_BIND_COUNT; b++)                                                                                                                       \
            types[b] = kinds[b] == FS_BIND_KIND_PARAMS ? VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER : kinds[b] == FS_BIND_KIND_SCENE ? scene_type                              \
                                                                                         : kinds[b] == FS_BIND_KIND_TEXEL   ? VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER \
                                                                                                                            : VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;        \
        FS_TRY(program_create(g, spirv, sizeof(spirv), nbind, types, false, &g->programs[FS_PROG_##name], err));                                                      \
    }
    FS_GPU_PROGRAM_LIST(FS_CREATE_PROGRAM)
#undef FS_CREATE_PROGRAM

    *out = g;
    return FS_OK;
fail:
    fs_gpu_destroy(g);
    return err->status;
}

void fs_gpu_destroy(fs_gpu *g)
{
    if (!g) return;
    if (g->device) {
        vkDeviceWaitIdle(g->device);
        for (int i = 0; i < g->nspecialized; i++) vkDestroyPipeline(g->device, g->specialized[i].pipeline, NULL);
        for (int i = 0; i < FS_PROG_COUNT; i++) fs_vk_program_destroy(g, &g->programs[i]);
        if (g->timestamps) vkDestroyQueryPool(g->device, g->timestamps, NULL);
        if (g->fence) vkDestroyFence(g->device, g->fence, NULL);
        if (g->cmd_pool) vkDestroyCommandPool(g->device, g->cmd_pool, NULL);
        vkDestroyDevice(g->device, NULL);
    }
    if (g->surface) vkDestroySurfaceKHR(g->instance, g->surface, NULL);
    if (g->messenger) {
        PFN_vkDestroyDebugUtilsMessengerEXT destroy = (PFN_vkDestroyDebugUtilsMessengerEXT)
            vkGetInstanceProcAddr(g->instance, "vkDestroyDebugUtilsMessengerEXT");
        if (destroy) destroy(g->instance, g->messenger, NULL);
    }
    if (g->instance) vkDestroyInstance(g->instance, NULL);
    free(g);
}

const fs_gpu_device_info *fs_gpu_device(const fs_gpu *g) { return &g->info; }

/* ---- one-shot command buffer ---- */
fs_status fs_vk_cmd_begin(fs_gpu *g, fs_error *err)
{
    FS_VK_TRY(vkResetCommandBuffer(g->cmd, 0));
    VkCommandBufferBeginInfo bi = {
        .sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO,
        .flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT,
    };
    FS_VK_TRY(vkBeginCommandBuffer(g->cmd, &bi));
    return FS_OK;
fail:
    return err->status;
}

fs_status fs_vk_cmd_submit_wait(fs_gpu *g, fs_error *err)
{
    FS_VK_TRY(vkEndCommandBuffer(g->cmd));
    VkSubmitInfo si = { .sType = VK_STRUCTURE_TYPE_SUBMIT_INFO, .commandBufferCount = 1, .pCommandBuffers = &g->cmd };
    FS_VK_TRY(vkQueueSubmit(g->queue, 1, &si, g->fence));
    FS_VK_TRY(vkWaitForFences(g->device, 1, &g->fence, VK_TRUE, UINT64_MAX));
    FS_VK_TRY(vkResetFences(g->device, 1, &g->fence));
    return FS_OK;
fail:
    return err->status;
}

/* ---- buffers ---- */
static int find_memory_type(const fs_gpu *g, uint32_t bits, VkMemoryPropertyFlags want)
{
    for (uint32_t i = 0; i < g->mem_props.memoryTypeCount; i++)
        if ((bits & (1u << i)) && (g->mem_props.memoryTypes[i].propertyFlags & want) == want) return (int)i;
    return -1;
}

fs_status fs_vk_buffer_create(fs_gpu *g, VkDeviceSize size, VkBufferUsageFlags usage, fs_vk_mem mem,
                              fs_vk_buffer *out, fs_error *err)
{
    memset(out, 0, sizeof *out);
    if (size == 0) size = 16; /* Vulkan buffers cannot be empty; an empty array still binds */
    VkBufferCreateInfo bci = {
        .sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO,
        .size = size,
        .usage = usage | VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT |
                 VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT |
                 VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT,
        .sharingMode = VK_SHARING_MODE_EXCLUSIVE,
    };
    FS_VK_TRY(vkCreateBuffer(g->device, &bci, NULL, &out->buffer));
    out->size = size;
    VkMemoryRequirements req;
    vkGetBufferMemoryRequirements(g->device, out->buffer, &req);

    const VkMemoryPropertyFlags HV = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
    VkMemoryPropertyFlags tries[3];
    int ntries = 0;
    if (mem == FS_MEM_DEVICE) {
        tries[ntries++] = VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT | HV; /* lavapipe, integrated, ReBAR */
        tries[ntries++] = VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT;
    } else {
        tries[ntries++] = HV | VK_MEMORY_PROPERTY_HOST_CACHED_BIT;
        tries[ntries++] = HV;
    }
    VkResult last = VK_ERROR_OUT_OF_DEVICE_MEMORY;
    for (int i = 0; i < ntries && !out->memory; i++) {
        int type = find_memory_type(g, req.memoryTypeBits, tries[i]);
        if (type < 0) continue;
        VkMemoryAllocateInfo mai = {
            .sType = VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO,
            .allocationSize = req.size,
            .memoryTypeIndex = (uint32_t)type,
        };
        last = vkAllocateMemory(g->device, &mai, NULL, &out->memory);
        if (last < 0) {
            out->memory = VK_NULL_HANDLE;
            continue;
        }
        if (tries[i] & VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT)
            FS_VK_TRY(vkMapMemory(g->device, out->memory, 0, VK_WHOLE_SIZE, 0, &out->map));
    }
    if (!out->memory) {
        fs_vk_error(err, last, "vkAllocateMemory", __FILE__, __LINE__);
        goto fail;
    }
    FS_VK_TRY(vkBindBufferMemory(g->device, out->buffer, out->memory, 0));
    return FS_OK;
fail:
    fs_vk_buffer_destroy(g, out);
    return err->status;
}

fs_status fs_vk_buffer_make_view(fs_gpu *g, fs_vk_buffer *b, fs_error *err)
{
    if (b->view) return FS_OK;
    VkBufferViewCreateInfo ci = {
        .sType = VK_STRUCTURE_TYPE_BUFFER_VIEW_CREATE_INFO,
        .buffer = b->buffer,
        .format = VK_FORMAT_R32G32B32A32_UINT,
        .offset = 0,
        .range = VK_WHOLE_SIZE,
    };
    FS_VK_TRY(vkCreateBufferView(g->device, &ci, NULL, &b->view));
    return FS_OK;
fail:
    return err->status;
}

void fs_vk_buffer_destroy(fs_gpu *g, fs_vk_buffer *b)
{
    if (b->view) vkDestroyBufferView(g->device, b->view, NULL);
    if (b->buffer) vkDestroyBuffer(g->device, b->buffer, NULL);
    if (b->memory) vkFreeMemory(g->device, b->memory, NULL); /* unmaps */
    memset(b, 0, sizeof *b);
}

fs_status fs_vk_buffer_upload(fs_gpu *g, fs_vk_buffer *b, const void *data, VkDeviceSize size, fs_error *err)
{
    if (size == 0) return FS_OK;
    if (size > b->size) return fs_error_set(err, FS_ERR_INTERNAL, "upload of %llu bytes into a %llu byte buffer",
                                            (unsigned long long)size, (unsigned long long)b->size);
    if (b->map) {
        memcpy(b->map, data, size);
        return FS_OK;
    }
    fs_vk_buffer staging;
    fs_status st = fs_vk_buffer_create(g, size, 0, FS_MEM_HOST, &staging, err);
    if (st != FS_OK) return st;
    memcpy(staging.map, data, size);
    if ((st = fs_vk_cmd_begin(g, err)) == FS_OK) {
        VkBufferCopy region = { .size = size };
        vkCmdCopyBuffer(g->cmd, staging.buffer, b->buffer, 1, &region);
        st = fs_vk_cmd_submit_wait(g, err);
    }
    fs_vk_buffer_destroy(g, &staging);
    return st;
}

fs_status fs_vk_buffer_download(fs_gpu *g, const fs_vk_buffer *b, void *data, VkDeviceSize size, fs_error *err)
{
    if (size == 0) return FS_OK;
    if (size > b->size) return fs_error_set(err, FS_ERR_INTERNAL, "download of %llu bytes from a %llu byte buffer",
                                            (unsigned long long)size, (unsigned long long)b->size);
    if (b->map) {
        memcpy(data, b->map, size);
        return FS_OK;
    }
    fs_vk_buffer staging;
    fs_status st = fs_vk_buffer_create(g, size, 0, FS_MEM_HOST, &staging, err);
    if (st != FS_OK) return st;
    if ((st = fs_vk_cmd_begin(g, err)) == FS_OK) {
        VkBufferCopy region = { .size = size };
        vkCmdCopyBuffer(g->cmd, b->buffer, staging.buffer, 1, &region);
        VkMemoryBarrier mb = { .sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER,
                               .srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT,
                               .dstAccessMask = VK_ACCESS_HOST_READ_BIT };
        vkCmdPipelineBarrier(g->cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &mb, 0, NULL, 0, NULL);
        st = fs_vk_cmd_submit_wait(g, err);
    }
    if (st == FS_OK) memcpy(data, staging.map, size);
    fs_vk_buffer_destroy(g, &staging);
    return st;
}

/* ---- programs ---- */
fs_status fs_vk_program_create(fs_gpu *g, const uint32_t *spirv, size_t spirv_bytes, uint32_t nbindings,
                               const VkDescriptorType *types, fs_vk_program *p, fs_error *err)
{
    return program_create(g, spirv, spirv_bytes, nbindings, types, true, p, err);
}

/* The generic pipeline of a program made without one (compile false): on first use. */
static fs_status program_generic(fs_gpu *g, fs_vk_program *p, fs_error *err)
{
    if (p->pipeline) return FS_OK;
    VkComputePipelineCreateInfo cpi = {
        .sType = VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO,
        .stage = { .sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, .stage = VK_SHADER_STAGE_COMPUTE_BIT, .module = p->module, .pName = "main" },
        .layout = p->layout,
    };
    FS_VK_TRY(vkCreateComputePipelines(g->device, VK_NULL_HANDLE, 1, &cpi, NULL, &p->pipeline));
    return FS_OK;
fail:
    return err->status;
}

static fs_status program_create(fs_gpu *g, const uint32_t *spirv, size_t spirv_bytes, uint32_t nbindings,
                                const VkDescriptorType *types, bool compile, fs_vk_program *p, fs_error *err)
{
    VkShaderModule module = VK_NULL_HANDLE;
    memset(p, 0, sizeof *p);
    p->nbindings = nbindings;
    VkDescriptorSetLayoutBinding binds[FS_VK_MAX_BINDINGS];
    if (nbindings > FS_VK_MAX_BINDINGS) return fs_error_set(err, FS_ERR_INTERNAL, "too many bindings");
    for (uint32_t i = 0; i < nbindings; i++) {
        p->types[i] = types ? types[i] : VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
        binds[i] = (VkDescriptorSetLayoutBinding){
            .binding = i,
            .descriptorType = p->types[i],
            .descriptorCount = 1,
            .stageFlags = VK_SHADER_STAGE_COMPUTE_BIT,
        };
    }
    VkDescriptorSetLayoutCreateInfo dli = {
        .sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO,
        .bindingCount = nbindings,
        .pBindings = binds,
    };
    FS_VK_TRY(vkCreateDescriptorSetLayout(g->device, &dli, NULL, &p->set_layout));
    VkPipelineLayoutCreateInfo pli = {
        .sType = VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO,
        .setLayoutCount = 1,
        .pSetLayouts = &p->set_layout,
    };
    FS_VK_TRY(vkCreatePipelineLayout(g->device, &pli, NULL, &p->layout));
    VkShaderModuleCreateInfo smi = {
        .sType = VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO,
        .codeSize = spirv_bytes,
        .pCode = spirv,
    };
    FS_VK_TRY(vkCreateShaderModule(g->device, &smi, NULL, &module));
    p->module = module;
    module = VK_NULL_HANDLE;
    if (compile) FS_TRY(program_generic(g, p, err));
    return FS_OK;
fail:
    if (module) vkDestroyShaderModule(g->device, module, NULL);
    fs_vk_program_destroy(g, p);
    return err->status;
}

fs_status fs_gpu_specialized_pipeline(fs_gpu *g, int prog, uint32_t features, VkPipeline *out, fs_error *err)
{
    fs_vk_program *p = &g->programs[prog];
    if (features == FS_GPU_FEAT_ALL) {
        FS_TRY(program_generic(g, p, err));
        *out = p->pipeline;
        return FS_OK;
    }
    for (int i = 0; i < g->nspecialized; i++)
        if (g->specialized[i].program == prog && g->specialized[i].features == features) {
            *out = g->specialized[i].pipeline;
            return FS_OK;
        }
    if (g->nspecialized == (int)(sizeof g->specialized / sizeof g->specialized[0])) {
        FS_TRY(program_generic(g, p, err));
        *out = p->pipeline; /* cache full: the generic pipeline gives the same picture */
        return FS_OK;
    }
    VkSpecializationMapEntry entry = { .constantID = 0, .offset = 0, .size = sizeof(uint32_t) };
    VkSpecializationInfo spec = { .mapEntryCount = 1, .pMapEntries = &entry, .dataSize = sizeof features, .pData = &features };
    VkComputePipelineCreateInfo cpi = {
        .sType = VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO,
        .stage = { .sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, .stage = VK_SHADER_STAGE_COMPUTE_BIT, .module = p->module, .pName = "main", .pSpecializationInfo = &spec },
        .layout = p->layout,
    };
    VkPipeline pipe = VK_NULL_HANDLE;
    FS_VK_TRY(vkCreateComputePipelines(g->device, VK_NULL_HANDLE, 1, &cpi, NULL, &pipe));
    g->specialized[g->nspecialized].program = prog;
    g->specialized[g->nspecialized].features = features;
    g->specialized[g->nspecialized].pipeline = pipe;
    g->nspecialized++;
    *out = pipe;
    return FS_OK;
fail:
    return err->status;
}

void fs_vk_program_destroy(fs_gpu *g, fs_vk_program *p)
{
    if (p->pipeline) vkDestroyPipeline(g->device, p->pipeline, NULL);
    if (p->module) vkDestroyShaderModule(g->device, p->module, NULL);
    if (p->layout) vkDestroyPipelineLayout(g->device, p->layout, NULL);
    if (p->set_layout) vkDestroyDescriptorSetLayout(g->device, p->set_layout, NULL);
    memset(p, 0, sizeof *p);
}

fs_status fs_vk_bindings_create(fs_gpu *g, const fs_vk_program *p, const fs_vk_buffer *const *buffers,
                                fs_vk_bindings *b, fs_error *err)
{
    memset(b, 0, sizeof *b);
    VkDescriptorPoolSize used[FS_VK_MAX_BINDINGS];
    uint32_t nused = 0;
    for (uint32_t i = 0; i < p->nbindings; i++) {
        uint32_t k = 0;
        while (k < nused && used[k].type != p->types[i]) k++;
        if (k == nused) used[nused++] = (VkDescriptorPoolSize){ .type = p->types[i], .descriptorCount = 0 };
        used[k].descriptorCount++;
    }
    VkDescriptorPoolCreateInfo dpi = {
        .sType = VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO,
        .maxSets = 1,
        .poolSizeCount = nused,
        .pPoolSizes = used,
    };
    FS_VK_TRY(vkCreateDescriptorPool(g->device, &dpi, NULL, &b->pool));
    VkDescriptorSetAllocateInfo dai = {
        .sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO,
        .descriptorPool = b->pool,
        .descriptorSetCount = 1,
        .pSetLayouts = &p->set_layout,
    };
    FS_VK_TRY(vkAllocateDescriptorSets(g->device, &dai, &b->set));
    VkDescriptorBufferInfo infos[FS_VK_MAX_BINDINGS];
    VkWriteDescriptorSet writes[FS_VK_MAX_BINDINGS];
    for (uint32_t i = 0; i < p->nbindings; i++) {
        bool texel = p->types[i] == VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER;
        if (texel && !buffers[i]->view) {
            fs_error_set(err, FS_ERR_INTERNAL, "binding %u needs a buffer view", i);
            goto fail;
        }
        infos[i] = (VkDescriptorBufferInfo){ .buffer = buffers[i]->buffer, .offset = 0, .range = VK_WHOLE_SIZE };
        writes[i] = (VkWriteDescriptorSet){
            .sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET,
            .dstSet = b->set,
            .dstBinding = i,
            .descriptorCount = 1,
            .descriptorType = p->types[i],
            .pBufferInfo = texel ? NULL : &infos[i],
            .pTexelBufferView = texel ? &buffers[i]->view : NULL,
        };
    }
    vkUpdateDescriptorSets(g->device, p->nbindings, writes, 0, NULL);
    return FS_OK;
fail:
    fs_vk_bindings_destroy(g, b);
    return err->status;
}

void fs_vk_bindings_destroy(fs_gpu *g, fs_vk_bindings *b)
{
    if (b->pool) vkDestroyDescriptorPool(g->device, b->pool, NULL); /* frees the set */
    memset(b, 0, sizeof *b);
}

fs_status fs_vk_dispatch(fs_gpu *g, const fs_vk_program *p, const fs_vk_bindings *b,
                         uint32_t gx, uint32_t gy, uint32_t gz, double *gpu_ms, fs_error *err)
{
    if (gpu_ms) *gpu_ms = 0;
    fs_status st = fs_vk_cmd_begin(g, err);
    if (st != FS_OK) return st;
    if (g->timestamps) {
        vkCmdResetQueryPool(g->cmd, g->timestamps, 0, 2);
        vkCmdWriteTimestamp(g->cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, g->timestamps, 0);
    }
    vkCmdBindPipeline(g->cmd, VK_PIPELINE_BIND_POINT_COMPUTE, p->pipeline);
    vkCmdBindDescriptorSets(g->cmd, VK_PIPELINE_BIND_POINT_COMPUTE, p->layout, 0, 1, &b->set, 0, NULL);
    vkCmdDispatch(g->cmd, gx, gy, gz);
    VkMemoryBarrier mb = {
        .sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER,
        .srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT,
        .dstAccessMask = VK_ACCESS_HOST_READ_BIT | VK_ACCESS_TRANSFER_READ_BIT,
    };
    vkCmdPipelineBarrier(g->cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                         VK_PIPELINE_STAGE_HOST_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 1, &mb, 0, NULL, 0, NULL);
    if (g->timestamps)
        vkCmdWriteTimestamp(g->cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, g->timestamps, 1);
    st = fs_vk_cmd_submit_wait(g, err);
    if (st != FS_OK) return st;
    if (g->timestamps && gpu_ms) {
        uint64_t ts[2];
        FS_VK_TRY(vkGetQueryPoolResults(g->device, g->timestamps, 0, 2, sizeof ts, ts, sizeof ts[0],
                                        VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
        uint64_t ticks = (ts[1] - ts[0]) & g->timestamp_mask;
        *gpu_ms = (double)ticks * g->timestamp_ns * 1e-6;
    }
    return FS_OK;
fail:
    return err->status;
}
