/* cmd_path.c - `foldspace path`: plan a path between two points of a level with A* (L2 heuristic of
 * paper Sec. 7.5) or Dijkstra over the navigation graph of engine/nav, and print it. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fs_level.h"
#include "fs_nav.h"

static void path__usage(FILE *f)
{
    fprintf(f,
            "usage: foldspace path LEVEL --from ROOM:x,y,z --to ROOM:x,y,z [--algo astar|dijkstra]\n"
            "                      [--cell C] [--radius R] [--quiet] [--content DIR]\n"
            "\n"
            "Plans a walk for a body of radius R (default 0.3) from one point to another, over a grid of\n"
            "spacing C (default 0.5) on the rooms' floors and through their doors, doors from a room back\n"
            "into itself included. Points are room-local; m = 2 levels take ROOM:x,y. For m = 3 the height z\n"
            "only has to lie inside the room: the walk is on the walking plane z = floor + R.\n"
            "\n"
            "A point outside its room, over a floor that is a door, or where a body of radius R would overlap\n"
            "a wall or an object is an error naming the room and the point (the point is never moved).\n"
            "\n"
            "Output, one item per line:\n"
            "  start ROOM:x,y,z          the start as used (z on the walking plane)\n"
            "  ROOM:x,y,z [(door)]       each graph node passed, room-local; (door): a node on a door patch,\n"
            "                            printed in the room it is entered from; the next line is in the room\n"
            "                            beyond (for a door into the same room, the same room's other side)\n"
            "  goal ROOM:x,y,z           the goal as used\n"
            "  cost L                    the walk's intrinsic length (straight legs to and from the grid\n"
            "                            included), or \"no path\"\n"
            "  expanded E of N nodes (M edges)   search effort, and the graph's size\n"
            "  algorithm ...             dijkstra, or astar with the heuristic used (L2 in R^n minus a\n"
            "                            margin when the level has poses; zero, i.e. Dijkstra, without)\n"
            "With --quiet only the lines from cost on are printed.\n"
            "\n"
            "Exit status 0: path found, 1: no path, 2: bad arguments, level or point.\n");
}

/* "ROOM:x,y[,z]" */
static bool path__parse_point(const fs_world *w, const char *s, int *room, double pos[3])
{
    const char *colon = strrchr(s, ':');
    if (!colon) return false;
    char name[128];
    size_t l = (size_t)(colon - s);
    if (l == 0 || l >= sizeof name) return false;
    memcpy(name, s, l);
    name[l] = 0;
    *room = fs_world_find_polytope(w, name);
    if (*room < 0) return false;
    pos[0] = pos[1] = pos[2] = 0;
    int k = 0, used = 0;
    k = sscanf(colon + 1, "%lf,%lf,%lf%n", &pos[0], &pos[1], &pos[2], &used);
    if (k == 2) {
        used = 0;
        k = sscanf(colon + 1, "%lf,%lf%n", &pos[0], &pos[1], &used);
    }
    if (k < 2 || colon[1 + used] != '\0' || !isfinite(pos[0]) || !isfinite(pos[1]) || !isfinite(pos[2])) return false;
    /* the same rule as the level's points: inside the room */
    if (!(fs_polytope_sdist(&w->polytopes[*room], pos) < 0)) {
        fprintf(stderr, "path: %s is not inside room \"%s\"\n", s, name);
        return false;
    }
    return true;
}

int fs_cmd_path(int argc, char **argv)
{
    const char *level = NULL, *from = NULL, *to = NULL, *algo = "astar", *content = NULL;
    bool quiet = false;
    fs_nav_graph_params gp = FS_NAV_GRAPH_DEFAULT;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            path__usage(stdout);
            return 0;
        } else if (!strcmp(a, "--from") && i + 1 < argc) from = argv[++i];
        else if (!strcmp(a, "--to") && i + 1 < argc) to = argv[++i];
        else if (!strcmp(a, "--algo") && i + 1 < argc) algo = argv[++i];
        else if (!strcmp(a, "--cell") && i + 1 < argc) gp.cell = atof(argv[++i]);
        else if (!strcmp(a, "--radius") && i + 1 < argc) gp.radius = atof(argv[++i]);
        else if (!strcmp(a, "--quiet")) quiet = true;
        else if (!strcmp(a, "--content") && i + 1 < argc) content = argv[++i];
        else if (a[0] != '-' && !level) level = a;
        else {
            fprintf(stderr, "path: unexpected argument \"%s\"\n", a);
            path__usage(stderr);
            return 2;
        }
    }
    if (!level || !from || !to) {
        path__usage(stderr);
        return 2;
    }
    fs_nav_algo al;
    if (!strcmp(algo, "astar")) al = FS_NAV_ASTAR;
    else if (!strcmp(algo, "dijkstra")) al = FS_NAV_DIJKSTRA;
    else {
        fprintf(stderr, "path: --algo must be astar or dijkstra, not \"%s\"\n", algo);
        return 2;
    }
    if (!(gp.cell > 0) || !(gp.radius > 0)) {
        fprintf(stderr, "path: --cell and --radius must be > 0\n");
        return 2;
    }
    gp.connect = 2.4 * gp.cell;

    fs_world *w = NULL;
    fs_error err = { 0 };
    char msg[1400];
    if (fs_level_load_in(level, content, &w, &err) != FS_OK) {
        fs_error_format(&err, msg, sizeof msg);
        fprintf(stderr, "path: %s\n", msg);
        return 2;
    }
    int ra, rb;
    double pa[3], pb[3];
    if (!path__parse_point(w, from, &ra, pa) || !path__parse_point(w, to, &rb, pb)) {
        fprintf(stderr, "path: --from/--to must be ROOM:x,y,z with ROOM a polytope of the level\n");
        fs_world_destroy(w);
        return 2;
    }
    fs_nav_graph *g = NULL;
    if (fs_nav_graph_build(w, &gp, &g, &err) != FS_OK) {
        fs_error_format(&err, msg, sizeof msg);
        fprintf(stderr, "path: %s\n", msg);
        fs_world_destroy(w);
        return 2;
    }
    int rc = 1;
    fs_nav_path p;
    double ps[3], pg[3];
    if (fs_nav_plan(g, ra, pa, rb, pb, al, &p, ps, pg, &err) != FS_OK) {
        fs_error_format(&err, msg, sizeof msg);
        fprintf(stderr, "path: %s\n", msg);
        rc = 2;
    } else {
        double margin = 0;
        bool h = fs_nav_graph_has_heuristic(g, &margin);
        bool found = p.cost < INFINITY;
        if (!quiet && found) {
            printf("start %s:%.4f,%.4f,%.4f\n", w->polytopes[ra].name, ps[0], ps[1], ps[2]);
            for (int i = 0; i < p.count; i++) {
                const fs_nav_node *nd = fs_nav_graph_node(g, p.nodes[i]);
                printf("%s:%.4f,%.4f,%.4f%s\n", w->polytopes[nd->room].name, nd->pos[0], nd->pos[1], nd->pos[2],
                       nd->door >= 0 ? "  (door)" : "");
            }
            printf("goal %s:%.4f,%.4f,%.4f\n", w->polytopes[rb].name, pg[0], pg[1], pg[2]);
        }
        if (found) {
            printf("cost %.9f\n", p.cost);
            rc = 0;
        } else {
            printf("no path\n");
        }
        printf("expanded %d of %d nodes (%d edges)\n", p.expanded, fs_nav_graph_count(g), fs_nav_graph_edge_count(g));
        if (al == FS_NAV_DIJKSTRA) printf("algorithm dijkstra\n");
        else if (h) printf("algorithm astar, heuristic L2 in R^%d minus margin %.3g (pose residual x door nodes)\n", w->n, margin);
        else printf("algorithm astar without poses: zero heuristic (= Dijkstra)\n");
        fs_nav_path_free(&p);
    }
    fs_nav_graph_destroy(g);
    fs_world_destroy(w);
    return rc;
}
