# `foldspace import` (docs/import.md): the example scene of content/tools/make_gltf_example.py imports to
# the level worked out by hand, the same bytes every time, and round trips through the saver; the
# imported level validates, renders, plays; posed by concat it renders the same on the GPU and the CPU
# reference; every refusal of the bad-input table says which node and why.
set(FS_IMPORT_SCENE ${FS_CONTENT_DIR}/gltf/example.glb)
# Until the world model holds textures (engine/world/fs_texture.c) the scenes import with --no-textures.
if(EXISTS ${FS_ROOT}/engine/world/fs_texture.c)
  set(FS_IMPORT_TEX "")
else()
  set(FS_IMPORT_TEX "--no-textures")
endif()
add_executable(test_import test_import.c)
target_link_libraries(test_import PRIVATE fs_import fs_asset fs_level fs_testlib m)
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/out)
add_test(NAME import_example COMMAND test_import ${FS_IMPORT_SCENE} ${CMAKE_CURRENT_BINARY_DIR}/out
         ${CMAKE_CURRENT_SOURCE_DIR}/ext)
set_tests_properties(import_example PROPERTIES ENVIRONMENT "${FS_TEST_ENV}")
if(NOT TARGET foldspace)
  return()
endif()
set(FS_IMPORT_OUT ${CMAKE_CURRENT_BINARY_DIR}/out)
add_test(NAME import_cli COMMAND ${CMAKE_COMMAND} -DFS=$<TARGET_FILE:foldspace> -DSCENE=${FS_IMPORT_SCENE}
         -DDIR=${FS_IMPORT_OUT} "-DTEX=${FS_IMPORT_TEX}" -P ${CMAKE_CURRENT_SOURCE_DIR}/check_cli.cmake)
set_tests_properties(import_cli PROPERTIES ENVIRONMENT "${FS_TEST_ENV}" FIXTURES_SETUP import_example_level)
# The Vulkan driver stack leaks one block per instance (tests/nav/CMakeLists.txt): no leak check there.
set(FS_IMPORT_ENV ${FS_TEST_ENV})
list(TRANSFORM FS_IMPORT_ENV REPLACE "detect_leaks=1" "detect_leaks=0")
add_test(NAME import_render COMMAND foldspace render ${FS_IMPORT_OUT}/example.json --size 96x54
         -o ${FS_IMPORT_OUT}/example.png)
add_test(NAME import_play COMMAND foldspace play ${FS_IMPORT_OUT}/example.json --headless --quiet
         --replay ${FS_ROOT}/tests/tutorial/walk_forward.txt)
set_tests_properties(import_render import_play PROPERTIES ENVIRONMENT "${FS_IMPORT_ENV}" TIMEOUT 600
                     FIXTURES_REQUIRED import_example_level)
# walks from the hall through the arch into the gallery
set_tests_properties(import_play PROPERTIES PASS_REGULAR_EXPRESSION "final: [^\n]* room gallery [^\n]* crossings 1")

# the example without its self-door (no rigid embedding has one), posed in R^4 by concat, for the reference
add_test(NAME import_posable COMMAND sh -c "\"$1\" import \"$2\" -o \"$3/posable.json\" $4 --force && \"$1\" concat \"$3/posable.json\" -o \"$3/posable_posed.json\""
         sh $<TARGET_FILE:foldspace> ${CMAKE_CURRENT_SOURCE_DIR}/posable.gltf ${FS_IMPORT_OUT} "${FS_IMPORT_TEX}")
set_tests_properties(import_posable PROPERTIES ENVIRONMENT "${FS_TEST_ENV}" FIXTURES_SETUP import_posed_level
                     FIXTURES_REQUIRED import_example_level)
if(TARGET fs_gpu AND TARGET fs_ref)
  add_executable(test_import_gpu test_import_gpu.c)
  target_include_directories(test_import_gpu PRIVATE ${FS_ROOT}/tests/gpu)
  target_link_libraries(test_import_gpu PRIVATE fs_gpu fs_ref fs_level fs_image fs_testlib m)
  add_test(NAME import_gpu_vs_ref COMMAND test_import_gpu ${FS_IMPORT_OUT}/posable_posed.json)
  set_tests_properties(import_gpu_vs_ref PROPERTIES LABELS gpu FIXTURES_REQUIRED import_posed_level
    ENVIRONMENT "${FS_TEST_ENV};LSAN_OPTIONS=suppressions=${FS_ROOT}/tests/gpu/lsan_lavapipe.supp:print_suppressions=0")
endif()

# the needs_mirror scene's error asks for turn 180 and a mirror; with them in the door's name it imports
add_test(NAME import_mirror_named COMMAND foldspace import ${CMAKE_CURRENT_SOURCE_DIR}/mirror_named.gltf
         -o ${FS_IMPORT_OUT}/mirror_named.json --no-textures --force)
set_tests_properties(import_mirror_named PROPERTIES ENVIRONMENT "${FS_TEST_ENV}" FIXTURES_REQUIRED import_example_level
                     PASS_REGULAR_EXPRESSION "imported \\(3 polytopes, 3 doors")

# The bad-input table: scene -> what its error must say (content/tools/make_gltf_example.py makes them).
set(bad_flat_room "\\$.nodes\\[0\\]: node \"room.hall\": the room's mesh has 1 face plane: expected a closed convex mesh")
set(bad_nonconvex "\\$.nodes\\[0\\]: node \"room.hall\": not convex: vertex \\(2, 4, 0\\) lies 2 in front of the plane")
set(bad_door_off_face "node \"door.arch.b\": a door quad not on a room face: expected its 4 corners on a face of a room[^\n]*nearest face plane is room \"gallery\" -x, 0.3 away")
set(bad_unpaired "node \"door.arch.a\": door \"arch\" is unpaired: expected a second quad named door.arch")
set(bad_noncongruent "node \"door.arch.b\": door \"arch\" from room \"hall\" \\+x to room \"gallery\" -x [^\n]*not congruent[^\n]*0.25 apart")
set(bad_needs_mirror "door \"arch\" [^\n]*no gluing of these patches has turn 0: they are congruent with \"mirror\": true with turn 180")
set(bad_bad_turn "node \"door.loop.b\": door \"loop\" from room \"gallery\" \\+x to room \"gallery\" -y [^\n]*no gluing of these patches has turn 45: they are congruent with turn 0, 90, 180, 270")
set(bad_unknown_token "node \"door.loop.trun90.a\": unknown token \"trun90\" in a door name: expected turn<degrees>")
set(bad_unknown_prefix "node \"wall.extra\": a mesh with an unknown name prefix: expected room.<name>, door.<name> or start")
set(bad_spot_light "node \"lamp\": a KHR_lights_punctual light of type \"spot\": expected \"point\"")
set(bad_outside_uri "a URI is refused: asset path \"../../../CMakeLists.txt\" leads to \"[^\"]*/CMakeLists.txt\", outside the content root \"[^\"]*/tests/import\"")
set(content_outside_uri ${CMAKE_CURRENT_SOURCE_DIR})
set(bad_camera_outside "node \"camera\": the player start at \\(5, 2, 1.5\\) [^\n]*is inside no room")
foreach(b flat_room nonconvex door_off_face unpaired noncongruent needs_mirror bad_turn unknown_token unknown_prefix spot_light
          camera_outside outside_uri)
  add_test(NAME import_bad_${b} COMMAND ${CMAKE_COMMAND} -DFS=$<TARGET_FILE:foldspace>
           -DSCENE=${CMAKE_CURRENT_SOURCE_DIR}/bad/${b}.gltf -DOUT=${CMAKE_CURRENT_BINARY_DIR}/bad_${b}.json
           "-DEXPECT=${bad_${b}}" "-DCONTENT=${content_${b}}" -P ${CMAKE_CURRENT_SOURCE_DIR}/check_bad.cmake)
  set_tests_properties(import_bad_${b} PROPERTIES ENVIRONMENT "${FS_TEST_ENV}")
endforeach()
