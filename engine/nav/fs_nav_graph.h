/* fs_nav_graph.h - the navigation graph and the planner: A* on the L2 heuristic or Dijkstra
 * (Section 7.5). Part of engine/nav: fs_nav.h includes every part, and its conventions hold here. */
#ifndef FS_NAV_GRAPH_H
#define FS_NAV_GRAPH_H

#include <stdbool.h>
#include "fs_world.h"

typedef struct fs_nav_graph fs_nav_graph;

typedef struct fs_nav_graph_params {
    double cell;    /* grid spacing over the floors */
    double radius;  /* body radius: clearance from walls and objects */
    double connect; /* connect nodes of a room closer than this (and with a free segment) */
} fs_nav_graph_params;
#define FS_NAV_GRAPH_DEFAULT ((fs_nav_graph_params){ .cell = 0.5, .radius = 0.3, .connect = 1.2 })
/* Grid points over all floors (counted from the rooms' bounds and the cell before anything is
 * allocated): a room of 10^6 m or a cell of 10^-6 m is FS_ERR_LIMIT, not a memory bomb. 65536
 * points keep the graph under about 60 MB; seasons.json, the largest content level, counts 26533
 * (24945 nodes, 23 MB) (docs/hardening.md). */
#define FS_NAV_GRAPH_MAX_NODES (1 << 16)

typedef struct fs_nav_node {
    int room;
    double pos[3];  /* body centre, room-local */
    int room2;      /* door nodes: the other room (-1 for grid nodes) */
    double pos2[3]; /* door nodes: the same point in room2 coordinates */
    int door;       /* door nodes: the room->room2 door, else -1 */
} fs_nav_node;

typedef enum fs_nav_algo { FS_NAV_ASTAR = 0,
                           FS_NAV_DIJKSTRA = 1 } fs_nav_algo;

typedef struct fs_nav_path {
    int *nodes;
    int count;           /* start ... goal; empty when unreachable */
    double cost;         /* intrinsic length; INFINITY when unreachable */
    int expanded;        /* nodes taken off the open list */
    bool used_heuristic; /* false: A* fell back to Dijkstra (no poses) */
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

#endif
