# fs_concat: automatic polytope concatenation (paper Section 5). The core works on its own problem
# representation; the world adapter and pictures are added when fs_world / fs_level exist.
pkg_check_modules(QHULL_R REQUIRED IMPORTED_TARGET qhull_r)
add_library(fs_concat STATIC concat_problem.c concat_rigid.c concat_collide.c concat_contact.c concat_attempt.c concat_joint.c
            concat_solve.c concat_touch.c concat_sparse.c)
fs_public_headers(fs_concat)
# fs_base is public: fs_concat.h returns fs_status / fs_error
target_link_libraries(fs_concat PUBLIC fs_base fs_math PRIVATE PkgConfig::QHULL_R)
if(TARGET fs_world AND NOT FS_CONCAT_CORE_ONLY)
  target_sources(fs_concat PRIVATE concat_world.c concat_split.c concat_cut.c)
  target_link_libraries(fs_concat PUBLIC fs_world)
  target_compile_definitions(fs_concat PUBLIC FS_CONCAT_HAS_WORLD=1)
endif()
