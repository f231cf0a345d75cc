# Benchmarks that print tables (not tests). fs_table2: the paper's Table 2 (docs/smooth.md).
add_executable(fs_table2 table2.c)
target_link_libraries(fs_table2 PRIVATE fs_smooth fs_level fs_light fs_world m)
target_include_directories(fs_table2 PRIVATE ${FS_ROOT}/engine/light)
target_compile_definitions(fs_table2 PRIVATE FS_BENCH_CONTENT_DIR="${FS_CONTENT_DIR}")
