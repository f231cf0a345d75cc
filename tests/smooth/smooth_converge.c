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
 * (orthonormal frame) instead of the ray-for-ray corresponding one (corresponding_camera). */
#include <math.h>
#include <stdbool.h>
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

int main(int argc, char **argv)
{
    const char *content = FS_TEST_CONTENT_DIR, *png = NULL;
    const char *only = NULL, *tag = "";
    int W = 96, H = 54;
    double max_distance = 0;
    bool pinhole = false;
    int views = 1;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--views") && i + 1 < argc) {
            views = atoi(argv[++i]);
            if (views < 1) return 2;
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
    static const struct {
        const char *smooth, *png;
        const char *levels[4];
        const char *names[4];
    } sets[3] = {
        { "s3_dense", "converge_s3d", { "converge/s3d_tesseract", "converge/s3d_24cell", "converge/s3d_120cell", "converge/s3d_600cell" }, { "tesseract (8)", "24-cell (24)", "120-cell (120)", "600-cell (600)" } },
        { "s3", "converge_s3", { "s3_tesseract", "s3_24cell", "s3_120cell", "s3_600cell" }, { "tesseract (8)", "24-cell (24)", "120-cell (120)", "600-cell (600)" } },
        { "cylinder", "converge_cyl", { "cyl_k10", "cyl_k20", "cyl_k40", "cyl_k80" }, { "k = 10", "k = 20", "k = 40", "k = 80" } },
    };
    printf("%-10s %-16s %12s %14s %18s %10s\n", "manifold", "approximation", "MAE (/255)", "mean max-ch", "pixels off >8/255", "time (s)");
    for (int si = 0; si < 3; si++) {
        if (only && strcmp(only, sets[si].smooth)) continue;
        char path[1024];
        snprintf(path, sizeof path, "%s/smooth/%s.json", content, sets[si].smooth);
        fs_smooth_scene *s = NULL;
        if (fs_smooth_load(path, &s, &e) != FS_OK) {
            fprintf(stderr, "%s: %s\n", path, e.msg);
            return 1;
        }
        if (max_distance > 0) s->max_distance = max_distance;
        fs_frame *fs_ = fs_frame_create(W, H), *fg = fs_frame_create(W, H);
        for (int li = 0; li < 4; li++) {
            snprintf(path, sizeof path, "%s/curved/%s.json", content, sets[si].levels[li]);
            fs_world *w = NULL;
            if (fs_level_load(path, &w, &e) != FS_OK) {
                fprintf(stderr, "%s: %s\n", path, e.msg);
                return 1;
            }
            if (max_distance > 0) w->render.max_distance = max_distance;
            fs_gpu_scene *sc = NULL;
            if (fs_gpu_scene_create(g, w, &sc, &e) != FS_OK) {
                fprintf(stderr, "%s: %s\n", path, e.msg);
                return 1;
            }
            fs_gpu_render_desc rd = { 0 };
            fs_gpu_stats gs;
            fs_gpu_render(sc, &rd, fg, &gs, &e); /* warm-up: shader compilation */
            double sum_mae = 0, sum_mean = 0, sum_off = 0, t_gpu = 0, t_smooth = 0, gpu_ms = 0, steps = 0;
            const fs_camera cam0 = w->camera;
            for (int vi = 0; vi < views; vi++) {
                /* the level's camera turned about its up (local), then the smooth camera to match */
                double a = 2.0 * 3.14159265358979323846 * vi / views, left[3];
                fs_camera_left(&cam0, left);
                for (int k = 0; k < 3; k++) w->camera.view[k] = cos(a) * cam0.view[k] + sin(a) * left[k];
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
                double mean, mae, off;
                diff(fs_, fg, &mean, &mae, &off);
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
            printf("%-10s %-16s %12.2f %14.2f %17.2f%% %10.3f   (GPU %s, %.1f ms on the device; smooth tracer %.2f s, %.0f steps per ray; %d view(s))\n",
                   sets[si].smooth, sets[si].names[li], sum_mae / nv, sum_mean / nv, 100 * sum_off / nv, t_gpu / nv, fs_gpu_device(g)->name,
                   gpu_ms / nv, t_smooth / nv, steps / nv, nv);
            fs_gpu_scene_destroy(sc);
            fs_world_destroy(w);
        }
        fs_frame_destroy(fs_);
        fs_frame_destroy(fg);
        fs_smooth_destroy(s);
    }
    fs_gpu_destroy(g);
    return 0;
}
