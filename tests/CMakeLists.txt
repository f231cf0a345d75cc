# Tests: one folder per subsystem. Each registers ctest tests; tests that use Vulkan get the
# environment from fs_vulkan_test_env (lavapipe, validation layers on, messages fail the test).
add_library(fs_testlib INTERFACE)
target_include_directories(fs_testlib INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/common)
set(FS_TEST_ENV
    "VK_ICD_FILENAMES=/usr/share/vulkan/icd.d/lvp_icd.x86_64.json"
    "VK_INSTANCE_LAYERS=VK_LAYER_KHRONOS_validation"
    "FS_VALIDATION=1"
    "FS_CONTENT_DIR=${FS_CONTENT_DIR}"
    "ASAN_OPTIONS=detect_leaks=1:abort_on_error=1"
    "UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")
foreach(sub math world image asset plot level ref gpu light concat nav cli harden api tutorial smooth import)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
