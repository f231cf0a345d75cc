# fs_nav: camera navigation, player movement and collision, path planning, streaming, input scripts.
add_library(fs_nav STATIC nav_cam.c nav_collide.c nav_move.c nav_path.c nav_stream.c nav_script.c)
fs_public_headers(fs_nav)
target_link_libraries(fs_nav PUBLIC fs_world fs_math PRIVATE fs_io PkgConfig::JANSSON m)
