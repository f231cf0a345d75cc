# fs_smooth: the smooth-manifold tracer of the paper's Section 3 (docs/smooth.md). It reads scene
# files with engine/level's JSON getters (level_local.h), so it links fs_level.
add_library(fs_smooth STATIC smooth_manifold.c smooth_trace.c smooth_load.c)
fs_public_headers(fs_smooth)
fs_private_headers(fs_smooth level)
target_link_libraries(fs_smooth PUBLIC fs_world fs_image fs_math PRIVATE fs_level PkgConfig::JANSSON Threads::Threads m)
