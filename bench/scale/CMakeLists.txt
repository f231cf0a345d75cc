# fs_scale_bench: frame time, load time and GPU memory against the number of rooms (generated worlds).
if(TARGET fs_gpu AND TARGET fs_nav)
  add_executable(fs_scale_bench scale_bench.c)
  target_link_libraries(fs_scale_bench PRIVATE fs_nav fs_gpu fs_light fs_image fs_plot fs_world fs_math m)
endif()
