/* test_level.c - the level loader against broken levels (each with its expected status and JSON
 * path or line:column), generated over-the-limit levels, the good levels in tests/level/good and
 * content/levels, and load -> save -> load round trips. Every error message is printed so a reader
 * of the test log can judge that it says what is wrong and where.
 * usage: test_level TESTS_LEVEL_DIR [CONTENT_LEVELS_DIR [LEVEL_FORMAT_MD]] */
#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "fs_level.h"
#include "fs_test.h"

static const char *g_dir;     /* tests/level */
static const char *g_content; /* content/levels, may be missing */
static const char *g_doc;     /* docs/level-format.md, may be NULL */

/* ------------------------------------------------------------------------------------ bad levels */

typedef struct bad_case {
    const char *file; /* under bad/ */
    fs_status status;
    const char *path;     /* expected err.path, "" for none */
    int line, column;     /* expected position; 0 = the error has none / not checked */
    const char *must_say; /* a part of the message that makes it specific (NULL: none checked) */
} bad_case;

static const bad_case bad_cases[] = {
    /* syntax: the position is what jansson reports, pointing at or just after the bad token */
    { "syntax_missing_comma.json", FS_ERR_SYNTAX, "", 4, 13, "invalid JSON" },
    { "trailing_garbage.json", FS_ERR_SYNTAX, "", 8, 1, "end of file expected" },
    { "duplicate_key.json", FS_ERR_SYNTAX, "", 5, 75, "duplicate key" },
    { "number_overflow.json", FS_ERR_SYNTAX, "", 5, 48, "too large for a double" },
    { "nan_literal.json", FS_ERR_SYNTAX, "", 4, 44, "no NaN" },
    { "integer_too_big.json", FS_ERR_SYNTAX, "", 7, 60, "64 bits" },
    { "empty.json", FS_ERR_SYNTAX, "", 1, 1, "empty" },
    /* schema: types, required and unknown keys */
    { "top_level_array.json", FS_ERR_SCHEMA, "$", 1, 1, "expected a level" },
    { "wrong_type_manifold_dim.json", FS_ERR_SCHEMA, "$.manifold_dim", 4, 19, "expected an integer, found the string \"3\"" },
    { "wrong_type_box.json", FS_ERR_SCHEMA, "$.polytopes[0].box", 0, 0, "found the string \"4x4x3\"" },
    { "missing_format.json", FS_ERR_SCHEMA, "$", 1, 1, "missing required key \"format\"" },
    { "missing_polytope_material.json", FS_ERR_SCHEMA, "$.polytopes[1]", 0, 0, "missing required key \"material\"" },
    { "missing_camera.json", FS_ERR_SCHEMA, "$", 1, 1, "missing required key \"camera\"" },
    { "unknown_key_typo.json", FS_ERR_SCHEMA, "$.polytopes[1].materail", 0, 0, "did you mean \"material\"?" },
    { "unknown_top_level_key.json", FS_ERR_SCHEMA, "$.doorz", 0, 0, "did you mean \"doors\"?" },
    { "look_at_and_view.json", FS_ERR_SCHEMA, "$.camera", 0, 0, "not both" },
    { "pose_without_embedding_dim.json", FS_ERR_SCHEMA, "$", 1, 1, "\"embedding_dim\"" },
    /* values */
    { "manifold_dim_4.json", FS_ERR_VALUE, "$.manifold_dim", 0, 0, "must be 2 or 3, found 4" },
    { "unsupported_format.json", FS_ERR_VALUE, "$.format", 0, 0, "foldspace-level/2" },
    { "not_a_level.json", FS_ERR_VALUE, "$.format", 2, 13, "is this a level file?" },
    { "zero_size_box.json", FS_ERR_VALUE, "$.polytopes[1].box[1]", 0, 0, "size along y is 0" },
    { "nan_as_string.json", FS_ERR_VALUE, "$.polytopes[0].objects[0].radius", 0, 0, "JSON has no NaN" },
    { "diffuse_out_of_range.json", FS_ERR_VALUE, "$.materials.red.diffuse[0]", 0, 0, "in [0, 1], found 1.5" },
    { "facet_out_of_range.json", FS_ERR_VALUE, "$.doors[0].a.facet", 0, 0, "facet 7 is out of range" },
    { "facet_bad_name.json", FS_ERR_VALUE, "$.doors[0].a.facet", 0, 0, "unknown facet name \"+w\"" },
    { "facet_vertex_out_of_range.json", FS_ERR_VALUE, "$.polytopes[1].facets[3][3]", 0, 0, "vertex index 8" },
    { "map_not_bijection.json", FS_ERR_VALUE, "$.doors[0].map[2]", 0, 0, "not a bijection" },
    { "map_out_of_range.json", FS_ERR_VALUE, "$.doors[0].map[3]", 0, 0, "map entry 4 is out of range" },
    { "point_wrong_arity.json", FS_ERR_VALUE, "$.camera.position", 0, 0, "expected 3 coordinates" },
    { "mesh_in_2d.json", FS_ERR_VALUE, "$.polytopes[0].objects[0].type", 0, 0, "manifold_dim 3" },
    { "unknown_object_type.json", FS_ERR_VALUE, "$.polytopes[0].objects[0].type", 0, 0, "did you mean \"sphere\"?" },
    { "mesh_index_out_of_range.json", FS_ERR_VALUE, "$.polytopes[0].objects[1].triangles[1][2]", 0, 0, "vertex index 3" },
    { "mesh_file_missing.json", FS_ERR_IO, "$.polytopes[0].objects[1].file", 0, 0, "no_such_mesh.glb" },
    { "sky_file_missing.json", FS_ERR_IO, "$.polytopes[0].sky.file", 0, 0, "no_such_sky.exr" },
    { "sky_unknown_key.json", FS_ERR_SCHEMA, "$.polytopes[0].sky.intensty", 0, 0, "did you mean \"intensity\"?" },
    { "sky_open_twice.json", FS_ERR_VALUE, "$.polytopes[0].sky.open[2]", 0, 0, "listed twice" },
    { "mesh_file_and_vertices.json", FS_ERR_SCHEMA, "$.polytopes[0].objects[1]", 0, 0, "found both" },
    { "mesh_file_outside_room.json", FS_ERR_GEOMETRY, "$.polytopes[0].objects[1].file", 0, 0, "vertex of the mesh file" },
    { "duplicate_polytope_name.json", FS_ERR_VALUE, "$.polytopes[1].name", 0, 0, "duplicate polytope name" },
    { "pose_missing_on_one.json", FS_ERR_VALUE, "$.polytopes[1]", 0, 0, "has no pose" },
    { "fov_out_of_range.json", FS_ERR_VALUE, "$.camera.fov", 0, 0, "(0, 179)" },
    /* limits */
    { "embedding_dim_over_max.json", FS_ERR_LIMIT, "$.embedding_dim", 0, 0, "FS_NMAX (8)" },
    /* names */
    { "unknown_polytope_in_door.json", FS_ERR_REFERENCE, "$.doors[0].b.polytope", 0, 0, "did you mean \"blue\"?" },
    { "unknown_material.json", FS_ERR_REFERENCE, "$.polytopes[1].material", 0, 0, "did you mean \"blue\"?" },
    /* geometry: from the loader's own checks and from the world's builders (path of the element) */
    { "patches_not_congruent.json", FS_ERR_GEOMETRY, "$.doors[0]", 0, 0, "apart" },
    { "door_reversed_winding.json", FS_ERR_GEOMETRY, "$.doors[0]", 0, 0, "reverses orientation" },
    { "patch_vertex_counts_differ.json", FS_ERR_GEOMETRY, "$.doors[0]", 0, 0, "cannot be congruent" },
    { "patch_off_facet.json", FS_ERR_GEOMETRY, "$.doors[0]", 0, 0, "off the plane" },
    { "patch_outside_facet.json", FS_ERR_GEOMETRY, "$.doors[0]", 0, 0, "outside facet" },
    { "patch_not_convex.json", FS_ERR_GEOMETRY, "$.doors[0]", 0, 0, "not convex" },
    { "polytope_not_convex.json", FS_ERR_GEOMETRY, "$.polytopes[1]", 0, 0, "not convex" },
    { "sphere_outside_room.json", FS_ERR_GEOMETRY, "$.polytopes[0].objects[0]", 0, 0, "outside polytope \"red\"" },
    { "box_object_outside_room.json", FS_ERR_GEOMETRY, "$.polytopes[0].objects[1]", 0, 0, "box object \"crate\"" },
    { "light_outside_room.json", FS_ERR_GEOMETRY, "$.polytopes[0].lights[0].position", 0, 0, "outside polytope" },
    { "camera_outside_room.json", FS_ERR_GEOMETRY, "$.camera.position", 0, 0, "outside polytope \"red\"" },
    { "pose_not_orthonormal.json", FS_ERR_GEOMETRY, "$.polytopes[1].pose.tangents", 0, 0, "not orthonormal" },
    { "poses_disagree_with_doors.json", FS_ERR_GEOMETRY, "", 0, 0, "poses disagree" },
};

static void print_error(const char *label, const fs_error *e)
{
    char line[1600];
    fs_error_format(e, line, sizeof line);
    printf("  %-34s [%s] %s\n", label, fs_status_name(e->status), line);
}

static void test_bad_files(void)
{
    printf("broken levels (%zu):\n", sizeof bad_cases / sizeof bad_cases[0]);
    for (size_t i = 0; i < sizeof bad_cases / sizeof bad_cases[0]; i++) {
        const bad_case *bc = &bad_cases[i];
        char path[1024];
        snprintf(path, sizeof path, "%s/bad/%s", g_dir, bc->file);
        fs_world *w = (fs_world *)1; /* must come back NULL */
        fs_error e;
        fs_status st = fs_level_load(path, &w, &e);
        print_error(bc->file, &e);
        int before = fs_test_failures;
        CHECK(w == NULL);
        CHECK_EQ_INT(st, bc->status);
        CHECK_EQ_INT(e.status, bc->status);
        CHECK(e.msg[0] != '\0');
        CHECK(strcmp(e.file, path) == 0);
        if (bc->path) CHECK(strcmp(e.path, bc->path) == 0);
        if (bc->line) {
            CHECK_EQ_INT(e.line, bc->line);
            CHECK_EQ_INT(e.column, bc->column);
        }
        if (bc->must_say) CHECK(strstr(e.msg, bc->must_say) != NULL);
        if (fs_test_failures != before)
            fprintf(stderr, "  ^ case %s: expected %s at \"%s\" %d:%d saying \"%s\"; got %s at \"%s\" %d:%d\n", bc->file,
                    fs_status_name(bc->status), bc->path ? bc->path : "?", bc->line, bc->column,
                    bc->must_say ? bc->must_say : "", fs_status_name(st), e.path, e.line, e.column);
        fs_world_destroy(w);
    }
}

/* Every bad file in bad/ is in the table: a new file without an expectation is a mistake. */
static void test_bad_table_complete(void)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/bad", g_dir);
    DIR *d = opendir(path);
    CHECK(d != NULL);
    if (!d) return;
    struct dirent *de;
    int files = 0;
    while ((de = readdir(d))) {
        size_t l = strlen(de->d_name);
        if (l < 5 || strcmp(de->d_name + l - 5, ".json") != 0) continue;
        files++;
        bool found = false;
        for (size_t i = 0; i < sizeof bad_cases / sizeof bad_cases[0]; i++)
            found |= strcmp(bad_cases[i].file, de->d_name) == 0;
        if (!found) fprintf(stderr, "bad/%s has no entry in bad_cases\n", de->d_name);
        CHECK(found);
    }
    closedir(d);
    CHECK_EQ_INT(files, (long long)(sizeof bad_cases / sizeof bad_cases[0]));
}

static void test_missing_file(void)
{
    fs_world *w = (fs_world *)1;
    fs_error e;
    char path[1024];
    snprintf(path, sizeof path, "%s/bad/does_not_exist.json", g_dir);
    fs_status st = fs_level_load(path, &w, &e);
    print_error("(a file that does not exist)", &e);
    CHECK(w == NULL);
    CHECK_EQ_INT(st, FS_ERR_IO);
    CHECK(strcmp(e.file, path) == 0);
    CHECK(strstr(e.msg, "No such file") != NULL);
    /* a directory is not a level either */
    snprintf(path, sizeof path, "%s/bad", g_dir);
    st = fs_level_load(path, &w, &e);
    print_error("(a directory)", &e);
    CHECK(st == FS_ERR_IO && w == NULL);
}

/* ------------------------------------------------------------------------ generated big levels */

typedef struct sbuf {
    char *s;
    size_t len, cap;
} sbuf;
static void sb_add(sbuf *b, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
#include <stdarg.h>
static void sb_add(sbuf *b, const char *fmt, ...)
{
    for (;;) {
        va_list ap;
        va_start(ap, fmt);
        int k = vsnprintf(b->s ? b->s + b->len : NULL, b->s ? b->cap - b->len : 0, fmt, ap);
        va_end(ap);
        if (b->s && b->len + (size_t)k < b->cap) {
            b->len += (size_t)k;
            return;
        }
        b->cap = b->cap ? 2 * b->cap + (size_t)k : 1 << 16;
        b->s = realloc(b->s, b->cap);
        if (!b->s) {
            fprintf(stderr, "out of memory\n");
            exit(1);
        }
    }
}

static const char *const level_head =
    "{\"format\": \"foldspace-level/1\", \"manifold_dim\": 3,\n"
    " \"materials\": {\"m\": {\"diffuse\": [0.5, 0.5, 0.5]}},\n"
    " \"camera\": {\"polytope\": \"p0\", \"position\": [0.5, 0.5, 0.5], \"view\": [1, 0, 0]},\n";

static void expect_load_error(const char *label, const char *text, fs_status want, const char *want_path,
                              const char *must_say)
{
    fs_world *w = (fs_world *)1;
    fs_error e;
    fs_status st = fs_level_load_string(text, label, &w, &e);
    print_error(label, &e);
    CHECK(w == NULL);
    CHECK_EQ_INT(st, want);
    CHECK(strcmp(e.path, want_path) == 0);
    if (must_say) CHECK(strstr(e.msg, must_say) != NULL);
    if (strcmp(e.path, want_path) != 0) fprintf(stderr, "  ^ path \"%s\", expected \"%s\"\n", e.path, want_path);
}

static void test_limits(void)
{
    printf("generated levels over the limits:\n");
    sbuf b = { 0 };
    /* FS_MAX_POLYTOPES + 1 boxes */
    sb_add(&b, "%s \"polytopes\": [", level_head);
    for (int i = 0; i <= FS_MAX_POLYTOPES; i++)
        sb_add(&b, "%s{\"name\": \"p%d\", \"box\": [1, 1, 1], \"material\": \"m\"}", i ? ",\n" : "", i);
    sb_add(&b, "]}\n");
    expect_load_error("(FS_MAX_POLYTOPES + 1 polytopes)", b.s, FS_ERR_LIMIT, "$.polytopes", "FS_MAX_POLYTOPES");
    /* exactly FS_MAX_POLYTOPES is fine */
    b.len = 0;
    sb_add(&b, "%s \"polytopes\": [", level_head);
    for (int i = 0; i < FS_MAX_POLYTOPES; i++)
        sb_add(&b, "%s{\"name\": \"p%d\", \"box\": [1, 1, 1], \"material\": \"m\"}", i ? ",\n" : "", i);
    sb_add(&b, "]}\n");
    fs_world *w = NULL;
    fs_error e;
    CHECK_EQ_INT(fs_level_load_string(b.s, "(FS_MAX_POLYTOPES polytopes)", &w, &e), FS_OK);
    if (w) CHECK_EQ_INT(w->npolytopes, FS_MAX_POLYTOPES);
    fs_world_destroy(w);

    /* FS_MAX_TRIANGLES + 1 real triangles in two meshes: the second mesh crosses the limit */
    b.len = 0;
    sb_add(&b, "%s \"polytopes\": [{\"name\": \"p0\", \"box\": [4, 4, 4], \"material\": \"m\", \"objects\": [\n", level_head);
    for (int mesh = 0; mesh < 2; mesh++) {
        int nt = mesh == 0 ? FS_MAX_TRIANGLES / 2 : FS_MAX_TRIANGLES / 2 + 1;
        sb_add(&b, "%s{\"type\": \"mesh\", \"material\": \"m\", \"vertices\": [[1, 1, 1], [2, 1, 1], [1, 2, 1]], "
                   "\"triangles\": [",
               mesh ? ",\n" : "");
        for (int t = 0; t < nt; t++) sb_add(&b, t ? ",[0,1,2]" : "[0,1,2]");
        sb_add(&b, "]}");
    }
    sb_add(&b, "]}]}\n");
    expect_load_error("(FS_MAX_TRIANGLES + 1 triangles)", b.s, FS_ERR_LIMIT, "$.polytopes[0].objects[1].triangles",
                      "FS_MAX_TRIANGLES");

    /* FS_MAX_LIGHTS + 1 lights in one polytope */
    b.len = 0;
    sb_add(&b, "%s \"polytopes\": [{\"name\": \"p0\", \"box\": [4, 4, 4], \"material\": \"m\", \"lights\": [", level_head);
    for (int i = 0; i <= FS_MAX_LIGHTS; i++) sb_add(&b, "%s{\"position\": [1, 1, 1]}", i ? "," : "");
    sb_add(&b, "]}]}\n");
    expect_load_error("(FS_MAX_LIGHTS + 1 lights)", b.s, FS_ERR_LIMIT, "$.polytopes[0].lights", "FS_MAX_LIGHTS");

    /* more objects in one polytope than a pixel id can name */
    b.len = 0;
    sb_add(&b, "%s \"polytopes\": [{\"name\": \"p0\", \"box\": [4, 4, 4], \"material\": \"m\", \"objects\": [", level_head);
    for (int i = 0; i <= (int)FS_ID_FACET_BASE; i++)
        sb_add(&b, "%s{\"type\": \"sphere\", \"center\": [2, 2, 2], \"radius\": 0.1, \"material\": \"m\"}", i ? "," : "");
    sb_add(&b, "]}]}\n");
    expect_load_error("(too many objects in a polytope)", b.s, FS_ERR_LIMIT, "$.polytopes[0].objects",
                      "FS_ID_FACET_BASE");

    /* a polytope with more vertices than FS_MAX_POLY_VERTS */
    b.len = 0;
    sb_add(&b, "%s \"polytopes\": [{\"name\": \"p0\", \"material\": \"m\", \"facets\": [[0, 1, 2]], \"vertices\": [",
           level_head);
    for (int i = 0; i <= FS_MAX_POLY_VERTS; i++) sb_add(&b, "%s[%d, 0, 0]", i ? "," : "", i);
    sb_add(&b, "]}]}\n");
    expect_load_error("(FS_MAX_POLY_VERTS + 1 vertices)", b.s, FS_ERR_LIMIT, "$.polytopes[0].vertices",
                      "FS_MAX_POLY_VERTS");
    free(b.s);
}

/* Positions of semantic errors: the path is found in the text and reported as line:column. */
static void test_positions(void)
{
    const char *text =
        "{\n"
        "  \"format\": \"foldspace-level/1\",\n"
        "  \"manifold_dim\": 3,\n"
        "  \"materials\": {\"m\": {\"diffuse\": [0.5, 0.5, 0.5]}},\n"
        "  \"polytopes\": [\n"
        "    {\"name\": \"a\", \"box\": [1, 1, 1], \"material\": \"m\"},\n"
        "    {\"name\": \"b\", \"box\": [1, -2, 1], \"material\": \"m\"}\n"
        "  ],\n"
        "  \"camera\": {\"polytope\": \"a\", \"position\": [0.5, 0.5, 0.5], \"view\": [1, 0, 0]}\n"
        "}\n";
    fs_world *w = NULL;
    fs_error e;
    CHECK_EQ_INT(fs_level_load_string(text, "positions", &w, &e), FS_ERR_VALUE);
    print_error("(position of a semantic error)", &e);
    CHECK(strcmp(e.path, "$.polytopes[1].box[1]") == 0);
    CHECK_EQ_INT(e.line, 7);
    CHECK_EQ_INT(e.column, 30);
    CHECK(w == NULL);
    /* NULL arguments are errors, not crashes */
    CHECK_EQ_INT(fs_level_load_string(NULL, NULL, &w, &e), FS_ERR_INTERNAL);
    CHECK_EQ_INT(fs_level_load_string(text, NULL, NULL, &e), FS_ERR_INTERNAL);
    CHECK_EQ_INT(fs_level_load_string("{", NULL, &w, NULL), FS_ERR_SYNTAX); /* err may be NULL */
    CHECK(w == NULL);
}

/* ------------------------------------------------------------------------------- good levels */

static bool near(double a, double b, double tol) { return fabs(a - b) <= tol; }

/* Same world up to the derived quantities' rounding (tol); every stored input must be exact. */
static bool same_world(const fs_world *a, const fs_world *b)
{
    int before = fs_test_failures;
    CHECK_EQ_INT(a->m, b->m);
    CHECK_EQ_INT(a->n, b->n);
    CHECK_EQ_INT(a->has_poses, b->has_poses);
    CHECK(strcmp(a->name, b->name) == 0);
    CHECK_EQ_INT(a->nmaterials, b->nmaterials);
    CHECK_EQ_INT(a->npolytopes, b->npolytopes);
    CHECK_EQ_INT(a->ndoors, b->ndoors);
    CHECK_EQ_INT(a->nobjects, b->nobjects);
    CHECK_EQ_INT(a->ntris, b->ntris);
    CHECK_EQ_INT(a->nlights, b->nlights);
    if (fs_test_failures != before) return false;
    for (int i = 0; i < a->nmaterials; i++) CHECK(memcmp(&a->materials[i], &b->materials[i], sizeof a->materials[i]) == 0);
    for (int i = 0; i < a->npolytopes; i++) {
        const fs_polytope *p = &a->polytopes[i], *q = &b->polytopes[i];
        CHECK(strcmp(p->name, q->name) == 0);
        CHECK_EQ_INT(p->is_box, q->is_box);
        CHECK(memcmp(p->box_size, q->box_size, sizeof p->box_size) == 0);
        CHECK_EQ_INT(p->nverts, q->nverts);
        CHECK(memcmp(p->verts, q->verts, sizeof p->verts[0] * (size_t)p->nverts) == 0);
        CHECK_EQ_INT(p->nfacets, q->nfacets);
        for (int f = 0; f < p->nfacets && f < q->nfacets; f++) {
            CHECK_EQ_INT(p->facets[f].nverts, q->facets[f].nverts);
            CHECK(memcmp(p->facets[f].verts, q->facets[f].verts, sizeof(int) * (size_t)p->facets[f].nverts) == 0);
            CHECK_EQ_INT(p->facets[f].material, q->facets[f].material);
            CHECK_EQ_INT(p->facets[f].door_count, q->facets[f].door_count);
        }
        CHECK_EQ_INT(p->pose.valid, q->pose.valid);
        if (p->pose.valid) {
            CHECK(memcmp(&p->pose.origin, &q->pose.origin, sizeof p->pose.origin) == 0);
            for (int r = 0; r < a->n; r++)
                for (int c = 0; c < a->n; c++) CHECK(p->pose.frame.m[r][c] == q->pose.frame.m[r][c]);
        }
        CHECK_EQ_INT(p->object_count, q->object_count);
        CHECK_EQ_INT(p->light_count, q->light_count);
    }
    for (int i = 0; i < a->nobjects; i++) {
        const fs_object *o = &a->objects[i], *r = &b->objects[i];
        CHECK(strcmp(o->name, r->name) == 0);
        CHECK_EQ_INT(o->kind, r->kind);
        CHECK_EQ_INT(o->polytope, r->polytope);
        CHECK_EQ_INT(o->material, r->material);
        CHECK(memcmp(o->bmin, r->bmin, sizeof o->bmin) == 0 && memcmp(o->bmax, r->bmax, sizeof o->bmax) == 0);
        CHECK(memcmp(o->center, r->center, sizeof o->center) == 0 && o->radius == r->radius);
        CHECK_EQ_INT(o->tri_count, r->tri_count);
    }
    for (int i = 0; i < a->ntris; i++) CHECK(memcmp(&a->tris[i], &b->tris[i], sizeof a->tris[i]) == 0);
    for (int i = 0; i < a->nlights; i++) CHECK(memcmp(&a->lights[i], &b->lights[i], sizeof a->lights[i]) == 0);
    /* Doors: the same directed doors, in any order within a facet. */
    for (int i = 0; i < a->ndoors; i++) {
        const fs_door *d = &a->doors[i];
        bool found = false;
        for (int j = 0; j < b->ndoors && !found; j++) {
            const fs_door *e = &b->doors[j];
            if (e->from != d->from || e->facet != d->facet || e->to != d->to || e->to_facet != d->to_facet ||
                e->npatch != d->npatch || memcmp(e->patch, d->patch, sizeof d->patch[0] * (size_t)d->npatch) != 0)
                continue;
            bool xf = true;
            for (int r = 0; r < 4; r++)
                for (int c = 0; c < 4; c++) xf &= near(e->xform[r][c], d->xform[r][c], 1e-12);
            const fs_door *dt = &a->doors[d->twin], *et = &b->doors[e->twin];
            found = xf && dt->from == et->from && dt->facet == et->facet;
        }
        if (!found) fprintf(stderr, "door %d (%d:%d -> %d:%d) has no equal in the reloaded world\n", i, d->from,
                            d->facet, d->to, d->to_facet);
        CHECK(found);
    }
    const fs_camera *ca = &a->camera, *cb = &b->camera;
    CHECK_EQ_INT(ca->polytope, cb->polytope);
    CHECK(memcmp(ca->pos, cb->pos, sizeof ca->pos) == 0);
    for (int k = 0; k < 3; k++) {
        CHECK_NEAR(ca->view[k], cb->view[k], 1e-15);
        CHECK_NEAR(ca->up[k], cb->up[k], 1e-15);
    }
    CHECK(ca->fov_deg == cb->fov_deg);
    CHECK(memcmp(&a->render, &b->render, sizeof a->render) == 0);
    return fs_test_failures == before;
}

static bool same_text_but_camera(const char *a, const char *b)
{
    const char *ca = strstr(a, "\n  \"camera\": "), *cb = strstr(b, "\n  \"camera\": ");
    if (!ca || !cb) return strcmp(a, b) == 0;
    if (ca - a != cb - b || memcmp(a, b, (size_t)(ca - a)) != 0) return false;
    const char *ea = strchr(ca + 1, '\n'), *eb = strchr(cb + 1, '\n');
    return ea && eb && strcmp(ea, eb) == 0;
}

static void round_trip(const char *label, const fs_world *w)
{
    char *text = NULL;
    fs_error e;
    CHECK_EQ_INT(fs_level_save_string(w, &text, &e), FS_OK);
    if (!text) {
        print_error(label, &e);
        return;
    }
    fs_world *back = NULL;
    fs_status st = fs_level_load_string(text, label, &back, &e);
    if (st) print_error(label, &e);
    CHECK_EQ_INT(st, FS_OK);
    if (back && !same_world(w, back)) fprintf(stderr, "round trip of %s changed the world\n", label);
    /* and the text is stable: saving the reloaded world writes the same bytes, except the camera
     * line, whose vectors fs_world_finalize re-orthonormalizes (last-bit changes). */
    char *again = NULL;
    if (back) {
        CHECK_EQ_INT(fs_level_save_string(back, &again, &e), FS_OK);
        CHECK(again && same_text_but_camera(again, text));
    }
    fs_level_free_string(again);
    fs_level_free_string(text);
    fs_world_destroy(back);
}

static void load_ok(const char *path, const char *label)
{
    fs_world *w = NULL;
    fs_error e;
    fs_status st = fs_level_load(path, &w, &e);
    if (st) print_error(label, &e);
    CHECK_EQ_INT(st, FS_OK);
    if (!w) return;
    char sum[256];
    fs_level_summary(w, sum, sizeof sum);
    printf("  %-34s ok (%s)\n", label, sum);
    CHECK(w->finalized);
    round_trip(label, w);
    fs_world_destroy(w);
}

/* content/levels also holds other foldspace files (game scripts, "foldspace-game/1"); a level is a
 * file that says it is one. */
static bool is_level_file(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f) return true; /* let the loader report it */
    char head[4096];
    size_t n = fread(head, 1, sizeof head - 1, f);
    fclose(f);
    head[n] = '\0';
    return strstr(head, "\"foldspace-level/") != NULL || strstr(head, "\"foldspace-") == NULL;
}

static int load_dir(const char *dir, bool required)
{
    DIR *d = opendir(dir);
    if (!d) {
        if (required) {
            fprintf(stderr, "cannot open %s: %s\n", dir, strerror(errno));
            CHECK(d != NULL);
        } else printf("  (no %s: skipped)\n", dir);
        return 0;
    }
    char names[128][256];
    int n = 0;
    struct dirent *de;
    while ((de = readdir(d)) && n < 128) {
        size_t l = strlen(de->d_name);
        if (l > 5 && strcmp(de->d_name + l - 5, ".json") == 0) snprintf(names[n++], sizeof names[0], "%s", de->d_name);
    }
    closedir(d);
    qsort(names, (size_t)n, sizeof names[0], (int (*)(const void *, const void *))strcmp);
    for (int i = 0; i < n; i++) {
        size_t len = strlen(dir) + strlen(names[i]) + 2;
        char *path = malloc(len);
        if (!path) return n;
        snprintf(path, len, "%s/%s", dir, names[i]);
        if (is_level_file(path)) load_ok(path, names[i]);
        else printf("  %-34s (not a level file: skipped)\n", names[i]);
        free(path);
    }
    return n;
}

static void test_good_levels(void)
{
    char dir[1024];
    printf("good levels (tests/level/good):\n");
    snprintf(dir, sizeof dir, "%s/good", g_dir);
    CHECK(load_dir(dir, true) >= 4);
}

static void test_content_levels(void)
{
    printf("content levels:\n");
    if (!g_content) {
        printf("  (no content directory given: skipped)\n");
        return;
    }
    load_dir(g_content, false);
}

/* What the loader made of the level that uses every key: the values, not only "it loads". */
static void test_all_features(void)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/good/all_features_3d.json", g_dir);
    fs_world *w = NULL;
    fs_error e;
    CHECK_EQ_INT(fs_level_load(path, &w, &e), FS_OK);
    if (!w) {
        print_error("all_features_3d.json", &e);
        return;
    }
    CHECK_EQ_INT(w->m, 3);
    CHECK_EQ_INT(w->n, 0);
    CHECK(!w->has_poses);
    CHECK_EQ_INT(w->nmaterials, 4);
    CHECK_EQ_INT(w->npolytopes, 2);
    CHECK_EQ_INT(w->ndoors, 4);
    CHECK_EQ_INT(w->nobjects, 3);
    CHECK_EQ_INT(w->ntris, 4);
    CHECK_EQ_INT(w->nlights, 3);
    int hall = fs_world_find_polytope(w, "hall"), wedge = fs_world_find_polytope(w, "wedge");
    int wall = fs_world_find_material(w, "wall"), floor_m = fs_world_find_material(w, "floor"),
        glass = fs_world_find_material(w, "glass");
    CHECK(hall == 0 && wedge == 1 && wall >= 0 && floor_m >= 0 && glass >= 0);
    if (hall < 0 || wedge < 0 || wall < 0 || floor_m < 0 || glass < 0) {
        fs_world_destroy(w);
        return;
    }
    const fs_polytope *h = &w->polytopes[hall];
    CHECK(h->is_box);
    CHECK_EQ_INT(h->facets[FS_BOX_NZ].material, floor_m);
    CHECK_EQ_INT(h->facets[FS_BOX_PZ].material, wall);
    CHECK_EQ_INT(h->facets[FS_BOX_PX].material, wall);
    CHECK_EQ_INT(w->polytopes[wedge].facets[0].material, floor_m);
    CHECK_EQ_INT(w->polytopes[wedge].nfacets, 5);
    const fs_material *g = &w->materials[glass];
    CHECK_NEAR(g->ior, 1.45, 1e-6);
    CHECK_NEAR(g->transparency, 0.8, 1e-6);
    CHECK_NEAR(g->reflectivity, 0.1, 1e-6);
    CHECK_NEAR(g->emission[2], 0.1, 1e-6);
    CHECK_NEAR(g->shininess, 128, 0);
    const fs_material *wl = &w->materials[wall];
    CHECK_NEAR(wl->shininess, 16, 0); /* default */
    CHECK_NEAR(wl->ior, 1.5, 0);      /* default */
    CHECK_NEAR(wl->checker_scale, 0, 0);
    CHECK_NEAR(w->materials[floor_m].checker_scale, 0.5, 0);
    /* mesh: translate [2,1,0.5], scale 0.5 applied to vertex (0,0,1) of triangle 1 */
    const fs_tri *t1 = &w->tris[1];
    CHECK_NEAR(t1->v[2][0], 2.0, 0);
    CHECK_NEAR(t1->v[2][1], 1.0, 0);
    CHECK_NEAR(t1->v[2][2], 1.0, 0);
    /* the map [1,2,3,0] with the wedge facet listed [3,0,2,5] is the translation by -4 along x */
    int d = h->facets[FS_BOX_PX].first_door;
    CHECK_EQ_INT(h->facets[FS_BOX_PX].door_count, 1);
    double x[3] = { 4, 1, 2 }, y[3];
    fs_door_map_point(&w->doors[d], x, y);
    CHECK_NEAR(y[0], 0, 1e-12);
    CHECK_NEAR(y[1], 1, 1e-12);
    CHECK_NEAR(y[2], 2, 1e-12);
    CHECK_EQ_INT(w->doors[d].to, wedge);
    CHECK_EQ_INT(w->doors[d].to_facet, 2);
    /* camera, render */
    CHECK_EQ_INT(w->camera.polytope, hall);
    CHECK_NEAR(w->camera.view[0], 1, 0);
    CHECK_NEAR(w->camera.fov_deg, 60, 0);
    CHECK_EQ_INT(w->render.max_crossings, 16);
    CHECK_NEAR(w->render.max_distance, 100, 0);
    CHECK_NEAR(w->render.ambient[1], 0.1, 1e-7);
    CHECK_NEAR(w->render.background[0], 0, 0);
    fs_world_destroy(w);

    /* defaults of render settings */
    snprintf(path, sizeof path, "%s/good/two_rooms.json", g_dir);
    CHECK_EQ_INT(fs_level_load(path, &w, &e), FS_OK);
    if (w) {
        CHECK_EQ_INT(w->render.max_crossings, 32);
        CHECK_NEAR(w->render.max_distance, 200, 0);
        CHECK_NEAR(w->render.background[2], 0.05, 1e-7);
        CHECK_NEAR(w->render.ambient[0], 0.08, 1e-7);
        CHECK_NEAR(w->camera.fov_deg, 70, 0);
        CHECK_NEAR(w->lights[0].intensity, 1.0, 0);
        CHECK_NEAR(w->lights[0].falloff, 0.05, 1e-7);
        CHECK_NEAR(w->lights[0].color[1], 1.0, 0);
    }
    fs_world_destroy(w);
}

/* fs_level_save: a file that loads back to the same world, no temporary left behind, and errors
 * for what cannot be saved. */
static void test_save_file(void)
{
    char src[1024], dir[] = "/tmp/fs_level_test_XXXXXX", dst[1200];
    snprintf(src, sizeof src, "%s/good/two_rooms_4d.json", g_dir);
    fs_world *w = NULL, *back = NULL;
    fs_error e;
    CHECK_EQ_INT(fs_level_load(src, &w, &e), FS_OK);
    if (!w) return;
    CHECK(mkdtemp(dir) != NULL);
    snprintf(dst, sizeof dst, "%s/saved.json", dir);
    CHECK_EQ_INT(fs_level_save(w, dst, &e), FS_OK);
    CHECK_EQ_INT(fs_level_save(w, dst, &e), FS_OK); /* over an existing file */
    CHECK_EQ_INT(fs_level_load(dst, &back, &e), FS_OK);
    if (back) CHECK(same_world(w, back));
    CHECK(back && back->has_poses && back->n == 4);
    fs_world_destroy(back);
    int entries = 0;
    DIR *d = opendir(dir);
    struct dirent *de;
    while (d && (de = readdir(d)))
        if (de->d_name[0] != '.') entries++;
    if (d) closedir(d);
    CHECK_EQ_INT(entries, 1); /* only saved.json: no temporary file left */
    struct stat sbuf_;
    CHECK(stat(dst, &sbuf_) == 0 && (sbuf_.st_mode & 0777) == 0644);

    /* a folder that does not exist */
    char bad[1300];
    snprintf(bad, sizeof bad, "%s/no/such/dir/level.json", dir);
    CHECK_EQ_INT(fs_level_save(w, bad, &e), FS_ERR_IO);
    print_error("(save into a missing folder)", &e);

    /* a world that cannot be a level: poses on only some polytopes */
    w->polytopes[1].pose.valid = false;
    CHECK_EQ_INT(fs_level_save(w, dst, &e), FS_ERR_VALUE);
    print_error("(save with partial poses)", &e);
    w->polytopes[1].pose.valid = true;
    /* a NaN where JSON cannot hold one */
    double keep = w->camera.pos[0];
    w->camera.pos[0] = NAN;
    CHECK_EQ_INT(fs_level_save(w, dst, &e), FS_ERR_VALUE);
    print_error("(save a NaN)", &e);
    w->camera.pos[0] = keep;
    /* a world the loader would reject: the save refuses and leaves the old file alone */
    w->camera.pos[0] = -5;
    CHECK_EQ_INT(fs_level_save(w, dst, &e), FS_ERR_GEOMETRY);
    print_error("(save a camera outside its room)", &e);
    w->camera.pos[0] = keep;
    CHECK_EQ_INT(fs_level_load(dst, &back, &e), FS_OK);
    fs_world_destroy(back);

    unlink(dst);
    rmdir(dir);
    fs_world_destroy(w);
}

/* A world built in code (an unnamed material, numbers with long expansions) saves to a level that loads back. */
static void test_save_built_world(void)
{
    fs_world *w = fs_world_create(3);
    fs_error e;
    fs_material mat;
    memset(&mat, 0, sizeof mat);
    mat.diffuse[0] = 0.1f + 0.2f; /* 0.3 in float: its shortest text is not the double 0.3 */
    mat.ior = 1.5f;
    int mi = -1, p = -1;
    CHECK_EQ_INT(fs_world_add_material(w, &mat, &mi, &e), FS_OK);
    double size[3] = { 1.0 / 3.0, 2.0, 0.1 + 0.2 };
    CHECK_EQ_INT(fs_world_add_box(w, "room", size, mi, &p, &e), FS_OK);
    w->camera.polytope = p;
    w->camera.pos[0] = 0.1;
    w->camera.pos[1] = 1;
    w->camera.pos[2] = 0.15;
    w->camera.view[0] = 1;
    w->camera.view[1] = 0;
    w->camera.view[2] = 0;
    w->camera.up[0] = 0;
    w->camera.up[1] = 0;
    w->camera.up[2] = 1;
    CHECK_EQ_INT(fs_world_finalize(w, &e), FS_OK);
    char *text = NULL;
    CHECK_EQ_INT(fs_level_save_string(w, &text, &e), FS_OK);
    fs_world *back = NULL;
    if (text) {
        fs_status st = fs_level_load_string(text, "(built world)", &back, &e);
        if (st) {
            print_error("(built world)", &e);
            printf("%s\n", text);
        }
        CHECK_EQ_INT(st, FS_OK);
    }
    if (back) {
        CHECK(back->polytopes[0].box_size[0] == 1.0 / 3.0);
        CHECK(back->polytopes[0].box_size[2] == 0.1 + 0.2);
        CHECK(back->materials[0].diffuse[0] == mat.diffuse[0]);
        CHECK(strcmp(back->materials[0].name, "material0") == 0);
    }
    fs_level_free_string(text);
    fs_world_destroy(back);
    fs_world_destroy(w);
}

/* The full example in docs/level-format.md is a level the loader accepts (and round-trips). */
static void test_doc_example(void)
{
    printf("docs example:\n");
    if (!g_doc) {
        printf("  (no docs path given: skipped)\n");
        return;
    }
    FILE *f = fopen(g_doc, "rb");
    CHECK(f != NULL);
    if (!f) return;
    static char md[1 << 18];
    size_t n = fread(md, 1, sizeof md - 1, f);
    fclose(f);
    md[n] = '\0';
    int found = 0;
    for (char *p = md; (p = strstr(p, "```json\n")) != NULL;) {
        p += 8;
        char *end = strstr(p, "```");
        if (!end) break;
        *end = '\0';
        if (strstr(p, "\"format\"")) {
            fs_world *w = NULL;
            fs_error e;
            fs_status st = fs_level_load_string(p, "docs/level-format.md example", &w, &e);
            if (st) print_error("docs example", &e);
            CHECK_EQ_INT(st, FS_OK);
            if (w) {
                CHECK(w->has_poses && w->n == 4 && w->npolytopes == 2 && w->ntris == 4);
                round_trip("docs example", w);
                printf("  docs/level-format.md example      ok\n");
            }
            fs_world_destroy(w);
            found++;
        }
        p = end + 3;
    }
    CHECK(found >= 1);
}

/* Mutated good levels (deterministic): the loader must never crash or leak, and must either give a
 * finalized world or NULL with a message. Run under ASan this is a small fuzzer. */
static void test_mutations(void)
{
    static const char *const files[] = { "all_features_3d.json", "flat_2d.json", "two_rooms_4d.json" };
    static const char *const tokens[] = { "nan", "\"nan\"", "1e999", "-1", "0", "null", "[]", "{}", "\"x\"",
                                          "true", "1e308", "-0", "99999999999", "\"+x\"", "\"\\u0000\"", ",", "]" };
    unsigned long long seed = 12345;
    int ok = 0, failed = 0;
    for (size_t fi = 0; fi < sizeof files / sizeof files[0]; fi++) {
        char path[1024];
        snprintf(path, sizeof path, "%s/good/%s", g_dir, files[fi]);
        FILE *f = fopen(path, "rb");
        CHECK(f != NULL);
        if (!f) continue;
        static char orig[1 << 16], buf[(1 << 16) + 256];
        size_t n = fread(orig, 1, sizeof orig - 1, f);
        fclose(f);
        orig[n] = '\0';
        for (int it = 0; it < 1500; it++) {
            size_t len = n;
            memcpy(buf, orig, n + 1);
            int edits = 1 + (int)(fs_test_rand(&seed) * 3);
            for (int k = 0; k < edits; k++) {
                size_t at = (size_t)(fs_test_rand(&seed) * (double)len);
                double kind = fs_test_rand(&seed);
                if (kind < 0.3) { /* replace a number-ish run with a token */
                    const char *t = tokens[(size_t)(fs_test_rand(&seed) * (sizeof tokens / sizeof tokens[0]))];
                    size_t run = 0;
                    while (at + run < len && strchr("0123456789.-e", buf[at + run])) run++;
                    size_t tl = strlen(t);
                    if (len - run + tl >= sizeof buf) continue;
                    memmove(buf + at + tl, buf + at + run, len - at - run + 1);
                    memcpy(buf + at, t, tl);
                    len = len - run + tl;
                } else if (kind < 0.6) { /* delete a few bytes */
                    size_t del = 1 + (size_t)(fs_test_rand(&seed) * 8);
                    if (at + del > len) del = len - at;
                    memmove(buf + at, buf + at + del, len - at - del + 1);
                    len -= del;
                } else if (kind < 0.8) { /* change one byte */
                    static const char alphabet[] = "0123456789abcxyz{}[],:\" -+";
                    if (at < len) buf[at] = alphabet[(size_t)(fs_test_rand(&seed) * (sizeof alphabet - 1))];
                } else { /* a digit becomes another: geometry goes wrong in subtle ways */
                    while (at < len && !(buf[at] >= '0' && buf[at] <= '9')) at++;
                    if (at < len) buf[at] = (char)('0' + (int)(fs_test_rand(&seed) * 10));
                }
            }
            fs_world *w = (fs_world *)1;
            fs_error e;
            fs_status st = fs_level_load_string(buf, "mutant", &w, &e);
            if (st == FS_OK) {
                ok++;
                CHECK(w != NULL && w->finalized);
                if (w) round_trip("mutant", w); /* whatever loads also saves and loads back the same */
            } else {
                failed++;
                CHECK(w == NULL);
                CHECK(e.msg[0] != '\0');
                CHECK(e.status == st);
                w = NULL;
            }
            fs_world_destroy(w);
        }
    }
    printf("mutated levels: %d loaded, %d rejected, no crash\n", ok, failed);
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: test_level TESTS_LEVEL_DIR [CONTENT_LEVELS_DIR]\n");
        return 2;
    }
    g_dir = argv[1];
    g_content = argc > 2 ? argv[2] : NULL;
    g_doc = argc > 3 ? argv[3] : NULL;
    setvbuf(stdout, NULL, _IOLBF, 0);
    test_bad_table_complete();
    test_bad_files();
    test_missing_file();
    test_positions();
    test_limits();
    test_all_features();
    test_good_levels();
    test_content_levels();
    test_doc_example();
    test_mutations();
    test_save_file();
    test_save_built_world();
    return TEST_RESULT();
}
