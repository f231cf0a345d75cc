/* fs_base.c - the error report shared by every subsystem. */
#include "fs_base.h"

#include <stdarg.h>
#include <stdio.h>

fs_status fs_error_set(fs_error *err, fs_status status, const char *fmt, ...)
{
    if (err) {
        err->status = status;
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(err->msg, sizeof err->msg, fmt, ap);
        va_end(ap);
    }
    return status;
}

void fs_error_format(const fs_error *err, char *out, size_t out_size)
{
    size_t k = 0;
    out[0] = 0;
    if (err->file[0]) {
        if (err->line > 0)
            k += (size_t)snprintf(out + k, out_size - k, "%s:%d:%d: ", err->file, err->line, err->column);
        else
            k += (size_t)snprintf(out + k, out_size - k, "%s: ", err->file);
    }
    if (k < out_size && err->path[0])
        k += (size_t)snprintf(out + k, out_size - k, "at %s: ", err->path);
    if (k < out_size)
        snprintf(out + k, out_size - k, "%s", err->msg);
}

const char *fs_status_name(fs_status s)
{
    switch (s) {
    case FS_OK: return "ok";
    case FS_ERR_IO: return "io error";
    case FS_ERR_SYNTAX: return "syntax error";
    case FS_ERR_SCHEMA: return "schema error";
    case FS_ERR_VALUE: return "bad value";
    case FS_ERR_LIMIT: return "limit exceeded";
    case FS_ERR_GEOMETRY: return "geometry error";
    case FS_ERR_REFERENCE: return "unknown name";
    case FS_ERR_DEVICE: return "device error";
    case FS_ERR_NOMEM: return "out of memory";
    case FS_ERR_INTERNAL: return "internal error";
    }
    return "unknown status";
}
