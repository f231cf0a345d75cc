/* fs_shared.h - constants shared by the C engine and the GLSL shaders (read by both compilers).
 * The GLSL build defines FS_GLSL. Anything here must mean the same on both sides: the pixel id
 * encoding is how the GPU tracer and the CPU reference are compared pixel by pixel. */
#ifndef FS_SHARED_H
#define FS_SHARED_H

#ifdef FS_GLSL
#define FS_U32(x) uint(x)
#define FS_I32(x) int(x)
#else
#include <stdint.h>
#define FS_U32(x) ((uint32_t)(x))
#define FS_I32(x) ((int32_t)(x))
#endif

/* Limits of a level (the loader rejects levels beyond them, naming the limit). */
#define FS_MAX_POLYTOPES 16384 /* worlds of 10,000 rooms (bench/scale); the pixel id has room for 65535 */
#define FS_MAX_OBJECTS 65536
#define FS_MAX_TRIANGLES 1000000
#define FS_MAX_LIGHTS 256
#define FS_MAX_POLY_VERTS 64  /* vertices of one polytope */
#define FS_MAX_FACETS 32      /* facets of one polytope */
#define FS_MAX_FACET_VERTS 16 /* vertices of one facet polygon */
#define FS_MAX_PATCH_VERTS 16 /* vertices of one door patch */
#define FS_MAX_DOORS_PER_FACET 8

/* Pixel id: what the primary ray ended on.
 *   bits 31..16  polytope index + 1 (0: background, the ray budget ran out or it left into nothing)
 *   bits 15..12  visibility mask of the first four lights that shade the hit (bit i: light i lit it)
 *   bit  11      checker parity of the surface texture at the hit (0 when the material has none)
 *   bits 10..0   surface: object index within the polytope (0..0x6FF), or FS_ID_FACET_BASE + facet */
#define FS_ID_BACKGROUND FS_U32(0)
#define FS_ID_FACET_BASE FS_U32(0x700)
#define FS_ID_MAKE(poly, surface, lightmask, parity)                          \
    ((FS_U32((poly) + 1) << 16) | ((FS_U32(lightmask) & FS_U32(0xF)) << 12) | \
     ((FS_U32(parity) & FS_U32(1)) << 11) | (FS_U32(surface) & FS_U32(0x7FF)))
#define FS_ID_POLY(id) (FS_I32((id) >> 16) - 1)
#define FS_ID_SURFACE(id) ((id)&FS_U32(0x7FF))
#define FS_ID_LIGHTMASK(id) (((id) >> 12) & FS_U32(0xF))
#define FS_ID_PARITY(id) (((id) >> 11) & FS_U32(1))

#endif
