/* cmd_concat.c - `foldspace concat LEVEL -o OUT.json`: compute the polytopes' poses in R^n (paper
 * Section 5) and write the level with them; optionally the Fig. 15 convergence plot and a picture.
 * Declared in fs_commands.h as int fs_cmd_concat(int argc, char **argv), argv[0] = "concat". */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "fs_commands.h"
#include "fs_concat.h"
#include "fs_image.h"
#include "fs_io.h"
#include "fs_level.h"
#include "fs_nav.h"
#include "fs_plot.h"

static void usage(FILE *f)
{
    fprintf(f,
            "usage: foldspace concat LEVEL -o OUT.json [options]\n"
            "  --seed S          random initial poses (default 1; same seed, same result)\n"
            "  --dim N           first embedding dimension to try (default m+1)\n"
            "  --dim-max N       last dimension before joints are made (default m+2, at most 8)\n"
            "  --method lm|sim   Levenberg-Marquardt with contact penalty (default) or the paper's\n"
            "                    rigid-body springs + collision resolution\n"
            "  --restarts K      attempts per dimension (default 8)\n"
            "  --allow-joints    where no cut of a box across a designed loop lets the level concatenate,\n"
            "                    make joint polytopes (Section 5.2: rooms that were not designed) and\n"
            "                    say which loop could not be kept; default: never (exit 4 instead)\n"
            "  --no-joints       never create joint polytopes (the default)\n"
            "  --no-split        report a box that the gluing makes meet itself as impossible (with\n"
            "                    the proof) instead of cutting it in 3 slabs: the same manifold\n"
            "  --keep-joints     keep every joint made (default: after a success each joint is\n"
            "                    taken out in turn and dropped if the rest still concatenates)\n"
            "  --plot conv.png   Fig. 15: mean min distance of mating facets and mean penetration\n"
            "  --picture res.png projection of the result (2-polytopes in 3D; principal axes for higher n;\n"
            "                    coloured by room, cuts black, joints grey)\n"
            "  --turntable out_%%03d.png N  N frames turning the projection through the extra dimensions\n"
            "  --quiet           no progress lines\n"
            "  --content DIR     content root: the level's asset files (sky maps) must lie inside DIR\n"
            "  --game FILE       the guides whose walks cuts keep away from (default: LEVEL.game.json\n"
            "                    beside the level, when there is one)\n"
            "  --no-guides       cuts ignore the guides' walks\n"
            "  --inline-meshes   write the triangles of meshes read from a file into OUT (default: OUT refers to\n"
            "                    the file, relative to OUT's folder, when it lies inside that folder's content root)\n"
            "Exit status: 0 concatenated, 1 error, 2 usage, 3 impossible, 4 not concatenated.\n"
            "The many-seed table of the paper's cases is printed by build/tests/concat/concat_bench.\n");
}

static void log_line(void *user, const char *line)
{
    (void)user;
    fprintf(stderr, "concat: %s\n", line);
}

static uint32_t mat_color(const fs_world *w, int poly)
{
    const fs_polytope *P = &w->polytopes[poly];
    if (!strncmp(P->name, "joint_", 6)) return 0x909090;
    int mi = P->facets[0].material;
    if (mi < 0 || mi >= w->nmaterials) return 0x6080C0;
    const float *d = w->materials[mi].diffuse;
    uint32_t r = (uint32_t)fmin(255, d[0] * 255), g = (uint32_t)fmin(255, d[1] * 255), b = (uint32_t)fmin(255, d[2] * 255);
    if (r + g + b < 60) {
        r += 60;
        g += 60;
        b += 60;
    }
    return r << 16 | g << 8 | b;
}

/* A polytope's name without a cut suffix "_k" / "_cutk" (concat_split.c): the room it came from. */
static void room_of(const char *name, char *out, size_t size)
{
    snprintf(out, size, "%s", name);
    for (;;) { /* pieces of pieces: cell_1_2_3 is a piece of cell */
        char *us = strrchr(out, '_');
        if (us && us[1] && (us[1] >= '1' && us[1] <= '9' ? !us[2] : !strncmp(us + 1, "cut", 3))) *us = 0;
        else break;
    }
}

/* A picture of the posed world: filled polygons for m = 2, facet edges for m = 3, coloured by room;
 * the faces where a room was cut are drawn in black, joints grey. turn: NAN for the plain picture,
 * else the turntable angle through the extra dimensions (fs_plot_shapes_turn). */
static fs_status picture(const fs_world *w, const char *path, double turn, fs_error *err)
{
    int n = w->n, m = w->m, np = w->npolytopes;
    fs_plot_shape *sh = calloc((size_t)np, sizeof *sh);
    double **pts = calloc((size_t)np, sizeof *pts);
    int **edges = calloc((size_t)np, sizeof *edges);
    fs_canvas *c = fs_canvas_create(800, 640, 0xFFFFFF);
    fs_status st = FS_OK;
    int ncut = 0;
    double(*cutpts)[2 * FS_NMAX] = NULL;
    if (!sh || !pts || !edges || !c) {
        st = fs_error_set(err, FS_ERR_NOMEM, "out of memory");
        goto done;
    }
    for (int i = 0; i < np; i++) {
        const fs_polytope *P = &w->polytopes[i];
        pts[i] = malloc(sizeof(double) * (size_t)(P->nverts * n));
        edges[i] = malloc(sizeof(int) * 2 * (size_t)(P->nfacets * FS_MAX_FACET_VERTS + 1));
        if (!pts[i] || !edges[i]) {
            st = fs_error_set(err, FS_ERR_NOMEM, "out of memory");
            goto done;
        }
        int order[FS_MAX_POLY_VERTS], nv = P->nverts;
        for (int k = 0; k < nv; k++) order[k] = k;
        if (m == 2) { /* convex polygon: sort by angle about the centroid */
            double ang[FS_MAX_POLY_VERTS];
            for (int k = 0; k < nv; k++) ang[k] = atan2(P->verts[k][1] - P->centroid[1], P->verts[k][0] - P->centroid[0]);
            for (int a = 1; a < nv; a++)
                for (int b = a; b > 0 && ang[order[b - 1]] > ang[order[b]]; b--) {
                    int t = order[b];
                    order[b] = order[b - 1];
                    order[b - 1] = t;
                }
        }
        for (int k = 0; k < nv; k++) {
            fs_vec q = fs_pose_point(w, i, P->verts[order[k]]);
            for (int a = 0; a < n; a++) pts[i][k * n + a] = q.v[a];
        }
        int ne = 0;
        if (m == 3)
            for (int f = 0; f < P->nfacets; f++)
                for (int k = 0; k < P->facets[f].nverts; k++) {
                    edges[i][2 * ne] = P->facets[f].verts[k];
                    edges[i][2 * ne + 1] = P->facets[f].verts[(k + 1) % P->facets[f].nverts];
                    ne++;
                }
        sh[i] = (fs_plot_shape){ n, nv, pts[i], m == 2, ne, edges[i], mat_color(w, i) };
    }
    /* cut faces: doors between two pieces of one room, their facet's edges as extra black shapes */
    int maxcut = 0;
    for (int i = 0; i < w->ndoors; i++) maxcut += w->doors[i].npatch;
    cutpts = calloc((size_t)maxcut + 1, sizeof *cutpts);
    fs_plot_shape *all = realloc(sh, sizeof *sh * (size_t)(np + maxcut + 1));
    if (!cutpts || !all) {
        st = fs_error_set(err, FS_ERR_NOMEM, "out of memory");
        goto done;
    }
    sh = all;
    static const int seg[2] = { 0, 1 };
    for (int i = 0; i < w->ndoors; i++) {
        const fs_door *d = &w->doors[i];
        if (d->twin < i) continue;
        char ra[64], rb[64];
        room_of(w->polytopes[d->from].name, ra, sizeof ra);
        room_of(w->polytopes[d->to].name, rb, sizeof rb);
        if (strcmp(ra, rb) || !strcmp(w->polytopes[d->from].name, w->polytopes[d->to].name)) continue;
        /* a cut glues the pieces in the room's own coordinates: the door map is the identity */
        double q0[3];
        fs_door_map_point(d, d->patch[0], q0);
        if (fabs(q0[0] - d->patch[0][0]) + fabs(q0[1] - d->patch[0][1]) + fabs(q0[2] - d->patch[0][2]) > 1e-9) continue;
        for (int k = 0; k < d->npatch && (m == 3 || k == 0); k++) {
            fs_vec a = fs_pose_point(w, d->from, d->patch[k]), b = fs_pose_point(w, d->from, d->patch[(k + 1) % d->npatch]);
            memcpy(cutpts[ncut], a.v, sizeof(double) * (size_t)n); /* the two points, n doubles each */
            memcpy(cutpts[ncut] + n, b.v, sizeof(double) * (size_t)n);
            sh[np + ncut] = (fs_plot_shape){ n, 2, cutpts[ncut], false, 1, seg, 0x000000 };
            ncut++;
        }
    }
    char title[160];
    snprintf(title, sizeof title, "%.48s: %d polytopes in R%d%s%s", w->name, np, n, n > 3 ? " (principal axes)" : "",
             ncut ? ", cuts black" : "");
    fs_plot_shapes_turn(c, np + ncut, sh, title, turn);
    st = fs_write_png_rgb8(path, c->w, c->h, c->rgb, err);
done:
    for (int i = 0; i < np && pts; i++) free(pts[i]);
    for (int i = 0; i < np && edges; i++) free(edges[i]);
    free(pts);
    free(edges);
    free(sh);
    free(cutpts);
    fs_canvas_destroy(c);
    return st;
}

static fs_status plot(const fs_concat_result *r, const char *path, const char *name, fs_error *err)
{
    fs_canvas *c = fs_canvas_create(720, 440, 0xFFFFFF);
    if (!c) return fs_error_set(err, FS_ERR_NOMEM, "out of memory");
    fs_plot_series s[2] = {
        { "mean min distance of mating facets", 0xD02020, r->nhist, NULL, r->hist_dist },
        { "mean penetration depth", 0x2040D0, r->nhist, NULL, r->hist_pen },
    };
    /* the level's short name: up to a ':' ("Pillared rooms: eight quarters ..."), whole words */
    char shortname[48];
    snprintf(shortname, sizeof shortname, "%.47s", name);
    char *colon = strchr(shortname, ':');
    if (colon) *colon = 0;
    char title[160];
    snprintf(title, sizeof title, "%s: R%d, %d joint(s)", shortname, r->n, r->njoints);
    fs_plot_desc d = { title, "iteration of the final attempt", "distance (log)", true, 2, s };
    fs_plot_lines(c, &d);
    fs_status st = fs_write_png_rgb8(path, c->w, c->h, c->rgb, err);
    fs_canvas_destroy(c);
    return st;
}

/* The guides of the level (its game file) and the world they walk in, for the keep-outs of the cuts. */
typedef struct concat_guides {
    const fs_world *w; /* the level as designed */
    fs_nav_guide_def def[16];
    int n;
} concat_guides;

/* One keep-out: the segment a-b of room `room`, appended (grown as needed). */
static fs_status guides__add(fs_concat_keepout **k, int *n, int *cap, const fs_world *w, int room, const double a[3],
                             const double b[3], double radius, const char *who, fs_error *err)
{
    if (*n == *cap) {
        int nc = *cap ? 2 * *cap : 64;
        fs_concat_keepout *g = realloc(*k, sizeof **k * (size_t)nc);
        if (!g) return fs_error_set(err, FS_ERR_NOMEM, "out of memory");
        *k = g;
        *cap = nc;
    }
    fs_concat_keepout *q = &(*k)[(*n)++];
    memset(q, 0, sizeof *q);
    snprintf(q->room, sizeof q->room, "%s", w->polytopes[room].name);
    memcpy(q->a, a, sizeof q->a);
    memcpy(q->b, b, sizeof q->b);
    q->radius = radius;
    snprintf(q->what, sizeof q->what, "guide \"%.50s\"", who);
    return FS_OK;
}

/* The point of a walk's stop or graph node in room r (a door node stands in both of its rooms; for
 * a door of a room into itself the image nearer to `near`); NULL when it is not in r. */
static const double *guides__in(const fs_nav_node *nd, int r, const double *near)
{
    bool a = nd->room == r, b = nd->room2 == r;
    if (a && b && near) {
        double da = 0, db = 0;
        for (int k = 0; k < 3; k++) {
            da += (nd->pos[k] - near[k]) * (nd->pos[k] - near[k]);
            db += (nd->pos2[k] - near[k]) * (nd->pos2[k] - near[k]);
        }
        return da <= db ? nd->pos : nd->pos2;
    }
    return a ? nd->pos : b ? nd->pos2
                           : NULL;
}

/* keepout_fn: each guide's walk (start -> via... -> goal, planned as foldspace play plans it, on a
 * navigation graph for a body of the walker's radius) as segments in the rooms it passes, each
 * with the walker's radius as clearance. */
static fs_status guides_keepout(void *user, fs_concat_keepout **out, int *count, fs_error *err)
{
    concat_guides *G = user;
    *out = NULL;
    *count = 0;
    fs_nav_graph_params gp = FS_NAV_GRAPH_DEFAULT;
    gp.radius = FS_NAV_BODY_DEFAULT.radius + 0.02; /* as foldspace play plans its guides */
    fs_nav_graph *g = NULL;
    fs_status st = fs_nav_graph_build(G->w, &gp, &g, err);
    if (st != FS_OK) return st;
    fs_concat_keepout *k = NULL;
    int n = 0, cap = 0;
    for (int i = 0; i < G->n && st == FS_OK; i++) {
        const fs_nav_guide_def *d = &G->def[i];
        int nstops = d->nvia + 2;
        for (int leg = 0; leg + 1 < nstops && st == FS_OK; leg++) {
            int ra = leg == 0 ? d->start_room : d->via_room[leg - 1];
            int rb = leg + 1 == nstops - 1 ? d->goal_room : d->via_room[leg];
            const double *pa = leg == 0 ? d->start : d->via[leg - 1], *pb = leg + 1 == nstops - 1 ? d->goal : d->via[leg];
            int sn = fs_nav_graph_nearest(g, ra, pa), gn = fs_nav_graph_nearest(g, rb, pb);
            fs_nav_path path = { 0 };
            if (sn < 0 || gn < 0 || fs_nav_find_path(g, sn, gn, FS_NAV_ASTAR, &path, err) != FS_OK || path.count == 0) {
                fprintf(stderr, "concat: guide \"%s\": no walk from %s to %s; its cuts ignore that leg\n", d->name,
                        G->w->polytopes[ra].name, G->w->polytopes[rb].name);
                memset(err, 0, sizeof *err);
                fs_nav_path_free(&path);
                continue;
            }
            /* the stop, the graph nodes, the next stop: a segment in every room two consecutive
             * points are both in */
            int room = ra;
            double cur[3];
            memcpy(cur, pa, sizeof cur);
            for (int q = 0; q <= path.count && st == FS_OK; q++) {
                const double *p = NULL;
                int nroom = room;
                if (q < path.count) {
                    const fs_nav_node *nd = fs_nav_graph_node(g, path.nodes[q]);
                    p = guides__in(nd, room, cur);
                    if (p) st = guides__add(&k, &n, &cap, G->w, room, cur, p, gp.radius, d->name, err);
                    /* on a door node the walk may go on in the room beyond: the next point decides */
                    const fs_nav_node *nx = q + 1 < path.count ? fs_nav_graph_node(g, path.nodes[q + 1]) : NULL;
                    bool next_here = nx ? guides__in(nx, room, p ? p : cur) != NULL : rb == room;
                    if (!p || (nd->door >= 0 && !next_here)) {
                        nroom = p ? (nd->room == room ? nd->room2 : nd->room) : nd->room;
                        p = guides__in(nd, nroom, NULL);
                    }
                } else {
                    p = pb;
                    if (rb == room) st = guides__add(&k, &n, &cap, G->w, room, cur, p, gp.radius, d->name, err);
                    nroom = rb;
                }
                room = nroom;
                if (p) memcpy(cur, p, sizeof cur);
            }
            fs_nav_path_free(&path);
        }
    }
    fs_nav_graph_destroy(g);
    if (st != FS_OK) {
        free(k);
        return st;
    }
    *out = k;
    *count = n;
    return FS_OK;
}

int fs_cmd_concat(int argc, char **argv)
{
    const char *content = NULL;
    const char *in = NULL, *out = NULL, *plot_path = NULL, *pic_path = NULL, *turn_pat = NULL;
    int turn_frames = 0;
    fs_concat_options o = { 0 };
    o.seed = 1;
    bool quiet = false, split = true, allow_joints = false, no_guides = false, inline_meshes = false;
    const char *game = NULL;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        bool more = i + 1 < argc;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            usage(stdout);
            return 0;
        } else if (!strcmp(a, "-o") && more) out = argv[++i];
        else if (!strcmp(a, "--seed") && more) o.seed = strtoull(argv[++i], NULL, 10);
        else if (!strcmp(a, "--dim") && more) o.dim_start = atoi(argv[++i]);
        else if (!strcmp(a, "--dim-max") && more) o.dim_max = atoi(argv[++i]);
        else if (!strcmp(a, "--restarts") && more) o.restarts = atoi(argv[++i]);
        else if (!strcmp(a, "--method") && more) {
            const char *mth = argv[++i];
            if (!strcmp(mth, "sim")) o.method = FS_CONCAT_SIM;
            else if (!strcmp(mth, "lm")) o.method = FS_CONCAT_LM;
            else {
                fprintf(stderr, "concat: unknown method \"%s\" (lm or sim)\n", mth);
                return 2;
            }
        } else if (!strcmp(a, "--no-joints")) allow_joints = false;
        else if (!strcmp(a, "--allow-joints")) allow_joints = true;
        else if (!strcmp(a, "--keep-joints")) o.keep_joints = true;
        else if (!strcmp(a, "--no-split")) split = false;
        else if (!strcmp(a, "--plot") && more) plot_path = argv[++i];
        else if (!strcmp(a, "--picture") && more) pic_path = argv[++i];
        else if (!strcmp(a, "--turntable") && i + 2 < argc) {
            turn_pat = argv[++i];
            char *end = NULL;
            long nf = strtol(argv[++i], &end, 10);
            /* exactly one conversion, %d with optional flags/width digits */
            const char *pc = strchr(turn_pat, '%'), *q = pc ? pc + 1 : NULL;
            while (q && *q >= '0' && *q <= '9') q++;
            if (!end || *end || nf < 1 || nf > 3600 || !q || *q != 'd' || strchr(q, '%')) {
                fprintf(stderr, "concat: --turntable wants a pattern with one %%d (e.g. out_%%03d.png) and a frame count 1..3600\n");
                return 2;
            }
            turn_frames = (int)nf;
        } else if (!strcmp(a, "--quiet")) quiet = true;
        else if (!strcmp(a, "--content") && more) content = argv[++i];
        else if (!strcmp(a, "--game") && more) game = argv[++i];
        else if (!strcmp(a, "--no-guides")) no_guides = true;
        else if (!strcmp(a, "--inline-meshes")) inline_meshes = true;
        else if (a[0] != '-' && !in) in = a;
        else {
            fprintf(stderr, "concat: unexpected argument \"%s\"\n", a);
            usage(stderr);
            return 2;
        }
    }
    if (!in || !out) {
        usage(stderr);
        return 2;
    }
    if (o.dim_start && o.dim_max && o.dim_max < o.dim_start) o.dim_max = o.dim_start;
    if (o.dim_start && !o.dim_max) o.dim_max = o.dim_start;
    o.record_history = plot_path != NULL;
    if (!quiet) {
        o.log = log_line;
        o.log_user = NULL;
    }
    fs_error err = { 0 };
    char msg[1400];
    fs_world *w = NULL, *posed = NULL, *designed = NULL;
    concat_guides *guides = NULL;
    fs_concat_problem *p = NULL;
    fs_concat_result r = { 0 };
    int rc = 1;
    /* the output's folder is checked before any work: a level that cannot be written is not solved */
    if (fs_io_check_output(out, false, &err) != FS_OK) goto fail;
    if (fs_level_load_in(in, content, &w, &err) != FS_OK) goto fail;
    if (!no_guides) {
        /* the guides' walks, which cuts keep away from (planned only if a cut is needed) */
        char gpath[1100];
        size_t l = strlen(in);
        if (game) snprintf(gpath, sizeof gpath, "%s", game);
        else if (l > 5 && !strcmp(in + l - 5, ".json")) snprintf(gpath, sizeof gpath, "%.*s.game.json", (int)(l - 5), in);
        else snprintf(gpath, sizeof gpath, "%s.game.json", in);
        guides = calloc(1, sizeof *guides);
        if (!guides) {
            fs_error_set(&err, FS_ERR_NOMEM, "out of memory");
            goto fail;
        }
        fs_error gerr = { 0 };
        fs_status gs = fs_nav_guides_load(gpath, w, guides->def, 16, &guides->n, &gerr);
        if (gs != FS_OK && (game || gs != FS_ERR_IO)) {
            err = gerr; /* a game file given, or one beside the level that does not read: an error */
            goto fail;
        }
        if (gs != FS_OK) guides->n = 0;
        if (guides->n > 0) {
            guides->w = w;
            o.keepout_fn = guides_keepout;
            o.keepout_user = guides;
            if (!quiet) fprintf(stderr, "concat: %d guide(s) in %s: cuts keep away from their walks\n", guides->n, gpath);
        }
    }
    if (split) {
        /* a box glued to itself at two distinct points cannot be placed rigidly, but the same
         * manifold cut into slabs can (concat_split.c) */
        fs_world *cut = NULL;
        int ns = 0;
        char why[2400];
        if (fs_concat_split_self_meeting(w, 16, &cut, &ns, why, sizeof why, &err) != FS_OK) {
            /* not cut: the solver below reports the proof */
            fs_error_format(&err, msg, sizeof msg);
            fprintf(stderr, "concat: not cut: %s\n", msg);
            memset(&err, 0, sizeof err);
        } else if (cut) {
            printf("%s: %s\n", in, why);
            /* a room glued to itself across k axes closes k circles: start at m + k (fs_concat.h) */
            int k = fs_concat_self_glued_axes(w);
            if (k > 1 && !o.dim_start && !o.dim_max) {
                o.dim_start = w->m + k;
                o.dim_max = w->m + k;
                printf("%s: glued to itself across %d axes: the search starts in %dD\n", in, k, o.dim_start);
            }
            designed = w; /* the guides' walks are planned on the level as designed */
            w = cut;
        }
    }
    if (!quiet) fprintf(stderr, "concat: %s: %d %d-polytopes, %d doors\n", in, w->npolytopes, w->m, w->ndoors / 2);
    {
        /* cut, do not add: boxes that a designed loop passes through are cut into slabs (the same
         * manifold) until the level concatenates with no joint */
        fs_world *cut = NULL;
        char why[800];
        if (fs_concat_solve_by_cuts(w, &o, 0, &cut, &p, &r, why, sizeof why, &err) != FS_OK) goto fail;
        if (cut) {
            printf("%s: %s\n", in, why);
            fs_world_destroy(w);
            w = cut;
        }
    }
    if (r.outcome == FS_CONCAT_FAILED && allow_joints) {
        printf("%s: %s\n", in, r.message);
        fs_concat_result_free(&r);
        fs_concat_problem_destroy(p);
        p = NULL;
        if (fs_concat_problem_from_world(w, &p, &err) != FS_OK) goto fail;
        if (fs_concat_solve(p, &o, &r, &err) != FS_OK) goto fail;
        for (int j = 0; j < r.njoints; j++)
            printf("designed loop through the door %s-%s not kept: a joint polytope was made there, because %s\n",
                   fs_concat_body_name(p, r.joints[j].a), fs_concat_body_name(p, r.joints[j].b), r.joints[j].reason);
    }
    fs_concat_outcome cs = r.outcome;
    printf("%s: %s\n", in, r.message);
    if (cs == FS_CONCAT_IMPOSSIBLE) {
        rc = 3;
        goto out;
    }
    if (cs != FS_CONCAT_OK) {
        if (!allow_joints) fprintf(stderr, "concat: not concatenated without joints; --allow-joints makes joint polytopes\n");
        rc = 4;
        goto out;
    }
    for (int j = 0; j < r.njoints; j++)
        printf("joint %s (thickness %.4g): %s\n", r.joints[j].name, r.joints[j].thickness, r.joints[j].reason);
    if (fs_concat_apply_to_world(w, p, &r, &posed, &err) != FS_OK) goto fail;
    double rot_err, link;
    fs_concat_check_world(posed, &rot_err, &link);
    printf("embedding dimension %d, %d joint(s), %d attempt(s), %d iteration(s), %.2f s\n", r.n, r.njoints, r.attempts, r.iterations, r.wall_s);
    printf("largest residual link %.3g, largest penetration %.3g, door rotation vs intrinsic xform: max |E_B^T Rot E_A - T| = %.3g\n",
           link, r.max_pen, rot_err);
    {
        /* meshes read from a file are written as references to it (a level holding the 871K-triangle
         * dragon inline is 55 MB, and writing it was most of the command's time) */
        fs_level_save_options so = { .mesh_files = !inline_meshes };
        if (fs_level_save_opts(posed, out, &so, &err) != FS_OK) goto fail;
        if (so.meshes_inlined)
            fprintf(stderr, "concat: %d mesh file(s) lie outside the content root of %s's folder: their triangles are written "
                            "into it\n",
                    so.meshes_inlined, out);
    }
    if (plot_path && plot(&r, plot_path, w->name, &err) != FS_OK) goto fail;
    if (pic_path && picture(posed, pic_path, NAN, &err) != FS_OK) goto fail;
    for (int f = 0; f < turn_frames; f++) {
        char fp[1024];
        snprintf(fp, sizeof fp, turn_pat, f);
        if (picture(posed, fp, 2 * 3.14159265358979323846 * f / turn_frames, &err) != FS_OK) goto fail;
    }
    if (turn_frames) printf("%d turntable frame(s) written\n", turn_frames);
    rc = 0;
    goto out;
fail:
    fs_error_format(&err, msg, sizeof msg);
    fprintf(stderr, "concat: %s\n", msg);
    rc = 1;
out:
    fs_concat_result_free(&r);
    fs_concat_problem_destroy(p);
    fs_world_destroy(posed);
    fs_world_destroy(w);
    fs_world_destroy(designed);
    free(guides);
    return rc;
}
