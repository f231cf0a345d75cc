/* nav_local.h - private helpers shared by the nav module's files (3-vector arithmetic on double[3],
 * applying an affine 4x4 isometry). Not part of the public API. */
#ifndef NAV_LOCAL_H
#define NAV_LOCAL_H

#include <math.h>
#include <string.h>

#include "fs_nav.h"

static inline double nav__dot(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
static inline void nav__copy(double o[3], const double a[3]) { o[0] = a[0]; o[1] = a[1]; o[2] = a[2]; }
static inline void nav__set(double o[3], double x, double y, double z) { o[0] = x; o[1] = y; o[2] = z; }
static inline void nav__sub(const double a[3], const double b[3], double o[3]) { o[0] = a[0] - b[0]; o[1] = a[1] - b[1]; o[2] = a[2] - b[2]; }
static inline void nav__add(const double a[3], const double b[3], double o[3]) { o[0] = a[0] + b[0]; o[1] = a[1] + b[1]; o[2] = a[2] + b[2]; }
static inline void nav__mad(const double a[3], const double b[3], double s, double o[3]) { o[0] = a[0] + s * b[0]; o[1] = a[1] + s * b[1]; o[2] = a[2] + s * b[2]; }
static inline void nav__scale(double a[3], double s) { a[0] *= s; a[1] *= s; a[2] *= s; }
static inline double nav__len(const double a[3]) { return sqrt(nav__dot(a, a)); }
static inline double nav__dist(const double a[3], const double b[3]) { double d[3]; nav__sub(a, b, d); return nav__len(d); }
static inline void nav__cross(const double a[3], const double b[3], double o[3])
{
    double r[3] = { a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0] };
    nav__copy(o, r);
}
static inline double nav__normalize(double a[3])
{
    double l = nav__len(a);
    if (l > 0) nav__scale(a, 1.0 / l);
    return l;
}
/* x' = M x + t (points) and x' = M x (directions) for a row-major homogeneous 4x4 isometry. */
static inline void nav__xpoint(const double m[4][4], const double x[3], double o[3])
{
    double r[3];
    for (int i = 0; i < 3; i++) r[i] = m[i][0] * x[0] + m[i][1] * x[1] + m[i][2] * x[2] + m[i][3];
    nav__copy(o, r);
}
static inline void nav__xdir(const double m[4][4], const double x[3], double o[3])
{
    double r[3];
    for (int i = 0; i < 3; i++) r[i] = m[i][0] * x[0] + m[i][1] * x[1] + m[i][2] * x[2];
    nav__copy(o, r);
}
static inline void nav__xident(double m[4][4])
{
    memset(m, 0, sizeof(double) * 16);
    for (int i = 0; i < 4; i++) m[i][i] = 1.0;
}
/* c = a * b (apply b first). */
static inline void nav__xmul(const double a[4][4], const double b[4][4], double c[4][4])
{
    double r[4][4];
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            double s = 0;
            for (int k = 0; k < 4; k++) s += a[i][k] * b[k][j];
            r[i][j] = s;
        }
    memcpy(c, r, sizeof r);
}
/* The slide move of one substep (nav_move.c): trace the sphere, stop short, clip the rest of the
 * move and the velocity against the planes touched. */
void nav__slide_move(const fs_nav_world_if *wi, int room, double radius, double pos[3], double vel[3], const double step[3]);
#endif
