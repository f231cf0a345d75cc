/* fuzz_gltf.c - the glTF / .glb loader (tinygltf behind the shim) on arbitrary bytes. */
#include "fs_asset.h"
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *p = fuzz_file(data, size, size >= 4 && !memcmp(data, "glTF", 4) ? "m.glb" : "m.gltf");
    fs_mesh_data md;
    fs_error err;
    fs_asset_load_gltf(p, &md, &err);
    fs_mesh_data_free(&md);
    return 0;
}
