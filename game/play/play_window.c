/* play_window.c - the frame loop of `foldspace play`: in a GLFW window, or headless for `--bench`.
 * One Vulkan device: the tracer's context is made with the window's surface (fs_gpu_desc.make_surface),
 * and engine/gpu's presenter traces, scales (bilinear, on the device), draws the HUD at window
 * resolution and presents with two frames in flight; nothing of a frame passes through the host.
 * The simulation runs in fixed ticks from an accumulator (fs_nav_clock); the window only paces it.
 * While the level loads, a loading screen shows each stage with a progress bar. */
#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>
#include <stdlib.h>
#include <time.h>

#include "play_local.h"

static double pw__now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + (double)t.tv_nsec * 1e-9;
}

static int pw__make_surface(void *user, void *instance, void *surface)
{
    return glfwCreateWindowSurface((VkInstance)instance, (GLFWwindow *)user, NULL, (VkSurfaceKHR *)surface) == VK_SUCCESS ? 0 : 1;
}

static void pw__error(const char *what, fs_error *err)
{
    char msg[1400];
    fs_error_format(err, msg, sizeof msg);
    fprintf(stderr, "play: %s: %s\n", what, msg);
}

/* The frames: live input from the window (win), or the scripted walk of --bench; headless (win NULL)
 * only for --bench. Returns the exit code. */
static int pw__loop(play_game *g, const play_opts *o, GLFWwindow *win)
{
    int rc = 0;
    fs_error err = { 0 };
    play_stats stats = { 0 };
    int fw = 0, fh = 0;
    fs_gpu_present_size(g->present, &fw, &fh);
    play_scaler sc;
    play_scaler_init(&sc, o->render_scale > 0 ? o->render_scale : 0.5, fw, o->render_scale > 0);
    double target = o->target_fps > 0 ? o->target_fps : 30;
    double mx = 0, my = 0;
    if (win) {
        if (!g->replaying && !o->bench) glfwSetInputMode(win, GLFW_CURSOR, GLFW_CURSOR_DISABLED);
        glfwGetCursorPos(win, &mx, &my);
    }
    double start = pw__now(), prev = start, last_title = -1, ema_ms = 0;
    double speed_wall = 0, speed_sim = 0;
    bool pending_shot = false, f12_down = false;
    int frames = 0, max_frames = o->bench > 0 ? o->bench : o->max_frames;
    int last_rw = 0, last_rh = 0;
    for (;;) {
        if (win) {
            glfwPollEvents();
            if (glfwWindowShouldClose(win) || glfwGetKey(win, GLFW_KEY_ESCAPE) == GLFW_PRESS) break;
        }
        if (max_frames > 0 && frames >= max_frames) break;
        double now = pw__now(), dt = now - prev;
        prev = now;
        if (stats.n > 0) {
            stats.f[stats.n - 1].frame_ms = dt * 1000;
            ema_ms = ema_ms > 0 ? 0.9 * ema_ms + 0.1 * dt * 1000 : dt * 1000;
        }
        /* live input, sampled once per frame; look deltas go to the first tick of the frame */
        fs_nav_input live = { 0 };
        if (win) {
            live.fwd = (float)((glfwGetKey(win, GLFW_KEY_W) == GLFW_PRESS) - (glfwGetKey(win, GLFW_KEY_S) == GLFW_PRESS));
            live.side = (float)((glfwGetKey(win, GLFW_KEY_D) == GLFW_PRESS) - (glfwGetKey(win, GLFW_KEY_A) == GLFW_PRESS));
            if (glfwGetKey(win, GLFW_KEY_SPACE) == GLFW_PRESS) live.buttons |= FS_NAV_BTN_JUMP;
            /* fly mode: C / left Ctrl down (Space up), Q / E roll */
            if (glfwGetKey(win, GLFW_KEY_C) == GLFW_PRESS || glfwGetKey(win, GLFW_KEY_LEFT_CONTROL) == GLFW_PRESS) live.up = -1;
            if (glfwGetKey(win, GLFW_KEY_Q) == GLFW_PRESS) live.buttons |= FS_NAV_BTN_ROLL_LEFT;
            if (glfwGetKey(win, GLFW_KEY_E) == GLFW_PRESS) live.buttons |= FS_NAV_BTN_ROLL_RIGHT;
            bool f12 = glfwGetKey(win, GLFW_KEY_F12) == GLFW_PRESS;
            if (f12 && !f12_down) live.buttons |= FS_NAV_BTN_SHOT;
            f12_down = f12;
            double cx, cy;
            glfwGetCursorPos(win, &cx, &cy);
            const double sens = 0.0025;
            live.yaw = (float)(-(cx - mx) * sens);
            live.pitch = (float)(-(cy - my) * sens);
            mx = cx;
            my = cy;
        }
        if (g->watch) {
            /* --watch: a reload loads on a worker thread while these frames go on; the swap (the new
             * GPU scene) finishes the frames in flight, whose timings come back here */
            fs_gpu_present_timing fl[8];
            int nfl = 0;
            play_watch_poll(g, o, false, now, fl, 8, &nfl);
            for (int i = 0; i < nfl; i++) play_stats_device(&stats, &fl[i]);
        }
        double t_sim = pw__now();
        int n = frames == 0 ? 0 : fs_nav_clock_advance(&g->clock, dt);
        for (int k = 0; k < n; k++) {
            bool shot = false;
            fs_nav_input in = live;
            if (o->bench) play_bench_input(g->player.ticks, 1.0 / g->clock.dt, &in);
            play_game_tick(g, &in, &shot);
            pending_shot |= shot;
            live.yaw = live.pitch = 0;
            live.buttons &= ~FS_NAV_BTN_SHOT;
        }
        double sim_ms = (pw__now() - t_sim) * 1000;
        /* simulation speed over about a second: the clock caps catch-up per frame, so under a few
         * frames per second simulated time falls behind wall time (shown on the HUD) */
        if (frames > 0) {
            speed_wall += dt;
            speed_sim += n * g->clock.dt;
            if (speed_wall >= 1.0) {
                g->sim_speed = speed_sim / speed_wall;
                speed_wall = speed_sim = 0;
            }
        }
        if (win) {
            int nw, nh;
            glfwGetFramebufferSize(win, &nw, &nh);
            if (nw <= 0 || nh <= 0) {
                glfwWaitEventsTimeout(0.1);
                continue;
            }
            if (nw != fw || nh != fh) {
                fs_gpu_present_resize(g->present, nw, nh);
                fw = nw;
                fh = nh;
            }
        }
        int rw = (int)(fw * sc.scale + 0.5), rh = (int)(fh * sc.scale + 0.5);
        if (rw < 16) rw = 16;
        if (rh < 9) rh = 9;
        play_frame_stat st = { .sim_ms = sim_ms, .rw = rw, .rh = rh, .ticks = n, .pframe = fs_gpu_present_count(g->present) };
        fs_gpu_present_timing done;
        double t_frame = pw__now();
        /* a screenshot reads this frame back: kept in an output image (else straight to the window) */
        if (pending_shot) fs_gpu_present_keep(g->present);
        if (play_game_frame(g, rw, rh, ema_ms > 0 ? 1000.0 / ema_ms : 0, true, &done, &err) != FS_OK) {
            pw__error("frame", &err);
            rc = 2;
            break;
        }
        st.host_present_ms = (pw__now() - t_frame) * 1000 - done.wait_ms; /* recording, acquire, submit, present */
        play_stats_push(&stats, &st);
        play_stats_device(&stats, &done);
        play_scaler_update(&sc, &done, target, fw, fh);
        last_rw = rw;
        last_rh = rh;
        if (pending_shot) {
            if (play_game_screenshot(g, o->shots ? o->shots : "play_shot", &err) != FS_OK) pw__error("screenshot", &err);
            pending_shot = false;
        }
        frames++;
        if (win && now - last_title > 0.25) {
            char line[256], title[300];
            play_game_hud(g, ema_ms > 0 ? 1000.0 / ema_ms : 0, rw, rh, line, sizeof line);
            snprintf(title, sizeof title, "foldspace - %s", line);
            glfwSetWindowTitle(win, title);
            last_title = now;
        }
        if (g->replaying && play_game_replay_done(g)) break;
    }
    if (stats.n > 0) stats.f[stats.n - 1].frame_ms = (pw__now() - prev) * 1000;
    fs_gpu_present_timing rest[8];
    int nrest = 0;
    if (fs_gpu_present_flush(g->present, rest, 8, &nrest, &err) != FS_OK) {
        pw__error("flush", &err);
        rc = 2;
    }
    for (int i = 0; i < nrest; i++) play_stats_device(&stats, &rest[i]);
    if (stats.n > 0) stats.f[stats.n - 1].frame_ms = (pw__now() - prev) * 1000;
    stats.out_w = fw;
    stats.out_h = fh;
    if (!o->quiet) {
        if (win) printf("window: %d frames, last render %dx%d\n", frames, last_rw, last_rh);
        /* the first frames compile the trace pipeline for the level: the bench leaves 5 out */
        play_stats_print(&stats, stdout, o->bench ? "bench" : "frames", o->bench ? 5 : 0);
        if (g->use_stream)
            printf("%s: resident scene: %d updates, %d changed the set (%d layouts), %.2f ms in updates of which %.2f ms waiting for "
                   "the device, %.1f KiB uploaded, at most %d polytopes held of %d, device scene at most %.2f MiB\n",
                   o->bench ? "bench" : "frames", g->res_updates, g->res_changes, g->res_relayouts, g->res_upload_ms, g->res_wait_ms,
                   g->res_bytes / 1024.0, g->res_held_max, g->w->npolytopes, g->res_device_max / 1048576.0);
    }
    play_stats_free(&stats);
    return rc;
}

static const char *pw__basename(const char *path)
{
    const char *b = strrchr(path, '/');
    return b ? b + 1 : path;
}

int play_window_run(play_game *g, const play_opts *o)
{
    memset(g, 0, sizeof *g);
    if (!glfwInit()) {
        fprintf(stderr, "play: cannot open a window (no display?); use --headless\n");
        return 2;
    }
    int rc = 0;
    fs_error err = { 0 };
    fs_gpu *gpu = NULL;
    fs_gpu_present *present = NULL;
    glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
    glfwWindowHint(GLFW_RESIZABLE, GLFW_TRUE);
    GLFWwindow *win = glfwCreateWindow(o->width, o->height, "foldspace", NULL, NULL);
    if (!win) {
        fprintf(stderr, "play: glfwCreateWindow failed\n");
        glfwTerminate();
        return 2;
    }
    if (!glfwVulkanSupported()) {
        fprintf(stderr, "play: GLFW finds no Vulkan loader for windows here\n");
        rc = 2;
        goto out;
    }
    {
        uint32_t next = 0;
        const char **ext = glfwGetRequiredInstanceExtensions(&next);
        if (!ext) {
            fprintf(stderr, "play: GLFW has no Vulkan surface support here\n");
            rc = 2;
            goto out;
        }
        fs_gpu_desc d = FS_GPU_DESC_DEFAULT;
        d.instance_extensions = ext;
        d.ninstance_extensions = (int)next;
        d.make_surface = pw__make_surface;
        d.surface_user = win;
        if (fs_gpu_create(&d, &gpu, &err) != FS_OK) {
            pw__error("no Vulkan device for the window", &err);
            rc = 2;
            goto out;
        }
    }
    int fw, fh;
    glfwGetFramebufferSize(win, &fw, &fh);
    {
        fs_gpu_present_desc pd = { .width = fw > 0 ? fw : o->width, .height = fh > 0 ? fh : o->height, .font = play_font_table() };
        if (fs_gpu_present_create(gpu, &pd, &present, &err) != FS_OK) {
            pw__error("presenter", &err);
            rc = 2;
            goto out;
        }
    }
    /* the loading screen: one frame per stage (the stages run on this thread between them) */
    char title[256];
    snprintf(title, sizeof title, "LOADING %s", pw__basename(o->level));
    glfwPollEvents();
    if (play_game_loading(present, title, "READING THE LEVEL AND ITS MESHES", 0.05, &err) != FS_OK) {
        pw__error("loading screen", &err);
        rc = 2;
        goto out;
    }
    if (play_game_create(g, o, &err) != FS_OK) {
        pw__error(o->level, &err);
        rc = 2;
        goto out;
    }
    glfwPollEvents();
    if (play_game_loading(present, title, "LIGHT PATHS AND SCENE UPLOAD", 0.4, &err) != FS_OK) {
        pw__error("loading screen", &err);
        rc = 2;
        goto out;
    }
    g->present = present; /* the game owns both from here */
    present = NULL;
    if (play_game_gpu(g, gpu, fw, fh, &err) != FS_OK) {
        gpu = NULL;
        pw__error("GPU scene", &err);
        rc = 2;
        goto out;
    }
    gpu = NULL;
    glfwPollEvents();
    if (play_game_loading(g->present, title, "COMPILING THE TRACER FOR THIS LEVEL", 0.7, &err) != FS_OK) {
        pw__error("loading screen", &err);
        rc = 2;
        goto out;
    }
    if (o->watch && play_watch_create(g, o, &err) != FS_OK) {
        pw__error("--watch", &err);
        rc = 2;
        goto out;
    }
    rc = pw__loop(g, o, win);
out:
    fs_gpu_present_destroy(present);
    if (!g->gpu) fs_gpu_destroy(gpu);
    else {
        /* the game's presenter holds the window's swapchain: gone before the window */
        fs_gpu_present_destroy(g->present);
        g->present = NULL;
        fs_gpu_scene_destroy(g->scene);
        g->scene = NULL;
        fs_gpu_resident_destroy(g->stream);
        g->stream = NULL;
        fs_gpu_destroy(g->gpu);
        g->gpu = NULL;
    }
    glfwDestroyWindow(win);
    glfwTerminate();
    if (fs_gpu_validation_message_count()) {
        fprintf(stderr, "play: %u Vulkan validation message(s)\n", fs_gpu_validation_message_count());
        if (rc == 0) rc = 3;
    }
    return rc;
}

int play_headless_bench(play_game *g, const play_opts *o)
{
    fs_error err = { 0 };
    fs_gpu *gpu = NULL;
    fs_gpu_desc d = FS_GPU_DESC_DEFAULT;
    if (fs_gpu_create(&d, &gpu, &err) != FS_OK) {
        pw__error("no Vulkan device", &err);
        return 2;
    }
    if (play_game_gpu(g, gpu, o->width, o->height, &err) != FS_OK) {
        pw__error("GPU scene", &err);
        return 2;
    }
    int rc = pw__loop(g, o, NULL);
    if (fs_gpu_validation_message_count()) {
        fprintf(stderr, "play: %u Vulkan validation message(s)\n", fs_gpu_validation_message_count());
        if (rc == 0) rc = 3;
    }
    return rc;
}
