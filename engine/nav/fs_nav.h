/* fs_nav.h - the game runtime: moving a camera and a player body through a manifold of glued
 * polytopes (paper Sections 3.2, 4.1, Appendix A), collision, path planning with an n-D L2
 * heuristic (Section 7.5), streaming by distance (Section 7.5), input scripts and the fixed-step clock.
 *
 * Conventions of this module:
 *  - Intrinsic state (polytope index + local 3-vector, as in fs_world.h) is the authority; the n-D
 *    state (fs_nav_cam_nd) is an independent shadow kept from the poses, used to check the two agree.
 *  - Local vectors are double[3] (m = 2 uses x, y; z = 0). Output arguments come last.
 *  - Movement code sees the world only through fs_nav_world_if (trace / contents callbacks), so a
 *    test can hand it a tiny world; fs_nav_collision implements it for an fs_world.
 *  - Simulation time is ticks of a fixed dt (fs_nav_clock); wall time only paces and profiles.
 *  - Objects that allocate come in create/destroy pairs; failure is an fs_status plus fs_error.
 * This header is an umbrella: each concern has its own small header below, and a caller may include
 * only the one it needs.
 */
#ifndef FS_NAV_H
#define FS_NAV_H

#include "fs_nav_cam.h"     /* free camera, intrinsic and n-D */
#include "fs_nav_collide.h" /* narrow world interface, collision against an fs_world */
#include "fs_nav_player.h"  /* player body, input, the walk tick */
#include "fs_nav_clock.h"   /* fixed-step clock */
#include "fs_nav_script.h"  /* input scripts */
#include "fs_nav_graph.h"   /* navigation graph, A* / Dijkstra, planning */
#include "fs_nav_agent.h"   /* agents walking planned paths */
#include "fs_nav_guide.h"   /* guides of a level */
#include "fs_nav_stream.h"  /* streaming by distance */
#include "fs_nav_fly.h"     /* free flight on the collision world */

#endif
