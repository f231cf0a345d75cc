/* test_concat_cutfaces.c - cut faces (fs_door.cut, "cut": true in a level) on the CPU, checked
 * against the uncut level by independent means: the beam lattice (bench_lattice.json, one 3-torus
 * cell with 12 beams) cut into 27 boxes by fs_concat_split_self_meeting has its cut faces marked,
 * its pieces make one room and its designed doors' parts one group each; its light-ray paths are
 * the uncut cell's (as many distinct designed paths, the same unfolded light positions); at random
 * points the intrinsic shadow rays of the piece holding the point light it from exactly the copies
 * of the light that the uncut cell's shadow rays light it from; the mark survives a save and a load;
 * and the loader refuses a bad "cut" value and a cut door that does not glue by the identity.
 * Usage: test_concat_cutfaces (content directory compiled in) */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "fs_concat.h"
#include "fs_level.h"
#include "fs_light.h"
#include "fs_test.h"

static int count_cut(const fs_world *w)
{
    int n = 0;
    for (int i = 0; i < w->ndoors; i++) n += w->doors[i].cut;
    return n;
}

static int cmp_pos(const void *pa, const void *pb)
{
    const double *a = pa, *b = pb;
    for (int k = 0; k < 3; k++)
        if (fabs(a[k] - b[k]) > 1e-9) return a[k] < b[k] ? -1 : 1;
    return 0;
}

/* The unfolded light positions of lit paths of polytope poly at q, sorted; returns the count. */
static int lit_copies(const fs_world *w, const fs_light_paths *lp, int poly, const double q[3], double (*out)[3], int cap)
{
    int n = 0;
    for (int i = lp->poly_first[poly]; i < lp->poly_first[poly] + lp->poly_count[poly]; i++) {
        double I[3];
        if (fs_light_visible(w, lp, i, poly, q, NULL, I, NULL) != FS_LIGHT_LIT) continue;
        if (n < cap) memcpy(out[n], I, sizeof out[n]);
        n++;
    }
    qsort(out, (size_t)(n < cap ? n : cap), sizeof out[0], cmp_pos);
    return n;
}

static void check_loader_errors(void)
{
    /* two unit boxes, a's +x onto b's -x: a translation by (-1, 0, 0), not a cut face */
    static const char *const base = "{\"format\": \"foldspace-level/1\", \"name\": \"t\", \"manifold_dim\": 3,"
                                    " \"materials\": {\"m\": {\"diffuse\": [0.5, 0.5, 0.5]}},"
                                    " \"polytopes\": [{\"name\": \"a\", \"box\": [1, 1, 1], \"material\": \"m\"},"
                                    " {\"name\": \"b\", \"box\": [1, 1, 1], \"material\": \"m\"}],"
                                    " \"doors\": [{\"a\": {\"polytope\": \"a\", \"facet\": 1}, \"b\": {\"polytope\": \"b\", \"facet\": 0}%s}],"
                                    " \"camera\": {\"polytope\": \"a\", \"position\": [0.5, 0.5, 0.5], \"look_at\": [1, 0.5, 0.5]}}";
    char text[2048];
    fs_world *w = NULL;
    fs_error err = { 0 };
    snprintf(text, sizeof text, base, "");
    CHECK(fs_level_load_string(text, "plain", &w, &err) == FS_OK);
    if (w) CHECK(!w->has_cut_doors && count_cut(w) == 0 && w->doors[0].group == 0 && w->polytopes[1].room == 1);
    fs_world_destroy(w);
    w = NULL;
    snprintf(text, sizeof text, base, ", \"cut\": 1");
    CHECK(fs_level_load_string(text, "bad_value", &w, &err) != FS_OK);
    printf("\"cut\": 1 -> %d:%d: at %s: %s\n", err.line, err.column, err.path, err.msg);
    CHECK(strstr(err.msg, "expected true or false for \"cut\"") != NULL && !strcmp(err.path, "$.doors[0].cut") && err.line > 0);
    fs_world_destroy(w);
    w = NULL;
    snprintf(text, sizeof text, base, ", \"cut\": true");
    CHECK(fs_level_load_string(text, "not_identity", &w, &err) != FS_OK);
    printf("\"cut\": true on a translation -> %s\n", err.msg);
    CHECK(strstr(err.msg, "does not glue by the identity") != NULL);
    fs_world_destroy(w);
}

int main(void)
{
    check_loader_errors();
    char path[1200];
    snprintf(path, sizeof path, "%s/levels/bench_lattice.json", FS_TEST_CONTENT_DIR);
    fs_world *w0 = NULL, *wc = NULL, *back = NULL;
    fs_error err = { 0 };
    CHECK(fs_level_load(path, &w0, &err) == FS_OK);
    if (!w0) {
        printf("%s\n", err.msg);
        return TEST_RESULT();
    }
    int ns = 0;
    char why[2400];
    CHECK(fs_concat_split_self_meeting(w0, 16, &wc, &ns, why, sizeof why, &err) == FS_OK);
    CHECK_EQ_INT(ns, 13);
    if (!wc) {
        fs_world_destroy(w0);
        return TEST_RESULT();
    }
    /* 27 boxes: the cut faces between them are 54 pairs (x: 2 planes x 9, y: 3 x 2 x 3, z: 9 x 2),
     * every piece is one room, each of the cell's 3 self-gluings is cut into 9 parts of one group */
    CHECK_EQ_INT(wc->npolytopes, 27);
    CHECK(wc->has_cut_doors);
    CHECK_EQ_INT(count_cut(wc), 2 * 54);
    CHECK_EQ_INT(wc->render.max_crossings, w0->render.max_crossings);
    int groups = 0;
    for (int p = 0; p < wc->npolytopes; p++) CHECK_EQ_INT(wc->polytopes[p].room, 0);
    for (int i = 0; i < wc->ndoors; i++) {
        const fs_door *d = &wc->doors[i];
        if (d->cut) {
            CHECK(d->group == -1 && wc->doors[d->twin].cut && d->from != d->to);
            continue;
        }
        groups += d->group == i;
        CHECK(d->group >= 0 && d->group <= i && !wc->doors[d->group].cut);
    }
    printf("cut lattice: %d polytopes, %d directed doors, %d cut faces, %d designed door groups (uncut: %d doors)\n",
           wc->npolytopes, wc->ndoors, count_cut(wc), groups, w0->ndoors);
    CHECK_EQ_INT(groups, w0->ndoors);

    /* light paths, with the lights' budget the tracers give this periodic level */
    fs_light_config cfg = fs_light_config_default();
    cfg.max_crossings = 2;
    cfg.min_attenuation = 1.0 / 256.0;
    fs_light_paths *lp0 = NULL, *lp1 = NULL;
    CHECK(fs_light_paths_build(w0, &cfg, &lp0, &err) == FS_OK);
    CHECK(fs_light_paths_build(wc, &cfg, &lp1, &err) == FS_OK);
    if (lp0 && lp1) {
        /* distinct (room, light, designed doors) of the cut level = the uncut level's paths, with the
         * same unfolded light positions (as multisets: in a torus x then y and y then x coincide) */
        int distinct = 0;
        double(*pos1)[3] = calloc((size_t)lp1->npaths + 1, sizeof *pos1), (*pos0)[3] = calloc((size_t)lp0->npaths + 1, sizeof *pos0);
        CHECK(pos0 && pos1);
        for (int i = 0; pos0 && pos1 && i < lp1->npaths; i++) {
            const fs_light_path *a = &lp1->paths[i];
            bool dup = false;
            for (int j = 0; j < i && !dup; j++) {
                const fs_light_path *b = &lp1->paths[j];
                dup = b->light == a->light && b->door_count == a->door_count &&
                      !memcmp(lp1->doors + b->first_door, lp1->doors + a->first_door, sizeof(int) * (size_t)a->door_count);
            }
            if (!dup && distinct < lp1->npaths) memcpy(pos1[distinct++], a->light_pos, sizeof pos1[0]);
        }
        printf("light paths: uncut %d, cut %d over %d pieces, %d distinct designed paths\n", lp0->npaths, lp1->npaths,
               wc->npolytopes, distinct);
        CHECK_EQ_INT(distinct, lp0->npaths);
        if (pos0 && pos1 && distinct == lp0->npaths) {
            for (int i = 0; i < lp0->npaths; i++) memcpy(pos0[i], lp0->paths[i].light_pos, sizeof pos0[0]);
            qsort(pos0, (size_t)distinct, sizeof pos0[0], cmp_pos);
            qsort(pos1, (size_t)distinct, sizeof pos1[0], cmp_pos);
            int same = 0;
            for (int i = 0; i < distinct; i++) same += cmp_pos(pos0[i], pos1[i]) == 0;
            CHECK_EQ_INT(same, distinct);
        }
        free(pos0);
        free(pos1);

        /* shadow rays at random points: the same copies of the light lit in both worlds */
        uint64_t s = 12345;
        int points = 0, agree = 0, lit_total = 0;
        enum { CAP = 256 };
        double(*a)[3] = malloc(sizeof(double[CAP][3])), (*b)[3] = malloc(sizeof(double[CAP][3]));
        CHECK(a && b);
        for (int it = 0; a && b && it < 300; it++) {
            double q[3];
            for (int k = 0; k < 3; k++) {
                s = s * 6364136223846793005ull + 1442695040888963407ull;
                q[k] = 0.2 + 3.6 * (double)(s >> 11) * (1.0 / 9007199254740992.0);
            }
            int piece = -1;
            for (int p = 0; p < wc->npolytopes && piece < 0; p++)
                if (fs_polytope_sdist(&wc->polytopes[p], q) < -1e-6) piece = p;
            if (piece < 0) continue; /* on a cut plane */
            int n0 = lit_copies(w0, lp0, 0, q, a, CAP), n1 = lit_copies(wc, lp1, piece, q, b, CAP);
            points++;
            bool ok = n0 == n1 && n0 <= CAP;
            for (int i = 0; ok && i < n0; i++) ok = cmp_pos(a[i], b[i]) == 0;
            agree += ok;
            lit_total += n0;
            if (!ok) printf("  point (%.4f, %.4f, %.4f) in piece %d: uncut lit by %d copies, cut by %d\n", q[0], q[1], q[2], piece, n0, n1);
        }
        printf("shadow rays at %d random points: %d agree (%d lit copies in all)\n", points, agree, lit_total);
        CHECK(points > 250);
        CHECK_EQ_INT(agree, points);
        CHECK(lit_total > points); /* not a vacuous check: most points see several copies */
        free(a);
        free(b);
    }
    fs_light_paths_destroy(lp0);
    fs_light_paths_destroy(lp1);

    /* the mark survives a save and a load */
    char *text = NULL;
    CHECK(fs_level_save_string(wc, &text, &err) == FS_OK);
    if (text) {
        CHECK(fs_level_load_string(text, "cut_lattice", &back, &err) == FS_OK);
        if (back) {
            CHECK_EQ_INT(count_cut(back), count_cut(wc));
            CHECK_EQ_INT(back->npolytopes, wc->npolytopes);
        } else printf("reload: %s\n", err.msg);
    }
    free(text);
    fs_world_destroy(back);
    fs_world_destroy(wc);
    fs_world_destroy(w0);
    return TEST_RESULT();
}
