/* fs_base.h - what every subsystem shares and nothing else: the status codes and the error report
 * (file, line:column, JSON path, message) that every fallible call of the engine fills in.
 * It depends on nothing, so a subsystem that only needs errors (engine/image) does not pull in the
 * world model. */
#ifndef FS_BASE_H
#define FS_BASE_H

#include <stddef.h>

typedef enum fs_status {
    FS_OK = 0,
    FS_ERR_IO,        /* a file could not be read or written */
    FS_ERR_SYNTAX,    /* JSON syntax */
    FS_ERR_SCHEMA,    /* wrong type, missing or unknown key */
    FS_ERR_VALUE,     /* right type, bad value (NaN, zero size, out of range index, ...) */
    FS_ERR_LIMIT,     /* beyond a stated limit */
    FS_ERR_GEOMETRY,  /* non-convex, non-planar, patches not congruent, poses disagree, ... */
    FS_ERR_REFERENCE, /* an unknown name */
    FS_ERR_DEVICE,    /* Vulkan / GPU */
    FS_ERR_NOMEM,
    FS_ERR_INTERNAL
} fs_status;

/* An error report: a message and, where known, where it came from (file, line, column, JSON path). */
typedef struct fs_error {
    fs_status status;
    char file[256];
    int line, column; /* 0 when unknown */
    char path[256];   /* JSON path like $.doors[2].b.facet, empty when unknown */
    char msg[768];    /* "expected ..., found ..." */
} fs_error;

/* Set an error (printf-style message); returns status so callers can `return fs_error_set(...)`. */
fs_status fs_error_set(fs_error *err, fs_status status, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
/* Format as "file:line:column: path: message" leaving out the parts that are unknown. */
void fs_error_format(const fs_error *err, char *out, size_t out_size);
const char *fs_status_name(fs_status s);

#endif
