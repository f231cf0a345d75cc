/* concat_internal.h - the problem representation shared by the concat sources (not public). */
#ifndef CONCAT_INTERNAL_H
#define CONCAT_INTERNAL_H

#include "fs_concat.h"

typedef struct cc_body {
    char name[64];
    int nv;
    double v[FS_CONCAT_MAX_VERTS][3]; /* local m-D */
    double c[3];                      /* vertex centroid, local */
    double radius;                    /* max |v - c| */
    bool is_joint;
    int world_poly; /* index in the source world, -1 for joints / none */
} cc_body;

typedef struct cc_door {
    int a, b;
    int np;
    double pa[FS_CONCAT_MAX_PATCH][3], pb[FS_CONCAT_MAX_PATCH][3];
    double na[3], nb[3]; /* outward facet normals, local (derived) */
    bool replaced;
    int world_door; /* a->b door in the source world, -1 for none */
    int wfa, wfb;   /* world facet indices on a and b (joints: 0 bottom, 1 top) */
    int joint_of;   /* for joint doors: the replaced door, else -1 */
} cc_door;

struct fs_concat_problem {
    int m;
    cc_body *b;
    int nb, capb;
    cc_door *d;
    int nd, capd;
};

/* A link: a point on body a (offset from its centroid, n-D, zero normal part) tied to one on b. */
typedef struct cc_link {
    int a, b, door;
    fs_vec ra, rb;
} cc_link;

/* Poses during a solve: p = centroid in R^n, R in SO(n). */
typedef struct cc_pose {
    fs_vec p;
    fs_mat R;
} cc_pose;

/* collision of two point sets (convex hulls), see fs_concat_signed_dist */
double cc_signed_dist(int n, int na, const fs_vec *a, int nb, const fs_vec *b, fs_vec *u, fs_vec *wa, fs_vec *wb);
/* As cc_signed_dist, but an overlap is measured by the smallest width over the candidate
 * directions (an upper bound of the depth; concat_collide.c says why that suffices). */
double cc_contact_dist(int n, int na, const fs_vec *a, int nb, const fs_vec *b, int ndirs, const fs_vec *dirs, fs_vec *u, fs_vec *wa,
                       fs_vec *wb);
double cc_gjk_dist(int n, int na, const fs_vec *a, int nb, const fs_vec *b);

/* Which bodies the gluing forces to share points of R^n (concat_touch.c): classes of points
 * that coincide in every concatenation, followed through the doors' facet maps. */
typedef struct cc_touch cc_touch;
cc_touch *cc_touch_create(const fs_concat_problem *p);
void cc_touch_destroy(cc_touch *t);
bool cc_touch_pair(const cc_touch *t, int i, int j); /* i and j meet by construction */
/* A body forced to meet itself at two distinct points (no rigid embedding): why, else NULL. */
const char *cc_touch_conflict(const cc_touch *t);
/* The body of that conflict and its two points (local); false when there is none. */
bool cc_touch_conflict_points(const cc_touch *t, int *body, double a[3], double b[3]);
/* The points of body i (local) that coincide with points of body j by construction. */
int cc_touch_shared(const cc_touch *t, int i, int j, double (*out)[3], int max);

/* The body minus the neighbourhood (rel times its width) of the shared points (count, 0 if none). */
int cc_clip_shared(int m, const cc_body *b, int ns, const double (*shared)[3], double rel, double (*out)[3], int max);

/* The LM normal equations solved in the envelope of a reverse Cuthill-McKee ordering of the
 * body graph (concat_sparse.c). */
typedef struct cc_env {
    int nb, P, N;
    int *perm, *pos;        /* position -> body, body -> position */
    int *first;             /* per scalar row (ordered): first column of its envelope */
    int *deg, *adj, *queue; /* scratch of the ordering */
    unsigned char *graph;   /* the graph the ordering was made for */
    bool ordered;
    double *A, *b; /* factor and right-hand side, ordered */
} cc_env;
bool cc_env_init(cc_env *s, int nb, int P);
void cc_env_free(cc_env *s);
void cc_env_order(cc_env *s, const unsigned char *graph);
bool cc_env_solve(cc_env *s, const double *H, const double *g, double lambda, double dmax, double *dx);

#ifdef FS_CONCAT_HAS_WORLD
/* Copies of a world's parts into a world being built (concat_world.c; used by concat_split.c):
 * polytope Q under name (NULL: Q's), with verts replacing its vertices (NULL: Q's own; a box stays
 * a box) and Q's facet lists and facet materials; object ob put into polytope poly. */
fs_status cc_world_start_like(const fs_world *w, fs_world **out, fs_error *err);
/* The end of building world o from w: w's render settings, then finalized; o is destroyed when
 * st (the building's status so far) or the finalize failed, else *out = o. Returns the status. */
fs_status cc_world_finish(fs_world *o, const fs_world *w, fs_status st, fs_world **out, fs_error *err);
fs_status cc_world_add_polytope_like(fs_world *o, const fs_polytope *Q, const char *name, const double (*verts)[3],
                                     int *idx, fs_error *err);
/* cc_world_add_polytope_like of w's polytope i, with its sky and its facets' texture frames (the
 * room, or a piece of it with the same facet lists: the room's local frame). */
fs_status cc_world_copy_polytope(fs_world *o, const fs_world *w, int i, const char *name, const double (*verts)[3],
                                 int *idx, fs_error *err);
/* The name of piece k (0-based) of room `room`: NAME_1, NAME_2, ... or NAME_cut1, ... when w has a
 * polytope named like that already. */
void cc_piece_name(const fs_world *w, const char *room, int k, char name[64]);
bool cc_box_extent(int m, const fs_polytope *P, double *lo, double *hi);
/* The part of a convex patch (np points in order) where the affine function with vertex values f
 * lies in [lo, hi] (Sutherland-Hodgman; concat_split.c); returns the count (0: nothing left). */
int cc_clip_patch(int np, const double (*pts)[3], const double *f, double lo, double hi, double (*out)[3]);
/* Measures the fold poses of a cut world (fs_concat_plan_loop_cuts) as the solver accepts a
 * candidate: fold->outcome OK (message, max_link, max_pen, scale) when its largest link and thick
 * penetration are within opt's tolerances (NULL: defaults) and no door is folded flat; *pp: the
 * cut world's problem (caller destroys). */
fs_status cc_fold_check(const fs_world *w, const fs_concat_options *opt, fs_concat_result *fold, fs_concat_problem **pp,
                        fs_error *err);
/* The ray budget of a cut world: the designed level's, base. Its cut faces are marked
 * (fs_door.cut) and no tracer counts them, so the budget reaches exactly as far as in the designed
 * level (`planes`, the most cuts made in one room, is no longer needed). */
void cc_cut_budget(fs_world *cut, int base, int planes);
/* Does a keep-out of opt (a guide's walk) come within its clearance of the plane n.x = off of
 * polytope poly (local coordinates; the keep-outs of the room it was cut from count)? The first
 * one that does in *which (may be NULL). */
bool cc_keepout_near(const fs_world *w, int poly, const fs_concat_options *opt, const double n[3], double off,
                     const fs_concat_keepout **which);
fs_status cc_world_add_object_like(fs_world *o, const fs_world *w, const fs_object *ob, int poly, fs_error *err);
#endif

#endif
