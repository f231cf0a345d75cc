add_library(fs_world STATIC fs_world.c fs_sky.c)
fs_public_headers(fs_world EXTRA ${FS_ROOT}/shaders/fs_shared.h)
target_link_libraries(fs_world PUBLIC fs_base fs_math m)
