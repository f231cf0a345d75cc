# foldspace: a Vulkan compute engine for non-Euclidean worlds made of glued convex polytopes.
cmake_minimum_required(VERSION 3.20)
project(foldspace VERSION 0.1 LANGUAGES C CXX)

set(CMAKE_C_STANDARD 17)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()

option(FS_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(FS_FUZZ "Build the libFuzzer harnesses of tests/fuzz (clang; ASan + UBSan; a build folder of its own)" OFF)
add_compile_options(-Wall -Wextra -Werror -Wshadow -Wno-unused-parameter)
add_compile_definitions(_DEFAULT_SOURCE)
if(FS_FUZZ)   # every library instrumented for coverage; the harnesses add the fuzzer's main
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(FS_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Threads REQUIRED)
find_package(Vulkan REQUIRED COMPONENTS glslangValidator)
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
pkg_check_modules(JANSSON REQUIRED IMPORTED_TARGET jansson)
find_package(OpenEXR 3.1 CONFIG REQUIRED)
find_package(glfw3 3.3 CONFIG REQUIRED)
find_package(TinyGLTF CONFIG REQUIRED)
find_package(glm CONFIG REQUIRED)

set(FS_ROOT ${CMAKE_CURRENT_SOURCE_DIR})
set(FS_CONTENT_DIR ${CMAKE_CURRENT_SOURCE_DIR}/content)
# pillared_fig18 needs the full-resolution dragon, which is fetched, not committed (docs/scenes.md).
if(NOT EXISTS ${FS_CONTENT_DIR}/meshes/dragon_vrip.glb)
  message(WARNING "content/meshes/dragon_vrip.glb is missing: the tests that load every level fail on "
                  "pillared_fig18 until you run `bash content/tools/fetch_dragon.sh` (.ci/setup.sh does)")
endif()

# One folder per subsystem; each builds a static library fs_<name> whose public include directory
# holds only its public headers (cmake/fs_headers.cmake).
include(cmake/fs_headers.cmake)
foreach(sub base io math world image asset plot level import ref gpu light concat nav smooth)
  add_subdirectory(engine/${sub})
endforeach()
add_subdirectory(shaders)
add_subdirectory(game)
# Benchmarks that are programs of their own: fs_table2 (docs/smooth.md), bvh_embree where Embree 3
# is installed (docs/rendering.md), the scaling bench (docs/playing.md).
add_subdirectory(bench)
add_subdirectory(bench/scale)

include(cmake/foldspace_install.cmake)

# Tests are optional for those who only build and install the library.
option(BUILD_TESTING "Build the tests" ON)
if(BUILD_TESTING)
  enable_testing()
  add_subdirectory(tests)
endif()
if(FS_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
