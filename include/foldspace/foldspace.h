/* foldspace/foldspace.h - the umbrella header of the installed library (docs/api.md): everything a
 * program needs to load a level, render it (GPU or the CPU reference), light it, concatenate it and
 * walk it. Link with the CMake target foldspace::foldspace or `pkg-config --libs foldspace`. The
 * headers keep their engine folders (engine/<subsystem>/fs_<name>.h), as in the source tree. */
#ifndef FOLDSPACE_H
#define FOLDSPACE_H

/* the installed fs_concat is built with the world adapters (fs_concat_problem_from_world, ...) */
#ifndef FS_CONCAT_HAS_WORLD
#define FS_CONCAT_HAS_WORLD 1
#endif

#define FOLDSPACE_VERSION_MAJOR 0
#define FOLDSPACE_VERSION_MINOR 1

#include "engine/base/fs_base.h"
#include "engine/math/fs_math.h"
#include "engine/world/fs_world.h"
#include "engine/image/fs_image.h"
#include "engine/image/fs_exr.h"
#include "engine/asset/fs_asset.h"
#include "engine/level/fs_level.h"
#include "engine/import/fs_import.h"
#include "engine/light/fs_light.h"
#include "engine/ref/fs_ref.h"
#include "engine/gpu/fs_gpu.h"
#include "engine/gpu/fs_gpu_resident.h"
#include "engine/concat/fs_concat.h"
#include "engine/plot/fs_plot.h"
#include "engine/nav/fs_nav.h"

#endif
