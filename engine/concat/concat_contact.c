/* concat_contact.c - the solver context of one dimension, the links, and the contact set of the
 * thickened bodies (Section 5.4) with the cost they make together. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "concat_solver.h"

fs_vec cc_pad(int m, const double *x, const double *c)
{
    fs_vec v = fs_vzero();
    for (int k = 0; k < m; k++) v.v[k] = x[k] - (c ? c[k] : 0);
    return v;
}

void cc_solver_free(cc_solver *c)
{
    free(c->links);
    free(c->neighbours);
    free(c->touch_of);
    free(c->touch_cuts);
    free(c->cut_world);
    free(c->local_verts);
    free(c->world_verts);
    free(c->shrunk_verts);
    free(c->contacts);
    free(c->normal);
    free(c->gradient);
    free(c->step);
    free(c->hist_dist);
    free(c->hist_pen);
    free(c->written);
    free(c->jac_a);
    cc_env_free(&c->envelope);
    memset(c, 0, sizeof *c);
}

/* false: out of memory (c is then safe to free) */
bool cc_solver_init(cc_solver *c, const fs_concat_problem *p, int n, const cc_params *par)
{
    memset(c, 0, sizeof *c);
    c->problem = p;
    c->m = p->m;
    c->n = n;
    c->nbodies = p->nb;
    c->par = *par;
    c->contacts_on = true;
    c->nrot = 0;
    for (int a = 0; a < c->m; a++)
        for (int b = a + 1; b < n; b++) {
            c->rot_a[c->nrot] = a;
            c->rot_b[c->nrot] = b;
            c->nrot++;
        }
    c->nparams = n + c->nrot;
    int nb = c->nbodies;
    int nl = 0;
    for (int d = 0; d < p->nd; d++)
        if (!p->d[d].replaced) nl += p->d[d].np;
    c->links = calloc((size_t)nl + 1, sizeof(cc_link));
    c->neighbours = calloc((size_t)(nb * nb), 1);
    c->local_verts = calloc((size_t)nb * FS_CONCAT_MAX_VERTS, sizeof(fs_vec));
    c->world_verts = calloc((size_t)nb * FS_CONCAT_MAX_VERTS, sizeof(fs_vec));
    c->shrunk_verts = calloc((size_t)nb * FS_CONCAT_MAX_VERTS, sizeof(fs_vec));
    size_t N = (size_t)nb * (size_t)c->nparams;
    c->normal = calloc(N * N, sizeof(double));
    c->gradient = calloc(N, sizeof(double));
    c->step = calloc(N, sizeof(double));
    c->written = calloc((size_t)(nb * nb), 1);
    c->jac_a = calloc(3 * FS_NMAX, sizeof *c->jac_a);
    if (!c->links || !c->neighbours || !c->local_verts || !c->world_verts || !c->shrunk_verts || !c->normal || !c->gradient ||
        !c->step || !c->written || !c->jac_a)
        return false;
    c->jac_b = c->jac_a + FS_NMAX;
    c->jac_tmp = c->jac_b + FS_NMAX;
    if (!cc_env_init(&c->envelope, nb, c->nparams)) return false;
    for (int d = 0; d < p->nd; d++) {
        const cc_door *dd = &p->d[d];
        if (dd->replaced) continue;
        for (int k = 0; k < dd->np; k++) {
            cc_link *l = &c->links[c->nlinks++];
            l->a = dd->a;
            l->b = dd->b;
            l->door = d;
            l->ra = cc_pad(c->m, dd->pa[k], p->b[dd->a].c);
            l->rb = cc_pad(c->m, dd->pb[k], p->b[dd->b].c);
        }
        c->neighbours[dd->a * nb + dd->b] = c->neighbours[dd->b * nb + dd->a] = 1;
    }
    for (int i = 0; i < nb; i++)
        for (int k = 0; k < p->b[i].nv; k++) c->local_verts[i * FS_CONCAT_MAX_VERTS + k] = cc_pad(c->m, p->b[i].v[k], p->b[i].c);
    /* bodies that meet by construction but share no door: each is also kept cut clear of the
     * shared points, and the cut part must stay clear of the other whole body */
    cc_touch *t = cc_touch_create(p);
    if (!t) return false;
    c->touch_of = malloc(sizeof(int) * (size_t)(nb * nb));
    c->cut_world = calloc(2 * FS_CONCAT_MAX_VERTS, sizeof(fs_vec));
    if (!c->touch_of || !c->cut_world) {
        cc_touch_destroy(t);
        return false;
    }
    for (int k = 0; k < nb * nb; k++) c->touch_of[k] = -1;
    for (int i = 0; i < nb; i++)
        for (int j = i + 1; j < nb; j++) {
            if (!cc_touch_pair(t, i, j) || c->neighbours[i * nb + j]) continue;
            cc_touch_cut *grown = realloc(c->touch_cuts, sizeof(cc_touch_cut) * (size_t)(c->ntouch + 1));
            if (!grown) {
                cc_touch_destroy(t);
                return false;
            }
            c->touch_cuts = grown;
            cc_touch_cut *q = &c->touch_cuts[c->ntouch];
            double shared[FS_CONCAT_MAX_VERTS][3], cut[FS_CONCAT_MAX_VERTS][3];
            int ns = cc_touch_shared(t, i, j, shared, FS_CONCAT_MAX_VERTS);
            q->count_i = cc_clip_shared(c->m, &p->b[i], ns, (const double(*)[3])shared, CC_TOUCH_CLEAR, cut, FS_CONCAT_MAX_VERTS);
            for (int k = 0; k < q->count_i; k++) q->verts_i[k] = cc_pad(c->m, cut[k], p->b[i].c);
            ns = cc_touch_shared(t, j, i, shared, FS_CONCAT_MAX_VERTS);
            q->count_j = cc_clip_shared(c->m, &p->b[j], ns, (const double(*)[3])shared, CC_TOUCH_CLEAR, cut, FS_CONCAT_MAX_VERTS);
            for (int k = 0; k < q->count_j; k++) q->verts_j[k] = cc_pad(c->m, cut[k], p->b[j].c);
            c->touch_of[i * nb + j] = c->touch_of[j * nb + i] = c->ntouch++;
        }
    cc_touch_destroy(t);
    return true;
}

static void pose_verts(cc_solver *c, const cc_pose *ps)
{
    int n = c->n;
    for (int i = 0; i < c->nbodies; i++)
        for (int k = 0; k < c->problem->b[i].nv; k++) {
            fs_vec q = fs_mvmul(n, n, &ps[i].R, c->local_verts[i * FS_CONCAT_MAX_VERTS + k]);
            c->world_verts[i * FS_CONCAT_MAX_VERTS + k] = fs_vadd(n, ps[i].p, q);
            c->shrunk_verts[i * FS_CONCAT_MAX_VERTS + k] = fs_vmad(n, ps[i].p, q, 1 - CC_NEIGHBOUR_SHRINK);
        }
}

fs_vec cc_link_residual(const cc_solver *c, const cc_pose *ps, const cc_link *l)
{
    int n = c->n;
    fs_vec wa = fs_vadd(n, ps[l->a].p, fs_mvmul(n, n, &ps[l->a].R, l->ra));
    fs_vec wb = fs_vadd(n, ps[l->b].p, fs_mvmul(n, n, &ps[l->b].R, l->rb));
    return fs_vsub(n, wa, wb);
}

/* Is conv(A) apart from conv(B) by more than h along one of the directions (either sign)? */
static bool cc_gap_exceeds(int n, int na, const fs_vec *A, int nb, const fs_vec *B, int nd, const fs_vec *dirs, double h)
{
    for (int k = 0; k < nd; k++) {
        const fs_vec *e = &dirs[k];
        double el = 0, amin = INFINITY, amax = -INFINITY, bmin = INFINITY, bmax = -INFINITY;
        for (int r = 0; r < n; r++) el += e->v[r] * e->v[r];
        if (el < 1e-24) continue;
        for (int q = 0; q < na; q++) {
            double t = 0;
            for (int r = 0; r < n; r++) t += A[q].v[r] * e->v[r];
            amin = fmin(amin, t);
            amax = fmax(amax, t);
        }
        for (int q = 0; q < nb; q++) {
            double t = 0;
            for (int r = 0; r < n; r++) t += B[q].v[r] * e->v[r];
            bmin = fmin(bmin, t);
            bmax = fmax(bmax, t);
        }
        double gap = fmax(bmin - amax, amin - bmax) / sqrt(el);
        if (gap > h * (1 + 1e-9)) return true;
    }
    return false;
}

/* Contacts of the bodies thickened by h (Section 5.4): the ball-swept extrusion makes the signed
 * distance of the thick bodies phi + h, so "penetrating" means closer than h. Neighbours use the
 * shrunk copies so that the shared facet does not count (folding flat is caught by the hinge
 * angle, fs_concat_measure). Bodies the gluing makes meet without a door (a shared corner
 * edge, concat_touch.c) are each cut clear of the shared points and the cut part must clear the
 * other whole body: the forced contact is accepted, any other contact is not. A contact that
 * cannot be stored sets out_of_memory and ends the search: a cost without it would be wrong. */
bool cc_find_contacts(cc_solver *c, const cc_pose *ps, double *max_pen, double *sum_pen)
{
    int n = c->n, nb = c->nbodies;
    double h = c->par.thickness;
    pose_verts(c, ps);
    c->ncontacts = 0;
    double mp = 0, sp = 0;
    for (int i = 0; i < nb; i++)
        for (int j = i + 1; j < nb; j++) {
            const cc_body *bi = &c->problem->b[i], *bj = &c->problem->b[j];
            /* bounding spheres first (inline: called for every pair at every trial point) */
            double d2 = 0, rr = bi->radius + bj->radius + h;
            for (int k = 0; k < n; k++) {
                double t = ps[i].p.v[k] - ps[j].p.v[k];
                d2 += t * t;
            }
            if (d2 > rr * rr) continue;
            bool neighbours = c->neighbours[i * nb + j];
            const fs_vec *A = (neighbours ? c->shrunk_verts : c->world_verts) + i * FS_CONCAT_MAX_VERTS;
            const fs_vec *B = (neighbours ? c->shrunk_verts : c->world_verts) + j * FS_CONCAT_MAX_VERTS;
            fs_vec u, wa, wb;
            double phi;
            /* overlap directions: both bodies' frame axes (a box's facet normals and the normal
             * directions) and the line between their centroids */
            fs_vec dirs[2 * FS_NMAX + 1];
            int nd = 0;
            for (int k = 0; k < n; k++) {
                for (int r = 0; r < n; r++) {
                    dirs[nd].v[r] = ps[i].R.m[r][k];
                    dirs[nd + 1].v[r] = ps[j].R.m[r][k];
                }
                for (int r = n; r < FS_NMAX; r++) dirs[nd].v[r] = dirs[nd + 1].v[r] = 0;
                nd += 2;
            }
            dirs[nd++] = fs_vsub(n, ps[i].p, ps[j].p);
            /* separated by more than h along one of them: no contact, and no GJK (most pairs
             * that pass the sphere test; exact, so the contact set is the same) */
            if (cc_gap_exceeds(n, bi->nv, A, bj->nv, B, nd, dirs, h)) continue;
            int t = c->touch_of[i * nb + j];
            if (t >= 0) {
                /* i cut clear of the shared points against all of j, and the other way round */
                const cc_touch_cut *q = &c->touch_cuts[t];
                fs_vec *Ci = c->cut_world, *Cj = c->cut_world + FS_CONCAT_MAX_VERTS;
                for (int k = 0; k < q->count_i; k++) Ci[k] = fs_vadd(n, ps[i].p, fs_mvmul(n, n, &ps[i].R, q->verts_i[k]));
                for (int k = 0; k < q->count_j; k++) Cj[k] = fs_vadd(n, ps[j].p, fs_mvmul(n, n, &ps[j].R, q->verts_j[k]));
                phi = -INFINITY;
                if (q->count_i) phi = cc_contact_dist(n, q->count_i, Ci, bj->nv, B, nd, dirs, &u, &wa, &wb);
                if (q->count_j) {
                    fs_vec u2, wa2, wb2;
                    double phi2 = cc_contact_dist(n, bi->nv, A, q->count_j, Cj, nd, dirs, &u2, &wa2, &wb2);
                    if (phi2 > phi) {
                        phi = phi2;
                        u = u2;
                        wa = wa2;
                        wb = wb2;
                    }
                }
                phi += h;
            } else
                phi = cc_contact_dist(n, bi->nv, A, bj->nv, B, nd, dirs, &u, &wa, &wb) + h;
            if (phi <= 0) continue;
            mp = fmax(mp, phi);
            sp += phi;
            if (c->ncontacts == c->cap_contacts) {
                int cap = c->cap_contacts ? 2 * c->cap_contacts : 64;
                cc_contact *grown = realloc(c->contacts, sizeof(cc_contact) * (size_t)cap);
                if (!grown) {
                    c->out_of_memory = true;
                    return false;
                }
                c->contacts = grown;
                c->cap_contacts = cap;
            }
            cc_contact *ct = &c->contacts[c->ncontacts++];
            ct->body_i = i;
            ct->body_j = j;
            ct->depth = phi;
            ct->dir = u;
            ct->offset_i = fs_vsub(n, wa, ps[i].p);
            ct->offset_j = fs_vsub(n, wb, ps[j].p);
        }
    if (max_pen) *max_pen = mp;
    if (sum_pen) *sum_pen = sp;
    return true;
}

double cc_eval_cost(cc_solver *c, const cc_pose *ps, double *max_link, double *max_pen)
{
    double e = 0, ml = 0;
    for (int k = 0; k < c->nlinks; k++) {
        fs_vec r = cc_link_residual(c, ps, &c->links[k]);
        double d2 = fs_vdot(c->n, r, r);
        e += 0.5 * d2;
        ml = fmax(ml, sqrt(d2));
    }
    double mp = 0;
    if (c->contacts_on) {
        cc_find_contacts(c, ps, &mp, NULL);
        for (int k = 0; k < c->ncontacts; k++) e += 0.5 * c->par.contact_weight * c->contacts[k].depth * c->contacts[k].depth;
    }
    if (max_link) *max_link = ml;
    if (max_pen) *max_pen = mp;
    return e;
}
