/* fs_nav_script.h - input scripts: one fs_nav_input per tick, as text (docs/playing.md). Part of
 * engine/nav: fs_nav.h includes every part, and its conventions hold here. */
#ifndef FS_NAV_SCRIPT_H
#define FS_NAV_SCRIPT_H

#include "fs_base.h"
#include "fs_nav_player.h"

/* Text format, one tick per line (see docs/playing.md):
 *   foldspace-input/1 <tick_rate>
 *   <fwd> <side> <up> <yaw> <pitch> <buttons> [xCOUNT]
 * '#' starts a comment. xCOUNT repeats the line COUNT ticks. A script holds at most
 * FS_NAV_SCRIPT_MAX_TICKS ticks (24 MiB of inputs; 4.8 hours at 60 Hz) and its file at most
 * FS_NAV_SCRIPT_MAX_BYTES; both are checked before anything is allocated. */
#define FS_NAV_SCRIPT_MAX_TICKS (1 << 20)
#define FS_NAV_SCRIPT_MAX_BYTES (64u << 20)
typedef struct fs_nav_script {
    double tick_rate;
    int count, cap;
    fs_nav_input *ticks;
} fs_nav_script;
void fs_nav_script_init(fs_nav_script *s, double tick_rate);
fs_status fs_nav_script_push(fs_nav_script *s, const fs_nav_input *in, int repeat, fs_error *err);
fs_status fs_nav_script_load(const char *path, fs_nav_script *s, fs_error *err);
fs_status fs_nav_script_save(const char *path, const fs_nav_script *s, fs_error *err);
void fs_nav_script_free(fs_nav_script *s);

#endif
