# Shaders: every *.comp here is compiled at build time by glslangValidator into a C header holding
# the SPIR-V words (uint32_t NAME[]), embedded in the engine. The depfile makes edits to included
# headers (fs_shared.h, fs_gpu_types.h) rebuild the shaders. Target: fs_shaders (include dirs).
set(FS_SPIRV_DIR ${CMAKE_CURRENT_BINARY_DIR}/spirv)
file(MAKE_DIRECTORY ${FS_SPIRV_DIR})
file(GLOB FS_SHADER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.comp)
set(FS_SPIRV_HEADERS "")
foreach(src ${FS_SHADER_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  set(out ${FS_SPIRV_DIR}/fs_${name}_comp.h)
  add_custom_command(
    OUTPUT ${out}
    COMMAND Vulkan::glslangValidator -V --target-env vulkan1.2 -DFS_GLSL=1
            -I${CMAKE_CURRENT_SOURCE_DIR} --vn fs_${name}_comp --depfile ${out}.d -o ${out} ${src}
    DEPENDS ${src}
    DEPFILE ${out}.d
    COMMENT "glslang ${name}.comp"
    VERBATIM)
  list(APPEND FS_SPIRV_HEADERS ${out})
endforeach()
add_custom_target(fs_shaders_spirv DEPENDS ${FS_SPIRV_HEADERS})
add_library(fs_shaders INTERFACE)
target_include_directories(fs_shaders INTERFACE ${FS_SPIRV_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
add_dependencies(fs_shaders fs_shaders_spirv)
