/* fs_nav_player.h - the player body: parameters, one tick of input, the fixed-step walk with
 * collision and the eye camera. Part of engine/nav: fs_nav.h includes every part, and its
 * conventions hold here. */
#ifndef FS_NAV_PLAYER_H
#define FS_NAV_PLAYER_H

#include <stdbool.h>
#include <stdint.h>
#include "fs_nav_collide.h"
#include "fs_world.h"

typedef struct fs_nav_body_params {
    double radius;     /* sphere body */
    double eye_height; /* eye above the sphere centre */
    double gravity;    /* m = 3 only; along local -z */
    double walk_speed, accel, air_accel, jump_speed;
    double max_substep; /* longest straight move per collision step (anti-tunnelling) */
} fs_nav_body_params;
#define FS_NAV_BODY_DEFAULT ((fs_nav_body_params){ .radius = 0.3, .eye_height = 0.35, .gravity = 9.81, .walk_speed = 3.0, .accel = 12.0, .air_accel = 2.0, .jump_speed = 4.0, .max_substep = 0.1 })

enum { FS_NAV_BTN_JUMP = 1u,
       FS_NAV_BTN_SHOT = 2u };

/* One tick of input: move axes in [-1, 1], look deltas in radians (yaw > 0 turns left, pitch > 0
 * looks up), buttons. */
typedef struct fs_nav_input {
    float fwd, side, up;
    float yaw, pitch;
    uint32_t buttons;
} fs_nav_input;

typedef struct fs_nav_player {
    int room;
    double pos[3]; /* sphere centre, room-local */
    double vel[3];
    double fwd[3]; /* horizontal heading (unit, z = 0) */
    double pitch;  /* radians, clamped to +-89 degrees */
    bool on_ground;
    int crossings;
    uint64_t ticks;
} fs_nav_player;

void fs_nav_player_init(fs_nav_player *p, int room, const double pos[3], const double fwd[3]);
/* One fixed step: look, accelerate towards the wish velocity, gravity, jump, then the slide move cut
 * into substeps; after every substep the centre decides the room (with hysteresis). */
void fs_nav_player_tick(fs_nav_player *p, const fs_nav_body_params *bp, const fs_nav_world_if *wi,
                        const fs_nav_input *in, double dt);
/* Eye camera for rendering. If the eye lies beyond a door plane of the body's room, it is moved into
 * the neighbour through that door (needs the world for that). */
void fs_nav_player_camera(const fs_nav_player *p, const fs_world *w, const fs_nav_body_params *bp,
                          double fov_deg, fs_camera *out);

#endif
