/* fs_light_tree.c - the light tree of a polytope (fs_light_tree.h, docs/lighting.md "The light
 * tree"): per path its lit region (the polytope clipped by the cone from the unfolded light over the
 * path's window, by vertex enumeration), then a top-down median split. */
#include "fs_light_tree.h"

#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define TREE_MAX_PLANES (FS_MAX_FACETS + FS_LIGHT_MAX_WINDOW_VERTS + 2)

static void box_empty(double lo[3], double hi[3])
{
    for (int k = 0; k < 3; k++) {
        lo[k] = DBL_MAX;
        hi[k] = -DBL_MAX;
    }
}

static void box_add(double lo[3], double hi[3], const double p[3])
{
    for (int k = 0; k < 3; k++) {
        if (p[k] < lo[k]) lo[k] = p[k];
        if (p[k] > hi[k]) hi[k] = p[k];
    }
}

/* Intersection point of three planes (n.x + d = 0), false when they are (nearly) dependent. */
static bool three_planes(const double (*pl)[4], int a, int b, int c, double x[3])
{
    const double *p = pl[a], *q = pl[b], *r = pl[c];
    double qr[3] = { q[1] * r[2] - q[2] * r[1], q[2] * r[0] - q[0] * r[2], q[0] * r[1] - q[1] * r[0] };
    double det = p[0] * qr[0] + p[1] * qr[1] + p[2] * qr[2];
    if (!(fabs(det) > 1e-12)) return false;
    double rp[3] = { r[1] * p[2] - r[2] * p[1], r[2] * p[0] - r[0] * p[2], r[0] * p[1] - r[1] * p[0] };
    double pq[3] = { p[1] * q[2] - p[2] * q[1], p[2] * q[0] - p[0] * q[2], p[0] * q[1] - p[1] * q[0] };
    for (int k = 0; k < 3; k++) x[k] = -(p[3] * qr[k] + q[3] * rp[k] + r[3] * pq[k]) / det;
    return true;
}

/* The box of the region where path `path` (global index) can light a point of its polytope: the
 * polytope's box where there is no window to clip by (the light's own polytope, a world with cut
 * faces, an empty clip), else the box of the polytope cut by the cone's planes. Widened by a margin
 * that covers the float32 shading point and the exact mode's angular tolerance (2e-4 x distance). */
static void lit_region(const fs_world *w, const fs_light_paths *lp, int path, double (*win)[3], double rlo[3],
                       double rhi[3])
{
    const fs_light_path *q = &lp->paths[path];
    const fs_polytope *pt = &w->polytopes[q->polytope];
    box_empty(rlo, rhi);
    for (int i = 0; i < pt->nverts; i++) box_add(rlo, rhi, pt->verts[i]);
    double scale = 0, far = 0;
    for (int k = 0; k < 3; k++) {
        scale = fmax(scale, fmax(fabs(rlo[k]), fabs(rhi[k])));
        double e = fmax(fabs(q->light_pos[k] - rlo[k]), fabs(q->light_pos[k] - rhi[k]));
        far += e * e;
    }
    double margin = 1e-3 * (1.0 + scale) + 4e-4 * sqrt(far);
    int nv = q->door_count > 0 && !w->has_cut_doors ? fs_light_path_window(w, lp, path, win, FS_LIGHT_MAX_WINDOW_VERTS, NULL) : 0;
    if (nv >= (w->m == 2 ? 2 : 3) && nv <= FS_LIGHT_MAX_WINDOW_VERTS) {
        double pl[TREE_MAX_PLANES][4];
        int np = 0;
        for (int f = 0; f < pt->nfacets; f++) {
            const fs_facet *fc = &pt->facets[f];
            pl[np][0] = -fc->normal[0];
            pl[np][1] = -fc->normal[1];
            pl[np][2] = -fc->normal[2];
            pl[np][3] = fc->offset;
            np++;
        }
        if (w->m == 2) {
            double z0[4] = { 0, 0, 1, 0 }, z1[4] = { 0, 0, -1, 0 };
            memcpy(pl[np++], z0, sizeof z0);
            memcpy(pl[np++], z1, sizeof z1);
        }
        double c[3] = { 0, 0, 0 };
        for (int i = 0; i < nv; i++)
            for (int k = 0; k < 3; k++) c[k] += win[i][k] / nv;
        const double *apex = q->light_pos;
        int nedges = w->m == 2 ? 2 : nv;
        for (int i = 0; i < nedges; i++) {
            double a[3], b[3], nrm[3];
            for (int k = 0; k < 3; k++) {
                a[k] = win[i][k] - apex[k];
                b[k] = win[(i + 1) % nv][k] - apex[k];
            }
            if (w->m == 2) {
                nrm[0] = -a[1];
                nrm[1] = a[0];
                nrm[2] = 0;
            } else {
                nrm[0] = a[1] * b[2] - a[2] * b[1];
                nrm[1] = a[2] * b[0] - a[0] * b[2];
                nrm[2] = a[0] * b[1] - a[1] * b[0];
            }
            double nl = sqrt(nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2]);
            if (!(nl > 1e-12 * (a[0] * a[0] + a[1] * a[1] + a[2] * a[2] + 1e-300))) continue;
            double off = 0;
            for (int k = 0; k < 3; k++) {
                nrm[k] /= nl;
                off += nrm[k] * (c[k] - apex[k]);
            }
            double sg = off < 0 ? -1.0 : 1.0;
            for (int k = 0; k < 3; k++) pl[np][k] = sg * nrm[k];
            pl[np][3] = -(pl[np][0] * apex[0] + pl[np][1] * apex[1] + pl[np][2] * apex[2]);
            np++;
        }
        double lo[3], hi[3];
        box_empty(lo, hi);
        int found = 0;
        double tol = 1e-9 * (1.0 + scale);
        for (int a = 0; a < np; a++)
            for (int b = a + 1; b < np; b++)
                for (int cc = b + 1; cc < np; cc++) {
                    double x[3];
                    if (!three_planes((const double(*)[4])pl, a, b, cc, x)) continue;
                    bool in = true;
                    for (int j = 0; j < np && in; j++) in = pl[j][0] * x[0] + pl[j][1] * x[1] + pl[j][2] * x[2] + pl[j][3] >= -tol;
                    if (!in) continue;
                    box_add(lo, hi, x);
                    found++;
                }
        /* An empty clip (rounding): keep the polytope's box, which is never too small. */
        if (found > 0)
            for (int k = 0; k < 3; k++) {
                rlo[k] = fmax(rlo[k], lo[k]);
                rhi[k] = fmin(rhi[k], hi[k]);
            }
    }
    for (int k = 0; k < 3; k++) {
        rlo[k] -= margin;
        rhi[k] += margin;
    }
}

typedef struct tree_key {
    double key;
    int slot;
} tree_key;

static int key_cmp(const void *a, const void *b)
{
    const tree_key *x = a, *y = b;
    return x->key < y->key ? -1 : x->key > y->key ? 1
                                                  : x->slot - y->slot;
}

typedef struct tree_ctx {
    const fs_light_tree_node *leaf;
    const fs_light_path *paths; /* the polytope's first path */
    fs_light_tree_node *nodes;
    int next;
    tree_key *keys;
} tree_ctx;

static void node_union(fs_light_tree_node *n, const fs_light_tree_node *a)
{
    for (int k = 0; k < 3; k++) {
        n->lo[k] = fmin(n->lo[k], a->lo[k]);
        n->hi[k] = fmax(n->hi[k], a->hi[k]);
        n->rlo[k] = fmin(n->rlo[k], a->rlo[k]);
        n->rhi[k] = fmax(n->rhi[k], a->rhi[k]);
    }
    n->power += a->power;
    n->falloff = fmin(n->falloff, a->falloff);
}

/* The subtree over slots[0 .. n) (n >= 1): its child code (a leaf for n = 1). */
static int build_rec(tree_ctx *t, int *slots, int n)
{
    if (n == 1) return -slots[0] - 1;
    int id = t->next++;
    fs_light_tree_node *nd = &t->nodes[id];
    box_empty(nd->lo, nd->hi);
    box_empty(nd->rlo, nd->rhi);
    nd->power = 0;
    nd->falloff = DBL_MAX;
    double clo[3], chi[3];
    box_empty(clo, chi);
    for (int i = 0; i < n; i++) {
        node_union(nd, &t->leaf[slots[i]]);
        double c[3];
        for (int k = 0; k < 3; k++) c[k] = 0.5 * (t->leaf[slots[i]].rlo[k] + t->leaf[slots[i]].rhi[k]);
        box_add(clo, chi, c);
    }
    /* Split by the lights' positions where they differ (far copies apart from near ones), else (the
     * paths of one copy, by different door orders) by their lit regions. */
    int axis = 0;
    double ext = -1;
    bool by_pos = true;
    for (int k = 0; k < 3; k++)
        if (nd->hi[k] - nd->lo[k] > ext) {
            ext = nd->hi[k] - nd->lo[k];
            axis = k;
        }
    if (!(ext > 1e-9)) {
        by_pos = false;
        ext = -1;
        for (int k = 0; k < 3; k++)
            if (chi[k] - clo[k] > ext) {
                ext = chi[k] - clo[k];
                axis = k;
            }
    }
    for (int i = 0; i < n; i++) {
        const fs_light_tree_node *l = &t->leaf[slots[i]];
        t->keys[i].key = by_pos ? l->lo[axis] : 0.5 * (l->rlo[axis] + l->rhi[axis]);
        t->keys[i].slot = slots[i];
    }
    qsort(t->keys, (size_t)n, sizeof *t->keys, key_cmp);
    for (int i = 0; i < n; i++) slots[i] = t->keys[i].slot;
    int h = n / 2;
    int c0 = build_rec(t, slots, h);
    int c1 = build_rec(t, slots + h, n - h);
    t->nodes[id].child[0] = c0;
    t->nodes[id].child[1] = c1;
    return id;
}

fs_status fs_light_tree_build(const fs_world *w, const fs_light_paths *lp, int poly, fs_light_tree_node *nodes,
                              fs_light_tree_node *leaf_out, fs_error *err)
{
    int first = lp->poly_first[poly], count = lp->poly_count[poly];
    if (count < 2) return FS_OK;
    fs_light_tree_node *leaf = leaf_out ? leaf_out : malloc(sizeof *leaf * (size_t)count);
    int *slots = malloc(sizeof *slots * (size_t)count);
    tree_key *keys = malloc(sizeof *keys * (size_t)count);
    double(*win)[3] = malloc(sizeof(double[3]) * FS_LIGHT_MAX_WINDOW_VERTS);
    if (!leaf || !slots || !keys || !win) {
        if (!leaf_out) free(leaf);
        free(slots);
        free(keys);
        free(win);
        return fs_error_set(err, FS_ERR_NOMEM, "light tree: out of memory (%d paths)", count);
    }
    for (int k = 0; k < count; k++) {
        const fs_light_path *q = &lp->paths[first + k];
        const fs_light *L = &w->lights[q->light];
        fs_light_tree_node *l = &leaf[k];
        memset(l, 0, sizeof *l);
        for (int j = 0; j < 3; j++) l->lo[j] = l->hi[j] = q->light_pos[j];
        lit_region(w, lp, first + k, win, l->rlo, l->rhi);
        double cmax = fmax(L->color[0], fmax(L->color[1], L->color[2]));
        l->power = (double)L->intensity * fmax(cmax, 0.0);
        l->falloff = fmax((double)L->falloff, 0.0);
        l->child[0] = l->child[1] = -k - 1;
        slots[k] = k;
    }
    tree_ctx t = { .leaf = leaf, .paths = &lp->paths[first], .nodes = nodes, .next = 0, .keys = keys };
    build_rec(&t, slots, count);
    if (!leaf_out) free(leaf);
    free(slots);
    free(keys);
    free(win);
    return FS_OK;
}

double fs_light_tree_bound(const fs_light_tree_node *n, const double so[3], const double nrm[3], double kd, double ks,
                           double max_distance)
{
    double d2 = 0, mx = 0;
    for (int k = 0; k < 3; k++) {
        if (so[k] < n->rlo[k] || so[k] > n->rhi[k]) return 0.0;
        double e = fmax(fmax(n->lo[k] - so[k], so[k] - n->hi[k]), 0.0);
        d2 += e * e;
        mx += nrm[k] * (0.5 * (n->lo[k] + n->hi[k]) - so[k]) + fabs(nrm[k]) * 0.5 * (n->hi[k] - n->lo[k]);
    }
    double dmin = sqrt(d2);
    if (dmin > max_distance || !(mx > 0.0)) return 0.0;
    double cosb = dmin > 0 ? fmin(1.0, mx / dmin) : 1.0;
    return n->power / (1.0 + n->falloff * d2) * (kd * cosb + ks);
}
