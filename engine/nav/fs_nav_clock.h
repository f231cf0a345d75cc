/* fs_nav_clock.h - the fixed-step clock: simulation ticks of a fixed dt, paced by wall time. Part
 * of engine/nav: fs_nav.h includes every part, and its conventions hold here. */
#ifndef FS_NAV_CLOCK_H
#define FS_NAV_CLOCK_H

#include <stdint.h>

typedef struct fs_nav_clock {
    double dt;        /* simulation step, seconds */
    double accum;     /* wall time not yet simulated */
    double max_frame; /* frame time clamp: catch-up after a stall is bounded */
    uint64_t tick;
} fs_nav_clock;
void fs_nav_clock_init(fs_nav_clock *c, double tick_rate);
/* Add one frame's wall time; returns how many ticks to simulate now. */
int fs_nav_clock_advance(fs_nav_clock *c, double frame_seconds);
double fs_nav_clock_alpha(const fs_nav_clock *c); /* for render interpolation */

#endif
