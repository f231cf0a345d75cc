/* play_local.h - `foldspace play`: the game state shared by the window and the headless replay
 * (player, guides, input script, fixed-step clock, GPU tracer), the HUD font and the presenter. */
#ifndef PLAY_LOCAL_H
#define PLAY_LOCAL_H

#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <string.h>

#include "fs_gpu.h"
#include "fs_gpu_present.h"
#include "fs_gpu_resident.h"
#include "fs_image.h"
#include "fs_nav.h"
#include "fs_nav_fly.h"
#include "fs_world.h"

#define PLAY_MAX_AGENTS 8
#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

typedef struct play_opts {
    const char *level;
    const char *content;         /* --content DIR: content root of the level's assets (NULL: marker rule) */
    const char *replay, *record; /* input scripts */
    const char *shots;           /* screenshot path prefix: PREFIX_<tick>.png */
    const char *shot_at;         /* comma-separated ticks to screenshot (headless) */
    int max_frames;              /* stop after this many frames (0: no limit / end of replay) */
    bool headless;
    int width, height;   /* window size, or the headless render size */
    double target_fps;   /* window: the render scale adapts to hold this */
    double render_scale; /* > 0: fixed render scale (fraction of the window), no adaptation */
    int bench;           /* > 0: a scripted walk of this many frames, timed (play --bench N) */
    double tick_rate;
    bool no_guides;
    bool fly;            /* free flight (fs_nav_fly.h) instead of the walker */
    bool whole_world;    /* the device holds the whole world, the resident set as a mask (else only the resident set, fs_gpu_resident.h) */
    bool watch;          /* reload the level when one of its files changes */
    const char *wait_at; /* headless test hook: at these ticks print "wait: ..." and read a line */
    bool quiet;
} play_opts;

/* Per-frame timings of a run: the exit summary and `play --bench`. */
typedef struct play_frame_stat {
    double frame_ms;                              /* host wall time from this frame's start to the next's */
    double sim_ms;                                /* host: the simulation ticks of the frame */
    double trace_ms, scale_ms;                    /* device: trace pass, scaling + HUD pass + copy (timestamps) */
    double host_present_ms;                       /* host: acquire + present + waiting for a frame slot */
    double blit_ms, hud_ms, copy_ms;              /* device: the parts of scale_ms */
    double acquire_ms, queue_present_ms, wait_ms; /* host: in vkAcquireNextImageKHR, vkQueuePresentKHR, the slot's fence */
    int rw, rh;                                   /* traced size */
    int ticks;                                    /* simulation ticks in the frame */
    uint64_t pframe;                              /* the presenter's number of the frame (fs_gpu_present_count before it) */
} play_frame_stat;

typedef struct play_stats {
    play_frame_stat *f;
    int n, cap;
    int out_w, out_h;
} play_stats;
void play_stats_push(play_stats *s, const play_frame_stat *f);
/* Device timings arrive frames later (frames in flight): matched by frame number. */
void play_stats_device(play_stats *s, const fs_gpu_present_timing *t);
void play_stats_free(play_stats *s);
/* The summary: frames, fps, frame-time p50/p95/p99, render sizes, the split between trace,
 * present and simulation; `skip` first frames (pipeline compile, warm-up) left out. */
void play_stats_print(const play_stats *s, FILE *out, const char *label, int skip);

/* The render scale controller: a per-pixel cost model fitted to the device's trace time of each
 * finished frame, so one measurement sets the next scale (no slow multiplicative crawl). */
typedef struct play_scaler {
    double scale;     /* fraction of the window's width and height */
    double min_scale; /* 64 px wide at least, whatever the window */
    double ns_per_px; /* fitted trace cost, 0 until the first measurement */
    double fixed_ms;  /* fitted cost that does not grow with the render size */
    bool fixed;
} play_scaler;
void play_scaler_init(play_scaler *c, double start, int window_w, bool fixed);
void play_scaler_update(play_scaler *c, const fs_gpu_present_timing *t, double target_fps, int window_w, int window_h);

typedef struct play_agent {
    fs_nav_agent a;
    fs_nav_guide_def def;
    bool going_back;
    int leg; /* stop walked to: 0 start, 1..nvia via, nvia + 1 goal */
    float color[3];
} play_agent;

/* Everything made from the level's files, apart from the GPU scene: what a reload builds off the
 * frame thread and play_game_adopt swaps in. */
typedef struct play_level {
    fs_world *w;
    fs_nav_collision *coll;
    fs_nav_graph *graph; /* only when there are guides */
    fs_nav_guide_def guides[PLAY_MAX_AGENTS];
    int nguides;
    char guides_path[1200]; /* LEVEL.game.json (watched whether it exists or not) */
} play_level;
/* Reads o->level and its guides (thread-safe: touches nothing shared). On error l holds what was
 * made; play_level_free frees it either way. */
/* LEVEL.game.json beside LEVEL.json. */
void play_guides_path(const char *level, char *path, size_t n);
fs_status play_level_load(const play_opts *o, double radius, play_level *l, fs_error *err);
void play_level_free(play_level *l);

/* play_watch.c: the level's files (the world's sources and the guides' file), polled by their
 * stat signature; a changed set is reloaded by a worker thread (window) or at once (headless). */
typedef struct play_watch play_watch;

typedef struct play_game {
    fs_world *w;
    fs_nav_collision *coll;
    fs_nav_world_if wi;
    fs_nav_graph *graph;
    fs_nav_body_params bp;
    fs_nav_player player;
    play_agent agents[PLAY_MAX_AGENTS];
    int agent_material[PLAY_MAX_AGENTS]; /* world material of each agent's traced sphere, -1 if none */
    int nagents;
    fs_nav_script replay, record;
    bool replaying, recording;
    int replay_pos;
    fs_nav_clock clock;
    uint8_t *resident;
    int nresident;
    double budget;
    fs_gpu *gpu;
    fs_gpu_scene *scene;     /* the whole world's GPU scene (NULL with --stream) */
    fs_gpu_resident *stream; /* with --stream: the GPU scene of the resident set (fs_gpu_resident.h) */
    bool use_stream;
    /* the resident scene's updates over the run (play --bench prints them) */
    int res_updates, res_changes, res_relayouts, res_held_max;
    double res_upload_ms, res_wait_ms;
    uint64_t res_bytes, res_device_max;
    fs_gpu_present *present;
    bool gpu_tried;
    double sim_speed; /* simulated seconds per wall second over the last second (1 when keeping up) */
    double fov;
    int shots_taken;
    bool fly;
    fs_nav_cam cam;            /* the free body's centre and view (fly mode) */
    play_watch *watch;         /* --watch */
    char hud_reload[320];      /* the HUD's reload line: "RELOADING ...", "RELOADED ..." */
    char hud_error[600];       /* the last reload's error, shown until a reload succeeds */
    uint64_t hud_reload_until; /* tick until which hud_reload is shown (0: while set) */
} play_game;

fs_status play_game_create(play_game *g, const play_opts *o, fs_error *err);
void play_game_destroy(play_game *g);
/* Swaps in a freshly loaded level (l is emptied on success and left to the caller on error): the
 * new GPU scene is made first (the old world goes on if it cannot be), the frames in flight are
 * finished (their timings to flushed[cap], *nflushed), the guides restart, and the player keeps its
 * room (by polytope name) and position when the room still exists and holds the position, else goes
 * to the level's start; `note` says which. */
fs_status play_game_adopt(play_game *g, play_level *l, fs_gpu_present_timing *flushed, int cap, int *nflushed, char *note,
                          size_t nnote, fs_error *err);
/* One fixed step: the input comes from the replay script if one is playing, else `live`; recorded
 * if recording. *shot is set when the tick's input asks for a screenshot. */
void play_game_tick(play_game *g, const fs_nav_input *live, bool *shot);
bool play_game_replay_done(const play_game *g);
void play_game_camera(const play_game *g, fs_camera *cam);
/* The tracer: g->gpu (made by the caller: with the window's surface, or plain for headless) takes
 * the scene (agent materials added first) and a presenter of out_w x out_h (offscreen without a
 * surface). */
fs_status play_game_gpu(play_game *g, fs_gpu *gpu, int out_w, int out_h, fs_error *err);
/* One frame: the player's view traced at rw x rh, scaled to the output, the guides' names and the
 * HUD drawn at output resolution (on the device); *done gets the timing of a finished frame. */
fs_status play_game_frame(play_game *g, int rw, int rh, double fps, bool hud, fs_gpu_present_timing *done, fs_error *err);
/* A loading screen: title, stage text and a progress bar (fraction in [0, 1]). */
fs_status play_game_loading(fs_gpu_present *p, const char *title, const char *stage, double fraction, fs_error *err);
void play_game_hud(const play_game *g, double fps, int rw, int rh, char *out, size_t n);
/* The last presented frame, at output size, to PREFIX_<tick>.png. */
fs_status play_game_screenshot(play_game *g, const char *prefix, fs_error *err);
/* The scripted walk of `play --bench`: input of tick t (walks, turns, sometimes back). */
void play_bench_input(uint64_t tick, double tick_rate, fs_nav_input *in);

fs_status play_watch_create(play_game *g, const play_opts *o, fs_error *err);
void play_watch_destroy(play_watch *w);
/* Once per tick (headless) or frame (window): polls the files (window: every 0.25 s, and a change
 * must hold still for one more poll, so a file being written is not read half way), runs a reload
 * (headless: here and now; window: on a worker thread, adopting the result on a later call) and
 * reports it on stdout / stderr and in the HUD lines. `sync` (headless) makes the whole reload happen
 * in this call. Timings of frames flushed by the swap go to flushed[cap] (*nflushed). */
void play_watch_poll(play_game *g, const play_opts *o, bool sync, double now_s, fs_gpu_present_timing *flushed, int cap,
                     int *nflushed);

/* play_font.c */
/* The font as 128 ASCII glyphs of 7 rows (5 bits, bit 4 leftmost) for the presenter. */
const unsigned char (*play_font_table(void))[7];
int play_text_width(const char *s, int scale);

/* play_window.c: opens the window, makes the tracer on its surface, shows the loading screen while
 * play_game_create(g, o) and the GPU scene load, then runs the frames; returns the exit code. */
int play_window_run(play_game *g, const play_opts *o);
/* `play --bench N --headless`: the same frame loop offscreen at o->width x o->height (g created). */
int play_headless_bench(play_game *g, const play_opts *o);

#endif
