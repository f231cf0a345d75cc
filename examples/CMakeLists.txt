# Two small programs built against an installed foldspace (docs/api.md):
#   cmake --install build --prefix /tmp/fs
#   cmake -S examples -B /tmp/fs-examples -DCMAKE_PREFIX_PATH=/tmp/fs && cmake --build /tmp/fs-examples
# Warnings are shown, never errors: these are the consumer's flags, not the engine's.
cmake_minimum_required(VERSION 3.20)
project(foldspace_examples LANGUAGES C)
set(CMAKE_C_STANDARD 17)
find_package(foldspace 0.1 REQUIRED)
foreach(ex render_level walk_rooms)
  add_executable(${ex} ${ex}.c)
  target_link_libraries(${ex} PRIVATE foldspace::foldspace)
  target_compile_options(${ex} PRIVATE -Wall -Wextra)
endforeach()
