/* cmd_validate.c - `foldspace validate LEVEL... [--quiet]`: load each level with the full loader and
 * the world's checks, and print "LEVEL: ok (...)" or the error with its file:line:column / JSON
 * path. A game sidecar (X.game.json, the play guides) is checked against its level X.json, so that
 * validating every .json file of content/levels checks everything there. Exit status: 0 all valid, 1 some file
 * is not, 2 usage error. */
#include <stdio.h>
#include <string.h>

#include "fs_commands.h"
#include "fs_level.h"
#include "fs_nav.h"
#include "fs_concat.h"
/* The proof that a polytope is glued to itself at two points (no rigid embedding) lives in
 * concat_touch.c; validate states it without running the solver. */
#include "concat_internal.h"

/* The facts a designer wants (engine/level/level_facts.c), one per line under "LEVEL: ok". */
static void validate__facts(const fs_world *w)
{
    fs_level_facts f;
    fs_level_facts_compute(w, &f);
    printf("  rooms %d, doors %d (%d from a room to itself, %d mirror), %s\n", f.rooms, f.doors, f.self_doors,
           f.mirror_doors, f.components == 1 ? "connected" : "NOT connected");
    if (f.components != 1) printf("  (%d separate parts)\n", f.components);
    printf("  orientable: %s\n", f.orientable ? "yes" : "no (a loop of doors reverses left and right)");
    if (f.closed) printf("  closed: yes (every wall is a door)\n");
    else
        printf("  closed: no (%d facet%s with wall, %s %.6g)\n", f.open_facets, f.open_facets == 1 ? "" : "s",
               w->m == 3 ? "area" : "length", f.open_measure);
    if (f.euler_known) {
        printf("  Euler characteristic: %d%s\n", f.euler,
               w->m == 3 && f.closed ? (f.euler == 0 ? " (as for every closed 3-manifold)" : " (a closed 3-manifold has 0: check the gluing)") : "");
        printf("  %s after gluing: %d, %d interior: %d flat (360 deg), %d cone%s%s\n", w->m == 3 ? "edges" : "vertices",
               f.cod2_classes, f.cod2_interior, f.cod2_flat, f.cod2_cone, f.cod2_cone ? ": " : "", f.singular);
    } else {
        printf("  Euler characteristic, edge angles: not computed (%s)\n", f.note);
    }
    /* meshes: their size as placed (scale and translate applied), so a designer can pick a scale */
    for (int o = 0; o < w->nobjects; o++) {
        const fs_object *ob = &w->objects[o];
        if (ob->kind != FS_OBJ_MESH) continue;
        printf("  mesh %s%s%s in %s: %.4g x %.4g x %.4g (x %.4g..%.4g, y %.4g..%.4g, z %.4g..%.4g), %d triangles\n",
               ob->name[0] ? "\"" : "", ob->name[0] ? ob->name : "(unnamed)", ob->name[0] ? "\"" : "",
               w->polytopes[ob->polytope].name, ob->bmax[0] - ob->bmin[0], ob->bmax[1] - ob->bmin[1],
               ob->bmax[2] - ob->bmin[2], ob->bmin[0], ob->bmax[0], ob->bmin[1], ob->bmax[1], ob->bmin[2], ob->bmax[2],
               ob->tri_count);
    }
    if (w->has_poses) {
        printf("  embedding: posed in R^%d, door vertices meet within %.3g\n", w->n, fs_world_pose_residual(w));
        return;
    }
    fs_concat_problem *p = NULL;
    fs_error err;
    if (fs_concat_problem_from_world(w, &p, &err) != FS_OK) {
        printf("  embedding: not examined (%s)\n", err.msg);
        return;
    }
    cc_touch *t = cc_touch_create(p);
    const char *why = t ? cc_touch_conflict(t) : NULL;
    if (!t) printf("  embedding: not examined (out of memory)\n");
    else if (why) {
        int body = -1;
        double pa[3], pb[3];
        bool box = cc_touch_conflict_points(t, &body, pa, pb) && body >= 0 && body < w->npolytopes &&
                   w->polytopes[body].is_box;
        printf("  embedding: impossible with the rooms as they are: %s; %s\n", why,
               box ? "`foldspace concat` cuts such a box into slabs (the same manifold) where it can"
                   : "cut that room into pieces (the same manifold) to embed it");
    } else
        printf("  embedding: no poses; no room is glued to itself at two points, so `foldspace concat` can look "
               "for poses in R^%d and up\n",
               w->m + 1);
    cc_touch_destroy(t);
    fs_concat_problem_destroy(p);
}

static void validate__usage(FILE *out)
{
    fprintf(out,
            "usage: foldspace validate LEVEL.json [LEVEL.json ...] [--quiet]\n"
            "\n"
            "Loads each level as the game would (docs/level-format.md) and reports the first problem in\n"
            "each: file:line:column or the JSON path ($.doors[2].b.facet), what was expected and what was\n"
            "found. Prints LEVEL: ok (counts) for a valid level and under it what a designer wants to know:\n"
            "doors (to the same room, mirrored), orientable, closed (every wall a door) or open, the Euler\n"
            "characteristic and the angle around each edge when doors glue whole facets (360 deg: flat;\n"
            "else a cone edge), and whether the rooms can be embedded (poses given; or the proof that one\n"
            "is glued to itself at two points; or `foldspace concat` may search), and mesh sizes as\n"
            "placed. A game sidecar X.game.json (the guides of foldspace play) is checked against its\n"
            "level X.json: rooms named, positions inside.\n"
            "\n"
            "  --quiet   print nothing for valid levels (errors are still printed, to stderr)\n"
            "  --content DIR  content root: mesh files and sky maps must lie inside DIR (default: the nearest folder above\n"
            "            the level holding .foldspace-root, else the level's folder)\n"
            "  --help    this text\n"
            "\n"
            "exit status: 0 every level is valid, 1 some level is not, 2 bad usage\n");
}

int fs_cmd_validate(int argc, char **argv)
{
    bool quiet = false;
    const char *content = NULL;
    int nlevels = 0;
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            validate__usage(stdout);
            return 0;
        }
        if (strcmp(argv[i], "--quiet") == 0 || strcmp(argv[i], "-q") == 0) quiet = true;
        else if (strcmp(argv[i], "--content") == 0 && i + 1 < argc) content = argv[++i];
        else if (argv[i][0] == '-' && argv[i][1] != '\0') {
            fprintf(stderr, "foldspace validate: unknown option \"%s\"\n\n", argv[i]);
            validate__usage(stderr);
            return 2;
        } else nlevels++;
    }
    if (nlevels == 0) {
        fprintf(stderr, "foldspace validate: no level given\n\n");
        validate__usage(stderr);
        return 2;
    }
    int bad = 0;
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--content") == 0) {
            i++;
            continue;
        }
        if (argv[i][0] == '-' && argv[i][1] != '\0') continue;
        fs_world *w = NULL;
        fs_error err;
        size_t len = strlen(argv[i]);
        const char *suffix = ".game.json";
        if (len > strlen(suffix) && strcmp(argv[i] + len - strlen(suffix), suffix) == 0) {
            char level[1024];
            snprintf(level, sizeof level, "%.*s.json", (int)(len - strlen(suffix)), argv[i]);
            fs_status st = fs_level_load_in(level, content, &w, &err);
            fs_nav_guide_def guides[64];
            int ng = 0;
            if (st == FS_OK) st = fs_nav_guides_load(argv[i], w, guides, 64, &ng, &err);
            if (st != FS_OK) {
                char line[1600];
                fs_error_format(&err, line, sizeof line);
                fprintf(stderr, "%s (game sidecar of %s): %s [%s]\n", argv[i], level, line, fs_status_name(st));
                bad++;
            } else if (!quiet)
                printf("%s: ok (game sidecar: %d guide(s) for %s)\n", argv[i], ng, level);
            fs_world_destroy(w);
            continue;
        }
        fs_status st = fs_level_load_in(argv[i], content, &w, &err);
        if (st != FS_OK) {
            char line[1600];
            fs_error_format(&err, line, sizeof line);
            fprintf(stderr, "%s [%s]\n", line, fs_status_name(st));
            bad++;
            continue;
        }
        if (!quiet) {
            char summary[256];
            fs_level_summary(w, summary, sizeof summary);
            printf("%s: ok (%s)\n", argv[i], summary);
            validate__facts(w);
        }
        fs_world_destroy(w);
    }
    return bad ? 1 : 0;
}
