/* light_local.h - private helpers of the light module: ray-object hits, the generic walker of
 * docs/shading.md (3-vectors and 4x4 maps: engine/base/fs_vec3.h). Not part of the public API. */
#ifndef LIGHT_LOCAL_H
#define LIGHT_LOCAL_H

#include <math.h>
#include <stdbool.h>

#include "fs_light.h"
#include "fs_vec3.h"

/* The tolerances of docs/shading.md: object hits need t > 1e-6, door patches are tested at 1e-6. */
#define LIGHT_T_MIN 1e-6
#define LIGHT_DOOR_TOL 1e-6
#define LIGHT_PI 3.14159265358979323846

/* Nearest object of polytope `poly` hit by x + t d with tmin < t < tmax; returns the object index
 * (into world->objects) or -1, and writes *t. m = 2 ignores z (objects are 2-D slices). */
int light__nearest_object(const fs_world *w, int poly, const double x[3], const double d[3], double tmin, double tmax,
                          double *t);

/* The one walk of a segment through doors in the intrinsic model (docs/shading.md "Walking"): the
 * light rays of the sampled builder, the generic walker of the visibility check, the shadow ray of a
 * path and the agreement report's margin all step with it. State of the walk: the point x moving
 * along d in polytope poly, entered through facet skip (-1: none). */
typedef struct light_seg {
    int poly, skip;
    double x[3], d[3];
    double left;       /* length still to go (the segment's length minus what was walked) */
    double travelled;  /* length walked so far */
    int crossings;     /* doors crossed so far */
    int cut_crossings; /* of which cut faces (fs_door.cut), which no budget counts */
} light_seg;
/* Called once per polytope with its exit: facet f at distance te (f = -1: none found) and the exit
 * point xe (valid when f >= 0). Returns the door to cross there (one of facet f's), or < 0 to stop. */
typedef int (*light_seg_visit)(void *user, const fs_world *w, const light_seg *s, int f, double te, const double xe[3]);
/* Walks x + t d from polytope poly (len: the segment's length, INFINITY for a ray), calling visit in
 * every polytope and crossing the door it returns: x and d are mapped by the door's isometry. */
void light__walk_segment(const fs_world *w, int poly, const double x[3], const double d[3], double len,
                         light_seg_visit visit, void *user);

/* Walk the segment x + t d, 0 < t <= len, from polytope poly with the rules of docs/shading.md
 * (objects stop it, walls stop it, doors map it). On success (it reaches t = len without hitting
 * anything) returns true with the final polytope and the doors crossed in order (up to max_doors;
 * *ndoors is the count). */
bool light__walk(const fs_world *w, int poly, const double x[3], const double d[3], double len, int max_crossings,
                 int *end_poly, int *doors, int max_doors, int *ndoors);

#endif
