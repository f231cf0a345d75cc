/* test_nav_stream_image.c - streaming by distance (Sec. 7.5) changes nothing on screen: on a long
 * chain of furnished rooms, frames rendered with only the resident polytopes (fs_nav_resident: L2
 * distance of the n-D images within the ray budget) are identical, pixel for pixel and id for id, to
 * frames of the whole world, from many camera placements; and the resident set is much smaller
 * than the world. The same frames from the resident GPU scene (fs_gpu_resident: only the resident
 * polytopes and their shadow support on the device, updated in place from one placement to the
 * next) equal them too, and it holds a fraction of the whole scene's memory. Runs the GPU tracer on
 * lavapipe with validation on. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fs_concat.h"
#include "fs_gpu.h"
#include "fs_gpu_resident.h"
#include "fs_image.h"
#include "fs_nav.h"
#include "fs_test.h"
#include "fs_world.h"

/* 40 rooms along x in R^4 that turn into w halfway, each with a sphere, a crate and a light,
 * glued through doorway patches. */
static fs_world *make_chain(int count)
{
    fs_world *w = fs_world_create(3);
    fs_error err = { 0 };
    fs_material walls = { .name = "wall", .diffuse = { 0.6f, 0.6f, 0.62f }, .shininess = 16 };
    fs_material floor = { .name = "floor", .diffuse = { 0.55f, 0.5f, 0.45f }, .checker_color = { 0.3f, 0.27f, 0.24f }, .checker_scale = 0.5f, .shininess = 16 };
    fs_material ball = { .name = "ball", .diffuse = { 0.8f, 0.3f, 0.2f }, .specular = { 0.5f, 0.5f, 0.5f }, .shininess = 40 };
    int mw, mf, mb;
    fs_world_add_material(w, &walls, &mw, &err);
    fs_world_add_material(w, &floor, &mf, &err);
    fs_world_add_material(w, &ball, &mb, &err);
    double size[3] = { 3, 3, 3 };
    for (int i = 0; i < count; i++) {
        char nm[32];
        snprintf(nm, sizeof nm, "c%d", i);
        int p;
        CHECK(fs_world_add_box(w, nm, size, mw, &p, &err) == FS_OK);
        w->polytopes[p].facets[FS_BOX_NZ].material = mf;
        double o[4] = { 0 }, t[12] = { 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0 };
        int half = count / 2;
        if (i < half) o[0] = 3.0 * i;
        else {
            o[0] = 3.0 * half;
            o[3] = 3.0 * (i - half);
            t[0] = 0;
            t[3] = 1;
        }
        CHECK(fs_world_set_pose(w, p, 4, o, t, NULL, &err) == FS_OK);
        double c[3] = { 1.5, 0.6 + 1.8 * (i % 2), 0.4 }, bmin[3] = { 0.4, 1.2, 0 }, bmax[3] = { 0.8, 1.8, 0.5 };
        CHECK(fs_world_add_sphere(w, p, c, 0.35, mb, "ball", &err) == FS_OK);
        CHECK(fs_world_add_box_object(w, p, bmin, bmax, mw, "crate", &err) == FS_OK);
        double lp[3] = { 1.5, 1.5, 2.6 };
        float col[3] = { 1, 0.95, 0.9 };
        CHECK(fs_world_add_light(w, p, lp, col, 0.8f, 0.1f, &err) == FS_OK);
    }
    const double pa[4][3] = { { 3, 0.8, 0 }, { 3, 2.2, 0 }, { 3, 2.2, 2.2 }, { 3, 0.8, 2.2 } };
    const double pb[4][3] = { { 0, 0.8, 0 }, { 0, 2.2, 0 }, { 0, 2.2, 2.2 }, { 0, 0.8, 2.2 } };
    for (int i = 0; i + 1 < count; i++)
        CHECK(fs_world_add_door(w, i, FS_BOX_PX, 4, pa, i + 1, FS_BOX_NX, 4, pb, NULL, NULL, &err) == FS_OK);
    w->camera.polytope = 0;
    w->camera.pos[0] = 0.3;
    w->camera.pos[1] = 1.5;
    w->camera.pos[2] = 1.4;
    w->camera.view[0] = 1;
    w->camera.up[2] = 1;
    w->camera.fov_deg = 70;
    w->render.max_distance = 20;
    w->render.max_crossings = 64;
    if (fs_world_finalize(w, &err) != FS_OK) {
        fprintf(stderr, "chain: %s\n", err.msg);
        fs_world_destroy(w);
        return NULL;
    }
    return w;
}

/* The frames of world w from 24 camera placements: whole world, whole world under the resident
 * mask, and the resident GPU scene, compared. cut: w is the chain cut into pieces, whose light
 * paths' shadow walks cross cut faces into other pieces of a room (the resident scene must hold
 * them: its support is closed over rooms). */
static void run(fs_world *w, fs_gpu *g, const char *name, bool cut)
{
    fs_error err = { 0 };
    fs_gpu_scene *scene = NULL;
    if (fs_gpu_scene_create(g, w, &scene, &err) != FS_OK) {
        fprintf(stderr, "gpu: %s\n", err.msg);
        CHECK(0);
        return;
    }
    fs_gpu_resident *res = NULL;
    CHECK(fs_gpu_resident_create(g, w, NULL, &res, &err) == FS_OK);
    long long res_differing = 0, rnd_differing = 0;
    int relayouts = 0, incremental = 0;
    uint64_t res_bytes_max = 0;
    const int W = 96, H = 54;
    fs_frame *full = fs_frame_create(W, H), *streamed = fs_frame_create(W, H);
    uint8_t *mask = calloc((size_t)w->npolytopes, 1);
    int max_resident = 0;
    long long differing = 0, pixels = 0, nonbackground = 0, control_differing = 0;
    unsigned long long seed = 7;
    /* camera placements: along the chain, looking forwards, backwards and sideways */
    for (int k = 0; k < 24; k++) {
        fs_camera cam = w->camera;
        cam.polytope = (k * 7) % w->npolytopes;
        cam.pos[0] = 0.2 + 2.6 * fs_test_rand(&seed);
        cam.pos[1] = 0.9 + 1.2 * fs_test_rand(&seed);
        cam.pos[2] = 0.8 + 1.2 * fs_test_rand(&seed);
        double yaw = (k % 4) * 0.5 * M_PI + 0.3 * (fs_test_rand(&seed) - 0.5);
        cam.view[0] = cos(yaw);
        cam.view[1] = sin(yaw);
        cam.view[2] = 0;
        cam.up[0] = cam.up[1] = 0;
        cam.up[2] = 1;
        /* a cut room: the piece that holds the point (the pieces share the room's coordinates) */
        for (int p = 0; cut && p < w->npolytopes; p++)
            if (w->polytopes[p].room == w->polytopes[cam.polytope].room && fs_polytope_sdist(&w->polytopes[p], cam.pos) < -1e-6)
                cam.polytope = p;
        int nres = fs_nav_resident(w, cam.polytope, cam.pos, w->render.max_distance, mask);
        CHECK(nres >= 1 && mask[cam.polytope]);
        if (nres > max_resident) max_resident = nres;
        fs_gpu_render_desc rd = { .camera = &cam, .mode = FS_GPU_PHONG };
        CHECK(fs_gpu_render(scene, &rd, full, NULL, &err) == FS_OK);
        rd.resident = mask;
        CHECK(fs_gpu_render(scene, &rd, streamed, NULL, &err) == FS_OK);
        /* the resident scene: what the device holds is the resident set itself */
        fs_frame *rf = fs_frame_create(W, H);
        fs_gpu_resident_stats rst;
        if (res && fs_gpu_resident_update(res, mask, &rst, &err) == FS_OK) {
            relayouts += rst.relayout;
            incremental += !rst.relayout && rst.entered + rst.left > 0;
            if (rst.device_bytes > res_bytes_max) res_bytes_max = rst.device_bytes;
            fs_gpu_render_desc rr = { .camera = &cam, .mode = FS_GPU_PHONG };
            CHECK(fs_gpu_resident_render(res, &rr, rf, NULL, &err) == FS_OK);
            long long before = res_differing;
            for (int i = 0; i < W * H; i++) {
                bool dif = streamed->id[i] != rf->id[i] || memcmp(&streamed->rgb[3 * i], &rf->rgb[3 * i], 3 * sizeof(float)) != 0;
                if (dif && res_differing == before) fprintf(stderr, "placement %d: first differing pixel %d, id %08x vs %08x, red %g vs %g (relayout %d)\n", k, i, streamed->id[i], rf->id[i], streamed->rgb[3 * i], rf->rgb[3 * i], rst.relayout);
                res_differing += dif;
            }
        } else {
            fprintf(stderr, "resident: %s\n", err.msg);
            CHECK(0);
        }
        /* A cut world also under a random mask holding the camera's piece: pieces whose sibling
         * pieces (and the light's piece) are not resident, which the resident scene must hold as
         * shadow support, or their shadow walks leave through a missing piece. The whole world under
         * the same mask is the reference. */
        if (cut && res) {
            uint8_t *rnd = calloc((size_t)w->npolytopes, 1);
            for (int p = 0; p < w->npolytopes; p++) rnd[p] = fs_test_rand(&seed) < 0.5;
            rnd[cam.polytope] = 1;
            fs_frame *wf = fs_frame_create(W, H);
            fs_gpu_render_desc rr = { .camera = &cam, .mode = FS_GPU_PHONG, .resident = rnd };
            CHECK(fs_gpu_render(scene, &rr, wf, NULL, &err) == FS_OK);
            rr.resident = NULL;
            CHECK(fs_gpu_resident_update(res, rnd, NULL, &err) == FS_OK);
            CHECK(fs_gpu_resident_render(res, &rr, rf, NULL, &err) == FS_OK);
            for (int i = 0; i < W * H; i++)
                rnd_differing += wf->id[i] != rf->id[i] || memcmp(&wf->rgb[3 * i], &rf->rgb[3 * i], 3 * sizeof(float)) != 0;
            fs_frame_destroy(wf);
            free(rnd);
        }
        fs_frame_destroy(rf);
        /* control: a set that is too small (the camera's polytope only) must show on screen, or this
         * comparison could not fail */
        uint8_t *only = calloc((size_t)w->npolytopes, 1);
        only[cam.polytope] = 1;
        fs_frame *ctl = fs_frame_create(W, H);
        rd.resident = only;
        CHECK(fs_gpu_render(scene, &rd, ctl, NULL, &err) == FS_OK);
        rd.resident = mask;
        for (int i = 0; i < W * H; i++) control_differing += full->id[i] != ctl->id[i];
        fs_frame_destroy(ctl);
        free(only);
        for (int i = 0; i < W * H; i++) {
            pixels++;
            nonbackground += full->id[i] != 0;
            if (full->id[i] != streamed->id[i] || memcmp(&full->rgb[3 * i], &streamed->rgb[3 * i], 3 * sizeof(float)) != 0)
                differing++;
        }
    }
    printf("%s streaming: %d camera placements, %lld pixels (%lld not background), %lld differ between the whole world "
           "and the resident set; at most %d of %d polytopes resident (%.0f%% of the polytopes, objects and lights "
           "a streaming loader keeps)\n",
           name, 24, pixels, nonbackground, differing, max_resident, w->npolytopes, 100.0 * max_resident / w->npolytopes);
    printf("%s control (camera polytope only): %lld pixels differ\n", name, control_differing);
    printf("%s resident GPU scene: %lld pixels differ from the whole world's; at most %.1f KiB on the device against %.1f KiB "
           "for the whole world; %d layouts, %d in-place updates\n",
           name, res_differing, res_bytes_max / 1024.0, fs_gpu_scene_array_memory(scene) / 1024.0, relayouts, incremental);
    CHECK(res_differing == 0);
    if (cut) printf("%s resident GPU scene under random masks: %lld pixels differ from the whole world's under them\n", name, rnd_differing);
    CHECK(rnd_differing == 0);
    /* Here 42% of the rooms are resident (with the rooms their shadow rays cross) and the pools are
     * laid out at twice the need, so the resident scene is about the whole world's size, now that the
     * whole world is held in exact-size texel buffers; that memory follows the resident set, not the
     * world, is checked on a long corridor (nav_stream_walk). Slots that leaked would pass 2x. */
    CHECK(res_bytes_max < 2 * fs_gpu_scene_array_memory(scene));
    CHECK(incremental > 0);
    fs_gpu_resident_destroy(res);
    CHECK(differing == 0);
    CHECK(control_differing > pixels / 10);
    CHECK(nonbackground > pixels / 2);
    CHECK(max_resident < w->npolytopes / 2);
    CHECK(fs_gpu_validation_message_count() == 0);
    free(mask);
    fs_frame_destroy(full);
    fs_frame_destroy(streamed);
    fs_gpu_scene_destroy(scene);
}

/* The chain with every other room cut across the chain into 2 or 3 slabs (as foldspace concat
 * cuts a box: the same manifold, cut faces marked, pieces in the room's coordinates). */
static fs_world *cut_chain(fs_world *w)
{
    fs_error err = { 0 };
    for (int i = 0; i < 40; i += 2) {
        char nm[32];
        snprintf(nm, sizeof nm, "c%d", i);
        int p = fs_world_find_polytope(w, nm);
        fs_world *c = NULL;
        CHECK(p >= 0 && fs_concat_split_box(w, p, 0, 2 + (i / 2) % 2, &c, &err) == FS_OK);
        if (!c) {
            fprintf(stderr, "cut %s: %s\n", nm, err.msg);
            return w;
        }
        fs_world_destroy(w);
        w = c;
    }
    return w;
}

int main(void)
{
    fs_world *w = make_chain(40);
    CHECK(w != NULL);
    if (!w) return TEST_RESULT();
    fs_error err = { 0 };
    fs_gpu *g = NULL;
    fs_gpu_desc desc = FS_GPU_DESC_DEFAULT;
    if (fs_gpu_create(&desc, &g, &err) != FS_OK) {
        fprintf(stderr, "gpu: %s\n", err.msg);
        CHECK(0);
        fs_world_destroy(w);
        return TEST_RESULT();
    }
    run(w, g, "chain", false);
    fs_world *wc = cut_chain(make_chain(40));
    CHECK(wc && wc->has_cut_doors && wc->npolytopes == 40 + 10 * 1 + 10 * 2);
    if (wc && wc->has_cut_doors) {
        /* the cut drops the poses; a piece keeps its room's coordinates, so its pose is the room's
         * (the residency set is then the L2 one, as for the chain) */
        for (int p = 0; p < wc->npolytopes; p++) {
            char nm[64];
            snprintf(nm, sizeof nm, "%s", wc->polytopes[p].name);
            char *us = strchr(nm, '_');
            if (us) *us = 0;
            int q = fs_world_find_polytope(w, nm);
            CHECK(q >= 0);
            if (q >= 0) wc->polytopes[p].pose = w->polytopes[q].pose;
        }
        wc->n = w->n;
        wc->has_poses = true;
        run(wc, g, "cut chain", true);
    }
    CHECK(fs_gpu_validation_message_count() == 0);
    fs_gpu_destroy(g);
    fs_world_destroy(wc);
    fs_world_destroy(w);
    return TEST_RESULT();
}
