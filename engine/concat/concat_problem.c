/* concat_problem.c - building a concatenation problem: bodies (convex m-polytopes by vertices) and
 * doors (patch points with their partners, paper Section 5.1: "vertex correspondences"). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "concat_internal.h"

fs_concat_problem *fs_concat_problem_create(int m)
{
    if (m < 1 || m > 3) return NULL;
    fs_concat_problem *p = calloc(1, sizeof *p);
    if (p) p->m = m;
    return p;
}

void fs_concat_problem_destroy(fs_concat_problem *p)
{
    if (!p) return;
    free(p->b);
    free(p->d);
    free(p);
}

fs_status fs_concat_add_body(fs_concat_problem *p, const char *name, int nverts, const double *verts, int *index,
                             fs_error *err)
{
    if (!p || !verts) return fs_error_set(err, FS_ERR_VALUE, "concat body: no problem or no vertices");
    const char *nm = name ? name : "body";
    if (nverts < 2 || nverts > FS_CONCAT_MAX_VERTS)
        return fs_error_set(err, FS_ERR_LIMIT, "concat body %s: expected 2..%d vertices, found %d", nm, FS_CONCAT_MAX_VERTS,
                            nverts);
    if (p->nb == p->capb) {
        int cap = p->capb ? 2 * p->capb : 16;
        cc_body *nb = realloc(p->b, sizeof(cc_body) * (size_t)cap);
        if (!nb) return fs_error_set(err, FS_ERR_NOMEM, "concat body %s: out of memory", nm);
        p->b = nb;
        p->capb = cap;
    }
    cc_body *b = &p->b[p->nb];
    memset(b, 0, sizeof *b);
    snprintf(b->name, sizeof b->name, "%s", nm);
    b->nv = nverts;
    b->world_poly = -1;
    for (int i = 0; i < nverts; i++)
        for (int k = 0; k < p->m; k++) {
            b->v[i][k] = verts[i * p->m + k];
            if (!isfinite(b->v[i][k]))
                return fs_error_set(err, FS_ERR_VALUE, "concat body %s: vertex %d coordinate %d: expected a finite number", nm, i, k);
            b->c[k] += b->v[i][k] / nverts;
        }
    for (int i = 0; i < nverts; i++) {
        double r2 = 0;
        for (int k = 0; k < p->m; k++) r2 += (b->v[i][k] - b->c[k]) * (b->v[i][k] - b->c[k]);
        b->radius = fmax(b->radius, sqrt(r2));
    }
    if (b->radius <= 0) return fs_error_set(err, FS_ERR_GEOMETRY, "concat body %s: all vertices coincide", nm);
    if (index) *index = p->nb;
    p->nb++;
    return FS_OK;
}

fs_status fs_concat_add_box(fs_concat_problem *p, const char *name, const double *size, int *index, fs_error *err)
{
    if (!p || !size) return fs_error_set(err, FS_ERR_VALUE, "concat box: no problem or no size");
    int m = p->m, nv = 1 << m;
    double v[8 * 3];
    for (int i = 0; i < nv; i++)
        for (int k = 0; k < m; k++) v[i * m + k] = (i >> k & 1) ? size[k] : 0;
    return fs_concat_add_body(p, name, nv, v, index, err);
}

/* Outward normal of the facet holding the patch: orthogonal to the patch, away from the centroid. */
static bool patch_normal(int m, const cc_body *b, int np, double (*pt)[3], double nrm[3])
{
    double d[3] = { 0 };
    nrm[0] = nrm[1] = nrm[2] = 0;
    if (m == 1) nrm[0] = pt[0][0] >= b->c[0] ? 1 : -1;
    else if (m == 2) {
        if (np < 2) return false;
        double e[2] = { pt[1][0] - pt[0][0], pt[1][1] - pt[0][1] };
        nrm[0] = e[1];
        nrm[1] = -e[0];
    } else {
        if (np < 3) return false;
        double best = 0;
        for (int i = 2; i < np; i++) {
            double e1[3], e2[3], c[3];
            for (int k = 0; k < 3; k++) {
                e1[k] = pt[1][k] - pt[0][k];
                e2[k] = pt[i][k] - pt[0][k];
            }
            c[0] = e1[1] * e2[2] - e1[2] * e2[1];
            c[1] = e1[2] * e2[0] - e1[0] * e2[2];
            c[2] = e1[0] * e2[1] - e1[1] * e2[0];
            double l = sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
            if (l > best) {
                best = l;
                memcpy(nrm, c, sizeof c);
            }
        }
    }
    double l = 0, s = 0;
    for (int k = 0; k < m; k++) {
        l += nrm[k] * nrm[k];
        d[k] = pt[0][k] - b->c[k];
        s += nrm[k] * d[k];
    }
    l = sqrt(l);
    if (l < 1e-12) return false;
    for (int k = 0; k < m; k++) nrm[k] /= (s < 0 ? -l : l);
    return true;
}

fs_status fs_concat_add_door(fs_concat_problem *p, int a, int b, int npatch, const double *patch_a,
                             const double *patch_b, int *index, fs_error *err)
{
    if (!p || !patch_a || !patch_b) return fs_error_set(err, FS_ERR_VALUE, "concat door: no problem or no patch");
    if (a < 0 || b < 0 || a >= p->nb || b >= p->nb)
        return fs_error_set(err, FS_ERR_VALUE, "concat door %d-%d: expected body indices in 0..%d", a, b, p->nb - 1);
    if (npatch < 1 || npatch > FS_CONCAT_MAX_PATCH)
        return fs_error_set(err, FS_ERR_LIMIT, "concat door %s-%s: expected 1..%d patch points, found %d", p->b[a].name,
                            p->b[b].name, FS_CONCAT_MAX_PATCH, npatch);
    if (p->nd == p->capd) {
        int cap = p->capd ? 2 * p->capd : 16;
        cc_door *nd = realloc(p->d, sizeof(cc_door) * (size_t)cap);
        if (!nd) return fs_error_set(err, FS_ERR_NOMEM, "concat door %s-%s: out of memory", p->b[a].name, p->b[b].name);
        p->d = nd;
        p->capd = cap;
    }
    cc_door *d = &p->d[p->nd];
    memset(d, 0, sizeof *d);
    d->a = a;
    d->b = b;
    d->np = npatch;
    d->world_door = -1;
    d->joint_of = -1;
    for (int i = 0; i < npatch; i++)
        for (int k = 0; k < p->m; k++) {
            d->pa[i][k] = patch_a[i * p->m + k];
            d->pb[i][k] = patch_b[i * p->m + k];
        }
    if (!patch_normal(p->m, &p->b[a], npatch, d->pa, d->na))
        return fs_error_set(err, FS_ERR_GEOMETRY, "concat door %s-%s: the patch on %s spans no facet plane", p->b[a].name,
                            p->b[b].name, p->b[a].name);
    if (!patch_normal(p->m, &p->b[b], npatch, d->pb, d->nb))
        return fs_error_set(err, FS_ERR_GEOMETRY, "concat door %s-%s: the patch on %s spans no facet plane", p->b[a].name,
                            p->b[b].name, p->b[b].name);
    if (index) *index = p->nd;
    p->nd++;
    return FS_OK;
}

int fs_concat_problem_m(const fs_concat_problem *p) { return p->m; }
int fs_concat_problem_nbodies(const fs_concat_problem *p) { return p->nb; }
int fs_concat_problem_ndoors(const fs_concat_problem *p) { return p->nd; }
const char *fs_concat_body_name(const fs_concat_problem *p, int body)
{
    return body >= 0 && body < p->nb ? p->b[body].name : "";
}
int fs_concat_body_verts(const fs_concat_problem *p, int body, const double **verts)
{
    if (body < 0 || body >= p->nb) return 0;
    /* stored as [nv][3]; expose that layout (stride 3) */
    *verts = &p->b[body].v[0][0];
    return p->b[body].nv;
}
bool fs_concat_door_info(const fs_concat_problem *p, int door, int *a, int *b, bool *replaced)
{
    if (door < 0 || door >= p->nd) return false;
    if (a) *a = p->d[door].a;
    if (b) *b = p->d[door].b;
    if (replaced) *replaced = p->d[door].replaced;
    return true;
}

const char *fs_concat_outcome_name(fs_concat_outcome s)
{
    switch (s) {
    case FS_CONCAT_OK: return "ok";
    case FS_CONCAT_IMPOSSIBLE: return "impossible";
    case FS_CONCAT_FAILED: return "failed";
    }
    return "?";
}
