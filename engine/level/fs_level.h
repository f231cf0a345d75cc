/* fs_level.h - level files: JSON ("foldspace-level/1", docs/level-format.md) to fs_world and back.
 *
 * The loader checks everything a JSON document can get wrong (types, required and unknown keys,
 * non-finite numbers, ranges, limits, names) and then builds the world with the fs_world builders,
 * which do the geometric checks; any error carries the file, the JSON path of the element
 * ($.doors[2].b.facet) and, where it can be found, its line:column. Nothing here exposes jansson.
 *
 * Ownership: a loaded world belongs to the caller (fs_world_destroy). On error *out is NULL and
 * everything the loader allocated has been freed. Strings returned by fs_level_save_string are
 * freed with fs_level_free_string.
 */
#ifndef FS_LEVEL_H
#define FS_LEVEL_H

#include "fs_world.h"

#define FS_LEVEL_FORMAT "foldspace-level/1"

/* Limits of the file format itself (the world's limits are in shaders/fs_shared.h). */
#define FS_LEVEL_MAX_FILE_BYTES (64u * 1024u * 1024u) /* a level file larger than this is refused (fstat, before reading) */
#define FS_LEVEL_MAX_COORD 1.0e6                      /* |coordinate|, size, radius: keeps geometry far from overflow */
#define FS_LEVEL_MAX_CROSSINGS 4096                   /* render.max_crossings */
#define FS_LEVEL_ORTHO_TOL 1.0e-6                     /* pose frames: max |F^T F - I| accepted */

/* Load a level file. On success *out is a finalized world. */
fs_status fs_level_load(const char *path, fs_world **out, fs_error *err);
/* Same with asset paths (mesh files, sky maps, glTF buffers) resolved inside content_dir; NULL: the content root
 * is the nearest folder at or above the level's holding FS_IO_ROOT_MARKER, else the level's folder
 * (fs_io.h, docs/hardening.md). Absolute paths and paths leaving the root are refused. */
fs_status fs_level_load_in(const char *path, const char *content_dir, fs_world **out, fs_error *err);
/* Same from a NUL-terminated string; name_for_errors (may be NULL) goes into err->file and stands for
 * the level's path: asset paths resolve from its folder (the current folder when it names none). */
fs_status fs_level_load_string(const char *json_text, const char *name_for_errors, fs_world **out,
                               fs_error *err);

/* Write a world as level JSON, atomically (temp file in the same folder, then rename), with poses
 * when the world has them. The text is checked by loading it back before anything is written, so
 * a saved level always loads. Numbers are written with the fewest digits that read back exactly. */
fs_status fs_level_save(const fs_world *w, const char *path, fs_error *err);
/* Options of fs_level_save_opts (zero: as fs_level_save). */
typedef struct fs_level_save_options {
    /* A mesh read from a glTF file (fs_object.mesh_file) is written as a reference to that file, with
     * its placement, instead of its triangles: the path relative to the output folder, where the file
     * lies inside that folder's content root (else its triangles are written, as by fs_level_save).
     * The level read back must give every such mesh exactly the world's triangles, else nothing is
     * written (a file that changed since the world was read). */
    bool mesh_files;
    int meshes_inlined; /* out: meshes read from a file that were written inline all the same */
} fs_level_save_options;
fs_status fs_level_save_opts(const fs_world *w, const char *path, fs_level_save_options *opts, fs_error *err);
/* Same, into a malloc'd string (*out_text, free with fs_level_free_string); no reload check. Asset
 * paths (sky maps) are written relative to the current folder, as for a file saved there. Both
 * refuse a map outside the content root of the folder written to (the level would not load). */
fs_status fs_level_save_string(const fs_world *w, char **out_text, fs_error *err);
void fs_level_free_string(char *text);

/* One line describing a world for `foldspace validate`: "3 polytopes, 3 doors, 2 objects, ...". */
void fs_level_summary(const fs_world *w, char *out, size_t out_size);

/* What a designer wants to know about a world (level_facts.c, `foldspace validate`). */
typedef struct fs_level_facts {
    int rooms, doors, self_doors, mirror_doors, components;
    bool orientable;                         /* no loop of doors reverses orientation */
    bool closed;                             /* every facet is covered by door patches */
    int open_facets;                         /* facets with some wall left */
    double open_measure;                     /* wall area (m = 3) or length (m = 2) that is not door */
    bool euler_known;                        /* the doors glue whole facets onto whole facets: a cell complex */
    int euler;                               /* its Euler characteristic (0 for every closed 3-manifold) */
    int cod2_classes;                        /* edges (m = 3) or vertices (m = 2) after gluing */
    int cod2_interior, cod2_flat, cod2_cone; /* interior ones; angle sum 360 deg; other sums */
    double defect_deg;                       /* sum over interior ones of 360 - angle (m = 2 closed: 360 chi, Gauss-Bonnet) */
    char singular[512];                      /* the first cone edges/vertices with their angle sums */
    char note[160];                          /* why the cell facts are missing */
} fs_level_facts;
void fs_level_facts_compute(const fs_world *w, fs_level_facts *out);
/* Does this door's gluing reverse orientation (det of its linear part < 0: "mirror": true)? */
bool fs_door_reverses_orientation(const fs_world *w, const fs_door *d);
/* The turn (degrees, [0, 360)) and mirror flag that describe a built door (docs/level-format.md). */
bool fs_level_door_gluing(const fs_world *w, const fs_door *d, bool *mirror, double *turn);

#endif
