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

static void validate__usage(FILE *out) {
    fprintf(out,
            "usage: foldspace validate LEVEL.json [LEVEL.json ...] [--quiet]\n"
            "\n"
            "Loads each level as the game would (docs/level-format.md) and reports the first problem in\n"
            "each: file:line:column or the JSON path ($.doors[2].b.facet), what was expected and what was\n"
            "found. Prints LEVEL: ok (counts) for a valid level. A game sidecar X.game.json (the guides of\n"
            "foldspace play) is checked against its level X.json: rooms named, positions inside.\n"
            "\n"
            "  --quiet   print nothing for valid levels (errors are still printed, to stderr)\n"
            "  --content DIR  content root: mesh files must lie inside DIR (default: the nearest folder above\n"
            "            the level holding .foldspace-root, else the level's folder)\n"
            "  --help    this text\n"
            "\n"
            "exit status: 0 every level is valid, 1 some level is not, 2 bad usage\n");
}

int fs_cmd_validate(int argc, char **argv) {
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
        if (strcmp(argv[i], "--content") == 0) { i++; continue; }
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
        }
        fs_world_destroy(w);
    }
    return bad ? 1 : 0;
}
