# fs_plot: a tiny RGB canvas with lines, filled polygons, a built-in bitmap font and line plots.
add_library(fs_plot STATIC fs_plot.c)
fs_public_headers(fs_plot)
target_link_libraries(fs_plot PUBLIC m)
