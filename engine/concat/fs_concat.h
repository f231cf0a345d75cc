/* fs_concat.h - automatic polytope concatenation (paper Section 5): find rigid poses in R^n for
 * convex m-polytopes so that the corresponding vertices of mating door patches coincide and no two
 * polytopes interpenetrate; create joint polytopes (5.2) and raise n (5.3) only when needed.
 *
 * Conventions: a problem is built from bodies (convex m-polytopes, m = 1, 2 or 3, given by their
 * local vertices, m doubles each) and doors (a patch on body a, the corresponding points on body b).
 * It is independent of fs_world so that m = 1 (Fig. 21) works; fs_concat_problem_from_world and
 * fs_concat_apply_to_world connect it to the world model.
 *
 * Errors: one convention, the engine's (engine/base): a fallible call returns fs_status and fills an
 * fs_error (err may be NULL); FS_OK means it ran. Indices come back through out arguments. Whether a
 * solve concatenated is not an error but its outcome (fs_concat_result.outcome): a solve that
 * ran and found no embedding returns FS_OK with outcome FS_CONCAT_FAILED or FS_CONCAT_IMPOSSIBLE.
 * The caller frees results with fs_concat_result_free (also after an error).
 */
#ifndef FS_CONCAT_H
#define FS_CONCAT_H

#include <stdbool.h>
#include <stdint.h>
#include "fs_base.h"
#include "fs_math.h"

#define FS_CONCAT_MAX_VERTS 64
#define FS_CONCAT_MAX_PATCH 16
/* The solver's normal equations are stored dense: (bodies x unknowns per body)^2 doubles at the
 * largest dimension tried. A problem whose system would pass this is refused (FS_ERR_LIMIT)
 * before anything is allocated: 250 boxes in a chain at n = 4, about 100 at n = 8 (docs/hardening.md). */
#define FS_CONCAT_MAX_SYSTEM_BYTES ((size_t)48 << 20)

typedef struct fs_concat_problem fs_concat_problem; /* opaque */

fs_concat_problem *fs_concat_problem_create(int m);
void fs_concat_problem_destroy(fs_concat_problem *p);
/* A convex body from its local vertices (nverts * m doubles); its index in *index (may be NULL). */
fs_status fs_concat_add_body(fs_concat_problem *p, const char *name, int nverts, const double *verts, int *index,
                             fs_error *err);
/* A box [0,size]^m (local); its index in *index (may be NULL). */
fs_status fs_concat_add_box(fs_concat_problem *p, const char *name, const double *size, int *index, fs_error *err);
/* A door: npatch points on body a (npatch * m doubles, a-local, on one facet of a) and the
 * corresponding points on body b (b-local). For m = 1 npatch is 1. Its index in *index (may be NULL). */
fs_status fs_concat_add_door(fs_concat_problem *p, int a, int b, int npatch, const double *patch_a,
                             const double *patch_b, int *index, fs_error *err);
int fs_concat_problem_m(const fs_concat_problem *p);
int fs_concat_problem_nbodies(const fs_concat_problem *p);
int fs_concat_problem_ndoors(const fs_concat_problem *p);
const char *fs_concat_body_name(const fs_concat_problem *p, int body);
/* Local vertices of a body, stride 3 doubles (first m used); returns the count. */
int fs_concat_body_verts(const fs_concat_problem *p, int body, const double **verts);
/* Door endpoints; *replaced is true when a joint took its place. Returns false for a bad index. */
bool fs_concat_door_info(const fs_concat_problem *p, int door, int *a, int *b, bool *replaced);

typedef enum fs_concat_method {
    FS_CONCAT_LM = 0, /* Levenberg-Marquardt on link energy + contact penalty (default) */
    FS_CONCAT_SIM = 1 /* the paper's method: n-D rigid-body springs (Bosch 2020) + collision resolution */
} fs_concat_method;

/* What a solve that ran found (errors, bad input and memory, are the fs_status it returns). */
typedef enum fs_concat_outcome {
    FS_CONCAT_OK = 0,
    FS_CONCAT_IMPOSSIBLE, /* links cannot close even ignoring collisions (Fig. 20b), or, proven before
                               any attempt, the gluing makes one polytope meet itself at two points */
    FS_CONCAT_FAILED      /* iteration / dimension / joint limits reached */
} fs_concat_outcome;

typedef void (*fs_concat_log_fn)(void *user, const char *line);

/* A place that cuts keep away from (fs_concat_solve_by_cuts; a guide's walk, read by `foldspace
 * concat` from the level's game file): a segment of a room's local coordinates and a clearance. */
typedef struct fs_concat_keepout {
    char room[64];     /* the polytope's name; its pieces (NAME_1, NAME_2_1, ...) keep its coordinates */
    double a[3], b[3]; /* the segment (a point when a = b) */
    double radius;     /* how far a cut plane must stay from it */
    char what[64];     /* who walks there, for messages */
} fs_concat_keepout;
/* The keep-outs, made when a cut is first needed (a walk is planned on a navigation graph, which
 * is not free): *out malloc'd (freed by the caller of the function), *n its count. */
typedef fs_status (*fs_concat_keepout_fn)(void *user, fs_concat_keepout **out, int *n, fs_error *err);

/* Zero-initialised options are the defaults. */
typedef struct fs_concat_options {
    uint64_t seed;
    int dim_start; /* 0: m + 1 */
    int dim_max;   /* 0: m + 2 (the paper's largest but Fig. 20a; Whitney: 2m always suffices) */
    fs_concat_method method;
    int restarts;                /* attempts per dimension; 0: 8 */
    int max_iters;               /* LM iterations / SF+CR rounds per attempt; 0: method default */
    double link_tol;             /* largest residual link, relative to the scale; 0: 1e-6 */
    double thickness;            /* extrusion (Section 5.4) = clearance, relative to the scale; 0: 2e-3 */
    int max_joints;              /* 0: 16; -1: no joints */
    bool record_history;         /* fill hist_* (Fig. 15) for the attempt returned (after pruning), or the last */
    bool keep_joints;            /* skip pruning: by default, after a success each joint is taken out in turn
                               and kept only if the rest no longer concatenates (Section 7.4) */
    bool skip_consistency_check; /* do not minimise the links alone before giving up (fs_concat_solve_by_cuts
                                      sets it for cut worlds: the uncut one passed that check) */
    double pen_tol;              /* largest accepted thick penetration, relative to the thickness; 0: 0.02 */
    double contact_weight;       /* weight of the contact penalty against the link energy (LM); 0: 100 */
    fs_concat_log_fn log;
    void *log_user;
    /* places cuts keep away from (guides' walks); where none is clear of them a cut may cross
     * them, and the log says so. Either given, or made by keepout_fn when first needed. */
    const fs_concat_keepout *keepout;
    int nkeepout;
    fs_concat_keepout_fn keepout_fn;
    void *keepout_user;
} fs_concat_options;

typedef struct fs_concat_joint {
    int door;           /* the replaced door */
    int a, b;           /* the bodies it joined */
    int body;           /* the new joint body */
    int door_a, door_b; /* the two new doors (joint-a, joint-b) */
    double thickness;   /* absolute, local units */
    char name[64];
    char reason[320];
} fs_concat_joint;

typedef struct fs_concat_result {
    fs_concat_outcome outcome;
    char message[512];
    int n;          /* final embedding dimension */
    int nbodies;    /* including joints */
    fs_vec *origin; /* per body: R^n image of local 0 */
    fs_mat *frame;  /* per body: n x n rotation; columns 0..m-1 tangents, m.. normals */
    int njoints;
    fs_concat_joint *joints;
    int attempts, iterations; /* over the whole run */
    int dims_tried;           /* how many embedding dimensions were entered */
    double max_link;          /* absolute */
    double max_pen;           /* absolute depth of the thickened bodies, 0 = none */
    double scale;             /* the length the relative tolerances refer to */
    double wall_s;
    double cpu_s; /* process CPU time of the solve (wall time is noisy on a shared machine) */
    int nhist;
    double *hist_dist, *hist_pen; /* Fig. 15 curves (absolute) */
} fs_concat_result;

/* Solve; may add joint bodies and doors to p. Errors: bad input (empty problem, dimension range),
 * memory. Otherwise FS_OK and the outcome in res->outcome, explained in res->message. */
fs_status fs_concat_solve(fs_concat_problem *p, const fs_concat_options *opt, fs_concat_result *res, fs_error *err);
void fs_concat_result_free(fs_concat_result *res);
const char *fs_concat_outcome_name(fs_concat_outcome s);

/* Checks of a given set of poses (also used by the solver): largest link, largest penetration of
 * the thickened bodies (neighbours measured away from their shared facet), smallest hinge angle
 * in degrees. thickness is absolute. */
fs_status fs_concat_measure(const fs_concat_problem *p, int n, const fs_vec *origin, const fs_mat *frame,
                            double thickness, double *max_link, double *max_pen, double *min_hinge_deg, fs_error *err);

/* Signed distance between conv(A) and conv(B) in R^n: -distance when apart, +penetration depth
 * when they overlap (GJK; depth from the hull of the Minkowski difference, qhull). u: unit
 * direction with phi = u.(wa - wb) (moving A by -phi u separates them); wa, wb witness points
 * (concat_collide.c). */
double fs_concat_signed_dist(int n, int na, const fs_vec *a, int nb, const fs_vec *b,
                             fs_vec *u, fs_vec *wa, fs_vec *wb);

/* ---- n-D rigid body (Bosch 2020), exposed for tests ---- */
typedef struct fs_concat_body_state {
    int n;
    double mass;
    fs_vec x, v; /* centre of mass and its velocity */
    fs_mat R;    /* orientation, SO(n) */
    fs_mat L;    /* angular momentum bivector (world frame, antisymmetric) */
    fs_mat Vb;
    fs_vec s; /* body-frame second moment S = Vb diag(s) Vb^T */
} fs_concat_body_state;

/* Body from local points r_i (offsets from the centre of mass, n each, zero normal components)
 * with equal point masses, extruded by `thickness` along the normals (Section 5.4). */
void fs_concat_body_init(fs_concat_body_state *b, int n, int m, int count, const fs_vec *r, double mass,
                         double thickness);
fs_mat fs_concat_body_omega(const fs_concat_body_state *b); /* world angular velocity */
double fs_concat_body_kinetic(const fs_concat_body_state *b);
/* One fixed step: apply force F and torque bivector T (world), damping rate c, step dt. */
void fs_concat_body_step(fs_concat_body_state *b, fs_vec force, const fs_mat *torque, double damping, double dt);
/* Torque bivector of force f applied at world offset q from the centre: f q^T - q f^T. */
fs_mat fs_concat_torque(int n, fs_vec q, fs_vec f);

#ifdef FS_CONCAT_HAS_WORLD
#include "fs_world.h"
/* The problem of a world: one body per polytope (same indices), one door per door pair. */
fs_status fs_concat_problem_from_world(const fs_world *w, fs_concat_problem **out, fs_error *err);
/* A new finalized world: w's contents, the joints of p as polytopes "joint_A_B_k" with their doors
 * (replacing the doors they split), and the poses of res. */
fs_status fs_concat_apply_to_world(const fs_world *w, const fs_concat_problem *p, const fs_concat_result *res,
                                   fs_world **out, fs_error *err);
/* Consistency of poses with the intrinsic gluing (docs/math.md, "the gluing map"): per directed door
 * the linear part of xform against E_B^T Rot E_A (Rot: the rotation taking a's outward facet
 * normal to b's inward one in R^n), and the link residual. Returns the largest of each. */
void fs_concat_check_world(const fs_world *w, double *max_rot_err, double *max_link);
/* The same manifold with box `poly` cut into npieces slabs across its local axis `axis`, glued
 * back by whole faces (concat_split.c). The pieces keep the box's local coordinates (named
 * NAME_1..NAME_k); cuts sit near the equal division, moved off objects, lights, the camera and door
 * patches. Poses are dropped. */
fs_status fs_concat_split_box(const fs_world *w, int poly, int axis, int npieces, fs_world **out, fs_error *err);
/* While some box of w meets itself (two of its points glued to one point of the manifold, which
 * no rigid placement allows), cut it in 3 across the axis between those points, at most max_splits
 * times. *out: the cut world, or NULL when nothing needed cutting; log: what was cut and why. */
/* The number of box axes across which some box of w is glued to itself (3 for a 3-torus room).
 * Each such axis closes a circle of the manifold, and the product embedding of those circles (a
 * polygon each) needs one dimension beyond m per circle: the search for a world cut by
 * fs_concat_split_self_meeting starts at m + this when it is more than 1. */
int fs_concat_self_glued_axes(const fs_world *w);
fs_status fs_concat_split_self_meeting(const fs_world *w, int max_splits, fs_world **out, int *nsplits,
                                       char *log, size_t log_size, fs_error *err);
/* The same manifold with polytope `poly` (m = 3, any convex polytope) cut by the plane
 * normal.x = offset (poly's local coordinates) into NAME_1 (normal.x <= offset, index poly) and
 * NAME_2 (index poly + 1), glued back by the identity on the whole cut face (concat_cut.c). Door
 * patches the plane crosses are cut with it; objects, lights and the camera go to the piece that
 * holds them (an object the plane crosses is an error); every facet keeps its parent's texture
 * frame. Poses are dropped. */
fs_status fs_concat_cut_plane(const fs_world *w, int poly, const double normal[3], double offset, fs_world **out,
                              fs_error *err);
/* The planner of oblique cuts (concat_cut.c): develops the rooms along a spanning tree of the door
 * graph; for the first loop whose holonomy is a translation t oblique to one of its rooms' axes
 * (a flat cylinder that box cuts cannot fold), cuts every room of the loop by 3 to 6 planes normal
 * to t (every arc < 45% of |t|), clear of objects, lights, the camera, where possible door patches,
 * and of the stretch between a door's patch and the facet's points that the gluing makes a third
 * room share. Each candidate set of planes is cut and its fold measured: the loop's cylinder folded
 * along the cuts into a convex polygon in R^4, an explicit embedding. *out: the cut world of the
 * first set whose fold passes the solver's tolerances (opt, NULL: defaults), else of the first set,
 * or NULL when there is no such loop or no clear place; fold: its poses (n = 4), outcome OK when
 * they passed, message and measures (freed with fs_concat_result_free); *ncuts: planes applied to
 * rooms; log: the loop, its holonomy and the cuts. */
fs_status fs_concat_plan_loop_cuts(const fs_world *w, const fs_concat_options *opt, fs_world **out, int *ncuts,
                                   fs_concat_result *fold, char *log, size_t log_size, fs_error *err);
/* The loops of w's door graph (m = 3): one per door pair outside a breadth-first spanning tree
 * (rooms glued to themselves left out), with the holonomy of going round it, chart coordinates
 * of the tree's root: x -> R x + t. det: +1, or -1 for a loop that reverses orientation (then
 * angle and axis are those of -R); angle_deg in [0, 180] about axis; t_along: t's part along the
 * axis (a screw when not 0); axis_point: a point of the axis line of a pure rotation;
 * axis_meets_rooms: that line meets a room of the loop (a cone singularity along it). Writes at
 * most max; returns how many loops there are (-1: out of memory). */
typedef struct fs_concat_loop {
    int door; /* the door that closes it (w's index) */
    int nrooms;
    double det, angle_deg, axis[3], axis_point[3], t[3], t_along;
    bool axis_meets_rooms;
} fs_concat_loop;
int fs_concat_loops(const fs_world *w, fs_concat_loop *out, int max);
/* Cut, do not add (the default of `foldspace concat`): solve w with no joints; when that fails
 * (and the links are not inconsistent), cut one box that a designed loop passes through (doors on
 * both of its facets across an axis) into 2, then 3 slabs across that axis (fs_concat_split_box:
 * the same manifold) and solve again, for each such box and axis in turn (max_cuts: most cut
 * worlds tried, 0 = all). *cut_out: the cut world that concatenated, or NULL (then *p_out is w's
 * problem); *p_out: the problem that was solved (caller destroys both); res: the solve, with
 * attempts, iterations and wall time summed over the tries; log: what was cut and why. Returns an
 * error only for bad input or memory; the outcome is res->outcome. */
fs_status fs_concat_solve_by_cuts(const fs_world *w, const fs_concat_options *opt, int max_cuts, fs_world **cut_out,
                                  fs_concat_problem **p_out, fs_concat_result *res, char *log, size_t log_size,
                                  fs_error *err);
#endif

#endif
