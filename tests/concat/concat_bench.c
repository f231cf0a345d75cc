/* concat_bench.c - the many-seed table (brief item 8): per case, success rate over N seeds,
 * iterations, wall time, final dimension, joints, largest residual link and penetration.
 * Not a ctest (slow); run: concat_bench [--seeds N] [--method lm|sim] [case ...] */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "concat_cases.h"

static void log_line(void *user, const char *line) { fprintf(stderr, "  %s: %s\n", (const char *)user, line); }

static int cmpi(const void *a, const void *b) { return *(const int *)a - *(const int *)b; }
static int cmpd(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

int main(int argc, char **argv)
{
    int seeds = 20;
    fs_concat_method method = FS_CONCAT_LM;
    const char *only[64];
    int nonly = 0;
    int verbose = 0;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--seeds") && i + 1 < argc) seeds = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--method") && i + 1 < argc) {
            i++;
            method = !strcmp(argv[i], "sim") ? FS_CONCAT_SIM : FS_CONCAT_LM;
        } else if (!strcmp(argv[i], "-v")) verbose++;
        else if (nonly < 64) only[nonly++] = argv[i];
    }
    printf("method: %s, seeds 1..%d\n", method == FS_CONCAT_SIM ? "sim (springs + collision resolution)" : "lm (Levenberg-Marquardt + contact penalty)", seeds);
    printf("| case | fig | m | success | attempts (med) | iterations (med) | wall s (med/max) | CPU s (med/max) | dim (min-max) | joints (min-max) | max link | max pen | overlap-free (indep.) | paper dim / joints |\n");
    printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (int c = 0; c < concat_ncases; c++) {
        const concat_case *cs = &concat_cases[c];
        if (nonly) {
            bool f = false;
            for (int k = 0; k < nonly; k++)
                if (!strcmp(only[k], cs->name)) f = true;
            if (!f) continue;
        }
        int ok = 0, *its = calloc((size_t)seeds, sizeof(int)), *att = calloc((size_t)seeds, sizeof(int));
        double *wt = calloc((size_t)seeds, sizeof(double)), *ct = calloc((size_t)seeds, sizeof(double));
        int dmin = 99, dmax = 0, jmin = 99, jmax = 0, nok = 0, clean = 0;
        double ml = 0, mp = 0;
        for (int s = 0; s < seeds; s++) {
            fs_concat_problem *p = cs->build();
            fs_concat_options o = { 0 };
            o.seed = (uint64_t)(s + 1);
            o.method = method;
            if (verbose > 1) {
                o.log = log_line;
                o.log_user = (void *)cs->name;
            }
            fs_concat_result r;
            fs_error err = { 0 };
            if (fs_concat_solve(p, &o, &r, &err) != FS_OK) fprintf(stderr, "%s seed %d: error: %s\n", cs->name, s + 1, err.msg);
            if (r.outcome == cs->expect && (cs->expect != FS_CONCAT_OK || (r.n <= cs->max_dim && r.njoints <= cs->max_joints))) ok++;
            if (verbose) fprintf(stderr, "%s seed %d: %s n=%d joints=%d link %.2g pen %.2g %.2fs: %s\n", cs->name, s + 1,
                                 fs_concat_outcome_name(r.outcome), r.n, r.njoints, r.max_link, r.max_pen, r.wall_s, r.message);
            its[s] = r.iterations;
            att[s] = r.attempts;
            wt[s] = r.wall_s;
            ct[s] = r.cpu_s;
            if (r.outcome == FS_CONCAT_OK) {
                if (r.n < dmin) dmin = r.n;
                if (r.n > dmax) dmax = r.n;
                if (r.njoints < jmin) jmin = r.njoints;
                if (r.njoints > jmax) jmax = r.njoints;
                if (r.max_link > ml) ml = r.max_link;
                if (r.max_pen > mp) mp = r.max_pen;
                /* the independent check of the tests: bodies eroded by 0.1% of their width */
                int skipped = 0;
                nok++;
                if (concat_case_overlaps(p, &r, 0.001, &skipped, NULL, 0) == 0 && skipped == 0) clean++;
            }
            fs_concat_result_free(&r);
            fs_concat_problem_destroy(p);
        }
        double wmax = 0, cmax = 0;
        for (int s = 0; s < seeds; s++) {
            if (wt[s] > wmax) wmax = wt[s];
            if (ct[s] > cmax) cmax = ct[s];
        }
        qsort(its, (size_t)seeds, sizeof(int), cmpi);
        qsort(att, (size_t)seeds, sizeof(int), cmpi);
        qsort(wt, (size_t)seeds, sizeof(double), cmpd);
        qsort(ct, (size_t)seeds, sizeof(double), cmpd);
        char pd[64];
        if (cs->paper_dim) snprintf(pd, sizeof pd, "%dD / %s", cs->paper_dim, cs->paper_joints < 0 ? "-" : (char[8]){ (char)('0' + cs->paper_joints), 0 });
        else snprintf(pd, sizeof pd, "%s", cs->expect == FS_CONCAT_IMPOSSIBLE ? "impossible" : "-");
        char dm[48] = "-", jm[48] = "-";
        if (dmax) {
            snprintf(dm, sizeof dm, "%d-%d", dmin, dmax);
            snprintf(jm, sizeof jm, "%d-%d", jmin, jmax);
        }
        char ov[32] = "-";
        if (nok) snprintf(ov, sizeof ov, "%d/%d", clean, nok);
        printf("| %s | %s | %d | %d/%d | %d | %d | %.3f / %.3f | %.3f / %.3f | %s | %s | %.1e | %.1e | %s | %s |\n", cs->name, cs->figure, cs->m, ok, seeds,
               att[seeds / 2], its[seeds / 2], wt[seeds / 2], wmax, ct[seeds / 2], cmax, dm, jm, ml, mp, ov, pd);
        fflush(stdout);
        free(its);
        free(att);
        free(wt);
        free(ct);
    }
    return 0;
}
