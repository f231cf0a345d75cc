/* concat_solve.c - finding the poses (paper Section 5), the driver: the links between corresponding
 * door-patch vertices are closed by one attempt at a time (concat_attempt.c) in n = m+1, m+2, ...
 * with random restarts before a joint polytope (5.2, concat_joint.c) is made, because Section 7.4
 * reports that joints are often created needlessly; before the first joint the links alone are
 * minimised, to tell an impossible gluing (Fig. 20b) from a hard one. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "concat_solver.h"

static double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

static double cpu_now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

static int cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

void fs_concat_result_free(fs_concat_result *r)
{
    if (!r) return;
    free(r->origin);
    free(r->frame);
    free(r->joints);
    free(r->hist_dist);
    free(r->hist_pen);
    memset(r, 0, sizeof *r);
}

/* The median body diameter: the length the relative tolerances refer to. */
static bool problem_scale(const fs_concat_problem *p, double *scale)
{
    double *d = malloc(sizeof(double) * (size_t)p->nb);
    if (!d) return false;
    for (int i = 0; i < p->nb; i++) d[i] = 2 * p->b[i].radius;
    qsort(d, (size_t)p->nb, sizeof(double), cmp_d);
    *scale = d[p->nb / 2];
    free(d);
    return true;
}

static fs_status fill_poses(const cc_solver *c, const cc_pose *ps, fs_concat_result *res, fs_error *err)
{
    int n = c->n;
    free(res->origin);
    free(res->frame);
    res->nbodies = c->nbodies;
    res->origin = malloc(sizeof(fs_vec) * (size_t)c->nbodies);
    res->frame = malloc(sizeof(fs_mat) * (size_t)c->nbodies);
    if (!res->origin || !res->frame) return fs_error_set(err, FS_ERR_NOMEM, "concat: out of memory for the result poses");
    for (int i = 0; i < c->nbodies; i++) {
        fs_vec cc = cc_pad(c->m, c->problem->b[i].c, NULL);
        res->origin[i] = fs_vsub(n, ps[i].p, fs_mvmul(n, n, &ps[i].R, cc));
        res->frame[i] = ps[i].R;
    }
    res->n = n;
    return FS_OK;
}

/* The state of one fs_concat_solve, so that each exit frees what is held in one place. */
typedef struct solve_run {
    fs_concat_problem *p;
    fs_concat_options opt;
    fs_concat_result *res;
    cc_params par;
    int n0, nmax, restarts, iters, max_joints;
    double t0, c0;
    cc_pose *best, *ps;
} solve_run;

static void run_times(solve_run *s)
{
    s->res->wall_s = now_s() - s->t0;
    s->res->cpu_s = cpu_now_s() - s->c0;
}

static fs_status run_nomem(solve_run *s, fs_error *err, const char *what)
{
    run_times(s);
    s->res->outcome = FS_CONCAT_FAILED;
    snprintf(s->res->message, sizeof s->res->message, "out of memory (%s)", what);
    return fs_error_set(err, FS_ERR_NOMEM, "concat: out of memory (%s)", what);
}

static cc_attempt_end run_attempt(solve_run *s, cc_solver *c, cc_pose *ps, int iters, double *cost, int *it)
{
    if (s->opt.method == FS_CONCAT_SIM) return cc_attempt_sim(c, ps, iters, cost, it);
    return cc_attempt_lm(c, ps, iters, cost, it);
}

/* One success in dimension n at poses s->ps: prune the joints (unless kept) and fill the result. */
static fs_status run_success(solve_run *s, cc_solver *c, int n, double ml, double mp, fs_error *err)
{
    fs_concat_result *res = s->res;
    int pruned = 0, nfin = n;
    res->n = n;
    if (res->njoints > 0 && !s->opt.keep_joints) {
        cc_solver_free(c);
        fs_status st = cc_prune_joints(s->p, &s->ps, n, s->nmax, &s->par, s->restarts, s->opt.seed, &s->opt, res, &pruned, err);
        if (st != FS_OK) {
            run_times(s);
            res->outcome = FS_CONCAT_FAILED;
            return st;
        }
        nfin = res->n;
        if (!cc_solver_init(c, s->p, nfin, &s->par)) return run_nomem(s, err, "solver context");
        cc_eval_cost(c, s->ps, &ml, &mp);
        if (c->out_of_memory) return run_nomem(s, err, "contacts");
    }
    fs_status st = fill_poses(c, s->ps, res, err);
    if (st != FS_OK) {
        run_times(s);
        res->outcome = FS_CONCAT_FAILED;
        return st;
    }
    res->max_link = ml;
    res->max_pen = mp;
    res->outcome = FS_CONCAT_OK;
    snprintf(res->message, sizeof res->message, "concatenated in %dD with %d joint(s) after %d attempt(s)%s",
             nfin, res->njoints, res->attempts, pruned ? " (unneeded joints removed)" : "");
    run_times(s);
    return FS_OK;
}

/* No success in n0..nmax: can the links close at all (Fig. 20b)? Minimise the link energy alone in
 * the largest dimension; *best_link: the smallest largest link found. */
static fs_status run_consistency(solve_run *s, double *best_link, fs_error *err)
{
    cc_solver c;
    double bl = INFINITY;
    if (!cc_solver_init(&c, s->p, s->nmax, &s->par)) {
        cc_solver_free(&c);
        return run_nomem(s, err, "solver context");
    }
    c.contacts_on = false;
    for (int r = 0; r < s->restarts * CC_CONSISTENCY_ATTEMPTS_PER_RESTART; r++) {
        uint64_t rs = s->opt.seed ^ (0xABCDEF12345ULL + (uint64_t)r * 977);
        cc_random_poses(&c, &rs, s->ps);
        double cost = 0.0;
        int it = 0;
        if (cc_attempt_lm(&c, s->ps, CC_CONSISTENCY_ITERS, &cost, &it) == CC_ATTEMPT_NOMEM) {
            cc_solver_free(&c);
            return run_nomem(s, err, "consistency check");
        }
        double ml;
        cc_eval_cost(&c, s->ps, &ml, NULL);
        bl = fmin(bl, ml);
        if (ml <= s->par.link_tol) break;
    }
    cc_solver_free(&c);
    *best_link = bl;
    return FS_OK;
}

/* Every dimension and restart of round jr (jr joints so far). *done: the solve ended (success or
 * error); else *best_n and s->best hold the lowest-cost attempt. */
static fs_status run_round(solve_run *s, int jr, bool *done, int *best_n, fs_error *err)
{
    fs_concat_result *res = s->res;
    double best_cost = INFINITY;
    *best_n = s->n0;
    *done = false;
    for (int n = s->n0; n <= s->nmax; n++) {
        cc_solver c;
        if (!cc_solver_init(&c, s->p, n, &s->par)) {
            cc_solver_free(&c);
            *done = true;
            return run_nomem(s, err, "solver context");
        }
        res->dims_tried++;
        /* r = -2: from the door graph's layout, r = -1: from the hinged development (extra
         * attempts, so that the random restarts keep their seeds); r >= 0: from random poses */
        for (int r = -2; r < s->restarts; r++) {
            int rk = r == -2 ? -1 : r; /* the layout's jitter keeps the seed it had as attempt -1 */
            uint64_t rs = s->opt.seed ^ (0x1000193ULL * (uint64_t)(n * 131 + rk * 7 + jr * 100003 + 1));
            cc_rng_next(&rs);
            if (r == -2) {
                if (!cc_layout_poses(&c, &rs, s->ps)) continue;
            } else if (r == -1) {
                if (!cc_hinge_poses(&c, s->ps)) continue;
            } else cc_random_poses(&c, &rs, s->ps);
            c.record = s->opt.record_history;
            c.nhist = 0;
            double cost = 0.0;
            int it = 0;
            cc_attempt_end end = run_attempt(s, &c, s->ps, s->iters, &cost, &it);
            res->attempts++;
            res->iterations += it;
            double ml = 0, mp = 0;
            c.contacts_on = true;
            if (end != CC_ATTEMPT_NOMEM) cc_eval_cost(&c, s->ps, &ml, &mp);
            if (end == CC_ATTEMPT_NOMEM || c.out_of_memory) {
                cc_solver_free(&c);
                *done = true;
                return run_nomem(s, err, "attempt");
            }
            bool ok = end == CC_ATTEMPT_CONVERGED;
            cc_log(&s->opt, "n=%d attempt %d%s: %s after %d iterations, largest link %.3g, penetration %.3g",
                   n, r + 3, r == -2 ? " (layout)" : r == -1 ? " (hinged)"
                                                             : "",
                   ok ? "concatenated" : "not concatenated", it, ml, mp);
            if (s->opt.record_history) {
                free(res->hist_dist);
                free(res->hist_pen);
                res->hist_dist = c.hist_dist;
                res->hist_pen = c.hist_pen;
                res->nhist = c.nhist;
                c.hist_dist = c.hist_pen = NULL;
                c.cap_hist = 0;
            }
            if (ok) {
                *done = true;
                fs_status st = run_success(s, &c, n, ml, mp, err);
                cc_solver_free(&c);
                return st;
            }
            if (cost < best_cost) {
                best_cost = cost;
                *best_n = n;
                memcpy(s->best, s->ps, sizeof(cc_pose) * (size_t)s->p->nb);
            }
        }
        cc_solver_free(&c);
    }
    return FS_OK;
}

/* Make the joint of round jr for the door whose links stayed longest in the best attempt (one at a
 * time, so as few joints as possible are made). *none: every door has one already. */
static fs_status run_add_joint(solve_run *s, int best_n, bool *none, fs_error *err)
{
    fs_concat_problem *p = s->p;
    fs_concat_result *res = s->res;
    cc_solver c;
    *none = false;
    if (!cc_solver_init(&c, p, best_n, &s->par)) {
        cc_solver_free(&c);
        return run_nomem(s, err, "solver context");
    }
    double ml, mp, wl, mean;
    cc_eval_cost(&c, s->best, &ml, &mp);
    if (c.out_of_memory) {
        cc_solver_free(&c);
        return run_nomem(s, err, "contacts");
    }
    int worst = cc_worst_door(&c, s->best, &wl, &mean);
    cc_solver_free(&c);
    if (worst < 0) {
        *none = true;
        res->outcome = FS_CONCAT_FAILED;
        snprintf(res->message, sizeof res->message,
                 "not concatenated in %dD..%dD: every door already has a joint (%d joint(s)); best attempt left penetration %.3g",
                 s->n0, s->nmax, res->njoints, mp);
        run_times(s);
        return FS_OK;
    }
    int a = p->d[worst].a, b = p->d[worst].b;
    double scale = s->par.scale;
    double t = mean;
    if (t < CC_JOINT_MIN_LENGTH * scale) t = CC_JOINT_MIN_LENGTH * scale;
    if (t > CC_JOINT_MAX_LENGTH * scale) t = CC_JOINT_MAX_LENGTH * scale;
    fs_concat_joint *nj = realloc(res->joints, sizeof(fs_concat_joint) * (size_t)(res->njoints + 1));
    if (!nj) return run_nomem(s, err, "joints");
    res->joints = nj;
    fs_concat_joint *J = &res->joints[res->njoints];
    memset(J, 0, sizeof *J);
    snprintf(J->name, sizeof J->name, "joint_%.24s_%.24s_%d", p->b[a].name, p->b[b].name, res->njoints);
    int jb;
    fs_status st = cc_make_joint(p, worst, t, J->name, &jb, err);
    if (st != FS_OK) {
        res->outcome = FS_CONCAT_FAILED;
        snprintf(res->message, sizeof res->message, "could not build a joint: %.400s", err ? err->msg : fs_status_name(st));
        run_times(s);
        return st;
    }
    J->door = worst;
    J->a = a;
    J->b = b;
    J->body = jb;
    J->thickness = t;
    J->door_a = p->nd - 2;
    J->door_b = p->nd - 1;
    snprintf(J->reason, sizeof J->reason,
             "%.40s-%.40s not concatenated in %dD..%dD (%d restarts each): best attempt (%dD) left links up to %.3g, penetration %.3g",
             p->b[a].name, p->b[b].name, s->n0, s->nmax, s->restarts, best_n, wl, mp);
    res->njoints++;
    cc_log(&s->opt, "joint %s (thickness %.3g): %s", J->name, t, J->reason);
    return FS_OK;
}

static fs_status solve_rounds(solve_run *s, fs_error *err)
{
    fs_concat_problem *p = s->p;
    fs_concat_result *res = s->res;
    for (int jr = 0;; jr++) {
        free(s->best);
        free(s->ps);
        s->best = malloc(sizeof(cc_pose) * (size_t)p->nb);
        s->ps = malloc(sizeof(cc_pose) * (size_t)p->nb);
        if (!s->best || !s->ps) return run_nomem(s, err, "poses");
        bool done;
        int best_n;
        fs_status st = run_round(s, jr, &done, &best_n, err);
        if (done || st != FS_OK) return st;
        if (jr == 0 && !s->opt.skip_consistency_check) {
            double bl = INFINITY;
            if ((st = run_consistency(s, &bl, err)) != FS_OK) return st;
            if (bl > s->par.link_tol) {
                res->outcome = FS_CONCAT_IMPOSSIBLE;
                snprintf(res->message, sizeof res->message,
                         "impossible: even ignoring collisions the links cannot be closed in %dD (best largest link %.4g, tolerance %.2g): "
                         "the door correspondences are metrically inconsistent (e.g. a closed chain whose lengths violate the triangle inequality); "
                         "a joint would change the manifold, so none was made",
                         s->nmax, bl, s->par.link_tol);
                run_times(s);
                return FS_OK;
            }
        }
        if (jr >= s->max_joints) {
            res->outcome = FS_CONCAT_FAILED;
            snprintf(res->message, sizeof res->message, "not concatenated in %dD..%dD with %d joint(s) (joint limit %d)",
                     s->n0, s->nmax, res->njoints, s->max_joints);
            run_times(s);
            return FS_OK;
        }
        bool none;
        if ((st = run_add_joint(s, best_n, &none, err)) != FS_OK || none) return st;
    }
}

fs_status fs_concat_solve(fs_concat_problem *p, const fs_concat_options *opt_in, fs_concat_result *res, fs_error *err)
{
    memset(res, 0, sizeof *res);
    solve_run s = { .p = p, .opt = opt_in ? *opt_in : (fs_concat_options){ 0 }, .res = res };
    s.t0 = now_s();
    s.c0 = cpu_now_s();
    res->outcome = FS_CONCAT_FAILED;
    if (!p || p->nb < 1) {
        snprintf(res->message, sizeof res->message, "empty problem");
        return fs_error_set(err, FS_ERR_VALUE, "concat: empty problem (expected at least one body)");
    }
    int m = p->m;
    s.n0 = s.opt.dim_start ? s.opt.dim_start : m + 1;
    s.nmax = s.opt.dim_max ? s.opt.dim_max : m + 2; /* the paper never needed more than m + 2 but for Fig. 20a */
    if (s.nmax > FS_NMAX) s.nmax = FS_NMAX;
    if (s.n0 <= m || s.n0 > s.nmax) {
        snprintf(res->message, sizeof res->message, "bad dimension range %d..%d for m = %d", s.n0, s.nmax, m);
        return fs_error_set(err, FS_ERR_VALUE, "concat: bad dimension range %d..%d for m = %d (expected m < start <= max <= %d)",
                            s.n0, s.nmax, m, FS_NMAX);
    }
    s.restarts = s.opt.restarts > 0 ? s.opt.restarts : CC_DEFAULT_RESTARTS;
    s.iters = s.opt.max_iters > 0 ? s.opt.max_iters : (s.opt.method == FS_CONCAT_SIM ? CC_DEFAULT_SIM_ROUNDS : CC_DEFAULT_LM_ITERS);
    s.max_joints = s.opt.max_joints < 0 ? 0 : (s.opt.max_joints ? s.opt.max_joints : CC_DEFAULT_MAX_JOINTS);
    {
        /* the dense normal equations at the largest n tried, with every joint the search may add:
         * refused before anything is allocated (FS_CONCAT_MAX_SYSTEM_BYTES, docs/hardening.md) */
        double unknowns = s.nmax + (double)m * s.nmax - m * (m + 1) / 2.0; /* translation + rotation planes */
        double N = ((double)p->nb + s.max_joints) * unknowns, bytes = N * N * sizeof(double);
        if (bytes > (double)FS_CONCAT_MAX_SYSTEM_BYTES) {
            snprintf(res->message, sizeof res->message, "too large to concatenate");
            return fs_error_set(err, FS_ERR_LIMIT, "concat: too large to concatenate: %d polytopes (and up to %d joints) "
                                                   "in R^%d need a %.0f x %.0f system of %.0f MiB, over FS_CONCAT_MAX_SYSTEM_BYTES (%zu MiB)",
                                p->nb, s.max_joints, s.nmax, N, N, bytes / 1048576.0, FS_CONCAT_MAX_SYSTEM_BYTES >> 20);
        }
    }
    double scale;
    if (!problem_scale(p, &scale)) return run_nomem(&s, err, "scale");
    s.par.scale = scale;
    s.par.thickness = (s.opt.thickness > 0 ? s.opt.thickness : CC_DEFAULT_THICKNESS) * scale;
    s.par.link_tol = (s.opt.link_tol > 0 ? s.opt.link_tol : CC_DEFAULT_LINK_TOL) * scale;
    s.par.pen_tol = (s.opt.pen_tol > 0 ? s.opt.pen_tol : CC_DEFAULT_PEN_TOL) * s.par.thickness;
    s.par.contact_weight = s.opt.contact_weight > 0 ? s.opt.contact_weight : CC_DEFAULT_CONTACT_WEIGHT;
    res->scale = scale;
    char proof[480] = "";
    cc_touch *tt = cc_touch_create(p);
    if (!tt) return run_nomem(&s, err, "touch classes");
    if (cc_touch_conflict(tt)) snprintf(proof, sizeof proof, "%.470s", cc_touch_conflict(tt));
    cc_touch_destroy(tt);
    if (proof[0]) {
        /* a proof, not a numerical failure: no restarts, dimensions or joints (a joint would change
         * the manifold's metric; Section 5.2 makes them for collisions only) */
        res->outcome = FS_CONCAT_IMPOSSIBLE;
        snprintf(res->message, sizeof res->message, "impossible: %s", proof);
        run_times(&s);
        return FS_OK;
    }
    fs_status st = solve_rounds(&s, err);
    free(s.best);
    free(s.ps);
    return st;
}

fs_status fs_concat_measure(const fs_concat_problem *p, int n, const fs_vec *origin, const fs_mat *frame,
                            double thickness, double *max_link, double *max_pen, double *min_hinge_deg, fs_error *err)
{
    cc_solver c;
    double ml = 0, mp = 0, mh = 180;
    cc_params par = { .scale = 1, .thickness = thickness, .link_tol = 0, .pen_tol = CC_DEFAULT_PEN_TOL * thickness, .contact_weight = CC_DEFAULT_CONTACT_WEIGHT };
    cc_pose *ps = NULL;
    if (!cc_solver_init(&c, p, n, &par) || !(ps = malloc(sizeof(cc_pose) * (size_t)p->nb))) {
        cc_solver_free(&c);
        return fs_error_set(err, FS_ERR_NOMEM, "concat measure: out of memory");
    }
    for (int i = 0; i < p->nb; i++) {
        ps[i].R = frame[i];
        ps[i].p = fs_vadd(n, origin[i], fs_mvmul(n, n, &frame[i], cc_pad(p->m, p->b[i].c, NULL)));
    }
    cc_eval_cost(&c, ps, &ml, &mp);
    bool oom = c.out_of_memory;
    /* hinge angle at each door: between the inward directions of a and b at the patch */
    for (int d = 0; d < p->nd; d++) {
        const cc_door *dd = &p->d[d];
        if (dd->replaced || dd->a == dd->b) continue;
        fs_vec ia = fs_mvmul(n, n, &ps[dd->a].R, cc_pad(p->m, dd->na, NULL));
        fs_vec ib = fs_mvmul(n, n, &ps[dd->b].R, cc_pad(p->m, dd->nb, NULL));
        double cs = -fs_vdot(n, ia, ib); /* flat continuation: na = -nb in R^n -> 180 deg */
        double ang = 180 - acos(fmax(-1, fmin(1, cs))) * 180 / 3.141592653589793;
        mh = fmin(mh, ang);
    }
    free(ps);
    cc_solver_free(&c);
    if (oom) return fs_error_set(err, FS_ERR_NOMEM, "concat measure: out of memory for the contact set");
    if (max_link) *max_link = ml;
    if (max_pen) *max_pen = mp;
    if (min_hinge_deg) *min_hinge_deg = mh;
    return FS_OK;
}
