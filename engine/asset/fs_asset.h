/* fs_asset.h - loading content files into plain C data: triangle meshes from glTF 2.0 (.gltf, .glb).
 * The glTF loader is a thin C++ shim over tinygltf + glm (asset_gltf.cpp); no C++ exception ever
 * leaves it, every failure comes back as an fs_status with a message in fs_error.
 *
 * Ownership: a successful load fills *out with malloc'd arrays that fs_mesh_data_free releases.
 * On failure *out is left zeroed, so fs_mesh_data_free on it is always safe.
 */
#ifndef FS_ASSET_H
#define FS_ASSET_H

#ifdef __cplusplus
extern "C" {   /* fs_world.h is plain C without its own guards; it includes only C-compatible headers */
#endif
#include "fs_world.h"

/* An indexed triangle soup in the file's world frame (node transforms applied). */
typedef struct fs_mesh_data {
    int nverts;
    double (*verts)[3];   /* nverts positions */
    int ntris;
    int (*tris)[3];       /* ntris triangles, indices into verts, in the file's winding order */
    /* ---- texture coordinates (textures, docs/shading.md) ---- */
    double (*uvs)[2];     /* nverts TEXCOORD_0 (u, v) as glTF gives them (v down the image), or NULL
                             unless every primitive has TEXCOORD_0 (FLOAT, or normalized UNSIGNED_BYTE /
                             UNSIGNED_SHORT, one per POSITION) */
} fs_mesh_data;

/* Load every triangle primitive (TRIANGLES, TRIANGLE_STRIP, TRIANGLE_FAN) of every mesh reachable
 * from the default scene (scene 0 when none is named; every mesh untransformed when the file has no
 * scenes), each with its node's composed transform (matrix or T*R*S, parent first). Vertices are not
 * shared between primitives or node instances.
 * Errors: FS_ERR_IO   missing / unreadable file;
 *         FS_ERR_SYNTAX not glTF (bad JSON, bad or truncated .glb container);
 *         FS_ERR_SCHEMA glTF that tinygltf rejects (missing required members, bad buffers);
 *         FS_ERR_VALUE  POINTS / LINES primitives, no triangles at all, a bad accessor (wrong type,
 *                       out of its buffer, index past the positions), a bad node / mesh index or a node cycle;
 *         FS_ERR_LIMIT  more than INT_MAX vertices or triangles; FS_ERR_NOMEM; FS_ERR_INTERNAL. */
fs_status fs_asset_load_gltf(const char *path, fs_mesh_data *out, fs_error *err);
/* The same with external buffer URIs resolved inside content_root (fs_io.h: relative, never absolute,
 * never outside, never from the current directory); fs_asset_load_gltf uses the glTF file's folder.
 * Limits, checked before anything is allocated by them (FS_ERR_LIMIT): the file size, the JSON nesting
 * depth (tinygltf's parser recurses), the declared vertex / index / triangle counts. */
#define FS_ASSET_MAX_FILE_BYTES    (256u << 20)
#define FS_ASSET_MAX_JSON_DEPTH    64
#define FS_ASSET_MAX_VERTICES      (1 << 20)
#define FS_ASSET_MAX_TRIANGLES     FS_MAX_TRIANGLES
#define FS_ASSET_MAX_ZERO_ELEMENTS 65536   /* elements of an accessor with no bufferView (all zeros) */
fs_status fs_asset_load_gltf_in(const char *path, const char *content_root, fs_mesh_data *out, fs_error *err);

/* Free the arrays and zero *m (NULL and zeroed meshes are fine). */
void fs_mesh_data_free(fs_mesh_data *m);

/* Axis-aligned bounds of the vertices (lo = hi = 0 for an empty mesh). */
void fs_mesh_data_bounds(const fs_mesh_data *m, double lo[3], double hi[3]);

#ifdef __cplusplus
}
#endif
#endif
