/* fs_gpu_bvh.c - binned-SAH BVH build, mesh instancing and the C traversal (fs_gpu_bvh.h). */
#include <float.h>
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fs_gpu_bvh.h"
#include "fs_gpu_local.h"

#define BVH__BINS 16

/* One primitive as the builder moves it: its box, centroid and index. The records are partitioned
 * in place, so every pass over a node's range reads memory in order (870K triangles: the random
 * index-to-box lookups of a build by index array cost most of its time). */
typedef struct bvh__prim {
    float lo[3], hi[3], cen[3];
    uint32_t id;
} bvh__prim;

typedef struct bvh__builder {
    bvh__prim *p;
    fs_gpu_bvh *out;
    uint32_t max_leaf;
    bool split_thread; /* the root's right subtree may go to a second thread (bvh__build_node) */
} bvh__builder;

/* Below this many primitives the root's right subtree is built on the calling thread. */
#define BVH__THREAD_MIN 16384

static double bvh__area(const float lo[3], const float hi[3])
{
    double e[3];
    for (int i = 0; i < 3; i++) e[i] = hi[i] > lo[i] ? (double)hi[i] - lo[i] : 0.0;
    return 2.0 * (e[0] * e[1] + e[1] * e[2] + e[2] * e[0]);
}

static void bvh__grow(float lo[3], float hi[3], const float plo[3], const float phi[3])
{
    for (int i = 0; i < 3; i++) {
        if (plo[i] < lo[i]) lo[i] = plo[i];
        if (phi[i] > hi[i]) hi[i] = phi[i];
    }
}

static void bvh__empty(float lo[3], float hi[3])
{
    for (int i = 0; i < 3; i++) {
        lo[i] = FLT_MAX;
        hi[i] = -FLT_MAX;
    }
}

static int bvh__ceil_log2(uint32_t v)
{
    int k = 0;
    while (((uint64_t)1 << k) < v) k++;
    return k;
}

static bool bvh__reserve(fs_gpu_bvh *b, uint32_t want)
{
    if (want <= b->cap) return true;
    uint32_t cap = b->cap ? b->cap : 64;
    while (cap < want) cap *= 2;
    fs_gpu_bvh_node *n = realloc(b->nodes, (size_t)cap * sizeof *n);
    if (!n) return false;
    b->nodes = n;
    b->cap = cap;
    return true;
}

/* Pads a box outwards: 2^-20 of its size plus 2^-21 of its largest coordinate (a few ulps), so the
 * slab test never rejects a triangle hit that rounding put on the box's boundary. */
static void bvh__set_box(fs_gpu_bvh_node *n, const float lo[3], const float hi[3])
{
    float big = 0, ext = 0;
    for (int i = 0; i < 3; i++) {
        big = fmaxf(big, fmaxf(fabsf(lo[i]), fabsf(hi[i])));
        ext = fmaxf(ext, hi[i] - lo[i]);
    }
    float pad = ext * 9.5367e-7f + big * 4.7684e-7f + 1e-30f;
    n->lo = (fs_gpu_vec4){ lo[0] - pad, lo[1] - pad, lo[2] - pad, 0 };
    n->hi = (fs_gpu_vec4){ hi[0] + pad, hi[1] + pad, hi[2] + pad, 0 };
}

/* Partial sort of idx[l..r] (inclusive) so that idx[k] has the k-th centroid coordinate on axis,
 * smaller ones before it, larger after (Hoare's selection). */
static void bvh__nth(bvh__builder *B, int axis, int64_t l, int64_t r, int64_t k)
{
    bvh__prim *P = B->p;
    while (l < r) {
        float pv = P[(l + r) / 2].cen[axis];
        int64_t i = l, j = r;
        while (i <= j) {
            while (P[i].cen[axis] < pv) i++;
            while (P[j].cen[axis] > pv) j--;
            if (i <= j) {
                bvh__prim t = P[i];
                P[i] = P[j];
                P[j] = t;
                i++;
                j--;
            }
        }
        if (k <= j) r = j;
        else if (k >= i) l = i;
        else return;
    }
}

static bool bvh__build_node(bvh__builder *B, uint32_t ni, uint32_t begin, uint32_t end, int depth);

/* The right subtree of the root, built into its own node array on a second thread: it partitions
 * only its own range of the shared primitive records, so the two threads never touch the same
 * memory; bvh__append then moves its nodes behind the left subtree's. */
typedef struct bvh__job {
    bvh__builder B;
    fs_gpu_bvh tree;
    uint32_t begin, end;
    bool ok;
} bvh__job;

static void *bvh__job_run(void *arg)
{
    bvh__job *j = arg;
    j->tree.nnodes = 1;
    j->ok = bvh__reserve(&j->tree, 2 * ((j->end - j->begin) / j->B.max_leaf) + 3) && bvh__build_node(&j->B, 0, j->begin, j->end, 1);
    return NULL;
}

/* Puts tree t (built for node `at` of out) into out: its root at `at`, the rest appended, child
 * indices moved along (leaf ranges index the shared records and stay). */
static bool bvh__append(fs_gpu_bvh *out, uint32_t at, const fs_gpu_bvh *t)
{
    uint32_t base = out->nnodes;
    if (!bvh__reserve(out, base + t->nnodes - 1)) return false;
    for (uint32_t k = 0; k < t->nnodes; k++) {
        fs_gpu_bvh_node n = t->nodes[k];
        if (n.hi.w == 0) n.lo.w = (float)(base + (uint32_t)n.lo.w - 1);
        out->nodes[k == 0 ? at : base + k - 1] = n;
    }
    out->nnodes = base + t->nnodes - 1;
    if (t->depth > out->depth) out->depth = t->depth;
    return true;
}

/* Builds node `ni` over idx[begin, end) at `depth`; returns false when out of memory. The same tree
 * whether or not the root's right subtree is built on a second thread (only the node order differs). */
static bool bvh__build_node(bvh__builder *B, uint32_t ni, uint32_t begin, uint32_t end, int depth)
{
    fs_gpu_bvh *out = B->out;
    if (depth > out->depth) out->depth = depth;
    float blo[3], bhi[3], clo[3], chi[3];
    bvh__empty(blo, bhi);
    bvh__empty(clo, chi);
    const bvh__prim *P = B->p;
    for (uint32_t i = begin; i < end; i++) {
        bvh__grow(blo, bhi, P[i].lo, P[i].hi);
        bvh__grow(clo, chi, P[i].cen, P[i].cen);
    }
    bvh__set_box(&out->nodes[ni], blo, bhi);
    uint32_t n = end - begin;
    /* The remaining depth a balanced split needs; near the stack limit only median splits. */
    uint32_t leaves_needed = (n + B->max_leaf - 1) / B->max_leaf;
    bool force_median = depth + bvh__ceil_log2(leaves_needed) >= FS_GPU_BVH_STACK - 2;
    bool leaf = n <= 1;
    int best_axis = -1, best_bin = -1;
    double best_cost = INFINITY;
    if (!leaf && !force_median) {
        double parent_area = bvh__area(blo, bhi);
        /* one pass bins the range on all three axes */
        uint32_t cnt3[3][BVH__BINS] = { { 0 } };
        float lo3[3][BVH__BINS][3], hi3[3][BVH__BINS][3], scale3[3];
        for (int axis = 0; axis < 3; axis++) {
            for (int k = 0; k < BVH__BINS; k++) bvh__empty(lo3[axis][k], hi3[axis][k]);
            float ext = chi[axis] - clo[axis];
            scale3[axis] = ext > 0 ? BVH__BINS / ext : 0.0f;
        }
        for (uint32_t i = begin; i < end; i++) {
            for (int axis = 0; axis < 3; axis++) {
                int k = (int)((P[i].cen[axis] - clo[axis]) * scale3[axis]);
                if (k >= BVH__BINS) k = BVH__BINS - 1;
                if (k < 0) k = 0;
                cnt3[axis][k]++;
                bvh__grow(lo3[axis][k], hi3[axis][k], P[i].lo, P[i].hi);
            }
        }
        for (int axis = 0; axis < 3; axis++) {
            float ext = chi[axis] - clo[axis];
            if (!(ext > 0)) continue;
            uint32_t *cnt = cnt3[axis];
            float(*lo)[3] = lo3[axis], (*hi)[3] = hi3[axis];
            double right_area[BVH__BINS];
            uint32_t right_cnt[BVH__BINS];
            float rlo[3], rhi[3];
            bvh__empty(rlo, rhi);
            uint32_t rc = 0;
            for (int k = BVH__BINS - 1; k > 0; k--) {
                bvh__grow(rlo, rhi, lo[k], hi[k]);
                rc += cnt[k];
                right_area[k] = bvh__area(rlo, rhi);
                right_cnt[k] = rc;
            }
            float llo[3], lhi[3];
            bvh__empty(llo, lhi);
            uint32_t lc = 0;
            for (int k = 0; k < BVH__BINS - 1; k++) {
                bvh__grow(llo, lhi, lo[k], hi[k]);
                lc += cnt[k];
                if (lc == 0 || right_cnt[k + 1] == 0) continue;
                double c = 1.0 + (bvh__area(llo, lhi) * lc + right_area[k + 1] * right_cnt[k + 1]) / parent_area;
                if (c < best_cost) {
                    best_cost = c;
                    best_axis = axis;
                    best_bin = k;
                }
            }
        }
        if (n <= B->max_leaf && !(best_cost < (double)n)) leaf = true;
    }
    uint32_t mid = begin;
    if (!leaf) {
        if (best_axis >= 0 && !force_median) {
            float scale = BVH__BINS / (chi[best_axis] - clo[best_axis]);
            uint32_t i = begin, j = end;
            bvh__prim *Q = B->p;
            while (i < j) {
                int k = (int)((Q[i].cen[best_axis] - clo[best_axis]) * scale);
                if (k >= BVH__BINS) k = BVH__BINS - 1;
                if (k <= best_bin) i++;
                else {
                    j--;
                    bvh__prim t = Q[i];
                    Q[i] = Q[j];
                    Q[j] = t;
                }
            }
            mid = i;
        }
        if (mid == begin || mid == end) {
            /* Object median along the widest centroid axis (also: every centroid coincides). */
            if (n <= B->max_leaf && !force_median) leaf = true;
            else {
                int axis = 0;
                for (int a = 1; a < 3; a++)
                    if (chi[a] - clo[a] > chi[axis] - clo[axis]) axis = a;
                mid = begin + n / 2;
                bvh__nth(B, axis, begin, (int64_t)end - 1, mid);
            }
        }
    }
    if (leaf) {
        out->nodes[ni].lo.w = (float)begin;
        out->nodes[ni].hi.w = (float)n;
        return true;
    }
    uint32_t left = out->nnodes;
    if (!bvh__reserve(out, left + 2)) return false;
    out->nnodes += 2;
    out->nodes[ni].lo.w = (float)left;
    out->nodes[ni].hi.w = 0;
    if (depth == 0 && B->split_thread && end - mid >= BVH__THREAD_MIN) {
        bvh__job *j = calloc(1, sizeof *j);
        pthread_t th;
        if (j) {
            j->B = (bvh__builder){ .p = B->p, .out = &j->tree, .max_leaf = B->max_leaf };
            j->begin = mid;
            j->end = end;
        }
        if (j && pthread_create(&th, NULL, bvh__job_run, j) == 0) {
            bool ok = bvh__build_node(B, left, begin, mid, depth + 1);
            pthread_join(th, NULL);
            ok = ok && j->ok && bvh__append(out, left + 1, &j->tree);
            free(j->tree.nodes);
            free(j);
            return ok;
        }
        free(j); /* no thread: build it here */
    }
    return bvh__build_node(B, left, begin, mid, depth + 1) && bvh__build_node(B, left + 1, mid, end, depth + 1);
}

void fs_gpu_bvh_free(fs_gpu_bvh *b)
{
    if (!b) return;
    free(b->nodes);
    free(b->order);
    memset(b, 0, sizeof *b);
}

fs_status fs_gpu_bvh_build(const float (*lo)[3], const float (*hi)[3], uint32_t n, uint32_t max_leaf,
                           fs_gpu_bvh *out, fs_error *err)
{
    memset(out, 0, sizeof *out);
    if (n == 0) return fs_error_set(err, FS_ERR_VALUE, "fs_gpu_bvh: no primitives");
    if (n >= FS_GPU_BVH_MAX_INDEX) return fs_error_set(err, FS_ERR_LIMIT, "fs_gpu_bvh: %u primitives (at most %d)", n, FS_GPU_BVH_MAX_INDEX - 1);
    if (max_leaf < 1) max_leaf = 1;
    bvh__builder B = { .out = out, .max_leaf = max_leaf, .split_thread = true };
    B.p = malloc((size_t)n * sizeof *B.p);
    uint32_t *order = malloc((size_t)n * sizeof *order);
    bool ok = B.p && order && bvh__reserve(out, 2 * (n / max_leaf) + 3);
    if (ok) {
        for (uint32_t i = 0; i < n; i++) {
            B.p[i].id = i;
            for (int k = 0; k < 3; k++) {
                B.p[i].lo[k] = lo[i][k];
                B.p[i].hi[k] = hi[i][k];
                B.p[i].cen[k] = 0.5f * (lo[i][k] + hi[i][k]);
            }
        }
        out->nnodes = 1;
        ok = bvh__build_node(&B, 0, 0, n, 0);
    }
    if (ok)
        for (uint32_t i = 0; i < n; i++) order[i] = B.p[i].id;
    free(B.p);
    if (!ok) {
        free(order);
        fs_gpu_bvh_free(out);
        return fs_error_set(err, FS_ERR_NOMEM, "fs_gpu_bvh: out of memory (%u primitives)", n);
    }
    out->order = order;
    out->nprims = n;
    if ((uint64_t)out->nnodes >= FS_GPU_BVH_MAX_INDEX) {
        fs_gpu_bvh_free(out);
        return fs_error_set(err, FS_ERR_LIMIT, "fs_gpu_bvh: too many nodes");
    }
    return FS_OK;
}

double fs_gpu_bvh_sah_cost(const fs_gpu_bvh *b)
{
    if (!b->nnodes) return 0;
    float rlo[3] = { b->nodes[0].lo.x, b->nodes[0].lo.y, b->nodes[0].lo.z };
    float rhi[3] = { b->nodes[0].hi.x, b->nodes[0].hi.y, b->nodes[0].hi.z };
    double ra = bvh__area(rlo, rhi), c = 0;
    if (!(ra > 0)) ra = 1;
    for (uint32_t i = 0; i < b->nnodes; i++) {
        const fs_gpu_bvh_node *n = &b->nodes[i];
        float lo[3] = { n->lo.x, n->lo.y, n->lo.z }, hi[3] = { n->hi.x, n->hi.y, n->hi.z };
        double a = bvh__area(lo, hi) / ra;
        c += a * (n->hi.w > 0 ? (double)n->hi.w : 1.0);
    }
    return c;
}

/* ---- the scene: instances, bottom levels, top levels ---- */

/* Frame of triangle t of a mesh: columns e1, e2 and the normal scaled to length sqrt(|e1 x e2|)
 * (so that a similarity of scale s scales all three by s). false when degenerate. */
static bool bvh__tri_frame(const fs_tri *t, double F[3][3])
{
    double e1[3], e2[3], n[3];
    for (int i = 0; i < 3; i++) {
        e1[i] = t->v[1][i] - t->v[0][i];
        e2[i] = t->v[2][i] - t->v[0][i];
    }
    n[0] = e1[1] * e2[2] - e1[2] * e2[1];
    n[1] = e1[2] * e2[0] - e1[0] * e2[2];
    n[2] = e1[0] * e2[1] - e1[1] * e2[0];
    double len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (!(len > 1e-300)) return false;
    double s = 1.0 / sqrt(len);
    for (int i = 0; i < 3; i++) {
        F[i][0] = e1[i];
        F[i][1] = e2[i];
        F[i][2] = n[i] * s;
    }
    return true;
}

static bool bvh__inv3(const double A[3][3], double R[3][3])
{
    double det = A[0][0] * (A[1][1] * A[2][2] - A[1][2] * A[2][1]) - A[0][1] * (A[1][0] * A[2][2] - A[1][2] * A[2][0]) +
                 A[0][2] * (A[1][0] * A[2][1] - A[1][1] * A[2][0]);
    if (!(fabs(det) > 1e-300)) return false;
    double id = 1.0 / det;
    R[0][0] = (A[1][1] * A[2][2] - A[1][2] * A[2][1]) * id;
    R[0][1] = (A[0][2] * A[2][1] - A[0][1] * A[2][2]) * id;
    R[0][2] = (A[0][1] * A[1][2] - A[0][2] * A[1][1]) * id;
    R[1][0] = (A[1][2] * A[2][0] - A[1][0] * A[2][2]) * id;
    R[1][1] = (A[0][0] * A[2][2] - A[0][2] * A[2][0]) * id;
    R[1][2] = (A[0][2] * A[1][0] - A[0][0] * A[1][2]) * id;
    R[2][0] = (A[1][0] * A[2][1] - A[1][1] * A[2][0]) * id;
    R[2][1] = (A[0][1] * A[2][0] - A[0][0] * A[2][1]) * id;
    R[2][2] = (A[0][0] * A[1][1] - A[0][1] * A[1][0]) * id;
    return true;
}

/* Is mesh object b an affine image of mesh object a, vertex for vertex (same triangle order)? Then
 * M, t map b's coordinates into a's (x_a = M x_b + t). The tolerance is 1e-6 of b's size: the
 * instance then traces a's triangles, which are b's to well below float precision of the scene. */
static bool bvh__same_mesh(const fs_world *w, const fs_object *a, const fs_object *b, double M[3][3], double t[3])
{
    if (a->tri_count != b->tri_count || a->tri_count <= 0) return false;
    const fs_tri *ta = &w->tris[a->first_tri], *tb = &w->tris[b->first_tri];
    /* an instance traces a's triangles with a's texture coordinates: they must be b's too */
    if (a->has_uv != b->has_uv) return false;
    for (int k = 0; a->has_uv && k < a->tri_count; k++)
        if (memcmp(ta[k].uv, tb[k].uv, sizeof ta[k].uv) != 0) return false;
    double Fa[3][3], Fb[3][3], Fbi[3][3];
    int k0 = -1;
    for (int k = 0; k < a->tri_count && k0 < 0; k++)
        if (bvh__tri_frame(&ta[k], Fa) && bvh__tri_frame(&tb[k], Fb) && bvh__inv3(Fb, Fbi)) k0 = k;
    if (k0 < 0) return false;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) M[i][j] = Fa[i][0] * Fbi[0][j] + Fa[i][1] * Fbi[1][j] + Fa[i][2] * Fbi[2][j];
    for (int i = 0; i < 3; i++)
        t[i] = ta[k0].v[0][i] - (M[i][0] * tb[k0].v[0][0] + M[i][1] * tb[k0].v[0][1] + M[i][2] * tb[k0].v[0][2]);
    double size = 0;
    for (int i = 0; i < 3; i++) size = fmax(size, b->bmax[i] - b->bmin[i]);
    double tol = 1e-6 * size + 1e-12;
    for (int k = 0; k < a->tri_count; k++)
        for (int v = 0; v < 3; v++)
            for (int i = 0; i < 3; i++) {
                const double *x = tb[k].v[v];
                double y = M[i][0] * x[0] + M[i][1] * x[1] + M[i][2] * x[2] + t[i];
                if (!(fabs(y - ta[k].v[v][i]) <= tol)) return false;
            }
    return true;
}

typedef struct bvh__nodes {
    fs_gpu_bvh_node *v;
    uint32_t n, cap;
} bvh__nodes;

static bool bvh__push(bvh__nodes *a, uint32_t count)
{
    if (a->n + count <= a->cap) {
        a->n += count;
        return true;
    }
    uint32_t cap = a->cap ? a->cap : 256;
    while (cap < a->n + count) cap *= 2;
    fs_gpu_bvh_node *v = realloc(a->v, (size_t)cap * sizeof *v);
    if (!v) return false;
    a->v = v;
    a->cap = cap;
    a->n += count;
    return true;
}

/* Copies tree t into a: its root into slot `root`, the other nodes appended (local i >= 1 goes to
 * base + i - 1). prim_map (may be NULL) rewrites a leaf's first primitive: top levels have leaves of
 * one object and point at the object itself. */
static bool bvh__place(bvh__nodes *a, uint32_t root, const fs_gpu_bvh *t, const uint32_t *prim_map, uint32_t prim_offset)
{
    uint32_t base = a->n;
    if (t->nnodes > 1 && !bvh__push(a, t->nnodes - 1)) return false;
    for (uint32_t i = 0; i < t->nnodes; i++) {
        fs_gpu_bvh_node n = t->nodes[i];
        if (n.hi.w > 0) {
            if (prim_map) n.lo.w = (float)(prim_map[(uint32_t)n.lo.w] + prim_offset);
        } else {
            n.lo.w = (float)(base + (uint32_t)n.lo.w - 1);
        }
        a->v[i == 0 ? root : base + i - 1] = n;
    }
    return true;
}

static double bvh__now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

fs_status fs_gpu_bvh_scene_build(const fs_world *w, fs_gpu_host_scene *s, fs_error *err)
{
    double t0 = bvh__now_ms();
    fs_status st = FS_OK;
    bvh__nodes A = { 0 };
    uint32_t nobj = (uint32_t)w->nobjects;
    fs_gpu_instance *inst = calloc((size_t)nobj + 1, sizeof *inst);
    int32_t *canon = malloc(((size_t)nobj + 1) * sizeof *canon); /* the object whose triangles a mesh uses */
    int32_t *delta = calloc((size_t)nobj + 1, sizeof *delta);
    uint32_t ntris_stored = 0;
    fs_gpu_tri *tris = malloc(((size_t)w->ntris + 1) * sizeof *tris);
    uint32_t *tri_src = malloc(((size_t)w->ntris + 1) * sizeof *tri_src);
    float(*lo)[3] = malloc(((size_t)(w->ntris > w->nobjects ? w->ntris : w->nobjects) + 1) * sizeof *lo);
    float(*hi)[3] = malloc(((size_t)(w->ntris > w->nobjects ? w->ntris : w->nobjects) + 1) * sizeof *hi);
    fs_gpu_bvh_stats stats = { 0 };
    if (!inst || !canon || !delta || !tris || !tri_src || !lo || !hi || !bvh__push(&A, s->npolytopes)) {
        st = fs_error_set(err, FS_ERR_NOMEM, "fs_gpu_bvh: out of memory");
        goto done;
    }
    memset(A.v, 0, (size_t)A.n * sizeof *A.v);

    /* Bottom levels: one per distinct mesh, in the coordinates of its first use. */
    for (uint32_t i = 0; i < nobj; i++) {
        const fs_object *o = &w->objects[i];
        canon[i] = -1;
        inst[i] = (fs_gpu_instance){ .row0 = { 1, 0, 0, 0 }, .row1 = { 0, 1, 0, 0 }, .row2 = { 0, 0, 1, 0 }, .identity = 1 };
        if (o->kind != FS_OBJ_MESH || o->tri_count <= 0) continue;
        double M[3][3], t[3];
        for (uint32_t j = 0; j < i; j++) {
            if (canon[j] != (int32_t)j || !bvh__same_mesh(w, &w->objects[j], o, M, t)) continue;
            canon[i] = (int32_t)j;
            bool ident = true;
            for (int r = 0; r < 3; r++)
                for (int c = 0; c < 3; c++) ident = ident && M[r][c] == (r == c ? 1.0 : 0.0);
            ident = ident && t[0] == 0 && t[1] == 0 && t[2] == 0;
            inst[i] = inst[j];
            inst[i].identity = ident ? 1u : 0u;
            inst[i].row0 = (fs_gpu_vec4){ (float)M[0][0], (float)M[0][1], (float)M[0][2], (float)t[0] };
            inst[i].row1 = (fs_gpu_vec4){ (float)M[1][0], (float)M[1][1], (float)M[1][2], (float)t[1] };
            inst[i].row2 = (fs_gpu_vec4){ (float)M[2][0], (float)M[2][1], (float)M[2][2], (float)t[2] };
            delta[i] = o->first_tri - w->objects[j].first_tri;
            stats.instances++;
            break;
        }
        if (canon[i] >= 0) continue;
        canon[i] = (int32_t)i;
        /* bounds of the float triangles the GPU tests (as fs_gpu_host_scene_build packs them) */
        for (int k = 0; k < o->tri_count; k++) {
            const fs_gpu_tri *g = &s->tris[o->first_tri + k];
            float v[3][3] = { { g->v0.x, g->v0.y, g->v0.z },
                              { g->v0.x + g->e1.x, g->v0.y + g->e1.y, g->v0.z + g->e1.z },
                              { g->v0.x + g->e2.x, g->v0.y + g->e2.y, g->v0.z + g->e2.z } };
            bvh__empty(lo[k], hi[k]);
            for (int c = 0; c < 3; c++) bvh__grow(lo[k], hi[k], v[c], v[c]);
        }
        fs_gpu_bvh b;
        if ((st = fs_gpu_bvh_build((const float(*)[3])lo, (const float(*)[3])hi, (uint32_t)o->tri_count, 4, &b, err)) != FS_OK) goto done;
        uint32_t root = A.n;
        if (!bvh__push(&A, 1) || !bvh__place(&A, root, &b, NULL, 0)) {
            fs_gpu_bvh_free(&b);
            st = fs_error_set(err, FS_ERR_NOMEM, "fs_gpu_bvh: out of memory");
            goto done;
        }
        for (uint32_t k = 0; k < b.nprims; k++) {
            tris[ntris_stored + k] = s->tris[o->first_tri + b.order[k]];
            tri_src[ntris_stored + k] = (uint32_t)o->first_tri + b.order[k];
        }
        inst[i].root = root;
        inst[i].first_tri = ntris_stored;
        ntris_stored += b.nprims;
        stats.meshes++;
        if (b.depth > stats.max_depth) stats.max_depth = b.depth;
        fs_gpu_bvh_free(&b);
    }

    /* Top levels: node p is the root of polytope p's tree over its objects (leaves of one object). */
    for (uint32_t p = 0; p < s->npolytopes; p++) {
        const fs_gpu_polytope *pt = &s->polytopes[p];
        if (pt->nobjects == 0) continue; /* the shaders test nobjects first; node p stays zero */
        for (uint32_t k = 0; k < pt->nobjects; k++) {
            const fs_gpu_object *g = &s->objects[pt->first_object + k];
            if (g->kind == FS_GPU_OBJ_SPHERE) {
                for (int c = 0; c < 3; c++) {
                    float cc = (&g->a.x)[c];
                    lo[k][c] = cc - g->a.w;
                    hi[k][c] = cc + g->a.w;
                }
            } else {
                lo[k][0] = g->a.x;
                lo[k][1] = g->a.y;
                lo[k][2] = g->a.z;
                hi[k][0] = g->b.x;
                hi[k][1] = g->b.y;
                hi[k][2] = g->b.z;
            }
        }
        fs_gpu_bvh b;
        if ((st = fs_gpu_bvh_build((const float(*)[3])lo, (const float(*)[3])hi, pt->nobjects, 1, &b, err)) != FS_OK) goto done;
        if (!bvh__place(&A, p, &b, b.order, pt->first_object)) {
            fs_gpu_bvh_free(&b);
            st = fs_error_set(err, FS_ERR_NOMEM, "fs_gpu_bvh: out of memory");
            goto done;
        }
        if (b.depth > stats.max_depth) stats.max_depth = b.depth;
        fs_gpu_bvh_free(&b);
    }
    if (A.n >= FS_GPU_BVH_MAX_INDEX) {
        st = fs_error_set(err, FS_ERR_LIMIT, "fs_gpu_bvh: %u nodes (at most %d)", A.n, FS_GPU_BVH_MAX_INDEX - 1);
        goto done;
    }

    for (uint32_t i = 0; i < nobj; i++)
        if (s->objects[i].kind == FS_GPU_OBJ_MESH) s->objects[i].first_tri = inst[i].first_tri;
    free(s->tris);
    s->tris = tris;
    tris = NULL;
    s->ntris = ntris_stored;
    s->tri_src = tri_src;
    tri_src = NULL;
    s->obj_tri_delta = delta;
    delta = NULL;
    s->instances = inst;
    inst = NULL;
    s->ninstances = nobj;
    s->bvh_nodes = A.v;
    A.v = NULL;
    s->nbvh_nodes = A.n;
    stats.nodes = s->nbvh_nodes;
    stats.tris_world = (uint32_t)w->ntris;
    stats.tris_stored = ntris_stored;
    stats.bytes = (uint64_t)s->nbvh_nodes * sizeof(fs_gpu_bvh_node) + (uint64_t)s->ninstances * sizeof(fs_gpu_instance) +
                  (uint64_t)s->ntris * sizeof(fs_gpu_tri);
    stats.build_ms = bvh__now_ms() - t0;
    s->bvh_stats = stats;
done:
    free(A.v);
    free(inst);
    free(canon);
    free(delta);
    free(tris);
    free(tri_src);
    free(lo);
    free(hi);
    return st;
}

/* ---- C traversal: the same arithmetic as trace.comp ---- */

static float bvh__dot(const float a[3], const float b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
static void bvh__cross(const float a[3], const float b[3], float o[3])
{
    o[0] = a[1] * b[2] - a[2] * b[1];
    o[1] = a[2] * b[0] - a[0] * b[2];
    o[2] = a[0] * b[1] - a[1] * b[0];
}

static float bvh__hit_tri(const fs_gpu_tri *g, const float o[3], const float d[3])
{
    float e1[3] = { g->e1.x, g->e1.y, g->e1.z }, e2[3] = { g->e2.x, g->e2.y, g->e2.z }, p[3], q[3];
    bvh__cross(d, e2, p);
    float det = bvh__dot(e1, p);
    if (fabsf(det) < 1e-12f) return INFINITY;
    float inv_det = 1.0f / det;
    float sv[3] = { o[0] - g->v0.x, o[1] - g->v0.y, o[2] - g->v0.z };
    float u = bvh__dot(sv, p) * inv_det;
    if (u < 0.0f || u > 1.0f) return INFINITY;
    bvh__cross(sv, e1, q);
    float v = bvh__dot(d, q) * inv_det;
    if (v < 0.0f || u + v > 1.0f) return INFINITY;
    float t = bvh__dot(e2, q) * inv_det;
    return t > FS_GPU_T_MIN ? t : INFINITY;
}

static float bvh__hit_box(const float o[3], const float inv[3], const float lo[3], const float hi[3])
{
    float tn = -INFINITY, tf = INFINITY;
    for (int i = 0; i < 3; i++) {
        float t0 = (lo[i] - o[i]) * inv[i], t1 = (hi[i] - o[i]) * inv[i];
        tn = fmaxf(tn, fminf(t0, t1));
        tf = fminf(tf, fmaxf(t0, t1));
    }
    if (tf < tn || tf <= FS_GPU_T_MIN) return INFINITY;
    return tn > FS_GPU_T_MIN ? tn : tf;
}

/* Entry t of node n's box within [0, tmax] (INFINITY: missed). */
static float bvh__hit_node(const fs_gpu_bvh_node *n, const float o[3], const float inv[3], float tmax)
{
    float lo[3] = { n->lo.x, n->lo.y, n->lo.z }, hi[3] = { n->hi.x, n->hi.y, n->hi.z };
    float tn = 0.0f, tf = tmax;
    for (int i = 0; i < 3; i++) {
        float t0 = (lo[i] - o[i]) * inv[i], t1 = (hi[i] - o[i]) * inv[i];
        tn = fmaxf(tn, fminf(t0, t1));
        tf = fminf(tf, fmaxf(t0, t1));
    }
    return tn <= tf ? tn : INFINITY;
}

static void bvh__safe_inverse(const float d[3], float inv[3])
{
    for (int i = 0; i < 3; i++) inv[i] = 1.0f / (d[i] == 0.0f ? 1e-30f : d[i]);
}

static float bvh__hit_sphere(const float o[3], const float d[3], const fs_gpu_vec4 *s)
{
    float oc[3] = { o[0] - s->x, o[1] - s->y, o[2] - s->z };
    float b = bvh__dot(oc, d), c = bvh__dot(oc, oc) - s->w * s->w;
    float h = b * b - c;
    if (h < 0.0f) return INFINITY;
    h = sqrtf(h);
    float t = -b - h;
    if (t > FS_GPU_T_MIN) return t;
    t = -b + h;
    return t > FS_GPU_T_MIN ? t : INFINITY;
}

/* The ordered descent both levels share (the C twin of trace.comp's hit_mesh): from root, the
 * nearer child first, the farther one on a fixed stack with its entry t (dropped once a nearer hit
 * was found). leaf tests a leaf's primitives [first, first + cnt), lowers *best on a hit and returns
 * true to stop (an any-hit query that found one). */
typedef bool (*bvh__leaf_fn)(void *user, uint32_t first, uint32_t cnt, float *best);

static void bvh__descend(const fs_gpu_bvh_node *nodes, uint32_t root, const float o[3], const float inv[3], float *best,
                         bvh__leaf_fn leaf, void *user)
{
    uint32_t stack[FS_GPU_BVH_STACK];
    float stack_t[FS_GPU_BVH_STACK];
    int sp = 0;
    uint32_t node = root;
    if (bvh__hit_node(&nodes[node], o, inv, *best) == INFINITY) return;
    for (;;) {
        const fs_gpu_bvh_node *n = &nodes[node];
        uint32_t first = (uint32_t)n->lo.w, cnt = (uint32_t)n->hi.w;
        bool pop = true;
        if (cnt > 0) {
            if (leaf(user, first, cnt, best)) break;
        } else {
            float tl = bvh__hit_node(&nodes[first], o, inv, *best), tr = bvh__hit_node(&nodes[first + 1], o, inv, *best);
            if (tl != INFINITY || tr != INFINITY) {
                pop = false;
                if (tl == INFINITY) node = first + 1;
                else if (tr == INFINITY) node = first;
                else {
                    bool lnear = tl <= tr;
                    node = lnear ? first : first + 1;
                    stack[sp] = lnear ? first + 1 : first;
                    stack_t[sp] = lnear ? tr : tl;
                    sp++;
                }
            }
        }
        if (pop) {
            while (sp > 0 && stack_t[sp - 1] >= *best) sp--;
            if (sp == 0) break;
            node = stack[--sp];
        }
    }
}

typedef struct bvh__mesh_query {
    const fs_gpu_host_scene *s;
    const fs_gpu_instance *ins;
    const float *o, *d;
    bool any, found;
    uint32_t *tri;
} bvh__mesh_query;

static bool bvh__mesh_leaf(void *user, uint32_t first, uint32_t cnt, float *best)
{
    bvh__mesh_query *q = user;
    for (uint32_t k = 0; k < cnt; k++) {
        uint32_t ti = q->ins->first_tri + first + k;
        float t = bvh__hit_tri(&q->s->tris[ti], q->o, q->d);
        if (t < *best) {
            *best = t;
            *q->tri = ti;
            q->found = true;
        }
    }
    return q->any && q->found;
}

/* The ray o + t d into the mesh's own coordinates by the instance's map (the same t along it). */
static void bvh__into_mesh(const fs_gpu_instance *ins, const float o_in[3], const float d_in[3], float o[3], float d[3])
{
    for (int i = 0; i < 3; i++) {
        o[i] = o_in[i];
        d[i] = d_in[i];
    }
    if (ins->identity) return;
    const fs_gpu_vec4 *r[3] = { &ins->row0, &ins->row1, &ins->row2 };
    for (int i = 0; i < 3; i++) {
        o[i] = r[i]->x * o_in[0] + r[i]->y * o_in[1] + r[i]->z * o_in[2] + r[i]->w;
        d[i] = r[i]->x * d_in[0] + r[i]->y * d_in[1] + r[i]->z * d_in[2];
    }
}

/* Bottom level of instance ins: nearest stored triangle with t < tmax (any: the first found). */
static float bvh__hit_mesh(const fs_gpu_host_scene *s, const fs_gpu_instance *ins, const float o_in[3], const float d_in[3],
                           float tmax, bool any, uint32_t *tri)
{
    float o[3], d[3];
    bvh__into_mesh(ins, o_in, d_in, o, d);
    float inv[3];
    bvh__safe_inverse(d, inv);
    float best = tmax;
    bvh__mesh_query q = { s, ins, o, d, any, false, tri };
    bvh__descend(s->bvh_nodes, ins->root, o, inv, &best, bvh__mesh_leaf, &q);
    return q.found ? best : INFINITY;
}

static float bvh__hit_object(const fs_gpu_host_scene *s, uint32_t i, const float o[3], const float d[3], const float inv[3],
                             float tmax, bool any, uint32_t *tri)
{
    const fs_gpu_object *ob = &s->objects[i];
    float a[3] = { ob->a.x, ob->a.y, ob->a.z }, b[3] = { ob->b.x, ob->b.y, ob->b.z };
    *tri = 0;
    if (ob->kind == FS_GPU_OBJ_BOX) return bvh__hit_box(o, inv, a, b);
    if (ob->kind == FS_GPU_OBJ_SPHERE) return bvh__hit_sphere(o, d, &ob->a);
    if (bvh__hit_box(o, inv, a, b) == INFINITY) return INFINITY;
    return bvh__hit_mesh(s, &s->instances[i], o, d, tmax, any, tri);
}

typedef struct bvh__object_query {
    const fs_gpu_host_scene *s;
    const float *o, *d, *inv;
    bool any, found;
    uint32_t *obj, *tri;
} bvh__object_query;

/* A top-level leaf holds one object, lo.w its index. */
static bool bvh__object_leaf(void *user, uint32_t first, uint32_t cnt, float *best)
{
    bvh__object_query *q = user;
    uint32_t ti;
    float t = bvh__hit_object(q->s, first, q->o, q->d, q->inv, *best, q->any, &ti);
    if (t < *best) {
        *best = t;
        *q->obj = first;
        *q->tri = ti;
        q->found = true;
    }
    return q->any && q->found;
}

float fs_gpu_bvh_hit_objects(const fs_gpu_host_scene *s, uint32_t poly, const float o[3], const float d[3],
                             float tmax, bool any, uint32_t *obj, uint32_t *tri)
{
    *obj = 0;
    *tri = 0;
    if (s->polytopes[poly].nobjects == 0) return INFINITY;
    float inv[3];
    bvh__safe_inverse(d, inv);
    float best = tmax;
    bvh__object_query q = { s, o, d, inv, any, false, obj, tri };
    bvh__descend(s->bvh_nodes, poly, o, inv, &best, bvh__object_leaf, &q);
    return q.found ? best : INFINITY;
}

float fs_gpu_bvh_hit_objects_brute(const fs_gpu_host_scene *s, uint32_t poly, const float o[3], const float d[3],
                                   float tmax, uint32_t *obj, uint32_t *tri)
{
    *obj = 0;
    *tri = 0;
    const fs_gpu_polytope *pt = &s->polytopes[poly];
    float inv[3];
    bvh__safe_inverse(d, inv);
    float best = tmax;
    bool found = false;
    for (uint32_t k = 0; k < pt->nobjects; k++) {
        uint32_t i = pt->first_object + k;
        const fs_gpu_object *ob = &s->objects[i];
        float t = INFINITY;
        uint32_t ti = 0;
        if (ob->kind != FS_GPU_OBJ_MESH) {
            t = bvh__hit_object(s, i, o, d, inv, best, false, &ti);
        } else {
            const fs_gpu_instance *ins = &s->instances[i];
            float lo[3], ld[3];
            bvh__into_mesh(ins, o, d, lo, ld);
            for (uint32_t j = 0; j < ob->ntris; j++) {
                float tt = bvh__hit_tri(&s->tris[ins->first_tri + j], lo, ld);
                if (tt < t) {
                    t = tt;
                    ti = ins->first_tri + j;
                }
            }
        }
        if (t < best) {
            best = t;
            *obj = i;
            *tri = ti;
            found = true;
        }
    }
    return found ? best : INFINITY;
}
