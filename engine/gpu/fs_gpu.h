/* fs_gpu.h - the Vulkan compute tracer: a context on one Vulkan device, a world uploaded as a GPU
 * scene (intrinsic model only: facet planes, door patches with their gluing isometries, objects,
 * materials, lights; poses are never needed), and one compute pass per frame into an fs_frame.
 *
 * Ownership: fs_gpu_create / fs_gpu_destroy, fs_gpu_scene_create / fs_gpu_scene_destroy (destroy
 * scenes before their context). Every call reports failure as an fs_status plus fs_error (with the
 * Vulkan call, its VkResult name and the source line); nothing aborts. Not thread-safe: use one
 * context from one thread. Validation: with env FS_VALIDATION=1 (or desc.validation) the Khronos
 * validation layer and a debug messenger are on; every warning or error message is printed and
 * counted (fs_gpu_validation_message_count), tests fail on any. err may be NULL everywhere. */
#ifndef FS_GPU_H
#define FS_GPU_H

#include <stdbool.h>
#include <stdint.h>

#include "fs_world.h"
#include "fs_image.h"

typedef struct fs_gpu fs_gpu;
typedef struct fs_gpu_scene fs_gpu_scene;

typedef enum fs_gpu_device_type {
    FS_GPU_DEVICE_OTHER = 0,
    FS_GPU_DEVICE_INTEGRATED,
    FS_GPU_DEVICE_DISCRETE,
    FS_GPU_DEVICE_VIRTUAL,
    FS_GPU_DEVICE_CPU /* lavapipe / llvmpipe */
} fs_gpu_device_type;

typedef struct fs_gpu_device_info {
    int index; /* position in the Vulkan enumeration: what --device N means */
    char name[256];
    fs_gpu_device_type type;
    uint32_t api_version; /* VK_MAKE_API_VERSION packed */
    bool usable;          /* Vulkan >= 1.2 and a compute queue */
} fs_gpu_device_info;

const char *fs_gpu_device_type_name(fs_gpu_device_type t);

/* Lists the Vulkan devices (up to cap into out; *count gets the total). FS_ERR_DEVICE when there is
 * no Vulkan loader/driver at all. */
fs_status fs_gpu_list_devices(fs_gpu_device_info *out, int cap, int *count, fs_error *err);
/* The automatic choice among n listed devices: the index of the first usable one of the best type
 * (discrete, integrated, virtual, CPU, other), -1 when none is usable. fs_gpu_create with device -1
 * takes this one (judging usability with its window surface when it has one). */
int fs_gpu_pick_device(const fs_gpu_device_info *devs, int n);

/* How the trace pass reads scene arrays: three builds of one shader (shaders/trace.comp) that must
 * give the same picture. AUTO: texel buffers when the device's texel buffer limit holds every array,
 * else uniform buffers when every array fits 64 KiB (else storage buffers where the limits forbid both). Env FS_GPU_SCENE=texel|ubo|storage overrides
 * AUTO (benchmarks). lavapipe loads storage buffers lane by lane: the other two are 5-8x faster there. */
typedef enum fs_gpu_scene_access {
    FS_GPU_SCENE_AUTO = 0,
    FS_GPU_SCENE_TEXEL,  /* RGBA32UI uniform texel buffers: fastest on lavapipe, no size limit */
    FS_GPU_SCENE_UBO,    /* uniform buffers, each array <= 64 KiB (else falls back to storage) */
    FS_GPU_SCENE_STORAGE /* std430 storage buffers: the generic form */
} fs_gpu_scene_access;
const char *fs_gpu_scene_access_name(fs_gpu_scene_access a);

typedef struct fs_gpu_desc {
    int device;                       /* index from fs_gpu_list_devices, or -1: automatic (a discrete GPU,
                                    else integrated, else virtual, else CPU/lavapipe) */
    bool validation;                  /* force validation on (also on with env FS_VALIDATION=1) */
    fs_gpu_scene_access scene_access; /* how the trace pass reads the scene (see above) */
    bool generic_shader;              /* use the trace pass compiled for every feature instead of one
                                    specialized to the scene's (tests; also env FS_GPU_GENERIC=1) */
    /* Presentation (fs_gpu_present.h): the instance extensions the window system needs for its
     * surface (GLFW: glfwGetRequiredInstanceExtensions), and a callback making the window's surface
     * on the new instance (instance: a VkInstance, surface: a VkSurfaceKHR *; returns 0 on success).
     * The device is then chosen among those whose compute queue can present to that surface, with
     * VK_KHR_swapchain on; trace and presentation share that one device and queue. */
    const char *const *instance_extensions;
    int ninstance_extensions;
    int (*make_surface)(void *user, void *instance, void *surface);
    void *surface_user;
} fs_gpu_desc;
#define FS_GPU_DESC_DEFAULT ((fs_gpu_desc){ .device = -1 })

fs_status fs_gpu_create(const fs_gpu_desc *desc, fs_gpu **out, fs_error *err);
void fs_gpu_destroy(fs_gpu *g); /* NULL is fine */
const fs_gpu_device_info *fs_gpu_device(const fs_gpu *g);
/* Validation warnings and errors seen by every context of this process so far (destroy included). */
uint32_t fs_gpu_validation_message_count(void);

/* Uploads a finalized world with its light-ray paths (fs_light_paths_build, docs/lighting.md). The
 * scene keeps the world's camera and render settings as defaults; the world may be destroyed
 * afterwards. _ex takes the light-path config (NULL: defaults; then, when the world budget gives
 * more than max_paths paths, as on the 3-torus levels, the lights fall back to their own budget
  * max_crossings = 2, min_attenuation = 1/256). */
fs_status fs_gpu_scene_create(fs_gpu *g, const fs_world *w, fs_gpu_scene **out, fs_error *err);
struct fs_light_config;
fs_status fs_gpu_scene_create_ex(fs_gpu *g, const fs_world *w, const struct fs_light_config *light_cfg,
                                 fs_gpu_scene **out, fs_error *err);
void fs_gpu_scene_destroy(fs_gpu_scene *s); /* NULL is fine */
/* The access path the scene ended up with (never AUTO). */
fs_gpu_scene_access fs_gpu_scene_access_used(const fs_gpu_scene *s);
/* Bytes of device buffers the scene holds (scene arrays and frame outputs), and its light-ray paths. */
uint64_t fs_gpu_scene_memory(const fs_gpu_scene *s);
/* The scene arrays alone (FS_GPU_SCENE_ARRAYS: geometry, BVH, paths, materials, textures, skies), without the frame outputs. */
uint64_t fs_gpu_scene_array_memory(const fs_gpu_scene *s);
uint32_t fs_gpu_scene_light_paths(const fs_gpu_scene *s);

/* What the scene build spent on its acceleration structure (fs_gpu_bvh.h, docs/rendering.md
 * "Acceleration"; printed by `foldspace bench`). */
typedef struct fs_gpu_bvh_stats {
    double build_ms; /* wall clock of the whole build (top and bottom levels, instance search) */
    uint64_t bytes;  /* nodes + instances + stored triangles on the GPU */
    uint32_t nodes;
    uint32_t meshes;      /* bottom levels built (distinct meshes) */
    uint32_t instances;   /* mesh objects that reuse another's bottom level */
    uint32_t tris_world;  /* triangles in the world */
    uint32_t tris_stored; /* triangles on the GPU (each distinct mesh once) */
    int max_depth;
} fs_gpu_bvh_stats;
fs_gpu_bvh_stats fs_gpu_scene_bvh_stats(const fs_gpu_scene *s);

typedef enum fs_gpu_mode {
    FS_GPU_PHONG = 0,   /* Phong with shadow rays along the light-ray paths (docs/shading.md) */
    FS_GPU_WHITTED = 1, /* + mirror reflection and Fresnel refraction, tree depth `depth` */
    FS_GPU_PATH = 2,    /* Lambertian path tracing, `spp` samples, `depth` bounces (docs/lighting.md) */
    FS_GPU_HIT = 3      /* the primary ray's first hit only, no shading: frame->id (light mask and
                           parity 0), prim, and frame->rgb = the ray's length to the hit (0: none) in
                           all three channels: what a ray-intersection library computes */
} fs_gpu_mode;

/* A sphere that moves from frame to frame (agents): in polytope `polytope`, local centre, radius,
 * material index of the world. It blocks camera, secondary and shadow rays of that polytope (a sphere
 * straddling a door shows only on the side of its polytope: give it twice, once per side, mapped). */
typedef struct fs_gpu_sphere {
    int polytope;
    double center[3];
    double radius;
    int material;
} fs_gpu_sphere;

/* Light through doors (docs/lighting.md "Many paths"). FAST (the default): a polytope with at most
 * FS_GPU_LIGHT_EXACT_MAX (8) light-ray paths is summed exactly, one with more gets a bounded number
 * of shadow rays per shading point (the strongest paths exactly, the rest resampled); EXACT: every
 * path's shadow ray, the reference. TREE: as FAST, but a polytope with more paths refines a cut of
 * its light tree (docs/lighting.md "The light tree"): at most FS_GPU_LIGHT_CUT shadow rays and a
 * number of node visits that grows with the log of the path count; unbiased (a still view averaged
 * over seeds converges to EXACT). */
typedef enum fs_gpu_light_mode {
    FS_GPU_LIGHT_MODE_FAST = 0,
    FS_GPU_LIGHT_MODE_EXACT = 1,
    FS_GPU_LIGHT_MODE_TREE = 2
} fs_gpu_light_mode;

typedef struct fs_gpu_render_desc {
    const fs_camera *camera;          /* NULL: the world's camera */
    const fs_render_settings *render; /* NULL: the world's settings */
    fs_gpu_mode mode;
    uint32_t *steps;         /* optional, width*height: polytope steps of each pixel */
    int depth;               /* whitted tree depth / path bounces; 0: 4 (whitted), 5 (path);
                                            at most FS_GPU_MAX_DEPTH (7) */
    int spp;                 /* path: samples per pixel; 0: 256 */
    int spp_per_dispatch;    /* path: samples per dispatch (progress granularity); 0: auto */
    uint32_t seed;           /* path: RNG seed */
    fs_progress_fn progress; /* path: called after each dispatch with the fraction done */
    void *progress_user;
    const uint8_t *resident;      /* optional, one byte per polytope: 0 = not resident (streamed
                                            out); a camera or secondary ray entering such a polytope
                                            ends as background (id 0). Shadow rays ignore it. NULL: all */
    const fs_gpu_sphere *spheres; /* optional dynamic spheres (at most FS_GPU_MAX_DYN_SPHERES = 256);
                                            id surface of sphere k: 0x600 + k */
    int nspheres;
    fs_gpu_light_mode light; /* light mode (0: fast) */
    uint32_t *prim;          /* optional, width*height: the world triangle (index into
                                            fs_world.tris) the primary ray hit, FS_GPU_NO_PRIM (~0) when
                                            it hit no mesh (Phong, Whitted and hit; path: always ~0) */
} fs_gpu_render_desc;

typedef struct fs_gpu_stats {
    double gpu_ms;              /* the trace dispatch, by timestamp queries (0 if unsupported) */
    uint64_t rays;              /* primary rays (pixels) */
    uint64_t steps;             /* polytope steps of all primary rays: one per polytope visited */
    int dispatches;             /* path tracing: dispatches summed into gpu_ms */
    int light_passes;           /* dispatches the exact light sum was split over (1: not split) */
    uint64_t loop_limit_pixels; /* lavapipe: pixels whose shader invocation still ran into its
                                    65535-iteration loop limit (cut short; a warning is printed) */
} fs_gpu_stats;

/* Renders one frame (frame->width x frame->height, any size) and reads colour and ids back into
 * frame. stats may be NULL. */
fs_status fs_gpu_render(fs_gpu_scene *s, const fs_gpu_render_desc *desc, fs_frame *frame,
                        fs_gpu_stats *stats, fs_error *err);

#endif
