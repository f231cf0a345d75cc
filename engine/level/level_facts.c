/* level_facts.c - what a designer wants to know about a world (`foldspace validate`): orientable or
 * not, closed or open, and, when the doors glue whole facets onto whole facets (the rooms form a
 * cell complex), the Euler characteristic and the angle around every edge (m = 3) or vertex (m = 2).
 *
 * Orientability: every room's local coordinates are right-handed, so a door whose gluing isometry
 * has det -1 ("mirror") flips orientation; the world is orientable iff the rooms can be given signs
 * s with s_from s_to = det for every door (a two-colouring, checked by a parity union-find).
 * Cells: vertices, edges and facets of the rooms are identified by the doors' isometries (each
 * glued vertex lands on a vertex of the other room); the angle around an interior edge is the sum of
 * the dihedral angles of the room edges it is made of: 360 degrees where the manifold is flat, more
 * or less at a cone edge (the pillared level: 720). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fs_level.h"

static int facts__find(int *par, int x)
{
    while (par[x] != x) {
        par[x] = par[par[x]];
        x = par[x];
    }
    return x;
}

static void facts__unite(int *par, int a, int b)
{
    a = facts__find(par, a);
    b = facts__find(par, b);
    if (a != b) par[a < b ? b : a] = a < b ? a : b;
}

static double facts__det(const fs_door *d, int m)
{
    const double(*x)[4] = d->xform;
    if (m == 2) return x[0][0] * x[1][1] - x[0][1] * x[1][0];
    return x[0][0] * (x[1][1] * x[2][2] - x[1][2] * x[2][1]) - x[0][1] * (x[1][0] * x[2][2] - x[1][2] * x[2][0]) +
           x[0][2] * (x[1][0] * x[2][1] - x[1][1] * x[2][0]);
}

bool fs_door_reverses_orientation(const fs_world *w, const fs_door *d) { return facts__det(d, w->m) < 0; }

/* Area (m = 3) or length (m = 2) of a convex polygon given in order. */
static double facts__measure(int m, int n, const double (*p)[3])
{
    if (m == 2) {
        double s = 0;
        for (int k = 0; k < 3; k++) s += (p[1][k] - p[0][k]) * (p[1][k] - p[0][k]);
        return sqrt(s);
    }
    double a[3] = { 0, 0, 0 };
    for (int i = 1; i + 1 < n; i++) {
        double u[3], v[3];
        for (int k = 0; k < 3; k++) {
            u[k] = p[i][k] - p[0][k];
            v[k] = p[i + 1][k] - p[0][k];
        }
        a[0] += u[1] * v[2] - u[2] * v[1];
        a[1] += u[2] * v[0] - u[0] * v[2];
        a[2] += u[0] * v[1] - u[1] * v[0];
    }
    return 0.5 * sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
}

static double facts__extent(const fs_polytope *p)
{
    double e = 0;
    for (int i = 0; i < p->nverts; i++)
        for (int k = 0; k < 3; k++) e = fmax(e, fabs(p->verts[i][k] - p->centroid[k]));
    return e > 0 ? e : 1.0;
}

/* The vertex of p at local point x, or -1. */
static int facts__vertex_at(const fs_polytope *p, const double x[3])
{
    double tol = 1e-6 * facts__extent(p);
    for (int i = 0; i < p->nverts; i++) {
        double e = 0;
        for (int k = 0; k < 3; k++) e = fmax(e, fabs(p->verts[i][k] - x[k]));
        if (e <= tol) return i;
    }
    return -1;
}

/* Is door d the whole of its facet (its patch is the facet's vertex set)? */
static bool facts__whole(const fs_world *w, const fs_door *d)
{
    const fs_polytope *P = &w->polytopes[d->from];
    const fs_facet *F = &P->facets[d->facet];
    if (F->door_count != 1 || d->npatch != F->nverts) return false;
    for (int i = 0; i < d->npatch; i++) {
        int v = facts__vertex_at(P, d->patch[i]);
        bool on = false;
        for (int j = 0; j < F->nverts && !on; j++) on = F->verts[j] == v;
        if (!on) return false;
    }
    return true;
}

typedef struct facts__edge {
    int poly, v0, v1, f0, f1;
} facts__edge;

void fs_level_facts_compute(const fs_world *w, fs_level_facts *out)
{
    memset(out, 0, sizeof *out);
    const int m = w->m, np = w->npolytopes;
    out->rooms = np;
    out->doors = w->ndoors / 2;
    out->euler_known = false;
    /* doors: self, mirror; orientation by parity union-find over 2 np nodes (room, room') */
    int *par = malloc(sizeof *par * (size_t)(2 * np + 1));
    if (!par) {
        snprintf(out->note, sizeof out->note, "out of memory");
        return;
    }
    for (int i = 0; i < 2 * np; i++) par[i] = i;
    for (int d = 0; d < w->ndoors; d++) {
        const fs_door *D = &w->doors[d];
        if (d > D->twin) continue;
        bool flip = facts__det(D, m) < 0;
        if (D->from == D->to) out->self_doors++;
        if (flip) out->mirror_doors++;
        /* same sign: room ~ to; flipped: room ~ to' */
        facts__unite(par, D->from, D->to + (flip ? np : 0));
        facts__unite(par, D->from + np, D->to + (flip ? 0 : np));
    }
    out->orientable = true;
    for (int i = 0; i < np; i++)
        if (facts__find(par, i) == facts__find(par, i + np)) out->orientable = false;
    /* components: rooms connected by doors */
    for (int i = 0; i < 2 * np; i++) par[i] = i;
    for (int d = 0; d < w->ndoors; d++) facts__unite(par, w->doors[d].from, w->doors[d].to);
    for (int i = 0; i < np; i++) out->components += facts__find(par, i) == i;
    free(par);
    /* closed: every facet covered by its door patches */
    bool cells = true;
    for (int p = 0; p < np; p++) {
        const fs_polytope *P = &w->polytopes[p];
        for (int f = 0; f < P->nfacets; f++) {
            const fs_facet *F = &P->facets[f];
            double fv[FS_MAX_FACET_VERTS][3];
            for (int i = 0; i < F->nverts; i++) memcpy(fv[i], P->verts[F->verts[i]], sizeof fv[i]);
            double area = facts__measure(m, F->nverts, (const double(*)[3])fv), doors = 0;
            for (int d = F->first_door; d < F->first_door + F->door_count; d++) {
                doors += facts__measure(m, w->doors[d].npatch, (const double(*)[3])w->doors[d].patch);
                if (!facts__whole(w, &w->doors[d])) cells = false;
            }
            double open = fmax(0.0, area - doors);
            if (open > 1e-9 * fmax(area, 1e-300)) {
                out->open_facets++;
                out->open_measure += open;
            }
        }
    }
    out->closed = out->open_facets == 0;
    if (!cells) {
        snprintf(out->note, sizeof out->note, "some door glues part of a facet, so the rooms are not a cell complex");
        return;
    }
    /* cells: vertex ids are global (room's first vertex + index) */
    int *vbase = malloc(sizeof *vbase * (size_t)(np + 1));
    if (!vbase) {
        snprintf(out->note, sizeof out->note, "out of memory");
        return;
    }
    int nv = 0;
    for (int p = 0; p < np; p++) {
        vbase[p] = nv;
        nv += w->polytopes[p].nverts;
    }
    vbase[np] = nv;
    /* edges of every room (m = 3: consecutive facet vertices; m = 2 the codim-2 cells are vertices) */
    int cap = 0, ne = 0;
    facts__edge *edges = NULL;
    int *efirst = calloc((size_t)np + 1, sizeof *efirst); /* each room's edges: edges[efirst[p] ...] */
    if (!efirst) {
        free(vbase);
        snprintf(out->note, sizeof out->note, "out of memory");
        return;
    }
    if (m == 3) {
        for (int p = 0; p < np; p++) cap += w->polytopes[p].nfacets * FS_MAX_FACET_VERTS;
        edges = malloc(sizeof *edges * (size_t)(cap + 1));
        if (!edges) {
            free(vbase);
            free(efirst);
            snprintf(out->note, sizeof out->note, "out of memory");
            return;
        }
        for (int p = 0; p < np; p++) {
            const fs_polytope *P = &w->polytopes[p];
            int first = ne;
            efirst[p] = ne;
            for (int f = 0; f < P->nfacets; f++)
                for (int i = 0; i < P->facets[f].nverts; i++) {
                    int a = P->facets[f].verts[i], b = P->facets[f].verts[(i + 1) % P->facets[f].nverts];
                    int lo = a < b ? a : b, hi = a < b ? b : a, k;
                    for (k = first; k < ne; k++)
                        if (edges[k].v0 == lo && edges[k].v1 == hi) break;
                    if (k < ne) edges[k].f1 = f;
                    else edges[ne++] = (facts__edge){ p, lo, hi, f, -1 };
                }
        }
        efirst[np] = ne;
    }
    int ncells = nv + ne;
    int *uf = malloc(sizeof *uf * (size_t)(ncells + 1));
    if (!uf) {
        free(vbase);
        free(edges);
        free(efirst);
        snprintf(out->note, sizeof out->note, "out of memory");
        return;
    }
    for (int i = 0; i < ncells; i++) uf[i] = i;
    int glued_facets = 0, facets = 0;
    for (int p = 0; p < np; p++) facets += w->polytopes[p].nfacets;
    for (int d = 0; d < w->ndoors; d++) {
        const fs_door *D = &w->doors[d];
        glued_facets++;
        const fs_polytope *A = &w->polytopes[D->from], *B = &w->polytopes[D->to];
        const fs_facet *F = &A->facets[D->facet];
        int img[FS_MAX_FACET_VERTS];
        for (int i = 0; i < F->nverts; i++) {
            double x[3];
            fs_door_map_point(D, A->verts[F->verts[i]], x);
            img[i] = facts__vertex_at(B, x);
            if (img[i] < 0) {
                free(vbase);
                free(edges);
                free(efirst);
                free(uf);
                snprintf(out->note, sizeof out->note, "a door's vertex does not land on a vertex of \"%s\"", B->name);
                return;
            }
            facts__unite(uf, vbase[D->from] + F->verts[i], vbase[D->to] + img[i]);
        }
        if (m == 3)
            for (int i = 0; i < F->nverts; i++) {
                int a = F->verts[i], b = F->verts[(i + 1) % F->nverts], ia = img[i], ib = img[(i + 1) % F->nverts];
                int ea = -1, eb = -1;
                for (int k = efirst[D->from]; k < efirst[D->from + 1] && ea < 0; k++)
                    if (edges[k].v0 == (a < b ? a : b) && edges[k].v1 == (a < b ? b : a)) ea = k;
                for (int k = efirst[D->to]; k < efirst[D->to + 1] && eb < 0; k++)
                    if (edges[k].v0 == (ia < ib ? ia : ib) && edges[k].v1 == (ia < ib ? ib : ia)) eb = k;
                if (ea >= 0 && eb >= 0) facts__unite(uf, nv + ea, nv + eb);
            }
    }
    /* counts of classes */
    int V = 0, E = 0;
    for (int i = 0; i < nv; i++) V += facts__find(uf, i) == i;
    for (int i = 0; i < ne; i++) E += facts__find(uf, nv + i) == nv + i;
    int F2 = facets - glued_facets / 2; /* each door pair makes one facet of two */
    if (m == 3) out->euler = V - E + F2 - np;
    else out->euler = V - F2 + np; /* m = 2: vertices - edges (facets) + faces (rooms) */
    out->euler_known = true;
    /* angles around the codimension-2 cells: sum over members; interior iff every member's two facets
     * are glued */
    int ncod = m == 3 ? ne : nv, base = m == 3 ? nv : 0;
    double *sum = calloc((size_t)ncells + 1, sizeof *sum);
    bool *boundary = calloc((size_t)ncells + 1, sizeof *boundary);
    if (!sum || !boundary) {
        free(sum);
        free(boundary);
        free(vbase);
        free(edges);
        free(efirst);
        free(uf);
        return;
    }
    for (int i = 0; i < ncod; i++) {
        int p, f0, f1;
        if (m == 3) {
            p = edges[i].poly;
            f0 = edges[i].f0;
            f1 = edges[i].f1;
        } else {
            for (p = 0; p + 1 < np && vbase[p + 1] <= i; p++) {}
            int v = i - vbase[p];
            f0 = f1 = -1;
            for (int f = 0; f < w->polytopes[p].nfacets; f++)
                for (int k = 0; k < 2; k++)
                    if (w->polytopes[p].facets[f].verts[k] == v) {
                        if (f0 < 0) f0 = f;
                        else f1 = f;
                    }
        }
        const fs_polytope *P = &w->polytopes[p];
        int root = facts__find(uf, base + i);
        if (f0 < 0 || f1 < 0) {
            boundary[root] = true;
            continue;
        }
        const double *n0 = P->facets[f0].normal, *n1 = P->facets[f1].normal;
        double c = -(n0[0] * n1[0] + n0[1] * n1[1] + n0[2] * n1[2]);
        sum[root] += acos(fmax(-1.0, fmin(1.0, c)));
        if (P->facets[f0].door_count == 0 || P->facets[f1].door_count == 0) boundary[root] = true;
    }
    size_t len = 0;
    out->singular[0] = 0;
    for (int i = 0; i < ncod; i++) {
        int root = base + i;
        if (facts__find(uf, root) != root) continue;
        out->cod2_classes++;
        if (boundary[root]) continue;
        out->cod2_interior++;
        double deg = sum[root] * 180.0 / M_PI;
        out->defect_deg += 360.0 - deg;
        if (fabs(deg - 360.0) < 1e-6) {
            out->cod2_flat++;
            continue;
        }
        out->cod2_cone++;
        if (out->cod2_cone <= 6 && len + 1 < sizeof out->singular) {
            const fs_polytope *P = &w->polytopes[m == 3 ? edges[i].poly : 0];
            int va = m == 3 ? edges[i].v0 : i, vb = m == 3 ? edges[i].v1 : -1;
            if (m == 2) {
                int p = 0;
                for (; p + 1 < np && vbase[p + 1] <= i; p++) {}
                P = &w->polytopes[p];
                va = i - vbase[p];
            }
            if (m == 3)
                len += (size_t)snprintf(out->singular + len, sizeof out->singular - len,
                                        "%sedge %d-%d of \"%s\": %.6g deg (defect %.6g)", len ? "; " : "", va, vb,
                                        P->name, deg, 360.0 - deg);
            else
                len += (size_t)snprintf(out->singular + len, sizeof out->singular - len,
                                        "%svertex %d of \"%s\": %.6g deg (defect %.6g)", len ? "; " : "", va, P->name,
                                        deg, 360.0 - deg);
        }
    }
    free(sum);
    free(boundary);
    free(vbase);
    free(edges);
    free(efirst);
    free(uf);
}
