# Shaders: every *.comp here is compiled at build time by glslangValidator into a C header holding
# the SPIR-V words (uint32_t fs_NAME_comp[]), embedded in the engine; FS_SHADER_VARIANTS adds builds
# of a source with extra defines. The depfile makes edits to included headers (fs_shared.h,
# fs_gpu_types.h) rebuild the shaders. Target: fs_shaders (include dirs of the generated headers).
set(FS_SPIRV_DIR ${CMAKE_CURRENT_BINARY_DIR}/spirv)
file(MAKE_DIRECTORY ${FS_SPIRV_DIR})
set(FS_SPIRV_HEADERS "")

function(fs_add_shader name src)
  set(out ${FS_SPIRV_DIR}/fs_${name}_comp.h)
  set(defs -DFS_GLSL=1)
  foreach(d ${ARGN})
    list(APPEND defs -D${d})
  endforeach()
  add_custom_command(
    OUTPUT ${out}
    COMMAND Vulkan::glslangValidator -V --target-env vulkan1.2 ${defs}
            -I${CMAKE_CURRENT_SOURCE_DIR} --vn fs_${name}_comp --depfile ${out}.d -o ${out}
            ${CMAKE_CURRENT_SOURCE_DIR}/${src}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${src}
    DEPFILE ${out}.d
    COMMENT "glslang ${src} -> fs_${name}_comp.h"
    VERBATIM)
  set(FS_SPIRV_HEADERS ${FS_SPIRV_HEADERS} ${out} PARENT_SCOPE)
endfunction()

file(GLOB FS_SHADER_SOURCES CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*.comp)
foreach(src ${FS_SHADER_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  fs_add_shader(${name} ${src})
endforeach()
# The trace pass with the scene in uniform buffers (fast on lavapipe; see trace.comp).
fs_add_shader(trace_ubo trace.comp FS_SCENE_UBO=1)
fs_add_shader(trace_texel trace.comp FS_SCENE_TEXEL=1)
# The struct readback test through std140 uniform blocks and through texel-buffer accessors.
fs_add_shader(readback_ubo readback.comp FS_READBACK_UBO=1)
fs_add_shader(readback_texel readback.comp FS_READBACK_TEXEL=1)

add_custom_target(fs_shaders_spirv DEPENDS ${FS_SPIRV_HEADERS})
add_library(fs_shaders INTERFACE)
target_include_directories(fs_shaders INTERFACE ${FS_SPIRV_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
add_dependencies(fs_shaders fs_shaders_spirv)
