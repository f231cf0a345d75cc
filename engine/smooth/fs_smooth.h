/* fs_smooth.h - the smooth-manifold tracer of the paper's Section 3 (and Appendix A): an m-manifold
 * (m = 2, 3) given implicitly in R^n by n - m constraint functions g_j(x) = 0 with their gradients
 * (the normals), rendered by rays that march with a fixed step, are tested against the scene's
 * simplices extruded along the interpolated normals (eq. 1, 3, 4; least squares when singular) and
 * are projected back onto the manifold after every step (Newton). The camera moves the same way
 * (advance, project; basis by the n-D cross product of eq. 7). CPU, multithreaded (pthreads).
 * This is the paper's baseline against the concatenated polytopes (Section 7.1, Table 2), and the
 * curved space the polytope levels of content/tools/make_curved_levels.py approximate.
 * Scene files: docs/smooth.md ("foldspace-smooth/1"). */
#ifndef FS_SMOOTH_H
#define FS_SMOOTH_H

#include <stdbool.h>
#include <stdint.h>

#include "fs_image.h"
#include "fs_math.h"
#include "fs_world.h"

typedef enum fs_smooth_kind {
    FS_SMOOTH_CYLINDER = 0, /* S^1(r0) x R^2 in R^4: x0^2 + x1^2 = r0^2 (m = 3, Fig. 19) */
    FS_SMOOTH_SPHERE3,      /* S^3(r0) in R^4: |x| = r0 (m = 3) */
    FS_SMOOTH_CLIFFORD,     /* S^1(r0) x S^1(r1) in R^4: x0^2 + x1^2 = r0^2, x2^2 + x3^2 = r1^2 (m = 2, codim 2) */
    FS_SMOOTH_SPHERE2       /* S^2(r0) in R^3 (m = 2) */
} fs_smooth_kind;

typedef struct fs_smooth_manifold {
    fs_smooth_kind kind;
    int n, m;    /* embedding and manifold dimensions; k = n - m constraints */
    double r[2]; /* radii */
} fs_smooth_manifold;

/* Newton projection: stops when every |g_j| <= FS_SMOOTH_PROJ_TOL * scale (scale = the smallest
 * radius; g_j are scaled so that |grad g_j| = 1 on the manifold, i.e. g_j is a distance to first
 * order) or after FS_SMOOTH_PROJ_ITERS iterations (then FS_MATH_NO_CONVERGE). */
#define FS_SMOOTH_PROJ_TOL 1e-12
#define FS_SMOOTH_PROJ_ITERS 32
/* Scene points (vertices, lights, camera) must lie within this * scale of the manifold. */
#define FS_SMOOTH_ON_TOL 1e-6

bool fs_smooth_manifold_init(fs_smooth_manifold *M, fs_smooth_kind kind, double r0, double r1);
const char *fs_smooth_kind_name(fs_smooth_kind kind);
double fs_smooth_scale(const fs_smooth_manifold *M);
/* g_j(x) and grad g_j(x), j < k; returns k. */
int fs_smooth_constraints(const fs_smooth_manifold *M, fs_vec x, double g[2], fs_vec grad[2]);
/* Closest-point projection by Newton's method on the constraints: x <- x - J^T (J J^T)^{-1} g(x)
 * (the minimum-norm step). iters (may be NULL) receives the iterations used. */
fs_math_status fs_smooth_project(const fs_smooth_manifold *M, fs_vec x, fs_vec *out, int *iters);
/* Orthonormal normals at x (Gram-Schmidt of the gradients); returns k (0: degenerate point). */
int fs_smooth_normals(const fs_smooth_manifold *M, fs_vec x, fs_vec nrm[2]);
/* Tangent part of v at x: v - sum_j (v . n_j) n_j. */
fs_vec fs_smooth_tangent(const fs_smooth_manifold *M, fs_vec x, fs_vec v);
/* Largest |g_j(x)| / scale: how far x is from the manifold (relative). */
double fs_smooth_offset(const fs_smooth_manifold *M, fs_vec x);
/* The initial unit direction and length of the shortest geodesic from p to q (closed forms: great
 * circles; the flat cylinder and torus unrolled). false when it is not unique (antipodes) or p = q. */
bool fs_smooth_log(const fs_smooth_manifold *M, fs_vec p, fs_vec q, fs_vec *dir, double *dist);
/* One marching step of length h from x (on the manifold) along the unit tangent d: x' is the
 * projection of x + h d, and d is carried to x' by the reflection in the normals at the chord's
 * midpoint, d' = d - 2 sum_j (d . n_j(mid)) n_j(mid), then made tangent at x' and unit (this is the
 * geodesic's own symmetry on all four manifolds here, and second-order accurate in general).
 * Returns the chord length |x' - x| (the distance the tracer accounts), or a negative value when the
 * projection fails. */
double fs_smooth_step(const fs_smooth_manifold *M, fs_vec *x, fs_vec *d, double h);

/* ---- scenes ---- */

/* A rendering primitive: an (m-1)-simplex (m = 3: triangle, m = 2: segment) with its vertices on the
 * manifold and the normals there (interpolated across it, eq. 1/3/4). */
typedef struct fs_smooth_prim {
    fs_vec v[3];
    fs_vec vn[3][2]; /* normals at each vertex */
    fs_vec centre;
    double radius; /* of the vertices around centre (culling) */
    int material;
} fs_smooth_prim;

typedef struct fs_smooth_light {
    fs_vec pos;
    float color[3];
    double intensity, falloff;
} fs_smooth_light;

typedef struct fs_smooth_camera {
    fs_vec pos;            /* on the manifold */
    fs_vec view, up, left; /* orthonormal tangents at pos (m = 2: up unused) */
    double fov_deg;        /* vertical for m = 3, horizontal for m = 2 (as fs_camera) */
} fs_smooth_camera;

typedef struct fs_smooth_scene {
    char name[128];
    fs_smooth_manifold M;
    int nmaterials;
    fs_material *materials;
    int nprims;
    fs_smooth_prim *prims;
    int nlights;
    fs_smooth_light *lights;
    fs_smooth_camera camera;
    double step;         /* marching step h */
    double max_distance; /* of a camera ray, accounted as the sum of chords */
    double beta_max;     /* |beta_j| bound of the extrusion (see docs/smooth.md) */
    bool shadows;        /* shadow rays march along the shortest geodesic to each light */
    float background[3], ambient[3];
} fs_smooth_scene;

/* Loads a "foldspace-smooth/1" JSON scene with the level loader's errors (file, JSON path with
 * line:column, expected / found). */
fs_status fs_smooth_load(const char *path, fs_smooth_scene **out, fs_error *err);
fs_status fs_smooth_load_string(const char *text, const char *name, fs_smooth_scene **out, fs_error *err);
void fs_smooth_destroy(fs_smooth_scene *s);

/* Eq. 4 for primitive p and the step from s along unit r of length h: solves
 * p0 + sum_i alpha_i (p_i - p0) + sum_j beta_j n_j = s + gamma r with the normals n_j interpolated at
 * the solution's barycentric point (fixed point, 3 rounds; fs_lstsq when singular). Hit when every
 * alpha_i >= 0, sum alpha_i <= 1, 0 < gamma <= h and |beta_j| <= beta_max. cull: first reject by the
 * primitive's bounding ball (conservative). */
bool fs_smooth_prim_test(const fs_smooth_scene *s, int p, fs_vec start, fs_vec r, double h, bool cull, double *gamma);

typedef struct fs_smooth_hit {
    bool hit;
    int prim;
    fs_vec point; /* projected onto the manifold */
    fs_vec dir;   /* unit tangent at point */
    double distance;
    long steps;
} fs_smooth_hit;
/* Marches from x (projected first) along the tangent part of d until a hit or max_distance. */
fs_status fs_smooth_march(const fs_smooth_scene *s, fs_vec x, fs_vec d, double max_distance, fs_smooth_hit *hit);

/* Camera navigation (Fig. 3 with the n-D cross product, Appendix A): turn by small yaw / pitch
 * (radians; view' = normalize(view + yaw left + pitch up), then left', up' by cross products with
 * the normals, orientation kept), and move by a tangent velocity (advance, project, carry the basis). */
void fs_smooth_camera_turn(const fs_smooth_manifold *M, fs_smooth_camera *c, double yaw, double pitch);
bool fs_smooth_camera_move(const fs_smooth_manifold *M, fs_smooth_camera *c, fs_vec velocity);
/* Completes left (and up for m = 3) from view, up and the normals (eq. 7), orthonormal; sign_hint
 * (may be NULL) fixes the orientation of left, else the eq. 7 sign. false if degenerate. */
bool fs_smooth_camera_basis(const fs_smooth_manifold *M, fs_smooth_camera *c, const fs_vec *sign_hint);
/* Primary ray through image point (px, py), as the GPU tracer: view - u tx left + v ty up. */
fs_vec fs_smooth_camera_ray(const fs_smooth_manifold *M, const fs_smooth_camera *c, int width, int height,
                            double px, double py);

typedef struct fs_smooth_stats {
    uint64_t rays, steps, prim_tests, shadow_rays;
    double seconds;
    int threads;
} fs_smooth_stats;

/* Phong as docs/shading.md (ambient kd + per light kd N.L + ks (R.V)^s, attenuation
 * 1 / (1 + falloff d^2) with d the geodesic distance), shadows by marching a second ray. Pixel ids:
 * primitive index + 1 (0 background). cam NULL: the scene's. threads <= 0: 2. */
fs_status fs_smooth_render(const fs_smooth_scene *s, const fs_smooth_camera *cam, fs_frame *out, int threads,
                           fs_smooth_stats *stats, fs_progress_fn progress, void *progress_user, fs_error *err);

#endif
