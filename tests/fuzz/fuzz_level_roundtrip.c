/* fuzz_level_roundtrip.c - load, save, load: a level the loader accepts saves to text that loads
 * again into the same world (counts exact; camera, lights and object placements within 1e-12
 * relative: the camera basis is re-orthonormalized on every load, which moves the last bit, so the
 * text itself is not compared). Aborts otherwise. */
#include <math.h>

#include "fs_level.h"
#include "fuzz_common.h"

static void near3(const double *a, const double *b, const char *what)
{
    for (int k = 0; k < 3; k++)
        if (!(fabs(a[k] - b[k]) <= 1e-12 * (1.0 + fabs(a[k])))) {
            fprintf(stderr, "round trip moved %s[%d]: %.17g -> %.17g\n", what, k, a[k], b[k]);
            abort();
        }
}

static void same_world(const fs_world *a, const fs_world *b)
{
    if (a->m != b->m || a->n != b->n || a->npolytopes != b->npolytopes || a->ndoors != b->ndoors ||
        a->nobjects != b->nobjects || a->ntris != b->ntris || a->nlights != b->nlights || a->nmaterials != b->nmaterials) {
        fprintf(stderr, "round trip changed the counts\n");
        abort();
    }
    if (a->camera.polytope != b->camera.polytope) abort();
    near3(a->camera.pos, b->camera.pos, "camera.pos");
    near3(a->camera.view, b->camera.view, "camera.view");
    near3(a->camera.up, b->camera.up, "camera.up");
    for (int i = 0; i < a->nlights; i++) {
        if (a->lights[i].polytope != b->lights[i].polytope) abort();
        near3(a->lights[i].pos, b->lights[i].pos, "light.pos");
    }
    for (int i = 0; i < a->nobjects; i++) {
        if (a->objects[i].kind != b->objects[i].kind || a->objects[i].polytope != b->objects[i].polytope) abort();
        near3(a->objects[i].bmin, b->objects[i].bmin, "object.bmin");
        near3(a->objects[i].bmax, b->objects[i].bmax, "object.bmax");
        near3(a->objects[i].center, b->objects[i].center, "object.center");
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *t = fuzz_string(data, size);
    fs_world *w = NULL, *w2 = NULL;
    fs_error err;
    char *s1 = NULL;
    if (fs_level_load_string(t, "/tmp/fs_fuzz_level/level.json", &w, &err) == FS_OK) {
        if (fs_level_save_string(w, &s1, &err) != FS_OK) {
            fprintf(stderr, "save failed: %s\n", err.msg);
            abort();
        }
        if (fs_level_load_string(s1, "/tmp/fs_fuzz_level/level.json", &w2, &err) != FS_OK) {
            fprintf(stderr, "a saved level does not load: %s\n%s\n", err.msg, s1);
            abort();
        }
        same_world(w, w2);
    }
    fs_level_free_string(s1);
    fs_world_destroy(w);
    fs_world_destroy(w2);
    free(t);
    return 0;
}
