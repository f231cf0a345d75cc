# Tests of the CPU reference tracer (engine/ref). Worlds are built in the tests with the builder API.
foreach(t house dihedral hit render camera)
  add_executable(test_ref_${t} test_ref_${t}.c)
  target_link_libraries(test_ref_${t} PRIVATE fs_ref fs_testlib)
  add_test(NAME ref_${t} COMMAND test_ref_${t})
  set_tests_properties(ref_${t} PROPERTIES ENVIRONMENT "${FS_TEST_ENV}" TIMEOUT 120)
endforeach()

# Shadow rays of light-ray paths in n-D against the intrinsic ones, on the levels with poses.
if(TARGET fs_level)
  add_executable(test_ref_light test_ref_light.c)
  target_link_libraries(test_ref_light PRIVATE fs_ref fs_light fs_level fs_testlib)
  add_test(NAME ref_light COMMAND test_ref_light)
  set_tests_properties(ref_light PROPERTIES ENVIRONMENT "${FS_TEST_ENV}" TIMEOUT 300)
endif()

# Timing of the reference renderer on a small level (not a test): fs_ref_bench [width height [threads]].
add_executable(fs_ref_bench bench_ref.c)
target_link_libraries(fs_ref_bench PRIVATE fs_ref fs_testlib)
