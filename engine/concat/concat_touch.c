/* concat_touch.c - which polytopes the gluing itself forces to meet in R^n.
 *
 * A door's patch spans its facet's plane, so once its links are closed the rigid bodies a and b
 * agree on that whole plane: every point x of a's facet sits at the same point of R^n as
 * T(x) of b's facet plane (T: the door's affine map), also outside the patch. Where T(x) lies on
 * b, the two bodies share that point in every solution. Following vertices through these maps
 * (both ways, to a fixed point) gives classes of points that coincide in any concatenation:
 *  - two bodies in one class touch by construction (the eight quarter-rooms round a pillar share
 *    the pillar's edge; two rooms on adjacent walls of a third share its corner edge), so their
 *    contact is measured like that of neighbours, away from the shared boundary, rather than
 *    counted as penetration forever;
 *  - two distinct points of one body in one class (a tunnel whose two mouths are glued into one
 *    rim) make a rigid embedding impossible in every dimension: that is a proof, reported at
 *    once instead of being discovered by failing restarts. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "concat_internal.h"
#include "fs_vec3.h"

#define MAX_PLANES 128
#define MAX_NODES 8192

typedef struct hull {
    int np;
    double n[MAX_PLANES][3], o[MAX_PLANES];
} hull; /* n.x <= o inside */
typedef struct node {
    int body;
    double x[3];
} node;
typedef struct door_map {
    double L[3][3], t[3];
    bool ok;
} door_map; /* x -> L x + t */

/* Facet planes of the convex hull of the body's vertices (m = 1, 2, 3), by brute force: a
 * candidate plane through m vertices is a facet when every vertex lies on one side. */
static void body_hull(int m, const cc_body *b, double eps, hull *h)
{
    h->np = 0;
    int nv = b->nv;
    for (int i = 0; i < nv; i++)
        for (int j = (m >= 2 ? i + 1 : i); j < (m >= 2 ? nv : i + 1); j++)
            for (int k = (m == 3 ? j + 1 : j); k < (m == 3 ? nv : j + 1); k++) {
                double nr[3] = { 0 };
                if (m == 1) nr[0] = 1;
                else if (m == 2) {
                    nr[0] = b->v[j][1] - b->v[i][1];
                    nr[1] = -(b->v[j][0] - b->v[i][0]);
                } else {
                    double e1[3], e2[3];
                    for (int q = 0; q < 3; q++) {
                        e1[q] = b->v[j][q] - b->v[i][q];
                        e2[q] = b->v[k][q] - b->v[i][q];
                    }
                    nr[0] = e1[1] * e2[2] - e1[2] * e2[1];
                    nr[1] = e1[2] * e2[0] - e1[0] * e2[2];
                    nr[2] = e1[0] * e2[1] - e1[1] * e2[0];
                }
                double l = sqrt(fs_dot_n(m, nr, nr));
                if (l < 1e-12 * b->radius * b->radius) continue;
                for (int q = 0; q < m; q++) nr[q] /= l;
                for (int sign = -1; sign <= 1; sign += 2) {
                    double nn[3] = { sign * nr[0], sign * nr[1], sign * nr[2] };
                    double o = fs_dot_n(m, nn, b->v[i]);
                    bool facet = true;
                    for (int q = 0; q < nv && facet; q++) facet = fs_dot_n(m, nn, b->v[q]) <= o + eps;
                    if (!facet) continue;
                    bool dup = false;
                    for (int q = 0; q < h->np && !dup; q++)
                        dup = fabs(h->o[q] - o) < eps && fs_dot_n(m, h->n[q], nn) > 1 - 1e-9;
                    if (!dup && h->np < MAX_PLANES) {
                        memcpy(h->n[h->np], nn, sizeof nn);
                        h->o[h->np++] = o;
                    }
                }
            }
}

static bool hull_inside(int m, const hull *h, const double *x, double eps)
{
    for (int q = 0; q < h->np; q++)
        if (fs_dot_n(m, h->n[q], x) > h->o[q] + eps) return false;
    return true;
}

/* A x = b for m <= 3 with fs_solve; false when singular. */
static bool solve3(int m, const double A[3][3], const double *b, double *x)
{
    fs_mat a = fs_mzero();
    fs_vec bv = fs_vzero(), xv;
    for (int r = 0; r < m; r++) {
        bv.v[r] = b[r];
        for (int c = 0; c < m; c++) a.m[r][c] = A[r][c];
    }
    if (fs_solve(m, &a, bv, &xv) != FS_MATH_OK) return false;
    for (int r = 0; r < m; r++) x[r] = xv.v[r];
    return true;
}

/* The affine map from the source side's local coordinates to the target's: the patch points go
 * to their partners, the source's outward normal to the target's inward one. */
static door_map make_map(int m, int np, const double (*ps)[3], const double (*pt)[3], const double *ns, const double *nt)
{
    door_map d = { .ok = false };
    double U[3][3] = { { 0 } }, V[3][3] = { { 0 } };
    int col = 0;
    /* m - 1 patch edges from point 0 that are as independent as possible */
    if (m >= 2) {
        int i1 = 1;
        double best = -1;
        for (int i = 1; i < np; i++) {
            double e[3], l;
            for (int k = 0; k < 3; k++) e[k] = ps[i][k] - ps[0][k];
            l = fs_dot_n(m, e, e);
            if (l > best) {
                best = l;
                i1 = i;
            }
        }
        if (best <= 0) return d;
        for (int k = 0; k < m; k++) {
            U[k][col] = ps[i1][k] - ps[0][k];
            V[k][col] = pt[i1][k] - pt[0][k];
        }
        col++;
        if (m == 3) {
            int i2 = -1;
            best = 0;
            for (int i = 1; i < np; i++) {
                double e[3], c[3];
                for (int k = 0; k < 3; k++) e[k] = ps[i][k] - ps[0][k];
                c[0] = U[1][0] * e[2] - U[2][0] * e[1];
                c[1] = U[2][0] * e[0] - U[0][0] * e[2];
                c[2] = U[0][0] * e[1] - U[1][0] * e[0];
                double l = fs_dot_n(3, c, c);
                if (l > best) {
                    best = l;
                    i2 = i;
                }
            }
            if (i2 < 0) return d;
            for (int k = 0; k < m; k++) {
                U[k][col] = ps[i2][k] - ps[0][k];
                V[k][col] = pt[i2][k] - pt[0][k];
            }
            col++;
        }
    }
    for (int k = 0; k < m; k++) {
        U[k][col] = ns[k];
        V[k][col] = -nt[k];
    }
    /* L U = V, row by row: U^T l_i = v_i */
    double Ut[3][3] = { { 0 } };
    for (int r = 0; r < m; r++)
        for (int c = 0; c < m; c++) Ut[r][c] = U[c][r];
    for (int i = 0; i < m; i++)
        if (!solve3(m, Ut, V[i], d.L[i])) return d;
    for (int i = 0; i < m; i++) d.t[i] = pt[0][i] - fs_dot_n(m, d.L[i], ps[0]);
    d.ok = true;
    return d;
}

static int uf_find(int *par, int x)
{
    while (par[x] != x) {
        par[x] = par[par[x]];
        x = par[x];
    }
    return x;
}

static double tidy(double x) { return fabs(x) < 1e-9 ? 0 : x; } /* no "-1.8e-15" in messages */

static void fmt_point(int m, const double *x, char *buf, size_t sz)
{
    if (m == 1) snprintf(buf, sz, "(%.4g)", tidy(x[0]));
    else if (m == 2) snprintf(buf, sz, "(%.4g, %.4g)", tidy(x[0]), tidy(x[1]));
    else snprintf(buf, sz, "(%.4g, %.4g, %.4g)", tidy(x[0]), tidy(x[1]), tidy(x[2]));
}

/* The node of body `body` at x (local), added when new; -1 when the node table is full. */
static int touch__node(node *N, int *par, int *nn, int m, int body, const double *x, double eps)
{
    for (int q = 0; q < *nn; q++) {
        if (N[q].body != body) continue;
        double d2 = 0;
        for (int c = 0; c < m; c++) d2 += (N[q].x[c] - x[c]) * (N[q].x[c] - x[c]);
        if (d2 <= eps * eps) return q;
    }
    if (*nn == MAX_NODES) return -1;
    int k = (*nn)++;
    N[k].body = body;
    for (int c = 0; c < 3; c++) N[k].x[c] = c < m ? x[c] : 0;
    par[k] = k;
    return k;
}

/* One side of a door seen from the body on that side: k's facet plane (point, outward normal),
 * the body o on the other side and the map from k's local coordinates to o's. */
typedef struct touch_side {
    int k, o;
    const double *p0, *nk;
    const door_map *to_o;
} touch_side;

/* The range of t where q + t u lies in o's hull, o's planes taken into k's coordinates through
 * the map k -> o (n.(L x + t) <= c is (L^T n).x <= c - n.t); false when it is empty. */
static bool touch__clip_line(int m, const hull *h, const door_map *M, const double *q, const double *u, double eps,
                             double *t0, double *t1)
{
    for (int f = 0; f < h->np; f++) {
        double a[3] = { 0 }, off = h->o[f];
        for (int r = 0; r < m; r++) {
            off -= h->n[f][r] * M->t[r];
            for (int c = 0; c < m; c++) a[c] += h->n[f][r] * M->L[r][c];
        }
        double au = fs_dot_n(m, a, u), rest = off - fs_dot_n(m, a, q);
        if (fabs(au) < 1e-12) {
            if (rest < -eps) return false;
        } else if (au > 0) *t1 = fmin(*t1, rest / au);
        else *t0 = fmax(*t0, rest / au);
    }
    /* the ends exactly on the planes (no slack: they must land on the facets' own corners) */
    double ul = sqrt(fs_dot_n(m, u, u));
    if (*t0 > *t1 && (*t0 - *t1) * ul <= eps) *t0 = *t1 = 0.5 * (*t0 + *t1);
    return *t0 <= *t1;
}

/* Two doors on facets of one body k put the two other bodies' facet planes onto k's facet planes
 * (whole planes, also outside k: a patch fixes its plane), so the bodies share every point of k's
 * planes that lies on both of their facets, wherever it is: two rooms glued beside each other on
 * one wall share the overlap of their walls, two rooms on adjacent walls share the stretch of the
 * planes' common line that both of their walls cover, past the corner of k too. These points are
 * not vertices of anything (the vertex classes below miss them), so they are added here: the ends
 * of that common line clipped to both facets, or for one plane the ends of each edge line clipped
 * to both (every corner of the overlap of two convex facets is one of those). */
static void touch__plane_pairs(int m, const touch_side *S, int ns, const hull *H, double eps, node *N, int *par,
                               int *nn)
{
    if (m < 2) return;
    for (int e1 = 0; e1 < ns; e1++)
        for (int e2 = e1 + 1; e2 < ns; e2++) {
            const touch_side *a = &S[e1], *b = &S[e2];
            if (a->k != b->k) continue;
            double cr[3] = { 0 }, q[3] = { 0 };
            double c1 = fs_dot_n(m, a->nk, a->p0), c2 = fs_dot_n(m, b->nk, b->p0);
            double lines[2 * MAX_PLANES + 1][2][3];
            int nl = 0;
            if (m == 3) {
                cr[0] = a->nk[1] * b->nk[2] - a->nk[2] * b->nk[1];
                cr[1] = a->nk[2] * b->nk[0] - a->nk[0] * b->nk[2];
                cr[2] = a->nk[0] * b->nk[1] - a->nk[1] * b->nk[0];
            } else cr[0] = a->nk[0] * b->nk[1] - a->nk[1] * b->nk[0];
            bool parallel = fs_dot_n(m == 3 ? 3 : 1, cr, cr) < 1e-16;
            if (parallel && (fs_dot_n(m, a->nk, b->nk) < 0 || fabs(c1 - c2) > eps)) continue; /* apart */
            if (!parallel) {
                /* the common line (m = 3) or point (m = 2) of the two planes */
                double A[3][3] = { { 0 } }, rhs[3] = { c1, c2, 0 };
                for (int c = 0; c < m; c++) {
                    A[0][c] = a->nk[c];
                    A[1][c] = b->nk[c];
                    if (m == 3) A[2][c] = cr[c];
                }
                if (m == 3) rhs[2] = fs_dot_n(3, cr, a->p0);
                if (!solve3(m, A, rhs, q)) continue;
                memcpy(lines[nl][0], q, sizeof q);
                memcpy(lines[nl][1], cr, sizeof cr);
                if (m == 2) memset(lines[nl][1], 0, sizeof cr); /* a point: u = 0 */
                nl++;
            } else if (m == 2) {
                double u[3] = { -a->nk[1], a->nk[0], 0 };
                memcpy(lines[nl][0], a->p0, sizeof q);
                memcpy(lines[nl][1], u, sizeof u);
                nl++;
            } else {
                /* one plane: the lines where it meets each facet plane of the two bodies */
                for (int side = 0; side < 2; side++) {
                    const touch_side *s = side ? b : a;
                    const hull *h = &H[s->o];
                    for (int f = 0; f < h->np && nl < 2 * MAX_PLANES; f++) {
                        double g[3] = { 0 }, off = h->o[f];
                        for (int r = 0; r < 3; r++) {
                            off -= h->n[f][r] * s->to_o->t[r];
                            for (int c = 0; c < 3; c++) g[c] += h->n[f][r] * s->to_o->L[r][c];
                        }
                        double u[3] = { a->nk[1] * g[2] - a->nk[2] * g[1], a->nk[2] * g[0] - a->nk[0] * g[2],
                                        a->nk[0] * g[1] - a->nk[1] * g[0] };
                        if (fs_dot_n(3, u, u) < 1e-16 * fs_dot_n(3, g, g)) continue;
                        double A[3][3] = { { a->nk[0], a->nk[1], a->nk[2] }, { g[0], g[1], g[2] }, { u[0], u[1], u[2] } };
                        double rhs[3] = { c1, off, fs_dot_n(3, u, a->p0) };
                        if (!solve3(3, A, rhs, lines[nl][0])) continue;
                        memcpy(lines[nl][1], u, sizeof u);
                        nl++;
                    }
                }
            }
            for (int l = 0; l < nl; l++) {
                const double *lq = lines[l][0], *lu = lines[l][1];
                bool point = fs_dot_n(m, lu, lu) == 0;
                double t0 = point ? 0 : -INFINITY, t1 = point ? 0 : INFINITY;
                if (!touch__clip_line(m, &H[a->o], a->to_o, lq, lu, eps, &t0, &t1) ||
                    !touch__clip_line(m, &H[b->o], b->to_o, lq, lu, eps, &t0, &t1) || !isfinite(t0) || !isfinite(t1))
                    continue;
                for (int end = 0; end < (point ? 1 : 2); end++) {
                    double x[3] = { 0 }, ya[3] = { 0 }, yb[3] = { 0 };
                    for (int c = 0; c < m; c++) x[c] = lq[c] + (end ? t1 : t0) * lu[c];
                    for (int c = 0; c < m; c++) {
                        ya[c] = fs_dot_n(m, a->to_o->L[c], x) + a->to_o->t[c];
                        yb[c] = fs_dot_n(m, b->to_o->L[c], x) + b->to_o->t[c];
                    }
                    int ia = touch__node(N, par, nn, m, a->o, ya, eps), ib = touch__node(N, par, nn, m, b->o, yb, eps);
                    if (ia < 0 || ib < 0) return; /* past the cap: only a stricter contact test */
                    int ra = uf_find(par, ia), rb = uf_find(par, ib);
                    if (ra != rb) par[ra] = rb;
                }
            }
        }
}

struct cc_touch {
    int m, nb, nn;
    node *N;
    int *root;           /* class of each node */
    unsigned char *pair; /* nb * nb */
    bool conflict;
    int conflict_body;
    double conflict_a[3], conflict_b[3];
    char why[720];
};

cc_touch *cc_touch_create(const fs_concat_problem *p)
{
    int m = p->m, nb = p->nb;
    cc_touch *t = calloc(1, sizeof *t);
    if (!t) return NULL;
    t->m = m;
    t->nb = nb;
    double scale = 0;
    for (int i = 0; i < nb; i++) scale = fmax(scale, p->b[i].radius);
    double eps = 1e-7 * scale;
    hull *H = malloc(sizeof(hull) * (size_t)(nb ? nb : 1));
    door_map(*M)[2] = malloc(sizeof *M * (size_t)(p->nd ? p->nd : 1));
    node *N = malloc(sizeof(node) * MAX_NODES);
    int *par = malloc(sizeof(int) * MAX_NODES);
    touch_side *S = malloc(sizeof(touch_side) * (size_t)(2 * p->nd + 1));
    t->pair = calloc((size_t)nb * (size_t)nb + 1, 1);
    if (!H || !M || !N || !par || !S || !t->pair) {
        free(H);
        free(M);
        free(N);
        free(par);
        free(S);
        cc_touch_destroy(t);
        return NULL;
    }
    for (int i = 0; i < nb; i++) body_hull(m, &p->b[i], eps, &H[i]);
    for (int d = 0; d < p->nd; d++) {
        const cc_door *dd = &p->d[d];
        M[d][0] = make_map(m, dd->np, (const double(*)[3])dd->pa, (const double(*)[3])dd->pb, dd->na, dd->nb);
        M[d][1] = make_map(m, dd->np, (const double(*)[3])dd->pb, (const double(*)[3])dd->pa, dd->nb, dd->na);
    }
    int nn = 0;
    for (int i = 0; i < nb; i++)
        for (int k = 0; k < p->b[i].nv && nn < MAX_NODES; k++) {
            node *q = &N[nn];
            q->body = i;
            for (int c = 0; c < 3; c++) q->x[c] = c < m ? p->b[i].v[k][c] : 0;
            par[nn] = nn;
            nn++;
        }
    int nsides = 0;
    for (int d = 0; d < p->nd; d++) {
        const cc_door *dd = &p->d[d];
        if (dd->replaced) continue;
        for (int side = 0; side < 2; side++) {
            if (!M[d][side].ok) continue;
            S[nsides++] = (touch_side){ .k = side ? dd->b : dd->a, .o = side ? dd->a : dd->b, .p0 = side ? dd->pb[0] : dd->pa[0], .nk = side ? dd->nb : dd->na, .to_o = &M[d][side] };
        }
    }
    touch__plane_pairs(m, S, nsides, H, eps, N, par, &nn);
    free(S);
    for (int head = 0; head < nn; head++) {
        for (int d = 0; d < p->nd; d++) {
            const cc_door *dd = &p->d[d];
            if (dd->replaced) continue;
            for (int side = 0; side < 2; side++) {
                int src = side ? dd->b : dd->a, dst = side ? dd->a : dd->b;
                if (N[head].body != src || !M[d][side].ok) continue;
                const double *p0 = side ? dd->pb[0] : dd->pa[0], *ns = side ? dd->nb : dd->na;
                double r[3];
                for (int c = 0; c < m; c++) r[c] = N[head].x[c] - p0[c];
                if (fabs(fs_dot_n(m, r, ns)) > eps) continue; /* not on this door's facet plane */
                double y[3] = { 0 };
                for (int c = 0; c < m; c++) y[c] = fs_dot_n(m, M[d][side].L[c], N[head].x) + M[d][side].t[c];
                if (!hull_inside(m, &H[dst], y, eps)) continue; /* lands beside the other body */
                int hit = -1;
                for (int q = 0; q < nn && hit < 0; q++) {
                    if (N[q].body != dst) continue;
                    double dd2 = 0;
                    for (int c = 0; c < m; c++) dd2 += (N[q].x[c] - y[c]) * (N[q].x[c] - y[c]);
                    if (dd2 <= eps * eps) hit = q;
                }
                if (hit < 0) {
                    /* past the cap a point is not followed: a missed pair only makes the contact
                     * test stricter, a missed conflict is still found by the solver's link test */
                    if (nn == MAX_NODES) continue;
                    hit = nn++;
                    N[hit].body = dst;
                    memcpy(N[hit].x, y, sizeof y);
                    par[hit] = hit;
                }
                int ra = uf_find(par, head), rb = uf_find(par, hit);
                if (ra != rb) par[ra] = rb;
            }
        }
    }
    for (int i = 0; i < nn; i++) par[i] = uf_find(par, i);
    /* classes: bodies that share a point, and bodies that meet themselves */
    for (int i = 0; i < nn; i++)
        for (int j = i + 1; j < nn; j++) {
            if (par[i] != par[j]) continue;
            int bi = N[i].body, bj = N[j].body;
            if (bi != bj) {
                t->pair[bi * nb + bj] = t->pair[bj * nb + bi] = 1;
                continue;
            }
            double d2 = 0;
            for (int c = 0; c < m; c++) d2 += (N[i].x[c] - N[j].x[c]) * (N[i].x[c] - N[j].x[c]);
            if (d2 <= eps * eps || t->conflict) continue;
            t->conflict = true;
            t->conflict_body = bi;
            memcpy(t->conflict_a, N[i].x, sizeof t->conflict_a);
            memcpy(t->conflict_b, N[j].x, sizeof t->conflict_b);
            char a[64], b[64], others[200] = "";
            fmt_point(m, N[i].x, a, sizeof a);
            fmt_point(m, N[j].x, b, sizeof b);
            size_t len = 0;
            for (int q = 0; q < nn && len + 80 < sizeof others; q++) {
                if (par[q] != par[i] || N[q].body == bi) continue;
                char pt[64];
                fmt_point(m, N[q].x, pt, sizeof pt);
                len += (size_t)snprintf(others + len, sizeof others - len, "%s%.20s %s", len ? ", " : "", p->b[N[q].body].name, pt);
            }
            snprintf(t->why, sizeof t->why,
                     "%.40s's points %s and %s (%.4g apart) are glued to one point of the manifold%s%s: "
                     "no rigid placement in any dimension brings them together",
                     p->b[bi].name, a, b, sqrt(d2), others[0] ? " through " : "", others);
        }
    t->N = N;
    t->root = par;
    t->nn = nn;
    free(H);
    free(M);
    return t;
}

void cc_touch_destroy(cc_touch *t)
{
    if (!t) return;
    free(t->N);
    free(t->root);
    free(t->pair);
    free(t);
}

bool cc_touch_pair(const cc_touch *t, int i, int j) { return t && i != j && t->pair[i * t->nb + j]; }

const char *cc_touch_conflict(const cc_touch *t) { return t && t->conflict ? t->why : NULL; }

bool cc_touch_conflict_points(const cc_touch *t, int *body, double a[3], double b[3])
{
    if (!t || !t->conflict) return false;
    *body = t->conflict_body;
    memcpy(a, t->conflict_a, sizeof t->conflict_a);
    memcpy(b, t->conflict_b, sizeof t->conflict_b);
    return true;
}

int cc_touch_shared(const cc_touch *t, int i, int j, double (*out)[3], int max)
{
    int cnt = 0;
    for (int a = 0; a < t->nn && cnt < max; a++) {
        if (t->N[a].body != i) continue;
        bool shared = false;
        for (int b = 0; b < t->nn && !shared; b++) shared = t->N[b].body == j && t->root[b] == t->root[a];
        if (shared) memcpy(out[cnt++], t->N[a].x, sizeof out[0]);
    }
    return cnt;
}

/* Vertices of {x : n_f . x <= o_f} (m-D): all m-subsets of the planes, kept when inside the rest. */
static int halfspace_verts(int m, const hull *h, double tol, double dup_eps, double (*out)[3], int max)
{
    int cnt = 0, np = h->np;
    for (int i = 0; i < np; i++)
        for (int j = (m >= 2 ? i + 1 : i); j < (m >= 2 ? np : i + 1); j++)
            for (int k = (m == 3 ? j + 1 : j); k < (m == 3 ? np : j + 1); k++) {
                int idx[3] = { i, j, k };
                double A[3][3] = { { 0 } }, rhs[3] = { 0 }, x[3] = { 0 };
                for (int r = 0; r < m; r++) {
                    for (int c = 0; c < m; c++) A[r][c] = h->n[idx[r]][c];
                    rhs[r] = h->o[idx[r]];
                }
                if (!solve3(m, A, rhs, x)) continue;
                bool in = true;
                for (int f = 0; f < np && in; f++) in = fs_dot_n(m, h->n[f], x) <= h->o[f] + tol;
                if (!in) continue;
                bool dup = false;
                for (int q = 0; q < cnt && !dup; q++) {
                    double s2 = 0;
                    for (int c = 0; c < m; c++) s2 += (out[q][c] - x[c]) * (out[q][c] - x[c]);
                    dup = s2 <= dup_eps * dup_eps;
                }
                if (dup) continue;
                if (cnt == max) return -1;
                memcpy(out[cnt], x, sizeof x);
                cnt++;
            }
    return cnt;
}

static double hull_width(int m, const cc_body *b, const hull *h)
{
    double width = INFINITY;
    for (int f = 0; f < h->np; f++) {
        double lo = INFINITY;
        for (int v = 0; v < b->nv; v++) lo = fmin(lo, fs_dot_n(m, h->n[f], b->v[v]));
        width = fmin(width, h->o[f] - lo);
    }
    return width;
}

/* The body with the neighbourhood of the points it shares by construction cut away: the part
 * beyond the plane, normal to the direction from their mean to the centroid, that clears every
 * shared point by rel times the body's width. The cut part must stay clear of the other body:
 * this accepts the forced contact and rejects any other (a room's edge lying on another's wall).
 * Returns the count, 0 if nothing is left or the cut is degenerate. */
int cc_clip_shared(int m, const cc_body *b, int ns, const double (*shared)[3], double rel, double (*out)[3], int max)
{
    if (ns < 1) return 0;
    hull *h = malloc(sizeof *h);
    if (!h) return 0;
    body_hull(m, b, 1e-7 * b->radius, h);
    double mean[3] = { 0 }, g[3] = { 0 };
    for (int k = 0; k < ns; k++)
        for (int c = 0; c < m; c++) mean[c] += shared[k][c] / ns;
    for (int c = 0; c < m; c++) g[c] = b->c[c] - mean[c];
    double l = sqrt(fs_dot_n(m, g, g));
    int cnt = 0;
    if (l > 1e-9 * b->radius && h->np < MAX_PLANES) {
        for (int c = 0; c < m; c++) g[c] /= l;
        double off = -INFINITY;
        for (int k = 0; k < ns; k++) off = fmax(off, fs_dot_n(m, g, shared[k]));
        off += rel * hull_width(m, b, h);
        for (int c = 0; c < 3; c++) h->n[h->np][c] = c < m ? -g[c] : 0; /* g.x >= off */
        h->o[h->np++] = -off;
        cnt = halfspace_verts(m, h, 1e-7 * b->radius, 1e-9 * b->radius, out, max);
    }
    free(h);
    return cnt > m ? cnt : 0;
}
