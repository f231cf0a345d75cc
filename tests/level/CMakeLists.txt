# Level loader tests: broken levels with expected status and location, limits, good levels,
# content/levels, round trips, `foldspace validate`, and the JSON Schema.
set(FS_LEVEL_TEST_DIR ${CMAKE_CURRENT_SOURCE_DIR})
if(NOT DEFINED FS_CONTENT_DIR)
  set(FS_CONTENT_DIR ${CMAKE_CURRENT_SOURCE_DIR}/../../content)
endif()

add_executable(test_level test_level.c)
target_link_libraries(test_level PRIVATE fs_level fs_testlib m)
add_test(NAME level COMMAND test_level ${FS_LEVEL_TEST_DIR} ${FS_CONTENT_DIR}/levels
         ${CMAKE_CURRENT_SOURCE_DIR}/../../docs/level-format.md)
set_tests_properties(level PROPERTIES ENVIRONMENT "${FS_TEST_ENV}" TIMEOUT 600)

# Doors by turn and mirror, the world facts (closed forms for known manifolds).
add_executable(test_level_door test_level_door.c)
target_link_libraries(test_level_door PRIVATE fs_level fs_testlib m)
add_test(NAME level_door COMMAND test_level_door ${CMAKE_CURRENT_SOURCE_DIR}/../../docs/level-format.md)
set_tests_properties(level_door PROPERTIES ENVIRONMENT "${FS_TEST_ENV}")

# The validate subcommand, linked alone (game/main.c wires it into foldspace).
add_executable(fs_validate_driver validate_main.c ${CMAKE_CURRENT_SOURCE_DIR}/../../game/cmd_validate.c)
target_include_directories(fs_validate_driver PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../../game)
target_link_libraries(fs_validate_driver PRIVATE fs_level fs_nav fs_concat)   # fs_nav: game sidecars (guides); fs_concat: the embedding proof
add_test(NAME level_validate_ok COMMAND fs_validate_driver validate
         ${FS_LEVEL_TEST_DIR}/good/two_rooms.json ${FS_LEVEL_TEST_DIR}/good/flat_2d.json)
set_tests_properties(level_validate_ok PROPERTIES ENVIRONMENT "${FS_TEST_ENV}"
                     PASS_REGULAR_EXPRESSION "two_rooms.json: ok \\(2 polytopes, 1 door.*flat_2d.json: ok")
add_test(NAME level_validate_quiet COMMAND fs_validate_driver validate --quiet ${FS_LEVEL_TEST_DIR}/good/two_rooms.json)
set_tests_properties(level_validate_quiet PROPERTIES ENVIRONMENT "${FS_TEST_ENV}" FAIL_REGULAR_EXPRESSION "ok")
add_test(NAME level_validate_bad COMMAND fs_validate_driver validate ${FS_LEVEL_TEST_DIR}/bad/unknown_key_typo.json)
set_tests_properties(level_validate_bad PROPERTIES ENVIRONMENT "${FS_TEST_ENV}" WILL_FAIL TRUE)
# The message must be there too (WILL_FAIL alone would pass on a crash): check the exit status and
# the text at once.
add_test(NAME level_validate_bad_message
         COMMAND ${CMAKE_COMMAND} -DDRIVER=$<TARGET_FILE:fs_validate_driver>
                 -DLEVEL=${FS_LEVEL_TEST_DIR}/bad/unknown_key_typo.json
                 "-DEXPECT=at $.polytopes[1].materail: unknown key"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_fail.cmake)
set_tests_properties(level_validate_bad_message PROPERTIES ENVIRONMENT "${FS_TEST_ENV}")
# A sidecar naming a room its level does not have: exit 1 and the guide's JSON path.
add_test(NAME level_validate_sidecar_bad
         COMMAND ${CMAKE_COMMAND} -DDRIVER=$<TARGET_FILE:fs_validate_driver>
                 -DLEVEL=${FS_LEVEL_TEST_DIR}/sidecar/rooms.game.json
                 "-DEXPECT=guides[0].start: unknown room \"green\""
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_fail.cmake)
set_tests_properties(level_validate_sidecar_bad PROPERTIES ENVIRONMENT "${FS_TEST_ENV}")
# A reversed vertex order is a mirror: refused, saying which turn or mirror would do.
add_test(NAME level_validate_reversed_winding
         COMMAND ${CMAKE_COMMAND} -DDRIVER=$<TARGET_FILE:fs_validate_driver>
                 -DLEVEL=${FS_LEVEL_TEST_DIR}/bad/door_reversed_winding.json
                 "-DEXPECT=at $.doors[0]: this gluing reverses orientation"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_fail.cmake)
set_tests_properties(level_validate_reversed_winding PROPERTIES ENVIRONMENT "${FS_TEST_ENV}")
# The facts under "ok": the 3-torus is closed, orientable, chi 0, three flat edges, and its one
# room meets itself (the proof of engine/concat/concat_touch.c).
if(EXISTS ${FS_CONTENT_DIR}/levels/bench_torus3.json)
  add_test(NAME level_validate_facts COMMAND fs_validate_driver validate ${FS_CONTENT_DIR}/levels/bench_torus3.json)
  set_tests_properties(level_validate_facts PROPERTIES ENVIRONMENT "${FS_TEST_ENV}" PASS_REGULAR_EXPRESSION
    "orientable: yes\n  closed: yes[^\n]*\n  Euler characteristic: 0 [^\n]*\n  edges after gluing: 3, 3 interior: 3 flat[^\n]*\n  embedding: impossible")
endif()
add_test(NAME level_validate_help COMMAND fs_validate_driver validate --help)
set_tests_properties(level_validate_help PROPERTIES PASS_REGULAR_EXPRESSION "usage: foldspace validate")
add_test(NAME level_validate_usage COMMAND fs_validate_driver validate)
set_tests_properties(level_validate_usage PROPERTIES WILL_FAIL TRUE)
if(EXISTS ${FS_CONTENT_DIR}/levels)
  # Only the files that are levels: content/levels also holds game scripts ("foldspace-game/1").
  file(GLOB FS_CONTENT_JSON CONFIGURE_DEPENDS ${FS_CONTENT_DIR}/levels/*.json)
  set(FS_CONTENT_LEVELS "")
  foreach(f ${FS_CONTENT_JSON})
    file(READ ${f} head LIMIT 4096)
    string(FIND "${head}" "\"foldspace-level/" is_level)
    if(NOT is_level EQUAL -1)
      list(APPEND FS_CONTENT_LEVELS ${f})
    endif()
  endforeach()
  if(FS_CONTENT_LEVELS)
    add_test(NAME level_validate_content COMMAND fs_validate_driver validate ${FS_CONTENT_LEVELS})
    set_tests_properties(level_validate_content PROPERTIES ENVIRONMENT "${FS_TEST_ENV}")
  endif()
  # Everything in content/levels, game sidecars included (checked against their levels).
  add_test(NAME level_validate_content_all COMMAND fs_validate_driver validate ${FS_CONTENT_JSON})
  set_tests_properties(level_validate_content_all PROPERTIES ENVIRONMENT "${FS_TEST_ENV}")
endif()

# JSON Schema (draft 2020-12) with a real validator; skipped (77) when python3-jsonschema is missing.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME level_schema
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_schema.py
                   ${CMAKE_CURRENT_SOURCE_DIR}/../../content/schema/level.schema.json
                   ${FS_CONTENT_DIR}/levels ${FS_LEVEL_TEST_DIR}/good ${FS_LEVEL_TEST_DIR}/bad
                   ${CMAKE_CURRENT_SOURCE_DIR}/../../docs/level-format.md)
  set_tests_properties(level_schema PROPERTIES SKIP_RETURN_CODE 77)
endif()
# Textures in the level format: load, round trips, bad texture input (data: tests/gpu/data/tex).
add_executable(test_level_texture test_level_texture.c)
target_link_libraries(test_level_texture PRIVATE fs_level fs_image fs_testlib m)
add_test(NAME level_texture COMMAND test_level_texture ${CMAKE_CURRENT_SOURCE_DIR}/../gpu/data/tex ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(level_texture PROPERTIES ENVIRONMENT "${FS_TEST_ENV}")
