/* fs_vec3.h - the small fixed-size helpers every subsystem uses on plain arrays: 3-vectors as
 * double[3] (local coordinates of a polytope) and rigid affine maps as row-major homogeneous 4x4
 * matrices (x' = M x + t, like fs_door.xform). Header only (static inline), no dependencies but
 * libm. Every output may alias an input. The n-D linear algebra is engine/math (fs_math.h); these
 * are the 3-D special case written once, so that the world model, the light builder, navigation
 * and the GPU packing all do the same arithmetic in the same order. */
#ifndef FS_VEC3_H
#define FS_VEC3_H

#include <math.h>
#include <stdbool.h>
#include <string.h>

static inline double fs_v3_dot(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
static inline void fs_v3_copy(double o[3], const double a[3])
{
    o[0] = a[0];
    o[1] = a[1];
    o[2] = a[2];
}
static inline void fs_v3_set(double o[3], double x, double y, double z)
{
    o[0] = x;
    o[1] = y;
    o[2] = z;
}
/* o = a - b, o = a + b, o = a + s b, o = s a */
static inline void fs_v3_sub(const double a[3], const double b[3], double o[3])
{
    o[0] = a[0] - b[0];
    o[1] = a[1] - b[1];
    o[2] = a[2] - b[2];
}
static inline void fs_v3_add(const double a[3], const double b[3], double o[3])
{
    o[0] = a[0] + b[0];
    o[1] = a[1] + b[1];
    o[2] = a[2] + b[2];
}
static inline void fs_v3_mad(const double a[3], const double b[3], double s, double o[3])
{
    o[0] = a[0] + s * b[0];
    o[1] = a[1] + s * b[1];
    o[2] = a[2] + s * b[2];
}
static inline void fs_v3_scale(const double a[3], double s, double o[3])
{
    o[0] = a[0] * s;
    o[1] = a[1] * s;
    o[2] = a[2] * s;
}
static inline double fs_v3_len(const double a[3]) { return sqrt(fs_v3_dot(a, a)); }
static inline double fs_v3_dist(const double a[3], const double b[3])
{
    double d[3];
    fs_v3_sub(a, b, d);
    return fs_v3_len(d);
}
static inline bool fs_v3_finite(const double a[3]) { return isfinite(a[0]) && isfinite(a[1]) && isfinite(a[2]); }
/* o = a x b */
static inline void fs_v3_cross(const double a[3], const double b[3], double o[3])
{
    double x = a[1] * b[2] - a[2] * b[1], y = a[2] * b[0] - a[0] * b[2], z = a[0] * b[1] - a[1] * b[0];
    o[0] = x;
    o[1] = y;
    o[2] = z;
}
/* a /= |a| when |a| > 0; returns |a|. */
static inline double fs_v3_normalize(double a[3])
{
    double l = fs_v3_len(a);
    if (l > 0) fs_v3_scale(a, 1.0 / l, a);
    return l;
}
/* The dot product of the first n components (n = m, the manifold dimension, for code that serves
 * m = 1, 2, 3 alike). */
static inline double fs_dot_n(int n, const double *a, const double *b)
{
    double s = 0;
    for (int k = 0; k < n; k++) s += a[k] * b[k];
    return s;
}

/* ---- rigid affine maps, row-major homogeneous 4x4 ---- */
static inline void fs_m4_identity(double m[4][4])
{
    memset(m, 0, sizeof(double) * 16);
    for (int i = 0; i < 4; i++) m[i][i] = 1.0;
}
/* c = a b (b applied first) */
static inline void fs_m4_mul(const double a[4][4], const double b[4][4], double c[4][4])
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
/* o = M x + t (a point) */
static inline void fs_m4_point(const double m[4][4], const double x[3], double o[3])
{
    double r[3];
    for (int i = 0; i < 3; i++) r[i] = m[i][0] * x[0] + m[i][1] * x[1] + m[i][2] * x[2] + m[i][3];
    fs_v3_copy(o, r);
}
/* o = M x (a direction) */
static inline void fs_m4_dir(const double m[4][4], const double x[3], double o[3])
{
    double r[3];
    for (int i = 0; i < 3; i++) r[i] = m[i][0] * x[0] + m[i][1] * x[1] + m[i][2] * x[2];
    fs_v3_copy(o, r);
}

#endif
