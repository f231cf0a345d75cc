/* ref_render.c - Phong from the lights of the hit's own polytope (docs/shading.md) or, with light-ray
 * paths, from every path reaching the hit's polytope (Section 4.2, Fig. 7f; docs/lighting.md), and
 * the frame render, rows shared among pthreads. */
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "ref_local.h"

static int checker_parity(const fs_ref_scene *s, const fs_ref_hit *hit, const fs_material *mat)
{
    if (!(mat->checker_scale > 0.0f)) return 0;
    double x[3];
    fs_pose_local_point(s->w, hit->poly, hit->point, x);
    double sc = mat->checker_scale;
    long long sum = 0;
    if (hit->end == FS_REF_END_WALL) {
        /* Walls: the two local coordinates other than the facet normal's largest component. */
        const double *fn = s->w->polytopes[hit->poly].facets[hit->facet].normal;
        int big = 0;
        for (int i = 1; i < 3; i++)
            if (fabs(fn[i]) > fabs(fn[big])) big = i;
        for (int i = 0; i < 3; i++)
            if (i != big) sum += (long long)floor(x[i] / sc);
    } else {
        /* Objects: the 3-D checker at the hit moved 1e-3 cells into the object, against the normal
         * facing the ray, so that a face on a cell boundary has one parity (docs/shading.md). */
        double nl[3], dl[3];
        fs_pose_local_dir(s->w, hit->poly, hit->normal, nl);
        fs_pose_local_dir(s->w, hit->poly, hit->dir, dl);
        double dn = nl[0] * dl[0] + nl[1] * dl[1] + nl[2] * dl[2];
        double sg = dn > 0 ? -1 : 1; /* sg * nl faces the ray */
        for (int i = 0; i < 3; i++) sum += (long long)floor((x[i] - 1e-3 * sc * sg * nl[i]) / sc);
    }
    return (int)(sum & 1);
}

static void shade(const fs_ref_scene *s, const fs_light_paths *lp, const fs_ref_hit *hit, float rgb[3], uint32_t *id,
                  ref_counters *c)
{
    const fs_world *w = s->w;
    int n = s->n;
    if (hit->end != FS_REF_END_OBJECT && hit->end != FS_REF_END_WALL) {
        for (int i = 0; i < 3; i++) rgb[i] = w->render.background[i];
        *id = FS_ID_BACKGROUND;
        return;
    }
    if (hit->end == FS_REF_END_WALL && w->polytopes[hit->poly].sky >= 0 &&
        (w->polytopes[hit->poly].sky_open >> hit->facet & 1u)) {
        /* out through an open side of an outdoor polytope: its sky, read in its own frame */
        double dl[3];
        fs_pose_local_dir(w, hit->poly, hit->dir, dl);
        fs_sky_radiance(w, hit->poly, dl, rgb);
        *id = FS_ID_BACKGROUND;
        return;
    }
    int p = hit->poly;
    int mi = hit->end == FS_REF_END_OBJECT ? w->objects[hit->object].material
                                           : w->polytopes[p].facets[hit->facet].material;
    const fs_material *mat = &w->materials[mi];
    int parity = checker_parity(s, hit, mat);
    const float *kd = parity ? mat->checker_color : mat->diffuse;

    fs_vec N = hit->normal;
    if (fs_vdot(n, N, hit->dir) > 0.0) N = fs_vscale(n, N, -1.0); /* face the incoming ray */
    float kd_tex[3];
    if (mat->texture > 0 && mat->texture <= w->ntextures) {
        /* Textures (docs/shading.md "Textures"): texel colour x diffuse, at the level of the ray cone
         * (distance x spread) over the texel footprint at the hit. */
        const fs_texture *tx = &w->textures[mat->texture - 1];
        double x[3], uv[2] = { 0, 0 }, dens = 0.0;
        fs_pose_local_point(w, p, hit->point, x);
        if (hit->end == FS_REF_END_WALL) {
            double o[3], a[3], b[3], r[3];
            fs_facet_uv_frame(w, p, hit->facet, o, a, b, &dens);
            for (int i = 0; i < 3; i++) r[i] = x[i] - o[i];
            uv[0] = r[0] * a[0] + r[1] * a[1] + r[2] * a[2];
            uv[1] = r[0] * b[0] + r[1] * b[1] + r[2] * b[2];
        } else if (hit->tri >= 0) {
            const fs_object *ob = &w->objects[hit->object];
            fs_tri_uv(&w->tris[ob->first_tri + hit->tri], x, uv, &dens);
        }
        double cosv = fabs(fs_vdot(n, N, hit->dir));
        double level = fs_texture_level(tx, hit->distance * hit->spread, dens, cosv);
        float tc[3];
        fs_texture_sample(tx, uv[0], uv[1], level, tc);
        for (int i = 0; i < 3; i++) kd_tex[i] = kd[i] * tc[i];
        kd = kd_tex;
    }
    fs_vec V = fs_vscale(n, hit->dir, -1.0);
    double col[3];
    for (int i = 0; i < 3; i++) col[i] = (double)w->render.ambient[i] * kd[i];

    unsigned mask = 0;
    const fs_polytope *wp = &w->polytopes[p];
    if (lp && p < lp->npolytopes) {
        /* Light-ray paths (docs/lighting.md "Phong with paths"): each valid path contributes on its own
         * (Fig. 7f), with the unfolded distance and direction from o = p + 1e-4 N to its I'. */
        int first = lp->poly_first[p], cnt = lp->poly_count[p];
        fs_vec so = fs_vmad(n, hit->point, N, FS_REF_SHADOW_OFFSET);
        for (int k = 0; k < cnt; k++) {
            fs_vec I;
            double d = 0.0;
            if (ref_shadow_path(s, lp, first + k, p, hit->point, &N, &I, &d, c) != FS_LIGHT_LIT) continue;
            if (!(d > 0.0)) continue;
            const fs_light *L = &w->lights[lp->paths[first + k].light];
            fs_vec Lu = fs_vscale(n, fs_vsub(n, I, so), 1.0 / d);
            double ndl = fs_vdot(n, N, Lu);
            if (k < 4) mask |= 1u << k;
            double att = L->intensity / (1.0 + L->falloff * d * d);
            fs_vec R = fs_vsub(n, fs_vscale(n, N, 2.0 * ndl), Lu);
            double rv = fmax(fs_vdot(n, R, V), 0.0);
            double spec = pow(rv, mat->shininess);
            for (int i = 0; i < 3; i++) col[i] += L->color[i] * att * (kd[i] * ndl + mat->specular[i] * spec);
        }
    }
    for (int k = 0; !lp && k < wp->light_count; k++) {
        int li = wp->first_light + k;
        const fs_light *L = &w->lights[li];
        fs_vec Ld = fs_vsub(n, s->lights[li], hit->point);
        double d = fs_vnorm(n, Ld);
        if (!(d > 0.0)) continue;
        fs_vec Lu = fs_vscale(n, Ld, 1.0 / d);
        double ndl = fs_vdot(n, N, Lu);
        if (!(ndl > 0.0)) continue;
        /* Shadow ray from p + 1e-4 N to the light, objects of this polytope only: walls never block,
         * the room is convex and the light inside it. */
        fs_vec so = fs_vmad(n, hit->point, N, FS_REF_SHADOW_OFFSET);
        fs_vec seg = fs_vsub(n, s->lights[li], so);
        double sd = fs_vnorm(n, seg);
        if (c) c->shadow_rays++;
        if (sd > 0.0 && ref_any_object(s, p, so, fs_vscale(n, seg, 1.0 / sd), FS_REF_TMIN, sd, c)) continue;
        if (k < 4) mask |= 1u << k;
        double att = L->intensity / (1.0 + L->falloff * d * d);
        fs_vec R = fs_vsub(n, fs_vscale(n, N, 2.0 * ndl), Lu);
        double rv = fmax(fs_vdot(n, R, V), 0.0);
        double spec = pow(rv, mat->shininess);
        for (int i = 0; i < 3; i++) col[i] += L->color[i] * att * (kd[i] * ndl + mat->specular[i] * spec);
    }
    for (int i = 0; i < 3; i++) rgb[i] = (float)col[i];
    *id = FS_ID_MAKE(p, hit->surface, mask, parity);
}

void fs_ref_shade(const fs_ref_scene *s, const fs_ref_hit *hit, float rgb[3], uint32_t *id, fs_ref_stats *stats)
{
    ref_counters c;
    memset(&c, 0, sizeof c);
    shade(s, NULL, hit, rgb, id, &c);
    if (stats) {
        stats->shadow_rays += c.shadow_rays;
        stats->eq4_solves += c.eq4;
        stats->lstsq_solves += c.lstsq;
    }
}

void fs_ref_shade_paths(const fs_ref_scene *s, const fs_light_paths *lp, const fs_ref_hit *hit, float rgb[3],
                        uint32_t *id, fs_ref_stats *stats)
{
    ref_counters c;
    memset(&c, 0, sizeof c);
    shade(s, lp, hit, rgb, id, &c);
    if (stats) {
        stats->shadow_rays += c.shadow_rays;
        stats->eq4_solves += c.eq4;
        stats->lstsq_solves += c.lstsq;
        stats->plane_fallbacks += c.plane_fallbacks;
    }
}

typedef struct render_job {
    const fs_ref_scene *s;
    const fs_ref_camera *cam;
    const fs_light_paths *paths; /* NULL: own-room rule */
    double spread;               /* the pixel angle (fs_ref_hit.spread) */
    fs_frame *out;
    atomic_int next_row;
    atomic_int rows_done;
} render_job;

typedef struct render_worker {
    render_job *job;
    ref_counters c;
    uint64_t rays;
    fs_progress_fn progress; /* only the calling thread reports */
    void *progress_user;
} render_worker;

static void render_rows(render_worker *wk)
{
    render_job *job = wk->job;
    const fs_ref_scene *s = job->s;
    const fs_world *w = s->w;
    int W = job->out->width, H = job->out->height;
    fs_ref_hit hit;
    for (;;) {
        int row = atomic_fetch_add(&job->next_row, 1);
        if (row >= H) break;
        for (int i = 0; i < W; i++) {
            fs_vec d = fs_ref_camera_ray(job->cam, W, H, i + 0.5, row + 0.5);
            ref_walk(s, job->cam->poly, job->cam->origin, d, -1, w->render.max_crossings, w->render.max_distance,
                     false, &hit, &wk->c);
            hit.spread = job->spread;
            size_t px = (size_t)row * (size_t)W + (size_t)i;
            shade(s, job->paths, &hit, &job->out->rgb[3 * px], &job->out->id[px], &wk->c);
            wk->rays++;
        }
        int done = atomic_fetch_add(&job->rows_done, 1) + 1;
        if (wk->progress) wk->progress(wk->progress_user, (double)done / H);
    }
}

static void *render_thread(void *arg)
{
    render_rows(arg);
    return NULL;
}

fs_status fs_ref_render_ex(const fs_world *w, const fs_camera *cam, fs_frame *out, const fs_ref_options *opt,
                           fs_ref_stats *stats, fs_progress_fn progress, void *progress_user, fs_error *err)
{
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    if (stats) memset(stats, 0, sizeof *stats);
    if (!out || out->width <= 0 || out->height <= 0 || !out->rgb || !out->id)
        return fs_error_set(err, FS_ERR_VALUE, "reference render: no frame or an empty one");
    if (!w) return fs_error_set(err, FS_ERR_VALUE, "reference render: no world");
    if (!cam) cam = &w->camera;
    const fs_light_paths *lp = opt ? opt->paths : NULL;
    if (lp && (lp->npolytopes != w->npolytopes || lp->m != w->m))
        return fs_error_set(err, FS_ERR_VALUE, "reference render: light paths for %d polytopes (m = %d), world '%s' has %d (m = %d)",
                            lp->npolytopes, lp->m, w->name, w->npolytopes, w->m);
    fs_ref_scene *s = NULL;
    fs_status st = fs_ref_scene_create(w, &s, err);
    if (st != FS_OK) return st;
    fs_ref_camera rc;
    st = fs_ref_camera_setup(s, cam, &rc, err);
    if (st != FS_OK) {
        fs_ref_scene_destroy(s);
        return st;
    }

    int nthreads = opt ? opt->threads : 0;
    if (nthreads <= 0) {
        long nc = sysconf(_SC_NPROCESSORS_ONLN);
        nthreads = nc > 0 ? (int)nc : 1;
    }
    if (nthreads > 16) nthreads = 16;
    if (nthreads > out->height) nthreads = out->height;

    /* the vertical angle of one pixel at the image centre (m = 2: the horizontal one) */
    double spread = 2.0 * tan(0.5 * cam->fov_deg * REF_PI / 180.0) / (w->m == 2 ? out->width : out->height);
    render_job job = { .s = s, .cam = &rc, .paths = lp, .spread = spread, .out = out };
    atomic_init(&job.next_row, 0);
    atomic_init(&job.rows_done, 0);
    render_worker wk[16];
    memset(wk, 0, sizeof wk);
    pthread_t th[16];
    int started = 1;
    for (int i = 0; i < nthreads; i++) wk[i].job = &job;
    wk[0].progress = progress;
    wk[0].progress_user = progress_user;
    for (int i = 1; i < nthreads; i++) {
        if (pthread_create(&th[i], NULL, render_thread, &wk[i]) != 0) break; /* fewer threads is fine */
        started++;
    }
    render_rows(&wk[0]);
    for (int i = 1; i < started; i++) pthread_join(th[i], NULL);
    if (progress) progress(progress_user, 1.0);

    if (stats) {
        for (int i = 0; i < started; i++) {
            stats->primary_rays += wk[i].rays;
            stats->shadow_rays += wk[i].c.shadow_rays;
            stats->polytope_steps += wk[i].c.steps;
            stats->crossings += wk[i].c.crossings;
            stats->eq4_solves += wk[i].c.eq4;
            stats->lstsq_solves += wk[i].c.lstsq;
            stats->plane_fallbacks += wk[i].c.plane_fallbacks;
            if (wk[i].c.max_drift > stats->max_drift) stats->max_drift = wk[i].c.max_drift;
        }
        stats->threads = started;
        clock_gettime(CLOCK_MONOTONIC, &t1);
        stats->seconds = (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec);
    }
    fs_ref_scene_destroy(s);
    return FS_OK;
}

fs_status fs_ref_render(const fs_world *w, const fs_camera *cam, fs_frame *out, fs_progress_fn progress,
                        void *progress_user, fs_error *err)
{
    return fs_ref_render_ex(w, cam, out, NULL, NULL, progress, progress_user, err);
}

fs_status fs_ref_render_lit(const fs_world *w, const fs_camera *cam, fs_frame *out, fs_progress_fn progress,
                            void *progress_user, fs_error *err)
{
    if (!w) return fs_error_set(err, FS_ERR_VALUE, "reference render: no world");
    fs_light_config cfg = fs_light_config_default();
    fs_light_paths *lp = NULL;
    fs_error e2 = { 0 };
    fs_status st = fs_light_paths_build(w, &cfg, &lp, &e2);
    if (st == FS_ERR_LIMIT) {
        /* A periodic level exceeds the path budget with its own: the lights' budget of the GPU tracer
         * (engine/gpu build_paths, docs/lighting.md), so both render the same path set. */
        cfg.max_crossings = 2;
        cfg.min_attenuation = 1.0 / 256.0;
        st = fs_light_paths_build(w, &cfg, &lp, &e2);
    }
    if (st != FS_OK) return fs_error_set(err, st, "%s", e2.msg);
    fs_ref_options opt = { .threads = 0, .paths = lp };
    st = fs_ref_render_ex(w, cam, out, &opt, NULL, progress, progress_user, err);
    fs_light_paths_destroy(lp);
    return st;
}
