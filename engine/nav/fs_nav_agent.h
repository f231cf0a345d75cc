/* fs_nav_agent.h - agents: non-player bodies that walk a planned path with the player's walk code.
 * Part of engine/nav: fs_nav.h includes every part, and its conventions hold here. */
#ifndef FS_NAV_AGENT_H
#define FS_NAV_AGENT_H

#include <stdbool.h>
#include "fs_nav_graph.h"
#include "fs_nav_player.h"

/* A non-player body that walks a planned path with the player's walk code: its "brain" produces an
 * fs_nav_input each tick (turn towards the next waypoint, walk), so an agent can also drive the
 * player and its inputs can be recorded as a script. */
typedef struct fs_nav_agent {
    fs_nav_player body;
    fs_nav_path path;
    int next;     /* index into path.nodes of the waypoint being approached */
    double speed; /* fraction of walk_speed, 0..1 */
    bool done;
    int mark_node, mark_crossings; /* door waypoint being passed, and the body's crossings then */
} fs_nav_agent;
fs_status fs_nav_agent_plan(fs_nav_agent *a, const fs_nav_graph *g, int goal_room, const double goal[3],
                            fs_error *err);
void fs_nav_agent_think(fs_nav_agent *a, const fs_nav_graph *g, const fs_nav_body_params *bp, fs_nav_input *out);
void fs_nav_agent_free(fs_nav_agent *a);

#endif
