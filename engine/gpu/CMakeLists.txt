# fs_gpu: the Vulkan compute tracer (fs_gpu.h). SPIR-V comes embedded from ../../shaders.
add_library(fs_gpu STATIC fs_vk.c fs_gpu_scene.c fs_gpu_resident.c fs_gpu_sky.c fs_gpu_texture.c fs_gpu_present.c fs_gpu_bvh.c)
fs_public_headers(fs_gpu)
target_link_libraries(fs_gpu PUBLIC fs_world fs_light Vulkan::Vulkan fs_shaders Threads::Threads m)
if(TARGET fs_image)
  target_link_libraries(fs_gpu PUBLIC fs_image)
endif()
