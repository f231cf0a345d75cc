/* concat_cases.c - builders for the paper's examples; see concat_cases.h. Boxes use the world's
 * canonical facets (0 -x, 1 +x, 2 -y, 3 +y, 4 -z, 5 +z); a door maps a's patch points by an affine
 * map M x + t to b's local coordinates. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "concat_cases.h"

/* corners of facet f of the box [0,s]^m, in cyclic order */
static int facet_pts(int m, const double *s, int f, double *out)
{
    int ax = f / 2;
    double fix = (f & 1) ? s[ax] : 0;
    if (m == 1) {
        out[0] = fix;
        return 1;
    }
    if (m == 2) {
        int o = 1 - ax;
        for (int k = 0; k < 2; k++) {
            out[k * 2 + ax] = fix;
            out[k * 2 + o] = k ? s[o] : 0;
        }
        return 2;
    }
    int o1 = ax == 0 ? 1 : 0, o2 = ax == 2 ? 1 : 2;
    static const int cy[4][2] = { { 0, 0 }, { 1, 0 }, { 1, 1 }, { 0, 1 } };
    for (int k = 0; k < 4; k++) {
        out[k * 3 + ax] = fix;
        out[k * 3 + o1] = cy[k][0] ? s[o1] : 0;
        out[k * 3 + o2] = cy[k][1] ? s[o2] : 0;
    }
    return 4;
}

static void map_pts(int m, int np, const double *in, const double *M, const double *t, double *out)
{
    for (int k = 0; k < np; k++)
        for (int i = 0; i < m; i++) {
            double v = t ? t[i] : 0;
            for (int j = 0; j < m; j++) v += M[i * m + j] * in[k * m + j];
            out[k * m + i] = v;
        }
}

/* The builder calls of the cases: an error is a bug of the case, said on stderr; -1 then makes
 * the next call fail too and the test report it. */
static int cases__box(fs_concat_problem *p, const char *name, const double *size)
{
    int i = -1;
    fs_error err = { 0 };
    if (fs_concat_add_box(p, name, size, &i, &err) != FS_OK) fprintf(stderr, "concat_cases: %s\n", err.msg);
    return i;
}

static int cases__door(fs_concat_problem *p, int a, int b, int np, const double *pa, const double *pb)
{
    int i = -1;
    fs_error err = { 0 };
    if (fs_concat_add_door(p, a, b, np, pa, pb, &i, &err) != FS_OK) fprintf(stderr, "concat_cases: %s\n", err.msg);
    return i;
}

static const double I3[9] = { 1, 0, 0, 0, 1, 0, 0, 0, 1 };
static const double I2[4] = { 1, 0, 0, 1 };

static int glue(fs_concat_problem *p, int a, const double *sa, int fa, int b, const double *M, const double *t)
{
    int m = fs_concat_problem_m(p);
    double pa[12], pb[12];
    int np = facet_pts(m, sa, fa, pa);
    map_pts(m, np, pa, M, t, pb);
    return cases__door(p, a, b, np, pa, pb);
}

/* translation gluing of +x of a to -x of b */
static int glue_x(fs_concat_problem *p, int a, const double *sa, int b)
{
    int m = fs_concat_problem_m(p);
    double t[3] = { -sa[0], 0, 0 };
    return glue(p, a, sa, 1, b, m == 3 ? I3 : m == 2 ? I2
                                                     : I3,
                t);
}

/* Fig. 8 / Fig. 14: three rooms meeting like three faces of a cube corner (x height for m = 3). */
static fs_concat_problem *house(int m)
{
    fs_concat_problem *p = fs_concat_problem_create(m);
    double s[3] = { 1, 1, 1 };
    int A = cases__box(p, "red", s), B = cases__box(p, "blue", s), C = cases__box(p, "gray", s);
    /* A.-x (0,y,z) -> B (y,0,z); A.-y -> C.-y identity; B.-x -> C.-x identity */
    double M2[4] = { 0, 1, 0, 0 }, M3[9] = { 0, 1, 0, 0, 0, 0, 0, 0, 1 };
    glue(p, A, s, 0, B, m == 3 ? M3 : M2, NULL);
    glue(p, A, s, 2, C, m == 3 ? I3 : I2, NULL);
    glue(p, B, s, 0, C, m == 3 ? I3 : I2, NULL);
    return p;
}
static fs_concat_problem *house2(void) { return house(2); }
static fs_concat_problem *house3(void) { return house(3); }

/* Fig. 9: the house plus a 3x3 front yard glued to the red room's free +x wall. The door leaves the
 * first 0.2 of that wall closed: the wall's end (1,0) is the gray room's corner, and a yard whose
 * edge ran through it would touch the gray room there in every dimension. */
static fs_concat_problem *house_yard(void)
{
    fs_concat_problem *p = house(2);
    double sy[2] = { 3, 3 };
    int Y = cases__box(p, "yard", sy);
    double pa[4] = { 1, 0.2, 1, 1 }, pb[4] = { 0, 0, 0, 0.8 };
    cases__door(p, 0, Y, 2, pa, pb);
    return p;
}

/* Fig. 10: a band of eight rooms, each +x glued to the next one's -x. */
static fs_concat_problem *band8(void)
{
    fs_concat_problem *p = fs_concat_problem_create(2);
    double s[2] = { 1, 1 };
    char nm[16];
    for (int i = 0; i < 8; i++) {
        snprintf(nm, sizeof nm, "room%d", i);
        cases__box(p, nm, s);
    }
    for (int i = 0; i < 8; i++) glue_x(p, i, s, (i + 1) % 8);
    return p;
}

/* Fig. 11 / Fig. 1: red +x -> blue -x and blue +x -> red -x (a periodic pair). */
static fs_concat_problem *red_blue(int m)
{
    fs_concat_problem *p = fs_concat_problem_create(m);
    double s[3] = { 1, 1, 1 };
    int R = cases__box(p, "red", s), B = cases__box(p, "blue", s);
    glue_x(p, R, s, B);
    glue_x(p, B, s, R);
    return p;
}
static fs_concat_problem *red_blue2(void) { return red_blue(2); }
static fs_concat_problem *red_blue3(void) { return red_blue(3); }

/* Fig. 17: a dark room (2x2) with a window (width 1) in the middle of each wall, each opening into a
 * wide outdoor space (6 wide, 4 deep) through a patch in the middle of its near edge. */
static fs_concat_problem *seasons(int m)
{
    fs_concat_problem *p = fs_concat_problem_create(m);
    double sr[3] = { 2, 2, 2 }, ss[3] = { 6, 4, 6 };
    int room = cases__box(p, "dark", sr);
    static const char *nm[4] = { "spring", "summer", "autumn", "winter" };
    static const double nrm[4][2] = { { 1, 0 }, { 0, 1 }, { -1, 0 }, { 0, -1 } };
    for (int k = 0; k < 4; k++) {
        int s = cases__box(p, nm[k], ss);
        double nx = nrm[k][0], ny = nrm[k][1];
        double wc[2] = { 1 + nx, 1 + ny }; /* window centre on the wall */
        double tx = -ny, ty = nx;          /* along the wall */
        /* rotation taking the outward wall normal to the season's inward +y */
        double Rm[2][2] = { { ny, -nx }, { nx, ny } };
        double t[2] = { 3 - (Rm[0][0] * wc[0] + Rm[0][1] * wc[1]), 0 - (Rm[1][0] * wc[0] + Rm[1][1] * wc[1]) };
        if (m == 2) {
            double pa[4] = { wc[0] - 0.5 * tx, wc[1] - 0.5 * ty, wc[0] + 0.5 * tx, wc[1] + 0.5 * ty };
            double M[4] = { Rm[0][0], Rm[0][1], Rm[1][0], Rm[1][1] };
            double pb[4];
            map_pts(2, 2, pa, M, t, pb);
            cases__door(p, room, s, 2, pa, pb);
        } else {
            double pa[12];
            static const double cz[4][2] = { { -0.5, 0.5 }, { 0.5, 0.5 }, { 0.5, 1.5 }, { -0.5, 1.5 } };
            for (int q = 0; q < 4; q++) {
                pa[q * 3 + 0] = wc[0] + cz[q][0] * tx;
                pa[q * 3 + 1] = wc[1] + cz[q][0] * ty;
                pa[q * 3 + 2] = cz[q][1];
            }
            double M[9] = { Rm[0][0], Rm[0][1], 0, Rm[1][0], Rm[1][1], 0, 0, 0, 1 };
            double t3[3] = { t[0], t[1], 2 };
            double pb[12];
            map_pts(3, 4, pa, M, t3, pb);
            cases__door(p, room, s, 4, pa, pb);
        }
    }
    return p;
}
static fs_concat_problem *seasons2(void) { return seasons(2); }
static fs_concat_problem *seasons3(void) { return seasons(3); }

/* Fig. 18e: four rooms around one pillar in a circular list. Each room is [0,2] x [0,1] (x height
 * for m = 3) with the pillar at the middle of its -y wall; the left part of that wall (x < 0.8) of
 * room k opens into the right part (x > 1.2) of room k+1, turning half way round the pillar
 * (x, y) -> (2 - x, -y). Going round the pillar once visits two rooms, so the list of four is a
 * cone of 720 degrees. */
static fs_concat_problem *pillared(int m)
{
    fs_concat_problem *p = fs_concat_problem_create(m);
    double s[3] = { 2, 1, 1 };
    char nm[16];
    static const char *names[4] = { "bunny", "dragon", "third", "fourth" };
    for (int k = 0; k < 4; k++) {
        snprintf(nm, sizeof nm, "%s", names[k]);
        cases__box(p, nm, s);
    }
    for (int k = 0; k < 4; k++) {
        if (m == 2) {
            double pa[4] = { 0, 0, 0.8, 0 }, pb[4] = { 2, 0, 1.2, 0 };
            cases__door(p, k, (k + 1) % 4, 2, pa, pb);
        } else {
            double pa[12] = { 0, 0, 0, 0.8, 0, 0, 0.8, 0, 1, 0, 0, 1 };
            double pb[12] = { 2, 0, 0, 1.2, 0, 0, 1.2, 0, 1, 2, 0, 1 };
            cases__door(p, k, (k + 1) % 4, 4, pa, pb);
        }
    }
    return p;
}
static fs_concat_problem *pillared2(void) { return pillared(2); }
static fs_concat_problem *pillared3(void) { return pillared(3); }

/* Fig. 20a: six polytopes at the vertices of an octahedron, each joined to its four neighbours.
 * The correspondences are those of the faces of a cube (the octahedron's dual); for m = 3 each face
 * is thickened to a box (cube surface x [0,1]). */
static fs_concat_problem *octa(int m)
{
    fs_concat_problem *p = fs_concat_problem_create(m);
    double s[3] = { 1, 1, 1 };
    char nm[16];
    for (int f = 0; f < 6; f++) {
        snprintf(nm, sizeof nm, "octa%d", f);
        cases__box(p, nm, s);
    }
    for (int f = 0; f < 6; f++)
        for (int g = f + 1; g < 6; g++) {
            int af = f / 2, ag = g / 2;
            if (af == ag) continue;
            double sf = f & 1, sg = g & 1;
            int third = 3 - af - ag;
            double pa[12], pb[12];
            int np = 0;
            for (int e = 0; e < 2; e++)
                for (int w = 0; w < (m == 3 ? 2 : 1); w++) {
                    double X[3];
                    X[af] = sf;
                    X[ag] = sg;
                    X[third] = e;
                    /* local coords of face f: the two other axes in increasing order */
                    int uf[2], ug[2], c = 0;
                    for (int a = 0; a < 3; a++)
                        if (a != af) uf[c++] = a;
                    c = 0;
                    for (int a = 0; a < 3; a++)
                        if (a != ag) ug[c++] = a;
                    pa[np * m + 0] = X[uf[0]];
                    pa[np * m + 1] = X[uf[1]];
                    pb[np * m + 0] = X[ug[0]];
                    pb[np * m + 1] = X[ug[1]];
                    if (m == 3) {
                        pa[np * m + 2] = w;
                        pb[np * m + 2] = w;
                    }
                    np++;
                }
            if (m == 3) { /* cyclic order: (e0,w0) (e1,w0) (e1,w1) (e0,w1) */
                double ta[12], tb[12];
                static const int ord[4] = { 0, 2, 3, 1 };
                for (int k = 0; k < 4; k++)
                    for (int q = 0; q < 3; q++) {
                        ta[k * 3 + q] = pa[ord[k] * 3 + q];
                        tb[k * 3 + q] = pb[ord[k] * 3 + q];
                    }
                memcpy(pa, ta, sizeof ta);
                memcpy(pb, tb, sizeof tb);
            }
            cases__door(p, f, g, np, pa, pb);
        }
    return p;
}
static fs_concat_problem *octa2(void) { return octa(2); }
static fs_concat_problem *octa3(void) { return octa(3); }

/* Fig. 20b: a ring of a long (3) and two short (1) rooms: the triangle 3, 1, 1 cannot close. */
static fs_concat_problem *impossible(void)
{
    fs_concat_problem *p = fs_concat_problem_create(2);
    double sl[2] = { 3, 1 }, ss[2] = { 1, 1 };
    int L = cases__box(p, "long", sl), S1 = cases__box(p, "short1", ss), S2 = cases__box(p, "short2", ss);
    glue_x(p, L, sl, S1);
    glue_x(p, S1, ss, S2);
    glue_x(p, S2, ss, L);
    return p;
}

/* Fig. 21: a closed chain of 100 unit segments (1-polytopes) in 2D. */
static fs_concat_problem *chain100(void)
{
    fs_concat_problem *p = fs_concat_problem_create(1);
    double s[1] = { 1 };
    char nm[16];
    for (int i = 0; i < 100; i++) {
        snprintf(nm, sizeof nm, "seg%d", i);
        cases__box(p, nm, s);
    }
    for (int i = 0; i < 100; i++) {
        double a = 1, b = 0;
        cases__door(p, i, (i + 1) % 100, 1, &a, &b);
    }
    return p;
}

/* max_dim / max_joints: what we measured over 20 seeds (docs/concat.md), never more than the paper's */
const concat_case concat_cases[] = {
    { "house", "Fig. 8", 2, house2, 3, 0, 3, 0, FS_CONCAT_OK },
    { "house_yard", "Fig. 9", 2, house_yard, 3, 0, 3, 0, FS_CONCAT_OK },
    { "band8", "Fig. 10", 2, band8, 3, 0, 3, 0, FS_CONCAT_OK },
    { "red_blue", "Fig. 11", 2, red_blue2, 3, 2, 3, 1, FS_CONCAT_OK },
    { "seasons", "Fig. 17", 2, seasons2, 4, 4, 4, 0, FS_CONCAT_OK },
    { "pillared", "Fig. 18e", 2, pillared2, 4, 4, 3, 0, FS_CONCAT_OK },
    { "octahedral", "Fig. 20a", 2, octa2, 0, -1, 3, 0, FS_CONCAT_OK },
    { "impossible", "Fig. 20b", 2, impossible, 0, -1, 5, 0, FS_CONCAT_IMPOSSIBLE },
    { "chain100", "Fig. 21", 1, chain100, 3, 0, 3, 0, FS_CONCAT_OK },
    { "house3", "Fig. 14", 3, house3, 4, 0, 4, 0, FS_CONCAT_OK },
    { "red_blue3", "Fig. 13", 3, red_blue3, 4, 2, 4, 1, FS_CONCAT_OK },
    { "seasons3", "Fig. 17", 3, seasons3, 5, 4, 5, 0, FS_CONCAT_OK },
    { "pillared3", "Fig. 18", 3, pillared3, 5, 4, 4, 0, FS_CONCAT_OK },
    { "octahedral3", "Fig. 20a", 3, octa3, 6, -1, 4, 0, FS_CONCAT_OK },
};
const int concat_ncases = (int)(sizeof concat_cases / sizeof concat_cases[0]);

const concat_case *concat_case_find(const char *name)
{
    for (int i = 0; i < concat_ncases; i++)
        if (!strcmp(concat_cases[i].name, name)) return &concat_cases[i];
    return NULL;
}

/* A convex 3-body that is not a box (a piece of an oblique cut): eroded by e = rel times its
 * smallest width, by moving every facet plane of its hull e inwards and taking the vertices of the
 * shifted planes (every triple that meets inside all of them); up to FS_CONCAT_MAX_VERTS. */
static int eroded_general(const fs_concat_problem *p, const fs_concat_result *r, int b, double rel, fs_vec *out)
{
    const double *v;
    int nv = fs_concat_body_verts(p, b, &v), n = r->n;
    double pn[64][3], po[64];
    int np = 0;
    double ext = 0;
    for (int i = 0; i < nv; i++)
        for (int j = 0; j < nv; j++)
            for (int k = 0; k < 3; k++) ext = fmax(ext, fabs(v[3 * i + k] - v[3 * j + k]));
    double eps = 1e-9 * (ext + 1);
    for (int i = 0; i < nv; i++) /* facet planes: through 3 vertices with all on one side */
        for (int j = i + 1; j < nv; j++)
            for (int k = j + 1; k < nv; k++) {
                double e1[3], e2[3], c[3];
                for (int q = 0; q < 3; q++) {
                    e1[q] = v[3 * j + q] - v[3 * i + q];
                    e2[q] = v[3 * k + q] - v[3 * i + q];
                }
                c[0] = e1[1] * e2[2] - e1[2] * e2[1];
                c[1] = e1[2] * e2[0] - e1[0] * e2[2];
                c[2] = e1[0] * e2[1] - e1[1] * e2[0];
                double l = sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
                if (l < 1e-9 * ext * ext) continue;
                for (int q = 0; q < 3; q++) c[q] /= l;
                double o = c[0] * v[3 * i] + c[1] * v[3 * i + 1] + c[2] * v[3 * i + 2];
                int above = 0, below = 0;
                for (int q = 0; q < nv; q++) {
                    double d = c[0] * v[3 * q] + c[1] * v[3 * q + 1] + c[2] * v[3 * q + 2] - o;
                    above += d > eps;
                    below += d < -eps;
                }
                if (above && below) continue;
                double sg = above ? -1 : 1;
                bool dup = false;
                for (int q = 0; q < np && !dup; q++)
                    dup = fabs(pn[q][0] - sg * c[0]) + fabs(pn[q][1] - sg * c[1]) + fabs(pn[q][2] - sg * c[2]) < 1e-9 && fabs(po[q] - sg * o) < eps;
                if (dup || np >= 64) continue;
                for (int q = 0; q < 3; q++) pn[np][q] = sg * c[q];
                po[np++] = sg * o;
            }
    /* the smallest width: over facet normals, the extent of the body along it */
    double width = INFINITY;
    for (int q = 0; q < np; q++) {
        double lo = INFINITY;
        for (int i = 0; i < nv; i++) lo = fmin(lo, pn[q][0] * v[3 * i] + pn[q][1] * v[3 * i + 1] + pn[q][2] * v[3 * i + 2]);
        width = fmin(width, po[q] - lo);
    }
    double e = rel * width;
    int cnt = 0;
    for (int a = 0; a < np; a++)
        for (int bq = a + 1; bq < np; bq++)
            for (int c = bq + 1; c < np; c++) {
                fs_mat A = fs_mzero();
                fs_vec rhs = fs_vzero(), x;
                int idx[3] = { a, bq, c };
                for (int q = 0; q < 3; q++) {
                    for (int k = 0; k < 3; k++) A.m[q][k] = pn[idx[q]][k];
                    rhs.v[q] = po[idx[q]] - e;
                }
                if (fabs(fs_mdet(3, &A)) < 1e-9 || fs_solve(3, &A, rhs, &x) != FS_MATH_OK) continue;
                bool in = true;
                for (int q = 0; q < np && in; q++) in = pn[q][0] * x.v[0] + pn[q][1] * x.v[1] + pn[q][2] * x.v[2] <= po[q] - e + eps;
                if (!in) continue;
                bool dup = false;
                for (int q = 0; q < cnt && !dup; q++) dup = fs_vdist(3, out[q], x) < eps;
                if (dup || cnt >= FS_CONCAT_MAX_VERTS) continue;
                out[cnt++] = x;
            }
    for (int i = 0; i < cnt; i++) {
        fs_vec q = fs_vzero();
        for (int k = 0; k < 3; k++) q.v[k] = out[i].v[k];
        out[i] = fs_vadd(n, r->origin[b], fs_mvmul(n, n, &r->frame[b], q));
    }
    return cnt;
}

static bool eroded_box(const fs_concat_problem *p, const fs_concat_result *r, int b, double rel, fs_vec *out)
{
    int m = fs_concat_problem_m(p), n = r->n;
    const double *v;
    int nv = fs_concat_body_verts(p, b, &v);
    if (nv != 1 << m) return false;
    double lo[3], hi[3];
    for (int k = 0; k < m; k++) {
        lo[k] = INFINITY;
        hi[k] = -INFINITY;
    }
    for (int i = 0; i < nv; i++)
        for (int k = 0; k < m; k++) {
            lo[k] = fmin(lo[k], v[3 * i + k]);
            hi[k] = fmax(hi[k], v[3 * i + k]);
        }
    double ext = INFINITY;
    for (int k = 0; k < m; k++) ext = fmin(ext, hi[k] - lo[k]);
    double e = rel * ext, tol = 1e-9 * (ext + 1);
    for (int i = 0; i < nv; i++) {
        fs_vec q = fs_vzero();
        for (int k = 0; k < m; k++) {
            double x = v[3 * i + k];
            if (fabs(x - lo[k]) < tol) q.v[k] = x + e;
            else if (fabs(x - hi[k]) < tol) q.v[k] = x - e;
            else return false; /* not a box */
        }
        out[i] = fs_vadd(n, r->origin[b], fs_mvmul(n, n, &r->frame[b], q));
    }
    return true;
}

int concat_case_overlaps(const fs_concat_problem *p, const fs_concat_result *r, double rel, int *skipped,
                         char *msg, size_t msg_size)
{
    int nb = r->nbodies, n = r->n, bad = 0, skip = 0;
    if (msg && msg_size) msg[0] = 0;
    fs_vec *w = calloc((size_t)nb * FS_CONCAT_MAX_VERTS, sizeof(fs_vec));
    int *cnt = calloc((size_t)nb, sizeof(int));
    int m = fs_concat_problem_m(p);
    if (!w || !cnt) {
        free(w);
        free(cnt);
        return -1;
    }
    for (int b = 0; b < nb; b++) {
        if (eroded_box(p, r, b, rel, w + FS_CONCAT_MAX_VERTS * b)) cnt[b] = 1 << m;
        else if (m == 3) cnt[b] = eroded_general(p, r, b, rel, w + FS_CONCAT_MAX_VERTS * b);
        skip += cnt[b] < m + 1;
    }
    for (int i = 0; i < nb; i++)
        for (int j = i + 1; j < nb; j++) {
            if (cnt[i] < m + 1 || cnt[j] < m + 1) continue;
            fs_vec u, wa, wb;
            double phi = fs_concat_signed_dist(n, cnt[i], w + FS_CONCAT_MAX_VERTS * i, cnt[j], w + FS_CONCAT_MAX_VERTS * j, &u, &wa, &wb);
            if (phi < 0) continue;
            if (!bad && msg && msg_size)
                snprintf(msg, msg_size, "%s and %s overlap by %.3g after erosion", fs_concat_body_name(p, i),
                         fs_concat_body_name(p, j), phi);
            bad++;
        }
    free(w);
    free(cnt);
    if (skipped) *skipped = skip;
    return bad;
}
