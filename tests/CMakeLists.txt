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
foreach(sub math world asset plot level ref gpu light concat nav harden api tutorial smooth import)
  add_subdirectory(${sub})
endforeach()

# White-box tests that include a library's private headers, each named here (the libraries export
# only their public fs_*.h: cmake/fs_headers.cmake).
fs_private_headers(test_concat concat)                  # concat_internal.h: the touch analysis
fs_private_headers(fs_validate_driver concat)           # game/cmd_validate.c: the touch conflict report
foreach(t test_gpu_types test_gpu_bvh test_gpu_prim test_gpu_pack test_gpu_texture test_gpu_sky_sampling test_gpu_shadow_prims)
  fs_private_headers(${t} gpu)                          # fs_gpu_local.h: host scene, programs, buffers
endforeach()
fs_private_headers(test_gpu_vs_light light)             # light_local.h: the CPU walk and hit tests
foreach(t cam move path stream replay fly)
  fs_private_headers(test_nav_${t} nav)                 # nav_local.h (tests/nav/nav_test_util.h)
endforeach()
