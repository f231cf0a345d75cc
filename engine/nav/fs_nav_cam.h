/* fs_nav_cam.h - the free camera, intrinsic and its n-D shadow (paper Sections 3.2, 4.1, Appendix
 * A). Part of engine/nav: fs_nav.h includes every part, and its conventions hold here. */
#ifndef FS_NAV_CAM_H
#define FS_NAV_CAM_H

#include "fs_math.h"
#include "fs_world.h"

/* Intrinsic camera: polytope, local position and orthonormal basis {left, up, view} with
 * left = up x view (fs_camera_left). m = 2: up = +z, left = z x view. */
typedef struct fs_nav_cam {
    int poly;
    double pos[3], view[3], up[3], left[3];
    int crossings; /* doors crossed since init */
} fs_nav_cam;

/* The same camera in R^n from the poses (paper Sec. 3.2: "all operations are made in the embedding
 * space"). Basis vectors are n-D and lie in the tangent space of the current polytope. */
typedef struct fs_nav_cam_nd {
    int n, m, poly;
    fs_vec pos, view, up, left;
    int crossings;
} fs_nav_cam_nd;

void fs_nav_cam_init(fs_nav_cam *c, const fs_world *w, int poly, const double pos[3],
                     const double view[3], const double up[3]);
/* From the world's camera (w->camera). */
void fs_nav_cam_from_world(fs_nav_cam *c, const fs_world *w);
/* Mouse look (Fig. 3): view' = normalize(view + a left + b up), left' = normalize(up x view'),
 * up' = view' x left'. m = 2 ignores b. */
void fs_nav_cam_look(fs_nav_cam *c, int m, double a_left, double b_up);
/* Advance by a local displacement, crossing door patches with the doors' gluing isometries and
 * sliding along walls (the camera never leaves the manifold). Returns doors crossed. */
int fs_nav_cam_move(fs_nav_cam *c, const fs_world *w, const double delta[3]);
/* Velocity in camera terms (fwd along view, right = -left, up) -> local displacement * dt. */
void fs_nav_cam_velocity(const fs_nav_cam *c, double fwd, double right, double upv, double dt,
                         double out[3]);
/* As an fs_camera for the tracers. */
void fs_nav_cam_to_camera(const fs_nav_cam *c, double fov_deg, fs_camera *out);

/* n-D shadow. Needs w->has_poses; returns false otherwise. */
bool fs_nav_cam_nd_init(fs_nav_cam_nd *c, const fs_world *w, const fs_nav_cam *from);
/* Mouse look with eq. 7: left' = cross(up, view', normals...), up' = cross(view', left', normals...)
 * (the normals go last; with this order the result agrees with the local convention). */
void fs_nav_cam_nd_look(fs_nav_cam_nd *c, const fs_world *w, double a_left, double b_up);
/* Advance by an n-D displacement (in the tangent space); exits are found with the n-D facet planes
 * and crossings apply the rotation of docs/math.md (NOT eq. 5-6 as printed), after which position and
 * basis are projected onto the new polytope's flat and re-orthonormalized (Appendix A). */
int fs_nav_cam_nd_move(fs_nav_cam_nd *c, const fs_world *w, fs_vec delta);
fs_vec fs_nav_cam_nd_velocity(const fs_nav_cam_nd *c, double fwd, double right, double upv, double dt);
/* max |B^T B - I| of the basis, and the largest normal component of a basis vector. */
void fs_nav_cam_nd_errors(const fs_nav_cam_nd *c, const fs_world *w, double *orth_err, double *tangent_err);
/* Largest distance between the intrinsic camera's pose image and the n-D camera (position and
 * basis vectors); +INFINITY if they are in different polytopes. */
double fs_nav_cam_compare(const fs_world *w, const fs_nav_cam *a, const fs_nav_cam_nd *b);

#endif
