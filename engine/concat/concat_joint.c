/* concat_joint.c - joint polytopes (paper Section 5.2): which door gets one, how it is built, and
 * pruning the joints that are not needed after all (Section 7.4: joints are often made that are
 * not needed). */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "concat_solver.h"

void cc_log(const fs_concat_options *o, const char *fmt, ...)
{
    if (!o->log) return;
    char buf[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    o->log(o->log_user, buf);
}

/* A joint's own doors get no second joint: that would only pile joints up (Section 7.4). */
int cc_worst_door(const cc_solver *c, const cc_pose *best, double *max_len, double *mean_len)
{
    const fs_concat_problem *p = c->problem;
    int worst = -1;
    double wl = -1, wsum = 0;
    int wcnt = 0;
    for (int d = 0; d < p->nd; d++) {
        if (p->d[d].replaced || p->d[d].joint_of >= 0) continue;
        double dl = 0, s = 0;
        int cnt = 0;
        for (int k = 0; k < c->nlinks; k++)
            if (c->links[k].door == d) {
                double l = fs_vnorm(c->n, cc_link_residual(c, best, &c->links[k]));
                dl = fmax(dl, l);
                s += l;
                cnt++;
            }
        if (dl > wl) {
            wl = dl;
            worst = d;
            wsum = s;
            wcnt = cnt;
        }
    }
    *max_len = wl;
    *mean_len = wcnt ? wsum / wcnt : 0;
    return worst;
}

/* A joint polytope (5.2): the door patch extruded along the outward normal of a by `t`; its
 * bottom is glued to a's patch and its top to b's patch with the original correspondence, so
 * the composite gluing a -> joint -> b is the original one plus a corridor of length t. */
fs_status cc_make_joint(fs_concat_problem *p, int door, double t, const char *name, int *body, fs_error *err)
{
    cc_door d = p->d[door];
    int m = p->m, np = d.np;
    double e[2][3] = { { 0 } };
    if (m >= 2) {
        double l = 0;
        int k1 = 1;
        for (int k = 0; k < 3; k++) {
            e[0][k] = d.pa[k1][k] - d.pa[0][k];
            l += e[0][k] * e[0][k];
        }
        l = sqrt(l);
        for (int k = 0; k < 3; k++) e[0][k] /= l;
        if (m == 3) {
            const double *nn = d.na;
            e[1][0] = nn[1] * e[0][2] - nn[2] * e[0][1];
            e[1][1] = nn[2] * e[0][0] - nn[0] * e[0][2];
            e[1][2] = nn[0] * e[0][1] - nn[1] * e[0][0];
        }
    }
    double v[2 * FS_CONCAT_MAX_PATCH * 3], bot[FS_CONCAT_MAX_PATCH * 3], top[FS_CONCAT_MAX_PATCH * 3];
    double pa[FS_CONCAT_MAX_PATCH * 3], pb[FS_CONCAT_MAX_PATCH * 3];
    for (int k = 0; k < np; k++) {
        double y[3] = { 0 };
        for (int q = 0; q < m - 1; q++)
            for (int r = 0; r < m; r++) y[q] += e[q][r] * (d.pa[k][r] - d.pa[0][r]);
        for (int q = 0; q < m; q++) {
            double yb = q < m - 1 ? y[q] : 0, yt = q < m - 1 ? y[q] : t;
            bot[k * m + q] = yb;
            top[k * m + q] = yt;
            v[k * m + q] = yb;
            v[(np + k) * m + q] = yt;
            pa[k * m + q] = d.pa[k][q];
            pb[k * m + q] = d.pb[k][q];
        }
    }
    int nv = 2 * np;
    if (m == 1) nv = 2;
    int jb, d1, d2;
    fs_status st = fs_concat_add_body(p, name, nv, v, &jb, err);
    if (st != FS_OK) return st;
    p->b[jb].is_joint = true;
    if ((st = fs_concat_add_door(p, jb, d.a, np, bot, pa, &d1, err)) != FS_OK) return st;
    if ((st = fs_concat_add_door(p, jb, d.b, np, top, pb, &d2, err)) != FS_OK) return st;
    p->d[d1].joint_of = p->d[d2].joint_of = door;
    p->d[d1].wfa = 0;
    p->d[d1].wfb = d.wfa; /* joint facet 0 = bottom, 1 = top */
    p->d[d2].wfa = 1;
    p->d[d2].wfb = d.wfb;
    p->d[door].replaced = true;
    *body = jb;
    return FS_OK;
}

/* ---- pruning ----
 * Joints are made one at a time from failed attempts, so an early one may be superfluous once a
 * later one exists. After a success each joint is taken out in turn (newest first) and the rest
 * re-solved, warm-started from the solution and then from a few random poses; a joint whose
 * removal still concatenates is dropped for good. */
static bool problem_copy(const fs_concat_problem *p, fs_concat_problem *q)
{
    *q = *p;
    q->b = malloc(sizeof(cc_body) * (size_t)(p->capb ? p->capb : 1));
    q->d = malloc(sizeof(cc_door) * (size_t)(p->capd ? p->capd : 1));
    if (!q->b || !q->d) {
        free(q->b);
        free(q->d);
        return false;
    }
    memcpy(q->b, p->b, sizeof(cc_body) * (size_t)p->nb);
    memcpy(q->d, p->d, sizeof(cc_door) * (size_t)p->nd);
    return true;
}

/* Take joint body jb and its two doors out of q; the door it replaced is restored. */
static bool remove_joint_body(fs_concat_problem *q, int jb, cc_pose *ps)
{
    int replaced = -1, w = 0;
    int *remap = malloc(sizeof(int) * (size_t)q->nd);
    if (!remap) return false;
    for (int d = 0; d < q->nd; d++) {
        if (q->d[d].a == jb || q->d[d].b == jb) {
            replaced = q->d[d].joint_of;
            remap[d] = -1;
            continue;
        }
        remap[d] = w;
        q->d[w++] = q->d[d];
    }
    q->nd = w;
    for (int d = 0; d < q->nd; d++) {
        cc_door *dd = &q->d[d];
        if (dd->a > jb) dd->a--;
        if (dd->b > jb) dd->b--;
        if (dd->joint_of >= 0) dd->joint_of = remap[dd->joint_of];
    }
    if (replaced >= 0 && remap[replaced] >= 0) q->d[remap[replaced]].replaced = false;
    memmove(&q->b[jb], &q->b[jb + 1], sizeof(cc_body) * (size_t)(q->nb - jb - 1));
    memmove(&ps[jb], &ps[jb + 1], sizeof(cc_pose) * (size_t)(q->nb - jb - 1));
    q->nb--;
    free(remap);
    return true;
}

/* The joints' bodies and doors in res after p changed: found again by name. */
static void relink_joints(const fs_concat_problem *p, fs_concat_result *res)
{
    for (int j = 0; j < res->njoints; j++) {
        fs_concat_joint *J = &res->joints[j];
        for (int i = 0; i < p->nb; i++)
            if (!strcmp(p->b[i].name, J->name)) J->body = i;
        int k = 0;
        for (int d = 0; d < p->nd; d++)
            if (p->d[d].a == J->body && p->d[d].joint_of >= 0) {
                if (k == 0) {
                    J->door_a = d;
                    J->door = p->d[d].joint_of;
                    J->a = p->d[J->door].a;
                    J->b = p->d[J->door].b;
                } else J->door_b = d;
                k++;
            }
    }
}

static fs_status nomem(fs_error *err, const char *what)
{
    return fs_error_set(err, FS_ERR_NOMEM, "concat: out of memory while pruning joints (%s)", what);
}

fs_status cc_prune_joints(fs_concat_problem *p, cc_pose **psp, int n, int nmax, const cc_params *par, int restarts,
                          uint64_t seed, const fs_concat_options *opt, fs_concat_result *res, int *pruned, fs_error *err)
{
    *pruned = 0;
    for (int j = res->njoints - 1; j >= 0; j--) {
        fs_concat_problem q;
        if (!problem_copy(p, &q)) return nomem(err, "problem copy");
        cc_pose *ps = malloc(sizeof(cc_pose) * (size_t)p->nb), *start = malloc(sizeof(cc_pose) * (size_t)p->nb);
        if (!ps || !start || (memcpy(start, *psp, sizeof(cc_pose) * (size_t)p->nb), !remove_joint_body(&q, res->joints[j].body, start))) {
            free(ps);
            free(start);
            free(q.b);
            free(q.d);
            return nomem(err, "poses");
        }
        bool ok = false;
        int tries = 0;
        /* Without the newest joint the problem is the one the round before it failed on, from
         * `restarts` random poses in every dimension: only the warm start is new. */
        bool newest = j == res->njoints - 1;
        for (int dim = n; dim <= (newest ? n : nmax) && !ok; dim++) {
            cc_solver c;
            if (!cc_solver_init(&c, &q, dim, par)) {
                cc_solver_free(&c);
                free(ps);
                free(start);
                free(q.b);
                free(q.d);
                return nomem(err, "solver context");
            }
            /* r = 0: warm start from the solution (its dimension only), then random poses */
            for (int r = dim == n ? 0 : 1; r <= (newest ? 0 : restarts) && !ok; r++, tries++) {
                if (r == 0) memcpy(ps, start, sizeof(cc_pose) * (size_t)q.nb);
                else {
                    uint64_t rs = seed ^ (0x5bd1e995ULL * (uint64_t)(dim * 31 + r + 7 * j + 1));
                    cc_rng_next(&rs);
                    cc_random_poses(&c, &rs, ps);
                }
                double cost = 0.0;
                int it = 0;
                c.record = opt->record_history;
                c.nhist = 0;
                cc_attempt_end end = cc_attempt_lm(&c, ps, CC_PRUNE_ITERS, &cost, &it);
                if (end == CC_ATTEMPT_NOMEM) {
                    cc_solver_free(&c);
                    free(ps);
                    free(start);
                    free(q.b);
                    free(q.d);
                    return nomem(err, "attempt");
                }
                ok = end == CC_ATTEMPT_CONVERGED;
                res->attempts++;
                res->iterations += it;
                if (ok) {
                    /* dimension may have risen: poses of this context are n = dim */
                    res->n = dim;
                    if (opt->record_history) { /* Fig. 15 of the attempt that is returned */
                        free(res->hist_dist);
                        free(res->hist_pen);
                        res->hist_dist = c.hist_dist;
                        res->hist_pen = c.hist_pen;
                        res->nhist = c.nhist;
                        c.hist_dist = c.hist_pen = NULL;
                        c.cap_hist = 0;
                    }
                }
            }
            cc_solver_free(&c);
        }
        cc_log(opt, "joint %s %s after %d trial(s) without it", res->joints[j].name,
               ok ? "not needed: removed" : "needed: kept", tries);
        if (ok) {
            free(p->b);
            free(p->d);
            *p = q;
            free(*psp);
            *psp = ps;
            memmove(&res->joints[j], &res->joints[j + 1], sizeof(fs_concat_joint) * (size_t)(res->njoints - j - 1));
            res->njoints--;
            relink_joints(p, res);
            (*pruned)++;
            n = res->n;
        } else {
            free(q.b);
            free(q.d);
            free(ps);
        }
        free(start);
    }
    return FS_OK;
}
