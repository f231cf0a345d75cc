/* test_nav_replay.c - agents and input scripts: in every demo level an agent walks a planned path
 * (A*) from the camera's room to a node in another room with the player's walk code, and each guide
 * of the <level>.game.json files walks to its goal; the agent's per-tick inputs are recorded as a
 * script, saved, loaded and replayed headless on a fresh player, which must end in the same room at
 * the same position, bit for bit. */
#include "nav_test_util.h"

typedef struct walk_result {
    int room;
    double pos[3];
    bool done;
    int ticks;
    int crossings;
} walk_result;

static bool walk_agent(const fs_world *w, const fs_nav_graph *g, const fs_nav_world_if *wi, int sroom, const double spos[3],
                       int groom, const double gpos[3], double speed, fs_nav_script *rec, walk_result *res, const char *label)
{
    fs_nav_body_params bp = FS_NAV_BODY_DEFAULT;
    fs_error err = { 0 };
    fs_nav_agent a = { 0 };
    a.path.cost = INFINITY;
    a.speed = speed;
    double fwd[3] = { 1, 0, 0 };
    int sn = fs_nav_graph_nearest(g, sroom, spos);
    CHECK(sn >= 0);
    if (sn < 0) return false;
    const fs_nav_node *s = fs_nav_graph_node(g, sn);
    fs_nav_player_init(&a.body, s->room, s->pos, fwd);
    fs_status st = fs_nav_agent_plan(&a, g, groom, gpos, &err);
    if (st) {
        fprintf(stderr, "%s: plan: %s\n", label, err.msg);
        CHECK(st == FS_OK);
        return false;
    }
    const fs_nav_node *goal = fs_nav_graph_node(g, a.path.nodes[a.path.count - 1]);
    int max_ticks = 60 * 90;
    int t = 0;
    for (; t < max_ticks && !a.done; t++) {
        fs_nav_input in;
        fs_nav_agent_think(&a, g, &bp, &in);
        if (a.done) break;
        fs_nav_script_push(rec, &in, 1, &err);
        fs_nav_player_tick(&a.body, &bp, wi, &in, 1.0 / rec->tick_rate);
    }
    /* let it come to rest */
    fs_nav_input idle = { 0 };
    for (int k = 0; k < 30; k++) {
        fs_nav_script_push(rec, &idle, 1, &err);
        fs_nav_player_tick(&a.body, &bp, wi, &idle, 1.0 / rec->tick_rate);
    }
    res->room = a.body.room;
    memcpy(res->pos, a.body.pos, sizeof res->pos);
    res->done = a.done;
    res->ticks = t;
    res->crossings = a.body.crossings;
    double miss = a.body.room == goal->room ? fs_v3_dist(a.body.pos, goal->pos) : a.body.room == goal->room2 ? fs_v3_dist(a.body.pos, goal->pos2)
                                                                                                             : INFINITY;
    printf("  %-34s %-6s -> %-6s path %3d nodes %6.2f m, walked %4d ticks, %d doors, ended in %s %.3f from the goal node\n", label,
           w->polytopes[sroom].name, w->polytopes[groom].name, a.path.count, a.path.cost, t, a.body.crossings,
           w->polytopes[a.body.room].name, miss);
    CHECK(a.done);
    CHECK(a.body.room == groom || (goal->door >= 0 && a.body.room == goal->room2));
    CHECK(miss < 0.2);
    fs_nav_agent_free(&a);
    return a.done;
}

static void replay_check(const fs_world *w, const fs_nav_graph *g, const fs_nav_world_if *wi, int sroom, const double spos[3],
                         const fs_nav_script *rec, const walk_result *res)
{
    /* save, load, replay on a fresh player: the state checks need no rendering */
    char path[] = "/tmp/fs_nav_replay_XXXXXX";
    int fd = mkstemp(path);
    CHECK(fd >= 0);
    if (fd >= 0) close(fd);
    fs_error err = { 0 };
    CHECK(fs_nav_script_save(path, rec, &err) == FS_OK);
    fs_nav_script s;
    CHECK(fs_nav_script_load(path, &s, &err) == FS_OK);
    remove(path);
    fs_nav_body_params bp = FS_NAV_BODY_DEFAULT;
    fs_nav_player p;
    double fwd[3] = { 1, 0, 0 };
    const fs_nav_node *n0 = fs_nav_graph_node(g, fs_nav_graph_nearest(g, sroom, spos));
    fs_nav_player_init(&p, n0->room, n0->pos, fwd);
    for (int i = 0; i < s.count; i++) fs_nav_player_tick(&p, &bp, wi, &s.ticks[i], 1.0 / s.tick_rate);
    CHECK_EQ_INT(p.room, res->room);
    CHECK(p.pos[0] == res->pos[0] && p.pos[1] == res->pos[1] && p.pos[2] == res->pos[2]);
    CHECK_EQ_INT(p.crossings, res->crossings);
    (void)w;
    fs_nav_script_free(&s);
}

static void level(const char *name)
{
    fs_world *w = nav_test_load(name);
    CHECK(w != NULL);
    if (!w) return;
    printf("%s\n", name);
    fs_error err = { 0 };
    fs_nav_body_params bp = FS_NAV_BODY_DEFAULT;
    fs_nav_graph_params gp = FS_NAV_GRAPH_DEFAULT;
    gp.radius = bp.radius + 0.02; /* plan with a little clearance to spare */
    fs_nav_graph *g = NULL;
    fs_nav_collision *c = NULL;
    CHECK(fs_nav_graph_build(w, &gp, &g, &err) == FS_OK);
    CHECK(fs_nav_collision_create(w, bp.radius, &c, &err) == FS_OK);
    if (!g || !c) {
        fs_nav_graph_destroy(g);
        fs_nav_collision_destroy(c);
        fs_world_destroy(w);
        return;
    }
    fs_nav_world_if wi = fs_nav_collision_iface(c);
    if (fs_nav_graph_count(g) == 0) {
        printf("  no walkable floor: nothing to walk\n");
        fs_nav_graph_destroy(g);
        fs_nav_collision_destroy(c);
        fs_world_destroy(w);
        return;
    }
    /* 1: from the camera's room to a node in another room (if there is one) */
    int sroom = w->camera.polytope;
    double spos[3] = { w->camera.pos[0], w->camera.pos[1], w->m == 3 ? 0.31 : 0 };
    int sn = fs_nav_graph_nearest(g, sroom, spos);
    int gn = -1;
    unsigned long long seed = 4242;
    for (int k = 0; k < 200 && gn < 0; k++) {
        int cand = (int)(fs_test_rand(&seed) * fs_nav_graph_count(g));
        const fs_nav_node *nd = fs_nav_graph_node(g, cand);
        if (nd->door >= 0 || (w->npolytopes > 1 && nd->room == sroom)) continue;
        fs_nav_path p;
        fs_nav_find_path(g, sn, cand, FS_NAV_ASTAR, &p, &err);
        if (p.count > 0 && p.cost > (w->npolytopes > 1 ? 3.0 : 1.5)) gn = cand;
        fs_nav_path_free(&p);
    }
    CHECK(gn >= 0);
    if (gn >= 0) {
        const fs_nav_node *goal = fs_nav_graph_node(g, gn);
        fs_nav_script rec;
        fs_nav_script_init(&rec, 60);
        walk_result res;
        walk_agent(w, g, &wi, sroom, spos, goal->room, goal->pos, 1.0, &rec, &res, "camera room to another room");
        replay_check(w, g, &wi, sroom, spos, &rec, &res);
        fs_nav_script_free(&rec);
    }
    /* 2: the guides */
    char gpath[1024];
    snprintf(gpath, sizeof gpath, "%s/levels/%.*s.game.json", nav_test_content(), (int)(strlen(name) - 5), name);
    fs_nav_guide_def defs[8];
    int nd = 0;
    fs_status st = fs_nav_guides_load(gpath, w, defs, 8, &nd, &err);
    if (st == FS_OK) {
        for (int i = 0; i < nd; i++) {
            fs_nav_script rec;
            fs_nav_script_init(&rec, 60);
            walk_result res;
            char label[128];
            snprintf(label, sizeof label, "guide \"%.60s\"", defs[i].name);
            walk_agent(w, g, &wi, defs[i].start_room, defs[i].start, defs[i].goal_room, defs[i].goal, defs[i].speed, &rec, &res, label);
            CHECK(res.crossings >= 1);
            replay_check(w, g, &wi, defs[i].start_room, defs[i].start, &rec, &res);
            fs_nav_script_free(&rec);
        }
        CHECK(nd >= 1);
    } else {
        CHECK(st == FS_ERR_IO); /* no guides for this level */
    }
    fs_nav_graph_destroy(g);
    fs_nav_collision_destroy(c);
    fs_world_destroy(w);
}

int main(void)
{
    char **levels = nav_test_levels();
    for (int i = 0; levels[i]; i++) level(levels[i]);
    nav_test_levels_free(levels);
    return TEST_RESULT();
}
