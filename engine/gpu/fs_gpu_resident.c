/* fs_gpu_resident.c - the resident GPU scene (fs_gpu_resident.h): the world packed once on the host
 * (fs_gpu_host_scene_build_ex, "H"), a mirror of the device arrays in slot layout ("M"), range pools
 * per array, and the index map world polytope -> slot. Every index field that points into another
 * array is rebased when a polytope's chunk is copied from H into M; the device gets the changed
 * element ranges only. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fs_gpu_local.h"
#include "fs_gpu_resident.h"
#include "fs_light.h"

/* ---- range pools: first fit over a sorted free list ---- */
typedef struct res__range {
    uint32_t off, n;
} res__range;
typedef struct res__pool {
    uint32_t cap, used;
    res__range *fr;
    int nfr, capfr;
} res__pool;

static void pool__reset(res__pool *p, uint32_t base, uint32_t cap)
{
    p->cap = cap;
    p->used = 0;
    p->nfr = 0;
    if (cap > base) {
        p->fr[0] = (res__range){ base, cap - base };
        p->nfr = 1;
    }
}

/* Offset of n free elements, or UINT32_MAX (full). n = 0: offset 0, nothing taken. */
static uint32_t pool__alloc(res__pool *p, uint32_t n)
{
    if (n == 0) return 0;
    for (int i = 0; i < p->nfr; i++)
        if (p->fr[i].n >= n) {
            uint32_t off = p->fr[i].off;
            p->fr[i].off += n;
            p->fr[i].n -= n;
            if (p->fr[i].n == 0) {
                memmove(&p->fr[i], &p->fr[i + 1], (size_t)(p->nfr - i - 1) * sizeof *p->fr);
                p->nfr--;
            }
            p->used += n;
            return off;
        }
    return UINT32_MAX;
}

static bool pool__free(res__pool *p, uint32_t off, uint32_t n)
{
    if (n == 0) return true;
    int i = 0;
    while (i < p->nfr && p->fr[i].off < off) i++;
    bool left = i > 0 && p->fr[i - 1].off + p->fr[i - 1].n == off, right = i < p->nfr && off + n == p->fr[i].off;
    p->used -= n;
    if (left && right) {
        p->fr[i - 1].n += n + p->fr[i].n;
        memmove(&p->fr[i], &p->fr[i + 1], (size_t)(p->nfr - i - 1) * sizeof *p->fr);
        p->nfr--;
    } else if (left) p->fr[i - 1].n += n;
    else if (right) {
        p->fr[i].off = off;
        p->fr[i].n += n;
    } else {
        if (p->nfr == p->capfr) {
            int nc = p->capfr ? 2 * p->capfr : 16;
            res__range *q = realloc(p->fr, (size_t)nc * sizeof *q);
            if (!q) return false;
            p->fr = q;
            p->capfr = nc;
        }
        memmove(&p->fr[i + 1], &p->fr[i], (size_t)(p->nfr - i) * sizeof *p->fr);
        p->fr[i] = (res__range){ off, n };
        p->nfr++;
    }
    return true;
}

enum { POOL_FACETS,
       POOL_DOORS,
       POOL_EDGES,
       POOL_OBJECTS,
       POOL_TRIS,
       POOL_NODES,
       POOL_PATHS,
       POOL_WALK,
       POOL_PRIMS,
       POOL_COUNT };

typedef struct res__slot {
    int poly;                                /* -1: free */
    uint32_t fb, db, eb, ob, nb, pb, wb, nw; /* bases of its ranges (nb: top-level nodes after the root) */
    uint32_t qb;                             /* its block of shadow primitives */
} res__slot;

/* One update's writes: the changed element ranges packed into a host-visible staging buffer and
 * copied into the scene's buffers by a command buffer submitted to the queue. Queue order puts the
 * copies after every frame submitted before the update and before every frame after it, so the
 * host never waits for the device (the old vkDeviceWaitIdle cost a frame's overlap). A ring entry is
 * reused once its fence says its copies ran: with RES_RING entries that is RES_RING updates later. */
#define RES_RING 4
typedef struct res__upload {
    fs_vk_buffer staging;
    VkCommandBuffer cb;
    VkFence fence;
    bool busy;
} res__upload;

typedef struct res__mesh {
    uint32_t root, nnodes, t0, ntris; /* in H */
    int refs;
    uint32_t gnode, gtri; /* in M */
} res__mesh;

struct fs_gpu_resident {
    fs_gpu *gpu;
    fs_world wcopy; /* m, camera, render only (fs_gpu_scene_create_host reads those) */
    fs_gpu_host_scene H;
    uint32_t costs[3];
    bool textured;
    int np, ndoors;
    int *twin, *door_from;
    /* per world polytope: door, edge and top-level node ranges in H, walk doors of its paths,
     * shadow support (CSR), slot (-1: not held), paths held */
    uint32_t *d0, *nd, *e0, *ne, *tn0, *tnn, *nwalk;
    int *sup_first, *sup;
    int *slot;
    uint8_t *has_paths, *need;
    uint8_t *last_mask; /* the mask of the last successful update (valid: last_ok) */
    bool last_ok;
    int *mesh_of_obj; /* H object -> mesh index (-1: not a mesh) */
    res__mesh *meshes;
    int nmeshes;
    /* the device side */
    fs_gpu_host_scene M;
    res__pool pools[POOL_COUNT];
    res__slot *slots;
    int nslots; /* capacity, slot 0 the never-resident "outside" */
    int *free_slots, nfree_slots;
    uint8_t *slot_mask;
    int held, resident;
    uint32_t dirty_lo[FS_BIND_COUNT], dirty_hi[FS_BIND_COUNT];
    fs_gpu_scene *scene;
    /* queue-ordered uploads (res__flush): a ring of staging buffers, each with its command buffer and
     * fence, so an update never waits for the frames in flight */
    VkCommandPool pool;
    res__upload ring[RES_RING];
    int ring_next;
    /* fs_gpu_resident_map_desc's output storage */
    fs_camera cam;
    fs_gpu_sphere spheres[FS_GPU_MAX_DYN_SPHERES];
};

static double res__now_ms(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec * 1e3 + (double)t.tv_nsec * 1e-6;
}

static void res__dirty(fs_gpu_resident *r, int bind, uint32_t first, uint32_t n)
{
    if (n == 0) return;
    if (first < r->dirty_lo[bind]) r->dirty_lo[bind] = first;
    if (first + n > r->dirty_hi[bind]) r->dirty_hi[bind] = first + n;
}

/* The length of polytope p's block of shadow primitives in H (its header and entries). */
static uint32_t res__nprims(const fs_gpu_host_scene *H, int p)
{
    const fs_gpu_prim *h = &H->prims[H->polytopes[p].first_prim];
    return 1u + (uint32_t)h->a.x + (uint32_t)h->a.y;
}

static void res__clean(fs_gpu_resident *r)
{
    for (int i = 0; i < FS_BIND_COUNT; i++) {
        r->dirty_lo[i] = UINT32_MAX;
        r->dirty_hi[i] = 0;
    }
}

/* Nodes reachable from H node `root` below it: their index range [lo, hi] (internal children are the
 * pair lo.w, lo.w + 1). Returns the count; *lo > *hi when there is none. */
static uint32_t res__subtree(const fs_gpu_host_scene *H, uint32_t root, uint32_t *lo, uint32_t *hi, uint32_t *stack)
{
    uint32_t sp = 0, count = 0;
    *lo = UINT32_MAX;
    *hi = 0;
    stack[sp++] = root;
    while (sp > 0) {
        fs_gpu_bvh_node n = H->bvh_nodes[stack[--sp]];
        if (n.hi.w > 0) continue;
        uint32_t c = (uint32_t)n.lo.w;
        for (uint32_t k = 0; k < 2; k++) {
            if (c + k >= H->nbvh_nodes) continue;
            if (c + k < *lo) *lo = c + k;
            if (c + k > *hi) *hi = c + k;
            count++;
            if (sp < 2 * FS_GPU_BVH_STACK + 2) stack[sp++] = c + k;
        }
    }
    return count;
}

void fs_gpu_resident_destroy(fs_gpu_resident *r)
{
    if (!r) return;
    for (int i = 0; i < RES_RING; i++) {
        res__upload *u = &r->ring[i];
        if (u->busy) vkWaitForFences(r->gpu->device, 1, &u->fence, VK_TRUE, UINT64_MAX);
        if (u->fence) vkDestroyFence(r->gpu->device, u->fence, NULL);
        fs_vk_buffer_destroy(r->gpu, &u->staging);
    }
    if (r->pool) vkDestroyCommandPool(r->gpu->device, r->pool, NULL); /* frees the command buffers */
    fs_gpu_scene_destroy(r->scene);
    fs_gpu_host_scene_free(&r->H);
    fs_gpu_host_scene_free(&r->M);
    for (int i = 0; i < POOL_COUNT; i++) free(r->pools[i].fr);
    free(r->twin);
    free(r->door_from);
    free(r->d0);
    free(r->nd);
    free(r->e0);
    free(r->ne);
    free(r->tn0);
    free(r->tnn);
    free(r->nwalk);
    free(r->sup_first);
    free(r->sup);
    free(r->slot);
    free(r->has_paths);
    free(r->need);
    free(r->last_mask);
    free(r->mesh_of_obj);
    free(r->meshes);
    free(r->slots);
    free(r->free_slots);
    free(r->slot_mask);
    free(r);
}

fs_status fs_gpu_resident_create(fs_gpu *g, const fs_world *w, const struct fs_light_config *light_cfg, fs_gpu_resident **out,
                                 fs_error *err)
{
    fs_error local;
    if (!err) err = &local;
    *out = NULL;
    fs_gpu_resident *r = calloc(1, sizeof *r);
    if (!r) return fs_error_set(err, FS_ERR_NOMEM, "out of memory");
    r->gpu = g;
    fs_status st = fs_gpu_host_scene_build_ex(w, light_cfg, &r->H, err);
    if (st != FS_OK) {
        free(r);
        return st;
    }
    const fs_gpu_host_scene *H = &r->H;
    r->wcopy.m = w->m;
    r->wcopy.camera = w->camera;
    r->wcopy.render = w->render;
    r->np = w->npolytopes;
    r->ndoors = w->ndoors;
    r->textured = (H->features & FS_GPU_FEAT_TEXTURE) != 0;
    size_t np = (size_t)r->np + 1, nd = (size_t)r->ndoors + 1;
    r->twin = malloc(nd * sizeof *r->twin);
    r->door_from = malloc(nd * sizeof *r->door_from);
    r->d0 = calloc(np, sizeof *r->d0);
    r->nd = calloc(np, sizeof *r->nd);
    r->e0 = calloc(np, sizeof *r->e0);
    r->ne = calloc(np, sizeof *r->ne);
    r->tn0 = calloc(np, sizeof *r->tn0);
    r->tnn = calloc(np, sizeof *r->tnn);
    r->nwalk = calloc(np, sizeof *r->nwalk);
    r->sup_first = calloc(np + 1, sizeof *r->sup_first);
    r->slot = malloc(np * sizeof *r->slot);
    r->has_paths = calloc(np, 1);
    r->need = calloc(np, 1);
    r->last_mask = calloc(np, 1);
    r->mesh_of_obj = malloc(((size_t)H->nobjects + 1) * sizeof *r->mesh_of_obj);
    r->meshes = calloc((size_t)H->nobjects + 1, sizeof *r->meshes);
    int *stamp = malloc(np * sizeof *stamp);
    uint32_t *stack = malloc((2 * FS_GPU_BVH_STACK + 4) * sizeof *stack);
    int *mesh_at_root = NULL, *room_first = NULL, *room_of = NULL, *room_stamp = NULL;
    if (!r->twin || !r->door_from || !r->d0 || !r->nd || !r->e0 || !r->ne || !r->tn0 || !r->tnn || !r->nwalk || !r->sup_first || !r->slot ||
        !r->has_paths || !r->need || !r->last_mask || !r->mesh_of_obj || !r->meshes || !stamp || !stack) {
        st = fs_error_set(err, FS_ERR_NOMEM, "out of memory");
        goto done;
    }
    for (int d = 0; d < w->ndoors; d++) {
        r->twin[d] = w->doors[d].twin;
        r->door_from[d] = w->doors[d].from;
    }
    for (int p = 0; p < r->np; p++) {
        r->slot[p] = -1;
        stamp[p] = -1;
        const fs_gpu_polytope *pt = &H->polytopes[p];
        uint32_t dlo = UINT32_MAX, dhi = 0;
        for (uint32_t k = 0; k < pt->nfacets; k++) {
            const fs_gpu_facet *f = &H->facets[pt->first_facet + k];
            if (f->ndoors == 0) continue;
            if (f->first_door < dlo) dlo = f->first_door;
            if (f->first_door + f->ndoors > dhi) dhi = f->first_door + f->ndoors;
        }
        if (dlo < dhi) {
            r->d0[p] = dlo;
            r->nd[p] = dhi - dlo;
            uint32_t elo = UINT32_MAX, ehi = 0;
            for (uint32_t d = dlo; d < dhi; d++) {
                if ((int)r->door_from[d] != p) {
                    st = fs_error_set(err, FS_ERR_INTERNAL, "fs_gpu_resident: doors of polytope %d are not contiguous", p);
                    goto done;
                }
                if (H->doors[d].nedges == 0) continue;
                if (H->doors[d].first_edge < elo) elo = H->doors[d].first_edge;
                if (H->doors[d].first_edge + H->doors[d].nedges > ehi) ehi = H->doors[d].first_edge + H->doors[d].nedges;
            }
            if (elo < ehi) {
                r->e0[p] = elo;
                r->ne[p] = ehi - elo;
            }
        }
        if (pt->nobjects > 0) {
            uint32_t lo, hi, cnt = res__subtree(H, (uint32_t)p, &lo, &hi, stack);
            if (cnt > 0) {
                if (hi - lo + 1 != cnt) {
                    st = fs_error_set(err, FS_ERR_INTERNAL, "fs_gpu_resident: top-level BVH of polytope %d is not contiguous", p);
                    goto done;
                }
                r->tn0[p] = lo;
                r->tnn[p] = cnt;
            }
        }
    }
    /* shadow support: the polytopes the walks of p's paths go through (and end in). With cut faces
     * (fs_door.cut) a walk crosses any piece of the designed rooms it passes and leaves by any part
     * of a designed door, so the support is closed over rooms (fs_polytope.room): every piece of
     * p's room and of the rooms on both sides of each of its paths' doors. */
    room_first = calloc(np + 1, sizeof *room_first);
    room_of = malloc(np * sizeof *room_of);
    room_stamp = malloc(np * sizeof *room_stamp);
    if (!room_first || !room_of || !room_stamp) {
        st = fs_error_set(err, FS_ERR_NOMEM, "out of memory");
        goto done;
    }
    const bool cut = w->has_cut_doors;
    /* the pieces of room q: room_of[room_first[q] .. room_first[q + 1]) (CSR by room) */
    for (int p = 0; p < r->np; p++) room_first[w->polytopes[p].room + 1]++;
    for (int q = 0; q < r->np; q++) room_first[q + 1] += room_first[q];
    for (int p = 0, *at = room_stamp; p < r->np; p++) at[p] = room_first[p];
    for (int p = 0; p < r->np; p++) room_of[room_stamp[w->polytopes[p].room]++] = p;
    for (int p = 0; p < r->np; p++) room_stamp[p] = -1;
    int total = 0;
    for (int pass = 0; pass < 2; pass++) {
        total = 0;
        for (int p = 0; p < r->np; p++) {
            r->sup_first[p] = total;
            const fs_gpu_path_range *pr = &H->path_ranges[p];
            const int mark = p + pass * r->np;
            uint32_t walk = 0;
            for (uint32_t k = 0; k <= pr->count; k++) {
                /* k = count: p itself (with cut faces, a walk that takes no door still crosses
                 * the pieces of p's room to the light's) */
                const fs_gpu_path *pa = k < pr->count ? &H->paths[pr->first + k] : NULL;
                if (pa) walk += pa->door_count;
                uint32_t nd2 = pa ? pa->door_count : (cut && pr->count > 0 ? 1u : 0u);
                for (uint32_t j = 0; j < nd2; j++) {
                    const fs_gpu_walk_door *wd = pa ? &H->walk_doors[pa->first_door + j] : NULL;
                    int two[2] = { wd ? (int)wd->from : p, wd ? (int)H->doors[wd->door].to : p };
                    for (int t = 0; t < 2; t++) {
                        int q0 = two[t], nq = 1;
                        const int *qs = &two[t];
                        if (cut) {
                            int room = w->polytopes[q0].room;
                            if (room_stamp[room] == mark) continue;
                            room_stamp[room] = mark;
                            qs = room_of + room_first[room];
                            nq = room_first[room + 1] - room_first[room];
                        }
                        for (int i = 0; i < nq; i++) {
                            int q = qs[i];
                            if (q == p || stamp[q] == mark) continue;
                            stamp[q] = mark;
                            if (pass == 1) r->sup[total] = q;
                            total++;
                        }
                    }
                }
            }
            r->nwalk[p] = walk;
        }
        r->sup_first[r->np] = total;
        if (pass == 0 && !(r->sup = malloc(((size_t)total + 1) * sizeof *r->sup))) {
            st = fs_error_set(err, FS_ERR_NOMEM, "out of memory");
            goto done;
        }
    }
    /* meshes: one per bottom level (instance root) */
    mesh_at_root = malloc(((size_t)H->nbvh_nodes + 1) * sizeof *mesh_at_root);
    if (!mesh_at_root) {
        st = fs_error_set(err, FS_ERR_NOMEM, "out of memory");
        goto done;
    }
    for (uint32_t i = 0; i < H->nbvh_nodes; i++) mesh_at_root[i] = -1;
    for (uint32_t i = 0; i < H->nobjects; i++) {
        r->mesh_of_obj[i] = -1;
        const fs_gpu_object *o = &H->objects[i];
        if (o->kind != FS_GPU_OBJ_MESH || o->ntris == 0) continue;
        uint32_t root = H->instances[i].root;
        if (mesh_at_root[root] < 0) {
            uint32_t lo, hi, cnt = res__subtree(H, root, &lo, &hi, stack);
            res__mesh *m = &r->meshes[r->nmeshes];
            m->root = root;
            m->nnodes = cnt > 0 ? hi - root + 1 : 1;
            if (cnt > 0 && (lo != root + 1 || hi - lo + 1 != cnt)) {
                st = fs_error_set(err, FS_ERR_INTERNAL, "fs_gpu_resident: bottom-level BVH at node %u is not contiguous", root);
                goto done;
            }
            m->t0 = H->instances[i].first_tri;
            m->ntris = o->ntris;
            mesh_at_root[root] = r->nmeshes++;
        }
        r->mesh_of_obj[i] = mesh_at_root[root];
    }
    /* the whole world's loop-limit estimates (so lavapipe splits the light sum as it would) */
    if ((st = fs_gpu_host_scene_loop_costs(H, r->costs, err)) != FS_OK) goto done;
    *out = r;
    r = NULL;
done:
    free(room_first);
    free(room_of);
    free(room_stamp);
    free(stamp);
    free(stack);
    free(mesh_at_root);
    if (r) fs_gpu_resident_destroy(r);
    return st;
}

/* ---- the slot layout ---- */

/* Frees M and lays it out again: slot arrays of nslots, pools of the given capacities, the world's
 * own arrays (materials, lights, textures, sky maps) copied whole. */
static fs_status res__layout(fs_gpu_resident *r, int nslots, const uint32_t cap[POOL_COUNT], fs_error *err)
{
    const fs_gpu_host_scene *H = &r->H;
    fs_gpu_host_scene_free(&r->M);
    fs_gpu_host_scene *M = &r->M;
    free(r->slots);
    free(r->free_slots);
    free(r->slot_mask);
    r->slots = calloc((size_t)nslots, sizeof *r->slots);
    r->free_slots = malloc((size_t)nslots * sizeof *r->free_slots);
    r->slot_mask = calloc((size_t)nslots, 1);
    if (!r->slots || !r->free_slots || !r->slot_mask) return fs_error_set(err, FS_ERR_NOMEM, "out of memory");
    r->nslots = nslots;
    r->nfree_slots = 0;
    for (int s = nslots - 1; s >= 0; s--) {
        r->slots[s].poly = -1;
        if (s > 0) r->free_slots[r->nfree_slots++] = s; /* slot 0: the outside, never resident */
    }
    for (int p = 0; p < r->np; p++) {
        r->slot[p] = -1;
        r->has_paths[p] = 0;
    }
    for (int m = 0; m < r->nmeshes; m++) r->meshes[m].refs = 0;
    r->held = r->resident = 0;
    for (int i = 0; i < POOL_COUNT; i++) {
        res__pool *p = &r->pools[i];
        if (!p->fr) {
            p->capfr = 16;
            if (!(p->fr = malloc((size_t)p->capfr * sizeof *p->fr))) return fs_error_set(err, FS_ERR_NOMEM, "out of memory");
        }
        /* node 0 .. nslots - 1 are the slots' top-level roots (trace.comp: node poly) */
        uint32_t base = i == POOL_NODES ? (uint32_t)nslots : 0;
        pool__reset(p, base, base + cap[i]);
    }
    uint32_t n_slot = (uint32_t)nslots, nf = cap[POOL_FACETS], nt = cap[POOL_TRIS];
#define RES_ALLOC(field, count)                                                                                                       \
    do {                                                                                                                              \
        M->n##field = (count);                                                                                                        \
        if (!(M->field = calloc((size_t)M->n##field + 1, sizeof *M->field))) return fs_error_set(err, FS_ERR_NOMEM, "out of memory"); \
    } while (0)
#define RES_COPY(field, extra)                                                          \
    do {                                                                                \
        RES_ALLOC(field, H->n##field);                                                  \
        memcpy(M->field, H->field, ((size_t)H->n##field + (extra)) * sizeof *M->field); \
    } while (0)
    RES_ALLOC(polytopes, n_slot);
    RES_ALLOC(path_ranges, n_slot);
    RES_ALLOC(skies, n_slot);
    RES_ALLOC(facets, nf);
    RES_ALLOC(facet_uvs, r->textured ? nf : 1);
    RES_ALLOC(doors, cap[POOL_DOORS]);
    RES_ALLOC(edges, cap[POOL_EDGES]);
    RES_ALLOC(objects, cap[POOL_OBJECTS]);
    RES_ALLOC(instances, cap[POOL_OBJECTS]);
    RES_ALLOC(tris, nt);
    RES_ALLOC(tri_uvs, r->textured ? nt : 1);
    RES_ALLOC(bvh_nodes, n_slot + cap[POOL_NODES]);
    RES_ALLOC(paths, cap[POOL_PATHS]);
    RES_ALLOC(path_cones, cap[POOL_PATHS]);  /* path_cones[i] goes with paths[i] (polytope-local: no rebasing) */
    RES_ALLOC(light_nodes, cap[POOL_PATHS]); /* light_nodes[i] goes with paths[i] (range-local: no rebasing) */
    RES_ALLOC(walk_doors, cap[POOL_WALK]);
    RES_ALLOC(prims, cap[POOL_PRIMS]);
    /* the world's own arrays; sky_texels (kind STORAGE) with the extra element its upload reads */
    RES_COPY(materials, 0);
    RES_COPY(lights, 0);
    RES_COPY(sky_texels, 1);
    RES_COPY(sky_dist, 0);
    RES_ALLOC(sky_src, 1);
    RES_COPY(tex_levels, 0);
    RES_COPY(tex_texels, 0);
#undef RES_ALLOC
#undef RES_COPY
    M->features = H->features;
    M->bvh_stats = H->bvh_stats;
    return FS_OK;
}

static fs_gpu_bvh_node res__node(fs_gpu_bvh_node n, uint32_t leaf_from, uint32_t leaf_to, uint32_t inner_from, uint32_t inner_to)
{
    uint32_t i = (uint32_t)n.lo.w;
    n.lo.w = n.hi.w > 0 ? (float)(i - leaf_from + leaf_to) : (float)(i - inner_from + inner_to);
    return n;
}

static bool res__mesh_acquire(fs_gpu_resident *r, int mi)
{
    res__mesh *m = &r->meshes[mi];
    if (m->refs++ > 0) return true;
    const fs_gpu_host_scene *H = &r->H;
    m->gnode = pool__alloc(&r->pools[POOL_NODES], m->nnodes);
    m->gtri = pool__alloc(&r->pools[POOL_TRIS], m->ntris);
    if (m->gnode == UINT32_MAX || m->gtri == UINT32_MAX) return false;
    /* bottom level: internal children absolute (rebased), leaves relative to the instance's first triangle */
    for (uint32_t k = 0; k < m->nnodes; k++) {
        fs_gpu_bvh_node n = H->bvh_nodes[m->root + k];
        if (n.hi.w == 0) n.lo.w = (float)((uint32_t)n.lo.w - m->root + m->gnode);
        r->M.bvh_nodes[m->gnode + k] = n;
    }
    memcpy(&r->M.tris[m->gtri], &H->tris[m->t0], (size_t)m->ntris * sizeof *H->tris);
    if (r->textured) memcpy(&r->M.tri_uvs[m->gtri], &H->tri_uvs[m->t0], (size_t)m->ntris * sizeof *H->tri_uvs);
    res__dirty(r, FS_BIND_BVH_NODES, m->gnode, m->nnodes);
    res__dirty(r, FS_BIND_TRIS, m->gtri, m->ntris);
    if (r->textured) res__dirty(r, FS_BIND_TRI_UVS, m->gtri, m->ntris);
    return true;
}

static void res__mesh_release(fs_gpu_resident *r, int mi)
{
    res__mesh *m = &r->meshes[mi];
    if (--m->refs > 0) return;
    pool__free(&r->pools[POOL_NODES], m->gnode, m->nnodes);
    pool__free(&r->pools[POOL_TRIS], m->gtri, m->ntris);
}

/* Polytope p into a free slot, without its light-ray paths. false: a pool is full (relayout). */
static bool res__load(fs_gpu_resident *r, int p)
{
    if (r->nfree_slots == 0) return false;
    const fs_gpu_host_scene *H = &r->H;
    fs_gpu_host_scene *M = &r->M;
    const fs_gpu_polytope *pt = &H->polytopes[p];
    res__slot sl = { .poly = p };
    sl.fb = pool__alloc(&r->pools[POOL_FACETS], pt->nfacets);
    sl.db = pool__alloc(&r->pools[POOL_DOORS], r->nd[p]);
    sl.eb = pool__alloc(&r->pools[POOL_EDGES], r->ne[p]);
    sl.ob = pool__alloc(&r->pools[POOL_OBJECTS], pt->nobjects);
    sl.nb = pool__alloc(&r->pools[POOL_NODES], r->tnn[p]);
    uint32_t nq = res__nprims(H, p);
    sl.qb = pool__alloc(&r->pools[POOL_PRIMS], nq);
    if (sl.fb == UINT32_MAX || sl.db == UINT32_MAX || sl.eb == UINT32_MAX || sl.ob == UINT32_MAX || sl.nb == UINT32_MAX ||
        sl.qb == UINT32_MAX)
        return false;
    int s = r->free_slots[--r->nfree_slots];
    r->slots[s] = sl;
    r->slot[p] = s;
    r->held++;
    fs_gpu_polytope gp = *pt;
    gp.first_facet = sl.fb;
    gp.first_object = sl.ob;
    gp.first_prim = sl.qb;
    M->polytopes[s] = gp;
    /* shadow primitives: copies of geometry and local object indices, nothing to rebase */
    memcpy(&M->prims[sl.qb], &H->prims[pt->first_prim], (size_t)nq * sizeof *M->prims);
    res__dirty(r, FS_BIND_PRIMS, sl.qb, nq);
    M->skies[s] = H->skies[p];
    M->skies[s].nsources = 0; /* neighbour skies name world polytopes and doors, not slots: own sky only */
    M->path_ranges[s] = (fs_gpu_path_range){ 0 };
    res__dirty(r, FS_BIND_POLYTOPES, (uint32_t)s, 1);
    res__dirty(r, FS_BIND_SKIES, (uint32_t)s, 1);
    res__dirty(r, FS_BIND_PATH_RANGES, (uint32_t)s, 1);
    for (uint32_t k = 0; k < pt->nfacets; k++) {
        fs_gpu_facet f = H->facets[pt->first_facet + k];
        f.first_door = f.ndoors ? f.first_door - r->d0[p] + sl.db : 0;
        M->facets[sl.fb + k] = f;
        if (r->textured) M->facet_uvs[sl.fb + k] = H->facet_uvs[pt->first_facet + k];
    }
    res__dirty(r, FS_BIND_FACETS, sl.fb, pt->nfacets);
    if (r->textured) res__dirty(r, FS_BIND_FACET_UVS, sl.fb, pt->nfacets);
    for (uint32_t k = 0; k < r->nd[p]; k++) {
        fs_gpu_door d = H->doors[r->d0[p] + k];
        d.first_edge = d.nedges ? d.first_edge - r->e0[p] + sl.eb : 0;
        int q = r->slot[d.to];
        d.to = q >= 0 ? (uint32_t)q : 0u; /* slot 0: outside what is held */
        M->doors[sl.db + k] = d;
    }
    res__dirty(r, FS_BIND_DOORS, sl.db, r->nd[p]);
    memcpy(&M->edges[sl.eb], &H->edges[r->e0[p]], (size_t)r->ne[p] * sizeof *M->edges);
    res__dirty(r, FS_BIND_EDGES, sl.eb, r->ne[p]);
    for (uint32_t k = 0; k < pt->nobjects; k++) {
        uint32_t i = pt->first_object + k;
        fs_gpu_object o = H->objects[i];
        fs_gpu_instance in = H->instances[i];
        int mi = r->mesh_of_obj[i];
        if (mi >= 0) {
            if (!res__mesh_acquire(r, mi)) return false;
            const res__mesh *m = &r->meshes[mi];
            in.root = in.root - m->root + m->gnode;
            in.first_tri = in.first_tri - m->t0 + m->gtri;
            o.first_tri = o.first_tri - m->t0 + m->gtri;
        }
        M->objects[sl.ob + k] = o;
        M->instances[sl.ob + k] = in;
    }
    res__dirty(r, FS_BIND_OBJECTS, sl.ob, pt->nobjects);
    res__dirty(r, FS_BIND_INSTANCES, sl.ob, pt->nobjects);
    /* the top level: root at node s, the rest in the node pool; leaves name objects */
    if (pt->nobjects > 0) {
        M->bvh_nodes[s] = res__node(H->bvh_nodes[p], pt->first_object, sl.ob, r->tn0[p], sl.nb);
        for (uint32_t k = 0; k < r->tnn[p]; k++)
            M->bvh_nodes[sl.nb + k] = res__node(H->bvh_nodes[r->tn0[p] + k], pt->first_object, sl.ob, r->tn0[p], sl.nb);
        res__dirty(r, FS_BIND_BVH_NODES, sl.nb, r->tnn[p]);
    } else M->bvh_nodes[s] = (fs_gpu_bvh_node){ 0 };
    res__dirty(r, FS_BIND_BVH_NODES, (uint32_t)s, 1);
    return true;
}

/* p's light-ray paths (p is held, and so is its shadow support). false: a pool is full. */
static bool res__load_paths(fs_gpu_resident *r, int p)
{
    const fs_gpu_host_scene *H = &r->H;
    fs_gpu_host_scene *M = &r->M;
    int s = r->slot[p];
    res__slot *sl = &r->slots[s];
    const fs_gpu_path_range *pr = &H->path_ranges[p];
    sl->pb = pool__alloc(&r->pools[POOL_PATHS], pr->count);
    sl->wb = pool__alloc(&r->pools[POOL_WALK], r->nwalk[p]);
    if (sl->pb == UINT32_MAX || sl->wb == UINT32_MAX) return false;
    sl->nw = r->nwalk[p];
    uint32_t at = sl->wb;
    for (uint32_t k = 0; k < pr->count; k++) {
        fs_gpu_path pa = H->paths[pr->first + k];
        for (uint32_t j = 0; j < pa.door_count; j++) {
            fs_gpu_walk_door wd = H->walk_doors[pa.first_door + j];
            int q = r->slot[wd.from];
            if (q < 0) return false; /* cannot happen: the support is loaded first */
            wd.door = wd.door - r->d0[wd.from] + r->slots[q].db;
            wd.from = (uint32_t)q;
            M->walk_doors[at + j] = wd;
        }
        pa.polytope = (uint32_t)s;
        pa.first_door = at;
        at += pa.door_count;
        M->paths[sl->pb + k] = pa;
        M->path_cones[sl->pb + k] = H->path_cones[pr->first + k];
        M->light_nodes[sl->pb + k] = H->light_nodes[pr->first + k];
    }
    M->path_ranges[s] = (fs_gpu_path_range){ .first = sl->pb, .count = pr->count };
    r->has_paths[p] = 1;
    res__dirty(r, FS_BIND_PATHS, sl->pb, pr->count);
    res__dirty(r, FS_BIND_PATH_CONES, sl->pb, pr->count);
    res__dirty(r, FS_BIND_LIGHT_NODES, sl->pb, pr->count);
    res__dirty(r, FS_BIND_WALK_DOORS, sl->wb, sl->nw);
    res__dirty(r, FS_BIND_PATH_RANGES, (uint32_t)s, 1);
    return true;
}

static void res__drop_paths(fs_gpu_resident *r, int p)
{
    int s = r->slot[p];
    res__slot *sl = &r->slots[s];
    pool__free(&r->pools[POOL_PATHS], sl->pb, r->H.path_ranges[p].count);
    pool__free(&r->pools[POOL_WALK], sl->wb, sl->nw);
    r->M.path_ranges[s] = (fs_gpu_path_range){ 0 };
    res__dirty(r, FS_BIND_PATH_RANGES, (uint32_t)s, 1);
    r->has_paths[p] = 0;
}

static void res__unload(fs_gpu_resident *r, int p)
{
    if (r->has_paths[p]) res__drop_paths(r, p);
    int s = r->slot[p];
    const res__slot *sl = &r->slots[s];
    const fs_gpu_polytope *pt = &r->H.polytopes[p];
    pool__free(&r->pools[POOL_FACETS], sl->fb, pt->nfacets);
    pool__free(&r->pools[POOL_DOORS], sl->db, r->nd[p]);
    pool__free(&r->pools[POOL_EDGES], sl->eb, r->ne[p]);
    pool__free(&r->pools[POOL_OBJECTS], sl->ob, pt->nobjects);
    pool__free(&r->pools[POOL_NODES], sl->nb, r->tnn[p]);
    pool__free(&r->pools[POOL_PRIMS], sl->qb, res__nprims(&r->H, p));
    for (uint32_t k = 0; k < pt->nobjects; k++)
        if (r->mesh_of_obj[pt->first_object + k] >= 0) res__mesh_release(r, r->mesh_of_obj[pt->first_object + k]);
    /* nothing points at the slot any more (its neighbours' doors are redirected), but zero it so a
     * stale read cannot find geometry */
    r->M.polytopes[s] = (fs_gpu_polytope){ 0 };
    r->M.bvh_nodes[s] = (fs_gpu_bvh_node){ 0 };
    r->M.skies[s] = (fs_gpu_sky){ 0 };
    res__dirty(r, FS_BIND_POLYTOPES, (uint32_t)s, 1);
    res__dirty(r, FS_BIND_BVH_NODES, (uint32_t)s, 1);
    res__dirty(r, FS_BIND_SKIES, (uint32_t)s, 1);
    r->slots[s].poly = -1;
    r->free_slots[r->nfree_slots++] = s;
    r->slot[p] = -1;
    r->held--;
}

/* The doors of p and those leading into p, after p entered or left. */
static void res__fix_doors(fs_gpu_resident *r, int p)
{
    for (uint32_t k = 0; k < r->nd[p]; k++) {
        uint32_t d = r->d0[p] + k;
        int q = (int)r->H.doors[d].to;
        if (r->slot[p] >= 0) {
            uint32_t gd = r->slots[r->slot[p]].db + k;
            r->M.doors[gd].to = r->slot[q] >= 0 ? (uint32_t)r->slot[q] : 0u;
            res__dirty(r, FS_BIND_DOORS, gd, 1);
        }
        int td = r->twin[d];
        if (td >= 0 && r->slot[q] >= 0) {
            uint32_t gd = r->slots[r->slot[q]].db + ((uint32_t)td - r->d0[q]);
            r->M.doors[gd].to = r->slot[p] >= 0 ? (uint32_t)r->slot[p] : 0u;
            res__dirty(r, FS_BIND_DOORS, gd, 1);
        }
    }
}

static uint32_t res__cap(uint64_t need) { return need * 2 + 16 > UINT32_MAX / 2 ? UINT32_MAX / 2 : (uint32_t)(need * 2 + 16); }

/* Everything needed, laid out afresh at twice its size, and a new device scene (full upload). */
static fs_status res__relayout(fs_gpu_resident *r, fs_error *err)
{
    const fs_gpu_host_scene *H = &r->H;
    uint64_t need[POOL_COUNT] = { 0 };
    int count = 0;
    uint8_t *mesh_seen = calloc((size_t)r->nmeshes + 1, 1);
    if (!mesh_seen) return fs_error_set(err, FS_ERR_NOMEM, "out of memory");
    for (int p = 0; p < r->np; p++) {
        if (!r->need[p]) continue;
        count++;
        const fs_gpu_polytope *pt = &H->polytopes[p];
        need[POOL_FACETS] += pt->nfacets;
        need[POOL_DOORS] += r->nd[p];
        need[POOL_EDGES] += r->ne[p];
        need[POOL_OBJECTS] += pt->nobjects;
        need[POOL_NODES] += r->tnn[p];
        need[POOL_PRIMS] += res__nprims(H, p);
        for (uint32_t k = 0; k < pt->nobjects; k++) {
            int mi = r->mesh_of_obj[pt->first_object + k];
            if (mi < 0 || mesh_seen[mi]) continue;
            mesh_seen[mi] = 1;
            need[POOL_NODES] += r->meshes[mi].nnodes;
            need[POOL_TRIS] += r->meshes[mi].ntris;
        }
        if (r->need[p] == 2) {
            need[POOL_PATHS] += H->path_ranges[p].count;
            need[POOL_WALK] += r->nwalk[p];
        }
    }
    free(mesh_seen);
    uint32_t cap[POOL_COUNT];
    for (int i = 0; i < POOL_COUNT; i++) cap[i] = res__cap(need[i]);
    int nslots = 2 * count + 2;
    if (nslots > r->np + 1) nslots = r->np + 1;
    if (nslots < 2) nslots = 2;
    if (r->scene) {
        fs_gpu_scene_destroy(r->scene); /* waits for the device */
        r->scene = NULL;
    }
    fs_status st = res__layout(r, nslots, cap, err);
    if (st != FS_OK) return st;
    for (int p = 0; p < r->np; p++)
        if (r->need[p] && !res__load(r, p)) return fs_error_set(err, FS_ERR_INTERNAL, "fs_gpu_resident: layout too small");
    for (int p = 0; p < r->np; p++) {
        if (r->slot[p] >= 0) res__fix_doors(r, p);
        if (r->need[p] == 2 && !res__load_paths(r, p)) return fs_error_set(err, FS_ERR_INTERNAL, "fs_gpu_resident: layout too small");
    }
    res__clean(r);
    return fs_gpu_scene_create_host(r->gpu, &r->wcopy, &r->M, r->costs,
                                    r->gpu->scene_access == FS_GPU_SCENE_STORAGE ? FS_GPU_SCENE_STORAGE : FS_GPU_SCENE_TEXEL,
                                    &r->scene, err);
}

/* The dirty element ranges of every binding into a staging buffer of the ring, and a command
 * buffer copying them into the scene, submitted without waiting (see res__upload). *bytes gets the
 * scene bytes written, *wait_ms the time spent waiting for a ring entry (normally 0). */
static fs_status res__flush(fs_gpu_resident *r, uint64_t *bytes, double *wait_ms, fs_error *err)
{
    fs_gpu *g = r->gpu;
    struct {
        int b;
        VkDeviceSize src, dst, n;
        const void *data;
    } parts[FS_BIND_COUNT];
    int nparts = 0;
    VkDeviceSize total = 0;
#define RES_PART(NAME, index, KIND, T, name)                                                                                \
    if (r->dirty_hi[FS_BIND_##NAME] > r->dirty_lo[FS_BIND_##NAME]) {                                                        \
        VkDeviceSize es = sizeof *r->M.name, lo = r->dirty_lo[FS_BIND_##NAME], n = (r->dirty_hi[FS_BIND_##NAME] - lo) * es; \
        parts[nparts].b = FS_BIND_##NAME;                                                                                   \
        parts[nparts].src = total;                                                                                          \
        parts[nparts].dst = lo * es;                                                                                        \
        parts[nparts].n = n;                                                                                                \
        parts[nparts].data = (const char *)r->M.name + lo * es;                                                             \
        nparts++;                                                                                                           \
        total += (n + 15) & ~(VkDeviceSize)15;                                                                              \
    }
    FS_GPU_SCENE_ARRAYS(RES_PART)
#undef RES_PART
    *bytes = 0;
    *wait_ms = 0;
    if (nparts == 0) return FS_OK;
    if (!r->pool) {
        VkCommandPoolCreateInfo pci = { .sType = VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO, .flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT, .queueFamilyIndex = g->queue_family };
        FS_VK_TRY(vkCreateCommandPool(g->device, &pci, NULL, &r->pool));
    }
    res__upload *u = &r->ring[r->ring_next];
    if (!u->cb) {
        VkCommandBufferAllocateInfo ai = { .sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO, .commandPool = r->pool, .level = VK_COMMAND_BUFFER_LEVEL_PRIMARY, .commandBufferCount = 1 };
        FS_VK_TRY(vkAllocateCommandBuffers(g->device, &ai, &u->cb));
        VkFenceCreateInfo fci = { .sType = VK_STRUCTURE_TYPE_FENCE_CREATE_INFO };
        FS_VK_TRY(vkCreateFence(g->device, &fci, NULL, &u->fence));
    }
    if (u->busy) {
        double tw = res__now_ms();
        FS_VK_TRY(vkWaitForFences(g->device, 1, &u->fence, VK_TRUE, UINT64_MAX));
        *wait_ms = res__now_ms() - tw;
        u->busy = false;
    }
    FS_VK_TRY(vkResetFences(g->device, 1, &u->fence));
    if (u->staging.size < total) {
        fs_vk_buffer_destroy(g, &u->staging);
        /* room for growth: most updates are of a similar size */
        fs_status st = fs_vk_buffer_create(g, total * 2, 0, FS_MEM_HOST, &u->staging, err);
        if (st != FS_OK) return st;
    }
    VkBufferCopy region[1];
    FS_VK_TRY(vkResetCommandBuffer(u->cb, 0));
    VkCommandBufferBeginInfo bi = { .sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO, .flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT };
    FS_VK_TRY(vkBeginCommandBuffer(u->cb, &bi));
    /* the frames submitted before have read the old contents (and written nothing here) */
    VkMemoryBarrier before = { .sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER, .srcAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_UNIFORM_READ_BIT | VK_ACCESS_TRANSFER_WRITE_BIT, .dstAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT };
    vkCmdPipelineBarrier(u->cb, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 1, &before, 0,
                         NULL, 0, NULL);
    for (int i = 0; i < nparts; i++) {
        fs_vk_buffer *buf = fs_gpu_scene_buffer(r->scene, parts[i].b);
        if (parts[i].dst + parts[i].n > buf->size) {
            vkEndCommandBuffer(u->cb);
            return fs_error_set(err, FS_ERR_INTERNAL, "fs_gpu_resident: write past binding %d", parts[i].b);
        }
        memcpy((char *)u->staging.map + parts[i].src, parts[i].data, parts[i].n);
        region[0] = (VkBufferCopy){ .srcOffset = parts[i].src, .dstOffset = parts[i].dst, .size = parts[i].n };
        vkCmdCopyBuffer(u->cb, u->staging.buffer, buf->buffer, 1, region);
        *bytes += parts[i].n;
    }
    /* ... and the frames submitted after read the new ones */
    VkMemoryBarrier after = { .sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER, .srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT, .dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_UNIFORM_READ_BIT | VK_ACCESS_TRANSFER_READ_BIT };
    vkCmdPipelineBarrier(u->cb, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 1, &after, 0,
                         NULL, 0, NULL);
    FS_VK_TRY(vkEndCommandBuffer(u->cb));
    VkSubmitInfo si = { .sType = VK_STRUCTURE_TYPE_SUBMIT_INFO, .commandBufferCount = 1, .pCommandBuffers = &u->cb };
    FS_VK_TRY(vkQueueSubmit(g->queue, 1, &si, u->fence));
    u->busy = true;
    r->ring_next = (r->ring_next + 1) % RES_RING;
    return FS_OK;
fail:
    return err->status;
}

fs_status fs_gpu_resident_update(fs_gpu_resident *r, const uint8_t *mask, fs_gpu_resident_stats *stats, fs_error *err)
{
    fs_error local;
    if (!err) err = &local;
    double t0 = res__now_ms();
    fs_gpu_resident_stats sv = { 0 };
    /* the same set as last time (most frames): nothing to do, and no pass over the world's
     * polytopes beyond this compare */
    if (r->scene && r->last_ok && memcmp(mask, r->last_mask, (size_t)r->np) == 0) {
        if (stats) {
            sv.resident = r->resident;
            sv.held = r->held;
            for (int m = 0; m < r->nmeshes; m++) sv.meshes += r->meshes[m].refs > 0;
            sv.device_bytes = fs_gpu_scene_array_memory(r->scene);
            sv.upload_ms = res__now_ms() - t0;
            *stats = sv;
        }
        return FS_OK;
    }
    r->last_ok = false;
    int count = 0, resident = 0;
    for (int p = 0; p < r->np; p++) r->need[p] = mask[p] ? 2 : 0;
    for (int p = 0; p < r->np; p++) {
        if (r->need[p] != 2) continue;
        resident++;
        for (int k = r->sup_first[p]; k < r->sup_first[p + 1]; k++)
            if (!r->need[r->sup[k]]) r->need[r->sup[k]] = 1;
    }
    for (int p = 0; p < r->np; p++) count += r->need[p] != 0;
    fs_status st = FS_OK;
    /* a full pool or slot table grows; one four times too large shrinks, so memory follows the set */
    bool relayout = !r->scene || count > r->nslots - 1 || (r->nslots > 64 && 4 * count + 2 < r->nslots);
    int entered = 0, left = 0;
    uint64_t bytes = 0;
    if (!relayout) {
        int *changed = malloc(((size_t)r->np + 1) * sizeof *changed), nch = 0;
        if (!changed) return fs_error_set(err, FS_ERR_NOMEM, "out of memory");
        for (int p = 0; p < r->np; p++) {
            if (r->slot[p] < 0) continue;
            if (!r->need[p]) {
                res__unload(r, p);
                changed[nch++] = p;
                left++;
            } else if (r->need[p] == 1 && r->has_paths[p]) res__drop_paths(r, p);
        }
        for (int p = 0; p < r->np && !relayout; p++)
            if (r->need[p] && r->slot[p] < 0) {
                if (!res__load(r, p)) relayout = true;
                else {
                    changed[nch++] = p;
                    entered++;
                }
            }
        for (int p = 0; p < r->np && !relayout; p++)
            if (r->need[p] == 2 && !r->has_paths[p] && !res__load_paths(r, p)) relayout = true;
        if (!relayout)
            for (int i = 0; i < nch; i++) res__fix_doors(r, changed[i]);
        free(changed);
        if (!relayout) {
            for (int s = 0; s < r->nslots; s++) r->slot_mask[s] = r->slots[s].poly >= 0 && r->need[r->slots[s].poly] == 2;
            st = res__flush(r, &bytes, &sv.wait_ms, err);
            res__clean(r);
        }
    }
    if (st == FS_OK && relayout) {
        entered = count;
        left = 0;
        st = res__relayout(r, err);
        if (st == FS_OK) {
            for (int s = 0; s < r->nslots; s++) r->slot_mask[s] = r->slots[s].poly >= 0 && r->need[r->slots[s].poly] == 2;
            bytes = fs_gpu_scene_array_memory(r->scene);
        }
    }
    r->resident = resident;
    sv.resident = resident;
    sv.held = r->held;
    sv.entered = entered;
    sv.left = left;
    sv.bytes_uploaded = bytes;
    sv.relayout = relayout;
    for (int m = 0; m < r->nmeshes; m++) sv.meshes += r->meshes[m].refs > 0;
    sv.device_bytes = r->scene ? fs_gpu_scene_array_memory(r->scene) : 0;
    sv.upload_ms = res__now_ms() - t0;
    if (stats) *stats = sv;
    if (st == FS_OK) {
        memcpy(r->last_mask, mask, (size_t)r->np);
        r->last_ok = true;
    }
    return st;
}

fs_gpu_scene *fs_gpu_resident_scene(fs_gpu_resident *r) { return r->scene; }

int fs_gpu_resident_slot_polytope(const fs_gpu_resident *r, int slot)
{
    return slot > 0 && slot < r->nslots ? r->slots[slot].poly : -1;
}

fs_status fs_gpu_resident_map_desc(fs_gpu_resident *r, const fs_gpu_render_desc *desc, fs_gpu_render_desc *out, fs_error *err)
{
    if (!r->scene) return fs_error_set(err, FS_ERR_INTERNAL, "fs_gpu_resident: no update yet");
    *out = desc ? *desc : (fs_gpu_render_desc){ 0 };
    if (out->prim) return fs_error_set(err, FS_ERR_VALUE, "fs_gpu_resident: the primitive output (prim) is not available");
    const fs_camera *c = out->camera ? out->camera : &r->wcopy.camera;
    if (c->polytope < 0 || c->polytope >= r->np)
        return fs_error_set(err, FS_ERR_VALUE, "camera polytope %d out of range (%d polytopes)", c->polytope, r->np);
    r->cam = *c;
    /* not held at all: slot 0, never resident, so background everywhere as under the mask */
    r->cam.polytope = r->slot[c->polytope] >= 0 ? r->slot[c->polytope] : 0;
    out->camera = &r->cam;
    if (out->nspheres < 0 || out->nspheres > FS_GPU_MAX_DYN_SPHERES || (out->nspheres > 0 && !out->spheres))
        return fs_error_set(err, FS_ERR_VALUE, "%d dynamic spheres (at most %d)", out->nspheres, FS_GPU_MAX_DYN_SPHERES);
    int n = 0;
    for (int i = 0; i < out->nspheres; i++) {
        fs_gpu_sphere q = out->spheres[i];
        if (q.polytope < 0 || q.polytope >= r->np) return fs_error_set(err, FS_ERR_VALUE, "dynamic sphere %d: polytope %d", i, q.polytope);
        if (r->slot[q.polytope] < 0) continue; /* no ray of what is held can reach it */
        q.polytope = r->slot[q.polytope];
        r->spheres[n++] = q;
    }
    out->spheres = n ? r->spheres : NULL;
    out->nspheres = n;
    /* no mask when the whole world is held and resident (as play passes none then) */
    out->resident = r->held == r->np && r->resident == r->np ? NULL : r->slot_mask;
    return FS_OK;
}

fs_status fs_gpu_resident_render(fs_gpu_resident *r, const fs_gpu_render_desc *desc, fs_frame *frame, fs_gpu_stats *stats,
                                 fs_error *err)
{
    fs_error local;
    if (!err) err = &local;
    fs_gpu_render_desc d;
    fs_status st = fs_gpu_resident_map_desc(r, desc, &d, err);
    if (st != FS_OK) return st;
    if ((st = fs_gpu_render(r->scene, &d, frame, stats, err)) != FS_OK) return st;
    /* ids name slots: back to world polytopes */
    size_t pixels = (size_t)frame->width * (size_t)frame->height;
    for (size_t i = 0; i < pixels; i++) {
        int s = FS_ID_POLY(frame->id[i]);
        if (s < 0) continue;
        int p = s < r->nslots ? r->slots[s].poly : -1;
        if (p < 0) return fs_error_set(err, FS_ERR_INTERNAL, "fs_gpu_resident: pixel %zu names slot %d, which holds nothing", i, s);
        frame->id[i] = (frame->id[i] & 0xFFFFu) | ((uint32_t)(p + 1) << 16);
    }
    return FS_OK;
}
