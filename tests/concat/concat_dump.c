/* concat_dump.c - every output of a solve, bit for bit: outcome, dimension, joints, counts, the
 * residuals and every pose in hex floats, for each case of tests/concat and seeds 1..N. Two builds
 * give the same dump exactly when their solves are the same (bench/concat_same.sh compares them).
 * Usage: concat_dump [--seeds N] [case ...]; FS_CONCAT_OLD_API builds it against the API before
 * fs_concat_solve returned an fs_status (to dump a build from before that change). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "concat_cases.h"

int main(int argc, char **argv)
{
    int seeds = 3;
    const char *only[64];
    int nonly = 0;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--seeds") && i + 1 < argc) seeds = atoi(argv[++i]);
        else if (nonly < 64) only[nonly++] = argv[i];
    }
    for (int c = 0; c < concat_ncases; c++) {
        const concat_case *cs = &concat_cases[c];
        if (nonly) {
            bool f = false;
            for (int k = 0; k < nonly; k++)
                if (!strcmp(only[k], cs->name)) f = true;
            if (!f) continue;
        }
        for (int s = 0; s < seeds; s++) {
            fs_concat_problem *p = cs->build();
            fs_concat_options o = { 0 };
            o.seed = (uint64_t)(s + 1);
            fs_concat_result r;
#ifdef FS_CONCAT_OLD_API
            fs_concat_solve(p, &o, &r);
            int outcome = (int)r.status;
#else
            if (fs_concat_solve(p, &o, &r, NULL) != FS_OK) printf("error\n");
            int outcome = (int)r.outcome;
#endif
            printf("%s seed %d: outcome %d n %d bodies %d joints %d attempts %d iterations %d dims %d link %a pen %a scale %a\n",
                   cs->name, s + 1, outcome, r.n, r.nbodies, r.njoints, r.attempts, r.iterations, r.dims_tried, r.max_link,
                   r.max_pen, r.scale);
            printf("  message: %s\n", r.message);
            for (int j = 0; j < r.njoints; j++)
                printf("  joint %s door %d a %d b %d body %d t %a: %s\n", r.joints[j].name, r.joints[j].door, r.joints[j].a,
                       r.joints[j].b, r.joints[j].body, r.joints[j].thickness, r.joints[j].reason);
            for (int b = 0; b < r.nbodies && r.origin; b++) {
                printf("  body %d origin", b);
                for (int k = 0; k < r.n; k++) printf(" %a", r.origin[b].v[k]);
                printf(" frame");
                for (int i = 0; i < r.n; i++)
                    for (int k = 0; k < r.n; k++) printf(" %a", r.frame[b].m[i][k]);
                printf("\n");
            }
            fflush(stdout);
            fs_concat_result_free(&r);
            fs_concat_problem_destroy(p);
        }
    }
    return 0;
}
