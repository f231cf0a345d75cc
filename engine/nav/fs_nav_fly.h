/* fs_nav_fly.h - free flight (`foldspace play --fly`): the camera of paper Sec. 3.2 (Fig. 3 look
 * update, so yaw and pitch compose into roll too, plus an explicit roll) carried by a sphere body
 * with no gravity. It moves with the walker's collision (fs_nav_world_if: walls, door frames and
 * objects stop and slide it, door patches let it through with their gluing isometries), so flying
 * and walking meet the same world. The camera is the body's centre. */
#ifndef FS_NAV_FLY_H
#define FS_NAV_FLY_H

#include "fs_nav_cam.h"     /* fs_nav_cam */
#include "fs_nav_collide.h" /* fs_nav_world_if */
#include "fs_nav_player.h"  /* fs_nav_body_params, fs_nav_input */

/* Roll buttons of fs_nav_input.buttons (so input scripts record them): roll the up vector towards
 * the left / the right about the view at FS_NAV_FLY_ROLL_RATE radians per second. */
enum { FS_NAV_BTN_ROLL_LEFT = 4u,
       FS_NAV_BTN_ROLL_RIGHT = 8u };
#define FS_NAV_FLY_ROLL_RATE 1.5

/* One fixed step: look (in->yaw along left, in->pitch along up, Fig. 3), roll from the buttons,
 * then fly at bp->walk_speed along in->fwd (view), in->side (right = -left) and in->up (up; the
 * jump button counts as up = 1 when in->up is 0; m = 2 ignores up), the wish clamped to length 1,
 * with no inertia: a tick moves walk_speed * dt exactly when nothing is in the way. The move is cut
 * into substeps of at most min(bp->max_substep, radius / 2), slides along what it touches, and the
 * centre decides the room after each substep (hysteresis of the collision world). Returns the doors
 * crossed in this step (also added to c->crossings). */
int fs_nav_fly_tick(fs_nav_cam *c, const fs_nav_body_params *bp, const fs_nav_world_if *wi, const fs_nav_input *in,
                    double dt);
/* The tracers' camera: the centre may lie in the hysteresis band just beyond a door plane, outside
 * its polytope; then it is mapped through that door first. */
void fs_nav_fly_camera(const fs_nav_cam *c, const fs_world *w, double fov_deg, fs_camera *out);

#endif
