/* fs_nav_guide.h - the guides of a level (content/levels/<level>.game.json): walks to show, read
 * from JSON. Part of engine/nav: fs_nav.h includes every part, and its conventions hold here. */
#ifndef FS_NAV_GUIDE_H
#define FS_NAV_GUIDE_H

#include "fs_world.h"

/* Guides of a level: content/levels/<level>.game.json, {"format": "foldspace-game/1", "guides":
 * [{"name", "start": {"room", "pos"}, "via": [{"room", "pos"}, ...] (optional), "goal": {"room",
 * "pos"}, "speed"}]}. A guide walks start -> via... -> goal and back the same stops reversed. */
#define FS_NAV_MAX_VIA 8
typedef struct fs_nav_guide_def {
    char name[64];
    int start_room, goal_room;
    double start[3], goal[3];
    double speed;
    int nvia; /* stops between start and goal, in order */
    int via_room[FS_NAV_MAX_VIA];
    double via[FS_NAV_MAX_VIA][3];
} fs_nav_guide_def;
/* Reads up to cap guides; *count gets the number read. Missing file: FS_ERR_IO. */
fs_status fs_nav_guides_load(const char *path, const fs_world *w, fs_nav_guide_def *out, int cap, int *count,
                             fs_error *err);

#endif
