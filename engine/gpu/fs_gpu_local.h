/* fs_gpu_local.h - internals of the GPU module shared by its .c files and by tests/gpu: the context,
 * Vulkan error checks, buffers and compute programs. Not part of the public API (fs_gpu.h). */
#ifndef FS_GPU_LOCAL_H
#define FS_GPU_LOCAL_H

#include <vulkan/vulkan.h>

#include "fs_gpu.h"
#include "fs_gpu_types.h"
#include "fs_gpu_bvh.h"

/* ---- errors: every failing Vulkan call becomes an fs_error naming the call, its VkResult and the
 * source line; it never compiles away and never aborts (docs/style.md rule 5). ---- */
const char *fs_vk_result_name(VkResult r);
fs_status fs_vk_error(fs_error *err, VkResult r, const char *call, const char *file, int line);
/* Use in functions with a `fail:` label and an `fs_error *err` in scope. */
#define FS_VK_TRY(call)                                       \
    do {                                                      \
        VkResult vr_ = (call);                                \
        if (vr_ < 0) {                                        \
            fs_vk_error(err, vr_, #call, __FILE__, __LINE__); \
            goto fail;                                        \
        }                                                     \
    } while (0)
/* Same for fs_status-returning helpers. */
#define FS_TRY(expr)                    \
    do {                                \
        if ((expr) != FS_OK) goto fail; \
    } while (0)

/* ---- compute programs: the X-macro list of every pipeline the engine builds at context creation
 * (name, SPIR-V array from the generated header, number of bindings, descriptor type of the SCENE
 * bindings of FS_GPU_TRACE_BINDINGS). Later render modes add entries here. ---- */
#define FS_GPU_PROGRAM_LIST(X)                                                        \
    X(TRACE, fs_trace_comp, FS_BIND_COUNT, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER)         \
    X(TRACE_UBO, fs_trace_ubo_comp, FS_BIND_COUNT, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER) \
    X(TRACE_TEXEL, fs_trace_texel_comp, FS_BIND_COUNT, VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER)
#define FS_GPU_PROGRAM_ENUM(name, spirv, nbind, scene_type) FS_PROG_##name,
enum fs_gpu_program_id { FS_GPU_PROGRAM_LIST(FS_GPU_PROGRAM_ENUM) FS_PROG_COUNT };

#define FS_VK_MAX_BINDINGS 32
typedef struct fs_vk_program {
    VkShaderModule module; /* kept for specialized pipelines */
    VkDescriptorSetLayout set_layout;
    VkPipelineLayout layout;
    VkPipeline pipeline;
    uint32_t nbindings; /* bindings 0..nbindings-1 */
    VkDescriptorType types[FS_VK_MAX_BINDINGS];
} fs_vk_program;

typedef struct fs_vk_buffer {
    VkBuffer buffer;
    VkDeviceMemory memory;
    VkDeviceSize size;
    void *map;         /* host pointer when the memory is host visible, else NULL */
    VkBufferView view; /* RGBA32UI view for texel-buffer bindings, VK_NULL_HANDLE if none */
} fs_vk_buffer;

typedef enum fs_vk_mem {
    FS_MEM_DEVICE, /* device local; host visible too where the device allows it */
    FS_MEM_HOST    /* host visible + coherent (staging, readback) */
} fs_vk_mem;

struct fs_gpu {
    VkInstance instance;
    VkDebugUtilsMessengerEXT messenger;
    VkPhysicalDevice physical;
    VkDevice device;
    VkQueue queue;
    uint32_t queue_family;
    VkSurfaceKHR surface; /* the window's, when made through fs_gpu_desc.make_surface */
    VkPhysicalDeviceMemoryProperties mem_props;
    VkCommandPool cmd_pool;
    VkCommandBuffer cmd;
    VkFence fence;
    VkQueryPool timestamps; /* 2 queries, VK_NULL_HANDLE when unsupported */
    double timestamp_ns;    /* nanoseconds per tick */
    uint64_t timestamp_mask;
    fs_gpu_device_info info;
    VkPhysicalDeviceLimits limits;
    bool validation;
    fs_gpu_scene_access scene_access; /* from the desc or env FS_GPU_SCENE */
    bool generic_shader;
    /* Pipelines of a program specialized to a scene's FS_GPU_FEAT_* bits (constant_id 0), shared
     * by the scenes of this context, destroyed with it. */
    struct {
        int program;
        uint32_t features;
        VkPipeline pipeline;
    } specialized[64];
    int nspecialized;
    fs_vk_program programs[FS_PROG_COUNT];
};

fs_status fs_vk_buffer_create(fs_gpu *g, VkDeviceSize size, VkBufferUsageFlags usage, fs_vk_mem mem,
                              fs_vk_buffer *out, fs_error *err);
void fs_vk_buffer_destroy(fs_gpu *g, fs_vk_buffer *b);
/* Creates b->view (R32G32B32A32_UINT over the whole buffer) for texel-buffer bindings. */
fs_status fs_vk_buffer_make_view(fs_gpu *g, fs_vk_buffer *b, fs_error *err);
/* Copies host data in (through a staging buffer when the memory is not host visible) / out. */
fs_status fs_vk_buffer_upload(fs_gpu *g, fs_vk_buffer *b, const void *data, VkDeviceSize size, fs_error *err);
fs_status fs_vk_buffer_download(fs_gpu *g, const fs_vk_buffer *b, void *data, VkDeviceSize size, fs_error *err);

/* The context's one-shot command buffer g->cmd: begin, then end + submit + wait. */
fs_status fs_vk_cmd_begin(fs_gpu *g, fs_error *err);
fs_status fs_vk_cmd_submit_wait(fs_gpu *g, fs_error *err);

/* types: the descriptor type of each binding (NULL: all storage buffers). */
/* The pipeline of program `prog` with specialization constant 0 = features (cached). */
fs_status fs_gpu_specialized_pipeline(fs_gpu *g, int prog, uint32_t features, VkPipeline *out, fs_error *err);

fs_status fs_vk_program_create(fs_gpu *g, const uint32_t *spirv, size_t spirv_bytes, uint32_t nbindings,
                               const VkDescriptorType *types, fs_vk_program *out, fs_error *err);
void fs_vk_program_destroy(fs_gpu *g, fs_vk_program *p);

/* A descriptor set for a program, pointing binding i at buffers[i]. */
typedef struct fs_vk_bindings {
    VkDescriptorPool pool;
    VkDescriptorSet set;
} fs_vk_bindings;
fs_status fs_vk_bindings_create(fs_gpu *g, const fs_vk_program *p, const fs_vk_buffer *const *buffers,
                                fs_vk_bindings *out, fs_error *err);
void fs_vk_bindings_destroy(fs_gpu *g, fs_vk_bindings *b);

/* Records and runs one dispatch (groups gx x gy x gz), waits for it, makes its writes visible to the
 * host. gpu_ms (may be NULL) gets the timestamp-measured dispatch time (0 when unsupported). */
fs_status fs_vk_dispatch(fs_gpu *g, const fs_vk_program *p, const fs_vk_bindings *b,
                         uint32_t gx, uint32_t gy, uint32_t gz, double *gpu_ms, fs_error *err);

/* Builds the GPU arrays of a world on the host (no Vulkan): used by fs_gpu_scene_create and tests. */
typedef struct fs_gpu_host_scene {
    /* T *name; uint32_t nname; for each scene array of FS_GPU_SCENE_ARRAYS (shaders/fs_gpu_types.h):
     * polytopes, facets, doors, edges, objects, tris, materials, lights, path_ranges (one per
     * polytope), paths, walk_doors, skies (one per polytope, fs_gpu_sky.c), sky_texels, sky_dist, bvh_nodes,
     * instances (one per object). */
#define FS_GPU_HOST_ARRAY(NAME, index, KIND, T, name) \
    T *name;                                          \
    uint32_t n##name;
    FS_GPU_SCENE_ARRAYS(FS_GPU_HOST_ARRAY)
#undef FS_GPU_HOST_ARRAY
    uint32_t features; /* FS_GPU_FEAT_* the scene uses */
    /* Acceleration structure (fs_gpu_bvh.h): tris above are the stored triangles in bottom-level
     * order; tri_src[j] is the world triangle of stored triangle j (of the mesh's first use), and
     * object i's own triangle is tri_src[j] + obj_tri_delta[i]. */
    uint32_t *tri_src;
    int32_t *obj_tri_delta;
    fs_gpu_bvh_stats bvh_stats;
} fs_gpu_host_scene;
/* The sky arrays of s from the world's skies (fs_gpu_sky.c); sets FS_GPU_FEAT_SKY when a polytope has one. */
fs_status fs_gpu_sky_build(const fs_world *w, fs_gpu_host_scene *s, fs_error *err);
/* Importance sampling of the sky of polytope poly (docs/shading.md "Sky light"), the C twins of
 * trace.comp sky_sample / sky_pdf on the same tables: a direction d (polytope-local, unit) for the
 * uniform numbers x1, x2 in [0, 1) and its solid-angle pdf (false, pdf 0: the sky is not sampled, or
 * a pole); the pdf of a direction (0 where the sky is not sampled). */
bool fs_gpu_sky_sample(const fs_gpu_host_scene *s, uint32_t poly, double x1, double x2, double d[3], double *pdf);
double fs_gpu_sky_pdf(const fs_gpu_host_scene *s, uint32_t poly, const double d[3]);
/* The texture arrays of s (after the BVH); sets FS_GPU_FEAT_TEXTURE when a material is textured. */
fs_status fs_gpu_texture_build(const fs_world *w, fs_gpu_host_scene *s, fs_error *err);
fs_status fs_gpu_host_scene_build(const fs_world *w, fs_gpu_host_scene *out, fs_error *err);
/* The same with the light-ray paths built by fs_light_paths_build(w, light_cfg) (NULL: defaults; see
 * fs_gpu_scene_create_ex for the fallback when the default budget gives too many paths). */
struct fs_light_config;
fs_status fs_gpu_host_scene_build_ex(const fs_world *w, const struct fs_light_config *light_cfg, fs_gpu_host_scene *out,
                                     fs_error *err);
void fs_gpu_host_scene_free(fs_gpu_host_scene *s);
/* A device scene from host arrays (what fs_gpu_scene_create_ex does after building them; the
 * resident scene, fs_gpu_resident.c, makes its slot arrays this way). hs keeps its arrays (tri_src
 * and obj_tri_delta are taken when set); costs: lavapipe loop-limit estimates {room, path, most
 * paths of a polytope} to use instead of those of hs (NULL: from hs); force: the access path (AUTO:
 * the context's choice). fs_gpu_scene_buffer gives a binding's buffer for sub-range writes. */
fs_status fs_gpu_scene_create_host(fs_gpu *g, const fs_world *w, fs_gpu_host_scene *hs, const uint32_t *costs,
                                   fs_gpu_scene_access force, fs_gpu_scene **out, fs_error *err);
fs_status fs_gpu_host_scene_loop_costs(const fs_gpu_host_scene *hs, uint32_t costs[3], fs_error *err);
fs_vk_buffer *fs_gpu_scene_buffer(fs_gpu_scene *s, int binding);

/* Frame parameters from a camera and settings (m from the world). */
fs_status fs_gpu_params_make(int m, uint32_t npolytopes, const fs_camera *cam, const fs_render_settings *rs,
                             int width, int height, fs_gpu_mode mode, fs_gpu_params *out, fs_error *err);

/* One trace pass prepared on the host (params, the specialized pipeline, dynamic spheres, residency
 * mask): fs_gpu_render records it on the context's command buffer, submits, waits and reads back;
 * the presenter (fs_gpu_present.c) records it into a frame's command buffer before its scaling pass.
 * One code path for the headless tracer and the window. */
typedef struct fs_gpu_trace_job {
    fs_gpu_params params;
    VkPipeline pipeline;
    uint32_t gx, gy;
    int spp, batch; /* samples in all, per dispatch (path tracing; else 1, 1) */
    int nspheres;
    fs_gpu_dyn_sphere spheres[FS_GPU_MAX_DYN_SPHERES];
    uint32_t *resident; /* one word per polytope, owned */
} fs_gpu_trace_job;
/* Also grows the scene's output buffers to width x height (waits for the device when they move). */
fs_status fs_gpu_trace_prepare(fs_gpu_scene *s, const fs_gpu_render_desc *d, int width, int height, fs_gpu_trace_job *job,
                               fs_error *err);
/* Records: the frame's inputs (params; with frame_data also the residency mask and spheres) by
 * vkCmdUpdateBuffer behind a barrier, then the dispatch. The caller adds the barrier after it. */
void fs_gpu_trace_record(fs_gpu_scene *s, VkCommandBuffer cb, const fs_gpu_trace_job *job, uint32_t sample_base,
                         uint32_t samples, bool frame_data);
void fs_gpu_trace_job_free(fs_gpu_trace_job *job);
/* The trace's colour output (vec4 linear RGB per pixel, row-major at the traced width). */
VkBuffer fs_gpu_scene_color_buffer(const fs_gpu_scene *s, VkDeviceSize *size);

#endif
