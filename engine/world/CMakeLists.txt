add_library(fs_world STATIC fs_world.c fs_sky.c fs_texture.c)
target_include_directories(fs_world PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fs_world PUBLIC fs_base fs_math m)
target_include_directories(fs_world PUBLIC ${FS_ROOT}/shaders)
