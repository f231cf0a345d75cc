add_library(fs_base STATIC fs_base.c)
target_include_directories(fs_base PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
