/* test_nav_move.c - the player body: gravity and floors, sliding along walls, through a door, collision
 * with the neighbour's geometry while straddling a doorway, no tunnelling at high speed, no jitter or
 * double crossing standing in a doorway, and the same final state at 30 and 144 rendered frames per
 * second (fixed-step clock). The first tests hand the movement code a tiny world of two planes
 * through the narrow interface, without any fs_world. */
#include "nav_test_util.h"

/* ---- a tiny world: floor z = 0 and a wall x = 5, as infinite planes ---- */
static void tiny_trace(void *user, int room, const double s[3], const double e[3], double r, fs_nav_trace *out)
{
    (void)user;
    (void)room;
    out->fraction = 1;
    out->hit = false;
    const double planes[2][4] = { { 0, 0, 1, 0 }, { -1, 0, 0, -5 } }; /* n.x >= d is free space (n points into it) */
    for (int k = 0; k < 2; k++) {
        const double *n = planes[k];
        double ds = n[0] * s[0] + n[1] * s[1] + n[2] * s[2] - n[3], de = n[0] * e[0] + n[1] * e[1] + n[2] * e[2] - n[3];
        if (de >= ds || de >= r) continue; /* moving away, or never gets within r */
        double t = ds <= r ? 0 : (ds - r) / (ds - de);
        if (t < out->fraction) {
            out->fraction = t;
            out->hit = true;
            out->normal[0] = n[0];
            out->normal[1] = n[1];
            out->normal[2] = n[2];
        }
    }
}
static int tiny_contents(void *user, int room, const double p[3], int *to, double xf[4][4])
{
    (void)user;
    (void)room;
    (void)p;
    (void)to;
    (void)xf;
    return FS_NAV_IN_ROOM;
}

static void test_tiny_world(void)
{
    fs_nav_world_if wi = { .user = NULL, .m = 3, .trace = tiny_trace, .contents = tiny_contents };
    fs_nav_body_params bp = FS_NAV_BODY_DEFAULT;
    fs_nav_player p;
    double start[3] = { 0, 0, 2 }, fwd[3] = { 1, 0, 0 };
    fs_nav_player_init(&p, 0, start, fwd);
    fs_nav_input idle = { 0 };
    for (int i = 0; i < 120; i++) fs_nav_player_tick(&p, &bp, &wi, &idle, 1.0 / 60);
    CHECK(p.on_ground);
    CHECK_NEAR(p.pos[2], bp.radius, 1e-4);
    /* walk diagonally into the wall: stop at x = 5 - r, keep sliding along y */
    fs_nav_input walk = { .fwd = 1, .yaw = 0 };
    p.fwd[0] = cos(0.5);
    p.fwd[1] = sin(0.5);
    for (int i = 0; i < 240; i++) fs_nav_player_tick(&p, &bp, &wi, &walk, 1.0 / 60);
    CHECK(p.pos[0] <= 5 - bp.radius + 1e-9);
    CHECK(p.pos[0] > 5 - bp.radius - 1e-3);
    CHECK(p.pos[1] > 4.0); /* slid along the wall */
    CHECK_NEAR(p.pos[2], bp.radius, 1e-4);
    /* jump: apex about v^2 / 2g above, back on the ground after */
    double top = 0;
    fs_nav_input jump = { .buttons = FS_NAV_BTN_JUMP };
    fs_nav_player_tick(&p, &bp, &wi, &jump, 1.0 / 60);
    for (int i = 0; i < 120; i++) {
        fs_nav_player_tick(&p, &bp, &wi, &idle, 1.0 / 60);
        top = fmax(top, p.pos[2]);
    }
    CHECK_NEAR(top - bp.radius, bp.jump_speed * bp.jump_speed / (2 * bp.gravity), 0.08);
    CHECK(p.on_ground);
    printf("tiny world: rest z %.6f, wall x %.6f, jump apex %.3f (v^2/2g %.3f)\n", p.pos[2], p.pos[0], top - bp.radius,
           bp.jump_speed * bp.jump_speed / (2 * bp.gravity));
}

/* ---- fs_world worlds ---- */
static fs_nav_collision *make_coll(const fs_world *w)
{
    fs_nav_collision *c = NULL;
    fs_error err = { 0 };
    CHECK(fs_nav_collision_create(w, 0.3, &c, &err) == FS_OK);
    return c;
}

static void settle(fs_nav_player *p, const fs_nav_body_params *bp, const fs_nav_world_if *wi)
{
    fs_nav_input idle = { 0 };
    for (int i = 0; i < 60; i++) fs_nav_player_tick(p, bp, wi, &idle, 1.0 / 60);
}

static void test_through_door(void)
{
    fs_world *w = nav_test_two_rooms(false, 1.2);
    fs_error err = { 0 };
    CHECK(fs_world_finalize(w, &err) == FS_OK);
    fs_nav_collision *c = make_coll(w);
    fs_nav_world_if wi = fs_nav_collision_iface(c);
    fs_nav_body_params bp = FS_NAV_BODY_DEFAULT;
    fs_nav_player p;
    double start[3] = { 1, 2, 0.5 }, fwd[3] = { 1, 0, 0 };
    fs_nav_player_init(&p, 0, start, fwd);
    settle(&p, &bp, &wi);
    fs_nav_input walk = { .fwd = 1 };
    for (int i = 0; i < 180; i++) fs_nav_player_tick(&p, &bp, &wi, &walk, 1.0 / 60);
    CHECK_EQ_INT(p.room, 1);
    CHECK_EQ_INT(p.crossings, 1);
    CHECK(p.pos[0] > 3.5 - 1e-9 && p.pos[0] <= 4 - bp.radius + 1e-6); /* at B's far wall */
    CHECK_NEAR(p.pos[1], 2, 1e-6);
    printf("through a door: room %d, crossings %d, pos %.4f %.4f %.4f\n", p.room, p.crossings, p.pos[0], p.pos[1], p.pos[2]);
    /* a door narrower than the body: it stops at the frame */
    fs_nav_collision_destroy(c);
    fs_world_destroy(w);
    w = nav_test_two_rooms(false, 0.5);
    CHECK(fs_world_finalize(w, &err) == FS_OK);
    c = make_coll(w);
    wi = fs_nav_collision_iface(c);
    fs_nav_player_init(&p, 0, start, fwd);
    settle(&p, &bp, &wi);
    for (int i = 0; i < 120; i++) fs_nav_player_tick(&p, &bp, &wi, &walk, 1.0 / 60);
    CHECK_EQ_INT(p.room, 0);
    CHECK(p.pos[0] < 4.0);
    fs_nav_collision_destroy(c);
    fs_world_destroy(w);
}

/* Straddling the doorway, the body must feel an object of the neighbour room just beyond the door. */
static void test_straddle(void)
{
    double r = 0.3;
    double result[2];
    for (int with = 0; with < 2; with++) {
        fs_world *w = nav_test_two_rooms(false, 1.0); /* door y in [1.5, 2.5] */
        fs_error err = { 0 };
        if (with) {
            double bmin[3] = { 0.05, 2.2, 0 }, bmax[3] = { 0.5, 2.6, 2 };
            CHECK(fs_world_add_box_object(w, 1, bmin, bmax, 0, "post", &err) == FS_OK);
        }
        CHECK(fs_world_finalize(w, &err) == FS_OK);
        fs_nav_collision *c = make_coll(w);
        fs_nav_world_if wi = fs_nav_collision_iface(c);
        fs_nav_body_params bp = FS_NAV_BODY_DEFAULT;
        fs_nav_player p;
        double start[3] = { 3.9, 1.8, 0.5 }, fwd[3] = { 0, 1, 0 };
        fs_nav_player_init(&p, 0, start, fwd);
        settle(&p, &bp, &wi);
        fs_nav_input walk = { .fwd = 1 };
        /* a sphere glancing off a convex edge rolls around it back into A: record where the first
         * contact pushed it off its line x = 3.9 */
        result[with] = NAN;
        double prev_y = p.pos[1];
        for (int i = 0; i < 600; i++) {
            fs_nav_player_tick(&p, &bp, &wi, &walk, 1.0 / 600);
            if (isnan(result[with]) && p.pos[0] < 3.9 - 1e-6) result[with] = prev_y;
            prev_y = p.pos[1];
        }
        CHECK_EQ_INT(p.room, 0);
        fs_nav_collision_destroy(c);
        fs_world_destroy(w);
    }
    /* without the post: stopped by the door frame edge at y = 2.5 - sqrt(r^2 - 0.1^2) */
    CHECK_NEAR(result[0], 2.5 - sqrt(r * r - 0.01), 1e-2);
    /* with it: by the post's face at y = 2.2, reached at y + sqrt(r^2 - 0.15^2) */
    CHECK_NEAR(result[1], 2.2 - sqrt(r * r - 0.15 * 0.15), 1e-2);
    printf("straddling: stopped at y %.4f by the frame, at y %.4f by the neighbour's post\n", result[0], result[1]);
}

/* 200 m/s (3.3 m per tick) into a 5 cm thick slab: never through. And through a door at that speed:
 * exactly one crossing. */
static void test_tunnelling(void)
{
    fs_world *w = nav_test_two_rooms(false, 1.2);
    fs_error err = { 0 };
    double bmin[3] = { 2.0, 0, 0 }, bmax[3] = { 2.05, 1.2, 3 };
    CHECK(fs_world_add_box_object(w, 0, bmin, bmax, 0, "slab", &err) == FS_OK);
    CHECK(fs_world_finalize(w, &err) == FS_OK);
    fs_nav_collision *c = make_coll(w);
    fs_nav_world_if wi = fs_nav_collision_iface(c);
    fs_nav_body_params bp = FS_NAV_BODY_DEFAULT;
    bp.walk_speed = 200;
    bp.accel = 1000;
    fs_nav_player p;
    double start[3] = { 0.5, 0.6, 0.5 }, fwd[3] = { 1, 0, 0 };
    fs_nav_player_init(&p, 0, start, fwd);
    settle(&p, &bp, &wi);
    fs_nav_input walk = { .fwd = 1 };
    for (int i = 0; i < 60; i++) fs_nav_player_tick(&p, &bp, &wi, &walk, 1.0 / 60);
    CHECK(p.pos[0] <= 2.0 - bp.radius + 1e-6);
    CHECK_EQ_INT(p.room, 0);
    double s2[3] = { 0.5, 2.0, 0.5 };
    fs_nav_player_init(&p, 0, s2, fwd);
    settle(&p, &bp, &wi);
    for (int i = 0; i < 60; i++) fs_nav_player_tick(&p, &bp, &wi, &walk, 1.0 / 60);
    CHECK_EQ_INT(p.room, 1);
    CHECK_EQ_INT(p.crossings, 1);
    CHECK(p.pos[0] <= 4 - bp.radius + 1e-6);
    fs_nav_collision_destroy(c);
    fs_world_destroy(w);
}

/* Standing in the doorway and shuffling back and forth by millimetres: no double crossings, and the
 * position seen in room A's frame moves continuously. */
static void test_doorway_hysteresis(void)
{
    fs_world *w = nav_test_two_rooms(false, 1.2);
    fs_error err = { 0 };
    CHECK(fs_world_finalize(w, &err) == FS_OK);
    fs_nav_collision *c = make_coll(w);
    fs_nav_world_if wi = fs_nav_collision_iface(c);
    fs_nav_body_params bp = FS_NAV_BODY_DEFAULT;
    fs_nav_player p;
    double start[3] = { 4.0 + 5e-4, 2, 0.5 }, fwd[3] = { 1, 0, 0 }; /* inside the hysteresis band beyond A */
    fs_nav_player_init(&p, 0, start, fwd);
    settle(&p, &bp, &wi);
    int changes = 0, room = p.room;
    double prev = p.pos[0] + (p.room == 1 ? 4 : 0), maxjump = 0;
    unsigned long long seed = 7;
    for (int i = 0; i < 600; i++) {
        fs_nav_input in = { .fwd = (float)((fs_test_rand(&seed) - 0.5) * 0.004) };
        fs_nav_player_tick(&p, &bp, &wi, &in, 1.0 / 60);
        if (p.room != room) {
            changes++;
            room = p.room;
        }
        double x = p.pos[0] + (p.room == 1 ? 4 : 0); /* B = A + 4 along x */
        maxjump = fmax(maxjump, fabs(x - prev));
        prev = x;
    }
    printf("doorway: %d room changes in 600 ticks of shuffling, largest step %.2e\n", changes, maxjump);
    CHECK(changes <= 1);
    CHECK(maxjump < 1e-3);
    fs_nav_collision_destroy(c);
    fs_world_destroy(w);
}

/* The same per-tick input at 30 and at 144 rendered frames per second: identical final state. */
static void run_at_fps(const fs_world *w, const fs_nav_world_if *wi, const fs_nav_script *s, double fps, fs_nav_player *out,
                       int *frames)
{
    fs_nav_body_params bp = FS_NAV_BODY_DEFAULT;
    fs_nav_clock clk;
    fs_nav_clock_init(&clk, s->tick_rate);
    double start[3] = { 1, 2, 0.5 }, fwd[3] = { 1, 0, 0 };
    fs_nav_player_init(out, 0, start, fwd);
    int tick = 0;
    *frames = 0;
    while (tick < s->count) {
        int n = fs_nav_clock_advance(&clk, 1.0 / fps);
        for (int k = 0; k < n && tick < s->count; k++, tick++) fs_nav_player_tick(out, &bp, wi, &s->ticks[tick], clk.dt);
        (*frames)++;
        fs_camera cam;
        fs_nav_player_camera(out, w, &bp, 70, &cam); /* what a frame would render */
    }
}

static void test_frame_rate(void)
{
    fs_world *w = nav_test_two_rooms(false, 1.2);
    fs_error err = { 0 };
    CHECK(fs_world_finalize(w, &err) == FS_OK);
    fs_nav_collision *c = make_coll(w);
    fs_nav_world_if wi = fs_nav_collision_iface(c);
    fs_nav_script s;
    fs_nav_script_init(&s, 60);
    fs_nav_input a = { .fwd = 1 }, b = { .fwd = 1, .yaw = 0.02f, .buttons = FS_NAV_BTN_JUMP }, d = { .side = 1, .pitch = 0.01f };
    fs_nav_script_push(&s, &a, 60, &err);
    fs_nav_script_push(&s, &b, 30, &err);
    fs_nav_script_push(&s, &d, 45, &err);
    fs_nav_script_push(&s, &a, 90, &err);
    fs_nav_player p30, p144;
    int f30, f144;
    run_at_fps(w, &wi, &s, 30, &p30, &f30);
    run_at_fps(w, &wi, &s, 144, &p144, &f144);
    printf("frame rate: %d ticks in %d frames at 30 fps and %d frames at 144 fps; room %d/%d, x %.9f/%.9f\n", s.count, f30, f144,
           p30.room, p144.room, p30.pos[0], p144.pos[0]);
    CHECK_EQ_INT(p30.ticks, (long long)s.count);
    CHECK(memcmp(&p30, &p144, sizeof p30) == 0);
    CHECK_EQ_INT(p30.room, 1);
    /* clamped catch-up: a 5 s stall runs at most max_frame / dt ticks */
    fs_nav_clock clk;
    fs_nav_clock_init(&clk, 60);
    CHECK_EQ_INT(fs_nav_clock_advance(&clk, 5.0), 15);
    /* a script survives a save and load bit for bit */
    char path[] = "/tmp/fs_nav_script_XXXXXX";
    int fd = mkstemp(path);
    CHECK(fd >= 0);
    if (fd >= 0) close(fd);
    CHECK(fs_nav_script_save(path, &s, &err) == FS_OK);
    fs_nav_script s2;
    CHECK(fs_nav_script_load(path, &s2, &err) == FS_OK);
    CHECK_EQ_INT(s2.count, s.count);
    CHECK(s2.count == s.count && memcmp(s2.ticks, s.ticks, sizeof *s.ticks * (size_t)s.count) == 0);
    remove(path);
    fs_nav_script_free(&s2);
    fs_nav_script_free(&s);
    fs_nav_collision_destroy(c);
    fs_world_destroy(w);
}

/* Random walking, turning and jumping for 20000 ticks in every demo level: the centre never leaves
 * the manifold (at most the hysteresis band beyond a door plane), never comes closer than the radius
 * to a wall away from the door patches or to an object (up to 1 mm). */
static double obj_dist(const fs_world *w, const fs_object *o, const double x[3])
{
    if (o->kind == FS_OBJ_SPHERE) {
        double d[3] = { x[0] - o->center[0], x[1] - o->center[1], w->m == 3 ? x[2] - o->center[2] : 0 };
        return sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) - o->radius;
    }
    if (o->kind != FS_OBJ_BOX) return INFINITY;
    double s = 0;
    for (int i = 0; i < (w->m == 3 ? 3 : 2); i++) {
        double e = fmax(o->bmin[i] - x[i], fmax(0.0, x[i] - o->bmax[i]));
        s += e * e;
    }
    return sqrt(s);
}

static void fuzz_level(const char *name)
{
    fs_world *w = nav_test_load(name);
    CHECK(w != NULL);
    if (!w) return;
    fs_nav_collision *c = make_coll(w);
    if (!c) {
        fs_world_destroy(w);
        return;
    }
    fs_nav_world_if wi = fs_nav_collision_iface(c);
    fs_nav_body_params bp = FS_NAV_BODY_DEFAULT;
    fs_nav_player p;
    double start[3] = { w->camera.pos[0], w->camera.pos[1], w->m == 3 ? bp.radius + 0.01 : 0 };
    fs_nav_player_init(&p, w->camera.polytope, start, w->camera.view);
    unsigned long long seed = 2024;
    fs_nav_input in = { 0 };
    int hold = 0, outside = 0, wall = 0, obj = 0;
    double worst_out = -INFINITY, worst_wall = 0, worst_obj = 0;
    for (int t = 0; t < 20000; t++) {
        if (hold-- <= 0) {
            in.fwd = (float)((int)(fs_test_rand(&seed) * 3) - 1);
            in.side = (float)((int)(fs_test_rand(&seed) * 3) - 1);
            in.buttons = fs_test_rand(&seed) < 0.1 ? FS_NAV_BTN_JUMP : 0;
            in.yaw = (float)((fs_test_rand(&seed) - 0.5) * 0.2);
            hold = (int)(fs_test_rand(&seed) * 60);
            if (fs_test_rand(&seed) < 0.05) {
                in.fwd = 1;
                bp.walk_speed = 40;
            } else bp.walk_speed = 3; /* bursts of speed */
        }
        fs_nav_player_tick(&p, &bp, &wi, &in, 1.0 / 60);
        int to;
        double xf[4][4];
        if (wi.contents(wi.user, p.room, p.pos, &to, xf) == FS_NAV_OUTSIDE) outside++;
        const fs_polytope *P = &w->polytopes[p.room];
        worst_out = fmax(worst_out, fs_polytope_sdist(P, p.pos));
        for (int f = 0; f < P->nfacets; f++) {
            double s = fs_v3_dot(P->facets[f].normal, p.pos) - P->facets[f].offset, q[3];
            fs_v3_mad(p.pos, P->facets[f].normal, -s, q);
            if (fs_world_door_at(w, p.room, f, q, bp.radius) >= 0) continue;
            if (s > -bp.radius + 1e-3) {
                wall++;
                worst_wall = fmax(worst_wall, s + bp.radius);
            }
        }
        for (int o = P->first_object; o < P->first_object + P->object_count; o++) {
            double d = obj_dist(w, &w->objects[o], p.pos);
            if (d < bp.radius - 1e-3) {
                obj++;
                worst_obj = fmax(worst_obj, bp.radius - d);
            }
        }
    }
    printf("fuzz %-18s 20000 ticks, %3d crossings: outside %d (max sdist %.1e), wall %d (%.1e), object %d (%.1e)\n", name,
           p.crossings, outside, worst_out, wall, worst_wall, obj, worst_obj);
    CHECK_EQ_INT(outside, 0);
    CHECK(worst_out <= 1e-3 + 1e-6);
    CHECK_EQ_INT(wall, 0);
    CHECK_EQ_INT(obj, 0);
    fs_nav_collision_destroy(c);
    fs_world_destroy(w);
}

int main(void)
{
    char **levels = nav_test_levels();
    for (int i = 0; levels[i]; i++) fuzz_level(levels[i]);
    nav_test_levels_free(levels);
    test_tiny_world();
    test_through_door();
    test_straddle();
    test_tunnelling();
    test_doorway_hysteresis();
    test_frame_rate();
    return TEST_RESULT();
}
