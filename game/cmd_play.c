/* cmd_play.c - `foldspace play`: walk through a level in a window (GLFW + Vulkan swapchain on the
 * tracer's device), or replay an input script headless (no window, no GLFW) and render chosen ticks
 * to PNG through the same presenter offscreen; `--bench N` times a scripted walk of N frames.
 * Input scripts hold one line per simulation tick, so a replay reaches the same state whatever the
 * frame rate (docs/playing.md). */
#include <stdlib.h>
#include <time.h>

#include "play/play_local.h"

static void play__usage(FILE *f)
{
    fprintf(f,
            "usage: foldspace play LEVEL [options]\n"
            "  --replay FILE      play an input script (foldspace-input/1) instead of the keyboard and mouse\n"
            "  --record FILE      write the ticks' input to FILE on exit\n"
            "  --max-frames N     stop after N frames (headless: N ticks)\n"
            "  --headless         no window: advance the simulation tick by tick (needs --replay or --max-frames)\n"
            "  --shots PREFIX     screenshots go to PREFIX_<tick>.png (default play_shot)\n"
            "  --shot-at T,T,...  headless: also take screenshots at these ticks\n"
            "  --size WxH         window size, or the headless render size (default 1280x720 / 640x360)\n"
            "  --target-fps F     window: lower the render resolution to hold F frames per second (30)\n"
            "  --render-scale S   render at S x the window size (0 < S <= 1), no adaptation\n"
            "  --bench N          a scripted walk of N frames, then fps, frame-time percentiles and the\n"
            "                     split between trace, present and simulation (with --headless: offscreen)\n"
            "  --tick-rate R      simulation ticks per second without a replay (60)\n"
            "  --no-guides        do not load LEVEL.game.json\n"
            "  --whole-world      the GPU scene holds the whole world, the resident rooms as a mask (by default\n"
            "                     it holds only the resident rooms, updated as the player moves; docs/streaming.md)\n"
            "  --stream           the default (kept for old command lines)\n"
            "  --fly              free flight: the camera of paper Sec. 3.2 on a body with no gravity, through\n"
            "                     doors, stopped by walls and objects (Space / C: up / down, Q / E: roll)\n"
            "  --watch            reload the level when it or a file it uses changes (the player stays\n"
            "                     where it is when its room still holds it; a load error keeps the world)\n"
            "  --wait-at T,T,...  headless: after these ticks print \"wait: tick T ...\" and read a line from\n"
            "                     stdin before going on (a hook for tests that edit the level mid-replay)\n"
            "  --content DIR      content root: the level's asset files must lie inside DIR\n"
            "  --quiet\n"
            "Controls: WASD walk, mouse look, Space jump, F12 screenshot, Esc quit.\n");
}

static bool play__in_list(const char *list, unsigned long long tick)
{
    if (!list) return false;
    const char *p = list;
    while (*p) {
        char *end;
        unsigned long long v = strtoull(p, &end, 10);
        if (end == p) return false;
        if (v == tick) return true;
        p = *end == ',' ? end + 1 : end;
        if (*end != ',') break;
    }
    return false;
}

static void play__final(const play_game *g)
{
    if (g->fly) {
        const fs_nav_cam *c = &g->cam;
        printf("final: tick %llu room %s pos %.6f %.6f %.6f crossings %d (fly) view %.6f %.6f %.6f up %.6f %.6f %.6f\n",
               (unsigned long long)g->player.ticks, g->w->polytopes[c->poly].name, c->pos[0], c->pos[1], c->pos[2], c->crossings,
               c->view[0], c->view[1], c->view[2], c->up[0], c->up[1], c->up[2]);
        return;
    }
    const fs_nav_player *p = &g->player;
    printf("final: tick %llu room %s pos %.6f %.6f %.6f crossings %d\n", (unsigned long long)p->ticks, g->w->polytopes[p->room].name,
           p->pos[0], p->pos[1], p->pos[2], p->crossings);
    for (int i = 0; i < g->nagents; i++) {
        const fs_nav_player *b = &g->agents[i].a.body;
        printf("guide %s: room %s pos %.3f %.3f %.3f crossings %d\n", g->agents[i].def.name, g->w->polytopes[b->room].name, b->pos[0],
               b->pos[1], b->pos[2], b->crossings);
    }
}

int fs_cmd_play(int argc, char **argv)
{
    play_opts o = { .width = 0, .height = 0, .target_fps = 30, .tick_rate = 60 };
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        bool more = i + 1 < argc;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            play__usage(stdout);
            return 0;
        } else if (!strcmp(a, "--replay") && more) o.replay = argv[++i];
        else if (!strcmp(a, "--record") && more) o.record = argv[++i];
        else if (!strcmp(a, "--max-frames") && more) o.max_frames = atoi(argv[++i]);
        else if (!strcmp(a, "--headless")) o.headless = true;
        else if (!strcmp(a, "--shots") && more) o.shots = argv[++i];
        else if (!strcmp(a, "--shot-at") && more) o.shot_at = argv[++i];
        else if (!strcmp(a, "--size") && more) {
            if (sscanf(argv[++i], "%dx%d", &o.width, &o.height) != 2 || o.width < 16 || o.height < 16 || o.width > 8192 || o.height > 8192) {
                fprintf(stderr, "play: --size needs WxH between 16 and 8192\n");
                return 2;
            }
        } else if (!strcmp(a, "--target-fps") && more) o.target_fps = atof(argv[++i]);
        else if (!strcmp(a, "--render-scale") && more) {
            o.render_scale = atof(argv[++i]);
            if (!(o.render_scale > 0 && o.render_scale <= 1)) {
                fprintf(stderr, "play: --render-scale needs 0 < S <= 1\n");
                return 2;
            }
        } else if (!strcmp(a, "--bench") && more) {
            char *end;
            long n = strtol(argv[++i], &end, 10);
            if (*end || n < 1 || n > 1000000) {
                fprintf(stderr, "play: --bench needs a frame count from 1 to 1000000\n");
                return 2;
            }
            o.bench = (int)n;
        } else if (!strcmp(a, "--tick-rate") && more) {
            char *end;
            const char *v = argv[++i];
            o.tick_rate = strtod(v, &end);
            if (end == v || *end) o.tick_rate = -1; /* refused below */
        } else if (!strcmp(a, "--no-guides")) o.no_guides = true;
        else if (!strcmp(a, "--fly")) o.fly = true;
        else if (!strcmp(a, "--stream")) o.whole_world = false;
        else if (!strcmp(a, "--whole-world")) o.whole_world = true;
        else if (!strcmp(a, "--watch")) o.watch = true;
        else if (!strcmp(a, "--wait-at") && more) o.wait_at = argv[++i];
        else if (!strcmp(a, "--quiet")) o.quiet = true;
        else if (!strcmp(a, "--content") && more) o.content = argv[++i];
        else if (a[0] != '-' && !o.level) o.level = a;
        else {
            fprintf(stderr, "play: unexpected argument \"%s\"\n", a);
            play__usage(stderr);
            return 2;
        }
    }
    if (!o.level) {
        play__usage(stderr);
        return 2;
    }
    if (o.max_frames < 0 || !(o.tick_rate >= 1 && o.tick_rate <= 1000) || !(o.target_fps > 0)) {
        fprintf(stderr, "play: --max-frames >= 0, --tick-rate in [1, 1000] ticks per second, --target-fps > 0\n");
        return 2;
    }
    if (o.headless && !o.replay && o.max_frames == 0 && !o.bench) {
        fprintf(stderr, "play: --headless needs --replay, --max-frames or --bench\n");
        return 2;
    }
    if (o.wait_at && !o.headless) {
        fprintf(stderr, "play: --wait-at is for --headless runs\n");
        return 2;
    }
    if (o.bench && o.replay) {
        fprintf(stderr, "play: --bench walks its own script; leave out --replay\n");
        return 2;
    }
    if (o.width == 0) {
        o.width = o.headless ? 640 : 1280;
        o.height = o.headless ? 360 : 720;
    }

    play_game g;
    fs_error err = { 0 };
    char msg[1400];
    int rc = 0;
    if (!o.headless) {
        /* the window comes first: it shows the loading screen while the level loads */
        rc = play_window_run(&g, &o);
        if (!g.w) {
            play_game_destroy(&g);
            return rc ? rc : 2;
        }
    } else {
        if (play_game_create(&g, &o, &err) != FS_OK) {
            fs_error_format(&err, msg, sizeof msg);
            fprintf(stderr, "play: %s\n", msg);
            play_game_destroy(&g);
            return 2;
        }
        if (o.bench) {
            rc = play_headless_bench(&g, &o);
        } else {
            fs_gpu *gpu = NULL;
            fs_gpu_desc gd = FS_GPU_DESC_DEFAULT;
            bool have_gpu = fs_gpu_create(&gd, &gpu, &err) == FS_OK && play_game_gpu(&g, gpu, o.width, o.height, &err) == FS_OK;
            if (!have_gpu) {
                fs_error_format(&err, msg, sizeof msg);
                fprintf(stderr, "play: no GPU tracer (%s); no screenshots\n", msg);
            }
            const char *prefix = o.shots ? o.shots : "play_shot";
            double last_ms = 0; /* the HUD shows the measured time of the previous rendered frame */
            bool run = true;
            if (o.watch && play_watch_create(&g, &o, &err) != FS_OK) {
                fs_error_format(&err, msg, sizeof msg);
                fprintf(stderr, "play: --watch: %s\n", msg);
                rc = 2;
                run = false;
            }
            for (int frames = 0; run; frames++) {
                if (o.max_frames > 0 && frames >= o.max_frames) break;
                if (g.replaying && play_game_replay_done(&g)) break;
                /* --watch, headless: the files are polled before every tick and a change is loaded
                 * here, so the new world is used from this tick on */
                play_watch_poll(&g, &o, true, 0, NULL, 0, NULL);
                bool shot = false;
                play_game_tick(&g, NULL, &shot);
                if (play__in_list(o.wait_at, g.player.ticks)) {
                    const double *p = g.fly ? g.cam.pos : g.player.pos;
                    int room = g.fly ? g.cam.poly : g.player.room;
                    printf("wait: tick %llu room %s pos %.6f %.6f %.6f\n", (unsigned long long)g.player.ticks, g.w->polytopes[room].name,
                           p[0], p[1], p[2]);
                    fflush(stdout);
                    char line[256];
                    if (!fgets(line, sizeof line, stdin)) {
                        fprintf(stderr, "play: --wait-at: stdin closed\n");
                        rc = 2;
                        break;
                    }
                }
                if (have_gpu && (shot || play__in_list(o.shot_at, g.player.ticks))) {
                    struct timespec t0, t1;
                    clock_gettime(CLOCK_MONOTONIC, &t0);
                    fs_status st = play_game_frame(&g, o.width, o.height, last_ms > 0 ? 1000.0 / last_ms : 0, true, NULL, &err);
                    if (st == FS_OK) st = play_game_screenshot(&g, prefix, &err);
                    clock_gettime(CLOCK_MONOTONIC, &t1);
                    last_ms = (double)(t1.tv_sec - t0.tv_sec) * 1e3 + (double)(t1.tv_nsec - t0.tv_nsec) * 1e-6;
                    if (st != FS_OK) {
                        fs_error_format(&err, msg, sizeof msg);
                        fprintf(stderr, "play: %s\n", msg);
                        rc = 2;
                    }
                }
            }
            if (have_gpu && fs_gpu_validation_message_count()) {
                fprintf(stderr, "play: %u Vulkan validation message(s)\n", fs_gpu_validation_message_count());
                if (rc == 0) rc = 3;
            }
        }
    }
    if (rc == 0 || o.headless) play__final(&g);
    if (o.record) {
        if (fs_nav_script_save(o.record, &g.record, &err) != FS_OK) {
            fs_error_format(&err, msg, sizeof msg);
            fprintf(stderr, "play: %s\n", msg);
            rc = 2;
        } else if (!o.quiet) {
            printf("recorded %d ticks to %s\n", g.record.count, o.record);
        }
    }
    play_game_destroy(&g);
    return rc;
}
