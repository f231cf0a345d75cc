/* table2.c - the paper's Table 2 (Section 7.1): the cost of illumination's major components on the
 * cylinder 3-manifold S^1 x R^2 in R^4 with 1K triangles spread uniformly, against ten concatenated
 * 3-polytopes approximating it (100 triangles each; content/tools/make_curved_levels.py writes both).
 *   smooth: one ray forced through N marching steps (default 1M); at every step the eq. 4 hit test
 *           against all 1K prisms (no culling, as the paper) and one projection (Newton + the
 *           direction carried to the new point). Each component is timed in its own loop.
 *   polytopes: one ray forced through N polytope visits (one marching step per polytope: the exit
 *           facet), the hit test against the visited polytope's 100 triangles (engine/light's
 *           object test, Moller-Trumbore in local coordinates), and N door crossings (the gluing
 *           isometry applied to position and direction).
 * The prism tests take minutes for 1M steps on a shared CPU: --hit-steps H (default 20000) times H
 * steps and scales the sum to N, which it says. Prints the paper's figures beside ours and the ratios.
 * usage: fs_table2 [--steps N] [--hit-steps H] [CONTENT_DIR] */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fs_level.h"
#include "fs_smooth.h"
#include "fs_world.h"
#include "light_local.h"

static double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t); /* CPU time: the machine is shared */
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static volatile double g_sink;

int main(int argc, char **argv)
{
    long N = 1000000, H = 20000;
    const char *content = getenv("FS_CONTENT_DIR") ? getenv("FS_CONTENT_DIR") : FS_BENCH_CONTENT_DIR;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--steps") && i + 1 < argc) N = atol(argv[++i]);
        else if (!strcmp(argv[i], "--hit-steps") && i + 1 < argc) H = atol(argv[++i]);
        else content = argv[i];
    }
    if (N < 1 || H < 1) {
        fprintf(stderr, "usage: fs_table2 [--steps N] [--hit-steps H] [CONTENT_DIR]\n");
        return 2;
    }
    if (H > N) H = N;
    char sp[1024], lp[1024];
    snprintf(sp, sizeof sp, "%s/smooth/table2_cylinder.json", content);
    snprintf(lp, sizeof lp, "%s/curved/table2_ring10.json", content);
    fs_error e;
    fs_smooth_scene *s = NULL;
    fs_world *w = NULL;
    if (fs_smooth_load(sp, &s, &e) != FS_OK || fs_level_load(lp, &w, &e) != FS_OK) {
        char msg[1400];
        fs_error_format(&e, msg, sizeof msg);
        fprintf(stderr, "fs_table2: %s\n", msg);
        return 1;
    }
    const fs_smooth_manifold *M = &s->M;
    int n = M->n;
    double h = s->step;

    /* ---- the smooth manifold ---- */
    /* (1) marching: s' = s + h r */
    fs_vec x = s->camera.pos, d = s->camera.view;
    double t0 = now_s();
    for (long i = 0; i < N; i++) {
        x = fs_vmad(n, x, d, h);
        if ((i & 1023) == 0) x = s->camera.pos; /* keep it near the manifold; the cost is the add */
    }
    double ms_march = 1e3 * (now_s() - t0);
    g_sink = x.v[0];
    /* (2) hit tests: every prism at every step, along the real path (H steps, scaled to N) */
    x = s->camera.pos;
    d = s->camera.view;
    long hits = 0;
    double ms_hit_sum = 0;
    for (long i = 0; i < H; i++) {
        double ta = now_s(), g;
        for (int p = 0; p < s->nprims; p++) hits += fs_smooth_prim_test(s, p, x, d, h, false, &g);
        ms_hit_sum += 1e3 * (now_s() - ta);
        fs_smooth_step(M, &x, &d, h);
    }
    double ms_hit = ms_hit_sum * (double)N / (double)H;
    /* (3) projections: project s + h r and carry r (the paper's "projection" of Fig. 2d) */
    x = s->camera.pos;
    d = s->camera.view;
    t0 = now_s();
    for (long i = 0; i < N; i++) fs_smooth_step(M, &x, &d, h);
    double ms_proj = 1e3 * (now_s() - t0);
    g_sink = x.v[1];

    /* ---- ten concatenated polytopes ---- */
    /* The walk is recorded first (state at each visit), then each component is timed in its own loop
     * over the recorded states, as on the manifold. */
    typedef struct visit {
        int poly, facet;
        double x[3], d[3], te;
    } visit;
    visit *vs = malloc(sizeof *vs * (size_t)N);
    if (!vs) {
        fprintf(stderr, "fs_table2: out of memory\n");
        return 1;
    }
    int poly = w->camera.polytope, skip = -1;
    double px[3] = { w->camera.pos[0], w->camera.pos[1], w->camera.pos[2] }, pd[3] = { 1, 0, 0 };
    for (long i = 0; i < N; i++) {
        visit *v = &vs[i];
        v->poly = poly;
        memcpy(v->x, px, sizeof px);
        memcpy(v->d, pd, sizeof pd);
        v->facet = fs_polytope_exit(&w->polytopes[poly], px, pd, skip, &v->te);
        double xe[3] = { px[0] + v->te * pd[0], px[1] + v->te * pd[1], px[2] + v->te * pd[2] };
        int di = v->facet >= 0 ? fs_world_door_at(w, poly, v->facet, xe, 1e-6) : -1;
        if (di < 0) {
            fprintf(stderr, "fs_table2: the ray left the ring at visit %ld\n", i);
            return 1;
        }
        const fs_door *D = &w->doors[di];
        for (int r = 0; r < 3; r++) {
            px[r] = D->xform[r][0] * xe[0] + D->xform[r][1] * xe[1] + D->xform[r][2] * xe[2] + D->xform[r][3];
            pd[r] = D->xform[r][0] * v->d[0] + D->xform[r][1] * v->d[1] + D->xform[r][2] * v->d[2];
        }
        poly = D->to;
        skip = D->to_facet;
    }
    /* (1) marching: one step per polytope, the exit through the facet planes */
    t0 = now_s();
    double acc = 0;
    for (long i = 0; i < N; i++) {
        double te;
        acc += fs_polytope_exit(&w->polytopes[vs[i].poly], vs[i].x, vs[i].d, -1, &te) + te;
    }
    double ms_step = 1e3 * (now_s() - t0);
    /* (2) the visited polytope's triangles */
    long tri_hits = 0;
    t0 = now_s();
    for (long i = 0; i < N; i++) {
        double tt;
        tri_hits += light__nearest_object(w, vs[i].poly, vs[i].x, vs[i].d, 1e-6, vs[i].te, &tt) >= 0;
    }
    double ms_tri = 1e3 * (now_s() - t0);
    /* (3) crossings: the door at the exit point and its isometry */
    t0 = now_s();
    for (long i = 0; i < N; i++) {
        const visit *v = &vs[i];
        double xe[3] = { v->x[0] + v->te * v->d[0], v->x[1] + v->te * v->d[1], v->x[2] + v->te * v->d[2] };
        const fs_door *D = &w->doors[fs_world_door_at(w, v->poly, v->facet, xe, 1e-6)];
        for (int r = 0; r < 3; r++)
            acc += D->xform[r][0] * xe[0] + D->xform[r][1] * xe[1] + D->xform[r][2] * xe[2] + D->xform[r][3] +
                   D->xform[r][0] * v->d[0] + D->xform[r][1] * v->d[1] + D->xform[r][2] * v->d[2];
    }
    double ms_cross = 1e3 * (now_s() - t0);
    g_sink = acc;
    free(vs);

    int tris_per_room = 0;
    for (int o = w->polytopes[0].first_object; o < w->polytopes[0].first_object + w->polytopes[0].object_count; o++)
        tris_per_room += w->objects[o].kind == FS_OBJ_MESH ? w->objects[o].tri_count : 1;
    printf("Table 2 (ms; one ray, %ld steps / polytope visits; CPU, one thread; the paper: Ryzen 7 3800X)\n", N);
    printf("%-26s %-36s %14s %12s %8s\n", "", "component", "ours", "paper", "ratio");
    char nl[32];
    if (N % 1000000 == 0) snprintf(nl, sizeof nl, "%ldM", N / 1000000);
    else snprintf(nl, sizeof nl, "%ld", N);
    char c1[128];
    snprintf(c1, sizeof c1, "%s ray marching steps", nl);
    printf("%-26s %-36s %14.4f %12.4f %8.3f\n", "original 3-manifold", c1, ms_march, 0.6851, ms_march / 0.6851);
    char lbl[128];
    snprintf(lbl, sizeof lbl, "%s ray hit tests x %dK prisms", nl, s->nprims / 1000);
    printf("%-26s %-36s %14.1f %12.1f %8.3f   (timed over %ld steps, scaled)\n", "", lbl, ms_hit, 31914.8, ms_hit / 31914.8, H);
    printf("%-26s %-36s %14.4f %12.4f %8.3f\n", "", (snprintf(c1, sizeof c1, "%s projections", nl), c1), ms_proj, 20.0344, ms_proj / 20.0344);
    printf("%-26s %-36s %14.4f %12.4f %8.3f\n", "concatenated 3-polytopes", (snprintf(c1, sizeof c1, "%s ray marching steps", nl), c1), ms_step, 0.7689, ms_step / 0.7689);
    snprintf(lbl, sizeof lbl, "%s ray hit tests x %d triangles", nl, tris_per_room);
    printf("%-26s %-36s %14.1f %12.1f %8.3f\n", "", lbl, ms_tri, 1565.5, ms_tri / 1565.5);
    printf("%-26s %-36s %14.4f %12.4f %8.3f\n", "", (snprintf(c1, sizeof c1, "%s crossings over polytopes", nl), c1), ms_cross, 2.8176, ms_cross / 2.8176);
    printf("hit tests, smooth / polytopes: ours %.1fx, paper %.1fx; whole step: ours %.1fx, paper %.1fx\n",
           ms_hit / fmax(ms_tri, 1e-9), 31914.8 / 1565.5, (ms_march + ms_hit + ms_proj) / fmax(ms_step + ms_tri + ms_cross, 1e-9),
           (0.6851 + 31914.8 + 20.0344) / (0.7689 + 1565.5 + 2.8176));
    printf("(%d prisms, %ld smooth hits over %ld steps; %ld triangle hits over %ld visits; CPU time of this thread; marching step of the manifold %.3g, the ray goes round the ring %.0f times)\n",
           s->nprims, hits, H, tri_hits, N, h, (double)N / w->npolytopes);
    fs_smooth_destroy(s);
    fs_world_destroy(w);
    return 0;
}
