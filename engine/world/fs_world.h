/* fs_world.h - the world model: an m-manifold (m = 2 or 3) made of convex m-polytopes glued at door
 * patches, with objects, materials, point lights, a camera and the ray budget.
 *
 * Everything a polytope owns is in its own local m-D coordinates, stored as 3 doubles (for m = 2 the
 * third coordinate is 0 and unused). A polytope may also carry a rigid pose in R^n (origin plus an
 * n x n orthonormal frame whose first m columns are its tangents and the rest its normals); the CPU
 * reference tracer works from poses, the GPU tracer and the game work intrinsically from the gluing
 * isometries of the doors (docs/math.md: "the gluing map").
 *
 * Ownership: fs_world_create / fs_world_destroy; the world owns all its arrays. Builders validate
 * what they are given and return FS_OK or an error with a message; a world that failed to build is
 * still safe to destroy. Call fs_world_finalize once after building, before using the world.
 */
#ifndef FS_WORLD_H
#define FS_WORLD_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "fs_base.h"
#include "fs_math.h"
#include "fs_shared.h"


typedef struct fs_material {
    char name[64];
    float diffuse[3];
    float specular[3];
    float shininess;
    float checker_color[3];                /* second diffuse colour of a checker texture */
    float checker_scale;                   /* cell size in local units; 0 = no checker */
    float emission[3];                     /* for the path tracer; Phong ignores it */
    float reflectivity, transparency, ior; /* used by Whitted and path tracing */
    int texture;                           /* 1 + index into world->textures (its texel colour multiplies diffuse);
                                   0: none, so a zeroed material is untextured */
} fs_material;

typedef struct fs_facet {
    int nverts;
    int verts[FS_MAX_FACET_VERTS]; /* indices into the polytope's vertices, in order around the facet
                                       (m = 2: the two endpoints) */
    double normal[3];              /* outward unit normal, local coordinates */
    double offset;                 /* plane: dot(normal, x) = offset */
    int material;                  /* index into world->materials */
    int first_door, door_count;    /* this facet's door patches: world->doors[first_door ...] */
    int uv_frame;                  /* 1 + index into world->facet_uvs (a texture frame the level gave);
                                       0: the default frame (fs_facet_uv_frame) */
} fs_facet;

typedef struct fs_pose {
    bool valid;
    fs_vec origin; /* R^n */
    fs_mat frame;  /* n x n orthonormal; columns 0..m-1 tangents (local axes), m..n-1 normals */
} fs_pose;

typedef struct fs_polytope {
    char name[64];
    bool is_box;
    double box_size[3]; /* for boxes: the box is [0,size] in local coordinates */
    int nverts;
    double verts[FS_MAX_POLY_VERTS][3];
    int nfacets;
    fs_facet facets[FS_MAX_FACETS];
    double centroid[3];
    fs_pose pose;
    int first_object, object_count; /* world->objects[first_object ...] */
    int first_light, light_count;   /* world->lights[first_light ...] */
    int room;                       /* the designed room this polytope is a piece of: the smallest polytope index joined to it
                 by cut doors (fs_world_finalize; itself without cuts) */
    /* Sky (outdoor spaces, fs_world_set_sky): a ray leaving through an open facet (bit f of
     * sky_open, outside every door patch) sees world->skies[sky] in this polytope's frame. */
    int sky;                 /* -1: none */
    uint32_t sky_open;       /* bit f: facet f opens onto the sky */
    double sky_rotation_deg; /* the map turned about local +z */
    float sky_intensity;     /* radiance scale */
} fs_polytope;

/* An HDR sky map: equirectangular (latitude-longitude), linear RGB, row 0 the zenith; see
 * fs_sky_radiance for how a direction reads it. Shared by the polytopes that name the same file. */
typedef struct fs_sky {
    char path[1024]; /* the file it was read from: canonical, inside the content root (fs_io_resolve) */
    int width, height;
    float *rgb; /* width * height * 3, owned by the world */
} fs_sky;

/* Canonical box facets: 0 -x, 1 +x, 2 -y, 3 +y, 4 -z (floor), 5 +z (ceiling); m = 2 boxes have
 * facets 0..3. The vertex order of opposite facets agrees under translation, so gluing +x of one box
 * to -x of another with the identity correspondence is the translation along x. */
enum { FS_BOX_NX = 0,
       FS_BOX_PX,
       FS_BOX_NY,
       FS_BOX_PY,
       FS_BOX_NZ,
       FS_BOX_PZ };

/* One directed door patch: leaving polytope `from` through facet `facet` inside the convex polygon
 * `patch` enters polytope `to` through `to_facet`. Every level door makes two of these (twins). */
typedef struct fs_door {
    int from, facet;
    int npatch;                          /* m = 3: >= 3 vertices; m = 2: 2 endpoints */
    double patch[FS_MAX_PATCH_VERTS][3]; /* in `from` local coordinates, on the facet plane */
    int to, to_facet;
    int twin;           /* the door going back */
    double xform[4][4]; /* affine isometry from-local -> to-local, homogeneous, row-major:
                                            x' = xform[0..2][0..2] x + xform[0..2][3]; row 3 = 0 0 0 1 */
    double residual;    /* congruence residual of the vertex correspondence */
    /* A cut face (docs/level-format.md "cut"): this door joins two pieces of one designed room, made
     * by cutting it (foldspace concat), by the identity in the room's coordinates. Tracers and the
     * light-path builder do not count crossing it; the designed doors are the others. */
    bool cut;
    /* Designed doors that are parts of one door of the room as designed (its patch cut with the
     * room): the smallest index of the non-cut doors with the same room (fs_polytope.room) on both
     * sides and the same gluing. fs_world_finalize sets it; without cut doors it is the door's own
     * index. -1 for a cut door. */
    int group;
} fs_door;

typedef enum fs_object_kind { FS_OBJ_BOX = 0,
                              FS_OBJ_SPHERE = 1,
                              FS_OBJ_MESH = 2 } fs_object_kind;

typedef struct fs_object {
    char name[64];
    fs_object_kind kind;
    int polytope;
    int material;
    double bmin[3], bmax[3]; /* box: axis-aligned in local coordinates; mesh: its bounds */
    double center[3];        /* sphere */
    double radius;
    int first_tri, tri_count; /* mesh: world->tris[first_tri ...] */
    bool has_uv;              /* mesh: its triangles carry texture coordinates (fs_tri.uv) */
    int mesh_file;            /* mesh read from a file: 1 + its index in world->mesh_files; 0: given inline */
} fs_object;

/* Where a mesh object's triangles came from when a level read them from a glTF file: its canonical
 * path and the placement the level gave (a vertex v lands at scale * Rz(rotate_z) v + translate).
 * The level saver can then refer to the file instead of writing the triangles out (fs_level.h). */
typedef struct fs_mesh_file {
    char *path; /* owned by the world */
    double translate[3], scale, rotate_z;
} fs_mesh_file;

typedef struct fs_tri {
    double v[3][3];
    double uv[3][2]; /* texture coordinates of the corners (meshes with has_uv; else 0) */
} fs_tri;

typedef struct fs_light {
    int polytope;
    double pos[3];
    float color[3];
    float intensity;
    float falloff; /* attenuation 1 / (1 + falloff * d^2) */
} fs_light;

typedef struct fs_camera {
    int polytope;
    double pos[3];
    double view[3], up[3]; /* local, orthonormal after fs_camera_orthonormalize */
    double fov_deg;        /* vertical field of view for m = 3, horizontal for m = 2 */
} fs_camera;

typedef struct fs_render_settings {
    int max_crossings;   /* door crossings before the ray gives up */
    double max_distance; /* total path length before the ray gives up */
    float background[3]; /* colour of a ray that ran out of budget or left into nothing */
    float ambient[3];
} fs_render_settings;

/* ---- textures (docs/shading.md "Textures") ----
 * A texture is a linear-RGB mip chain built from an sRGB image: level 0 is the image (texel (i, j),
 * row j = 0 the top row, at u = (i + 0.5) / width, v = (j + 0.5) / height, as glTF), level l + 1 is a
 * 2 x 2 box filter of level l in linear space (a last odd row or column is averaged with itself:
 * the box is clamped to the level), down to 1 x 1. Texels are 4 floats (rgb, a = 1) in one array,
 * level l at texels[4 * level_off[l] ...], the layout the GPU buffer copies. */
#define FS_TEX_MAX_LEVELS 16
#define FS_TEX_MAX_SIDE 8192        /* texels per side of level 0 */
#define FS_TEX_MAX_PIXELS (1 << 22) /* texels of level 0 (4 Mpixel: 85 MiB of floats with its mips) */
typedef enum fs_tex_wrap { FS_TEX_REPEAT = 0,
                           FS_TEX_CLAMP = 1 } fs_tex_wrap;
typedef struct fs_texture {
    char path[1024]; /* the file it was read from (resolved) */
    fs_tex_wrap wrap;
    int width, height, levels;
    int level_w[FS_TEX_MAX_LEVELS], level_h[FS_TEX_MAX_LEVELS];
    size_t level_off[FS_TEX_MAX_LEVELS]; /* first texel of each level */
    size_t ntexels;                      /* all levels */
    float *texels;                       /* 4 * ntexels floats, owned by the world */
    float mean[3];                       /* the 1 x 1 level: the mean of the image in linear space */
} fs_texture;

/* A texture frame of one facet, as the level gave it ("facet_uv"): the texture coordinate of a point
 * x of the facet is ((x - origin).u / |u|^2, (x - origin).v / |v|^2); u and v span one repeat. */
typedef struct fs_facet_uv {
    int poly, facet;
    double origin[3], u[3], v[3];
} fs_facet_uv;

typedef struct fs_world {
    char name[128];
    int m;          /* manifold dimension, 2 or 3 */
    int n;          /* embedding dimension when poses are known (m < n <= FS_NMAX), else 0 */
    bool has_poses; /* every polytope has a valid pose */

    fs_material *materials;
    int nmaterials, cap_materials;
    fs_polytope *polytopes;
    int npolytopes, cap_polytopes;
    fs_door *doors;
    int ndoors, cap_doors;
    fs_object *objects;
    int nobjects, cap_objects;
    fs_tri *tris;
    int ntris, cap_tris;
    fs_light *lights;
    int nlights, cap_lights;
    fs_sky *skies;
    int nskies, cap_skies;
    fs_texture *textures;
    int ntextures, cap_textures;
    fs_facet_uv *facet_uvs;
    int nfacet_uvs, cap_facet_uvs;
    /* The files the world was read from (the level, its mesh files, skies, textures), as the loader
     * resolved them; `play --watch` reloads when one changes. Empty for worlds built in code. */
    char **sources;
    int nsources, cap_sources;
    fs_mesh_file *mesh_files; /* fs_object.mesh_file */
    int nmesh_files, cap_mesh_files;

    fs_camera camera;
    fs_render_settings render;
    bool has_cut_doors; /* some door is a cut face (fs_door.cut); set by fs_world_finalize */
    bool finalized;

    /* Private to engine/world: polytope name -> index (open addressing, -1 empty, name_cap a power
     * of two above twice npolytopes), so adding and finding polytopes by name stays O(1) in
     * 10,000-room worlds. Polytope names are not changed after they are added. */
    int *name_slots;
    int name_cap;
} fs_world;

fs_world *fs_world_create(int m);
void fs_world_destroy(fs_world *w);

/* Builders. Each returns FS_OK and writes the new index to *out_index (may be NULL), or an error. */
fs_status fs_world_add_material(fs_world *w, const fs_material *mat, int *out_index, fs_error *err);
int fs_world_find_material(const fs_world *w, const char *name); /* -1 if absent */
int fs_world_find_polytope(const fs_world *w, const char *name); /* -1 if absent */

/* A box [0,size]^m; all facets get `material`. */
fs_status fs_world_add_box(fs_world *w, const char *name, const double size[3], int material,
                           int *out_index, fs_error *err);
/* A general convex polytope: vertices, and facets as vertex index lists (m = 3: ordered around the
 * polygon, either winding; m = 2: two indices). Checks convexity, planarity and that every facet
 * plane has all vertices on its inner side. */
fs_status fs_world_add_polytope(fs_world *w, const char *name, int nverts, const double (*verts)[3],
                                int nfacets, const int *facet_nverts, const int *facet_verts /* concatenated */,
                                int material, int *out_index, fs_error *err);
/* Pose of a polytope in R^n: origin (n) and the m tangents (n each); normals are completed
 * (Gram-Schmidt) if not given, with the sign chosen so that det(frame) = +1. */
fs_status fs_world_set_pose(fs_world *w, int poly, int n, const double *origin, const double *tangents /* m*n */,
                            const double *normals /* (n-m)*n or NULL */, fs_error *err);

/* A door between facet fa of polytope a and facet fb of polytope b (a == b allowed). Patches are
 * given in each polytope's local coordinates; NULL means the whole facet, vertices in the facet's
 * order. map[i] is the index of the b-patch vertex that corresponds to a-patch vertex i (NULL:
 * identity). Derives the gluing isometry (the a-outward facet normal goes to the b-inward one), checks
 * that the map is a bijection, that each patch lies on its facet and inside it, is convex, and that
 * the patches are congruent under the map (error gives the residual). Creates both directed doors. */
fs_status fs_world_add_door(fs_world *w, int a, int fa, int npa, const double (*pa)[3],
                            int b, int fb, int npb, const double (*pb)[3], const int *map,
                            int *out_index /* the a->b door; valid until fs_world_finalize, which sorts the doors */, fs_error *err);

/* Marks door `door` (an index from fs_world_add_door, before fs_world_finalize) and its twin as a cut
 * face: both sides pieces of one designed room, glued by the identity (checked by fs_world_finalize). */
fs_status fs_world_set_door_cut(fs_world *w, int door, fs_error *err);

fs_status fs_world_add_box_object(fs_world *w, int poly, const double bmin[3], const double bmax[3],
                                  int material, const char *name, fs_error *err);
fs_status fs_world_add_sphere(fs_world *w, int poly, const double center[3], double radius,
                              int material, const char *name, fs_error *err);
/* Triangles (m = 3 only) as vertex positions plus index triples. */
fs_status fs_world_add_mesh(fs_world *w, int poly, int nverts, const double (*verts)[3], int ntris,
                            const int (*tris)[3], int material, const char *name, fs_error *err);
fs_status fs_world_add_light(fs_world *w, int poly, const double pos[3], const float color[3],
                             float intensity, float falloff, fs_error *err);

/* Skies. add_sky takes ownership of rgb (malloc'd, width * height * 3 floats; freed on error too);
 * find_sky returns the index of the sky read from `path`, or -1. set_sky gives polytope poly the sky
 * `sky` turned by rotation_deg about +z, scaled by intensity (>= 0), open at the facets of open_mask
 * (bits beyond its facets are an error). copy_sky gives dst's polytope what src's has (sharing
 * nothing: the map is copied unless dst already holds the same path). */
fs_status fs_world_add_sky(fs_world *w, const char *path, int width, int height, float *rgb, int *out_index,
                           fs_error *err);
int fs_world_find_sky(const fs_world *w, const char *path);
fs_status fs_world_set_sky(fs_world *w, int poly, int sky, double rotation_deg, float intensity, uint32_t open_mask,
                           fs_error *err);
fs_status fs_world_copy_sky(fs_world *dst, int dst_poly, const fs_world *src, int src_poly, fs_error *err);
/* Radiance of the sky of polytope poly in the local direction d (not necessarily unit; black for a
 * polytope without a sky or d = 0): longitude phi = atan2(d_y, d_x) - rotation, latitude
 * theta = asin(d_z / |d|); u = 0.5 - phi / 2pi (wrapped), v = 0.5 - theta / pi; bilinear between
 * texel centres ((i + 0.5) / width, (j + 0.5) / height), wrapping in u, clamped in v; times the
 * intensity. The GPU tracer (shaders/trace.comp) reads the map the same way in float32. */
void fs_sky_radiance(const fs_world *w, int poly, const double d[3], float rgb[3]);

/* Textures (fs_texture.c). add_texture takes ownership of rgb (malloc'd, width * height * 3 floats,
 * linear, >= 0 and finite; freed on error too), builds the mip chain and writes its index;
 * find_texture returns the index of the texture read from `path` with that wrap, or -1.
 * copy_textures appends every texture of src to dst (same indices when dst has none: copies of a
 * world keep their materials' texture indices). */
fs_status fs_world_add_texture(fs_world *w, const char *path, fs_tex_wrap wrap, int width, int height, float *rgb,
                               int *out_index, fs_error *err);
int fs_world_find_texture(const fs_world *w, const char *path, fs_tex_wrap wrap);
fs_status fs_world_copy_textures(fs_world *dst, const fs_world *src, fs_error *err);
/* Meshes with texture coordinates: as fs_world_add_mesh, uvs[i] the (u, v) of vertex i (NULL: none). */
fs_status fs_world_add_mesh_uv(fs_world *w, int poly, int nverts, const double (*verts)[3], const double (*uvs)[2],
                               int ntris, const int (*tris)[3], int material, const char *name, fs_error *err);
/* The texture frame of facet `facet` of polytope `poly` (m = 3; u, v finite, non-zero, not parallel). */
fs_status fs_world_set_facet_uv(fs_world *w, int poly, int facet, const double origin[3], const double u[3],
                                const double v[3], fs_error *err);
/* The frame texture coordinates of the facet are read in: uv(x) = ((x - o).a, (x - o).b), and
 * density, the texture-space area per unit of facet area (|(a x b).n|). The level's facet_uv gives
 * a = u / |u|^2, b = v / |v|^2; the default frame has o = the facet's first vertex, a = the unit
 * vector along its first edge, b = n x a (n the outward normal): 1 unit of length per repeat. */
void fs_facet_uv_frame(const fs_world *w, int poly, int facet, double o[3], double a[3], double b[3], double *density);
/* Texture coordinates of local point x on a mesh triangle (barycentric, by least squares in the
 * triangle's plane) and the texture-space area per unit of triangle area. */
void fs_tri_uv(const fs_tri *t, const double x[3], double uv[2], double *density);
/* The mip level (fractional, in [0, levels - 1]) for a ray cone of width cone (the distance
 * travelled times the pixel angle) meeting a surface of texture density `density` at |cos| =
 * cos_abs between the ray and the normal: log2(cone * sqrt(width * height * density) / max(cos_abs,
 * 1e-4)), clamped; 0 when the footprint is not positive. */
double fs_texture_level(const fs_texture *t, double cone, double density, double cos_abs);
/* Trilinear sample: bilinear (texel centres, the texture's wrap; repeat takes u - floor(u), clamp
 * clamps u to [0, 1]) in levels floor(level) and the next, mixed by the fraction. Linear RGB. */
void fs_texture_sample(const fs_texture *t, double u, double v, double level, float rgb[3]);
/* Records that mesh object `object` (an index of w->objects) was read from the glTF file `path`
 * (canonical) with that placement (fs_mesh_file). */
fs_status fs_world_set_mesh_file(fs_world *w, int object, const char *path, const double translate[3], double scale,
                                 double rotate_z, fs_error *err);
/* Appends to dst, in its polytope `poly`, a copy of src's object `object` (for a mesh: its triangles,
 * texture coordinates, bounds and file record, copied as they are; dst keeps its own material
 * indices, which must name the same materials). */
fs_status fs_world_copy_object(fs_world *dst, int poly, const fs_world *src, int object, fs_error *err);
/* Records a file the world was read from (a copy of path; a path already listed is not added twice). */
fs_status fs_world_add_source(fs_world *w, const char *path, fs_error *err);

/* Sorts objects and lights by polytope and doors by (from, facet), fills the per-polytope and
 * per-facet ranges, checks every object and light lies inside its polytope, checks poses against the
 * gluing when poses are known (has_poses, n), orthonormalizes the camera. Call once. */
fs_status fs_world_finalize(fs_world *w, fs_error *err);

/* ---- queries used by tracers, navigation and tests ---- */
/* Signed distance of local point x to the polytope (negative inside): max over facets of n.x - d. */
double fs_polytope_sdist(const fs_polytope *p, const double x[3]);
/* The same, and the facet it is measured from (the first of largest n.x - d; -1 without facets). */
double fs_polytope_sdist_facet(const fs_polytope *p, const double x[3], int *facet);
/* Exit of the ray x + t d (t > 0) from the polytope: smallest t over facets whose plane the ray
 * leaves through, skipping facet `skip` (-1 for none). Returns the facet index or -1. */
int fs_polytope_exit(const fs_polytope *p, const double x[3], const double d[3], int skip, double *t);
/* The door of facet `facet` of `poly` whose patch contains local point x (within tol), or -1. */
int fs_world_door_at(const fs_world *w, int poly, int facet, const double x[3], double tol);
/* Apply a door's gluing isometry to a point / a direction. */
void fs_door_map_point(const fs_door *d, const double x[3], double out[3]);
void fs_door_map_dir(const fs_door *d, const double v[3], double out[3]);
/* Local point / direction of polytope p to R^n (needs a pose) and back (projection). */
fs_vec fs_pose_point(const fs_world *w, int poly, const double x[3]);
fs_vec fs_pose_dir(const fs_world *w, int poly, const double v[3]);
void fs_pose_local_point(const fs_world *w, int poly, fs_vec p, double out[3]);
void fs_pose_local_dir(const fs_world *w, int poly, fs_vec v, double out[3]);
/* Largest distance in R^n between corresponding door patch vertices under the poses (0 if exact). */
double fs_world_pose_residual(const fs_world *w);
/* Make camera view unit, up orthogonal to view and unit (m = 2: up = +z, view in the xy plane). */
void fs_camera_orthonormalize(fs_camera *c, int m);
/* Local left = up x view (m = 3); m = 2: (0,0,1) x view. */
void fs_camera_left(const fs_camera *c, double left[3]);
/* Primary ray direction (local, unit) through image point (px, py) of a width x height image (pixel
 * (i, j) has its centre at (i + 0.5, j + 0.5)): Appendix A, a
 * linear combination of view, left and up; m = 2 ignores py (the 1-D view is
 * stretched over the image height). */
void fs_camera_ray(const fs_camera *c, int m, int width, int height, double px, double py, double dir[3]);

#endif
