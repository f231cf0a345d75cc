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
 * Then the polytope hit tests through a per-room BVH (CPU), and the GPU row: shaders/table2.comp walks
 * the same ring with the ray's state carried over dispatches (t2_gpu_run), timed by GPU timestamps,
 * and must end where the CPU walk ends with the same triangle hits (else exit 1).
 * usage: fs_table2 [--steps N] [--hit-steps H] [--gpu-chunk C] [--no-gpu] [CONTENT_DIR] */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fs_gpu_local.h"
#include "fs_level.h"
#include "fs_smooth.h"
#include "fs_world.h"
#include "light_local.h"
#include "fs_table2_comp.h"
#include "fs_table2_types.h"

static double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t); /* CPU time: the machine is shared */
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static double now_wall_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static volatile double g_sink;

/* ---- the GPU row (shaders/table2.comp) ----
 * The ring uploaded as flat arrays: facet planes, one door slot per facet (a door that covers the whole
 * facet: the ring's), the rooms' triangle ranges and the triangles. One invocation carries the forced
 * ray; the N visits are split over dispatches of `chunk` visits recorded in one command buffer with a
 * barrier between them (the state stays in its buffer), timed by GPU timestamps around all of them.
 * On lavapipe chunk keeps each invocation under its 65535 loop iterations (docs/rendering.md), and the
 * visit count read back proves no dispatch was cut short. */
typedef struct t2_gpu_result {
    double ms[3]; /* mode 0: exit + crossing; 1: also the triangles; 2: them through the room's BVH */
    fs_t2_state end[3];
    uint32_t chunk[3], dispatches[3];
    bool timestamps;
} t2_gpu_result;

/* The per-room BVH over the room's triangles (engine/gpu/fs_gpu_bvh.h's builder, leaves of at most 4)
 * in the layout table2.comp reads: nodes as (lo, hi) vec4 pairs with child and leaf indices rebased
 * to the global arrays, each room's triangles reordered to its leaves' order (tri_of[j]: the world
 * triangle of stored triangle j), root[r] room r's root node. */
typedef struct t2_bvh {
    fs_gpu_vec4 *nodes; /* 2 per node */
    uint32_t nnodes, *root, *tri_of, max_nodes;
} t2_bvh;

static void t2_bvh_free(t2_bvh *b)
{
    free(b->nodes);
    free(b->root);
    free(b->tri_of);
    memset(b, 0, sizeof *b);
}

static fs_status t2_bvh_build(const fs_world *w, t2_bvh *out, fs_error *err)
{
    memset(out, 0, sizeof *out);
    int np = w->npolytopes;
    out->root = calloc((size_t)np, sizeof *out->root);
    out->tri_of = calloc((size_t)(w->ntris ? w->ntris : 1), sizeof *out->tri_of);
    uint32_t cap = 0, ntri = 0;
    if (!out->root || !out->tri_of) goto oom;
    for (int i = 0; i < np; i++) {
        const fs_polytope *P = &w->polytopes[i];
        uint32_t first = ntri, n = 0;
        for (int o = P->first_object; o < P->first_object + P->object_count; o++)
            if (w->objects[o].kind == FS_OBJ_MESH)
                for (int t = 0; t < w->objects[o].tri_count; t++) out->tri_of[ntri + n++] = (uint32_t)(w->objects[o].first_tri + t);
        out->root[i] = out->nnodes;
        if (n == 0) {
            ntri += n;
            continue;
        }
        float(*lo)[3] = malloc(sizeof *lo * n), (*hi)[3] = malloc(sizeof *hi * n);
        uint32_t *src = malloc(sizeof *src * n);
        if (!lo || !hi || !src) {
            free(lo), free(hi), free(src);
            goto oom;
        }
        for (uint32_t j = 0; j < n; j++) {
            const fs_tri *T = &w->tris[out->tri_of[first + j]];
            src[j] = out->tri_of[first + j];
            for (int k = 0; k < 3; k++) {
                lo[j][k] = (float)fmin(T->v[0][k], fmin(T->v[1][k], T->v[2][k]));
                hi[j][k] = (float)fmax(T->v[0][k], fmax(T->v[1][k], T->v[2][k]));
            }
        }
        fs_gpu_bvh b = { 0 };
        fs_status st = fs_gpu_bvh_build((const float(*)[3])lo, (const float(*)[3])hi, n, 4, &b, err);
        free(lo), free(hi);
        if (st != FS_OK) {
            free(src);
            return st;
        }
        for (uint32_t j = 0; j < n; j++) out->tri_of[first + j] = src[b.order[j]];
        free(src);
        if (out->nnodes + b.nnodes > cap) {
            cap = 2 * (out->nnodes + b.nnodes);
            fs_gpu_vec4 *nn = realloc(out->nodes, sizeof *nn * 2 * cap);
            if (!nn) {
                fs_gpu_bvh_free(&b);
                goto oom;
            }
            out->nodes = nn;
        }
        for (uint32_t k = 0; k < b.nnodes; k++) {
            fs_gpu_vec4 L = b.nodes[k].lo, H = b.nodes[k].hi;
            L.w += H.w == 0 ? (float)out->nnodes : (float)first; /* exact: far below 2^24 */
            out->nodes[2 * (out->nnodes + k)] = L;
            out->nodes[2 * (out->nnodes + k) + 1] = H;
        }
        if (b.nnodes > out->max_nodes) out->max_nodes = b.nnodes;
        out->nnodes += b.nnodes;
        fs_gpu_bvh_free(&b);
        ntri += n;
    }
    if (!out->nodes) {
        out->nodes = calloc(2, sizeof *out->nodes);
        if (!out->nodes) goto oom;
    }
    return FS_OK;
oom:
    t2_bvh_free(out);
    return fs_error_set(err, FS_ERR_NOMEM, "table2: out of memory");
}

/* The CPU row with the BVH: the same nodes, the world's triangles (double, Moller-Trumbore as
 * engine/light's object test); true when a triangle of room poly is hit in (1e-6, tmax). */
static bool t2_bvh_hit(const fs_world *w, const t2_bvh *b, int poly, const double x[3], const double d[3], double tmax)
{
    double inv[3], best = tmax;
    for (int k = 0; k < 3; k++) inv[k] = 1.0 / (fabs(d[k]) < 1e-30 ? 1e-30 : d[k]);
    uint32_t stack[32];
    int sp = 0;
    bool hit = false;
    if (b->nnodes == 0) return false;
    stack[sp++] = b->root[poly];
    while (sp > 0) {
        uint32_t n = stack[--sp];
        const fs_gpu_vec4 *L = &b->nodes[2 * n], *H = &b->nodes[2 * n + 1];
        double a = 0, z = best;
        const float lo[3] = { L->x, L->y, L->z }, hi[3] = { H->x, H->y, H->z };
        for (int k = 0; k < 3; k++) {
            double t0 = (lo[k] - x[k]) * inv[k], t1 = (hi[k] - x[k]) * inv[k];
            a = fmax(a, fmin(t0, t1));
            z = fmin(z, fmax(t0, t1));
        }
        if (a > z) continue;
        uint32_t first = (uint32_t)L->w;
        if (H->w == 0) {
            if (sp > 30) return hit;
            stack[sp++] = first;
            stack[sp++] = first + 1;
            continue;
        }
        for (uint32_t j = first; j < first + (uint32_t)H->w; j++) {
            const fs_tri *T = &w->tris[b->tri_of[j]];
            double e1[3], e2[3], s[3], p[3], q[3];
            for (int k = 0; k < 3; k++) e1[k] = T->v[1][k] - T->v[0][k], e2[k] = T->v[2][k] - T->v[0][k], s[k] = x[k] - T->v[0][k];
            p[0] = d[1] * e2[2] - d[2] * e2[1], p[1] = d[2] * e2[0] - d[0] * e2[2], p[2] = d[0] * e2[1] - d[1] * e2[0];
            double det = e1[0] * p[0] + e1[1] * p[1] + e1[2] * p[2];
            if (fabs(det) < 1e-15) continue;
            double u = (s[0] * p[0] + s[1] * p[1] + s[2] * p[2]) / det;
            if (u < 0 || u > 1) continue;
            q[0] = s[1] * e1[2] - s[2] * e1[1], q[1] = s[2] * e1[0] - s[0] * e1[2], q[2] = s[0] * e1[1] - s[1] * e1[0];
            double v = (d[0] * q[0] + d[1] * q[1] + d[2] * q[2]) / det;
            if (v < 0 || u + v > 1) continue;
            double t = (e2[0] * q[0] + e2[1] * q[1] + e2[2] * q[2]) / det;
            if (t > 1e-6 && t < best) best = t, hit = true;
        }
    }
    return hit;
}

static fs_status t2_gpu_run(fs_gpu *g, const fs_world *w, const t2_bvh *bvh, long N, long chunk_opt, t2_gpu_result *res, fs_error *err)
{
    fs_status st = FS_OK;
    int np = w->npolytopes, ntri = 0, maxf = 0, maxt = 0;
    for (int i = 0; i < np; i++) {
        const fs_polytope *P = &w->polytopes[i];
        if (P->nfacets > FS_T2_MAXF) return fs_error_set(err, FS_ERR_LIMIT, "table2 GPU row: polytope \"%s\" has %d facets (at most %d)", P->name, P->nfacets, FS_T2_MAXF);
        if (P->nfacets > maxf) maxf = P->nfacets;
        int t = 0;
        for (int o = P->first_object; o < P->first_object + P->object_count; o++)
            if (w->objects[o].kind == FS_OBJ_MESH) t += w->objects[o].tri_count;
        ntri += t;
        if (t > maxt) maxt = t;
    }
    fs_gpu_vec4 *planes = calloc((size_t)np * FS_T2_MAXF, sizeof *planes);
    fs_t2_door *doors = calloc((size_t)np * FS_T2_MAXF, sizeof *doors);
    uint32_t(*rooms)[4] = calloc((size_t)np, sizeof *rooms);
    fs_gpu_vec4 *tris = calloc((size_t)(ntri ? ntri : 1) * 3, sizeof *tris);
    fs_vk_buffer bufs[6] = { 0 };
    fs_vk_program prog = { 0 };
    fs_vk_bindings bind = { 0 };
    if (!planes || !doors || !rooms || !tris) {
        st = fs_error_set(err, FS_ERR_NOMEM, "table2 GPU row: out of memory");
        goto done;
    }
    for (int i = 0, tr = 0; i < np; i++) {
        const fs_polytope *P = &w->polytopes[i];
        rooms[i][0] = (uint32_t)P->nfacets;
        rooms[i][1] = (uint32_t)tr;
        for (int f = 0; f < P->nfacets; f++) {
            const fs_facet *F = &P->facets[f];
            planes[i * FS_T2_MAXF + f] = (fs_gpu_vec4){ (float)F->normal[0], (float)F->normal[1], (float)F->normal[2], (float)F->offset };
            if (F->door_count > 1) {
                st = fs_error_set(err, FS_ERR_GEOMETRY, "table2 GPU row: facet %d of \"%s\" has %d door patches (one whole-facet door expected)", f, P->name, F->door_count);
                goto done;
            }
            if (F->door_count == 1) {
                const fs_door *D = &w->doors[F->first_door];
                fs_t2_door *o = &doors[i * FS_T2_MAXF + f];
                for (int r = 0; r < 3; r++) o->row[r] = (fs_gpu_vec4){ (float)D->xform[r][0], (float)D->xform[r][1], (float)D->xform[r][2], (float)D->xform[r][3] };
                o->info[0] = (uint32_t)D->to;
                o->info[1] = (uint32_t)D->to_facet;
                o->info[2] = 1;
            }
        }
        /* the room's triangles in its BVH's leaf order (brute force does not care about the order) */
        for (int ob = P->first_object; ob < P->first_object + P->object_count; ob++) {
            const fs_object *O = &w->objects[ob];
            if (O->kind != FS_OBJ_MESH) continue;
            for (int t = 0; t < O->tri_count; t++, tr++) {
                const fs_tri *T = &w->tris[bvh->tri_of[tr]];
                tris[3 * tr] = (fs_gpu_vec4){ (float)T->v[0][0], (float)T->v[0][1], (float)T->v[0][2], 0 };
                tris[3 * tr + 1] = (fs_gpu_vec4){ (float)(T->v[1][0] - T->v[0][0]), (float)(T->v[1][1] - T->v[0][1]), (float)(T->v[1][2] - T->v[0][2]), 0 };
                tris[3 * tr + 2] = (fs_gpu_vec4){ (float)(T->v[2][0] - T->v[0][0]), (float)(T->v[2][1] - T->v[0][1]), (float)(T->v[2][2] - T->v[0][2]), 0 };
            }
        }
        rooms[i][2] = (uint32_t)tr - rooms[i][1];
        rooms[i][3] = bvh->root[i];
    }
    const VkDeviceSize sizes[6] = { sizeof *planes * np * FS_T2_MAXF, sizeof *doors * np * FS_T2_MAXF, sizeof *rooms * np, sizeof *tris * 3 * (ntri ? ntri : 1), sizeof(fs_t2_state),
                                    sizeof *bvh->nodes * 2 * (bvh->nnodes ? bvh->nnodes : 1) };
    const void *data[6] = { planes, doors, rooms, tris, NULL, bvh->nodes };
    for (int b = 0; b < 6; b++) {
        if ((st = fs_vk_buffer_create(g, sizes[b], VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                                      FS_MEM_DEVICE, &bufs[b], err)) != FS_OK)
            goto done;
        if (data[b] && (st = fs_vk_buffer_upload(g, &bufs[b], data[b], sizes[b], err)) != FS_OK) goto done;
    }
    if ((st = fs_vk_program_create(g, fs_table2_comp, sizeof fs_table2_comp, 6, NULL, &prog, err)) != FS_OK) goto done;
    const fs_vk_buffer *bp[6] = { &bufs[0], &bufs[1], &bufs[2], &bufs[3], &bufs[4], &bufs[5] };
    if ((st = fs_vk_bindings_create(g, &prog, bp, &bind, err)) != FS_OK) goto done;
    res->timestamps = g->timestamps != VK_NULL_HANDLE;
    for (int mode = 0; mode < 3; mode++) {
        /* loop iterations per visit, with room to spare: lavapipe also counts one for every loop
         * the invocation passes over (its SIMD group runs the branches of the other modes with no
         * lane active), so: the visit, its facets (+ 1) and the room's triangles, in mode 2 at most
         * every node with its leaf loop and every triangle. The visit count read back checks it. */
        long per_visit = 8 + 2 * maxf + (mode ? maxt : 0) + (mode == 2 ? 2 * (long)bvh->max_nodes : 0);
        long chunk = chunk_opt > 0 ? chunk_opt : fs_gpu_device(g)->type == FS_GPU_DEVICE_CPU ? 60000 / per_visit
                                                                                             : 65536;
        if (chunk > N) chunk = N;
        uint32_t nd = (uint32_t)((N + chunk - 1) / chunk);
        fs_t2_state s0 = { 0 };
        s0.pos = (fs_gpu_vec4){ (float)w->camera.pos[0], (float)w->camera.pos[1], (float)w->camera.pos[2], 0 };
        s0.dir = (fs_gpu_vec4){ 1, 0, 0, 0 };
        s0.room = (uint32_t)w->camera.polytope;
        s0.chunk = (uint32_t)chunk;
        s0.total = (uint32_t)N;
        s0.mode = (uint32_t)mode;
        if ((st = fs_vk_buffer_upload(g, &bufs[4], &s0, sizeof s0, err)) != FS_OK) goto done;
        if ((st = fs_vk_cmd_begin(g, err)) != FS_OK) goto done;
        if (g->timestamps) {
            vkCmdResetQueryPool(g->cmd, g->timestamps, 0, 2);
            vkCmdWriteTimestamp(g->cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, g->timestamps, 0);
        }
        vkCmdBindPipeline(g->cmd, VK_PIPELINE_BIND_POINT_COMPUTE, prog.pipeline);
        vkCmdBindDescriptorSets(g->cmd, VK_PIPELINE_BIND_POINT_COMPUTE, prog.layout, 0, 1, &bind.set, 0, NULL);
        VkMemoryBarrier chain = { .sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER,
                                  .srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT,
                                  .dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT };
        for (uint32_t k = 0; k < nd; k++) {
            vkCmdDispatch(g->cmd, 1, 1, 1);
            vkCmdPipelineBarrier(g->cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 1, &chain, 0, NULL, 0, NULL);
        }
        VkMemoryBarrier out = { .sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER,
                                .srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT,
                                .dstAccessMask = VK_ACCESS_HOST_READ_BIT | VK_ACCESS_TRANSFER_READ_BIT };
        vkCmdPipelineBarrier(g->cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_HOST_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 1, &out, 0, NULL, 0, NULL);
        if (g->timestamps) vkCmdWriteTimestamp(g->cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, g->timestamps, 1);
        double t0 = now_wall_s();
        if ((st = fs_vk_cmd_submit_wait(g, err)) != FS_OK) goto done;
        res->ms[mode] = 1e3 * (now_wall_s() - t0);
        if (g->timestamps) {
            uint64_t ts[2];
            VkResult vr = vkGetQueryPoolResults(g->device, g->timestamps, 0, 2, sizeof ts, ts, sizeof ts[0], VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT);
            if (vr < 0) {
                st = fs_vk_error(err, vr, "vkGetQueryPoolResults", __FILE__, __LINE__);
                goto done;
            }
            res->ms[mode] = (double)((ts[1] - ts[0]) & g->timestamp_mask) * g->timestamp_ns * 1e-6;
        }
        if ((st = fs_vk_buffer_download(g, &bufs[4], &res->end[mode], sizeof res->end[mode], err)) != FS_OK) goto done;
        res->chunk[mode] = (uint32_t)chunk;
        res->dispatches[mode] = nd;
        if (res->end[mode].error) {
            st = fs_error_set(err, FS_ERR_GEOMETRY, "table2 GPU row: the ray %s at visit %u", res->end[mode].error == 1 ? "left the ring" : res->end[mode].error == 2 ? "found no exit"
                                                                                                                                                                      : "overflowed the BVH stack",
                              res->end[mode].visits);
            goto done;
        }
        if (res->end[mode].visits != (uint32_t)N) {
            st = fs_error_set(err, FS_ERR_INTERNAL, "table2 GPU row, mode %d: %u of %ld visits made in %u dispatches of %ld (a dispatch was cut short: the loop limit?)", mode, res->end[mode].visits, N, nd, chunk);
            goto done;
        }
    }
done:
    fs_vk_bindings_destroy(g, &bind);
    fs_vk_program_destroy(g, &prog);
    for (int b = 0; b < 6; b++) fs_vk_buffer_destroy(g, &bufs[b]);
    free(planes);
    free(doors);
    free(rooms);
    free(tris);
    return st;
}

int main(int argc, char **argv)
{
    long N = 1000000, H = 20000, gpu_chunk = 0;
    bool gpu = true;
    const char *content = getenv("FS_CONTENT_DIR") ? getenv("FS_CONTENT_DIR") : FS_BENCH_CONTENT_DIR;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--steps") && i + 1 < argc) N = atol(argv[++i]);
        else if (!strcmp(argv[i], "--hit-steps") && i + 1 < argc) H = atol(argv[++i]);
        else if (!strcmp(argv[i], "--gpu-chunk") && i + 1 < argc) gpu_chunk = atol(argv[++i]);
        else if (!strcmp(argv[i], "--no-gpu")) gpu = false;
        else content = argv[i];
    }
    if (N < 1 || H < 1 || N > 2000000000L || gpu_chunk < 0) {
        fprintf(stderr, "usage: fs_table2 [--steps N] [--hit-steps H] [--gpu-chunk C] [--no-gpu] [CONTENT_DIR]\n");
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
    const int end_poly = poly;
    const double end_x[3] = { px[0], px[1], px[2] }, end_d[3] = { pd[0], pd[1], pd[2] };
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
    /* (2') the same through the room's BVH */
    t2_bvh bvh;
    if (t2_bvh_build(w, &bvh, &e) != FS_OK) {
        fprintf(stderr, "fs_table2: %s\n", e.msg);
        return 1;
    }
    long bvh_hits = 0;
    t0 = now_s();
    for (long i = 0; i < N; i++) bvh_hits += t2_bvh_hit(w, &bvh, vs[i].poly, vs[i].x, vs[i].d, vs[i].te);
    double ms_tri_bvh = 1e3 * (now_s() - t0);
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
    snprintf(lbl, sizeof lbl, "%s hit tests, per-room BVH", nl);
    printf("%-26s %-36s %14.1f %12.1f %8.3f   (%u nodes; %ld hits, brute force %ld%s)\n", "  the same with a BVH", lbl, ms_tri_bvh, 1565.5, ms_tri_bvh / 1565.5, bvh.nnodes, bvh_hits, tri_hits,
           bvh_hits == tri_hits ? "" : ": DIFFERENT");
    printf("hit tests, smooth / polytopes: ours %.1fx, paper %.1fx; whole step: ours %.1fx, paper %.1fx\n",
           ms_hit / fmax(ms_tri, 1e-9), 31914.8 / 1565.5, (ms_march + ms_hit + ms_proj) / fmax(ms_step + ms_tri + ms_cross, 1e-9),
           (0.6851 + 31914.8 + 20.0344) / (0.7689 + 1565.5 + 2.8176));
    printf("(%d prisms, %ld smooth hits over %ld steps; %ld triangle hits over %ld visits; CPU time of this thread; marching step of the manifold %.3g, the ray goes round the ring %.0f times)\n",
           s->nprims, hits, H, tri_hits, N, h, (double)N / w->npolytopes);

    int rc = 0;
    if (gpu) {
        fs_gpu *g = NULL;
        fs_gpu_desc desc = FS_GPU_DESC_DEFAULT;
        t2_gpu_result gr = { 0 };
        if (fs_gpu_create(&desc, &g, &e) != FS_OK || t2_gpu_run(g, w, &bvh, N, gpu_chunk, &gr, &e) != FS_OK) {
            char msg[1400];
            fs_error_format(&e, msg, sizeof msg);
            fprintf(stderr, "fs_table2: GPU row: %s\n", msg);
            rc = 1;
        } else {
            const double paper_walk = 0.7689 + 2.8176, ms_tri_gpu = gr.ms[1] - gr.ms[0];
            printf("\nGPU row (%s, shaders/table2.comp: one invocation carries the ray, %u dispatches of %u visits (%u with the triangles), %s)\n",
                   fs_gpu_device(g)->name, gr.dispatches[0], gr.chunk[0], gr.dispatches[1], gr.timestamps ? "GPU timestamps around all of them" : "wall clock: no timestamps");
            printf("%-26s %-36s %14s %12s %8s\n", "", "component", "ours", "paper (CPU)", "ratio");
            snprintf(c1, sizeof c1, "%s steps + crossings", nl);
            printf("%-26s %-36s %14.4f %12.4f %8.3f   (paper: steps 0.7689 + crossings 2.8176; CPU row: %.4f)\n", "concatenated 3-polytopes", c1, gr.ms[0], paper_walk, gr.ms[0] / paper_walk, ms_step + ms_cross);
            snprintf(lbl, sizeof lbl, "%s ray hit tests x %d triangles", nl, tris_per_room);
            printf("%-26s %-36s %14.1f %12.1f %8.3f   (the run with them minus the run without; CPU row: %.1f)\n", "", lbl, ms_tri_gpu, 1565.5, ms_tri_gpu / 1565.5, ms_tri);
            snprintf(lbl, sizeof lbl, "%s hit tests, per-room BVH", nl);
            printf("%-26s %-36s %14.1f %12.1f %8.3f   (the BVH run minus the run without triangles; CPU row: %.1f)\n", "", lbl, gr.ms[2] - gr.ms[0], 1565.5, (gr.ms[2] - gr.ms[0]) / 1565.5, ms_tri_bvh);
            snprintf(c1, sizeof c1, "%s whole visits", nl);
            printf("%-26s %-36s %14.1f %12.1f %8.3f   (CPU row: %.1f)\n", "", c1, gr.ms[1], paper_walk + 1565.5, gr.ms[1] / (paper_walk + 1565.5), ms_step + ms_tri + ms_cross);
            /* the check: the GPU ray must end where the CPU's did, with the same triangle hits */
            double dx = 0;
            for (int k = 0; k < 3; k++) {
                double a = fabs((&gr.end[1].pos.x)[k] - end_x[k]), b = fabs((&gr.end[1].dir.x)[k] - end_d[k]);
                if (a > dx) dx = a;
                if (b > dx) dx = b;
            }
            bool same = (int)gr.end[0].room == end_poly && (int)gr.end[1].room == end_poly && gr.end[1].hits == (uint32_t)tri_hits && gr.end[2].hits == (uint32_t)tri_hits && (int)gr.end[2].room == end_poly &&
                        gr.end[0].crossings == (uint32_t)N && gr.end[1].crossings == (uint32_t)N && dx < 1e-3;
            printf("check against the CPU walk: end room GPU %u / %u / %u, CPU %d; triangle hits GPU %u (BVH %u), CPU %ld; crossings %u / %u; end point and direction within %.2g -> %s\n",
                   gr.end[0].room, gr.end[1].room, gr.end[2].room, end_poly, gr.end[1].hits, gr.end[2].hits, tri_hits, gr.end[0].crossings, gr.end[1].crossings, dx, same ? "same" : "DIFFERENT");
            if (!same) rc = 1;
        }
        fs_gpu_destroy(g);
    }
    if (bvh_hits != tri_hits) rc = 1;
    if (fs_gpu_validation_message_count() > 0) {
        fprintf(stderr, "fs_table2: %u Vulkan validation message(s)\n", fs_gpu_validation_message_count());
        rc = 1;
    }
    t2_bvh_free(&bvh);
    fs_smooth_destroy(s);
    fs_world_destroy(w);
    return rc;
}
