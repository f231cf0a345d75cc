add_library(concat_cases STATIC concat_cases.c)
target_link_libraries(concat_cases PUBLIC fs_concat)
add_executable(concat_bench concat_bench.c)
add_executable(concat_dump concat_dump.c)   # bit-for-bit outputs (bench/concat_same.sh)
target_link_libraries(concat_dump PRIVATE concat_cases)
target_link_libraries(concat_bench PRIVATE concat_cases)
if(TARGET fs_plot AND TARGET fs_image)
  add_executable(concat_picture concat_picture.c)   # docs pictures of the paper's cases (not a test)
  target_link_libraries(concat_picture PRIVATE concat_cases fs_plot fs_image)
endif()
add_executable(test_concat test_concat.c)
target_link_libraries(test_concat PRIVATE concat_cases fs_testlib)
add_test(NAME concat.rigid COMMAND test_concat rigid)
add_test(NAME concat.collide COMMAND test_concat collide)
add_test(NAME concat.touch COMMAND test_concat touch)
# Every paper case with the default options (8 restarts per dimension, seed 1); the 20-seed table
# of the same cases is printed by concat_bench (docs/concat.md).
foreach(c house house_yard band8 red_blue seasons pillared octahedral impossible chain100 house3 red_blue3 seasons3
          pillared3 octahedral3)
  add_test(NAME concat.case.${c} COMMAND test_concat case ${c})
endforeach()
set_tests_properties(concat.rigid PROPERTIES ENVIRONMENT "${FS_TEST_ENV}")
# Consistency with rendering: concatenate a demo level, save + reload it with the computed
# poses, render it with the reference (n-D, poses) and the GPU tracer (intrinsic); GPU tests run with
# validation on (FS_TEST_ENV) and lavapipe's own leaks suppressed as in tests/gpu.
# Every demo level is here but the render benchmarks (bench_*: no concatenation content, large
# polytope counts; their cut 3-tori are below). house3_2d is a 2-manifold: both tracers render it as
# a 1-D view stretched over the rows (docs/shading.md), and the same checks apply. data/tunnel_one_piece.json is the tunnel level with its tunnel
# as one box: its two mouths are glued into one rim, so two points of the box 10 apart are one
# point of the manifold, and the test asserts that proof (found before any attempt). The demo level
# cuts the same tunnel into three boxes, which close a triangle in 4D.
# Cutting any convex polytope by a plane and the planner of oblique cuts (CPU only)
if(TARGET fs_level)
  add_executable(test_concat_cut test_concat_cut.c)
  target_link_libraries(test_concat_cut PRIVATE fs_concat fs_level fs_testlib)
  target_compile_definitions(test_concat_cut PRIVATE FS_TEST_CONTENT_DIR="${FS_CONTENT_DIR}"
                                                     FS_TEST_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  add_test(NAME concat.cut_plane COMMAND test_concat_cut)
  set_tests_properties(concat.cut_plane PROPERTIES ENVIRONMENT "${FS_TEST_ENV}")
  # cut faces ("cut": true): marked by the cuts, one room, the uncut level's light paths and shadows
  add_executable(test_concat_cutfaces test_concat_cutfaces.c)
  target_link_libraries(test_concat_cutfaces PRIVATE fs_concat fs_level fs_light fs_testlib)
  target_compile_definitions(test_concat_cutfaces PRIVATE FS_TEST_CONTENT_DIR="${FS_CONTENT_DIR}")
  add_test(NAME concat.cut_faces COMMAND test_concat_cutfaces)
  set_tests_properties(concat.cut_faces PROPERTIES ENVIRONMENT "${FS_TEST_ENV}")
endif()
if(TARGET fs_gpu AND TARGET fs_level AND TARGET fs_ref)
  add_executable(test_concat_render test_concat_render.c)
  target_link_libraries(test_concat_render PRIVATE concat_cases fs_gpu fs_testlib fs_level fs_ref fs_image fs_concat)
  target_include_directories(test_concat_render PRIVATE ${CMAKE_SOURCE_DIR}/tests/gpu)
  target_compile_definitions(test_concat_render PRIVATE FS_TEST_CONTENT_DIR="${FS_CONTENT_DIR}")
  foreach(lv house3_2d house3_4d ring8_4d red_blue pillared two_shadows tunnel pillared_fig18_res4 seasons)
    set(args joints 0)
    if(lv STREQUAL "red_blue")
      # cut, do not add: red in 2 and blue in 3 slabs close the loop in 4D; the reference on the
      # cut level's poses is compared with the GPU on the original, uncut level
      set(args joints 0 cuts 2)
    elseif(lv STREQUAL "two_shadows")
      # its loop's holonomy is a translation oblique to the rooms: all four rooms are cut by planes
      # across it and the loop folds into a polygon in 4D with no joint (docs/concat.md); the GPU
      # renders of the cut and the uncut level must agree, and the reference on the cut level's
      # poses must agree with the GPU on the original
      set(args joints 0 cuts 4)
    endif()
    set(lvfile ${lv}.json)
    if(lv STREQUAL "pillared_fig18_res4")
      # pillared_fig18 with its dragon decimated (written by content/tools/make_paper_scenes.py): the
      # brute-force CPU reference takes far too long on the level's 871K-triangle dragon
      set(lvfile ${CMAKE_CURRENT_SOURCE_DIR}/data/pillared_fig18_res4.json)
    endif()
    if(lv STREQUAL "pillared_fig18_res4")
      # written as foldspace concat writes it, its three meshes as references to their files:
      # checked against the level written inline (same triangles, identical GPU renders)
      list(APPEND args meshref 1)
    endif()
    add_test(NAME concat.render.${lv} COMMAND test_concat_render ${lvfile} ${args})
    set_tests_properties(concat.render.${lv} PROPERTIES LABELS gpu
      ENVIRONMENT "${FS_TEST_ENV};LSAN_OPTIONS=suppressions=${CMAKE_SOURCE_DIR}/tests/gpu/lsan_lavapipe.supp:print_suppressions=0")
  endforeach()
  # a cone: two 90-degree rooms round one edge (180 degrees), whose loop's holonomy is a half turn;
  # no rigid placement separates them in any dimension, cut by planes through the edge the wedges
  # fold into a pyramid in 4D (docs/concat.md, "Loops round an edge")
  add_test(NAME concat.render.cone180 COMMAND test_concat_render ${CMAKE_CURRENT_SOURCE_DIR}/data/cone180.json joints 0 cuts 2)
  set_tests_properties(concat.render.cone180 PROPERTIES LABELS gpu
    ENVIRONMENT "${FS_TEST_ENV};LSAN_OPTIONS=suppressions=${CMAKE_SOURCE_DIR}/tests/gpu/lsan_lavapipe.supp:print_suppressions=0")
  # --allow-joints as it was before oblique cuts: two_shadows as designed, with its two joints
  # (2 restarts per dimension keep the test short)
  add_test(NAME concat.render.two_shadows_joints COMMAND test_concat_render two_shadows.json joints 2 restarts 2 nocuts 1)
  set_tests_properties(concat.render.two_shadows_joints PROPERTIES LABELS gpu
    ENVIRONMENT "${FS_TEST_ENV};LSAN_OPTIONS=suppressions=${CMAKE_SOURCE_DIR}/tests/gpu/lsan_lavapipe.supp:print_suppressions=0")
  add_test(NAME concat.render.tunnel_one_piece COMMAND test_concat_render ${CMAKE_CURRENT_SOURCE_DIR}/data/tunnel_one_piece.json impossible 1)
  set_tests_properties(concat.render.tunnel_one_piece PROPERTIES LABELS gpu ENVIRONMENT "${FS_TEST_ENV}")
  # ... and what `foldspace concat` does with it by default: cut the box in 3 (the same manifold,
  # checked by rendering both), then concatenate and compare as for every level.
  add_test(NAME concat.render.tunnel_one_piece_cut COMMAND test_concat_render ${CMAKE_CURRENT_SOURCE_DIR}/data/tunnel_one_piece.json split 1 joints 0)
  # The 3-torus room, door patches cut too: 13 cuts make 27 boxes, glued by cut faces ("cut": true,
  # which no tracer counts as a crossing). The same world, checked: the GPU renders of the cut and
  # the uncut level agree, it concatenates in 6D, and the reference on the cut level's 6-D poses
  # agrees with the GPU on the original, uncut level (docs/concat.md).
  add_test(NAME concat.render.torus_cut COMMAND test_concat_render bench_torus3.json split 13 dim 6)
  set_tests_properties(concat.render.torus_cut PROPERTIES LABELS gpu
    ENVIRONMENT "${FS_TEST_ENV};LSAN_OPTIONS=suppressions=${CMAKE_SOURCE_DIR}/tests/gpu/lsan_lavapipe.supp:print_suppressions=0")
  # The beam lattice: the same 3-torus room with 12 beams along its edges, which every cut crosses
  # (box objects are cut with the room into one box per piece): 13 cuts, 27 boxes, the same checks.
  # One pixel of the third view differs between the GPU renders of the cut and the uncut level by
  # up to 20/255 (a grazing shadow ray; the reference on the cut level's poses agrees with the GPU
  # on the original there): near 1 allows one such pixel per view.
  add_test(NAME concat.render.lattice_cut COMMAND test_concat_render bench_lattice.json split 13 dim 6 near 1)
  set_tests_properties(concat.render.lattice_cut PROPERTIES LABELS gpu
    ENVIRONMENT "${FS_TEST_ENV};LSAN_OPTIONS=suppressions=${CMAKE_SOURCE_DIR}/tests/gpu/lsan_lavapipe.supp:print_suppressions=0")
  set_tests_properties(concat.render.tunnel_one_piece_cut PROPERTIES LABELS gpu
    ENVIRONMENT "${FS_TEST_ENV};LSAN_OPTIONS=suppressions=${CMAKE_SOURCE_DIR}/tests/gpu/lsan_lavapipe.supp:print_suppressions=0")
endif()
# The command line: with --no-split the self-glued 3-torus room is reported with the proof (exit 3);
# the one-box tunnel is cut and concatenated.
if(TARGET foldspace)
  add_test(NAME concat.cli.torus_proof COMMAND foldspace concat ${FS_CONTENT_DIR}/levels/bench_torus3.json
           -o ${CMAKE_CURRENT_BINARY_DIR}/torus_posed.json --quiet --no-split)
  set_tests_properties(concat.cli.torus_proof PROPERTIES ENVIRONMENT "${FS_TEST_ENV}"
    PASS_REGULAR_EXPRESSION "impossible: cell's points \\(0, 0, 0\\) and \\(4, 0, 0\\)")
  add_test(NAME concat.cli.tunnel_cut COMMAND foldspace concat ${CMAKE_CURRENT_SOURCE_DIR}/data/tunnel_one_piece.json
           -o ${CMAKE_CURRENT_BINARY_DIR}/tunnel_cut_posed.json --quiet)
  set_tests_properties(concat.cli.tunnel_cut PROPERTIES ENVIRONMENT "${FS_TEST_ENV}"
    PASS_REGULAR_EXPRESSION "B cut in 3 across its x axis.*concatenated in 4D with 0 joint")
  # cut, do not add: red/blue closes with its rooms cut in slabs and no joint
  add_test(NAME concat.cli.red_blue_cut COMMAND foldspace concat ${FS_CONTENT_DIR}/levels/red_blue.json
           -o ${CMAKE_CURRENT_BINARY_DIR}/red_blue_posed.json --quiet)
  set_tests_properties(concat.cli.red_blue_cut PROPERTIES ENVIRONMENT "${FS_TEST_ENV}"
    PASS_REGULAR_EXPRESSION "red cut in 2 across its x axis, blue cut in 3 across its x axis.*concatenated in 4D with 0 joint")
  # two_shadows: its loop's holonomy is a translation oblique to the rooms; cut by planes across it,
  # it folds into 4D with no joint
  add_test(NAME concat.cli.two_shadows_cut COMMAND foldspace concat ${FS_CONTENT_DIR}/levels/two_shadows.json
           -o ${CMAKE_CURRENT_BINARY_DIR}/two_shadows_posed.json --quiet)
  set_tests_properties(concat.cli.two_shadows_cut PROPERTIES ENVIRONMENT "${FS_TEST_ENV}"
    PASS_REGULAR_EXPRESSION "holonomy a translation by \\(8, -8, 0\\).*planes across it.*oblique planes.*concatenated in 4D with 0 joint")
  # the guides' walks (a game file): a guide walking across red at x = 2.1, where red's cut goes
  # by default, moves it: red is cut in 3 clear of the walk, and the loop still closes with no joint
  add_test(NAME concat.cli.red_blue_walk COMMAND foldspace concat ${FS_CONTENT_DIR}/levels/red_blue.json
           -o ${CMAKE_CURRENT_BINARY_DIR}/red_blue_walk_posed.json --game ${CMAKE_CURRENT_SOURCE_DIR}/data/red_blue_walk.game.json)
  set_tests_properties(concat.cli.red_blue_walk PROPERTIES ENVIRONMENT "${FS_TEST_ENV}"
    PASS_REGULAR_EXPRESSION "red cut in 3 across its x axis, blue cut in 3 across its x axis.*concatenated in 4D with 0 joint"
    FAIL_REGULAR_EXPRESSION "crosses it")
  # pillared_fig18 (the 871K-triangle dragon): written with its meshes as references to their files,
  # not inline (concat.render.pillared_fig18_res4 checks such a level against the inline one)
  add_test(NAME concat.cli.pillared_fig18_refs COMMAND foldspace concat ${FS_CONTENT_DIR}/levels/pillared_fig18.json
           -o ${CMAKE_CURRENT_BINARY_DIR}/pillared_fig18_posed.json)
  set_tests_properties(concat.cli.pillared_fig18_refs PROPERTIES ENVIRONMENT "${FS_TEST_ENV}"
    PASS_REGULAR_EXPRESSION "concatenated in 4D with 0 joint" FAIL_REGULAR_EXPRESSION "triangles are written into it")
  # bad input: a mesh file that does not exist (the error names the JSON path and the file), and an
  # output folder that does not exist (refused before any work, nothing written)
  add_test(NAME concat.cli.mesh_missing COMMAND foldspace concat ${CMAKE_CURRENT_SOURCE_DIR}/data/mesh_missing.json
           -o ${CMAKE_CURRENT_BINARY_DIR}/mesh_missing_posed.json --quiet)
  set_tests_properties(concat.cli.mesh_missing PROPERTIES ENVIRONMENT "${FS_TEST_ENV}"
    PASS_REGULAR_EXPRESSION "objects\\[0\\]\\.file: mesh file refused: asset path \"no_such_mesh.glb\".*No such file")
  add_test(NAME concat.cli.output_folder COMMAND foldspace concat ${FS_CONTENT_DIR}/levels/pillared_fig18.json
           -o ${CMAKE_CURRENT_BINARY_DIR}/no_such_folder/posed.json --quiet)
  set_tests_properties(concat.cli.output_folder PROPERTIES ENVIRONMENT "${FS_TEST_ENV}"
    PASS_REGULAR_EXPRESSION "output folder \"[^\"]*no_such_folder\": No such file or directory")
  # seasons: a star of rooms with no loop, 0 joints and no cut (the hinged development closes it)
  add_test(NAME concat.cli.seasons COMMAND foldspace concat ${FS_CONTENT_DIR}/levels/seasons.json
           -o ${CMAKE_CURRENT_BINARY_DIR}/seasons_posed.json --quiet)
  set_tests_properties(concat.cli.seasons PROPERTIES ENVIRONMENT "${FS_TEST_ENV}"
    PASS_REGULAR_EXPRESSION "concatenated in 4D with 0 joint")
  # rails along both rooms leave no clear place to cut: no joint without --allow-joints (exit 4) ...
  add_test(NAME concat.cli.rails_no_joints COMMAND foldspace concat ${CMAKE_CURRENT_SOURCE_DIR}/data/red_blue_rails.json
           -o ${CMAKE_CURRENT_BINARY_DIR}/rails_posed.json --quiet --restarts 2)
  set_tests_properties(concat.cli.rails_no_joints PROPERTIES ENVIRONMENT "${FS_TEST_ENV}" WILL_FAIL TRUE)
  # ... and with it the joint, and which designed loop was not kept and why
  add_test(NAME concat.cli.rails_allow_joints COMMAND foldspace concat ${CMAKE_CURRENT_SOURCE_DIR}/data/red_blue_rails.json
           -o ${CMAKE_CURRENT_BINARY_DIR}/rails_posed.json --quiet --restarts 2 --allow-joints)
  set_tests_properties(concat.cli.rails_allow_joints PROPERTIES ENVIRONMENT "${FS_TEST_ENV}"
    PASS_REGULAR_EXPRESSION "designed loop through the door red-blue not kept: a joint polytope was made there.*concatenated in 4D with 1 joint")
endif()
