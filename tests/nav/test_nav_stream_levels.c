/* test_nav_stream_levels.c - the resident GPU scene (fs_gpu_resident.h) on every demo level: meshes
 * shared between rooms (instances, bottom-level BVHs), textures, skies, door patches, many light-ray
 * paths. A sequence of residency masks (the camera's resident set at the level's budget and at a
 * third of it, random subsets, then the first again) is applied by in-place updates, and each frame
 * of the resident scene must equal the whole world's frame under the same mask, pixel for pixel and
 * id for id (Phong). A mask that leaves nothing out is applied but rendered only on one-polytope
 * levels (it takes another pipeline: a compile per level that would double the test's time).
 * Lavapipe, validation on. */
#include "fs_gpu.h"
#include "fs_gpu_resident.h"
#include "fs_image.h"
#include "nav_test_util.h"

#define W 48
#define H 27

static long long frame_diff(const fs_frame *a, const fs_frame *b)
{
    long long d = 0;
    for (int i = 0; i < W * H; i++) d += a->id[i] != b->id[i] || memcmp(&a->rgb[3 * i], &b->rgb[3 * i], 3 * sizeof(float)) != 0;
    return d;
}

int main(void)
{
    fs_error err = { 0 };
    fs_gpu *g = NULL;
    fs_gpu_desc desc = FS_GPU_DESC_DEFAULT;
    desc.scene_access = FS_GPU_SCENE_TEXEL; /* the resident scene's access path: one pipeline for both */
    if (fs_gpu_create(&desc, &g, &err) != FS_OK) {
        fprintf(stderr, "gpu: %s\n", err.msg);
        CHECK(0);
        return TEST_RESULT();
    }
    char **levels = nav_test_levels();
    int nlevels = 0, partial = 0;
    unsigned long long seed = 11;
    fs_frame *a = fs_frame_create(W, H), *b = fs_frame_create(W, H);
    for (int li = 0; levels && levels[li]; li++) {
        fs_world *w = nav_test_load(levels[li]);
        CHECK(w != NULL);
        if (!w) continue;
        fs_gpu_scene *whole = NULL;
        fs_gpu_resident *res = NULL;
        if (fs_gpu_scene_create(g, w, &whole, &err) != FS_OK || fs_gpu_resident_create(g, w, NULL, &res, &err) != FS_OK) {
            fprintf(stderr, "%s: %s\n", levels[li], err.msg);
            CHECK(0);
            fs_gpu_scene_destroy(whole);
            fs_world_destroy(w);
            continue;
        }
        nlevels++;
        int np = w->npolytopes;
        uint8_t *mask = calloc((size_t)np, 1);
        const fs_camera *cam = &w->camera;
        double budget = w->render.max_distance > 0 ? w->render.max_distance : 60;
        long long differ = 0;
        int held_max = 0;
        for (int step = 0; step < 5; step++) {
            if (step == 0 || step == 4) fs_nav_resident(w, cam->polytope, cam->pos, budget, mask);
            else if (step == 1) fs_nav_resident(w, cam->polytope, cam->pos, budget / 3, mask);
            else {
                for (int p = 0; p < np; p++) mask[p] = fs_test_rand(&seed) < 0.5;
                mask[cam->polytope] = 1;
            }
            int nres = 0;
            for (int p = 0; p < np; p++) nres += mask[p] != 0;
            /* the whole world under a mask of everything renders as without one: both sides then take
             * the same pipeline (the resident scene passes no mask when it holds everything) */
            const uint8_t *wm = nres == np ? NULL : mask;
            partial += nres < np;
            fs_gpu_resident_stats st;
            CHECK(fs_gpu_resident_update(res, mask, &st, &err) == FS_OK);
            if (st.held > held_max) held_max = st.held;
            if (nres == np && np > 1) continue;
            {
                fs_gpu_render_desc rd = { .mode = FS_GPU_PHONG, .resident = wm };
                bool ok = fs_gpu_render(whole, &rd, a, NULL, &err) == FS_OK;
                ok = ok && fs_gpu_resident_render(res, &rd, b, NULL, &err) == FS_OK;
                if (!ok) fprintf(stderr, "%s: %s\n", levels[li], err.msg);
                CHECK(ok);
                long long d = ok ? frame_diff(a, b) : 0;
                if (d) fprintf(stderr, "%s: mask %d (%d of %d resident): %lld pixels differ\n", levels[li], step, nres, np, d);
                differ += d;
            }
        }
        printf("%s: %d polytopes, at most %d held, %lld pixels differ from the whole world\n", levels[li], np, held_max, differ);
        CHECK(differ == 0);
        free(mask);
        fs_gpu_resident_destroy(res);
        fs_gpu_scene_destroy(whole);
        fs_world_destroy(w);
    }
    CHECK(nlevels >= 10);
    CHECK(partial > nlevels); /* most masks left something out */
    CHECK(fs_gpu_validation_message_count() == 0);
    fs_frame_destroy(a);
    fs_frame_destroy(b);
    nav_test_levels_free(levels);
    fs_gpu_destroy(g);
    return TEST_RESULT();
}
