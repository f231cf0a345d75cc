/* level_json.c - the loader's typed JSON getters, JSON paths, "did you mean" and the path -> line:column
 * locator. Every getter reports "expected X, found Y" at the current path, so the level parser
 * (fs_level_load.c) reads like the format description. */
#include <ctype.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "level_local.h"

/* ---------------------------------------------------------------- path */

void level__push_key(level__ctx *c, const char *key)
{
    if (c->depth < LEVEL__MAX_DEPTH) c->segs[c->depth] = (level__seg){ key, -1 };
    c->depth++;
}

void level__push_index(level__ctx *c, int index)
{
    if (c->depth < LEVEL__MAX_DEPTH) c->segs[c->depth] = (level__seg){ NULL, index };
    c->depth++;
}

void level__pop(level__ctx *c)
{
    if (c->depth > 0) c->depth--;
}

static bool level__is_ident(const char *s)
{
    if (!*s || isdigit((unsigned char)*s)) return false;
    for (; *s; s++)
        if (!isalnum((unsigned char)*s) && *s != '_') return false;
    return true;
}

void level__path_string(const level__seg *segs, int depth, char *out, size_t out_size)
{
    size_t len = 0;
    if (out_size == 0) return;
    out[0] = '\0';
    len += (size_t)snprintf(out, out_size, "$");
    int shown = depth < LEVEL__MAX_DEPTH ? depth : LEVEL__MAX_DEPTH;
    for (int i = 0; i < shown && len < out_size; i++) {
        const level__seg *s = &segs[i];
        if (!s->key)
            len += (size_t)snprintf(out + len, out_size - len, "[%d]", s->index);
        else if (level__is_ident(s->key))
            len += (size_t)snprintf(out + len, out_size - len, ".%s", s->key);
        else
            len += (size_t)snprintf(out + len, out_size - len, "[\"%s\"]", s->key);
    }
}

/* ---------------------------------------------------------------- errors */

static void level__fill_where(level__ctx *c)
{
    fs_error *e = c->err;
    snprintf(e->file, sizeof e->file, "%s", c->file ? c->file : "");
    level__path_string(c->segs, c->depth, e->path, sizeof e->path);
    e->line = e->column = 0;
    int depth = c->depth < LEVEL__MAX_DEPTH ? c->depth : LEVEL__MAX_DEPTH;
    if (c->text) level__locate(c->text, c->text_len, c->segs, depth, &e->line, &e->column);
}

fs_status level__fail(level__ctx *c, fs_status status, const char *fmt, ...)
{
    fs_error *e = c->err;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(e->msg, sizeof e->msg, fmt, ap);
    va_end(ap);
    e->status = status;
    level__fill_where(c);
    return status;
}

fs_status level__wrap(level__ctx *c, fs_status status)
{
    /* A builder that failed without saying why would leave a blank report: say so instead. */
    if (c->err->msg[0] == '\0') snprintf(c->err->msg, sizeof c->err->msg, "%s", fs_status_name(status));
    c->err->status = status;
    level__fill_where(c);
    return status;
}

void level__prefix(fs_error *e, const char *fmt, ...)
{
    char pre[256];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(pre, sizeof pre, fmt, ap);
    va_end(ap);
    size_t lp = strlen(pre), lm = strlen(e->msg), cap = sizeof e->msg;
    if (lp >= cap) lp = cap - 1;
    if (lp + lm >= cap) lm = cap - 1 - lp; /* the end of the old message is what gets cut */
    memmove(e->msg + lp, e->msg, lm);
    memcpy(e->msg, pre, lp);
    e->msg[lp + lm] = '\0';
}

/* ---------------------------------------------------------------- locator */

/* A forgiving scanner over text that jansson has already accepted, so it need not diagnose. */
typedef struct level__scan {
    const char *s;
    size_t len, pos;
} level__scan;

static void level__ws(level__scan *k)
{
    while (k->pos < k->len && (k->s[k->pos] == ' ' || k->s[k->pos] == '\t' || k->s[k->pos] == '\n' ||
                               k->s[k->pos] == '\r'))
        k->pos++;
}

/* Skip a string starting at '"'; returns the raw bytes between the quotes. */
static void level__skip_string(level__scan *k, size_t *raw_start, size_t *raw_len)
{
    k->pos++; /* opening quote */
    size_t start = k->pos;
    while (k->pos < k->len && k->s[k->pos] != '"') {
        if (k->s[k->pos] == '\\') k->pos++;
        k->pos++;
    }
    if (raw_start) *raw_start = start;
    if (raw_len) *raw_len = (k->pos <= k->len ? k->pos : k->len) - start;
    if (k->pos < k->len) k->pos++; /* closing quote */
}

static void level__skip_value(level__scan *k)
{
    level__ws(k);
    if (k->pos >= k->len) return;
    char ch = k->s[k->pos];
    if (ch == '"') {
        level__skip_string(k, NULL, NULL);
    } else if (ch == '{' || ch == '[') {
        int nest = 0;
        while (k->pos < k->len) {
            ch = k->s[k->pos];
            if (ch == '"') {
                level__skip_string(k, NULL, NULL);
                continue;
            }
            if (ch == '{' || ch == '[') nest++;
            if (ch == '}' || ch == ']') {
                nest--;
                if (nest == 0) {
                    k->pos++;
                    return;
                }
            }
            k->pos++;
        }
    } else {
        while (k->pos < k->len && !strchr(",]} \t\r\n", k->s[k->pos])) k->pos++;
    }
}

bool level__locate(const char *text, size_t len, const level__seg *segs, int depth, int *line, int *column)
{
    level__scan k = { text, len, 0 };
    level__ws(&k);
    for (int d = 0; d < depth; d++) {
        level__ws(&k);
        if (k.pos >= k.len) return false;
        const level__seg *sg = &segs[d];
        if (sg->key) {
            if (k.s[k.pos] != '{') return false;
            k.pos++;
            bool found = false;
            for (;;) {
                level__ws(&k);
                if (k.pos >= k.len || k.s[k.pos] != '"') return false;
                size_t ks, kl;
                level__skip_string(&k, &ks, &kl);
                /* Keys with escapes are compared raw: such keys do not occur in the format. */
                bool match = kl == strlen(sg->key) && memcmp(k.s + ks, sg->key, kl) == 0;
                level__ws(&k);
                if (k.pos < k.len && k.s[k.pos] == ':') k.pos++;
                level__ws(&k);
                if (match) {
                    found = true;
                    break;
                }
                level__skip_value(&k);
                level__ws(&k);
                if (k.pos < k.len && k.s[k.pos] == ',') {
                    k.pos++;
                    continue;
                }
                return false;
            }
            if (!found) return false;
        } else {
            if (k.s[k.pos] != '[') return false;
            k.pos++;
            for (int i = 0; i < sg->index; i++) {
                level__skip_value(&k);
                level__ws(&k);
                if (k.pos < k.len && k.s[k.pos] == ',') k.pos++;
                else return false;
            }
            level__ws(&k);
        }
    }
    if (k.pos >= k.len) return false;
    int ln = 1, col = 1;
    for (size_t i = 0; i < k.pos; i++) {
        unsigned char ch = (unsigned char)text[i];
        if (ch == '\n') {
            ln++;
            col = 1;
        } else if ((ch & 0xC0) != 0x80) col++;
    }
    *line = ln;
    *column = col;
    return true;
}

/* ---------------------------------------------------------------- values */

void level__describe(const json_t *j, char *out, size_t out_size)
{
    if (!j) {
        snprintf(out, out_size, "nothing");
        return;
    }
    switch (json_typeof(j)) {
    case JSON_OBJECT: snprintf(out, out_size, "an object"); break;
    case JSON_ARRAY:
        snprintf(out, out_size, "an array of %zu element%s", json_array_size(j), json_array_size(j) == 1 ? "" : "s");
        break;
    case JSON_STRING: {
        const char *s = json_string_value(j);
        size_t l = strlen(s);
        if (l <= 40) snprintf(out, out_size, "the string \"%s\"", s);
        else snprintf(out, out_size, "the string \"%.37s...\"", s);
        break;
    }
    case JSON_INTEGER: snprintf(out, out_size, "%" JSON_INTEGER_FORMAT, json_integer_value(j)); break;
    case JSON_REAL: snprintf(out, out_size, "%.9g", json_real_value(j)); break;
    case JSON_TRUE: snprintf(out, out_size, "true"); break;
    case JSON_FALSE: snprintf(out, out_size, "false"); break;
    case JSON_NULL: snprintf(out, out_size, "null"); break;
    }
}

static int level__edit_distance(const char *a, const char *b)
{
    /* Optimal string alignment (Levenshtein plus adjacent swaps: "bleu" is one step from "blue") over
     * short names; longer words never count as typos of each other. */
    enum { MAXL = 64 };
    size_t la = strlen(a), lb = strlen(b);
    if (la >= MAXL || lb >= MAXL) return 1000;
    int d[MAXL + 1][MAXL + 1];
    for (size_t i = 0; i <= la; i++) d[i][0] = (int)i;
    for (size_t j = 0; j <= lb; j++) d[0][j] = (int)j;
    for (size_t i = 1; i <= la; i++)
        for (size_t j = 1; j <= lb; j++) {
            int cost = a[i - 1] == b[j - 1] ? 0 : 1;
            int v = d[i - 1][j - 1] + cost;
            if (d[i - 1][j] + 1 < v) v = d[i - 1][j] + 1;
            if (d[i][j - 1] + 1 < v) v = d[i][j - 1] + 1;
            if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] && d[i - 2][j - 2] + 1 < v)
                v = d[i - 2][j - 2] + 1;
            d[i][j] = v;
        }
    return d[la][lb];
}

void level__consider(const char *word, const char *cand, const char **best, int *best_dist)
{
    size_t lw = strlen(word);
    int limit = (int)(lw / 3) > 1 ? (int)(lw / 3) : 1;
    int d = level__edit_distance(word, cand);
    if (d > limit) {
        /* "Material" for "material", "RED" for "red". */
        size_t lc = strlen(cand);
        bool same = lc == lw;
        for (size_t i = 0; same && i < lw; i++)
            if (tolower((unsigned char)word[i]) != tolower((unsigned char)cand[i])) same = false;
        if (!same) return;
        d = limit;
    }
    if (!*best || d < *best_dist) {
        *best = cand;
        *best_dist = d;
    }
}

fs_status level__check_keys(level__ctx *c, const json_t *obj, const char *const *allowed, const char *what)
{
    const char *key;
    json_t *val;
    json_object_foreach((json_t *)obj, key, val)
    {
        bool ok = false;
        for (const char *const *a = allowed; *a; a++)
            if (strcmp(*a, key) == 0) {
                ok = true;
                break;
            }
        if (ok) continue;
        const char *best = NULL;
        int bd = 0;
        char list[384];
        size_t len = 0;
        list[0] = '\0';
        for (const char *const *a = allowed; *a; a++) {
            level__consider(key, *a, &best, &bd);
            if (len < sizeof list)
                len += (size_t)snprintf(list + len, sizeof list - len, "%s%s", a == allowed ? "" : ", ", *a);
        }
        level__push_key(c, key);
        fs_status st;
        if (best)
            st = level__fail(c, FS_ERR_SCHEMA, "unknown key \"%s\" in %s: did you mean \"%s\"? (allowed: %s)", key,
                             what, best, list);
        else
            st = level__fail(c, FS_ERR_SCHEMA, "unknown key \"%s\" in %s (allowed: %s)", key, what, list);
        level__pop(c);
        return st;
    }
    return FS_OK;
}

fs_status level__missing(level__ctx *c, const char *key, const char *what)
{
    return level__fail(c, FS_ERR_SCHEMA, "missing required key \"%s\" in %s", key, what);
}

fs_status level__expect_object(level__ctx *c, const json_t *j, const char *what)
{
    if (json_is_object(j)) return FS_OK;
    char found[96];
    level__describe(j, found, sizeof found);
    return level__fail(c, FS_ERR_SCHEMA, "expected %s (a JSON object), found %s", what, found);
}

fs_status level__expect_array(level__ctx *c, const json_t *j, size_t min, size_t max, const char *what)
{
    char found[96];
    if (!json_is_array(j)) {
        level__describe(j, found, sizeof found);
        return level__fail(c, FS_ERR_SCHEMA, "expected %s (an array), found %s", what, found);
    }
    size_t nn = json_array_size(j);
    if (nn >= min && nn <= max) return FS_OK;
    if (min == max)
        return level__fail(c, FS_ERR_VALUE, "expected %s with exactly %zu element%s, found %zu", what, min,
                           min == 1 ? "" : "s", nn);
    if (nn < min)
        return level__fail(c, FS_ERR_VALUE, "expected %s with at least %zu element%s, found %zu", what, min,
                           min == 1 ? "" : "s", nn);
    return level__fail(c, FS_ERR_VALUE, "expected %s with at most %zu elements, found %zu", what, max, nn);
}

static bool level__looks_nonfinite(const char *s)
{
    /* Strings people write for numbers JSON cannot hold. */
    static const char *const words[] = { "nan", "+nan", "-nan", "inf", "+inf", "-inf", "infinity", "+infinity",
                                         "-infinity", NULL };
    for (const char *const *w = words; *w; w++) {
        size_t l = strlen(*w);
        if (strlen(s) != l) continue;
        bool eq = true;
        for (size_t i = 0; i < l && eq; i++)
            if (tolower((unsigned char)s[i]) != (*w)[i]) eq = false;
        if (eq) return true;
    }
    return false;
}

static void level__range_string(level__range r, char *out, size_t out_size)
{
    snprintf(out, out_size, "%c%.9g, %.9g%c", r.lo_open ? '(' : '[', r.lo, r.hi, r.hi_open ? ')' : ']');
}

fs_status level__num(level__ctx *c, const json_t *j, level__range r, double *out)
{
    char found[96];
    if (json_is_string(j) && level__looks_nonfinite(json_string_value(j)))
        return level__fail(c, FS_ERR_VALUE,
                           "expected a finite number, found the string \"%s\" (JSON has no NaN or infinity, and "
                           "numbers are never quoted)",
                           json_string_value(j));
    if (!json_is_number(j)) {
        level__describe(j, found, sizeof found);
        return level__fail(c, FS_ERR_SCHEMA, "expected a number, found %s", found);
    }
    double v = json_number_value(j);
    if (!isfinite(v)) /* jansson refuses these in syntax; kept so no path lets one through */
        return level__fail(c, FS_ERR_VALUE, "expected a finite number, found %g", v);
    bool below = r.lo_open ? !(v > r.lo) : !(v >= r.lo);
    bool above = r.hi_open ? !(v < r.hi) : !(v <= r.hi);
    if (below || above) {
        char rs[96];
        level__range_string(r, rs, sizeof rs);
        return level__fail(c, FS_ERR_VALUE, "expected a number in %s, found %.9g", rs, v);
    }
    *out = v;
    return FS_OK;
}

fs_status level__int(level__ctx *c, const json_t *j, long long lo, long long hi, int *out)
{
    char found[96];
    long long v;
    if (json_is_integer(j)) {
        v = (long long)json_integer_value(j);
    } else if (json_is_real(j) && json_real_value(j) == floor(json_real_value(j)) &&
               fabs(json_real_value(j)) < 9e15) {
        v = (long long)json_real_value(j);
    } else {
        level__describe(j, found, sizeof found);
        return level__fail(c, FS_ERR_SCHEMA, "expected an integer, found %s", found);
    }
    if (v < lo || v > hi)
        return level__fail(c, FS_ERR_VALUE, "expected an integer in [%lld, %lld], found %lld", lo, hi, v);
    *out = (int)v;
    return FS_OK;
}

fs_status level__str(level__ctx *c, const json_t *j, size_t maxlen, const char *what, const char **out)
{
    char found[96];
    if (!json_is_string(j)) {
        level__describe(j, found, sizeof found);
        return level__fail(c, FS_ERR_SCHEMA, "expected %s (a string), found %s", what, found);
    }
    const char *s = json_string_value(j);
    size_t l = strlen(s);
    if (l == 0) return level__fail(c, FS_ERR_VALUE, "expected %s, found an empty string", what);
    if (l > maxlen)
        return level__fail(c, FS_ERR_LIMIT, "%s is %zu bytes long, the limit is %zu", what, l, maxlen);
    for (size_t i = 0; i < l; i++)
        if ((unsigned char)s[i] < 0x20)
            return level__fail(c, FS_ERR_VALUE, "%s contains a control character (byte %zu)", what, i);
    *out = s;
    return FS_OK;
}

fs_status level__vec(level__ctx *c, const json_t *j, int count, level__range r, double *out)
{
    char found[96];
    if (!json_is_array(j)) {
        level__describe(j, found, sizeof found);
        return level__fail(c, FS_ERR_SCHEMA, "expected an array of %d numbers, found %s", count, found);
    }
    if ((int)json_array_size(j) != count)
        return level__fail(c, FS_ERR_VALUE, "expected an array of %d numbers, found an array of %zu", count,
                           json_array_size(j));
    for (int i = 0; i < count; i++) {
        level__push_index(c, i);
        fs_status st = level__num(c, json_array_get(j, (size_t)i), r, &out[i]);
        level__pop(c);
        if (st) return st;
    }
    return FS_OK;
}

/* ---------------------------------------------------------------- keyed forms */

fs_status level__key_num(level__ctx *c, const json_t *obj, const char *key, const char *what, bool required,
                         double def, level__range r, double *out)
{
    json_t *v = json_object_get(obj, key);
    if (!v) {
        if (required) return level__missing(c, key, what);
        *out = def;
        return FS_OK;
    }
    level__push_key(c, key);
    fs_status st = level__num(c, v, r, out);
    level__pop(c);
    return st;
}

fs_status level__key_bool(level__ctx *c, const json_t *obj, const char *key, bool *out)
{
    json_t *v = json_object_get(obj, key);
    if (!v) return FS_OK;
    level__push_key(c, key);
    fs_status st = FS_OK;
    if (json_is_boolean(v)) {
        *out = json_is_true(v);
    } else {
        char found[96];
        level__describe(v, found, sizeof found);
        st = level__fail(c, FS_ERR_SCHEMA, "expected true or false for \"%s\", found %s", key, found);
    }
    level__pop(c);
    return st;
}

fs_status level__key_int(level__ctx *c, const json_t *obj, const char *key, const char *what, bool required,
                         int def, long long lo, long long hi, int *out)
{
    json_t *v = json_object_get(obj, key);
    if (!v) {
        if (required) return level__missing(c, key, what);
        *out = def;
        return FS_OK;
    }
    level__push_key(c, key);
    fs_status st = level__int(c, v, lo, hi, out);
    level__pop(c);
    return st;
}

fs_status level__key_str(level__ctx *c, const json_t *obj, const char *key, const char *what, bool required,
                         size_t maxlen, const char **out)
{
    json_t *v = json_object_get(obj, key);
    if (!v) {
        if (required) return level__missing(c, key, what);
        *out = NULL;
        return FS_OK;
    }
    char desc[96];
    snprintf(desc, sizeof desc, "%s of %s", key, what);
    level__push_key(c, key);
    fs_status st = level__str(c, v, maxlen, desc, out);
    level__pop(c);
    return st;
}

fs_status level__key_vec(level__ctx *c, const json_t *obj, const char *key, const char *what, bool required,
                         int count, level__range r, double *out, bool *present)
{
    json_t *v = json_object_get(obj, key);
    if (present) *present = v != NULL;
    if (!v) return required ? level__missing(c, key, what) : FS_OK;
    level__push_key(c, key);
    fs_status st = level__vec(c, v, count, r, out);
    level__pop(c);
    return st;
}

fs_status level__key_color(level__ctx *c, const json_t *obj, const char *key, const char *what, bool required,
                           const float def[3], level__range r, float out[3])
{
    double v[3];
    bool present;
    fs_status st = level__key_vec(c, obj, key, what, required, 3, r, v, &present);
    if (st) return st;
    for (int i = 0; i < 3; i++) out[i] = present ? (float)v[i] : def[i];
    return FS_OK;
}

fs_status level__point(level__ctx *c, const json_t *j, level__range r, double out[3])
{
    char found[96];
    out[0] = out[1] = out[2] = 0.0;
    if (json_is_array(j) && (int)json_array_size(j) != c->m) {
        level__describe(j, found, sizeof found);
        return level__fail(c, FS_ERR_VALUE, "expected %d coordinates (manifold_dim is %d), found %s", c->m, c->m,
                           found);
    }
    return level__vec(c, j, c->m, r, out);
}

fs_status level__key_point(level__ctx *c, const json_t *obj, const char *key, const char *what, bool required,
                           level__range r, double out[3], bool *present)
{
    json_t *v = json_object_get(obj, key);
    if (present) *present = v != NULL;
    if (!v) return required ? level__missing(c, key, what) : FS_OK;
    level__push_key(c, key);
    fs_status st = level__point(c, v, r, out);
    level__pop(c);
    return st;
}
