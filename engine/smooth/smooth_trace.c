/* smooth_trace.c - marching rays on the smooth manifold (Section 3, Fig. 2d, Fig. 4): per step every
 * primitive is tested with eq. 4 (the simplex extruded along the interpolated normals), and the ray
 * is projected back onto the manifold; Phong with shadow rays that march too; rows over pthreads. */
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fs_smooth.h"

#define BARY_TOL 1e-9
#define NORMAL_ROUNDS 3

/* Interpolated orthonormal normals of primitive p at barycentric weights w. */
static int interp_normals(const fs_smooth_scene *s, const fs_smooth_prim *p, const double *w, fs_vec nrm[2])
{
    int n = s->M.n, k = n - s->M.m, nv = s->M.m;
    for (int j = 0; j < k; j++) {
        nrm[j] = fs_vzero();
        for (int i = 0; i < nv; i++) nrm[j] = fs_vmad(n, nrm[j], p->vn[i][j], w[i]);
    }
    return fs_gram_schmidt(n, k, nrm, 1e-12);
}

bool fs_smooth_prim_test(const fs_smooth_scene *s, int pi, fs_vec start, fs_vec r, double h, bool cull, double *gamma)
{
    const fs_smooth_prim *p = &s->prims[pi];
    int n = s->M.n, m = s->M.m, k = n - m, l = m - 1;
    if (cull) {
        /* the extruded simplex within |beta_j| <= beta_max lies in a ball around the centre; the step
         * lies in the ball of radius h around its start */
        double reach = p->radius + sqrt((double)k) * s->beta_max + h, d2 = 0;
        for (int a = 0; a < n; a++) {
            double t = p->centre.v[a] - start.v[a];
            d2 += t * t;
        }
        if (d2 > reach * reach) return false;
    }
    double w[3];
    for (int i = 0; i < m; i++) w[i] = 1.0 / m;
    fs_vec b = fs_vsub(n, start, p->v[0]);
    fs_vec x = fs_vzero();
    for (int round = 0; round < NORMAL_ROUNDS; round++) {
        fs_vec nrm[2];
        if (interp_normals(s, p, w, nrm) != k) return false;
        /* columns: edges, normals, -r (eq. 4); square n x n for an (m-1)-simplex */
        fs_mat A = fs_mzero();
        for (int i = 0; i < l; i++) {
            fs_vec e = fs_vsub(n, p->v[i + 1], p->v[0]);
            for (int a = 0; a < n; a++) A.m[a][i] = e.v[a];
        }
        for (int j = 0; j < k; j++)
            for (int a = 0; a < n; a++) A.m[a][l + j] = nrm[j].v[a];
        for (int a = 0; a < n; a++) A.m[a][n - 1] = -r.v[a];
        if (fs_solve(n, &A, b, &x) != FS_MATH_OK) {
            /* r in the span of the edges and normals: least squares (the paper, eq. 1) */
            double res;
            fs_lstsq(n, n, &A, b, 0, &x, &res);
            if (!(res <= 1e-9 * fs_smooth_scale(&s->M))) return false;
        }
        double sum = 0;
        for (int i = 0; i < l; i++) sum += x.v[i];
        /* cheap early exit: far outside even allowing for the normal's change across the simplex */
        if (x.v[n - 1] < -h || x.v[n - 1] > 2 * h) return false;
        for (int i = 0; i < l; i++)
            if (x.v[i] < -0.5 || x.v[i] > 1.5) return false;
        w[0] = 1 - sum;
        for (int i = 0; i < l; i++) w[i + 1] = x.v[i];
        for (int i = 0; i < m; i++) w[i] = fmax(0.0, fmin(1.0, w[i]));
    }
    double sum = 0;
    for (int i = 0; i < l; i++) {
        if (x.v[i] < -BARY_TOL) return false;
        sum += x.v[i];
    }
    if (sum > 1 + BARY_TOL) return false;
    for (int j = 0; j < k; j++)
        if (fabs(x.v[l + j]) > s->beta_max) return false;
    double g = x.v[n - 1];
    if (!(g > 0 && g <= h)) return false;
    *gamma = g;
    return true;
}

typedef struct march_counters {
    uint64_t steps, tests;
} march_counters;

/* Nearest hit within the step (or any hit when any_hit), -1 if none. */
static int step_hit(const fs_smooth_scene *s, fs_vec x, fs_vec d, double h, bool any_hit, double *gamma, march_counters *mc)
{
    int best = -1;
    double bg = INFINITY;
    for (int p = 0; p < s->nprims; p++) {
        double g;
        if (mc) mc->tests++;
        if (fs_smooth_prim_test(s, p, x, d, h, true, &g) && g < bg) {
            bg = g;
            best = p;
            if (any_hit) break;
        }
    }
    *gamma = bg;
    return best;
}

static fs_status march(const fs_smooth_scene *s, fs_vec x, fs_vec d, double max_distance, bool any_hit,
                       fs_smooth_hit *hit, march_counters *mc)
{
    const fs_smooth_manifold *M = &s->M;
    int n = M->n;
    memset(hit, 0, sizeof *hit);
    hit->prim = -1;
    if (fs_smooth_project(M, x, &x, NULL) != FS_MATH_OK) return FS_ERR_VALUE;
    d = fs_vnormalize(n, fs_smooth_tangent(M, x, d));
    if (!(fs_vnorm(n, d) > 0.5)) return FS_ERR_VALUE;
    double dist = 0;
    while (dist < max_distance) {
        double h = fmin(s->step, max_distance - dist), g;
        int p = step_hit(s, x, d, h, any_hit, &g, mc);
        hit->steps++;
        if (mc) mc->steps++;
        if (p >= 0) {
            hit->hit = true;
            hit->prim = p;
            fs_smooth_project(M, fs_vmad(n, x, d, g), &hit->point, NULL);
            hit->dir = fs_vnormalize(n, fs_smooth_tangent(M, hit->point, d));
            hit->distance = dist + g;
            return FS_OK;
        }
        double c = fs_smooth_step(M, &x, &d, h);
        if (c < 0) return FS_ERR_VALUE;
        dist += c;
        if (!(c > 0)) break;
    }
    hit->point = x;
    hit->dir = d;
    hit->distance = dist;
    return FS_OK;
}

fs_status fs_smooth_march(const fs_smooth_scene *s, fs_vec x, fs_vec d, double max_distance, fs_smooth_hit *hit)
{
    return march(s, x, d, max_distance, false, hit, NULL);
}

/* Unit normal of primitive p in the tangent space at q (on the manifold): eq. 7 of its edges and the
 * manifold normals (m - 1 + n - m = n - 1 vectors). */
static fs_vec prim_normal(const fs_smooth_scene *s, int pi, fs_vec q)
{
    const fs_smooth_prim *p = &s->prims[pi];
    int n = s->M.n, m = s->M.m;
    fs_vec in[FS_NMAX], nrm[2];
    int k = fs_smooth_normals(&s->M, q, nrm), ni = 0;
    for (int i = 1; i < m; i++) in[ni++] = fs_vsub(n, p->v[i], p->v[0]);
    for (int j = 0; j < k; j++) in[ni++] = nrm[j];
    return fs_vnormalize(n, fs_smooth_tangent(&s->M, q, fs_vcross(n, in)));
}

static void shade(const fs_smooth_scene *s, const fs_smooth_hit *hit, float rgb[3], uint32_t *id, march_counters *mc,
                  uint64_t *shadow_rays)
{
    int n = s->M.n;
    if (!hit->hit) {
        for (int i = 0; i < 3; i++) rgb[i] = s->background[i];
        *id = 0;
        return;
    }
    const fs_material *mat = &s->materials[s->prims[hit->prim].material];
    fs_vec N = prim_normal(s, hit->prim, hit->point);
    if (fs_vdot(n, N, hit->dir) > 0) N = fs_vscale(n, N, -1.0);
    fs_vec V = fs_vscale(n, hit->dir, -1.0);
    double col[3];
    for (int i = 0; i < 3; i++) col[i] = (double)s->ambient[i] * mat->diffuse[i];
    for (int li = 0; li < s->nlights; li++) {
        const fs_smooth_light *L = &s->lights[li];
        fs_vec o;
        if (fs_smooth_project(&s->M, fs_vmad(n, hit->point, N, 1e-4 * fs_smooth_scale(&s->M)), &o, NULL) != FS_MATH_OK) continue;
        fs_vec Ld;
        double d;
        if (!fs_smooth_log(&s->M, o, L->pos, &Ld, &d)) continue;
        double ndl = fs_vdot(n, N, Ld);
        if (!(ndl > 0)) continue;
        if (s->shadows) {
            fs_smooth_hit sh;
            if (shadow_rays) (*shadow_rays)++;
            if (march(s, o, Ld, d, true, &sh, mc) == FS_OK && sh.hit) continue;
        }
        double att = L->intensity / (1.0 + L->falloff * d * d);
        fs_vec R = fs_vsub(n, fs_vscale(n, N, 2 * ndl), Ld);
        double rv = fmax(fs_vdot(n, R, V), 0.0);
        double spec = rv > 0 ? pow(rv, mat->shininess) : (mat->shininess == 0 ? 1.0 : 0.0);
        for (int i = 0; i < 3; i++) col[i] += L->color[i] * att * (mat->diffuse[i] * ndl + mat->specular[i] * spec);
    }
    for (int i = 0; i < 3; i++) rgb[i] = (float)col[i];
    *id = (uint32_t)hit->prim + 1u;
}

typedef struct render_job {
    const fs_smooth_scene *s;
    const fs_smooth_camera *cam;
    fs_frame *out;
    atomic_int next_row;
    atomic_int rows_done;
    atomic_int failed;
    _Atomic uint64_t steps, tests, rays, shadow_rays;
} render_job;

static void *render_worker(void *arg)
{
    render_job *j = arg;
    const fs_smooth_scene *s = j->s;
    int W = j->out->width, H = j->out->height;
    for (;;) {
        int y = atomic_fetch_add(&j->next_row, 1);
        if (y >= H) break;
        march_counters mc = { 0, 0 };
        uint64_t sr = 0;
        for (int x = 0; x < W; x++) {
            size_t px = (size_t)y * (size_t)W + (size_t)x;
            fs_vec d = fs_smooth_camera_ray(&s->M, j->cam, W, H, x + 0.5, y + 0.5);
            fs_smooth_hit hit;
            if (march(s, j->cam->pos, d, s->max_distance, false, &hit, &mc) != FS_OK) atomic_store(&j->failed, 1);
            shade(s, &hit, &j->out->rgb[3 * px], &j->out->id[px], &mc, &sr);
        }
        atomic_fetch_add(&j->steps, mc.steps);
        atomic_fetch_add(&j->tests, mc.tests);
        atomic_fetch_add(&j->rays, (uint64_t)W);
        atomic_fetch_add(&j->shadow_rays, sr);
        atomic_fetch_add(&j->rows_done, 1);
    }
    return NULL;
}

static double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

fs_status fs_smooth_render(const fs_smooth_scene *s, const fs_smooth_camera *cam, fs_frame *out, int threads,
                           fs_smooth_stats *stats, fs_progress_fn progress, void *progress_user, fs_error *err)
{
    if (!s || !out) return fs_error_set(err, FS_ERR_VALUE, "smooth render: no scene or frame");
    if (!cam) cam = &s->camera;
    if (threads <= 0) threads = 2;
    if (threads > 16) threads = 16;
    double t0 = now_s();
    render_job j = { .s = s, .cam = cam, .out = out };
    pthread_t th[16];
    int started = 0;
    for (int i = 0; i < threads; i++)
        if (pthread_create(&th[i], NULL, render_worker, &j) == 0) started++;
        else break;
    if (started == 0) render_worker(&j);
    while (progress && atomic_load(&j.rows_done) < out->height) {
        progress(progress_user, (double)atomic_load(&j.rows_done) / out->height);
        struct timespec ts = { 0, 200000000L };
        nanosleep(&ts, NULL);
    }
    for (int i = 0; i < started; i++) pthread_join(th[i], NULL);
    if (progress) progress(progress_user, 1.0);
    if (stats) {
        stats->rays = j.rays;
        stats->steps = j.steps;
        stats->prim_tests = j.tests;
        stats->shadow_rays = j.shadow_rays;
        stats->seconds = now_s() - t0;
        stats->threads = started ? started : 1;
    }
    if (atomic_load(&j.failed)) return fs_error_set(err, FS_ERR_INTERNAL, "smooth render: a ray could not be projected onto the manifold");
    return FS_OK;
}
