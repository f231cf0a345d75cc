/* test_gpu_shadow_prims.c - the shadow primitives (shaders/fs_gpu_types.h fs_gpu_prim) decoded back
 * against the packed objects and triangles they copy (engine/gpu/fs_gpu_scene.c build_prims): per
 * polytope a header, then its boxes, spheres and small identity meshes in object order (a mesh as its
 * gate and its stored triangles, the last one flagged), then its slow meshes (a mesh BVH in the scene
 * or a non-identity instance); every float bit for bit the object's or triangle's, blocks back to
 * back, the feature bits set exactly when such entries exist; the self-glued bits (DOOR_MOVES,
 * MANY_PRIMS) against the world's doors and the blocks. No device needed. */
#include <string.h>

#include "fs_gpu_local.h"
#include "fs_level.h"
#include "fs_test.h"
#include "gpu_test_util.h"

static bool same4(fs_gpu_vec4 a, fs_gpu_vec4 b, bool w) { return a.x == b.x && a.y == b.y && a.z == b.z && (!w || a.w == b.w); }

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
    fs_gpu_host_scene s;
    if (fs_gpu_host_scene_build(w, &s, &err) != FS_OK) {
        gpu_test_print_error(name, &err);
        CHECK(0);
        fs_world_destroy(w);
        return;
    }
    bool mesh_bvh = (s.features & FS_GPU_FEAT_MESH_BVH) != 0, any_mesh = false, any_slow = false;
    uint32_t at = 0, nsimple_all = 0, nslow_all = 0;
    for (uint32_t p = 0; p < s.npolytopes; p++) {
        const fs_gpu_polytope *pt = &s.polytopes[p];
        CHECK_EQ_INT(pt->first_prim, at);
        const fs_gpu_prim *h = &s.prims[at];
        uint32_t n = (uint32_t)h->a.x, m = (uint32_t)h->a.y, q = at + 1, slow = at + 1 + n;
        CHECK(h->a.x == (float)n && h->a.y == (float)m);
        for (uint32_t k = 0; k < pt->nobjects; k++) {
            const fs_gpu_object *o = &s.objects[pt->first_object + k];
            if (o->kind == FS_GPU_OBJ_MESH && o->ntris == 0) continue; /* hits nothing: no entry */
            bool mesh = o->kind == FS_GPU_OBJ_MESH;
            if (mesh && (mesh_bvh || s.instances[pt->first_object + k].identity == 0)) {
                const fs_gpu_prim *e = &s.prims[slow++];
                CHECK(same4(e->a, o->a, false) && same4(e->b, o->b, false));
                CHECK(e->a.w == (float)k && e->b.w == (float)o->ntris);
                any_slow = true;
                continue;
            }
            const fs_gpu_prim *e = &s.prims[q++];
            /* the header's bounds (occluded's gate) hold the entry: a box or mesh gate as it is, a
             * sphere's box with at least 1e-3 to spare */
            CHECK(h->b.w == 1.0f);
            for (int i = 0; i < 3; i++) {
                const float lo = i == 0 ? o->a.x : i == 1 ? o->a.y
                                                          : o->a.z,
                            hi = i == 0 ? o->b.x : i == 1 ? o->b.y
                                                          : o->b.z;
                const float hlo = i == 0 ? h->b.x : i == 1 ? h->b.y
                                                           : h->b.z,
                            hhi = i == 0 ? h->c.x : i == 1 ? h->c.y
                                                           : h->c.z;
                if (o->kind == FS_GPU_OBJ_SPHERE) CHECK(hlo <= lo - o->a.w - 1e-3f && hhi >= lo + o->a.w + 1e-3f);
                else CHECK(hlo <= lo && hhi >= hi);
            }
            if (o->kind == FS_GPU_OBJ_SPHERE) {
                CHECK(e->b.w == FS_GPU_PRIM_SPHERE && same4(e->a, o->a, true) && e->b.x == (float)k);
                continue;
            }
            CHECK(e->b.w == (mesh ? FS_GPU_PRIM_GATE : FS_GPU_PRIM_BOX));
            CHECK(same4(e->a, o->a, false) && same4(e->b, o->b, false) && e->a.w == (float)k);
            if (!mesh) continue;
            any_mesh = true;
            for (uint32_t j = 0; j < o->ntris; j++) {
                const fs_gpu_prim *t = &s.prims[q++];
                const fs_gpu_tri *tr = &s.tris[o->first_tri + j];
                CHECK(t->b.w == FS_GPU_PRIM_TRI && t->a.w == (float)j && t->c.w == (j + 1 == o->ntris ? 1.0f : 0.0f));
                CHECK(same4(t->a, tr->v0, false) && same4(t->b, tr->e1, false) && same4(t->c, tr->e2, false));
            }
        }
        if (n == 0) CHECK(h->b.w == 0.0f);
        CHECK_EQ_INT(q, at + 1 + n);
        CHECK_EQ_INT(slow, at + 1 + n + m);
        nsimple_all += n;
        nslow_all += m;
        at = slow;
    }
    CHECK_EQ_INT(s.nprims, at);
    CHECK(((s.features & FS_GPU_FEAT_PRIM_MESH) != 0) == any_mesh);
    CHECK(((s.features & FS_GPU_FEAT_PRIM_SLOW) != 0) == any_slow);
    /* The walk's self-glued path (FS_GPU_FEAT_DOOR_MOVES absent) from the world itself: 3-D box rooms
     * whose every door leads back to its own room by a pure translation, no cut (none of these levels
     * has a patch smaller than its facet, nor two doors on a facet). */
    bool moves = w->m != 3;
    for (int p = 0; p < w->npolytopes; p++) moves = moves || !(s.polytopes[p].flags & FS_GPU_POLY_BOX) || s.polytopes[p].nfacets != 6;
    for (int i = 0; i < w->ndoors; i++) {
        const fs_door *d = &w->doors[i];
        moves = moves || d->to != d->from || d->cut;
        for (int r = 0; r < 3; r++)
            for (int c = 0; c < 3; c++) moves = moves || d->xform[r][c] != (r == c ? 1.0 : 0.0);
    }
    CHECK(((s.features & FS_GPU_FEAT_DOOR_MOVES) != 0) == moves);
    bool many = false;
    for (uint32_t p = 0; p < s.npolytopes; p++) many = many || s.prims[s.polytopes[p].first_prim].a.x > FS_GPU_SELF_PRIMS_MAX;
    CHECK(((s.features & FS_GPU_FEAT_MANY_PRIMS) != 0) == many);
    /* the bench levels take the self-glued path, the paper's scenes do not */
    bool self = strncmp(name, "bench_", 6) == 0;
    CHECK(moves == !self);
    printf("%s: %s\n", name, moves ? "doors move between rooms (generic walk)" : "self-glued translation rooms (fast walk)");
    printf("%s: %u shadow primitives (%u simple, %u slow) in %u blocks\n", name, s.nprims, nsimple_all, nslow_all, s.npolytopes);
    fs_gpu_host_scene_free(&s);
    fs_world_destroy(w);
}

int main(void)
{
    /* boxes and spheres, a small identity mesh (red_blue), meshes with a BVH and instances (pillared),
     * no objects at all (bench_torus3) */
    static const char *levels[] = { "red_blue.json", "house3_4d.json", "tunnel.json", "seasons.json", "pillared.json",
                                    "two_shadows.json", "bench_lattice.json", "bench_torus3.json" };
    for (size_t i = 0; i < sizeof levels / sizeof levels[0]; i++) check_level(levels[i]);
    return TEST_RESULT();
}
