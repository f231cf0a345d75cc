/* nav_path.c - path planning over the polytopes' floors (paper Sec. 7.5, Fig. 22): a grid of nodes on
 * each floor, door nodes on the door patches, edges where the straight segment is clear of walls and
 * objects (inflated by the body radius), edge costs = intrinsic lengths. A* uses the L2 distance in
 * R^n between the nodes' images under the poses (a lower bound of the geodesic distance when the
 * embedding is exact); with residual gaps the bound can fail by the gap at each door node crossed
 * (docs/math.md), so the heuristic subtracts margin = residual x (number of door nodes): a simple path
 * passes each door node at most once, so L2 - margin stays admissible. A* re-opens closed nodes,
 * so admissibility (not consistency) is all optimality needs. Also Dijkstra, and the agents. */
#include <stdio.h>
#include <stdlib.h>

#include "nav_local.h"

struct fs_nav_graph {
    const fs_world *w;
    fs_nav_graph_params gp;
    fs_nav_node *nodes;
    int nnodes, cap_nodes;
    fs_vec *img; /* n-D image of each node (poses), for the heuristic */
    int *adj_first, *adj_to;
    double *adj_cost;
    int nedges;
    int *room_first, *room_nodes; /* nodes usable in each room (grid, and door nodes on either side) */
    bool heur;
    double margin;
    int ndoor_nodes;
    int *comp; /* connected component of each node */
    int *comp_size;
};

typedef struct path__edge {
    int a, b;
    double c;
} path__edge;

static const double *path__pos_in(const fs_nav_graph *g, int i, int room)
{
    const fs_nav_node *nd = &g->nodes[i];
    return nd->room == room ? nd->pos : nd->pos2;
}

static int path__floor_facet(const fs_world *w, int room)
{
    if (w->m == 2) return -1;
    const fs_polytope *P = &w->polytopes[room];
    if (P->is_box) return FS_BOX_NZ;
    int best = -1;
    for (int f = 0; f < P->nfacets; f++)
        if (P->facets[f].normal[2] < -0.999 && (best < 0 || P->facets[f].offset > P->facets[best].offset)) best = f;
    return best;
}

/* Distance from a point to an object (lower bound for meshes: their bounding box). */
static double path__obj_dist(const fs_world *w, const fs_object *o, const double x[3])
{
    if (o->kind == FS_OBJ_SPHERE) {
        double d = fs_v3_dist(x, o->center) - o->radius;
        if (w->m == 2) {
            double a[3] = { x[0], x[1], 0 }, c[3] = { o->center[0], o->center[1], 0 };
            d = fs_v3_dist(a, c) - o->radius;
        }
        return d;
    }
    double s = 0;
    int dims = w->m == 2 ? 2 : 3;
    for (int i = 0; i < dims; i++) {
        double e = fmax(o->bmin[i] - x[i], fmax(0.0, x[i] - o->bmax[i]));
        s += e * e;
    }
    return sqrt(s);
}

/* Point clearance in a room: walls (except facet `skip`, the door's own) and objects. */
static bool path__point_clear(const fs_world *w, int room, const double x[3], double r, int skip, int floorf)
{
    const fs_polytope *P = &w->polytopes[room];
    for (int f = 0; f < P->nfacets; f++) {
        if (f == skip || f == floorf) continue;
        double s = fs_v3_dot(P->facets[f].normal, x) - P->facets[f].offset;
        if (s > -r + 1e-9) return false;
    }
    for (int o = P->first_object; o < P->first_object + P->object_count; o++)
        if (path__obj_dist(w, &w->objects[o], x) < r) return false;
    return true;
}

/* Segment clearance: walls by convexity (both ends clear of every wall but the ones they stand on),
 * objects by sampling every 5 cm (spheres exactly would be nicer; sampling keeps one code path). */
static bool path__segment_clear(const fs_world *w, int room, const double a[3], const double b[3], double r,
                                int skip_a, int skip_b)
{
    const fs_polytope *P = &w->polytopes[room];
    int floorf = path__floor_facet(w, room);
    for (int f = 0; f < P->nfacets; f++) {
        if (f == floorf) continue;
        double sa = fs_v3_dot(P->facets[f].normal, a) - P->facets[f].offset;
        double sb = fs_v3_dot(P->facets[f].normal, b) - P->facets[f].offset;
        double lim_a = f == skip_a ? 1e-9 : -r + 1e-9, lim_b = f == skip_b ? 1e-9 : -r + 1e-9;
        if (sa > lim_a || sb > lim_b) return false;
        /* a door node stands on its facet: the segment may only leave the door perpendicularly enough
         * for the body to clear the door frame; the patch clearance check at the node covers that */
    }
    double L = fs_v3_dist(a, b);
    int ns = (int)ceil(L / 0.05) + 1;
    for (int o = P->first_object; o < P->first_object + P->object_count; o++) {
        const fs_object *ob = &w->objects[o];
        for (int k = 0; k <= ns; k++) {
            double x[3];
            for (int i = 0; i < 3; i++) x[i] = a[i] + (b[i] - a[i]) * k / ns;
            if (path__obj_dist(w, ob, x) < r - 1e-9) return false;
        }
    }
    return true;
}

static bool path__push_node(fs_nav_graph *g, const fs_nav_node *n)
{
    if (g->nnodes == g->cap_nodes) {
        int nc = g->cap_nodes ? g->cap_nodes * 2 : 256;
        fs_nav_node *q = realloc(g->nodes, sizeof *q * (size_t)nc);
        if (!q) return false;
        g->nodes = q;
        g->cap_nodes = nc;
    }
    g->nodes[g->nnodes++] = *n;
    return true;
}

/* Is x inside the door's patch with at least `margin` to its edges (in the facet plane)? */
static bool path__in_patch(const fs_world *w, const fs_door *D, const double n[3], const double x[3], double margin)
{
    if (w->m == 2) {
        double ab[3], ax[3];
        fs_v3_sub(D->patch[1], D->patch[0], ab);
        fs_v3_sub(x, D->patch[0], ax);
        double L = fs_v3_len(ab), u = fs_v3_dot(ax, ab) / L;
        return u >= margin && u <= L - margin;
    }
    return nav__convex_margin(D->npatch, (const double(*)[3])D->patch, n, x) >= margin - 1e-9;
}

static double path__floor_z(const fs_world *w, int room)
{
    int f = path__floor_facet(w, room);
    return f < 0 ? 0.0 : -w->polytopes[room].facets[f].offset;
}

/* Door nodes along the bottom of a walkable door patch (m = 3) or along the door segment (m = 2). */
static bool path__door_nodes(fs_nav_graph *g, int di)
{
    const fs_world *w = g->w;
    const fs_door *D = &w->doors[di];
    double r = g->gp.radius, hover = 1e-3;
    const fs_polytope *A = &w->polytopes[D->from];
    const double *n = A->facets[D->facet].normal;
    double t[3], base[3];
    if (w->m == 2) {
        fs_v3_sub(D->patch[1], D->patch[0], t);
        fs_v3_normalize(t);
        fs_v3_copy(base, D->patch[0]);
    } else {
        if (fabs(n[2]) > 0.1) return true; /* a door in a floor or ceiling is not walked through */
        double z[3] = { 0, 0, 1 };
        fs_v3_cross(n, z, t);
        fs_v3_normalize(t);
        double zb = INFINITY, zt = -INFINITY;
        for (int i = 0; i < D->npatch; i++) {
            zb = fmin(zb, D->patch[i][2]);
            zt = fmax(zt, D->patch[i][2]);
        }
        double zf = path__floor_z(w, D->from);
        if (zb > zf + 0.05 || zt - zb < 2 * r + 2 * hover) return true; /* a window, or too low to pass */
        fs_v3_copy(base, D->patch[0]);
        base[2] = zf + r + hover;
    }
    double smin = INFINITY, smax = -INFINITY;
    for (int i = 0; i < D->npatch; i++) {
        double rel[3];
        fs_v3_sub(D->patch[i], base, rel);
        double s = fs_v3_dot(rel, t);
        smin = fmin(smin, s);
        smax = fmax(smax, s);
    }
    double lo = smin + r + hover, hi = smax - r - hover;
    if (hi < lo) return true;
    int k = (int)floor((hi - lo) / g->gp.cell) + 1;
    for (int i = 0; i < k; i++) {
        double s = k == 1 ? 0.5 * (lo + hi) : lo + (hi - lo) * i / (k - 1);
        fs_nav_node nd = { .room = D->from, .room2 = D->to, .door = di };
        double rel[3];
        fs_v3_mad(base, t, s, nd.pos);
        /* onto the facet plane exactly */
        fs_v3_sub(nd.pos, D->patch[0], rel);
        fs_v3_mad(nd.pos, n, -fs_v3_dot(rel, n), nd.pos);
        double inpatch[3];
        fs_v3_copy(inpatch, nd.pos);
        if (w->m == 3 && !path__in_patch(w, D, n, inpatch, r)) continue;
        fs_door_map_point(D, nd.pos, nd.pos2);
        int fb = path__floor_facet(w, D->to);
        if (w->m == 3 && fabs(nd.pos2[2] - (path__floor_z(w, D->to) + r + hover)) > 0.05) continue; /* floors disagree */
        if (!path__point_clear(w, D->from, nd.pos, r, D->facet, path__floor_facet(w, D->from))) continue;
        if (w->m == 3) {
            double fl[3] = { nd.pos[0], nd.pos[1], path__floor_z(w, D->from) };
            if (fs_world_door_at(w, D->from, path__floor_facet(w, D->from), fl, 1e-6) >= 0) continue; /* no floor */
        }
        if (!path__point_clear(w, D->to, nd.pos2, r, D->to_facet, fb)) continue;
        if (!path__push_node(g, &nd)) return false;
        g->ndoor_nodes++;
        if (D->from == D->to) {
            /* a door from a room back into itself: one node per side (the same room holds both), tied
             * by a crossing of length 0, so the walk through the door is an edge like any other */
            fs_nav_node side = { .room = D->to, .room2 = D->from, .door = D->twin };
            fs_v3_copy(side.pos, nd.pos2);
            fs_v3_copy(side.pos2, nd.pos);
            if (!path__push_node(g, &side)) return false;
            g->ndoor_nodes++;
        }
    }
    return true;
}

static int path__facet_of(const fs_nav_graph *g, int i, int room)
{
    const fs_nav_node *nd = &g->nodes[i];
    if (nd->door < 0) return -1;
    const fs_door *D = &g->w->doors[nd->door];
    return nd->room == room ? D->facet : D->to_facet;
}

void fs_nav_graph_destroy(fs_nav_graph *g)
{
    if (!g) return;
    free(g->nodes);
    free(g->img);
    free(g->adj_first);
    free(g->adj_to);
    free(g->adj_cost);
    free(g->room_first);
    free(g->room_nodes);
    free(g->comp);
    free(g->comp_size);
    free(g);
}

fs_status fs_nav_graph_build(const fs_world *w, const fs_nav_graph_params *gp, fs_nav_graph **out, fs_error *err)
{
    *out = NULL;
    if (!w || !w->finalized) return fs_error_set(err, FS_ERR_VALUE, "nav graph: world not finalized");
    fs_nav_graph_params p = gp ? *gp : FS_NAV_GRAPH_DEFAULT;
    if (!(p.cell > 0) || !(p.radius > 0) || !(p.connect >= p.cell))
        return fs_error_set(err, FS_ERR_VALUE, "nav graph: need cell > 0, radius > 0, connect >= cell");
    /* count the grid points first, in double: (int) of a huge quotient would be undefined */
    double npoints = 0;
    for (int room = 0; room < w->npolytopes; room++) {
        const fs_polytope *P = &w->polytopes[room];
        if (w->m == 3 && path__floor_facet(w, room) < 0) continue;
        double lo[2] = { INFINITY, INFINITY }, hi[2] = { -INFINITY, -INFINITY };
        for (int v = 0; v < P->nverts; v++)
            for (int i = 0; i < 2; i++) {
                lo[i] = fmin(lo[i], P->verts[v][i]);
                hi[i] = fmax(hi[i], P->verts[v][i]);
            }
        npoints += (floor((hi[0] - lo[0]) / p.cell) + 1) * (floor((hi[1] - lo[1]) / p.cell) + 1);
    }
    if (!(npoints <= FS_NAV_GRAPH_MAX_NODES))
        return fs_error_set(err, FS_ERR_LIMIT, "nav graph: a grid of cell %g over these floors has %.3g points, over "
                                               "FS_NAV_GRAPH_MAX_NODES (%d); use a larger cell",
                            p.cell, npoints, FS_NAV_GRAPH_MAX_NODES);
    fs_nav_graph *g = calloc(1, sizeof *g);
    if (!g) return fs_error_set(err, FS_ERR_NOMEM, "nav graph: out of memory");
    g->w = w;
    g->gp = p;
    path__edge *edges = NULL;
    int nedges = 0, cap_edges = 0;
    double r = p.radius, hover = 1e-3;
    /* grid nodes */
    for (int room = 0; room < w->npolytopes; room++) {
        const fs_polytope *P = &w->polytopes[room];
        int ff = path__floor_facet(w, room);
        if (w->m == 3 && ff < 0) continue;
        double lo[3] = { INFINITY, INFINITY, INFINITY }, hi[3] = { -INFINITY, -INFINITY, -INFINITY };
        for (int v = 0; v < P->nverts; v++)
            for (int i = 0; i < 3; i++) {
                lo[i] = fmin(lo[i], P->verts[v][i]);
                hi[i] = fmax(hi[i], P->verts[v][i]);
            }
        double z = w->m == 2 ? 0.0 : path__floor_z(w, room) + r + hover;
        int nx = (int)floor((hi[0] - lo[0]) / p.cell), ny = (int)floor((hi[1] - lo[1]) / p.cell);
        double ox = lo[0] + 0.5 * ((hi[0] - lo[0]) - nx * p.cell), oy = lo[1] + 0.5 * ((hi[1] - lo[1]) - ny * p.cell);
        for (int j = 0; j <= ny; j++)
            for (int i = 0; i <= nx; i++) {
                fs_nav_node nd = { .room = room, .room2 = -1, .door = -1 };
                fs_v3_set(nd.pos, ox + i * p.cell, oy + j * p.cell, z);
                if (!path__point_clear(w, room, nd.pos, r, -1, ff)) continue;
                if (w->m == 3 && fs_polytope_sdist(P, nd.pos) > 0) continue;
                if (w->m == 3) {
                    /* no floor where the floor is a door patch (a 3-torus falls through forever) */
                    double fl[3] = { nd.pos[0], nd.pos[1], path__floor_z(w, room) };
                    if (fs_world_door_at(w, room, ff, fl, 1e-6) >= 0) continue;
                }
                if (!path__push_node(g, &nd)) goto nomem;
            }
    }
    /* door nodes, one set per door pair */
    for (int d = 0; d < w->ndoors; d++)
        if (d < w->doors[d].twin || w->doors[d].twin == d)
            if (!path__door_nodes(g, d)) goto nomem;
    /* nodes per room */
    g->room_first = calloc((size_t)w->npolytopes + 1, sizeof *g->room_first);
    g->room_nodes = malloc(sizeof *g->room_nodes * (size_t)(2 * g->nnodes + 1));
    if (!g->room_first || !g->room_nodes) goto nomem;
    {
        int k = 0;
        for (int room = 0; room < w->npolytopes; room++) {
            g->room_first[room] = k;
            for (int i = 0; i < g->nnodes; i++)
                if (g->nodes[i].room == room || g->nodes[i].room2 == room) g->room_nodes[k++] = i;
        }
        g->room_first[w->npolytopes] = k;
    }
    /* edges within each room */
    for (int room = 0; room < w->npolytopes; room++) {
        for (int x = g->room_first[room]; x < g->room_first[room + 1]; x++)
            for (int y = x + 1; y < g->room_first[room + 1]; y++) {
                int i = g->room_nodes[x], j = g->room_nodes[y];
                const double *a = path__pos_in(g, i, room), *b = path__pos_in(g, j, room);
                double c = fs_v3_dist(a, b);
                if (c > p.connect || c < 1e-12) continue;
                if (!path__segment_clear(w, room, a, b, r, path__facet_of(g, i, room), path__facet_of(g, j, room))) continue;
                if (nedges == cap_edges) {
                    cap_edges = cap_edges ? 2 * cap_edges : 1024;
                    path__edge *q = realloc(edges, sizeof *q * (size_t)cap_edges);
                    if (!q) goto nomem;
                    edges = q;
                }
                edges[nedges++] = (path__edge){ i, j, c };
            }
    }
    /* crossings of self-doors: consecutive nodes of one door pair with room == room2 */
    for (int i = 0; i + 1 < g->nnodes; i++) {
        const fs_nav_node *x = &g->nodes[i], *y = &g->nodes[i + 1];
        if (x->door < 0 || x->room != x->room2 || y->door != w->doors[x->door].twin || y->room != x->room) continue;
        if (fs_v3_dist(x->pos, y->pos2) > 1e-12) continue;
        if (nedges == cap_edges) {
            cap_edges = cap_edges ? 2 * cap_edges : 1024;
            path__edge *q = realloc(edges, sizeof *q * (size_t)cap_edges);
            if (!q) goto nomem;
            edges = q;
        }
        edges[nedges++] = (path__edge){ i, i + 1, 0.0 };
        i++;
    }
    /* CSR adjacency, both directions */
    g->adj_first = calloc((size_t)g->nnodes + 1, sizeof *g->adj_first);
    g->adj_to = malloc(sizeof *g->adj_to * (size_t)(2 * nedges + 1));
    g->adj_cost = malloc(sizeof *g->adj_cost * (size_t)(2 * nedges + 1));
    if (!g->adj_first || !g->adj_to || !g->adj_cost) goto nomem;
    for (int e = 0; e < nedges; e++) {
        g->adj_first[edges[e].a + 1]++;
        g->adj_first[edges[e].b + 1]++;
    }
    for (int i = 0; i < g->nnodes; i++) g->adj_first[i + 1] += g->adj_first[i];
    {
        int *fill = calloc((size_t)g->nnodes + 1, sizeof *fill);
        if (!fill) goto nomem;
        for (int e = 0; e < nedges; e++) {
            int a = edges[e].a, b = edges[e].b;
            int ka = g->adj_first[a] + fill[a]++, kb = g->adj_first[b] + fill[b]++;
            g->adj_to[ka] = b;
            g->adj_cost[ka] = edges[e].c;
            g->adj_to[kb] = a;
            g->adj_cost[kb] = edges[e].c;
        }
        free(fill);
    }
    g->nedges = nedges;
    free(edges);
    edges = NULL;
    /* connected components (iterative flood fill), so a start snaps onto the walkable part */
    g->comp = malloc(sizeof *g->comp * (size_t)(g->nnodes + 1));
    g->comp_size = calloc((size_t)g->nnodes + 1, sizeof *g->comp_size);
    int *stack = malloc(sizeof *stack * (size_t)(g->nnodes + 1));
    if (!g->comp || !g->comp_size || !stack) {
        free(stack);
        goto nomem;
    }
    for (int i = 0; i < g->nnodes; i++) g->comp[i] = -1;
    for (int i = 0, nc = 0; i < g->nnodes; i++) {
        if (g->comp[i] >= 0) continue;
        int sp = 0;
        stack[sp++] = i;
        g->comp[i] = nc;
        while (sp) {
            int u = stack[--sp];
            g->comp_size[nc]++;
            for (int k = g->adj_first[u]; k < g->adj_first[u + 1]; k++)
                if (g->comp[g->adj_to[k]] < 0) {
                    g->comp[g->adj_to[k]] = nc;
                    stack[sp++] = g->adj_to[k];
                }
        }
        nc++;
    }
    free(stack);
    /* heuristic: node images in R^n */
    if (w->has_poses && w->n > w->m) {
        g->img = malloc(sizeof *g->img * (size_t)(g->nnodes + 1));
        if (!g->img) goto nomem;
        for (int i = 0; i < g->nnodes; i++) g->img[i] = fs_pose_point(w, g->nodes[i].room, g->nodes[i].pos);
        g->heur = true;
        g->margin = fs_world_pose_residual(w) * (double)g->ndoor_nodes;
    }
    *out = g;
    return FS_OK;
nomem:
    free(edges);
    fs_nav_graph_destroy(g);
    return fs_error_set(err, FS_ERR_NOMEM, "nav graph: out of memory");
}

int fs_nav_graph_count(const fs_nav_graph *g) { return g->nnodes; }
int fs_nav_graph_edge_count(const fs_nav_graph *g) { return g->nedges; }
const fs_nav_node *fs_nav_graph_node(const fs_nav_graph *g, int i) { return &g->nodes[i]; }

bool fs_nav_graph_has_heuristic(const fs_nav_graph *g, double *margin)
{
    if (margin) *margin = g->margin;
    return g->heur;
}

double fs_nav_graph_heuristic(const fs_nav_graph *g, int node, int goal)
{
    if (!g->heur) return 0;
    int n = g->w->n;
    /* (1 - 1e-12): rounding in the node images must not make the bound exceed the true cost */
    return fmax(0.0, fs_vdist(n, g->img[node], g->img[goal]) * (1.0 - 1e-12) - g->margin);
}

int fs_nav_graph_nearest(const fs_nav_graph *g, int room, const double pos[3])
{
    if (room < 0 || room >= g->w->npolytopes) return -1;
    int best = -1;
    double bd = INFINITY;
    /* the nearest with a clear segment; fall back to the nearest at all */
    int any = -1;
    double ad = INFINITY;
    for (int x = g->room_first[room]; x < g->room_first[room + 1]; x++) {
        int i = g->room_nodes[x];
        const double *q = path__pos_in(g, i, room);
        /* prefer well-connected nodes: a node cut off in a pocket by an object counts as farther */
        double d = fs_v3_dist(q, pos) + (g->comp_size[g->comp[i]] * 4 < g->nnodes ? 100.0 : 0.0);
        if (d < ad) {
            ad = d;
            any = i;
        }
        if (d >= bd) continue;
        const fs_polytope *P = &g->w->polytopes[room];
        bool clear = true;
        for (int o = P->first_object; o < P->first_object + P->object_count && clear; o++) {
            int ns = (int)ceil(d / 0.05) + 1;
            for (int k = 0; k <= ns; k++) {
                double x3[3];
                for (int j = 0; j < 3; j++) x3[j] = pos[j] + (q[j] - pos[j]) * k / ns;
                if (path__obj_dist(g->w, &g->w->objects[o], x3) < 0.5 * g->gp.radius) {
                    clear = false;
                    break;
                }
            }
        }
        if (clear) {
            bd = d;
            best = i;
        }
    }
    return best >= 0 ? best : any;
}

/* ------------------------------------------------------------------ search */

typedef struct path__heap {
    double *f;
    int *node;
    double *g;
    int n, cap;
} path__heap;

static bool heap__push(path__heap *h, double f, int node, double g)
{
    if (h->n == h->cap) {
        int nc = h->cap ? 2 * h->cap : 256;
        double *nf = realloc(h->f, sizeof *nf * (size_t)nc);
        if (!nf) return false;
        h->f = nf;
        int *nn = realloc(h->node, sizeof *nn * (size_t)nc);
        if (!nn) return false;
        h->node = nn;
        double *ng = realloc(h->g, sizeof *ng * (size_t)nc);
        if (!ng) return false;
        h->g = ng;
        h->cap = nc;
    }
    int i = h->n++;
    while (i > 0) {
        int p = (i - 1) / 2;
        if (h->f[p] <= f) break;
        h->f[i] = h->f[p];
        h->node[i] = h->node[p];
        h->g[i] = h->g[p];
        i = p;
    }
    h->f[i] = f;
    h->node[i] = node;
    h->g[i] = g;
    return true;
}

static void heap__pop(path__heap *h, double *f, int *node, double *g)
{
    *f = h->f[0];
    *node = h->node[0];
    *g = h->g[0];
    double lf = h->f[--h->n];
    int ln = h->node[h->n];
    double lg = h->g[h->n];
    int i = 0;
    for (;;) {
        int c = 2 * i + 1;
        if (c >= h->n) break;
        if (c + 1 < h->n && h->f[c + 1] < h->f[c]) c++;
        if (h->f[c] >= lf) break;
        h->f[i] = h->f[c];
        h->node[i] = h->node[c];
        h->g[i] = h->g[c];
        i = c;
    }
    if (h->n > 0) {
        h->f[i] = lf;
        h->node[i] = ln;
        h->g[i] = lg;
    }
}

fs_status fs_nav_find_path(const fs_nav_graph *g, int start, int goal, fs_nav_algo algo, fs_nav_path *out, fs_error *err)
{
    memset(out, 0, sizeof *out);
    out->cost = INFINITY;
    if (start < 0 || start >= g->nnodes || goal < 0 || goal >= g->nnodes)
        return fs_error_set(err, FS_ERR_VALUE, "path: node out of range (start %d, goal %d, %d nodes)", start, goal, g->nnodes);
    bool astar = algo == FS_NAV_ASTAR && g->heur;
    out->used_heuristic = astar;
    double *gs = malloc(sizeof *gs * (size_t)g->nnodes);
    int *par = malloc(sizeof *par * (size_t)g->nnodes);
    path__heap h = { 0 };
    if (!gs || !par) {
        free(gs);
        free(par);
        return fs_error_set(err, FS_ERR_NOMEM, "path: out of memory");
    }
    for (int i = 0; i < g->nnodes; i++) {
        gs[i] = INFINITY;
        par[i] = -1;
    }
    gs[start] = 0;
    if (!heap__push(&h, astar ? fs_nav_graph_heuristic(g, start, goal) : 0, start, 0)) goto nomem;
    while (h.n > 0) {
        double f, gv;
        int u;
        heap__pop(&h, &f, &u, &gv);
        if (gv > gs[u]) continue; /* stale entry */
        out->expanded++;
        if (u == goal) break;
        for (int k = g->adj_first[u]; k < g->adj_first[u + 1]; k++) {
            int v = g->adj_to[k];
            double ng = gs[u] + g->adj_cost[k];
            if (ng < gs[v]) {
                gs[v] = ng;
                par[v] = u;
                /* no closed set: a node reached again more cheaply is re-opened */
                if (!heap__push(&h, ng + (astar ? fs_nav_graph_heuristic(g, v, goal) : 0), v, ng)) goto nomem;
            }
        }
    }
    if (gs[goal] < INFINITY) {
        int cnt = 0;
        for (int v = goal; v >= 0; v = par[v]) cnt++;
        out->nodes = malloc(sizeof *out->nodes * (size_t)cnt);
        if (!out->nodes) goto nomem;
        out->count = cnt;
        int k = cnt;
        for (int v = goal; v >= 0; v = par[v]) out->nodes[--k] = v;
        out->cost = gs[goal];
    }
    free(gs);
    free(par);
    free(h.f);
    free(h.node);
    free(h.g);
    return FS_OK;
nomem:
    free(gs);
    free(par);
    free(h.f);
    free(h.node);
    free(h.g);
    return fs_error_set(err, FS_ERR_NOMEM, "path: out of memory");
}

/* ------------------------------------------------------------------ point to point */

/* Where the body of a walker at local point x of `room` stands, or an error naming the room and the
 * point: inside the room, on a floor that is not a door, clear of walls and objects by the radius. */
static fs_status path__stand(const fs_nav_graph *g, int room, const double x[3], const char *what, double out[3],
                             fs_error *err)
{
    const fs_world *w = g->w;
    if (room < 0 || room >= w->npolytopes) return fs_error_set(err, FS_ERR_REFERENCE, "%s: room index %d out of range", what, room);
    const fs_polytope *P = &w->polytopes[room];
    char pt[128];
    if (w->m == 2) snprintf(pt, sizeof pt, "(%.6g, %.6g)", x[0], x[1]);
    else snprintf(pt, sizeof pt, "(%.6g, %.6g, %.6g)", x[0], x[1], x[2]);
    double ext = 0;
    for (int i = 0; i < P->nverts; i++)
        for (int k = 0; k < 3; k++) ext = fmax(ext, fabs(P->verts[i][k] - P->centroid[k]));
    double tol = 1e-6 * fmax(ext, 1.0);
    for (int f = 0; f < P->nfacets; f++) {
        double sd = fs_v3_dot(P->facets[f].normal, x) - P->facets[f].offset;
        if (sd > tol)
            return fs_error_set(err, FS_ERR_GEOMETRY, "%s %s is outside room \"%s\": %.6g beyond its facet %d", what, pt,
                                P->name, sd, f);
    }
    int ff = path__floor_facet(w, room);
    fs_v3_copy(out, x);
    if (w->m == 3) {
        if (ff < 0) return fs_error_set(err, FS_ERR_GEOMETRY, "%s %s: room \"%s\" has no floor to walk on", what, pt, P->name);
        double fl[3] = { x[0], x[1], path__floor_z(w, room) };
        if (fs_world_door_at(w, room, ff, fl, 1e-6) >= 0)
            return fs_error_set(err, FS_ERR_GEOMETRY, "%s %s in room \"%s\": the floor there is a door (nothing to stand on)",
                                what, pt, P->name);
        out[2] = path__floor_z(w, room) + g->gp.radius + 1e-3; /* the walking plane, where the nodes are */
    }
    double r = g->gp.radius;
    for (int f = 0; f < P->nfacets; f++) {
        if (f == ff) continue;
        double sd = fs_v3_dot(P->facets[f].normal, out) - P->facets[f].offset;
        if (sd > -r + 1e-9) {
            /* the body stands wholly in its room, as the graph's nodes do (a door node is on the patch) */
            double proj[3];
            fs_v3_mad(out, P->facets[f].normal, -sd, proj);
            bool door = fs_world_door_at(w, room, f, proj, 1e-6) >= 0;
            return fs_error_set(err, FS_ERR_GEOMETRY, "%s %s in room \"%s\": a body of radius %.3g there overlaps facet %d "
                                                      "(%.3g from it)%s",
                                what, pt, P->name, r, f, -sd,
                                door ? "; that part of it is a door: stand at least the radius inside, or on the other side" : "");
        }
    }
    for (int o = P->first_object; o < P->first_object + P->object_count; o++) {
        double d = path__obj_dist(w, &w->objects[o], out);
        if (d < r)
            return fs_error_set(err, FS_ERR_GEOMETRY, "%s %s in room \"%s\" is %s object %d%s%s%s (a body of radius %.3g "
                                                      "there is %.3g from it)",
                                what, pt, P->name, d <= 0 ? "inside" : "too close to", o - P->first_object,
                                w->objects[o].name[0] ? " \"" : "", w->objects[o].name, w->objects[o].name[0] ? "\"" : "", r, fmax(d, 0.0));
    }
    return FS_OK;
}

fs_status fs_nav_plan(const fs_nav_graph *g, int room_a, const double a[3], int room_b, const double b[3], fs_nav_algo algo,
                      fs_nav_path *out, double start[3], double goal[3], fs_error *err)
{
    memset(out, 0, sizeof *out);
    out->cost = INFINITY;
    fs_status st;
    if ((st = path__stand(g, room_a, a, "the start", start, err))) return st;
    if ((st = path__stand(g, room_b, b, "the goal", goal, err))) return st;
    const fs_world *w = g->w;
    const int N = g->nnodes, S = N, T = N + 1;
    double r = g->gp.radius;
    /* legs: the straight, clear segments from the start to the nodes of its room, and from the nodes
     * of the goal's room to the goal (a room is convex: walls need only the ends, objects are sampled) */
    double *leg_s = malloc(sizeof *leg_s * (size_t)(N + 1)), *leg_t = malloc(sizeof *leg_t * (size_t)(N + 1));
    double *gs = malloc(sizeof *gs * (size_t)(N + 2));
    int *par = malloc(sizeof *par * (size_t)(N + 2));
    path__heap h = { 0 };
    if (!leg_s || !leg_t || !gs || !par) goto nomem;
    for (int i = 0; i < N; i++) leg_s[i] = leg_t[i] = INFINITY;
    for (int x = g->room_first[room_a]; x < g->room_first[room_a + 1]; x++) {
        int i = g->room_nodes[x];
        const double *q = path__pos_in(g, i, room_a);
        if (path__segment_clear(w, room_a, start, q, r, -1, path__facet_of(g, i, room_a))) leg_s[i] = fs_v3_dist(start, q);
    }
    for (int x = g->room_first[room_b]; x < g->room_first[room_b + 1]; x++) {
        int i = g->room_nodes[x];
        const double *q = path__pos_in(g, i, room_b);
        if (path__segment_clear(w, room_b, q, goal, r, path__facet_of(g, i, room_b), -1)) leg_t[i] = fs_v3_dist(q, goal);
    }
    double direct = room_a == room_b && path__segment_clear(w, room_a, start, goal, r, -1, -1) ? fs_v3_dist(start, goal) : INFINITY;
    bool astar = algo == FS_NAV_ASTAR && g->heur;
    out->used_heuristic = astar;
    fs_vec gimg = astar ? fs_pose_point(w, room_b, goal) : fs_vzero();
    for (int i = 0; i < N + 2; i++) {
        gs[i] = INFINITY;
        par[i] = -1;
    }
    gs[S] = 0;
    if (!heap__push(&h, 0, S, 0)) goto nomem;
    while (h.n > 0) {
        double f, gv;
        int u;
        heap__pop(&h, &f, &u, &gv);
        if (gv > gs[u]) continue;
        out->expanded++;
        if (u == T) break;
        /* neighbours of u: the start's legs, or the graph's edges plus the leg to the goal */
        int k0 = u == S ? 0 : g->adj_first[u], k1 = u == S ? N : g->adj_first[u + 1];
        for (int k = k0; k <= k1; k++) {
            int v;
            double c;
            if (k == k1) {
                v = T;
                c = u == S ? direct : leg_t[u];
            } else if (u == S) {
                v = k;
                c = leg_s[k];
            } else {
                v = g->adj_to[k];
                c = g->adj_cost[k];
            }
            if (!(c < INFINITY)) continue;
            double ng = gs[u] + c;
            if (ng < gs[v]) {
                gs[v] = ng;
                par[v] = u;
                double hv = 0;
                if (astar && v != T)
                    hv = fmax(0.0, fs_vdist(w->n, g->img[v], gimg) * (1.0 - 1e-12) - g->margin);
                if (!heap__push(&h, ng + hv, v, ng)) goto nomem;
            }
        }
    }
    if (gs[T] < INFINITY) {
        int cnt = 0;
        for (int v = par[T]; v >= 0 && v != S; v = par[v]) cnt++;
        out->nodes = malloc(sizeof *out->nodes * (size_t)(cnt + 1));
        if (!out->nodes) goto nomem;
        out->count = cnt;
        int k = cnt;
        for (int v = par[T]; v >= 0 && v != S; v = par[v]) out->nodes[--k] = v;
        out->cost = gs[T];
    }
    free(leg_s);
    free(leg_t);
    free(gs);
    free(par);
    free(h.f);
    free(h.node);
    free(h.g);
    return FS_OK;
nomem:
    free(leg_s);
    free(leg_t);
    free(gs);
    free(par);
    free(h.f);
    free(h.node);
    free(h.g);
    return fs_error_set(err, FS_ERR_NOMEM, "path: out of memory");
}

void fs_nav_path_free(fs_nav_path *p)
{
    free(p->nodes);
    memset(p, 0, sizeof *p);
    p->cost = INFINITY;
}

/* ------------------------------------------------------------------ agents */

fs_status fs_nav_agent_plan(fs_nav_agent *a, const fs_nav_graph *g, int goal_room, const double goal[3], fs_error *err)
{
    fs_nav_path_free(&a->path);
    a->next = 0;
    a->done = false;
    a->mark_node = -1;
    a->mark_crossings = a->body.crossings;
    int s = fs_nav_graph_nearest(g, a->body.room, a->body.pos);
    int t = fs_nav_graph_nearest(g, goal_room, goal);
    if (s < 0 || t < 0) return fs_error_set(err, FS_ERR_VALUE, "agent: no navigation node near start or goal");
    fs_status st = fs_nav_find_path(g, s, t, FS_NAV_ASTAR, &a->path, err);
    if (st) return st;
    if (a->path.count == 0) return fs_error_set(err, FS_ERR_VALUE, "agent: goal unreachable");
    return FS_OK;
}

/* Which side of a door node (0: pos in room, 1: pos2 in room2) a point of room `room` is on; for a
 * self-glued door (room == room2) the nearer image decides. */
static int agent__side(const fs_nav_node *d, int room, const double x[3])
{
    if (d->room == room && d->room2 != room) return 0;
    if (d->room2 == room && d->room != room) return 1;
    if (d->room != room) return -1;
    return fs_v3_dist(x, d->pos) <= fs_v3_dist(x, d->pos2) ? 0 : 1;
}

void fs_nav_agent_think(fs_nav_agent *a, const fs_nav_graph *g, const fs_nav_body_params *bp, fs_nav_input *out)
{
    memset(out, 0, sizeof *out);
    if (a->done || a->path.count == 0) {
        a->done = true;
        return;
    }
    const fs_nav_player *b = &a->body;
    const fs_world *w = g->w;
    for (int guard = 0; guard < 8; guard++) {
        if (a->next >= a->path.count) {
            a->done = true;
            return;
        }
        int i = a->path.nodes[a->next];
        const fs_nav_node *nd = &g->nodes[i];
        bool last = a->next == a->path.count - 1;
        double q[3];
        double reach = last ? 0.08 : 0.25;
        if (nd->door >= 0) {
            int arrive = agent__side(nd, b->room, b->pos);
            if (arrive < 0) {
                /* already through (the centre crossed before the waypoint was reached): move on */
                if (b->crossings > a->mark_crossings && a->mark_node == a->next) {
                    a->next++;
                    continue;
                }
                out->fwd = (float)a->speed;
                return;
            }
            int depart = arrive;
            if (!last) {
                const fs_nav_node *k = &g->nodes[a->path.nodes[a->next + 1]];
                int kr = k->room2 >= 0 && k->room != nd->room && k->room != nd->room2 ? k->room2 : k->room;
                const double *kp = kr == k->room ? k->pos : k->pos2;
                depart = agent__side(nd, kr, kp);
                if (depart < 0) depart = arrive;
            }
            if (a->mark_node != a->next) {
                a->mark_node = a->next;
                a->mark_crossings = b->crossings;
            }
            const double *dp = arrive == 0 ? nd->pos : nd->pos2;
            if (depart != arrive) {
                /* to pass the door: aim half a metre beyond the patch, until the body has crossed */
                if (b->crossings > a->mark_crossings) {
                    a->next++;
                    continue;
                }
                const fs_door *D = &w->doors[arrive == 0 ? nd->door : w->doors[nd->door].twin];
                const double *n = w->polytopes[D->from].facets[D->facet].normal;
                fs_v3_mad(dp, n, 0.5, q);
                reach = -1;
            } else {
                fs_v3_copy(q, dp);
            }
        } else {
            if (nd->room != b->room) {
                out->fwd = (float)a->speed; /* crossing a door towards it: keep going */
                return;
            }
            fs_v3_copy(q, nd->pos);
        }
        double d[3] = { q[0] - b->pos[0], q[1] - b->pos[1], 0 };
        double dist = fs_v3_len(d);
        if (dist < reach) {
            a->next++;
            continue;
        }
        double cr = b->fwd[0] * d[1] - b->fwd[1] * d[0], dt = b->fwd[0] * d[0] + b->fwd[1] * d[1];
        double ang = atan2(cr, dt);
        double maxturn = 0.12;
        out->yaw = (float)fmax(-maxturn, fmin(maxturn, ang));
        double sp = a->speed * (fabs(ang) > 1.0 ? 0.2 : 1.0);
        if (last) sp = fmin(sp, dist / (bp->walk_speed * 0.25));
        out->fwd = (float)sp;
        return;
    }
}

void fs_nav_agent_free(fs_nav_agent *a) { fs_nav_path_free(&a->path); }
