/* ref_local.h - private n-D scene data of the reference tracer (engine/ref only).
 * Everything a polytope owns is posed into R^n once, when the scene is built, so the walk never
 * touches local coordinates except to ask the world which door patch holds an exit point. */
#ifndef REF_LOCAL_H
#define REF_LOCAL_H

#include "fs_ref.h"

#define REF_PI 3.14159265358979323846

/* An (m-1)-simplex in R^n: a triangle (m = 3) or a segment (m = 2); e[i] = p_{i+1} - p0. nrm is the
 * unit surface normal inside the tangent space: eq. 7's cross product of the edges and the polytope's
 * n-m normals (n-1 vectors in all), i.e. orthogonal to the simplex and to every normal. */
typedef struct ref_simplex {
    fs_vec p0;
    fs_vec e[2];
    fs_vec nrm;
} ref_simplex;

typedef struct ref_facet {
    fs_vec out;    /* n-D outward unit normal: E_P * local normal */
    double offset; /* out . x = offset on the facet's hyperplane (within the affine hull) */
    int first_simplex, nsimplex;
} ref_facet;

typedef struct ref_object {
    fs_object_kind kind;
    fs_vec center; /* sphere centre, or the centre of a bounding sphere (box, mesh) */
    double radius; /* sphere radius, or the bounding radius */
    int first_simplex, nsimplex;
} ref_object;

typedef struct ref_poly {
    fs_vec origin;
    fs_vec tan[3];       /* m tangents (columns 0..m-1 of the pose frame) */
    fs_vec nrm[FS_NMAX]; /* k = n - m normals (columns m..n-1) */
    int nfacets;
    ref_facet facets[FS_MAX_FACETS];
} ref_poly;

typedef struct ref_door {
    fs_vec v1, v2; /* outward normal of the from-facet, inward normal of the to-facet (n-D) */
    fs_mat rot;    /* rotation taking v1 to v2, identity on the complement (docs/math.md) */
    bool folded;   /* v2 = -v1: the next polytope folds back onto this one (see ref_scene.c) */
    /* The door patch posed into R^n (for the shadow rays of light-ray paths, ref_light.c): its vertices
     * and, for m = 3, the unit in-facet normal of each edge (eq. 7's cross product of the edge, the
     * facet's outward normal and the polytope's n-m normals), all pointing to the same side. */
    int npatch;
    fs_vec patch[FS_MAX_PATCH_VERTS];
    fs_vec edge_nrm[FS_MAX_PATCH_VERTS];
} ref_door;

struct fs_ref_scene {
    const fs_world *w;
    int m, n, k;         /* k = n - m normals */
    ref_poly *polys;     /* w->npolytopes */
    ref_object *objects; /* w->nobjects, same order as the world's */
    fs_vec *lights;      /* w->nlights n-D positions, same order */
    ref_door *doors;     /* w->ndoors */
    ref_simplex *simplices;
    int nsimplices;
};

/* Per-walk counters (summed into fs_ref_stats by the renderer). */
typedef struct ref_counters {
    uint64_t eq4, lstsq, plane_fallbacks, shadow_rays, steps, crossings;
    double max_drift;
} ref_counters;

/* Eq. 4 on a stored simplex (tol on the barycentrics, tmin on gamma). Counts solves in c (may be NULL). */
bool ref_simplex_hit(const fs_ref_scene *s, const ref_poly *p, const ref_simplex *sx, fs_vec org, fs_vec dir,
                     double tol, double tmin, double *gamma, ref_counters *c);
/* Nearest object of polytope p hit by org + t dir with tmin < t < tmax; returns the world object index
 * or -1 and writes t and the unit n-D normal (not flipped). */
int ref_nearest_object(const fs_ref_scene *s, int p, fs_vec org, fs_vec dir, double tmin, double tmax,
                       double *t, fs_vec *normal, int *tri /* mesh: the triangle within the object, else -1 */,
                       ref_counters *c);
/* Any object of polytope p hit with tmin < t < tmax (shadow rays). */
bool ref_any_object(const fs_ref_scene *s, int p, fs_vec org, fs_vec dir, double tmin, double tmax,
                    ref_counters *c);
/* The exit facet of org + t dir from polytope pi (not `skip`) by eq. 4 on the facet simplices, or -1;
 * writes the distance. */
int ref_find_exit(const fs_ref_scene *s, int pi, fs_vec org, fs_vec dir, int skip, double *t_exit, ref_counters *c);
/* Is the n-D point x (on door d's facet) inside d's patch within tol (the patch test of
 * fs_world_door_at, done in R^n)? */
bool ref_in_patch(const fs_ref_scene *s, int d, fs_vec x, double tol);
/* Phong with light-ray paths (ref_light.c). */
void ref_shade_paths(const fs_ref_scene *s, const fs_light_paths *lp, const fs_ref_hit *hit, float rgb[3],
                     uint32_t *id, ref_counters *c);
fs_light_vis ref_shadow_path(const fs_ref_scene *s, const fs_light_paths *lp, int path, int poly, fs_vec q,
                             const fs_vec *nrm, fs_vec *light_nd, double *dist, ref_counters *c);
/* The walk itself; record: fill the path arrays of hit. */
void ref_walk(const fs_ref_scene *s, int poly, fs_vec org, fs_vec dir, int entry_facet, int max_crossings,
              double max_distance, bool record, fs_ref_hit *hit, ref_counters *c);

/* Small n-D helpers. */
fs_vec ref_project_point(const fs_ref_scene *s, int p, fs_vec x); /* onto the affine hull of p */
fs_vec ref_project_dir(const fs_ref_scene *s, int p, fs_vec v);   /* onto the tangent space of p */

#endif
