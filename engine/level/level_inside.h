/* level_inside.h - is a point strictly inside a closed triangle mesh (the loader's "light inside an
 * object" check, docs/hardening.md)? Private to engine/level. */
#ifndef LEVEL_INSIDE_H
#define LEVEL_INSIDE_H
#include <stdbool.h>
#include "fs_world.h"

/* Parity of a ray from p through the triangles: 1 when p is strictly inside (odd crossings), 0 when
 * outside or on the surface, -1 when every probe direction grazed an edge or a vertex (undecided). */
int level_point_in_tris(const fs_tri *tris, int n, const double p[3]);

/* Closed: every edge (a pair of exactly equal corner positions) is shared by an even number of the
 * triangles: two for a watertight surface. Then parity has a meaning. *nomem on allocation failure
 * (then false). */
bool level_tris_closed(const fs_tri *tris, int n, bool *nomem);
#endif
