/* fs_light_report.c - prints, for every level given (files or folders; default
 * $FS_CONTENT_DIR/levels), its light-ray paths and the completeness of the paper's sampled light rays
 * against exact beam tracing: how many new paths doubling the ray count adds (Section 4.2; the
 * narrow-door concern of docs/math.md), and optionally the shadow-ray agreement.
 *
 *   fs_light_report [--rays N] [--agree POINTS] [--max-nodes K] [level.json | folder]...
 * Exit status: 0 when every level loaded and built, 1 otherwise. */
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "fs_level.h"
#include "fs_light.h"

static int report_level(const char *path, int rays, int agree, long long max_nodes)
{
    fs_world *w = NULL;
    fs_error err;
    memset(&err, 0, sizeof err);
    if (fs_level_load(path, &w, &err) != FS_OK) {
        char msg[1400];
        fs_error_format(&err, msg, sizeof msg);
        printf("%s: LOAD FAILED: %s\n", path, msg);
        return 1;
    }
    const char *base = strrchr(path, '/');
    base = base ? base + 1 : path;
    printf("%s: m=%d polytopes=%d doors=%d lights=%d budget: max_crossings=%d max_distance=%g\n", base, w->m,
           w->npolytopes, w->ndoors / 2, w->nlights, w->render.max_crossings, w->render.max_distance);
    int rc = 0;
    fs_light_config budget = fs_light_config_default();
    {
        /* A periodic world under the camera budget can have more paths than any shader could loop
         * over: report that, then measure under a reduced light budget (stated in the output). */
        fs_light_paths *probe = NULL;
        fs_status ps = fs_light_paths_build(w, &budget, &probe, &err);
        fs_light_paths_destroy(probe);
        if (ps == FS_ERR_LIMIT) {
            budget.max_crossings = 4;
            budget.min_attenuation = 1.0 / 256.0;
            printf("  world budget: more than %d paths (%s); below with the light budget max_crossings=4, min_attenuation=1/256\n",
                   FS_LIGHT_DEFAULT_MAX_PATHS, fs_status_name(ps));
        } else if (ps) {
            char msg[1400];
            fs_error_format(&err, msg, sizeof msg);
            printf("  exact paths: FAILED: %s\n", msg);
            fs_world_destroy(w);
            return 1;
        }
    }
    /* Sweep the ray count up to the requested one, so the table shows how completeness converges. */
    int start = rays >= 64 ? 64 : rays;
    for (int n = start; n <= rays; n *= 4) {
        fs_light_completeness c;
        if (fs_light_measure_completeness(w, &budget, n, &c, &err) != FS_OK) {
            char msg[1400];
            fs_error_format(&err, msg, sizeof msg);
            printf("  completeness at %d rays: FAILED: %s\n", n, msg);
            rc = 1;
            break;
        }
        printf("  rays/light %6d: exact %6d  sampled(N) %6d  sampled(2N) %6d  doubling adds %4d (loses %d)  missed vs exact: N %4d 2N %4d  not-in-exact %d  [ms exact %.1f, N %.1f, 2N %.1f]\n",
               c.rays, c.exact, c.sampled, c.sampled2, c.added_by_doubling, c.lost_by_doubling, c.missed, c.missed2,
               c.spurious, c.ms_exact, c.ms_sampled, c.ms_sampled2);
        if (n > rays / 4 && n != rays) n = rays / 4; /* make the last step land on `rays` */
    }
    fs_light_paths *lp = NULL;
    if (!rc && fs_light_paths_build(w, &budget, &lp, &err) == FS_OK) {
        printf("  exact paths per polytope:");
        for (int p = 0; p < w->npolytopes; p++) printf(" %s=%d", w->polytopes[p].name, lp->poly_count[p]);
        int maxk = 0;
        for (int i = 0; i < lp->npaths; i++) maxk = lp->paths[i].door_count > maxk ? lp->paths[i].door_count : maxk;
        printf("\n  paths: %d, %d door indices, %d polytopes; longest path %d doors\n", lp->npaths, lp->ndoors,
               lp->npolytopes, maxk);
        if (agree > 0) {
            fs_light_agreement a;
            fs_light_measure_agreement(w, lp, agree, 12345, max_nodes, &a);
            printf("  agreement: %d/%d points agree (%.2f%%), skipped %d; pairs lit by both %lld, paths-only %lld, check-only %lld (of %lld path tests)\n",
                   a.points_agree, a.points, a.points ? 100.0 * a.points_agree / a.points : 100.0, a.skipped, a.pairs_both,
                   a.pairs_paths_only, a.pairs_check_only, a.paths_tested);
            for (int i = 0; i < a.nkept; i++)
                printf("    disagreement: poly %s light %d doors %d q=(%.4f %.4f %.4f) %s, shadow ray said %s, edge margin %.3g\n",
                       w->polytopes[a.kept[i].poly].name, a.kept[i].light, a.kept[i].ndoors, a.kept[i].q[0], a.kept[i].q[1],
                       a.kept[i].q[2], a.kept[i].lit_by_paths ? "paths say lit, check not" : "check says lit, paths not",
                       fs_light_vis_name(a.kept[i].vis), a.kept[i].margin);
        }
    } else if (!rc) {
        char msg[1400];
        fs_error_format(&err, msg, sizeof msg);
        printf("  exact paths: FAILED: %s\n", msg);
        rc = 1;
    }
    fs_light_paths_destroy(lp);
    fs_world_destroy(w);
    return rc;
}

static int cmp_str(const void *a, const void *b) { return strcmp(*(const char *const *)a, *(const char *const *)b); }

static int report_path(const char *path, int rays, int agree, long long max_nodes)
{
    struct stat st;
    if (stat(path, &st) != 0) {
        printf("%s: cannot stat\n", path);
        return 1;
    }
    if (!S_ISDIR(st.st_mode)) return report_level(path, rays, agree, max_nodes);
    DIR *d = opendir(path);
    if (!d) {
        printf("%s: cannot open folder\n", path);
        return 1;
    }
    char **names = NULL;
    int n = 0, cap = 0, rc = 0;
    struct dirent *e;
    while ((e = readdir(d))) {
        size_t l = strlen(e->d_name);
        if (l < 6 || strcmp(e->d_name + l - 5, ".json") != 0) continue;
        /* *.game.json files hold game settings for a level, not a level */
        if (l > 10 && strcmp(e->d_name + l - 10, ".game.json") == 0) continue;
        if (n == cap) {
            cap = cap ? 2 * cap : 16;
            char **nn = realloc(names, sizeof *nn * (size_t)cap);
            if (!nn) {
                rc = 1;
                break;
            }
            names = nn;
        }
        size_t sz = strlen(path) + l + 2;
        names[n] = malloc(sz);
        if (!names[n]) {
            rc = 1;
            break;
        }
        snprintf(names[n], sz, "%s/%s", path, e->d_name);
        n++;
    }
    closedir(d);
    if (n) qsort(names, (size_t)n, sizeof *names, cmp_str);
    for (int i = 0; i < n; i++) {
        rc |= report_level(names[i], rays, agree, max_nodes);
        free(names[i]);
    }
    free(names);
    return rc;
}

int main(int argc, char **argv)
{
    int rays = 16384, agree = 0, rc = 0, nfiles = 0;
    long long max_nodes = 200000;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--rays") && i + 1 < argc) rays = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--agree") && i + 1 < argc) agree = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--max-nodes") && i + 1 < argc) max_nodes = atoll(argv[++i]);
        else {
            rc |= report_path(argv[i], rays, agree, max_nodes);
            nfiles++;
        }
    }
    if (rays < 1) {
        fprintf(stderr, "--rays must be >= 1\n");
        return 2;
    }
    if (!nfiles) {
        const char *c = getenv("FS_CONTENT_DIR");
        char buf[1024];
        snprintf(buf, sizeof buf, "%s/levels", c ? c : "content");
        rc |= report_path(buf, rays, agree, max_nodes);
    }
    return rc;
}
