/* fs_import.h - levels from glTF scenes (`foldspace import`, docs/import.md).
 *
 * A scene's nodes are read by a naming convention: "room.<name>" nodes are rooms (boxes or convex
 * meshes), "door.<name>[.<token>...]" quads on room faces are doors (two quads of one name make one door;
 * tokens "turn<degrees>" and "mirror", or extras {"turn", "mirror"}), mesh nodes below a room are its
 * objects with their materials, KHR_lights_punctual point lights are lights, and a camera node (or a node
 * named "start") is the player's start. glTF's +Y up becomes the level's +Z up: (x, y, z) -> (x, -z, y).
 *
 * Every refusal is an error naming the glTF node, with the JSON path into the glTF file ($.nodes[4]) in
 * err->path, what was expected and what was found. The result is an ordinary finalized fs_world, to be
 * written with fs_level_save.
 */
#ifndef FS_IMPORT_H
#define FS_IMPORT_H

#include <stdbool.h>

#include "fs_world.h"

typedef struct fs_import_options {
    const char *content_dir; /* --content DIR: where buffer and image URIs may resolve; NULL: the
                                  marker rule of fs_io_content_root from the scene's folder */
    bool no_textures;        /* import base-colour textures as their factor alone */
    const char *level_path;  /* where the level will be written: each base-colour texture is written
                                  beside it as LEVELSTEM.IMAGE.png (or .jpg), its bytes as the scene holds
                                  them; NULL: a textured scene is refused unless no_textures */
    bool force;              /* those texture files may replace read-only files */
} fs_import_options;

/* Convert the glTF scene at `path` (.gltf or .glb) into a finalized world (*out; fs_world_destroy).
 * opt may be NULL (defaults). On error *out is NULL and err says which node and why. */
fs_status fs_import_scene(const char *path, const fs_import_options *opt, fs_world **out, fs_error *err);
/* Remove the texture files an import wrote for world w (every texture of an imported world is one):
 * when the level itself cannot be written, nothing of the import is left behind. */
void fs_import_remove_textures(const fs_world *w);

#endif
