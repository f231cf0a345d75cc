# Light-ray paths (paper Section 4.2): enumeration, GPU packing, intrinsic shadow rays.
add_library(fs_light STATIC fs_light.c light_geom.c light_shadow.c light_agree.c fs_light_tree.c)
fs_public_headers(fs_light)
target_link_libraries(fs_light PUBLIC fs_world fs_math)

# Completeness / path report for levels (needs the level loader).
if(TARGET fs_level)
  add_executable(fs_light_report fs_light_report.c)
  target_link_libraries(fs_light_report PRIVATE fs_light fs_level)
endif()
