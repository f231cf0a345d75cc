/* fs_table2_types.h - the state buffer of shaders/table2.comp (the GPU row of Table 2, bench/table2.c),
 * shared by C and GLSL the way shaders/fs_gpu_types.h shares the tracer's structs (one X-macro field
 * list, std430, vec4 members first, scalars in groups of four, size checked on the C side). */
#ifndef FS_TABLE2_TYPES_H
#define FS_TABLE2_TYPES_H

#include "fs_gpu_types.h"

#define FS_T2_MAXF 8 /* facet slots per room in the planes / doors arrays */

/* The forced ray between dispatches, and the host's settings for the next ones. */
#define FS_T2_STATE_FIELDS(X)                                                       \
    X(FS_VEC4, pos) /* xyz: the ray's point, local to `room` */                     \
    X(FS_VEC4, dir) /* xyz: its direction */                                        \
    X(FS_UINT, room)                                                                \
    X(FS_UINT, skip)   /* the facet it entered by + 1 (0: none) */                  \
    X(FS_UINT, visits) /* visits made so far */                                     \
    X(FS_UINT, crossings)                                                           \
    X(FS_UINT, hits)  /* visits whose room had a triangle hit before the exit */    \
    X(FS_UINT, chunk) /* host: visits per dispatch */                               \
    X(FS_UINT, total) /* host: N */                                                 \
    X(FS_UINT, mode)  /* host: 0 exit + crossing, 1 + triangles, 2 + them by BVH */ \
    X(FS_UINT, error) /* 1: a facet without door, 2: no exit, 3: BVH stack */       \
    X(FS_UINT, pad0)                                                                \
    X(FS_UINT, pad1)                                                                \
    X(FS_UINT, pad2)
FS_GPU_STRUCT(fs_t2_state, FS_T2_STATE_FIELDS)

/* A door slot: rows 0..2 of the affine isometry room-local -> next-room-local; info = (next room,
 * its facet, 1 when this facet has a door, 0). */
#ifdef FS_GLSL
struct fs_t2_door {
    vec4 row[3];
    uvec4 info;
};
#else
typedef struct fs_t2_door {
    fs_gpu_vec4 row[3];
    uint32_t info[4];
} fs_t2_door;
_Static_assert(sizeof(fs_t2_state) == 80 && offsetof(fs_t2_state, room) == 32 && offsetof(fs_t2_state, pad2) == 76, "fs_t2_state layout");
_Static_assert(sizeof(fs_t2_door) == 64 && offsetof(fs_t2_door, info) == 48, "fs_t2_door layout");
#endif

#endif
