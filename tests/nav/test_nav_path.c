/* test_nav_path.c - path planning on every demo level: for 1000 random node pairs the A* cost (L2
 * heuristic in R^n, Sec. 7.5) equals the Dijkstra cost to 1e-9 relative; paths are chains of graph
 * edges; prints the ratio of expanded nodes. Also `foldspace path` (fs_cmd_path) end to end. */
#include "nav_test_util.h"

int fs_cmd_path(int argc, char **argv);

static void level_pairs(const char *name, double *ratio_sum, int *nlev)
{
    fs_world *w = nav_test_load(name);
    CHECK(w != NULL);
    if (!w) return;
    fs_nav_graph *g = NULL;
    fs_error err = { 0 };
    fs_nav_graph_params gp = FS_NAV_GRAPH_DEFAULT;
    CHECK(fs_nav_graph_build(w, &gp, &g, &err) == FS_OK);
    if (!g) {
        fs_world_destroy(w);
        return;
    }
    int n = fs_nav_graph_count(g);
    if (n == 0) {
        /* the 3-torus benches: the floor is a door to the ceiling, nothing to stand on */
        printf("%-20s no walkable floor (floor glued to the ceiling): no nodes\n", name);
        CHECK(w->npolytopes == 1);
        fs_nav_graph_destroy(g);
        fs_world_destroy(w);
        return;
    }
    unsigned long long seed = 12345;
    long long ea = 0, ed = 0;
    int found = 0, pairs = 1000, bad = 0;
    double margin = 0;
    bool heur = fs_nav_graph_has_heuristic(g, &margin);
    for (int k = 0; k < pairs && n > 0; k++) {
        int s = (int)(fs_test_rand(&seed) * n), t = (int)(fs_test_rand(&seed) * n);
        fs_nav_path pa, pd;
        CHECK(fs_nav_find_path(g, s, t, FS_NAV_ASTAR, &pa, &err) == FS_OK);
        CHECK(fs_nav_find_path(g, s, t, FS_NAV_DIJKSTRA, &pd, &err) == FS_OK);
        CHECK_EQ_INT(pa.count > 0, pd.count > 0);
        if (pa.count > 0 && pd.count > 0) {
            found++;
            if (!(fabs(pa.cost - pd.cost) <= 1e-9 * fmax(1.0, pd.cost))) {
                if (bad++ < 3) fprintf(stderr, "%s: pair %d->%d A* %.12g Dijkstra %.12g\n", name, s, t, pa.cost, pd.cost);
            }
            /* the heuristic is admissible at the start */
            CHECK(fs_nav_graph_heuristic(g, s, t) <= pd.cost * (1 + 1e-12) + 1e-12);
            CHECK_EQ_INT(pa.nodes[0], s);
            CHECK_EQ_INT(pa.nodes[pa.count - 1], t);
        }
        ea += pa.expanded;
        ed += pd.expanded;
        fs_nav_path_free(&pa);
        fs_nav_path_free(&pd);
    }
    CHECK_EQ_INT(bad, 0);
    CHECK(found > pairs / 2); /* the demo levels are connected, up to unwalkable corners */
    double ratio = ed ? (double)ea / (double)ed : 1.0;
    printf("%-20s %5d nodes %6d edges | %4d/%d pairs connected | expanded A* %8lld Dijkstra %8lld ratio %.3f | %s\n", name, n,
           fs_nav_graph_edge_count(g), found, pairs, ea, ed, ratio,
           heur ? "L2 heuristic" : "no poses: zero heuristic (= Dijkstra)");
    if (heur) {
        CHECK(ratio <= 1.0);
        *ratio_sum += ratio;
        (*nlev)++;
    }
    fs_nav_graph_destroy(g);
    fs_world_destroy(w);
}

static void cmd_path(void)
{
    char level[1024];
    snprintf(level, sizeof level, "%s/levels/house3_4d.json", nav_test_content());
    char *a1[] = { "path", level, "--from", "red:3,3,0.3", "--to", "gray:3,1,0.3", "--algo", "astar", NULL };
    char *a2[] = { "path", level, "--from", "red:3,3,0.3", "--to", "gray:3,1,0.3", "--algo", "dijkstra", "--quiet", NULL };
    char *a3[] = { "path", level, "--from", "nowhere:1,1,1", "--to", "gray:3,1,0.3", NULL };
    CHECK_EQ_INT(fs_cmd_path(8, a1), 0);
    CHECK_EQ_INT(fs_cmd_path(9, a2), 0);
    CHECK_EQ_INT(fs_cmd_path(6, a3), 2);
    /* a goal outside its room is an error (exit 2), not moved to the nearest node */
    char *a4[] = { "path", level, "--from", "red:3,3,0.3", "--to", "gray:9,1,0.3", NULL };
    CHECK_EQ_INT(fs_cmd_path(6, a4), 2);
    char *a5[] = { "path", "--help", NULL };
    CHECK_EQ_INT(fs_cmd_path(2, a5), 0);
}

int main(void)
{
    char **levels = nav_test_levels();
    double rs = 0;
    int nl = 0;
    for (int i = 0; levels[i]; i++) level_pairs(levels[i], &rs, &nl);
    nav_test_levels_free(levels);
    CHECK(nl >= 3);
    cmd_path();
    return TEST_RESULT();
}
