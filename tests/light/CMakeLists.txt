# Light-ray paths: closed-form path sets, shadow-ray cases (Fig. 7d-7f), agreement with the path-free
# check, completeness of sampling; and the per-level report over content/levels.
add_executable(test_light test_light.c)
target_link_libraries(test_light PRIVATE fs_light fs_testlib)
add_test(NAME light COMMAND test_light)
set_tests_properties(light PROPERTIES ENVIRONMENT "${FS_TEST_ENV}")

if(TARGET fs_light_report)
  add_test(NAME light_report COMMAND fs_light_report --rays 16384 --agree 300 ${FS_CONTENT_DIR}/levels)
  set_tests_properties(light_report PROPERTIES ENVIRONMENT "${FS_TEST_ENV}")
endif()
