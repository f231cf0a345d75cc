/* test_gpu_pack.c - the light subsystem hands plain CPU paths (fs_light_paths) to the GPU subsystem,
 * which packs them (engine/gpu/fs_gpu_scene.c): the ranges are the per-polytope groups, each packed
 * path is its CPU path (position and reach to float precision), and the walk doors are the twins of
 * the path's doors in reverse order (the shadow ray walks from the polytope back to the light), with
 * the facet and polytope each leaves. No device needed. */
#include "fs_gpu_local.h"
#include "fs_level.h"
#include "fs_light.h"
#include "fs_test.h"
#include "gpu_test_util.h"

static void check_level(const char *name)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/levels/%s", gpu_test_content_dir(), name);
    fs_error err = { 0 };
    fs_world *w = NULL;
    if (fs_level_load(path, &w, &err) != FS_OK) {
        gpu_test_print_error(path, &err);
        CHECK(0);
        return;
    }
    fs_light_config cfg = fs_light_config_default();
    fs_light_paths *lp = NULL;
    fs_gpu_host_scene s;
    CHECK(fs_light_paths_build(w, &cfg, &lp, &err) == FS_OK);
    CHECK(fs_gpu_host_scene_build_ex(w, &cfg, &s, &err) == FS_OK);
    if (!lp || !s.paths) {
        gpu_test_print_error(name, &err);
        fs_light_paths_destroy(lp);
        fs_world_destroy(w);
        return;
    }
    CHECK_EQ_INT(s.npath_ranges, w->npolytopes);
    CHECK_EQ_INT(s.npaths, lp->npaths);
    CHECK_EQ_INT(s.nwalk_doors, lp->ndoors);
    for (int p = 0; p < w->npolytopes; p++) {
        CHECK_EQ_INT(s.path_ranges[p].first, (uint32_t)lp->poly_first[p]);
        CHECK_EQ_INT(s.path_ranges[p].count, (uint32_t)lp->poly_count[p]);
    }
    for (int i = 0; i < lp->npaths; i++) {
        const fs_light_path *p = &lp->paths[i];
        const fs_gpu_path *g = &s.paths[i];
        const float pos[4] = { g->light_pos.x, g->light_pos.y, g->light_pos.z, g->light_pos.w };
        for (int k = 0; k < 3; k++) CHECK_NEAR(pos[k], p->light_pos[k], 1e-5 * (1 + fabs(p->light_pos[k])));
        CHECK_NEAR(pos[3], p->reach, 1e-5 * (1 + p->reach));
        CHECK_EQ_INT(g->polytope, (uint32_t)p->polytope);
        CHECK_EQ_INT(g->light, (uint32_t)p->light);
        CHECK_EQ_INT(g->first_door, (uint32_t)p->first_door);
        CHECK_EQ_INT(g->door_count, (uint32_t)p->door_count);
        for (int j = 0; j < p->door_count; j++) {
            const fs_door *D = &w->doors[lp->doors[p->first_door + j]];
            const fs_gpu_walk_door *wd = &s.walk_doors[p->first_door + p->door_count - 1 - j];
            CHECK_EQ_INT(wd->door, D->twin);
            CHECK_EQ_INT(wd->facet, w->doors[D->twin].facet);
            CHECK_EQ_INT(wd->from, w->doors[D->twin].from);
        }
        /* The path's cone (fs_gpu_path_cone, docs/lighting.md "Culling by the window"): planes packed
         * first, then zeros; each plane a unit normal through the unfolded light with the window's
         * centroid on its inner side; none for the direct path. */
        const fs_gpu_vec4 *pl[FS_GPU_CONE_PLANES] = { &s.path_cones[i].p0, &s.path_cones[i].p1, &s.path_cones[i].p2,
                                                      &s.path_cones[i].p3, &s.path_cones[i].p4, &s.path_cones[i].p5 };
        double win[FS_LIGHT_MAX_WINDOW_VERTS][3], c[3] = { 0, 0, 0 };
        int nv = fs_light_path_window(w, lp, i, win, FS_LIGHT_MAX_WINDOW_VERTS, NULL);
        for (int j = 0; j < nv; j++)
            for (int k = 0; k < 3; k++) c[k] += win[j][k] / nv;
        int nplanes = 0;
        bool zero_seen = false;
        for (int j = 0; j < FS_GPU_CONE_PLANES; j++) {
            const fs_gpu_vec4 *q = pl[j];
            bool zero = q->x == 0 && q->y == 0 && q->z == 0 && q->w == 0;
            CHECK(!(zero_seen && !zero));
            zero_seen = zero_seen || zero;
            if (zero) continue;
            nplanes++;
            CHECK_NEAR(q->x * q->x + q->y * q->y + q->z * q->z, 1.0, 1e-5);
            CHECK_NEAR(q->x * p->light_pos[0] + q->y * p->light_pos[1] + q->z * p->light_pos[2] + q->w, 0.0,
                       1e-5 * (1 + fabs(q->w)));
            CHECK(q->x * c[0] + q->y * c[1] + q->z * c[2] + q->w > 0);
        }
        if (p->door_count == 0) CHECK_EQ_INT(nplanes, 0);
        else CHECK(nplanes == (nv > FS_GPU_CONE_PLANES ? FS_GPU_CONE_PLANES : nv) || nplanes == 0);
    }
    printf("%s: %d paths, %d walk doors packed\n", name, lp->npaths, lp->ndoors);
    fs_gpu_host_scene_free(&s);
    fs_light_paths_destroy(lp);
    fs_world_destroy(w);
}

int main(void)
{
    static const char *levels[] = { "two_shadows.json", "red_blue.json", "house3_4d.json", "ring8_4d.json", "seasons.json" };
    for (size_t i = 0; i < sizeof levels / sizeof levels[0]; i++) check_level(levels[i]);
    return TEST_RESULT();
}
