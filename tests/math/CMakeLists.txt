# Unit tests of the n-D math module against closed forms and invariants.
add_executable(test_math test_math.c)
target_link_libraries(test_math PRIVATE fs_math fs_testlib)
add_test(NAME math COMMAND test_math)
set_tests_properties(math PROPERTIES ENVIRONMENT "${FS_TEST_ENV}")
