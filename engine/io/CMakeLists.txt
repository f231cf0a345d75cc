# fs_io: input files bounded before reading, asset paths kept inside a content root, outputs that
# replace nothing they should not (docs/hardening.md).
add_library(fs_io STATIC fs_io.c)
target_include_directories(fs_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fs_io PUBLIC fs_base)
