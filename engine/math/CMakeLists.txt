add_library(fs_math STATIC fs_math.c)
target_include_directories(fs_math PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fs_math PUBLIC m)
