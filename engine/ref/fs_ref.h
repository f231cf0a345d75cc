/* fs_ref.h - the CPU reference tracer: the paper's n-D method, written from the poses.
 *
 * It is the independent check of the GPU tracer, which works intrinsically in each polytope's local
 * coordinates with the doors' 4x4 gluing isometries. This one does everything in R^n like the paper:
 *  - camera basis view/up/left in R^n, left from the generalized cross product (Section 3.2, eq. 7);
 *    primary rays as linear combinations of the basis (Appendix A), as docs/shading.md specifies;
 *  - one straight step per polytope (Section 4, Fig. 5b); hit tests by eq. 3/4, the n x n linear system
 *    for alphas, betas, gamma with the (m-1)-simplex extruded along the n-m normals (least squares
 *    when it is singular, as Section 3.1 says for eq. 1); spheres analytically in the tangent space;
 *  - door crossing by the general rotation from the n-D outward facet normal v1 of the current
 *    polytope to the n-D inward facet normal v2 of the next (docs/math.md), not the printed
 *    eq. 5-6, which only hold at right angles;
 *  - Phong from the lights of the hit's own polytope and the ray budget of docs/shading.md; pixel ids
 *    as shaders/fs_shared.h encodes them. With light-ray paths (fs_ref_options.paths, Section 4.2,
 *    Fig. 7), the shadow ray of each path is the straight n-D segment to the posed unfolded light,
 *    walked back through the path's doors like a primary ray (ref_light.c, docs/lighting.md).
 * Where it goes beyond or departs from the paper, and why:
 *  - Least squares (singular eq. 4): a hit needs gamma to be determined, i.e. r outside span(edges,
 *    normals); a ray parallel to a normal or to the simplex is a miss, with finite numbers throughout.
 *    Only l = m-1 simplices are used (square systems); the paper's l < m-1 "thick" primitives are not.
 *  - Barycentric slack: FS_REF_FACET_TOL on facets so no ray escapes through a fan diagonal or an edge;
 *    FS_REF_OBJECT_TOL on objects. Facets are tried nearest hyperplane first (usually one solve) and
 *    object simplices are culled by their hyperplane distance; eq. 4 accepts every hit. When no facet
 *    simplex accepts an exit (a ray entering exactly at an edge), the nearest facet plane is used
 *    (counted in plane_fallbacks).
 *  - Crossing: docs/math.md's rotation in span(v1, v2); eq. 5-6 as printed are right only at 90 degrees
 *    (test_ref_dihedral shows the error). After the rotation the point is re-projected onto the next
 *    polytope's affine hull and the direction onto its tangent space: no-ops for an exact embedding,
 *    they stop the residual gaps of a computed one from accumulating (the size is reported as drift).
 *    A door folded flat back (v2 = -v1) uses the half turn in span(v1, first normal).
 *  - Boxes are 12 triangles (m = 3) or 4 segments (m = 2), as the brief asks, where the GPU uses a slab
 *    test: ids can differ on box edges only.
 * Conventions: n-D vectors are fs_vec (entries past n are zero), dimensions come from the world. Output
 * arguments last. Nothing here writes to the world; a scene (the n-D data built from a finalized
 * world with poses) is read-only once built, so several threads may trace one scene at once.
 */
#ifndef FS_REF_H
#define FS_REF_H

#include <stdbool.h>
#include <stdint.h>

#include "fs_image.h"
#include "fs_light.h"
#include "fs_math.h"
#include "fs_world.h"

/* Tolerances of the walk. FS_REF_TMIN and FS_REF_DOOR_TOL and FS_REF_SHADOW_OFFSET are the numbers
 * of docs/shading.md; the others are the reference's own (see fs_ref_trace.c for why). */
#define FS_REF_TMIN 1e-6          /* smallest accepted hit / exit distance */
#define FS_REF_DOOR_TOL 1e-6      /* door patch containment tolerance */
#define FS_REF_SHADOW_OFFSET 1e-4 /* shadow ray origin offset along the normal */
#define FS_REF_FACET_TOL 1e-7     /* barycentric slack on facet simplices: fan diagonals leak nothing */
#define FS_REF_OBJECT_TOL 1e-9    /* barycentric slack on object simplices: no cracks on diagonals */

#define FS_REF_MAX_PATH 64 /* polytopes recorded per traced ray (more are walked, not recorded) */

/* ---- eq. 4, the n-D hit test ---- */

/* Solution of p0 + sum_i alpha_i e_i + sum_j beta_j n_j = s + gamma r (eq. 4; eq. 1 and 3 are the
 * cases l = 1, n = 3 and l = 2, n = 4). */
typedef struct fs_ref_eq4 {
    double alpha[FS_NMAX]; /* l of them */
    double beta[FS_NMAX];  /* k = number of normals of them */
    double gamma;
    double residual;    /* |A x - b| (0 for an exact square solve) */
    bool least_squares; /* the square solve was singular (or the system not square): fs_lstsq */
    bool gamma_unique;  /* false when r lies in span(edges, normals): gamma is then undetermined */
} fs_ref_eq4;

/* Solve eq. 4 for an l-simplex given by p0 and its l edge vectors e_i = p_i - p0, with k normals.
 * The system has l + k + 1 unknowns and n equations; square for l = m - 1, k = n - m. Square systems
 * use fs_solve; when that reports a singular matrix (e.g. r parallel to a normal, or r parallel to
 * the simplex) or the system is not square, fs_lstsq gives the minimum-norm least-squares solution,
 * so the result is always finite. Returns true when gamma is determined (gamma_unique). */
bool fs_ref_eq4_solve(int n, int l, fs_vec p0, const fs_vec *edges, int k, const fs_vec *normals,
                      fs_vec s, fs_vec r, fs_ref_eq4 *out);

/* Eq. 4 hit test of the l-simplex with vertices verts[0..l] (the paper's criterion): every
 * alpha_i >= -tol, sum alpha_i <= 1 + tol, gamma > tmin, gamma unique and (least-squares case)
 * residual <= 1e-9 * scale. Writes gamma and (if sol) the solution. */
bool fs_ref_simplex_hit(int n, int l, const fs_vec *verts, int k, const fs_vec *normals, fs_vec s,
                        fs_vec r, double tol, double tmin, double *gamma, fs_ref_eq4 *sol);

/* ---- scene: the n-D data of a world ---- */

typedef struct fs_ref_scene fs_ref_scene;

/* Needs a finalized world with poses (w->has_poses), else FS_ERR_VALUE. The world must outlive the
 * scene and not change while it exists. */
fs_status fs_ref_scene_create(const fs_world *w, fs_ref_scene **out, fs_error *err);
void fs_ref_scene_destroy(fs_ref_scene *s);

/* Largest |E_B^T Rot E_A - door linear part| over all doors: how well the n-D crossing (rotation from
 * v1 to v2) agrees with the intrinsic gluing isometry (docs/math.md, "the gluing map"). */
double fs_ref_scene_door_agreement(const fs_ref_scene *s);
/* The n x n rotation of door d (v1 = outward normal in `from`, v2 = inward normal in `to`). */
fs_mat fs_ref_scene_door_rotation(const fs_ref_scene *s, int door);

/* ---- tracing one ray ---- */

typedef enum fs_ref_end {
    FS_REF_END_OBJECT = 0, /* hit an object: object, surface, normal set */
    FS_REF_END_WALL,       /* left through a facet point outside every door patch: facet, surface, normal */
    FS_REF_END_DISTANCE,   /* the next hit or exit lies beyond max_distance: point is where the ray is
                              at total length max_distance, in polytope poly */
    FS_REF_END_CROSSINGS,  /* a crossing would exceed max_crossings: point is on the door (door set) */
    FS_REF_END_LOST        /* no exit found (numerical failure or a start outside the polytope) */
} fs_ref_end;

typedef struct fs_ref_hit {
    fs_ref_end end;
    int poly;         /* polytope the ray ended in */
    int object;       /* world object index (END_OBJECT), else -1 */
    int tri;          /* mesh objects: the triangle hit, within the object (0 ..), else -1 */
    int facet;        /* exit facet (END_WALL, END_CROSSINGS), else -1 */
    int door;         /* door not taken (END_CROSSINGS), else -1 */
    uint32_t surface; /* pixel-id surface code (object index within poly, or FS_ID_FACET_BASE + facet) */
    fs_vec point;     /* n-D end point */
    fs_vec dir;       /* n-D unit direction at the end */
    fs_vec normal;    /* n-D unit surface normal at the hit (not flipped), zero if none */
    double distance;  /* total path length from the origin to point */
    double spread;    /* the ray cone's angle per unit length, for the texture level (docs/shading.md
                               "Textures"): the renderer sets 2 tan(fov/2) / height; 0 (as traced): level 0 */
    int crossings;    /* doors crossed */
    int steps;        /* polytope steps (one per polytope visited, Section 4) */
    double max_drift; /* largest re-projection onto a next polytope's affine hull at a crossing */
    /* The record of the walk: path_poly[0] is the start polytope; path_door[i] the door taken to enter
     * path_poly[i] (-1 for i = 0); path_entry / path_dir where it entered and its direction there. */
    int npath;
    bool path_truncated; /* more than FS_REF_MAX_PATH polytopes were visited */
    int path_poly[FS_REF_MAX_PATH];
    int path_door[FS_REF_MAX_PATH];
    fs_vec path_entry[FS_REF_MAX_PATH];
    fs_vec path_dir[FS_REF_MAX_PATH];
} fs_ref_hit;

/* Trace the ray origin + t dir (n-D; origin is projected onto poly's affine hull and dir onto its
 * tangent space and normalized) through the concatenated polytopes, at most max_crossings door
 * crossings and max_distance total length. Returns FS_OK (the outcome is in hit->end) or an error for
 * bad input (poly out of range, zero direction). */
fs_status fs_ref_scene_trace(const fs_ref_scene *s, int poly, fs_vec origin, fs_vec dir, int max_crossings,
                             double max_distance, fs_ref_hit *hit, fs_error *err);
/* The same on a world (builds and frees a scene: convenient for tests, slow in loops). */
fs_status fs_ref_trace(const fs_world *w, int poly, fs_vec origin, fs_vec dir, int max_crossings,
                       double max_distance, fs_ref_hit *hit, fs_error *err);

/* ---- camera (Section 3.2, Appendix A) ---- */

typedef struct fs_ref_camera {
    int m, n, poly;
    fs_vec origin;         /* n-D camera position */
    fs_vec view, up, left; /* n-D, orthonormal; up is unused (zero) for m = 2 */
    double left_sign;      /* the sign applied to the eq. 7 cross product (see ref_camera.c) */
    double fov_deg;        /* vertical for m = 3, horizontal for m = 2 */
} fs_ref_camera;

/* n-D camera basis from the local camera (orthonormalized on a copy): view, up = pose images, left =
 * sign * cross(up, view, normals...) for m = 3 (Section 3.2), sign * cross(normals..., view) for m = 2
 * (Section 3.1: normal x view), with the sign fixed so that left is the pose image of the local
 * left = up x view (fs_camera_left). */
fs_status fs_ref_camera_setup(const fs_ref_scene *s, const fs_camera *cam, fs_ref_camera *out, fs_error *err);
/* Primary ray (unit, n-D) through image point (px, py) of a width x height image, docs/shading.md
 * "Primary rays"; as fs_camera_ray, pixel (i, j) has its centre at (i + 0.5, j + 0.5). */
fs_vec fs_ref_camera_ray(const fs_ref_camera *c, int width, int height, double px, double py);

/* ---- shading and rendering ---- */

typedef struct fs_ref_stats {
    uint64_t primary_rays;
    uint64_t shadow_rays;
    uint64_t polytope_steps; /* of primary rays: one per polytope visited */
    uint64_t crossings;
    uint64_t eq4_solves;      /* eq. 4 systems solved (primary and shadow) */
    uint64_t lstsq_solves;    /* of which singular: solved by least squares */
    uint64_t plane_fallbacks; /* exits found by the facet planes because no facet simplex was hit */
    double max_drift;         /* largest re-projection at a crossing (0 for exact embeddings) */
    double seconds;           /* wall-clock time of the render */
    int threads;
} fs_ref_stats;

typedef struct fs_ref_options {
    int threads; /* 0: one per online core (capped at 16); 1: single-threaded */
    /* Light-ray paths (Section 4.2, Fig. 7; docs/lighting.md), built with fs_light_paths_build on the
     * same world; NULL: the own-room rule of docs/shading.md. When set, every hit of polytope P is
     * shaded by the paths of P: the unfolded light I' of each is posed into R^n through P's pose, and
     * the shadow ray is the straight n-D segment from q + 1e-4 N to it, walked back through the
     * path's doors one polytope at a time like the primary rays (eq. 4 exits and object hits, the
     * crossing rotation of docs/math.md; Fig. 7c). Blocked by any object; invalid when it leaves through
     * another door (Fig. 7e) or a wall (Fig. 7d); each valid path contributes on its own (Fig. 7f).
     * The id's light mask: bit i = path slot i of P's range (fs_light_paths.poly_first[P] + i), i < 4. */
    const struct fs_light_paths *paths;
} fs_ref_options;

/* Phong of a traced hit (docs/shading.md): linear RGB and the pixel id. Background and id 0 for a
 * ray that ran out of budget or got lost. stats may be NULL. */
void fs_ref_shade(const fs_ref_scene *s, const fs_ref_hit *hit, float rgb[3], uint32_t *id, fs_ref_stats *stats);

/* The same with light-ray paths (see fs_ref_options.paths); lp NULL is fs_ref_shade. */
void fs_ref_shade_paths(const fs_ref_scene *s, const struct fs_light_paths *lp, const fs_ref_hit *hit, float rgb[3],
                        uint32_t *id, fs_ref_stats *stats);

/* The n-D shadow ray of path `path` of lp for the hit point q (n-D, in polytope poly) with unit normal
 * nrm facing the viewer (NULL: no offset, no facing test), with the verdicts of fs_light_visible (the
 * intrinsic one) so that the two can be compared path by path: the same order of tests and the same
 * tolerances, but every step in R^n (docs/lighting.md "n-D reference"). light_nd (may be NULL): the
 * posed unfolded light I'; dist (may be NULL): |I' - origin|. */
fs_light_vis fs_ref_shadow_path(const fs_ref_scene *s, const struct fs_light_paths *lp, int path, int poly,
                                fs_vec q, const fs_vec *nrm, fs_vec *light_nd, double *dist);

/* Render the whole frame (out->width x out->height; rgb and id are filled) from cam (NULL: the world's
 * camera). The world needs poses
 * (w->has_poses), else FS_ERR_VALUE. Rows are shared among pthreads (one per core by default) through
 * an atomic row counter; progress (may be NULL) is called from the calling thread only. */
fs_status fs_ref_render(const fs_world *w, const fs_camera *cam, fs_frame *out, fs_progress_fn progress,
                        void *progress_user, fs_error *err);
/* The same with options and statistics (both may be NULL). opt->paths must have been built on w
 * (same number of polytopes), else FS_ERR_VALUE. */
fs_status fs_ref_render_ex(const fs_world *w, const fs_camera *cam, fs_frame *out, const fs_ref_options *opt,
                           fs_ref_stats *stats, fs_progress_fn progress, void *progress_user, fs_error *err);
/* fs_ref_render with light-ray paths: builds the paths with fs_light_config_default() (exact method,
 * the camera budget), renders with them (fs_ref_options.paths) and frees them. Where that budget
 * exceeds the path limits (FS_ERR_LIMIT: periodic levels with a long budget), the lights get the GPU
 * tracer's own budget instead (max_crossings 2, min_attenuation 1/256), so both render the same path
 * set; other errors of the path build are returned. */
fs_status fs_ref_render_lit(const fs_world *w, const fs_camera *cam, fs_frame *out, fs_progress_fn progress,
                            void *progress_user, fs_error *err);

#endif
