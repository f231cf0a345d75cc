# Tests of the game runtime (engine/nav): camera, movement and collision, paths, streaming, replay.
foreach(t cam move path stream replay)
  add_executable(test_nav_${t} test_nav_${t}.c)
  target_link_libraries(test_nav_${t} PRIVATE fs_nav fs_level fs_world fs_math fs_testlib m)
  add_test(NAME nav_${t} COMMAND test_nav_${t})
  set_tests_properties(nav_${t} PROPERTIES ENVIRONMENT "${FS_TEST_ENV}")
endforeach()
target_sources(test_nav_path PRIVATE ${FS_ROOT}/game/cmd_path.c)
