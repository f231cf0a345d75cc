# Public include directories. A library's public headers are the fs_*.h of its folder except
# *_local.h (the rule the install follows too, cmake/foldspace_install.cmake). fs_public_headers
# links exactly those (and any EXTRA header named) into build/include/<folder>/ and makes that the
# library's PUBLIC include directory; its own folder is PRIVATE. So a private header (light_local.h,
# concat_internal.h, fs_gpu_local.h, ...) reaches only the library's own sources, or a target that
# asks for it by name with fs_private_headers (tests/CMakeLists.txt lists the tests that do).
set(FS_PUBLIC_INCLUDE_ROOT ${CMAKE_BINARY_DIR}/include)

function(fs_public_headers target)
  cmake_parse_arguments(PH "" "" "EXTRA" ${ARGN})
  get_filename_component(sub ${CMAKE_CURRENT_SOURCE_DIR} NAME)
  set(dir ${FS_PUBLIC_INCLUDE_ROOT}/${sub})
  file(GLOB hdrs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fs_*.h)
  list(FILTER hdrs EXCLUDE REGEX "_local\\.h$")
  file(REMOVE_RECURSE ${dir})
  file(MAKE_DIRECTORY ${dir})
  foreach(h ${hdrs} ${PH_EXTRA})
    get_filename_component(n ${h} NAME)
    file(CREATE_LINK ${h} ${dir}/${n} SYMBOLIC)
  endforeach()
  target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${dir}> PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
endfunction()

# A target that needs private headers of engine/<sub> for each sub named (white-box tests, benches).
function(fs_private_headers target)
  foreach(sub ${ARGN})
    target_include_directories(${target} PRIVATE ${FS_ROOT}/engine/${sub})
  endforeach()
endfunction()
