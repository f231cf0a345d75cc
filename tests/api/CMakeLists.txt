# The C API page and the installed package.
# api_snippet_N: every ```c block of docs/api.md, compiled against the umbrella header with the
# project's warnings (errors) and run from the repository root. The page is read at configure time
# (editing it re-runs CMake).
set(FS_API_DOC ${FS_ROOT}/docs/api.md)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${FS_API_DOC})
file(READ ${FS_API_DOC} doc)
set(n 0)
while(TRUE)
  string(FIND "${doc}" "```c\n" at)
  if(at EQUAL -1)
    break()
  endif()
  math(EXPR from "${at} + 5")
  string(SUBSTRING "${doc}" ${from} -1 doc)
  string(FIND "${doc}" "```" end)
  string(SUBSTRING "${doc}" 0 ${end} code)
  math(EXPR end "${end} + 3")
  string(SUBSTRING "${doc}" ${end} -1 doc)
  math(EXPR n "${n} + 1")
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/api_snippet_${n}.c.new "${code}")
  # keeps the file's time stamp when the text is unchanged (no rebuild on every configure)
  configure_file(${CMAKE_CURRENT_BINARY_DIR}/api_snippet_${n}.c.new ${CMAKE_CURRENT_BINARY_DIR}/api_snippet_${n}.c COPYONLY)
  add_executable(api_snippet_${n} ${CMAKE_CURRENT_BINARY_DIR}/api_snippet_${n}.c)
  target_include_directories(api_snippet_${n} PRIVATE ${FS_ROOT}/include ${FS_ROOT})
  target_link_libraries(api_snippet_${n} PRIVATE fs_level fs_gpu fs_ref fs_light fs_nav fs_concat fs_image fs_plot fs_world fs_math m)
  add_test(NAME api_snippet_${n} COMMAND api_snippet_${n})
  set_tests_properties(api_snippet_${n} PROPERTIES WORKING_DIRECTORY ${FS_ROOT} ENVIRONMENT "${FS_TEST_ENV}")
endwhile()
if(n LESS 4)
  message(FATAL_ERROR "docs/api.md: expected at least 4 C snippets, found ${n}")
endif()

# api_install: cmake --install into a fresh prefix, configure and build examples/ out of tree
# against it (find_package(foldspace)), run both, and build one with pkg-config too. Not under the
# sanitizers: the installed archive would need the consumer to link their runtimes.
if(NOT FS_SANITIZE)
  add_test(NAME api_install
           COMMAND ${CMAKE_COMMAND} -DBUILD=${CMAKE_BINARY_DIR} -DSRC=${FS_ROOT} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/install_test
                   -DGEN=${CMAKE_GENERATOR} -P ${CMAKE_CURRENT_SOURCE_DIR}/install_test.cmake)
  set_tests_properties(api_install PROPERTIES ENVIRONMENT "${FS_TEST_ENV}" TIMEOUT 600)
endif()
