/* test_gpu_texture.c - textures (docs/shading.md "Textures") on the GPU tracer and the CPU reference:
 *  1. a textured room (walls with facet frames and the default frame, an inline mesh with "uvs", a
 *     glTF mesh with TEXCOORD_0, repeat and clamp): GPU (every scene access variant and the generic
 *     shader) vs reference, the criteria of test_gpu_vs_ref (>= 99.5% same id, colour within 2/255);
 *  2. a closed form: a 4x4 checker on a wall, no lights and ambient 1, so the centre pixel's colour is
 *     the bilinear mix 0.58 A + 0.42 B of four known texels (A, B the texels' linear colours);
 *  3. mip-mapping: a 16x16 black-and-white checker repeating every 0.1 m on a wall 58 m away averages
 *     to the texture's mean, 0.5 (without mips the pixel would be 0 or 1);
 *  4. the texture arrays of an untextured level are one zero element each and the feature bit is off.
 * Prints the measured figures. */
#include "fs_level.h"
#include "fs_ref.h"
#include "fs_test.h"
#include "gpu_test_util.h"
#include "fs_gpu_local.h"

#define MIN_SAME_ID 0.995
#define COLOR_TOL 2

static const char *data_dir(void) { return FS_GPU_TEST_DATA "/tex"; }

static fs_world *load(const char *name)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", data_dir(), name);
    fs_world *w = NULL;
    fs_error err = { 0 };
    if (fs_level_load(path, &w, &err) != FS_OK) {
        gpu_test_print_error(path, &err);
        return NULL;
    }
    return w;
}

/* A level text loaded as if it were the file <data>/name (textures resolve beside it). */
static fs_world *load_text(const char *name, const char *text)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", data_dir(), name);
    fs_world *w = NULL;
    fs_error err = { 0 };
    if (fs_level_load_string(text, path, &w, &err) != FS_OK) {
        gpu_test_print_error(path, &err);
        return NULL;
    }
    return w;
}

static double lin(int c)
{
    double v = c / 255.0;
    return v <= 0.04045 ? v / 12.92 : pow((v + 0.055) / 1.055, 2.4);
}

/* One wall at x = X0 of a box [X0, 4, 4] seen from (2, 2, 2) along +x, 33 x 33 pixels, fov 60: the
 * centre pixel's ray is the view axis and hits (X0, 2, 2). */
static const char *wall_level(char *buf, size_t size, double x0, const char *file, double o_y, double o_z, double rep)
{
    snprintf(buf, size,
             "{\"format\": \"foldspace-level/1\", \"name\": \"wall\", \"manifold_dim\": 3, \"embedding_dim\": 4,"
             " \"materials\": {\"plain\": {\"diffuse\": [0.5, 0.5, 0.5], \"specular\": [0, 0, 0]},"
             "   \"tex\": {\"diffuse\": [1, 1, 1], \"specular\": [0, 0, 0], \"texture\": {\"file\": \"%s\"}}},"
             " \"polytopes\": [{\"name\": \"room\", \"box\": [%g, 4, 4], \"material\": \"plain\","
             "   \"facet_materials\": {\"+x\": \"tex\"},"
             "   \"facet_uv\": {\"+x\": {\"origin\": [%g, %g, %g], \"u\": [0, %g, 0], \"v\": [0, 0, %g]}},"
             "   \"pose\": {\"origin\": [0, 0, 0, 0], \"tangents\": [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0]]}}],"
             " \"doors\": [],"
             " \"camera\": {\"polytope\": \"room\", \"position\": [2, 2, 2], \"look_at\": [%g, 2, 2], \"fov\": 60},"
             " \"render\": {\"max_crossings\": 2, \"max_distance\": 100, \"background\": [0, 0, 0], \"ambient\": [1, 1, 1]}}",
             file, x0, x0, o_y, o_z, -rep, -rep, x0);
    return buf;
}

static void render_both(fs_gpu *g, const fs_world *w, const fs_camera *cam, fs_frame *fg, fs_frame *fr)
{
    fs_error err = { 0 };
    fs_gpu_scene *sc = NULL;
    CHECK(fs_gpu_scene_create(g, w, &sc, &err) == FS_OK);
    if (!sc) {
        gpu_test_print_error("scene", &err);
        return;
    }
    fs_gpu_render_desc rd = { .camera = cam, .light = FS_GPU_LIGHT_MODE_EXACT };
    CHECK(fs_gpu_render(sc, &rd, fg, NULL, &err) == FS_OK);
    CHECK(fs_ref_render_lit(w, cam, fr, NULL, NULL, &err) == FS_OK);
    fs_gpu_scene_destroy(sc);
}

int main(void)
{
    fs_error err = { 0 };
#define NV 4
    fs_gpu *gs[NV] = { NULL, NULL, NULL, NULL };
    static const fs_gpu_scene_access access[NV] = { FS_GPU_SCENE_TEXEL, FS_GPU_SCENE_UBO, FS_GPU_SCENE_STORAGE, FS_GPU_SCENE_UBO };
    static const bool generic[NV] = { false, false, false, true };
    for (int k = 0; k < NV; k++) {
        fs_gpu_desc desc = FS_GPU_DESC_DEFAULT;
        desc.scene_access = access[k];
        desc.generic_shader = generic[k];
        if (fs_gpu_create(&desc, &gs[k], &err) != FS_OK) {
            gpu_test_print_error("fs_gpu_create", &err);
            return 1;
        }
    }

    /* 1. the textured room, GPU vs reference, from the level camera and turned round (the picture) */
    fs_world *w = load("tex_room.json");
    CHECK(w != NULL);
    if (w) {
        CHECK_EQ_INT(w->ntextures, 2); /* checker4 repeat, ramp8x4 clamp: shared by two materials each */
        fs_frame *fg = fs_frame_create(240, 160), *fr = fs_frame_create(240, 160);
        static const double yaws[] = { 0.0, 150.0 }; /* the wall and the glTF quad; the picture */
        for (int v = 0; v < 2; v++) {
            fs_camera cam = gpu_test_turn(&w->camera, w->m, yaws[v]);
            CHECK(fs_ref_render_lit(w, &cam, fr, NULL, NULL, &err) == FS_OK);
            for (int k = 0; k < NV; k++) {
                fs_gpu_scene *sc = NULL;
                CHECK(fs_gpu_scene_create(gs[k], w, &sc, &err) == FS_OK);
                if (!sc) {
                    gpu_test_print_error("scene", &err);
                    continue;
                }
                CHECK(generic[k] || (fs_gpu_scene_access_used(sc) == access[k]));
                fs_gpu_render_desc rd = { .camera = &cam, .light = FS_GPU_LIGHT_MODE_EXACT };
                CHECK(fs_gpu_render(sc, &rd, fg, NULL, &err) == FS_OK);
                gpu_cmp c = gpu_test_compare(fg, fr, COLOR_TOL);
                double frac = (double)(c.same_id - c.color_bad) / (double)c.pixels;
                printf("tex_room %-7s view %+4.0f deg: same id %.3f%%, colour on same id: max %d/255, mean %.3f/255, %ld over %d/255\n",
                       generic[k] ? "generic" : fs_gpu_scene_access_name(access[k]), yaws[v], 100.0 * frac, c.max_diff,
                       c.mean_diff, c.color_bad, COLOR_TOL);
                CHECK(frac >= MIN_SAME_ID);
                CHECK(c.color_bad * 10000 <= c.pixels);
                fs_gpu_scene_destroy(sc);
            }
        }
        fs_frame_destroy(fg);
        fs_frame_destroy(fr);
        fs_world_destroy(w);
    }

    /* 2. closed form: uv at the centre = (o_y - 2, o_z - 2) = (0.3, 0.45); texel coordinates
     * (0.7, 1.3): texels (0,1) = B, (1,1) = A, (0,2) = A, (1,2) = B mixed 0.7 / 0.3 and 0.3 / 0.7:
     * 0.58 A + 0.42 B. The footprint (2 m x 2 tan 30 / 33 x 4 texels/m) is under a texel: level 0. */
    char text[4096];
    w = load_text("closed_form.json", wall_level(text, sizeof text, 4.0, "checker4.png", 2.3, 2.45, 1.0));
    CHECK(w != NULL);
    if (w) {
        fs_frame *fg = fs_frame_create(33, 33), *fr = fs_frame_create(33, 33);
        render_both(gs[0], w, &w->camera, fg, fr);
        const double A[3] = { lin(200), lin(40), lin(40) }, B[3] = { lin(40), lin(40), lin(200) };
        size_t px = 16 * 33 + 16;
        double worst_g = 0, worst_r = 0;
        for (int c = 0; c < 3; c++) {
            double want = 0.58 * A[c] + 0.42 * B[c];
            worst_g = fmax(worst_g, fabs(fg->rgb[3 * px + c] - want));
            worst_r = fmax(worst_r, fabs(fr->rgb[3 * px + c] - want));
        }
        printf("closed form (checker 4x4, bilinear at uv (0.3, 0.45)): want (%.6f %.6f %.6f), ref (%.6f %.6f %.6f) "
               "|err| %.2g, gpu (%.6f %.6f %.6f) |err| %.2g\n",
               0.58 * A[0] + 0.42 * B[0], 0.58 * A[1] + 0.42 * B[1],
               0.58 * A[2] + 0.42 * B[2], fr->rgb[3 * px], fr->rgb[3 * px + 1], fr->rgb[3 * px + 2], worst_r,
               fg->rgb[3 * px], fg->rgb[3 * px + 1], fg->rgb[3 * px + 2], worst_g);
        CHECK(worst_r < 1e-5);
        CHECK(worst_g < 1e-4);
        fs_frame_destroy(fg);
        fs_frame_destroy(fr);
        fs_world_destroy(w);
    }

    /* 3. mip: 58 m away, footprint 58 x 0.035 m x 160 texels/m = 325 texels: level 4 (1 x 1), the mean */
    w = load_text("mip.json", wall_level(text, sizeof text, 60.0, "checker16.png", 2.0, 2.0, 0.1));
    CHECK(w != NULL);
    if (w) {
        const fs_texture *t = &w->textures[0];
        CHECK_EQ_INT(t->levels, 5);
        CHECK(fabs(t->mean[0] - 0.5) < 1e-7 && fabs(t->texels[4 * t->level_off[4]] - 0.5) < 1e-7);
        fs_frame *fg = fs_frame_create(33, 33), *fr = fs_frame_create(33, 33);
        render_both(gs[0], w, &w->camera, fg, fr);
        double worst_g = 0, worst_r = 0;
        for (int j = 13; j <= 19; j++)
            for (int i = 13; i <= 19; i++)
                for (int c = 0; c < 3; c++) {
                    size_t px = (size_t)j * 33 + (size_t)i;
                    worst_g = fmax(worst_g, fabs(fg->rgb[3 * px + c] - 0.5));
                    worst_r = fmax(worst_r, fabs(fr->rgb[3 * px + c] - 0.5));
                }
        float l0[3];
        fs_texture_sample(t, 0.5 / 16, 0.5 / 16, 0.0, l0); /* texel (0, 0), white */
        printf("mip (checker 16x16, 0.1 m repeat, 58 m away): 7x7 centre pixels vs the mean 0.5: ref max |err| %.2g, gpu "
               "max |err| %.2g (level 0 at texel (0, 0) gives %.3f)\n",
               worst_r, worst_g, l0[0]);
        CHECK(worst_r < 1e-5);
        CHECK(worst_g < 1e-4);
        gpu_cmp c = gpu_test_compare(fg, fr, COLOR_TOL);
        printf("mip level, GPU vs reference: same id %ld/%ld, %ld over %d/255\n", c.same_id, c.pixels, c.color_bad, COLOR_TOL);
        /* (a 33 x 33 view down a 58 m room: the far corner lines are 1% of the pixels, where the id may
         * differ; the colour on the same id is the texture check) */
        CHECK(c.same_id * 100 >= c.pixels * 98 && c.color_bad == 0);
        fs_frame_destroy(fg);
        fs_frame_destroy(fr);
        fs_world_destroy(w);
    }

    /* 4. an untextured level: dummy arrays, no texture feature */
    char path[1024];
    snprintf(path, sizeof path, "%s/levels/red_blue.json", gpu_test_content_dir());
    if (fs_level_load(path, &w, &err) == FS_OK) {
        fs_gpu_host_scene hs;
        CHECK(fs_gpu_host_scene_build(w, &hs, &err) == FS_OK);
        CHECK(!(hs.features & FS_GPU_FEAT_TEXTURE));
        CHECK(hs.ntex_levels == 1 && hs.ntex_texels == 1 && hs.nfacet_uvs == 1 && hs.ntri_uvs == 1);
        fs_gpu_host_scene_free(&hs);
        fs_world_destroy(w);
    } else {
        gpu_test_print_error(path, &err);
        CHECK(0);
    }

    for (int k = 0; k < NV; k++) fs_gpu_destroy(gs[k]);
    CHECK_EQ_INT(fs_gpu_validation_message_count(), 0);
    return TEST_RESULT();
}
