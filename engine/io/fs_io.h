/* fs_io.h - the file rules every reader and writer of untrusted paths goes through (docs/hardening.md):
 *  - inputs are regular files whose size is checked (fstat) before a byte is read;
 *  - asset paths named inside content files (meshes, skies, glTF buffers) are relative, and resolve
 *    inside a content root, never through an absolute path, never outside, never from the cwd;
 *  - outputs replace only regular, writable files (or, with force, read-only ones), in a folder
 *    checked before any long work starts.
 * Error messages name the path and the rule, never bytes of a file that was refused.
 */
#ifndef FS_IO_H
#define FS_IO_H

#ifdef __cplusplus
extern "C" { /* fs_base.h has no guards of its own */
#endif
#include <stdbool.h>
#include <stddef.h>
#include "fs_base.h" /* fs_status, fs_error: nothing of the world model */

#define FS_IO_PATH_MAX 4096
/* The file that marks a content root: asset paths of a level resolve inside the nearest folder at or
 * above the level's folder that holds it (the repository root has one), else inside the level's
 * folder itself. */
#define FS_IO_ROOT_MARKER ".foldspace-root"

/* Check that `path` is a regular file of at most max_bytes; *size_out (may be NULL) gets its size.
 * `what` names the file in messages ("the level", "the mesh file"). FS_ERR_IO if missing, not
 * regular (a device, a FIFO, a folder); FS_ERR_LIMIT if too large. */
fs_status fs_io_check_input(const char *path, size_t max_bytes, const char *what, size_t *size_out, fs_error *err);

/* Read a whole regular file of at most max_bytes into a malloc'd, NUL-terminated buffer (*data;
 * free()). The size is checked before allocating; a file that grows while read is refused. */
fs_status fs_io_read_file(const char *path, size_t max_bytes, const char *what, char **data, size_t *len,
                          fs_error *err);

/* The canonical content root for a file at `file_path` (realpath of the nearest folder at or above
 * its folder holding FS_IO_ROOT_MARKER, else of its folder), or of `root_dir` when not NULL. */
fs_status fs_io_content_root(const char *file_path, const char *root_dir, char out[FS_IO_PATH_MAX], fs_error *err);

/* Resolve `rel` (a path written in a content file) against `base_dir` (the folder of that file;
 * relative or absolute) and check it lies inside `root` (canonical, from fs_io_content_root).
 * Refused, each with its own message naming the rule: an empty path, an absolute path, a path with
 * a NUL or a backslash, a URI scheme, a path that does not exist, a path that leaves the root
 * (with "..", or through a symbolic link). On success out is the canonical path. */
fs_status fs_io_resolve(const char *root, const char *base_dir, const char *rel, char out[FS_IO_PATH_MAX],
                        fs_error *err);

/* Before long work writes `path`: the folder exists and is writable, and `path` is absent or a
 * regular file that is writable (a read-only one only with force). Refuses /dev/null, /dev/full,
 * FIFOs, folders, symbolic links to such. */
fs_status fs_io_check_output(const char *path, bool force, fs_error *err);

#ifdef __cplusplus
}
#endif
#endif
