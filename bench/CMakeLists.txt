# Benchmarks that print tables (not tests). fs_table2: the paper's Table 2 (docs/smooth.md).
add_executable(fs_table2 table2.c)
target_link_libraries(fs_table2 PRIVATE fs_smooth fs_level fs_light fs_world fs_gpu fs_shaders m)
fs_private_headers(fs_table2 light gpu)
target_compile_definitions(fs_table2 PRIVATE FS_BENCH_CONTENT_DIR="${FS_CONTENT_DIR}")

# Benchmarks that need something the build does not (optional; never needed by the build or tests).
# bvh_embree: the GPU tracer's BVH against Embree 3 on the same primary rays (docs/rendering.md
# "Acceleration"). Built only where Embree 3 is found (Debian: apt-get install libembree-dev).
find_path(FS_EMBREE_INCLUDE embree3/rtcore.h)
find_library(FS_EMBREE_LIB embree3)
if(FS_EMBREE_INCLUDE AND FS_EMBREE_LIB)
  add_executable(bvh_embree bvh_embree.c)
  target_include_directories(bvh_embree PRIVATE ${FS_EMBREE_INCLUDE})
  fs_private_headers(bvh_embree gpu)   # fs_gpu_local.h: the host scene and its BVH
  target_link_libraries(bvh_embree PRIVATE fs_gpu fs_world ${FS_EMBREE_LIB} Threads::Threads m)
  message(STATUS "bench/bvh_embree: Embree 3 found (${FS_EMBREE_LIB})")
else()
  message(STATUS "bench/bvh_embree: Embree 3 not found, not built")
endif()

# fs_sky_converge: sky importance sampling vs BSDF sampling in the path tracer, error vs samples and
# time against a reference, and the convergence plot (docs/shading.md "Sky light").
add_executable(fs_sky_converge sky_converge.c)
target_link_libraries(fs_sky_converge PRIVATE fs_level fs_gpu fs_plot fs_image fs_world m)
fs_private_headers(fs_sky_converge gpu)
target_compile_definitions(fs_sky_converge PRIVATE FS_BENCH_CONTENT_DIR="${FS_CONTENT_DIR}")
