/* light_local.h - private helpers of the light module: 3-vectors, ray-object hits, the generic
 * walker of docs/shading.md. Not part of the public API. */
#ifndef LIGHT_LOCAL_H
#define LIGHT_LOCAL_H

#include <math.h>
#include <stdbool.h>

#include "fs_light.h"

/* The tolerances of docs/shading.md: object hits need t > 1e-6, door patches are tested at 1e-6. */
#define LIGHT_T_MIN      1e-6
#define LIGHT_DOOR_TOL   1e-6
#define LIGHT_PI         3.14159265358979323846

static inline double l3dot(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
static inline void l3sub(const double a[3], const double b[3], double o[3]) { o[0] = a[0] - b[0]; o[1] = a[1] - b[1]; o[2] = a[2] - b[2]; }
static inline void l3add(const double a[3], const double b[3], double o[3]) { o[0] = a[0] + b[0]; o[1] = a[1] + b[1]; o[2] = a[2] + b[2]; }
static inline void l3mad(const double a[3], const double b[3], double s, double o[3]) { o[0] = a[0] + s * b[0]; o[1] = a[1] + s * b[1]; o[2] = a[2] + s * b[2]; }
static inline void l3scale(const double a[3], double s, double o[3]) { o[0] = a[0] * s; o[1] = a[1] * s; o[2] = a[2] * s; }
static inline void l3copy(double o[3], const double a[3]) { o[0] = a[0]; o[1] = a[1]; o[2] = a[2]; }
static inline double l3len(const double a[3]) { return sqrt(l3dot(a, a)); }
static inline double l3dist(const double a[3], const double b[3]) { double d[3]; l3sub(a, b, d); return l3len(d); }
static inline void l3cross(const double a[3], const double b[3], double o[3])
{
    double r[3] = { a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0] };
    l3copy(o, r);
}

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
