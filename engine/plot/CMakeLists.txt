# fs_plot: a tiny RGB canvas with lines, filled polygons, a built-in bitmap font and line plots.
add_library(fs_plot STATIC fs_plot.c)
target_include_directories(fs_plot PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fs_plot PUBLIC m)
