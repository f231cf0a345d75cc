# Light-ray paths: closed-form path sets, shadow-ray cases (Fig. 7d-7f), agreement with the path-free
# check, completeness of sampling; and the per-level report over content/levels.
add_executable(test_light test_light.c)
target_link_libraries(test_light PRIVATE fs_light fs_testlib)
if(TARGET fs_concat AND TARGET fs_level)
  # the window check on cut worlds: demo levels cut as foldspace concat cuts them
  target_link_libraries(test_light PRIVATE fs_concat fs_level)
  target_compile_definitions(test_light PRIVATE FS_TEST_CONTENT_DIR="${FS_CONTENT_DIR}")
endif()
add_test(NAME light COMMAND test_light)
set_tests_properties(light PROPERTIES ENVIRONMENT "${FS_TEST_ENV}")

if(TARGET fs_light_report)
  add_test(NAME light_report COMMAND fs_light_report --rays 16384 --agree 300 ${FS_CONTENT_DIR}/levels)
  set_tests_properties(light_report PROPERTIES ENVIRONMENT "${FS_TEST_ENV}")
endif()

# The light tree's bounds against the CPU shadow ray (docs/lighting.md "The light tree").
if(TARGET fs_level)
  add_executable(test_light_tree test_light_tree.c)
  target_link_libraries(test_light_tree PRIVATE fs_light fs_level fs_testlib m)
  add_test(NAME light_tree COMMAND test_light_tree ${FS_CONTENT_DIR})
  set_tests_properties(light_tree PROPERTIES ENVIRONMENT "${FS_TEST_ENV}")
endif()
