# Hostile inputs of issue 14 (docs/hardening.md): each case forked, expected error, peak RSS bounded.
add_library(harden_exr_make STATIC harden_exr_make.c)
target_link_libraries(harden_exr_make PUBLIC OpenEXR::OpenEXRCore)
add_executable(test_harden test_harden.c)
target_link_libraries(test_harden PRIVATE fs_level fs_light fs_asset fs_image fs_nav fs_io fs_world fs_math
                      fs_smooth fs_concat harden_exr_make fs_testlib m)
if(TARGET fs_gpu)   # the CPU side of a render: scene packing, BVH (no device is created)
  target_link_libraries(test_harden PRIVATE fs_gpu)
  target_include_directories(test_harden PRIVATE ${FS_ROOT}/engine/gpu)
  target_compile_definitions(test_harden PRIVATE HARDEN_HAS_GPU=1)
endif()
target_compile_definitions(test_harden PRIVATE FS_TEST_OUT_DIR="${CMAKE_CURRENT_BINARY_DIR}"
                           FS_CONTENT_DIR_DEFAULT="${FS_CONTENT_DIR}")
add_test(NAME harden_inputs COMMAND test_harden)
set_tests_properties(harden_inputs PROPERTIES ENVIRONMENT "${FS_TEST_ENV}")

# The light paths' byte budget changes no content level's paths (docs/hardening.md).
add_executable(test_light_levels test_light_levels.c)
target_link_libraries(test_light_levels PRIVATE fs_level fs_light fs_io fs_world fs_testlib m)
target_compile_definitions(test_light_levels PRIVATE FS_CONTENT_DIR_DEFAULT="${FS_CONTENT_DIR}")
add_test(NAME harden_light_levels COMMAND test_light_levels)
set_tests_properties(harden_light_levels PROPERTIES ENVIRONMENT "${FS_TEST_ENV}")

# The same reproductions through the foldspace executable (exit status, message, nothing replaced).
add_test(NAME harden_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_harden.sh $<TARGET_FILE:foldspace> ${FS_CONTENT_DIR}
                                 ${CMAKE_CURRENT_BINARY_DIR}/cli_scratch)
# one render goes through the GPU: lavapipe's known leak is suppressed as in tests/gpu
set_tests_properties(harden_cli PROPERTIES
  ENVIRONMENT "${FS_TEST_ENV};LSAN_OPTIONS=suppressions=${FS_ROOT}/tests/gpu/lsan_lavapipe.supp:print_suppressions=0")

# Object faces on door planes (both tracers): tests/harden/levels/door_face_{touch,gap}.json.
if(TARGET fs_gpu)
  add_executable(test_door_face test_door_face.c)
  target_link_libraries(test_door_face PRIVATE fs_gpu fs_ref fs_level fs_image fs_world fs_math fs_testlib m)
  target_include_directories(test_door_face PRIVATE ${FS_ROOT}/tests/gpu)
  target_compile_definitions(test_door_face PRIVATE FS_HARDEN_LEVELS="${CMAKE_CURRENT_SOURCE_DIR}/levels")
  add_test(NAME harden_door_face COMMAND test_door_face)
  set_tests_properties(harden_door_face PROPERTIES LABELS gpu
    ENVIRONMENT "${FS_TEST_ENV};LSAN_OPTIONS=suppressions=${FS_ROOT}/tests/gpu/lsan_lavapipe.supp:print_suppressions=0")
endif()
