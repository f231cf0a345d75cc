# The CPU reference tracer: the paper's n-D method from the poses (independent check of the GPU tracer).
add_library(fs_ref STATIC ref_scene.c ref_hit.c ref_trace.c ref_camera.c ref_render.c ref_light.c)
fs_public_headers(fs_ref)
target_link_libraries(fs_ref PUBLIC fs_world fs_light fs_image fs_math Threads::Threads m)
