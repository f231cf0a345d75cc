/* test_play_watch.c - `play --watch` (hot reload) under a headless replay, driven step by step:
 * play runs with --wait-at, so after the stated ticks it prints "wait: tick T room R pos x y z" and
 * waits for a line on stdin; this driver edits the level then (atomically: a temp file renamed over
 * it) and lets play go on. Headless play polls the level's files before every tick, so the edit is
 * seen at the next tick: deterministic, no sleeps.
 *
 * The level is one hall 30 x 4 x 3; the replay walks straight along +x for 400 ticks.
 *   tick  30: a block across the hall at x = 8 appears  -> reloaded, the player kept where it stands;
 *   tick 200: the player stands at the block (x = 8 - radius): the new world is the one walked in;
 *             the level is broken (truncated JSON)       -> the error on stderr (file:line:column),
 *             the running world kept;
 *   tick 230: still at the block, the replay going on; the block moved to x = 20 -> reloaded again,
 *             the player walks on;
 *   tick 330: past x = 8; the room renamed               -> "room hall is gone": back to the start.
 * Then a replaced mesh file reloads the level, and in fly mode on the 120-cell a reload of the
 * unchanged level mid-flight ends the run exactly where a run without it ends.
 * Screenshots at ticks 20, 100, 201 and 232 show the HUD's reload line: none, the reload's, the error
 * (red), the reload's again.
 * Usage: test_play_watch PLAY_DRIVER TMPDIR
 *        test_play_watch --window XVFB_RUN PLAY_DRIVER TMPDIR   (the threaded reload of the window) */
#include <errno.h>
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "fs_image.h"
#include "fs_test.h"

static char g_level[1100], g_tmp[1200], g_shots[1100];

/* Mean RGB of the HUD's second line band (rows 12..20 at 160x90: the 5x7 font at scale 1, 11 px a
 * line) of screenshot PREFIX_<tick>.png; false when there is none (no GPU). */
static bool band_rgb(unsigned long long tick, double out[3])
{
    char path[1200];
    snprintf(path, sizeof path, "%s_%05llu.png", g_shots, tick);
    int w = 0, h = 0;
    uint8_t *rgb = NULL;
    fs_error err = { 0 };
    if (fs_read_png_rgb8(path, &w, &h, &rgb, &err) != FS_OK) return false;
    double sum[3] = { 0, 0, 0 };
    int n = 0;
    for (int y = 12; y <= 20 && y < h; y++)
        for (int x = 0; x < w; x++, n++)
            for (int k = 0; k < 3; k++) sum[k] += rgb[3 * (y * w + x) + k];
    for (int k = 0; k < 3; k++) out[k] = n ? sum[k] / n : 0;
    free(rgb);
    return true;
}

static void write_level(const char *room, double block_x, bool broken)
{
    char text[2048], objects[256] = "";
    if (block_x > 0)
        snprintf(objects, sizeof objects, ",\n      \"objects\": [{\"type\": \"box\", \"name\": \"block\", \"min\": [%g, 0, 0], \"max\": [%g, 4, 3], "
                                          "\"material\": \"red\"}]",
                 block_x, block_x + 1);
    int n = snprintf(text, sizeof text,
                     "{\n  \"format\": \"foldspace-level/1\",\n  \"name\": \"watch test\",\n  \"manifold_dim\": 3,\n"
                     "  \"materials\": {\"wall\": {\"diffuse\": [0.7, 0.7, 0.65]}, \"red\": {\"diffuse\": [0.85, 0.2, 0.15]}},\n"
                     "  \"polytopes\": [\n    {\"name\": \"%s\", \"box\": [30, 4, 3], \"material\": \"wall\"%s,\n"
                     "      \"lights\": [{\"position\": [5, 2, 2.5], \"intensity\": 0.8, \"falloff\": 0.05}]}\n  ],\n"
                     "  \"camera\": {\"polytope\": \"%s\", \"position\": [1, 2, 1.3], \"look_at\": [2, 2, 1.3], \"fov\": 70},\n"
                     "  \"render\": {\"max_crossings\": 4, \"max_distance\": 40, \"ambient\": [0.2, 0.2, 0.2]}\n}\n",
                     room, objects, room);
    /* broken: cut inside the polytopes array (an unterminated object), as a half-saved file would be */
    if (broken) n = (int)(strstr(text, "\"lights\"") - text) + 12;
    FILE *f = fopen(g_tmp, "w");
    CHECK(f != NULL);
    if (!f) exit(1);
    fwrite(text, 1, (size_t)n, f);
    fclose(f);
    CHECK(rename(g_tmp, g_level) == 0);
}

/* Copies a file atomically (temp + rename), as an exporter saving over a mesh would. */
static bool copy_file(const char *from, const char *to)
{
    char tmp[1200];
    snprintf(tmp, sizeof tmp, "%s.tmp", to);
    FILE *a = fopen(from, "rb"), *b = fopen(tmp, "wb");
    bool ok = a && b;
    char buf[65536];
    size_t n;
    while (ok && (n = fread(buf, 1, sizeof buf, a)) > 0) ok = fwrite(buf, 1, n, b) == n;
    if (a) fclose(a);
    if (b) fclose(b);
    return ok && rename(tmp, to) == 0;
}

/* Runs play (headless, --watch) on `level`, answering each "wait:" line after calling on_wait; the
 * stdout lines go to out_lines (up to cap bytes). Returns play's exit status. */
static int run_play(const char *driver, const char *level, const char *script, const char *wait_at, const char *errpath,
                    void (*on_wait)(unsigned long long tick), char *out_lines, size_t cap, bool fly)
{
    int to_child[2], from_child[2];
    if (pipe(to_child) || pipe(from_child)) {
        perror("pipe");
        return -1;
    }
    pid_t pid = fork();
    if (pid < 0) {
        perror("fork");
        return -1;
    }
    if (pid == 0) {
        dup2(to_child[0], 0);
        dup2(from_child[1], 1);
        FILE *e = freopen(errpath, "w", stderr);
        (void)e;
        close(to_child[1]);
        close(from_child[0]);
        if (fly) execl(driver, driver, level, "--headless", "--fly", "--replay", script, "--watch", "--wait-at", wait_at, "--quiet", (char *)NULL);
        else execl(driver, driver, level, "--headless", "--replay", script, "--watch", "--wait-at", wait_at, "--quiet", (char *)NULL);
        _exit(127);
    }
    close(to_child[0]);
    close(from_child[1]);
    FILE *in = fdopen(from_child[0], "r"), *out = fdopen(to_child[1], "w");
    char line[2048];
    size_t used = 0;
    out_lines[0] = '\0';
    while (fgets(line, sizeof line, in)) {
        fputs(line, stdout);
        size_t l = strlen(line);
        if (used + l < cap) {
            memcpy(out_lines + used, line, l + 1);
            used += l;
        }
        unsigned long long t;
        if (sscanf(line, "wait: tick %llu", &t) == 1) {
            on_wait(t);
            fputs("go\n", out);
            fflush(out);
        }
    }
    fclose(in);
    fclose(out);
    int status = 0;
    waitpid(pid, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

static char g_mesh[1100], g_mesh_src2[1100];
static void mesh_edit(unsigned long long tick)
{
    if (tick == 10) CHECK(copy_file(g_mesh_src2, g_mesh));
}

/* A mesh file the level names is watched too: replacing the teapot (992 triangles) by the bunny
 * (3674) reloads the level with the new mesh. */
static void mesh_reload(const char *driver, const char *dir, const char *script, const char *errpath)
{
    const char *content = getenv("FS_CONTENT_DIR") ? getenv("FS_CONTENT_DIR") : "content";
    char teapot[1100], level[1100], text[1024], out[8192];
    snprintf(teapot, sizeof teapot, "%s/meshes/teapot.glb", content);
    snprintf(g_mesh_src2, sizeof g_mesh_src2, "%s/meshes/bunny.glb", content);
    snprintf(g_mesh, sizeof g_mesh, "%s/watch_mesh.glb", dir);
    snprintf(level, sizeof level, "%s/watch_mesh.json", dir);
    CHECK(copy_file(teapot, g_mesh));
    snprintf(text, sizeof text,
             "{\"format\": \"foldspace-level/1\", \"name\": \"watch mesh\", \"manifold_dim\": 3,\n"
             " \"materials\": {\"wall\": {\"diffuse\": [0.7, 0.7, 0.65]}},\n"
             " \"polytopes\": [{\"name\": \"hall\", \"box\": [30, 4, 3], \"material\": \"wall\",\n"
             "   \"objects\": [{\"type\": \"mesh\", \"name\": \"thing\", \"file\": \"watch_mesh.glb\", \"material\": \"wall\", "
             "\"translate\": [15, 2, 0.2]}]}],\n"
             " \"camera\": {\"polytope\": \"hall\", \"position\": [1, 2, 1.3], \"look_at\": [2, 2, 1.3], \"fov\": 70}}\n");
    FILE *f = fopen(level, "w");
    CHECK(f != NULL);
    if (!f) return;
    fputs(text, f);
    fclose(f);
    int rc = run_play(driver, level, script, "10", errpath, mesh_edit, out, sizeof out, false);
    CHECK(rc == 0);
    CHECK(strstr(out, "reload: after tick 10: ") && strstr(out, "watch_mesh.glb changed, reloading"));
    CHECK(strstr(out, "reloaded (1 polytope, 0 doors, 1 object, 3674 triangles); the new world from tick 11; player kept in hall") != NULL);
    remove(level);
    remove(g_mesh);
}

static char g_fly_level[1100];
static void touch_edit(unsigned long long tick)
{
    /* the same bytes saved again (a new file renamed over the old): a reload that changes nothing */
    if (tick == 50) CHECK(copy_file(g_fly_level, g_fly_level));
}

/* In fly mode on the 120-cell, a reload of an unchanged level mid-flight keeps the body where it was
 * and how it looked: the run ends exactly (to the printed digits) where a run without it ends. */
static void noop_reload_fly(const char *driver, const char *dir, const char *errpath)
{
    const char *content = getenv("FS_CONTENT_DIR") ? getenv("FS_CONTENT_DIR") : "content";
    char src[1100], script[1100], out[8192], cmd[4000], ref[2048] = "";
    snprintf(src, sizeof src, "%s/curved/s3_120cell_fly.json", content);
    snprintf(g_fly_level, sizeof g_fly_level, "%s/watch_fly120.json", dir);
    snprintf(script, sizeof script, "%s/watch_fly.txt", dir);
    CHECK(copy_file(src, g_fly_level));
    FILE *f = fopen(script, "w");
    CHECK(f != NULL);
    if (!f) return;
    fprintf(f, "foldspace-input/1 60\n1 0 0 0.01 0.004 0 x100\n");
    fclose(f);
    snprintf(cmd, sizeof cmd, "'%s' '%s' --headless --fly --replay '%s' --quiet", driver, g_fly_level, script);
    FILE *p = popen(cmd, "r");
    char line[2048];
    while (p && fgets(line, sizeof line, p))
        if (!strncmp(line, "final:", 6)) snprintf(ref, sizeof ref, "%s", line);
    CHECK(p && pclose(p) == 0);
    /* the same with --fly --watch and the reload after tick 50 */
    CHECK(run_play(driver, g_fly_level, script, "50", errpath, touch_edit, out, sizeof out, true) == 0);
    CHECK(strstr(out, "reload: after tick 50: ") && strstr(out, "reloaded (120 polytopes, 720 doors") && strstr(out, "player kept in"));
    const char *fl = strstr(out, "final:");
    char fin[2048] = "";
    if (fl) snprintf(fin, sizeof fin, "%.*s", (int)(strcspn(fl, "\n") + 1), fl);
    printf("fly, no reload: %sfly, reloaded after tick 50: %s", ref, fin);
    CHECK(ref[0] && !strcmp(ref, fin));
    remove(g_fly_level);
    remove(script);
}

typedef struct wait_state {
    unsigned long long tick;
    char room[64];
    double pos[3];
} wait_state;

/* The window (under Xvfb): the reload runs on a worker thread while the frames go on. The level is
 * edited as soon as play says what it watches (before the first frame); the player, walking from
 * x = 1, needs 2.2 s of simulation to reach x = 7.7, while the reload takes two polls 0.25 s of wall
 * time apart plus a load and one frame, and the simulation never runs faster than the wall clock:
 * the walk ends against the new block whatever the frame rate. */
static int window_mode(const char *xvfb, const char *driver, const char *dir)
{
    char script[1100];
    snprintf(g_level, sizeof g_level, "%s/watch_window.json", dir);
    snprintf(g_tmp, sizeof g_tmp, "%s/watch_window.json.tmp", dir);
    snprintf(script, sizeof script, "%s/watch_window_walk.txt", dir);
    write_level("hall", 0, false);
    FILE *f = fopen(script, "w");
    CHECK(f != NULL);
    if (!f) return 1;
    fprintf(f, "foldspace-input/1 60\n1 0 0 0 0 0 x300\n");
    fclose(f);
    char cmd[4000];
    snprintf(cmd, sizeof cmd, "'%s' -a -s '-screen 0 1280x720x24' '%s' '%s' --replay '%s' --watch --size 320x180 2>&1", xvfb, driver, g_level,
             script);
    FILE *p = popen(cmd, "r");
    CHECK(p != NULL);
    if (!p) return 1;
    char line[2048], final[2048] = "";
    bool edited = false, reloaded = false;
    while (fgets(line, sizeof line, p)) {
        fputs(line, stdout);
        if (!edited && !strncmp(line, "watch:", 6)) {
            write_level("hall", 8, false);
            edited = true;
        }
        if (!strncmp(line, "reload: ", 8) && strstr(line, "reloaded (1 polytope, 0 doors, 1 object") && strstr(line, "player kept in hall"))
            reloaded = true;
        if (!strncmp(line, "final:", 6)) snprintf(final, sizeof final, "%s", line);
    }
    CHECK(pclose(p) == 0);
    CHECK(edited && reloaded);
    double x = 0;
    CHECK(sscanf(final, "final: tick %*u room hall pos %lf", &x) == 1);
    CHECK_NEAR(x, 8 - 0.3, 1e-3);
    remove(g_level);
    remove(script);
    return TEST_RESULT();
}

int main(int argc, char **argv)
{
    if (argc >= 5 && !strcmp(argv[1], "--window")) return window_mode(argv[2], argv[3], argv[4]);
    if (argc < 3) {
        fprintf(stderr, "usage: test_play_watch PLAY_DRIVER TMPDIR\n");
        return 2;
    }
    char script[1100], errpath[1100];
    snprintf(g_level, sizeof g_level, "%s/watch_hall.json", argv[2]);
    snprintf(g_tmp, sizeof g_tmp, "%s/watch_hall.json.tmp", argv[2]);
    snprintf(script, sizeof script, "%s/watch_walk.txt", argv[2]);
    snprintf(errpath, sizeof errpath, "%s/watch_stderr.txt", argv[2]);
    snprintf(g_shots, sizeof g_shots, "%s/watch_shot", argv[2]);
    remove(g_level);
    write_level("hall", 0, false);
    FILE *f = fopen(script, "w");
    CHECK(f != NULL);
    if (!f) return 1;
    fprintf(f, "foldspace-input/1 60\n1 0 0 0 0 0 x400\n");
    fclose(f);

    int to_child[2], from_child[2];
    if (pipe(to_child) || pipe(from_child)) {
        perror("pipe");
        return 1;
    }
    pid_t pid = fork();
    if (pid < 0) {
        perror("fork");
        return 1;
    }
    if (pid == 0) {
        dup2(to_child[0], 0);
        dup2(from_child[1], 1);
        FILE *e = freopen(errpath, "w", stderr);
        (void)e;
        close(to_child[1]);
        close(from_child[0]);
        execl(argv[1], argv[1], g_level, "--headless", "--replay", script, "--watch", "--wait-at", "30,200,230,330", "--size", "160x90",
              "--shots", g_shots, "--shot-at", "20,100,201,232", (char *)NULL);
        fprintf(stderr, "exec %s: %s\n", argv[1], strerror(errno));
        _exit(127);
    }
    close(to_child[0]);
    close(from_child[1]);
    FILE *in = fdopen(from_child[0], "r"), *out = fdopen(to_child[1], "w");
    char line[2048];
    wait_state ws[4];
    int nw = 0;
    char reload_ok[3][2048] = { "", "", "" }, reload_failed[2048] = "", final[2048] = "", watching[2048] = "";
    int nok = 0;
    while (fgets(line, sizeof line, in)) {
        fputs(line, stdout);
        if (!strncmp(line, "watch:", 6)) snprintf(watching, sizeof watching, "%s", line);
        if (!strncmp(line, "final:", 6)) snprintf(final, sizeof final, "%s", line);
        if (!strncmp(line, "reload: ", 8) && strstr(line, " reloaded ") && nok < 3) snprintf(reload_ok[nok++], sizeof reload_ok[0], "%s", line);
        if (!strncmp(line, "reload: ", 8) && strstr(line, "failed")) snprintf(reload_failed, sizeof reload_failed, "%s", line);
        wait_state w;
        if (nw < 4 && sscanf(line, "wait: tick %llu room %63s pos %lf %lf %lf", &w.tick, w.room, &w.pos[0], &w.pos[1], &w.pos[2]) == 5) {
            ws[nw++] = w;
            if (w.tick == 30) write_level("hall", 8, false);
            else if (w.tick == 200) write_level("hall", 8, true);
            else if (w.tick == 230) write_level("hall", 20, false);
            else if (w.tick == 330) write_level("hall2", 20, false);
            fputs("go\n", out);
            fflush(out);
        }
    }
    fclose(in);
    fclose(out);
    int status = 0;
    waitpid(pid, &status, 0);
    CHECK(WIFEXITED(status) && WEXITSTATUS(status) == 0);
    /* stderr of play */
    char err[8192] = "";
    FILE *e = fopen(errpath, "r");
    if (e) {
        size_t n = fread(err, 1, sizeof err - 1, e);
        err[n] = '\0';
        fclose(e);
    }
    fputs(err, stdout);

    const double radius = 0.3;
    CHECK(strstr(watching, "watch_hall.json") && strstr(watching, "watch_hall.game.json (absent)"));
    CHECK_EQ_INT(nw, 4);
    if (nw < 4) return TEST_RESULT();
    /* 1: the block appears after tick 30; the player is kept where it stood, the new world from 31 */
    char want[2048];
    snprintf(want, sizeof want, "reload: after tick 30: %s reloaded (1 polytope, 0 doors, 1 object, 0 triangles); the new world from tick 31; "
                                "player kept in hall at %.6f %.6f %.6f",
             g_level, ws[0].pos[0], ws[0].pos[1], ws[0].pos[2]);
    CHECK(!strncmp(reload_ok[0], want, strlen(want)));
    if (strncmp(reload_ok[0], want, strlen(want))) fprintf(stderr, "expected: %s\n     got: %s", want, reload_ok[0]);
    /* 2: at tick 200 it stands at the block: the new world is the one it walks in (without the block
     * it would be at x = 1 + 3 m/s x 200/60 s - the start-up, about 10.9) */
    CHECK(!strcmp(ws[1].room, "hall"));
    CHECK_NEAR(ws[1].pos[0], 8 - radius, 1e-3);
    /* the broken edit: reported with its place in the file, the old world kept */
    CHECK(strstr(reload_failed, "reload: after tick 200: failed, the running world is kept") != NULL);
    CHECK(strstr(err, "reload after tick 200 failed, the running world is kept:") != NULL);
    CHECK(strstr(err, "watch_hall.json:") != NULL);
    /* 3: still at the block at tick 230 (the replay went on in the old world); the fix reloads */
    CHECK_NEAR(ws[2].pos[0], 8 - radius, 1e-3);
    CHECK(strstr(reload_ok[1], "reload: after tick 230:") && strstr(reload_ok[1], "the new world from tick 231; player kept in hall at"));
    /* it walks on past x = 8 (100 ticks at up to 3 m/s) */
    CHECK(ws[3].pos[0] > 8 + 2.0 && ws[3].pos[0] < 20 - radius);
    /* 4: the room renamed: back to the level's start, said on stdout */
    CHECK(strstr(reload_ok[2], "room hall is gone: back to the level's start in hall2 at 1.000000 2.000000") != NULL);
    /* the replay ran to its end in the new world */
    CHECK(!strncmp(final, "final: tick 400 room hall2 pos ", 31));
    double fx = 0, fy = 0, fz = 0;
    if (sscanf(final, "final: tick 400 room hall2 pos %lf %lf %lf", &fx, &fy, &fz) == 3) {
        printf("after the rename at tick 330: 70 ticks from the start, x = %.6f\n", fx);
        CHECK(fx > 1 + 1.0 && fx < 1 + 70 * 3.0 / 60 + 1e-6);
    }
    /* the HUD: no reload line before the first reload (tick 20), the reload's line after it (100),
     * the error line in red while the broken file is there (201), the reload's line again (232) */
    double b20[3], b100[3], b201[3], b232[3];
    if (band_rgb(20, b20) && band_rgb(100, b100) && band_rgb(201, b201) && band_rgb(232, b232)) {
        printf("HUD line 2, mean sRGB: tick 20 %.1f %.1f %.1f | tick 100 %.1f %.1f %.1f | tick 201 %.1f %.1f %.1f | tick 232 %.1f %.1f %.1f\n",
               b20[0], b20[1], b20[2], b100[0], b100[1], b100[2], b201[0], b201[1], b201[2], b232[0], b232[1], b232[2]);
        CHECK(b201[0] > b201[2] + 15 && b201[0] > b201[1] + 10);                                   /* red band, orange text */
        CHECK(b100[2] - b100[0] > b20[2] - b20[0] + 5 && b232[2] - b232[0] > b20[2] - b20[0] + 5); /* dark blue band */
        CHECK(b20[0] + b20[1] + b20[2] > b100[0] + b100[1] + b100[2] + 30);                        /* no band: the lit wall */
    } else {
        printf("no screenshots (no GPU tracer here): the HUD is not checked\n");
    }
    remove(g_level);
    mesh_reload(argv[1], argv[2], script, errpath);
    noop_reload_fly(argv[1], argv[2], errpath);
    return TEST_RESULT();
}
