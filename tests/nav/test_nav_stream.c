/* test_nav_stream.c - streaming by distance (Sec. 7.5): from many camera positions, the resident set
 * (L2 distance of the n-D images within the budget) contains every polytope that a ray reaches within
 * the budget (rays walked through the doors) and every polytope whose door-path distance (a BFS over
 * doors accumulating intrinsic distances between patch centres, an upper bound of the geodesic
 * distance) is within it; on a generated 40-room chain it is much smaller than the whole. */
#include "nav_test_util.h"

/* Walk a ray intrinsically (docs/shading.md without objects) and mark the polytopes it visits. */
static void ray_visit(const fs_world *w, int poly, const double pos[3], const double dir[3], double budget, uint8_t *seen)
{
    double x[3] = { pos[0], pos[1], pos[2] }, d[3] = { dir[0], dir[1], dir[2] };
    int skip = -1;
    double used = 0;
    seen[poly] = 1;
    for (int k = 0; k < 256; k++) {
        double t;
        int f = fs_polytope_exit(&w->polytopes[poly], x, d, skip, &t);
        if (f < 0 || used + t > budget) return;
        used += t;
        double q[3];
        for (int i = 0; i < 3; i++) q[i] = x[i] + t * d[i];
        int door = fs_world_door_at(w, poly, f, q, 1e-6);
        if (door < 0) return;
        fs_door_map_point(&w->doors[door], q, x);
        fs_door_map_dir(&w->doors[door], d, d);
        poly = w->doors[door].to;
        skip = w->doors[door].to_facet;
        seen[poly] = 1;
    }
}

static void centre_of(const fs_door *D, double c[3])
{
    c[0] = c[1] = c[2] = 0;
    for (int i = 0; i < D->npatch; i++)
        for (int k = 0; k < 3; k++) c[k] += D->patch[i][k] / D->npatch;
}

/* Upper bound of the geodesic distance to each polytope via paths through door patch centres. */
static void door_path_dist(const fs_world *w, int poly, const double pos[3], double *dist)
{
    int nd = w->ndoors;
    double *dd = malloc(sizeof *dd * (size_t)(nd + 1));
    uint8_t *done = calloc((size_t)nd + 1, 1);
    for (int p = 0; p < w->npolytopes; p++) dist[p] = INFINITY;
    dist[poly] = 0;
    for (int d = 0; d < nd; d++) {
        dd[d] = INFINITY;
        if (w->doors[d].from == poly) {
            double c[3];
            centre_of(&w->doors[d], c);
            dd[d] = fs_v3_dist(pos, c);
        }
    }
    for (;;) {
        int u = -1;
        for (int d = 0; d < nd; d++)
            if (!done[d] && dd[d] < INFINITY && (u < 0 || dd[d] < dd[u])) u = d;
        if (u < 0) break;
        done[u] = 1;
        const fs_door *D = &w->doors[u];
        if (dd[u] < dist[D->to]) dist[D->to] = dd[u];
        double ce[3];
        centre_of(&w->doors[D->twin], ce);
        for (int e = 0; e < nd; e++) {
            if (w->doors[e].from != D->to || done[e]) continue;
            double c[3];
            centre_of(&w->doors[e], c);
            double v = dd[u] + fs_v3_dist(ce, c);
            if (v < dd[e]) dd[e] = v;
        }
    }
    free(dd);
    free(done);
}

static void check_level(fs_world *w, const char *name, const double *budgets, int nb, int positions, int *min_res, int *max_res)
{
    fs_nav_cam c;
    fs_nav_cam_from_world(&c, w);
    unsigned long long seed = 99;
    uint8_t *mask = malloc((size_t)w->npolytopes), *seen = malloc((size_t)w->npolytopes);
    double *dist = malloc(sizeof *dist * (size_t)w->npolytopes);
    int missed = 0, checks = 0;
    *min_res = w->npolytopes;
    *max_res = 0;
    for (int s = 0; s < positions; s++) {
        /* wander to a new camera position */
        for (int k = 0; k < 20; k++) {
            fs_nav_cam_look(&c, w->m, (fs_test_rand(&seed) - 0.5) * 0.6, (fs_test_rand(&seed) - 0.5) * 0.6);
            double d[3];
            fs_nav_cam_velocity(&c, 3, 0, 0, 0.05, d);
            fs_nav_cam_move(&c, w, d);
        }
        door_path_dist(w, c.poly, c.pos, dist);
        for (int b = 0; b < nb; b++) {
            int n = fs_nav_resident(w, c.poly, c.pos, budgets[b], mask);
            *min_res = n < *min_res ? n : *min_res;
            *max_res = n > *max_res ? n : *max_res;
            memset(seen, 0, (size_t)w->npolytopes);
            for (int r = 0; r < 64; r++) {
                double dir[3] = { fs_test_rand(&seed) - 0.5, fs_test_rand(&seed) - 0.5, w->m == 3 ? fs_test_rand(&seed) - 0.5 : 0 };
                fs_v3_normalize(dir);
                ray_visit(w, c.poly, c.pos, dir, budgets[b], seen);
            }
            for (int p = 0; p < w->npolytopes; p++) {
                checks++;
                if ((seen[p] || dist[p] <= budgets[b]) && !mask[p]) {
                    if (missed++ < 5) fprintf(stderr, "%s: polytope %d reachable within %.2f but not resident\n", name, p, budgets[b]);
                }
            }
        }
    }
    CHECK_EQ_INT(missed, 0);
    printf("%-20s %4d polytopes | resident %d..%d over %d positions x %d budgets | %d checks, %d missed | %s\n", name,
           w->npolytopes, *min_res, *max_res, positions, nb, checks, missed, w->has_poses ? "L2 of n-D images" : "door-graph bound");
    free(mask);
    free(seen);
    free(dist);
}

/* A chain of boxes along x in R^4 bending into w halfway (a 90 degree turn in the x-w plane):
 * intrinsically a straight corridor, in R^n an L. */
static fs_world *make_chain(int count)
{
    fs_world *w = fs_world_create(3);
    fs_error err = { 0 };
    fs_material mat = { .name = "m", .diffuse = { 0.5f, 0.5f, 0.5f } };
    int mi;
    fs_world_add_material(w, &mat, &mi, &err);
    double size[3] = { 3, 3, 3 };
    for (int i = 0; i < count; i++) {
        char nm[32];
        snprintf(nm, sizeof nm, "c%d", i);
        int p;
        CHECK(fs_world_add_box(w, nm, size, mi, &p, &err) == FS_OK);
        double o[4] = { 0 }, t[12] = { 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0 };
        int half = count / 2;
        if (i < half) o[0] = 3.0 * i;
        else {
            o[0] = 3.0 * half;
            o[3] = 3.0 * (i - half);
            t[0] = 0;
            t[3] = 1;
        } /* tangent x -> w */
        CHECK(fs_world_set_pose(w, p, 4, o, t, NULL, &err) == FS_OK);
    }
    for (int i = 0; i + 1 < count; i++)
        CHECK(fs_world_add_door(w, i, FS_BOX_PX, 0, NULL, i + 1, FS_BOX_NX, 0, NULL, NULL, NULL, &err) == FS_OK);
    w->camera.polytope = 0;
    w->camera.pos[0] = 1.5;
    w->camera.pos[1] = 1.5;
    w->camera.pos[2] = 1.5;
    w->camera.view[0] = 1;
    w->camera.up[2] = 1;
    w->camera.fov_deg = 70;
    if (fs_world_finalize(w, &err) != FS_OK) {
        fprintf(stderr, "chain: %s\n", err.msg);
        fs_world_destroy(w);
        return NULL;
    }
    return w;
}

int main(void)
{
    char **levels = nav_test_levels();
    for (int i = 0; levels[i]; i++) {
        fs_world *w = nav_test_load(levels[i]);
        CHECK(w != NULL);
        if (!w) continue;
        double b[3] = { 3.0, 8.0, w->render.max_distance > 0 ? w->render.max_distance : 60 };
        int lo, hi;
        check_level(w, levels[i], b, 3, 40, &lo, &hi);
        fs_world_destroy(w);
    }
    nav_test_levels_free(levels);
    fs_world *w = make_chain(40);
    CHECK(w != NULL);
    if (w) {
        CHECK(fs_world_pose_residual(w) < 1e-12);
        double b[2] = { 10.0, 20.0 };
        int lo, hi;
        check_level(w, "chain40 (generated)", b, 2, 200, &lo, &hi);
        CHECK(hi < w->npolytopes / 2);
        fs_world_destroy(w);
    }
    return TEST_RESULT();
}
