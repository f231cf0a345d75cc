/* test_nav_selfdoor.c - the planner (fs_nav_plan) on levels whose doors lead from a room back into
 * itself or join the same two rooms twice, against closed forms: a periodic room's geodesic distance
 * is the shortest of the straight lines to the lattice images of the goal; a one-room level glued +x
 * to -x walks 1.0 through its door, not 5.0 across the room. A* equals Dijkstra; a goal in an object
 * or outside its room is an error naming both. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fs_level.h"
#include "fs_nav.h"
#include "fs_test.h"

static fs_world *level(const char *rooms, const char *doors)
{
    char text[8192];
    snprintf(text, sizeof text,
             "{\"format\": \"foldspace-level/1\", \"manifold_dim\": 3, \"materials\": {\"w\": {\"diffuse\": [0.5, 0.5, 0.5]}},\n"
             " \"polytopes\": %s,\n \"doors\": %s,\n"
             " \"camera\": {\"polytope\": \"a\", \"position\": [1, 1, 1], \"view\": [1, 0, 0]}}\n",
             rooms, doors);
    fs_world *w = NULL;
    fs_error err;
    if (fs_level_load_string(text, "selfdoor.json", &w, &err) != FS_OK) {
        char line[1600];
        fs_error_format(&err, line, sizeof line);
        fprintf(stderr, "%s\n", line);
    }
    CHECK(w != NULL);
    return w;
}

static double plan(const fs_nav_graph *g, int ra, double ax, double ay, int rb, double bx, double by, fs_nav_algo al)
{
    fs_nav_path p;
    fs_error err;
    double s[3], t[3];
    fs_status st = fs_nav_plan(g, ra, (double[3]){ ax, ay, 1.0 }, rb, (double[3]){ bx, by, 1.0 }, al, &p, s, t, &err);
    CHECK_EQ_INT(st, FS_OK);
    if (st) fprintf(stderr, "  %s\n", err.msg);
    double c = p.cost;
    fs_nav_path_free(&p);
    return c;
}

/* The case: a 6 x 4 x 3 room, +x glued to -x. */
static void one_room(void)
{
    fs_world *w = level("[{\"name\": \"a\", \"box\": [6, 4, 3], \"material\": \"w\"}]",
                        "[{\"a\": {\"polytope\": \"a\", \"facet\": \"+x\"}, \"b\": {\"polytope\": \"a\", \"facet\": \"-x\"}}]");
    if (!w) return;
    fs_nav_graph *g = NULL;
    fs_error err;
    fs_nav_graph_params gp = FS_NAV_GRAPH_DEFAULT;
    CHECK(fs_nav_graph_build(w, &gp, &g, &err) == FS_OK);
    if (g) {
        double ca = plan(g, 0, 0.5, 2, 0, 5.5, 2, FS_NAV_ASTAR), cd = plan(g, 0, 0.5, 2, 0, 5.5, 2, FS_NAV_DIJKSTRA);
        printf("one room glued +x to -x: (0.5, 2) -> (5.5, 2) costs %.9f (A*), %.9f (Dijkstra); across the room 5.0\n", ca, cd);
        CHECK_NEAR(ca, 1.0, 1e-9);
        CHECK_NEAR(cd, 1.0, 1e-9);
        /* errors name the room and the point; nothing is moved */
        fs_nav_path p;
        double s[3], t[3];
        CHECK(fs_nav_plan(g, 0, (double[3]){ 1, 2, 1 }, 0, (double[3]){ 7, 2, 1 }, FS_NAV_ASTAR, &p, s, t, &err) == FS_ERR_GEOMETRY);
        printf("  %s\n", err.msg);
        CHECK(strstr(err.msg, "the goal (7, 2, 1) is outside room \"a\""));
        CHECK(fs_nav_plan(g, 0, (double[3]){ 1, 2, 5 }, 0, (double[3]){ 2, 2, 1 }, FS_NAV_ASTAR, &p, s, t, &err) == FS_ERR_GEOMETRY);
        CHECK(strstr(err.msg, "the start (1, 2, 5) is outside room \"a\""));
        /* the body stands wholly in its room: not across a door, not against a wall */
        CHECK(fs_nav_plan(g, 0, (double[3]){ 0.1, 2, 1 }, 0, (double[3]){ 5, 2, 1 }, FS_NAV_ASTAR, &p, s, t, &err) == FS_ERR_GEOMETRY);
        CHECK(strstr(err.msg, "that part of it is a door"));
        CHECK(fs_nav_plan(g, 0, (double[3]){ 3, 0.1, 1 }, 0, (double[3]){ 3, 2, 1 }, FS_NAV_ASTAR, &p, s, t, &err) == FS_ERR_GEOMETRY);
        CHECK(strstr(err.msg, "overlaps facet 2"));
    }
    fs_nav_graph_destroy(g);
    fs_world_destroy(w);
}

/* A room periodic in x and y (6 x 5, floor and ceiling walls, a crate): the geodesic distance is the
 * shortest straight line to an image of the goal under the lattice (6 Z x 5 Z) when no crate is in
 * the way; the planner's walk is at least that and within the grid's detour of it. */
static void torus_room(void)
{
    fs_world *w = level("[{\"name\": \"a\", \"box\": [6, 5, 3], \"material\": \"w\","
                        "  \"objects\": [{\"type\": \"box\", \"name\": \"crate\", \"min\": [2.5, 2, 0], \"max\": [3.5, 3, 1], \"material\": \"w\"}]}]",
                        "[{\"a\": {\"polytope\": \"a\", \"facet\": \"+x\"}, \"b\": {\"polytope\": \"a\", \"facet\": \"-x\"}},"
                        " {\"a\": {\"polytope\": \"a\", \"facet\": \"+y\"}, \"b\": {\"polytope\": \"a\", \"facet\": \"-y\"}}]");
    if (!w) return;
    fs_nav_graph *g = NULL;
    fs_error err;
    fs_nav_graph_params gp = FS_NAV_GRAPH_DEFAULT;
    CHECK(fs_nav_graph_build(w, &gp, &g, &err) == FS_OK);
    if (!g) {
        fs_world_destroy(w);
        return;
    }
    /* the crate in the middle: an error naming it */
    fs_nav_path p;
    double s[3], t[3];
    CHECK(fs_nav_plan(g, 0, (double[3]){ 1, 1, 1 }, 0, (double[3]){ 3, 2.5, 1 }, FS_NAV_ASTAR, &p, s, t, &err) == FS_ERR_GEOMETRY);
    printf("  %s\n", err.msg);
    CHECK(strstr(err.msg, "the goal (3, 2.5, 1) in room \"a\" is inside object 0 \"crate\""));
    unsigned long long seed = 99;
    int n = 0, through = 0;
    double worst = 1.0, worst_excess = 0;
    for (int k = 0; k < 200; k++) {
        /* points in the outer band, so the crate never blocks the straight geodesic */
        double ax = 0.31 + 1.2 * fs_test_rand(&seed), ay = 0.31 + 4.38 * fs_test_rand(&seed);
        double bx = 4.49 + 1.2 * fs_test_rand(&seed), by = 0.31 + 4.38 * fs_test_rand(&seed);
        double geo = INFINITY;
        for (int i = -1; i <= 1; i++)
            for (int j = -1; j <= 1; j++) geo = fmin(geo, hypot(bx + 6 * i - ax, by + 5 * j - ay));
        double ca = plan(g, 0, ax, ay, 0, bx, by, FS_NAV_ASTAR), cd = plan(g, 0, ax, ay, 0, bx, by, FS_NAV_DIJKSTRA);
        if (!(fabs(ca - cd) <= 1e-9 * fmax(1.0, cd)) || !(ca >= geo - 1e-9) || !(ca <= 1.1 * geo + 0.3)) {
            if (fs_test_failures++ < 5)
                fprintf(stderr, "pair (%.3f, %.3f) -> (%.3f, %.3f): A* %.9g Dijkstra %.9g geodesic %.9g\n", ax, ay, bx, by, ca, cd, geo);
        }
        if (ca < hypot(bx - ax, by - ay) - 1.0) through++;
        worst = fmax(worst, ca / geo);
        worst_excess = fmax(worst_excess, ca - geo);
        n++;
    }
    printf("periodic room, %d pairs: walk / geodesic at most %.4f (excess at most %.3f); %d walks go through a door "
           "and are more than 1.0 shorter than the straight line across the room\n",
           n, worst, worst_excess, through);
    CHECK(through > n / 2);
    fs_nav_graph_destroy(g);
    fs_world_destroy(w);
}

/* Two rooms glued on both sides (a ring of two) and a room whose +x door leads into its own +y wall
 * (a quarter turn about the vertical: a cone). */
static void same_pair_and_turn(void)
{
    fs_world *w = level("[{\"name\": \"a\", \"box\": [4, 4, 3], \"material\": \"w\"}, {\"name\": \"b\", \"box\": [4, 4, 3], \"material\": \"w\"}]",
                        "[{\"a\": {\"polytope\": \"a\", \"facet\": \"+x\"}, \"b\": {\"polytope\": \"b\", \"facet\": \"-x\"}},"
                        " {\"a\": {\"polytope\": \"b\", \"facet\": \"+x\"}, \"b\": {\"polytope\": \"a\", \"facet\": \"-x\"}}]");
    if (w) {
        fs_nav_graph *g = NULL;
        fs_error err;
        fs_nav_graph_params gp = FS_NAV_GRAPH_DEFAULT;
        CHECK(fs_nav_graph_build(w, &gp, &g, &err) == FS_OK);
        if (g) {
            double c1 = plan(g, 0, 0.5, 2, 1, 3.5, 2, FS_NAV_ASTAR), c2 = plan(g, 0, 3.5, 2, 1, 0.5, 2, FS_NAV_DIJKSTRA);
            printf("two rooms glued twice: a(0.5,2) -> b(3.5,2) %.9f, a(3.5,2) -> b(0.5,2) %.9f (both 1.0)\n", c1, c2);
            CHECK_NEAR(c1, 1.0, 1e-9);
            CHECK_NEAR(c2, 1.0, 1e-9);
        }
        fs_nav_graph_destroy(g);
        fs_world_destroy(w);
    }
    w = level("[{\"name\": \"a\", \"box\": [4, 4, 3], \"material\": \"w\"}]",
              "[{\"a\": {\"polytope\": \"a\", \"facet\": \"+x\"}, \"b\": {\"polytope\": \"a\", \"facet\": \"+y\"}, \"turn\": 0}]");
    if (w) {
        fs_nav_graph *g = NULL;
        fs_error err;
        fs_nav_graph_params gp = FS_NAV_GRAPH_DEFAULT;
        CHECK(fs_nav_graph_build(w, &gp, &g, &err) == FS_OK);
        if (g) {
            /* the door takes (4, y) to (y, 4): the goal (1, 3.5) is seen at (4.5, 1) beyond +x, 1.0 away */
            double ca = plan(g, 0, 3.5, 1, 0, 1, 3.5, FS_NAV_ASTAR), cd = plan(g, 0, 3.5, 1, 0, 1, 3.5, FS_NAV_DIJKSTRA);
            printf("room turned into itself: (3.5, 1) -> (1, 3.5) %.6f (unfolded straight line 1.0, across the room %.3f)\n",
                   ca, hypot(2.5, 2.5));
            CHECK_NEAR(ca, cd, 1e-9);
            CHECK(ca >= 1.0 - 1e-9 && ca <= 1.1);
        }
        fs_nav_graph_destroy(g);
        fs_world_destroy(w);
    }
}

int main(void)
{
    one_room();
    torus_room();
    same_pair_and_turn();
    return TEST_RESULT();
}
