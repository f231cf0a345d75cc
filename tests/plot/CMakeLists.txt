add_executable(test_plot test_plot.c)
target_link_libraries(test_plot PRIVATE fs_plot fs_testlib)
add_test(NAME plot.canvas COMMAND test_plot)
