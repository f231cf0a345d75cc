/* smooth_converge.c - curved spaces from polytopes, converging (docs/smooth.md): the same view of the
 * smooth manifold (engine/smooth) and of its polytope approximations on the GPU tracer, with the
 * image difference per refinement and the time of each. S^3 (content/smooth/s3.json) against the
 * tesseract, 24-cell, 120-cell and 600-cell boundaries; the cylinder (content/smooth/cylinder.json)
 * against k = 10, 20, 40, 80 boxes. Prints a table; with --png DIR writes the pictures.
 * --max-distance D overrides the ray budget of both sides (S^3: below pi R the rays stop before the
 * antipode, the conjugate point where the smooth rays refocus; docs/smooth.md); --set s3_dense|s3|cylinder
 * runs one set (s3_dense: 64 tetrahedra spread over S^3, the convergence study); --tag T names the pictures DIR/converge_<set>T_*.png.
 * Not a test (minutes of CPU). usage: fs_smooth_converge [--size WxH] [--png DIR] [--max-distance D]
 * [--set s3_dense|s3|cylinder] [--tag T] [--pinhole] [--views N] [CONTENT_DIR]. --views N: the mean over N
 * views from the same point, the level's camera turned about its up by 360/N degrees each (the
 * pictures: the first view). --pinhole: the scene's own smooth camera
 * (orthonormal frame) instead of the ray-for-ray corresponding one (corresponding_camera).
 * The refinement study (docs/smooth.md "Refinement"): --set s3_refine (the four regular polytopes and
 * the 16-cell / 600-cell subdivision series; s3_refine16, s3_refine600, s3_refine_test: parts of it);
 * --random N --seed S: N views drawn at random on S^3, the same for every approximation (random_view);
 * --hit-within D: compare only the pixels whose smooth ray hits within D, the polytope rays getting
 * 3 D; --check: exit 1 unless the MAE falls strictly from each approximation of the set to the next
 * (the test smooth_test_refine). */
#include <math.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fs_gpu.h"
#include "fs_level.h"
#include "fs_smooth.h"

static double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* Per pixel, the largest channel difference in 8-bit sRGB; mean: over pixels of that; mae: the mean
 * absolute difference over pixels and channels (linear 0..255 scale of the sRGB bytes); frac_off:
 * pixels whose largest channel difference is over 8/255. */
static void diff(const fs_frame *a, const fs_frame *b, double *mean, double *mae, double *frac_off)
{
    long n = (long)a->width * a->height, off = 0;
    double sum = 0, sum_abs = 0;
    for (long i = 0; i < n; i++) {
        int worst = 0;
        for (int k = 0; k < 3; k++) {
            int d = abs((int)fs_linear_to_srgb8(a->rgb[3 * i + k]) - (int)fs_linear_to_srgb8(b->rgb[3 * i + k]));
            sum_abs += d;
            if (d > worst) worst = d;
        }
        sum += worst;
        off += worst > 8;
    }
    *mean = sum / n;
    *mae = sum_abs / (3.0 * n);
    *frac_off = (double)off / n;
}

/* The smooth camera that sees what the polytope camera of level w sees, ray for ray. Every
 * approximation here maps onto its manifold by a projection g that takes the straight lines of a
 * room to geodesics: S^3, the central projection g(y) = R y / |y| (lines in a hyperplane -> great
 * circles); the cylinder, g(y) = (R y01 / |y01|, y2, y3) (lines on a chord box -> helices). So the
 * camera ray of pixel (u, v) in the polytope, w = view - u tx left + v ty up in R^4, is the geodesic
 * from g(q) whose direction is Dg(w) = Dg(view) - u tx Dg(left) + v ty Dg(up): the smooth camera at
 * g(q) with the frame Dg(view), Dg(up), Dg(left). Dg is not a similarity away from the room's
 * centre (a pinhole there is not a pinhole here), so a pinhole smooth camera with an orthonormal
 * frame would add a lens distortion of 1/cos(angle from the cell centre), 39% for the tesseract
 * camera of content/curved/s3_tesseract.json, that has nothing to do with the approximation. */
static fs_smooth_camera corresponding_camera(const fs_smooth_scene *s, const fs_world *w)
{
    const fs_camera *c = &w->camera;
    double left[3];
    fs_camera_left(c, left);
    fs_vec q = fs_pose_point(w, c->polytope, c->pos);
    fs_vec W[3] = { fs_pose_dir(w, c->polytope, c->view), fs_pose_dir(w, c->polytope, c->up), fs_pose_dir(w, c->polytope, left) };
    fs_smooth_camera sc = s->camera;
    double R = s->M.r[0];
    bool sphere = s->M.kind == FS_SMOOTH_SPHERE3;
    int r_dims = sphere ? 4 : 2; /* the coordinates g rescales */
    double qn = 0;
    for (int i = 0; i < r_dims; i++) qn += q.v[i] * q.v[i];
    qn = sqrt(qn);
    sc.pos = q;
    for (int i = 0; i < r_dims; i++) sc.pos.v[i] = R * q.v[i] / qn;
    fs_vec *out[3] = { &sc.view, &sc.up, &sc.left };
    for (int k = 0; k < 3; k++) {
        /* Dg(w) = (R / |q|) (w - qhat (w . qhat)) on the rescaled coordinates, w elsewhere */
        double wq = 0;
        for (int i = 0; i < r_dims; i++) wq += W[k].v[i] * q.v[i] / qn;
        fs_vec d = W[k];
        for (int i = 0; i < r_dims; i++) d.v[i] = (R / qn) * (W[k].v[i] - wq * q.v[i] / qn);
        *out[k] = d;
    }
    sc.fov_deg = c->fov_deg;
    return sc;
}

/* Random views for the refinement study (--random N): a splitmix64 stream per view index, the same
 * for every approximation, so each approximation is measured on the same set of views. */
static uint64_t rng_next(uint64_t *s)
{
    uint64_t z = (*s += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}
static double rng_gauss(uint64_t *s)
{
    double u1 = ((double)(rng_next(s) >> 11) + 0.5) / 9007199254740992.0, u2 = (double)(rng_next(s) >> 11) / 9007199254740992.0;
    return sqrt(-2.0 * log(u1)) * cos(2.0 * 3.14159265358979323846 * u2);
}
static fs_vec vec4_gauss(uint64_t *s)
{
    fs_vec v = { { 0 } };
    for (int i = 0; i < 4; i++) v.v[i] = rng_gauss(s);
    return v;
}
static double dot4(fs_vec a, fs_vec b) { return a.v[0] * b.v[0] + a.v[1] * b.v[1] + a.v[2] * b.v[2] + a.v[3] * b.v[3]; }
static fs_vec axpy4(double a, fs_vec x, fs_vec y)
{
    for (int i = 0; i < 4; i++) y.v[i] += a * x.v[i];
    return y;
}
static fs_vec unit4(fs_vec v)
{
    double n = sqrt(dot4(v, v));
    for (int i = 0; i < 4; i++) v.v[i] /= n;
    return v;
}

/* The unit normal of room i's hyperplane (its pose's last column), pointing away from the origin, and
 * the hyperplane's distance h from the origin. */
static fs_vec room_normal(const fs_world *w, int i, double *h)
{
    const fs_pose *P = &w->polytopes[i].pose;
    fs_vec u = { { 0 } };
    for (int k = 0; k < 4; k++) u.v[k] = P->frame.m[k][3];
    *h = dot4(P->origin, u);
    if (*h < 0) {
        *h = -*h;
        for (int k = 0; k < 4; k++) u.v[k] = -u.v[k];
    }
    return u;
}

/* View vi of the study: a point p uniform on S^3 (radius R) at least `clear` (chordal) from every
 * vertex of the smooth scene's primitives (not inside an object), a uniform tangent view and an up
 * orthogonal to it; then the polytope camera of w through the inverse of g: the room whose cone holds
 * p (its central projection q = p h / (p.u) lies in the room), q there, view and up by the
 * differential of that projection (orthonormalized in the room; the smooth side then takes
 * corresponding_camera, so the two still see the same rays). */
static bool random_view(const fs_smooth_scene *s, const fs_world *w, uint64_t seed, int vi, double clear, fs_camera *cam)
{
    double R = s->M.r[0];
    uint64_t st = seed * 1000003u + (uint64_t)vi;
    fs_vec p;
    for (;;) {
        p = unit4(vec4_gauss(&st));
        for (int i = 0; i < 4; i++) p.v[i] *= R;
        bool ok = true;
        for (int k = 0; k < s->nprims && ok; k++)
            for (int j = 0; j < 3 && ok; j++) {
                fs_vec d = axpy4(-1.0, s->prims[k].v[j], p);
                ok = dot4(d, d) > clear * clear;
            }
        if (ok) break;
    }
    fs_vec ph = unit4(p);
    fs_vec view = vec4_gauss(&st), up = vec4_gauss(&st);
    view = unit4(axpy4(-dot4(view, ph), ph, view));
    up = axpy4(-dot4(up, ph), ph, up);
    up = unit4(axpy4(-dot4(up, view), view, up));
    int best = -1;
    double best_sd = 0, xb[3] = { 0 };
    for (int i = 0; i < w->npolytopes; i++) {
        double h;
        fs_vec u = room_normal(w, i, &h);
        double pu = dot4(p, u);
        if (pu <= 0) continue;
        fs_vec q = p;
        for (int k = 0; k < 4; k++) q.v[k] *= h / pu;
        double x[3];
        fs_pose_local_point(w, i, q, x);
        double sd = fs_polytope_sdist(&w->polytopes[i], x);
        if (best < 0 || sd < best_sd) {
            best = i, best_sd = sd;
            memcpy(xb, x, sizeof xb);
        }
    }
    if (best < 0 || best_sd > 1e-9) return false;
    double h;
    fs_vec u = room_normal(w, best, &h);
    double pu = dot4(p, u);
    fs_vec dirs[2] = { view, up };
    double loc[2][3];
    for (int k = 0; k < 2; k++) {
        /* D(p -> p h / (p.u)) v = (h / p.u) (v - p (v.u) / (p.u)) */
        fs_vec d = axpy4(-dot4(dirs[k], u) / pu, p, dirs[k]);
        for (int i = 0; i < 4; i++) d.v[i] *= h / pu;
        fs_pose_local_dir(w, best, d, loc[k]);
    }
    cam->polytope = best;
    memcpy(cam->pos, xb, sizeof xb);
    memcpy(cam->view, loc[0], sizeof loc[0]);
    memcpy(cam->up, loc[1], sizeof loc[1]);
    fs_camera_orthonormalize(cam, 3);
    return true;
}

/* Geometric fineness of an S^3 approximation: the longest facet edge and R minus the smallest
 * distance of a room's hyperplane from the origin (the largest distance of the cells from the sphere
 * when each foot lies in its cell, as content/tools/make_curved_levels.py checks), both / R. */
static void fineness(const fs_world *w, double R, double *edge, double *dev)
{
    *edge = 0;
    double hmin = R;
    for (int i = 0; i < w->npolytopes; i++) {
        const fs_polytope *P = &w->polytopes[i];
        double h;
        room_normal(w, i, &h);
        if (h < hmin) hmin = h;
        for (int f = 0; f < P->nfacets; f++)
            for (int j = 0; j < P->facets[f].nverts; j++) {
                const double *a = P->verts[P->facets[f].verts[j]], *b = P->verts[P->facets[f].verts[(j + 1) % P->facets[f].nverts]];
                double e = sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
                if (e > *edge) *edge = e;
            }
    }
    *edge /= R;
    *dev = (R - hmin) / R;
}

int main(int argc, char **argv)
{
    const char *content = FS_TEST_CONTENT_DIR, *png = NULL;
    const char *only = NULL, *tag = "";
    int W = 96, H = 54;
    double max_distance = 0;
    bool pinhole = false;
    int views = 1, random_views = 0;
    uint64_t seed = 1;
    bool check = false;
    double hit_within = 0;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--views") && i + 1 < argc) {
            views = atoi(argv[++i]);
            if (views < 1) return 2;
            continue;
        }
        if (!strcmp(argv[i], "--random") && i + 1 < argc) {
            random_views = atoi(argv[++i]);
            if (random_views < 1) return 2;
            views = random_views;
            continue;
        }
        if (!strcmp(argv[i], "--seed") && i + 1 < argc) {
            seed = strtoull(argv[++i], NULL, 10);
            continue;
        }
        if (!strcmp(argv[i], "--hit-within") && i + 1 < argc) {
            hit_within = atof(argv[++i]);
            continue;
        }
        if (!strcmp(argv[i], "--check")) {
            check = true;
            continue;
        }
        if (!strcmp(argv[i], "--pinhole")) {
            pinhole = true;
            continue;
        }
        if (!strcmp(argv[i], "--png") && i + 1 < argc) png = argv[++i];
        else if (!strcmp(argv[i], "--max-distance") && i + 1 < argc) max_distance = atof(argv[++i]);
        else if (!strcmp(argv[i], "--set") && i + 1 < argc) only = argv[++i];
        else if (!strcmp(argv[i], "--tag") && i + 1 < argc) tag = argv[++i];
        else if (!strcmp(argv[i], "--size") && i + 1 < argc) {
            if (sscanf(argv[++i], "%dx%d", &W, &H) != 2) return 2;
        } else content = argv[i];
    }
    fs_error e;
    fs_gpu *g = NULL;
    fs_gpu_desc desc = FS_GPU_DESC_DEFAULT;
    if (fs_gpu_create(&desc, &g, &e) != FS_OK) {
        fprintf(stderr, "no GPU: %s\n", e.msg);
        return 1;
    }
    enum { MAXL = 8 };
    static const struct {
        const char *name, *smooth, *png;
        int nlevels;
        const char *levels[MAXL];
        const char *names[MAXL];
    } sets[] = {
        { "s3_dense", "s3_dense", "converge_s3d", 4, { "converge/s3d_tesseract", "converge/s3d_24cell", "converge/s3d_120cell", "converge/s3d_600cell" }, { "tesseract (8)", "24-cell (24)", "120-cell (120)", "600-cell (600)" } },
        { "s3", "s3", "converge_s3", 4, { "s3_tesseract", "s3_24cell", "s3_120cell", "s3_600cell" }, { "tesseract (8)", "24-cell (24)", "120-cell (120)", "600-cell (600)" } },
        { "cylinder", "cylinder", "converge_cyl", 4, { "cyl_k10", "cyl_k20", "cyl_k40", "cyl_k80" }, { "k = 10", "k = 20", "k = 40", "k = 80" } },
        /* the refinement study: the four regular ones and two edge-midpoint subdivision series */
        { "s3_refine", "s3_refine", "converge_s3r", 8, { "converge/s3r_tesseract", "converge/s3r_24cell", "converge/s3r_120cell", "converge/s3r_600cell", "converge/s3r_16cell", "converge/s3r_16cell_x8", "converge/s3r_16cell_x64", "converge/s3r_600cell_x8" }, { "tesseract (8)", "24-cell (24)", "120-cell (120)", "600-cell (600)", "16-cell (16)", "16-cell/8 (128)", "16-cell/64 (1024)", "600-cell/8 (4800)" } },
        /* the test's series (tests/smooth/CMakeLists.txt: --check) */
        { "s3_refine16", "s3_refine", "converge_s3r", 3, { "converge/s3r_16cell", "converge/s3r_16cell_x8", "converge/s3r_16cell_x64" }, { "16-cell (16)", "16-cell/8 (128)", "16-cell/64 (1024)" } },
        { "s3_refine600", "s3_refine", "converge_s3r", 2, { "converge/s3r_600cell", "converge/s3r_600cell_x8" }, { "600-cell (600)", "600-cell/8 (4800)" } },
        /* the next subdivision of each series: make_curved_levels.py --big DIR writes them (not in the
         * repository); run with a content dir whose curved/converge/ holds them */
        { "s3_refine_big", "s3_refine", "converge_s3r", 4, { "converge/s3r_16cell_x64", "converge/s3r_16cell_x512", "converge/s3r_600cell_x8", "converge/s3r_600cell_x64" }, { "16-cell/64 (1024)", "16-cell/512 (8192)", "600-cell/8 (4800)", "600-cell/64 (38400)" } },
        { "s3_refine_test", "s3_refine", "converge_s3r", 3, { "converge/s3r_16cell", "converge/s3r_16cell_x64", "converge/s3r_600cell_x8" }, { "16-cell (16)", "16-cell/64 (1024)", "600-cell/8 (4800)" } },
    };
    const int nsets = (int)(sizeof sets / sizeof sets[0]);
    printf("%-10s %-16s %12s %14s %18s %10s\n", "manifold", "approximation", "MAE (/255)", "mean max-ch", "pixels off >8/255", "time (s)");
    bool failed = false;
    for (int si = 0; si < nsets; si++) {
        if (only ? strcmp(only, sets[si].name) != 0 : si > 2) continue;
        double prev_mae = INFINITY;
        char path[1024];
        snprintf(path, sizeof path, "%s/smooth/%s.json", content, sets[si].smooth);
        fs_smooth_scene *s = NULL;
        if (fs_smooth_load(path, &s, &e) != FS_OK) {
            fprintf(stderr, "%s: %s\n", path, e.msg);
            return 1;
        }
        if (max_distance > 0) s->max_distance = max_distance;
        if (hit_within > 0) s->max_distance = hit_within;
        fs_frame *fs_ = fs_frame_create(W, H), *fg = fs_frame_create(W, H);
        for (int li = 0; li < sets[si].nlevels; li++) {
            snprintf(path, sizeof path, "%s/curved/%s.json", content, sets[si].levels[li]);
            fs_world *w = NULL;
            if (fs_level_load(path, &w, &e) != FS_OK) {
                fprintf(stderr, "%s: %s\n", path, e.msg);
                return 1;
            }
            if (max_distance > 0) w->render.max_distance = max_distance;
            /* --hit-within D: the polytope rays get 3 D (not the level's 2.04 pi R, which only costs
             * time): a room path is longer than the arc it maps to only where it runs steeply towards
             * or away from the origin, never by a factor near 3 on these approximations */
            if (hit_within > 0 && 3 * hit_within < w->render.max_distance) w->render.max_distance = 3 * hit_within;
            fs_gpu_scene *sc = NULL;
            if (fs_gpu_scene_create(g, w, &sc, &e) != FS_OK) {
                fprintf(stderr, "%s: %s\n", path, e.msg);
                return 1;
            }
            fs_gpu_render_desc rd = { 0 };
            fs_gpu_stats gs;
            fs_gpu_render(sc, &rd, fg, &gs, &e); /* warm-up: shader compilation */
            double coverage = 0, sum_mae = 0, sum_mean = 0, sum_off = 0, t_gpu = 0, t_smooth = 0, gpu_ms = 0, steps = 0;
            const fs_camera cam0 = w->camera;
            for (int vi = 0; vi < views; vi++) {
                /* the level's camera turned about its up (local), then the smooth camera to match */
                if (random_views) {
                    if (!random_view(s, w, seed, vi, 0.9, &w->camera)) {
                        fprintf(stderr, "%s: view %d: no room holds the camera point\n", path, vi);
                        return 1;
                    }
                } else {
                    double a = 2.0 * 3.14159265358979323846 * vi / views, left[3];
                    fs_camera_left(&cam0, left);
                    for (int k = 0; k < 3; k++) w->camera.view[k] = cos(a) * cam0.view[k] + sin(a) * left[k];
                }
                rd.camera = &w->camera;
                /* the smooth side, through the same camera rays (corresponding_camera) */
                fs_smooth_camera cam = pinhole ? s->camera : corresponding_camera(s, w);
                if (pinhole && vi > 0) continue;
                fs_smooth_stats st;
                double t0 = now_s();
                if (fs_smooth_render(s, &cam, fs_, 2, &st, NULL, NULL, &e) != FS_OK) {
                    fprintf(stderr, "%s\n", e.msg);
                    return 1;
                }
                t_smooth += now_s() - t0;
                steps += (double)st.steps / (double)st.rays;
                t0 = now_s();
                if (fs_gpu_render(sc, &rd, fg, &gs, &e) != FS_OK) {
                    fprintf(stderr, "%s\n", e.msg);
                    return 1;
                }
                t_gpu += now_s() - t0;
                gpu_ms += gs.gpu_ms;
                if (hit_within > 0) {
                    /* only what the smooth rays hit within hit_within counts; the polytope rays go on
                     * with the level's whole budget, so the pixels compared do not hang on where each
                     * side's budget ends (lengths in a room are shorter than on the sphere) */
                    long n = (long)W * H, kept = 0;
                    for (long i = 0; i < n; i++) {
                        if (fs_->id[i] != 0) {
                            kept++;
                            continue;
                        }
                        for (int k = 0; k < 3; k++) fg->rgb[3 * i + k] = fs_->rgb[3 * i + k];
                        fg->id[i] = 0;
                    }
                    coverage += (double)kept / n;
                }
                double mean, mae, off;
                diff(fs_, fg, &mean, &mae, &off);
                if (hit_within > 0 && coverage > 0) {
                    /* per compared pixel */
                    long n = (long)W * H, kept = 0;
                    for (long i = 0; i < n; i++) kept += fs_->id[i] != 0;
                    double f = kept ? (double)n / kept : 0;
                    mean *= f, mae *= f, off *= f;
                }
                sum_mae += mae;
                sum_mean += mean;
                sum_off += off;
                if (png && vi == 0) {
                    snprintf(path, sizeof path, "%s/%s%s_smooth_%s.png", png, sets[si].png, tag, strrchr(sets[si].levels[li], '/') ? strrchr(sets[si].levels[li], '/') + 1 : sets[si].levels[li]);
                    fs_frame_write_png(fs_, path, &e);
                    snprintf(path, sizeof path, "%s/%s%s_%s.png", png, sets[si].png, tag, strrchr(sets[si].levels[li], '/') ? strrchr(sets[si].levels[li], '/') + 1 : sets[si].levels[li]);
                    fs_frame_write_png(fg, path, &e);
                }
            }
            int nv = pinhole ? 1 : views;
            if (s->M.kind == FS_SMOOTH_SPHERE3) {
                double edge, dev;
                fineness(w, s->M.r[0], &edge, &dev);
                if (hit_within > 0) printf("%-10s %-16s compared: %.1f%% of the pixels (smooth hit within %g)\n", sets[si].name, sets[si].names[li], 100 * coverage / nv, hit_within);
                printf("%-10s %-16s rooms %5d, longest edge %.4f R, max distance from the sphere %.5f R\n", sets[si].name, sets[si].names[li], w->npolytopes, edge, dev);
            }
            if (check && li > 0 && !(sum_mae / nv < prev_mae)) {
                fprintf(stderr, "FAIL: %s: MAE %.3f of %s is not below %.3f of %s\n", sets[si].name, sum_mae / nv, sets[si].names[li], prev_mae, sets[si].names[li - 1]);
                failed = true;
            }
            prev_mae = sum_mae / nv;
            printf("%-10s %-16s %12.2f %14.2f %17.2f%% %10.3f   (GPU %s, %.1f ms on the device; smooth tracer %.2f s, %.0f steps per ray; %d view(s))\n",
                   sets[si].name, sets[si].names[li], sum_mae / nv, sum_mean / nv, 100 * sum_off / nv, t_gpu / nv, fs_gpu_device(g)->name,
                   gpu_ms / nv, t_smooth / nv, steps / nv, nv);
            fs_gpu_scene_destroy(sc);
            fs_world_destroy(w);
        }
        fs_frame_destroy(fs_);
        fs_frame_destroy(fg);
        fs_smooth_destroy(s);
    }
    fs_gpu_destroy(g);
    if (fs_gpu_validation_message_count() > 0) {
        fprintf(stderr, "FAIL: %u Vulkan validation message(s)\n", fs_gpu_validation_message_count());
        failed = true;
    }
    return failed ? 1 : 0;
}
