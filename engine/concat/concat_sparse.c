/* concat_sparse.c - the damped normal equations of the LM solver, solved in the envelope of a
 * body ordering. H is made of P x P blocks, one block row per body, and a block (i, j) is nonzero
 * only when i and j are linked by a door or in contact. A dense Cholesky costs N^3/3 for
 * N = bodies x P (chain100: N = 500, 80% of the solve time in the profile), while the envelope of
 * a reverse Cuthill-McKee ordering of the body graph is a few blocks wide on chains and rings, so
 * the factorisation costs about N x (envelope width)^2. The ordering is recomputed each time the
 * graph changes (contacts come and go). */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "concat_internal.h"

void cc_env_free(cc_env *s)
{
    free(s->perm);
    free(s->pos);
    free(s->first);
    free(s->deg);
    free(s->adj);
    free(s->queue);
    free(s->A);
    free(s->b);
    free(s->graph);
    memset(s, 0, sizeof *s);
}

bool cc_env_init(cc_env *s, int nb, int P)
{
    memset(s, 0, sizeof *s);
    s->nb = nb;
    s->P = P;
    s->N = nb * P;
    size_t N = (size_t)s->N;
    s->perm = malloc(sizeof(int) * (size_t)nb);
    s->pos = malloc(sizeof(int) * (size_t)nb);
    s->deg = malloc(sizeof(int) * (size_t)nb);
    s->queue = malloc(sizeof(int) * (size_t)nb);
    s->adj = malloc(sizeof(int) * (size_t)nb * (size_t)nb);
    s->graph = calloc((size_t)nb * (size_t)nb, 1);
    s->first = malloc(sizeof(int) * N);
    s->A = malloc(sizeof(double) * N * N);
    s->b = malloc(sizeof(double) * N);
    if (!s->perm || !s->pos || !s->deg || !s->queue || !s->adj || !s->graph || !s->first || !s->A || !s->b) {
        cc_env_free(s);
        return false;
    }
    s->ordered = false;
    return true;
}

/* Reverse Cuthill-McKee on the body graph g (nb x nb, symmetric, 0/1), one component after the
 * other, each started from a body of smallest degree. Only redone when g differs from the last. */
void cc_env_order(cc_env *s, const unsigned char *g)
{
    int nb = s->nb;
    if (s->ordered && !memcmp(s->graph, g, (size_t)nb * (size_t)nb)) return;
    memcpy(s->graph, g, (size_t)nb * (size_t)nb);
    for (int i = 0; i < nb; i++) {
        int d = 0;
        for (int j = 0; j < nb; j++)
            if (j != i && g[i * nb + j]) s->adj[i * nb + d++] = j;
        s->deg[i] = d;
    }
    for (int i = 0; i < nb; i++) s->pos[i] = -1;
    int head = 0, tail = 0;
    while (tail < nb) {
        int start = -1;
        for (int i = 0; i < nb; i++)
            if (s->pos[i] < 0 && (start < 0 || s->deg[i] < s->deg[start])) start = i;
        s->queue[tail++] = start;
        s->pos[start] = 0;
        while (head < tail) {
            int v = s->queue[head++];
            int t0 = tail;
            for (int k = 0; k < s->deg[v]; k++) {
                int u = s->adj[v * nb + k];
                if (s->pos[u] < 0) {
                    s->pos[u] = 0;
                    s->queue[tail++] = u;
                }
            }
            /* neighbours by increasing degree (insertion sort: few of them) */
            for (int a = t0 + 1; a < tail; a++)
                for (int b = a; b > t0 && s->deg[s->queue[b - 1]] > s->deg[s->queue[b]]; b--) {
                    int t = s->queue[b];
                    s->queue[b] = s->queue[b - 1];
                    s->queue[b - 1] = t;
                }
        }
    }
    for (int k = 0; k < nb; k++) {
        s->perm[k] = s->queue[nb - 1 - k];
        s->pos[s->perm[k]] = k;
    }
    int P = s->P;
    for (int k = 0; k < nb; k++) {
        int i = s->perm[k], f = k;
        for (int q = 0; q < s->deg[i]; q++)
            if (s->pos[s->adj[i * nb + q]] < f) f = s->pos[s->adj[i * nb + q]];
        for (int x = 0; x < P; x++) s->first[k * P + x] = f * P;
    }
    s->ordered = true;
}

/* Solve (H + lambda (diag H + 1e-6 dmax) + 1e-14) dx = -g in the envelope of the ordering.
 * H and g are in body order (dense storage, only the blocks of the graph read). false: not
 * positive definite (the caller raises lambda). */
bool cc_env_solve(cc_env *s, const double *H, const double *g, double lambda, double dmax, double *dx)
{
    int N = s->N, P = s->P;
    double *A = s->A, *b = s->b;
    for (int i = 0; i < N; i++) {
        int oi = s->perm[i / P] * P + i % P;
        for (int j = s->first[i]; j <= i; j++) {
            int oj = s->perm[j / P] * P + j % P;
            A[(size_t)i * N + j] = H[(size_t)oi * N + oj];
        }
        A[(size_t)i * N + i] += lambda * (H[(size_t)oi * N + oi] + 1e-6 * dmax) + 1e-14;
        b[i] = -g[oi];
    }
    for (int i = 0; i < N; i++) {
        int fi = s->first[i];
        double *Ai = A + (size_t)i * N;
        for (int j = fi; j <= i; j++) {
            const double *Aj = A + (size_t)j * N;
            int k0 = fi > s->first[j] ? fi : s->first[j];
            double t = Ai[j];
            for (int k = k0; k < j; k++) t -= Ai[k] * Aj[k];
            if (j < i) Ai[j] = t / Aj[j];
            else {
                if (!(t > 0)) return false;
                Ai[i] = sqrt(t);
            }
        }
    }
    for (int i = 0; i < N; i++) {
        const double *Ai = A + (size_t)i * N;
        double t = b[i];
        for (int k = s->first[i]; k < i; k++) t -= Ai[k] * b[k];
        b[i] = t / Ai[i];
    }
    for (int i = N - 1; i >= 0; i--) {
        const double *Ai = A + (size_t)i * N;
        b[i] /= Ai[i];
        for (int k = s->first[i]; k < i; k++) b[k] -= Ai[k] * b[i];
    }
    for (int i = 0; i < N; i++) dx[s->perm[i / P] * P + i % P] = b[i];
    return true;
}
