/* level_door.h - private to engine/level: doors given by turn and mirror (level_door.c). */
#ifndef LEVEL_DOOR_H
#define LEVEL_DOOR_H

#include <stdbool.h>
#include <stddef.h>

#include "fs_world.h"

/* Two door patches as resolved points (the whole facet when the file gives no patch), and what the
 * file asks for. */
typedef struct level_door_spec {
    int m;
    const fs_polytope *A, *B;
    int fa, fb;
    int np;
    const double (*pa)[3], (*pb)[3];
    bool has_map;
    const int *map;
    bool has_turn;
    double turn; /* degrees */
    bool mirror;
} level_door_spec;

/* One congruent gluing of the two patches. */
typedef struct level_door_gluing {
    int map[FS_MAX_PATCH_VERTS];
    bool mirror; /* orientation-reversing */
    double turn; /* degrees in [0, 360) */
    double residual;
} level_door_gluing;

/* Every congruent gluing (at most cap); returns the count. */
int level_door_gluings(const level_door_spec *s, level_door_gluing *out, int cap);
/* "turn 0, 180; "mirror": true with turn 90, 270"; which: -1 all, 0 without mirror, 1 mirrors. */
void level_door_describe(const level_door_gluing *g, int n, int which, char *out, size_t size);
/* The vertex map the door asks for, or an error message (FS_ERR_GEOMETRY) naming the turns and
 * mirrors that would make the patches congruent. FS_OK with a map that is not congruent leaves the
 * report to fs_world_add_door (no correspondence is congruent). */
fs_status level_door_resolve(const level_door_spec *s, int map_out[FS_MAX_PATCH_VERTS], char *msg, size_t size);

#endif
