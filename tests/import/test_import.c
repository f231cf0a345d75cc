/* test_import.c - `foldspace import` on content/gltf/example.glb (made by
 * content/tools/make_gltf_example.py) against what the script put there, worked out by hand in level
 * coordinates (+z up): rooms, the three doors' gluings in closed form (two translations and the
 * gallery's self-door turned 90 degrees, a cyclic permutation of the axes), objects, lights, camera
 * and the documented metallic-roughness rule; then determinism (two imports give the same bytes) and
 * the round trip (the saved level loads and saves to the same bytes). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fs_asset.h"
#include "fs_import.h"
#include "fs_level.h"
#include "fs_test.h"

static const fs_door *door_from(const fs_world *w, int poly, int facet)
{
    for (int i = 0; i < w->ndoors; i++)
        if (w->doors[i].from == poly && w->doors[i].facet == facet) return &w->doors[i];
    return NULL;
}

static void check_xform(const fs_door *d, const double lin[3][3], const double tr[3])
{
    CHECK(d != NULL);
    if (!d) return;
    for (int r = 0; r < 3; r++) {
        for (int k = 0; k < 3; k++) CHECK_NEAR(d->xform[r][k], lin[r][k], 1e-9);
        CHECK_NEAR(d->xform[r][3], tr[r], 1e-9);
    }
}

static const fs_object *object_named(const fs_world *w, const char *name)
{
    for (int i = 0; i < w->nobjects; i++)
        if (strcmp(w->objects[i].name, name) == 0) return &w->objects[i];
    return NULL;
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: test_import EXAMPLE.glb\n");
        return 2;
    }
    const char *scene = argv[1];
    fs_error err;
    fs_world *w = NULL;

#ifndef FS_TEX_MAX_LEVELS
    /* a world model without textures: the texture is refused unless dropped on purpose, naming the material */
    CHECK_EQ_INT(fs_import_scene(scene, NULL, &w, &err), FS_ERR_VALUE);
    CHECK(w == NULL);
    CHECK(strstr(err.path, "$.materials[") != NULL && strstr(err.msg, "\"tiles\"") && strstr(err.msg, "--no-textures"));
#endif

    fs_import_options opt = { .no_textures = true };
    fs_status st = fs_import_scene(scene, &opt, &w, &err);
    if (st) {
        char line[1400];
        fs_error_format(&err, line, sizeof line);
        fprintf(stderr, "%s\n", line);
        return 1;
    }
    CHECK_EQ_INT(w->npolytopes, 3);
    int hall = fs_world_find_polytope(w, "hall"), gallery = fs_world_find_polytope(w, "gallery"),
        nook = fs_world_find_polytope(w, "nook");
    CHECK(hall >= 0 && gallery >= 0 && nook >= 0);
    if (hall < 0 || gallery < 0 || nook < 0) return TEST_RESULT();
    const fs_polytope *H = &w->polytopes[hall], *G = &w->polytopes[gallery], *N = &w->polytopes[nook];
    CHECK(H->is_box && G->is_box && !N->is_box);
    for (int k = 0; k < 3; k++) {
        CHECK_NEAR(H->box_size[k], k == 2 ? 3.0 : 4.0, 1e-6);
        CHECK_NEAR(G->box_size[k], k == 2 ? 3.0 : 4.0, 1e-6);
    }
    CHECK_EQ_INT(N->nverts, 6);
    CHECK_EQ_INT(N->nfacets, 5);
    /* floors and walls keep their glTF primitives' materials */
    CHECK(strcmp(w->materials[H->facets[FS_BOX_NZ].material].name, "tiles") == 0);
    CHECK(strcmp(w->materials[G->facets[FS_BOX_NZ].material].name, "floor") == 0);
    CHECK(strcmp(w->materials[H->facets[FS_BOX_PX].material].name, "plaster") == 0);
    CHECK(strcmp(w->materials[G->facets[FS_BOX_PZ].material].name, "blue plaster") == 0);

    /* doors: 3 level doors, 6 directed */
    CHECK_EQ_INT(w->ndoors, 6);
    static const double I3[3][3] = { { 1, 0, 0 }, { 0, 1, 0 }, { 0, 0, 1 } };
    /* the arch: hall x = 4 onto the gallery's local x = 0 (the gallery node sits at x = 6) */
    const double arch_t[3] = { -4, 0, 0 };
    check_xform(door_from(w, hall, FS_BOX_PX), I3, arch_t);
    /* the nook: one quad on the shared wall y = 0; the nook's local origin is its low corner (0, -2, 0) */
    const double nook_t[3] = { 0, 2, 0 };
    check_xform(door_from(w, hall, FS_BOX_NY), I3, nook_t);
    /* the loop: gallery +x onto its own -y, turn 90 about the travel direction: +x -> +y (the travel),
     * +y -> +z, +z -> +x; the patch centre (4, 2, 1.4) lands on (2, 0, 1.4) */
    const fs_door *loop = door_from(w, gallery, FS_BOX_PX);
    static const double cyc[3][3] = { { 0, 0, 1 }, { 1, 0, 0 }, { 0, 1, 0 } };
    CHECK(loop && loop->to == gallery && loop->to_facet == FS_BOX_NY);
    if (loop) {
        double c[3] = { 4, 2, 1.4 }, o[3];
        fs_door_map_point(loop, c, o);
        CHECK_NEAR(o[0], 2, 1e-12);
        CHECK_NEAR(o[1], 0, 1e-12);
        CHECK_NEAR(o[2], 1.4, 1e-12);
        for (int r = 0; r < 3; r++)
            for (int k = 0; k < 3; k++) CHECK_NEAR(loop->xform[r][k], cyc[r][k], 1e-9);
        bool mirror = true;
        double turn = -1;
        CHECK(fs_level_door_gluing(w, loop, &mirror, &turn));
        CHECK(!mirror);
        CHECK_NEAR(turn, 90, 1e-6);
    }

    /* objects, lights, the start */
    const fs_object *crate = object_named(w, "crate"), *orn = object_named(w, "ornament");
    CHECK(crate && orn);
    if (crate && orn) {
        CHECK(crate->polytope == hall && orn->polytope == gallery);
        const double clo[3] = { 0.7, 2.5, 0 }, chi[3] = { 1.7, 3.5, 1 }, olo[3] = { 1.5, 2, 0.5 }, ohi[3] = { 2.5, 3, 1.5 };
        for (int k = 0; k < 3; k++) {
            CHECK_NEAR(crate->bmin[k], clo[k], 1e-6);
            CHECK_NEAR(crate->bmax[k], chi[k], 1e-6);
            CHECK_NEAR(orn->bmin[k], olo[k], 1e-6);
            CHECK_NEAR(orn->bmax[k], ohi[k], 1e-6);
        }
        CHECK_EQ_INT(crate->tri_count, 12);
        CHECK_EQ_INT(orn->tri_count, 8);
        /* gold: base (1, 0.78, 0.34), metallic 0.5, roughness 0.3 (docs/import.md) */
        const fs_material *m = &w->materials[orn->material];
        const double base[3] = { 1.0, 0.78, 0.34 };
        for (int k = 0; k < 3; k++) {
            CHECK_NEAR(m->diffuse[k], 0.5 * base[k], 1e-6);
            CHECK_NEAR(m->specular[k], 0.04 * 0.5 + base[k] * 0.5, 1e-6);
        }
        CHECK_NEAR(m->shininess, 2.0 / pow(0.3, 4) - 2.0, 1e-3);
        CHECK_NEAR(m->reflectivity, 0.5 * 0.7, 1e-6);
        CHECK_NEAR(w->materials[crate->material].diffuse[0], 1.0, 1e-6); /* the texture dropped: its factor */
    }
    CHECK_EQ_INT(w->nlights, 2);
    for (int i = 0; i < w->nlights; i++) {
        const fs_light *l = &w->lights[i];
        const double *want = l->polytope == hall ? (const double[3]){ 2, 2, 2.6 } : (const double[3]){ 2, 1, 2.6 };
        CHECK(l->polytope == hall || l->polytope == gallery);
        for (int k = 0; k < 3; k++) CHECK_NEAR(l->pos[k], want[k], 1e-6);
        CHECK_NEAR(l->falloff, 1.0, 0);
        CHECK_NEAR(l->intensity, l->polytope == hall ? 6.0 : 5.0, 1e-6);
    }
    const fs_camera *cam = &w->camera;
    CHECK_EQ_INT(cam->polytope, hall);
    const double cpos[3] = { 0.6, 1.7, 1.5 }, cview[3] = { 1, 0, 0 }, cup[3] = { 0, 0, 1 };
    for (int k = 0; k < 3; k++) {
        CHECK_NEAR(cam->pos[k], cpos[k], 1e-6);
        CHECK_NEAR(cam->view[k], cview[k], 1e-6);
        CHECK_NEAR(cam->up[k], cup[k], 1e-6);
    }
    CHECK_NEAR(cam->fov_deg, 60.0, 1e-9);

    /* the same bytes every time; the saved level is a fixed point of load + save */
    char *t1 = NULL, *t2 = NULL, *t3 = NULL;
    CHECK(fs_level_save_string(w, &t1, &err) == FS_OK);
    fs_world *w2 = NULL, *w3 = NULL;
    CHECK(fs_import_scene(scene, &opt, &w2, &err) == FS_OK);
    if (w2) CHECK(fs_level_save_string(w2, &t2, &err) == FS_OK);
    CHECK(t1 && t2 && strcmp(t1, t2) == 0);
    if (t1) CHECK(fs_level_load_string(t1, "saved import", &w3, &err) == FS_OK);
    if (w3) CHECK(fs_level_save_string(w3, &t3, &err) == FS_OK);
    CHECK(t1 && t3 && strcmp(t1, t3) == 0);
    printf("imported %s: %d rooms, %d doors, %d objects, %d lights; %zu bytes, the same twice and after load + save\n",
           scene, w->npolytopes, w->ndoors / 2, w->nobjects, w->nlights, t1 ? strlen(t1) : 0);
#ifdef FS_TEX_MAX_LEVELS
    /* with textures: the two embedded PNGs are written beside the level as they are, the crate keeps
     * TEXCOORD_0, the hall's floor gets the frame of its uvs (u = x / 0.5, v = -y / 0.5), and the level
     * written with them loads and saves to the same bytes */
    if (argc > 2) {
        char level[1024];
        snprintf(level, sizeof level, "%s/textured.json", argv[2]);
        fs_import_options topt = { .level_path = level, .force = true };
        fs_world *tw = NULL, *tb = NULL;
        st = fs_import_scene(scene, &topt, &tw, &err);
        CHECK(st == FS_OK);
        if (tw) {
            CHECK_EQ_INT(tw->ntextures, 2);
            const fs_object *tc = object_named(tw, "crate");
            CHECK(tc && tc->has_uv && tw->materials[tc->material].texture > 0);
            const fs_polytope *TH = &tw->polytopes[fs_world_find_polytope(tw, "hall")];
            int fr = TH->facets[FS_BOX_NZ].uv_frame - 1;
            CHECK(fr >= 0 && fr < tw->nfacet_uvs);
            if (fr >= 0 && fr < tw->nfacet_uvs) {
                const fs_facet_uv *fu = &tw->facet_uvs[fr];
                const double wu[3] = { 0.5, 0, 0 }, wv[3] = { 0, -0.5, 0 };
                for (int k = 0; k < 3; k++) {
                    CHECK_NEAR(fu->origin[k], 0, 1e-12);
                    CHECK_NEAR(fu->u[k], wu[k], 1e-12);
                    CHECK_NEAR(fu->v[k], wv[k], 1e-12);
                }
            }
            fs_scene sc;
            CHECK(fs_asset_load_scene(scene, NULL, &sc, &err) == FS_OK);
            for (int i = 0; i < sc.nimages; i++) { /* the files are the embedded bytes */
                char png[1100];
                snprintf(png, sizeof png, "%s/textured.%d.png", argv[2], i);
                FILE *f = fopen(png, "rb");
                CHECK(f != NULL);
                if (!f) continue;
                unsigned char *buf = malloc(sc.images[i].len + 1);
                size_t n = buf ? fread(buf, 1, sc.images[i].len + 1, f) : 0;
                fclose(f);
                CHECK(n == sc.images[i].len && memcmp(buf, sc.images[i].bytes, n) == 0);
                free(buf);
            }
            fs_scene_free(&sc);
            CHECK(fs_level_save(tw, level, &err) == FS_OK);
            char *s1 = NULL, *s2 = NULL;
            CHECK(fs_level_load(level, &tb, &err) == FS_OK);
            if (tb) CHECK(tb->ntextures == 2 && tb->nfacet_uvs == 1);
            /* relative file names are written against the current folder here: compare the two worlds' texts */
            CHECK(fs_level_save_string(tw, &s1, &err) == FS_OK);
            if (tb) CHECK(fs_level_save_string(tb, &s2, &err) == FS_OK);
            CHECK(s1 && s2 && strcmp(s1, s2) == 0);
            CHECK(s1 && strstr(s1, "\"uvs\"") && strstr(s1, "\"facet_uv\"") && strstr(s1, "textured.1.png"));
            printf("textured: %d textures, %d facet frames, %zu bytes, the same after save + load\n", tw->ntextures,
                   tw->nfacet_uvs, s1 ? strlen(s1) : 0);
            fs_level_free_string(s1);
            fs_level_free_string(s2);
        }
        fs_world_destroy(tw);
        fs_world_destroy(tb);
    }
    /* an external image URI (inside the content root) is copied beside the level as it is */
    if (argc > 3) {
        char level[1024], copy[1100], orig[1100];
        snprintf(level, sizeof level, "%s/ext.json", argv[2]);
        snprintf(copy, sizeof copy, "%s/ext.1.png", argv[2]);
        snprintf(orig, sizeof orig, "%s/crate.png", argv[3]);
        char scene_ext[1100];
        snprintf(scene_ext, sizeof scene_ext, "%s/scene.gltf", argv[3]);
        fs_import_options eopt = { .level_path = level, .force = true };
        fs_world *ew = NULL;
        CHECK(fs_import_scene(scene_ext, &eopt, &ew, &err) == FS_OK);
        FILE *fa = fopen(copy, "rb"), *fb = fopen(orig, "rb");
        CHECK(fa && fb);
        if (fa && fb) {
            unsigned char ba[4096], bb[4096];
            size_t na = fread(ba, 1, sizeof ba, fa), nb = fread(bb, 1, sizeof bb, fb);
            CHECK(na > 0 && na == nb && memcmp(ba, bb, na) == 0);
        }
        if (fa) fclose(fa);
        if (fb) fclose(fb);
        fs_world_destroy(ew);
    }
#endif
    fs_level_free_string(t1);
    fs_level_free_string(t2);
    fs_level_free_string(t3);
    fs_world_destroy(w);
    fs_world_destroy(w2);
    fs_world_destroy(w3);
    return TEST_RESULT();
}
