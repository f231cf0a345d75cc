/* ref_worlds.h - small worlds built with the builder API for the reference tracer's tests (no
 * content files), and a few n-D helpers. Header-only: each test is one translation unit. */
#ifndef REF_WORLDS_H
#define REF_WORLDS_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fs_ref.h"
#include "fs_test.h"

#define RW_PI 3.14159265358979323846

/* Report a failed builder call with its message and count it as a test failure. */
#define RW_CHECK_OK(st, e)                                         \
    do {                                                           \
        if ((st) != FS_OK) {                                       \
            fprintf(stderr, "%s:%d: %s: %s\n", __FILE__, __LINE__, \
                    fs_status_name(st), (e).msg);                  \
            fs_test_failures++;                                    \
        }                                                          \
    } while (0)

static inline int rw_material(fs_world *w, const char *name, float r, float g, float b)
{
    fs_material mt;
    memset(&mt, 0, sizeof mt);
    snprintf(mt.name, sizeof mt.name, "%s", name);
    mt.diffuse[0] = r;
    mt.diffuse[1] = g;
    mt.diffuse[2] = b;
    mt.specular[0] = mt.specular[1] = mt.specular[2] = 0.3f;
    mt.shininess = 16.0f;
    int idx = -1;
    fs_error e;
    fs_status st = fs_world_add_material(w, &mt, &idx, &e);
    RW_CHECK_OK(st, e);
    return idx;
}

static inline void rw_default_render(fs_world *w)
{
    w->render.max_crossings = 16;
    w->render.max_distance = 1000.0;
    w->render.background[0] = 0.1f;
    w->render.background[1] = 0.2f;
    w->render.background[2] = 0.3f;
    w->render.ambient[0] = w->render.ambient[1] = w->render.ambient[2] = 0.1f;
}

/* Set the whole camera (fs_world_create gives it defaults, e.g. view +x, that a partial set would mix in). */
static inline void rw_camera(fs_world *w, int poly, double px, double py, double pz, double vx, double vy, double vz,
                             double fov)
{
    w->camera.polytope = poly;
    w->camera.pos[0] = px;
    w->camera.pos[1] = py;
    w->camera.pos[2] = pz;
    w->camera.view[0] = vx;
    w->camera.view[1] = vy;
    w->camera.view[2] = vz;
    w->camera.up[0] = 0;
    w->camera.up[1] = 0;
    w->camera.up[2] = 1;
    w->camera.fov_deg = fov;
}

/* Pose with the tangents given as axis indices of R^n (axis[j] = the R^n axis of local axis j),
 * origin given (or NULL = 0). Normals are completed by the world. */
static inline void rw_pose_axes(fs_world *w, int poly, int n, const int *axis, const double *origin)
{
    double org[FS_NMAX] = { 0 }, tan[3 * FS_NMAX] = { 0 };
    if (origin) memcpy(org, origin, sizeof(double) * (size_t)n);
    for (int j = 0; j < w->m; j++) tan[j * n + axis[j]] = 1.0;
    fs_error e;
    fs_status st = fs_world_set_pose(w, poly, n, org, tan, NULL, &e);
    RW_CHECK_OK(st, e);
}

/* A random rotation of R^n (Gram-Schmidt of random vectors, det forced +1). */
static inline fs_mat rw_random_rotation(int n, unsigned long long *seed)
{
    fs_vec v[FS_NMAX];
    for (;;) {
        for (int j = 0; j < n; j++) {
            v[j] = fs_vzero();
            for (int i = 0; i < n; i++) v[j].v[i] = 2.0 * fs_test_rand(seed) - 1.0;
        }
        if (fs_gram_schmidt(n, n, v, 1e-6) == n) break;
    }
    fs_mat r = fs_mzero();
    for (int j = 0; j < n; j++) fs_mset_col(n, &r, j, v[j]);
    if (fs_mdet(n, &r) < 0) fs_mset_col(n, &r, 0, fs_vscale(n, v[0], -1.0));
    return r;
}

/* Pose from the first m columns of a rotation R and an origin. */
static inline void rw_pose_frame(fs_world *w, int poly, int n, const fs_mat *r, fs_vec origin)
{
    double tan[3 * FS_NMAX] = { 0 };
    for (int j = 0; j < w->m; j++)
        for (int i = 0; i < n; i++) tan[j * n + i] = r->m[i][j];
    fs_error e;
    fs_status st = fs_world_set_pose(w, poly, n, origin.v, tan, NULL, &e);
    RW_CHECK_OK(st, e);
}

/* The door of (poly, facet) after finalize (finalize re-sorts doors, so add_door's index is stale). */
static inline int rw_door_of(const fs_world *w, int poly, int facet)
{
    const fs_facet *f = &w->polytopes[poly].facets[facet];
    return f->door_count > 0 ? f->first_door : -1;
}

static inline double rw_angle_deg(int n, fs_vec a, fs_vec b)
{
    double c = fs_vdot(n, a, b) / (fs_vnorm(n, a) * fs_vnorm(n, b));
    if (c > 1) c = 1;
    if (c < -1) c = -1;
    return acos(c) * 180.0 / RW_PI;
}

static inline fs_vec rw_pt(const fs_world *w, int poly, double x, double y, double z)
{
    double p[3] = { x, y, z };
    return fs_pose_point(w, poly, p);
}

static inline fs_vec rw_dir(const fs_world *w, int poly, double x, double y, double z)
{
    double p[3] = { x, y, z };
    return fs_pose_dir(w, poly, p);
}

/* Room W (index 0): the face/cell of [0,L]^(m+1) with the last coordinate 0, local axes = x, y (, z).
 * Room X (1): x = 0, local (a, b [, h]) -> (F, y [, z]).  Room Y (2): y = 0, local -> (x, F [, z]);
 * F is the extra axis (z for m = 2, w for m = 3). Whole walls glued pairwise with the identity
 * correspondence: A = W -x ~ X -x, B = X -y ~ Y -x, C = Y -y ~ W -y. furnished: checker walls, and in
 * each room a sphere, a box and a light (for L = 4), camera in room W looking at the corner of doors A, C;
 * otherwise bare walls and the camera at W's centre looking at door A. */
static inline fs_world *rw_build_house(int m, double L, int n, unsigned long long seed, bool furnished)
{
    fs_world *w = fs_world_create(m);
    int F = m;
    /* The house in R^(m+1), carried into R^n (n >= m + 1) by a random rotation and translation (the
     * identity when n = m + 1 and seed = 0): the walk must not notice. */
    fs_mat q = fs_mident(n);
    fs_vec shift = fs_vzero();
    if (seed) {
        q = rw_random_rotation(n, &seed);
        for (int i = 0; i < n; i++) shift.v[i] = 4.0 * fs_test_rand(&seed) - 2.0;
    }
    int mat = rw_material(w, "wall", 0.8f, 0.8f, 0.8f);
    int cols[3] = { mat, mat, mat };
    if (furnished) {
        w->materials[mat].checker_scale = 1.0f;
        w->materials[mat].checker_color[0] = 0.3f;
        w->materials[mat].checker_color[1] = 0.3f;
        w->materials[mat].checker_color[2] = 0.35f;
        cols[0] = rw_material(w, "red", 0.9f, 0.2f, 0.2f);
        cols[1] = rw_material(w, "green", 0.2f, 0.9f, 0.2f);
        cols[2] = rw_material(w, "blue", 0.2f, 0.3f, 0.9f);
    }
    double size[3] = { L, L, L };
    const char *names[3] = { "W", "X", "Y" };
    int axes[3][3] = { { 0, 1, 2 }, { F, 1, 2 }, { 0, F, 2 } };
    fs_error e;
    for (int r = 0; r < 3; r++) {
        int idx;
        fs_status st = fs_world_add_box(w, names[r], size, mat, &idx, &e);
        RW_CHECK_OK(st, e);
        double tan[3 * FS_NMAX] = { 0 };
        for (int j = 0; j < m; j++)
            for (int i = 0; i < n; i++) tan[j * n + i] = q.m[i][axes[r][j]];
        st = fs_world_set_pose(w, idx, n, shift.v, tan, NULL, &e);
        RW_CHECK_OK(st, e);
        if (!furnished) continue;
        double hz = m == 3 ? 1.0 : 0.0;
        double c[3] = { 0.7 * L, 0.3 * L, hz * 0.25 * L }, bmin[3] = { 0.25 * L, 0.65 * L, 0.0 },
               bmax[3] = { 0.45 * L, 0.85 * L, hz * 0.2 * L }, lp[3] = { 0.5 * L, 0.5 * L, hz * 0.9 * L };
        st = fs_world_add_sphere(w, idx, c, 0.175 * L, cols[r], "ball", &e);
        RW_CHECK_OK(st, e);
        st = fs_world_add_box_object(w, idx, bmin, bmax, cols[(r + 1) % 3], "crate", &e);
        RW_CHECK_OK(st, e);
        float white[3] = { 1, 1, 1 };
        st = fs_world_add_light(w, idx, lp, white, 1.2f, 0.05f, &e);
        RW_CHECK_OK(st, e);
    }
    int pairs[3][4] = { { 0, FS_BOX_NX, 1, FS_BOX_NX }, { 1, FS_BOX_NY, 2, FS_BOX_NX }, { 2, FS_BOX_NY, 0, FS_BOX_NY } };
    for (int d = 0; d < 3; d++) {
        fs_status st = fs_world_add_door(w, pairs[d][0], pairs[d][1], 0, NULL, pairs[d][2], pairs[d][3], 0, NULL,
                                         NULL, NULL, &e);
        RW_CHECK_OK(st, e);
    }
    rw_default_render(w);
    if (furnished)
        rw_camera(w, 0, 0.875 * L, 0.875 * L, m == 3 ? 0.425 * L : 0.0, -1, -1, m == 3 ? -0.1 : 0.0, 70);
    else
        rw_camera(w, 0, L / 2, L / 2, m == 3 ? L / 2 : 0.0, -1, 0, 0, 60);
    fs_status st = fs_world_finalize(w, &e);
    RW_CHECK_OK(st, e);
    return w;
}

#endif
