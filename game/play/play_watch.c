/* play_watch.c - `play --watch`: hot reload. The files to watch come from the loaded world (its
 * sources: the level, its mesh files, skies and whatever else the loader read) plus the guides'
 * LEVEL.game.json; each is polled by its stat signature (device, inode, size, mtime, ctime, or
 * absence). A change reloads the level: in the window on a worker thread (reading the JSON and the
 * meshes, the collision world and the guides' graph), the frames going on with the old world and
 * "RELOADING" on the HUD; the GPU scene of the new world is then made on the frame thread (the
 * tracer's device is driven from there) and the worlds swapped (play_game_adopt). Headless, the
 * whole reload happens at the start of the tick that follows the change, so a test that edits the
 * level between ticks (the --wait-at hook) sees the new world from a stated tick on. A level that
 * fails to load leaves the running world alone: the error goes to stderr and stays on the HUD. */
#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <time.h>

#include "play_local.h"

typedef struct watch__sig {
    bool exists;
    dev_t dev;
    ino_t ino;
    off_t size;
    long long mtime_s, mtime_ns, ctime_s, ctime_ns;
} watch__sig;

struct play_watch {
    int n;
    char **paths;
    watch__sig *sig;  /* as the running world was read (or last tried) */
    watch__sig *seen; /* window: at the last poll, for the debounce */
    bool pending;     /* window: seen differs from sig; reload when it holds still */
    double next_poll;
    /* the worker (window) */
    pthread_t thread;
    bool running;     /* a worker was started and not joined */
    atomic_bool done; /* it has finished: result, st and err are ready */
    bool ready;       /* joined and loaded: adopt at the next poll, after a frame saying so */
    play_level result;
    fs_status st;
    fs_error err;
    play_opts opts;
    double radius;
    char changed[1100]; /* the first file seen changed */
    double load_s;      /* the worker's time: level, meshes, collision, guides */
    bool sync;          /* this load ran in the tick (headless) */
};

static double watch__now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static void watch__stat(const char *path, watch__sig *s)
{
    struct stat st;
    memset(s, 0, sizeof *s);
    if (stat(path, &st) != 0) return;
    s->exists = true;
    s->dev = st.st_dev;
    s->ino = st.st_ino;
    s->size = st.st_size;
    s->mtime_s = (long long)st.st_mtim.tv_sec;
    s->mtime_ns = st.st_mtim.tv_nsec;
    s->ctime_s = (long long)st.st_ctim.tv_sec;
    s->ctime_ns = st.st_ctim.tv_nsec;
}

static bool watch__same(const watch__sig *a, const watch__sig *b)
{
    if (a->exists != b->exists) return false;
    if (!a->exists) return true;
    return a->dev == b->dev && a->ino == b->ino && a->size == b->size && a->mtime_s == b->mtime_s &&
           a->mtime_ns == b->mtime_ns && a->ctime_s == b->ctime_s && a->ctime_ns == b->ctime_ns;
}

static void watch__clear(play_watch *w)
{
    for (int i = 0; i < w->n; i++) free(w->paths[i]);
    free(w->paths);
    free(w->sig);
    free(w->seen);
    w->paths = NULL;
    w->sig = w->seen = NULL;
    w->n = 0;
    w->pending = false;
}

/* The watch list of a world: its sources and the guides' file. A file already watched keeps its
 * signature (taken before the reload started, so an edit made during a load is not missed); a new
 * one is taken now. */
static fs_status watch__set(play_watch *w, const fs_world *world, const char *guides_path, fs_error *err)
{
    int n = world->nsources + 1;
    char **paths = calloc((size_t)n, sizeof *paths);
    watch__sig *sig = calloc((size_t)n, sizeof *sig), *seen = calloc((size_t)n, sizeof *seen);
    bool ok = paths && sig && seen;
    for (int i = 0; ok && i < n; i++) {
        const char *p = i < world->nsources ? world->sources[i] : guides_path;
        ok = (paths[i] = malloc(strlen(p) + 1)) != NULL;
        if (!ok) break;
        strcpy(paths[i], p);
        int old = -1;
        for (int k = 0; k < w->n; k++)
            if (!strcmp(w->paths[k], p)) old = k;
        if (old >= 0) sig[i] = w->sig[old];
        else watch__stat(p, &sig[i]);
        seen[i] = sig[i];
    }
    if (!ok) {
        for (int i = 0; paths && i < n; i++) free(paths[i]);
        free(paths);
        free(sig);
        free(seen);
        return fs_error_set(err, FS_ERR_NOMEM, "out of memory (the watch list)");
    }
    watch__clear(w);
    w->n = n;
    w->paths = paths;
    w->sig = sig;
    w->seen = seen;
    return FS_OK;
}

fs_status play_watch_create(play_game *g, const play_opts *o, fs_error *err)
{
    play_watch *w = calloc(1, sizeof *w);
    if (!w) return fs_error_set(err, FS_ERR_NOMEM, "out of memory");
    w->opts = *o;
    w->radius = g->bp.radius;
    char gp[1200];
    play_guides_path(o->level, gp, sizeof gp);
    fs_status st = watch__set(w, g->w, gp, err);
    if (st != FS_OK) {
        free(w);
        return st;
    }
    g->watch = w;
    if (!o->quiet) {
        printf("watch: %d file%s (", w->n, w->n == 1 ? "" : "s");
        for (int i = 0; i < w->n; i++) printf("%s%s%s", i ? ", " : "", w->paths[i], w->sig[i].exists ? "" : " (absent)");
        printf(")\n");
        fflush(stdout);
    }
    return FS_OK;
}

void play_watch_destroy(play_watch *w)
{
    if (!w) return;
    if (w->running) pthread_join(w->thread, NULL);
    play_level_free(&w->result);
    watch__clear(w);
    free(w);
}

static void *watch__worker(void *arg)
{
    play_watch *w = arg;
    double t0 = watch__now();
    w->st = play_level_load(&w->opts, w->radius, &w->result, &w->err);
    w->load_s = watch__now() - t0;
    atomic_store(&w->done, true);
    return NULL;
}

static const char *watch__base(const char *p)
{
    const char *b = strrchr(p, '/');
    return b ? b + 1 : p;
}

/* The loaded level (w->result, w->st, w->err) into the game, or the error reported. */
static void watch__finish(play_game *g, play_watch *w, fs_gpu_present_timing *flushed, int cap, int *nflushed)
{
    unsigned long long tick = (unsigned long long)g->player.ticks;
    char msg[1400], note[400];
    fs_status st = w->st;
    fs_error err = w->err;
    if (st == FS_OK) {
        char gp[1200];
        snprintf(gp, sizeof gp, "%s", w->result.guides_path);
        double t0 = watch__now();
        st = play_game_adopt(g, &w->result, flushed, cap, nflushed, note, sizeof note, &err);
        double adopt_s = watch__now() - t0;
        if (st == FS_OK) {
            fs_error serr = { 0 };
            if (watch__set(w, g->w, gp, &serr) != FS_OK) fprintf(stderr, "play: --watch: %s\n", serr.msg);
            const fs_world *nw = g->w;
            printf("reload: after tick %llu: %s reloaded (%d polytope%s, %d door%s, %d object%s, %d triangle%s); the new world from tick %llu; "
                   "%s; took %.3f s to load (%s) + %.3f s for the GPU scene (frame thread)\n",
                   tick, w->opts.level, nw->npolytopes,
                   nw->npolytopes == 1 ? "" : "s", nw->ndoors / 2, nw->ndoors / 2 == 1 ? "" : "s", nw->nobjects, nw->nobjects == 1 ? "" : "s",
                   nw->ntris, nw->ntris == 1 ? "" : "s", tick + 1, note, w->load_s, w->sync ? "in the tick" : "worker thread", adopt_s);
            fflush(stdout);
            snprintf(g->hud_reload, sizeof g->hud_reload, "RELOADED %.60s AT TICK %llu: %.200s", watch__base(w->opts.level), tick, note);
            g->hud_reload_until = g->player.ticks + (uint64_t)(3.0 / g->clock.dt); /* 3 s of simulation */
            g->hud_error[0] = '\0';
            return;
        }
    }
    play_level_free(&w->result);
    fs_error_format(&err, msg, sizeof msg);
    fprintf(stderr, "play: reload after tick %llu failed, the running world is kept: %s\n", tick, msg);
    printf("reload: after tick %llu: failed, the running world is kept\n", tick);
    fflush(stdout);
    snprintf(g->hud_error, sizeof g->hud_error, "RELOAD FAILED, WORLD KEPT: %.560s", msg);
    g->hud_reload[0] = '\0';
}

void play_watch_poll(play_game *g, const play_opts *o, bool sync, double now_s, fs_gpu_present_timing *flushed, int cap,
                     int *nflushed)
{
    if (nflushed) *nflushed = 0;
    play_watch *w = g->watch;
    if (!w) return;
    if (w->ready) {
        /* the frame before this one said that the scene is being made */
        w->ready = false;
        watch__finish(g, w, flushed, cap, nflushed);
        return;
    }
    if (w->running) {
        if (!atomic_load(&w->done)) return;
        pthread_join(w->thread, NULL);
        w->running = false;
        if (w->st == FS_OK && g->gpu) {
            w->ready = true;
            snprintf(g->hud_reload, sizeof g->hud_reload, "RELOADING %.100s: LIGHT PATHS AND SCENE UPLOAD", watch__base(w->opts.level));
            g->hud_reload_until = 0;
        } else {
            watch__finish(g, w, flushed, cap, nflushed);
        }
        return;
    }
    if (!sync) {
        if (now_s < w->next_poll) return;
        w->next_poll = now_s + 0.25;
    }
    int first = -1;
    bool still = true;
    for (int i = 0; i < w->n; i++) {
        watch__sig cur;
        watch__stat(w->paths[i], &cur);
        if (!watch__same(&cur, &w->sig[i]) && first < 0) first = i;
        if (!watch__same(&cur, &w->seen[i])) still = false;
        w->seen[i] = cur;
    }
    if (first < 0) {
        w->pending = false;
        return;
    }
    /* window: wait until the change holds still for one poll (an editor may be writing it) */
    if (!sync && (!w->pending || !still)) {
        w->pending = true;
        return;
    }
    w->pending = false;
    snprintf(w->changed, sizeof w->changed, "%s", w->paths[first]);
    /* the signatures of this load: an edit during the load is seen at the next poll */
    for (int i = 0; i < w->n; i++) w->sig[i] = w->seen[i];
    if (!o->quiet || sync) {
        printf("reload: after tick %llu: %s changed, reloading %s\n", (unsigned long long)g->player.ticks, w->changed, w->opts.level);
        fflush(stdout);
    }
    snprintf(g->hud_reload, sizeof g->hud_reload, "RELOADING %.100s (%.100s CHANGED)", watch__base(w->opts.level), watch__base(w->changed));
    g->hud_reload_until = 0;
    memset(&w->err, 0, sizeof w->err);
    atomic_store(&w->done, false);
    w->sync = sync;
    if (sync) {
        watch__worker(w);
        watch__finish(g, w, flushed, cap, nflushed);
        return;
    }
    if (pthread_create(&w->thread, NULL, watch__worker, w) != 0) {
        /* no thread: load here (the window waits for it) */
        w->sync = true;
        watch__worker(w);
        watch__finish(g, w, flushed, cap, nflushed);
        return;
    }
    w->running = true;
}
