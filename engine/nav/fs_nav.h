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
 */
#ifndef FS_NAV_H
#define FS_NAV_H

#include <stdbool.h>
#include <stdint.h>

#include "fs_math.h"
#include "fs_world.h"

/* ------------------------------------------------------------------ free camera (Sec. 3.2, 4.1) */

/* Intrinsic camera: polytope, local position and orthonormal basis {left, up, view} with
 * left = up x view (fs_camera_left). m = 2: up = +z, left = z x view. */
typedef struct fs_nav_cam {
    int poly;
    double pos[3], view[3], up[3], left[3];
    int crossings;            /* doors crossed since init */
} fs_nav_cam;

/* The same camera in R^n from the poses (paper Sec. 3.2: "all operations are made in the embedding
 * space"). Basis vectors are n-D and lie in the tangent space of the current polytope. */
typedef struct fs_nav_cam_nd {
    int n, m, poly;
    fs_vec pos, view, up, left;
    int crossings;
} fs_nav_cam_nd;

void fs_nav_cam_init(fs_nav_cam *c, const fs_world *w, int poly, const double pos[3],
                     const double view[3], const double up[3]);
/* From the world's camera (w->camera). */
void fs_nav_cam_from_world(fs_nav_cam *c, const fs_world *w);
/* Mouse look (Fig. 3): view' = normalize(view + a left + b up), left' = normalize(up x view'),
 * up' = view' x left'. m = 2 ignores b. */
void fs_nav_cam_look(fs_nav_cam *c, int m, double a_left, double b_up);
/* Advance by a local displacement, crossing door patches with the doors' gluing isometries and
 * sliding along walls (the camera never leaves the manifold). Returns doors crossed. */
int fs_nav_cam_move(fs_nav_cam *c, const fs_world *w, const double delta[3]);
/* Velocity in camera terms (fwd along view, right = -left, up) -> local displacement * dt. */
void fs_nav_cam_velocity(const fs_nav_cam *c, double fwd, double right, double upv, double dt,
                         double out[3]);
/* As an fs_camera for the tracers. */
void fs_nav_cam_to_camera(const fs_nav_cam *c, double fov_deg, fs_camera *out);

/* n-D shadow. Needs w->has_poses; returns false otherwise. */
bool fs_nav_cam_nd_init(fs_nav_cam_nd *c, const fs_world *w, const fs_nav_cam *from);
/* Mouse look with eq. 7: left' = cross(up, view', normals...), up' = cross(view', left', normals...)
 * (the normals go last; with this order the result agrees with the local convention). */
void fs_nav_cam_nd_look(fs_nav_cam_nd *c, const fs_world *w, double a_left, double b_up);
/* Advance by an n-D displacement (in the tangent space); exits are found with the n-D facet planes
 * and crossings apply the rotation of docs/math.md (NOT eq. 5-6 as printed), after which position and
 * basis are projected onto the new polytope's flat and re-orthonormalized (Appendix A). */
int fs_nav_cam_nd_move(fs_nav_cam_nd *c, const fs_world *w, fs_vec delta);
fs_vec fs_nav_cam_nd_velocity(const fs_nav_cam_nd *c, double fwd, double right, double upv, double dt);
/* max |B^T B - I| of the basis, and the largest normal component of a basis vector. */
void fs_nav_cam_nd_errors(const fs_nav_cam_nd *c, const fs_world *w, double *orth_err, double *tangent_err);
/* Largest distance between the intrinsic camera's pose image and the n-D camera (position and
 * basis vectors); +INFINITY if they are in different polytopes. */
double fs_nav_cam_compare(const fs_world *w, const fs_nav_cam *a, const fs_nav_cam_nd *b);

/* ------------------------------------------------------------------ narrow world interface */

typedef struct fs_nav_trace {
    double fraction;          /* of the move done before touching, 1 = free */
    double normal[3];         /* contact normal, pointing from the surface towards the body */
    bool hit;
} fs_nav_trace;

enum { FS_NAV_IN_ROOM = 0, FS_NAV_CROSSED = 1, FS_NAV_OUTSIDE = 2 };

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

/* ------------------------------------------------------------------ player body */

typedef struct fs_nav_body_params {
    double radius;            /* sphere body */
    double eye_height;        /* eye above the sphere centre */
    double gravity;           /* m = 3 only; along local -z */
    double walk_speed, accel, air_accel, jump_speed;
    double max_substep;       /* longest straight move per collision step (anti-tunnelling) */
} fs_nav_body_params;
#define FS_NAV_BODY_DEFAULT ((fs_nav_body_params){ .radius = 0.3, .eye_height = 0.35, .gravity = 9.81, \
    .walk_speed = 3.0, .accel = 12.0, .air_accel = 2.0, .jump_speed = 4.0, .max_substep = 0.1 })

enum { FS_NAV_BTN_JUMP = 1u, FS_NAV_BTN_SHOT = 2u };

/* One tick of input: move axes in [-1, 1], look deltas in radians (yaw > 0 turns left, pitch > 0
 * looks up), buttons. */
typedef struct fs_nav_input {
    float fwd, side, up;
    float yaw, pitch;
    uint32_t buttons;
} fs_nav_input;

typedef struct fs_nav_player {
    int room;
    double pos[3];            /* sphere centre, room-local */
    double vel[3];
    double fwd[3];            /* horizontal heading (unit, z = 0) */
    double pitch;             /* radians, clamped to +-89 degrees */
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

/* ------------------------------------------------------------------ fixed-step clock */

typedef struct fs_nav_clock {
    double dt;                /* simulation step, seconds */
    double accum;             /* wall time not yet simulated */
    double max_frame;         /* frame time clamp: catch-up after a stall is bounded */
    uint64_t tick;
} fs_nav_clock;
void fs_nav_clock_init(fs_nav_clock *c, double tick_rate);
/* Add one frame's wall time; returns how many ticks to simulate now. */
int fs_nav_clock_advance(fs_nav_clock *c, double frame_seconds);
double fs_nav_clock_alpha(const fs_nav_clock *c);   /* for render interpolation */

/* ------------------------------------------------------------------ input scripts */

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

/* ------------------------------------------------------------------ path planning (Sec. 7.5) */

typedef struct fs_nav_graph fs_nav_graph;

typedef struct fs_nav_graph_params {
    double cell;              /* grid spacing over the floors */
    double radius;            /* body radius: clearance from walls and objects */
    double connect;           /* connect nodes of a room closer than this (and with a free segment) */
} fs_nav_graph_params;
#define FS_NAV_GRAPH_DEFAULT ((fs_nav_graph_params){ .cell = 0.5, .radius = 0.3, .connect = 1.2 })
/* Grid points over all floors (counted from the rooms' bounds and the cell before anything is
 * allocated): a room of 10^6 m or a cell of 10^-6 m is FS_ERR_LIMIT, not a memory bomb. 65536
 * points keep the graph under about 60 MB; seasons.json, the largest content level, counts 26533
 * (24945 nodes, 23 MB) (docs/hardening.md). */
#define FS_NAV_GRAPH_MAX_NODES (1 << 16)

typedef struct fs_nav_node {
    int room;
    double pos[3];            /* body centre, room-local */
    int room2;                /* door nodes: the other room (-1 for grid nodes) */
    double pos2[3];           /* door nodes: the same point in room2 coordinates */
    int door;                 /* door nodes: the room->room2 door, else -1 */
} fs_nav_node;

typedef enum fs_nav_algo { FS_NAV_ASTAR = 0, FS_NAV_DIJKSTRA = 1 } fs_nav_algo;

typedef struct fs_nav_path {
    int *nodes; int count;    /* start ... goal; empty when unreachable */
    double cost;              /* intrinsic length; INFINITY when unreachable */
    int expanded;             /* nodes taken off the open list */
    bool used_heuristic;      /* false: A* fell back to Dijkstra (no poses) */
} fs_nav_path;

fs_status fs_nav_graph_build(const fs_world *w, const fs_nav_graph_params *gp, fs_nav_graph **out, fs_error *err);
void fs_nav_graph_destroy(fs_nav_graph *g);
int fs_nav_graph_count(const fs_nav_graph *g);
int fs_nav_graph_edge_count(const fs_nav_graph *g);
const fs_nav_node *fs_nav_graph_node(const fs_nav_graph *g, int i);
/* Nearest node of `room` to a local point with a free straight segment to it (-1 if none). */
int fs_nav_graph_nearest(const fs_nav_graph *g, int room, const double pos[3]);
/* The heuristic in use: L2 in R^n minus `margin` (pose residual x door nodes, docs/math.md), or none. */
bool fs_nav_graph_has_heuristic(const fs_nav_graph *g, double *margin);
double fs_nav_graph_heuristic(const fs_nav_graph *g, int node, int goal);
/* A* (re-opens closed nodes, so an admissible heuristic suffices) or Dijkstra. */
fs_status fs_nav_find_path(const fs_nav_graph *g, int start, int goal, fs_nav_algo algo, fs_nav_path *out,
                           fs_error *err);
/* A walk from point a of room_a to point b of room_b (room-local). Each point must lie in its room,
 * over a floor that is not a door, with a body of the graph's radius there clear of walls and
 * objects; otherwise an error names the room and the point (nothing is moved silently). For m = 3
 * the height is taken down to the walking plane (floor + radius), where the nodes are; start and
 * goal get the points used. The walk starts at a, follows straight clear legs to and from graph
 * nodes (out->nodes: the nodes between, possibly none when b is in straight reach) and ends at b;
 * out->cost is its whole length, INFINITY when b cannot be reached. */
fs_status fs_nav_plan(const fs_nav_graph *g, int room_a, const double a[3], int room_b, const double b[3], fs_nav_algo algo,
                      fs_nav_path *out, double start[3], double goal[3], fs_error *err);
void fs_nav_path_free(fs_nav_path *p);

/* ------------------------------------------------------------------ agents */

/* A non-player body that walks a planned path with the player's walk code: its "brain" produces an
 * fs_nav_input each tick (turn towards the next waypoint, walk), so an agent can also drive the
 * player and its inputs can be recorded as a script. */
typedef struct fs_nav_agent {
    fs_nav_player body;
    fs_nav_path path;
    int next;                 /* index into path.nodes of the waypoint being approached */
    double speed;             /* fraction of walk_speed, 0..1 */
    bool done;
    int mark_node, mark_crossings; /* door waypoint being passed, and the body's crossings then */
} fs_nav_agent;
fs_status fs_nav_agent_plan(fs_nav_agent *a, const fs_nav_graph *g, int goal_room, const double goal[3],
                            fs_error *err);
void fs_nav_agent_think(fs_nav_agent *a, const fs_nav_graph *g, const fs_nav_body_params *bp, fs_nav_input *out);
void fs_nav_agent_free(fs_nav_agent *a);

/* Guides of a level: content/levels/<level>.game.json, {"format": "foldspace-game/1", "guides":
 * [{"name", "start": {"room", "pos"}, "via": [{"room", "pos"}, ...] (optional), "goal": {"room",
 * "pos"}, "speed"}]}. A guide walks start -> via... -> goal and back the same stops reversed. */
#define FS_NAV_MAX_VIA 8
typedef struct fs_nav_guide_def {
    char name[64];
    int start_room, goal_room;
    double start[3], goal[3];
    double speed;
    int nvia;                              /* stops between start and goal, in order */
    int via_room[FS_NAV_MAX_VIA];
    double via[FS_NAV_MAX_VIA][3];
} fs_nav_guide_def;
/* Reads up to cap guides; *count gets the number read. Missing file: FS_ERR_IO. */
fs_status fs_nav_guides_load(const char *path, const fs_world *w, fs_nav_guide_def *out, int cap, int *count,
                             fs_error *err);

/* ------------------------------------------------------------------ streaming (Sec. 7.5) */

/* Lower bound of the distance in R^n from the n-D point c to the image of polytope `poly`. */
double fs_nav_poly_l2_lower(const fs_world *w, int poly, fs_vec c);
/* Residency set of a camera at (poly, pos): polytopes whose L2 distance (of the n-D images, a lower
 * bound of the geodesic distance) is within `budget`. Without poses, a door-graph lower bound is
 * used instead. mask[npolytopes] is set to 0/1; returns the number resident. */
int fs_nav_resident(const fs_world *w, int poly, const double pos[3], double budget, uint8_t *mask);

#endif
