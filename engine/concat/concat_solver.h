/* concat_solver.h - the state of one solve in one dimension, shared by the solver's sources (not
 * public). The solve is split by concern:
 *   concat_contact.c  the solver context, the contact set of the thickened bodies and the cost;
 *   concat_attempt.c  one attempt from given poses: Levenberg-Marquardt (Jacobians, normal
 *                     equations, the rotation retraction) or the paper's springs + collision
 *                     resolution, and random initial poses;
 *   concat_joint.c    joint polytopes (5.2): which door gets one, building it, and pruning the
 *                     joints that turn out not to be needed (7.4);
 *   concat_solve.c    the driver: dimensions, restarts, the link-only consistency check, results. */
#ifndef CONCAT_SOLVER_H
#define CONCAT_SOLVER_H

#include "concat_internal.h"

/* ---- named constants (each is a choice of the method, not a tolerance of the caller) ---- */
/* Neighbours (bodies sharing a door) are measured on copies shrunk by this fraction about their
 * centroids, so the shared facet does not count as contact. */
#define CC_NEIGHBOUR_SHRINK 0.05
/* Bodies meeting by construction (concat_touch.c) are cut this fraction of their width clear of the
 * shared points before their contact is measured. */
#define CC_TOUCH_CLEAR 0.02
/* Option defaults (fs_concat_options: 0 selects these). */
#define CC_DEFAULT_RESTARTS 8
#define CC_DEFAULT_MAX_JOINTS 16
#define CC_DEFAULT_LM_ITERS 400       /* LM iterations per attempt */
#define CC_DEFAULT_SIM_ROUNDS 20      /* spring + collision-resolution rounds per attempt */
#define CC_DEFAULT_LINK_TOL 1e-6      /* relative to the scale */
#define CC_DEFAULT_THICKNESS 2e-3     /* relative to the scale */
#define CC_DEFAULT_PEN_TOL 0.02       /* largest accepted thick penetration, relative to the thickness */
#define CC_DEFAULT_CONTACT_WEIGHT 100 /* weight of the contact penalty against the link energy */
/* Levenberg-Marquardt schedule: initial damping, the most damped solves per iteration, the factors
 * on success / failure, the smallest damping, and the stall test (relative decrease below
 * CC_LM_STALL_DECREASE for more than CC_LM_STALL_ITERS iterations ends the attempt). */
#define CC_LM_LAMBDA0 1e-3
#define CC_LM_MAX_TRIES 12
#define CC_LM_LAMBDA_DOWN 3
#define CC_LM_LAMBDA_UP 6
#define CC_LM_LAMBDA_MIN 1e-12
#define CC_LM_LAMBDA_SINGULAR 10 /* damping factor when the damped system is not positive definite */
#define CC_LM_STALL_DECREASE 1e-5
#define CC_LM_STALL_ITERS 10
/* Early end of a jammed attempt (with contacts): after CC_LM_ABANDON_AFTER iterations, while the
 * largest link is above CC_LM_ABANDON_ABOVE x the link tolerance and has not fallen below
 * CC_LM_ABANDON_FACTOR x its value CC_LM_ABANDON_WINDOW iterations earlier. */
#define CC_LM_ABANDON_AFTER 60
#define CC_LM_ABANDON_WINDOW 20
#define CC_LM_ABANDON_ABOVE 1000
#define CC_LM_ABANDON_FACTOR 0.5
/* The link-only consistency check (Fig. 20b): attempts per restart and LM iterations per attempt. */
#define CC_CONSISTENCY_ATTEMPTS_PER_RESTART 2
#define CC_CONSISTENCY_ITERS 1000
/* The first attempt of each dimension starts from the door graph's spectral layout
 * (cc_layout_poses) for problems up to this many bodies (a dense Jacobi eigensolve), jittered by
 * this fraction of the scale in position and this many radians (per rotation plane) in angle. */
#define CC_LAYOUT_MAX_BODIES 256
#define CC_LAYOUT_JITTER 0.02
#define CC_LAYOUT_JITTER_ANGLE 0.05
/* Pruning re-solves: LM iterations per attempt. */
#define CC_PRUNE_ITERS 400
/* A joint's length: the mean gap of its door in the best attempt clamped to [min, max] x scale. */
#define CC_JOINT_MIN_LENGTH 0.25
#define CC_JOINT_MAX_LENGTH 1.0
/* The paper's minimiser (--method sim): spring constant, damping rate, time step, the most steps
 * of one settling phase, how often it tests for rest, the kinetic energy (relative to scale^2)
 * counted as rest, the most collision-resolution sweeps, and the extra push (x thickness) that
 * resolution adds beyond the depth. */
#define CC_SIM_SPRING 1.0
#define CC_SIM_DAMPING 2.0
#define CC_SIM_DT 0.02
#define CC_SIM_MAX_STEPS 20000
#define CC_SIM_CHECK_EVERY 25
#define CC_SIM_REST_KINETIC 1e-14
#define CC_SIM_MAX_SWEEPS 200
#define CC_SIM_PUSH_EXTRA 0.1

/* The resolved options of one solve (absolute lengths, defaults filled in). */
typedef struct cc_params {
    double scale;          /* the length relative tolerances refer to */
    double thickness;      /* extrusion = clearance (Section 5.4) */
    double link_tol;       /* largest accepted residual link */
    double pen_tol;        /* largest accepted thick penetration */
    double contact_weight; /* weight of the contact penalty */
} cc_params;

/* Bodies that meet by construction (concat_touch.c), each cut clear of the shared points. */
typedef struct cc_touch_cut {
    int count_i, count_j;
    fs_vec verts_i[FS_CONCAT_MAX_VERTS], verts_j[FS_CONCAT_MAX_VERTS]; /* offsets from the centroid */
} cc_touch_cut;

/* A penetrating pair of thick bodies: depth > 0 along direction dir (from body_j to body_i), with
 * witness points at the given offsets from the two centroids. */
typedef struct cc_contact {
    int body_i, body_j;
    double depth;
    fs_vec dir, offset_i, offset_j;
} cc_contact;

typedef struct cc_solver {
    const fs_concat_problem *problem;
    int m, n; /* body dimension and embedding dimension (the paper's m and n) */
    int nbodies;
    int nparams; /* per body: n translations + nrot rotation generators */
    int nrot;    /* body-frame generators E_ab, a < m, b > a */
    int rot_a[64], rot_b[64];
    cc_params par;
    bool contacts_on; /* false: the link energy alone (consistency check) */
    cc_link *links;
    int nlinks;
    unsigned char *neighbours; /* nbodies^2: the pair shares a door */
    int *touch_of;             /* nbodies^2: index into touch_cuts, -1 for none */
    cc_touch_cut *touch_cuts;
    int ntouch;
    fs_vec *cut_world;                  /* scratch: world vertices of the two cut bodies of a pair */
    fs_vec *local_verts;                /* nbodies * MAX_VERTS offsets from the centroid */
    fs_vec *world_verts, *shrunk_verts; /* posed vertices, whole and shrunk for neighbours */
    cc_contact *contacts;
    int ncontacts, cap_contacts;
    bool out_of_memory; /* a contact could not be stored: the attempt is abandoned */
    /* normal equations (dense storage, body order; only the blocks of written are nonzero) */
    double *normal, *gradient, *step;
    unsigned char *written;                                                                         /* blocks of the normal matrix written by the last build */
    cc_env envelope;                                                                                /* the envelope solver (concat_sparse.c) */
    double (*jac_a)[FS_NMAX * FS_NMAX], (*jac_b)[FS_NMAX * FS_NMAX], (*jac_tmp)[FS_NMAX * FS_NMAX]; /* FS_NMAX rows each */
    /* Fig. 15 history of the current attempt */
    bool record;
    int nhist, cap_hist;
    double *hist_dist, *hist_pen;
} cc_solver;

/* concat_contact.c */
bool cc_solver_init(cc_solver *c, const fs_concat_problem *p, int n, const cc_params *par);
void cc_solver_free(cc_solver *c);
fs_vec cc_pad(int m, const double *x, const double *c);
fs_vec cc_link_residual(const cc_solver *c, const cc_pose *ps, const cc_link *l);
/* The contact set at ps (c->contacts); false when it could not be stored (out of memory). */
bool cc_find_contacts(cc_solver *c, const cc_pose *ps, double *max_pen, double *sum_pen);
/* E = 1/2 sum |link|^2 + weight/2 sum depth^2 (contacts when contacts_on). */
double cc_eval_cost(cc_solver *c, const cc_pose *ps, double *max_link, double *max_pen);

/* concat_attempt.c */
typedef enum cc_attempt_end { CC_ATTEMPT_FAILED = 0,
                              CC_ATTEMPT_CONVERGED,
                              CC_ATTEMPT_NOMEM } cc_attempt_end;
cc_attempt_end cc_attempt_lm(cc_solver *c, cc_pose *ps, int max_iters, double *cost_out, int *iters);
cc_attempt_end cc_attempt_sim(cc_solver *c, cc_pose *ps, int rounds, double *cost_out, int *iters);
void cc_random_poses(const cc_solver *c, uint64_t *rs, cc_pose *ps);
/* Poses from the spectral layout of the door graph (the first attempt of each dimension); false
 * when the problem is too large for it or memory ran out (then random poses are used). */
bool cc_layout_poses(const cc_solver *c, uint64_t *rs, cc_pose *ps);
/* Poses of the hinged development (the second attempt of each dimension): the bodies developed
 * along a spanning tree of the door graph, each turned about its door's plane into the normal
 * directions; false when n = m or a door map is degenerate (concat_attempt.c). */
bool cc_hinge_poses(const cc_solver *c, cc_pose *ps);
uint64_t cc_rng_next(uint64_t *s);

/* concat_joint.c */
/* The door whose links stayed longest at poses best (no joint on a joint): -1 when none is left. */
int cc_worst_door(const cc_solver *c, const cc_pose *best, double *max_len, double *mean_len);
/* Joint polytope (5.2) for door extruded by length t; the door is marked replaced. Body index in *body. */
fs_status cc_make_joint(fs_concat_problem *p, int door, double t, const char *name, int *body, fs_error *err);
/* After a success: each joint taken out in turn, newest first, and dropped if the rest still
 * concatenates. *ps: the poses (replaced by the pruned solve's); res: joints, n, counts. */
fs_status cc_prune_joints(fs_concat_problem *p, cc_pose **ps, int n, int nmax, const cc_params *par, int restarts,
                          uint64_t seed, const fs_concat_options *opt, fs_concat_result *res, int *pruned, fs_error *err);
void cc_log(const fs_concat_options *o, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

#endif
