/* fs_io.c - bounded inputs, the content root, safe outputs (fs_io.h, docs/hardening.md). */
#define _GNU_SOURCE
#include "fs_io.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static const char *io__kind(mode_t m)
{
    if (S_ISDIR(m)) return "a folder";
    if (S_ISCHR(m)) return "a character device";
    if (S_ISBLK(m)) return "a block device";
    if (S_ISFIFO(m)) return "a FIFO";
    if (S_ISSOCK(m)) return "a socket";
    return "not a regular file";
}

static fs_status io__check_stat(const struct stat *sb, size_t max_bytes, const char *what, fs_error *err)
{
    if (!S_ISREG(sb->st_mode))
        return fs_error_set(err, FS_ERR_IO, "%s is %s, expected a regular file", what, io__kind(sb->st_mode));
    if ((unsigned long long)sb->st_size > (unsigned long long)max_bytes)
        return fs_error_set(err, FS_ERR_LIMIT, "%s has %lld bytes, over the limit of %zu bytes", what,
                            (long long)sb->st_size, max_bytes);
    return FS_OK;
}

fs_status fs_io_check_input(const char *path, size_t max_bytes, const char *what, size_t *size_out, fs_error *err)
{
    struct stat sb;
    if (size_out) *size_out = 0;
    if (!path) return fs_error_set(err, FS_ERR_INTERNAL, "%s: path is NULL", what);
    if (stat(path, &sb) != 0) return fs_error_set(err, FS_ERR_IO, "cannot open %s: %s", what, strerror(errno));
    fs_status st = io__check_stat(&sb, max_bytes, what, err);
    if (!st && size_out) *size_out = (size_t)sb.st_size;
    return st;
}

fs_status fs_io_read_file(const char *path, size_t max_bytes, const char *what, char **data, size_t *len, fs_error *err)
{
    *data = NULL;
    if (len) *len = 0;
    if (!path) return fs_error_set(err, FS_ERR_INTERNAL, "%s: path is NULL", what);
    /* O_NONBLOCK: opening a FIFO must not wait for a writer before fstat can refuse it */
    int fd = open(path, O_RDONLY | O_CLOEXEC | O_NONBLOCK);
    if (fd < 0) return fs_error_set(err, FS_ERR_IO, "cannot open %s: %s", what, strerror(errno));
    struct stat sb;
    fs_status st = FS_OK;
    if (fstat(fd, &sb) != 0) st = fs_error_set(err, FS_ERR_IO, "cannot stat %s: %s", what, strerror(errno));
    else st = io__check_stat(&sb, max_bytes, what, err);
    if (st) {
        close(fd);
        return st;
    }
    size_t size = (size_t)sb.st_size;
    char *buf = malloc(size + 1);
    if (!buf) {
        close(fd);
        return fs_error_set(err, FS_ERR_NOMEM, "out of memory for %s (%zu bytes)", what, size);
    }
    size_t got = 0;
    for (;;) {
        /* one byte more than the size: a file that grew since fstat is refused, not truncated */
        size_t want = size + 1 - got;
        if (want == 0) break;
        ssize_t r = read(fd, buf + got, want);
        if (r < 0) {
            if (errno == EINTR) continue;
            st = fs_error_set(err, FS_ERR_IO, "cannot read %s: %s", what, strerror(errno));
            break;
        }
        if (r == 0) break;
        got += (size_t)r;
    }
    close(fd);
    if (!st && got != size)
        st = fs_error_set(err, FS_ERR_IO, "%s changed size while being read (%zu bytes, then %s%zu)", what, size,
                          got > size ? "more than " : "", got > size ? size : got);
    if (st) {
        free(buf);
        return st;
    }
    buf[size] = '\0';
    *data = buf;
    if (len) *len = size;
    return FS_OK;
}

static void io__dirname(const char *path, char out[FS_IO_PATH_MAX])
{
    const char *slash = strrchr(path, '/');
    if (!slash) snprintf(out, FS_IO_PATH_MAX, ".");
    else if (slash == path) snprintf(out, FS_IO_PATH_MAX, "/");
    else snprintf(out, FS_IO_PATH_MAX, "%.*s", (int)(slash - path), path);
}

fs_status fs_io_content_root(const char *file_path, const char *root_dir, char out[FS_IO_PATH_MAX], fs_error *err)
{
    char dir[FS_IO_PATH_MAX], real[PATH_MAX];
    if (root_dir) {
        if (!realpath(root_dir, real))
            return fs_error_set(err, FS_ERR_IO, "content root \"%s\": %s", root_dir, strerror(errno));
        struct stat sb;
        if (stat(real, &sb) != 0 || !S_ISDIR(sb.st_mode))
            return fs_error_set(err, FS_ERR_IO, "content root \"%s\" is not a folder", root_dir);
        snprintf(out, FS_IO_PATH_MAX, "%s", real);
        return FS_OK;
    }
    io__dirname(file_path ? file_path : "", dir);
    if (!realpath(dir, real)) return fs_error_set(err, FS_ERR_IO, "folder \"%s\": %s", dir, strerror(errno));
    /* walk up to the nearest folder holding the marker */
    char probe[PATH_MAX + 32];
    size_t n = strlen(real);
    char cur[PATH_MAX];
    memcpy(cur, real, n + 1);
    for (;;) {
        snprintf(probe, sizeof probe, "%s/%s", strcmp(cur, "/") ? cur : "", FS_IO_ROOT_MARKER);
        if (access(probe, F_OK) == 0) {
            snprintf(out, FS_IO_PATH_MAX, "%s", cur);
            return FS_OK;
        }
        char *slash = strrchr(cur, '/');
        if (!slash || slash == cur) break;
        *slash = '\0';
    }
    snprintf(out, FS_IO_PATH_MAX, "%s", real); /* no marker: the file's own folder */
    return FS_OK;
}

fs_status fs_io_resolve(const char *root, const char *base_dir, const char *rel, char out[FS_IO_PATH_MAX], fs_error *err)
{
    out[0] = '\0';
    if (!rel || !rel[0]) return fs_error_set(err, FS_ERR_VALUE, "empty asset path");
    if (rel[0] == '/')
        return fs_error_set(err, FS_ERR_VALUE, "asset path \"%.200s\" is absolute; asset paths are relative to the "
                                               "file that names them and stay inside the content root \"%s\"",
                            rel, root);
    if (strchr(rel, '\\'))
        return fs_error_set(err, FS_ERR_VALUE, "asset path \"%.200s\" has a backslash; use '/' between folders", rel);
    for (const char *p = rel; *p && *p != '/'; p++)
        if (*p == ':')
            return fs_error_set(err, FS_ERR_VALUE, "asset path \"%.200s\" looks like a URI (has a scheme); only "
                                                   "relative file paths are allowed",
                                rel);
    char joined[2 * FS_IO_PATH_MAX + 2], real[PATH_MAX];
    int jn = snprintf(joined, sizeof joined, "%s/%s", base_dir && base_dir[0] ? base_dir : ".", rel);
    if (jn < 0 || (size_t)jn >= FS_IO_PATH_MAX)
        return fs_error_set(err, FS_ERR_LIMIT, "asset path \"%.200s\" is over %d bytes", rel, FS_IO_PATH_MAX);
    if (!realpath(joined, real))
        return fs_error_set(err, FS_ERR_IO, "asset path \"%.200s\" (as \"%.300s\"): %s", rel, joined, strerror(errno));
    size_t rn = strlen(root);
    bool inside = strncmp(real, root, rn) == 0 && (real[rn] == '/' || (rn == 1 && root[0] == '/'));
    if (!inside)
        return fs_error_set(err, FS_ERR_VALUE, "asset path \"%.200s\" leads to \"%.300s\", outside the content root "
                                               "\"%s\" (a content root holds %s; or give --content DIR)",
                            rel, real, root, FS_IO_ROOT_MARKER);
    snprintf(out, FS_IO_PATH_MAX, "%s", real);
    return FS_OK;
}

fs_status fs_io_check_output(const char *path, bool force, fs_error *err)
{
    if (!path || !path[0]) return fs_error_set(err, FS_ERR_IO, "empty output path");
    char dir[FS_IO_PATH_MAX];
    io__dirname(path, dir);
    struct stat sb;
    if (stat(dir, &sb) != 0)
        return fs_error_set(err, FS_ERR_IO, "output folder \"%s\": %s", dir, strerror(errno));
    if (!S_ISDIR(sb.st_mode)) return fs_error_set(err, FS_ERR_IO, "output folder \"%s\" is not a folder", dir);
    /* the temporary file goes into the folder, then is renamed over the target */
    if (access(dir, W_OK | X_OK) != 0)
        return fs_error_set(err, FS_ERR_IO, "output folder \"%s\" is not writable: %s", dir, strerror(errno));
    if (stat(path, &sb) != 0) {
        if (errno == ENOENT) return FS_OK;
        return fs_error_set(err, FS_ERR_IO, "output \"%s\": %s", path, strerror(errno));
    }
    if (!S_ISREG(sb.st_mode))
        return fs_error_set(err, FS_ERR_IO, "output \"%s\" is %s; only a regular file is ever replaced", path,
                            io__kind(sb.st_mode));
    /* root passes access(W_OK) on a 0444 file: look at the mode bits themselves */
    if (!force && ((sb.st_mode & (S_IWUSR | S_IWGRP | S_IWOTH)) == 0 || access(path, W_OK) != 0))
        return fs_error_set(err, FS_ERR_IO, "output \"%s\" is read-only; not replaced (--force replaces it)", path);
    return FS_OK;
}
