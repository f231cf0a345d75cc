add_executable(test_world test_world.c)
target_link_libraries(test_world PRIVATE fs_world fs_testlib m)
add_test(NAME world COMMAND test_world)
set_tests_properties(world PROPERTIES ENVIRONMENT "${FS_TEST_ENV}")
