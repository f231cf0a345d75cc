# GPU tracer tests (lavapipe, validation on through FS_TEST_ENV; any validation message fails).
function(fs_gpu_test name)
  add_executable(${name} ${name}.c ${ARGN})
  target_link_libraries(${name} PRIVATE fs_gpu fs_testlib)
  foreach(lib fs_level fs_ref fs_image)
    if(TARGET ${lib})
      target_link_libraries(${name} PRIVATE ${lib})
    endif()
  endforeach()
  target_compile_definitions(${name} PRIVATE FS_TEST_CONTENT_DIR="${FS_CONTENT_DIR}")
  add_test(NAME gpu_${name} COMMAND ${name})
  set_tests_properties(gpu_${name} PROPERTIES LABELS gpu
    ENVIRONMENT "${FS_TEST_ENV};LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan_lavapipe.supp:print_suppressions=0")
endfunction()

fs_gpu_test(test_gpu_types)
# No constant-offset read of the trace pass's frame parameters in its SPIR-V (lavapipe would rebuild
# the shader at every dispatch; docs/streaming.md "Shader rebuilds on lavapipe"). No device.
fs_gpu_test(test_gpu_params_index)
fs_gpu_test(test_gpu_vs_ref)
fs_gpu_test(test_gpu_golden)
target_compile_definitions(test_gpu_golden PRIVATE FS_GOLDEN_DIR="${CMAKE_CURRENT_SOURCE_DIR}/golden")
# Regenerates tests/gpu/golden/*.png on lavapipe; only on purpose (look at them before committing).
add_custom_target(update-goldens
  COMMAND ${CMAKE_COMMAND} -E env ${FS_TEST_ENV} $<TARGET_FILE:test_gpu_golden> --update
  DEPENDS test_gpu_golden
  COMMENT "Regenerating tests/gpu/golden/*.png"
  VERBATIM)
fs_gpu_test(test_gpu_watertight)
# GPU Phong with shadow rays vs the intrinsic CPU shadow ray (fs_light_visible) on every level.
fs_gpu_test(test_gpu_vs_light)
target_link_libraries(test_gpu_vs_light PRIVATE fs_light)
# The light subsystem's CPU paths as the GPU packs them (no device).
fs_gpu_test(test_gpu_pack)
target_link_libraries(test_gpu_pack PRIVATE fs_light)
# The shadow primitives decoded back against the objects and triangles they copy (no device).
fs_gpu_test(test_gpu_shadow_prims)
# Path tracer vs the closed form on a furnace (tests/gpu/data/furnace.json), 32x32.
fs_gpu_test(test_gpu_path)
target_compile_definitions(test_gpu_path PRIVATE FS_GPU_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
# Residency mask (streaming) of fs_gpu_render_desc.
fs_gpu_test(test_gpu_resident)
# Skies of outdoor polytopes: the lookup, GPU vs reference (a posed sky room, the posed four seasons),
# the path tracer under a half sky against its closed form.
fs_gpu_test(test_gpu_sky)
target_compile_definitions(test_gpu_sky PRIVATE FS_GPU_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
                                                FS_TEST_OUT_DIR="${CMAKE_CURRENT_BINARY_DIR}")
# Sky importance sampling: the distribution on the CPU (chi-square, pdf), furnace floors under a
# constant and a sun sky against closed forms, sampled vs BSDF-only variance.
fs_gpu_test(test_gpu_sky_sampling)
target_compile_definitions(test_gpu_sky_sampling PRIVATE FS_TEST_OUT_DIR="${CMAKE_CURRENT_BINARY_DIR}")
# The fast light mode against the exact sum over the light-ray paths (docs/lighting.md "Many paths").
fs_gpu_test(test_gpu_light_fast)
target_link_libraries(test_gpu_light_fast PRIVATE fs_light)
# The closed tesseract boundary with a light in every cell (22k light-ray paths per cell): GPU vs
# reference in the exact light mode, the case that lavapipe's shader loop limit cut short (the light
# sum is split over dispatches), and the loop-limit probe on the fast mode.
fs_gpu_test(test_gpu_tesseract_lit)
target_link_libraries(test_gpu_tesseract_lit PRIVATE fs_light)
target_compile_definitions(test_gpu_tesseract_lit PRIVATE FS_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")

# The four regular-polytope approximations of S^3 (content/curved/s3_*.json) against the reference.
fs_gpu_test(test_gpu_curved)

# The BVH of the GPU tracer on the CPU: tree sanity, instancing, traversal vs brute force (no Vulkan).
fs_gpu_test(test_gpu_bvh)
# Mesh instances on the GPU: the triangle of every primary hit (fs_gpu_render_desc.prim) vs brute force in double.
fs_gpu_test(test_gpu_prim)
# Textures: GPU vs reference on a textured room, a closed-form bilinear value, a far wall at its mean (mip).
fs_gpu_test(test_gpu_texture)
target_compile_definitions(test_gpu_texture PRIVATE FS_GPU_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
