/* concat_picture.c - a picture of one of the paper's cases after concatenation, as the paper's
 * figures show them: 2-polytopes in R^3 filled (principal axes for higher n), joints grey.
 * Run: concat_picture CASE out.png [seed S]; prints the result line. Not a ctest. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "concat_cases.h"
#include "fs_image.h"
#include "fs_plot.h"

int main(int argc, char **argv)
{
    if (argc < 3) {
        fprintf(stderr, "usage: concat_picture CASE out.png [seed S]\n");
        return 2;
    }
    const concat_case *cs = concat_case_find(argv[1]);
    if (!cs) {
        fprintf(stderr, "concat_picture: no case \"%s\"\n", argv[1]);
        return 2;
    }
    fs_concat_options o = { 0 };
    o.seed = argc >= 5 && !strcmp(argv[3], "seed") ? strtoull(argv[4], NULL, 10) : 1;
    fs_concat_problem *p = cs->build();
    fs_concat_result r;
    fs_error err = { 0 };
    if (fs_concat_solve(p, &o, &r, &err) != FS_OK) {
        fprintf(stderr, "concat_picture: %s\n", err.msg);
        fs_concat_problem_destroy(p);
        return 1;
    }
    fs_concat_outcome st = r.outcome;
    printf("%s: %s\n", cs->name, r.message);
    int rc = 1;
    if (st != FS_CONCAT_OK) goto out;
    int m = fs_concat_problem_m(p), n = r.n, nb = r.nbodies;
    static const uint32_t palette[] = { 0xC04040, 0x4060C0, 0x40A050, 0xD09030, 0x9050B0, 0x30A0A0, 0xB06080, 0x808030 };
    fs_plot_shape *sh = calloc((size_t)nb, sizeof *sh);
    double *pts = calloc((size_t)nb * FS_CONCAT_MAX_VERTS * FS_NMAX, sizeof(double));
    int *edges = calloc((size_t)nb * 2 * 32, sizeof(int));
    fs_canvas *c = fs_canvas_create(800, 640, 0xFFFFFF);
    if (!sh || !pts || !edges || !c) goto done;
    for (int b = 0; b < nb; b++) {
        const double *v;
        int nv = fs_concat_body_verts(p, b, &v);
        double cen[3] = { 0 };
        for (int k = 0; k < nv; k++)
            for (int q = 0; q < m; q++) cen[q] += v[3 * k + q] / nv;
        int order[FS_CONCAT_MAX_VERTS];
        for (int k = 0; k < nv; k++) order[k] = k;
        if (m == 2) { /* convex polygon in order round its centre */
            for (int a = 1; a < nv; a++)
                for (int q = a; q > 0; q--) {
                    double a1 = atan2(v[3 * order[q - 1] + 1] - cen[1], v[3 * order[q - 1]] - cen[0]);
                    double a2 = atan2(v[3 * order[q] + 1] - cen[1], v[3 * order[q]] - cen[0]);
                    if (a1 <= a2) break;
                    int t = order[q];
                    order[q] = order[q - 1];
                    order[q - 1] = t;
                }
        }
        double *bp = pts + (size_t)b * FS_CONCAT_MAX_VERTS * FS_NMAX;
        for (int k = 0; k < nv; k++) {
            fs_vec l = fs_vzero();
            for (int q = 0; q < m; q++) l.v[q] = v[3 * order[k] + q];
            fs_vec x = fs_vadd(n, r.origin[b], fs_mvmul(n, n, &r.frame[b], l));
            for (int a = 0; a < n; a++) bp[k * n + a] = x.v[a];
        }
        int *be = edges + (size_t)b * 64, ne = 0;
        if (m != 2) /* segments (m = 1) and box edges (m = 3: vertices differing in one bit) */
            for (int i = 0; i < nv; i++)
                for (int j = i + 1; j < nv; j++) {
                    int d = order[i] ^ order[j];
                    if (ne < 32 && (m == 1 || (d && !(d & (d - 1))))) {
                        be[2 * ne] = i;
                        be[2 * ne + 1] = j;
                        ne++;
                    }
                }
        const char *nm = fs_concat_body_name(p, b);
        uint32_t col = !strncmp(nm, "joint_", 6) ? 0x909090 : palette[b % 8];
        sh[b] = (fs_plot_shape){ n, nv, bp, m == 2, ne, be, col };
    }
    char title[160];
    snprintf(title, sizeof title, "%s (%s): %d polytopes in R%d, %d joint(s)%s", cs->name, cs->figure, nb, n, r.njoints,
             n > 3 ? " (principal axes)" : "");
    fs_plot_shapes(c, nb, sh, title);
    if (fs_write_png_rgb8(argv[2], c->w, c->h, c->rgb, &err) == FS_OK) {
        printf("%s\n", argv[2]);
        rc = 0;
    } else fprintf(stderr, "concat_picture: %s\n", err.msg);
done:
    free(sh);
    free(pts);
    free(edges);
    fs_canvas_destroy(c);
out:
    fs_concat_result_free(&r);
    fs_concat_problem_destroy(p);
    return rc;
}
