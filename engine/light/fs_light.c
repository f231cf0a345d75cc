/* fs_light.c - enumeration of light-ray paths (paper Section 4.2, Fig. 7b) by the paper's sampled
 * light rays or by exact beam tracing through door windows, and their packing for the GPU. */
#include <limits.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "light_local.h"

fs_light_config fs_light_config_default(void)
{
    fs_light_config c;
    memset(&c, 0, sizeof c);
    c.method = FS_LIGHT_EXACT;
    c.max_crossings = -1;
    c.max_distance = 0;
    return c;
}

/* ---------------------------------------------------------------- directions */

static uint64_t light__splitmix(uint64_t *s)
{
    uint64_t z = (*s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

static double light__radical_inverse(uint32_t i, uint32_t base)
{
    double inv = 1.0 / base, f = inv, r = 0;
    while (i) {
        r += f * (double)(i % base);
        i /= base;
        f *= inv;
    }
    return r;
}

void fs_light_direction(int m, uint64_t seed, uint32_t i, double dir[3])
{
    /* A prefix-nested low-discrepancy set: the first N directions are the same for every total, so
     * doubling N only adds rays and "paths added by doubling" measures completeness cleanly. The
     * Cranley-Patterson shift keeps directions off the axes (doors are often axis-aligned). */
    uint64_t s = seed;
    double s1 = (double)(light__splitmix(&s) >> 11) * (1.0 / 9007199254740992.0);
    double s2 = (double)(light__splitmix(&s) >> 11) * (1.0 / 9007199254740992.0);
    double u = light__radical_inverse(i, 2) + s1;
    u -= floor(u);
    if (m == 2) {
        double phi = 2.0 * LIGHT_PI * u;
        dir[0] = cos(phi);
        dir[1] = sin(phi);
        dir[2] = 0;
        return;
    }
    double v = light__radical_inverse(i, 3) + s2;
    v -= floor(v);
    double z = 1.0 - 2.0 * u, r = sqrt(fmax(0.0, 1.0 - z * z)), phi = 2.0 * LIGHT_PI * v;
    dir[0] = r * cos(phi);
    dir[1] = r * sin(phi);
    dir[2] = z;
}

/* ---------------------------------------------------------------- the path trie */

typedef struct light_node {
    int parent, door, light, poly, depth;
    int ddepth;    /* designed doors among the depth (cut faces, fs_door.cut, are not counted) */
    double pos[3]; /* the light in this node's polytope coordinates */
    double reach;
} light_node;

typedef struct light_trie {
    light_node *nodes;
    int n, cap, max_nodes;
    /* (parent, door) -> child, open addressing; keys are parent * ndoors + door */
    long long *keys;
    int *vals;
    size_t hcap;
    int ndoors_world;
    const fs_world *w;
    bool overflow, nomem;
    /* The byte budget (fs_light_config.max_bytes): every block the enumeration holds (nodes, hash,
     * the beam's stacks, counted in stack_bytes) plus what packing the paths will need, checked
     * before each growth, so the peak stays under max_bytes whatever max_crossings/max_distance ask. */
    size_t max_bytes, stack_bytes;
    long long total_doors; /* sum of the nodes' depths: the door indices packing writes */
    bool over_bytes;       /* overflow came from max_bytes, not max_nodes */
} light_trie;

typedef struct light_sort_item {
    int poly, light, depth, node;
    const int *seq;
} light_sort_item; /* packing */

static size_t light__trie_bytes(const light_trie *t)
{
    return (size_t)t->cap * sizeof(light_node) + t->hcap * (sizeof(long long) + sizeof(int)) + t->stack_bytes;
}

/* light__pack's blocks for n paths and `total` door indices (its seqs, items and the result; the
 * GPU's copy is made later from the result, by engine/gpu). */
static size_t light__pack_bytes(size_t n, size_t total)
{
    return (total + 1) * 2 * sizeof(int) + (n + 1) * (sizeof(light_sort_item) + sizeof(fs_light_path));
}

/* May the enumeration hold `more` bytes beyond what it holds now (a new block while the old one is
 * still there: realloc's peak)? No: the set is over the byte budget. */
static bool light__fits(light_trie *t, size_t more)
{
    size_t have = light__trie_bytes(t) + light__pack_bytes((size_t)t->n + 1, (size_t)t->total_doors);
    if (have <= t->max_bytes && more <= t->max_bytes - have) return true;
    t->overflow = t->over_bytes = true;
    return false;
}

static int light__trie_push(light_trie *t, int parent, int door, int light, int poly, int depth, const double pos[3],
                            double reach)
{
    if (t->n >= t->max_nodes) {
        t->overflow = true;
        return -1;
    }
    t->total_doors += depth;
    if (!light__fits(t, 0)) return -1;
    if (t->n == t->cap) {
        int nc = t->cap ? 2 * t->cap : 256;
        if (!light__fits(t, sizeof(light_node) * (size_t)nc)) return -1;
        light_node *nn = realloc(t->nodes, sizeof *nn * (size_t)nc);
        if (!nn) {
            t->nomem = true;
            return -1;
        }
        t->nodes = nn;
        t->cap = nc;
    }
    light_node *nd = &t->nodes[t->n];
    nd->parent = parent;
    nd->door = door;
    nd->light = light;
    nd->poly = poly;
    nd->depth = depth;
    nd->ddepth = parent >= 0 ? t->nodes[parent].ddepth + (door >= 0 && !t->w->doors[door].cut) : 0;
    fs_v3_copy(nd->pos, pos);
    nd->reach = reach;
    return t->n++;
}

static size_t light__hash(long long k)
{
    uint64_t x = (uint64_t)k * 0x9E3779B97F4A7C15ull;
    return (size_t)(x ^ (x >> 29));
}

static bool light__hash_grow(light_trie *t)
{
    size_t nc = t->hcap ? 2 * t->hcap : 1024;
    if (!light__fits(t, (sizeof(long long) + sizeof(int)) * nc)) return false;
    long long *nk = malloc(sizeof *nk * nc);
    int *nv = malloc(sizeof *nv * nc);
    if (!nk || !nv) {
        free(nk);
        free(nv);
        t->nomem = true;
        return false;
    }
    for (size_t i = 0; i < nc; i++) nk[i] = -1;
    for (size_t i = 0; i < t->hcap; i++) {
        if (t->keys[i] < 0) continue;
        size_t h = light__hash(t->keys[i]) & (nc - 1);
        while (nk[h] >= 0) h = (h + 1) & (nc - 1);
        nk[h] = t->keys[i];
        nv[h] = t->vals[i];
    }
    free(t->keys);
    free(t->vals);
    t->keys = nk;
    t->vals = nv;
    t->hcap = nc;
    return true;
}

/* The child of `parent` through `door`, created (with the light mapped through the door) if new. */
static int light__trie_child(light_trie *t, const fs_world *w, int parent, int door, double reach)
{
    if ((size_t)(t->n + 1) * 2 > t->hcap && !light__hash_grow(t)) return -1; /* nomem or over the byte budget */
    long long key = (long long)parent * t->ndoors_world + door;
    size_t h = light__hash(key) & (t->hcap - 1);
    while (t->keys[h] >= 0) {
        if (t->keys[h] == key) {
            int c = t->vals[h];
            if (reach < t->nodes[c].reach) t->nodes[c].reach = reach;
            return c;
        }
        h = (h + 1) & (t->hcap - 1);
    }
    const light_node *p = &t->nodes[parent];
    double pos[3];
    fs_door_map_point(&w->doors[door], p->pos, pos);
    int c = light__trie_push(t, parent, door, p->light, w->doors[door].to, p->depth + 1, pos, reach);
    if (c < 0) return -1;
    t->keys[h] = key;
    t->vals[h] = c;
    return c;
}

static void light__trie_free(light_trie *t)
{
    free(t->nodes);
    free(t->keys);
    free(t->vals);
}

/* ---------------------------------------------------------------- sampled light rays */

/* One light ray (Fig. 7b): walked intrinsically through doors; every polytope it enters within the
 * budget gets the door sequence so far. Objects are transparent to light rays (see fs_light.h). */
typedef struct light_ray_state {
    light_trie *t;
    const fs_light *L;
    int node, max_crossings;
    double max_distance, min_att;
} light_ray_state;

static int light__ray_visit(void *user, const fs_world *w, const light_seg *s, int f, double te, const double xe[3])
{
    light_ray_state *rs = user;
    if (f < 0) return -1;
    if (!w->has_cut_doors && s->crossings >= rs->max_crossings) return -1;
    double r = s->travelled + te;
    if (r > rs->max_distance) return -1; /* reaches the door beyond the budget */
    /* with cut faces the attenuation cutoff is applied to whole designed paths when packing */
    if (!w->has_cut_doors && rs->min_att > 0 && rs->L->intensity / (1.0 + rs->L->falloff * r * r) < rs->min_att) return -1;
    int door = fs_world_door_at(w, s->poly, f, xe, LIGHT_DOOR_TOL);
    if (door < 0) return -1; /* a wall stops the light ray */
    /* a cut face is not a crossing: only designed doors count against max_crossings */
    if (w->has_cut_doors && !w->doors[door].cut && s->crossings - s->cut_crossings >= rs->max_crossings) return -1;
    if (w->has_cut_doors && w->doors[door].cut && s->crossings > rs->max_crossings + w->ndoors) return -1;
    rs->node = light__trie_child(rs->t, w, rs->node, door, r);
    return rs->node < 0 ? -1 : door;
}

static void light__trace_ray(const fs_world *w, light_trie *t, int root, const double dir[3], int max_crossings,
                             double max_distance, double min_att)
{
    light_ray_state rs = { t, &w->lights[t->nodes[root].light], root, max_crossings, max_distance, min_att };
    light__walk_segment(w, t->nodes[root].poly, t->nodes[root].pos, dir, INFINITY, light__ray_visit, &rs);
}

/* ---------------------------------------------------------------- exact beam tracing */

/* A window: the part of a door patch that straight rays from the (unfolded) light reach through
 * all previous doors. m = 3: a convex polygon; m = 2: a segment (2 points). */
typedef struct light_window {
    int n;
    double v[FS_LIGHT_MAX_WINDOW_VERTS][3];
} light_window;

typedef struct light_beam {
    const fs_world *w;
    light_trie *t;
    int max_crossings;
    double max_distance;
    double min_att;
    light_window *stack;        /* one window per depth */
    struct light_frame *frames; /* one frame per depth */
    int cap;                    /* entries of stack and frames */
    long long clipped;
    bool limit; /* a window outgrew FS_LIGHT_MAX_WINDOW_VERTS */
} light_beam;

static double light__poly_measure(int m, const light_window *wi)
{
    if (m == 2) return wi->n == 2 ? fs_v3_dist(wi->v[0], wi->v[1]) : 0.0;
    double a[3] = { 0, 0, 0 };
    for (int i = 1; i + 1 < wi->n; i++) {
        double e1[3], e2[3], c[3];
        fs_v3_sub(wi->v[i], wi->v[0], e1);
        fs_v3_sub(wi->v[i + 1], wi->v[0], e2);
        fs_v3_cross(e1, e2, c);
        fs_v3_add(a, c, a);
    }
    return 0.5 * fs_v3_len(a);
}

static double light__seg_dist(const double p[3], const double a[3], const double b[3])
{
    double e[3], r[3];
    fs_v3_sub(b, a, e);
    fs_v3_sub(p, a, r);
    double ee = fs_v3_dot(e, e);
    double s = ee > 0 ? fmin(1.0, fmax(0.0, fs_v3_dot(r, e) / ee)) : 0.0;
    double c[3];
    fs_v3_mad(a, e, s, c);
    return fs_v3_dist(p, c);
}

/* Distance from p to a window (convex polygon, or a segment for m = 2). */
static double light__window_dist(int m, const light_window *wi, const double p[3])
{
    if (m == 2 || wi->n < 3) return light__seg_dist(p, wi->v[0], wi->v[wi->n > 1 ? 1 : 0]);
    /* a robust normal: Newell's sum */
    double nrm[3] = { 0, 0, 0 };
    for (int i = 0; i < wi->n; i++) {
        const double *a = wi->v[i], *b = wi->v[(i + 1) % wi->n];
        nrm[0] += (a[1] - b[1]) * (a[2] + b[2]);
        nrm[1] += (a[2] - b[2]) * (a[0] + b[0]);
        nrm[2] += (a[0] - b[0]) * (a[1] + b[1]);
    }
    double nl = fs_v3_len(nrm);
    if (nl <= 0) return light__seg_dist(p, wi->v[0], wi->v[1]);
    fs_v3_scale(nrm, 1.0 / nl, nrm);
    double r[3];
    fs_v3_sub(p, wi->v[0], r);
    double h = fs_v3_dot(r, nrm);
    double proj[3];
    fs_v3_mad(p, nrm, -h, proj);
    bool inside = true;
    for (int i = 0; i < wi->n && inside; i++) {
        double e[3], rr[3], c[3];
        fs_v3_sub(wi->v[(i + 1) % wi->n], wi->v[i], e);
        fs_v3_sub(proj, wi->v[i], rr);
        fs_v3_cross(e, rr, c);
        if (fs_v3_dot(c, nrm) < 0) inside = false;
    }
    if (inside) return fabs(h);
    double best = INFINITY;
    for (int i = 0; i < wi->n; i++) best = fmin(best, light__seg_dist(p, wi->v[i], wi->v[(i + 1) % wi->n]));
    return best;
}

/* Clip `in` to the half-space nrm.x >= off (Sutherland-Hodgman; m = 2 clips the segment). */
static bool light__clip(int m, const light_window *in, const double nrm[3], double off, light_window *out)
{
    out->n = 0;
    if (m == 2) {
        if (in->n != 2) return true;
        double f0 = fs_v3_dot(nrm, in->v[0]) - off, f1 = fs_v3_dot(nrm, in->v[1]) - off;
        if (f0 < 0 && f1 < 0) return true;
        double a[3], b[3];
        fs_v3_copy(a, in->v[0]);
        fs_v3_copy(b, in->v[1]);
        double e[3];
        fs_v3_sub(b, a, e);
        if (f0 < 0) fs_v3_mad(in->v[0], e, f0 / (f0 - f1), a);
        if (f1 < 0) fs_v3_mad(in->v[0], e, f0 / (f0 - f1), b);
        fs_v3_copy(out->v[0], a);
        fs_v3_copy(out->v[1], b);
        out->n = 2;
        return true;
    }
    for (int i = 0; i < in->n; i++) {
        const double *a = in->v[i], *b = in->v[(i + 1) % in->n];
        double fa = fs_v3_dot(nrm, a) - off, fb = fs_v3_dot(nrm, b) - off;
        if (fa >= 0) {
            if (out->n >= FS_LIGHT_MAX_WINDOW_VERTS) return false;
            fs_v3_copy(out->v[out->n++], a);
        }
        if ((fa >= 0) != (fb >= 0)) {
            if (out->n >= FS_LIGHT_MAX_WINDOW_VERTS) return false;
            double e[3];
            fs_v3_sub(b, a, e);
            fs_v3_mad(a, e, fa / (fa - fb), out->v[out->n++]);
        }
    }
    if (out->n < 3) out->n = 0;
    return true;
}

/* Clip door patch `cand` to the cone from apex over window `win` (Fig. 7c's flattening, done for
 * the whole beam): a point of the patch is reached by a straight ray from the light through every
 * earlier door iff it lies in that cone. Inside a convex polytope the ray from the entry window to
 * the patch meets no wall, so the cone is the whole test. */
static bool light__clip_cone(int m, const double apex[3], const light_window *win, light_window *cand)
{
    double c[3] = { 0, 0, 0 };
    for (int i = 0; i < win->n; i++) fs_v3_mad(c, win->v[i], 1.0 / win->n, c);
    light_window tmp;
    int nedges = m == 2 ? 2 : win->n;
    for (int i = 0; i < nedges && cand->n; i++) {
        double nrm[3], a[3];
        if (m == 2) {
            /* the line through the apex and endpoint i, facing the other endpoint */
            fs_v3_sub(win->v[i], apex, a);
            nrm[0] = -a[1];
            nrm[1] = a[0];
            nrm[2] = 0;
        } else {
            double b[3];
            fs_v3_sub(win->v[i], apex, a);
            fs_v3_sub(win->v[(i + 1) % win->n], apex, b);
            fs_v3_cross(a, b, nrm);
        }
        double nl = fs_v3_len(nrm);
        /* A zero-length edge (a clip plane through a vertex leaves a duplicate) bounds nothing. */
        if (!(nl > 1e-12 * (fs_v3_dot(a, a) + 1e-300))) continue;
        fs_v3_scale(nrm, 1.0 / nl, nrm);
        double off = fs_v3_dot(nrm, apex);
        if (fs_v3_dot(nrm, c) - off < 0) {
            fs_v3_scale(nrm, -1.0, nrm);
            off = -off;
        }
        if (!light__clip(m, cand, nrm, off, &tmp)) return false;
        *cand = tmp;
    }
    return true;
}

/* One level of the depth-first beam search: the node, and where its door loop resumes. */
typedef struct light_frame {
    int node, f, k;
} light_frame;

/* Grow the frame and window stacks to hold depth `need` (windows[depth] is the window that a frame at
 * that depth entered through; windows[depth + 1] its children's candidates). */
static bool light__beam_reserve(light_beam *b, int need)
{
    if (need < b->cap) return true;
    int nc = b->cap ? b->cap : 64;
    while (nc <= need) {
        if (nc > INT_MAX / 2) {
            b->t->nomem = true;
            return false;
        }
        nc *= 2;
    }
    /* the stacks count against the byte budget: 3 KB of window per level of depth */
    const size_t per = sizeof(light_window) + sizeof(light_frame);
    if (!light__fits(b->t, per * (size_t)nc)) return false;
    light_window *ws = realloc(b->stack, sizeof *ws * (size_t)nc);
    if (!ws) {
        b->t->nomem = true;
        return false;
    }
    b->stack = ws;
    light_frame *fr = realloc(b->frames, sizeof *fr * (size_t)nc);
    if (!fr) {
        b->t->nomem = true;
        return false;
    }
    b->frames = fr;
    b->t->stack_bytes = per * (size_t)nc;
    b->cap = nc;
    return true;
}

/* Depth-first enumeration of every door sequence a beam from the light gets through. Iterative with
 * explicit stacks grown on demand: the depth is input (max_crossings, up to 10^9 from the command
 * line), so it must not be the C stack's; the depth is bounded by the trie's node budget anyway,
 * since every level adds a node. */
static void light__beam(light_beam *b, int root)
{
    const fs_world *w = b->w;
    light_trie *t = b->t;
    int m = w->m;
    if (!light__beam_reserve(b, 1)) return; /* nomem or over the byte budget (set there) */
    int top = 0;
    b->frames[0] = (light_frame){ root, 0, 0 };
    while (top >= 0) {
        if (b->limit || t->overflow || t->nomem) return;
        const int depth = top;
        light_frame *fr = &b->frames[top];
        const bool cuts = w->has_cut_doors;
        if (!cuts && depth >= b->max_crossings) {
            top--;
            continue;
        }
        const light_node nd = t->nodes[fr->node]; /* copy: the node array may move */
        /* With cut faces (fs_door.cut) only the designed doors count against the budget; the pieces are
         * convex, so a beam crosses each cut plane of a room once at most, and depth stays bounded. */
        const bool designed_ok = !cuts || nd.ddepth < b->max_crossings;
        if (cuts && depth > b->max_crossings + w->ndoors) {
            top--;
            continue;
        }
        const fs_polytope *P = &w->polytopes[nd.poly];
        int entry_facet = nd.door >= 0 ? w->doors[nd.door].to_facet : -1;
        const light_window *win = nd.door >= 0 ? &b->stack[depth] : NULL;
        light_window *next = &b->stack[depth + 1];
        int pushed = -1;
        for (; fr->f < P->nfacets && pushed < 0; fr->f++, fr->k = 0) {
            int f = fr->f;
            if (f == entry_facet) continue; /* a straight ray cannot leave through the facet it entered */
            while (fr->k < P->facets[f].door_count) {
                int di = P->facets[f].first_door + fr->k++;
                const fs_door *D = &w->doors[di];
                if (!designed_ok && !D->cut) continue;
                next->n = D->npatch;
                for (int j = 0; j < D->npatch; j++) fs_v3_copy(next->v[j], D->patch[j]);
                if (m == 2) next->n = 2;
                double full = light__poly_measure(m, next);
                if (win && !light__clip_cone(m, nd.pos, win, next)) {
                    b->limit = true;
                    return;
                }
                b->clipped++;
                /* Positive measure: a beam of rays, not a grazing line (sampling finds only those). */
                if (next->n == 0 || light__poly_measure(m, next) <= 1e-9 * full) continue;
                double reach = light__window_dist(m, next, nd.pos);
                if (reach > b->max_distance) continue;
                if (b->min_att > 0 && !cuts) { /* with cuts: applied to whole designed paths when packing */
                    const fs_light *L = &w->lights[nd.light];
                    if (L->intensity / (1.0 + L->falloff * reach * reach) < b->min_att) continue;
                }
                int c = light__trie_child(t, w, fr->node, di, reach);
                if (c < 0) return;
                /* the window, in the next polytope's coordinates */
                for (int j = 0; j < next->n; j++) fs_door_map_point(D, next->v[j], next->v[j]);
                pushed = c;
                break;
            }
            if (pushed >= 0) break; /* resume this facet's remaining doors when the child is done */
        }
        if (pushed < 0) {
            top--;
            continue;
        }
        if (!light__beam_reserve(b, depth + 2)) return;
        b->frames[++top] = (light_frame){ pushed, 0, 0 };
    }
}

/* The patch of designed door `g` as one convex polygon (m = 2: a segment), in the coordinates of
 * g's polytope. Without cut faces that is g's own patch. With cut faces (fs_door.cut) a door of the
 * room as designed is cut into parts (fs_door.group: the doors of one group have the same rooms on
 * both sides and the same gluing, and their patches lie in one plane of the room, whose pieces share
 * its coordinates): light comes through any part, so the patch is the convex hull of every part's
 * vertices, which is the designed patch itself when the parts tile it (concat's cuts do), and a
 * larger polygon otherwise (a looser cull, never a wrong one). false: more vertices than a window
 * holds (the caller then gives no window, which culls nothing). */
static bool light__group_patch(const fs_world *w, int g, light_window *out)
{
    const fs_door *D = &w->doors[g];
    const int m = w->m;
    if (!w->has_cut_doors) {
        out->n = m == 2 ? 2 : D->npatch;
        for (int i = 0; i < out->n; i++) fs_v3_copy(out->v[i], D->patch[i]);
        return true;
    }
    /* every part's vertices, projected onto the facet plane's axes (u, v) */
    const double *nrm = w->polytopes[D->from].facets[D->facet].normal;
    double u[3], v[3], a[3] = { 0, 0, 0 };
    a[fabs(nrm[0]) < 0.6 ? 0 : fabs(nrm[1]) < 0.6 ? 1
                                                  : 2] = 1;
    fs_v3_cross(nrm, a, u);
    fs_v3_normalize(u);
    fs_v3_cross(nrm, u, v);
    enum { CAP = 4 * FS_LIGHT_MAX_WINDOW_VERTS };
    double(*pts)[3] = malloc(sizeof(double[3]) * CAP * 2);
    if (!pts) return false;
    double(*uv)[2] = (double(*)[2])(pts + CAP); /* u, v */
    int n = 0;
    bool ok = true;
    for (int d = 0; d < w->ndoors && ok; d++) {
        const fs_door *E = &w->doors[d];
        if (E->group != D->group) continue;
        int ne = m == 2 ? 2 : E->npatch;
        if (n + ne > CAP) ok = false;
        for (int i = 0; i < ne && ok; i++, n++) {
            fs_v3_copy(pts[n], E->patch[i]);
            uv[n][0] = fs_v3_dot(E->patch[i], u);
            uv[n][1] = fs_v3_dot(E->patch[i], v);
        }
    }
    if (ok && m == 2) {
        /* a segment: the two extreme points along it */
        int lo = 0, hi = 0;
        for (int i = 1; i < n; i++) {
            if (uv[i][0] < uv[lo][0]) lo = i;
            if (uv[i][0] > uv[hi][0]) hi = i;
        }
        out->n = 2;
        fs_v3_copy(out->v[0], pts[lo]);
        fs_v3_copy(out->v[1], pts[hi]);
    } else if (ok) {
        /* Andrew's monotone chain on a grid of 2^-30 of the extent: the parts share their corners, and
         * a shared corner's copies must be the same point exactly (a tolerance on nearly equal
         * copies can drop a true corner); the integer cross products are exact. Points on a hull
         * edge are dropped; the hull's vertices are the parts' own. */
        double lo[2] = { INFINITY, INFINITY }, hi[2] = { -INFINITY, -INFINITY };
        for (int i = 0; i < n; i++)
            for (int c = 0; c < 2; c++) {
                lo[c] = fmin(lo[c], uv[i][c]);
                hi[c] = fmax(hi[c], uv[i][c]);
            }
        double ext = fmax(hi[0] - lo[0], hi[1] - lo[1]);
        long long(*gq)[3] = malloc(sizeof *gq * (size_t)(n + 1));
        int *hull = malloc(sizeof *hull * (size_t)(2 * n + 1));
        if (!gq || !hull || !(ext > 0)) {
            free(gq);
            free(hull);
            free(pts);
            return false;
        }
        for (int i = 0; i < n; i++) {
            gq[i][0] = llround((uv[i][0] - lo[0]) / ext * 1073741824.0);
            gq[i][1] = llround((uv[i][1] - lo[1]) / ext * 1073741824.0);
            gq[i][2] = i;
        }
        for (int i = 1; i < n; i++) /* insertion sort by (u, v): a few dozen points */
            for (int j = i; j > 0 && (gq[j - 1][0] > gq[j][0] || (gq[j - 1][0] == gq[j][0] && gq[j - 1][1] > gq[j][1])); j--) {
                long long t[3];
                memcpy(t, gq[j], sizeof t);
                memcpy(gq[j], gq[j - 1], sizeof t);
                memcpy(gq[j - 1], t, sizeof t);
            }
        int nu = 0; /* without repeats */
        for (int i = 0; i < n; i++)
            if (nu == 0 || gq[i][0] != gq[nu - 1][0] || gq[i][1] != gq[nu - 1][1]) memcpy(gq[nu++], gq[i], sizeof gq[0]);
        int k = 0;
        for (int s = 0, lower = 0; s < 2 * nu - 1; s++) {
            /* s < nu: the lower chain left to right; then the upper chain back, from nu - 2 */
            int i = s < nu ? s : 2 * nu - 2 - s;
            if (s == nu) lower = k + 1;
            int least = s < nu ? 2 : lower;
            while (k >= least) {
                const long long *o = gq[hull[k - 2]], *p1 = gq[hull[k - 1]], *q = gq[i];
                long long cr = (p1[0] - o[0]) * (q[1] - o[1]) - (p1[1] - o[1]) * (q[0] - o[0]);
                if (cr > 0) break;
                k--;
            }
            hull[k++] = i;
        }
        k--; /* the chains' last point is the first */
        if (k > FS_LIGHT_MAX_WINDOW_VERTS || k < 3) ok = false;
        out->n = ok ? k : 0;
        for (int i = 0; i < out->n; i++) fs_v3_copy(out->v[i], pts[gq[hull[i]][2]]);
        free(hull);
        free(gq);
    }
    free(pts);
    return ok;
}

/* The window of one path (fs_light.h): the beam search's clipping replayed along the path's doors.
 * From the light's polytope the first door's patch is wholly visible; each later door's patch is
 * clipped by the cone from the unfolded light over the window so far (light__clip_cone), and the
 * window and the light are carried through each door. With cut faces the path's doors are designed
 * doors (their groups) and each patch is the whole designed door's (light__group_patch): the pieces
 * of a room share its coordinates and the room is convex, so the window is the designed world's. */
int fs_light_path_window(const fs_world *w, const fs_light_paths *lp, int path, double (*verts)[3], int max,
                         double *first_reach)
{
    if (first_reach) *first_reach = 0;
    if (!w || !lp || path < 0 || path >= lp->npaths || max <= 0) return 0;
    const fs_light_path *pa = &lp->paths[path];
    if (pa->door_count == 0) return 0;
    int m = w->m;
    light_window *win = malloc(2 * sizeof *win);
    if (!win) return 0;
    light_window *cur = &win[0], *next = &win[1];
    double apex[3];
    fs_v3_copy(apex, w->lights[pa->light].pos);
    int n = 0;
    for (int j = 0; j < pa->door_count; j++) {
        const fs_door *D = &w->doors[lp->doors[pa->first_door + j]];
        if (!light__group_patch(w, lp->doors[pa->first_door + j], next)) goto out;
        if (j > 0 && !light__clip_cone(m, apex, cur, next)) goto out; /* over FS_LIGHT_MAX_WINDOW_VERTS */
        if (next->n == 0) goto out;
        if (j == 0 && first_reach) *first_reach = light__window_dist(m, next, apex);
        for (int i = 0; i < next->n; i++) fs_door_map_point(D, next->v[i], next->v[i]);
        fs_door_map_point(D, apex, apex);
        light_window *t = cur;
        cur = next;
        next = t;
    }
    n = cur->n;
    for (int i = 0; i < n && i < max; i++) fs_v3_copy(verts[i], cur->v[i]);
out:
    free(win);
    return n;
}

/* ---------------------------------------------------------------- packing */

static int light__cmp_seq(int la, const int *a, int lb, const int *b)
{
    if (la != lb) return la < lb ? -1 : 1;
    for (int i = 0; i < la; i++)
        if (a[i] != b[i]) return a[i] < b[i] ? -1 : 1;
    return 0;
}

static int light__cmp_item(const void *pa, const void *pb)
{
    const light_sort_item *a = pa, *b = pb;
    if (a->poly != b->poly) return a->poly < b->poly ? -1 : 1;
    if (a->light != b->light) return a->light < b->light ? -1 : 1;
    return light__cmp_seq(a->depth, a->seq, b->depth, b->seq);
}

static fs_status light__pack(const fs_world *w, const light_trie *t, fs_light_paths *lp, fs_error *err)
{
    int n = t->n;
    long long total = 0;
    for (int i = 0; i < n; i++) total += t->nodes[i].depth;
    if (total > INT32_MAX) return fs_error_set(err, FS_ERR_LIMIT, "light paths: %lld door indices, too many", total);
    int *seqs = malloc(sizeof *seqs * (size_t)(total + 1));
    light_sort_item *items = malloc(sizeof *items * (size_t)(n + 1));
    lp->paths = calloc((size_t)n + 1, sizeof *lp->paths);
    lp->doors = malloc(sizeof *lp->doors * (size_t)(total + 1));
    lp->poly_first = calloc((size_t)w->npolytopes, sizeof *lp->poly_first);
    lp->poly_count = calloc((size_t)w->npolytopes, sizeof *lp->poly_count);
    if (!seqs || !items || !lp->paths || !lp->doors || !lp->poly_first || !lp->poly_count) {
        free(seqs);
        free(items);
        return fs_error_set(err, FS_ERR_NOMEM, "light paths: out of memory packing %d paths", n);
    }
    long long at = 0;
    for (int i = 0; i < n; i++) {
        const light_node *nd = &t->nodes[i];
        int *s = seqs + at;
        int k = nd->depth, c = i;
        while (k > 0) {
            s[--k] = t->nodes[c].door;
            c = t->nodes[c].parent;
        }
        items[i] = (light_sort_item){ nd->poly, nd->light, nd->depth, i, s };
        at += nd->depth;
    }
    qsort(items, (size_t)n, sizeof *items, light__cmp_item);
    lp->npolytopes = w->npolytopes;
    lp->npaths = n;
    lp->ndoors = (int)total;
    int dpos = 0;
    for (int i = 0; i < n; i++) {
        const light_sort_item *it = &items[i];
        const light_node *nd = &t->nodes[it->node];
        fs_light_path *p = &lp->paths[i];
        p->polytope = nd->poly;
        p->light = nd->light;
        fs_v3_copy(p->light_pos, nd->pos);
        p->reach = nd->reach;
        p->first_door = dpos;
        p->door_count = nd->depth;
        for (int j = 0; j < nd->depth; j++) lp->doors[dpos + j] = it->seq[j];
        dpos += nd->depth;
        if (lp->poly_count[nd->poly] == 0) lp->poly_first[nd->poly] = i;
        lp->poly_count[nd->poly]++;
    }
    for (int p = 0, acc = 0; p < w->npolytopes; p++) {
        if (lp->poly_count[p] == 0) lp->poly_first[p] = acc;
        acc += lp->poly_count[p];
    }
    free(seqs);
    free(items);
    return FS_OK;
}

/* ---- packing with cut faces (docs/lighting.md "Cut faces") ----
 * A path is the designed doors only: the trie's nodes that differ only in the cut faces crossed
 * (the pieces a beam passes on its way) and in which part of a cut designed door they took
 * (fs_door.group) are one path, so the paths of the cut world are those of the designed world, each
 * given to the pieces its beam reaches. The attenuation cutoff is applied per designed path of the
 * room (the nearest reach over all its parts, as the designed world measures it), not per part. */
typedef struct light_cut_item {
    int poly, room, light, ddepth, node;
    const int *gseq; /* the designed doors' groups */
    double dreach;   /* the reach at the last designed door (0: the light's own room) */
    bool keep;
} light_cut_item;

static int light__cmp_cut_path(const void *pa, const void *pb)
{
    const light_cut_item *a = *(const light_cut_item *const *)pa, *b = *(const light_cut_item *const *)pb;
    if (a->poly != b->poly) return a->poly < b->poly ? -1 : 1;
    if (a->light != b->light) return a->light < b->light ? -1 : 1;
    int c = light__cmp_seq(a->ddepth, a->gseq, b->ddepth, b->gseq);
    if (c) return c;
    return a->node < b->node ? -1 : a->node > b->node;
}

static int light__cmp_cut_room(const void *pa, const void *pb)
{
    const light_cut_item *a = *(const light_cut_item *const *)pa, *b = *(const light_cut_item *const *)pb;
    if (a->room != b->room) return a->room < b->room ? -1 : 1;
    if (a->light != b->light) return a->light < b->light ? -1 : 1;
    int c = light__cmp_seq(a->ddepth, a->gseq, b->ddepth, b->gseq);
    if (c) return c;
    return a->node < b->node ? -1 : a->node > b->node;
}

static fs_status light__pack_cut(const fs_world *w, const light_trie *t, double min_att, fs_light_paths *lp, fs_error *err)
{
    int n = t->n;
    long long total = 0;
    for (int i = 0; i < n; i++) total += t->nodes[i].ddepth;
    if (total > INT32_MAX) return fs_error_set(err, FS_ERR_LIMIT, "light paths: %lld door indices, too many", total);
    int *gseqs = malloc(sizeof *gseqs * (size_t)(total + 1));
    light_cut_item *items = malloc(sizeof *items * (size_t)(n + 1));
    light_cut_item **order = malloc(sizeof *order * (size_t)(n + 1));
    lp->poly_first = calloc((size_t)w->npolytopes, sizeof *lp->poly_first);
    lp->poly_count = calloc((size_t)w->npolytopes, sizeof *lp->poly_count);
    if (!gseqs || !items || !order || !lp->poly_first || !lp->poly_count) {
        free(gseqs);
        free(items);
        free(order);
        return fs_error_set(err, FS_ERR_NOMEM, "light paths: out of memory packing %d paths", n);
    }
    long long at = 0;
    for (int i = 0; i < n; i++) {
        const light_node *nd = &t->nodes[i];
        int k = nd->ddepth, c = i;
        double dreach = -1;
        while (c >= 0 && t->nodes[c].door >= 0) {
            int d = t->nodes[c].door;
            if (!w->doors[d].cut) {
                if (dreach < 0) dreach = t->nodes[c].reach;
                k--;
                gseqs[at + k] = w->doors[d].group;
            }
            c = t->nodes[c].parent;
        }
        items[i] = (light_cut_item){ nd->poly, w->polytopes[nd->poly].room, nd->light, nd->ddepth, i, gseqs + at,
                                     dreach < 0 ? 0.0 : dreach, true };
        order[i] = &items[i];
        at += nd->ddepth;
    }
    /* the cutoff per designed path of a room: its nearest reach over every part and piece */
    if (min_att > 0) {
        qsort(order, (size_t)n, sizeof *order, light__cmp_cut_room);
        for (int i = 0; i < n;) {
            int j = i;
            double r = INFINITY;
            while (j < n && order[j]->room == order[i]->room && order[j]->light == order[i]->light &&
                   light__cmp_seq(order[j]->ddepth, order[j]->gseq, order[i]->ddepth, order[i]->gseq) == 0) {
                r = fmin(r, order[j]->dreach);
                j++;
            }
            const fs_light *L = &w->lights[order[i]->light];
            bool keep = !(L->intensity / (1.0 + L->falloff * r * r) < min_att);
            for (int q = i; q < j; q++) order[q]->keep = keep;
            i = j;
        }
    }
    qsort(order, (size_t)n, sizeof *order, light__cmp_cut_path);
    int npaths = 0;
    long long ndoors = 0;
    for (int i = 0; i < n;) {
        int j = i + 1;
        while (j < n && order[j]->poly == order[i]->poly &&
               order[j]->light == order[i]->light &&
               light__cmp_seq(order[j]->ddepth, order[j]->gseq, order[i]->ddepth, order[i]->gseq) == 0)
            j++;
        if (order[i]->keep) {
            npaths++;
            ndoors += order[i]->ddepth;
        }
        i = j;
    }
    lp->paths = calloc((size_t)npaths + 1, sizeof *lp->paths);
    lp->doors = malloc(sizeof *lp->doors * (size_t)(ndoors + 1));
    if (!lp->paths || !lp->doors) {
        free(gseqs);
        free(items);
        free(order);
        return fs_error_set(err, FS_ERR_NOMEM, "light paths: out of memory packing %d paths", npaths);
    }
    lp->npolytopes = w->npolytopes;
    lp->npaths = npaths;
    lp->ndoors = (int)ndoors;
    int pi = 0, dpos = 0;
    for (int i = 0; i < n;) {
        int j = i + 1;
        double reach = t->nodes[order[i]->node].reach;
        while (j < n && order[j]->poly == order[i]->poly && order[j]->light == order[i]->light &&
               light__cmp_seq(order[j]->ddepth, order[j]->gseq, order[i]->ddepth, order[i]->gseq) == 0) {
            reach = fmin(reach, t->nodes[order[j]->node].reach);
            j++;
        }
        const light_cut_item *it = order[i];
        if (it->keep) {
            const light_node *nd = &t->nodes[it->node];
            fs_light_path *p = &lp->paths[pi];
            p->polytope = it->poly;
            p->light = it->light;
            fs_v3_copy(p->light_pos, nd->pos);
            p->reach = reach;
            p->first_door = dpos;
            p->door_count = it->ddepth;
            /* the doors of a path are its groups (the lowest door of each designed door's parts), so
             * fs_light_paths_find and _diff compare paths of cut worlds by their designed doors */
            for (int q = 0; q < it->ddepth; q++) lp->doors[dpos + q] = it->gseq[q];
            dpos += it->ddepth;
            if (lp->poly_count[it->poly] == 0) lp->poly_first[it->poly] = pi;
            lp->poly_count[it->poly]++;
            pi++;
        }
        i = j;
    }
    for (int p = 0, acc = 0; p < w->npolytopes; p++) {
        if (lp->poly_count[p] == 0) lp->poly_first[p] = acc;
        acc += lp->poly_count[p];
    }
    free(gseqs);
    free(items);
    free(order);
    return FS_OK;
}

/* ---------------------------------------------------------------- public */

fs_status fs_light_paths_build(const fs_world *w, const fs_light_config *cfg_in, fs_light_paths **out, fs_error *err)
{
    *out = NULL;
    if (!w || !w->finalized) return fs_error_set(err, FS_ERR_VALUE, "light paths need a finalized world");
    fs_light_config cfg = cfg_in ? *cfg_in : fs_light_config_default();
    int maxc = cfg.max_crossings >= 0 ? cfg.max_crossings : w->render.max_crossings;
    double maxd = cfg.max_distance > 0 ? cfg.max_distance : w->render.max_distance;
    int rays = cfg.rays > 0 ? cfg.rays : (w->m == 3 ? 16384 : 4096);
    if (cfg.method != FS_LIGHT_EXACT && cfg.method != FS_LIGHT_SAMPLED)
        return fs_error_set(err, FS_ERR_VALUE, "light paths: unknown method %d", (int)cfg.method);
    fs_light_paths *lp = calloc(1, sizeof *lp);
    if (!lp) return fs_error_set(err, FS_ERR_NOMEM, "light paths: out of memory");
    lp->m = w->m;
    lp->max_crossings = maxc;
    lp->max_distance = maxd;
    lp->min_attenuation = cfg.min_attenuation > 0 ? cfg.min_attenuation : 0.0;
    light_trie t;
    memset(&t, 0, sizeof t);
    t.max_nodes = cfg.max_paths > 0 ? cfg.max_paths : FS_LIGHT_DEFAULT_MAX_PATHS;
    t.max_bytes = cfg.max_bytes > 0 ? cfg.max_bytes : FS_LIGHT_DEFAULT_MAX_BYTES;
    t.ndoors_world = w->ndoors > 0 ? w->ndoors : 1;
    t.w = w;
    light_beam b;
    memset(&b, 0, sizeof b);
    if (cfg.method == FS_LIGHT_EXACT) {
        b.w = w;
        b.t = &t;
        b.max_crossings = maxc;
        b.max_distance = maxd;
        b.min_att = cfg.min_attenuation;
    }
    for (int l = 0; l < w->nlights && !t.overflow && !t.nomem && !b.limit; l++) {
        const fs_light *L = &w->lights[l];
        int root = light__trie_push(&t, -1, -1, l, L->polytope, 0, L->pos, 0.0);
        if (root < 0) break;
        if (cfg.method == FS_LIGHT_EXACT) {
            light__beam(&b, root);
        } else {
            for (int i = 0; i < rays && !t.overflow && !t.nomem; i++) {
                double d[3];
                fs_light_direction(w->m, cfg.seed, (uint32_t)i, d);
                light__trace_ray(w, &t, root, d, maxc, maxd, cfg.min_attenuation);
            }
            lp->rays_traced += rays;
        }
    }
    if (cfg.method == FS_LIGHT_EXACT) lp->rays_traced = b.clipped;
    free(b.stack);
    free(b.frames);
    fs_status s = FS_OK;
    if (t.nomem) s = fs_error_set(err, FS_ERR_NOMEM, "light paths: out of memory");
    else if (t.over_bytes)
        s = fs_error_set(err, FS_ERR_LIMIT, "light paths: the paths within the budget (max_crossings %d, max_distance %g) "
                                            "need more than %zu MiB (%d paths found so far, the byte budget: fs_light_config.max_bytes, "
                                            "default FS_LIGHT_DEFAULT_MAX_BYTES); lower the budget or raise max_bytes",
                         maxc, maxd, t.max_bytes >> 20, t.n);
    else if (t.overflow)
        s = fs_error_set(err, FS_ERR_LIMIT, "light paths: more than %d paths within the budget (max_crossings %d, max_distance %g); lower the budget or raise max_paths",
                         t.max_nodes, maxc, maxd);
    else if (b.limit) s = fs_error_set(err, FS_ERR_LIMIT, "light paths: a door window has more than %d vertices", FS_LIGHT_MAX_WINDOW_VERTS);
    lp->bytes_peak = light__trie_bytes(&t) + light__pack_bytes((size_t)t.n, (size_t)t.total_doors);
    if (!s) s = w->has_cut_doors ? light__pack_cut(w, &t, cfg.min_attenuation, lp, err) : light__pack(w, &t, lp, err);
    light__trie_free(&t);
    if (s) {
        fs_light_paths_destroy(lp);
        return s;
    }
    *out = lp;
    return FS_OK;
}

void fs_light_paths_destroy(fs_light_paths *lp)
{
    if (!lp) return;
    free(lp->paths);
    free(lp->doors);
    free(lp->poly_first);
    free(lp->poly_count);
    free(lp);
}

static int light__cmp_path(const fs_light_paths *a, int i, const fs_light_paths *b, int j)
{
    const fs_light_path *p = &a->paths[i], *q = &b->paths[j];
    if (p->polytope != q->polytope) return p->polytope < q->polytope ? -1 : 1;
    if (p->light != q->light) return p->light < q->light ? -1 : 1;
    return light__cmp_seq(p->door_count, a->doors + p->first_door, q->door_count, b->doors + q->first_door);
}

int fs_light_paths_find(const fs_light_paths *lp, int poly, int light, int ndoors, const int *doors)
{
    if (poly < 0 || poly >= lp->npolytopes) return -1;
    /* binary search within the polytope's group (sorted by light, length, doors) */
    int lo = lp->poly_first[poly], hi = lo + lp->poly_count[poly];
    while (lo < hi) {
        int mid = (lo + hi) / 2;
        const fs_light_path *p = &lp->paths[mid];
        int c = p->light != light ? (p->light < light ? -1 : 1)
                                  : light__cmp_seq(p->door_count, lp->doors + p->first_door, ndoors, doors);
        if (c == 0) return mid;
        if (c < 0) lo = mid + 1;
        else hi = mid;
    }
    return -1;
}

void fs_light_paths_diff(const fs_light_paths *a, const fs_light_paths *b, int *only_a, int *only_b)
{
    int i = 0, j = 0, na = 0, nb = 0;
    while (i < a->npaths && j < b->npaths) {
        int c = light__cmp_path(a, i, b, j);
        if (c == 0) {
            i++;
            j++;
        } else if (c < 0) {
            na++;
            i++;
        } else {
            nb++;
            j++;
        }
    }
    na += a->npaths - i;
    nb += b->npaths - j;
    if (only_a) *only_a = na;
    if (only_b) *only_b = nb;
}

static double light__now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

fs_status fs_light_measure_completeness(const fs_world *w, const fs_light_config *base, int rays,
                                        fs_light_completeness *out, fs_error *err)
{
    memset(out, 0, sizeof *out);
    fs_light_config c = base ? *base : fs_light_config_default();
    c.method = FS_LIGHT_EXACT;
    fs_light_paths *ex = NULL, *s1 = NULL, *s2 = NULL;
    double t0 = light__now_ms();
    fs_status s = fs_light_paths_build(w, &c, &ex, err);
    double t1 = light__now_ms();
    c.method = FS_LIGHT_SAMPLED;
    c.rays = rays > 0 ? rays : (w->m == 3 ? 16384 : 4096);
    if (!s) s = fs_light_paths_build(w, &c, &s1, err);
    double t2 = light__now_ms();
    c.rays *= 2;
    if (!s) s = fs_light_paths_build(w, &c, &s2, err);
    double t3 = light__now_ms();
    if (!s) {
        out->rays = c.rays / 2;
        out->exact = ex->npaths;
        out->sampled = s1->npaths;
        out->sampled2 = s2->npaths;
        fs_light_paths_diff(s2, s1, &out->added_by_doubling, &out->lost_by_doubling);
        int sp1, sp2;
        fs_light_paths_diff(ex, s1, &out->missed, &sp1);
        fs_light_paths_diff(ex, s2, &out->missed2, &sp2);
        out->spurious = sp1 > sp2 ? sp1 : sp2;
        out->ms_exact = t1 - t0;
        out->ms_sampled = t2 - t1;
        out->ms_sampled2 = t3 - t2;
    }
    fs_light_paths_destroy(ex);
    fs_light_paths_destroy(s1);
    fs_light_paths_destroy(s2);
    return s;
}
