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
extern "C" { /* fs_world.h is plain C without its own guards; it includes only C-compatible headers */
#endif
#include "fs_world.h"

/* An indexed triangle soup in the file's world frame (node transforms applied). */
typedef struct fs_mesh_data {
    int nverts;
    double (*verts)[3]; /* nverts positions */
    int ntris;
    int (*tris)[3]; /* ntris triangles, indices into verts, in the file's winding order */
    /* ---- texture coordinates (textures, docs/shading.md) ---- */
    double (*uvs)[2]; /* nverts TEXCOORD_0 (u, v) as glTF gives them (v down the image), or NULL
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
#define FS_ASSET_MAX_FILE_BYTES (256u << 20)
#define FS_ASSET_MAX_JSON_DEPTH 64
#define FS_ASSET_MAX_VERTICES (1 << 20)
#define FS_ASSET_MAX_TRIANGLES FS_MAX_TRIANGLES
#define FS_ASSET_MAX_ZERO_ELEMENTS 65536 /* elements of an accessor with no bufferView (all zeros) */
fs_status fs_asset_load_gltf_in(const char *path, const char *content_root, fs_mesh_data *out, fs_error *err);

/* Free the arrays and zero *m (NULL and zeroed meshes are fine). */
void fs_mesh_data_free(fs_mesh_data *m);

/* Axis-aligned bounds of the vertices (lo = hi = 0 for an empty mesh). */
void fs_mesh_data_bounds(const fs_mesh_data *m, double lo[3], double hi[3]);


/* ---- glTF scenes, node by node, for `foldspace import` (asset_scene.cpp) ----
 * Unlike fs_asset_load_gltf, which flattens a file into one triangle soup, this keeps what a level
 * importer needs: every node of the default scene with its name, parent, composed transform and
 * extras, its mesh primitives (positions with the node's transform applied, TEXCOORD_0, material),
 * cameras, KHR_lights_punctual lights, materials and images (the encoded bytes, not decoded).
 * Coordinates stay in the glTF frame (+Y up); the importer converts. Ownership: fs_scene_free. */
typedef struct fs_scene_prim {
    int node;     /* index into fs_scene.nodes */
    int material; /* index into fs_scene.materials, -1: none */
    int nverts;
    double (*pos)[3]; /* scene frame: the node's composed transform applied */
    float (*uv)[2];   /* TEXCOORD_0, NULL when the primitive has none */
    int ntris;
    int (*tris)[3]; /* indices into pos, the file's winding */
} fs_scene_prim;

typedef struct fs_scene_node {
    char name[128];          /* "" when unnamed (cut at 127 bytes) */
    int gltf_index;          /* its index in the file's "nodes" (for $.nodes[i] in messages) */
    int parent;              /* index into fs_scene.nodes, -1 for a root of the scene */
    double xform[4][4];      /* composed transform, row-major: x' = xform[0..2][0..2] x + xform[0..2][3] */
    int first_prim, nprims;  /* its mesh's primitives in fs_scene.prims */
    int gltf_mesh;           /* the file's mesh index, -1 */
    int camera;              /* the file's camera index, -1 */
    bool camera_perspective; /* false: orthographic */
    double camera_yfov_deg;
    int light;                 /* index into fs_scene.lights, -1 */
    bool has_turn, has_mirror; /* from extras {"turn": degrees, "mirror": bool} */
    double turn;
    bool mirror;
} fs_scene_node;

typedef struct fs_scene_material {
    char name[64];
    float base_color[4];       /* baseColorFactor, linear RGBA */
    float metallic, roughness; /* factors */
    float emissive[3];
    bool alpha_blend;        /* alphaMode BLEND */
    int base_texture_image;  /* index into fs_scene.images, -1: no base-colour texture */
    bool base_texture_clamp; /* the sampler clamps (CLAMP_TO_EDGE) in both directions; else repeat */
    int base_texcoord;       /* the TEXCOORD set the texture uses */
} fs_scene_material;

typedef struct fs_scene_light {
    char name[64];
    char type[16]; /* "point", "spot", "directional" */
    float color[3];
    float intensity; /* candela for point and spot lights */
    float range;     /* 0: infinite */
} fs_scene_light;

typedef struct fs_scene_image {
    char uri[1024];       /* as written in the file ("" when embedded in a bufferView) */
    char mime[32];        /* "image/png", "image/jpeg" or "" */
    unsigned char *bytes; /* the encoded file, as is */
    size_t len;
} fs_scene_image;

typedef struct fs_scene {
    fs_scene_node *nodes;
    int nnodes; /* the default scene's nodes, parents before children */
    fs_scene_prim *prims;
    int nprims;
    fs_scene_material *materials;
    int nmaterials;
    fs_scene_light *lights;
    int nlights;
    fs_scene_image *images;
    int nimages;
} fs_scene;

/* Load the default scene (scene 0 when none is named) of a .gltf / .glb. External buffer and image
 * URIs resolve inside content_root (NULL: the file's folder), as for fs_asset_load_gltf_in, with its
 * limits. Errors as fs_asset_load_gltf_in, plus FS_ERR_VALUE for extras of the wrong type
 * ($.nodes[i].extras.turn: expected a number) and a node that is not in the default scene's trees
 * is simply not listed. On failure *out is zeroed. */
fs_status fs_asset_load_scene(const char *path, const char *content_root, fs_scene *out, fs_error *err);
void fs_scene_free(fs_scene *s);

#ifdef __cplusplus
}
#endif
#endif
