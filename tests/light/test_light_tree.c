/* test_light_tree.c - the light tree (engine/light/fs_light_tree.h, docs/lighting.md "The light
 * tree") against the CPU shadow ray fs_light_visible, on levels with many paths per polytope (the
 * bench levels at 2 and 4 crossings: 37 and 385 paths in the room; a 2-torus, m = 2, and a corridor
 * glued to itself through a patch, m = 2 and m = 3, whose windows are parts of the patch). At random points inside the polytopes, with random normals and materials:
 *  - no dropped path: every path the shadow ray finds LIT that faces the point has a positive bound
 *    at its leaf and at every node above it;
 *  - the bound holds: each node's bound is at least the summed weight (r + g + b of the Phong term)
 *    of its lit paths, and at least the sum of its children's bounds (what makes a
 *    sampled path's u / pdf stay under its cut node's bound);
 *  - the lit boxes cull: a good share of (node, point) pairs get bound 0 where some path faces;
 *  - the check can fail: with the leaves' lit boxes shrunk to a tenth, it finds dropped paths. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fs_level.h"
#include "fs_light.h"
#include "fs_light_tree.h"
#include "fs_test.h"
#include "fs_world.h"
#include <stdbool.h>

typedef struct tree_stats {
    long long points, open, nodes_checked, culled, dropped, bound_low, child_sum_low;
    double worst_ratio; /* least bound / open weight over nodes with open weight */
} tree_stats;

static double rnd01(unsigned long long *s)
{
    return fs_test_rand(s);
}

/* The open weight of each path at q (0 when closed, facing away or beyond the budget). */
static double path_weight(const fs_world *w, const fs_light_paths *lp, int path, int poly, const double q[3],
                          const double N[3], const double kdc[3], const double ksc[3], double spec)
{
    double lpos[3], dist = 0;
    fs_light_vis v = fs_light_visible(w, lp, path, poly, q, NULL, lpos, &dist);
    /* LIT only: a BLOCKED walk stops at the object, before it has checked the rest of the doors */
    if (v != FS_LIGHT_LIT) return 0.0;
    if (dist > lp->max_distance) return 0.0;
    double ndl = 0;
    for (int k = 0; k < 3; k++) ndl += N[k] * (lpos[k] - q[k]) / dist;
    if (!(ndl > 0)) return 0.0;
    const fs_light *L = &w->lights[lp->paths[path].light];
    double att = L->intensity / (1.0 + L->falloff * dist * dist), sum = 0;
    for (int c = 0; c < 3; c++) sum += L->color[c] * att * (kdc[c] * ndl + ksc[c] * spec);
    return sum;
}

/* Checks the subtree of code c (>= 0 node, < 0 leaf): returns its bound, adds its open weight to
 * *open_w; dropped: open paths under a zero bound. */
static double check_rec(const fs_light_tree_node *nodes, const fs_light_tree_node *leaf, int c, const double *pw,
                        const double q[3], const double N[3], double kd, double ks, double maxd, double *open_w,
                        tree_stats *ts)
{
    if (c < 0) {
        int k = -c - 1;
        double b = fs_light_tree_bound(&leaf[k], q, N, kd, ks, maxd);
        *open_w += pw[k];
        if (pw[k] > 0 && !(b > 0)) {
            ts->dropped++;
            if (getenv("TREE_DEBUG"))
                fprintf(stderr, "drop slot %d q %g %g %g box %g %g %g .. %g %g %g light %g %g %g\n", k, q[0], q[1], q[2], leaf[k].rlo[0],
                        leaf[k].rlo[1], leaf[k].rlo[2], leaf[k].rhi[0], leaf[k].rhi[1], leaf[k].rhi[2], leaf[k].lo[0], leaf[k].lo[1], leaf[k].lo[2]);
        }
        if (pw[k] > b * (1 + 1e-9) + 1e-12) ts->bound_low++;
        return b;
    }
    const fs_light_tree_node *n = &nodes[c];
    double b = fs_light_tree_bound(n, q, N, kd, ks, maxd), w0 = 0, w1 = 0;
    double b0 = check_rec(nodes, leaf, n->child[0], pw, q, N, kd, ks, maxd, &w0, ts);
    double b1 = check_rec(nodes, leaf, n->child[1], pw, q, N, kd, ks, maxd, &w1, ts);
    double ow = w0 + w1;
    *open_w += ow;
    ts->nodes_checked++;
    if (!(b > 0)) ts->culled++;
    if (ow > 0 && !(b > 0)) ts->dropped++;
    if (ow > b * (1 + 1e-9) + 1e-12) ts->bound_low++;
    if (b0 + b1 > b * (1 + 1e-9) + 1e-12) ts->child_sum_low++;
    if (ow > 0 && b / ow < ts->worst_ratio) ts->worst_ratio = b / ow;
    return b;
}

/* shrink: the leaves' lit boxes shrunk about their centres to this fraction (1: as built). */
static tree_stats check_level(const fs_world *w, const fs_light_paths *lp, int points, unsigned long long seed,
                              double shrink)
{
    tree_stats ts;
    memset(&ts, 0, sizeof ts);
    ts.worst_ratio = INFINITY;
    unsigned long long st = seed;
    for (int poly = 0; poly < lp->npolytopes; poly++) {
        int n = lp->poly_count[poly], first = lp->poly_first[poly];
        if (n < 9) continue;
        fs_light_tree_node *nodes = malloc(sizeof *nodes * (size_t)n), *leaf = malloc(sizeof *leaf * (size_t)n);
        double *pw = malloc(sizeof *pw * (size_t)n);
        fs_error err = { 0 };
        CHECK(nodes && leaf && pw);
        if (!nodes || !leaf || !pw || fs_light_tree_build(w, lp, poly, nodes, leaf, &err) != FS_OK) {
            CHECK(!"tree build");
            free(nodes);
            free(leaf);
            free(pw);
            continue;
        }
        if (shrink < 1)
            for (int k = 0; k < n; k++)
                for (int j = 0; j < 3; j++) {
                    double c = 0.5 * (leaf[k].rlo[j] + leaf[k].rhi[j]), h = 0.5 * (leaf[k].rhi[j] - leaf[k].rlo[j]);
                    leaf[k].rlo[j] = c - shrink * h;
                    leaf[k].rhi[j] = c + shrink * h;
                }
        const fs_polytope *P = &w->polytopes[poly];
        for (int i = 0; i < points; i++) {
            /* a random interior point (a random convex combination of the vertices), normal, material */
            double q[3] = { 0, 0, 0 }, tw = 0, N[3] = { 0, 0, 0 }, nl = 0;
            for (int v = 0; v < P->nverts; v++) {
                double a = -log(1e-12 + rnd01(&st));
                a = a * a * a; /* spread towards the walls */
                tw += a;
                for (int k = 0; k < 3; k++) q[k] += a * P->verts[v][k];
            }
            for (int k = 0; k < 3; k++) q[k] /= tw;
            for (int k = 0; k < w->m; k++) {
                N[k] = 2 * rnd01(&st) - 1;
                nl += N[k] * N[k];
            }
            nl = sqrt(nl);
            if (!(nl > 1e-3)) continue;
            for (int k = 0; k < 3; k++) N[k] /= nl;
            double kdc[3], ksc[3], kd = 0, ks = 0, spec = rnd01(&st);
            for (int c = 0; c < 3; c++) {
                kdc[c] = rnd01(&st);
                ksc[c] = i % 2 ? 0.0 : rnd01(&st);
                kd += kdc[c];
                ks += ksc[c];
            }
            for (int k = 0; k < n; k++) {
                pw[k] = path_weight(w, lp, first + k, poly, q, N, kdc, ksc, spec);
                if (pw[k] > 0) ts.open++;
            }
            double ow = 0;
            check_rec(nodes, leaf, 0, pw, q, N, kd, ks, lp->max_distance, &ow, &ts);
            ts.points++;
        }
        free(nodes);
        free(leaf);
        free(pw);
    }
    return ts;
}

/* Synthetic worlds (the world API, as tests/light/test_light.c builds them): a box room glued to
 * itself, whole facets or a patch. */
static fs_world *synth(int m, bool patch, int crossings, double dist)
{
    fs_world *w = fs_world_create(m);
    fs_material mat;
    memset(&mat, 0, sizeof mat);
    strcpy(mat.name, "wall");
    mat.diffuse[0] = mat.diffuse[1] = mat.diffuse[2] = 0.8f;
    fs_error err;
    CHECK(fs_world_add_material(w, &mat, NULL, &err) == FS_OK);
    double sz[3] = { 4, 4, m == 3 ? 3 : 0 };
    int P = -1;
    CHECK(fs_world_add_box(w, "cell", sz, 0, &P, &err) == FS_OK);
    if (patch) {
        /* the periodic corridor of test_light: +x to -x through the patch y in [1.5, 2.5] */
        double pa[4][3], pb[4][3];
        int np = m == 3 ? 4 : 2;
        double uv[4][2] = { { 1.5, 0 }, { 2.5, 0 }, { 2.5, 3 }, { 1.5, 3 } };
        for (int i = 0; i < np; i++) {
            pa[i][0] = 4;
            pb[i][0] = 0;
            pa[i][1] = pb[i][1] = uv[i][0];
            pa[i][2] = pb[i][2] = m == 3 ? uv[i][1] : 0.0;
        }
        CHECK(fs_world_add_door(w, P, FS_BOX_PX, np, (const double(*)[3])pa, P, FS_BOX_NX, np, (const double(*)[3])pb, NULL,
                                NULL, &err) == FS_OK);
    } else {
        CHECK(fs_world_add_door(w, P, FS_BOX_PX, 0, NULL, P, FS_BOX_NX, 0, NULL, NULL, NULL, &err) == FS_OK);
        CHECK(fs_world_add_door(w, P, FS_BOX_PY, 0, NULL, P, FS_BOX_NY, 0, NULL, NULL, NULL, &err) == FS_OK);
    }
    double pos[3] = { 1, 1.4, m == 3 ? 1.5 : 0 };
    float col[3] = { 1, 0.8f, 0.6f };
    CHECK(fs_world_add_light(w, P, pos, col, 1.0f, 0.05f, &err) == FS_OK);
    for (int k = 0; k < 3; k++) w->camera.pos[k] = w->polytopes[P].centroid[k];
    w->camera.polytope = P;
    w->render.max_crossings = crossings;
    w->render.max_distance = dist;
    fs_status st = fs_world_finalize(w, &err);
    if (st) fprintf(stderr, "finalize: %s\n", err.msg);
    CHECK(st == FS_OK);
    return w;
}

int main(int argc, char **argv)
{
    const char *content = argc > 1 ? argv[1] : "content";
    static const struct {
        const char *level;
        int crossings;
        int points;
    } cases[] = {
        { "bench_lattice", 4, 40 },
        { "bench_lattice", 2, 40 },
        { "bench_torus3", 4, 40 },
        { "torus m=2", 6, 100 },
        { "corridor m=2", 12, 100 },
        { "corridor m=3", 12, 60 },
    };
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        char path[1024];
        snprintf(path, sizeof path, "%s/levels/%s.json", content, cases[c].level);
        fs_world *w = NULL;
        fs_error err = { 0 };
        if (strchr(cases[c].level, '=')) {
            int m = strstr(cases[c].level, "m=2") ? 2 : 3;
            w = synth(m, strstr(cases[c].level, "corridor") != NULL, cases[c].crossings, 60);
        } else if (fs_level_load(path, &w, &err) != FS_OK) {
            fprintf(stderr, "%s: %s\n", path, err.msg);
            CHECK(!"level load");
            continue;
        }
        fs_light_config cfg = fs_light_config_default();
        cfg.max_crossings = cases[c].crossings;
        cfg.min_attenuation = strchr(cases[c].level, '=') ? 0.0 : 1.0 / 256.0;
        fs_light_paths *lp = NULL;
        if (fs_light_paths_build(w, &cfg, &lp, &err) != FS_OK) {
            fprintf(stderr, "%s: paths: %s\n", path, err.msg);
            CHECK(!"paths");
            fs_world_destroy(w);
            continue;
        }
        int mx = 0;
        for (int p = 0; p < lp->npolytopes; p++)
            if (lp->poly_count[p] > mx) mx = lp->poly_count[p];
        tree_stats ts = check_level(w, lp, cases[c].points, 1234567 + c, 1.0);
        printf("%-14s %d crossings, up to %d paths per polytope: %lld points, %lld open facing paths, %lld node checks "
               "(%lld culled, %.0f%%), least bound / open weight %.3g; dropped %lld, bound under weight %lld, "
               "under children's sum %lld\n",
               cases[c].level, cases[c].crossings, mx, ts.points, ts.open, ts.nodes_checked, ts.culled,
               100.0 * (double)ts.culled / (double)(ts.nodes_checked ? ts.nodes_checked : 1), ts.worst_ratio, ts.dropped,
               ts.bound_low, ts.child_sum_low);
        CHECK(mx > 8);
        CHECK(ts.points > 0 && ts.open > 0);
        CHECK(ts.culled > 0);
        CHECK_EQ_INT(ts.dropped, 0);
        CHECK_EQ_INT(ts.bound_low, 0);
        CHECK_EQ_INT(ts.child_sum_low, 0);
        if (c == 0) {
            tree_stats bad = check_level(w, lp, cases[c].points, 1234567 + c, 0.1);
            printf("%-14s with the leaves' lit boxes shrunk to 0.1: dropped %lld (must be > 0: the check can fail)\n",
                   cases[c].level, bad.dropped);
            CHECK(bad.dropped > 0);
        }
        fs_light_paths_destroy(lp);
        fs_world_destroy(w);
    }
    return TEST_RESULT();
}
