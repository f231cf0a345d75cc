/* nav_script.c - input scripts (one line per simulation tick, so a replay is exact whatever the frame
 * rate) and the guide definitions of content/levels/<level>.game.json. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>

#include <jansson.h>

#include "fs_io.h"
#include "nav_local.h"

void fs_nav_script_init(fs_nav_script *s, double tick_rate)
{
    memset(s, 0, sizeof *s);
    s->tick_rate = tick_rate > 0 ? tick_rate : 60.0;
}

void fs_nav_script_free(fs_nav_script *s)
{
    free(s->ticks);
    double r = s->tick_rate;
    memset(s, 0, sizeof *s);
    s->tick_rate = r;
}

fs_status fs_nav_script_push(fs_nav_script *s, const fs_nav_input *in, int repeat, fs_error *err)
{
    if (repeat < 1) return FS_OK;
    /* subtract, never add: count + repeat overflows for a repeat near INT_MAX */
    if (repeat > FS_NAV_SCRIPT_MAX_TICKS - s->count)
        return fs_error_set(err, FS_ERR_LIMIT, "input script longer than FS_NAV_SCRIPT_MAX_TICKS (%d ticks): %d ticks "
                                               "so far and a repeat of %d",
                            FS_NAV_SCRIPT_MAX_TICKS, s->count, repeat);
    if (s->count + repeat > s->cap) {
        int nc = s->cap ? s->cap : 1024;
        while (nc < s->count + repeat) nc *= 2; /* <= 2 * FS_NAV_SCRIPT_MAX_TICKS: no overflow */
        if (nc > FS_NAV_SCRIPT_MAX_TICKS) nc = FS_NAV_SCRIPT_MAX_TICKS;
        fs_nav_input *q = realloc(s->ticks, sizeof *q * (size_t)nc);
        if (!q) return fs_error_set(err, FS_ERR_NOMEM, "input script: out of memory");
        s->ticks = q;
        s->cap = nc;
    }
    for (int i = 0; i < repeat; i++) s->ticks[s->count++] = *in;
    return FS_OK;
}

fs_status fs_nav_script_load(const char *path, fs_nav_script *s, fs_error *err)
{
    fs_nav_script_init(s, 60.0);
    /* a regular file of bounded size (not /dev/zero, not a FIFO), checked before reading */
    fs_status cst = fs_io_check_input(path, FS_NAV_SCRIPT_MAX_BYTES, "the input script", NULL, err);
    FILE *f = cst ? NULL : fopen(path, "r");
    if (!f) {
        fs_status st = cst ? cst : fs_error_set(err, FS_ERR_IO, "cannot open input script: %s", strerror(errno));
        if (err) snprintf(err->file, sizeof err->file, "%s", path);
        return st;
    }
    char line[512];
    int lineno = 0;
    bool header = false;
    fs_status st = FS_OK;
    while (fgets(line, sizeof line, f)) {
        lineno++;
        char *hash = strchr(line, '#');
        if (hash) *hash = 0;
        char *p = line;
        while (*p == ' ' || *p == '\t') p++;
        if (*p == 0 || *p == '\n' || *p == '\r') continue;
        if (!header) {
            double rate = 0;
            if (sscanf(p, "foldspace-input/1 %lf", &rate) != 1) {
                st = fs_error_set(err, FS_ERR_SYNTAX, "expected \"foldspace-input/1 <tick_rate>\"");
                break;
            }
            if (!(rate >= 1 && rate <= 10000)) { /* 1e-300 Hz made the step 1e300 s and the player NaN */
                st = fs_error_set(err, FS_ERR_VALUE, "tick rate %g, expected 1..10000 ticks per second", rate);
                break;
            }
            s->tick_rate = rate;
            header = true;
            continue;
        }
        fs_nav_input in = { 0 };
        unsigned buttons = 0;
        int rep = 1, used = 0;
        if (sscanf(p, "%f %f %f %f %f %u%n", &in.fwd, &in.side, &in.up, &in.yaw, &in.pitch, &buttons, &used) != 6) {
            st = fs_error_set(err, FS_ERR_SYNTAX, "expected \"fwd side up yaw pitch buttons [xCOUNT]\"");
            break;
        }
        char *rest = p + used;
        while (*rest == ' ' || *rest == '\t') rest++;
        if (*rest == 'x') {
            char *end = NULL;
            errno = 0;
            long lr = strtol(rest + 1, &end, 10);
            if (end == rest + 1 || lr < 1) {
                st = fs_error_set(err, FS_ERR_SYNTAX, "bad repeat count: expected xCOUNT with COUNT >= 1");
                break;
            }
            if (errno == ERANGE || lr > FS_NAV_SCRIPT_MAX_TICKS) {
                st = fs_error_set(err, FS_ERR_LIMIT, "repeat count over FS_NAV_SCRIPT_MAX_TICKS (%d ticks)",
                                  FS_NAV_SCRIPT_MAX_TICKS);
                break;
            }
            rep = (int)lr;
        }
        if (!isfinite(in.fwd) || !isfinite(in.side) || !isfinite(in.up) || !isfinite(in.yaw) || !isfinite(in.pitch) ||
            fabsf(in.fwd) > 1 || fabsf(in.side) > 1 || fabsf(in.up) > 1) {
            st = fs_error_set(err, FS_ERR_VALUE, "move axes must be finite and in [-1, 1]");
            break;
        }
        in.buttons = buttons;
        if ((st = fs_nav_script_push(s, &in, rep, err))) break;
    }
    fclose(f);
    if (!st && !header) st = fs_error_set(err, FS_ERR_SYNTAX, "empty input script");
    if (st) {
        if (err) {
            snprintf(err->file, sizeof err->file, "%s", path);
            err->line = lineno;
        }
        fs_nav_script_free(s);
    }
    return st;
}

/* Bit for bit, not ==: -0 == 0, and merging a -0 run with a 0 run saved the other run's sign (found by
 * tests/fuzz/fuzz_script). */
static bool script__same(const fs_nav_input *a, const fs_nav_input *b)
{
    const float fa[5] = { a->fwd, a->side, a->up, a->yaw, a->pitch }, fb[5] = { b->fwd, b->side, b->up, b->yaw, b->pitch };
    return memcmp(fa, fb, sizeof fa) == 0 && a->buttons == b->buttons;
}

fs_status fs_nav_script_save(const char *path, const fs_nav_script *s, fs_error *err)
{
    char tmp[1024];
    snprintf(tmp, sizeof tmp, "%s.tmp", path);
    FILE *f = fopen(tmp, "w");
    if (!f) return fs_error_set(err, FS_ERR_IO, "cannot write %s: %s", tmp, strerror(errno));
    fprintf(f, "foldspace-input/1 %.17g\n# fwd side up yaw pitch buttons [xCOUNT]  (buttons: 1 jump, 2 screenshot)\n",
            s->tick_rate);
    for (int i = 0; i < s->count;) {
        int j = i + 1;
        while (j < s->count && script__same(&s->ticks[i], &s->ticks[j])) j++;
        const fs_nav_input *in = &s->ticks[i];
        /* %.9g round-trips a float exactly, so a saved script replays bit for bit */
        fprintf(f, "%.9g %.9g %.9g %.9g %.9g %u", in->fwd, in->side, in->up, in->yaw, in->pitch, in->buttons);
        if (j - i > 1) fprintf(f, " x%d", j - i);
        fputc('\n', f);
        i = j;
    }
    bool bad = ferror(f) != 0;
    if (fclose(f) != 0 || bad) {
        remove(tmp);
        return fs_error_set(err, FS_ERR_IO, "write failed: %s", tmp);
    }
    if (rename(tmp, path) != 0) {
        remove(tmp);
        return fs_error_set(err, FS_ERR_IO, "cannot rename to %s", path);
    }
    return FS_OK;
}

/* ------------------------------------------------------------------ guides */

static fs_status guide__place(json_t *o, const fs_world *w, const char *what, int i, int *room, double pos[3], fs_error *err)
{
    json_t *r = json_object_get(o, "room"), *p = json_object_get(o, "pos");
    if (!json_is_string(r) || !json_is_array(p) || json_array_size(p) != 3)
        return fs_error_set(err, FS_ERR_SCHEMA, "guides[%d].%s: need {\"room\": name, \"pos\": [x, y, z]}", i, what);
    *room = fs_world_find_polytope(w, json_string_value(r));
    if (*room < 0) return fs_error_set(err, FS_ERR_REFERENCE, "guides[%d].%s: unknown room \"%s\"", i, what, json_string_value(r));
    for (int k = 0; k < 3; k++) {
        json_t *v = json_array_get(p, (size_t)k);
        if (!json_is_number(v)) return fs_error_set(err, FS_ERR_SCHEMA, "guides[%d].%s.pos[%d]: expected a number", i, what, k);
        pos[k] = json_number_value(v);
    }
    if (fs_polytope_sdist(&w->polytopes[*room], pos) > 1e-9)
        return fs_error_set(err, FS_ERR_VALUE, "guides[%d].%s: position outside room \"%s\"", i, what, json_string_value(r));
    return FS_OK;
}

fs_status fs_nav_guides_load(const char *path, const fs_world *w, fs_nav_guide_def *out, int cap, int *count, fs_error *err)
{
    *count = 0;
    json_error_t je;
    fs_status st = fs_io_check_input(path, FS_NAV_SCRIPT_MAX_BYTES, "the game file", NULL, err);
    if (st) {
        if (err) snprintf(err->file, sizeof err->file, "%s", path);
        return st;
    }
    json_t *root = json_load_file(path, JSON_REJECT_DUPLICATES, &je);
    if (!root) {
        st = fs_error_set(err, strstr(je.text, "unable to open") ? FS_ERR_IO : FS_ERR_SYNTAX, "%s", je.text);
        if (err) {
            snprintf(err->file, sizeof err->file, "%s", path);
            err->line = je.line;
            err->column = je.column;
        }
        return st;
    }
    json_t *fmt = json_object_get(root, "format"), *gs = json_object_get(root, "guides");
    if (!json_is_string(fmt) || strcmp(json_string_value(fmt), "foldspace-game/1") != 0) {
        st = fs_error_set(err, FS_ERR_SCHEMA, "expected \"format\": \"foldspace-game/1\"");
    } else if (!json_is_array(gs)) {
        st = fs_error_set(err, FS_ERR_SCHEMA, "expected \"guides\": [...]");
    } else {
        for (size_t i = 0; i < json_array_size(gs) && *count < cap; i++) {
            json_t *g = json_array_get(gs, i);
            fs_nav_guide_def *d = &out[*count];
            memset(d, 0, sizeof *d);
            json_t *nm = json_object_get(g, "name"), *sp = json_object_get(g, "speed");
            snprintf(d->name, sizeof d->name, "%s", json_is_string(nm) ? json_string_value(nm) : "guide");
            d->speed = json_is_number(sp) ? json_number_value(sp) : 0.7;
            if (!(d->speed > 0 && d->speed <= 1)) {
                st = fs_error_set(err, FS_ERR_VALUE, "guides[%zu].speed must be in (0, 1]", i);
                break;
            }
            if ((st = guide__place(json_object_get(g, "start"), w, "start", (int)i, &d->start_room, d->start, err))) break;
            if ((st = guide__place(json_object_get(g, "goal"), w, "goal", (int)i, &d->goal_room, d->goal, err))) break;
            json_t *via = json_object_get(g, "via");
            if (via && (!json_is_array(via) || json_array_size(via) > FS_NAV_MAX_VIA)) {
                st = fs_error_set(err, FS_ERR_SCHEMA, "guides[%zu].via: expected an array of at most %d stops", i, FS_NAV_MAX_VIA);
                break;
            }
            for (size_t k = 0; via && k < json_array_size(via) && st == FS_OK; k++) {
                char what[32];
                snprintf(what, sizeof what, "via[%zu]", k);
                st = guide__place(json_array_get(via, k), w, what, (int)i, &d->via_room[k], d->via[k], err);
                d->nvia = (int)k + 1;
            }
            if (st) break;
            (*count)++;
        }
    }
    if (st && err) snprintf(err->file, sizeof err->file, "%s", path);
    json_decref(root);
    return st;
}
