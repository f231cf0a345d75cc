/* test_nav_fly.c - free flight (fs_nav_fly.h) through S^3 as the boundary of the 120-cell
 * (content/curved/s3_120cell_fly.json): the space where flying straight ahead brings you back from
 * behind.
 *
 * The length that closes a straight flight comes from the construction, not from a run: the level
 * starts at the centre of a dodecahedron looking at the centre of a facet; opposite facets of a
 * dodecahedron are parallel, so the line runs through facet centres, crossing each cell in
 * 2 x inradius, along a great circle of cells whose centres are theta apart seen from the centre of
 * S^3 (theta from the level's own poses in R^4: 36 degrees for the 120-cell). It closes after
 * K = 360 / theta cells, at L = K x 2 x inradius.
 *
 *   test_nav_fly               in-process: fly L (dt chosen so the ticks sum to L) along every facet
 *                              direction of the start cell; each flight either comes back to the
 *                              start (position and direction errors reported) or meets an object,
 *                              which it touches without entering and slides off (as walking does); the n-D camera (poses, eq. 7 and the crossing
 *                              rotation) flown alongside agrees with the intrinsic one.
 *   test_nav_fly --play DRIVER the same through `play --headless --fly --replay` (only forward input,
 *                              60 ticks per second): back in the start cell after K crossings, short
 *                              of the start by exactly L - N v / 60. */
#include "fs_nav_fly.h"
#include "nav_test_util.h"

#define TICK 60.0

typedef struct fly_setup {
    fs_world *w;
    int start;
    double centre[3], r_in, theta_deg, L;
    int K;
} fly_setup;

static double vec_dist(const double a[3], const double b[3]) { return fs_v3_dist(a, b); }

static bool setup(fly_setup *s, char *path, size_t n)
{
    memset(s, 0, sizeof *s);
    snprintf(path, n, "%s/curved/s3_120cell_fly.json", nav_test_content());
    fs_error err = { 0 };
    if (fs_level_load(path, &s->w, &err) != FS_OK) {
        fprintf(stderr, "%s: %s\n", path, err.msg);
        return false;
    }
    const fs_world *w = s->w;
    s->start = w->camera.polytope;
    const fs_polytope *P = &w->polytopes[s->start];
    for (int v = 0; v < P->nverts; v++)
        for (int k = 0; k < 3; k++) s->centre[k] += P->verts[v][k] / P->nverts;
    /* the start is the cell's centre and the view a facet normal (what makes the flight close) */
    CHECK(vec_dist(w->camera.pos, s->centre) < 1e-9);
    double t;
    int f = fs_polytope_exit(P, w->camera.pos, w->camera.view, -1, &t);
    CHECK(f >= 0);
    if (f < 0) return false;
    CHECK_NEAR(fs_v3_dot(P->facets[f].normal, w->camera.view), 1.0, 1e-9);
    s->r_in = P->facets[f].offset - fs_v3_dot(P->facets[f].normal, s->centre);
    /* the neighbour across that facet: its centre's direction from the centre of S^3 (poses) */
    int d = fs_world_door_at(w, s->start, f, (double[3]){ s->centre[0] + t * w->camera.view[0], s->centre[1] + t * w->camera.view[1], s->centre[2] + t * w->camera.view[2] }, 1e-6);
    CHECK(d >= 0 && w->has_poses && w->n == 4);
    if (d < 0 || !w->has_poses) return false;
    int nb = w->doors[d].to;
    double cn[3] = { 0, 0, 0 };
    const fs_polytope *Q = &w->polytopes[nb];
    for (int v = 0; v < Q->nverts; v++)
        for (int k = 0; k < 3; k++) cn[k] += Q->verts[v][k] / Q->nverts;
    fs_vec a = fs_pose_point(w, s->start, s->centre), b = fs_pose_point(w, nb, cn);
    double cosang = fs_vdot(4, a, b) / (fs_vnorm(4, a) * fs_vnorm(4, b));
    s->theta_deg = acos(cosang) * 180 / M_PI;
    s->K = (int)lround(360.0 / s->theta_deg);
    CHECK_NEAR(360.0 / s->theta_deg, (double)s->K, 1e-6);
    s->L = s->K * 2 * s->r_in;
    printf("start %s at its centre, view along facet %d's normal; inradius %.9f, cell centres %.6f degrees apart in R^4: "
           "the line closes after K = %d cells, L = %.9f\n",
           w->polytopes[s->start].name, f, s->r_in, s->theta_deg, s->K, s->L);
    return true;
}

/* Closest distance from p to triangle abc (Ericson, Real-Time Collision Detection 5.1.5). */
static double tri_dist(const double p[3], const double a[3], const double b[3], const double c[3])
{
    double ab[3], ac[3], ap[3], q[3];
    fs_v3_sub(b, a, ab);
    fs_v3_sub(c, a, ac);
    fs_v3_sub(p, a, ap);
    double d1 = fs_v3_dot(ab, ap), d2 = fs_v3_dot(ac, ap);
    if (d1 <= 0 && d2 <= 0) return vec_dist(p, a);
    double bp[3];
    fs_v3_sub(p, b, bp);
    double d3 = fs_v3_dot(ab, bp), d4 = fs_v3_dot(ac, bp);
    if (d3 >= 0 && d4 <= d3) return vec_dist(p, b);
    double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) {
        fs_v3_mad(a, ab, d1 / (d1 - d3), q);
        return vec_dist(p, q);
    }
    double cp[3];
    fs_v3_sub(p, c, cp);
    double d5 = fs_v3_dot(ab, cp), d6 = fs_v3_dot(ac, cp);
    if (d6 >= 0 && d5 <= d6) return vec_dist(p, c);
    double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) {
        fs_v3_mad(a, ac, d2 / (d2 - d6), q);
        return vec_dist(p, q);
    }
    double va = d3 * d6 - d5 * d4;
    if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) {
        double bc[3];
        fs_v3_sub(c, b, bc);
        fs_v3_mad(b, bc, (d4 - d3) / ((d4 - d3) + (d5 - d6)), q);
        return vec_dist(p, q);
    }
    double den = 1 / (va + vb + vc), v = vb * den, ww = vc * den;
    for (int k = 0; k < 3; k++) q[k] = a[k] + ab[k] * v + ac[k] * ww;
    return vec_dist(p, q);
}

static double object_dist(const fs_world *w, int poly, const double p[3])
{
    double best = INFINITY;
    const fs_polytope *P = &w->polytopes[poly];
    for (int o = P->first_object; o < P->first_object + P->object_count; o++) {
        const fs_object *ob = &w->objects[o];
        for (int t = ob->first_tri; t < ob->first_tri + ob->tri_count; t++)
            best = fmin(best, tri_dist(p, w->tris[t].v[0], w->tris[t].v[1], w->tris[t].v[2]));
    }
    return best;
}

static int in_process(void)
{
    fly_setup s;
    char path[1100];
    if (!setup(&s, path, sizeof path)) {
        fs_world_destroy(s.w);
        return TEST_RESULT() ? 1 : 1;
    }
    fs_world *w = s.w;
    fs_nav_collision *coll = NULL;
    fs_error err = { 0 };
    fs_nav_body_params bp = FS_NAV_BODY_DEFAULT;
    CHECK(fs_nav_collision_create(w, bp.radius, &coll, &err) == FS_OK);
    fs_nav_world_if wi = fs_nav_collision_iface(coll);
    /* N ticks whose steps sum to L exactly */
    int N = (int)lround(s.L / (bp.walk_speed / TICK));
    double dt = s.L / (bp.walk_speed * N);
    const fs_polytope *P = &w->polytopes[s.start];
    int back = 0, deflected = 0;
    printf("facet  flight                      cells  pos error     view error    up turned (deg)  n-D vs intrinsic\n");
    for (int f = 0; f < P->nfacets; f++) {
        fs_nav_cam c;
        double view[3], up[3], tmp[3] = { 0, 0, 1 };
        fs_v3_copy(view, P->facets[f].normal);
        if (fabs(view[2]) > 0.9) fs_v3_set(tmp, 1, 0, 0);
        fs_v3_mad(tmp, view, -fs_v3_dot(tmp, view), up);
        fs_v3_normalize(up);
        fs_nav_cam_init(&c, w, s.start, s.centre, view, up);
        fs_nav_cam start = c;
        fs_nav_cam_nd nd;
        CHECK(fs_nav_cam_nd_init(&nd, w, &c));
        double nd_err = 0;
        int cells[64], ncells = 0;
        bool distinct = true;
        fs_nav_input in = { .fwd = 1 };
        double min_od = INFINITY; /* closest approach of the body centre to an object of its cell */
        for (int k = 0; k < N; k++) {
            int before = c.poly;
            fs_nav_fly_tick(&c, &bp, &wi, &in, dt);
            min_od = fmin(min_od, object_dist(w, c.poly, c.pos));
            if (c.poly != before && ncells < 64) {
                for (int i = 0; i < ncells; i++)
                    if (cells[i] == c.poly) distinct = false;
                cells[ncells++] = c.poly;
            }
            fs_nav_cam_nd_move(&nd, w, fs_nav_cam_nd_velocity(&nd, bp.walk_speed, 0, 0, dt));
            nd_err = fmax(nd_err, fs_nav_cam_compare(w, &c, &nd));
        }
        double pe = c.poly == s.start ? vec_dist(c.pos, start.pos) : INFINITY;
        double ve = vec_dist(c.view, start.view);
        double ut = acos(fmax(-1.0, fmin(1.0, fs_v3_dot(c.up, start.up)))) * 180 / M_PI;
        bool came_back = c.poly == s.start && c.crossings == s.K && pe < 1e-6;
        if (came_back) {
            back++;
            /* K cells, every one once, the last the start; no object touched on the way */
            CHECK(distinct && ncells == s.K && cells[s.K - 1] == s.start);
            CHECK_EQ_INT(ncells, s.K);
            CHECK(ve < 1e-9);
            CHECK(nd_err < 1e-6);
            CHECK(min_od > bp.radius);
            printf("%5d  back to the start            %5d  %.3e     %.3e     %10.6f        %.3e\n", f, c.crossings, pe, ve, ut, nd_err);
        } else {
            /* not back: an object was in the way. The body touched it (closest approach = its radius)
             * without entering it, and slid off or stopped, as walking does */
            printf("%5d  deflected by an object       %5d  ends in %s, %.3f from the start; closest approach to an object %.6f "
                   "(radius %.2f)\n",
                   f, c.crossings, w->polytopes[c.poly].name, c.poly == s.start ? pe : NAN, min_od, bp.radius);
            CHECK(min_od >= bp.radius - 1e-6 && min_od <= bp.radius + 1e-3);
            deflected++;
        }
    }
    /* the level's start direction comes back (it is the demo's promise), and the construction puts
     * an object on at least one other ring (the objects stop the flight as they stop walking) */
    fs_nav_cam c;
    fs_nav_cam_from_world(&c, w);
    fs_nav_input in = { .fwd = 1 };
    for (int k = 0; k < N; k++) fs_nav_fly_tick(&c, &bp, &wi, &in, dt);
    CHECK(c.poly == s.start && c.crossings == s.K);
    CHECK(vec_dist(c.pos, w->camera.pos) < 1e-6);
    printf("from the level's start: %d crossings, back in %s, position error %.3e, view error %.3e (%d ticks of %.9f s)\n", c.crossings,
           w->polytopes[c.poly].name, vec_dist(c.pos, w->camera.pos), vec_dist(c.view, w->camera.view), N, dt);
    printf("%d facet directions came back, %d were deflected by objects\n", back, deflected);
    CHECK(back >= 2);
    CHECK(deflected >= 1);
    fs_nav_collision_destroy(coll);
    fs_world_destroy(w);
    return TEST_RESULT();
}

static int through_play(const char *driver, const char *tmpdir)
{
    fly_setup s;
    char path[1100];
    if (!setup(&s, path, sizeof path)) {
        fs_world_destroy(s.w);
        return 1;
    }
    const fs_world *w = s.w;
    fs_nav_body_params bp = FS_NAV_BODY_DEFAULT;
    int N = (int)lround(s.L / (bp.walk_speed / TICK));
    double shortfall = s.L - N * bp.walk_speed / TICK; /* the ticks at 60 Hz do not sum to L exactly */
    char script[1200], cmd[4000];
    snprintf(script, sizeof script, "%s/fly120_forward.txt", tmpdir);
    FILE *f = fopen(script, "w");
    CHECK(f != NULL);
    if (!f) return 1;
    fprintf(f, "foldspace-input/1 %g\n# only forward, %d ticks: the length that closes the ring of %d cells\n1 0 0 0 0 0 x%d\n", TICK, N,
            s.K, N);
    fclose(f);
    snprintf(cmd, sizeof cmd, "'%s' '%s' --headless --fly --replay '%s' --quiet", driver, path, script);
    FILE *p = popen(cmd, "r");
    CHECK(p != NULL);
    if (!p) return 1;
    char line[1024], room[64] = "";
    double pos[3] = { 0 }, view[3] = { 0 }, up[3];
    int crossings = -1, got = 0;
    unsigned long long tick = 0;
    while (fgets(line, sizeof line, p)) {
        fputs(line, stdout);
        if (sscanf(line, "final: tick %llu room %63s pos %lf %lf %lf crossings %d (fly) view %lf %lf %lf up %lf %lf %lf", &tick, room, &pos[0],
                   &pos[1], &pos[2], &crossings, &view[0], &view[1], &view[2], &up[0], &up[1], &up[2]) == 12)
            got = 1;
    }
    int rc = pclose(p);
    CHECK(rc == 0);
    CHECK(got);
    CHECK(!strcmp(room, w->polytopes[s.start].name));
    CHECK_EQ_INT(crossings, s.K);
    CHECK_EQ_INT((long long)tick, N);
    double pe = vec_dist(pos, w->camera.pos), ve = vec_dist(view, w->camera.view);
    printf("play --fly, %d ticks at %g Hz (only forward): %s after %d crossings; %.6f from the start (predicted shortfall %.6f), "
           "view error %.2e (printed to 6 digits)\n",
           N, TICK, room, crossings, pe, shortfall, ve);
    CHECK_NEAR(pe, fabs(shortfall), 2e-6);
    CHECK(ve < 2e-6);
    fs_world_destroy(s.w);
    return TEST_RESULT();
}

/* Up, down and roll in a room with walls (house3_4d's red room, 4 m cube, walls on -z and +z): up
 * stops at the ceiling with the body touching it, down at the floor; rolling for 1 s turns up about
 * the view by 1.5 rad and leaves the view alone. */
static void keys_and_walls(void)
{
    fs_world *w = nav_test_load("house3_4d.json");
    CHECK(w != NULL);
    if (!w) return;
    fs_nav_collision *coll = NULL;
    fs_error err = { 0 };
    fs_nav_body_params bp = FS_NAV_BODY_DEFAULT;
    CHECK(fs_nav_collision_create(w, bp.radius, &coll, &err) == FS_OK);
    fs_nav_world_if wi = fs_nav_collision_iface(coll);
    fs_nav_cam c;
    double pos[3] = { 2, 2, 2 }, view[3] = { 1, 0, 0 }, up[3] = { 0, 0, 1 };
    fs_nav_cam_init(&c, w, fs_world_find_polytope(w, "red"), pos, view, up);
    fs_nav_input in = { .up = 1 };
    for (int k = 0; k < 120; k++) fs_nav_fly_tick(&c, &bp, &wi, &in, 1 / TICK);
    printf("up for 2 s: z = %.6f (ceiling 4 - radius = %.2f)\n", c.pos[2], 4 - bp.radius);
    CHECK_NEAR(c.pos[2], 4 - bp.radius, 1e-4);
    CHECK_NEAR(c.pos[0], 2, 1e-9);
    in.up = -1;
    for (int k = 0; k < 120; k++) fs_nav_fly_tick(&c, &bp, &wi, &in, 1 / TICK);
    CHECK_NEAR(c.pos[2], bp.radius, 1e-4);
    /* the jump button is up too when the up axis is 0 */
    in = (fs_nav_input){ .buttons = FS_NAV_BTN_JUMP };
    fs_nav_fly_tick(&c, &bp, &wi, &in, 1 / TICK);
    CHECK_NEAR(c.pos[2], bp.radius + bp.walk_speed / TICK, 1e-4);
    in = (fs_nav_input){ .buttons = FS_NAV_BTN_ROLL_LEFT };
    for (int k = 0; k < 60; k++) fs_nav_fly_tick(&c, &bp, &wi, &in, 1 / TICK);
    double ang = acos(fmax(-1.0, fmin(1.0, fs_v3_dot(c.up, up))));
    printf("roll left for 1 s: up turned by %.9f rad about the view (%.1f rad/s), towards the left: up.y = %.6f\n", ang,
           FS_NAV_FLY_ROLL_RATE, c.up[1]);
    CHECK_NEAR(ang, FS_NAV_FLY_ROLL_RATE, 1e-9);
    CHECK(c.up[1] > 0.9); /* left of +x view with +z up is +y */
    CHECK(vec_dist(c.view, view) < 1e-12);
    in = (fs_nav_input){ .buttons = FS_NAV_BTN_ROLL_RIGHT };
    for (int k = 0; k < 60; k++) fs_nav_fly_tick(&c, &bp, &wi, &in, 1 / TICK);
    CHECK(vec_dist(c.up, up) < 1e-9);
    fs_nav_collision_destroy(coll);
    fs_world_destroy(w);
}

int main(int argc, char **argv)
{
    if (argc >= 3 && !strcmp(argv[1], "--play")) return through_play(argv[2], argc >= 4 ? argv[3] : ".");
    keys_and_walls();
    return in_process();
}
