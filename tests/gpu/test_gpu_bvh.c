/* test_gpu_bvh.c - the GPU tracer's BVH on the CPU (engine/gpu/fs_gpu_bvh.c), no Vulkan:
 *  - tree sanity: every primitive in exactly one leaf, leaves within max_leaf, every box contains its
 *    children and its primitives, depth below the traversal stack, SAH cost far below a single leaf;
 *    coincident primitives (no SAH split possible) and a long thin chain still respect the depth bound;
 *  - a scene of two rooms with a random-triangle mesh used three times (once in its own coordinates,
 *    twice rotated and moved, one of them in the other room), spheres and boxes: the mesh is stored
 *    once, and on random rays the BVH traversal (the C twin of trace.comp) finds the same closest hit
 *    as brute force over the same packed scene (bit for bit), the same as brute force in double over
 *    the world's own triangles (within float precision), and the shadow-ray any-hit agrees. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fs_gpu_local.h"
#include "fs_test.h"

static uint64_t g_rng = 0x9e3779b97f4a7c15ull;
static double urand(void)
{
    g_rng ^= g_rng << 13;
    g_rng ^= g_rng >> 7;
    g_rng ^= g_rng << 17;
    return (double)(g_rng >> 11) * (1.0 / 9007199254740992.0);
}

static bool box_contains(const fs_gpu_bvh_node *outer, const float lo[3], const float hi[3])
{
    return outer->lo.x <= lo[0] && outer->lo.y <= lo[1] && outer->lo.z <= lo[2] &&
           outer->hi.x >= hi[0] && outer->hi.y >= hi[1] && outer->hi.z >= hi[2];
}

/* Structure checks of a tree over boxes lo/hi; returns the number of problems. */
static int check_tree(const fs_gpu_bvh *b, const float (*lo)[3], const float (*hi)[3], uint32_t n, uint32_t max_leaf, bool strict_leaf)
{
    int bad = 0;
    char *seen = calloc(n, 1);
    uint32_t leaf_prims = 0;
    for (uint32_t i = 0; i < b->nnodes; i++) {
        const fs_gpu_bvh_node *nd = &b->nodes[i];
        uint32_t first = (uint32_t)nd->lo.w, cnt = (uint32_t)nd->hi.w;
        if (cnt > 0) {
            if (strict_leaf && cnt > max_leaf) bad++;
            if (first + cnt > n) {
                bad++;
                continue;
            }
            for (uint32_t k = first; k < first + cnt; k++) {
                uint32_t p = b->order[k];
                if (p >= n || seen[p]) {
                    bad++;
                    continue;
                }
                seen[p] = 1;
                leaf_prims++;
                if (!box_contains(nd, lo[p], hi[p])) bad++;
            }
        } else {
            if (first < 1 || first + 1 >= b->nnodes) {
                bad++;
                continue;
            }
            for (int c = 0; c < 2; c++) {
                const fs_gpu_bvh_node *ch = &b->nodes[first + c];
                float clo[3] = { ch->lo.x, ch->lo.y, ch->lo.z }, chi[3] = { ch->hi.x, ch->hi.y, ch->hi.z };
                if (!box_contains(nd, clo, chi)) bad++;
            }
        }
    }
    if (leaf_prims != n) bad++;
    if (b->depth >= FS_GPU_BVH_STACK - 1) bad++;
    free(seen);
    return bad;
}

static void test_tree_sanity(void)
{
    fs_error err = { 0 };
    enum { N = 20000 };
    float(*lo)[3] = malloc(N * sizeof *lo), (*hi)[3] = malloc(N * sizeof *hi);
    /* random small boxes */
    for (int i = 0; i < N; i++)
        for (int k = 0; k < 3; k++) {
            float c = (float)(10 * urand()), h = (float)(0.02 * urand());
            lo[i][k] = c - h;
            hi[i][k] = c + h;
        }
    fs_gpu_bvh b;
    CHECK(fs_gpu_bvh_build((const float(*)[3])lo, (const float(*)[3])hi, N, 4, &b, &err) == FS_OK);
    CHECK_EQ_INT(check_tree(&b, (const float(*)[3])lo, (const float(*)[3])hi, N, 4, true), 0);
    double cost = fs_gpu_bvh_sah_cost(&b);
    printf("random boxes: %u nodes, depth %d, SAH cost %.1f (a single leaf: %d)\n", b.nnodes, b.depth, cost, N);
    CHECK(cost < 0.01 * N); /* ~log n node visits: far below a leaf of everything */
    CHECK(b.depth <= 3 * 15);
    fs_gpu_bvh_free(&b);

    /* every box the same: no split has a cost advantage, median splits keep the depth bounded */
    for (int i = 0; i < N; i++)
        for (int k = 0; k < 3; k++) {
            lo[i][k] = 1;
            hi[i][k] = 2;
        }
    CHECK(fs_gpu_bvh_build((const float(*)[3])lo, (const float(*)[3])hi, N, 4, &b, &err) == FS_OK);
    CHECK_EQ_INT(check_tree(&b, (const float(*)[3])lo, (const float(*)[3])hi, N, 4, false), 0);
    printf("coincident boxes: %u nodes, depth %d\n", b.nnodes, b.depth);
    fs_gpu_bvh_free(&b);

    /* an exponentially spaced chain: SAH alone would peel one box per level */
    for (int i = 0; i < N; i++) {
        float x = (float)pow(1.001, i);
        for (int k = 0; k < 3; k++) {
            lo[i][k] = k == 0 ? x : 0;
            hi[i][k] = k == 0 ? x * 1.0001f : 1;
        }
    }
    CHECK(fs_gpu_bvh_build((const float(*)[3])lo, (const float(*)[3])hi, N, 4, &b, &err) == FS_OK);
    CHECK_EQ_INT(check_tree(&b, (const float(*)[3])lo, (const float(*)[3])hi, N, 4, true), 0);
    printf("chain: %u nodes, depth %d (stack %d)\n", b.nnodes, b.depth, FS_GPU_BVH_STACK);
    fs_gpu_bvh_free(&b);

    CHECK(fs_gpu_bvh_build((const float(*)[3])lo, (const float(*)[3])hi, 0, 4, &b, &err) == FS_ERR_VALUE);
    free(lo);
    free(hi);

    /* enough boxes that the root's right subtree is built on a second thread and appended */
    const int NB = 100000;
    lo = malloc(NB * sizeof *lo);
    hi = malloc(NB * sizeof *hi);
    CHECK(lo && hi);
    for (int i = 0; i < NB; i++)
        for (int k = 0; k < 3; k++) {
            float c = (float)(10 * urand()), h = (float)(0.02 * urand());
            lo[i][k] = c - h;
            hi[i][k] = c + h;
        }
    CHECK(fs_gpu_bvh_build((const float(*)[3])lo, (const float(*)[3])hi, NB, 4, &b, &err) == FS_OK);
    CHECK_EQ_INT(check_tree(&b, (const float(*)[3])lo, (const float(*)[3])hi, NB, 4, true), 0);
    printf("random boxes (two build threads): %u nodes, depth %d, SAH cost %.1f\n", b.nnodes, b.depth, fs_gpu_bvh_sah_cost(&b));
    CHECK(fs_gpu_bvh_sah_cost(&b) < 0.01 * NB);
    fs_gpu_bvh_free(&b);
    free(lo);
    free(hi);
}

/* ---- the scene ---- */
enum { NT = 1500 };
static double g_verts[3 * NT][3];
static int g_tris[NT][3];

static void rot_apply(const double R[3][3], const double t[3], const double x[3], double y[3])
{
    for (int i = 0; i < 3; i++) y[i] = R[i][0] * x[0] + R[i][1] * x[1] + R[i][2] * x[2] + t[i];
}

/* Closest hit over the world's own triangles of polytope poly's objects, in double. */
static double world_brute(const fs_world *w, int poly, const double o[3], const double d[3])
{
    double best = INFINITY;
    for (int i = 0; i < w->nobjects; i++) {
        const fs_object *ob = &w->objects[i];
        if (ob->polytope != poly) continue;
        if (ob->kind == FS_OBJ_SPHERE) {
            double oc[3] = { o[0] - ob->center[0], o[1] - ob->center[1], o[2] - ob->center[2] };
            double b = oc[0] * d[0] + oc[1] * d[1] + oc[2] * d[2], c = oc[0] * oc[0] + oc[1] * oc[1] + oc[2] * oc[2] - ob->radius * ob->radius;
            double h = b * b - c;
            if (h >= 0) {
                double t = -b - sqrt(h);
                if (t <= 1e-6) t = -b + sqrt(h);
                if (t > 1e-6 && t < best) best = t;
            }
        } else if (ob->kind == FS_OBJ_BOX) {
            double tn = -INFINITY, tf = INFINITY;
            for (int k = 0; k < 3; k++) {
                double inv = 1.0 / (d[k] == 0 ? 1e-30 : d[k]);
                double t0 = (ob->bmin[k] - o[k]) * inv, t1 = (ob->bmax[k] - o[k]) * inv;
                tn = fmax(tn, fmin(t0, t1));
                tf = fmin(tf, fmax(t0, t1));
            }
            if (tf >= tn && tf > 1e-6) {
                double t = tn > 1e-6 ? tn : tf;
                if (t < best) best = t;
            }
        } else {
            for (int k = 0; k < ob->tri_count; k++) {
                const fs_tri *tr = &w->tris[ob->first_tri + k];
                double e1[3], e2[3], p[3], s[3], q[3];
                for (int c = 0; c < 3; c++) {
                    e1[c] = tr->v[1][c] - tr->v[0][c];
                    e2[c] = tr->v[2][c] - tr->v[0][c];
                    s[c] = o[c] - tr->v[0][c];
                }
                p[0] = d[1] * e2[2] - d[2] * e2[1];
                p[1] = d[2] * e2[0] - d[0] * e2[2];
                p[2] = d[0] * e2[1] - d[1] * e2[0];
                double det = e1[0] * p[0] + e1[1] * p[1] + e1[2] * p[2];
                if (fabs(det) < 1e-14) continue;
                double u = (s[0] * p[0] + s[1] * p[1] + s[2] * p[2]) / det;
                if (u < 0 || u > 1) continue;
                q[0] = s[1] * e1[2] - s[2] * e1[1];
                q[1] = s[2] * e1[0] - s[0] * e1[2];
                q[2] = s[0] * e1[1] - s[1] * e1[0];
                double v = (d[0] * q[0] + d[1] * q[1] + d[2] * q[2]) / det;
                if (v < 0 || u + v > 1) continue;
                double t = (e2[0] * q[0] + e2[1] * q[1] + e2[2] * q[2]) / det;
                if (t > 1e-6 && t < best) best = t;
            }
        }
    }
    return best;
}

static void test_scene(void)
{
    fs_error err = { 0 };
    fs_world *w = fs_world_create(3);
    fs_material mat = { .name = "m", .diffuse = { 0.5f, 0.5f, 0.5f } };
    int mi, r0, r1;
    CHECK(fs_world_add_material(w, &mat, &mi, &err) == FS_OK);
    const double size[3] = { 20, 20, 20 };
    CHECK(fs_world_add_box(w, "a", size, mi, &r0, &err) == FS_OK);
    CHECK(fs_world_add_box(w, "b", size, mi, &r1, &err) == FS_OK);
    /* a cloud of random triangles around (5,5,5), radius ~3 */
    for (int i = 0; i < NT; i++) {
        double c[3];
        for (int k = 0; k < 3; k++) c[k] = 5 + 6 * (urand() - 0.5);
        for (int v = 0; v < 3; v++) {
            for (int k = 0; k < 3; k++) g_verts[3 * i + v][k] = c[k] + (v ? 0.3 * (urand() - 0.5) : 0);
            g_tris[i][v] = 3 * i + v;
        }
    }
    CHECK(fs_world_add_mesh(w, r0, 3 * NT, (const double(*)[3])g_verts, NT, (const int(*)[3])g_tris, mi, "cloud", &err) == FS_OK);
    /* the same cloud rotated (about an oblique axis) and moved: once more in room a, once in room b */
    double ax[3] = { 1, 2, 2 }, ang = 0.7;
    for (int k = 0; k < 3; k++) ax[k] /= 3;
    double cs = cos(ang), sn = sin(ang), R[3][3];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            R[i][j] = (i == j ? cs : 0) + (1 - cs) * ax[i] * ax[j] +
                      sn * (i == 0   ? (j == 1 ? -ax[2] : j == 2 ? ax[1]
                                                                 : 0)
                            : i == 1 ? (j == 0 ? ax[2] : j == 2 ? -ax[0]
                                                                : 0)
                                     : (j == 0 ? -ax[1] : j == 1 ? ax[0]
                                                                 : 0));
    static double moved[3 * NT][3];
    double c0[3] = { 5, 5, 5 }, rc[3], t[3];
    rot_apply(R, (double[3]){ 0, 0, 0 }, c0, rc);
    for (int k = 0; k < 3; k++) t[k] = 14 - rc[k];
    for (int i = 0; i < 3 * NT; i++) rot_apply(R, t, g_verts[i], moved[i]);
    CHECK(fs_world_add_mesh(w, r0, 3 * NT, (const double(*)[3])moved, NT, (const int(*)[3])g_tris, mi, "cloud2", &err) == FS_OK);
    CHECK(fs_world_add_mesh(w, r1, 3 * NT, (const double(*)[3])moved, NT, (const int(*)[3])g_tris, mi, "cloud3", &err) == FS_OK);
    CHECK(fs_world_add_sphere(w, r0, (double[3]){ 15, 4, 5 }, 1.5, mi, "ball", &err) == FS_OK);
    CHECK(fs_world_add_box_object(w, r0, (double[3]){ 3, 14, 3 }, (double[3]){ 6, 17, 8 }, mi, "crate", &err) == FS_OK);
    CHECK(fs_world_add_sphere(w, r1, (double[3]){ 4, 4, 4 }, 2, mi, "ball2", &err) == FS_OK);
    w->camera = (fs_camera){ .polytope = 0, .pos = { 10, 10, 10 }, .view = { 1, 0, 0 }, .up = { 0, 0, 1 }, .fov_deg = 60 };
    if (fs_world_finalize(w, &err) != FS_OK) {
        fprintf(stderr, "finalize: %s\n", err.msg);
        CHECK(0);
        fs_world_destroy(w);
        return;
    }

    fs_gpu_host_scene hs;
    if (fs_gpu_host_scene_build(w, &hs, &err) != FS_OK) {
        fprintf(stderr, "scene: %s\n", err.msg);
        CHECK(0);
        fs_world_destroy(w);
        return;
    }
    fs_gpu_bvh_stats bs = hs.bvh_stats;
    printf("scene: %u nodes, %u meshes + %u instances, %u of %u triangles stored, %.1f KiB, %.2f ms, max depth %d\n",
           bs.nodes, bs.meshes, bs.instances, bs.tris_stored, bs.tris_world, bs.bytes / 1024.0, bs.build_ms, bs.max_depth);
    CHECK_EQ_INT(bs.meshes, 1);
    CHECK_EQ_INT(bs.instances, 2);
    CHECK_EQ_INT(bs.tris_stored, NT);
    CHECK_EQ_INT(bs.tris_world, 3 * NT);
    CHECK_EQ_INT(hs.ntris, NT);

    int rays = 6000, hits = 0, bad_same = 0, bad_world = 0, bad_any = 0, ties = 0;
    for (int r = 0; r < rays; r++) {
        int poly = r % 3 == 2 ? 1 : 0;
        double od[3], dd[3];
        for (int k = 0; k < 3; k++) od[k] = 0.5 + 19 * urand();
        if (r % 2 == 0) { /* aimed at a random triangle's centroid of a random object */
            const fs_object *meshes[4];
            int nm = 0;
            for (int i = 0; i < w->nobjects && nm < 4; i++)
                if (w->objects[i].polytope == poly && w->objects[i].kind == FS_OBJ_MESH) meshes[nm++] = &w->objects[i];
            const fs_object *o = meshes[(int)(urand() * nm) % nm];
            const fs_tri *tr = &w->tris[o->first_tri + (int)(urand() * o->tri_count) % o->tri_count];
            for (int k = 0; k < 3; k++) dd[k] = (tr->v[0][k] + tr->v[1][k] + tr->v[2][k]) / 3 - od[k];
        } else {
            for (int k = 0; k < 3; k++) dd[k] = urand() - 0.5;
            if (r % 10 == 1) dd[r % 3] = 0; /* axis-parallel components */
        }
        double len = sqrt(dd[0] * dd[0] + dd[1] * dd[1] + dd[2] * dd[2]);
        for (int k = 0; k < 3; k++) dd[k] /= len;
        float o[3] = { (float)od[0], (float)od[1], (float)od[2] }, d[3] = { (float)dd[0], (float)dd[1], (float)dd[2] };
        uint32_t ob1, tr1, ob2, tr2;
        float t1 = fs_gpu_bvh_hit_objects(&hs, (uint32_t)poly, o, d, INFINITY, false, &ob1, &tr1);
        float t2 = fs_gpu_bvh_hit_objects_brute(&hs, (uint32_t)poly, o, d, INFINITY, &ob2, &tr2);
        if (t1 != t2 || (t1 != INFINITY && ob1 != ob2)) {
            if (bad_same++ < 5) fprintf(stderr, "ray %d: bvh t %.9g obj %u tri %u, brute t %.9g obj %u tri %u\n", r, t1, ob1, tr1, t2, ob2, tr2);
        } else if (t1 != INFINITY && tr1 != tr2) ties++;
        if (t1 != INFINITY) hits++;
        double od2[3] = { o[0], o[1], o[2] }, dd2[3] = { d[0], d[1], d[2] };
        double tw = world_brute(w, poly, od2, dd2);
        bool ok_world = (tw == INFINITY) == (t1 == INFINITY) && (tw == INFINITY || fabs(tw - t1) <= 1e-4 * (1 + tw));
        if (!ok_world) bad_world++;
        /* shadow ray: any blocker before tmax */
        float tmax = t2 == INFINITY ? (float)(30 * urand()) : (float)(t2 * (0.5 + urand()));
        uint32_t ob3, tr3;
        float ta = fs_gpu_bvh_hit_objects(&hs, (uint32_t)poly, o, d, tmax, true, &ob3, &tr3);
        if ((ta < tmax) != (t2 < tmax)) bad_any++;
    }
    printf("rays %d: %d hit; bvh vs brute (same floats) %d differ, %d ties on another triangle at the same t; "
           "vs double over the world's triangles %d differ; any-hit %d differ\n",
           rays, hits, bad_same, ties, bad_world, bad_any);
    CHECK(hits > rays / 3);
    CHECK_EQ_INT(bad_same, 0);
    CHECK(bad_world <= rays / 1000); /* grazing rays at triangle edges may round either way in float */
    CHECK_EQ_INT(bad_any, 0);
    fs_gpu_host_scene_free(&hs);
    fs_world_destroy(w);
}

int main(void)
{
    setvbuf(stdout, NULL, _IONBF, 0);
    test_tree_sanity();
    test_scene();
    return TEST_RESULT();
}
