/* level_local.h - private to engine/level: the parse context (the JSON path being read, for error
 * reports) and the typed getters that every part of the loader uses. Not installed, not public. */
#ifndef LEVEL_LOCAL_H
#define LEVEL_LOCAL_H

#include <jansson.h>
#include <stdbool.h>
#include <stddef.h>

#include "fs_level.h"

#define LEVEL__MAX_DEPTH 16

/* One step of a JSON path: an object key (key != NULL, owned by the json tree) or an array index. */
typedef struct level__seg {
    const char *key;
    int index;
} level__seg;

typedef struct level__ctx {
    fs_error *err;
    const char *file; /* err->file */
    const char *text; /* the document, to turn a path into line:column (may be NULL) */
    size_t text_len;
    fs_world *w;
    int m; /* manifold_dim */
    int n; /* embedding_dim, 0 without poses */
    level__seg segs[LEVEL__MAX_DEPTH];
    int depth;               /* may exceed LEVEL__MAX_DEPTH; deeper steps are not recorded */
    const char *content_dir; /* --content DIR, or NULL: the marker rule of fs_io_content_root */
    char content_root[4096]; /* canonical content root, found at the first asset path ("" until then) */
    /* Doors leaving each facet so far, FS_MAX_FACETS per polytope, while the doors are read (so the
     * per-facet limit is checked without scanning every door: 10,000-room levels load in linear
     * time); NULL outside that. */
    unsigned char *facet_doors;
} level__ctx;

/* A closed or open interval for number checks. */
typedef struct level__range {
    double lo, hi;
    bool lo_open, hi_open;
} level__range;

#define LEVEL__RANGE(lo, hi) ((level__range){ (lo), (hi), false, false })
#define LEVEL__POSITIVE(hi) ((level__range){ 0.0, (hi), true, false })
#define LEVEL__COORD LEVEL__RANGE(-FS_LEVEL_MAX_COORD, FS_LEVEL_MAX_COORD)

/* ---- path ---- */
void level__push_key(level__ctx *c, const char *key);
void level__push_index(level__ctx *c, int index);
void level__pop(level__ctx *c);
/* "$.polytopes[2].box" (keys that are not identifiers as ["4"]). */
void level__path_string(const level__seg *segs, int depth, char *out, size_t out_size);

/* ---- errors ---- */
/* Report an error at the current path: fills err (status, file, path, line:column when the path
 * can be found in the text, message) and returns status. */
fs_status level__fail(level__ctx *c, fs_status status, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
/* A builder already wrote status and message into err: add file, current path and position. */
fs_status level__wrap(level__ctx *c, fs_status status);
/* Put a formatted prefix in front of err->msg (cutting the end if it no longer fits). */
void level__prefix(fs_error *e, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
/* Where a path points in the text (1-based line and column, counted like jansson: one column per
 * UTF-8 character). Returns false when the text is unavailable or the path is not found. */
bool level__locate(const char *text, size_t len, const level__seg *segs, int depth, int *line, int *column);

/* ---- values ---- */
/* Short description of a value for "found ..." ("the string \"nan\"", "an array of 3 elements"). */
void level__describe(const json_t *j, char *out, size_t out_size);
/* Name closest to `word` among candidates seen so far; call for each candidate, then read *best.
 * Only plausible typos count (edit distance <= max(1, len/3), or equal ignoring case). */
void level__consider(const char *word, const char *cand, const char **best, int *best_dist);
/* Fails on any key of obj not in `allowed` (NULL-terminated), suggesting the closest allowed one. */
fs_status level__check_keys(level__ctx *c, const json_t *obj, const char *const *allowed, const char *what);
fs_status level__missing(level__ctx *c, const char *key, const char *what);

fs_status level__expect_object(level__ctx *c, const json_t *j, const char *what);
fs_status level__expect_array(level__ctx *c, const json_t *j, size_t min, size_t max, const char *what);
/* A finite number in range (JSON integers count as numbers). */
fs_status level__num(level__ctx *c, const json_t *j, level__range r, double *out);
/* An integer in [lo, hi]; a real with an integral value is accepted (as JSON Schema does). */
fs_status level__int(level__ctx *c, const json_t *j, long long lo, long long hi, int *out);
/* A string of 1..maxlen bytes without control characters. */
fs_status level__str(level__ctx *c, const json_t *j, size_t maxlen, const char *what, const char **out);
/* An array of exactly `count` numbers in range. */
fs_status level__vec(level__ctx *c, const json_t *j, int count, level__range r, double *out);

/* A point or vector of the manifold: exactly m numbers, written to out[0..2] with z = 0 for m = 2. */
fs_status level__point(level__ctx *c, const json_t *j, level__range r, double out[3]);

/* Keyed forms: look up `key` in obj, push it on the path while checking. Absent and not required:
 * the default is written (def may be NULL for strings and vectors: *out untouched, *present false). */
fs_status level__key_num(level__ctx *c, const json_t *obj, const char *key, const char *what, bool required,
                         double def, level__range r, double *out);
fs_status level__key_int(level__ctx *c, const json_t *obj, const char *key, const char *what, bool required,
                         int def, long long lo, long long hi, int *out);
fs_status level__key_str(level__ctx *c, const json_t *obj, const char *key, const char *what, bool required,
                         size_t maxlen, const char **out);
/* An optional true/false: absent leaves *out as it is. */
fs_status level__key_bool(level__ctx *c, const json_t *obj, const char *key, bool *out);
fs_status level__key_vec(level__ctx *c, const json_t *obj, const char *key, const char *what, bool required,
                         int count, level__range r, double *out, bool *present);
fs_status level__key_point(level__ctx *c, const json_t *obj, const char *key, const char *what, bool required,
                           level__range r, double out[3], bool *present);
fs_status level__key_color(level__ctx *c, const json_t *obj, const char *key, const char *what, bool required,
                           const float def[3], level__range r, float out[3]);

#endif
