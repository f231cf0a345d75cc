/* play_local.h - `foldspace play`: the game state shared by the window and the headless replay
 * (player, guides, input script, fixed-step clock, GPU tracer), the HUD font and the presenter. */
#ifndef PLAY_LOCAL_H
#define PLAY_LOCAL_H

#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <string.h>

#include "fs_gpu.h"
#include "fs_image.h"
#include "fs_nav.h"
#include "fs_world.h"

#define PLAY_MAX_AGENTS 8
#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

typedef struct play_opts {
    const char *level;
    const char *replay, *record;   /* input scripts */
    const char *shots;             /* screenshot path prefix: PREFIX_<tick>.png */
    const char *shot_at;           /* comma-separated ticks to screenshot (headless) */
    int max_frames;                /* stop after this many frames (0: no limit / end of replay) */
    bool headless;
    int width, height;             /* window size, or the headless render size */
    double target_fps;             /* window: the render scale adapts to hold this */
    double tick_rate;
    bool no_guides;
    bool fly;                      /* free camera of paper Sec. 3.2 instead of the walker */
    bool quiet;
} play_opts;

typedef struct play_agent {
    fs_nav_agent a;
    fs_nav_guide_def def;
    bool going_back;
    int leg;                       /* stop walked to: 0 start, 1..nvia via, nvia + 1 goal */
    float color[3];
} play_agent;

typedef struct play_game {
    fs_world *w;
    fs_nav_collision *coll;
    fs_nav_world_if wi;
    fs_nav_graph *graph;
    fs_nav_body_params bp;
    fs_nav_player player;
    play_agent agents[PLAY_MAX_AGENTS];
    int agent_material[PLAY_MAX_AGENTS];  /* world material of each agent's traced sphere, -1 if none */
    int nagents;
    fs_nav_script replay, record;
    bool replaying, recording;
    int replay_pos;
    fs_nav_clock clock;
    uint8_t *resident;
    int nresident;
    double budget;
    fs_gpu *gpu;
    fs_gpu_scene *scene;
    bool gpu_tried;
    double fov;
    int shots_taken;
    bool fly;
    fs_nav_cam cam;                /* the free camera (fly mode) */
} play_game;

fs_status play_game_create(play_game *g, const play_opts *o, fs_error *err);
void play_game_destroy(play_game *g);
/* One fixed step: the input comes from the replay script if one is playing, else `live`; recorded
 * if recording. *shot is set when the tick's input asks for a screenshot. */
void play_game_tick(play_game *g, const fs_nav_input *live, bool *shot);
bool play_game_replay_done(const play_game *g);
void play_game_camera(const play_game *g, fs_camera *cam);
/* Render the player's view with the GPU tracer (lazily created; a failure is reported once and the
 * frame is left dark), then the guides' markers and the HUD line. */
void play_game_render(play_game *g, fs_frame *f, double fps, bool hud);
void play_game_hud(const play_game *g, double fps, int rw, int rh, char *out, size_t n);
fs_status play_game_screenshot(play_game *g, const char *prefix, fs_frame *f, fs_error *err);

/* play_font.c */
int play_text_width(const char *s, int scale);
void play_draw_text(fs_frame *f, int x, int y, int scale, const char *s, const float rgb[3], bool shadow);
void play_fill_rect(fs_frame *f, int x0, int y0, int x1, int y1, const float rgb[3], float alpha);
void play_fill_disc(fs_frame *f, double cx, double cy, double r, const float rgb[3]);

/* play_window.c: GLFW window + Vulkan swapchain presenting fs_frames; returns the exit code. */
int play_window_run(play_game *g, const play_opts *o);

#endif
