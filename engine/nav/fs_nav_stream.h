/* fs_nav_stream.h - streaming by distance (Section 7.5): the polytopes a camera keeps resident.
 * Part of engine/nav: fs_nav.h includes every part, and its conventions hold here. */
#ifndef FS_NAV_STREAM_H
#define FS_NAV_STREAM_H

#include <stdint.h>
#include "fs_math.h"
#include "fs_world.h"

/* Lower bound of the distance in R^n from the n-D point c to the image of polytope `poly`. */
double fs_nav_poly_l2_lower(const fs_world *w, int poly, fs_vec c);
/* Residency set of a camera at (poly, pos): polytopes whose L2 distance (of the n-D images, a lower
 * bound of the geodesic distance) is within `budget` and that are reached from `poly` through doors
 * and such polytopes only (a walk whose cost follows the set, not the world). Without poses, a door-graph lower bound is
 * used instead. mask[npolytopes] is set to 0/1; returns the number resident. */
int fs_nav_resident(const fs_world *w, int poly, const double pos[3], double budget, uint8_t *mask);

#endif
