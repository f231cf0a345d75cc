/* fs_light.h - light-ray paths (paper Section 4.2, Fig. 7): for every static point light, the door
 * sequences by which it reaches each polytope, with the light unfolded into that polytope's local
 * coordinates, as plain CPU data (engine/gpu packs it for the shaders: fs_gpu_path, fs_gpu_walk_door);
 * and the intrinsic shadow-ray query that walks a path back.
 *
 * Conventions (docs/lighting.md is the full specification both tracers implement):
 *  - Everything is intrinsic: local polytope coordinates (3 doubles, z = 0 for m = 2) and the doors'
 *    gluing isometries (fs_door.xform). No poses are used.
 *  - A path is (polytope P, light l, doors d_1..d_k): the light in polytope L0 = lights[l].polytope,
 *    d_1 leaves L0, d_j.to == d_{j+1}.from, d_k.to == P; k = 0 is the light's own polytope. The
 *    unfolded light is I' = T_{d_k} ... T_{d_1} I (paper Fig. 7c).
 *  - Bound (the camera-ray budget, Section 7.3): k <= max_crossings, and some straight ray from the
 *    light through d_1..d_k crosses d_k within max_distance of the light. A periodic world has
 *    infinitely many paths; this bound makes the set finite.
 *  - Objects do not stop light rays; walls do. Paths are potential visibility; the shadow ray
 *    decides per point (so an object in the way of some light rays cannot remove a door sequence).
 *  - The caller owns nothing inside an fs_light_paths; create with fs_light_paths_build, free with
 *    fs_light_paths_destroy.
 */
#ifndef FS_LIGHT_H
#define FS_LIGHT_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "fs_world.h"

/* ---- CPU-side path set ---- */
typedef struct fs_light_path {
    int polytope, light;
    double light_pos[3]; /* I' in polytope-local coordinates */
    double reach;        /* nearest unfolded distance at which the light enters P (0 when k = 0) */
    int first_door;      /* into fs_light_paths.doors (forward order d_1..d_k) */
    int door_count;
} fs_light_path;

typedef enum fs_light_method {
    FS_LIGHT_EXACT = 0,  /* beam tracing: door sequences whose clipped window has positive measure */
    FS_LIGHT_SAMPLED = 1 /* the paper's uniformly sampled light rays */
} fs_light_method;

typedef struct fs_light_config {
    fs_light_method method;
    int rays;               /* light rays per light for FS_LIGHT_SAMPLED; 0: 16384 (m = 3), 4096 (m = 2) */
    uint64_t seed;          /* rotation of the direction set (Cranley-Patterson shift); 0 is a valid seed */
    int max_crossings;      /* < 0: world->render.max_crossings */
    double max_distance;    /* <= 0: world->render.max_distance */
    int max_paths;          /* 0: FS_LIGHT_DEFAULT_MAX_PATHS; more gives FS_ERR_LIMIT */
    double min_attenuation; /* > 0: drop paths whose light cannot give any point of P more than this
                              (intensity / (1 + falloff reach^2) < min_attenuation; reach is a lower
                              bound of the unfolded distance, so this never drops a visible
                              contribution above the threshold). 0: off */
    size_t max_bytes;       /* 0: FS_LIGHT_DEFAULT_MAX_BYTES. Bytes the enumeration may hold at its peak
                              (paths, lookup hash, beam stacks, packing); a set that needs more gives
                              FS_ERR_LIMIT, never a cut set (docs/hardening.md) */
} fs_light_config;
#define FS_LIGHT_DEFAULT_MAX_PATHS (1 << 20)
/* Keeps a tiny level asking for 4096 crossings and distance 1e9 under 100 MB of process memory; the
 * largest content/ level needs under 1 MiB (docs/hardening.md lists the measurements). */
#define FS_LIGHT_DEFAULT_MAX_BYTES ((size_t)64 << 20)
#define FS_LIGHT_MAX_WINDOW_VERTS 128

/* Defaults: exact method, world budget. */
fs_light_config fs_light_config_default(void);

typedef struct fs_light_paths {
    int m;
    int max_crossings;
    double max_distance;
    double min_attenuation; /* the cutoff the set was built with (0: none) */
    int npaths;
    fs_light_path *paths; /* grouped by polytope (sorted by polytope, light, length, doors) */
    int ndoors;
    int *doors; /* forward door sequences */
    int npolytopes;
    int *poly_first, *poly_count; /* paths of polytope p: paths[poly_first[p] ...] */
    long long rays_traced;        /* sampled: light rays; exact: windows clipped */
    size_t bytes_peak;            /* the enumeration's peak as the byte budget counts it (max_bytes) */
} fs_light_paths;

/* Enumerate the paths of every light of a finalized world. cfg may be NULL (defaults). */
fs_status fs_light_paths_build(const fs_world *w, const fs_light_config *cfg, fs_light_paths **out, fs_error *err);
void fs_light_paths_destroy(fs_light_paths *lp);

/* Index of the path of polytope `poly` and light `light` with exactly this forward door sequence,
 * or -1. */
int fs_light_paths_find(const fs_light_paths *lp, int poly, int light, int ndoors, const int *doors);

/* Paths in a but not in b, and in b but not in a (same light and same door sequence = same path). */
void fs_light_paths_diff(const fs_light_paths *a, const fs_light_paths *b, int *only_a, int *only_b);

/* The window of path `path` (docs/lighting.md "Culling by the window"): the part of its last door's
 * patch that straight rays from the light reach through all its doors, in the path's polytope
 * coordinates (on the entry facet: a convex polygon for m = 3, a segment for m = 2), computed by
 * the beam search's clipping replayed along the path (for a path of either method). A point q of
 * the polytope can be lit by the path only if the segment from q to the unfolded light crosses the
 * window, i.e. q lies in the cone from the unfolded light over the window. Returns the vertex
 * count and writes the first min(count, max): 0 for a path of length 0 (no window: every point of
 * the light's own convex polytope sees it) or an empty clip (float rounding of a grazing beam).
 * first_reach (may be NULL): the distance from the light to its first door's patch (the nearest a
 * door of the path comes to the light, so the angle that the shadow ray's patch tolerance makes). */
int fs_light_path_window(const fs_world *w, const fs_light_paths *lp, int path, double (*verts)[3], int max,
                         double *first_reach);

/* ---- shadow rays (Fig. 7c-7f) ---- */
typedef enum fs_light_vis {
    FS_LIGHT_LIT = 0,    /* reached the light through exactly the path's doors, nothing in between */
    FS_LIGHT_BLOCKED,    /* an object lies on the segment */
    FS_LIGHT_WALL,       /* the segment leaves through a wall, into empty space (Fig. 7d) */
    FS_LIGHT_WRONG_DOOR, /* the segment leaves through another door / facet than the path's (Fig. 7e) */
    FS_LIGHT_SHORT,      /* the segment ends (at I') before leaving through the next door */
    FS_LIGHT_FACING,     /* N.L' <= 0: the surface faces away from this copy of the light */
    FS_LIGHT_BUDGET      /* |I' - q| > max_distance, or the path is not of polytope poly */
} fs_light_vis;
const char *fs_light_vis_name(fs_light_vis v);

/* Offset of the shadow-ray origin along the normal (docs/shading.md). */
#define FS_LIGHT_SHADOW_OFFSET 1e-4

/* Shadow ray for hit point q (local to polytope `poly`, unit normal nrm facing the viewer, or NULL
 * for no facing test and no offset) and path `path` of lp. Writes the unfolded light I' (may be NULL)
 * and the unfolded distance |I' - origin| (may be NULL). Each LIT path contributes on its own. */
fs_light_vis fs_light_visible(const fs_world *w, const fs_light_paths *lp, int path, int poly,
                              const double q[3], const double nrm[3], double light_pos[3], double *dist);

/* ---- completeness of the sampled method ---- */
typedef struct fs_light_completeness {
    int rays;              /* N */
    int exact;             /* paths found by the exact method */
    int sampled;           /* paths with N rays per light */
    int sampled2;          /* paths with 2N rays per light */
    int added_by_doubling; /* in 2N but not in N */
    int lost_by_doubling;  /* in N but not in 2N (0: the direction sets are nested) */
    int missed;            /* exact paths that N rays miss */
    int missed2;           /* exact paths that 2N rays miss */
    int spurious;          /* sampled (N or 2N) paths the exact method does not have (numerical) */
    double ms_exact, ms_sampled, ms_sampled2;
} fs_light_completeness;
/* base (may be NULL: defaults) gives the budget; its method and rays are ignored. */
fs_status fs_light_measure_completeness(const fs_world *w, const fs_light_config *base, int rays,
                                        fs_light_completeness *out, fs_error *err);

/* ---- independent visibility check (does not use any path set) ----
 * From q, enumerate door sequences by DFS up to the budget, unfold every light reached, and walk the
 * straight segment from q to that copy with the generic walker of docs/shading.md. Reports each
 * visible copy as (light, forward door sequence from the light). The callback may be NULL; returns the
 * number of visible copies, or -1 when more than max_nodes sequences were visited. */
typedef void (*fs_light_check_fn)(void *user, int light, int ndoors, const int *doors_forward,
                                  const double light_pos[3]);
int fs_light_check_point(const fs_world *w, int poly, const double q[3], const double nrm[3],
                         int max_crossings, double max_distance, long long max_nodes,
                         fs_light_check_fn fn, void *user);

/* Agreement of fs_light_visible over the paths of lp with fs_light_check_point at `points` random
 * points (seeded): half inside polytopes (no normal), half on walls (facing inwards). A point agrees
 * when the two give the same set of (light, door sequence). Points where the check exceeded max_nodes
 * are skipped (counted in `skipped`). The first disagreements are kept for analysis. */
typedef struct fs_light_disagreement {
    int poly, light, ndoors;
    double q[3];
    bool lit_by_paths; /* true: a path said LIT and the check did not find it; false: the reverse */
    fs_light_vis vis;  /* what fs_light_visible said for that sequence (BUDGET: no such path) */
    double margin;     /* how close the segment grazes a door edge or object (a rough measure) */
} fs_light_disagreement;
typedef struct fs_light_agreement {
    int points, skipped, points_agree;
    long long pairs_both, pairs_paths_only, pairs_check_only, paths_tested;
    int nkept;
    fs_light_disagreement kept[16];
} fs_light_agreement;
void fs_light_measure_agreement(const fs_world *w, const fs_light_paths *lp, int points, uint64_t seed,
                                long long max_nodes, fs_light_agreement *out);

/* Directions: i-th light-ray direction of an N-independent nested sequence (the first N of 2N are
 * the N): m = 3 Halton (2, 3) mapped area-preserving to the sphere, m = 2 van der Corput base 2 on
 * the circle, both shifted by a seed-derived Cranley-Patterson rotation. */
void fs_light_direction(int m, uint64_t seed, uint32_t i, double dir[3]);

#endif
