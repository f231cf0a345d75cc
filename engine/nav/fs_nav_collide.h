/* fs_nav_collide.h - the narrow world interface movement code sees, and its fs_world
 * implementation (walls, objects and the neighbours beyond each door). Part of engine/nav:
 * fs_nav.h includes every part, and its conventions hold here. */
#ifndef FS_NAV_COLLIDE_H
#define FS_NAV_COLLIDE_H

#include <stdbool.h>
#include "fs_world.h"

typedef struct fs_nav_trace {
    double fraction;  /* of the move done before touching, 1 = free */
    double normal[3]; /* contact normal, pointing from the surface towards the body */
    bool hit;
} fs_nav_trace;

enum { FS_NAV_IN_ROOM = 0,
       FS_NAV_CROSSED = 1,
       FS_NAV_OUTSIDE = 2 };

typedef struct fs_nav_world_if {
    void *user;
    int m;
    /* Sweep a sphere of `radius` from start to end, in room-local coordinates. */
    void (*trace)(void *user, int room, const double start[3], const double end[3], double radius,
                  fs_nav_trace *out);
    /* Where is the body centre p (room-local)? FS_NAV_IN_ROOM; FS_NAV_CROSSED: beyond a door plane by
     * more than the hysteresis band, *to_room and xform (room-local -> to_room-local) are set;
     * FS_NAV_OUTSIDE: outside without a door (should not happen: walls stop the body). */
    int (*contents)(void *user, int room, const double p[3], int *to_room, double xform[4][4]);
} fs_nav_world_if;

/* The fs_world implementation: per room, its walls (facets minus door patches), objects, and the
 * neighbours' walls and objects near each door, mapped through the door isometry into the room's
 * frame and only considered beyond the door plane (a body straddling a doorway touches both sides). */
typedef struct fs_nav_collision fs_nav_collision;
fs_status fs_nav_collision_create(const fs_world *w, double max_radius, fs_nav_collision **out, fs_error *err);
void fs_nav_collision_destroy(fs_nav_collision *c);
fs_nav_world_if fs_nav_collision_iface(fs_nav_collision *c);
/* Hysteresis band of the centre beyond a door plane before the room changes (default 1e-3). */
void fs_nav_collision_set_hysteresis(fs_nav_collision *c, double h);

#endif
