/* test_level_door.c - doors written with `turn` and `mirror` (engine/level/level_door.c) against
 * closed forms: the gluing of a turned door is the rotation about the direction of travel by the
 * turn, a patch listed in the opposite winding is refused with the turns and mirrors that would
 * work, the saver writes what loads back to the same gluing, and the world facts (orientable,
 * Euler characteristic, edge angles) of a few worlds whose topology is known. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fs_level.h"
#include "fs_test.h"

/* A level of box rooms: rooms is the "polytopes" array text, doors the "doors" array text. */
static fs_status load(int m, const char *rooms, const char *doors, fs_world **w, fs_error *err)
{
    char text[8192];
    snprintf(text, sizeof text,
             "{\"format\": \"foldspace-level/1\", \"manifold_dim\": %d, \"materials\": {\"w\": {\"diffuse\": [0.5, 0.5, 0.5]}},\n"
             " \"polytopes\": %s,\n \"doors\": %s,\n"
             " \"camera\": {\"polytope\": \"a\", \"position\": %s, \"view\": %s}}\n",
             m, rooms, doors, m == 3 ? "[1, 1, 1]" : "[1, 1]", m == 3 ? "[1, 0, 0]" : "[1, 0]");
    *w = NULL;
    fs_status st = fs_level_load_string(text, "door.json", w, err);
    if (st) {
        char line[1600];
        fs_error_format(err, line, sizeof line);
        printf("  (expected or not) %s\n", line);
    }
    return st;
}

static const char *two_cubes = "[{\"name\": \"a\", \"box\": [4, 4, 4], \"material\": \"w\"},"
                               " {\"name\": \"b\", \"box\": [4, 4, 4], \"material\": \"w\"}]";
static const char *one_cube = "[{\"name\": \"a\", \"box\": [4, 4, 4], \"material\": \"w\"}]";

/* The a->b door of the level's first door pair (doors are sorted by room and facet). */
static const fs_door *door_ab(const fs_world *w, int from, int facet)
{
    for (int i = 0; i < w->ndoors; i++)
        if (w->doors[i].from == from && w->doors[i].facet == facet) return &w->doors[i];
    return NULL;
}

/* |xform linear part - R| and |xform applied to p - q|. */
static void check_gluing(const fs_door *d, const double R[3][3], const double p[3], const double q[3])
{
    double e = 0;
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) e = fmax(e, fabs(d->xform[r][c] - R[r][c]));
    CHECK_NEAR(e, 0.0, 1e-9);
    double x[3];
    fs_door_map_point(d, p, x);
    for (int k = 0; k < 3; k++) CHECK_NEAR(x[k], q[k], 1e-9);
}

static void test_turns(void)
{
    fs_world *w;
    fs_error err;
    /* turn 0 is the translation (the identity correspondence of opposite box facets) */
    CHECK(load(3, two_cubes, "[{\"a\": {\"polytope\": \"a\", \"facet\": \"+x\"}, \"b\": {\"polytope\": \"b\", \"facet\": \"-x\"}, \"turn\": 0}]", &w, &err) == FS_OK);
    if (w) {
        const double I[3][3] = { { 1, 0, 0 }, { 0, 1, 0 }, { 0, 0, 1 } };
        check_gluing(door_ab(w, 0, FS_BOX_PX), I, (double[3]){ 4, 1, 3 }, (double[3]){ 0, 1, 3 });
        bool mir = true;
        double turn = -1;
        CHECK(fs_level_door_gluing(w, door_ab(w, 0, FS_BOX_PX), &mir, &turn));
        CHECK(!mir);
        CHECK_NEAR(turn, 0.0, 1e-9);
    }
    fs_world_destroy(w);
    /* turn 90 about the direction of travel +x (right-hand rule): y -> z, z -> -y, about the centre
     * (0, 2, 2) of b's facet */
    const double R90[3][3] = { { 1, 0, 0 }, { 0, 0, -1 }, { 0, 1, 0 } };
    CHECK(load(3, two_cubes, "[{\"a\": {\"polytope\": \"a\", \"facet\": \"+x\"}, \"b\": {\"polytope\": \"b\", \"facet\": \"-x\"}, \"turn\": 90}]", &w, &err) == FS_OK);
    if (w) {
        /* (4, 3, 2) is 1 along +y from the centre: lands 1 along +z */
        check_gluing(door_ab(w, 0, FS_BOX_PX), R90, (double[3]){ 4, 3, 2 }, (double[3]){ 0, 2, 3 });
        double turn = -1;
        bool mir = true;
        CHECK(fs_level_door_gluing(w, door_ab(w, 0, FS_BOX_PX), &mir, &turn));
        CHECK_NEAR(turn, 90.0, 1e-9);
        CHECK(!mir);
        /* saved and loaded back: the same gluing */
        char *text = NULL;
        CHECK(fs_level_save_string(w, &text, &err) == FS_OK);
        fs_world *w2 = NULL;
        CHECK(text && fs_level_load_string(text, "saved.json", &w2, &err) == FS_OK);
        if (w2) check_gluing(door_ab(w2, 0, FS_BOX_PX), R90, (double[3]){ 4, 3, 2 }, (double[3]){ 0, 2, 3 });
        fs_world_destroy(w2);
        fs_level_free_string(text);
    }
    fs_world_destroy(w);
    /* -90 is 270 */
    CHECK(load(3, two_cubes, "[{\"a\": {\"polytope\": \"a\", \"facet\": \"+x\"}, \"b\": {\"polytope\": \"b\", \"facet\": \"-x\"}, \"turn\": -90}]", &w, &err) == FS_OK);
    if (w) {
        const double R270[3][3] = { { 1, 0, 0 }, { 0, 0, 1 }, { 0, -1, 0 } };
        check_gluing(door_ab(w, 0, FS_BOX_PX), R270, (double[3]){ 4, 3, 2 }, (double[3]){ 0, 2, 1 });
    }
    fs_world_destroy(w);
    /* a square allows only multiples of 90 */
    CHECK(load(3, two_cubes, "[{\"a\": {\"polytope\": \"a\", \"facet\": \"+x\"}, \"b\": {\"polytope\": \"b\", \"facet\": \"-x\"}, \"turn\": 45}]", &w, &err) == FS_ERR_GEOMETRY);
    CHECK(strstr(err.msg, "turn 45") && strstr(err.msg, "turn 0, 90, 180, 270"));
    CHECK(strstr(err.msg, "\"mirror\": true with turn"));
    CHECK(!strcmp(err.path, "$.doors[0]"));
    fs_world_destroy(w);
    /* a 2 x 1 patch allows 0 and 180 only */
    CHECK(load(3, two_cubes,
               "[{\"a\": {\"polytope\": \"a\", \"facet\": \"+x\", \"patch\": [[4, 1, 0], [4, 3, 0], [4, 3, 1], [4, 1, 1]]},"
               "  \"b\": {\"polytope\": \"b\", \"facet\": \"-x\", \"patch\": [[0, 1, 0], [0, 3, 0], [0, 3, 1], [0, 1, 1]]}, \"turn\": 90}]",
               &w, &err) == FS_ERR_GEOMETRY);
    CHECK(strstr(err.msg, "congruent with turn 0, 180;"));
    fs_world_destroy(w);
    /* a map and a turn at once */
    CHECK(load(3, two_cubes, "[{\"a\": {\"polytope\": \"a\", \"facet\": \"+x\"}, \"b\": {\"polytope\": \"b\", \"facet\": \"-x\"}, \"turn\": 90, \"map\": [0, 1, 2, 3]}]", &w, &err) == FS_ERR_VALUE);
    CHECK(!strcmp(err.path, "$.doors[0].turn"));
    fs_world_destroy(w);
    CHECK(load(3, two_cubes, "[{\"a\": {\"polytope\": \"a\", \"facet\": \"+x\"}, \"b\": {\"polytope\": \"b\", \"facet\": \"-x\"}, \"mirror\": 1}]", &w, &err) == FS_ERR_SCHEMA);
    CHECK(!strcmp(err.path, "$.doors[0].mirror"));
    fs_world_destroy(w);
}

static void test_mirror(void)
{
    fs_world *w;
    fs_error err;
    /* b's patch is the whole -x facet listed in the opposite winding: with the identity
     * correspondence it is congruent only by a reflection (y and z swapped), which the loader
     * used to accept silently; now it is refused with what would work */
    const char *rev = "[{\"a\": {\"polytope\": \"a\", \"facet\": \"+x\"},"
                      "  \"b\": {\"polytope\": \"b\", \"facet\": \"-x\", \"patch\": [[0, 0, 0], [0, 0, 4], [0, 4, 4], [0, 4, 0]]}%s}]";
    char doors[1024];
    snprintf(doors, sizeof doors, rev, "");
    CHECK(load(3, two_cubes, doors, &w, &err) == FS_ERR_GEOMETRY);
    CHECK(strstr(err.msg, "reverses orientation") && strstr(err.msg, "\"mirror\": true"));
    CHECK(strstr(err.msg, "without a mirror the patches are congruent with turn 0, 90, 180, 270"));
    CHECK(!strcmp(err.path, "$.doors[0]"));
    fs_world_destroy(w);
    /* taken with "mirror": true: the reflection that swaps y and z */
    snprintf(doors, sizeof doors, rev, ", \"mirror\": true");
    CHECK(load(3, two_cubes, doors, &w, &err) == FS_OK);
    if (w) {
        const fs_door *d = door_ab(w, 0, FS_BOX_PX);
        CHECK(fs_door_reverses_orientation(w, d));
        const double S[3][3] = { { 1, 0, 0 }, { 0, 0, 1 }, { 0, 1, 0 } };
        check_gluing(d, S, (double[3]){ 4, 3, 1 }, (double[3]){ 0, 1, 3 });
        fs_level_facts f;
        fs_level_facts_compute(w, &f);
        CHECK_EQ_INT(f.mirror_doors, 1);
        CHECK(f.orientable); /* between two rooms a mirror only flips b's handedness */
        char *text = NULL;
        CHECK(fs_level_save_string(w, &text, &err) == FS_OK);
        CHECK(text && strstr(text, "\"mirror\": true"));
        fs_world *w2 = NULL;
        CHECK(text && fs_level_load_string(text, "saved.json", &w2, &err) == FS_OK);
        if (w2) check_gluing(door_ab(w2, 0, FS_BOX_PX), S, (double[3]){ 4, 3, 1 }, (double[3]){ 0, 1, 3 });
        fs_world_destroy(w2);
        fs_level_free_string(text);
    }
    fs_world_destroy(w);
    /* the same patches with a turn and no mirror: turns are measured from b's first edge (here +z)
     * to the image of a's (+y), so turn 90 sends +y to -y: the half turn about x */
    const double R180[3][3] = { { 1, 0, 0 }, { 0, -1, 0 }, { 0, 0, -1 } };
    snprintf(doors, sizeof doors, rev, ", \"turn\": 90");
    CHECK(load(3, two_cubes, doors, &w, &err) == FS_OK);
    if (w) check_gluing(door_ab(w, 0, FS_BOX_PX), R180, (double[3]){ 4, 3, 2 }, (double[3]){ 0, 1, 2 });
    fs_world_destroy(w);
    /* a 2 x 1 patch in the opposite winding: b's first edge is the short one, so turn 0 (the
     * default) does not fit, and the error says which turns do */
    const char *rect = "[{\"a\": {\"polytope\": \"a\", \"facet\": \"+x\", \"patch\": [[4, 1, 0], [4, 3, 0], [4, 3, 1], [4, 1, 1]]},"
                       "  \"b\": {\"polytope\": \"b\", \"facet\": \"-x\", \"patch\": [[0, 1, 0], [0, 1, 1], [0, 3, 1], [0, 3, 0]]}%s}]";
    snprintf(doors, sizeof doors, rect, "");
    CHECK(load(3, two_cubes, doors, &w, &err) == FS_ERR_GEOMETRY);
    CHECK(strstr(err.msg, "congruent with turn 90, 270;"));
    fs_world_destroy(w);
    snprintf(doors, sizeof doors, rect, ", \"turn\": 90");
    CHECK(load(3, two_cubes, doors, &w, &err) == FS_OK);
    if (w) check_gluing(door_ab(w, 0, FS_BOX_PX), R180, (double[3]){ 4, 1, 0 }, (double[3]){ 0, 3, 1 });
    fs_world_destroy(w);
    /* "mirror": true on a gluing that preserves orientation */
    CHECK(load(3, two_cubes, "[{\"a\": {\"polytope\": \"a\", \"facet\": \"+x\"}, \"b\": {\"polytope\": \"b\", \"facet\": \"-x\"}, \"map\": [0, 1, 2, 3], \"mirror\": true}]", &w, &err) == FS_ERR_GEOMETRY);
    CHECK(strstr(err.msg, "preserves orientation"));
    fs_world_destroy(w);
    /* a map that reflects, without mirror */
    CHECK(load(3, two_cubes, "[{\"a\": {\"polytope\": \"a\", \"facet\": \"+x\"}, \"b\": {\"polytope\": \"b\", \"facet\": \"-x\"}, \"map\": [0, 3, 2, 1]}]", &w, &err) == FS_ERR_GEOMETRY);
    CHECK(strstr(err.msg, "the map pairs"));
    fs_world_destroy(w);
    /* m = 2: the segment flipped is a mirror; turn 180 has no orientation-preserving gluing */
    const char *squares = "[{\"name\": \"a\", \"box\": [4, 4], \"material\": \"w\"}, {\"name\": \"b\", \"box\": [4, 4], \"material\": \"w\"}]";
    CHECK(load(2, squares, "[{\"a\": {\"polytope\": \"a\", \"facet\": \"+x\"}, \"b\": {\"polytope\": \"b\", \"facet\": \"-x\"}, \"turn\": 180}]", &w, &err) == FS_ERR_GEOMETRY);
    CHECK(strstr(err.msg, "congruent with turn 0; \"mirror\": true with turn 180"));
    fs_world_destroy(w);
    CHECK(load(2, squares, "[{\"a\": {\"polytope\": \"a\", \"facet\": \"+x\"}, \"b\": {\"polytope\": \"b\", \"facet\": \"-x\"}, \"turn\": 180, \"mirror\": true}]", &w, &err) == FS_OK);
    if (w) {
        double x[3];
        fs_door_map_point(door_ab(w, 0, FS_BOX_PX), (double[3]){ 4, 1, 0 }, x);
        CHECK_NEAR(x[0], 0, 1e-9);
        CHECK_NEAR(x[1], 3, 1e-9);
    }
    fs_world_destroy(w);
}

static void test_facts(void)
{
    fs_world *w;
    fs_error err;
    fs_level_facts f;
    /* the 3-torus: one vertex, three edges of four right angles each, three faces, one cell */
    CHECK(load(3, one_cube,
               "[{\"a\": {\"polytope\": \"a\", \"facet\": \"+x\"}, \"b\": {\"polytope\": \"a\", \"facet\": \"-x\"}},"
               " {\"a\": {\"polytope\": \"a\", \"facet\": \"+y\"}, \"b\": {\"polytope\": \"a\", \"facet\": \"-y\"}},"
               " {\"a\": {\"polytope\": \"a\", \"facet\": \"+z\"}, \"b\": {\"polytope\": \"a\", \"facet\": \"-z\"}}]",
               &w, &err) == FS_OK);
    if (w) {
        fs_level_facts_compute(w, &f);
        CHECK(f.orientable && f.closed && f.euler_known);
        CHECK_EQ_INT(f.euler, 0);
        CHECK_EQ_INT(f.self_doors, 3);
        CHECK_EQ_INT(f.cod2_classes, 3);
        CHECK_EQ_INT(f.cod2_flat, 3);
    }
    fs_world_destroy(w);
    /* +z glued to -z mirrored (x -> 4 - x): a non-orientable closed manifold (x Klein bottle) */
    CHECK(load(3, one_cube,
               "[{\"a\": {\"polytope\": \"a\", \"facet\": \"+x\"}, \"b\": {\"polytope\": \"a\", \"facet\": \"-x\"}},"
               " {\"a\": {\"polytope\": \"a\", \"facet\": \"+y\"}, \"b\": {\"polytope\": \"a\", \"facet\": \"-y\"}},"
               " {\"a\": {\"polytope\": \"a\", \"facet\": \"+z\"}, \"b\": {\"polytope\": \"a\", \"facet\": \"-z\"}, \"map\": [1, 0, 3, 2], \"mirror\": true}]",
               &w, &err) == FS_OK);
    if (w) {
        fs_level_facts_compute(w, &f);
        CHECK(!f.orientable && f.closed);
        CHECK_EQ_INT(f.mirror_doors, 1);
        CHECK_EQ_INT(f.euler, 0);
    }
    fs_world_destroy(w);
    /* a self-door turned 90 degrees (+x to -x): open, orientable */
    CHECK(load(3, one_cube, "[{\"a\": {\"polytope\": \"a\", \"facet\": \"+x\"}, \"b\": {\"polytope\": \"a\", \"facet\": \"-x\"}, \"turn\": 90}]", &w, &err) == FS_OK);
    if (w) {
        fs_level_facts_compute(w, &f);
        CHECK(f.orientable && !f.closed && f.euler_known);
        CHECK_EQ_INT(f.open_facets, 4);
        CHECK_NEAR(f.open_measure, 64.0, 1e-9);
    }
    fs_world_destroy(w);
    /* 2-manifold: a square with opposite sides glued is the flat torus (chi 0, one vertex of 360) */
    CHECK(load(2, "[{\"name\": \"a\", \"box\": [4, 4], \"material\": \"w\"}]",
               "[{\"a\": {\"polytope\": \"a\", \"facet\": \"+x\"}, \"b\": {\"polytope\": \"a\", \"facet\": \"-x\"}},"
               " {\"a\": {\"polytope\": \"a\", \"facet\": \"+y\"}, \"b\": {\"polytope\": \"a\", \"facet\": \"-y\"}}]",
               &w, &err) == FS_OK);
    if (w) {
        fs_level_facts_compute(w, &f);
        CHECK(f.orientable && f.closed);
        CHECK_EQ_INT(f.euler, 0);
        CHECK_EQ_INT(f.cod2_classes, 1);
        CHECK_EQ_INT(f.cod2_flat, 1);
        CHECK_NEAR(f.defect_deg, 0.0, 1e-9);
    }
    fs_world_destroy(w);
    /* ... and with one pair glued by a flip: the Klein bottle (chi 0, non-orientable) */
    CHECK(load(2, "[{\"name\": \"a\", \"box\": [4, 4], \"material\": \"w\"}]",
               "[{\"a\": {\"polytope\": \"a\", \"facet\": \"+x\"}, \"b\": {\"polytope\": \"a\", \"facet\": \"-x\"}},"
               " {\"a\": {\"polytope\": \"a\", \"facet\": \"+y\"}, \"b\": {\"polytope\": \"a\", \"facet\": \"-y\"}, \"turn\": 180, \"mirror\": true}]",
               &w, &err) == FS_OK);
    if (w) {
        fs_level_facts_compute(w, &f);
        CHECK(!f.orientable && f.closed);
        CHECK_EQ_INT(f.euler, 0);
    }
    fs_world_destroy(w);
    /* a square with adjacent sides glued (-x onto -y about the corner (0, 0), +x onto +y about
     * (4, 4)) is the sphere: chi 2, two cone vertices of 90 degrees and one of 180 */
    CHECK(load(2, "[{\"name\": \"a\", \"box\": [4, 4], \"material\": \"w\"}]",
               "[{\"a\": {\"polytope\": \"a\", \"facet\": \"-x\"}, \"b\": {\"polytope\": \"a\", \"facet\": \"-y\"}},"
               " {\"a\": {\"polytope\": \"a\", \"facet\": \"+x\"}, \"b\": {\"polytope\": \"a\", \"facet\": \"+y\"}}]",
               &w, &err) == FS_OK);
    if (w) {
        fs_level_facts_compute(w, &f);
        printf("  folded square: orientable %d, chi %d, %d vertices (%s)\n", f.orientable, f.euler, f.cod2_classes, f.singular);
        CHECK(f.closed && f.orientable);
        CHECK_EQ_INT(f.euler, 2);
        CHECK_NEAR(f.defect_deg, 360.0 * f.euler, 1e-9); /* Gauss-Bonnet for the cone metric */
    }
    fs_world_destroy(w);
}

/* The door lines of docs/level-format.md ("## Doors", first json block) load as written. */
static void test_doc(const char *doc)
{
    FILE *f = fopen(doc, "rb");
    CHECK(f != NULL);
    if (!f) return;
    static char md[1 << 18];
    size_t n = fread(md, 1, sizeof md - 1, f);
    fclose(f);
    md[n] = 0;
    char *sec = strstr(md, "## Doors\n"), *blk = sec ? strstr(sec, "```json\n") : NULL, *end = blk ? strstr(blk + 8, "```") : NULL;
    CHECK(end != NULL);
    if (!end) return;
    /* the top-level objects of the block, joined into an array */
    char doors[4096];
    size_t len = 0;
    int depth = 0, count = 0;
    doors[len++] = '[';
    for (const char *p = blk + 8; p < end && len + 2 < sizeof doors; p++) {
        if (*p == '{' && depth++ == 0 && count++) doors[len++] = ',';
        if (depth > 0) doors[len++] = *p == '\n' ? ' ' : *p;
        if (*p == '}') depth--;
    }
    doors[len++] = ']';
    doors[len] = 0;
    CHECK_EQ_INT(count, 3);
    fs_world *w;
    fs_error err;
    CHECK(load(3, "[{\"name\": \"red\", \"box\": [4, 4, 3], \"material\": \"w\"}, {\"name\": \"blue\", \"box\": [4, 4, 3], \"material\": \"w\"},"
                  " {\"name\": \"cube\", \"box\": [4, 4, 4], \"material\": \"w\"}, {\"name\": \"a\", \"box\": [2, 2, 2], \"material\": \"w\"}]",
               doors, &w, &err) == FS_OK);
    if (w) CHECK_EQ_INT(w->ndoors, 6);
    fs_world_destroy(w);
}

int main(int argc, char **argv)
{
    if (argc > 1) test_doc(argv[1]);
    test_turns();
    test_mirror();
    test_facts();
    return TEST_RESULT();
}
