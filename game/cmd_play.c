/* cmd_play.c - `foldspace play`: walk through a level in a window (GLFW + Vulkan swapchain, GPU
 * tracer), or replay an input script headless (no window, no GLFW) and render chosen ticks to PNG.
 * Input scripts hold one line per simulation tick, so a replay reaches the same state whatever the
 * frame rate (docs/playing.md). */
#include <stdlib.h>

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
            "  --tick-rate R      simulation ticks per second without a replay (60)\n"
            "  --no-guides        do not load LEVEL.game.json\n"
            "  --fly              the free camera of paper Sec. 3.2 (no gravity, no body; Space rises)\n"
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
        if (*end != ',' ) break;
    }
    return false;
}

static void play__final(const play_game *g)
{
    if (g->fly) {
        const fs_nav_cam *c = &g->cam;
        printf("final: tick %llu room %s pos %.6f %.6f %.6f crossings %d (fly)\n", (unsigned long long)g->player.ticks,
               g->w->polytopes[c->poly].name, c->pos[0], c->pos[1], c->pos[2], c->crossings);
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
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) { play__usage(stdout); return 0; }
        else if (!strcmp(a, "--replay") && more) o.replay = argv[++i];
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
        }
        else if (!strcmp(a, "--target-fps") && more) o.target_fps = atof(argv[++i]);
        else if (!strcmp(a, "--tick-rate") && more) {
            char *end;
            const char *v = argv[++i];
            o.tick_rate = strtod(v, &end);
            if (end == v || *end) o.tick_rate = -1;   /* refused below */
        }
        else if (!strcmp(a, "--no-guides")) o.no_guides = true;
        else if (!strcmp(a, "--fly")) o.fly = true;
        else if (!strcmp(a, "--quiet")) o.quiet = true;
        else if (a[0] != '-' && !o.level) o.level = a;
        else { fprintf(stderr, "play: unexpected argument \"%s\"\n", a); play__usage(stderr); return 2; }
    }
    if (!o.level) { play__usage(stderr); return 2; }
    if (o.max_frames < 0 || !(o.tick_rate >= 1 && o.tick_rate <= 1000) || !(o.target_fps > 0)) {
        fprintf(stderr, "play: --max-frames >= 0, --tick-rate in [1, 1000] ticks per second, --target-fps > 0\n");
        return 2;
    }
    if (o.headless && !o.replay && o.max_frames == 0) { fprintf(stderr, "play: --headless needs --replay or --max-frames\n"); return 2; }
    if (o.width == 0) { o.width = o.headless ? 640 : 1280; o.height = o.headless ? 360 : 720; }

    play_game g;
    fs_error err = { 0 };
    char msg[1400];
    if (play_game_create(&g, &o, &err) != FS_OK) {
        fs_error_format(&err, msg, sizeof msg);
        fprintf(stderr, "play: %s\n", msg);
        play_game_destroy(&g);
        return 2;
    }
    int rc = 0;
    if (o.headless) {
        fs_frame *frame = fs_frame_create(o.width, o.height);
        if (!frame) { fprintf(stderr, "play: out of memory\n"); play_game_destroy(&g); return 2; }
        const char *prefix = o.shots ? o.shots : "play_shot";
        for (int frames = 0;; frames++) {
            if (o.max_frames > 0 && frames >= o.max_frames) break;
            if (g.replaying && play_game_replay_done(&g)) break;
            bool shot = false;
            play_game_tick(&g, NULL, &shot);
            if (shot || play__in_list(o.shot_at, g.player.ticks)) {
                play_game_render(&g, frame, 1.0 / g.clock.dt, true);
                if (play_game_screenshot(&g, prefix, frame, &err) != FS_OK) {
                    fs_error_format(&err, msg, sizeof msg);
                    fprintf(stderr, "play: %s\n", msg);
                    rc = 2;
                }
            }
        }
        fs_frame_destroy(frame);
    } else {
        rc = play_window_run(&g, &o);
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
