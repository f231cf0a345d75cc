/* test_gpu_prim.c - the GPU's BVH with mesh instances, checked pixel by pixel against brute force in
 * double: one room holding a bumpy torus and the same torus rotated and moved (so the GPU stores
 * it once and traces the second copy as an instance with its own transform). The triangle each
 * primary ray hit (fs_gpu_render_desc.prim, as the world's triangle index) must be the one a brute-
 * force double-precision ray cast over the world's own triangles finds, on >= 99.5% of the pixels
 * (grazing edges may round either way), and the pixel ids must name the same object. The primary-hit
 * mode (FS_GPU_HIT) must give Phong's triangle and id (without light mask and parity) on every pixel,
 * and on the torus its distance must be brute force's within 1e-4 relative. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fs_gpu_local.h"
#include "fs_test.h"

static void torus(int nu, int nv, const double R[3][3], const double c[3], double (*v)[3], int (*t)[3])
{
    for (int i = 0; i < nu; i++)
        for (int j = 0; j < nv; j++) {
            double u = 2 * M_PI * i / nu, w = 2 * M_PI * j / nv;
            double r = 0.6 + 0.08 * sin(5 * u) * sin(3 * w), Rr = 1.4 + r * cos(w);
            double p[3] = { Rr * cos(u), r * sin(w), Rr * sin(u) };
            for (int k = 0; k < 3; k++) v[i * nv + j][k] = c[k] + R[k][0] * p[0] + R[k][1] * p[1] + R[k][2] * p[2];
            int a = i * nv + j, b = ((i + 1) % nu) * nv + j, cc = ((i + 1) % nu) * nv + (j + 1) % nv, d = i * nv + (j + 1) % nv;
            t[2 * (i * nv + j)][0] = a;
            t[2 * (i * nv + j)][1] = b;
            t[2 * (i * nv + j)][2] = cc;
            t[2 * (i * nv + j) + 1][0] = a;
            t[2 * (i * nv + j) + 1][1] = cc;
            t[2 * (i * nv + j) + 1][2] = d;
        }
}

/* Nearest world triangle hit by (o, d), in double (*tbest its t); -1 if none. */
static int brute(const fs_world *w, const double o[3], const double d[3], double *tbest)
{
    double best = INFINITY;
    int bi = -1;
    for (int k = 0; k < w->ntris; k++) {
        const fs_tri *tr = &w->tris[k];
        double e1[3], e2[3], s[3], p[3], q[3];
        for (int c = 0; c < 3; c++) {
            e1[c] = tr->v[1][c] - tr->v[0][c];
            e2[c] = tr->v[2][c] - tr->v[0][c];
            s[c] = o[c] - tr->v[0][c];
        }
        p[0] = d[1] * e2[2] - d[2] * e2[1];
        p[1] = d[2] * e2[0] - d[0] * e2[2];
        p[2] = d[0] * e2[1] - d[1] * e2[0];
        double det = e1[0] * p[0] + e1[1] * p[1] + e1[2] * p[2];
        if (fabs(det) < 1e-14) continue;
        double u = (s[0] * p[0] + s[1] * p[1] + s[2] * p[2]) / det;
        if (u < 0 || u > 1) continue;
        q[0] = s[1] * e1[2] - s[2] * e1[1];
        q[1] = s[2] * e1[0] - s[0] * e1[2];
        q[2] = s[0] * e1[1] - s[1] * e1[0];
        double v = (d[0] * q[0] + d[1] * q[1] + d[2] * q[2]) / det;
        if (v < 0 || u + v > 1) continue;
        double t = (e2[0] * q[0] + e2[1] * q[1] + e2[2] * q[2]) / det;
        if (t > 1e-6 && t < best) {
            best = t;
            bi = k;
        }
    }
    *tbest = best;
    return bi;
}

int main(void)
{
    fs_error err = { 0 };
    fs_world *w = fs_world_create(3);
    fs_material mat = { .name = "m", .diffuse = { 0.7f, 0.6f, 0.5f } };
    int mi, room;
    const double size[3] = { 10, 10, 10 };
    CHECK(fs_world_add_material(w, &mat, &mi, &err) == FS_OK);
    CHECK(fs_world_add_box(w, "room", size, mi, &room, &err) == FS_OK);
    enum { NU = 24,
           NV = 12,
           NVERT = NU * NV,
           NTRI = 2 * NU * NV };
    static double v[NVERT][3];
    static int t[NTRI][3];
    const double I[3][3] = { { 1, 0, 0 }, { 0, 1, 0 }, { 0, 0, 1 } };
    double a = 0.9, ca = cos(a), sa = sin(a);
    const double R[3][3] = { { ca, -sa, 0 }, { sa * 0.6, ca * 0.6, -0.8 }, { sa * 0.8, ca * 0.8, 0.6 } }; /* orthonormal */
    torus(NU, NV, I, (double[3]){ 3.2, 5, 5.5 }, v, t);
    CHECK(fs_world_add_mesh(w, room, NVERT, (const double(*)[3])v, NTRI, (const int(*)[3])t, mi, "torus", &err) == FS_OK);
    torus(NU, NV, R, (double[3]){ 6.8, 5, 4.5 }, v, t);
    CHECK(fs_world_add_mesh(w, room, NVERT, (const double(*)[3])v, NTRI, (const int(*)[3])t, mi, "torus2", &err) == FS_OK);
    w->camera = (fs_camera){ .polytope = 0, .pos = { 5, 0.6, 5 }, .view = { 0, 1, 0 }, .up = { 0, 0, 1 }, .fov_deg = 75 };
    if (fs_world_finalize(w, &err) != FS_OK) {
        fprintf(stderr, "finalize: %s\n", err.msg);
        return 1;
    }

    fs_gpu *gpu = NULL;
    if (fs_gpu_create(NULL, &gpu, &err) != FS_OK) {
        fprintf(stderr, "fs_gpu_create: %s\n", err.msg);
        fs_world_destroy(w);
        return 1;
    }
    fs_gpu_scene *scene = NULL;
    CHECK(fs_gpu_scene_create(gpu, w, &scene, &err) == FS_OK);
    if (!scene) {
        fprintf(stderr, "scene: %s\n", err.msg);
        fs_gpu_destroy(gpu);
        fs_world_destroy(w);
        return 1;
    }
    fs_gpu_bvh_stats bs = fs_gpu_scene_bvh_stats(scene);
    CHECK_EQ_INT(bs.meshes, 1);
    CHECK_EQ_INT(bs.instances, 1);
    CHECK_EQ_INT(bs.tris_stored, NTRI);

    const int W = 96, H = 64;
    fs_frame *frame = fs_frame_create(W, H);
    uint32_t *prim = malloc((size_t)W * H * sizeof *prim);
    fs_gpu_render_desc rd = { .mode = FS_GPU_PHONG, .prim = prim };
    CHECK(fs_gpu_render(scene, &rd, frame, NULL, &err) == FS_OK);
    /* the same view in the primary-hit mode */
    fs_frame *hframe = fs_frame_create(W, H);
    uint32_t *hprim = malloc((size_t)W * H * sizeof *hprim);
    fs_gpu_render_desc hd = { .mode = FS_GPU_HIT, .prim = hprim };
    CHECK(hframe && hprim && fs_gpu_render(scene, &hd, hframe, NULL, &err) == FS_OK);
    int hit_bad = 0;
    double hit_tdiff = 0;
    fs_gpu_params P;
    CHECK(fs_gpu_params_make(3, 1, &w->camera, &w->render, W, H, FS_GPU_PHONG, &P, &err) == FS_OK);
    int agree = 0, on[2] = { 0, 0 }, bad_id = 0;
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            double u = 2.0 * (x + 0.5) / W - 1.0, vv = 1.0 - 2.0 * (y + 0.5) / H, d[3];
            const double tx = P.cam_pos.w, ty = P.cam_view.w;
            d[0] = P.cam_view.x - u * tx * P.cam_left.x + vv * ty * P.cam_up.x;
            d[1] = P.cam_view.y - u * tx * P.cam_left.y + vv * ty * P.cam_up.y;
            d[2] = P.cam_view.z - u * tx * P.cam_left.z + vv * ty * P.cam_up.z;
            double len = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
            for (int k = 0; k < 3; k++) d[k] /= len;
            double o[3] = { P.cam_pos.x, P.cam_pos.y, P.cam_pos.z };
            double tb;
            int b = brute(w, o, d, &tb);
            uint32_t g = prim[y * W + x], id = frame->id[y * W + x];
            uint32_t want = b < 0 ? FS_GPU_NO_PRIM : (uint32_t)b;
            agree += g == want;
            if (b >= 0) on[b >= NTRI]++;
            /* the id names the object whose triangle it is (objects keep their order: torus, torus2) */
            if (g != FS_GPU_NO_PRIM && (FS_ID_SURFACE(id) != (g >= NTRI ? 1u : 0u) || FS_ID_POLY(id) != 0)) bad_id++;
            const uint32_t no_light = ~(FS_U32(0xF) << 12 | FS_U32(1) << 11);
            if (hprim[y * W + x] != g || (hframe->id[y * W + x] & no_light) != (id & no_light)) hit_bad++;
            if (b >= 0 && hprim[y * W + x] == want) hit_tdiff = fmax(hit_tdiff, fabs(hframe->rgb[3 * (y * W + x)] - tb) / tb);
        }
    double pct = 100.0 * agree / (W * H);
    printf("%dx%d: %d + %d pixels on the torus and its instance (brute force), GPU triangle agrees on %.2f%%, %d ids "
           "naming another object; BVH %u nodes, %u of %u triangles stored\n",
           W, H, on[0], on[1], pct, bad_id, bs.nodes,
           bs.tris_stored, bs.tris_world);
    CHECK(on[0] > 200 && on[1] > 200); /* both copies in view */
    CHECK(pct >= 99.5);
    CHECK_EQ_INT(bad_id, 0);
    printf("hit mode: %d pixels differ from Phong in triangle or id; distance within %.2e of brute force\n", hit_bad, hit_tdiff);
    CHECK_EQ_INT(hit_bad, 0);
    CHECK(hit_tdiff < 1e-4);

    /* the hit mode of the generic shader (every feature compiled in, the mode read from the params) */
    fs_gpu_desc gd = FS_GPU_DESC_DEFAULT;
    gd.generic_shader = true;
    fs_gpu *ggpu = NULL;
    fs_gpu_scene *gscene = NULL;
    CHECK(fs_gpu_create(&gd, &ggpu, &err) == FS_OK && fs_gpu_scene_create(ggpu, w, &gscene, &err) == FS_OK);
    if (gscene) {
        fs_frame *gframe = fs_frame_create(W, H);
        uint32_t *gprim = malloc((size_t)W * H * sizeof *gprim);
        fs_gpu_render_desc gr = { .mode = FS_GPU_HIT, .prim = gprim };
        CHECK(gframe && gprim && fs_gpu_render(gscene, &gr, gframe, NULL, &err) == FS_OK);
        int gbad = 0;
        for (int i = 0; gframe && gprim && i < W * H; i++)
            gbad += gprim[i] != hprim[i] || gframe->id[i] != hframe->id[i] ||
                    fabsf(gframe->rgb[3 * i] - hframe->rgb[3 * i]) > 1e-6f * hframe->rgb[3 * i];
        printf("hit mode, generic shader: %d pixels differ from the specialized one\n", gbad);
        CHECK_EQ_INT(gbad, 0);
        free(gprim);
        fs_frame_destroy(gframe);
        fs_gpu_scene_destroy(gscene);
    }
    fs_gpu_destroy(ggpu);
    free(hprim);
    fs_frame_destroy(hframe);
    free(prim);
    fs_frame_destroy(frame);
    fs_gpu_scene_destroy(scene);
    fs_gpu_destroy(gpu);
    fs_world_destroy(w);
    uint32_t msgs = fs_gpu_validation_message_count();
    CHECK_EQ_INT(msgs, 0);
    return TEST_RESULT();
}
