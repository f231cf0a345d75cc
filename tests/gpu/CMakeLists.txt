# GPU tracer tests (lavapipe, validation on through FS_TEST_ENV; any validation message fails).
function(fs_gpu_test name)
  add_executable(${name} ${name}.c ${ARGN})
  target_link_libraries(${name} PRIVATE fs_gpu fs_testlib)
  foreach(lib fs_level fs_ref fs_image)
    if(TARGET ${lib})
      target_link_libraries(${name} PRIVATE ${lib})
    endif()
  endforeach()
  add_test(NAME gpu_${name} COMMAND ${name})
  set_tests_properties(gpu_${name} PROPERTIES ENVIRONMENT "${FS_TEST_ENV}" LABELS gpu)
endfunction()

fs_gpu_test(test_gpu_types)
