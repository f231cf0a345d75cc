/* test_nav_stream_walk.c - the resident GPU scene (fs_gpu_resident.h) on a walk down a long corridor:
 * at every step the resident set is recomputed (fs_nav_resident), the device scene updated in place,
 * and the frame must equal the whole world's frame under the residency mask, pixel for pixel and id
 * for id. The device memory stays bounded (the same at the far end as near the start, a fraction of
 * the whole world's), slots are reused (polytopes leave as others enter, with few layouts), shared
 * meshes are freed and uploaded again, and a control with too small a set shows that the comparison
 * can fail. Lavapipe, validation on. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fs_gpu.h"
#include "fs_gpu_resident.h"
#include "fs_image.h"
#include "fs_nav.h"
#include "fs_test.h"
#include "fs_world.h"

#define ROOMS 72

static fs_world *make_corridor(void)
{
    fs_world *w = fs_world_create(3);
    fs_error err = { 0 };
    fs_material walls = { .name = "wall", .diffuse = { 0.6f, 0.6f, 0.62f }, .shininess = 16 };
    fs_material floor = { .name = "floor", .diffuse = { 0.55f, 0.5f, 0.45f }, .checker_color = { 0.3f, 0.27f, 0.24f }, .checker_scale = 0.5f, .shininess = 16 };
    fs_material ball = { .name = "ball", .diffuse = { 0.8f, 0.3f, 0.2f }, .specular = { 0.5f, 0.5f, 0.5f }, .shininess = 40 };
    int mw, mf, mb;
    CHECK(fs_world_add_material(w, &walls, &mw, &err) == FS_OK);
    CHECK(fs_world_add_material(w, &floor, &mf, &err) == FS_OK);
    CHECK(fs_world_add_material(w, &ball, &mb, &err) == FS_OK);
    double size[3] = { 3, 3, 3 };
    for (int i = 0; i < ROOMS; i++) {
        char nm[32];
        snprintf(nm, sizeof nm, "c%d", i);
        int p;
        CHECK(fs_world_add_box(w, nm, size, mw, &p, &err) == FS_OK);
        w->polytopes[p].facets[FS_BOX_NZ].material = mf;
        double o[4] = { 3.0 * i, 0, 0, 0 }, t[12] = { 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0 };
        CHECK(fs_world_set_pose(w, p, 4, o, t, NULL, &err) == FS_OK);
        double c[3] = { 1.5, 0.6 + 1.8 * (i % 2), 0.4 }, bmin[3] = { 0.4, 1.2, 0 }, bmax[3] = { 0.8, 1.8, 0.5 };
        CHECK(fs_world_add_sphere(w, p, c, 0.35, mb, "ball", &err) == FS_OK);
        CHECK(fs_world_add_box_object(w, p, bmin, bmax, mw, "crate", &err) == FS_OK);
        /* a mesh in every room, of two kinds in alternating runs of 24 rooms: each kind is stored
         * once and instanced, so as the walk leaves a run behind its kind's bottom level is freed on
         * the device and uploaded again at the next run. A cone of 24 segments (48 triangles, above
         * FS_GPU_BVH_MESH_MIN: traced through its BVH) or a tetrahedron. */
        if ((i / 24) % 2 == 0) {
            const double v[4][3] = { { 2.0, 0.5, 0 }, { 2.6, 0.5, 0 }, { 2.3, 1.0, 0 }, { 2.3, 0.7, 0.6 } };
            const int tt[4][3] = { { 0, 2, 1 }, { 0, 1, 3 }, { 1, 2, 3 }, { 2, 0, 3 } };
            CHECK(fs_world_add_mesh(w, p, 4, v, 4, tt, mb, "tetra", &err) == FS_OK);
        } else {
            enum { SEG = 24 };
            double v[SEG + 2][3];
            int tt[2 * SEG][3];
            for (int k = 0; k < SEG; k++) {
                double a = 2 * M_PI * k / SEG;
                v[k][0] = 2.3 + 0.3 * cos(a);
                v[k][1] = 0.75 + 0.3 * sin(a);
                v[k][2] = 0;
            }
            v[SEG][0] = 2.3, v[SEG][1] = 0.75, v[SEG][2] = 0.8;           /* apex */
            v[SEG + 1][0] = 2.3, v[SEG + 1][1] = 0.75, v[SEG + 1][2] = 0; /* base centre */
            for (int k = 0; k < SEG; k++) {
                int k1 = (k + 1) % SEG;
                tt[2 * k][0] = k, tt[2 * k][1] = k1, tt[2 * k][2] = SEG;
                tt[2 * k + 1][0] = k1, tt[2 * k + 1][1] = k, tt[2 * k + 1][2] = SEG + 1;
            }
            CHECK(fs_world_add_mesh(w, p, SEG + 2, (const double(*)[3])v, 2 * SEG, (const int(*)[3])tt, mb, "cone", &err) == FS_OK);
        }
        if (i % 4 == 0) {
            double lp[3] = { 1.5, 1.5, 2.6 };
            float col[3] = { 1, 0.95, 0.9 };
            CHECK(fs_world_add_light(w, p, lp, col, 0.8f, 0.1f, &err) == FS_OK);
        }
    }
    const double pa[4][3] = { { 3, 0.8, 0 }, { 3, 2.2, 0 }, { 3, 2.2, 2.2 }, { 3, 0.8, 2.2 } };
    const double pb[4][3] = { { 0, 0.8, 0 }, { 0, 2.2, 0 }, { 0, 2.2, 2.2 }, { 0, 0.8, 2.2 } };
    for (int i = 0; i + 1 < ROOMS; i++)
        CHECK(fs_world_add_door(w, i, FS_BOX_PX, 4, pa, i + 1, FS_BOX_NX, 4, pb, NULL, NULL, &err) == FS_OK);
    w->camera.polytope = 0;
    w->camera.pos[0] = 0.3;
    w->camera.pos[1] = 1.5;
    w->camera.pos[2] = 1.4;
    w->camera.view[0] = 1;
    w->camera.up[2] = 1;
    w->camera.fov_deg = 70;
    w->render.max_distance = 15;
    w->render.max_crossings = 64;
    if (fs_world_finalize(w, &err) != FS_OK) {
        fprintf(stderr, "corridor: %s\n", err.msg);
        fs_world_destroy(w);
        return NULL;
    }
    return w;
}

int main(void)
{
    fs_world *w = make_corridor();
    CHECK(w != NULL);
    if (!w) return TEST_RESULT();
    fs_error err = { 0 };
    fs_gpu *g = NULL;
    fs_gpu_scene *whole = NULL;
    fs_gpu_resident *res = NULL;
    fs_gpu_desc desc = FS_GPU_DESC_DEFAULT;
    desc.scene_access = FS_GPU_SCENE_TEXEL; /* the resident scene's access path: one pipeline for both */
    if (fs_gpu_create(&desc, &g, &err) != FS_OK || fs_gpu_scene_create(g, w, &whole, &err) != FS_OK ||
        fs_gpu_resident_create(g, w, NULL, &res, &err) != FS_OK) {
        fprintf(stderr, "gpu: %s\n", err.msg);
        CHECK(0);
        fs_gpu_resident_destroy(res);
        fs_gpu_scene_destroy(whole);
        fs_gpu_destroy(g);
        fs_world_destroy(w);
        return TEST_RESULT();
    }
    const int W = 40, H = 24;
    fs_frame *a = fs_frame_create(W, H), *b = fs_frame_create(W, H);
    uint8_t *mask = calloc((size_t)w->npolytopes, 1);
    long long differing = 0, pixels = 0, lit = 0;
    int steps = 0, layouts = 0, in_place = 0, reused = 0, max_held = 0, meshes_prev = 0, mesh_freed = 0, mesh_again = 0;
    uint64_t bytes_first = 0, bytes_max_first_half = 0, bytes_max_second_half = 0;
    double upload_max = 0;
    for (double x = 0.3; x < 3.0 * ROOMS - 0.3; x += 1.5, steps++) {
        fs_camera cam = w->camera;
        cam.polytope = (int)(x / 3.0);
        cam.pos[0] = x - 3.0 * cam.polytope;
        /* look ahead, and every third step back down the corridor */
        if (steps % 3 == 2) cam.view[0] = -1;
        int nres = fs_nav_resident(w, cam.polytope, cam.pos, w->render.max_distance, mask);
        fs_gpu_resident_stats st;
        if (fs_gpu_resident_update(res, mask, &st, &err) != FS_OK) {
            fprintf(stderr, "update: %s\n", err.msg);
            CHECK(0);
            break;
        }
        CHECK(st.resident == nres && st.held >= nres);
        layouts += st.relayout;
        in_place += !st.relayout && st.entered + st.left > 0;
        reused += !st.relayout ? st.left : 0; /* freed slots, taken again by what enters later */
        if (st.held > max_held) max_held = st.held;
        /* a mesh kind freed (2 -> 1 held) and later uploaded again (1 -> 2) */
        if (st.meshes < meshes_prev && meshes_prev == 2) mesh_freed++;
        if (st.meshes > meshes_prev && mesh_freed > 0) mesh_again++;
        meshes_prev = st.meshes;
        if (st.upload_ms > upload_max) upload_max = st.upload_ms;
        if (steps == 0) bytes_first = st.device_bytes;
        uint64_t *half = x < 1.5 * ROOMS ? &bytes_max_first_half : &bytes_max_second_half;
        if (st.device_bytes > *half) *half = st.device_bytes;
        fs_gpu_render_desc rd = { .camera = &cam, .mode = FS_GPU_PHONG, .resident = mask };
        CHECK(fs_gpu_render(whole, &rd, a, NULL, &err) == FS_OK);
        CHECK(fs_gpu_resident_render(res, &rd, b, NULL, &err) == FS_OK);
        for (int i = 0; i < W * H; i++) {
            pixels++;
            lit += FS_ID_LIGHTMASK(a->id[i]) != 0;
            differing += a->id[i] != b->id[i] || memcmp(&a->rgb[3 * i], &b->rgb[3 * i], 3 * sizeof(float)) != 0;
        }
    }
    uint64_t whole_bytes = fs_gpu_scene_array_memory(whole);
    printf("walk: %d steps through %d rooms, %lld pixels (%lld lit), %lld differ from the whole world; at most %d polytopes held; "
           "device scene %.1f KiB at the start, at most %.1f KiB in the first half and %.1f KiB in the second (whole world %.1f KiB); "
           "%d layouts, %d in-place updates (%d polytopes left, their slots reused), slowest update %.2f ms\n",
           steps, ROOMS, pixels, lit, differing, max_held, bytes_first / 1024.0, bytes_max_first_half / 1024.0, bytes_max_second_half / 1024.0,
           whole_bytes / 1024.0, layouts, in_place, reused, upload_max);
    printf("meshes: a kind freed %d times and uploaded again %d times\n", mesh_freed, mesh_again);
    CHECK(mesh_freed >= 1 && mesh_again >= 1);
    CHECK(differing == 0);
    CHECK(lit > pixels / 10);
    CHECK(max_held < ROOMS / 3);
    CHECK(bytes_max_second_half <= bytes_max_first_half);
    CHECK(bytes_max_first_half < whole_bytes * 3 / 4); /* 72 rooms only: the gap widens with the corridor (scale bench) */
    CHECK(layouts <= 3);
    CHECK(reused > ROOMS / 2); /* with one layout and a bounded slot table, every later entry reuses a slot */

    /* control: the camera's polytope alone must show on screen */
    fs_camera cam = w->camera;
    int nres = fs_nav_resident(w, cam.polytope, cam.pos, w->render.max_distance, mask);
    fs_gpu_render_desc rd = { .camera = &cam, .mode = FS_GPU_PHONG, .resident = mask };
    CHECK(nres > 1 && fs_gpu_render(whole, &rd, a, NULL, &err) == FS_OK);
    memset(mask, 0, (size_t)w->npolytopes);
    mask[cam.polytope] = 1;
    CHECK(fs_gpu_resident_update(res, mask, NULL, &err) == FS_OK);
    CHECK(fs_gpu_resident_render(res, &rd, b, NULL, &err) == FS_OK);
    long long control = 0;
    for (int i = 0; i < W * H; i++) control += a->id[i] != b->id[i];
    printf("control (camera polytope only): %lld pixels differ\n", control);
    CHECK(control > W * H / 10);
    CHECK(fs_gpu_validation_message_count() == 0);
    free(mask);
    fs_frame_destroy(a);
    fs_frame_destroy(b);
    fs_gpu_resident_destroy(res);
    fs_gpu_scene_destroy(whole);
    fs_gpu_destroy(g);
    fs_world_destroy(w);
    return TEST_RESULT();
}
