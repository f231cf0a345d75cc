/* fs_gpu_bvh.h - the acceleration structure of the GPU tracer (docs/rendering.md "Acceleration"):
 * a binned-SAH BVH per mesh over its triangles in the mesh's own coordinates (bottom level), and
 * per polytope a small one over its objects (top level), flattened into one fs_gpu_bvh_node array
 * (shaders/fs_gpu_types.h). A mesh used several times (in several rooms or in one) is stored once:
 * every later copy that is an affine image of an earlier one becomes an instance of it.
 *
 * Built on the CPU by fs_gpu_host_scene_build; the functions here are also the C traversal that the
 * tests compare with brute force (the same float arithmetic as shaders/trace.comp). The CPU
 * reference tracer (engine/ref) does not use any of this: it stays brute force, the oracle. */
#ifndef FS_GPU_BVH_H
#define FS_GPU_BVH_H

#include <stdbool.h>
#include <stdint.h>

#include "fs_gpu.h"
#include "fs_gpu_types.h"
#include "fs_world.h"

/* A BVH over boxes: nodes[0] is the root, the two children of an internal node are adjacent
 * (left = lo.w, right = left + 1); leaf primitives are order[lo.w .. lo.w + hi.w). */
typedef struct fs_gpu_bvh {
    fs_gpu_bvh_node *nodes;
    uint32_t nnodes, cap;
    uint32_t *order;
    uint32_t nprims;
    int depth; /* longest root-to-leaf path (edges) */
} fs_gpu_bvh;

/* Binned SAH (16 bins per axis, traversal cost 1, intersection cost 1 per primitive), leaves of at
 * most max_leaf primitives (more only where every centroid coincides and the depth limit forces it).
 * Every root-to-leaf path stays below FS_GPU_BVH_STACK - 1 edges (object-median splits take over near
 * the limit), so the GPU's fixed traversal stack cannot overflow. Boxes are padded outwards by a few
 * float ulps so that a hit computed by the triangle test is never lost by the slab test of its box. */
fs_status fs_gpu_bvh_build(const float (*lo)[3], const float (*hi)[3], uint32_t n, uint32_t max_leaf,
                           fs_gpu_bvh *out, fs_error *err);
void fs_gpu_bvh_free(fs_gpu_bvh *b);
/* SAH cost of the tree (traversal 1 per internal node, 1 per leaf primitive, area-weighted from the
 * root): a leaf of everything costs n. */
double fs_gpu_bvh_sah_cost(const fs_gpu_bvh *b);


struct fs_gpu_host_scene;
/* Fills s->bvh_nodes, s->instances, replaces s->tris by the stored triangles in bottom-level order
 * and fills s->tri_src / s->obj_tri_delta (for mapping a stored triangle back to the world's). Called
 * by fs_gpu_host_scene_build after the objects and triangles are packed. */
fs_status fs_gpu_bvh_scene_build(const fs_world *w, struct fs_gpu_host_scene *s, fs_error *err);

/* The C twin of trace.comp's hit_objects: nearest object of polytope poly hit by (o, d) with t < tmax
 * (any: stop at the first). Returns t (INFINITY: none), *obj the object, *tri the stored triangle
 * (meshes; else 0). */
float fs_gpu_bvh_hit_objects(const struct fs_gpu_host_scene *s, uint32_t poly, const float o[3], const float d[3],
                             float tmax, bool any, uint32_t *obj, uint32_t *tri);
/* Brute force over the same packed scene (every object, every stored triangle through its
 * instance): what the BVH must agree with. */
float fs_gpu_bvh_hit_objects_brute(const struct fs_gpu_host_scene *s, uint32_t poly, const float o[3], const float d[3],
                                   float tmax, uint32_t *obj, uint32_t *tri);

#endif
