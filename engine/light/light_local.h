/* light_local.h - private helpers of the light module: ray-object hits, the generic walker of
 * docs/shading.md (3-vectors and 4x4 maps: engine/base/fs_vec3.h). Not part of the public API. */
#ifndef LIGHT_LOCAL_H
#define LIGHT_LOCAL_H

#include <math.h>
#include <stdbool.h>

#include "fs_light.h"
#include "fs_vec3.h"

/* The tolerances of docs/shading.md: object hits need t > 1e-6, door patches are tested at 1e-6. */
#define LIGHT_T_MIN      1e-6
#define LIGHT_DOOR_TOL   1e-6
#define LIGHT_PI         3.14159265358979323846

/* Nearest object of polytope `poly` hit by x + t d with tmin < t < tmax; returns the object index
 * (into world->objects) or -1, and writes *t. m = 2 ignores z (objects are 2-D slices). */
int light__nearest_object(const fs_world *w, int poly, const double x[3], const double d[3], double tmin, double tmax,
                          double *t);

/* Walk the segment x + t d, 0 < t <= len, from polytope poly with the rules of docs/shading.md
 * (objects stop it, walls stop it, doors map it). On success (it reaches t = len without hitting
 * anything) returns true with the final polytope and the doors crossed in order (up to max_doors;
 * *ndoors is the count). */
bool light__walk(const fs_world *w, int poly, const double x[3], const double d[3], double len, int max_crossings,
                 int *end_poly, int *doors, int max_doors, int *ndoors);

#endif
