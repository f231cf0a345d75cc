# Hostile inputs of issue 14 (docs/hardening.md): each case forked, expected error, peak RSS bounded.
add_library(harden_exr_make STATIC harden_exr_make.c)
target_link_libraries(harden_exr_make PUBLIC OpenEXR::OpenEXRCore)
add_executable(test_harden test_harden.c)
target_link_libraries(test_harden PRIVATE fs_level fs_light fs_asset fs_image fs_nav fs_io fs_world fs_math
                      harden_exr_make fs_testlib m)
target_compile_definitions(test_harden PRIVATE FS_TEST_OUT_DIR="${CMAKE_CURRENT_BINARY_DIR}"
                           FS_CONTENT_DIR_DEFAULT="${FS_CONTENT_DIR}")
add_test(NAME harden_inputs COMMAND test_harden)
set_tests_properties(harden_inputs PROPERTIES ENVIRONMENT "${FS_TEST_ENV}")

# The same reproductions through the foldspace executable (exit status, message, nothing replaced).
add_test(NAME harden_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_harden.sh $<TARGET_FILE:foldspace> ${FS_CONTENT_DIR}
                                 ${CMAKE_CURRENT_BINARY_DIR}/cli_scratch)
set_tests_properties(harden_cli PROPERTIES ENVIRONMENT "${FS_TEST_ENV}")
