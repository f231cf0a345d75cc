/* fs_gpu_types.h - every struct, binding index and constant the GPU tracer shares between C and GLSL.
 * Read by both compilers: the shader build defines FS_GLSL. Each struct is declared once as an
 * X-macro field list, so the C declaration, the GLSL declaration and the field-wise readback test
 * (tests/gpu/test_gpu_types.c + shaders/readback.comp) cannot drift apart. Layout rule: std430,
 * vec4 members first, then scalars in groups of four, every struct a multiple of 16 bytes, no bare
 * vec3 (docs/style.md rule 2). The C side checks sizes and offsets with _Static_assert. */
#ifndef FS_GPU_TYPES_H
#define FS_GPU_TYPES_H

#include "fs_shared.h"

#ifdef FS_GLSL
#define FS_VEC4 vec4
#define FS_UINT uint
#define FS_FLOAT float
#define FS_GPU_STRUCT(name, FIELDS) \
    struct name {                   \
        FIELDS(FS_GPU_DECL_FIELD)   \
    };
#define FS_F32(x) float(x)
#else
#include <stddef.h>
#include <stdint.h>
typedef struct fs_gpu_vec4 {
    float x, y, z, w;
} fs_gpu_vec4;
#define FS_VEC4 fs_gpu_vec4
#define FS_UINT uint32_t
#define FS_FLOAT float
#define FS_GPU_STRUCT(name, FIELDS) \
    typedef struct name {           \
        FIELDS(FS_GPU_DECL_FIELD)   \
    } name;
#define FS_F32(x) ((float)(x))
#endif
#define FS_GPU_DECL_FIELD(type, name) type name;

/* ---- constants ---- */
#define FS_GPU_LOCAL_X 8 /* compute workgroup: 8 x 4 pixels */
#define FS_GPU_LOCAL_Y 4
#define FS_GPU_T_MIN FS_F32(1e-6)         /* object hits need t > this (docs/shading.md) */
#define FS_GPU_PATCH_TOL FS_F32(1e-5)     /* door patch containment, local units (float32) */
#define FS_GPU_SHADOW_OFFSET FS_F32(1e-4) /* shadow rays start at p + offset N */
#define FS_GPU_MAX_LIGHT_MASK 4           /* lights recorded in the pixel id */

/* Light modes (fs_gpu_params.light_mode; docs/lighting.md "Many paths"). EXACT: every path of the
 * polytope gets its shadow ray. FAST: a polytope with at most FS_GPU_LIGHT_EXACT_MAX paths is summed
 * exactly as well (the same code, the same picture); one with more gets FS_GPU_LIGHT_HEAD shadow
 * rays for its strongest paths by unshadowed contribution at the point and FS_GPU_LIGHT_TAIL
 * resampled (systematic resampling) shadow rays for the rest: at most max(EXACT_MAX, HEAD + TAIL) per
 * shading point however many paths there are. */
#define FS_GPU_LIGHT_FAST FS_U32(0)
#define FS_GPU_LIGHT_EXACT FS_U32(1)
/* TREE: a polytope with more than FS_GPU_LIGHT_EXACT_MAX paths refines a cut of at most
 * FS_GPU_LIGHT_CUT nodes of its light tree (docs/lighting.md "The light tree"), draws one path per
 * inner node of the cut, and casts HEAD + TAIL shadow rays over the cut as FAST does over all paths. */
#define FS_GPU_LIGHT_TREE FS_U32(2)
#define FS_GPU_LIGHT_CUT 32 /* at most 32: the head is a bit mask over the entries */
#define FS_GPU_LIGHT_RIS 2  /* candidate paths per inner cut node, resampled to one shadow ray */
#define FS_GPU_LIGHT_EXACT_MAX 8
#define FS_GPU_LIGHT_HEAD 8 /* the shader's head list is written out for exactly 8 */
#define FS_GPU_LIGHT_TAIL 4 /* and its pick slots for at most 4 */

/* object kinds (fs_object_kind values) */
#define FS_GPU_OBJ_BOX FS_U32(0)
#define FS_GPU_OBJ_SPHERE FS_U32(1)
#define FS_GPU_OBJ_MESH FS_U32(2)

/* render modes (FS_GPU_PARAMS.mode; also bits 24..26 of the specialization constant, 7 = read P.mode).
 * HIT: the primary ray's first hit only (walked through the doors as in Phong), no shading: out_id
 * (light mask and checker parity 0), out_prim, and out_color = (t, t, t, 1) with t the ray's length
 * to the hit (0: background), the work a ray-intersection library does (bench/bvh_embree). */
#define FS_GPU_MODE_PHONG FS_U32(0)
#define FS_GPU_MODE_WHITTED FS_U32(1)
#define FS_GPU_MODE_PATH FS_U32(2)
#define FS_GPU_MODE_HIT FS_U32(3)
#define FS_GPU_MODE_ANY FS_U32(7)

/* Scene features: the specialization constant FS_FEATURES of the trace pass (bit set: the scene has
 * it). fs_gpu_host_scene_build computes them; all bits set is the generic shader. */
#define FS_GPU_FEAT_BOX_ROOM FS_U32(1)     /* a polytope walked by the box slab exit */
#define FS_GPU_FEAT_GENERAL_ROOM FS_U32(2) /* a polytope walked by its facet planes */
#define FS_GPU_FEAT_PATCH FS_U32(4)        /* a door patch smaller than its facet */
#define FS_GPU_FEAT_MULTIDOOR FS_U32(8)    /* a facet with more than one door */
#define FS_GPU_FEAT_BOX_OBJ FS_U32(16)
#define FS_GPU_FEAT_SPHERE FS_U32(32)
#define FS_GPU_FEAT_MESH FS_U32(64)
#define FS_GPU_FEAT_OBJECTS (FS_GPU_FEAT_BOX_OBJ | FS_GPU_FEAT_SPHERE | FS_GPU_FEAT_MESH)
#define FS_GPU_FEAT_LIGHTS FS_U32(128)
#define FS_GPU_FEAT_CHECKER FS_U32(256)       /* a material with a checker texture */
#define FS_GPU_FEAT_RESIDENCY FS_U32(512)     /* set per frame: a residency mask is given (fs_gpu_render_desc.resident) */
#define FS_GPU_FEAT_DYNAMIC FS_U32(1024)      /* set per frame: dynamic spheres are given (fs_gpu_render_desc.spheres) */
#define FS_GPU_FEAT_MANY_PATHS FS_U32(2048)   /* a polytope with more than FS_GPU_LIGHT_EXACT_MAX light-ray paths (the fast light's code) */
#define FS_GPU_FEAT_PRIM_MESH FS_U32(0x10000) /* a small mesh in the shadow primitives (GATE and TRI entries: the triangle test compiled in) */
#define FS_GPU_FEAT_PRIM_SLOW FS_U32(0x20000) /* a slow object in the shadow primitives (the loop over them compiled in) */
#define FS_GPU_MAX_DYN_SPHERES 256
#define FS_GPU_FEAT_CUT FS_U32(0x80000)       /* a cut face (fs_gpu_door.cut): crossed without counting; shadow rays match doors by group */
#define FS_GPU_FEAT_SKY FS_U32(0x100000)      /* an outdoor polytope with a sky (fs_gpu_sky) */
#define FS_GPU_DYN_SURFACE_BASE FS_U32(0x600) /* id surface of dynamic sphere k: FS_GPU_DYN_SURFACE_BASE + k */
#define FS_GPU_FEAT_BVH_TOP FS_U32(0x200000)  /* a polytope with more than FS_GPU_BVH_TOP_MIN objects: every
                                                       polytope's objects through its top-level BVH, not one by one */
#define FS_GPU_BVH_TOP_MIN 64
#define FS_GPU_FEAT_MESH_BVH FS_U32(0x400000) /* a mesh with more than FS_GPU_BVH_MESH_MIN triangles: meshes
                                                      through their bottom-level BVH; without it every mesh is small
                                                      and its triangles are tested one by one (on lavapipe the
                                                      traversal's stack costs more than a few triangle tests) */
#define FS_GPU_BVH_MESH_MIN 32
#define FS_GPU_FEAT_TEXTURE FS_U32(0x800000)      /* a textured material (fs_gpu_tex_level; the lookup is compiled in) */
#define FS_GPU_FEAT_DOOR_MOVES FS_U32(0x8000000)  /* a polytope that is not a 3-D box, or a door that leads to another polytope,
                                                      is not a pure translation (identity linear part), is a patch, a cut or a
                                                      facet's second door. Without it (e.g. the 3-torus) a ray never leaves its
                                                      room and keeps the signs of its direction: the walk's self-glued path */
#define FS_GPU_FEAT_MANY_PRIMS FS_U32(0x10000000) /* a polytope with more than FS_GPU_SELF_PRIMS_MAX shadow primitives; without
                                                        it, DOOR_MOVES and mesh primitives, a room's primitives are read once per
                                                        walk into registers for the walk and the shadow rays */
#define FS_GPU_SELF_PRIMS_MAX 16
#define FS_GPU_FEAT_MODE_SHIFT 24 /* bits 24..26: the render mode compiled in (7: any, from P.mode) */
#define FS_GPU_FEAT_MODE_MASK FS_U32(0x7000000)
#define FS_GPU_FEAT_ALL FS_U32(0xffffffff)
#define FS_GPU_MAX_DEPTH 7 /* Whitted tree depth / path-tracer bounces (stack of depth + 1) */

/* polytope flags */
#define FS_GPU_POLY_BOX FS_U32(1) /* [0,size] box (a cut piece: [box_lo, size]): exit by slabs, facet = 2 axis + (d > 0) */

/* ---- structs ---- */

/* One polytope (room). box_size.xyz: the box extent when flags has FS_GPU_POLY_BOX (m = 2: z = 0);
 * box_size.w: 1 for such a box, else 0 (the same bit as flags, in the 16 bytes the walk reads first,
 * so a box step needs two texel fetches of its polytope, not three). first_prim: the header of its
 * block of shadow primitives (fs_gpu_prim). box_lo.xyz: the box's low corner, read only in scenes
 * with cut faces (FS_GPU_FEAT_CUT), whose pieces are boxes in their room's coordinates; 0 for a
 * [0,size] box. */
#define FS_GPU_POLYTOPE_FIELDS(X) \
    X(FS_VEC4, box_size)          \
    X(FS_UINT, first_facet)       \
    X(FS_UINT, nfacets)           \
    X(FS_UINT, first_object)      \
    X(FS_UINT, nobjects)          \
    X(FS_UINT, first_light)       \
    X(FS_UINT, nlights)           \
    X(FS_UINT, flags)             \
    X(FS_UINT, first_prim)        \
    X(FS_VEC4, box_lo)
FS_GPU_STRUCT(fs_gpu_polytope, FS_GPU_POLYTOPE_FIELDS)

/* One facet: plane.xyz outward unit normal, plane.w offset (dot(n, x) = w on the facet).
 * first_door/ndoors index fs_gpu_door; tex_axis: the largest component of the normal (the checker
 * uses the other two coordinates). */
#define FS_GPU_FACET_FIELDS(X) \
    X(FS_VEC4, plane)          \
    X(FS_UINT, first_door)     \
    X(FS_UINT, ndoors)         \
    X(FS_UINT, material)       \
    X(FS_UINT, tex_axis)
FS_GPU_STRUCT(fs_gpu_facet, FS_GPU_FACET_FIELDS)

/* One directed door patch: rows 0..2 of the affine gluing isometry fs_door.xform (x' = R x + t,
 * row i = (R[i][0..2], t[i])), the polytope and facet it enters, and the patch as nedges edge planes
 * in fs_gpu_edge[first_edge ...] (nedges = 0: the patch is the whole facet, no test). cut: 1 for a
 * cut face (fs_door.cut: no ray budget counts it), else 0; group: fs_door.group (the designed door a
 * shadow ray may leave by, whichever part of it), FS_GPU_NO_GROUP for a cut face. */
#define FS_GPU_DOOR_FIELDS(X) \
    X(FS_VEC4, row0)          \
    X(FS_VEC4, row1)          \
    X(FS_VEC4, row2)          \
    X(FS_UINT, to)            \
    X(FS_UINT, to_facet)      \
    X(FS_UINT, first_edge)    \
    X(FS_UINT, nedges)        \
    X(FS_UINT, group)         \
    X(FS_UINT, cut)           \
    X(FS_UINT, pad0)          \
    X(FS_UINT, pad1)
#define FS_GPU_NO_GROUP FS_U32(0xffffffff)
FS_GPU_STRUCT(fs_gpu_door, FS_GPU_DOOR_FIELDS)

/* A door patch edge: a point x of the facet plane is inside the patch when
 * dot(plane.xyz, x) <= plane.w + FS_GPU_PATCH_TOL for every edge (outward in-plane normals). */
#define FS_GPU_EDGE_FIELDS(X) X(FS_VEC4, plane)
FS_GPU_STRUCT(fs_gpu_edge, FS_GPU_EDGE_FIELDS)

/* An object. box: a = min, b = max; sphere: a.xyz = centre, a.w = radius; mesh: a, b = bounds,
 * triangles fs_gpu_tri[first_tri ...]. */
#define FS_GPU_OBJECT_FIELDS(X) \
    X(FS_VEC4, a)               \
    X(FS_VEC4, b)               \
    X(FS_UINT, kind)            \
    X(FS_UINT, material)        \
    X(FS_UINT, first_tri)       \
    X(FS_UINT, ntris)
FS_GPU_STRUCT(fs_gpu_object, FS_GPU_OBJECT_FIELDS)

/* A triangle as v0 and the two edges v1 - v0, v2 - v0 (Moller-Trumbore needs only these). */
#define FS_GPU_TRI_FIELDS(X) X(FS_VEC4, v0) X(FS_VEC4, e1) X(FS_VEC4, e2)
FS_GPU_STRUCT(fs_gpu_tri, FS_GPU_TRI_FIELDS)

/* Shadow primitives (docs/rendering.md "Shadow rays on lavapipe"): polytope p's objects as one flat
 * list that a shadow ray tests in a single loop, no loop nested in it and no read of the object's
 * kind first (llvmpipe runs every branch and every inner loop under a mask, so each object of the
 * old loop cost the box, sphere and mesh code and a triangle loop). Block of p at
 * prims[polytopes[p].first_prim], the objects in order (the walk needs it for exact ties): a header (a.x = n, the simple entries that follow; a.y = m, the
 * slow objects after them; every count and index here an exact small integer in a float; with n > 0,
 * b.xyz and c.xyz the union of the n entries' boxes, mesh bounds and spheres (a sphere's box grown by
 * a margin above hit_sphere's rounding), b.w = 1: a shadow ray missing it skips the entries; else 0), then n
 * entries by b.w, the kind (FS_GPU_PRIM_*; a, b: the two texels a box or sphere test reads):
 *   BOX     a.xyz = min, b.xyz = max (the object's own floats), a.w its local object index
 *   SPHERE  a = centre, radius; b.x its local object index
 *   GATE    a.xyz, b.xyz = a small mesh's bounds, which the triangles after it need to be hit; a.w
 *           its local object index
 *   TRI     a, b, c .xyz = v0, e1, e2 of one of that mesh's stored triangles, in stored order; a.w
 *           its index in the mesh, c.w = 1 on the mesh's last triangle (else 0)
 * then m slow entries, meshes tested as hit_object tests them (a mesh with a BVH or with a
 * non-identity instance map): a.xyz, b.xyz its bounds, a.w its local object index, b.w its ntris. Copies of the objects' and triangles' floats, so every
 * test computes what it did; the entries hold no indices into other arrays (relocatable as is). */
#define FS_GPU_PRIM_BOX FS_F32(0)
#define FS_GPU_PRIM_SPHERE FS_F32(1)
#define FS_GPU_PRIM_GATE FS_F32(2)
#define FS_GPU_PRIM_TRI FS_F32(3)
#define FS_GPU_PRIM_FIELDS(X) X(FS_VEC4, a) X(FS_VEC4, b) X(FS_VEC4, c)
FS_GPU_STRUCT(fs_gpu_prim, FS_GPU_PRIM_FIELDS)

/* A material. diffuse.w = shininess, specular.w = checker_scale (0: none), checker.xyz = second
 * diffuse colour; emission (w: reflectivity) and optics (x transparency, y ior) for later modes. */
#define FS_GPU_MATERIAL_FIELDS(X) \
    X(FS_VEC4, diffuse)           \
    X(FS_VEC4, specular)          \
    X(FS_VEC4, checker)           \
    X(FS_VEC4, emission)          \
    X(FS_VEC4, optics)
FS_GPU_STRUCT(fs_gpu_material, FS_GPU_MATERIAL_FIELDS)

/* A point light: pos.xyz, pos.w = falloff; color.xyz, color.w = intensity. */
#define FS_GPU_LIGHT_FIELDS(X) X(FS_VEC4, pos) X(FS_VEC4, color)
FS_GPU_STRUCT(fs_gpu_light, FS_GPU_LIGHT_FIELDS)

/* Light-ray paths (docs/lighting.md "Storage"): the paths of polytope p are
 * paths[range[p].first .. first + count); a path's shadow ray exits through walk_doors[first_door ..
 * first_door + door_count) in order. engine/gpu packs them from the light subsystem's CPU paths
 * (fs_light_paths); the range and the walk door are padded to 16 bytes (texel fetch and std140 array stride), and the walk door
 * also carries the facet it is on (the shadow ray checks the exit facet before the patch). */
#define FS_GPU_PATH_RANGE_FIELDS(X) X(FS_UINT, first) X(FS_UINT, count) X(FS_UINT, pad0) X(FS_UINT, pad1)
FS_GPU_STRUCT(fs_gpu_path_range, FS_GPU_PATH_RANGE_FIELDS)
#define FS_GPU_PATH_FIELDS(X) \
    X(FS_VEC4, light_pos)     \
    X(FS_UINT, polytope)      \
    X(FS_UINT, light)         \
    X(FS_UINT, first_door)    \
    X(FS_UINT, door_count)
FS_GPU_STRUCT(fs_gpu_path, FS_GPU_PATH_FIELDS)
#define FS_GPU_WALK_DOOR_FIELDS(X) X(FS_UINT, door) X(FS_UINT, facet) X(FS_UINT, from) X(FS_UINT, pad0)
FS_GPU_STRUCT(fs_gpu_walk_door, FS_GPU_WALK_DOOR_FIELDS)
/* The cone of a path (docs/lighting.md "Culling by the window"), one per path (path_cones[i] goes with
 * paths[i]): the planes through the unfolded light and the edges of the path's window
 * (fs_light_path_window), in the path's polytope coordinates, oriented inwards: a point q can be
 * lit by the path only if dot(p.xyz, q) + p.w >= 0 for every plane p (up to rounding; the exact
 * light sum culls at -FS_GPU_CONE_TOL |q - light|, wider than the float32 shadow ray's tolerance).
 * At most FS_GPU_CONE_PLANES are kept (the longest edges' planes: fewer planes bound a larger cone,
 * so the test stays necessary); unused planes are 0 (always passed); a path of length 0, or one
 * whose first door is too close to the light for the angular tolerance, has none. */
#define FS_GPU_CONE_PLANES 6
#define FS_GPU_CONE_TOL FS_F32(2e-4)
#define FS_GPU_PATH_CONE_FIELDS(X) X(FS_VEC4, p0) X(FS_VEC4, p1) X(FS_VEC4, p2) X(FS_VEC4, p3) X(FS_VEC4, p4) X(FS_VEC4, p5)
FS_GPU_STRUCT(fs_gpu_path_cone, FS_GPU_PATH_CONE_FIELDS)
/* The light tree of a polytope (docs/lighting.md "The light tree"; engine/light/fs_light_tree.h),
 * one node per path (light_nodes[range.first + j] is internal node j of the polytope's tree, node 0
 * the root; a range of count paths uses count - 1): lo.xyz, hi.xyz the box of the unfolded lights,
 * lo.w the power (sum of intensity x brightest channel), hi.w the least falloff; rlo.xyz, rhi.xyz
 * the box of the points the paths can light; rlo.w, rhi.w (as uint bits) the two children: a node
 * index j, or FS_GPU_LNODE_LEAF | slot, a path slot of the range. Range-local: no rebasing. */
#define FS_GPU_LNODE_LEAF FS_U32(0x80000000)
#define FS_GPU_LIGHT_NODE_FIELDS(X) X(FS_VEC4, lo) X(FS_VEC4, hi) X(FS_VEC4, rlo) X(FS_VEC4, rhi)
FS_GPU_STRUCT(fs_gpu_light_node, FS_GPU_LIGHT_NODE_FIELDS)

/* A dynamic sphere (agents), uploaded per frame: sphere.xyz centre in the polytope's local
 * coordinates, sphere.w radius. It blocks camera, secondary and shadow rays of its polytope. */
#define FS_GPU_DYN_SPHERE_FIELDS(X) X(FS_VEC4, sphere) X(FS_UINT, polytope) X(FS_UINT, material) X(FS_UINT, pad0) X(FS_UINT, pad1)
FS_GPU_STRUCT(fs_gpu_dyn_sphere, FS_GPU_DYN_SPHERE_FIELDS)

/* The sky of one polytope (one per polytope, binding SKIES): frame.x, y = cos, sin of the map's
 * rotation about +z, frame.z = intensity; the map is width x height texels (vec4, rgb used) of
 * binding SKY_TEXELS from first_texel, row 0 the zenith, read as fs_sky_radiance says
 * (engine/world/fs_world.h); open_mask bit f: facet f opens onto the sky. width = 0: no sky. */
/* Importance sampling (docs/shading.md "Sky light"): first_dist is where the map's fs_gpu_sky_dist
 * tables start; sampled = 1: the path tracer samples this sky at its diffuse vertices (0: the map is
 * black, or sampling was turned off, and only paths that escape read the sky). nsources skies of
 * neighbours one door away (fs_gpu_sky_source from first_source; also for a polytope with no sky of
 * its own, width 0) are sampled there too, through the door's map. */
#define FS_GPU_SKY_FIELDS(X) \
    X(FS_VEC4, frame)        \
    X(FS_UINT, first_texel)  \
    X(FS_UINT, width)        \
    X(FS_UINT, height)       \
    X(FS_UINT, open_mask)    \
    X(FS_UINT, first_dist)   \
    X(FS_UINT, sampled)      \
    X(FS_UINT, first_source) \
    X(FS_UINT, nsources)
FS_GPU_STRUCT(fs_gpu_sky, FS_GPU_SKY_FIELDS)
/* A neighbour's sky sampled from a polytope (binding SKY_SRC): polytope poly, whose sky has
 * sampled = 1, seen through door `door` of the polytope (its linear part maps directions into poly's frame). */
#define FS_GPU_SKY_SOURCE_FIELDS(X) X(FS_UINT, poly) X(FS_UINT, door) X(FS_UINT, pad0) X(FS_UINT, pad1)
FS_GPU_STRUCT(fs_gpu_sky_source, FS_GPU_SKY_SOURCE_FIELDS)
#define FS_GPU_SKY_MAX_SOURCES 8 /* neighbour skies per polytope (the first ones by door order) */
/* The sampling tables of one sky map (binding SKY_DIST; built by fs_gpu_sky.c, C twin
 * fs_gpu_sky_sample / fs_gpu_sky_pdf): a piecewise-constant density on the map's unit square (u, v)
 * with one cell per texel, the weight of a cell being its mean luminance (of the bilinear lookup)
 * times sin(theta) at the row's centre. From fs_gpu_sky.first_dist: height row entries, c.x = the
 * marginal CDF up to and including row j, c.y = the probability of row j; then width x height cell
 * entries, row-major, c.x = the conditional CDF within its row up to and including cell i, c.y =
 * the density p(u, v) of the cell (so the solid-angle pdf is p / (2 pi^2 sin theta)). */
#define FS_GPU_SKY_DIST_FIELDS(X) X(FS_VEC4, c)
FS_GPU_STRUCT(fs_gpu_sky_dist, FS_GPU_SKY_DIST_FIELDS)
/* A BVH node (docs/rendering.md "Acceleration"): lo.xyz, hi.xyz the box; lo.w the left child (the
 * right one is the next node) when hi.w = 0, else the first primitive of a leaf of hi.w primitives.
 * The two indices are stored as exact float values (< 2^24, FS_GPU_BVH_MAX_INDEX), not as bit
 * patterns: small integers as float bits are denormals, which a flush-to-zero path could lose.
 * Node p (p < npolytopes) is the root of polytope p's top level (leaves: one object each, lo.w its
 * index); a mesh's bottom level (leaves: triangles fs_gpu_tri[instance.first_tri + lo.w ...]) starts
 * at its instance's root. */
#define FS_GPU_BVH_NODE_FIELDS(X) X(FS_VEC4, lo) X(FS_VEC4, hi)
FS_GPU_STRUCT(fs_gpu_bvh_node, FS_GPU_BVH_NODE_FIELDS)

/* The mesh placement of an object (one per object; only mesh objects use theirs): rows 0..2 of the
 * affine map from the polytope's local coordinates into the mesh's own (x' = R x + t, row i =
 * (R[i][0..2], t[i])), the root of the mesh's bottom-level BVH and its first triangle. identity = 1
 * when the map is the identity (the first use of a mesh: its own coordinates), so the ray is used as
 * it is. A mesh used several times is stored once; every other use is such an instance. */
#define FS_GPU_INSTANCE_FIELDS(X) \
    X(FS_VEC4, row0)              \
    X(FS_VEC4, row1)              \
    X(FS_VEC4, row2)              \
    X(FS_UINT, root)              \
    X(FS_UINT, first_tri)         \
    X(FS_UINT, identity)          \
    X(FS_UINT, pad0)
FS_GPU_STRUCT(fs_gpu_instance, FS_GPU_INSTANCE_FIELDS)
/* Textures (docs/shading.md "Textures"; engine/world/fs_texture.c is the C twin). Every texture's
 * mip chain lies in one array of linear-RGB texels (fs_gpu_texel, a = 1); level l of a texture whose
 * level-0 entry is k is fs_gpu_tex_level[k + l]: width x height texels from first_texel, row 0 the
 * top. info of the level-0 entry: the number of levels | wrap << 8 (FS_GPU_TEX_WRAP_*). A textured
 * material has optics.z = k + 1 (0: none; an exact small integer in a float). */
#define FS_GPU_TEX_LEVEL_FIELDS(X) X(FS_UINT, first_texel) X(FS_UINT, width) X(FS_UINT, height) X(FS_UINT, info)
FS_GPU_STRUCT(fs_gpu_tex_level, FS_GPU_TEX_LEVEL_FIELDS)
#define FS_GPU_TEXEL_FIELDS(X) X(FS_VEC4, rgba)
FS_GPU_STRUCT(fs_gpu_texel, FS_GPU_TEXEL_FIELDS)
/* The texture coordinates of one stored triangle (same index as fs_gpu_tri): uv01 = (u0, v0, u1, v1),
 * uv2.xy = (u2, v2), uv2.z = texture-space area per unit area of the stored triangle (an instance whose
 * map into the mesh's coordinates scales lengths by s = |row0|: s^2 times that per unit local area). */
#define FS_GPU_TRI_UV_FIELDS(X) X(FS_VEC4, uv01) X(FS_VEC4, uv2)
FS_GPU_STRUCT(fs_gpu_tri_uv, FS_GPU_TRI_UV_FIELDS)
/* The texture frame of one facet (same index as fs_gpu_facet): uv(x) = (dot(x - origin, a),
 * dot(x - origin, b)); origin.w = texture-space area per unit facet area (fs_facet_uv_frame). */
#define FS_GPU_FACET_UV_FIELDS(X) X(FS_VEC4, origin) X(FS_VEC4, a) X(FS_VEC4, b)
FS_GPU_STRUCT(fs_gpu_facet_uv, FS_GPU_FACET_UV_FIELDS)
#define FS_GPU_TEX_WRAP_REPEAT FS_U32(0)
#define FS_GPU_TEX_WRAP_CLAMP FS_U32(1)

#define FS_GPU_BVH_STACK 32               /* traversal stack entries; the builder keeps every tree shallower */
#define FS_GPU_BVH_MAX_INDEX 16777216     /* node and primitive indices are exact in a float below this */
#define FS_GPU_NO_PRIM FS_U32(0xffffffff) /* OUT_PRIM of a pixel whose primary ray hit no triangle */

/* Per-frame parameters. cam_pos.w = tan(fov/2) * aspect (tx), cam_view.w = tan(fov/2) (ty),
 * cam_up.w = max_distance; cam_left = up x view (m = 2: (0,0,1) x view). light_mode: FS_GPU_LIGHT_*. depth: Whitted tree depth
 * or path-tracer bounces; path tracing: samples [sample_base, sample_base + samples) of the pixel
 * are traced in this dispatch (sample_base 0 clears the accumulation), seed mixes the RNG.
 * light_first, light_count: Phong and Whitted with the exact light sum add up the light-ray path
 * slots [light_first, light_first + light_count) of each polytope in this dispatch (light_count 0:
 * all of them); a dispatch with light_first > 0 adds its light to the frame left by the previous one.
 * fs_gpu_render splits a long sum so on lavapipe, whose shader loops stop silently after 65535
 * iterations per invocation (docs/rendering.md "Loop limit"). loop_probe: the trip count of the
 * probe loop that detects that limit (FS_GPU_LOOP_PROBE); the shader sets FS_GPU_STEPS_LOOP_LIMIT in
 * the pixel's OUT_STEPS word when the probe came up short. */
#define FS_GPU_LOOP_PROBE 2u
#define FS_GPU_STEPS_LOOP_LIMIT FS_U32(0x80000000)
#define FS_GPU_PARAMS_FIELDS(X) \
    X(FS_VEC4, cam_pos)         \
    X(FS_VEC4, cam_view)        \
    X(FS_VEC4, cam_up)          \
    X(FS_VEC4, cam_left)        \
    X(FS_VEC4, background)      \
    X(FS_VEC4, ambient)         \
    X(FS_UINT, width)           \
    X(FS_UINT, height)          \
    X(FS_UINT, cam_polytope)    \
    X(FS_UINT, max_crossings)   \
    X(FS_UINT, m)               \
    X(FS_UINT, mode)            \
    X(FS_UINT, npolytopes)      \
    X(FS_UINT, depth)           \
    X(FS_UINT, sample_base)     \
    X(FS_UINT, samples)         \
    X(FS_UINT, seed)            \
    X(FS_UINT, ndyn_spheres)    \
    X(FS_UINT, light_mode)      \
    X(FS_UINT, light_first)     \
    X(FS_UINT, light_count)     \
    X(FS_UINT, loop_probe)      \
    X(FS_UINT, scene_flags)     \
    X(FS_UINT, pad_p0)          \
    X(FS_UINT, pad_p1)          \
    X(FS_UINT, pad_p2)
FS_GPU_STRUCT(fs_gpu_params, FS_GPU_PARAMS_FIELDS)
/* fs_gpu_params.scene_flags: facts of the scene that the generic shader (every feature bit) reads at
 * run time where a specialized one has them as feature bits. CUT: the scene has cut faces
 * (FS_GPU_FEAT_CUT), so shadow rays take the cut walk. */
#define FS_GPU_SCENE_CUT FS_U32(1)

/* GLSL: fs_gpu_fetch_T(usamplerBuffer tb, uint i) reads element i of a T array bound as an RGBA32UI
 * texel buffer (one texel per 16 bytes), field by field from the same lists; k counts 4-byte words
 * and folds to constants, unused fields are dead code. */
#ifdef FS_GLSL
#define FS_GPU_FETCH_FS_VEC4(name)                             \
    s.name = uintBitsToFloat(texelFetch(tb, base + (k >> 2))); \
    k += 4;
#define FS_GPU_FETCH_FS_UINT(name)                   \
    s.name = texelFetch(tb, base + (k >> 2))[k & 3]; \
    k += 1;
#define FS_GPU_FETCH_FS_FLOAT(name)                                   \
    s.name = uintBitsToFloat(texelFetch(tb, base + (k >> 2))[k & 3]); \
    k += 1;
#define FS_GPU_FETCH_FIELD(type, name) FS_GPU_FETCH_##type(name)
#define FS_GPU_FETCH_FN(T, FIELDS)                    \
    T fs_gpu_fetch_##T(usamplerBuffer tb, uint i)     \
    {                                                 \
        T s;                                          \
        int base = int(i) * (FS_GPU_SIZEOF_##T / 16); \
        int k = 0;                                    \
        FIELDS(FS_GPU_FETCH_FIELD)                    \
        return s;                                     \
    }
#endif

/* Sizes in bytes (checked against sizeof on the C side). */
#define FS_GPU_SIZEOF_fs_gpu_polytope 64
#define FS_GPU_SIZEOF_fs_gpu_facet 32
#define FS_GPU_SIZEOF_fs_gpu_door 80
#define FS_GPU_SIZEOF_fs_gpu_edge 16
#define FS_GPU_SIZEOF_fs_gpu_object 48
#define FS_GPU_SIZEOF_fs_gpu_tri 48
#define FS_GPU_SIZEOF_fs_gpu_material 80
#define FS_GPU_SIZEOF_fs_gpu_light 32
#define FS_GPU_SIZEOF_fs_gpu_path_range 16
#define FS_GPU_SIZEOF_fs_gpu_path 32
#define FS_GPU_SIZEOF_fs_gpu_walk_door 16
#define FS_GPU_SIZEOF_fs_gpu_dyn_sphere 32
#define FS_GPU_SIZEOF_fs_gpu_params 176
#define FS_GPU_SIZEOF_fs_gpu_sky 48
#define FS_GPU_SIZEOF_fs_gpu_bvh_node 32
#define FS_GPU_SIZEOF_fs_gpu_instance 64
#define FS_GPU_SIZEOF_fs_gpu_tex_level 16
#define FS_GPU_SIZEOF_fs_gpu_texel 16
#define FS_GPU_SIZEOF_fs_gpu_tri_uv 32
#define FS_GPU_SIZEOF_fs_gpu_facet_uv 48
#define FS_GPU_SIZEOF_fs_gpu_sky_dist 16
#define FS_GPU_SIZEOF_fs_gpu_sky_source 16
#define FS_GPU_SIZEOF_fs_gpu_path_cone 96
#define FS_GPU_SIZEOF_fs_gpu_prim 48
#define FS_GPU_SIZEOF_fs_gpu_light_node 64

/* All structs, for code that walks every one (the readback test): S(T, FIELDS, RB, READ). RB: the
 * binding readback.comp reads T from (consecutive from 0 in list order, checked below; binding
 * FS_GPU_NSTRUCTS is its output). READ: ANY, read through the access variant's kind (storage,
 * uniform block or texel buffer), or TEXEL, read only through texel buffers, in every variant of the
 * trace pass; the readback test reads it that way too (as uniform blocks these would also pass
 * lavapipe's limit of 15 uniform buffers per stage). fs_gpu_tri is ANY here although the trace pass
 * reads it as a texel buffer in every variant: its layout is checked through all three kinds. */
#define FS_GPU_STRUCTS(S)                                     \
    S(fs_gpu_polytope, FS_GPU_POLYTOPE_FIELDS, 0, ANY)        \
    S(fs_gpu_facet, FS_GPU_FACET_FIELDS, 1, ANY)              \
    S(fs_gpu_door, FS_GPU_DOOR_FIELDS, 2, ANY)                \
    S(fs_gpu_edge, FS_GPU_EDGE_FIELDS, 3, ANY)                \
    S(fs_gpu_object, FS_GPU_OBJECT_FIELDS, 4, ANY)            \
    S(fs_gpu_tri, FS_GPU_TRI_FIELDS, 5, ANY)                  \
    S(fs_gpu_material, FS_GPU_MATERIAL_FIELDS, 6, ANY)        \
    S(fs_gpu_light, FS_GPU_LIGHT_FIELDS, 7, ANY)              \
    S(fs_gpu_path_range, FS_GPU_PATH_RANGE_FIELDS, 8, ANY)    \
    S(fs_gpu_path, FS_GPU_PATH_FIELDS, 9, ANY)                \
    S(fs_gpu_walk_door, FS_GPU_WALK_DOOR_FIELDS, 10, ANY)     \
    S(fs_gpu_dyn_sphere, FS_GPU_DYN_SPHERE_FIELDS, 11, ANY)   \
    S(fs_gpu_params, FS_GPU_PARAMS_FIELDS, 12, ANY)           \
    S(fs_gpu_sky, FS_GPU_SKY_FIELDS, 13, ANY)                 \
    S(fs_gpu_bvh_node, FS_GPU_BVH_NODE_FIELDS, 14, TEXEL)     \
    S(fs_gpu_instance, FS_GPU_INSTANCE_FIELDS, 15, TEXEL)     \
    S(fs_gpu_tex_level, FS_GPU_TEX_LEVEL_FIELDS, 16, TEXEL)   \
    S(fs_gpu_texel, FS_GPU_TEXEL_FIELDS, 17, TEXEL)           \
    S(fs_gpu_tri_uv, FS_GPU_TRI_UV_FIELDS, 18, TEXEL)         \
    S(fs_gpu_facet_uv, FS_GPU_FACET_UV_FIELDS, 19, TEXEL)     \
    S(fs_gpu_sky_dist, FS_GPU_SKY_DIST_FIELDS, 20, TEXEL)     \
    S(fs_gpu_sky_source, FS_GPU_SKY_SOURCE_FIELDS, 21, TEXEL) \
    S(fs_gpu_path_cone, FS_GPU_PATH_CONE_FIELDS, 22, TEXEL)   \
    S(fs_gpu_prim, FS_GPU_PRIM_FIELDS, 23, TEXEL)             \
    S(fs_gpu_light_node, FS_GPU_LIGHT_NODE_FIELDS, 24, TEXEL)
#define FS_GPU_NSTRUCTS 25

#ifdef FS_GLSL
#define FS_GPU_FETCH_FN4(T, FIELDS, RB, READ) FS_GPU_FETCH_FN(T, FIELDS)
FS_GPU_STRUCTS(FS_GPU_FETCH_FN4)
#else
#define FS_GPU_SIZE_CHECK(T, FIELDS, RB, READ) _Static_assert(sizeof(T) == FS_GPU_SIZEOF_##T && sizeof(T) % 16 == 0, #T " size");
FS_GPU_STRUCTS(FS_GPU_SIZE_CHECK)
#define FS_GPU_STRUCT_POS(T, FIELDS, RB, READ) FS_GPU_POS_##T,
enum fs_gpu_struct_pos { FS_GPU_STRUCTS(FS_GPU_STRUCT_POS) FS_GPU_POS_COUNT_ };
#define FS_GPU_RB_CHECK(T, FIELDS, RB, READ) _Static_assert(FS_GPU_POS_##T == (RB), #T ": readback binding out of order");
FS_GPU_STRUCTS(FS_GPU_RB_CHECK)
_Static_assert(FS_GPU_POS_COUNT_ == FS_GPU_NSTRUCTS, "FS_GPU_NSTRUCTS");
#endif

/* Capacity of a scene array of T in the uniform-buffer variant of the trace pass (64 KiB, the
 * smallest maxUniformBufferRange of the devices we target, lavapipe included); a scene with a larger
 * array uses another variant. */
#define FS_GPU_UBO_BYTES 65536
#define FS_GPU_UBO_CAP(T) (FS_GPU_UBO_BYTES / FS_GPU_SIZEOF_##T)

/* ---- bindings of the trace pass (set 0), the one list: X(NAME, index, KIND, T, name). T is the
 * element type, name the GLSL name and the fs_gpu_host_scene field (with its count n<name>). Kinds:
 *   PARAMS   a uniform buffer holding one T (name: the GLSL instance)
 *   SCENE    a scene array, uploaded once: an RGBA32UI uniform texel buffer in the trace_texel
 *            variant, a uniform buffer of FS_GPU_UBO_CAP(T) elements in trace_ubo, a storage
 *            buffer in trace; read in GLSL as name_at(i)
 *   TEXEL    a scene array read as an RGBA32UI uniform texel buffer in every variant (the BVH: two
 *            more 64 KiB uniform blocks made lavapipe's ubo variant 2-3x slower on scenes that never
 *            read them, and the texel form has no size cap)
 *   STORAGE  a scene array in a read-only storage buffer in every variant (the sky maps' texels:
 *            lavapipe has no descriptor indexing); allocated one element longer (never an empty
 *            buffer). The per-polytope skies are TEXEL: the path tracer's sky sampling reads them at
 *            every diffuse vertex, and lavapipe loads a storage element with a divergent index one
 *            lane and one dword at a time
 *   OUT      per pixel, written by the pass (one T per pixel)
 *   ACCUM    per pixel, read and written by the pass
 *   FRAME    per-frame input, read only, written through the command buffer (fs_gpu_trace_record)
 * This list generates the binding indices (here), the host arrays of fs_gpu_host_scene and their
 * free (engine/gpu), the upload and the variant choice (fs_gpu_scene.c), the descriptor types
 * (fs_vk.c) and the GLSL declarations (trace.comp). A new scene array is one SCENE/TEXEL/STORAGE
 * line below with the next free index (FS_BIND_COUNT counts them; the check below catches a
 * repeated or skipped index). ---- */
#define FS_GPU_SCENE_ARRAYS(X)                                                                                           \
    X(POLYTOPES, 1, SCENE, fs_gpu_polytope, polytopes)                                                                   \
    X(FACETS, 2, SCENE, fs_gpu_facet, facets)                                                                            \
    X(DOORS, 3, SCENE, fs_gpu_door, doors)                                                                               \
    X(EDGES, 4, SCENE, fs_gpu_edge, edges)                                                                               \
    X(OBJECTS, 5, SCENE, fs_gpu_object, objects)                                                                         \
    X(TRIS, 6, TEXEL, fs_gpu_tri, tris) /* texel in every variant: 3 fetches, not 12 gathers */                          \
    X(MATERIALS, 7, SCENE, fs_gpu_material, materials)                                                                   \
    X(LIGHTS, 8, SCENE, fs_gpu_light, lights)                                                                            \
    X(PATH_RANGES, 9, SCENE, fs_gpu_path_range, path_ranges) /* one per polytope */                                      \
    X(PATHS, 10, SCENE, fs_gpu_path, paths)                                                                              \
    X(WALK_DOORS, 11, SCENE, fs_gpu_walk_door, walk_doors)                                                               \
    X(SKIES, 18, TEXEL, fs_gpu_sky, skies)                 /* one per polytope (fs_gpu_sky.c) */                         \
    X(SKY_TEXELS, 19, STORAGE, FS_VEC4, sky_texels)        /* every sky map, rgb + 0, fs_gpu_sky.first_texel */          \
    X(BVH_NODES, 20, TEXEL, fs_gpu_bvh_node, bvh_nodes)    /* per-polytope top levels, then the meshes' bottom levels */ \
    X(INSTANCES, 21, TEXEL, fs_gpu_instance, instances)    /* one per object */                                          \
    X(TEX_LEVELS, 23, TEXEL, fs_gpu_tex_level, tex_levels) /* every texture's levels (fs_gpu_texture.c) */               \
    X(TEX_TEXELS, 24, TEXEL, fs_gpu_texel, tex_texels)     /* every texture's mip chain */                               \
    X(TRI_UVS, 25, TEXEL, fs_gpu_tri_uv, tri_uvs)          /* per stored triangle (one zero element untextured) */       \
    X(FACET_UVS, 26, TEXEL, fs_gpu_facet_uv, facet_uvs)    /* per facet (one zero element untextured) */                 \
    X(SKY_DIST, 27, TEXEL, fs_gpu_sky_dist, sky_dist)      /* the sky maps' sampling tables (>= 1 element) */            \
    X(SKY_SRC, 28, TEXEL, fs_gpu_sky_source, sky_src)      /* neighbour skies, fs_gpu_sky.first_source (>= 1 element) */ \
    X(PATH_CONES, 29, TEXEL, fs_gpu_path_cone, path_cones) /* one per path (the culling cone of its window) */           \
    X(PRIMS, 30, TEXEL, fs_gpu_prim, prims)                /* per polytope a block of shadow primitives */               \
    X(LIGHT_NODES, 31, TEXEL, fs_gpu_light_node, light_nodes)
#define FS_GPU_FRAME_BINDINGS(X)                                                                                                                          \
    X(OUT_COLOR, 12, ACCUM, FS_VEC4, out_color)               /* linear RGB (path tracing: the running mean); read-write: a split light sum adds to it */ \
    X(OUT_ID, 13, ACCUM, FS_UINT, out_id)                     /* fs_shared.h id; read-write: later light passes or in their mask bits */                  \
    X(OUT_STEPS, 14, ACCUM, FS_UINT, out_steps)               /* polytope steps, | FS_GPU_STEPS_LOOP_LIMIT (read-write: or-ed per dispatch) */            \
    X(OUT_ACCUM, 15, ACCUM, FS_VEC4, out_accum)               /* path tracing: sum of the samples so far */                                               \
    X(RESIDENT, 16, FRAME, FS_UINT, resident)                 /* one per polytope: 0 = not resident (rays entering it end as background) */               \
    X(DYN_SPHERES, 17, FRAME, fs_gpu_dyn_sphere, dyn_spheres) /* FS_GPU_MAX_DYN_SPHERES, params.ndyn_spheres used */                                      \
    X(OUT_PRIM, 22, OUT, FS_UINT, out_prim)                   /* stored triangle of the primary hit (FS_GPU_NO_PRIM: none) */
#define FS_GPU_TRACE_BINDINGS(X)           \
    X(PARAMS, 0, PARAMS, fs_gpu_params, P) \
    FS_GPU_SCENE_ARRAYS(X)                 \
    FS_GPU_FRAME_BINDINGS(X)
#define FS_GPU_BIND_ONE(NAME, index, KIND, T, name) +1
#ifndef FS_GLSL
#define FS_GPU_BIND_ENUM(NAME, index, KIND, T, name) FS_BIND_##NAME = index,
enum fs_gpu_binding { FS_GPU_TRACE_BINDINGS(FS_GPU_BIND_ENUM) FS_BIND_COUNT = 0 FS_GPU_TRACE_BINDINGS(FS_GPU_BIND_ONE) };
/* every index below FS_BIND_COUNT used exactly once */
#define FS_GPU_BIND_BIT(NAME, index, KIND, T, name) | (1ull << (index))
_Static_assert((0 FS_GPU_TRACE_BINDINGS(FS_GPU_BIND_BIT)) == (1ull << FS_BIND_COUNT) - 1, "trace bindings: an index repeated or skipped");
#else
#define FS_GPU_BIND_CONST(NAME, index, KIND, T, name) const int FS_BIND_##NAME = index;
FS_GPU_TRACE_BINDINGS(FS_GPU_BIND_CONST)
const int FS_BIND_COUNT = 0 FS_GPU_TRACE_BINDINGS(FS_GPU_BIND_ONE);
#endif

/* ---- C-side layout checks (std430 offsets as glslang lays them out) ---- */
#ifndef FS_GLSL
_Static_assert(sizeof(fs_gpu_vec4) == 16, "vec4");
_Static_assert(offsetof(fs_gpu_path, polytope) == 16 && offsetof(fs_gpu_path, door_count) == 28, "fs_gpu_path offsets");
_Static_assert(offsetof(fs_gpu_path_range, count) == 4, "fs_gpu_path_range.count");
_Static_assert(offsetof(fs_gpu_walk_door, facet) == 4, "fs_gpu_walk_door.facet");
_Static_assert(sizeof(fs_gpu_polytope) == 64, "fs_gpu_polytope size");
_Static_assert(offsetof(fs_gpu_polytope, box_lo) == 48, "fs_gpu_polytope.box_lo");
_Static_assert(offsetof(fs_gpu_polytope, first_facet) == 16, "fs_gpu_polytope.first_facet");
_Static_assert(offsetof(fs_gpu_polytope, first_light) == 32, "fs_gpu_polytope.first_light");
_Static_assert(offsetof(fs_gpu_polytope, first_prim) == 44, "fs_gpu_polytope.first_prim");
_Static_assert(sizeof(fs_gpu_facet) == 32, "fs_gpu_facet size");
_Static_assert(offsetof(fs_gpu_facet, first_door) == 16, "fs_gpu_facet.first_door");
_Static_assert(offsetof(fs_gpu_facet, tex_axis) == 28, "fs_gpu_facet.tex_axis");
_Static_assert(sizeof(fs_gpu_door) == 80, "fs_gpu_door size");
_Static_assert(offsetof(fs_gpu_door, group) == 64 && offsetof(fs_gpu_door, cut) == 68, "fs_gpu_door.group, cut");
_Static_assert(offsetof(fs_gpu_door, row2) == 32, "fs_gpu_door.row2");
_Static_assert(offsetof(fs_gpu_door, to) == 48, "fs_gpu_door.to");
_Static_assert(offsetof(fs_gpu_door, nedges) == 60, "fs_gpu_door.nedges");
_Static_assert(sizeof(fs_gpu_edge) == 16, "fs_gpu_edge size");
_Static_assert(sizeof(fs_gpu_object) == 48, "fs_gpu_object size");
_Static_assert(offsetof(fs_gpu_object, kind) == 32, "fs_gpu_object.kind");
_Static_assert(offsetof(fs_gpu_object, ntris) == 44, "fs_gpu_object.ntris");
_Static_assert(sizeof(fs_gpu_tri) == 48, "fs_gpu_tri size");
_Static_assert(offsetof(fs_gpu_tri, e2) == 32, "fs_gpu_tri.e2");
_Static_assert(sizeof(fs_gpu_material) == 80, "fs_gpu_material size");
_Static_assert(offsetof(fs_gpu_material, optics) == 64, "fs_gpu_material.optics");
_Static_assert(sizeof(fs_gpu_light) == 32, "fs_gpu_light size");
_Static_assert(offsetof(fs_gpu_light, color) == 16, "fs_gpu_light.color");
_Static_assert(sizeof(fs_gpu_params) == 176, "fs_gpu_params size");
_Static_assert(offsetof(fs_gpu_params, scene_flags) == 160, "fs_gpu_params.scene_flags");
_Static_assert(offsetof(fs_gpu_params, light_mode) == 144, "fs_gpu_params.light_mode");
_Static_assert(offsetof(fs_gpu_params, background) == 64, "fs_gpu_params.background");
_Static_assert(offsetof(fs_gpu_params, width) == 96, "fs_gpu_params.width");
_Static_assert(offsetof(fs_gpu_params, m) == 112, "fs_gpu_params.m");
_Static_assert(offsetof(fs_gpu_params, depth) == 124, "fs_gpu_params.depth");
_Static_assert(offsetof(fs_gpu_params, ndyn_spheres) == 140, "fs_gpu_params.ndyn_spheres");
_Static_assert(offsetof(fs_gpu_dyn_sphere, polytope) == 16, "fs_gpu_dyn_sphere.polytope");
_Static_assert(sizeof(fs_gpu_sky) == 48, "fs_gpu_sky size");
_Static_assert(offsetof(fs_gpu_sky, first_texel) == 16, "fs_gpu_sky.first_texel");
_Static_assert(offsetof(fs_gpu_sky, open_mask) == 28, "fs_gpu_sky.open_mask");
_Static_assert(offsetof(fs_gpu_sky, first_dist) == 32 && offsetof(fs_gpu_sky, sampled) == 36, "fs_gpu_sky.first_dist");
_Static_assert(sizeof(fs_gpu_sky_dist) == 16, "fs_gpu_sky_dist");
_Static_assert(offsetof(fs_gpu_sky, nsources) == 44 && sizeof(fs_gpu_sky_source) == 16 && offsetof(fs_gpu_sky_source, door) == 4,
               "fs_gpu_sky_source");
_Static_assert(sizeof(fs_gpu_bvh_node) == 32 && offsetof(fs_gpu_bvh_node, hi) == 16, "fs_gpu_bvh_node");
_Static_assert(sizeof(fs_gpu_instance) == 64, "fs_gpu_instance size");
_Static_assert(offsetof(fs_gpu_instance, row2) == 32, "fs_gpu_instance.row2");
_Static_assert(offsetof(fs_gpu_instance, root) == 48, "fs_gpu_instance.root");
_Static_assert(offsetof(fs_gpu_instance, identity) == 56, "fs_gpu_instance.identity");
_Static_assert(sizeof(fs_gpu_tex_level) == 16 && offsetof(fs_gpu_tex_level, info) == 12, "fs_gpu_tex_level");
_Static_assert(sizeof(fs_gpu_texel) == 16, "fs_gpu_texel");
_Static_assert(sizeof(fs_gpu_tri_uv) == 32 && offsetof(fs_gpu_tri_uv, uv2) == 16, "fs_gpu_tri_uv");
_Static_assert(sizeof(fs_gpu_facet_uv) == 48 && offsetof(fs_gpu_facet_uv, b) == 32, "fs_gpu_facet_uv");
_Static_assert(sizeof(fs_gpu_path_cone) == 16 * FS_GPU_CONE_PLANES && offsetof(fs_gpu_path_cone, p5) == 80, "fs_gpu_path_cone");
_Static_assert(sizeof(fs_gpu_prim) == 48 && offsetof(fs_gpu_prim, c) == 32, "fs_gpu_prim");
_Static_assert(sizeof(fs_gpu_light_node) == 64 && offsetof(fs_gpu_light_node, rlo) == 32 && offsetof(fs_gpu_light_node, rhi) == 48,
               "fs_gpu_light_node");
#endif

#endif
