/* nav_local.h - private to the nav module's files: the shared 3-vector and 4x4 affine helpers
 * (engine/base/fs_vec3.h) and the public header. Not part of the public API. */
#ifndef NAV_LOCAL_H
#define NAV_LOCAL_H

#include <math.h>
#include <string.h>

#include "fs_nav.h"
#include "fs_vec3.h"

#endif
