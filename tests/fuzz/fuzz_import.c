/* fuzz_import.c - `foldspace import` (the glTF scene reader and the conversion by node names) on
 * arbitrary bytes, textures dropped (an import with textures writes files beside the level). */
#include "fs_import.h"
#include "fs_world.h"
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *p = fuzz_file(data, size, size >= 4 && !memcmp(data, "glTF", 4) ? "s.glb" : "s.gltf");
    fs_import_options opt = { .no_textures = true };
    fs_world *w = NULL;
    fs_error err;
    if (fs_import_scene(p, &opt, &w, &err) == FS_OK) fs_world_destroy(w);
    return 0;
}
