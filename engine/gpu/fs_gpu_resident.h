/* fs_gpu_resident.h - streaming on the GPU: a scene that holds only the polytopes a camera keeps
 * resident (fs_nav_resident, docs/streaming.md), updated in place as the set changes.
 *
 * The world's arrays are packed once on the host (facets, doors, objects, BVH, light-ray paths, as
 * fs_gpu_scene_create does); the device scene holds slots: resident polytopes with their facets,
 * doors, patch edges, objects, BVH top levels and light-ray paths, the meshes (bottom levels and
 * triangles) their objects use (shared, reference counted), and the "shadow support": polytopes
 * that the shadow rays of a resident polytope's light-ray paths walk through, held without their
 * own paths and marked not resident. A door leading out of what is held points at slot 0, which is
 * never resident, so a camera or secondary ray entering it ends as background: exactly what the
 * whole-world scene does with the residency mask (fs_gpu_render_desc.resident). Materials, lights
 * (at most FS_MAX_LIGHTS), textures and sky maps are per world and stay whole.
 *
 * fs_gpu_resident_update uploads what enters into freed ranges (queue-ordered copies of the changed
 * elements only, no device wait) and frees what leaves; when a range no longer fits, the device scene is laid out
 * again at twice the capacity (stats.relayout). The images equal the whole world's under the mask,
 * pixel for pixel and id for id (tests/nav/test_nav_stream_image.c, test_nav_stream_walk.c).
 * Not thread-safe; destroy before the context. */
#ifndef FS_GPU_RESIDENT_H
#define FS_GPU_RESIDENT_H

#include <stdint.h>

#include "fs_gpu.h"

typedef struct fs_gpu_resident fs_gpu_resident;

typedef struct fs_gpu_resident_stats {
    int resident;            /* polytopes of the mask */
    int held;                /* slots in use: resident + shadow support */
    int entered, left;       /* polytopes uploaded / freed by this update */
    int meshes;              /* distinct meshes (bottom levels) held */
    uint64_t bytes_uploaded; /* scene bytes written to the device by this update */
    double upload_ms;        /* wall time of this update (host packing, staging writes, submit), wait_ms included */
    double wait_ms;          /* of which waiting for a staging buffer of the ring (its copies of RES_RING updates ago) */
    bool relayout;           /* the device scene was laid out again (first update, or a pool was full) */
    uint64_t device_bytes;   /* fs_gpu_scene_array_memory of the device scene after the update (no frame outputs) */
} fs_gpu_resident_stats;

/* Packs the world (and its light-ray paths, light_cfg as fs_gpu_scene_create_ex) on the host; the
 * device scene is made by the first update. The world may be destroyed afterwards. */
fs_status fs_gpu_resident_create(fs_gpu *g, const fs_world *w, const struct fs_light_config *light_cfg,
                                 fs_gpu_resident **out, fs_error *err);
void fs_gpu_resident_destroy(fs_gpu_resident *r); /* NULL is fine */
/* Makes the device scene hold the polytopes of mask (one byte per world polytope, nonzero:
 * resident) and their shadow support. The changed ranges go through a staging ring and are copied
 * in queue order (after the frames already submitted, before the next): no wait for the frames in
 * flight, except on a relayout (a new device scene). stats may be NULL. */
fs_status fs_gpu_resident_update(fs_gpu_resident *r, const uint8_t *mask, fs_gpu_resident_stats *stats, fs_error *err);

/* A render of the world under the current mask (desc in world terms: camera polytope, dynamic
 * spheres; desc->resident is ignored, desc->prim must be NULL); the frame's ids name world
 * polytopes. */
fs_status fs_gpu_resident_render(fs_gpu_resident *r, const fs_gpu_render_desc *desc, fs_frame *frame, fs_gpu_stats *stats,
                                 fs_error *err);
/* For the presenter (fs_gpu_present_frame): the device scene (it changes with a relayout: fetch it
 * per frame) and desc mapped to its slots into *out (valid until the next call on r). Ids of such
 * a frame name slots. */
fs_gpu_scene *fs_gpu_resident_scene(fs_gpu_resident *r);
fs_status fs_gpu_resident_map_desc(fs_gpu_resident *r, const fs_gpu_render_desc *desc, fs_gpu_render_desc *out, fs_error *err);
/* The world polytope in slot s (-1: free or slot 0). */
int fs_gpu_resident_slot_polytope(const fs_gpu_resident *r, int slot);

#endif
