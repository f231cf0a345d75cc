# The first-level tutorial (docs/first-level.md): the page shows every file of content/tutorial
# exactly; each level validates, renders and plays (a headless walk forward), with the facts the
# page states.
if(NOT TARGET foldspace)
  return()
endif()
set(FS_TUT ${FS_CONTENT_DIR}/tutorial)
add_test(NAME tutorial_doc COMMAND ${CMAKE_COMMAND} -DDOC=${FS_ROOT}/docs/first-level.md -DSRC=${FS_ROOT}
         -P ${CMAKE_CURRENT_SOURCE_DIR}/check_doc.cmake)
add_test(NAME tutorial_validate COMMAND foldspace validate ${FS_TUT}/torus3.json ${FS_TUT}/turned.json
         ${FS_TUT}/hall.json ${FS_TUT}/hall.game.json ${FS_TUT}/mesh.json)
set_tests_properties(tutorial_validate PROPERTIES ENVIRONMENT "${FS_TEST_ENV}" PASS_REGULAR_EXPRESSION
  "torus3.json: ok.*closed: yes.*Euler characteristic: 0.*edges after gluing: 3, 3 interior: 3 flat.*turned.json: ok.*hall.game.json: ok.*mesh \"bunny\" in room: 0.5 x 0.3806 x 0.4874")
# The Vulkan driver stack leaks one block per instance (see tests/nav/CMakeLists.txt): no leak
# check for the commands that create one.
set(FS_TUT_ENV ${FS_TEST_ENV})
list(TRANSFORM FS_TUT_ENV REPLACE "detect_leaks=1" "detect_leaks=0")
set(play_expect_torus3 "crossings [1-9]")        # falls through the floor, again and again
set(play_expect_turned "room room .* crossings 1")  # through the turned door, then on the floor
set(play_expect_hall "final: [^\n]* room hall [^\n]* crossings 1")   # into the long hall
set(play_expect_mesh "final: [^\n]* crossings 0")   # stopped by the bunny
foreach(l torus3 turned hall mesh)
  add_test(NAME tutorial_render_${l} COMMAND foldspace render ${FS_TUT}/${l}.json --size 96x54
           -o ${CMAKE_CURRENT_BINARY_DIR}/${l}.png)
  set_tests_properties(tutorial_render_${l} PROPERTIES ENVIRONMENT "${FS_TUT_ENV}" TIMEOUT 600)
  add_test(NAME tutorial_play_${l} COMMAND foldspace play ${FS_TUT}/${l}.json --headless --quiet
           --replay ${CMAKE_CURRENT_SOURCE_DIR}/walk_forward.txt)
  set_tests_properties(tutorial_play_${l} PROPERTIES ENVIRONMENT "${FS_TUT_ENV}" TIMEOUT 600
                       PASS_REGULAR_EXPRESSION "${play_expect_${l}}")
endforeach()
