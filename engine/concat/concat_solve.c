/* concat_solve.c - finding the poses (paper Section 5): links between corresponding door-patch
 * vertices are closed either by Levenberg-Marquardt on the link energy plus a contact penalty (our
 * default), or by the paper's alternation of n-D rigid-body spring forces and collision resolution
 * (5.1). Both are tried in n = m+1, m+2, ... with random restarts before a joint polytope (5.2) is
 * made, because Section 7.4 reports that joints are often created needlessly. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "concat_internal.h"

#define SHRINK 0.05   /* neighbours are shrunk by 5% about their centroids: measured away from the shared facet */
#define CLEAR 0.02    /* bodies meeting by construction are cut 2% of their width clear of the shared points */

typedef struct tpair { int ni, nj; fs_vec vi[FS_CONCAT_MAX_VERTS], vj[FS_CONCAT_MAX_VERTS]; } tpair;

typedef struct contact { int i, j; double phi; fs_vec u, qa, qb; } contact;

typedef struct ctx {
    const fs_concat_problem *p;
    int m, n, nb, P, nrot;
    int rot_a[64], rot_b[64];
    double scale, h, link_tol, pen_tol, wc;
    bool contacts_on;
    cc_link *links; int nl;
    unsigned char *nbr;     /* share a door */
    int *tp_of; struct tpair *tp; int ntp;   /* pairs meeting by construction (concat_touch.c): the bodies cut clear of the shared points */
    fs_vec *wcut;           /* scratch: world vertices of cut bodies */
    fs_vec *loc;            /* nb * MAXV offsets from the centroid */
    fs_vec *wf, *ws;        /* world vertices, full and shrunk */
    contact *con; int ncon, capcon;
    double *H, *g, *dx;     /* normal equations (dense storage, body order; only graph blocks nonzero) */
    unsigned char *graph;   /* blocks of H written by the last build: doors and contacts */
    cc_env env;             /* the envelope solver (concat_sparse.c) */
    double (*Ja)[FS_NMAX * FS_NMAX], (*Jb)[FS_NMAX * FS_NMAX], (*Jz)[FS_NMAX * FS_NMAX];   /* Jacobian scratch, FS_NMAX rows each */
    /* history */
    bool rec; int nh, caph; double *hd, *hp;
} ctx;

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

static uint64_t rng_next(uint64_t *s)
{
    uint64_t z = (*s += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}
static double rng_uni(uint64_t *s) { return (double)(rng_next(s) >> 11) * (1.0 / 9007199254740992.0); }
static double rng_gauss(uint64_t *s)
{
    double u1 = rng_uni(s), u2 = rng_uni(s);
    if (u1 < 1e-300) u1 = 1e-300;
    return sqrt(-2 * log(u1)) * cos(6.283185307179586 * u2);
}

static fs_vec pad(int m, const double *x, const double *c)
{
    fs_vec v = fs_vzero();
    for (int k = 0; k < m; k++) v.v[k] = x[k] - (c ? c[k] : 0);
    return v;
}

/* ---- context ---- */
static void ctx_free(ctx *c)
{
    free(c->links); free(c->nbr); free(c->tp_of); free(c->tp); free(c->wcut); free(c->loc); free(c->wf); free(c->ws); free(c->con);
    free(c->H); free(c->g); free(c->dx); free(c->hd); free(c->hp); free(c->graph); free(c->Ja);
    cc_env_free(&c->env);
    memset(c, 0, sizeof *c);
}

static bool ctx_init(ctx *c, const fs_concat_problem *p, int n, double scale, double h, double link_tol)
{
    memset(c, 0, sizeof *c);
    c->p = p; c->m = p->m; c->n = n; c->nb = p->nb; c->scale = scale; c->h = h;
    c->link_tol = link_tol; c->pen_tol = 0.02 * h; c->wc = 100; c->contacts_on = true;
    c->nrot = 0;
    for (int a = 0; a < c->m; a++)
        for (int b = a + 1; b < n; b++) { c->rot_a[c->nrot] = a; c->rot_b[c->nrot] = b; c->nrot++; }
    c->P = n + c->nrot;
    int nl = 0;
    for (int d = 0; d < p->nd; d++) if (!p->d[d].replaced) nl += p->d[d].np;
    c->links = calloc((size_t)nl + 1, sizeof(cc_link));
    c->nbr = calloc((size_t)(c->nb * c->nb), 1);
    c->loc = calloc((size_t)c->nb * FS_CONCAT_MAX_VERTS, sizeof(fs_vec));
    c->wf = calloc((size_t)c->nb * FS_CONCAT_MAX_VERTS, sizeof(fs_vec));
    c->ws = calloc((size_t)c->nb * FS_CONCAT_MAX_VERTS, sizeof(fs_vec));
    size_t N = (size_t)c->nb * (size_t)c->P;
    c->H = calloc(N * N, sizeof(double));
    c->g = calloc(N, sizeof(double)); c->dx = calloc(N, sizeof(double));
    c->graph = calloc((size_t)(c->nb * c->nb), 1);
    c->Ja = calloc(3 * FS_NMAX, sizeof *c->Ja);
    if (!c->links || !c->nbr || !c->loc || !c->wf || !c->ws || !c->H || !c->g || !c->dx || !c->graph || !c->Ja) return false;
    c->Jb = c->Ja + FS_NMAX; c->Jz = c->Jb + FS_NMAX;
    if (!cc_env_init(&c->env, c->nb, c->P)) return false;
    for (int d = 0; d < p->nd; d++) {
        const cc_door *dd = &p->d[d];
        if (dd->replaced) continue;
        for (int k = 0; k < dd->np; k++) {
            cc_link *l = &c->links[c->nl++];
            l->a = dd->a; l->b = dd->b; l->door = d;
            l->ra = pad(c->m, dd->pa[k], p->b[dd->a].c);
            l->rb = pad(c->m, dd->pb[k], p->b[dd->b].c);
        }
        c->nbr[dd->a * c->nb + dd->b] = c->nbr[dd->b * c->nb + dd->a] = 1;
    }
    for (int i = 0; i < c->nb; i++)
        for (int k = 0; k < p->b[i].nv; k++) c->loc[i * FS_CONCAT_MAX_VERTS + k] = pad(c->m, p->b[i].v[k], p->b[i].c);
    /* bodies that meet by construction but share no door: each is also kept cut clear of the
     * shared points, and the cut part must stay clear of the other whole body */
    cc_touch *t = cc_touch_create(p);
    if (!t) return false;
    c->tp_of = malloc(sizeof(int) * (size_t)(c->nb * c->nb));
    c->wcut = calloc(2 * FS_CONCAT_MAX_VERTS, sizeof(fs_vec));
    if (!c->tp_of || !c->wcut) { cc_touch_destroy(t); return false; }
    for (int k = 0; k < c->nb * c->nb; k++) c->tp_of[k] = -1;
    for (int i = 0; i < c->nb; i++)
        for (int j = i + 1; j < c->nb; j++) {
            if (!cc_touch_pair(t, i, j) || c->nbr[i * c->nb + j]) continue;
            tpair *ntp = realloc(c->tp, sizeof(tpair) * (size_t)(c->ntp + 1));
            if (!ntp) { cc_touch_destroy(t); return false; }
            c->tp = ntp;
            tpair *q = &c->tp[c->ntp];
            double sh[FS_CONCAT_MAX_VERTS][3], cv[FS_CONCAT_MAX_VERTS][3];
            int ns = cc_touch_shared(t, i, j, sh, FS_CONCAT_MAX_VERTS);
            q->ni = cc_clip_shared(c->m, &p->b[i], ns, (const double (*)[3])sh, CLEAR, cv, FS_CONCAT_MAX_VERTS);
            for (int k = 0; k < q->ni; k++) q->vi[k] = pad(c->m, cv[k], p->b[i].c);
            ns = cc_touch_shared(t, j, i, sh, FS_CONCAT_MAX_VERTS);
            q->nj = cc_clip_shared(c->m, &p->b[j], ns, (const double (*)[3])sh, CLEAR, cv, FS_CONCAT_MAX_VERTS);
            for (int k = 0; k < q->nj; k++) q->vj[k] = pad(c->m, cv[k], p->b[j].c);
            c->tp_of[i * c->nb + j] = c->tp_of[j * c->nb + i] = c->ntp++;
        }
    cc_touch_destroy(t);
    return true;
}

static void world_verts(ctx *c, const cc_pose *ps)
{
    int n = c->n;
    for (int i = 0; i < c->nb; i++)
        for (int k = 0; k < c->p->b[i].nv; k++) {
            fs_vec q = fs_mvmul(n, n, &ps[i].R, c->loc[i * FS_CONCAT_MAX_VERTS + k]);
            c->wf[i * FS_CONCAT_MAX_VERTS + k] = fs_vadd(n, ps[i].p, q);
            c->ws[i * FS_CONCAT_MAX_VERTS + k] = fs_vmad(n, ps[i].p, q, 1 - SHRINK);
        }
}

static fs_vec link_res(const ctx *c, const cc_pose *ps, const cc_link *l)
{
    int n = c->n;
    fs_vec wa = fs_vadd(n, ps[l->a].p, fs_mvmul(n, n, &ps[l->a].R, l->ra));
    fs_vec wb = fs_vadd(n, ps[l->b].p, fs_mvmul(n, n, &ps[l->b].R, l->rb));
    return fs_vsub(n, wa, wb);
}

/* Contacts of the bodies thickened by h (Section 5.4): the ball-swept extrusion makes the signed
 * distance of the thick bodies phi + h, so "penetrating" means closer than h. Neighbours use the
 * shrunk copies so that the shared facet does not count (folding flat is caught by the hinge
 * angle, fs_concat_measure). Bodies the gluing makes meet without a door (a shared corner
 * edge, concat_touch.c) are each cut clear of the shared points and the cut part must clear the
 * other whole body: the forced contact is accepted, any other contact is not. */
static int find_contacts(ctx *c, const cc_pose *ps, double *max_pen, double *sum_pen)
{
    int n = c->n;
    world_verts(c, ps);
    c->ncon = 0;
    double mp = 0, sp = 0;
    for (int i = 0; i < c->nb; i++)
        for (int j = i + 1; j < c->nb; j++) {
            const cc_body *bi = &c->p->b[i], *bj = &c->p->b[j];
            /* bounding spheres first (inline: called for every pair at every trial point) */
            double d2 = 0, rr = bi->radius + bj->radius + c->h;
            for (int k = 0; k < n; k++) { double t = ps[i].p.v[k] - ps[j].p.v[k]; d2 += t * t; }
            if (d2 > rr * rr) continue;
            bool nb = c->nbr[i * c->nb + j];
            const fs_vec *A = (nb ? c->ws : c->wf) + i * FS_CONCAT_MAX_VERTS;
            const fs_vec *B = (nb ? c->ws : c->wf) + j * FS_CONCAT_MAX_VERTS;
            fs_vec u, wa, wb;
            double phi;
            int t = c->tp_of[i * c->nb + j];
            if (t >= 0) {
                /* i cut clear of the shared points against all of j, and the other way round */
                const tpair *q = &c->tp[t];
                fs_vec *Ci = c->wcut, *Cj = c->wcut + FS_CONCAT_MAX_VERTS;
                for (int k = 0; k < q->ni; k++) Ci[k] = fs_vadd(n, ps[i].p, fs_mvmul(n, n, &ps[i].R, q->vi[k]));
                for (int k = 0; k < q->nj; k++) Cj[k] = fs_vadd(n, ps[j].p, fs_mvmul(n, n, &ps[j].R, q->vj[k]));
                phi = -INFINITY;
                if (q->ni) phi = cc_signed_dist(n, q->ni, Ci, bj->nv, B, &u, &wa, &wb);
                if (q->nj) {
                    fs_vec u2, wa2, wb2;
                    double phi2 = cc_signed_dist(n, bi->nv, A, q->nj, Cj, &u2, &wa2, &wb2);
                    if (phi2 > phi) { phi = phi2; u = u2; wa = wa2; wb = wb2; }
                }
                phi += c->h;
            } else
                phi = cc_signed_dist(n, bi->nv, A, bj->nv, B, &u, &wa, &wb) + c->h;
            if (phi <= 0) continue;
            mp = fmax(mp, phi); sp += phi;
            if (c->ncon == c->capcon) {
                int cap = c->capcon ? 2 * c->capcon : 64;
                contact *nc = realloc(c->con, sizeof(contact) * (size_t)cap);
                if (!nc) continue;
                c->con = nc; c->capcon = cap;
            }
            contact *ct = &c->con[c->ncon++];
            ct->i = i; ct->j = j; ct->phi = phi; ct->u = u;
            ct->qa = fs_vsub(n, wa, ps[i].p); ct->qb = fs_vsub(n, wb, ps[j].p);
        }
    if (max_pen) *max_pen = mp;
    if (sum_pen) *sum_pen = sp;
    return c->ncon;
}

static double eval_cost(ctx *c, const cc_pose *ps, double *max_link, double *max_pen)
{
    double e = 0, ml = 0;
    for (int k = 0; k < c->nl; k++) {
        fs_vec r = link_res(c, ps, &c->links[k]);
        double d2 = fs_vdot(c->n, r, r);
        e += 0.5 * d2; ml = fmax(ml, sqrt(d2));
    }
    double mp = 0;
    if (c->contacts_on) {
        find_contacts(c, ps, &mp, NULL);
        for (int k = 0; k < c->ncon; k++) e += 0.5 * c->wc * c->con[k].phi * c->con[k].phi;
    }
    if (max_link) *max_link = ml;
    if (max_pen) *max_pen = mp;
    return e;
}

/* dw/dparams for the point at world offset q of a body: translation, then the body-frame
 * rotation generators E_ab (a tangent, b > a): R (e_a r_b - e_b r_a), r = R^T q. */
static void point_jac(const ctx *c, const cc_pose *ps, int i, fs_vec q, double J[FS_NMAX][FS_NMAX * FS_NMAX])
{
    int n = c->n;
    fs_vec r = fs_mtvmul(n, n, &ps[i].R, q);
    for (int row = 0; row < n; row++) {
        for (int k = 0; k < n; k++) J[row][k] = row == k;
        for (int t = 0; t < c->nrot; t++) {
            int a = c->rot_a[t], b = c->rot_b[t];
            J[row][n + t] = ps[i].R.m[row][a] * r.v[b] - ps[i].R.m[row][b] * r.v[a];
        }
    }
}

static void hist_push(ctx *c, double d, double pen)
{
    if (!c->rec) return;
    if (c->nh == c->caph) {
        int cap = c->caph ? 2 * c->caph : 256;
        double *a = realloc(c->hd, sizeof(double) * (size_t)cap);
        if (!a) return;
        c->hd = a;
        double *b = realloc(c->hp, sizeof(double) * (size_t)cap);
        if (!b) return;
        c->hp = b;
        c->caph = cap;
    }
    c->hd[c->nh] = d; c->hp[c->nh] = pen; c->nh++;
}

/* Fig. 15: average minimum distance between mating facets, average penetration per polytope. */
static void record(ctx *c, const cc_pose *ps)
{
    if (!c->rec) return;
    int n = c->n;
    const fs_concat_problem *p = c->p;
    double sd = 0; int nd = 0;
    for (int d = 0; d < p->nd; d++) {
        const cc_door *dd = &p->d[d];
        if (dd->replaced) continue;
        fs_vec A[FS_CONCAT_MAX_PATCH], B[FS_CONCAT_MAX_PATCH];
        for (int k = 0; k < dd->np; k++) {
            A[k] = fs_vadd(n, ps[dd->a].p, fs_mvmul(n, n, &ps[dd->a].R, pad(c->m, dd->pa[k], p->b[dd->a].c)));
            B[k] = fs_vadd(n, ps[dd->b].p, fs_mvmul(n, n, &ps[dd->b].R, pad(c->m, dd->pb[k], p->b[dd->b].c)));
        }
        sd += cc_gjk_dist(n, dd->np, A, dd->np, B); nd++;
    }
    double sp = 0;
    find_contacts(c, ps, NULL, &sp);
    hist_push(c, nd ? sd / nd : 0, sp / c->nb);
}

/* Accumulate a residual block r (rows) with Jacobians Ja (body i) and -Jb (body j). */
static void accum(ctx *c, int rows, const double *r, int i, double Ja[FS_NMAX][FS_NMAX * FS_NMAX], int j,
                  double Jb[FS_NMAX][FS_NMAX * FS_NMAX])
{
    int P = c->P, N = c->nb * P;
    for (int x = 0; x < P; x++) {
        for (int y = 0; y < P; y++) {
            double aa = 0, bb = 0, ab = 0;
            for (int k = 0; k < rows; k++) { aa += Ja[k][x] * Ja[k][y]; bb += Jb[k][x] * Jb[k][y]; ab += Ja[k][x] * Jb[k][y]; }
            c->H[(i * P + x) * N + i * P + y] += aa;
            c->H[(j * P + x) * N + j * P + y] += bb;
            c->H[(i * P + x) * N + j * P + y] -= ab;
            c->H[(j * P + y) * N + i * P + x] -= ab;
        }
        double ga = 0, gb = 0;
        for (int k = 0; k < rows; k++) { ga += Ja[k][x] * r[k]; gb += Jb[k][x] * r[k]; }
        c->g[i * P + x] += ga;
        c->g[j * P + x] -= gb;
    }
}

static void build_normal_eq(ctx *c, const cc_pose *ps)
{
    int n = c->n, N = c->nb * c->P, P = c->P, nb = c->nb;
    /* clear only the blocks the last build wrote */
    for (int i = 0; i < nb; i++)
        for (int j = 0; j < nb; j++)
            if (c->graph[i * nb + j])
                for (int x = 0; x < P; x++) memset(&c->H[(size_t)(i * P + x) * N + j * P], 0, sizeof(double) * (size_t)P);
    memset(c->g, 0, sizeof(double) * (size_t)N);
    memcpy(c->graph, c->nbr, (size_t)(nb * nb));
    for (int i = 0; i < nb; i++) c->graph[i * nb + i] = 1;
    double (*Ja)[FS_NMAX * FS_NMAX] = c->Ja, (*Jb)[FS_NMAX * FS_NMAX] = c->Jb, (*Z)[FS_NMAX * FS_NMAX] = c->Jz;
    for (int k = 0; k < c->nl; k++) {
        const cc_link *l = &c->links[k];
        fs_vec r = link_res(c, ps, l);
        point_jac(c, ps, l->a, fs_mvmul(n, n, &ps[l->a].R, l->ra), Ja);
        point_jac(c, ps, l->b, fs_mvmul(n, n, &ps[l->b].R, l->rb), Jb);
        if (l->a == l->b) {
            /* a self-door: the difference of two points of one body */
            for (int row = 0; row < n; row++) for (int x = 0; x < c->P; x++) Ja[row][x] -= Jb[row][x];
            memset(Z, 0, sizeof(double) * FS_NMAX * FS_NMAX * FS_NMAX);
            accum(c, n, r.v, l->a, Ja, l->b, Z);
            continue;
        }
        accum(c, n, r.v, l->a, Ja, l->b, Jb);
    }
    if (c->contacts_on) {
        find_contacts(c, ps, NULL, NULL);
        double sw = sqrt(c->wc);
        for (int k = 0; k < c->ncon; k++) {
            const contact *ct = &c->con[k];
            point_jac(c, ps, ct->i, ct->qa, Ja);
            point_jac(c, ps, ct->j, ct->qb, Jb);
            /* the one-row Jacobian of phi along u, in row 0 of each */
            for (int x = 0; x < c->P; x++) {
                double sa = 0, sb = 0;
                for (int row = 0; row < n; row++) { sa += ct->u.v[row] * Ja[row][x]; sb += ct->u.v[row] * Jb[row][x]; }
                Z[0][x] = sw * sa; Z[1][x] = sw * sb;
            }
            memcpy(Ja[0], Z[0], sizeof Ja[0]); memcpy(Jb[0], Z[1], sizeof Jb[0]);
            double r = sw * ct->phi;
            accum(c, 1, &r, ct->i, Ja, ct->j, Jb);
            c->graph[ct->i * nb + ct->j] = c->graph[ct->j * nb + ct->i] = 1;
        }
    }
    cc_env_order(&c->env, c->graph);
}

/* The retraction of a step: translation added, rotation R <- R exp(G) for the generator G
 * (antisymmetric), then one modified Gram-Schmidt pass against drift instead of the SVD polar
 * factor (R exp(G) is orthogonal to rounding, so the two agree to 1e-15; the SVD per body and trial
 * was 5% of the chain100 profile). The Cayley map, cheaper still, was tried and rejected: it
 * shortens large rotation steps and seasons needed 2.5x the iterations. */
static void small_mmul(int n, const double (*a)[FS_NMAX], const double (*b)[FS_NMAX], double (*out)[FS_NMAX])
{
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) {
            double t = 0;
            for (int k = 0; k < n; k++) t += a[i][k] * b[k][j];
            out[i][j] = t;
        }
}

/* exp(G) by scaling and squaring with a degree-14 Taylor polynomial (Horner) on |G/2^k|_1 <= 1/2,
 * where the remainder is below 1e-16; in place on small arrays (fs_mexp's general Pade with LU
 * on full-size matrices was most of a step's cost for 100 bodies). */
static void small_mexp(int n, const fs_mat *G, double (*E)[FS_NMAX])
{
    double norm1 = 0;
    for (int j = 0; j < n; j++) {
        double col = 0;
        for (int i = 0; i < n; i++) col += fabs(G->m[i][j]);
        norm1 = fmax(norm1, col);
    }
    int k = norm1 > 0.5 ? (int)ceil(log2(norm1 / 0.5)) : 0;
    double X[FS_NMAX][FS_NMAX], T[FS_NMAX][FS_NMAX];
    double sc = ldexp(1.0, -k);
    for (int i = 0; i < n; i++) for (int j = 0; j < n; j++) { X[i][j] = G->m[i][j] * sc; E[i][j] = i == j; }
    for (int d = 14; d >= 1; d--) {   /* E <- I + X E / d */
        small_mmul(n, (const double (*)[FS_NMAX])X, (const double (*)[FS_NMAX])E, T);
        for (int i = 0; i < n; i++) for (int j = 0; j < n; j++) E[i][j] = (i == j) + T[i][j] / d;
    }
    for (int q = 0; q < k; q++) {
        small_mmul(n, (const double (*)[FS_NMAX])E, (const double (*)[FS_NMAX])E, T);
        memcpy(E, T, sizeof T);
    }
}

static fs_mat rotate_by(int n, const fs_mat *R, const fs_mat *G)
{
    double E[FS_NMAX][FS_NMAX];
    small_mexp(n, G, E);
    fs_mat out = fs_mzero();
    small_mmul(n, (const double (*)[FS_NMAX])R->m, (const double (*)[FS_NMAX])E, out.m);
    for (int j = 0; j < n; j++) {   /* modified Gram-Schmidt on the columns: keeps det = +1 */
        for (int q = 0; q < j; q++) {
            double d = 0;
            for (int i = 0; i < n; i++) d += out.m[i][j] * out.m[i][q];
            for (int i = 0; i < n; i++) out.m[i][j] -= d * out.m[i][q];
        }
        double l = 0;
        for (int i = 0; i < n; i++) l += out.m[i][j] * out.m[i][j];
        l = 1.0 / sqrt(l);
        for (int i = 0; i < n; i++) out.m[i][j] *= l;
    }
    return out;
}

static void apply_step(const ctx *c, const cc_pose *ps, const double *dx, cc_pose *out)
{
    int n = c->n, P = c->P;
    for (int i = 0; i < c->nb; i++) {
        out[i].p = ps[i].p;
        for (int k = 0; k < n; k++) out[i].p.v[k] += dx[i * P + k];
        fs_mat G = fs_mzero();
        for (int t = 0; t < c->nrot; t++) {
            double th = dx[i * P + n + t];
            G.m[c->rot_a[t]][c->rot_b[t]] += th;
            G.m[c->rot_b[t]][c->rot_a[t]] -= th;
        }
        out[i].R = rotate_by(n, &ps[i].R, &G);
    }
}

static bool converged(const ctx *c, double ml, double mp) { return ml <= c->link_tol && mp <= c->pen_tol; }

/* Levenberg-Marquardt on E = 1/2 sum |link|^2 + wc/2 sum max(0, phi)^2. The contact set is
 * recomputed at every trial point, so E is an honest (piecewise smooth, C^1) objective and only
 * decreasing steps are taken. */
static bool attempt_lm(ctx *c, cc_pose *ps, int max_iters, double *cost_out, int *iters)
{
    int N = c->nb * c->P;
    cc_pose *trial = malloc(sizeof(cc_pose) * (size_t)c->nb);
    if (!trial) return false;
    double ml, mp;
    double cost = eval_cost(c, ps, &ml, &mp);
    double lambda = 1e-3;
    bool ok = converged(c, ml, mp);
    int it = 0, stall = 0;
    record(c, ps);
    for (; it < max_iters && !ok; it++) {
        build_normal_eq(c, ps);
        double dmax = 0;
        for (int i = 0; i < N; i++) dmax = fmax(dmax, c->H[i * N + i]);
        bool accepted = false;
        for (int tries = 0; tries < 12 && !accepted; tries++) {
            if (!cc_env_solve(&c->env, c->H, c->g, lambda, dmax, c->dx)) { lambda *= 10; continue; }
            apply_step(c, ps, c->dx, trial);
            double tml, tmp;
            double tc = eval_cost(c, trial, &tml, &tmp);
            if (tc < cost) {
                accepted = true;
                stall = (cost - tc) < 1e-5 * cost + 1e-30 ? stall + 1 : 0;
                memcpy(ps, trial, sizeof(cc_pose) * (size_t)c->nb);
                cost = tc; ml = tml; mp = tmp;
                lambda = fmax(lambda / 3, 1e-12);
            } else lambda *= 6;
        }
        record(c, ps);
        if (converged(c, ml, mp)) { ok = true; it++; break; }
        if (!accepted || stall > 10) { it++; break; }
    }
    free(trial);
    *cost_out = cost;
    *iters = it;
    return ok;
}

/* The paper's procedure (5.1): spring forces on the n-D rigid bodies (Hooke, Bosch 2020 dynamics,
 * damping, fixed step) until they settle, then collision resolution, alternated. */
static bool attempt_sim(ctx *c, cc_pose *ps, int rounds, double *cost_out, int *iters)
{
    int n = c->n, nb = c->nb;
    fs_concat_body_state *bs = malloc(sizeof *bs * (size_t)nb);
    fs_vec *F = malloc(sizeof(fs_vec) * (size_t)nb);
    fs_mat *T = malloc(sizeof(fs_mat) * (size_t)nb);
    if (!bs || !F || !T) { free(bs); free(F); free(T); return false; }
    for (int i = 0; i < nb; i++) {
        fs_concat_body_init(&bs[i], n, c->m, c->p->b[i].nv, c->loc + i * FS_CONCAT_MAX_VERTS, 1.0, c->h);
        bs[i].x = ps[i].p; bs[i].R = ps[i].R;
    }
    const double k = 1.0, damping = 2.0, dt = 0.02;
    double ml = INFINITY, mp = INFINITY;
    bool ok = false;
    int steps = 0, r = 0;
    for (; r < rounds && !ok; r++) {
        for (int s = 0; s < 20000; s++, steps++) {
            for (int i = 0; i < nb; i++) { F[i] = fs_vzero(); T[i] = fs_mzero(); }
            double mlk = 0;
            for (int q = 0; q < c->nl; q++) {
                const cc_link *l = &c->links[q];
                fs_vec qa = fs_mvmul(n, n, &bs[l->a].R, l->ra), qb = fs_mvmul(n, n, &bs[l->b].R, l->rb);
                fs_vec d = fs_vsub(n, fs_vadd(n, bs[l->b].x, qb), fs_vadd(n, bs[l->a].x, qa));
                mlk = fmax(mlk, fs_vnorm(n, d));
                fs_vec f = fs_vscale(n, d, k);
                F[l->a] = fs_vadd(n, F[l->a], f); F[l->b] = fs_vsub(n, F[l->b], f);
                fs_mat ta = fs_concat_torque(n, qa, f), tb = fs_concat_torque(n, qb, fs_vscale(n, f, -1));
                T[l->a] = fs_madd(n, n, &T[l->a], &ta); T[l->b] = fs_madd(n, n, &T[l->b], &tb);
            }
            for (int i = 0; i < nb; i++) fs_concat_body_step(&bs[i], F[i], &T[i], damping, dt);
            if (s % 25 == 0) {
                for (int i = 0; i < nb; i++) { ps[i].p = bs[i].x; ps[i].R = bs[i].R; }
                record(c, ps);
                double ke = 0;
                for (int i = 0; i < nb; i++) ke += fs_concat_body_kinetic(&bs[i]);
                if (mlk <= c->link_tol && ke < 1e-14 * c->scale * c->scale) break;
            }
        }
        for (int i = 0; i < nb; i++) { ps[i].p = bs[i].x; ps[i].R = bs[i].R; }
        /* collision resolution: push penetrating pairs apart along the depth direction */
        for (int sweep = 0; sweep < 200; sweep++) {
            if (!find_contacts(c, ps, NULL, NULL)) break;
            for (int q = 0; q < c->ncon; q++) {
                const contact *ct = &c->con[q];
                double push = 0.5 * (ct->phi + 0.1 * c->h);
                bs[ct->i].x = fs_vmad(n, bs[ct->i].x, ct->u, -push);
                bs[ct->j].x = fs_vmad(n, bs[ct->j].x, ct->u, push);
                bs[ct->i].v = bs[ct->j].v = fs_vzero();
                ps[ct->i].p = bs[ct->i].x; ps[ct->j].p = bs[ct->j].x;
            }
            record(c, ps);
        }
        eval_cost(c, ps, &ml, &mp);
        ok = converged(c, ml, mp);
    }
    *cost_out = eval_cost(c, ps, NULL, NULL);
    *iters = r;
    (void)steps;
    free(bs); free(F); free(T);
    return ok;
}

static void random_poses(const ctx *c, uint64_t *rs, cc_pose *ps)
{
    int n = c->n;
    double box = c->scale * (1.0 + pow((double)c->nb, 1.0 / c->m));
    for (int i = 0; i < c->nb; i++) {
        for (int k = 0; k < n; k++) ps[i].p.v[k] = 0;
        for (int k = 0; k < n; k++) ps[i].p.v[k] = (rng_uni(rs) - 0.5) * box;
        fs_mat G = fs_mzero(), Q, Rr;
        for (int a = 0; a < n; a++) for (int b = 0; b < n; b++) G.m[a][b] = rng_gauss(rs);
        fs_qr(n, n, &G, &Q, &Rr);
        if (fs_mdet(n, &Q) < 0) for (int a = 0; a < n; a++) Q.m[a][0] = -Q.m[a][0];
        ps[i].R = Q;
    }
}

static void logf_(const fs_concat_options *o, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
#include <stdarg.h>
static void logf_(const fs_concat_options *o, const char *fmt, ...)
{
    if (!o->log) return;
    char buf[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    o->log(o->log_user, buf);
}

static int cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* A joint polytope (5.2): the door patch extruded along the outward normal of a by `t`; its
 * bottom is glued to a's patch and its top to b's patch with the original correspondence, so
 * the composite gluing a -> joint -> b is the original one plus a corridor of length t. */
static int make_joint(fs_concat_problem *p, int door, double t, const char *name)
{
    cc_door d = p->d[door];
    int m = p->m, np = d.np;
    double e[2][3] = {{0}};
    if (m >= 2) {
        double l = 0;
        int k1 = 1;
        for (int k = 0; k < 3; k++) { e[0][k] = d.pa[k1][k] - d.pa[0][k]; l += e[0][k] * e[0][k]; }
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
        double y[3] = {0};
        for (int q = 0; q < m - 1; q++)
            for (int r = 0; r < m; r++) y[q] += e[q][r] * (d.pa[k][r] - d.pa[0][r]);
        for (int q = 0; q < m; q++) {
            double yb = q < m - 1 ? y[q] : 0, yt = q < m - 1 ? y[q] : t;
            bot[k * m + q] = yb; top[k * m + q] = yt;
            v[k * m + q] = yb; v[(np + k) * m + q] = yt;
            pa[k * m + q] = d.pa[k][q]; pb[k * m + q] = d.pb[k][q];
        }
    }
    int nv = 2 * np;
    if (m == 1) nv = 2;
    int jb = fs_concat_add_body(p, name, nv, v);
    if (jb < 0) return -1;
    p->b[jb].is_joint = true;
    int d1 = fs_concat_add_door(p, jb, d.a, np, bot, pa);
    int d2 = fs_concat_add_door(p, jb, d.b, np, top, pb);
    if (d1 < 0 || d2 < 0) return -1;
    p->d[d1].joint_of = p->d[d2].joint_of = door;
    p->d[d1].wfa = 0; p->d[d1].wfb = d.wfa;     /* joint facet 0 = bottom, 1 = top */
    p->d[d2].wfa = 1; p->d[d2].wfb = d.wfb;
    p->d[door].replaced = true;
    return jb;
}

void fs_concat_result_free(fs_concat_result *r)
{
    if (!r) return;
    free(r->origin); free(r->frame); free(r->joints); free(r->hist_dist); free(r->hist_pen);
    memset(r, 0, sizeof *r);
}

static double problem_scale(const fs_concat_problem *p)
{
    double *d = malloc(sizeof(double) * (size_t)p->nb);
    if (!d) return 1;
    for (int i = 0; i < p->nb; i++) d[i] = 2 * p->b[i].radius;
    qsort(d, (size_t)p->nb, sizeof(double), cmp_d);
    double s = d[p->nb / 2];
    free(d);
    return s;
}

static void fill_poses(const ctx *c, const cc_pose *ps, fs_concat_result *res)
{
    int n = c->n;
    free(res->origin); free(res->frame);
    res->nbodies = c->nb;
    res->origin = malloc(sizeof(fs_vec) * (size_t)c->nb);
    res->frame = malloc(sizeof(fs_mat) * (size_t)c->nb);
    if (!res->origin || !res->frame) return;
    for (int i = 0; i < c->nb; i++) {
        fs_vec cc = pad(c->m, c->p->b[i].c, NULL);
        res->origin[i] = fs_vsub(n, ps[i].p, fs_mvmul(n, n, &ps[i].R, cc));
        res->frame[i] = ps[i].R;
    }
    res->n = n;
}

/* ---- joint pruning (Section 7.4: joints are often made that are not needed) ----
 * Joints are made one at a time from failed attempts, so an early one may be superfluous once a
 * later one exists. After a success each joint is taken out in turn (newest first) and the rest
 * re-solved, warm-started from the solution and then from a few random poses; a joint whose
 * removal still concatenates is dropped for good. */
static bool problem_copy(const fs_concat_problem *p, fs_concat_problem *q)
{
    *q = *p;
    q->b = malloc(sizeof(cc_body) * (size_t)(p->capb ? p->capb : 1));
    q->d = malloc(sizeof(cc_door) * (size_t)(p->capd ? p->capd : 1));
    if (!q->b || !q->d) { free(q->b); free(q->d); return false; }
    memcpy(q->b, p->b, sizeof(cc_body) * (size_t)p->nb);
    memcpy(q->d, p->d, sizeof(cc_door) * (size_t)p->nd);
    return true;
}

/* Take joint body jb and its two doors out of q; the door it replaced is restored. */
static void remove_joint_body(fs_concat_problem *q, int jb, cc_pose *ps)
{
    int replaced = -1, w = 0;
    int *remap = malloc(sizeof(int) * (size_t)q->nd);
    if (!remap) return;
    for (int d = 0; d < q->nd; d++) {
        if (q->d[d].a == jb || q->d[d].b == jb) { replaced = q->d[d].joint_of; remap[d] = -1; continue; }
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
}

/* The joints' bodies and doors in res after p changed: found again by name. */
static void relink_joints(const fs_concat_problem *p, fs_concat_result *res)
{
    for (int j = 0; j < res->njoints; j++) {
        fs_concat_joint *J = &res->joints[j];
        for (int i = 0; i < p->nb; i++) if (!strcmp(p->b[i].name, J->name)) J->body = i;
        int k = 0;
        for (int d = 0; d < p->nd; d++)
            if (p->d[d].a == J->body && p->d[d].joint_of >= 0) {
                if (k == 0) { J->door_a = d; J->door = p->d[d].joint_of; J->a = p->d[J->door].a; J->b = p->d[J->door].b; }
                else J->door_b = d;
                k++;
            }
    }
}

static int prune_joints(fs_concat_problem *p, cc_pose **psp, int n, int nmax, double scale, double h, double ltol,
                        int restarts, uint64_t seed, const fs_concat_options *opt, fs_concat_result *res)
{
    int pruned = 0;
    for (int j = res->njoints - 1; j >= 0; j--) {
        fs_concat_problem q;
        if (!problem_copy(p, &q)) break;
        cc_pose *ps = malloc(sizeof(cc_pose) * (size_t)p->nb), *start = malloc(sizeof(cc_pose) * (size_t)p->nb);
        if (!ps || !start) { free(ps); free(start); free(q.b); free(q.d); break; }
        memcpy(start, *psp, sizeof(cc_pose) * (size_t)p->nb);
        remove_joint_body(&q, res->joints[j].body, start);
        bool ok = false;
        int tries = 0;
        for (int dim = n; dim <= nmax && !ok; dim++) {
            ctx c;
            if (!ctx_init(&c, &q, dim, scale, h, ltol)) { ctx_free(&c); continue; }
            /* r = 0: warm start from the solution (its dimension only), then random poses */
            for (int r = dim == n ? 0 : 1; r <= restarts && !ok; r++, tries++) {
                if (r == 0) memcpy(ps, start, sizeof(cc_pose) * (size_t)q.nb);
                else {
                    uint64_t rs = seed ^ (0x5bd1e995ULL * (uint64_t)(dim * 31 + r + 7 * j + 1));
                    rng_next(&rs);
                    random_poses(&c, &rs, ps);
                }
                double cost = 0.0; int it = 0;
                c.rec = opt->record_history; c.nh = 0;
                ok = attempt_lm(&c, ps, 400, &cost, &it);
                res->attempts++; res->iterations += it;
                if (ok) {
                    /* dimension may have risen: poses of this ctx are n = dim */
                    res->n = dim;
                    if (opt->record_history) {   /* Fig. 15 of the attempt that is returned */
                        free(res->hist_dist); free(res->hist_pen);
                        res->hist_dist = c.hd; res->hist_pen = c.hp; res->nhist = c.nh;
                        c.hd = c.hp = NULL; c.caph = 0;
                    }
                }
            }
            ctx_free(&c);
        }
        logf_(opt, "joint %s %s after %d trial(s) without it", res->joints[j].name,
              ok ? "not needed: removed" : "needed: kept", tries);
        if (ok) {
            free(p->b); free(p->d);
            *p = q;
            free(*psp);
            *psp = ps;
            memmove(&res->joints[j], &res->joints[j + 1], sizeof(fs_concat_joint) * (size_t)(res->njoints - j - 1));
            res->njoints--;
            relink_joints(p, res);
            pruned++;
            n = res->n;
        } else { free(q.b); free(q.d); free(ps); }
        free(start);
    }
    return pruned;
}

fs_concat_status fs_concat_solve(fs_concat_problem *p, const fs_concat_options *opt_in, fs_concat_result *res)
{
    fs_concat_options opt = opt_in ? *opt_in : (fs_concat_options){0};
    memset(res, 0, sizeof *res);
    double t0 = now_s(), c0 = cpu_now_s();
    if (!p || p->nb < 1) { res->status = FS_CONCAT_BAD_INPUT; snprintf(res->message, sizeof res->message, "empty problem"); return res->status; }
    int m = p->m;
    int n0 = opt.dim_start ? opt.dim_start : m + 1;
    int nmax = opt.dim_max ? opt.dim_max : m + 2;   /* the paper never needed more than m + 2 but for Fig. 20a */
    if (nmax > FS_NMAX) nmax = FS_NMAX;
    if (n0 <= m || n0 > nmax) { res->status = FS_CONCAT_BAD_INPUT; snprintf(res->message, sizeof res->message, "bad dimension range %d..%d for m = %d", n0, nmax, m); return res->status; }
    int restarts = opt.restarts > 0 ? opt.restarts : 8;
    {
        /* ctx_init's dense system at the largest n tried, with every joint the search may add */
        int joints = opt.max_joints < 0 ? 0 : (opt.max_joints ? opt.max_joints : 16);
        double unknowns = nmax + (double)m * nmax - m * (m + 1) / 2.0;   /* translation + rotation planes */
        double N = ((double)p->nb + joints) * unknowns, bytes = N * N * sizeof(double);
        if (bytes > (double)FS_CONCAT_MAX_SYSTEM_BYTES) {
            res->status = FS_CONCAT_BAD_INPUT;
            snprintf(res->message, sizeof res->message, "too large to concatenate: %d polytopes (and up to %d joints) in "
                     "R^%d need a %.0f x %.0f system of %.0f MiB, over FS_CONCAT_MAX_SYSTEM_BYTES (%zu MiB)", p->nb, joints,
                     nmax, N, N, bytes / 1048576.0, FS_CONCAT_MAX_SYSTEM_BYTES >> 20);
            return res->status;
        }
    }
    int iters = opt.max_iters > 0 ? opt.max_iters : (opt.method == FS_CONCAT_SIM ? 20 : 400);
    int max_joints = opt.max_joints < 0 ? 0 : (opt.max_joints ? opt.max_joints : 16);
    double scale = problem_scale(p);
    double h = (opt.thickness > 0 ? opt.thickness : 2e-3) * scale;
    double ltol = (opt.link_tol > 0 ? opt.link_tol : 1e-6) * scale;
    res->scale = scale;
    char proof[480] = "";
    cc_touch *tt = cc_touch_create(p);
    if (tt && cc_touch_conflict(tt)) snprintf(proof, sizeof proof, "%.470s", cc_touch_conflict(tt));
    cc_touch_destroy(tt);
    if (proof[0]) {
        /* a proof, not a numerical failure: no restarts, dimensions or joints (a joint would change
         * the manifold's metric; Section 5.2 makes them for collisions only) */
        res->status = FS_CONCAT_IMPOSSIBLE;
        snprintf(res->message, sizeof res->message, "impossible: %s", proof);
        res->wall_s = now_s() - t0; res->cpu_s = cpu_now_s() - c0;
        return res->status;
    }
    uint64_t seed = opt.seed;
    for (int jr = 0;; jr++) {
        cc_pose *best = malloc(sizeof(cc_pose) * (size_t)p->nb), *ps = malloc(sizeof(cc_pose) * (size_t)p->nb);
        if (!best || !ps) { free(best); free(ps); res->status = FS_CONCAT_FAILED; return res->status; }
        double best_cost = INFINITY; int best_n = n0;
        for (int n = n0; n <= nmax; n++) {
            ctx c;
            if (!ctx_init(&c, p, n, scale, h, ltol)) { ctx_free(&c); continue; }
            res->dims_tried++;
            for (int r = 0; r < restarts; r++) {
                uint64_t rs = seed ^ (0x1000193ULL * (uint64_t)(n * 131 + r * 7 + jr * 100003 + 1));
                rng_next(&rs);
                random_poses(&c, &rs, ps);
                c.rec = opt.record_history; c.nh = 0;
                double cost = 0.0; int it = 0;
                bool ok;
                if (opt.method == FS_CONCAT_SIM) ok = attempt_sim(&c, ps, iters, &cost, &it);
                else {
                    ok = attempt_lm(&c, ps, iters, &cost, &it);
                }
                res->attempts++; res->iterations += it;
                double ml, mp;
                c.contacts_on = true;
                eval_cost(&c, ps, &ml, &mp);
                logf_(&opt, "n=%d attempt %d: %s after %d iterations, largest link %.3g, penetration %.3g",
                      n, r + 1, ok ? "concatenated" : "not concatenated", it, ml, mp);
                if (opt.record_history) {
                    free(res->hist_dist); free(res->hist_pen);
                    res->hist_dist = c.hd; res->hist_pen = c.hp; res->nhist = c.nh;
                    c.hd = c.hp = NULL; c.caph = 0;
                }
                if (ok) {
                    int pruned = 0, nfin = n;
                    res->n = n;
                    if (res->njoints > 0 && !opt.keep_joints) {
                        ctx_free(&c);
                        pruned = prune_joints(p, &ps, n, nmax, scale, h, ltol, restarts, seed, &opt, res);
                        nfin = res->n;
                        if (!ctx_init(&c, p, nfin, scale, h, ltol)) { ctx_free(&c); free(best); free(ps); res->status = FS_CONCAT_FAILED; return res->status; }
                        eval_cost(&c, ps, &ml, &mp);
                    }
                    fill_poses(&c, ps, res);
                    res->max_link = ml; res->max_pen = mp;
                    res->status = FS_CONCAT_OK;
                    snprintf(res->message, sizeof res->message, "concatenated in %dD with %d joint(s) after %d attempt(s)%s",
                             nfin, res->njoints, res->attempts, pruned ? " (unneeded joints removed)" : "");
                    ctx_free(&c); free(best); free(ps);
                    res->wall_s = now_s() - t0; res->cpu_s = cpu_now_s() - c0;
                    return res->status;
                }
                if (cost < best_cost) { best_cost = cost; best_n = n; memcpy(best, ps, sizeof(cc_pose) * (size_t)p->nb); }
            }
            ctx_free(&c);
        }
        /* No success in n0..nmax. First rule out that the links cannot close at all (Fig. 20b):
         * minimise the link energy alone in the largest dimension; if even that leaves a gap, no
         * dimension helps and a joint would change the designer's manifold, so report it. */
        if (jr == 0 && !opt.skip_consistency_check) {
            ctx c;
            double bl = INFINITY;
            if (ctx_init(&c, p, nmax, scale, h, ltol)) {
                c.contacts_on = false;
                for (int r = 0; r < restarts * 2; r++) {
                    uint64_t rs = seed ^ (0xABCDEF12345ULL + (uint64_t)r * 977);
                    random_poses(&c, &rs, ps);
                    double cost = 0.0; int it = 0;
                    attempt_lm(&c, ps, 1000, &cost, &it);
                    double ml;
                    eval_cost(&c, ps, &ml, NULL);
                    bl = fmin(bl, ml);
                    if (ml <= ltol) break;
                }
            }
            ctx_free(&c);
            if (bl > ltol) {
                res->status = FS_CONCAT_IMPOSSIBLE;
                snprintf(res->message, sizeof res->message,
                         "impossible: even ignoring collisions the links cannot be closed in %dD (best largest link %.4g, tolerance %.2g): "
                         "the door correspondences are metrically inconsistent (e.g. a closed chain whose lengths violate the triangle inequality); "
                         "a joint would change the manifold, so none was made", nmax, bl, ltol);
                free(best); free(ps);
                res->wall_s = now_s() - t0; res->cpu_s = cpu_now_s() - c0;
                return res->status;
            }
        }
        if (jr >= max_joints) {
            res->status = FS_CONCAT_FAILED;
            snprintf(res->message, sizeof res->message, "not concatenated in %dD..%dD with %d joint(s) (joint limit %d)",
                     n0, nmax, res->njoints, max_joints);
            free(best); free(ps);
            res->wall_s = now_s() - t0; res->cpu_s = cpu_now_s() - c0;
            return res->status;
        }
        /* Joint for the door whose links stayed longest in the best attempt (one at a time, so as
         * few joints as possible are made). */
        ctx c;
        if (!ctx_init(&c, p, best_n, scale, h, ltol)) { ctx_free(&c); free(best); free(ps); res->status = FS_CONCAT_FAILED; return res->status; }
        double ml, mp;
        eval_cost(&c, best, &ml, &mp);
        /* a joint's own doors get no second joint: that would only pile joints up (Section 7.4) */
        int worst = -1; double wl = -1, wsum = 0; int wcnt = 0;
        for (int d = 0; d < p->nd; d++) {
            if (p->d[d].replaced || p->d[d].joint_of >= 0) continue;
            double dl = 0, s = 0; int cnt = 0;
            for (int k = 0; k < c.nl; k++) if (c.links[k].door == d) {
                double l = fs_vnorm(best_n, link_res(&c, best, &c.links[k])); dl = fmax(dl, l); s += l; cnt++;
            }
            if (dl > wl) { wl = dl; worst = d; wsum = s; wcnt = cnt; }
        }
        ctx_free(&c);
        free(best); free(ps);
        if (worst < 0) {
            res->status = FS_CONCAT_FAILED;
            snprintf(res->message, sizeof res->message,
                     "not concatenated in %dD..%dD: every door already has a joint (%d joint(s)); best attempt left penetration %.3g",
                     n0, nmax, res->njoints, mp);
            res->wall_s = now_s() - t0; res->cpu_s = cpu_now_s() - c0;
            return res->status;
        }
        int a = p->d[worst].a, b = p->d[worst].b;
        double t = wcnt ? wsum / wcnt : 0;
        if (t < 0.25 * scale) t = 0.25 * scale;
        if (t > scale) t = scale;
        fs_concat_joint *nj = realloc(res->joints, sizeof(fs_concat_joint) * (size_t)(res->njoints + 1));
        if (!nj) { res->status = FS_CONCAT_FAILED; return res->status; }
        res->joints = nj;
        fs_concat_joint *J = &res->joints[res->njoints];
        memset(J, 0, sizeof *J);
        snprintf(J->name, sizeof J->name, "joint_%.24s_%.24s_%d", p->b[a].name, p->b[b].name, res->njoints);
        int jb = make_joint(p, worst, t, J->name);
        if (jb < 0) { res->status = FS_CONCAT_FAILED; snprintf(res->message, sizeof res->message, "could not build a joint"); return res->status; }
        J->door = worst; J->a = a; J->b = b; J->body = jb; J->thickness = t;
        J->door_a = p->nd - 2; J->door_b = p->nd - 1;
        snprintf(J->reason, sizeof J->reason,
                 "%.40s-%.40s not concatenated in %dD..%dD (%d restarts each): best attempt (%dD) left links up to %.3g, penetration %.3g",
                 p->b[a].name, p->b[b].name, n0, nmax, restarts, best_n, wl, mp);
        res->njoints++;
        logf_(&opt, "joint %s (thickness %.3g): %s", J->name, t, J->reason);
    }
}

void fs_concat_measure(const fs_concat_problem *p, int n, const fs_vec *origin, const fs_mat *frame,
                       double thickness, double *max_link, double *max_pen, double *min_hinge_deg)
{
    ctx c;
    double ml = 0, mp = 0, mh = 180;
    if (ctx_init(&c, p, n, 1, thickness, 0)) {
        cc_pose *ps = malloc(sizeof(cc_pose) * (size_t)p->nb);
        if (ps) {
            for (int i = 0; i < p->nb; i++) {
                ps[i].R = frame[i];
                ps[i].p = fs_vadd(n, origin[i], fs_mvmul(n, n, &frame[i], pad(p->m, p->b[i].c, NULL)));
            }
            eval_cost(&c, ps, &ml, &mp);
            /* hinge angle at each door: between the inward directions of a and b at the patch */
            for (int d = 0; d < p->nd; d++) {
                const cc_door *dd = &p->d[d];
                if (dd->replaced || dd->a == dd->b) continue;
                fs_vec ia = fs_mvmul(n, n, &ps[dd->a].R, pad(p->m, dd->na, NULL));
                fs_vec ib = fs_mvmul(n, n, &ps[dd->b].R, pad(p->m, dd->nb, NULL));
                double cs = -fs_vdot(n, ia, ib);   /* flat continuation: na = -nb in R^n -> 180 deg */
                double ang = 180 - acos(fmax(-1, fmin(1, cs))) * 180 / 3.141592653589793;
                mh = fmin(mh, ang);
            }
            free(ps);
        }
    }
    ctx_free(&c);
    if (max_link) *max_link = ml;
    if (max_pen) *max_pen = mp;
    if (min_hinge_deg) *min_hinge_deg = mh;
}
