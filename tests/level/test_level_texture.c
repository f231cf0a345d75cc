/* test_level_texture.c - the level format's textures (docs/level-format.md "Textures"): a textured
 * level loads with its textures (decoded sRGB -> linear, mip chains), facet frames, inline "uvs" and
 * glTF TEXCOORD_0; it saves and loads back to the same world (string and file); and each kind of bad
 * texture input is a clear error at its JSON path: a missing file, a file that is no image, an image
 * over the pixel limit, a file over the byte limit, a path outside the content root, a textured mesh
 * without texture coordinates (inline and from a glTF file), a textured box, a bad wrap, a "uvs" of
 * the wrong length, a degenerate facet frame, a texture in a 2-manifold.
 * usage: test_level_texture TEX_DATA_DIR OUT_DIR */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "fs_image.h"
#include "fs_level.h"
#include "fs_test.h"

static const char *g_data, *g_out;

static void print_error(const char *label, const fs_error *e)
{
    char msg[1400];
    fs_error_format(e, msg, sizeof msg);
    printf("  %-34s %s\n", label, msg);
}

static fs_status load_text(const char *text, fs_world **w, fs_error *e)
{
    char name[1024];
    snprintf(name, sizeof name, "%s/inline.json", g_data);
    *w = NULL;
    memset(e, 0, sizeof *e);
    return fs_level_load_string(text, name, w, e);
}

/* A one-room level: MATERIALS and OBJECTS spliced in (m = 3 unless dim2). */
static void level(char *buf, size_t size, const char *materials, const char *poly_extra, const char *objects)
{
    snprintf(buf, size,
             "{\"format\": \"foldspace-level/1\", \"name\": \"t\", \"manifold_dim\": 3,\n"
             " \"materials\": {\"plain\": {\"diffuse\": [0.5, 0.5, 0.5]}%s},\n"
             " \"polytopes\": [{\"name\": \"room\", \"box\": [4, 4, 3], \"material\": \"plain\"%s,\n"
             "   \"objects\": [%s]}],\n"
             " \"doors\": [], \"camera\": {\"polytope\": \"room\", \"position\": [2, 2, 1.5], \"look_at\": [4, 2, 1.5]}}\n",
             materials, poly_extra, objects);
}

typedef struct bad_case {
    const char *label, *materials, *poly_extra, *objects;
    fs_status status;
    const char *path, *must_say;
} bad_case;

#define TEX(file) ", \"tex\": {\"diffuse\": [1, 1, 1], \"texture\": {\"file\": \"" file "\"}}"
static const bad_case bad_cases[] = {
    { "missing file", TEX("nope.png"), ", \"facet_materials\": {\"+x\": \"tex\"}", "", FS_ERR_IO,
      "$.materials.tex.texture.file", "nope.png" },
    { "not an image", TEX("not_image.png"), ", \"facet_materials\": {\"+x\": \"tex\"}", "", FS_ERR_VALUE,
      "$.materials.tex.texture.file", "not a PNG or JPEG" },
    { "too many pixels", TEX("huge.png"), ", \"facet_materials\": {\"+x\": \"tex\"}", "", FS_ERR_LIMIT,
      "$.materials.tex.texture.file", "9000x9000" },
    { "outside the root", TEX("../../../../../../../../../etc/passwd"), "", "", FS_ERR_VALUE,
      "$.materials.tex.texture.file", "refused" },
    { "absolute path", TEX("/etc/passwd"), "", "", FS_ERR_VALUE, "$.materials.tex.texture.file", "refused" },
    { "inline mesh without uvs", TEX("checker4.png"), "",
      "{\"type\": \"mesh\", \"material\": \"tex\", \"vertices\": [[1, 1, 1], [2, 1, 1], [1, 2, 1]], \"triangles\": [[0, 1, 2]]}",
      FS_ERR_VALUE, "$.polytopes[0].objects[0]", "no texture coordinates" },
    { "glTF mesh without TEXCOORD_0", TEX("checker4.png"), "",
      "{\"type\": \"mesh\", \"material\": \"tex\", \"file\": \"../../../asset/data/trs_nodes.gltf\", \"translate\": [2, 2, 1], \"scale\": 0.1}",
      FS_ERR_VALUE, "$.polytopes[0].objects[0]", "no TEXCOORD_0" },
    { "textured box", TEX("checker4.png"), "",
      "{\"type\": \"box\", \"material\": \"tex\", \"min\": [1, 1, 0], \"max\": [2, 2, 1]}",
      FS_ERR_VALUE, "$.polytopes[0].objects[0]", "only for mesh objects" },
    { "bad wrap", ", \"tex\": {\"diffuse\": [1, 1, 1], \"texture\": {\"file\": \"checker4.png\", \"wrap\": \"mirror\"}}", "", "",
      FS_ERR_VALUE, "$.materials.tex.texture.wrap", "\"repeat\" or \"clamp\"" },
    { "uvs of the wrong length", TEX("checker4.png"), "",
      "{\"type\": \"mesh\", \"material\": \"tex\", \"vertices\": [[1, 1, 1], [2, 1, 1], [1, 2, 1]], \"uvs\": [[0, 0], [1, 0]], "
      "\"triangles\": [[0, 1, 2]]}",
      FS_ERR_VALUE, "$.polytopes[0].objects[0].uvs", "one [u, v] per vertex" },
    { "uvs with a file", TEX("checker4.png"), "",
      "{\"type\": \"mesh\", \"material\": \"tex\", \"file\": \"quad_uv.gltf\", \"uvs\": [[0, 0]], \"translate\": [2, 2, 1]}",
      FS_ERR_SCHEMA, "$.polytopes[0].objects[0]", "TEXCOORD_0" },
    { "parallel facet frame", "", ", \"facet_uv\": {\"+x\": {\"origin\": [4, 0, 0], \"u\": [0, 1, 0], \"v\": [0, 2, 0]}}", "",
      FS_ERR_VALUE, "$.polytopes[0].facet_uv[\"+x\"]", "span the facet's plane" },
    { "facet frame of no facet", "", ", \"facet_uv\": {\"7\": {\"origin\": [4, 0, 0], \"u\": [0, 1, 0], \"v\": [0, 0, 1]}}", "",
      FS_ERR_VALUE, "$.polytopes[0].facet_uv[\"7\"]", "out of range" },
};

static void test_bad(void)
{
    printf("bad texture input:\n");
    char text[4096];
    for (size_t i = 0; i < sizeof bad_cases / sizeof bad_cases[0]; i++) {
        const bad_case *bc = &bad_cases[i];
        level(text, sizeof text, bc->materials, bc->poly_extra, bc->objects);
        fs_world *w;
        fs_error e;
        fs_status st = load_text(text, &w, &e);
        print_error(bc->label, &e);
        CHECK(w == NULL);
        CHECK_EQ_INT(st, bc->status);
        CHECK(strcmp(e.path, bc->path) == 0);
        if (strcmp(e.path, bc->path) != 0) fprintf(stderr, "  ^ %s: path \"%s\", expected \"%s\"\n", bc->label, e.path, bc->path);
        CHECK(strstr(e.msg, bc->must_say) != NULL);
        fs_world_destroy(w);
    }
    /* a texture in a 2-manifold */
    const char *flat = "{\"format\": \"foldspace-level/1\", \"manifold_dim\": 2, \"materials\": {\"t\": {\"diffuse\": [1, 1, 1], "
                       "\"texture\": {\"file\": \"checker4.png\"}}}, \"polytopes\": [{\"name\": \"a\", \"box\": [2, 2], "
                       "\"material\": \"t\"}], \"doors\": [], \"camera\": {\"polytope\": \"a\", \"position\": [1, 1], "
                       "\"look_at\": [2, 1]}}";
    fs_world *w;
    fs_error e;
    fs_status st = load_text(flat, &w, &e);
    print_error("texture in a 2-manifold", &e);
    CHECK_EQ_INT(st, FS_ERR_VALUE);
    CHECK(strcmp(e.path, "$.materials.t.texture") == 0 && strstr(e.msg, "manifold_dim 3"));
    /* the byte limit is checked before reading (the bounded reader) */
    char path[1024];
    snprintf(path, sizeof path, "%s/checker4.png", g_data);
    int tw, th;
    float *rgb = NULL;
    memset(&e, 0, sizeof e);
    st = fs_image_read_texture(path, 16, 8192, 1 << 22, &tw, &th, &rgb, &e);
    print_error("over the byte limit", &e);
    CHECK_EQ_INT(st, FS_ERR_LIMIT);
    CHECK(rgb == NULL);
}

static bool same_textures(const fs_world *a, const fs_world *b)
{
    bool ok = a->ntextures == b->ntextures && a->ntris == b->ntris;
    for (int i = 0; ok && i < a->ntextures; i++) {
        const fs_texture *p = &a->textures[i], *q = &b->textures[i];
        ok = strcmp(p->path, q->path) == 0 && p->wrap == q->wrap && p->width == q->width && p->height == q->height &&
             p->levels == q->levels && p->ntexels == q->ntexels &&
             memcmp(p->texels, q->texels, 4 * p->ntexels * sizeof *p->texels) == 0;
    }
    for (int i = 0; ok && i < a->nobjects; i++) ok = a->objects[i].has_uv == b->objects[i].has_uv;
    for (int i = 0; ok && i < a->ntris; i++) ok = memcmp(a->tris[i].uv, b->tris[i].uv, sizeof a->tris[i].uv) == 0;
    for (int p = 0; ok && p < a->npolytopes; p++)
        for (int f = 0; ok && f < a->polytopes[p].nfacets; f++) {
            double o1[3], a1[3], b1[3], d1, o2[3], a2[3], b2[3], d2;
            fs_facet_uv_frame(a, p, f, o1, a1, b1, &d1);
            fs_facet_uv_frame(b, p, f, o2, a2, b2, &d2);
            ok = (a->polytopes[p].facets[f].uv_frame > 0) == (b->polytopes[p].facets[f].uv_frame > 0) &&
                 memcmp(o1, o2, sizeof o1) == 0 && memcmp(a1, a2, sizeof a1) == 0 && memcmp(b1, b2, sizeof b1) == 0;
        }
    for (int i = 0; ok && i < a->nmaterials; i++) ok = a->materials[i].texture == b->materials[i].texture;
    return ok;
}

static void test_good(void)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/tex_room.json", g_data);
    fs_world *w = NULL;
    fs_error e;
    fs_status st = fs_level_load(path, &w, &e);
    if (st) print_error("tex_room.json", &e);
    CHECK_EQ_INT(st, FS_OK);
    if (!w) return;
    /* two files, each used by two materials with the same wrap: one texture each */
    CHECK_EQ_INT(w->ntextures, 2);
    int wall = fs_world_find_material(w, "wall"), tiles = fs_world_find_material(w, "tiles");
    int floor_m = fs_world_find_material(w, "floor"), pic = fs_world_find_material(w, "picture");
    CHECK(w->materials[wall].texture > 0 && w->materials[wall].texture == w->materials[tiles].texture);
    CHECK(w->materials[floor_m].texture > 0 && w->materials[floor_m].texture == w->materials[pic].texture);
    const fs_texture *ck = &w->textures[w->materials[wall].texture - 1], *rp = &w->textures[w->materials[pic].texture - 1];
    CHECK(ck->width == 4 && ck->height == 4 && ck->levels == 3 && ck->wrap == FS_TEX_REPEAT);
    CHECK(rp->width == 8 && rp->height == 4 && rp->levels == 4 && rp->wrap == FS_TEX_CLAMP);
    /* texel (0, 0) of the checker is sRGB (200, 40, 40), decoded exactly; level 1 is the 2x2 mean */
    CHECK_NEAR(ck->texels[0], fs_srgb8_to_linear(200), 0);
    CHECK_NEAR(ck->texels[1], fs_srgb8_to_linear(40), 0);
    CHECK_NEAR(ck->texels[4 * ck->level_off[1]], 0.5 * (fs_srgb8_to_linear(200) + fs_srgb8_to_linear(40)), 1e-7);
    /* the ramp: texel (i, j) = sRGB (32 i, 64 j, 128), row 0 the top */
    CHECK_NEAR(rp->texels[4 * (2 * 8 + 3)], fs_srgb8_to_linear(96), 0);
    CHECK_NEAR(rp->texels[4 * (2 * 8 + 3) + 1], fs_srgb8_to_linear(128), 0);
    /* uvs: inline (the picture) and TEXCOORD_0 of quad_uv.gltf (uv = (1 - y, 1 - z) of its own vertices) */
    int picture = -1, quad = -1;
    for (int i = 0; i < w->nobjects; i++) {
        if (strcmp(w->objects[i].name, "picture") == 0) picture = i;
        if (strcmp(w->objects[i].name, "tile quad") == 0) quad = i;
    }
    CHECK(picture >= 0 && quad >= 0);
    if (picture >= 0 && quad >= 0) {
        CHECK(w->objects[picture].has_uv && w->objects[quad].has_uv);
        const fs_tri *t = &w->tris[w->objects[picture].first_tri];
        CHECK(t->uv[0][0] == 1 && t->uv[0][1] == 1 && t->uv[1][0] == 0 && t->uv[2][1] == 0);
        const fs_object *q = &w->objects[quad];
        for (int k = 0; k < q->tri_count; k++)
            for (int c = 0; c < 3; c++) {
                /* the file's vertex (0, y, z) went through rotate_z 90, scale 1.2, translate (3.5, 0.05, 0.5):
                 * x = 3.5 - 1.2 y, z = 0.5 + 1.2 z */
                const double *v = w->tris[q->first_tri + k].v[c], *uv = w->tris[q->first_tri + k].uv[c];
                double y = (3.5 - v[0]) / 1.2, z = (v[2] - 0.5) / 1.2;
                CHECK_NEAR(uv[0], 1 - y, 1e-6);
                CHECK_NEAR(uv[1], 1 - z, 1e-6);
            }
    }
    /* facet frames: the floor's given one (a = u / |u|^2), a wall's default one (first vertex, first edge) */
    double o[3], a[3], b[3], dens;
    fs_facet_uv_frame(w, 0, FS_BOX_NZ, o, a, b, &dens);
    CHECK(o[0] == 0 && a[0] == 0.25 && a[1] == 0 && b[1] == 0.25);
    CHECK_NEAR(dens, 1.0 / 16, 1e-15);
    CHECK(w->polytopes[0].facets[FS_BOX_NY].uv_frame == 0);
    fs_facet_uv_frame(w, 0, FS_BOX_NY, o, a, b, &dens);
    CHECK_NEAR(dens, 1.0, 1e-12);
    CHECK_NEAR(a[0] * a[0] + a[1] * a[1] + a[2] * a[2], 1.0, 1e-12);
    printf("tex_room.json: %d textures (%dx%d %d levels, %dx%d %d levels), facet frames and uvs as written\n",
           w->ntextures, ck->width, ck->height, ck->levels, rp->width, rp->height, rp->levels);

    /* round trips: a string (paths relative to the current folder) and a file (relative to its folder) */
    char *text = NULL;
    CHECK_EQ_INT(fs_level_save_string(w, &text, &e), FS_OK);
    fs_world *back = NULL;
    if (text) {
        st = fs_level_load_string(text, "roundtrip.json", &back, &e);
        if (st) print_error("round trip (string)", &e);
        CHECK_EQ_INT(st, FS_OK);
        CHECK(back && same_textures(w, back));
        CHECK(strstr(text, "\"facet_uv\"") && strstr(text, "\"uvs\"") && strstr(text, "\"wrap\": \"clamp\""));
    }
    fs_world_destroy(back);
    fs_level_free_string(text);
    char out[1200];
    snprintf(out, sizeof out, "%s/tex_room_saved.json", g_out);
    st = fs_level_save(w, out, &e);
    if (st) print_error("save", &e);
    CHECK_EQ_INT(st, FS_OK);
    back = NULL;
    st = fs_level_load(out, &back, &e);
    if (st) print_error("round trip (file)", &e);
    CHECK_EQ_INT(st, FS_OK);
    CHECK(back && same_textures(w, back));
    printf("round trips (string and %s): same textures, frames and uvs\n", out);
    fs_world_destroy(back);
    /* saved outside the textures' content root: the textures are copied beside the level */
    char dir[] = "/tmp/fs_level_texture_XXXXXX";
    CHECK(mkdtemp(dir) != NULL);
    snprintf(out, sizeof out, "%s/away.json", dir);
    st = fs_level_save(w, out, &e);
    if (st) print_error("save outside the root", &e);
    CHECK_EQ_INT(st, FS_OK);
    back = NULL;
    st = fs_level_load(out, &back, &e);
    if (st) print_error("load outside the root", &e);
    CHECK_EQ_INT(st, FS_OK);
    int copies = 0;
    for (int k = 0; back && k < back->ntextures; k++) {
        CHECK(strstr(back->textures[k].path, "/away.texture") != NULL);
        CHECK(back->textures[k].ntexels == w->textures[k].ntexels &&
              memcmp(back->textures[k].texels, w->textures[k].texels, 4 * w->textures[k].ntexels * sizeof(float)) == 0);
        copies++;
    }
    CHECK_EQ_INT(copies, 2);
    printf("saved outside the content root (%s): %d textures copied beside it, same texels\n", out, copies);
    /* a second save reuses identical copies; a different file of that name is not overwritten */
    CHECK_EQ_INT(fs_level_save(w, out, &e), FS_OK);
    char clash[1300];
    snprintf(clash, sizeof clash, "%s/away.texture0.png", dir);
    FILE *f = fopen(clash, "wb");
    if (f) {
        fputs("something else", f);
        fclose(f);
    }
    st = fs_level_save(w, out, &e);
    print_error("save over another file", &e);
    CHECK_EQ_INT(st, FS_ERR_IO);
    fs_world_destroy(back);
    for (int k = 0; k < 2; k++) {
        static const char *const ext[2] = { ".png", ".png" };
        snprintf(clash, sizeof clash, "%s/away.texture%d%s", dir, k, ext[k]);
        remove(clash);
    }
    remove(out);
    CHECK(rmdir(dir) == 0);
    fs_world_destroy(w);
}

int main(int argc, char **argv)
{
    if (argc < 3) {
        fprintf(stderr, "usage: test_level_texture TEX_DATA_DIR OUT_DIR\n");
        return 2;
    }
    g_data = argv[1];
    g_out = argv[2];
    test_good();
    test_bad();
    return TEST_RESULT();
}
