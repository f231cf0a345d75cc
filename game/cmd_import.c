/* cmd_import.c - `foldspace import SCENE.glb|.gltf -o LEVEL.json`: a level from a glTF scene by the
 * naming convention of docs/import.md (engine/import), written by the level saver (atomic, checked by
 * loading it back). Exit status: 0 imported, 1 error, 2 usage. */
#include <stdio.h>
#include <string.h>

#include "fs_commands.h"
#include "fs_import.h"
#include "fs_io.h"
#include "fs_level.h"

static void import__usage(FILE *f)
{
    fprintf(f,
            "usage: foldspace import SCENE.glb|SCENE.gltf -o LEVEL.json [options]\n"
            "\n"
            "Make a level from a glTF 2.0 scene (docs/import.md): nodes named room.<name> are rooms (boxes or\n"
            "convex meshes), door.<name>[.turn90][.mirror] quads on room faces are doors (two quads of one name,\n"
            "or one quad on a wall two rooms share), meshes below a room are its objects with their materials,\n"
            "KHR_lights_punctual point lights are lights, a camera node or a node named start is the player's\n"
            "start. glTF's +Y up becomes the level's +Z up.\n"
            "\n"
            "options:\n"
            "  -o, --output LEVEL.json  where to write the level (required)\n"
            "  --force                  replace a read-only output file (never devices, FIFOs or folders)\n"
            "  --content DIR            content root: the scene's buffer and image files must lie inside DIR\n"
            "                           (default: the nearest folder at or above the scene's holding\n"
            "                           " FS_IO_ROOT_MARKER ", else the scene's folder)\n"
            "  --no-textures            import base-colour textures as their base colour factor alone\n"
            "  -h, --help               this text\n"
            "\n"
            "Prints \"LEVEL: imported (...)\" with the counts. Errors name the glTF node and its JSON path\n"
            "($.nodes[4]) with what was expected and what was found. Exit status: 0 imported, 1 error, 2 usage.\n");
}

static void import__error(const char *what, const fs_error *err)
{
    char line[1400];
    fs_error_format(err, line, sizeof line);
    fprintf(stderr, "import: %s: %s\n", what, line);
}

int fs_cmd_import(int argc, char **argv)
{
    const char *in = NULL, *out = NULL;
    fs_import_options opt = { NULL, false, NULL, false };
    bool force = false;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            import__usage(stdout);
            return 0;
        }
        if (!strcmp(a, "-o") || !strcmp(a, "--output") || !strcmp(a, "--content")) {
            if (i + 1 >= argc) {
                fprintf(stderr, "import: %s needs a value\n", a);
                return 2;
            }
            if (!strcmp(a, "--content")) opt.content_dir = argv[++i];
            else out = argv[++i];
        } else if (!strcmp(a, "--force")) force = true;
        else if (!strcmp(a, "--no-textures")) opt.no_textures = true;
        else if (a[0] == '-' && a[1]) {
            fprintf(stderr, "import: unknown option %s (see --help)\n", a);
            return 2;
        } else if (!in) in = a;
        else {
            fprintf(stderr, "import: one scene at a time (got %s and %s)\n", in, a);
            return 2;
        }
    }
    if (!in || !out) {
        fprintf(stderr, "import: expected SCENE and -o LEVEL.json (see --help)\n");
        return 2;
    }
    fs_error err;
    memset(&err, 0, sizeof err);
    /* before any work: the output can be written */
    if (fs_io_check_output(out, force, &err) != FS_OK) {
        import__error("refusing the output", &err);
        return 1;
    }
    opt.level_path = out;
    opt.force = force;
    fs_world *w = NULL;
    if (fs_import_scene(in, &opt, &w, &err) != FS_OK) {
        import__error("cannot import the scene", &err);
        return 1;
    }
    int rc = 0;
    if (fs_level_save(w, out, &err) != FS_OK) {
        import__error("cannot write the level", &err);
        fs_import_remove_textures(w);
        rc = 1;
    } else {
        char sum[256];
        fs_level_summary(w, sum, sizeof sum);
        printf("%s: imported (%s)\n", out, sum);
    }
    fs_world_destroy(w);
    return rc;
}
