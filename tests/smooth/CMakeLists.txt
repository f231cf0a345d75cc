# Tests of the smooth-manifold tracer (engine/smooth) and the Table 2 / convergence benches.
add_executable(test_smooth test_smooth.c)
target_link_libraries(test_smooth PRIVATE fs_smooth fs_level fs_gpu fs_image fs_testlib m)
target_compile_definitions(test_smooth PRIVATE FS_TEST_CONTENT_DIR="${FS_CONTENT_DIR}")
add_test(NAME smooth_test_smooth COMMAND test_smooth)
# It renders on the GPU too, so it takes the GPU tests' lavapipe leak suppression (tests/gpu/lsan_lavapipe.supp).
set_tests_properties(smooth_test_smooth PROPERTIES
  ENVIRONMENT "${FS_TEST_ENV};LSAN_OPTIONS=suppressions=${FS_ROOT}/tests/gpu/lsan_lavapipe.supp:print_suppressions=0" TIMEOUT 300
  LABELS gpu)
# The convergence table and pictures of docs/smooth.md (not a test).
add_executable(fs_smooth_converge smooth_converge.c)
target_link_libraries(fs_smooth_converge PRIVATE fs_smooth fs_level fs_gpu fs_image m)
target_compile_definitions(fs_smooth_converge PRIVATE FS_TEST_CONTENT_DIR="${FS_CONTENT_DIR}")
# The S^3 refinement check (docs/smooth.md "Refinement"): the image difference to the smooth S^3 must
# shrink along 16-cell -> its 1024-cell subdivision -> the 600-cell's 4800-cell subdivision, on the
# same 3 random views (the mean absolute difference over the pixels the smooth rays hit within R).
add_test(NAME smooth_test_refine COMMAND fs_smooth_converge --set s3_refine_test --random 3 --size 24x14 --hit-within 4 --check)
set_tests_properties(smooth_test_refine PROPERTIES
  ENVIRONMENT "${FS_TEST_ENV};LSAN_OPTIONS=suppressions=${FS_ROOT}/tests/gpu/lsan_lavapipe.supp:print_suppressions=0" TIMEOUT 600
  LABELS gpu)
# Table 2's GPU row must walk the ring to the CPU walk's end state with the same triangle hits
# (bench/table2.c exits 1 otherwise); small N, under the validation layers.
add_test(NAME smooth_table2_gpu COMMAND fs_table2 --steps 20000 --hit-steps 10)
set_tests_properties(smooth_table2_gpu PROPERTIES
  ENVIRONMENT "${FS_TEST_ENV};FS_CONTENT_DIR=${FS_CONTENT_DIR};LSAN_OPTIONS=suppressions=${FS_ROOT}/tests/gpu/lsan_lavapipe.supp:print_suppressions=0" TIMEOUT 300
  LABELS gpu)
