/* test_gpu_watertight.c - no ray leaks through the seams of a closed world. Worlds of rooms and
 * doors with no objects, traced with a large budget from a sweep of cameras: random interior points,
 * cameras standing exactly on door patches (centres, edges, corners), and views aimed at door edges
 * and corners so that the rays near the image centre graze them. Every pixel must end on a wall
 * (never the background). The fully glued 3-torus has no walls at all: there every ray must use the
 * whole crossing budget (steps = max_crossings + 1) and end on the background, never a wall. */
#include "fs_level.h"
#include "fs_test.h"
#include "gpu_test_util.h"

#define W 64
#define H 36
#define NRANDOM 8

static unsigned long long g_rng = 0x5eed1234ull;
static int g_views;

static fs_world *new_world(void)
{
    fs_world *w = fs_world_create(3);
    fs_material m = { .name = "wall", .diffuse = { 0.7f, 0.7f, 0.7f }, .specular = { 0.1f, 0.1f, 0.1f }, .shininess = 8 };
    fs_error err;
    fs_world_add_material(w, &m, NULL, &err);
    return w;
}

/* Square patch [lo,hi]^2 on box facet f (axis f/2 at 0 or size), in the facet's two other axes. */
static void box_patch(const double size[3], int f, double lo, double hi, double out[4][3])
{
    int a = f / 2, b = (a + 1) % 3, c = (a + 2) % 3;
    double x = (f & 1) ? size[a] : 0.0;
    const double uv[4][2] = { { lo, lo }, { hi, lo }, { hi, hi }, { lo, hi } };
    for (int i = 0; i < 4; i++) {
        out[i][a] = x;
        out[i][b] = uv[i][0];
        out[i][c] = uv[i][1];
    }
}

static bool finalize(fs_world *w, int max_crossings)
{
    fs_error err;
    w->camera.polytope = 0;
    w->camera.pos[0] = w->camera.pos[1] = w->camera.pos[2] = 0.5;
    w->render.max_crossings = max_crossings;
    w->render.max_distance = 1e7;
    if (fs_world_finalize(w, &err) != FS_OK) {
        gpu_test_print_error("fs_world_finalize", &err);
        return false;
    }
    return true;
}

/* A cube of side s glued to itself: all three axes whole-facet (full torus) or by centred square
 * patches of half the side. */
static fs_world *torus(double s, bool full)
{
    fs_world *w = new_world();
    fs_error err;
    double size[3] = { s, s, s };
    int box;
    CHECK(fs_world_add_box(w, "cell", size, 0, &box, &err) == FS_OK);
    for (int a = 0; a < 3; a++) {
        if (full) {
            CHECK(fs_world_add_door(w, box, 2 * a + 1, 0, NULL, box, 2 * a, 0, NULL, NULL, NULL, &err) == FS_OK);
            continue;
        }
        double pa[4][3], pb[4][3];
        box_patch(size, 2 * a + 1, 0.25 * s, 0.75 * s, pa);
        box_patch(size, 2 * a, 0.25 * s, 0.75 * s, pb);
        if (fs_world_add_door(w, box, 2 * a + 1, 4, (const double(*)[3])pa, box, 2 * a, 4, (const double(*)[3])pb, NULL, NULL, &err) != FS_OK) {
            gpu_test_print_error("torus door", &err);
            CHECK(0);
        }
    }
    return finalize(w, full ? 40 : 4000) ? w : (fs_world_destroy(w), NULL);
}

/* A ring of n boxes glued +x -> -x by small patches, plus +y of box i to -y of box i+2 whole-facet
 * and +z of each to -z of the next with a rotated map (a quarter turn of the patch). */
static fs_world *chain(int n)
{
    fs_world *w = new_world();
    fs_error err;
    double size[3] = { 2.0, 1.5, 1.0 };
    for (int i = 0; i < n; i++) {
        char name[16];
        snprintf(name, sizeof name, "b%d", i);
        CHECK(fs_world_add_box(w, name, size, 0, NULL, &err) == FS_OK);
    }
    for (int i = 0; i < n; i++) {
        int j = (i + 1) % n;
        double pa[4][3], pb[4][3];
        /* +x/-x: a 0.4 x 0.4 patch off centre */
        const double uv[4][2] = { { 0.3, 0.2 }, { 0.7, 0.2 }, { 0.7, 0.6 }, { 0.3, 0.6 } };
        for (int k = 0; k < 4; k++) {
            pa[k][0] = size[0];
            pa[k][1] = uv[k][0];
            pa[k][2] = uv[k][1];
            pb[k][0] = 0.0;
            pb[k][1] = uv[k][0];
            pb[k][2] = uv[k][1];
        }
        if (fs_world_add_door(w, i, FS_BOX_PX, 4, (const double(*)[3])pa, j, FS_BOX_NX, 4, (const double(*)[3])pb, NULL, NULL, &err) != FS_OK) {
            gpu_test_print_error("chain x door", &err);
            CHECK(0);
        }
        /* +z/-z: a square patch glued with a quarter turn (map shifts the vertex order by one) */
        const double c[2] = { 1.0, 0.75 }, r = 0.3;
        const double sq[4][2] = { { -r, -r }, { r, -r }, { r, r }, { -r, r } };
        for (int k = 0; k < 4; k++) {
            pa[k][0] = c[0] + sq[k][0];
            pa[k][1] = c[1] + sq[k][1];
            pa[k][2] = size[2];
            pb[k][0] = c[0] + sq[k][0];
            pb[k][1] = c[1] + sq[k][1];
            pb[k][2] = 0.0;
        }
        int map[4] = { 1, 2, 3, 0 };
        if (fs_world_add_door(w, i, FS_BOX_PZ, 4, (const double(*)[3])pa, j, FS_BOX_NZ, 4, (const double(*)[3])pb, map, NULL, &err) != FS_OK) {
            gpu_test_print_error("chain z door", &err);
            CHECK(0);
        }
        if (n >= 3) {
            int k2 = (i + 2) % n;
            CHECK(fs_world_add_door(w, i, FS_BOX_PY, 0, NULL, k2, FS_BOX_NY, 0, NULL, NULL, NULL, &err) == FS_OK);
        }
    }
    return finalize(w, 4000) ? w : (fs_world_destroy(w), NULL);
}

/* A level with its objects removed (the rooms and doors stay). */
static fs_world *level_without_objects(const char *name)
{
    char path[2048];
    snprintf(path, sizeof path, "%s/levels/%s", gpu_test_content_dir(), name);
    fs_world *w = NULL;
    fs_error err;
    if (fs_level_load(path, &w, &err) != FS_OK) {
        gpu_test_print_error(path, &err);
        CHECK(0);
        return NULL;
    }
    for (int i = 0; i < w->npolytopes; i++) w->polytopes[i].object_count = 0;
    w->render.max_crossings = 4000;
    w->render.max_distance = 1e7;
    return w;
}

typedef struct sweep {
    long pixels, background, walls, bad_steps;
    int views;
} sweep;

static void render_view(fs_gpu_scene *s, const fs_world *w, const fs_camera *cam, bool full_torus, fs_frame *f,
                        uint32_t *steps, sweep *sw)
{
    fs_error err;
    fs_gpu_render_desc rd = { .camera = cam, .steps = steps };
    if (fs_gpu_render(s, &rd, f, NULL, &err) != FS_OK) {
        gpu_test_print_error("render", &err);
        CHECK(0);
        return;
    }
    long bg = 0, walls = 0, bad = 0;
    for (int i = 0; i < W * H; i++) {
        if (f->id[i] == FS_ID_BACKGROUND) bg++;
        else walls++;
        if (full_torus && steps[i] != (uint32_t)w->render.max_crossings + 1) bad++;
    }
    if ((!full_torus && bg) || (full_torus && (walls || bad))) {
        printf("  LEAK: camera in %d at (%.9g, %.9g, %.9g) view (%.4f, %.4f, %.4f): %ld background, %ld wall, %ld bad steps\n",
               cam->polytope, cam->pos[0], cam->pos[1], cam->pos[2], cam->view[0], cam->view[1], cam->view[2], bg, walls, bad);
    }
    sw->pixels += W * H;
    sw->background += bg;
    sw->walls += walls;
    sw->bad_steps += bad;
    sw->views++;
}

static void set_view(fs_camera *c, int m, const double pos[3], const double dir[3])
{
    for (int i = 0; i < 3; i++) {
        c->pos[i] = pos[i];
        c->view[i] = dir[i];
    }
    c->up[0] = 0;
    c->up[1] = 0;
    c->up[2] = 1;
    if (fabs(dir[2]) > 0.95 * sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2])) {
        c->up[0] = 1;
        c->up[2] = 0;
    }
    fs_camera_orthonormalize(c, m);
}

static void random_dir(double d[3])
{
    for (;;) {
        for (int i = 0; i < 3; i++) d[i] = 2 * fs_test_rand(&g_rng) - 1;
        double n = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        if (n > 0.1 && n <= 1) {
            for (int i = 0; i < 3; i++) d[i] /= n;
            return;
        }
    }
}

static void run_world(fs_gpu *g, const char *label, fs_world *w, bool full_torus)
{
    if (!w) return;
    fs_error err;
    fs_gpu_scene *s = NULL;
    if (fs_gpu_scene_create(g, w, &s, &err) != FS_OK) {
        gpu_test_print_error(label, &err);
        CHECK(0);
        fs_world_destroy(w);
        return;
    }
    fs_frame *f = fs_frame_create(W, H);
    uint32_t *steps = calloc(W * H, sizeof *steps);
    sweep sw = { 0 };
    fs_camera cam = w->camera;
    cam.fov_deg = 90;
    for (int pi = 0; pi < w->npolytopes; pi++) {
        const fs_polytope *p = &w->polytopes[pi];
        cam.polytope = pi;
        /* random interior points, random directions */
        for (int r = 0; r < NRANDOM; r++) {
            double pos[3] = { 0, 0, 0 }, wsum = 0, d[3];
            for (int v = 0; v < p->nverts; v++) {
                double wt = fs_test_rand(&g_rng) + 1e-3;
                for (int i = 0; i < 3; i++) pos[i] += wt * p->verts[v][i];
                wsum += wt;
            }
            for (int i = 0; i < 3; i++) pos[i] /= wsum;
            random_dir(d);
            set_view(&cam, w->m, pos, d);
            render_view(s, w, &cam, full_torus, f, steps, &sw);
        }
        /* door patches of this polytope: stand on them, aim at their edges and corners */
        for (int di = 0; di < w->ndoors; di++) {
            const fs_door *dr = &w->doors[di];
            if (dr->from != pi) continue;
            const double *n = p->facets[dr->facet].normal;
            double c[3] = { 0, 0, 0 };
            for (int k = 0; k < dr->npatch; k++)
                for (int i = 0; i < 3; i++) c[i] += dr->patch[k][i] / dr->npatch;
            for (int k = 0; k < dr->npatch; k++) {
                const double *a = dr->patch[k], *b = dr->patch[(k + 1) % dr->npatch];
                double mid[3], d[3], out[3], in[3];
                for (int i = 0; i < 3; i++) mid[i] = 0.5 * (a[i] + b[i]);
                /* from the centroid of the room toward the corner and the edge midpoint */
                const double *targets[2] = { a, mid };
                for (int t = 0; t < 2; t++) {
                    for (int i = 0; i < 3; i++) d[i] = targets[t][i] - p->centroid[i];
                    set_view(&cam, w->m, p->centroid, d);
                    render_view(s, w, &cam, full_torus, f, steps, &sw);
                }
                /* standing exactly on the patch corner / edge / centre, looking out and in */
                const double *spots[3] = { a, mid, c };
                for (int t = 0; t < 3; t++) {
                    for (int i = 0; i < 3; i++) {
                        out[i] = n[i] + 0.3 * (c[i] - spots[t][i]);
                        in[i] = -n[i] + 0.2 * (mid[i] - c[i]);
                    }
                    set_view(&cam, w->m, spots[t], out);
                    render_view(s, w, &cam, full_torus, f, steps, &sw);
                    set_view(&cam, w->m, spots[t], in);
                    render_view(s, w, &cam, full_torus, f, steps, &sw);
                }
            }
        }
    }
    if (full_torus) {
        printf("%-26s %3d views x %dx%d: %ld pixels, %ld on a wall (want 0), %ld with steps != %d (want 0)\n", label, sw.views,
               W, H, sw.pixels, sw.walls, sw.bad_steps, w->render.max_crossings + 1);
        CHECK_EQ_INT(sw.walls, 0);
        CHECK_EQ_INT(sw.bad_steps, 0);
    } else {
        printf("%-26s %3d views x %dx%d: %ld pixels, %ld background (want 0)\n", label, sw.views, W, H, sw.pixels, sw.background);
        CHECK_EQ_INT(sw.background, 0);
    }
    g_views += sw.views;
    free(steps);
    fs_frame_destroy(f);
    fs_gpu_scene_destroy(s);
    fs_world_destroy(w);
}

int main(void)
{
    fs_error err = { 0 };
    fs_gpu *g = NULL;
    if (fs_gpu_create(NULL, &g, &err) != FS_OK) {
        gpu_test_print_error("fs_gpu_create", &err);
        return 1;
    }
    run_world(g, "3-torus, whole faces", torus(3.0, true), true);
    run_world(g, "3-torus, square patches", torus(3.0, false), false);
    run_world(g, "ring of 5 boxes", chain(5), false);
    run_world(g, "house3_4d (no objects)", level_without_objects("house3_4d.json"), false);
    run_world(g, "house3_2d (no objects)", level_without_objects("house3_2d.json"), false);
    run_world(g, "ring8_4d (no objects)", level_without_objects("ring8_4d.json"), false);
    printf("total: %d camera placements\n", g_views);
    fs_gpu_destroy(g);
    CHECK_EQ_INT(fs_gpu_validation_message_count(), 0);
    return TEST_RESULT();
}
