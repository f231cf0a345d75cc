/* test_gpu_resident.c - the per-frame inputs of fs_gpu_render_desc. Residency mask (streaming): all
 * resident renders exactly like no mask; a non-resident camera polytope gives background everywhere;
 * with polytope X streamed out, no pixel shows X and every pixel whose ray ended in the camera's
 * polytope is unchanged (its primary ray never crossed). Dynamic spheres (agents): a sphere in the
 * camera's polytope shows with its id, casts a shadow (fewer lit floor pixels outside it), and
 * nspheres = 0 renders like before. Specialized and generic shader, every mode at a small size. */
#include "fs_gpu_types.h"
#include "fs_level.h"
#include "fs_test.h"
#include "gpu_test_util.h"

#define W 64
#define H 36

static void run(bool generic)
{
    fs_error err = { 0 };
    fs_gpu_desc desc = FS_GPU_DESC_DEFAULT;
    desc.generic_shader = generic;
    fs_gpu *g = NULL;
    if (fs_gpu_create(&desc, &g, &err) != FS_OK) {
        gpu_test_print_error("fs_gpu_create", &err);
        CHECK(0);
        return;
    }
    char path[1024];
    snprintf(path, sizeof path, "%s/levels/two_shadows.json", gpu_test_content_dir());
    fs_world *w = NULL;
    CHECK(fs_level_load(path, &w, &err) == FS_OK);
    fs_gpu_scene *s = NULL;
    CHECK(w && fs_gpu_scene_create(g, w, &s, &err) == FS_OK);
    fs_frame *a = fs_frame_create(W, H), *b = fs_frame_create(W, H);
    uint8_t res[16];
    int cam = w ? w->camera.polytope : 0;
    for (int mode = 0; mode < 3 && s; mode++) {
        fs_gpu_render_desc rd = { .mode = (fs_gpu_mode)mode, .spp = 2, .seed = 3 };
        CHECK(fs_gpu_render(s, &rd, a, NULL, &err) == FS_OK);
        memset(res, 1, sizeof res);
        rd.resident = res;
        CHECK(fs_gpu_render(s, &rd, b, NULL, &err) == FS_OK);
        CHECK(memcmp(a->rgb, b->rgb, sizeof(float) * 3 * W * H) == 0 && memcmp(a->id, b->id, 4 * W * H) == 0);
        res[cam] = 0;
        CHECK(fs_gpu_render(s, &rd, b, NULL, &err) == FS_OK);
        long bg = 0;
        for (int i = 0; i < W * H; i++) bg += b->id[i] == FS_ID_BACKGROUND;
        CHECK_EQ_INT((int)bg, W * H);
        memset(res, 1, sizeof res);
        /* the polytope other than the camera's that the unmasked frame shows most */
        long cnt[16] = { 0 };
        for (int i = 0; i < W * H; i++) {
            int p = FS_ID_POLY(a->id[i]);
            if (p >= 0 && p < 16 && p != cam) cnt[p]++;
        }
        int x = cam == 0 ? 1 : 0;
        for (int k = 0; k < w->npolytopes && k < 16; k++)
            if (k != cam && cnt[k] > cnt[x]) x = k;
        CHECK(cnt[x] > 0);
        res[x] = 0;
        CHECK(fs_gpu_render(s, &rd, b, NULL, &err) == FS_OK);
        long shown = 0, same = 0, own = 0;
        for (int i = 0; i < W * H; i++) {
            if (FS_ID_POLY(b->id[i]) == x) shown++;
            if (mode != FS_GPU_PATH && FS_ID_POLY(a->id[i]) == cam) {
                own++;
                same += a->id[i] == b->id[i];
            }
        }
        printf("%s mode %d: polytope %d (%ld pixels) streamed out: %ld pixels show it, %ld/%ld own-polytope pixels unchanged\n",
               generic ? "generic" : "specialized", mode, x, cnt[x], shown, same, own);
        CHECK_EQ_INT((int)shown, 0);
        CHECK(same == own);
    }
    /* dynamic spheres */
    for (int mode = 0; mode < 2 && s; mode++) {
        fs_gpu_render_desc rd = { .mode = (fs_gpu_mode)mode };
        CHECK(fs_gpu_render(s, &rd, a, NULL, &err) == FS_OK);
        fs_gpu_sphere sp = { .polytope = cam, .center = { 2.9, 2.2, 0.45 }, .radius = 0.45, .material = 0 };
        rd.spheres = &sp;
        rd.nspheres = 1;
        CHECK(fs_gpu_render(s, &rd, b, NULL, &err) == FS_OK);
        long shown = 0, lit_a = 0, lit_b = 0;
        for (int i = 0; i < W * H; i++) {
            bool dyn = FS_ID_POLY(b->id[i]) == cam && FS_ID_SURFACE(b->id[i]) == FS_GPU_DYN_SURFACE_BASE;
            shown += dyn;
            if (!dyn && FS_ID_POLY(a->id[i]) == cam && FS_ID_SURFACE(a->id[i]) == FS_ID_FACET_BASE + 4) { /* the floor (-z) */
                lit_a += FS_ID_LIGHTMASK(a->id[i]) != 0;
                lit_b += FS_ID_LIGHTMASK(b->id[i]) != 0;
            }
        }
        printf("%s mode %d: dynamic sphere covers %ld pixels; lit floor pixels outside it %ld -> %ld\n",
               generic ? "generic" : "specialized", mode, shown, lit_a, lit_b);
        CHECK(shown > 20);
        CHECK(lit_b < lit_a);
        rd.nspheres = 0;
        CHECK(fs_gpu_render(s, &rd, b, NULL, &err) == FS_OK);
        CHECK(memcmp(a->id, b->id, 4 * W * H) == 0);
        fs_gpu_sphere bad = sp;
        bad.polytope = 99;
        rd.spheres = &bad;
        rd.nspheres = 1;
        CHECK(fs_gpu_render(s, &rd, b, NULL, &err) == FS_ERR_VALUE);
    }
    fs_frame_destroy(a);
    fs_frame_destroy(b);
    fs_gpu_scene_destroy(s);
    if (w) fs_world_destroy(w);
    fs_gpu_destroy(g);
}

int main(void)
{
    run(false);
    run(true);
    CHECK_EQ_INT(fs_gpu_validation_message_count(), 0);
    return TEST_RESULT();
}
